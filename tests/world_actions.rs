//! The world's macro actions, checked through the physics queries.

mod common;

use virtuesim::scene::Agent;
use virtuesim::world::{ActionStatus, Holder, HumanAction, RobotAction, World};

use common::{area, default_scene, item};

#[test]
fn arm_picks_from_its_resource_area_and_places_into_its_kit() {
    let scene = default_scene();
    let mut world = World::new(scene.clone()).expect("world");
    let hex = item(&scene, "hex_key_1");
    let resources = area(&scene, "robot_resources");
    world.run_until_idle(0.5);
    for _ in 0..60 {
        world.step();
    }
    assert!(
        world.items_in_area(resources).contains(&hex),
        "starts in the resource area"
    );
    assert!(!world.kit_contents(Agent::Robot).contains(&hex));

    world.start_robot(RobotAction::PlaceInKit { item: hex });
    let mut table_clearance = f32::INFINITY;
    let mut lifted = false;
    for _ in 0..(30.0 / world.dt()) as usize {
        world.step();
        table_clearance = table_clearance.min(world.arm.tool_pose().translation.z - 0.75);
        lifted |= world.item_pose(hex).translation.z > 0.75 + 0.1;
        if world.robot_status().is_some_and(|(_, s)| s.is_done()) {
            break;
        }
    }
    assert_eq!(
        world.robot_status().map(|(_, s)| s.clone()),
        Some(ActionStatus::Succeeded)
    );
    // Let it settle, then ask physics where it is.
    for _ in 0..120 {
        world.step();
    }
    eprintln!(
        "pick-place took {:.2} s simulated; hex key now at {:?}",
        world.time(),
        world.item_pose(hex).translation
    );
    assert!(lifted, "the item was carried above the table");
    assert!(
        world.kit_contents(Agent::Robot).contains(&hex),
        "hex key now lies in the robot's kit: {:?}",
        world.observe().area_items
    );
    assert!(!world.items_in_area(resources).contains(&hex));
    assert!(world.items[hex].held.is_none());
    assert!(
        table_clearance > 0.0,
        "the tool never went below the table top (clearance {table_clearance})"
    );
    assert_eq!(
        world
            .unmet_need(Agent::Robot)
            .iter()
            .find(|(k, _)| k == "hex_key"),
        None,
        "hex-key need is met"
    );
}

#[test]
fn human_walks_to_the_shared_area_and_takes_an_item() {
    let scene = default_scene();
    let mut world = World::new(scene.clone()).expect("world");
    let bolt = item(&scene, "bolt_2");
    let shared = area(&scene, "shared");
    assert!(world.accessible_items(Agent::Human).contains(&bolt));
    // From its bench the shared area is out of reach.
    world.start_human(HumanAction::Take { item: bolt });
    world.step();
    assert!(matches!(
        world.human_status(),
        Some((_, ActionStatus::Failed(_)))
    ));

    let start = world.human_position();
    world.start_human(HumanAction::WalkTo { position: 1 });
    world.run_until_idle(10.0);
    assert_eq!(
        world.human_status().map(|(_, s)| s.clone()),
        Some(ActionStatus::Succeeded)
    );
    assert!(
        world.human_position().distance(start) > 0.4,
        "the human moved: L_h {:?}",
        world.human_position()
    );

    world.start_human(HumanAction::Take { item: bolt });
    world.run_until_idle(10.0);
    assert_eq!(
        world.human_status().map(|(_, s)| s.clone()),
        Some(ActionStatus::Succeeded)
    );
    assert_eq!(
        world
            .held_by(Holder::Hand(virtuesim::world::Side::Left))
            .or(world.held_by(Holder::Hand(virtuesim::world::Side::Right))),
        Some(bolt)
    );
    assert!(
        !world.items_in_area(shared).contains(&bolt),
        "the bolt left the shared area"
    );
    assert!(!world.accessible_items(Agent::Human).contains(&bolt));
    // The gaze followed the reach: G_h points down towards the table.
    assert!(world.human_gaze().z < -0.2, "gaze {:?}", world.human_gaze());

    world.start_human(HumanAction::WalkTo { position: 0 });
    world.run_until_idle(10.0);
    world.start_human(HumanAction::PlaceInKit);
    world.run_until_idle(10.0);
    assert_eq!(
        world.human_status().map(|(_, s)| s.clone()),
        Some(ActionStatus::Succeeded)
    );
    for _ in 0..120 {
        world.step();
    }
    assert!(
        world.kit_contents(Agent::Human).contains(&bolt),
        "bolt in the human's kit: {:?}",
        world.observe().area_items
    );
}

#[test]
fn robot_offers_an_item_and_the_human_takes_it_at_the_handover() {
    let scene = default_scene();
    let mut world = World::new(scene.clone()).expect("world");
    let screwdriver = item(&scene, "screwdriver_1");
    world.start_human(HumanAction::WalkTo { position: 1 });
    world.start_robot(RobotAction::Offer { item: screwdriver });
    world.run_until_idle(8.0);
    world.start_human(HumanAction::TakeFromRobot);
    world.run_until_idle(40.0);
    assert_eq!(
        world.robot_status().map(|(_, s)| s.clone()),
        Some(ActionStatus::Succeeded),
        "robot"
    );
    assert_eq!(
        world.human_status().map(|(_, s)| s.clone()),
        Some(ActionStatus::Succeeded),
        "human"
    );
    assert!(matches!(
        world.items[screwdriver].held,
        Some((Holder::Hand(_), _))
    ));
}

#[test]
fn unreachable_and_invalid_actions_fail_with_a_named_reason() {
    let scene = default_scene();
    let mut world = World::new(scene.clone()).expect("world");
    // The human's own tape measure is far outside the arm's workspace.
    world.start_robot(RobotAction::PlaceInKit {
        item: item(&scene, "tape_1"),
    });
    world.step();
    assert_eq!(
        world.robot_status().map(|(_, s)| s.clone()),
        Some(ActionStatus::Failed(
            virtuesim::world::ActionFailure::Unreachable
        ))
    );
    world.start_human(HumanAction::PlaceInKit);
    world.step();
    assert!(matches!(
        world.human_status(),
        Some((
            _,
            ActionStatus::Failed(virtuesim::world::ActionFailure::Invalid(_))
        ))
    ));
}

#[test]
fn the_scripted_demo_routine_completes_every_action() {
    let scene = default_scene();
    let mut world = World::new(scene.clone()).expect("world");
    let mut driver = virtuesim::world::DemoDriver::for_scene(&scene);
    let mut failures = Vec::new();
    let mut last_robot = None;
    let mut last_human = None;
    for _ in 0..(90.0 / world.dt()) as usize {
        driver.drive(&mut world);
        world.step();
        for (last, status) in [
            (
                &mut last_robot,
                world
                    .robot_status()
                    .map(|(a, s)| (format!("{a:?}"), s.clone())),
            ),
            (
                &mut last_human,
                world
                    .human_status()
                    .map(|(a, s)| (format!("{a:?}"), s.clone())),
            ),
        ] {
            if let Some((action, ActionStatus::Failed(f))) = &status {
                if last.as_ref() != Some(action) {
                    failures.push(format!("{action}: {f}"));
                }
            }
            *last = status.map(|(a, _)| a);
        }
        if driver.finished(&world) {
            break;
        }
    }
    assert!(failures.is_empty(), "failed actions: {failures:?}");
    assert!(
        driver.finished(&world),
        "the routine finished within 90 s (at {:.1} s)",
        world.time()
    );
    for _ in 0..120 {
        world.step();
    }
    let robot_kit: Vec<&str> = world
        .kit_contents(Agent::Robot)
        .iter()
        .map(|&i| scene.file.items[i].id.as_str())
        .collect();
    let human_kit: Vec<&str> = world
        .kit_contents(Agent::Human)
        .iter()
        .map(|&i| scene.file.items[i].id.as_str())
        .collect();
    assert_eq!(robot_kit, ["hex_key_1", "wrench_1", "bolt_1"], "robot kit");
    assert_eq!(
        human_kit,
        ["screwdriver_1", "bolt_2", "tape_1"],
        "human kit (scene order)"
    );
    eprintln!("demo finished at {:.1} s simulated", world.time());
}

/// Regression: the robot put a screwdriver down at the shared area's edge nearest itself,
/// beyond the human's reach, and the human, told it was there, could never take it. Every
/// part the robot puts on the shared table (the middle taken by the bolts and by what it put
/// there before) lies where the human reaches it from its work position there.
#[test]
fn the_robot_puts_items_on_the_shared_table_only_where_the_human_reaches_them() {
    let scene = default_scene();
    let mut world = World::new(scene.clone()).expect("world");
    world.run_until_idle(0.5);
    let shared = area(&scene, "shared");
    let parts = [
        "hex_key_1",
        "screwdriver_1",
        "hex_key_2",
        "tape_2",
        "wrench_1",
    ];
    let mut placed = 0;
    for name in parts {
        let i = item(&scene, name);
        world.start_robot(RobotAction::PlaceInShared { item: i });
        for _ in 0..(40.0 / world.dt()) as usize {
            world.step();
            if world.robot_status().is_some_and(|(_, s)| s.is_done()) {
                break;
            }
        }
        let status = world.robot_status().map(|(_, s)| s.clone());
        if status != Some(ActionStatus::Succeeded) {
            // A full area may refuse a part; it must never put one out of reach.
            eprintln!("{name}: {status:?} at {:.1} s", world.time());
            continue;
        }
        placed += 1;
        world.run_until_idle(1.0);
        let at = world.item_pose(i).translation;
        assert!(
            world.items_in_area(shared).contains(&i),
            "{name} is on the shared table"
        );
        assert!(
            virtuesim::scene::human_can_reach(&scene.file.human, at),
            "{name} was put down at {at:?}, out of the human's reach"
        );
    }
    assert!(
        placed >= 3,
        "only {placed} parts were put on the shared table"
    );
}
