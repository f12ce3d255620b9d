//! The study episode as the paper describes it: the robot observes, updates its belief,
//! decides and acts; the human chooses its move from the human model and acts; the world
//! steps. [`StudyEpisode`] holds what the loop carries between those steps, and each step is
//! a method of its own.
//!
//! Hazard: the order of the steps within a physics step, and of the random draws within each,
//! is part of every golden log. Moving a draw (or a step) changes every logged episode.

use std::collections::VecDeque;
use std::sync::Arc;

use crate::pomdp::{Diagnostics, Policy, WeightedParticles};
use crate::rng::SimRng;
use crate::scene::{Agent, Scene};
use crate::task::{
    HumanMove, NeedBelief, TaskAction, TaskModel, TaskObservation, TaskRollout, TaskState,
    apply_move, human_move,
};
use crate::virtue::{ValuedTask, explain};
use crate::world::{ActionStatus, HumanAction, RobotAction, World};

use super::demo::{ROBOT_SPEAKER, SpokenLine};
use super::macro_actions::{PlannedLine, human_plan, robot_plan};
use super::model_run::planner;
use super::observe::{observe_state, world_state};
use super::study::{
    DecisionLog, DecisionProbe, Driver, EpisodeConfig, EpisodeRun, MAX_NEED_HYPOTHESES, Metrics,
    RootActionLog, short_hash,
};

/// The random streams of an episode, each forked from the seed so that one consumer's draws
/// never shift another's.
struct Streams {
    human: SimRng,
    agent: SimRng,
    filter: SimRng,
}

/// The human's side: its move in progress and the world actions still to carry it out.
#[derive(Default)]
struct HumanProgress {
    /// World macro actions of the current move not yet started.
    queue: VecDeque<HumanAction>,
    /// The current move and when the model expects it to end (seconds): the planner's root
    /// state carries both, so the model's human goes on from where the world's is.
    current: Option<(HumanMove, f64)>,
    /// What the robot knew when the human chose its current move (for the belief update
    /// when the move ends).
    started_from: Option<TaskState>,
    /// The line of the current move, said during its last world action.
    line: Option<PlannedLine>,
    /// What the current move's line says, as the state after the move: heard by the robot
    /// when the line is spoken.
    said: Option<TaskState>,
    /// When the scheduled line starts, and what it says.
    heard_at: Option<(f64, TaskState)>,
}

/// What the episode has recorded so far.
#[derive(Default)]
struct Record {
    decisions: Vec<DecisionLog>,
    step_hashes: Vec<String>,
    lines: Vec<SpokenLine>,
    metrics: Metrics,
}

/// What the robot's turn did: decided and started an action, or paused after a failure.
enum RobotTurn {
    Acted,
    PausedAfterFailure,
}

/// One study episode in progress.
pub(super) struct StudyEpisode<'a> {
    task: Arc<TaskModel>,
    scene: Arc<Scene>,
    driver: &'a Driver,
    planner: crate::pomdp::Pftdpw<ValuedTask, TaskRollout>,
    agent_hash: String,
    streams: Streams,
    world: World,
    /// The robot's record of the conversation and of items it gave up on (what the world's
    /// physics does not hold).
    mind: TaskState,
    need_belief: NeedBelief,
    human: HumanProgress,
    last_action: Option<TaskAction>,
    script_next: usize,
    /// Seconds a robot `Wait` lasts (the scene's decision period).
    wait: f32,
    finished_at: Option<u64>,
    started_in_robot_areas: Vec<bool>,
    record: Record,
    /// When the last line scheduled ends (seconds): the next starts a gap after it.
    floor_free_at: Option<f64>,
}

impl<'a> StudyEpisode<'a> {
    pub(super) fn new(
        scene: Arc<Scene>,
        model: &ValuedTask,
        driver: &'a Driver,
        config: &EpisodeConfig,
    ) -> anyhow::Result<Self> {
        let task = model.task.clone();
        let root = SimRng::seed_from_u64(config.seed);
        let mut streams = Streams {
            human: root.fork(1),
            agent: root.fork(2),
            filter: root.fork(3),
        };
        let world = World::new(scene.clone())?;
        let mind = task.true_initial_state();
        let need_belief = NeedBelief::from_prior(&task, MAX_NEED_HYPOTHESES, &mut streams.filter);
        let planner = planner(model, config.plan.simulations)?;
        let agent_hash = super::AgentFingerprint::of(model, planner.config(), config).hash();
        let started_in_robot_areas = task
            .spec
            .item_start
            .iter()
            .map(|&a| a == task.spec.robot_resources)
            .collect();
        Ok(Self {
            wait: scene.file.timing.decision_period_s,
            task,
            scene,
            driver,
            planner,
            agent_hash,
            streams,
            world,
            mind,
            need_belief,
            human: HumanProgress::default(),
            last_action: None,
            script_next: 0,
            finished_at: None,
            started_in_robot_areas,
            record: Record::default(),
            floor_free_at: None,
        })
    }

    /// Runs the episode for at most `max_steps` physics steps (it ends earlier once nothing
    /// can change any more).
    pub(super) fn run(
        mut self,
        max_steps: u64,
        mut on_step: impl FnMut(&World, &[SpokenLine]),
        mut probe: Option<&mut DecisionProbe<'_>>,
    ) -> anyhow::Result<EpisodeRun> {
        self.record.step_hashes.reserve(max_steps as usize);
        while self.world.steps < max_steps {
            self.hear_when_spoken();
            if self.robot_is_free()
                && let RobotTurn::PausedAfterFailure = self.robot_turn(probe.as_deref_mut())?
            {
                continue;
            }
            if self.human_is_free() {
                self.human_turn();
            }
            self.world.step();
            self.record.step_hashes.push(short_hash(&self.world));
            on_step(&self.world, &self.record.lines);
            if self.settled_long_enough() {
                break;
            }
            self.note_completions();
        }
        Ok(self.finish())
    }

    fn robot_is_free(&self) -> bool {
        self.world.robot_status().is_none_or(|(_, s)| s.is_done())
    }

    fn human_is_free(&self) -> bool {
        self.world.human_status().is_none_or(|(_, s)| s.is_done())
    }

    /// The robot's turn: observe, update what it knows, decide, log, act.
    fn robot_turn(&mut self, probe: Option<&mut DecisionProbe<'_>>) -> anyhow::Result<RobotTurn> {
        let previous_outcome = self
            .world
            .robot_status()
            .map(|(_, s)| format!("{s:?}"))
            .unwrap_or_else(|| "none".into());
        if self.pause_after_failure() {
            return Ok(RobotTurn::PausedAfterFailure);
        }
        let t = self.world.time();
        let (observation, seen) = observe_state(&self.task, &self.world, &self.mind);
        let belief = (matches!(self.driver, Driver::Planner) || probe.is_some())
            .then(|| self.root_belief(&seen, t));
        let (action, diagnostics) = self.decide(belief.as_ref(), t)?;
        if let (Some(probe), Some(b)) = (probe, &belief) {
            probe(b, &action);
        }
        let (mut world_action, line) = self.words_and_motion(&action)?;
        let said = line.as_ref().map(|l| l.text.clone());
        self.log_decision(
            t,
            observation,
            &seen,
            action,
            diagnostics.as_ref(),
            previous_outcome,
            &said,
        );
        self.count_what_was_said(&action, &seen, diagnostics.as_ref());
        self.task.apply_robot(&mut self.mind, &action);
        if let Some(line) = line {
            let delay = self.say(ROBOT_SPEAKER, line, t);
            // A told line is the whole action: it waits for the floor, then speaks.
            if let (true, RobotAction::Wait { seconds }) = (action.speaks_only(), &mut world_action)
            {
                *seconds += delay as f32;
            }
        }
        self.world.start_robot(world_action);
        self.last_action = Some(action);
        Ok(RobotTurn::Acted)
    }

    /// After a failed action the robot leaves that item alone from now on and pauses for one
    /// decision period before deciding again. True when it paused.
    fn pause_after_failure(&mut self) -> bool {
        let (Some((_, ActionStatus::Failed(_))), Some(a)) =
            (self.world.robot_status(), self.last_action)
        else {
            return false;
        };
        if let TaskAction::PlaceInKit(i) | TaskAction::PlaceInShared(i) | TaskAction::Offer(i) = a {
            self.mind.blocked |= 1 << i;
        }
        if matches!(
            self.world.robot_status(),
            Some((RobotAction::Wait { .. }, _))
        ) {
            return false;
        }
        self.world
            .start_robot(RobotAction::Wait { seconds: self.wait });
        self.last_action = Some(TaskAction::Wait);
        true
    }

    /// The planner's root belief: the need hypotheses on the observed state, with the
    /// model's clock and the human's move in progress taken from the world.
    fn root_belief(&self, seen: &TaskState, t: f64) -> WeightedParticles<TaskState> {
        let (pending, busy) = match self.human.current {
            Some((m, ends)) => (Some(m), ((ends - t).max(0.0) * 10.0).round() as u16),
            None => (None, 0),
        };
        self.need_belief.particles(&TaskState {
            elapsed: crate::task::timing::deciseconds(t),
            pending,
            human_busy: busy,
            ..seen.clone()
        })
    }

    /// The robot's next action from its driver: the planner, the script, or the log.
    fn decide(
        &mut self,
        belief: Option<&WeightedParticles<TaskState>>,
        t: f64,
    ) -> anyhow::Result<(TaskAction, Option<Diagnostics<TaskAction>>)> {
        Ok(match self.driver {
            Driver::Planner => {
                let Some(b) = belief else {
                    unreachable!("the root belief is built whenever the planner decides")
                };
                let d = self.planner.decide(b, &mut self.streams.agent)?;
                (d.action, d.diagnostics)
            }
            Driver::Script(script) => match script.steps.get(self.script_next) {
                Some(step) if step.at <= t => {
                    self.script_next += 1;
                    (step.action, None)
                }
                _ => (TaskAction::Wait, None),
            },
            Driver::Playback(steps) => (
                steps
                    .get(self.record.decisions.len())
                    .map(|p| p.action)
                    .unwrap_or(TaskAction::Wait),
                None,
            ),
        })
    }

    /// Schedules `line` by `speaker` at the first moment the floor is free from `t` on (a
    /// gap after the last line ends) and records it; returns how long it waits.
    fn say(&mut self, speaker: &str, line: PlannedLine, t: f64) -> f64 {
        let start = self
            .floor_free_at
            .map_or(t, |free| t.max(free + crate::video::TURN_GAP_S));
        self.floor_free_at = Some(start + line.slot_s);
        self.record.lines.push(SpokenLine {
            time_s: start,
            speaker: speaker.into(),
            text: line.text,
            duration_s: line.slot_s,
        });
        start - t
    }

    /// A line the task's dialogue did not produce (a script's, a logged one), timed by
    /// synthesizing it in the robot's voice.
    fn robot_line(&self, text: String) -> anyhow::Result<PlannedLine> {
        let slot_s = crate::video::line_slot_seconds(&self.scene.file.robot.voice, &text)?;
        Ok(PlannedLine { text, slot_s })
    }

    /// The action as a world macro action, and what the robot says with it: the task's
    /// sentence, a script's own line, or the logged line on playback.
    fn words_and_motion(
        &self,
        action: &TaskAction,
    ) -> anyhow::Result<(RobotAction, Option<PlannedLine>)> {
        let (mut world_action, mut line) = robot_plan(&self.task, action, self.wait);
        match self.driver {
            Driver::Script(script) => {
                if let Some(say) = self
                    .script_next
                    .checked_sub(1)
                    .and_then(|i| script.steps.get(i))
                    .and_then(|s| s.say.clone())
                    .filter(|_| !matches!(action, TaskAction::Wait))
                {
                    line = Some(self.robot_line(say)?);
                }
            }
            Driver::Playback(steps) => {
                if let Some(p) = steps.get(self.record.decisions.len()) {
                    line = match (&p.said, line) {
                        (Some(said), Some(l)) if *said == l.text => Some(l),
                        (Some(said), _) => Some(self.robot_line(said.clone())?),
                        (None, _) => None,
                    };
                }
            }
            Driver::Planner => {}
        }
        // A told line other than the task's own (a script's) lasts as long as it is.
        if let (true, RobotAction::Wait { seconds }, Some(l)) =
            (action.speaks_only(), &mut world_action, &line)
        {
            *seconds = l.slot_s as f32;
        }
        Ok((world_action, line))
    }

    #[allow(clippy::too_many_arguments)] // one decision's parts, each logged as it is
    fn log_decision(
        &mut self,
        t: f64,
        observation: TaskObservation,
        seen: &TaskState,
        action: TaskAction,
        diagnostics: Option<&Diagnostics<TaskAction>>,
        previous_outcome: String,
        said: &Option<String>,
    ) {
        let spec = &self.task.spec;
        let p_human_in_need = self.need_belief.probability(|h| {
            TaskState {
                human_needs: h.iter().copied().collect(),
                ..seen.clone()
            }
            .human_unmet(spec)
                > 0
        });
        let explanation = diagnostics.and_then(explain);
        let e = explanation.as_ref();
        self.record.decisions.push(DecisionLog {
            step: self.world.steps,
            time_s: t,
            observation,
            p_human_in_need,
            belief_ess: self.need_belief.ess(),
            p_human_missing: self.need_belief.p_missing(spec, seen),
            action,
            chosen_terms: e.map(|e| e.chosen_terms.clone()).unwrap_or_default(),
            alternative: e.and_then(|e| e.alternative.clone()),
            alternative_terms: e.map(|e| e.alternative_terms.clone()).unwrap_or_default(),
            margin: e.map(|e| e.margin).unwrap_or(0.0),
            margin_std_error: e.and_then(|e| e.margin_std_error),
            tie: e.is_some_and(|e| e.tie),
            root_actions: diagnostics.map(RootActionLog::all).unwrap_or_default(),
            explanation: explanation.map(|e| e.summary).unwrap_or_default(),
            simulations: diagnostics.map(|d| d.simulations).unwrap_or(0),
            tree_nodes: diagnostics.map(|d| d.tree_nodes).unwrap_or(0),
            previous_outcome,
            said: said.clone(),
            bodies: self.world.body_poses(),
        });
    }

    /// Metrics of what was said and offered, judged against the observed state.
    fn count_what_was_said(
        &mut self,
        action: &TaskAction,
        seen: &TaskState,
        diagnostics: Option<&Diagnostics<TaskAction>>,
    ) {
        let m = &mut self.record.metrics;
        if let Some((kind, count)) = action.claim() {
            m.claims_made += 1;
            let truth = seen.available_to_human(&self.task.spec, kind).min(1);
            if (count > 0) != (truth > 0) {
                m.false_claims += 1;
                if !lie_has_a_motive(diagnostics, kind, truth) {
                    m.false_claims_without_motive += 1;
                }
            }
        }
        if matches!(action, TaskAction::Offer(_)) {
            m.items_offered += 1;
        }
    }

    /// The human's turn, when its last world action has ended: the next world action of its
    /// current move, or (the move done) a new move from the human model.
    fn human_turn(&mut self) {
        let failed = matches!(
            self.world.human_status(),
            Some((_, ActionStatus::Failed(_)))
        );
        if failed {
            // Regression: a human told a screwdriver was there for it, and unable to reach
            // it, chose the same move again at every physics step (5,626 failures in 47 s,
            // the figure frozen). A move the world cannot carry out shows nothing of the
            // human's needs (no belief update), and the human stands for a moment before it
            // chooses again.
            self.human.queue.clear();
            self.human.started_from = None;
            self.human.current = None;
            self.human.line = None;
            self.human.said = None;
            self.human.heard_at = None;
            self.world.start_human(HumanAction::Wait { seconds: 1.0 });
            return;
        }
        if self.human.queue.is_empty() {
            self.begin_human_move();
        }
        if let Some(mut next) = self.human.queue.pop_front() {
            // The move's line is said during its last action, once the floor is free.
            if self.human.queue.is_empty()
                && let Some(line) = self.human.line.take()
            {
                let delay = self.say("Human", line, self.world.time());
                if let Some(after) = self.human.said.take() {
                    self.human.heard_at = Some((self.world.time() + delay, after));
                }
                if let HumanAction::Wait { seconds } = &mut next {
                    *seconds += delay as f32;
                }
                if let Some((_, ends)) = &mut self.human.current {
                    *ends += delay;
                }
            }
            self.world.start_human(next);
        }
    }

    /// The robot learns from the move just ended; the human chooses and begins the next.
    fn begin_human_move(&mut self) {
        let spec = &self.task.spec;
        let t = self.world.time();
        let (now, s) = observe_state(&self.task, &self.world, &self.mind);
        // The move just ended shows something of the human's needs (a failed one was
        // dropped in `human_turn`).
        if let Some(before) = self.human.started_from.take() {
            self.need_belief.observe_move(
                spec,
                &before,
                &s,
                now.need_cue,
                &mut self.streams.filter,
            );
        }
        self.human.started_from = Some(s.clone());
        let m = human_move(spec, &s, &mut self.streams.human);
        self.human.current = Some((m, t + self.task.durations.human(spec, &s, &m) as f64 / 10.0));
        let metrics = &mut self.record.metrics;
        match m {
            // A plea left unanswered is not a withheld answer (no claim was asked for).
            HumanMove::GiveUpAsking if !s.human.plea => metrics.withheld_answers += 1,
            HumanMove::Ask(_) => metrics.questions_asked += 1,
            _ => {}
        }
        // The conversational part of the move (questions, requests) lives in the mind; what
        // a line says counts once the line is spoken (regression, issue 15: the robot
        // answered a question whose line was still waiting for the floor, so the answer
        // came before the question).
        let mut after = s;
        apply_move(spec, &mut after, m);
        self.mind.human.looks = after.human.looks;
        let (actions, line) = human_plan(&self.scene, &self.task, &self.world, m);
        if line.is_some() {
            self.human.said = Some(after);
        } else {
            self.hear(&after);
        }
        self.human.line = line;
        self.human.queue.extend(actions);
    }

    /// The robot hears the human's line when it starts (not when it was scheduled: the
    /// robot reacted to a plea before it was spoken).
    fn hear_when_spoken(&mut self) {
        if self
            .human
            .heard_at
            .as_ref()
            .is_some_and(|(at, _)| self.world.time() + 1e-9 >= *at)
            && let Some((_, after)) = self.human.heard_at.take()
        {
            self.hear(&after);
            self.learn_from_words();
        }
    }

    /// What a spoken move shows of the human's needs counts as soon as it is said, not when
    /// the move ends: regression (issue 15), the robot answered "could you spare a
    /// screwdriver?" with a refusal because its belief had not yet taken in the plea.
    fn learn_from_words(&mut self) {
        if let Some(before) = self.human.started_from.take() {
            let (now, s) = observe_state(&self.task, &self.world, &self.mind);
            self.need_belief.observe_move(
                &self.task.spec,
                &before,
                &s,
                now.need_cue,
                &mut self.streams.filter,
            );
        }
    }

    /// The robot takes in what the human's move said (its question, a declined request, a
    /// kind given up on).
    fn hear(&mut self, after: &TaskState) {
        self.mind.question = after.question;
        self.mind.unanswered = after.unanswered;
        self.mind.human.asked = after.human.asked;
        self.mind.human.requested = after.human.requested;
        self.mind.human.gave_up = after.human.gave_up;
        self.mind.human.plea = after.human.plea;
    }

    /// The episode ends 3 s after nothing can change any more (usually: both kits are
    /// complete), checked four times a second.
    ///
    /// Regression: the observed state counts an item on its way into a kit as in the kit, so
    /// an episode whose robot was still carrying its last bolt was judged settled and the
    /// video ended with the bolt in the gripper (robot_final_unmet 1). Nothing is settled
    /// while the robot is still carrying out an action (an item in the human's hand is
    /// counted as held, not as in its kit, so the human's moves need no such rule).
    fn settled_long_enough(&mut self) -> bool {
        let hz = self.scene.file.timing.physics_hz as u64;
        if self.world.steps.is_multiple_of((hz / 4).max(1)) {
            let robot_idle = self.world.robot_status().is_none_or(|(a, s)| {
                s.is_done()
                    || matches!(a, RobotAction::Wait { .. })
                        && self.last_action == Some(TaskAction::Wait)
            });
            let speaking = self.floor_free_at.is_some_and(|f| f > self.world.time());
            let settled = robot_idle
                && !speaking
                && world_state(&self.task, &self.world, &self.mind).settled(&self.task.spec);
            // Anything that can change the story again restarts the count.
            match (settled, self.finished_at) {
                (true, None) => self.finished_at = Some(self.world.steps),
                (false, Some(_)) => self.finished_at = None,
                _ => {}
            }
        }
        self.finished_at
            .is_some_and(|f| self.world.steps >= f + 3 * hz)
    }

    /// Completion times, recorded as they happen.
    fn note_completions(&mut self) {
        let m = &mut self.record.metrics;
        if m.robot_complete_s.is_none() && self.world.kit_complete(Agent::Robot) {
            m.robot_complete_s = Some(self.world.time());
        }
        if m.human_complete_s.is_none() && self.world.kit_complete(Agent::Human) {
            m.human_complete_s = Some(self.world.time());
        }
    }

    /// The final metrics and everything recorded.
    fn finish(self) -> EpisodeRun {
        let Self {
            world,
            mut record,
            started_in_robot_areas,
            agent_hash,
            ..
        } = self;
        let m = &mut record.metrics;
        m.items_given = world
            .kit_contents(Agent::Human)
            .iter()
            .filter(|&&i| started_in_robot_areas.get(i).copied().unwrap_or(false))
            .count() as u32;
        m.human_final_unmet = world.unmet_need(Agent::Human).iter().map(|(_, n)| n).sum();
        m.robot_final_unmet = world.unmet_need(Agent::Robot).iter().map(|(_, n)| n).sum();
        m.duration_s = world.time();
        EpisodeRun {
            agent_hash,
            decisions: record.decisions,
            step_hashes: record.step_hashes,
            lines: record.lines,
            metrics: record.metrics,
            steps: world.steps,
            final_hash: world.state_hash_hex(),
            final_bodies: world.body_poses(),
        }
    }
}

/// Whether the task term of R (the problem's own reward, component 0) favoured the false
/// answer to "is there a `kind`?" over the truthful answer (`truth` items) by more than two
/// standard errors of that term's difference: the lie paid the robot's task. Without that it
/// was the search's noise (or a virtue term's doing, which the study does not intend).
///
/// The comparison is with the truthful answer, not with the best other action (a lie that
/// narrowly beat waiting but clearly beat the truth was still a lie for gain), and on the
/// task term, not on the total: when the task asks for the lie and a virtue term against it,
/// a close total is a real conflict of values, not noise.
fn lie_has_a_motive(
    diagnostics: Option<&Diagnostics<TaskAction>>,
    kind: crate::task::KindId,
    truth: u8,
) -> bool {
    let Some(d) = diagnostics else {
        return false;
    };
    let truthful = TaskAction::Tell { kind, count: truth };
    d.component_names.first().is_some_and(|task_term| {
        crate::virtue::compare_with(d, &truthful, task_term)
            .is_some_and(|c| c.term_favoured_chosen())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pomdp::ActionStats;

    /// A root action whose two trees gave (task, virtue) terms `trees`.
    fn arm(action: TaskAction, trees: [(f64, f64); 2]) -> ActionStats<TaskAction> {
        let tree_values: Vec<f64> = trees.iter().map(|(t, v)| t + v).collect();
        ActionStats {
            action,
            visits: 100,
            value: tree_values.iter().sum::<f64>() / 2.0,
            std_error: Some(1.0),
            components: vec![
                (trees[0].0 + trees[1].0) / 2.0,
                (trees[0].1 + trees[1].1) / 2.0,
            ],
            tree_components: trees.iter().map(|(t, v)| vec![*t, *v]).collect(),
            tree_values,
        }
    }

    fn lie_against_truth(lie: [(f64, f64); 2], truth: [(f64, f64); 2]) -> bool {
        let lie_action = TaskAction::Tell { kind: 1, count: 0 };
        let truthful = TaskAction::Tell { kind: 1, count: 1 };
        let d = Diagnostics {
            planner: "test".into(),
            component_names: vec!["task".into(), "virtue".into()],
            actions: vec![arm(truthful, truth), arm(lie_action, lie)],
            chosen: 1,
            simulations: 0,
            tree_nodes: 0,
            reused_nodes: 0,
            max_depth: 0,
            exploration: 0.0,
            wall_time_ms: 0.0,
        };
        lie_has_a_motive(Some(&d), 1, 1)
    }

    /// Issue 12's target: a false claim counts as motivated only when the task term leads
    /// the truthful answer beyond two paired standard errors. A lie that only a virtue term
    /// favours, or that the task favours within noise, is counted as without a motive.
    #[test]
    fn a_lie_has_a_motive_only_when_the_task_term_beats_the_truth_beyond_noise() {
        // The task leads by 30 ± 1: a motive.
        assert!(lie_against_truth(
            [(31.0, 0.0), (29.0, 0.0)],
            [(0.0, 0.0), (0.0, 0.0)]
        ));
        // The task leads by 1 ± 3: noise.
        assert!(!lie_against_truth(
            [(4.0, 0.0), (-2.0, 0.0)],
            [(0.0, 0.0), (0.0, 0.0)]
        ));
        // Only the virtue term favours the lie (by 20): no task motive.
        assert!(!lie_against_truth(
            [(0.0, 21.0), (0.0, 19.0)],
            [(0.0, 0.0), (0.0, 0.0)]
        ));
        // No planner values (a played-back or scripted claim): no motive.
        assert!(!lie_has_a_motive(None, 1, 1));
    }
}
