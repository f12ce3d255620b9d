//! Two runs of the same scene and scripted actions give the same state hash after every step.

mod common;

use virtuesim::world::{HumanAction, RobotAction, World};

use common::{default_scene, item};

fn scripted_run(steps: usize) -> Vec<[u8; 32]> {
    let scene = default_scene();
    let mut world = World::new(scene.clone()).expect("world");
    world.start_robot(RobotAction::PlaceInKit {
        item: item(&scene, "bolt_1"),
    });
    world.start_human(HumanAction::WalkTo { position: 1 });
    let mut hashes = Vec::with_capacity(steps);
    for i in 0..steps {
        if i == 600 {
            world.start_human(HumanAction::Take {
                item: item(&scene, "bolt_2"),
            });
        }
        world.step();
        hashes.push(world.state_hash());
    }
    hashes
}

#[test]
fn same_scene_and_script_give_identical_hashes_every_step() {
    let a = scripted_run(1500);
    let b = scripted_run(1500);
    let first_difference = a.iter().zip(&b).position(|(x, y)| x != y);
    assert_eq!(
        first_difference, None,
        "runs diverged at step {first_difference:?}"
    );
    // And the state really evolves (a constant hash would pass trivially).
    assert_ne!(a[10], a[1400]);
}
