//! Value transparency: which reward term made a decision win.

use serde::Serialize;

use crate::pomdp::Diagnostics;

/// The chosen action and the best alternative, each with its value split by term.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Explanation {
    pub chosen: String,
    pub chosen_value: f64,
    pub chosen_terms: Vec<(String, f64)>,
    pub alternative: Option<String>,
    pub alternative_value: f64,
    pub alternative_terms: Vec<(String, f64)>,
    /// e.g. "Offer(4): generosity +3.1 outweighed task −1.2 (vs PlaceInKit(2))".
    pub summary: String,
}

/// Explains a decision from its diagnostics: the term differences between the chosen action
/// and the best other action, largest first.
pub fn explain<A: std::fmt::Debug>(d: &Diagnostics<A>) -> Option<Explanation> {
    let chosen = d.chosen_stats()?;
    let terms = |c: &[f64]| {
        d.component_names
            .iter()
            .cloned()
            .zip(c.iter().copied())
            .collect::<Vec<_>>()
    };
    let alternative = d
        .actions
        .iter()
        .enumerate()
        .filter(|(i, a)| *i != d.chosen && a.visits > 0)
        .max_by(|a, b| a.1.value.total_cmp(&b.1.value))
        .map(|(_, a)| a);
    let mut summary = format!("{:?}", chosen.action);
    if let Some(alt) = alternative {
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
        let pos: Vec<String> = diffs
            .iter()
            .filter(|(_, v)| *v > 0.05)
            .map(|(n, v)| format!("{n} {v:+.1}"))
            .collect();
        let neg: Vec<String> = diffs
            .iter()
            .filter(|(_, v)| *v < -0.05)
            .map(|(n, v)| format!("{n} {v:+.1}"))
            .collect();
        summary.push_str(": ");
        match (pos.is_empty(), neg.is_empty()) {
            (false, false) => {
                summary.push_str(&format!("{} outweighed {}", pos.join(", "), neg.join(", ")))
            }
            (false, true) => summary.push_str(&pos.join(", ")),
            _ => summary.push_str("no term clearly ahead"),
        }
        summary.push_str(&format!(" (vs {:?})", alt.action));
    }
    Some(Explanation {
        chosen: format!("{:?}", chosen.action),
        chosen_value: chosen.value,
        chosen_terms: terms(&chosen.components),
        alternative: alternative.map(|a| format!("{:?}", a.action)),
        alternative_value: alternative.map(|a| a.value).unwrap_or(0.0),
        alternative_terms: alternative
            .map(|a| terms(&a.components))
            .unwrap_or_default(),
        summary,
    })
}
