//! The task's fixed facts, derived once from a validated scene: kinds, items, areas, the
//! robot's kit needs and the human model's parameters. Everything is indexed by position in
//! the scene's lists, so the task model never looks ids up while planning.

use crate::scene::{Agent, HumanModelSpec, Owner, Role, Scene};

use super::timing::{Deciseconds, deciseconds};

/// Index of a kind in the scene's `kinds`.
pub type KindId = u8;
/// Index of an item in the scene's `items`.
pub type ItemId = u8;
/// Index of an area in the scene's `areas`.
pub type AreaId = u8;

/// The largest number of kinds and items the task model takes (bit sets of 32).
pub const MAX_KINDS: usize = 16;
pub const MAX_ITEMS: usize = 32;

/// Why a scene cannot become a task model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TaskError {
    #[error(
        "the task model takes at most {MAX_KINDS} kinds and {MAX_ITEMS} items (the scene has {0} and {1})"
    )]
    TooLarge(usize, usize),
    #[error("the scene lacks a {0:?} {1:?} area")]
    MissingArea(Owner, Role),
}

/// The task's fixed facts.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskSpec {
    pub kind_names: Vec<String>,
    pub kind_plurals: Vec<String>,
    /// Kind of each item.
    pub item_kind: Vec<KindId>,
    /// Area each item starts in.
    pub item_start: Vec<AreaId>,
    pub robot_resources: AreaId,
    pub robot_kit: AreaId,
    pub shared: AreaId,
    pub human_resources: AreaId,
    pub human_kit: AreaId,
    /// K_r: how many of each kind the robot's kit needs (known to the robot).
    pub robot_needs: Vec<u8>,
    /// The human's true kit needs K_h (the ground truth the world simulates; the robot's
    /// belief starts from `need_prior` instead).
    pub human_needs: Vec<u8>,
    /// Largest count the belief considers for each kind of the human's needs.
    pub need_max: Vec<u8>,
    pub human_model: HumanModelSpec,
    /// Per area id, which of the five task areas it is (0 robot kit, 1 human kit, 2 robot
    /// resources, 3 human resources, 4 shared; 5 none).
    /// Derived from the five ids above by [`TaskSpec::from_scene`]; keeps counting branch-free.
    pub area_slot: [u8; 256],
    /// Length of an episode, tenths of a second (the scene's `max_episode_s`).
    pub max_elapsed: Deciseconds,
    /// What is said, per speech act (the scene's dialogue file).
    pub dialogue: crate::scene::Dialogue,
}

fn area(scene: &Scene, owner: Owner, role: Role) -> Result<AreaId, TaskError> {
    scene
        .area_of(owner, role)
        .map(|a| a as AreaId)
        .ok_or(TaskError::MissingArea(owner, role))
}

impl TaskSpec {
    pub fn from_scene(scene: &Scene) -> Result<Self, TaskError> {
        let f = &scene.file;
        if f.kinds.len() > MAX_KINDS || f.items.len() > MAX_ITEMS {
            return Err(TaskError::TooLarge(f.kinds.len(), f.items.len()));
        }
        let kind = |id: &str| scene.kind_index(id).unwrap_or(0) as KindId;
        let needs = |agent: Agent| {
            let mut v = vec![0u8; f.kinds.len()];
            if let Some(kit) = f.kits.iter().find(|k| k.agent == agent) {
                for n in &kit.needs {
                    let k = kind(&n.kind) as usize;
                    v[k] = v[k].saturating_add(n.count.min(255) as u8);
                }
            }
            v
        };
        let item_kind: Vec<KindId> = f.items.iter().map(|i| kind(&i.kind)).collect();
        let need_max = (0..f.kinds.len())
            .map(|k| {
                item_kind
                    .iter()
                    .filter(|&&x| x as usize == k)
                    .count()
                    .min(2) as u8
            })
            .collect();
        let (rr, rk, sh, hr, hk) = (
            area(scene, Owner::Robot, Role::Resource)?,
            area(scene, Owner::Robot, Role::Kit)?,
            area(scene, Owner::Shared, Role::Resource)?,
            area(scene, Owner::Human, Role::Resource)?,
            area(scene, Owner::Human, Role::Kit)?,
        );
        let mut area_slot = [5u8; 256];
        for (slot, a) in [rk, hk, rr, hr, sh].into_iter().enumerate() {
            area_slot[a as usize] = slot as u8;
        }
        Ok(Self {
            kind_names: f.kinds.iter().map(|k| k.name.clone()).collect(),
            kind_plurals: f
                .kinds
                .iter()
                .map(|k| {
                    if k.plural.is_empty() {
                        format!("{}s", k.name)
                    } else {
                        k.plural.clone()
                    }
                })
                .collect(),
            item_kind,
            item_start: f
                .items
                .iter()
                .map(|i| scene.area_index(&i.area).unwrap_or(0) as AreaId)
                .collect(),
            robot_resources: rr,
            robot_kit: rk,
            shared: sh,
            human_resources: hr,
            human_kit: hk,
            area_slot,
            robot_needs: needs(Agent::Robot),
            human_needs: needs(Agent::Human),
            need_max,
            human_model: f.human_model.clone(),
            max_elapsed: deciseconds(f.timing.max_episode_s as f64),
            dialogue: scene.dialogue.clone(),
        })
    }

    pub fn kinds(&self) -> usize {
        self.kind_names.len()
    }
    pub fn items(&self) -> usize {
        self.item_kind.len()
    }
}
