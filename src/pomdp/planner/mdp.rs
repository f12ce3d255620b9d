//! The underlying MDP of a POMDP whose states can be listed: value iteration, and the
//! values it gives (QMDP-style leaf estimates, DESPOT upper bounds, a QMDP default policy).
//!
//! A problem opts in with [`EnumerableStates`]: it lists its states and maps a state to its
//! index. Transition probabilities are optional:
//! * with [`EnumerableStates::transitions`] (exact model) value iteration is exact;
//! * without it, [`MdpValue::solve`] estimates each `(s, a)`'s successors and mean reward
//!   from `samples_per_pair` calls to [`Pomdp::step`]. Trade-off: no modelling work, but a
//!   stochastic transition is only approximated (its error shrinks as `1/√samples`), the
//!   cost is `states × actions × samples` steps up front, and memory is one successor list
//!   per pair. For deterministic transitions (most grid problems) one sample is exact.
//!
//! What the values are good for, and their hazards:
//! * `V_MDP(s)` is the value of a fully informed agent: averaged over a belief it is an upper
//!   bound on the POMDP value (valid for DESPOT's upper bound).
//! * As a leaf estimate (POMCP's [`MdpLeaf`]) it is optimistic: leaves look as if the
//!   hidden state were known, so information gathering below the tree's depth is
//!   undervalued. Inside the tree the search still plans over beliefs, so the bias shrinks as
//!   the tree deepens; it beats random rollouts wherever those are far from any sensible
//!   policy (e.g. random door openings in Tiger).
//! * `Q_MDP(s, a)` averaged over a belief ranks actions as QMDP does: a cheap, belief-aware
//!   default policy that never values information for its own sake.
//!
//! States the problem cannot index (`state_index` returns `None`) get the value 0.

use crate::pomdp::belief::WeightedParticles;
use crate::pomdp::model::Pomdp;
use crate::pomdp::planner::rollout::RolloutPolicy;
use crate::rng::SimRng;

/// One successor of `(s, a)` in an exact model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    /// Index of `s'` (see [`EnumerableStates::state_index`]).
    pub next: usize,
    pub probability: f64,
    /// Total reward of the transition.
    pub reward: f64,
    /// The episode ends with this transition.
    pub terminal: bool,
}

/// A problem whose states can be listed (the optional trait of the module docs).
///
/// Hazard: `states()` must list every state `step` can reach (from `initial_state` and from
/// every listed state); a missing one gets the value 0.
pub trait EnumerableStates: Pomdp {
    /// Every state, in a fixed order; index `i` of this list is state `i`.
    fn states(&self) -> Vec<Self::State>;

    /// The index of `state` in [`Self::states`], `None` if unknown.
    fn state_index(&self, state: &Self::State) -> Option<usize>;

    /// The exact successors of `(state, action)`, if the problem can give them. `None` (the
    /// default): [`MdpValue::solve`] samples [`Pomdp::step`] instead.
    fn transitions(&self, _state: &Self::State, _action: &Self::Action) -> Option<Vec<Transition>> {
        None
    }
}

/// Values of the underlying MDP, from value iteration.
#[derive(Clone, Debug)]
pub struct MdpValue<A> {
    /// `V(s)` per state index.
    values: Vec<f64>,
    /// Per state: its legal actions and their `Q(s, a)`.
    q: Vec<Vec<(A, f64)>>,
    /// Every state's actions, `Q_MDP` and blind values (the value of always taking that
    /// action; NaN until [`MdpValue::with_blind`] computes them) in flat rows, so the
    /// planners' inner loops read them without chasing one allocation per state.
    rows: FlatRows<A>,
    /// Sweeps value iteration ran.
    pub sweeps: usize,
    /// The model, kept for [`MdpValue::with_blind`].
    model: Option<Model>,
    gamma: f64,
}

/// Successor lists of one `(s, a)`: `(next, probability, reward, terminal)`.
type Model = Vec<Vec<Vec<Transition>>>;

impl<A: Clone + Eq> MdpValue<A> {
    /// Solves the MDP of `problem` to within `tolerance` (sup norm of a sweep's change,
    /// at most `max_sweeps` sweeps; γ = 1 relies on the cap).
    ///
    /// `samples_per_pair` is used only where the problem gives no exact transitions; the
    /// draws come from `rng`, so the result is a function of the seed.
    pub fn solve<P>(
        problem: &P,
        samples_per_pair: usize,
        tolerance: f64,
        max_sweeps: usize,
        rng: &mut SimRng,
    ) -> Self
    where
        P: EnumerableStates<Action = A>,
    {
        let states = problem.states();
        let (actions, model) = build_model(problem, &states, samples_per_pair.max(1), rng);
        let gamma = problem.discount();
        let mut values = vec![0.0; states.len()];
        let mut sweeps = 0;
        while sweeps < max_sweeps {
            sweeps += 1;
            let mut change: f64 = 0.0;
            for (s, pairs) in model.iter().enumerate() {
                let best = pairs
                    .iter()
                    .map(|ts| backup(ts, &values, gamma))
                    .fold(f64::NEG_INFINITY, f64::max);
                let best = if best.is_finite() { best } else { 0.0 };
                change = change.max((best - values[s]).abs());
                values[s] = best;
            }
            if change < tolerance {
                break;
            }
        }
        let q: Vec<Vec<(A, f64)>> = actions
            .into_iter()
            .zip(&model)
            .map(|(acts, pairs)| {
                acts.into_iter()
                    .zip(pairs)
                    .map(|(a, ts)| (a, backup(ts, &values, gamma)))
                    .collect()
            })
            .collect();
        let rows = FlatRows::new(&q, &[]);
        Self {
            values,
            q,
            rows,
            sweeps,
            model: Some(model),
            gamma,
        }
    }

    /// Adds the blind-policy values `V_a(s)` (always `a`, Hauskrecht 1997) for every action
    /// that is legal in every state it leads to, by policy evaluation on the model (same
    /// `tolerance` and `max_sweeps`). An action not legal in some state is not evaluated
    /// there (`None` from [`MdpValue::blind_at`]). Cost: one evaluation per action.
    pub fn with_blind(mut self, tolerance: f64, max_sweeps: usize) -> Self {
        let Some(model) = self.model.take() else {
            return self;
        };
        let n = model.len();
        let mut all: Vec<A> = Vec::new();
        for acts in &self.q {
            for (a, _) in acts {
                if !all.contains(a) {
                    all.push(a.clone());
                }
            }
        }
        let mut blind: Vec<Vec<f64>> = self.q.iter().map(|v| vec![f64::NAN; v.len()]).collect();
        for a in &all {
            // Position of `a` in each state's list, if legal there.
            let pos: Vec<Option<usize>> = self
                .q
                .iter()
                .map(|acts| acts.iter().position(|(b, _)| b == a))
                .collect();
            let mut v = vec![0.0; n];
            for _ in 0..max_sweeps {
                let mut change: f64 = 0.0;
                for (s, p) in pos.iter().enumerate() {
                    let Some(j) = *p else { continue };
                    let x: f64 = model[s][j]
                        .iter()
                        .map(|t| {
                            let f = if t.terminal {
                                0.0
                            } else if pos[t.next].is_none() {
                                f64::NAN
                            } else {
                                v[t.next]
                            };
                            t.probability * (t.reward + self.gamma * f)
                        })
                        .sum();
                    change = change.max((x - v[s]).abs());
                    v[s] = x;
                }
                if !(change >= tolerance) {
                    break;
                }
            }
            for ((p, row), x) in pos.iter().zip(&mut blind).zip(&v) {
                if let Some(j) = *p {
                    row[j] = *x;
                }
            }
        }
        self.rows = FlatRows::new(&self.q, &blind);
        self.model = Some(model);
        self
    }

    /// The blind value of always `a` from state `i`, if computed and finite.
    pub fn blind_at(&self, i: usize, a: &A) -> Option<f64> {
        self.blind_at_hint(i, usize::MAX, a)
    }

    /// [`Self::blind_at`], looking first at position `hint` of state `i`'s actions (the
    /// position of `a` in the list `legal_actions` gives there), then searching. The same
    /// answer, without the search in the usual case (DESPOT's hot loop).
    pub fn blind_at_hint(&self, i: usize, hint: usize, a: &A) -> Option<f64> {
        self.lookup(i, hint, a, RowValue::Blind)
    }

    /// The value of `a` in state `i`'s row (position `hint` first, then a search); `None`
    /// if `a` is not legal there or the value is NaN (not computed).
    fn lookup(&self, i: usize, hint: usize, a: &A, which: RowValue) -> Option<f64> {
        let (acts, q, blind) = self.rows.row(i);
        let j = match acts.get(hint) {
            Some(b) if b == a => hint,
            _ => acts.iter().position(|b| b == a)?,
        };
        let v = match which {
            RowValue::Q => q[j],
            RowValue::Blind => blind[j],
        };
        (!v.is_nan()).then_some(v)
    }

    /// Per action of `legal`, the sum over the states `idx` (in order) of `which` value;
    /// `missing` stands in where a state has no index or no such action. Also says whether
    /// every state had an index. A state whose actions are exactly `legal` (the usual case:
    /// one DESPOT node's states share them) is read as one row; the sums are the same either
    /// way. `idx` is an iterator (cloned once, to find the first state's row) so that callers
    /// need not collect a node's indices: this runs for every new DESPOT node, twice.
    pub(crate) fn action_sums<I>(
        &self,
        idx: I,
        legal: &[A],
        which: RowValue,
        missing: f64,
    ) -> (Vec<f64>, bool)
    where
        I: Iterator<Item = Option<usize>> + Clone,
    {
        // A fixed-size accumulator stays in registers; the order of the additions (state
        // by state) is the same as with the slice, so the sums are bit-identical.
        macro_rules! fixed {
            ($($n:literal)*) => {
                match legal.len() {
                    $($n => {
                        let mut acc = [0.0; $n];
                        let all = self.add_rows(idx, legal, which, missing, &mut acc);
                        (acc.to_vec(), all)
                    })*
                    _ => {
                        let mut acc = vec![0.0; legal.len()];
                        let all = self.add_rows(idx, legal, which, missing, &mut acc);
                        (acc, all)
                    }
                }
            };
        }
        fixed!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
    }

    /// [`Self::action_sums`] into `sums` (one slot per action of `legal`).
    #[inline(always)]
    fn add_rows<I>(
        &self,
        idx: I,
        legal: &[A],
        which: RowValue,
        missing: f64,
        sums: &mut [f64],
    ) -> bool
    where
        I: Iterator<Item = Option<usize>> + Clone,
    {
        let n = sums.len();
        let values = match which {
            RowValue::Q => &self.rows.q,
            RowValue::Blind => &self.rows.blind,
        };
        // Rows of this kind hold exactly `legal`, hence `n` values from their start.
        let fast = idx.clone().flatten().next().and_then(|i| {
            let kind = self.rows.kind(i)?;
            (self.rows.row(i).0 == legal).then_some(kind)
        });
        let mut all_indexed = true;
        for i in idx {
            match i {
                Some(i) if fast.is_some() && self.rows.kind(i) == fast => {
                    let a = self.rows.start[i];
                    for (sum, v) in sums.iter_mut().zip(&values[a..a + n]) {
                        *sum += v;
                    }
                }
                Some(i) => {
                    for (j, (a, sum)) in legal.iter().zip(sums.iter_mut()).enumerate() {
                        *sum += self.lookup(i, j, a, which).unwrap_or(missing);
                    }
                }
                None => {
                    all_indexed = false;
                    sums.iter_mut().for_each(|sum| *sum += missing);
                }
            }
        }
        all_indexed
    }

    /// State `i`'s legal actions and their `Q_MDP`, in `legal_actions` order.
    pub fn actions_at(&self, i: usize) -> &[(A, f64)] {
        self.q.get(i).map_or(&[], |v| v.as_slice())
    }

    /// The successors of state `i` under its `j`-th legal action (exact, or as sampled by
    /// [`MdpValue::solve`]); `None` if unknown.
    pub fn successors(&self, i: usize, j: usize) -> Option<&[Transition]> {
        Some(self.model.as_ref()?.get(i)?.get(j)?.as_slice())
    }

    /// `V_MDP` of state index `i` (0 for an unknown index).
    pub fn value_at(&self, i: usize) -> f64 {
        self.values.get(i).copied().unwrap_or(0.0)
    }

    /// `Q_MDP(s_i, a)`, `None` if `a` is not legal in state `i`.
    pub fn q_at(&self, i: usize, a: &A) -> Option<f64> {
        self.lookup(i, usize::MAX, a, RowValue::Q)
    }

    /// `V_MDP(s)`, 0 for a state the problem cannot index.
    pub fn value<P: EnumerableStates<Action = A>>(&self, problem: &P, s: &P::State) -> f64 {
        problem.state_index(s).map_or(0.0, |i| self.value_at(i))
    }

    /// The QMDP action: `argmax_a Σ_s b(s) Q_MDP(s, a)` over `legal` (first of equals), or
    /// `None` if `legal` is empty or the belief has no mass.
    pub fn qmdp_action<P: EnumerableStates<Action = A>>(
        &self,
        problem: &P,
        belief: &WeightedParticles<P::State>,
        legal: &[A],
    ) -> Option<A> {
        let mut best: Option<(f64, &A)> = None;
        for a in legal {
            let v = belief.expectation(|s| {
                problem
                    .state_index(s)
                    .and_then(|i| self.q_at(i, a))
                    .unwrap_or(f64::NEG_INFINITY)
            })?;
            if best.is_none_or(|(b, _)| v > b) {
                best = Some((v, a));
            }
        }
        best.map(|(_, a)| a.clone())
    }
}

/// Which value of a state's row [`MdpValue::action_sums`] reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RowValue {
    Q,
    Blind,
}

/// Per-state rows of actions, `Q` and blind values, stored flat.
#[derive(Clone, Debug)]
struct FlatRows<A> {
    /// Row `i` is `start[i]..start[i + 1]`.
    start: Vec<usize>,
    /// Rows with equal action lists share a kind (so a loop compares one number per state).
    kind: Vec<u32>,
    actions: Vec<A>,
    q: Vec<f64>,
    blind: Vec<f64>,
}

impl<A: Clone + PartialEq> FlatRows<A> {
    /// From the per-state lists; `blind` may be empty (all NaN).
    fn new(q: &[Vec<(A, f64)>], blind: &[Vec<f64>]) -> Self {
        let mut kinds: Vec<(usize, usize)> = Vec::new();
        let mut rows = Self {
            kind: Vec::with_capacity(q.len()),
            start: Vec::with_capacity(q.len() + 1),
            actions: Vec::new(),
            q: Vec::new(),
            blind: Vec::new(),
        };
        rows.start.push(0);
        for (i, acts) in q.iter().enumerate() {
            for (j, (a, v)) in acts.iter().enumerate() {
                rows.actions.push(a.clone());
                rows.q.push(*v);
                let b = blind.get(i).and_then(|r| r.get(j)).copied();
                rows.blind
                    .push(b.filter(|b| b.is_finite()).unwrap_or(f64::NAN));
            }
            let (a, b) = (rows.start[i], rows.actions.len());
            rows.start.push(b);
            let same = |&(c, d): &(usize, usize)| rows.actions[c..d] == rows.actions[a..b];
            let k = match kinds.iter().position(same) {
                Some(k) => k,
                None => {
                    kinds.push((a, b));
                    kinds.len() - 1
                }
            };
            rows.kind.push(k as u32);
        }
        rows
    }

    #[inline]
    fn kind(&self, i: usize) -> Option<u32> {
        self.kind.get(i).copied()
    }

    #[inline]
    fn row(&self, i: usize) -> (&[A], &[f64], &[f64]) {
        match (self.start.get(i), self.start.get(i + 1)) {
            (Some(&a), Some(&b)) => (&self.actions[a..b], &self.q[a..b], &self.blind[a..b]),
            _ => (&[], &[], &[]),
        }
    }
}

fn backup(ts: &[Transition], values: &[f64], gamma: f64) -> f64 {
    ts.iter()
        .map(|t| {
            let future = if t.terminal { 0.0 } else { values[t.next] };
            t.probability * (t.reward + gamma * future)
        })
        .sum()
}

/// The legal actions and successor lists of every state (exact or sampled).
fn build_model<P: EnumerableStates>(
    problem: &P,
    states: &[P::State],
    samples: usize,
    rng: &mut SimRng,
) -> (Vec<Vec<P::Action>>, Model) {
    let mut actions = Vec::with_capacity(states.len());
    let mut model = Vec::with_capacity(states.len());
    for s in states {
        let mut legal = Vec::new();
        problem.legal_actions(s, &mut legal);
        let pairs = legal
            .iter()
            .map(|a| {
                problem
                    .transitions(s, a)
                    .unwrap_or_else(|| sampled(problem, s, a, samples, rng))
            })
            .collect();
        actions.push(legal);
        model.push(pairs);
    }
    (actions, model)
}

/// Successors of `(s, a)` estimated from `n` steps: each draw counts `1/n`, merged by
/// (next, terminal) in first-seen order; rewards are averaged within a merged successor.
fn sampled<P: EnumerableStates>(
    problem: &P,
    s: &P::State,
    a: &P::Action,
    n: usize,
    rng: &mut SimRng,
) -> Vec<Transition> {
    let mut out: Vec<Transition> = Vec::new();
    let w = 1.0 / n as f64;
    for _ in 0..n {
        let st = problem.step(s, a, rng);
        let Some(next) = problem.state_index(&st.next_state) else {
            // Unknown successor: count its reward, value it 0.
            out.push(Transition {
                next: 0,
                probability: w,
                reward: st.reward.total(),
                terminal: true,
            });
            continue;
        };
        let r = st.reward.total();
        match out
            .iter_mut()
            .find(|t| t.next == next && t.terminal == st.terminal)
        {
            Some(t) => {
                t.reward = (t.reward * t.probability + r * w) / (t.probability + w);
                t.probability += w;
            }
            None => out.push(Transition {
                next,
                probability: w,
                reward: r,
                terminal: st.terminal,
            }),
        }
    }
    out
}

/// A rollout policy for POMCP / PFT-DPW whose leaves are valued by the MDP
/// (`V_MDP(s)` of the leaf's sampled state; see the module docs for its optimism), with
/// uniformly random actions if a rollout is ever simulated.
#[derive(Clone, Debug)]
pub struct MdpLeaf<P: EnumerableStates> {
    problem: P,
    values: std::sync::Arc<MdpValue<P::Action>>,
}

impl<P: EnumerableStates> MdpLeaf<P> {
    pub fn new(problem: P, values: std::sync::Arc<MdpValue<P::Action>>) -> Self {
        Self { problem, values }
    }
}

impl<P: EnumerableStates> RolloutPolicy<P::State, P::Action, P::Observation> for MdpLeaf<P> {
    fn leaf_value(&mut self, state: &P::State, _depth: usize, _max_depth: usize) -> Option<f64> {
        Some(self.values.value(&self.problem, state))
    }

    fn rollout_action(
        &mut self,
        _state: &P::State,
        legal: &[P::Action],
        rng: &mut SimRng,
    ) -> P::Action {
        legal[rng.below(legal.len())].clone()
    }
}

/// A rollout policy from any closure `(state, legal actions, rng) -> action`, e.g. a
/// heuristic a researcher already has. Hazard (as for every [`RolloutPolicy`]): the closure
/// sees the sampled full state; one that reads its hidden parts makes leaves optimistic.
pub struct FnRollout<F> {
    f: F,
}

impl<F> FnRollout<F> {
    pub fn new(f: F) -> Self {
        Self { f }
    }
}

impl<S, A: Clone, O, F> RolloutPolicy<S, A, O> for FnRollout<F>
where
    F: FnMut(&S, &[A], &mut SimRng) -> A,
{
    fn rollout_action(&mut self, state: &S, legal: &[A], rng: &mut SimRng) -> A {
        (self.f)(state, legal, rng)
    }
}
