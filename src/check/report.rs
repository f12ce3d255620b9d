//! The check's tables: printed (Markdown), and written as CSV.

use std::fmt::Write as _;

use crate::episode::{Metrics, id_columns, id_fields};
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
                    "untestable (too few differing episodes for p < 0.05, or no condition on or off)".into(),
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
            "\nnearest centroid on metrics scaled by their within-condition spread, {}-fold cross-validation: accuracy {:.1}% (chance {:.1}%)",
            c.folds,
            100.0 * c.accuracy,
            100.0 * c.chance()
        );
        s
    }

    /// Per condition and metric: n, mean, sd, 95% interval (CSV).
    pub fn summary_csv(&self) -> String {
        let ids = self.id_columns();
        let seeds = format!(
            "{}-{}",
            self.options.first_seed,
            self.options.first_seed + self.options.seeds.saturating_sub(1)
        );
        let mut s = format!("{},metric,n,mean,sd,ci95_low,ci95_high\n", ids.join(","));
        for c in &self.conditions {
            let id = id_fields(&ids, &self.scene, &seeds, &c.name, &c.weights).join(",");
            for (name, m) in Metrics::NAMES.iter().zip(&c.metrics) {
                let _ = writeln!(
                    s,
                    "{id},{name},{},{:.4},{:.4},{:.4},{:.4}",
                    m.n, m.mean, m.sd, m.low, m.high
                );
            }
        }
        s
    }

    /// One row per episode (CSV): the columns that name it, then metrics.csv's metrics in
    /// its coding (counts as integers, a kit never completed empty).
    pub fn episodes_csv(&self) -> String {
        let ids = self.id_columns();
        let mut s = format!("{},{}\n", ids.join(","), Metrics::NAMES.join(","));
        for e in &self.episodes {
            let Some(c) = self.conditions.get(e.condition) else {
                continue;
            };
            let mut row = id_fields(&ids, &self.scene, &e.seed.to_string(), &c.name, &c.weights);
            row.extend(e.metrics.csv_fields());
            let _ = writeln!(s, "{}", row.join(","));
        }
        s
    }

    fn id_columns(&self) -> Vec<String> {
        id_columns(self.conditions.iter().map(|c| c.weights.as_slice()))
    }
}
