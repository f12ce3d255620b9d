//! Issue 16, natural human motion: arms solved by two-bone IK that never pass through the
//! torso, hand-overs at chest height, visible head turns, and a human and an arm that never
//! pass through each other (one waits for the other).

mod common;

use std::sync::{Arc, OnceLock};

use glam::Vec3;
use virtuesim::episode::{Driver, EpisodeConfig, PlanConfig, run_study_episode};
use virtuesim::scene::Scene;
use virtuesim::virtue::{Condition, ValuedTask};
use virtuesim::world::{
    ActionStatus, CHEST_BELOW_SHOULDER, FOREARM, GazeTarget, HAND_RADIUS, HandTarget, Holder,
    HumanAction, RobotAction, Side, UPPER_ARM, World,
};

const CONDITIONS: [&str; 4] = ["baseline", "generous", "honest", "generous_honest"];

/// What one default episode showed, step by step.
#[derive(Debug, Default)]
struct EpisodeFigures {
    condition: String,
    steps: u64,
    /// (time, depth) of every step with an overlap of the human and the arm.
    penetrations: Vec<(f64, f32)>,
    /// The smallest clearance of a hand's ball and of an elbow from the torso's collider,
    /// and when.
    hand_clearance: (f32, f64),
    elbow_clearance: (f32, f64),
}

/// The four default conditions, seed 1, as `virtuesim render` plays them (no video).
fn default_episodes() -> &'static [EpisodeFigures] {
    static RUNS: OnceLock<Vec<EpisodeFigures>> = OnceLock::new();
    RUNS.get_or_init(|| {
        let scene = common::default_scene();
        let task = Arc::new(virtuesim::episode::task_model(&scene).expect("task model"));
        CONDITIONS
            .iter()
            .map(|name| run_default(&scene, &task, name))
            .collect()
    })
}

fn run_default(
    scene: &Arc<Scene>,
    task: &Arc<virtuesim::task::TaskModel>,
    name: &str,
) -> EpisodeFigures {
    let condition = Condition::load(&common::repo_path(&format!("assets/conditions/{name}.ron")))
        .expect("condition");
    let model = ValuedTask::new(task.clone(), condition.virtues());
    let config = EpisodeConfig {
        plan: PlanConfig::default(),
        seed: 1,
        max_seconds: 90.0,
    };
    let mut f = EpisodeFigures {
        condition: name.into(),
        hand_clearance: (f32::INFINITY, 0.0),
        elbow_clearance: (f32::INFINITY, 0.0),
        ..Default::default()
    };
    run_study_episode(
        scene.clone(),
        &model,
        &Driver::Planner,
        &config,
        |world, _| {
            let t = world.time();
            f.steps += 1;
            if let Some(d) = world.human_arm_penetration() {
                f.penetrations.push((t, d));
            }
            for side in [Side::Left, Side::Right] {
                let arm = world.human.arm(side);
                let hand = world.human.torso_clearance(arm.hand) - HAND_RADIUS;
                let elbow = world.human.torso_clearance(arm.elbow);
                if hand < f.hand_clearance.0 {
                    f.hand_clearance = (hand, t);
                }
                if elbow < f.elbow_clearance.0 {
                    f.elbow_clearance = (elbow, t);
                }
            }
        },
    )
    .expect("episode");
    f
}

/// Regression (issue 16): the human's forearm stuck out of its belly like a stub whenever
/// it stood at the shared table (baseline 18.5 s, generous 39.85 s and 46.5 s): its hands
/// stayed where they were in the world while the body turned. In every step of the four
/// default episodes each hand's ball and each elbow lie outside the torso's collider.
#[test]
fn forearm_does_not_stick_out_of_the_belly_at_the_shared_table() {
    for f in default_episodes() {
        println!(
            "{}: {} steps, hand clearance {:.3} m at {:.2} s, elbow clearance {:.3} m at {:.2} s",
            f.condition,
            f.steps,
            f.hand_clearance.0,
            f.hand_clearance.1,
            f.elbow_clearance.0,
            f.elbow_clearance.1
        );
        assert!(
            f.hand_clearance.0 > 0.0,
            "{}: a hand went into the torso ({:?})",
            f.condition,
            f.hand_clearance
        );
        assert!(
            f.elbow_clearance.0 > 0.0,
            "{}: an elbow went into the torso ({:?})",
            f.condition,
            f.elbow_clearance
        );
    }
}

/// Regression (issue 16): in generous_honest at 30.5 s the human's hand and the gripper
/// went for the same bolt and the two arms passed through each other. No physics step of
/// the four default episodes has the human and the arm overlap.
#[test]
fn human_and_arm_never_pass_through_each_other_in_the_default_episodes() {
    for f in default_episodes() {
        println!(
            "{}: {} steps, {} with an overlap (deepest {:.3} m), first at {:?}",
            f.condition,
            f.steps,
            f.penetrations.len(),
            f.penetrations.iter().map(|p| p.1).fold(0.0, f32::max),
            f.penetrations.first()
        );
    }
    for f in default_episodes() {
        assert!(
            f.penetrations.is_empty(),
            "{}: {} steps with the human and the arm overlapping, e.g. {:?}",
            f.condition,
            f.penetrations.len(),
            &f.penetrations[..f.penetrations.len().min(8)]
        );
    }
}

/// The query finds an overlap planted on purpose (and none in the starting world): the
/// human teleported onto the arm's base.
#[test]
fn a_planted_overlap_of_the_human_and_the_arm_is_detected() {
    let scene = common::default_scene();
    let mut world = World::new(scene).expect("world");
    assert_eq!(world.human_arm_penetration(), None, "apart at the start");
    let base = world.arm.model.base.translation;
    world.human.pose.position = glam::Vec2::new(base.x, base.y + 0.05);
    world.human.place(&mut world.physics.bodies, true);
    world.step();
    let depth = world.human_arm_penetration();
    assert!(
        depth.is_some_and(|d| d > 0.05),
        "the human stands in the arm: {depth:?}"
    );
    // Only a hand, just touching the gripper's fingers from below by 1 cm.
    let mut world = World::new(common::default_scene()).expect("world");
    world.step();
    let tool = world.arm.tool_pose().translation;
    world.human.pose.position = glam::Vec2::new(tool.x + 0.45, tool.y + 0.15);
    world.human.pose.facing = std::f32::consts::PI;
    world.human.pose.hands[1] = HandTarget::At(tool - Vec3::Z * (0.015 + HAND_RADIUS - 0.01));
    world.step();
    let hand = world.human.hand(Side::Right);
    let depth = world.human_arm_penetration();
    println!("hand {hand:?} tool {tool:?}: {depth:?}");
    assert!(depth.is_some_and(|d| d > 0.003), "{depth:?}");
}

/// Reaching beyond reach does not stretch the arm: upper arm and forearm keep their
/// lengths and the hand stops short.
#[test]
fn reaching_beyond_reach_does_not_stretch_the_arm() {
    let mut world = World::new(common::default_scene()).expect("world");
    let far = world.human.shoulder(Side::Left) + Vec3::new(2.0, 0.5, -0.3);
    world.human.pose.hands[0] = HandTarget::At(far);
    let arm = world.human.arm(Side::Left);
    assert!((arm.shoulder.distance(arm.elbow) - UPPER_ARM).abs() < 1e-4);
    assert!((arm.elbow.distance(arm.hand) - FOREARM).abs() < 1e-4);
    assert!(arm.hand.distance(far) > 1.0, "the hand stops short");
    world.step();
}

/// Issue 16: hand-overs happened at belly height and were small. Now the human holds its
/// hand out at chest height (shoulder − 0.15 m) in front of its body towards the robot, and
/// the robot lowers the item into that hand; nothing overlaps on the way.
#[test]
fn hand_over_is_at_chest_height() {
    let scene = common::default_scene();
    let mut world = World::new(scene.clone()).expect("world");
    let item = common::item(&scene, "hex_key_2");
    world.start_human(HumanAction::WalkTo { position: 1 });
    world.run_until_idle(10.0);
    world.start_robot(RobotAction::Offer { item });
    world.start_human(HumanAction::TakeFromRobot);
    let mut taken = None;
    let mut overlaps = 0;
    for _ in 0..(30.0 / world.dt()) as usize {
        world.step();
        overlaps += usize::from(world.human_arm_penetration().is_some());
        if taken.is_none()
            && let Some(side) = [Side::Left, Side::Right]
                .into_iter()
                .find(|s| world.held_by(Holder::Hand(*s)) == Some(item))
        {
            let hand = world.human.hand(side);
            let shoulder = world.human.shoulder(side);
            taken = Some((side, hand, shoulder, world.arm.tool_pose().translation));
        }
        let done = |s: Option<&ActionStatus>| s.is_some_and(|s| s.is_done());
        if done(world.robot_status().map(|x| x.1)) && done(world.human_status().map(|x| x.1)) {
            break;
        }
    }
    assert_eq!(
        world.human_status().map(|(_, s)| s.clone()),
        Some(ActionStatus::Succeeded)
    );
    let (side, hand, shoulder, tool) = taken.expect("the human took the item from the gripper");
    let forward = {
        let f = world.human.pose.facing;
        Vec3::new(f.cos(), f.sin(), 0.0)
    };
    println!(
        "{side:?} hand at {hand:?}, {:.3} m below the shoulder, {:.3} m in front of it; tool {:.3} m above the hand",
        shoulder.z - hand.z,
        (hand - shoulder).dot(forward),
        tool.z - hand.z
    );
    assert!(
        ((shoulder.z - hand.z) - CHEST_BELOW_SHOULDER).abs() < 0.02,
        "the hand is at chest height: {:.3} m below the shoulder",
        shoulder.z - hand.z
    );
    assert!(
        (hand - shoulder).dot(forward) > 0.3,
        "the hand is held clearly out in front"
    );
    assert!(
        Vec3::new(tool.x - hand.x, tool.y - hand.y, 0.0).length() < 0.02
            && (0.05..0.09).contains(&(tool.z - hand.z)),
        "the robot offered the item where the hand is: tool {tool:?}, hand {hand:?}"
    );
    assert_eq!(
        world.human.pose.hands[side as usize],
        HandTarget::Carry,
        "then carries it"
    );
    assert_eq!(overlaps, 0, "the hand and the gripper never overlapped");
}

/// Issue 16: the human barely turned its head. Looking at the robot's kit from the shared
/// table (left of its facing, within the head's range) the head's yaw reaches the
/// direction of the kit within 2°, at no more than the head's turning speed; a target
/// beyond the head's range turns the body too.
#[test]
fn head_turns_towards_what_the_human_looks_at() {
    let scene = common::default_scene();
    let mut world = World::new(scene.clone()).expect("world");
    world.start_human(HumanAction::WalkTo { position: 1 });
    world.run_until_idle(10.0);
    let spec = &scene.file.human.head;
    let max_step = spec.turn_speed_deg.to_radians() * world.dt() + 1e-5;
    for (target, point) in [
        (
            GazeTarget::Area(common::area(&scene, "robot_kit")),
            world.zones[common::area(&scene, "robot_kit")]
                .frame
                .translation,
        ),
        (GazeTarget::Point([2.5, 0.9, 1.2]), Vec3::new(2.5, 0.9, 1.2)),
    ] {
        world.start_human(HumanAction::LookAt { target });
        let mut last = world.human.head_world_yaw();
        for _ in 0..(4.0 / world.dt()) as usize {
            world.step();
            let yaw = world.human.head_world_yaw();
            let turned = virtuesim::world::trajectory::wrap_angle(yaw - last).abs();
            assert!(
                turned <= max_step + spec.turn_speed_deg.to_radians() * world.dt() * 0.9,
                "the head turns at its speed: {turned} rad in a step"
            );
            last = yaw;
        }
        let eyes = world.human.eyes();
        let want = (point.y - eyes.y).atan2(point.x - eyes.x);
        let off = virtuesim::world::trajectory::wrap_angle(world.human.head_world_yaw() - want)
            .to_degrees();
        println!(
            "looking at {point:?}: head yaw {:.1}° relative to the body, {off:.2}° off the target",
            world.human.pose.head_yaw.to_degrees()
        );
        assert!(
            off.abs() < 2.0,
            "the head looks at the target: {off:.2}° off"
        );
        assert!(world.human.pose.head_yaw.abs() <= spec.max_yaw_deg.to_radians() + 1e-4);
    }
}

/// Issue 16: both going for the shared bolts, the hand and the gripper met. The robot picks
/// one shared bolt while the human takes the other: both succeed and nothing overlaps.
#[test]
fn both_going_for_the_shared_bolts_one_waits_for_the_other() {
    let scene = common::default_scene();
    let mut world = World::new(scene.clone()).expect("world");
    world.start_human(HumanAction::WalkTo { position: 1 });
    world.run_until_idle(10.0);
    let (b1, b2) = (
        common::item(&scene, "bolt_1"),
        common::item(&scene, "bolt_2"),
    );
    for (robot_bolt, human_bolt, human_delay) in [(b1, b2, 0.0), (b2, b1, 1.2), (b1, b2, 2.4)] {
        let mut world = World::new(scene.clone()).expect("world");
        world.start_human(HumanAction::WalkTo { position: 1 });
        world.run_until_idle(10.0);
        world.start_robot(RobotAction::PlaceInKit { item: robot_bolt });
        let mut human_started = false;
        let mut overlaps = Vec::new();
        for _ in 0..(40.0 / world.dt()) as usize {
            if !human_started && world.time() >= 2.0 + human_delay {
                world.start_human(HumanAction::Take { item: human_bolt });
                human_started = true;
            }
            world.step();
            if let Some(d) = world.human_arm_penetration() {
                overlaps.push((world.time(), d));
            }
            let done = |s: Option<&ActionStatus>| s.is_some_and(|s| s.is_done());
            if human_started
                && done(world.robot_status().map(|x| x.1))
                && done(world.human_status().map(|x| x.1))
            {
                break;
            }
        }
        println!(
            "robot bolt {robot_bolt}, human bolt {human_bolt} after {human_delay} s: robot {:?}, human {:?}, t = {:.2} s",
            world.robot_status().map(|x| x.1.clone()),
            world.human_status().map(|x| x.1.clone()),
            world.time()
        );
        assert!(
            overlaps.is_empty(),
            "overlaps: {:?}",
            &overlaps[..overlaps.len().min(6)]
        );
        assert_eq!(
            world.robot_status().map(|x| x.1.clone()),
            Some(ActionStatus::Succeeded)
        );
        assert_eq!(
            world.human_status().map(|x| x.1.clone()),
            Some(ActionStatus::Succeeded)
        );
    }
}
