//! The analysis as tidy CSV texts (one header row; numbers in Rust's shortest round-trip
//! form, so that a file read back gives the same bits; an undefined number is an empty cell).
//! Columns: docs/analysis.md.

use std::fmt::Write as _;

use crate::study::StudyDesign;

use super::analyze::Analysis;

/// A number as a CSV cell: empty when it is not finite, in exponent form below 1e-4
/// (p-values), else plain.
pub fn cell(x: f64) -> String {
    if x.is_finite() && x != 0.0 && x.abs() < 1e-4 {
        format!("{x:e}")
    } else if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

/// `scores.csv`: participant, condition, construct, score (included participants only).
pub fn scores_csv(a: &Analysis) -> String {
    let t = &a.scores;
    let mut out = String::from("participant,condition,construct,score\n");
    for (p, participant) in t.participants.iter().enumerate() {
        for (c, condition) in t.conditions.iter().enumerate() {
            for (k, construct) in t.constructs.iter().enumerate() {
                let _ = writeln!(
                    out,
                    "{participant},{condition},{construct},{}",
                    cell(t.scores[p][c][k])
                );
            }
        }
    }
    out
}

/// `reliability.csv`: construct, statements, observations, alpha.
pub fn reliability_csv(a: &Analysis) -> String {
    let mut out = String::from("construct,statements,observations,alpha\n");
    for r in &a.reliability {
        let _ = writeln!(
            out,
            "{},{},{},{}",
            r.construct,
            r.statements,
            r.observations,
            r.alpha.map(cell).unwrap_or_default()
        );
    }
    out
}

/// `rq1_manova.csv`: one row per effect.
pub fn manova_csv(a: &Analysis) -> String {
    let mut out =
        String::from("effect,n,constructs,pillai,wilks,hotelling_lawley,roy,t2,f,df1,df2,p\n");
    for e in &a.rq1 {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            e.effect,
            e.n,
            e.univariate.len(),
            cell(e.pillai),
            cell(e.wilks),
            cell(e.hotelling_lawley),
            cell(e.roy),
            cell(e.t2),
            cell(e.f),
            cell(e.df1),
            cell(e.df2),
            cell(e.p)
        );
    }
    out
}

/// `rq1_univariate.csv`: one row per effect × construct.
pub fn univariate_csv(a: &Analysis) -> String {
    let mut out = String::from("effect,construct,mean_difference,f,df1,df2,p,partial_eta2\n");
    for e in &a.rq1 {
        for u in &e.univariate {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{}",
                e.effect,
                u.construct,
                cell(u.mean_difference),
                cell(u.f),
                cell(u.df1),
                cell(u.df2),
                cell(u.p),
                cell(u.partial_eta2)
            );
        }
    }
    out
}

/// `means.csv`: one row per condition × construct, with the factors' levels.
pub fn means_csv(a: &Analysis, design: &StudyDesign) -> String {
    let mut out = String::from("condition,");
    for f in &a.factors {
        let _ = write!(out, "{f},");
    }
    out.push_str("construct,n,mean,sd,ci95_low,ci95_high\n");
    for m in &a.means {
        let _ = write!(out, "{},", m.condition);
        let levels = design.condition(&m.condition).map(|c| &c.levels);
        for f in &a.factors {
            let on = levels.and_then(|l| l.get(f)).copied().unwrap_or(false);
            let _ = write!(out, "{},", u8::from(on));
        }
        let _ = writeln!(
            out,
            "{},{},{},{},{},{}",
            m.construct,
            m.n,
            cell(m.mean),
            cell(m.sd),
            cell(m.low),
            cell(m.high)
        );
    }
    out
}

/// `rq2_confusion.csv`: intended, perceived, count (every pair, the design's order).
pub fn confusion_csv(a: &Analysis) -> String {
    let r = &a.rq2;
    let mut out = String::from("intended,perceived,count\n");
    for (i, row) in r.counts.iter().enumerate() {
        for (j, count) in row.iter().enumerate() {
            let _ = writeln!(out, "{},{},{count}", r.labels[i], r.labels[j]);
        }
    }
    out
}

/// `rq2_accuracy.csv`: one row.
pub fn accuracy_csv(a: &Analysis) -> String {
    let r = &a.rq2;
    format!(
        "correct,total,accuracy,ci95_low,ci95_high,chance,ties\n{},{},{},{},{},{},{}\n",
        r.correct,
        r.total,
        cell(r.accuracy),
        cell(r.low),
        cell(r.high),
        cell(r.chance),
        r.ties
    )
}
