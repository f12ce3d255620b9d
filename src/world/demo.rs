//! A fixed scripted routine for the default scene: the robot and the human each work through
//! a list of macro actions, starting the next one as soon as the last is done. Used by the
//! physics benchmark and the scripted demo video; it needs no planner.

use crate::scene::Scene;

use super::actions::{HumanAction, RobotAction};
use super::world::World;

/// Drives both agents through their lists; restarts nothing when a list runs out.
#[derive(Clone, Debug)]
pub struct DemoDriver {
    robot: Vec<RobotAction>,
    human: Vec<HumanAction>,
    next_robot: usize,
    next_human: usize,
}

impl DemoDriver {
    /// The routine for the default scene, built from item ids (absent ids are skipped, so any
    /// scene gets a routine of what it has).
    pub fn for_scene(scene: &Scene) -> Self {
        let item = |id: &str| scene.item_index(id);
        let robot = [
            item("hex_key_1").map(|item| RobotAction::PlaceInKit { item }),
            item("screwdriver_1").map(|item| RobotAction::Offer { item }),
            item("wrench_1").map(|item| RobotAction::PlaceInKit { item }),
            item("bolt_1").map(|item| RobotAction::PlaceInKit { item }),
            Some(RobotAction::GestureRequest),
        ]
        .into_iter()
        .flatten()
        .collect();
        let shared = scene
            .file
            .human
            .work_positions
            .iter()
            .position(|w| w.id == "shared")
            .unwrap_or(0);
        let bench = scene
            .file
            .human
            .work_positions
            .iter()
            .position(|w| w.id == "bench")
            .unwrap_or(0);
        let human = [
            item("tape_1").map(|item| HumanAction::Take { item }),
            Some(HumanAction::PlaceInKit),
            Some(HumanAction::WalkTo { position: shared }),
            Some(HumanAction::TakeFromRobot),
            Some(HumanAction::WalkTo { position: bench }),
            Some(HumanAction::PlaceInKit),
            Some(HumanAction::WalkTo { position: shared }),
            item("bolt_2").map(|item| HumanAction::Take { item }),
            Some(HumanAction::WalkTo { position: bench }),
            Some(HumanAction::PlaceInKit),
        ]
        .into_iter()
        .flatten()
        .collect();
        Self {
            robot,
            human,
            next_robot: 0,
            next_human: 0,
        }
    }

    /// Starts the next action of each agent that is idle. Call before every step.
    pub fn drive(&mut self, world: &mut World) {
        let robot_idle = world.robot_status().is_none_or(|(_, s)| s.is_done());
        if robot_idle && self.next_robot < self.robot.len() {
            world.start_robot(self.robot[self.next_robot].clone());
            self.next_robot += 1;
        }
        let human_idle = world.human_status().is_none_or(|(_, s)| s.is_done());
        if human_idle && self.next_human < self.human.len() {
            world.start_human(self.human[self.next_human].clone());
            self.next_human += 1;
        }
    }

    /// Whether both lists are used up and both agents idle.
    pub fn finished(&self, world: &World) -> bool {
        self.next_robot >= self.robot.len()
            && self.next_human >= self.human.len()
            && world.robot_status().is_none_or(|(_, s)| s.is_done())
            && world.human_status().is_none_or(|(_, s)| s.is_done())
    }
}
