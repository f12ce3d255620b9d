//! What the POMDP observes, computed from the physics state (never from bookkeeping):
//! items in each area, kit contents (K_i), accessible items (C_i), the human's position (L_h)
//! and gaze (G_h).

use glam::{Vec2, Vec3};
use serde::Serialize;

use crate::scene::{Agent, Owner, Role};

use super::world::{Holder, World};

/// Height above an area's surface within which a resting item counts as lying in it, metres.
const IN_AREA_HEIGHT: f32 = 0.12;

/// A snapshot of everything observable, in a fixed order (areas and items by scene index).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorldObservation {
    pub time: f64,
    /// For each area, the items lying in it, ascending.
    pub area_items: Vec<Vec<usize>>,
    /// For each item, who holds it.
    pub held: Vec<Option<Holder>>,
    /// L_h: the human's floor position.
    pub human_position: [f32; 2],
    /// G_h: the human's unit gaze direction.
    pub human_gaze: [f32; 3],
    /// The human's eye position (the gaze ray's origin).
    pub human_eyes: [f32; 3],
}

fn owner_of(agent: Agent) -> Owner {
    match agent {
        Agent::Robot => Owner::Robot,
        Agent::Human => Owner::Human,
    }
}

impl World {
    /// Items lying in an area (not held), ascending by index.
    pub fn items_in_area(&self, area: usize) -> Vec<usize> {
        let Some(zone) = self.zones.get(area) else {
            return Vec::new();
        };
        (0..self.items.len())
            .filter(|&i| {
                self.items[i].held.is_none()
                    && zone.contains(self.item_pose(i).translation, IN_AREA_HEIGHT)
            })
            .collect()
    }

    /// The items in an agent's kit area.
    pub fn kit_contents(&self, agent: Agent) -> Vec<usize> {
        self.scene
            .area_of(owner_of(agent), Role::Kit)
            .map(|a| self.items_in_area(a))
            .unwrap_or_default()
    }

    /// C_i: items in the agent's resource area or in the shared area, ascending.
    pub fn accessible_items(&self, agent: Agent) -> Vec<usize> {
        let own = owner_of(agent);
        let mut out: Vec<usize> = self
            .scene
            .file
            .areas
            .iter()
            .enumerate()
            .filter(|(_, a)| {
                a.role == Role::Resource && (a.owner == own || a.owner == Owner::Shared)
            })
            .flat_map(|(i, _)| self.items_in_area(i))
            .collect();
        out.sort_unstable();
        out
    }

    /// K_i still unmet: for each kind the agent's kit needs, how many more it needs (kinds in
    /// the kit's order; zero counts left out).
    pub fn unmet_need(&self, agent: Agent) -> Vec<(String, u32)> {
        let Some(kit) = self.scene.file.kits.iter().find(|k| k.agent == agent) else {
            return Vec::new();
        };
        let contents = self.kit_contents(agent);
        kit.needs
            .iter()
            .filter_map(|need| {
                let have = contents
                    .iter()
                    .filter(|&&i| self.scene.file.items[i].kind == need.kind)
                    .count() as u32;
                (have < need.count).then(|| (need.kind.clone(), need.count - have))
            })
            .collect()
    }

    /// Whether the agent's kit is complete.
    pub fn kit_complete(&self, agent: Agent) -> bool {
        self.unmet_need(agent).is_empty()
    }

    /// L_h.
    pub fn human_position(&self) -> Vec2 {
        self.human.pose.position
    }

    /// G_h, the unit gaze direction.
    pub fn human_gaze(&self) -> Vec3 {
        self.human.gaze()
    }

    /// The item a holder has, if any.
    pub fn held_by(&self, holder: Holder) -> Option<usize> {
        self.items
            .iter()
            .position(|i| i.held.map(|h| h.0) == Some(holder))
    }

    /// Everything observable now.
    pub fn observe(&self) -> WorldObservation {
        WorldObservation {
            time: self.time(),
            area_items: (0..self.zones.len())
                .map(|a| self.items_in_area(a))
                .collect(),
            held: self.items.iter().map(|i| i.held.map(|h| h.0)).collect(),
            human_position: self.human_position().to_array(),
            human_gaze: self.human_gaze().to_array(),
            human_eyes: self.human.eyes().to_array(),
        }
    }
}
