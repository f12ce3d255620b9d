//! The robot's belief over the human's latent kit needs K_h, updated once per human move.
//!
//! Everything else in the task state is observed (items, the human's place and gaze, the
//! conversation), so the belief is over K_h alone: a weighted set of distinct hypotheses,
//! every one the prior allows when there are few enough, otherwise a merged sample of the
//! prior. Each time the human ends a move, each hypothesis is weighted by
//! * stage two of the paper's inference, the behaviour: how likely the human model, with these
//!   needs, makes a move with the visible consequence that was seen
//!   ([`move_likelihood`]); and
//! * stage one, the proxemic and gaze cue P(need | L_h, G_h): whether the hypothesis leaves
//!   the human with an unmet need it cannot reach, tempered to its square root because the
//!   cue, read from the geometry at one instant, is weak and correlated from one move to the
//!   next (a square root, unlike `powf`, is exactly rounded everywhere, so logs replay
//!   across libm versions).
//!
//! Why not the generic particle filter with one model step per decision: in the physics world
//! one robot action (a hand-over takes about 17 s) spans several human moves, so a one-step
//! prediction explains almost nothing of what was seen, and whichever particle happened to
//! match best took all the weight (the belief lost every other hypothesis and could not
//! recover). Updating per move, with hypotheses kept distinct and likelihoods averaged over
//! several draws of the human model, keeps the belief calibrated.

use std::collections::BTreeMap;

use crate::pomdp::WeightedParticles;
use crate::rng::SimRng;

use super::model::TaskModel;
use super::move_evidence::{move_likelihood, observed_signature};
use super::observation::NEED_LEVELS;
use super::spec::{KindId, TaskSpec};
use super::state::{KindCounts, Loc, TaskState};

/// Draws of the human model per hypothesis and move.
pub const MOVE_SAMPLES: usize = 16;

/// Hypotheses relative to the heaviest below which a hypothesis is dropped.
const PRUNE_BELOW: f64 = 1e-9;

/// A belief over K_h.
#[derive(Clone, Debug, PartialEq)]
pub struct NeedBelief {
    hypotheses: Vec<KindCounts>,
    weights: Vec<f64>,
}

fn prior_probability(model: &TaskModel, needs: &[u8]) -> f64 {
    let p = model.spec.human_model.prior_need_probability as f64;
    needs
        .iter()
        .zip(&model.spec.need_max)
        .map(|(&n, &m)| match (n, m) {
            (0, 0) => 1.0,
            (0, _) => 1.0 - p,
            (n, m) if n <= m => p / m as f64,
            _ => 0.0,
        })
        .product()
}

impl NeedBelief {
    /// The prior: every K_h it allows, weighted by its probability, if there are at most
    /// `max_hypotheses`; otherwise `max_hypotheses` draws from it, merged.
    pub fn from_prior(model: &TaskModel, max_hypotheses: usize, rng: &mut SimRng) -> Self {
        let max_hypotheses = max_hypotheses.max(1);
        let count = model
            .spec
            .need_max
            .iter()
            .try_fold(1usize, |acc, &m| acc.checked_mul(m as usize + 1));
        let mut merged: BTreeMap<Vec<u8>, f64> = BTreeMap::new();
        match count {
            Some(n) if n <= max_hypotheses => {
                let mut needs = vec![0u8; model.spec.need_max.len()];
                for _ in 0..n {
                    let p = prior_probability(model, &needs);
                    if p > 0.0 {
                        merged.insert(needs.clone(), p);
                    }
                    // Next combination, odometer style.
                    for (v, &m) in needs.iter_mut().zip(&model.spec.need_max) {
                        if *v < m {
                            *v += 1;
                            break;
                        }
                        *v = 0;
                    }
                }
            }
            _ => {
                for _ in 0..max_hypotheses {
                    *merged
                        .entry(model.sample_prior(rng).human_needs.to_vec())
                        .or_insert(0.0) += 1.0;
                }
            }
        }
        let (hypotheses, weights) = merged
            .into_iter()
            .map(|(h, w)| (h.iter().copied().collect::<KindCounts>(), w))
            .unzip();
        let mut b = Self {
            hypotheses,
            weights,
        };
        b.normalise();
        b
    }

    fn normalise(&mut self) {
        let total: f64 = self.weights.iter().sum();
        if total > 0.0 && total.is_finite() {
            for w in &mut self.weights {
                *w /= total;
            }
        }
    }

    /// Distinct hypotheses held.
    pub fn len(&self) -> usize {
        self.hypotheses.len()
    }

    pub fn is_empty(&self) -> bool {
        self.hypotheses.is_empty()
    }

    /// Effective number of hypotheses (1 / Σ w²).
    pub fn ess(&self) -> f64 {
        let s: f64 = self.weights.iter().map(|w| w * w).sum();
        if s > 0.0 { 1.0 / s } else { 0.0 }
    }

    /// P(pred(K_h)).
    pub fn probability(&self, mut pred: impl FnMut(&[u8]) -> bool) -> f64 {
        self.hypotheses
            .iter()
            .zip(&self.weights)
            .filter(|(h, _)| pred(h))
            .map(|(_, w)| w)
            .sum()
    }

    /// Updates on one ended human move: `before` is what the robot knew when the human chose
    /// it, `after` what it sees now, `need_cue` the quantised P(need | L_h, G_h) now.
    ///
    /// Hazard: a move the world could not carry out (the item was taken away meanwhile) must
    /// not be passed in; its consequence is not the human model's choice.
    pub fn observe_move(
        &mut self,
        spec: &TaskSpec,
        before: &TaskState,
        after: &TaskState,
        need_cue: u8,
        rng: &mut SimRng,
    ) {
        let seen = observed_signature(spec, before, after);
        let c = (need_cue as f64 / NEED_LEVELS as f64).clamp(0.05, 0.95);
        let mut probe = after.clone();
        for (h, w) in self.hypotheses.iter().zip(self.weights.iter_mut()) {
            if *w == 0.0 {
                continue;
            }
            let behaviour = move_likelihood(spec, before, &seen, h, MOVE_SAMPLES, rng);
            probe.human_needs = *h;
            let needy = probe.human_unmet(spec) > 0 || probe.loc.contains(&Loc::HumanHand);
            let cue = if needy { c } else { 1.0 - c };
            *w *= behaviour * cue.sqrt();
        }
        self.normalise();
        self.prune();
    }

    fn prune(&mut self) {
        let max = self.weights.iter().copied().fold(0.0, f64::max);
        if max <= 0.0 {
            return;
        }
        let keep: Vec<bool> = self
            .weights
            .iter()
            .map(|&w| w >= max * PRUNE_BELOW)
            .collect();
        let mut k = keep.iter();
        self.hypotheses.retain(|_| *k.next().unwrap_or(&true));
        let mut k = keep.iter();
        self.weights.retain(|_| *k.next().unwrap_or(&true));
        self.normalise();
    }

    /// The belief as planner particles: the observed state with each hypothesis's K_h.
    pub fn particles(&self, observed: &TaskState) -> WeightedParticles<TaskState> {
        let states = self
            .hypotheses
            .iter()
            .map(|h| TaskState {
                human_needs: *h,
                ..observed.clone()
            })
            .collect();
        WeightedParticles::new(states, self.weights.clone())
            .unwrap_or_else(|_| WeightedParticles::uniform(vec![observed.clone()]))
    }

    /// P(the human still misses kind k) for every kind, given the human's kit in `observed`.
    pub fn p_missing(&self, spec: &TaskSpec, observed: &TaskState) -> Vec<f64> {
        (0..spec.kinds() as KindId)
            .map(|k| {
                let have = observed.count_in(spec, spec.human_kit, k);
                self.probability(|h| h.get(k as usize).is_some_and(|&n| n > have))
            })
            .collect()
    }
}
