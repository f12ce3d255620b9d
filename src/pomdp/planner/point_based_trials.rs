//! Beliefs for the point-based bound ([`super::point_based`]) from upper-bound-guided trials,
//! as in HSVI (Smith & Simmons 2004, "Heuristic Search Value Iteration for POMDPs", UAI;
//! 2005, "Point-Based POMDP Algorithms: Improved Analysis and Implementation", UAI).
//!
//! Random walks reach beliefs that no good policy visits: on RockSample(7,8) they put the
//! bound at 16.7 at the start, far under the optimum's 21.4, because a policy that checks a
//! rock and then goes to sample it is a long, narrow path random actions seldom follow. A
//! trial instead follows the action that is best by an *upper* bound and the observation
//! whose belief has the largest probability-weighted gap between the bounds, down to a depth
//! where the gap no longer matters (`ε·γ^−t`); on the way back it backs up both bounds at
//! every belief it met. The upper bound starts at the underlying MDP's values (full
//! information) and is lowered by those backups, so actions that only looked good because
//! the MDP knows everything lose their lead, and sensing actions get explored.
//!
//! The upper bound is the sawtooth interpolation of HSVI2 over the backed-up points, with the
//! MDP values as the corners. A point only tightens the bound at a belief whose support
//! holds the point's support, so points are indexed by their first state.
//!
//! Hazards: the cost per trial grows with the number of vectors (each backup is
//! `actions × observations × vectors × support`), so the vectors are pruned every few trials
//! to those that are best at some belief met; the trials are a budget of counts, so the
//! result is a function of the seed and the problem only.

use crate::pomdp::planner::point_based::{
    AlphaVectors, Belief, ObservationModel, dot, normalised, summed_by_state,
};

/// Trials between two prunings of the vectors to those best at some belief met.
const PRUNE_EVERY: usize = 10;

/// The sawtooth upper bound: the MDP's values at the corners, lowered at backed-up beliefs.
pub(super) struct Sawtooth {
    corner: Vec<f64>,
    points: Vec<(Belief, f64)>,
    /// Per state index, the points whose support starts there.
    by_first: Vec<Vec<u32>>,
}

impl Sawtooth {
    pub(super) fn new(corner: Vec<f64>) -> Self {
        let by_first = vec![Vec::new(); corner.len()];
        Self {
            corner,
            points: Vec::new(),
            by_first,
        }
    }

    /// `min(corner(b), min_i corner(b) + ratio_i·(v_i − corner(b_i)))` with
    /// `ratio_i = min_s b(s)/b_i(s)` over `b_i`'s support (0 where `b` misses a state of it).
    pub(super) fn value(&self, b: &Belief) -> f64 {
        let c = dot(b, &self.corner);
        let mut best = c;
        for &(s, _) in b {
            for &k in &self.by_first[s as usize] {
                let (point, excess) = &self.points[k as usize];
                let r = ratio(b, point);
                if r > 0.0 {
                    best = best.min(c + r * excess);
                }
            }
        }
        best
    }

    /// Adds the point `(b, v)` if it lowers the bound at `b`.
    pub(super) fn add(&mut self, b: Belief, v: f64) {
        if b.is_empty() || v >= self.value(&b) - 1e-9 {
            return;
        }
        let excess = v - dot(&b, &self.corner);
        self.by_first[b[0].0 as usize].push(self.points.len() as u32);
        self.points.push((b, excess));
    }

    pub(super) fn len(&self) -> usize {
        self.points.len()
    }
}

/// `min_s b(s)/p(s)` over `p`'s support; both sorted by state, 0 if `b` misses a state of `p`.
fn ratio(b: &Belief, p: &Belief) -> f64 {
    let mut r = f64::INFINITY;
    let mut j = 0;
    for &(s, w) in p {
        while j < b.len() && b[j].0 < s {
            j += 1;
        }
        match b.get(j) {
            Some(&(t, x)) if t == s => r = r.min(x / w),
            _ => return 0.0,
        }
    }
    if r.is_finite() { r } else { 0.0 }
}

/// One observation's branch after an action: its probability and the updated belief.
struct Branch {
    p: f64,
    belief: Belief,
}

/// The expected reward of `a` at `b` and its branches (terminal mass has no branch), `None`
/// if `a` is not legal in every state of `b`.
fn branches(model: &ObservationModel, b: &Belief, a: usize) -> Option<(f64, Vec<Branch>)> {
    let mut reward = 0.0;
    let mut tau: Vec<(u32, u32, f64)> = Vec::new();
    for &(s, w) in b {
        let (r, outs) = model.slot(s as usize, a)?;
        reward += w * r;
        tau.extend(
            outs.iter()
                .filter(|o| !o.terminal)
                .map(|o| (o.obs, o.next, w * o.p)),
        );
    }
    tau.sort_unstable_by_key(|t| (t.0, t.1));
    let mut out = Vec::new();
    for group in tau.chunk_by(|x, y| x.0 == y.0) {
        let merged = summed_by_state(group.iter().map(|&(_, s, w)| (s, w)));
        let p: f64 = merged.iter().map(|x| x.1).sum();
        if let Some(belief) = normalised(merged) {
            out.push(Branch { p, belief });
        }
    }
    Some((reward, out))
}

/// The action best by the upper bound at `b`, its value `R + γ Σ p·U(b')`, and its branches;
/// `None` if no action is legal in every state of `b` (first of equals).
fn best_by_upper(
    model: &ObservationModel,
    upper: &Sawtooth,
    b: &Belief,
    gamma: f64,
) -> Option<(f64, Vec<Branch>)> {
    let mut best: Option<(f64, Vec<Branch>)> = None;
    for a in 0..model.n_actions {
        let Some((reward, next)) = branches(model, b, a) else {
            continue;
        };
        let q = reward
            + gamma
                * next
                    .iter()
                    .map(|x| x.p * upper.value(&x.belief))
                    .sum::<f64>();
        if best.as_ref().is_none_or(|(v, _)| q > *v) {
            best = Some((q, next));
        }
    }
    best
}

/// Budgets of the guided trials (counts, so the result is a function of the seed).
#[derive(Clone, Copy, Debug)]
pub(super) struct TrialBudget {
    pub(super) trials: usize,
    pub(super) depth: usize,
    /// The gap `ε` a trial aims for at the start belief (`ε·γ^−t` at depth `t`).
    pub(super) gap: f64,
}

/// Runs the trials from `b0`, improving `set` (the lower bound) as it goes, and returns the
/// beliefs they met (for the Perseus rounds that follow), the upper bound's value at `b0`
/// and its number of points.
pub(super) fn guided_beliefs<A: Clone + Eq + std::fmt::Debug>(
    set: &mut AlphaVectors<A>,
    model: &ObservationModel,
    b0: &Belief,
    corner: Vec<f64>,
    budget: TrialBudget,
    (gamma, worst): (f64, f64),
) -> (Vec<Belief>, f64, usize) {
    let mut upper = Sawtooth::new(corner);
    set.start_index();
    let mut met: Vec<Belief> = vec![b0.clone()];
    for t in 0..budget.trials {
        let path = trial(set, model, &upper, b0, budget, gamma);
        for b in path.iter().rev() {
            set.improve_at(model, b, gamma, worst);
            if let Some((q, _)) = best_by_upper(model, &upper, b, gamma) {
                upper.add(b.clone(), q);
            }
        }
        met.extend(path);
        if (t + 1) % PRUNE_EVERY == 0 {
            set.keep_best_at(&met);
        }
        let gap = upper.value(b0) - set.best_local(b0).0;
        if gap <= budget.gap {
            break;
        }
    }
    set.keep_best_at(&met);
    (met, upper.value(b0), upper.len())
}

/// One trial: the beliefs from `b0` down the upper bound's best actions and the branches of
/// largest weighted excess gap, until no branch's gap exceeds `ε·γ^−t` or the depth is spent.
fn trial<A: Clone + Eq + std::fmt::Debug>(
    set: &AlphaVectors<A>,
    model: &ObservationModel,
    upper: &Sawtooth,
    b0: &Belief,
    budget: TrialBudget,
    gamma: f64,
) -> Vec<Belief> {
    let mut path = Vec::new();
    let mut b = b0.clone();
    let mut threshold = budget.gap;
    for _ in 0..budget.depth {
        let Some((_, mut next)) = best_by_upper(model, upper, &b, gamma) else {
            break;
        };
        path.push(b);
        threshold /= gamma;
        let mut pick: Option<(usize, f64)> = None;
        for (i, x) in next.iter().enumerate() {
            let excess = upper.value(&x.belief) - set.best_local(&x.belief).0 - threshold;
            let score = x.p * excess;
            if score > 0.0 && pick.is_none_or(|(_, s)| score > s) {
                pick = Some((i, score));
            }
        }
        match pick {
            Some((i, _)) => b = next.swap_remove(i).belief,
            None => return path,
        }
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sawtooth_interpolates_between_a_point_and_the_corners() {
        let mut u = Sawtooth::new(vec![10.0, 10.0]);
        let mid: Belief = vec![(0, 0.5), (1, 0.5)];
        u.add(mid.clone(), 4.0);
        assert_eq!(u.value(&mid), 4.0);
        // A quarter of the way to a corner keeps half of the point's lowering (ratio 0.5).
        assert!((u.value(&vec![(0, 0.75), (1, 0.25)]) - 7.0).abs() < 1e-12);
        // A corner is the MDP's value: the point's support is not inside it.
        assert_eq!(u.value(&vec![(0, 1.0)]), 10.0);
        // A point that would not lower the bound is not kept.
        u.add(mid.clone(), 5.0);
        assert_eq!(u.len(), 1);
    }

    #[test]
    fn ratio_is_zero_where_the_belief_misses_a_state_of_the_point() {
        let p: Belief = vec![(1, 0.5), (3, 0.5)];
        assert_eq!(ratio(&vec![(1, 0.5), (2, 0.5)], &p), 0.0);
        assert!((ratio(&vec![(1, 0.2), (2, 0.4), (3, 0.4)], &p) - 0.4).abs() < 1e-12);
    }
}
