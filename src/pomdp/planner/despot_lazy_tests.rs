//! The lazy default policy's mechanism, read off DESPOT's tree (hence a unit test).

use super::bounds::{BlindDefault, DefaultPolicy, MdpUpper, QmdpDefault};
use super::despot::{Despot, DespotConfig};
use super::mdp::MdpValue;
use crate::pomdp::belief::WeightedParticles;
use crate::pomdp::model::Pomdp;
use crate::pomdp::problems::tiger_n::TigerDoors;
use crate::rng::SimRng;
use std::sync::Arc;

fn planned<L: DefaultPolicy<TigerDoors>>(
    lower: L,
    v: &Arc<MdpValue<crate::pomdp::problems::tiger_n::DoorAction>>,
) -> Despot<TigerDoors, L, MdpUpper<crate::pomdp::problems::tiger_n::DoorAction>> {
    let cfg = DespotConfig {
        scenarios: 100,
        ..DespotConfig::with_trials(5)
    };
    let mut d =
        Despot::with_bounds(TigerDoors::new(3), cfg, lower, MdpUpper::new(v.clone())).unwrap();
    // Leaning to door 0: QMDP opens a safe door, the best blind policy listens forever.
    let mut doors = vec![0u8; 90];
    doors.extend([1u8; 5]);
    doors.extend([2u8; 5]);
    d.plan(
        &WeightedParticles::uniform(doors),
        &mut SimRng::seed_from_u64(7),
    )
    .unwrap();
    d
}

/// A lazy QMDP default gives new nodes the blind bound and simulates QMDP only for the root
/// and the nodes trials entered, where its value is the one an eager DESPOT computes. A
/// lazy policy that never refines (or refines everything) fails it.
#[test]
fn lazy_default_refines_only_the_nodes_trials_reach() {
    let t = TigerDoors::new(3);
    let v = Arc::new(
        MdpValue::solve(&t, 1, 1e-9, 10_000, &mut SimRng::seed_from_u64(1))
            .with_blind(1e-9, 10_000),
    );
    let lazy = planned(QmdpDefault::lazy(v.clone()), &v);
    let eager = planned(QmdpDefault::new(v.clone()), &v);
    let blind = planned(BlindDefault::new(v.clone()), &v);
    let root = &lazy.tree.v[0];
    assert!(root.refined);
    assert_eq!(root.l0, eager.tree.v[0].l0);
    assert!(
        root.l0 > blind.tree.v[0].l0 + 1.0,
        "{} vs {}",
        root.l0,
        blind.tree.v[0].l0
    );
    let refined = lazy.tree.v.iter().filter(|n| n.refined).count();
    assert!(
        refined >= 2 && refined < lazy.tree.v.len(),
        "{refined} of {}",
        lazy.tree.v.len()
    );
    let k = lazy.seeds.len() as f64;
    let mut legal = Vec::new();
    for (node, states) in lazy.tree.v.iter().zip(&lazy.tree.states) {
        legal.clear();
        t.legal_actions(&states[0], &mut legal);
        let left = lazy.depth_limit - node.depth;
        let (b, _) = BlindDefault::new(v.clone())
            .closed_form(&t, states, &legal, left)
            .unwrap();
        let w = crate::math::powi(t.discount(), node.depth as i32) / k;
        let blind_l0 = b * w * states.len() as f64;
        if node.refined {
            assert!(node.l0 >= blind_l0 - 1e-12);
        } else {
            assert!(
                (node.l0 - blind_l0).abs() < 1e-12,
                "{} vs {blind_l0}",
                node.l0
            );
        }
    }
}
