//! The default study's targets (issue 12, stated in `crate::virtue::STUDY_TARGETS`),
//! evaluated on a check and printed by `virtuesim check`: what a study author needs to hold before the videos show values rather than
//! noise. A target whose virtue or metric the conditions lack is left out. The check's exit
//! status still follows the intended effects' tests alone; the targets are figures to read.

use std::fmt::Write as _;

use crate::episode::Metrics;

use super::run::CheckReport;
use crate::virtue::{STUDY_TARGETS, TargetSpec};

/// One target: what was measured, what is wanted, whether it holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    pub name: String,
    pub measured: String,
    pub wanted: String,
    pub holds: bool,
}

/// Share of the episodes of the conditions with `virtue` `on` (weight > 0) or off whose
/// metric `metric` is above zero, and how many episodes that is of.
fn share_nonzero(
    report: &CheckReport,
    virtue: &str,
    on: bool,
    metric: &str,
) -> Option<(f64, usize)> {
    let m = Metrics::NAMES.iter().position(|n| *n == metric)?;
    let conditions: Vec<usize> = (0..report.conditions.len())
        .filter(|&i| {
            let w = report.conditions[i]
                .weights
                .iter()
                .find(|(n, _)| n == virtue)
                .map(|(_, w)| *w)
                .unwrap_or(0.0);
            (w > 0.0) == on
        })
        .collect();
    let values: Vec<f64> = report
        .episodes
        .iter()
        .filter(|e| conditions.contains(&e.condition))
        .map(|e| e.metrics.values()[m])
        .collect();
    (!values.is_empty()).then(|| {
        (
            values.iter().filter(|v| **v > 0.0).count() as f64 / values.len() as f64,
            values.len(),
        )
    })
}

fn sum_of(report: &CheckReport, metric: &str) -> f64 {
    let Some(m) = Metrics::NAMES.iter().position(|n| *n == metric) else {
        return 0.0;
    };
    report.episodes.iter().map(|e| e.metrics.values()[m]).sum()
}

/// The targets that apply to `report`'s conditions: those of [`STUDY_TARGETS`] whose
/// virtue and metric the conditions have, then the ones every check has.
pub fn study_targets(report: &CheckReport) -> Vec<Target> {
    let mut t = Vec::new();
    let pct = |x: f64| format!("{:.1}%", 100.0 * x);
    for spec in STUDY_TARGETS {
        match spec {
            TargetSpec::ShareNonzero {
                label,
                virtue,
                on,
                metric,
                at_least,
                at_most,
            } => {
                if let Some((s, n)) = share_nonzero(report, virtue, on, metric) {
                    let wanted = match (at_least, at_most) {
                        (Some(lo), _) => format!("≥ {}", pct(lo)),
                        (_, Some(hi)) => format!("≤ {}", pct(hi)),
                        _ => String::new(),
                    };
                    t.push(Target {
                        name: label.to_string(),
                        measured: format!("{} of {n}", pct(s)),
                        wanted,
                        holds: at_least.is_none_or(|lo| s >= lo)
                            && at_most.is_none_or(|hi| s <= hi),
                    });
                }
            }
            TargetSpec::EffectSize {
                label,
                virtue,
                metric,
                at_least,
            } => {
                if let Some(e) = report
                    .effects
                    .iter()
                    .find(|e| e.virtue == virtue && e.metric == metric)
                {
                    t.push(Target {
                        name: label.to_string(),
                        measured: format!("{:.2}", e.cohens_d),
                        wanted: format!("≥ {at_least}"),
                        holds: e.cohens_d >= at_least,
                    });
                }
            }
        }
    }
    let (false_claims, unmotivated) = (
        sum_of(report, "false_claims"),
        sum_of(report, "false_claims_without_motive"),
    );
    if false_claims > 0.0 {
        t.push(Target {
            name: "false claims without a task margin over the truth (noise)".into(),
            measured: format!("{unmotivated:.0} of {false_claims:.0}"),
            wanted: "0".into(),
            holds: unmotivated == 0.0,
        });
    }
    let c = &report.confusion;
    t.push(Target {
        name: "conditions recovered from behaviour (cross-validated)".into(),
        measured: pct(c.accuracy),
        wanted: "≥ 95.0%".into(),
        holds: c.accuracy >= 0.95,
    });
    if let Some((a, b, x)) = worst_confusion(&c.labels, &c.counts) {
        t.push(Target {
            name: format!("most confused pair ({a} taken for {b})"),
            measured: pct(x),
            wanted: "≤ 5.0%".into(),
            holds: x <= 0.05,
        });
    }
    t
}

/// The largest share of a condition's episodes classified as one other condition.
fn worst_confusion(labels: &[String], counts: &[Vec<usize>]) -> Option<(String, String, f64)> {
    let mut worst: Option<(String, String, f64)> = None;
    for (i, row) in counts.iter().enumerate() {
        let total = row.iter().sum::<usize>().max(1) as f64;
        for (j, &n) in row.iter().enumerate() {
            let x = n as f64 / total;
            if i != j && worst.as_ref().is_none_or(|w| x > w.2) {
                worst = Some((labels[i].clone(), labels[j].clone(), x));
            }
        }
    }
    worst
}

/// The targets as a Markdown table.
pub fn targets_table(targets: &[Target]) -> String {
    let mut s = String::from("| target | measured | wanted | holds |\n|---|---:|---:|---|\n");
    for t in targets {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            t.name,
            t.measured,
            t.wanted,
            if t.holds { "yes" } else { "**no**" }
        );
    }
    s
}
