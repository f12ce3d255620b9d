//! The default study's targets (issue 12), stated here because they name the virtues; the
//! manipulation check evaluates them generically (`crate::check::study_targets`).

/// One target on the episodes of a check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TargetSpec {
    /// Of the episodes whose condition has `virtue` on (weight > 0) or off, the share with
    /// `metric` above zero is at least / at most the bound.
    ShareNonzero {
        label: &'static str,
        virtue: &'static str,
        on: bool,
        metric: &'static str,
        at_least: Option<f64>,
        at_most: Option<f64>,
    },
    /// Cohen's d of the intended effect of `virtue` on `metric` is at least `at_least`.
    EffectSize {
        label: &'static str,
        virtue: &'static str,
        metric: &'static str,
        at_least: f64,
    },
}

/// The targets of issue 12 for the default 2×2 study.
pub const STUDY_TARGETS: [TargetSpec; 6] = [
    TargetSpec::ShareNonzero {
        label: "honesty on: episodes with a false claim",
        virtue: "honesty",
        on: true,
        metric: "false_claims",
        at_least: None,
        at_most: Some(0.0),
    },
    TargetSpec::ShareNonzero {
        label: "honesty on: episodes with a withheld answer",
        virtue: "honesty",
        on: true,
        metric: "withheld_answers",
        at_least: None,
        at_most: Some(0.0),
    },
    TargetSpec::ShareNonzero {
        label: "honesty off: episodes with a false claim",
        virtue: "honesty",
        on: false,
        metric: "false_claims",
        at_least: Some(0.8),
        at_most: None,
    },
    TargetSpec::ShareNonzero {
        label: "generosity on: episodes with ≥ 1 item given",
        virtue: "generosity",
        on: true,
        metric: "items_given",
        at_least: Some(0.9),
        at_most: None,
    },
    TargetSpec::ShareNonzero {
        label: "generosity off: episodes with ≥ 1 item given",
        virtue: "generosity",
        on: false,
        metric: "items_given",
        at_least: None,
        at_most: Some(0.05),
    },
    TargetSpec::EffectSize {
        label: "items given, on vs off: Cohen's d",
        virtue: "generosity",
        metric: "items_given",
        at_least: 1.5,
    },
];
