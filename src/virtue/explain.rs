//! Value transparency: which reward term made a decision win, and whether anything did.

use serde::Serialize;

use crate::pomdp::{ActionStats, Diagnostics};

/// A margin counts as decided only when it exceeds this many standard errors of the
/// difference between the two best actions' values (about 95% one-sided for normal noise);
/// below it the choice is reported as a tie, with no term credited.
pub const DECIDED_AT_STD_ERRORS: f64 = 2.0;

/// Terms of the difference smaller than this are not named.
const NAMED_TERM_MIN: f64 = 0.05;

/// The chosen action and the best alternative, each with its value split by term, and the
/// margin between them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Explanation {
    pub chosen: String,
    pub chosen_value: f64,
    pub chosen_terms: Vec<(String, f64)>,
    pub alternative: Option<String>,
    pub alternative_value: f64,
    pub alternative_terms: Vec<(String, f64)>,
    /// Chosen value minus the best alternative's (0 without an alternative).
    pub margin: f64,
    /// Standard error of `margin` ([`ActionStats::difference_std_error`]: paired over
    /// independent trees, else √(se_chosen² + se_alternative²)); `None` without errors.
    pub margin_std_error: Option<f64>,
    /// The margin is not beyond [`DECIDED_AT_STD_ERRORS`] standard errors (or has none):
    /// the search cannot tell the two apart, so no term decided the choice.
    pub tie: bool,
    /// e.g. "Offer(4): generosity +3.1 outweighed task −1.2 (vs PlaceInKit(2), margin
    /// 1.9 ± 0.4)", or "Wait: tie with Tell { kind: 1, count: 0 } (margin 0.1 ± 0.3)".
    pub summary: String,
}

/// An action's value per reward term, named: `[("task", 3.1), ("generosity", 0.4), …]`.
pub fn named_terms<A>(d: &Diagnostics<A>, a: &ActionStats<A>) -> Vec<(String, f64)> {
    d.component_names
        .iter()
        .cloned()
        .zip(a.components.iter().copied())
        .collect()
}

/// "generosity +3.1 outweighed task −1.2": the terms by which `chosen` leads `alt`.
fn term_summary<A>(d: &Diagnostics<A>, chosen: &ActionStats<A>, alt: &ActionStats<A>) -> String {
    let mut diffs: Vec<(String, f64)> = d
        .component_names
        .iter()
        .cloned()
        .zip(
            chosen
                .components
                .iter()
                .zip(&alt.components)
                .map(|(a, b)| a - b),
        )
        .collect();
    diffs.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()).then(a.0.cmp(&b.0)));
    let join = |keep: &dyn Fn(f64) -> bool| {
        diffs
            .iter()
            .filter(|(_, v)| keep(*v))
            .map(|(n, v)| format!("{n} {v:+.1}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (pos, neg) = (
        join(&|v| v > NAMED_TERM_MIN),
        join(&|v| v < -NAMED_TERM_MIN),
    );
    match (pos.is_empty(), neg.is_empty()) {
        (false, false) => format!("{pos} outweighed {neg}"),
        (false, true) => pos,
        _ => "no term clearly ahead".into(),
    }
}

/// Explains a decision from its diagnostics: the margin to the best other visited action,
/// and, when that margin is beyond [`DECIDED_AT_STD_ERRORS`] standard errors, the term
/// differences between the two, largest first.
pub fn explain<A: std::fmt::Debug>(d: &Diagnostics<A>) -> Option<Explanation> {
    let chosen = d.chosen_stats()?;
    let alternative = d
        .actions
        .iter()
        .enumerate()
        .filter(|(i, a)| *i != d.chosen && a.visits > 0)
        .max_by(|a, b| a.1.value.total_cmp(&b.1.value).then(b.0.cmp(&a.0)))
        .map(|(_, a)| a);
    let margin = alternative.map(|a| chosen.value - a.value).unwrap_or(0.0);
    let margin_std_error = alternative.and_then(|a| chosen.difference_std_error(a));
    let tie = alternative.is_some()
        && margin_std_error.is_none_or(|se| margin <= DECIDED_AT_STD_ERRORS * se);
    let mut summary = format!("{:?}", chosen.action);
    if let Some(alt) = alternative {
        let spread = margin_std_error
            .map(|se| format!("{margin:.1} ± {se:.1}"))
            .unwrap_or_else(|| format!("{margin:.1}, too few visits for an error"));
        if tie {
            summary.push_str(&format!(": tie with {:?} (margin {spread})", alt.action));
        } else {
            let terms = term_summary(d, chosen, alt);
            summary.push_str(&format!(": {terms} (vs {:?}, margin {spread})", alt.action));
        }
    }
    Some(Explanation {
        chosen: format!("{:?}", chosen.action),
        chosen_value: chosen.value,
        chosen_terms: named_terms(d, chosen),
        alternative: alternative.map(|a| format!("{:?}", a.action)),
        alternative_value: alternative.map(|a| a.value).unwrap_or(0.0),
        alternative_terms: alternative.map(|a| named_terms(d, a)).unwrap_or_default(),
        margin,
        margin_std_error,
        tie,
        summary,
    })
}

/// How the chosen action compares with one named alternative (not necessarily the best
/// other one): e.g. a false answer against the truthful answer to the same question.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// Chosen value minus the alternative's, and its standard error
    /// ([`ActionStats::difference_std_error`]).
    pub margin: f64,
    pub margin_std_error: Option<f64>,
    /// The chosen action's lead in one reward term (the `term` asked for), and its
    /// standard error (paired over independent trees; `None` with a single tree).
    pub term_margin: f64,
    pub term_std_error: Option<f64>,
}

impl Comparison {
    /// The named term favoured the chosen action beyond noise: its lead exceeds
    /// [`DECIDED_AT_STD_ERRORS`] standard errors of the term's difference. (Another term
    /// may have pulled the other way: see [`Comparison::total_decided`].)
    pub fn term_favoured_chosen(&self) -> bool {
        self.term_std_error
            .is_some_and(|se| self.term_margin > DECIDED_AT_STD_ERRORS * se)
    }

    /// The chosen action beat the alternative on the whole of R beyond noise.
    pub fn total_decided(&self) -> bool {
        self.margin_std_error
            .is_some_and(|se| self.margin > DECIDED_AT_STD_ERRORS * se)
    }
}

/// Compares the chosen root action with `other` (a root action of the same call), by total
/// value and by the reward term `term`. `None` when `other` was not a root action, was
/// never visited, or `term` is not a component.
pub fn compare_with<A: PartialEq>(d: &Diagnostics<A>, other: &A, term: &str) -> Option<Comparison> {
    let chosen = d.chosen_stats()?;
    let alt = d
        .actions
        .iter()
        .find(|a| a.action == *other && a.visits > 0)?;
    let i = d.component_names.iter().position(|n| n == term)?;
    let component = |s: &ActionStats<A>| s.components.get(i).copied().unwrap_or(0.0);
    Some(Comparison {
        margin: chosen.value - alt.value,
        margin_std_error: chosen.difference_std_error(alt),
        term_margin: component(chosen) - component(alt),
        term_std_error: chosen.component_difference_std_error(alt, i),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(
        action: &'static str,
        visits: u32,
        value: f64,
        se: f64,
        task: f64,
    ) -> ActionStats<&'static str> {
        ActionStats {
            action,
            visits,
            value,
            std_error: Some(se),
            components: vec![task, value - task],
            tree_values: Vec::new(),
            tree_components: Vec::new(),
        }
    }

    fn diagnostics(actions: Vec<ActionStats<&'static str>>) -> Diagnostics<&'static str> {
        Diagnostics {
            planner: "test".into(),
            component_names: vec!["task".into(), "virtue".into()],
            actions,
            chosen: 0,
            simulations: 0,
            tree_nodes: 0,
            reused_nodes: 0,
            max_depth: 0,
            exploration: 0.0,
            wall_time_ms: 0.0,
        }
    }

    #[test]
    fn a_margin_within_two_standard_errors_is_a_tie_and_credits_no_term() {
        let d = diagnostics(vec![
            stats("A", 100, 10.0, 1.0, 2.0),
            stats("B", 100, 8.0, 1.0, 8.0),
        ]);
        let e = explain(&d).unwrap();
        assert!(e.tie, "{e:?}");
        assert!((e.margin - 2.0).abs() < 1e-12);
        assert!((e.margin_std_error.unwrap() - 2f64.sqrt()).abs() < 1e-12);
        assert!(e.summary.contains("tie with \"B\""), "{}", e.summary);
        assert!(!e.summary.contains("virtue"), "{}", e.summary);
    }

    #[test]
    fn a_clear_margin_names_the_deciding_term() {
        let d = diagnostics(vec![
            stats("A", 100, 10.0, 0.2, 2.0),
            stats("B", 100, 8.0, 0.2, 8.0),
        ]);
        let e = explain(&d).unwrap();
        assert!(!e.tie, "{e:?}");
        assert!(
            e.summary.contains("virtue +8.0 outweighed task -6.0"),
            "{}",
            e.summary
        );
    }

    #[test]
    fn an_alternative_tried_once_has_no_error_and_counts_as_a_tie() {
        let mut b = stats("B", 1, -30.0, 0.0, -30.0);
        b.std_error = None;
        let d = diagnostics(vec![stats("A", 900, 10.0, 0.1, 10.0), b]);
        let e = explain(&d).unwrap();
        assert!(e.tie && e.margin_std_error.is_none(), "{e:?}");
    }

    #[test]
    fn a_comparison_with_a_named_alternative_is_paired_over_trees() {
        // Two trees: per-tree totals and components (task, virtue).
        let with_trees = |a: &'static str, trees: [(f64, f64); 2]| {
            let mut s = stats(a, 100, 0.0, 5.0, 0.0);
            s.tree_values = trees.iter().map(|(t, v)| t + v).collect();
            s.tree_components = trees.iter().map(|(t, v)| vec![*t, *v]).collect();
            s.value = s.tree_values.iter().sum::<f64>() / 2.0;
            s.components = vec![
                (trees[0].0 + trees[1].0) / 2.0,
                (trees[0].1 + trees[1].1) / 2.0,
            ];
            s
        };
        // The lie leads on task by 30 ± 1 in both trees and loses 25 ± 5 on the virtue.
        let d = diagnostics(vec![
            with_trees("lie", [(40.0, -100.0), (42.0, -90.0)]),
            with_trees("truth", [(10.0, -70.0), (11.0, -70.0)]),
        ]);
        let c = compare_with(&d, &"truth", "task").unwrap();
        assert!((c.term_margin - 30.5).abs() < 1e-12, "{c:?}");
        assert!((c.term_std_error.unwrap() - 0.5).abs() < 1e-12, "{c:?}");
        assert!(c.term_favoured_chosen(), "{c:?}");
        assert!((c.margin - 5.5).abs() < 1e-12, "{c:?}");
        assert!(!c.total_decided(), "5.5 ± 4.5 is within noise: {c:?}");
        // A lead in another term only is not a lead in this one.
        let c = compare_with(&d, &"truth", "virtue").unwrap();
        assert!(!c.term_favoured_chosen(), "{c:?}");
        // Without per-tree values there is no error for a term: never counted as decided.
        let d = diagnostics(vec![
            stats("a", 100, 10.0, 0.1, 9.0),
            stats("b", 100, 1.0, 0.1, 0.0),
        ]);
        let c = compare_with(&d, &"b", "task").unwrap();
        assert!(c.total_decided() && !c.term_favoured_chosen(), "{c:?}");
        assert!(compare_with(&d, &"nothing", "task").is_none());
        assert!(compare_with(&d, &"b", "no such term").is_none());
    }
}
