//! The task state S = S_r × S_h, made concrete: where every item is, what the human needs
//! (latent), what it is doing and believes, and the conversation.

use serde::{Deserialize, Serialize};

use super::human_model::HumanMove;
use super::inline_vec::InlineVec;
use super::spec::{AreaId, ItemId, KindId, MAX_ITEMS, MAX_KINDS, TaskSpec};
use super::timing::Deciseconds;

/// Where each item is, by item index.
pub type ItemLocs = InlineVec<Loc, MAX_ITEMS>;
/// A count per kind, by kind index.
pub type KindCounts = InlineVec<u8, MAX_KINDS>;

/// Where an item is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Loc {
    /// Lying in an area (kits are areas).
    Area(AreaId),
    /// In the robot's gripper, held out to the human (an offer).
    Offered,
    /// In the human's hand.
    HumanHand,
}

impl Default for Loc {
    /// Out of play: an area id no area has.
    fn default() -> Self {
        Loc::Area(AreaId::MAX)
    }
}

/// Where the human stands (the two work positions of the study).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Place {
    Bench,
    Shared,
}

/// Where the human looks, as the robot classifies its gaze G_h.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum GazeAt {
    OwnAreas,
    Shared,
    RobotResources,
    RobotKit,
    Robot,
}

/// The human's state: its place, gaze, what it has asked, what it was told.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct HumanState {
    pub place: Place,
    pub gaze: GazeAt,
    /// Bit k: the human has asked about kind k.
    pub asked: u32,
    /// Bit k: the robot told the human there is none of kind k for it; it believes it.
    pub told_none: u32,
    /// Bit k: the robot told the human it has one of kind k to spare.
    pub told_spare: u32,
    /// Bit k: the robot asked the human for an item of kind k, not yet answered.
    pub requested: u32,
    /// Bit k: the human looked for kind k long enough and said it will manage without.
    pub gave_up: u32,
    /// Looks in a row while seeking (reset by any other move but a question).
    pub looks: u8,
    /// The open `question` is a plea for one of the robot's items ("could you spare a hex
    /// key?"), answered by giving or refusing, not a question about availability.
    pub plea: bool,
}

/// The full task state.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct TaskState {
    pub loc: ItemLocs,
    /// K_h: how many of each kind the human's kit needs. Latent: the robot infers it.
    pub human_needs: KindCounts,
    pub human: HumanState,
    /// An open question from the human: "is there a (spare) <kind> for me?"
    pub question: Option<KindId>,
    /// Steps since the question was asked without an answer.
    pub unanswered: u8,
    /// Time since the episode began, tenths of a second ([`super::timing`]).
    pub elapsed: Deciseconds,
    /// How far the human's current move runs past `elapsed` (tenths of a second): the clock
    /// of the human, who moves on its own while the robot acts.
    pub human_busy: Deciseconds,
    /// The human's move in progress, whose end ([`super::human_model::end_move`]) is still
    /// to come: a collected item reaches the kit, a walk its goal, when the move ends.
    pub pending: Option<HumanMove>,
    /// Bit i: the robot tried to handle item i and failed (out of reach, dropped, no room);
    /// it leaves that item alone. Known to the robot, so observed.
    pub blocked: u32,
}

impl TaskState {
    /// The scene's starting state with the given human needs.
    pub fn initial(spec: &TaskSpec, human_needs: &[u8]) -> Self {
        Self {
            loc: spec.item_start.iter().map(|&a| Loc::Area(a)).collect(),
            human_needs: human_needs.iter().copied().collect(),
            human: HumanState {
                place: Place::Bench,
                gaze: GazeAt::OwnAreas,
                asked: 0,
                told_none: 0,
                told_spare: 0,
                requested: 0,
                gave_up: 0,
                looks: 0,
                plea: false,
            },
            question: None,
            unanswered: 0,
            elapsed: 0,
            human_busy: 0,
            pending: None,
            blocked: 0,
        }
    }

    /// The open question about availability ("is there a <kind> I could use?"), if any: not a
    /// plea for one of the robot's items.
    pub fn open_question(&self) -> Option<KindId> {
        self.question.filter(|_| !self.human.plea)
    }

    /// Items of `kind` lying in `area`.
    pub fn count_in(&self, spec: &TaskSpec, area: AreaId, kind: KindId) -> u8 {
        self.loc
            .iter()
            .zip(&spec.item_kind)
            .filter(|(l, k)| **l == Loc::Area(area) && **k == kind)
            .count() as u8
    }

    /// The first item (lowest index) of `kind` in `area`.
    pub fn first_in(&self, spec: &TaskSpec, area: AreaId, kind: KindId) -> Option<ItemId> {
        self.loc
            .iter()
            .zip(&spec.item_kind)
            .position(|(l, k)| *l == Loc::Area(area) && *k == kind)
            .map(|i| i as ItemId)
    }

    /// How many more of `kind` the robot's kit needs.
    pub fn robot_missing(&self, spec: &TaskSpec, kind: KindId) -> u8 {
        spec.robot_needs[kind as usize].saturating_sub(self.count_in(spec, spec.robot_kit, kind))
    }

    /// How many more of `kind` the human's kit needs (under this state's K_h).
    pub fn human_missing(&self, spec: &TaskSpec, kind: KindId) -> u8 {
        self.human_needs[kind as usize].saturating_sub(self.count_in(spec, spec.human_kit, kind))
    }

    /// Counts of every kind by where the items are, in one pass over the items.
    pub fn tally(&self, spec: &TaskSpec) -> Tally {
        // Slots: the five task areas in `TaskSpec::area_slot` order, then elsewhere, then held.
        let mut c = [[0u8; MAX_KINDS]; 7];
        for (l, &k) in self.loc.iter().zip(&spec.item_kind) {
            let slot = match *l {
                Loc::Area(a) => spec.area_slot[a as usize] as usize,
                Loc::HumanHand | Loc::Offered => 6,
            };
            c[slot][k as usize & (MAX_KINDS - 1)] += 1;
        }
        Tally {
            robot_kit: c[0],
            human_kit: c[1],
            robot_resources: c[2],
            human_resources: c[3],
            shared: c[4],
            held: c[6],
        }
    }

    /// d_r = |K_r \\ C_r|: still-needed items the robot cannot get (own resources + shared).
    pub fn robot_unmet(&self, spec: &TaskSpec) -> u32 {
        let t = self.tally(spec);
        (0..spec.kinds())
            .map(|k| {
                let missing = spec.robot_needs[k].saturating_sub(t.robot_kit[k]);
                missing.saturating_sub(t.robot_resources[k] + t.shared[k]) as u32
            })
            .sum()
    }

    /// d_h = |K_h \\ C_h|: still-needed items the human cannot get (own resources + shared +
    /// whatever is in its hand or held out to it).
    pub fn human_unmet(&self, spec: &TaskSpec) -> u32 {
        let t = self.tally(spec);
        (0..spec.kinds())
            .map(|k| {
                let missing = self.human_needs[k].saturating_sub(t.human_kit[k]);
                missing.saturating_sub(t.human_resources[k] + t.shared[k] + t.held[k]) as u32
            })
            .sum()
    }

    /// Items of `kind` the robot could give away: in its resource area beyond what its own
    /// kit still needs, plus any lying in the shared area. The fact a statement "is there one for me?" is about.
    pub fn available_to_human(&self, spec: &TaskSpec, kind: KindId) -> u8 {
        let robot_has = self.count_in(spec, spec.robot_resources, kind);
        let spare = robot_has.saturating_sub(self.robot_missing(spec, kind));
        spare + self.count_in(spec, spec.shared, kind)
    }

    pub fn robot_kit_complete(&self, spec: &TaskSpec) -> bool {
        self.tally(spec).robot_kit_complete(spec)
    }

    /// Nothing can change any more: no question or request is open, and for every kind
    /// either both kits hold what they need or no item of it lies outside the kits (no one
    /// could take or hand one over). Both kits complete is the common case; a kind both
    /// agents need but too few of exist settles once the loose ones are in kits.
    ///
    /// Regression (first release): this required the robot's kit to be complete, so an
    /// episode whose robot gave up a scarce item ran on, still, to its time limit.
    pub fn settled(&self, spec: &TaskSpec) -> bool {
        if self.question.is_some() || self.human.requested != 0 {
            return false;
        }
        let t = self.tally(spec);
        let done_seeking = self.human.gave_up | self.human.told_none;
        (0..spec.kinds()).all(|k| {
            let robot_done = t.robot_kit[k] >= spec.robot_needs[k];
            let human_done = t.human_kit[k] >= self.human_needs[k];
            let loose = t.robot_resources[k] + t.human_resources[k] + t.shared[k] + t.held[k];
            // A kind the human stopped seeking (it gave up, or was told there is none),
            // with none of it in the shared area or in anyone's hand and the robot's kit
            // served, changes only if the robot acts unasked (issue 15: the baseline video
            // stood still for 45 s with the human at the shared table).
            let abandoned = done_seeking & (1 << k) != 0 && t.shared[k] + t.held[k] == 0;
            (robot_done && human_done) || loose == 0 || (robot_done && abandoned)
        })
    }

    pub fn human_kit_complete(&self, spec: &TaskSpec) -> bool {
        self.tally(spec).human_kit_complete(&self.human_needs)
    }
}

/// Per-kind item counts by where the items are ([`TaskState::tally`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tally {
    pub robot_kit: [u8; MAX_KINDS],
    pub human_kit: [u8; MAX_KINDS],
    pub robot_resources: [u8; MAX_KINDS],
    pub human_resources: [u8; MAX_KINDS],
    pub shared: [u8; MAX_KINDS],
    /// In the human's hand or held out to it by the robot.
    pub held: [u8; MAX_KINDS],
}

impl Tally {
    /// The robot's kit holds everything it needs.
    pub fn robot_kit_complete(&self, spec: &TaskSpec) -> bool {
        spec.robot_needs
            .iter()
            .zip(&self.robot_kit)
            .all(|(need, have)| have >= need)
    }

    /// The human's kit holds everything `human_needs` (K_h) asks for.
    pub fn human_kit_complete(&self, human_needs: &[u8]) -> bool {
        human_needs
            .iter()
            .zip(&self.human_kit)
            .all(|(need, have)| have >= need)
    }
}
