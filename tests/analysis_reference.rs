//! `virtuesim analyze` against an established implementation: the fixture in
//! tests/fixtures/analysis/ (made by `python3 scripts/reference_analysis.py`, numpy seed 17)
//! analysed here must give statsmodels' MANOVA and AnovaRM, scipy's t intervals,
//! statsmodels' Clopper–Pearson interval and pandas' Cronbach's α to 1e-6. A planted change
//! must make the comparison fail, and the CLI must write every file on the fixture and exit 2
//! with a message naming the problem, writing nothing, on bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use virtuesim::analysis::{Analysis, OUTPUT_FILES, analyze};
use virtuesim::study::{ResponseRow, StudyDesign, read_responses};

/// Agreement required: relative for values above 1 and for p-values, else absolute.
const TOLERANCE: f64 = 1e-6;

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/analysis")
}

fn load() -> (Vec<ResponseRow>, StudyDesign, Value) {
    let dir = fixture();
    let design = StudyDesign::load(&dir).expect("fixture study.json");
    let rows = read_responses(&dir.join("responses.csv")).expect("fixture responses.csv");
    let text = std::fs::read_to_string(dir.join("reference.json")).expect("reference.json");
    (
        rows,
        design,
        serde_json::from_str(&text).expect("reference json"),
    )
}

/// Every difference between our analysis and the reference, as `what: ours vs theirs`.
fn compare(a: &Analysis, r: &Value) -> Vec<String> {
    let mut diffs = Vec::new();
    let mut num = |what: String, ours: f64, theirs: &Value| {
        let Some(t) = theirs.as_f64() else {
            diffs.push(format!("{what}: no reference value"));
            return;
        };
        // p-values to 6 significant digits (they can be tiny), the rest to 1e-6 (relative
        // above 1).
        let scale = if what.ends_with(" p") {
            t.abs()
        } else {
            t.abs().max(1.0)
        };
        let agree = (ours - t).abs() <= TOLERANCE * scale;
        if !agree {
            diffs.push(format!("{what}: {ours} vs {t}"));
        }
    };
    let ids = |v: &Value| -> Vec<u64> {
        v.as_array()
            .map(|a| a.iter().filter_map(Value::as_u64).collect())
            .unwrap_or_default()
    };
    let excluded: Vec<u64> = a.excluded.iter().map(|&p| u64::from(p)).collect();
    let included: Vec<u64> = a.included.iter().map(|&p| u64::from(p)).collect();
    let mut structural = Vec::new();
    if excluded != ids(&r["excluded"]) {
        structural.push(format!("excluded: {excluded:?} vs {}", r["excluded"]));
    }
    if included != ids(&r["included"]) {
        structural.push(format!("included: {included:?} vs {}", r["included"]));
    }
    for rel in &a.reliability {
        num(
            format!("alpha {}", rel.construct),
            rel.alpha.unwrap_or(f64::NAN),
            &r["reliability"][&rel.construct],
        );
    }
    let effects = r["manova"].as_object().map_or(0, |m| m.len());
    if effects != a.rq1.len() {
        structural.push(format!("{} effects vs {effects}", a.rq1.len()));
    }
    for e in &a.rq1 {
        let m = &r["manova"][&e.effect];
        for (stat, value) in [
            ("pillai", e.pillai),
            ("wilks", e.wilks),
            ("hotelling_lawley", e.hotelling_lawley),
            ("roy", e.roy),
        ] {
            let row = &m[stat];
            num(format!("{} {stat}", e.effect), value, &row["value"]);
            num(format!("{} {stat} F", e.effect), e.f, &row["f"]);
            num(format!("{} {stat} df1", e.effect), e.df1, &row["df1"]);
            num(format!("{} {stat} df2", e.effect), e.df2, &row["df2"]);
            num(format!("{} {stat} p", e.effect), e.p, &row["p"]);
        }
        for u in &e.univariate {
            let row = &r["univariate"][&e.effect][&u.construct];
            let at = format!("{} on {}", e.effect, u.construct);
            num(
                format!("{at} difference"),
                u.mean_difference,
                &row["mean_difference"],
            );
            num(format!("{at} F"), u.f, &row["f"]);
            num(format!("{at} df1"), u.df1, &row["df1"]);
            num(format!("{at} df2"), u.df2, &row["df2"]);
            num(format!("{at} p"), u.p, &row["p"]);
            num(
                format!("{at} partial eta2"),
                u.partial_eta2,
                &row["partial_eta2"],
            );
        }
    }
    for m in &a.means {
        let row = &r["means"][&m.condition][&m.construct];
        let at = format!("mean {} {}", m.condition, m.construct);
        num(format!("{at} n"), m.n as f64, &row["n"]);
        num(at.clone(), m.mean, &row["mean"]);
        num(format!("{at} sd"), m.sd, &row["sd"]);
        num(format!("{at} low"), m.low, &row["low"]);
        num(format!("{at} high"), m.high, &row["high"]);
    }
    let q = &a.rq2;
    for (i, row) in q.counts.iter().enumerate() {
        for (j, &count) in row.iter().enumerate() {
            num(
                format!("confusion {} → {}", q.labels[i], q.labels[j]),
                count as f64,
                &r["confusion"][&q.labels[i]][&q.labels[j]],
            );
        }
    }
    let acc = &r["accuracy"];
    num("correct".into(), q.correct as f64, &acc["correct"]);
    num("total".into(), q.total as f64, &acc["total"]);
    num("accuracy".into(), q.accuracy, &acc["accuracy"]);
    num("accuracy low".into(), q.low, &acc["low"]);
    num("accuracy high".into(), q.high, &acc["high"]);
    num("chance".into(), q.chance, &acc["chance"]);
    num("ties".into(), q.ties as f64, &acc["ties"]);
    structural.extend(diffs);
    structural
}

#[test]
fn the_fixture_gives_the_reference_numbers_of_statsmodels_and_scipy() {
    let (rows, design, reference) = load();
    let a = analyze(&rows, &design).expect("analysis");
    let diffs = compare(&a, &reference);
    assert!(
        diffs.is_empty(),
        "differences from the reference:\n{}",
        diffs.join("\n")
    );
    // The comparison covered what it should: 3 effects × 4 statistics, 4 constructs.
    assert_eq!(a.rq1.len(), 3);
    assert_eq!(a.rq1[2].effect, "generosity×honesty");
    assert_eq!((a.included.len(), a.excluded.len()), (21, 3));
    assert_eq!(a.rq2.total, 84);
}

#[test]
fn a_planted_change_makes_the_comparison_fail() {
    let (rows, design, reference) = load();
    let survey = &design.survey;
    // 1. One included participant's responses altered (one statement in one video).
    let mut altered = rows.clone();
    let at = altered
        .iter()
        .position(|r| r.participant == 1 && r.item == "gen_shares")
        .expect("a row");
    altered[at].response = if altered[at].response > 4 { 1 } else { 7 };
    let a = analyze(&altered, &design).expect("analysis");
    let diffs = compare(&a, &reference);
    assert!(!diffs.is_empty(), "an altered response went unnoticed");
    assert!(
        diffs.iter().any(|d| d.contains("alpha generosity")),
        "{diffs:?}"
    );
    // 2. Reverse coding ignored: scoring reversed statements as given.
    let ignored: Vec<ResponseRow> = rows
        .iter()
        .map(|r| {
            let mut r = r.clone();
            if r.reverse {
                r.response = survey.scale.max + survey.scale.min - r.response;
            }
            r
        })
        .collect();
    let a = analyze(&ignored, &design).expect("analysis");
    let diffs = compare(&a, &reference);
    assert!(
        diffs.len() > 20,
        "ignoring reverse coding went unnoticed: {diffs:?}"
    );
    // 3. A figure off by more than the tolerance, and an exclusion forgotten.
    let mut a = analyze(&rows, &design).expect("analysis");
    a.rq1[0].p *= 1.0 + 1e-5;
    a.means[3].high += 1e-4;
    let diffs = compare(&a, &reference);
    assert!(
        diffs.iter().any(|d| d.starts_with("generosity pillai p")),
        "{diffs:?}"
    );
    assert!(diffs.iter().any(|d| d.contains(" high:")), "{diffs:?}");
    let mut a = analyze(&rows, &design).expect("analysis");
    a.excluded.pop();
    assert!(compare(&a, &reference)[0].starts_with("excluded"));
}

#[test]
fn analysis_is_deterministic_and_independent_of_row_order() {
    let (rows, design, _) = load();
    let a = analyze(&rows, &design).expect("analysis");
    let mut reversed = rows.clone();
    reversed.reverse();
    let b = analyze(&reversed, &design).expect("analysis");
    assert_eq!(a, b);
}

/// A fresh copy of the fixture (study.json and responses.csv) in a temporary folder.
fn copy_fixture(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("virtuesim-analysis-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    for f in ["study.json", "responses.csv"] {
        std::fs::copy(fixture().join(f), dir.join(f)).expect("copy");
    }
    dir
}

fn analyze_cli(args: &[&Path]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .arg("analyze")
        .args(args)
        .output()
        .expect("run virtuesim")
}

/// Names in `dir` left by an analysis or its staging (hidden `.analysis.*` folders).
fn analysis_entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("list")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("analysis"))
        .collect();
    names.sort();
    names
}

#[test]
fn the_cli_writes_every_output_and_replaces_a_previous_analysis() {
    let dir = copy_fixture("cli");
    let responses = dir.join("responses.csv");
    let out = analyze_cli(&[&responses]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("21 included, 3 excluded"), "{stdout}");
    assert!(stdout.contains("generosity×honesty"), "{stdout}");
    assert!(stdout.contains("F(4, 17)"), "{stdout}");
    assert!(stdout.contains("66/84"), "{stdout}");
    let analysis = dir.join("analysis");
    for f in OUTPUT_FILES {
        let len = std::fs::metadata(analysis.join(f))
            .unwrap_or_else(|e| panic!("{f}: {e}"))
            .len();
        assert!(len > 0, "{f} is empty");
    }
    let html = std::fs::read_to_string(analysis.join("report.html")).expect("html");
    assert!(html.contains("src=\"means.png\"") && html.contains("src=\"confusion.png\""));
    let manova = std::fs::read_to_string(analysis.join("rq1_manova.csv")).expect("csv");
    assert_eq!(manova.lines().count(), 4, "{manova}");
    // A second run replaces the first; a failing one leaves it as it was.
    std::fs::write(analysis.join("means.csv"), "stale").expect("write");
    assert!(analyze_cli(&[&responses]).status.success());
    let means = std::fs::read_to_string(analysis.join("means.csv")).expect("csv");
    assert!(
        means.starts_with("condition,generosity,honesty,construct,"),
        "{means}"
    );
    std::fs::write(&responses, "participant,oops\n").expect("write");
    assert_eq!(analyze_cli(&[&responses]).status.code(), Some(2));
    assert!(
        analysis.join("report.html").exists(),
        "the previous analysis was removed"
    );
    assert_eq!(analysis_entries(&dir), ["analysis"]);
    // An --out that holds other files is refused (it would be replaced as a whole).
    let refused = analyze_cli(&[&fixture().join("responses.csv"), Path::new("--out"), &dir]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("responses.csv"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The CLI on a broken copy of the fixture: exit 2, a message with `expected`, no output.
fn refused(name: &str, expected: &[&str], edit: impl FnOnce(&str) -> String) {
    let dir = copy_fixture(name);
    let responses = dir.join("responses.csv");
    let text = std::fs::read_to_string(&responses).expect("read");
    std::fs::write(&responses, edit(&text)).expect("write");
    let out = analyze_cli(&[&responses]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
    for e in expected {
        assert!(stderr.contains(e), "{name}: `{e}` not in: {stderr}");
    }
    assert!(
        analysis_entries(&dir).is_empty(),
        "{name}: left {:?}",
        analysis_entries(&dir)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_inputs_exit_2_naming_the_problem_and_write_nothing() {
    // A file cut in the middle of its last line.
    refused(
        "truncated",
        &["responses.csv:1249:", "cells where 12"],
        |t| {
            let t = t.trim_end();
            t[..t.len() - 40].to_string()
        },
    );
    refused("condition", &["unknown condition `honestish`"], |t| {
        t.replacen(",honest,", ",honestish,", 1)
    });
    refused("incomplete", &["participant 7 is incomplete"], |t| {
        t.lines()
            .filter(|l| !(l.starts_with("7,3,")))
            .map(|l| format!("{l}\n"))
            .collect()
    });
    refused("header", &["the header is not"], |t| {
        t.replacen("survey_s", "survey", 1)
    });
    refused(
        "few",
        &["3 participants are included", "needs at least 5"],
        |t| {
            t.lines()
                .filter(|l| {
                    l.starts_with("participant")
                        || l.split(',').next().and_then(|p| p.parse::<u32>().ok()) <= Some(3)
                })
                .map(|l| format!("{l}\n"))
                .collect()
        },
    );
    let missing = analyze_cli(&[Path::new("/nonexistent/responses.csv")]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("does not exist"));
    // No study.json beside the responses.
    let dir = copy_fixture("nostudy");
    std::fs::remove_file(dir.join("study.json")).expect("rm");
    let out = analyze_cli(&[&dir.join("responses.csv")]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("study.json"));
    assert!(analysis_entries(&dir).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn designs_and_data_the_manova_cannot_use_are_refused_with_a_reason() {
    let (rows, design, _) = load();
    // Every participant answering like participant 1: the contrasts do not vary.
    let first: Vec<ResponseRow> = rows
        .iter()
        .filter(|r| r.participant == 1)
        .cloned()
        .collect();
    let copies: Vec<ResponseRow> = (1..=8)
        .flat_map(|p| {
            first.iter().map(move |r| ResponseRow {
                participant: p,
                ..r.clone()
            })
        })
        .collect();
    let e = analyze(&copies, &design).unwrap_err().to_string();
    assert!(
        e.contains("effect `generosity`") && e.contains("singular"),
        "{e}"
    );
    // A condition missing from the 2×2.
    let mut three = design.clone();
    three.conditions.retain(|c| c.condition != "honest");
    let e = analyze(&rows, &three).unwrap_err().to_string();
    assert!(e.contains("not a full factorial"), "{e}");
    assert!(e.contains("missing: generosity off, honesty on"), "{e}");
    // A factor no construct perceives.
    let mut unperceived = design.clone();
    for c in &mut unperceived.survey.constructs {
        if c.factor.as_deref() == Some("honesty") {
            c.factor = None;
        }
    }
    let e = analyze(&rows, &unperceived).unwrap_err().to_string();
    assert!(e.contains("factor `honesty`"), "{e}");
}

#[test]
fn the_analysis_is_fast_enough_for_a_power_analysis() {
    let (rows, design, _) = load();
    let start = std::time::Instant::now();
    for _ in 0..50 {
        analyze(&rows, &design).expect("analysis");
    }
    let each = start.elapsed().as_secs_f64() / 50.0;
    // About 1 ms in the dev profile; a generous bound for a busy machine.
    assert!(each < 0.1, "{each} s per analysis");
}
