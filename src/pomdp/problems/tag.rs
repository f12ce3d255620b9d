//! Tag (Pineau, Gordon & Thrun 2003): a robot chases an opponent on a 29-cell map, a
//! corridor of 2 × 10 cells (`y` 0–1, `x` 0–9) with a 3 × 3 room above columns 5–7
//! (`y` 2–4). Each move costs 1; `Tag` pays 10 and ends the episode when the two share a
//! cell, and costs 10 otherwise. Both start uniformly at random; the robot knows where it
//! is, not where the opponent is, and sees the opponent only when they share a cell.
//! Before the robot moves the opponent moves away from it: with 0.4 along `x` (away, or
//! 0.2 each way when level), 0.4 along `y` likewise, stays with 0.2; a move into a wall
//! stays. γ = 0.95. Published: POMCP −7.14, AR-DESPOT −6.26 (with the DESPOT paper).
//!
//! Written only against the public [`Pomdp`] trait. The robot's start is observed: build the
//! agent's first belief with [`Tag::belief_given_start`] (the bench passes it to
//! [`crate::pomdp::Simulator::initial_belief`]). Rewards: components `"move"` and `"tag"`.

use crate::pomdp::belief::WeightedParticles;
use crate::pomdp::model::{Pomdp, Step};
use crate::pomdp::planner::mdp::{EnumerableStates, Transition};
use crate::pomdp::reward::Reward;
use crate::rng::SimRng;

/// Up to five `(cell, probability)` moves of the opponent, the first `n` used.
type OpponentMoves = ([(u8, f64); 5], usize);

/// Number of cells.
pub const TAG_CELLS: u8 = 29;

/// Robot and opponent cells (`0..29`, see [`Tag::cell_xy`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TagState {
    pub robot: u8,
    pub opponent: u8,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TagAction {
    North,
    South,
    East,
    West,
    Tag,
}

/// The robot's cell and whether the opponent is in it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TagObservation {
    pub robot: u8,
    pub seen: bool,
}

/// The Tag problem (no parameters: the standard instance).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tag;

const MOVES: [(TagAction, i8, i8); 4] = [
    (TagAction::North, 0, 1),
    (TagAction::South, 0, -1),
    (TagAction::East, 1, 0),
    (TagAction::West, -1, 0),
];

impl Tag {
    /// `(x, y)` of a cell: cells 0–19 are the corridor row by row, 20–28 the room.
    pub fn cell_xy(c: u8) -> (i8, i8) {
        if c < 20 {
            ((c % 10) as i8, (c / 10) as i8)
        } else {
            let r = c - 20;
            (5 + (r % 3) as i8, 2 + (r / 3) as i8)
        }
    }

    /// The cell at `(x, y)`, if on the map.
    pub fn cell_at(x: i8, y: i8) -> Option<u8> {
        match (x, y) {
            (0..=9, 0..=1) => Some(y as u8 * 10 + x as u8),
            (5..=7, 2..=4) => Some(20 + (y as u8 - 2) * 3 + (x as u8 - 5)),
            _ => None,
        }
    }

    /// Cell reached from `c` by moving `(dx, dy)` (the same cell into a wall).
    fn moved(c: u8, dx: i8, dy: i8) -> u8 {
        let (x, y) = Self::cell_xy(c);
        Self::cell_at(x + dx, y + dy).unwrap_or(c)
    }

    /// The opponent's next cells and their probabilities (merged, in a fixed order).
    pub fn opponent_moves(robot: u8, opp: u8) -> Vec<(u8, f64)> {
        let (moves, n) = Self::opponent_moves_fixed(robot, opp);
        moves[..n].to_vec()
    }

    /// [`Tag::opponent_moves`] without allocating, from a table built once (planners call
    /// it in their inner loop): the first `n` entries of the array.
    fn opponent_moves_fixed(robot: u8, opp: u8) -> OpponentMoves {
        static TABLE: std::sync::OnceLock<Vec<OpponentMoves>> = std::sync::OnceLock::new();
        let table = TABLE.get_or_init(|| {
            (0..TAG_CELLS)
                .flat_map(|r| (0..TAG_CELLS).map(move |o| Self::compute_opponent_moves(r, o)))
                .collect()
        });
        match table.get(robot as usize * TAG_CELLS as usize + opp as usize) {
            Some(m) => *m,
            None => Self::compute_opponent_moves(robot, opp),
        }
    }

    fn compute_opponent_moves(robot: u8, opp: u8) -> OpponentMoves {
        let (rx, ry) = Self::cell_xy(robot);
        let (ox, oy) = Self::cell_xy(opp);
        let split = |o: i8, r: i8| -> [f64; 2] {
            // [towards +, towards −]
            match o.cmp(&r) {
                std::cmp::Ordering::Greater => [0.4, 0.0],
                std::cmp::Ordering::Less => [0.0, 0.4],
                std::cmp::Ordering::Equal => [0.2, 0.2],
            }
        };
        let [east, west] = split(ox, rx);
        let [north, south] = split(oy, ry);
        let mut out = [(opp, 0.2), (0, 0.0), (0, 0.0), (0, 0.0), (0, 0.0)];
        let mut n = 1;
        for (p, dx, dy) in [(north, 0, 1), (south, 0, -1), (east, 1, 0), (west, -1, 0)] {
            if p > 0.0 {
                let c = Self::moved(opp, dx, dy);
                match out[..n].iter_mut().find(|(d, _)| *d == c) {
                    Some(e) => e.1 += p,
                    None => {
                        out[n] = (c, p);
                        n += 1;
                    }
                }
            }
        }
        (out, n)
    }

    fn robot_after(robot: u8, a: TagAction) -> u8 {
        MOVES
            .iter()
            .find(|(m, _, _)| *m == a)
            .map_or(robot, |(_, dx, dy)| Self::moved(robot, *dx, *dy))
    }

    fn reward(s: &TagState, a: TagAction) -> (Reward, bool) {
        match a {
            TagAction::Tag if s.robot == s.opponent => (Reward::zero(2).with(1, 10.0), true),
            TagAction::Tag => (Reward::zero(2).with(1, -10.0), false),
            _ => (Reward::scalar(-1.0).with(1, 0.0), false),
        }
    }

    /// The agent's first belief given the true start: the robot's cell known, the opponent
    /// uniform over the 29 cells (`n` particles, stratified: cell `i % 29`).
    pub fn belief_given_start(start: &TagState, n: usize) -> WeightedParticles<TagState> {
        WeightedParticles::uniform(
            (0..n.max(1))
                .map(|i| TagState {
                    robot: start.robot,
                    opponent: (i % TAG_CELLS as usize) as u8,
                })
                .collect(),
        )
    }
}

impl Pomdp for Tag {
    type State = TagState;
    type Action = TagAction;
    type Observation = TagObservation;

    fn initial_state(&self, rng: &mut SimRng) -> TagState {
        TagState {
            robot: rng.below(TAG_CELLS as usize) as u8,
            opponent: rng.below(TAG_CELLS as usize) as u8,
        }
    }

    fn step(
        &self,
        s: &TagState,
        a: &TagAction,
        rng: &mut SimRng,
    ) -> Step<TagState, TagObservation> {
        let (reward, terminal) = Self::reward(s, *a);
        let (moves, n) = Self::opponent_moves_fixed(s.robot, s.opponent);
        let mut probs = [0.0; 5];
        for (p, m) in probs.iter_mut().zip(&moves[..n]) {
            *p = m.1;
        }
        let opponent = moves[rng.weighted_index(&probs[..n]).unwrap_or(0)].0;
        let robot = Self::robot_after(s.robot, *a);
        Step {
            next_state: TagState { robot, opponent },
            observation: TagObservation {
                robot,
                seen: robot == opponent,
            },
            reward,
            terminal,
        }
    }

    fn legal_actions(&self, _s: &TagState, out: &mut Vec<TagAction>) {
        out.extend([
            TagAction::North,
            TagAction::South,
            TagAction::East,
            TagAction::West,
            TagAction::Tag,
        ]);
    }

    fn discount(&self) -> f64 {
        0.95
    }

    fn reward_range(&self) -> (f64, f64) {
        (-10.0, 10.0)
    }

    fn reward_component_names(&self) -> &[&'static str] {
        &["move", "tag"]
    }

    fn observation_likelihood(
        &self,
        _s: &TagState,
        _a: &TagAction,
        next: &TagState,
        o: &TagObservation,
    ) -> Option<f64> {
        let ok = o.robot == next.robot && o.seen == (next.robot == next.opponent);
        Some(if ok { 1.0 } else { 0.0 })
    }
}

impl EnumerableStates for Tag {
    fn states(&self) -> Vec<TagState> {
        (0..TAG_CELLS)
            .flat_map(|robot| (0..TAG_CELLS).map(move |opponent| TagState { robot, opponent }))
            .collect()
    }

    fn state_index(&self, s: &TagState) -> Option<usize> {
        (s.robot < TAG_CELLS && s.opponent < TAG_CELLS)
            .then(|| s.robot as usize * TAG_CELLS as usize + s.opponent as usize)
    }

    fn transitions(&self, s: &TagState, a: &TagAction) -> Option<Vec<Transition>> {
        let (reward, terminal) = Self::reward(s, *a);
        let robot = Self::robot_after(s.robot, *a);
        Some(
            Self::opponent_moves(s.robot, s.opponent)
                .into_iter()
                .map(|(opponent, p)| Transition {
                    next: self.state_index(&TagState { robot, opponent }).unwrap_or(0),
                    probability: p,
                    reward: reward.total(),
                    terminal,
                })
                .collect(),
        )
    }
}

impl crate::pomdp::planner::point_based::EnumerableObservations for Tag {
    fn observations(&self) -> Vec<TagObservation> {
        (0..TAG_CELLS)
            .flat_map(|robot| [false, true].map(|seen| TagObservation { robot, seen }))
            .collect()
    }
}
