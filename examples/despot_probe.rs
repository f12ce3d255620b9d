//! Prints DESPOT's root statistics on 3-door Tiger at the uniform belief (a debugging aid).
use std::sync::Arc;
use virtuesim::pomdp::problems::tiger_n::TigerDoors;
use virtuesim::pomdp::{
    BlindDefault, Despot, DespotConfig, MdpUpper, MdpValue, Policy, WeightedParticles,
};
use virtuesim::rng::SimRng;

fn main() {
    let t = TigerDoors::new(3);
    let v = Arc::new(
        MdpValue::solve(&t, 1, 1e-9, 10_000, &mut SimRng::seed_from_u64(1))
            .with_blind(1e-9, 10_000),
    );
    let b = WeightedParticles::uniform([0u8, 1, 2].iter().copied().cycle().take(300).collect());
    for (k, trials, lambda) in [
        (200, 300, 0.0),
        (500, 300, 0.0),
        (200, 3000, 0.0),
        (200, 300, 0.01),
    ] {
        let cfg = DespotConfig {
            scenarios: k,
            lambda,
            ..DespotConfig::with_trials(trials)
        };
        let mut p = Despot::with_bounds(
            t.clone(),
            cfg,
            BlindDefault::new(v.clone()),
            MdpUpper::new(v.clone()),
        )
        .unwrap();
        let d = p.decide(&b, &mut SimRng::seed_from_u64(5)).unwrap();
        let g = d.diagnostics.unwrap();
        println!(
            "K={k} trials={trials} λ={lambda}: {:?} nodes {} depth {}",
            d.action, g.tree_nodes, g.max_depth
        );
        for a in &g.actions {
            println!("  {:?} visits {} value {:.2}", a.action, a.visits, a.value);
        }
    }
}
