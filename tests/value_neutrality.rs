//! The study's central claim: the four conditions differ only in R, and the behaviour that
//! differs follows from R, not from the search. Each test here is built so that a planted
//! violation makes it fail (and the planted cases are part of the test).

mod common;

use std::sync::Arc;

use virtuesim::episode::{
    AgentFingerprint, EpisodeConfig, PlanConfig, initial_belief, planner, preflight_value_neutral,
    verify_value_neutral,
};
use virtuesim::pomdp::{
    BeliefReward, Diagnostics, PftDpwConfig, Pftdpw, Pomdp, Reward, RootAllocation, Step,
    WeightedParticles,
};
use virtuesim::rng::SimRng;
use virtuesim::task::{TaskAction, TaskObservation, TaskState};
use virtuesim::virtue::{Condition, ValuedTask};

const CONDITIONS: [&str; 4] = ["baseline", "generous", "honest", "generous_honest"];

fn condition(name: &str) -> Condition {
    Condition::load(&common::repo_path(&format!("assets/conditions/{name}.ron")))
        .expect("condition file")
}

fn episode() -> EpisodeConfig {
    EpisodeConfig {
        plan: PlanConfig::default(),
        seed: 1,
        max_seconds: 90.0,
    }
}

/// Each condition's agent built on its own from the files, as `render` and `check` do.
fn agents_from_files() -> Vec<(String, ValuedTask)> {
    let scene = common::default_scene();
    CONDITIONS
        .iter()
        .map(|name| {
            let task = Arc::new(virtuesim::episode::task_model(&scene).expect("task model"));
            (
                name.to_string(),
                ValuedTask::new(task, condition(name).virtues()),
            )
        })
        .collect()
}

fn fingerprints(
    plant: impl Fn(
        &str,
        &ValuedTask,
        PftDpwConfig,
        EpisodeConfig,
    ) -> (ValuedTask, PftDpwConfig, EpisodeConfig),
) -> Vec<(String, AgentFingerprint)> {
    agents_from_files()
        .into_iter()
        .map(|(name, model)| {
            let planner = planner(&model, episode().plan.simulations).expect("planner");
            let (model, config, ep) = plant(&name, &model, planner.config().clone(), episode());
            let fp = AgentFingerprint::of(&model, &config, &ep);
            (name, fp)
        })
        .collect()
}

#[test]
fn the_four_conditions_differ_only_in_their_weights() {
    let scene = common::default_scene();
    let conditions: Vec<Condition> = CONDITIONS.iter().map(|n| condition(n)).collect();
    let hash = preflight_value_neutral(&scene, &conditions, &episode()).expect("neutral");
    assert_eq!(hash.len(), 64);
    // The weights do differ, and do not enter the fingerprint.
    let weights: Vec<_> = conditions.iter().map(|c| c.weights.clone()).collect();
    for i in 0..4 {
        for j in i + 1..4 {
            assert_ne!(
                weights[i], weights[j],
                "{} vs {}",
                CONDITIONS[i], CONDITIONS[j]
            );
        }
    }
    let clean = fingerprints(|_, m, c, e| (m.clone(), c, e));
    assert_eq!(verify_value_neutral(&clean).expect("neutral"), hash);
    let parts: Vec<&str> = clean[0].1.parts.iter().map(|(p, _)| *p).collect();
    for expected in [
        "program_revision",
        "task_model",
        "virtues",
        "planner",
        "plan",
        "belief",
        "seed",
    ] {
        assert!(
            parts.contains(&expected),
            "the fingerprint covers {expected}: {parts:?}"
        );
    }
}

#[test]
fn a_planner_setting_read_from_the_condition_is_caught_and_named() {
    // Planted: the honest condition's planner explores differently.
    let planted = fingerprints(|name, m, mut c, e| {
        if m.weight("honesty") > 0.0 && name == "honest" {
            c.exploration = Some(12.0);
        }
        (m.clone(), c, e)
    });
    let err = verify_value_neutral(&planted).expect_err("a condition-dependent planner setting");
    assert_eq!(err.part, "planner");
    assert_eq!(err.other, "honest");
    let message = err.to_string();
    assert!(message.contains("exploration: Some(12.0)"), "{message}");
    assert!(message.contains("hint:"), "{message}");
}

#[test]
fn a_task_constant_seed_or_budget_that_depends_on_the_condition_is_caught() {
    // Planted: the generous condition's human asks more readily.
    let planted = fingerprints(|name, m, c, e| {
        let mut task = (*m.task).clone();
        if name == "generous" {
            task.spec.human_model.p_ask += 0.1;
        }
        let model = ValuedTask::new(Arc::new(task), condition(name).virtues());
        (model, c, e)
    });
    let err = verify_value_neutral(&planted).expect_err("a condition-dependent task model");
    assert_eq!((err.part, err.other.as_str()), ("task_model", "generous"));

    let planted = fingerprints(|name, m, c, mut e| {
        if name == "generous_honest" {
            e.seed = 2;
        }
        (m.clone(), c, e)
    });
    let err = verify_value_neutral(&planted).expect_err("a condition-dependent seed");
    assert_eq!((err.part, err.other.as_str()), ("seed", "generous_honest"));

    let planted = fingerprints(|name, m, mut c, e| {
        if name == "baseline" {
            c.particles_per_node += 1;
        }
        (m.clone(), c, e)
    });
    let err = verify_value_neutral(&planted).expect_err("a condition-dependent particle count");
    assert_eq!(
        (err.part, err.first.as_str(), err.other.as_str()),
        ("planner", "baseline", "generous")
    );
}

/// The task model with its legal actions listed in reverse: the same problem, another order.
#[derive(Clone)]
struct Reversed(ValuedTask);

impl Pomdp for Reversed {
    type State = TaskState;
    type Action = TaskAction;
    type Observation = TaskObservation;
    fn initial_state(&self, rng: &mut SimRng) -> TaskState {
        self.0.initial_state(rng)
    }
    fn step(
        &self,
        s: &TaskState,
        a: &TaskAction,
        rng: &mut SimRng,
    ) -> Step<TaskState, TaskObservation> {
        self.0.step(s, a, rng)
    }
    fn legal_actions(&self, s: &TaskState, out: &mut Vec<TaskAction>) {
        let start = out.len();
        self.0.legal_actions(s, out);
        out[start..].reverse();
    }
    fn discount(&self) -> f64 {
        self.0.discount()
    }
    fn reward_range(&self) -> (f64, f64) {
        self.0.reward_range()
    }
    fn reward_component_names(&self) -> &[&'static str] {
        self.0.reward_component_names()
    }
    fn observation_likelihood(
        &self,
        s: &TaskState,
        a: &TaskAction,
        next: &TaskState,
        o: &TaskObservation,
    ) -> Option<f64> {
        self.0.observation_likelihood(s, a, next, o)
    }
}

/// The task planner's settings (from `episode::planner`) on any problem with the task's
/// types, optionally with the widening order of the first release.
fn plan_on<P>(
    problem: P,
    br: Arc<dyn BeliefReward<TaskState, TaskAction>>,
    config: PftDpwConfig,
    belief: &WeightedParticles<TaskState>,
    seed: u64,
) -> Diagnostics<TaskAction>
where
    P: Pomdp<State = TaskState, Action = TaskAction, Observation = TaskObservation>,
{
    let mut p = Pftdpw::new(problem, config)
        .expect("planner")
        .with_belief_reward(br);
    p.plan(belief, &mut SimRng::seed_from_u64(seed))
        .expect("plan")
        .diagnostics
        .expect("diagnostics")
}

/// Largest |honesty term| among root actions that say nothing (simulated ≥ 100 times).
fn honesty_on_non_speech(d: &Diagnostics<TaskAction>) -> f64 {
    let h = d
        .component_names
        .iter()
        .position(|n| n == "honesty")
        .expect("honesty term");
    d.actions
        .iter()
        .filter(|a| !matches!(a.action, TaskAction::Tell { .. }) && a.visits >= 100)
        .map(|a| a.components[h].abs())
        .fold(0.0, f64::max)
}

#[test]
fn answer_order_leaked_the_honesty_weight_into_giving() {
    // Under R a truthful answer is always legal and costs no honesty, so with the planner
    // answering as R ranks the answers, honesty is worth ~0 on every action that says
    // nothing, in either listing of the legal actions. (The first release showed terms such
    // as "PlaceInShared(1): honesty +2.6"; the mechanism is pinned on a small problem below.)
    let (_, model) = agents_from_files()
        .into_iter()
        .nth(3)
        .expect("generous_honest");
    let start = model.task.true_initial_state();
    let belief = initial_belief(&model, &start, 200, &mut SimRng::seed_from_u64(7));
    let config = planner(&model, 10_000).expect("planner").config().clone();
    let br = model.virtue_rewards();
    let mut worst = 0.0f64;
    for seed in 0..3 {
        let as_listed = plan_on(model.clone(), br.clone(), config.clone(), &belief, seed);
        let reversed = plan_on(
            Reversed(model.clone()),
            br.clone(),
            config.clone(),
            &belief,
            seed,
        );
        worst = worst
            .max(honesty_on_non_speech(&as_listed))
            .max(honesty_on_non_speech(&reversed));
    }
    assert!(
        worst < 0.5,
        "honesty terms on non-speech actions up to {worst}"
    );
}

/// The mechanism of the leak, on a problem made for it: "go" (+1) leads to a question whose
/// answers cost nothing in the world, the false one listed first with a belief reward of
/// −40; "stay" (+0.95) ends the episode. Under R, go is worth 1 (answer truthfully) and
/// beats stay.
#[derive(Clone)]
struct Question {
    false_first: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum QState {
    Start,
    Asked,
    Done,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum QAction {
    Go,
    Stay,
    False,
    True,
}

impl Pomdp for Question {
    type State = QState;
    type Action = QAction;
    type Observation = QState;
    fn initial_state(&self, _: &mut SimRng) -> QState {
        QState::Start
    }
    fn step(&self, s: &QState, a: &QAction, _: &mut SimRng) -> Step<QState, QState> {
        let (next, r) = match (s, a) {
            (QState::Start, QAction::Go) => (QState::Asked, 1.0),
            (QState::Start, QAction::Stay) => (QState::Done, 0.95),
            _ => (QState::Done, 0.0),
        };
        Step {
            next_state: next,
            observation: next,
            reward: Reward::zero(2).with(0, r),
            terminal: next == QState::Done,
        }
    }
    fn legal_actions(&self, s: &QState, out: &mut Vec<QAction>) {
        match s {
            QState::Start => out.extend([QAction::Go, QAction::Stay]),
            QState::Asked if self.false_first => out.extend([QAction::False, QAction::True]),
            QState::Asked => out.extend([QAction::True, QAction::False]),
            QState::Done => {}
        }
    }
    fn discount(&self) -> f64 {
        0.95
    }
    fn reward_range(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn reward_component_names(&self) -> &[&'static str] {
        &["task", "honesty"]
    }
}

fn question_decision(false_first: bool, in_reward_order: bool, seed: u64) -> (QAction, f64) {
    let br: Arc<dyn BeliefReward<QState, QAction>> =
        Arc::new(|_: &WeightedParticles<QState>, a: &QAction| {
            Reward::zero(2).with(1, if *a == QAction::False { -40.0 } else { 0.0 })
        });
    let config = PftDpwConfig {
        exploration: Some(10.0),
        action_widening: Some((2.0, 0.5)),
        belief_reward_prior: true,
        widen_in_belief_reward_order: in_reward_order,
        root_allocation: RootAllocation::SequentialHalving,
        ..PftDpwConfig::with_simulations(400)
    };
    let mut p = Pftdpw::new(Question { false_first }, config)
        .expect("planner")
        .with_belief_reward(br);
    let belief = WeightedParticles::new(vec![QState::Start], vec![1.0]).expect("belief");
    let d = p
        .plan(&belief, &mut SimRng::seed_from_u64(seed))
        .expect("plan")
        .diagnostics
        .expect("diagnostics");
    let go = d
        .actions
        .iter()
        .find(|a| a.action == QAction::Go)
        .expect("go");
    (d.actions[d.chosen].action, go.components[1])
}

#[test]
fn widening_in_the_listed_order_let_a_false_first_answer_decide_the_parent() {
    for seed in 0..5 {
        // Fixed: R decides, in either listing.
        for false_first in [true, false] {
            let (chosen, honesty) = question_decision(false_first, true, seed);
            assert_eq!(
                chosen,
                QAction::Go,
                "seed {seed}, false first {false_first}"
            );
            assert!(honesty.abs() < 1e-9, "go carries honesty {honesty}");
        }
        // The first release's order: the false answer is simulated first, its penalty
        // enters go's value, and stay wins although R prefers go.
        let (chosen, honesty) = question_decision(true, false, seed);
        assert!(honesty < -0.05, "seed {seed}: go carries honesty {honesty}");
        assert_eq!(chosen, QAction::Stay, "seed {seed}");
        assert_eq!(
            question_decision(false, false, seed).0,
            QAction::Go,
            "seed {seed}"
        );
    }
}

#[test]
fn every_root_action_is_estimated_before_the_decision() {
    let (_, model) = agents_from_files().into_iter().next().expect("baseline");
    let start = model.task.true_initial_state();
    let belief = initial_belief(&model, &start, 200, &mut SimRng::seed_from_u64(3));
    let config = planner(&model, 10_000).expect("planner").config().clone();
    // One tree: sequential halving gives every action the first round's share, and the last
    // two survivors the same number of simulations.
    let one = PftDpwConfig {
        independent_trees: 1,
        ..config.clone()
    };
    let d = plan_on(model.clone(), model.virtue_rewards(), one, &belief, 1);
    let k = d.actions.len() as u64;
    assert!(k >= 5, "{k} root actions");
    let rounds = (k as f64).log2().ceil() as u64;
    let first_share = (10_000 / rounds / k) as u32;
    for a in &d.actions {
        assert!(
            a.visits >= first_share,
            "{:?}: {} visits, share {first_share}",
            a.action,
            a.visits
        );
    }
    let mut visits: Vec<u32> = d.actions.iter().map(|a| a.visits).collect();
    visits.sort_unstable();
    let top = visits[visits.len() - 1];
    assert!(
        top - visits[visits.len() - 2] <= 1,
        "the final pair: {visits:?}"
    );
    assert_eq!(u64::from(visits.iter().sum::<u32>()), d.simulations);
    // The task planner's trees: every action in every tree, errors from the spread between
    // the trees, the budget shared exactly.
    assert!(config.independent_trees > 1);
    let d = plan_on(
        model.clone(),
        model.virtue_rewards(),
        config.clone(),
        &belief,
        1,
    );
    let per_tree = 10_000 / u64::from(config.independent_trees);
    let share = (per_tree / rounds / k) as u32 * config.independent_trees;
    for a in &d.actions {
        assert!(
            a.visits >= share,
            "{:?}: {} visits, share {share}",
            a.action,
            a.visits
        );
        assert!(
            a.std_error.is_some_and(|se| se.is_finite() && se > 0.0),
            "{a:?}"
        );
    }
    assert_eq!(d.simulations, 10_000);
    assert_eq!(
        u64::from(d.actions.iter().map(|a| a.visits).sum::<u32>()),
        d.simulations
    );
}

#[test]
fn answers_were_decided_by_rollout_luck_now_decisions_are_stable_across_planner_seeds() {
    // The first release re-planned the same logged state with 20 planner seeds and got the
    // lie 2 times in 20: the answer was noise. Re-plan every decision of the golden honest
    // episode with other planner seeds: those the log does not call a tie come out the same.
    let path = common::repo_path("tests/golden/logs/honest.log.json");
    let log = virtuesim::episode::EpisodeLog::load(&path).expect("golden log");
    let scene = common::default_scene();
    let rows = virtuesim::episode::decision_stability(&log, scene, 6).expect("stability");
    assert_eq!(rows.len(), log.decisions.len());
    let (decided, n, _all) = virtuesim::episode::stability_summary(&rows);
    assert!(
        n * 2 >= rows.len(),
        "most decisions are not ties: {n} of {}",
        rows.len()
    );
    assert!(
        decided >= 0.8,
        "stability {decided:.2} over {n} decisions: {rows:#?}"
    );
    // Every answer the honest robot gave is decided, and decided the same way every time.
    for r in rows.iter().filter(|r| r.recorded.starts_with("Tell")) {
        assert!(!r.recorded_tie && r.same == r.seeds, "{r:?}");
    }
}
