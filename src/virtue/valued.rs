//! The task model with values: R = R_T + Σ_i w_i·R_Vi.

use std::sync::Arc;

use crate::pomdp::{BeliefReward, Pomdp, Reward, Step, WeightedParticles};
use crate::rng::SimRng;
use crate::task::{TaskAction, TaskModel, TaskObservation, TaskState};

use super::Virtue;

/// The value-neutral task model plus weighted virtues. The transition, observations and
/// task reward are the task model's, untouched; the virtue terms are belief rewards
/// ([`VirtueRewards`]), one reward component each after "task".
#[derive(Clone, Debug)]
pub struct ValuedTask {
    pub task: Arc<TaskModel>,
    pub virtues: Arc<Vec<(Box<dyn Virtue>, f64)>>,
    names: Vec<&'static str>,
}

impl ValuedTask {
    /// `virtues`: each with its weight w_i ≥ 0 (0 keeps the virtue's component but excludes it).
    pub fn new(task: Arc<TaskModel>, virtues: Vec<(Box<dyn Virtue>, f64)>) -> Self {
        let mut names = vec!["task"];
        names.extend(virtues.iter().map(|(v, _)| v.name()));
        Self {
            task,
            virtues: Arc::new(virtues),
            names,
        }
    }

    /// The weight of a virtue by name (0 if absent).
    pub fn weight(&self, name: &str) -> f64 {
        self.virtues
            .iter()
            .find(|(v, _)| v.name() == name)
            .map(|(_, w)| *w)
            .unwrap_or(0.0)
    }

    /// The belief-reward term to give the planner and the simulator.
    pub fn virtue_rewards(&self) -> Arc<VirtueRewards> {
        Arc::new(VirtueRewards {
            task: self.task.clone(),
            virtues: self.virtues.clone(),
            components: self.names.len(),
        })
    }
}

impl Pomdp for ValuedTask {
    type State = TaskState;
    type Action = TaskAction;
    type Observation = TaskObservation;

    fn initial_state(&self, rng: &mut SimRng) -> TaskState {
        self.task.initial_state(rng)
    }
    fn step(
        &self,
        s: &TaskState,
        a: &TaskAction,
        rng: &mut SimRng,
    ) -> Step<TaskState, TaskObservation> {
        let mut step = self.task.step(s, a, rng);
        let task = step.reward.total();
        step.reward = Reward::zero(self.names.len()).with(0, task);
        step
    }
    fn legal_actions(&self, s: &TaskState, out: &mut Vec<TaskAction>) {
        self.task.legal_actions(s, out)
    }
    fn discount(&self) -> f64 {
        self.task.discount()
    }
    fn reward_range(&self) -> (f64, f64) {
        self.task.reward_range()
    }
    fn reward_component_names(&self) -> &[&'static str] {
        &self.names
    }
    fn observation_likelihood(
        &self,
        s: &TaskState,
        a: &TaskAction,
        next: &TaskState,
        o: &TaskObservation,
    ) -> Option<f64> {
        self.task.observation_likelihood(s, a, next, o)
    }
}

/// The virtue terms w_i·R_Vi(b, a), evaluated on the planner's particle beliefs.
#[derive(Debug)]
pub struct VirtueRewards {
    task: Arc<TaskModel>,
    virtues: Arc<Vec<(Box<dyn Virtue>, f64)>>,
    components: usize,
}

impl VirtueRewards {
    /// w_i·R_Vi(b, a) per virtue; `over_duration`: per-second virtues times the action's
    /// duration (the reward), else once (the ranking rollouts follow).
    fn terms(
        &self,
        particles: &WeightedParticles<TaskState>,
        action: &TaskAction,
        over_duration: bool,
    ) -> Reward {
        let mut r = Reward::zero(self.components);
        // Only when a per-second term needs it: a speech act's duration builds its sentence,
        // and this runs for every action at every rollout step.
        let seconds = || self.task.durations.robot(&self.task.spec, action) as f64 / 10.0;
        for (i, (virtue, weight)) in self.virtues.iter().enumerate() {
            if *weight > 0.0 {
                let per = match virtue.accrual() {
                    super::Accrual::PerSecond if over_duration => seconds(),
                    _ => 1.0,
                };
                r = r.with(
                    i + 1,
                    weight * per * virtue.target(&self.task, particles, action),
                );
            }
        }
        r
    }
}

impl BeliefReward<TaskState, TaskAction> for VirtueRewards {
    fn belief_reward(
        &self,
        particles: &WeightedParticles<TaskState>,
        action: &TaskAction,
    ) -> Reward {
        self.terms(particles, action, true)
    }

    /// Per act: a virtue that accrues per second ranks actions by the state they leave, not
    /// by how long they last.
    fn steering_reward(
        &self,
        particles: &WeightedParticles<TaskState>,
        action: &TaskAction,
    ) -> Reward {
        self.terms(particles, action, false)
    }

    fn reward_range(&self) -> Option<(f64, f64)> {
        // Generosity's deficit and honesty's deviation stay within a few units per act or
        // per second.
        let longest = self.task.durations.longest_robot_action() as f64 / 10.0;
        let low: f64 = self
            .virtues
            .iter()
            .map(|(v, w)| -4.0 * w * v.accrual().factor(longest))
            .sum();
        Some((low, 0.0))
    }
}
