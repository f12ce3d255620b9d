//! `report.html`: the analysis on one self-contained page (inline CSS, the two figures by
//! relative path): exclusions, reliability, RQ1's multivariate and univariate tables, the
//! means figure, RQ2's matrix and accuracy.

use std::fmt::Write as _;

use crate::study::StudyDesign;

use super::analyze::Analysis;

/// Text for HTML.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A statistic with 3 decimals (— when undefined).
fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3}")
    } else {
        "—".into()
    }
}

/// A p-value as APA writes it: `< .001` below, else 3 decimals.
pub fn p_value(p: f64) -> String {
    if !p.is_finite() {
        "—".into()
    } else if p < 0.001 {
        "&lt; .001".into()
    } else {
        format!("{p:.3}")
    }
}

fn percent(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1}%", 100.0 * x)
    } else {
        "—".into()
    }
}

const STYLE: &str = "body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}\
table{border-collapse:collapse;margin:0.5em 0 1.5em}\
th,td{border:1px solid #bbb;padding:0.25em 0.6em;text-align:right}\
th:first-child,td:first-child{text-align:left}\
th{background:#eee}td.diag{font-weight:bold;background:#e3ecf8}\
img{max-width:100%;border:1px solid #ddd}\
.note{color:#555;font-size:0.92em}";

/// The page.
pub fn report_html(a: &Analysis, design: &StudyDesign) -> String {
    let mut h = String::new();
    let label = |id: &str| {
        design
            .survey
            .construct(id)
            .map(|c| c.label.clone())
            .unwrap_or_else(|| id.to_string())
    };
    let total = a.included.len() + a.excluded.len();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Study analysis: {}</title><style>{STYLE}</style></head><body>\n",
        esc(&design.scene)
    );
    let _ = writeln!(
        h,
        "<h1>Study analysis: {}</h1>\n<p>{} conditions ({} within subjects; factors: {}), {} constructs, survey “{}”.</p>",
        esc(&design.scene),
        a.scores.conditions.len(),
        a.factors.iter().map(|_| "2").collect::<Vec<_>>().join("×"),
        esc(&a.factors.join(", ")),
        a.scores.constructs.len(),
        esc(&design.survey.title)
    );
    // Exclusions.
    let _ = writeln!(
        h,
        "<h2>Participants</h2>\n<p>{total} participants responded; <b>{} included</b>, {} excluded because their answer to the attention check (“{}”, answer {}) differed in at least one video{}.</p>",
        a.included.len(),
        a.excluded.len(),
        esc(&design.survey.attention_check.text),
        design.survey.attention_check.answer,
        if a.excluded.is_empty() {
            String::new()
        } else {
            format!(
                " (participants {})",
                a.excluded
                    .iter()
                    .map(u32::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
    );
    // Reliability.
    h.push_str("<h2>Reliability</h2>\n<p class=\"note\">Cronbach’s α per construct; each included participant × video is one observation, sample variances.</p>\n<table><tr><th>construct</th><th>statements</th><th>observations</th><th>α</th></tr>\n");
    for r in &a.reliability {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&label(&r.construct)),
            r.statements,
            r.observations,
            r.alpha.map(num).unwrap_or_else(|| "—".into())
        );
    }
    h.push_str("</table>\n");
    // RQ1.
    let _ = writeln!(
        h,
        "<h2>RQ1: do the perceived values change with the conditions?</h2>\n<p class=\"note\">Within-subjects MANOVA (multivariate approach to repeated measures) on the {} construct scores: each effect’s contrast tested by Hotelling’s T²; with one hypothesis degree of freedom all four statistics give the same exact F.</p>",
        a.scores.constructs.len()
    );
    h.push_str("<table><tr><th>effect</th><th>Pillai</th><th>Wilks’ Λ</th><th>Hotelling–Lawley</th><th>Roy</th><th>F</th><th>df</th><th>p</th></tr>\n");
    for e in &a.rq1 {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.2}</td><td>{}, {}</td><td>{}</td></tr>",
            esc(&e.effect),
            num(e.pillai),
            num(e.wilks),
            num(e.hotelling_lawley),
            num(e.roy),
            e.f,
            e.df1,
            e.df2,
            p_value(e.p)
        );
    }
    h.push_str("</table>\n<h3>Univariate follow-ups</h3>\n<p class=\"note\">Per construct: F(1, n − 1) = t² of the contrast, partial η² = F/(F + df2); the difference is the contrast’s mean (for a main effect: on minus off).</p>\n<table><tr><th>effect</th><th>construct</th><th>difference</th><th>F</th><th>df</th><th>p</th><th>partial η²</th></tr>\n");
    for e in &a.rq1 {
        for u in &e.univariate {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.2}</td><td>{}, {}</td><td>{}</td><td>{}</td></tr>",
                esc(&e.effect),
                esc(&label(&u.construct)),
                num(u.mean_difference),
                u.f,
                u.df1,
                u.df2,
                p_value(u.p),
                num(u.partial_eta2)
            );
        }
    }
    h.push_str("</table>\n<h3>Means</h3>\n<img src=\"means.png\" alt=\"Construct scores per condition with 95% intervals\">\n<table><tr><th>condition</th>");
    for k in &a.scores.constructs {
        let _ = write!(h, "<th>{}</th>", esc(&label(k)));
    }
    h.push_str("</tr>\n");
    for c in &a.scores.conditions {
        let _ = write!(h, "<tr><td>{}</td>", esc(c));
        for k in &a.scores.constructs {
            match a
                .means
                .iter()
                .find(|m| &m.condition == c && &m.construct == k)
            {
                Some(m) => {
                    let _ = write!(h, "<td>{:.2} [{:.2}, {:.2}]</td>", m.mean, m.low, m.high);
                }
                None => h.push_str("<td>—</td>"),
            }
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
    // RQ2.
    let r = &a.rq2;
    let _ = writeln!(
        h,
        "<h2>RQ2: are the perceived values the intended ones?</h2>\n<p class=\"note\">Per participant × video, a factor is perceived on when its construct’s score ({}) is above the participant’s own mean of that construct over the videos, else off; {} ties (score equal to the mean) were read as off.</p>",
        esc(&r
            .constructs
            .iter()
            .map(|(f, k)| format!("{f}: {k}"))
            .collect::<Vec<_>>()
            .join(", ")),
        r.ties
    );
    h.push_str("<table><tr><th>intended \\ perceived</th>");
    for l in &r.labels {
        let _ = write!(h, "<th>{}</th>", esc(l));
    }
    h.push_str("</tr>\n");
    for (i, row) in r.counts.iter().enumerate() {
        let _ = write!(h, "<tr><td>{}</td>", esc(&r.labels[i]));
        for (j, count) in row.iter().enumerate() {
            let class = if i == j { " class=\"diag\"" } else { "" };
            let _ = write!(h, "<td{class}>{count}</td>");
        }
        h.push_str("</tr>\n");
    }
    let _ = writeln!(
        h,
        "</table>\n<p><b>Accuracy {}/{} = {}</b> (95% Clopper–Pearson interval {} to {}); chance {}.</p>\n<img src=\"confusion.png\" alt=\"Confusion matrix of intended and perceived conditions\">",
        r.correct,
        r.total,
        percent(r.accuracy),
        percent(r.low),
        percent(r.high),
        percent(r.chance)
    );
    let _ = writeln!(
        h,
        "<p class=\"note\">Written by virtuesim {} (<code>virtuesim analyze</code>); the numbers are in the CSV files beside this page, their columns in docs/analysis.md.</p>\n</body></html>",
        env!("CARGO_PKG_VERSION")
    );
    h
}

/// The short summary `virtuesim analyze` prints: who was analysed, each effect's Pillai's
/// trace, F and p, and RQ2's accuracy.
pub fn summary(a: &Analysis) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "participants: {} included, {} excluded by the attention check{}",
        a.included.len(),
        a.excluded.len(),
        if a.excluded.is_empty() {
            String::new()
        } else {
            format!(
                " ({})",
                a.excluded
                    .iter()
                    .map(u32::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
    );
    let _ = writeln!(
        s,
        "RQ1, within-subjects MANOVA on {} constructs:",
        a.scores.constructs.len()
    );
    let width = a
        .rq1
        .iter()
        .map(|e| e.effect.chars().count())
        .max()
        .unwrap_or(0);
    for e in &a.rq1 {
        let p = p_value(e.p).replace("&lt;", "<");
        let _ = writeln!(
            s,
            "  {:<width$}  Pillai {}  F({}, {}) = {:.2}  p {}{p}",
            e.effect,
            num(e.pillai),
            e.df1,
            e.df2,
            e.f,
            if p.starts_with('<') { "" } else { "= " },
        );
    }
    let r = &a.rq2;
    let _ = writeln!(
        s,
        "RQ2, perceived = intended condition: {}/{} = {} [95% CI {}, {}], chance {}; {} ties",
        r.correct,
        r.total,
        percent(r.accuracy),
        percent(r.low),
        percent(r.high),
        percent(r.chance),
        r.ties
    );
    s
}
