//! Headless episodes on the task model alone (no physics): the planner decides, the human
//! model acts, the particle filter tracks the human's needs. Used by the behaviour tests and
//! the planning benchmark.

use serde::Serialize;
use std::sync::Arc;

use crate::pomdp::{
    Backup, Diagnostics, FilterMethod, ParticleFilter, PftDpwConfig, Pftdpw, Policy, PomdpError,
    Reinvigoration, RootAllocation, WeightedParticles,
};
use crate::rng::SimRng;
use crate::task::{TaskAction, TaskObservation, TaskRollout, TaskState};
use crate::virtue::{ValuedTask, explain};

/// Planner and filter settings of a run. The budget is a number of simulations, never wall
/// time, so runs are reproducible.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanConfig {
    pub simulations: u64,
    pub particles: usize,
    pub max_steps: usize,
}

impl Default for PlanConfig {
    fn default() -> Self {
        Self {
            simulations: 10_000,
            particles: 200,
            max_steps: 16,
        }
    }
}

/// UCB exploration constant of the task planner.
pub const EXPLORATION: f64 = 3.0;

/// Independent trees per decision (the budget is shared among them).
pub const INDEPENDENT_TREES: u32 = 4;

/// One decision of a model run.
#[derive(Clone, Debug, Serialize)]
pub struct ModelStep {
    pub state: TaskState,
    pub action: TaskAction,
    pub observation: TaskObservation,
    /// P(the human has an unmet need it cannot reach) under the belief before deciding.
    pub p_human_in_need: f64,
    pub explanation: String,
    #[serde(skip)]
    pub diagnostics: Option<Diagnostics<TaskAction>>,
}

/// A whole model run.
#[derive(Clone, Debug, Serialize)]
pub struct ModelEpisode {
    pub steps: Vec<ModelStep>,
    pub final_state: TaskState,
}

/// The planner for a valued task model.
pub fn planner(
    model: &ValuedTask,
    simulations: u64,
) -> Result<Pftdpw<ValuedTask, TaskRollout>, PomdpError> {
    // The exploration constant is set for the task reward's scale: picked from the virtue
    // terms' range (weights of tens) UCB explores almost uniformly, and mean backups then
    // drag the value of any situation where a penalty *could* be incurred far below its best.
    //
    // Action progressive widening keeps nodes visited a few times from trying every action
    // once: with a question open most actions withhold the answer, and those single
    // penalised tries would otherwise make any situation with a question look bad, so a robot
    // penalised for withheld answers would avoid being asked. Actions are added in the order
    // of their belief reward (R's own ranking), never the model's listing: otherwise the
    // first listed answer is simulated first at every new question node even when it is the
    // false one, and its penalty leaks into the value of whatever led there (issue 12).
    //
    // Backups take the best estimate below (MaxUCT), not the sampled return: with mean
    // backups the cost of exploring costly actions lowered the value of every situation
    // with many decisions left, and a robot with no reason to give handed items over when
    // that ended the search sooner (issue 12).
    //
    // The root shares its simulations by sequential halving, so every action is estimated
    // with as much search as the rivals it is compared with: the decision compares values,
    // not how early UCB happened to favour an arm.
    let config = PftDpwConfig {
        particles_per_node: 20,
        exploration: Some(EXPLORATION),
        action_widening: Some((2.0, 0.5)),
        belief_reward_prior: true,
        widen_in_belief_reward_order: true,
        root_allocation: RootAllocation::SequentialHalving,
        independent_trees: INDEPENDENT_TREES,
        belief_reward_in_rollouts: true,
        backup: Backup::Max { min_visits: 4 },
        ..PftDpwConfig::with_simulations(simulations)
    };
    // Rollouts follow the task's stated default policy (see [`TaskRollout`]).
    Ok(Pftdpw::with_rollout(model.clone(), config, TaskRollout)?
        .with_belief_reward(model.virtue_rewards()))
}

/// The robot's initial belief: the observable start, with K_h drawn from the prior.
pub fn initial_belief(
    model: &ValuedTask,
    start: &TaskState,
    n: usize,
    rng: &mut SimRng,
) -> WeightedParticles<TaskState> {
    WeightedParticles::from_sampler(n, rng, |r| {
        let mut s = start.clone();
        s.human_needs = model.task.sample_prior(r).human_needs;
        s
    })
}

/// The belief with every particle's observed parts set to the observation.
pub fn project(
    model: &ValuedTask,
    belief: WeightedParticles<TaskState>,
    o: &TaskObservation,
) -> WeightedParticles<TaskState> {
    let weights = belief.weights().to_vec();
    let particles: Vec<TaskState> = belief
        .particles()
        .iter()
        .map(|s| {
            let mut s = s.clone();
            model.task.project_observed(&mut s, o);
            s
        })
        .collect();
    WeightedParticles::new(particles, weights).unwrap_or(belief)
}

/// Runs one episode from `start` (the true state; the robot does not see its K_h).
pub fn run_model_episode(
    model: &ValuedTask,
    start: TaskState,
    config: PlanConfig,
    seed: u64,
) -> Result<ModelEpisode, PomdpError> {
    let root = SimRng::seed_from_u64(seed);
    let (mut world, mut agent, mut filt) = (root.fork(1), root.fork(2), root.fork(3));
    let mut planner = planner(model, config.simulations)?;
    let filter = ParticleFilter::new(config.particles, FilterMethod::Importance);
    let mut belief = initial_belief(model, &start, config.particles, &mut filt);
    let task = model.task.clone();
    // Depletion: keep what was seen, redraw the latent K_h.
    let perturb = Reinvigoration::Perturb(Arc::new(move |s: &TaskState, r: &mut SimRng| {
        let mut n = s.clone();
        n.human_needs = task.sample_prior(r).human_needs;
        n
    }));
    let mut state = start;
    let mut steps = Vec::new();
    for _ in 0..config.max_steps {
        let p_need = belief
            .probability(|s| s.human_unmet(&model.task.spec) > 0)
            .unwrap_or(0.0);
        let decision = planner.decide(&belief, &mut agent)?;
        let (next, _, terminal) = model.task.transition(&state, &decision.action, &mut world);
        let observation = crate::task::observation::observe(&model.task.cue_table, &next);
        let explanation = decision
            .diagnostics
            .as_ref()
            .and_then(explain)
            .map(|e| e.summary)
            .unwrap_or_default();
        steps.push(ModelStep {
            state: state.clone(),
            action: decision.action,
            observation: observation.clone(),
            p_human_in_need: p_need,
            explanation,
            diagnostics: decision.diagnostics,
        });
        state = next;
        if terminal {
            break;
        }
        let (b, _) = filter.update_with(
            model,
            &belief,
            &decision.action,
            &observation,
            &perturb,
            &mut filt,
        )?;
        belief = project(model, b, &observation);
    }
    Ok(ModelEpisode {
        steps,
        final_state: state,
    })
}
