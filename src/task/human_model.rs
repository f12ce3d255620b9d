//! The human as part of the transition function T: a stochastic behaviour model.
//!
//! The human works on its kit; when it lacks an item it looks and moves towards where one
//! might be, asks the robot about it, believes what it is told and acts on it, and accepts
//! what is offered. [`human_move`] chooses its next move from the state; [`apply_move`]
//! applies it. The planner uses both inside its simulations, and the episode uses the very
//! same functions to drive the simulated human in the Rapier world.

use serde::{Deserialize, Serialize};

use crate::rng::SimRng;

use super::spec::{ItemId, KindId, TaskSpec};
use super::state::{GazeAt, Loc, Place, TaskState};

/// What the human does in one step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum HumanMove {
    /// Take the item (from its area or from the robot's gripper) and put it into its kit.
    Collect(ItemId),
    /// Put the item in its hand back into the shared area (it does not need it).
    Return(ItemId),
    /// Answer the robot's request: fetch one of its own parts and put it on the shared table.
    Pass(ItemId),
    /// Answer the robot's request with "no": it needs that kind itself (or has none).
    Decline(KindId),
    WalkTo(Place),
    /// Look somewhere (searching, or idle).
    Look(GazeAt),
    /// Ask the robot whether there is a <kind> for it (looking at the robot).
    Ask(KindId),
    /// Ask the robot to spare one of its <kind> (a kind only the robot has).
    Plead(KindId),
    /// Stop waiting for an answer that does not come.
    GiveUpAsking,
    /// Say it will manage without a kind it looked for and could not get (then go back).
    GiveUpSeeking(KindId),
    /// Nothing left to do.
    Idle,
}

impl HumanMove {
    /// Whether the move says something (it then takes turns with the robot's lines).
    pub fn speaks(&self) -> bool {
        matches!(
            self,
            HumanMove::Ask(_)
                | HumanMove::Plead(_)
                | HumanMove::Decline(_)
                | HumanMove::GiveUpSeeking(_)
        )
    }
}

fn bit(k: KindId) -> u32 {
    1u32 << k
}

/// The human's next move in `state`.
pub fn human_move(spec: &TaskSpec, s: &TaskState, rng: &mut SimRng) -> HumanMove {
    let p = &spec.human_model;
    let tally = s.tally(spec);
    let missing = |k: KindId| s.human_needs[k as usize].saturating_sub(tally.human_kit[k as usize]);
    // 0. A question left unanswered for two steps is given up on (treated as no answer).
    if s.question.is_some() && s.unanswered >= 2 {
        return HumanMove::GiveUpAsking;
    }
    // 0b. A request from the robot is answered at once: a part of a kind the human does not
    //     need goes to the shared table; otherwise it declines.
    if s.human.requested != 0 {
        let k = s.human.requested.trailing_zeros() as KindId;
        return match s.first_in(spec, spec.human_resources, k) {
            Some(i) if missing(k) == 0 => HumanMove::Pass(i),
            _ => HumanMove::Decline(k),
        };
    }
    // (This runs at every human move of every simulation: the tally says where a scan for an
    // item would find nothing, and the scan is skipped.)
    let holding_any = tally.held.iter().any(|&n| n > 0);
    // 1. An offered item it needs is taken (most of the time); one it does not need goes back.
    if let Some(i) = s.loc.iter().position(|l| holding_any && *l == Loc::Offered) {
        let k = spec.item_kind[i];
        if missing(k) > 0 && rng.chance(p.p_accept_offer as f64) {
            return if s.human.place == Place::Shared {
                HumanMove::Collect(i as ItemId)
            } else {
                HumanMove::WalkTo(Place::Shared)
            };
        }
    }
    if let Some(i) = s
        .loc
        .iter()
        .position(|l| holding_any && *l == Loc::HumanHand)
    {
        let k = spec.item_kind[i];
        return if missing(k) > 0 {
            HumanMove::Collect(i as ItemId)
        } else {
            HumanMove::Return(i as ItemId)
        };
    }
    let kinds = spec.kinds() as KindId;
    // 2. A needed item in its own resource area: collect it (at the bench).
    for k in 0..kinds {
        if missing(k) > 0 && tally.human_resources[k as usize] > 0 {
            if let Some(i) = s.first_in(spec, spec.human_resources, k) {
                return if s.human.place == Place::Bench {
                    HumanMove::Collect(i)
                } else {
                    HumanMove::WalkTo(Place::Bench)
                };
            }
        }
    }
    // 3. A needed item in the shared area: ask first whether it may have it; take it when
    //    told yes, or (sometimes) when the question goes unanswered; never when told none.
    for k in 0..kinds {
        if missing(k) == 0 || s.human.told_none & bit(k) != 0 || tally.shared[k as usize] == 0 {
            continue;
        }
        if let Some(i) = s.first_in(spec, spec.shared, k) {
            if s.human.place != Place::Shared {
                return HumanMove::WalkTo(Place::Shared);
            }
            // One put on the shared table while its plea for one is open answers the plea.
            // Regression (issue 16): the robot began putting a spare hex key down just before
            // the human's "could you spare a hex key?", the human waited for an answer, and
            // the robot then said "Sorry, I'd rather keep my hex keys" over the key it gave.
            let pleaded = s.human.plea && s.question == Some(k);
            let allowed = s.human.told_spare & bit(k) != 0 || pleaded;
            let asked = s.human.asked & bit(k) != 0;
            if allowed
                || (asked && s.question.is_none())
                || (asked && s.unanswered >= 1 && rng.chance(p.p_take_unanswered as f64))
            {
                return HumanMove::Collect(i);
            }
            // One question at a time. Regression (issue 16): "is there a screwdriver I could
            // use?" replaced an open "could you spare a hex key?", whose answer, the hex key,
            // then came after the human had said it would manage without.
            if !asked && s.question.is_none() {
                return HumanMove::Ask(k);
            }
            return HumanMove::Look(GazeAt::Robot);
        }
    }
    // 4. A needed kind it cannot get: go to the shared area, look at the robot's things, ask;
    //    after looking long enough, say it will manage without (rule 5 then takes it back).
    for k in 0..kinds {
        if missing(k) == 0 || (s.human.told_none | s.human.gave_up) & bit(k) != 0 {
            continue;
        }
        if s.human.place != Place::Shared {
            return HumanMove::WalkTo(Place::Shared);
        }
        if s.human.asked & bit(k) == 0 && s.question.is_none() && rng.chance(p.p_ask as f64) {
            return HumanMove::Ask(k);
        }
        // A kind it sees among the robot's parts: after a look at them, it asks for one.
        if s.human.asked & bit(k) == 0
            && s.question.is_none()
            && s.human.looks >= 1
            && s.first_in(spec, spec.robot_resources, k).is_some()
            && rng.chance(p.p_plead as f64)
        {
            return HumanMove::Plead(k);
        }
        // Asked already, and its plea refused or unanswered: nothing more to wait for. (One
        // the robot is giving is waited for: it is told it may take it.)
        // Regression (issue 16): it gave up on a hex key the robot had just begun to fetch
        // for it, because it had looked long enough while its plea waited; one it was told
        // is coming is waited for twice as long.
        let coming = s.human.told_spare & bit(k) != 0;
        let asked = s.human.asked & bit(k) != 0 && !coming;
        let patience = p.looks_before_giving_up * if coming { 2 } else { 1 };
        if s.question.is_none() && (asked || s.human.looks as u32 >= patience) {
            return HumanMove::GiveUpSeeking(k);
        }
        let look = if rng.chance(p.p_look_when_seeking as f64) {
            GazeAt::RobotResources
        } else {
            GazeAt::Robot
        };
        return HumanMove::Look(look);
    }
    // 5. Nothing it can do: back to the bench.
    if s.human.place != Place::Bench {
        return HumanMove::WalkTo(Place::Bench);
    }
    if s.human_kit_complete(spec) {
        HumanMove::Idle
    } else {
        HumanMove::Look(GazeAt::OwnAreas)
    }
}

/// Applies a move to the state (item locations, place, gaze, the question): its start and
/// its end at once ([`begin_move`] then [`end_move`]).
pub fn apply_move(spec: &TaskSpec, s: &mut TaskState, m: HumanMove) {
    begin_move(spec, s, m);
    end_move(spec, s, m);
}

/// What a move changes as it begins, as the world shows it: words and looks at once, an
/// item the human goes to carry is its (in its hand) from then on.
pub fn begin_move(spec: &TaskSpec, s: &mut TaskState, m: HumanMove) {
    s.human.looks = match m {
        HumanMove::Look(_) => s.human.looks.saturating_add(1),
        // Giving up on one kind keeps the count: the next kind it cannot get is given up
        // on at once (one still stretch of looking, not one per kind).
        HumanMove::Ask(_)
        | HumanMove::Plead(_)
        | HumanMove::GiveUpAsking
        | HumanMove::GiveUpSeeking(_) => s.human.looks,
        _ => 0,
    };
    match m {
        HumanMove::Collect(i) | HumanMove::Pass(i) => {
            if let Some(l) = s.loc.get_mut(i as usize) {
                *l = Loc::HumanHand;
            }
            // A human who goes to take one of what it asked about no longer waits for the
            // answer (else a late "yes, there is one" would be judged against an item
            // already in its hand).
            if let HumanMove::Collect(_) = m
                && spec.item_kind.get(i as usize).copied() == s.question
            {
                s.question = None;
                s.unanswered = 0;
            }
        }
        HumanMove::Return(_) | HumanMove::WalkTo(_) => {}
        HumanMove::Look(g) => s.human.gaze = g,
        HumanMove::Ask(k) | HumanMove::Plead(k) => {
            s.question = Some(k);
            s.unanswered = 0;
            s.human.asked |= bit(k);
            s.human.plea = matches!(m, HumanMove::Plead(_));
            s.human.gaze = GazeAt::Robot;
        }
        HumanMove::Decline(k) => {
            s.human.requested &= !bit(k);
            s.human.gaze = GazeAt::Robot;
        }
        HumanMove::GiveUpAsking => {
            s.question = None;
            s.unanswered = 0;
        }
        HumanMove::GiveUpSeeking(k) => {
            s.human.gave_up |= bit(k);
            s.human.gaze = GazeAt::Robot;
        }
        HumanMove::Idle => s.human.gaze = GazeAt::OwnAreas,
    }
    // A question closed by the human (given up on, or the item taken) closes its plea.
    if s.question.is_none() {
        s.human.plea = false;
    }
}

/// What a move changes when it ends: where the items and the human are.
pub fn end_move(spec: &TaskSpec, s: &mut TaskState, m: HumanMove) {
    match m {
        // The world carries a collected item back to the bench and puts it into the kit.
        HumanMove::Collect(i) => {
            if let Some(l) = s.loc.get_mut(i as usize) {
                *l = Loc::Area(spec.human_kit);
            }
            s.human.place = Place::Bench;
            s.human.gaze = GazeAt::OwnAreas;
        }
        HumanMove::Pass(i) => {
            if let Some(l) = s.loc.get_mut(i as usize) {
                *l = Loc::Area(spec.shared);
            }
            if let Some(&k) = spec.item_kind.get(i as usize) {
                s.human.requested &= !bit(k);
            }
            s.human.place = Place::Shared;
            s.human.gaze = GazeAt::Shared;
        }
        HumanMove::Return(i) => {
            if let Some(l) = s.loc.get_mut(i as usize) {
                *l = Loc::Area(spec.shared);
            }
            s.human.place = Place::Shared;
            s.human.gaze = GazeAt::Shared;
        }
        HumanMove::WalkTo(place) => {
            s.human.place = place;
            s.human.gaze = if place == Place::Shared {
                GazeAt::Shared
            } else {
                GazeAt::OwnAreas
            };
        }
        HumanMove::Look(_)
        | HumanMove::Ask(_)
        | HumanMove::Plead(_)
        | HumanMove::Decline(_)
        | HumanMove::GiveUpAsking
        | HumanMove::GiveUpSeeking(_)
        | HumanMove::Idle => {}
    }
}
