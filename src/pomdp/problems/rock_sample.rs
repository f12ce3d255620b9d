//! RockSample(n, k) (Smith & Simmons 2004).
//!
//! An n×n grid, k rocks at known positions, each good with probability 0.5 independently.
//! The rover starts at `start`; sampling a good rock pays 10 (and the rock turns bad),
//! sampling a bad one costs 10; moving east off the grid pays 10 and ends the episode.
//! `Check(i)` reports rock i's quality correctly with probability `0.5·(1 + 2^(−d/20))`,
//! `d` the Euclidean distance to it. γ = 0.95.
//!
//! Legal actions depend on the (observable) position only: moves off the north, south and
//! west edges are not offered (and are no-ops with 0 reward if taken anyway), `Sample` is
//! offered on rock squares only (taken elsewhere it is a 0-reward no-op).
//!
//! Rewards have two components: `"sample"` and `"exit"`.

use crate::pomdp::belief::WeightedParticles;
use crate::pomdp::model::{Pomdp, Step};
use crate::pomdp::planner::rollout::RolloutPolicy;
use crate::pomdp::reward::Reward;
use crate::rng::SimRng;
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct RockState {
    pub x: u8,
    pub y: u8,
    /// Bit i set: rock i is good.
    pub good: u16,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum RockAction {
    North,
    South,
    East,
    West,
    Sample,
    Check(u8),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum RockObservation {
    Nothing,
    Good,
    Bad,
}

/// A RockSample instance.
#[derive(Clone, Debug, PartialEq)]
pub struct RockSample {
    pub size: u8,
    pub rocks: Vec<(u8, u8)>,
    pub start: (u8, u8),
    pub half_efficiency_distance: f64,
    pub discount: f64,
    /// `rock_at[y * size + x]`: index of the rock on that square, or -1.
    rock_at: Vec<i8>,
    /// `check_accuracy` per `((y * size + x) * rocks + rock)`, valid while
    /// `half_efficiency_distance` is still `accuracy_half` (the field is public).
    accuracy: Vec<f64>,
    accuracy_half: f64,
}

impl RockSample {
    /// A custom instance. Hazard: rocks past the 16th, rocks off the grid and duplicates
    /// (after the first on a square) are silently dropped; `size` is clamped to 1..=32.
    pub fn new(size: u8, rocks: &[(u8, u8)], start: (u8, u8)) -> Self {
        let size = size.clamp(1, 32);
        let mut rock_at = vec![-1i8; size as usize * size as usize];
        let mut kept = Vec::new();
        for &(x, y) in rocks {
            if x < size && y < size && kept.len() < 16 {
                let cell = &mut rock_at[y as usize * size as usize + x as usize];
                if *cell < 0 {
                    *cell = kept.len() as i8;
                    kept.push((x, y));
                }
            }
        }
        let start = (start.0.min(size - 1), start.1.min(size - 1));
        let mut rs = Self {
            size,
            rocks: kept,
            start,
            half_efficiency_distance: 20.0,
            discount: 0.95,
            rock_at,
            accuracy: Vec::new(),
            accuracy_half: f64::NAN,
        };
        let mut table = Vec::with_capacity(size as usize * size as usize * rs.rocks.len());
        for y in 0..size {
            for x in 0..size {
                for r in 0..rs.rocks.len() {
                    table.push(rs.compute_accuracy(x, y, r));
                }
            }
        }
        rs.accuracy = table;
        rs.accuracy_half = rs.half_efficiency_distance;
        rs
    }

    /// The standard RockSample(7,8).
    pub fn rs_7_8() -> Self {
        Self::new(
            7,
            &[
                (2, 0),
                (0, 1),
                (3, 1),
                (6, 3),
                (2, 4),
                (3, 4),
                (5, 5),
                (1, 6),
            ],
            (0, 3),
        )
    }

    /// A small RockSample(4,4) for fast tests.
    pub fn rs_4_4() -> Self {
        Self::new(4, &[(3, 1), (2, 1), (1, 3), (1, 0)], (0, 1))
    }

    /// Index of the rock at `(x, y)`, if any.
    #[inline]
    pub fn rock_at(&self, x: u8, y: u8) -> Option<usize> {
        if x >= self.size || y >= self.size {
            return None;
        }
        let r = self.rock_at[y as usize * self.size as usize + x as usize];
        (r >= 0).then_some(r as usize)
    }

    /// Probability that `Check(rock)` from `(x, y)` reports the truth.
    #[inline]
    pub fn check_accuracy(&self, x: u8, y: u8, rock: usize) -> f64 {
        let k = self.rocks.len();
        if self.half_efficiency_distance == self.accuracy_half
            && x < self.size
            && y < self.size
            && rock < k
            && let Some(a) = self
                .accuracy
                .get((y as usize * self.size as usize + x as usize) * k + rock)
        {
            return *a;
        }
        self.compute_accuracy(x, y, rock)
    }

    fn compute_accuracy(&self, x: u8, y: u8, rock: usize) -> f64 {
        let Some(&(rx, ry)) = self.rocks.get(rock) else {
            return 0.5;
        };
        let d = ((x as f64 - rx as f64).powi(2) + (y as f64 - ry as f64).powi(2)).sqrt();
        0.5 * (1.0 + crate::math::exp2(-d / self.half_efficiency_distance))
    }

    /// Discounted return of walking east to the exit right away from `start`.
    pub fn exit_immediately_return(&self) -> f64 {
        10.0 * crate::math::powi(self.discount, (self.size - self.start.0) as i32 - 1)
    }
}

impl Pomdp for RockSample {
    type State = RockState;
    type Action = RockAction;
    type Observation = RockObservation;

    fn initial_state(&self, rng: &mut SimRng) -> RockState {
        let mut good = 0u16;
        for i in 0..self.rocks.len() {
            if rng.chance(0.5) {
                good |= 1 << i;
            }
        }
        RockState {
            x: self.start.0,
            y: self.start.1,
            good,
        }
    }

    #[inline]
    fn step(
        &self,
        s: &RockState,
        a: &RockAction,
        rng: &mut SimRng,
    ) -> Step<RockState, RockObservation> {
        let mut n = *s;
        let mut r = Reward::zero(2);
        let mut terminal = false;
        let mut o = RockObservation::Nothing;
        match a {
            RockAction::North => n.y = (n.y + 1).min(self.size - 1),
            RockAction::South => n.y = n.y.saturating_sub(1),
            RockAction::West => n.x = n.x.saturating_sub(1),
            RockAction::East => {
                if n.x + 1 >= self.size {
                    r = r.with(1, 10.0);
                    terminal = true;
                } else {
                    n.x += 1;
                }
            }
            RockAction::Sample => {
                if let Some(i) = self.rock_at(s.x, s.y) {
                    if s.good & (1 << i) != 0 {
                        r = r.with(0, 10.0);
                        n.good &= !(1 << i);
                    } else {
                        r = r.with(0, -10.0);
                    }
                }
            }
            RockAction::Check(i) => {
                let i = *i as usize;
                if i < self.rocks.len() {
                    let truth = s.good & (1 << i) != 0;
                    let correct = rng.chance(self.check_accuracy(s.x, s.y, i));
                    o = if truth == correct {
                        RockObservation::Good
                    } else {
                        RockObservation::Bad
                    };
                }
            }
        }
        Step {
            next_state: n,
            observation: o,
            reward: r,
            terminal,
        }
    }

    fn legal_actions(&self, s: &RockState, out: &mut Vec<RockAction>) {
        if s.y + 1 < self.size {
            out.push(RockAction::North);
        }
        if s.y > 0 {
            out.push(RockAction::South);
        }
        out.push(RockAction::East);
        if s.x > 0 {
            out.push(RockAction::West);
        }
        if self.rock_at(s.x, s.y).is_some() {
            out.push(RockAction::Sample);
        }
        out.extend((0..self.rocks.len() as u8).map(RockAction::Check));
    }

    fn discount(&self) -> f64 {
        self.discount
    }

    fn reward_range(&self) -> (f64, f64) {
        (-10.0, 10.0)
    }

    fn reward_component_names(&self) -> &[&'static str] {
        &["sample", "exit"]
    }

    fn observation_likelihood(
        &self,
        s: &RockState,
        a: &RockAction,
        next: &RockState,
        o: &RockObservation,
    ) -> Option<f64> {
        Some(match a {
            RockAction::Check(i) if (*i as usize) < self.rocks.len() => {
                let i = *i as usize;
                let p = self.check_accuracy(s.x, s.y, i);
                let truth = next.good & (1 << i) != 0;
                match o {
                    RockObservation::Good => {
                        if truth {
                            p
                        } else {
                            1.0 - p
                        }
                    }
                    RockObservation::Bad => {
                        if truth {
                            1.0 - p
                        } else {
                            p
                        }
                    }
                    RockObservation::Nothing => 0.0,
                }
            }
            _ => f64::from(u8::from(*o == RockObservation::Nothing)),
        })
    }
}

/// Rollout heuristics for RockSample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RockRolloutMode {
    /// Walk east to the exit (a lower bound on the value; no hidden information used).
    Exit,
    /// A history-based policy in the spirit of Silver & Veness's preferred actions, using
    /// only what the rollout itself observed: check the nearest unchecked rock (if it is
    /// within `check_radius`), sample rocks whose checks came out good more often than bad,
    /// then walk east. Unbiased leaf values (ignores the hidden rock qualities).
    Observed,
    /// Sample good rocks of the rollout's sampled state on the way (nearest first), then
    /// exit. Uses the hidden rock qualities of the sampled particle, so leaf values are
    /// those of an agent that knows them (optimistic, QMDP-like).
    GreedyKnown,
}

/// The RockSample rollout policy (pass to `Pomcp::with_rollout` / `Pftdpw::with_rollout`).
///
/// In `Observed` mode it keeps a belief `P(rock i good)` per rock: seeded from the search's
/// root belief ([`RolloutPolicy::begin_search`]; 0.5 each without one), updated by Bayes'
/// rule on every check it observes (in POMCP the tree's steps too: it follows the tree) and
/// set to 0 when a rock is sampled. It samples a rock it stands on if `P(good) > 0.5`, else
/// checks the nearest rock within `check_radius` whose status is uncertain (`P(good)` in
/// `(uncertain_low, uncertain_high)`, at most `max_checks` times per rock), else walks to the
/// nearest rock believed good, else exits east. Tree priors ([`RolloutPolicy::prior`]):
/// with `prior_visits > 0`, the action this policy would take starts with `prior_visits`
/// visits at `preferred_value` (Silver & Veness's "preferred actions").
#[derive(Clone, Debug)]
pub struct RockSampleRollout {
    pub problem: RockSample,
    pub mode: RockRolloutMode,
    /// `Observed` mode: rocks farther than this are not checked.
    pub check_radius: f64,
    /// `Observed` mode: a rock is worth checking while `P(good)` is strictly inside this band.
    pub uncertain_low: f64,
    pub uncertain_high: f64,
    /// `Observed` mode: checks of one rock per simulation.
    pub max_checks: u8,
    /// Tree priors for the preferred action (0: off).
    pub prior_visits: u32,
    pub preferred_value: f64,
    root_p: Vec<f64>,
    p: Vec<f64>,
    checks: Vec<u8>,
    pos: (u8, u8),
}

impl RockSampleRollout {
    pub fn new(problem: RockSample, mode: RockRolloutMode) -> Self {
        let k = problem.rocks.len();
        Self {
            problem,
            mode,
            check_radius: 3.0,
            uncertain_low: 0.1,
            uncertain_high: 0.9,
            max_checks: 2,
            prior_visits: 0,
            preferred_value: 0.0,
            root_p: vec![0.5; k],
            p: vec![0.5; k],
            checks: vec![0; k],
            pos: (0, 0),
        }
    }

    fn towards(s: &RockState, rx: u8, ry: u8) -> RockAction {
        if rx > s.x {
            RockAction::East
        } else if rx < s.x {
            RockAction::West
        } else if ry > s.y {
            RockAction::North
        } else {
            RockAction::South
        }
    }

    /// The rollout's current `P(rock i good)`.
    pub fn rock_beliefs(&self) -> &[f64] {
        &self.p
    }

    fn observed_action(&self, s: &RockState) -> RockAction {
        if let Some(i) = self.problem.rock_at(s.x, s.y)
            && self.p[i] > 0.5
        {
            return RockAction::Sample;
        }
        let mut target: Option<(u32, u8, u8)> = None;
        let mut check: Option<(f64, usize)> = None;
        for (i, &(rx, ry)) in self.problem.rocks.iter().enumerate() {
            let p = self.p[i];
            if p > self.uncertain_low && p < self.uncertain_high && self.checks[i] < self.max_checks
            {
                let d =
                    ((rx as f64 - s.x as f64).powi(2) + (ry as f64 - s.y as f64).powi(2)).sqrt();
                if d <= self.check_radius && check.is_none_or(|c| d < c.0) {
                    check = Some((d, i));
                }
            }
            if p > 0.5 {
                let d = (rx as i32 - s.x as i32).unsigned_abs()
                    + (ry as i32 - s.y as i32).unsigned_abs();
                if target.is_none_or(|t| d < t.0) {
                    target = Some((d, rx, ry));
                }
            }
        }
        if let Some((_, i)) = check {
            return RockAction::Check(i as u8);
        }
        target.map_or(RockAction::East, |(_, rx, ry)| Self::towards(s, rx, ry))
    }
}

impl RolloutPolicy<RockState, RockAction, RockObservation> for RockSampleRollout {
    fn begin_search(&mut self, belief: &WeightedParticles<RockState>) {
        let k = self.problem.rocks.len();
        let mut sums = vec![0.0; k];
        let mut total = 0.0;
        for (s, w) in belief.iter() {
            if !(w > 0.0) {
                continue;
            }
            total += w;
            for (i, sum) in sums.iter_mut().enumerate() {
                if s.good & (1 << i) != 0 {
                    *sum += w;
                }
            }
        }
        self.root_p = if total > 0.0 {
            sums.iter().map(|x| x / total).collect()
        } else {
            vec![0.5; k]
        };
    }

    fn follows_tree(&self) -> bool {
        self.mode == RockRolloutMode::Observed
    }

    fn prior(&mut self, s: &RockState, a: &RockAction) -> Option<(u32, f64)> {
        if self.prior_visits == 0 || self.mode != RockRolloutMode::Observed {
            return None;
        }
        self.pos = (s.x, s.y);
        (self.observed_action(s) == *a).then_some((self.prior_visits, self.preferred_value))
    }

    fn start(&mut self, s: &RockState) {
        self.p.clone_from(&self.root_p);
        self.checks.iter_mut().for_each(|c| *c = 0);
        self.pos = (s.x, s.y);
    }

    fn rollout_action(
        &mut self,
        s: &RockState,
        _legal: &[RockAction],
        _rng: &mut SimRng,
    ) -> RockAction {
        self.pos = (s.x, s.y);
        match self.mode {
            RockRolloutMode::Exit => RockAction::East,
            RockRolloutMode::GreedyKnown => {
                if let Some(i) = self.problem.rock_at(s.x, s.y)
                    && s.good & (1 << i) != 0
                {
                    return RockAction::Sample;
                }
                let mut best: Option<(u32, u8, u8)> = None;
                for (i, &(rx, ry)) in self.problem.rocks.iter().enumerate() {
                    if s.good & (1 << i) != 0 {
                        let d = (rx as i32 - s.x as i32).unsigned_abs()
                            + (ry as i32 - s.y as i32).unsigned_abs();
                        if best.is_none_or(|b| d < b.0) {
                            best = Some((d, rx, ry));
                        }
                    }
                }
                best.map_or(RockAction::East, |(_, rx, ry)| Self::towards(s, rx, ry))
            }
            RockRolloutMode::Observed => self.observed_action(s),
        }
    }

    fn observe(&mut self, a: &RockAction, o: &RockObservation) {
        let size = self.problem.size;
        let (x, y) = self.pos;
        match a {
            RockAction::North => self.pos.1 = (y + 1).min(size - 1),
            RockAction::South => self.pos.1 = y.saturating_sub(1),
            RockAction::West => self.pos.0 = x.saturating_sub(1),
            RockAction::East => self.pos.0 = (x + 1).min(size - 1),
            RockAction::Sample => {
                if let Some(i) = self.problem.rock_at(x, y) {
                    self.p[i] = 0.0;
                }
            }
            RockAction::Check(i) => {
                let i = *i as usize;
                if i < self.p.len() {
                    let acc = self.problem.check_accuracy(x, y, i);
                    let p = self.p[i];
                    let (lg, lb) = match o {
                        RockObservation::Good => (acc, 1.0 - acc),
                        RockObservation::Bad => (1.0 - acc, acc),
                        RockObservation::Nothing => (1.0, 1.0),
                    };
                    let z = p * lg + (1.0 - p) * lb;
                    if z > 0.0 {
                        self.p[i] = p * lg / z;
                    }
                    self.checks[i] = self.checks[i].saturating_add(1);
                }
            }
        }
    }
}

/// States are `(x, y, rock qualities)`; transitions are sampled (they are deterministic, so
/// one sample per pair is exact).
impl crate::pomdp::planner::mdp::EnumerableStates for RockSample {
    fn states(&self) -> Vec<RockState> {
        let k = self.rocks.len();
        let mut out = Vec::with_capacity((self.size as usize * self.size as usize) << k);
        for y in 0..self.size {
            for x in 0..self.size {
                for good in 0..(1u32 << k) {
                    out.push(RockState {
                        x,
                        y,
                        good: good as u16,
                    });
                }
            }
        }
        out
    }

    fn state_index(&self, s: &RockState) -> Option<usize> {
        let k = self.rocks.len();
        (s.x < self.size && s.y < self.size && (s.good as usize) < (1 << k))
            .then(|| ((s.y as usize * self.size as usize + s.x as usize) << k) + s.good as usize)
    }
}

impl crate::pomdp::planner::point_based::EnumerableObservations for RockSample {
    fn observations(&self) -> Vec<RockObservation> {
        vec![
            RockObservation::Nothing,
            RockObservation::Good,
            RockObservation::Bad,
        ]
    }
}
