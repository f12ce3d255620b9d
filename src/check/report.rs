//! The check's tables: printed (Markdown), and written as CSV.

use std::fmt::Write as _;

use crate::episode::Metrics;
use crate::virtue::Direction;

use super::run::{ALPHA, CheckReport, EffectStatistic};

fn fmt_ci(s: &super::stats::Summary) -> String {
    format!("{:.2} [{:.2}, {:.2}]", s.mean, s.low, s.high)
}

impl CheckReport {
    /// Per condition, every metric's mean and 95% interval (Markdown).
    pub fn metrics_table(&self) -> String {
        let mut s = String::from("| metric |");
        for c in &self.conditions {
            let _ = write!(s, " {} |", c.name);
        }
        s.push_str("\n|---|");
        for _ in &self.conditions {
            s.push_str("---:|");
        }
        s.push('\n');
        for (m, name) in Metrics::NAMES.iter().enumerate() {
            let _ = write!(s, "| {name} |");
            for c in &self.conditions {
                let _ = write!(s, " {} |", fmt_ci(&c.metrics[m]));
            }
            s.push('\n');
        }
        s
    }

    /// The intended effects and their tests (Markdown).
    pub fn effects_table(&self) -> String {
        let mut s = format!(
            "| virtue | metric | expected | on: mean [95% CI] | off: mean [95% CI] | Cohen's d | test | statistic | z | one-sided p | holds (p < {ALPHA}) |\n|---|---|---|---:|---:|---:|---|---:|---:|---:|---|\n"
        );
        for e in &self.effects {
            let expected = match e.direction {
                Direction::Higher => "higher when on",
                Direction::Lower => "lower when on",
            };
            let (test, stat, z, p, holds) = match &e.test {
                Some(EffectStatistic::Paired { pairs, test }) => (
                    format!(
                        "Wilcoxon signed-rank, seed-paired ({}; {} non-zero pairs)",
                        pairs
                            .iter()
                            .map(|(a, b)| format!("{a} − {b}"))
                            .collect::<Vec<_>>()
                            .join(", "),
                        test.n
                    ),
                    format!("W+ = {:.1}", test.w_plus),
                    format!("{:.2}", test.z),
                    format!("{:.2e}", test.p),
                    if e.holds { "yes" } else { "**no**" }.to_string(),
                ),
                Some(EffectStatistic::Unpaired(t)) => (
                    "Mann–Whitney U, pooled on vs off".to_string(),
                    format!("U = {:.0}", t.u),
                    format!("{:.2}", t.z),
                    format!("{:.2e}", t.p),
                    if e.holds { "yes" } else { "**no**" }.to_string(),
                ),
                None => (
                    "–".into(),
                    "–".into(),
                    "–".into(),
                    "–".into(),
                    "untestable".into(),
                ),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {expected} | {} | {} | {:.2} | {test} | {stat} | {z} | {p} | {holds} |",
                e.virtue,
                e.metric,
                fmt_ci(&e.on_summary),
                fmt_ci(&e.off_summary),
                e.cohens_d
            );
        }
        s
    }

    /// The cross-validated confusion matrix (Markdown; rows: true condition).
    pub fn confusion_table(&self) -> String {
        let c = &self.confusion;
        let mut s = String::from("| true \\ predicted |");
        for l in &c.labels {
            let _ = write!(s, " {l} |");
        }
        s.push_str("\n|---|");
        for _ in &c.labels {
            s.push_str("---:|");
        }
        s.push('\n');
        for (l, row) in c.labels.iter().zip(&c.counts) {
            let _ = write!(s, "| {l} |");
            for n in row {
                let _ = write!(s, " {n} |");
            }
            s.push('\n');
        }
        let _ = writeln!(
            s,
            "\nnearest centroid on standardised metrics, {}-fold cross-validation: accuracy {:.1}% (chance {:.1}%)",
            c.folds,
            100.0 * c.accuracy,
            100.0 * c.chance()
        );
        s
    }

    /// Per condition and metric: n, mean, sd, 95% interval (CSV).
    pub fn summary_csv(&self) -> String {
        let mut s = String::from("condition,metric,n,mean,sd,ci95_low,ci95_high\n");
        for c in &self.conditions {
            for (name, m) in Metrics::NAMES.iter().zip(&c.metrics) {
                let _ = writeln!(
                    s,
                    "{},{name},{},{:.4},{:.4},{:.4},{:.4}",
                    c.name, m.n, m.mean, m.sd, m.low, m.high
                );
            }
        }
        s
    }

    /// One row per episode (CSV), metrics in metrics.csv's order.
    pub fn episodes_csv(&self) -> String {
        let mut s = format!("condition,seed,{}\n", Metrics::NAMES.join(","));
        for e in &self.episodes {
            let name = self
                .conditions
                .get(e.condition)
                .map(|c| c.name.as_str())
                .unwrap_or("?");
            let values: Vec<String> = e
                .metrics
                .values()
                .iter()
                .map(|v| format!("{v:.2}"))
                .collect();
            let _ = writeln!(s, "{name},{},{}", e.seed, values.join(","));
        }
        s
    }
}
