//! The short summary `virtuesim validate` prints for a valid scene.

use std::fmt::Write;

use super::format::{Agent, Owner, Role};
use super::model::Scene;

/// What a researcher wants to confirm at a glance: counts, kit needs, who can reach what.
pub fn summary(scene: &Scene) -> String {
    let f = &scene.file;
    let mut s = String::new();
    let _ = writeln!(s, "scene \"{}\" (format v{}) — valid", f.name, f.version);
    let _ = writeln!(
        s,
        "  {} tables, {} areas, {} kinds, {} items, {} cameras; physics {} Hz, decisions every {} s, at most {} s",
        f.tables.len(),
        f.areas.len(),
        f.kinds.len(),
        f.items.len(),
        f.cameras.len(),
        f.timing.physics_hz,
        f.timing.decision_period_s,
        f.timing.max_episode_s
    );
    let _ = writeln!(
        s,
        "  robot: {} moving joints, tool link `{}`",
        scene.arm.tree.dof(),
        f.robot.tool_link
    );
    for kit in &f.kits {
        let needs: Vec<String> = kit
            .needs
            .iter()
            .map(|n| format!("{}×{}", n.count, n.kind))
            .collect();
        let _ = writeln!(
            s,
            "  {:?} kit (area {}): needs {}",
            kit.agent,
            kit.area,
            needs.join(", ")
        );
    }
    for agent in [Agent::Robot, Agent::Human] {
        let own = match agent {
            Agent::Robot => Owner::Robot,
            Agent::Human => Owner::Human,
        };
        let accessible: Vec<String> = f
            .items
            .iter()
            .filter(|it| {
                scene.area(&it.area).is_some_and(|a| {
                    a.role == Role::Resource && (a.owner == own || a.owner == Owner::Shared)
                })
            })
            .map(|it| it.id.clone())
            .collect();
        let _ = writeln!(
            s,
            "  {:?} can access {} items: {}",
            agent,
            accessible.len(),
            accessible.join(", ")
        );
        if let Some(kit) = f.kits.iter().find(|k| k.agent == agent) {
            let short: Vec<String> = kit
                .needs
                .iter()
                .filter_map(|n| {
                    let have = f
                        .items
                        .iter()
                        .filter(|it| it.kind == n.kind && accessible.contains(&it.id))
                        .count() as u32;
                    (have < n.count).then(|| format!("{} {} short", n.count - have, n.kind))
                })
                .collect();
            if short.is_empty() {
                let _ = writeln!(s, "    and can complete its kit alone");
            } else {
                let _ = writeln!(
                    s,
                    "    and cannot complete its kit alone: {}",
                    short.join(", ")
                );
            }
        }
    }
    s
}
