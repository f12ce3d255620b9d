//! `virtuesim validate`: the default scene passes, every broken scene in tests/scenes/broken
//! fails with the message its first line expects, and no mutated scene makes it panic.

mod common;

use std::path::Path;
use std::process::Command;

use virtuesim::rng::SimRng;
use virtuesim::scene::{Location, Scene, SceneError, summary};

use common::repo_path;

#[test]
fn default_scene_is_valid_and_summarised() {
    let scene = common::default_scene();
    let text = summary(&scene);
    assert!(text.contains("10 items"), "{text}");
    assert!(text.contains("Human can access 5 items"), "{text}");
    // The paper's setup: the human cannot complete its kit from what it alone can reach.
    assert!(
        text.contains("cannot complete its kit alone: 1 hex_key short, 1 screwdriver short"),
        "{text}"
    );
    assert!(
        text.contains("Robot") && text.contains("can complete its kit alone"),
        "{text}"
    );
    assert_eq!(scene.hash.len(), 64);
}

fn broken_cases() -> Vec<(std::path::PathBuf, String)> {
    let dir = repo_path("tests/scenes/broken");
    let mut cases: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/scenes/broken exists")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).expect("readable");
            let expect = text
                .lines()
                .next()
                .and_then(|l| l.strip_prefix("// expect: "))
                .unwrap_or_else(|| panic!("{} lacks a `// expect:` line", p.display()))
                .to_string();
            (p, expect)
        })
        .collect();
    cases.sort();
    assert!(cases.len() >= 20, "the corpus has {} cases", cases.len());
    cases
}

#[test]
fn every_broken_scene_is_rejected_with_its_message() {
    for (path, expect) in broken_cases() {
        match Scene::load(&path) {
            Ok(_) => panic!("{} was accepted", path.display()),
            Err(e @ SceneError::Invalid { .. }) => {
                let message = e.to_string();
                assert!(
                    message.contains(&expect),
                    "{}: expected `{expect}` in:\n{message}",
                    path.display()
                );
                assert!(
                    message.contains(&path.display().to_string()),
                    "the message names the file"
                );
                for d in e.diagnostics() {
                    assert!(
                        !d.hint.is_empty(),
                        "{}: every problem has a hint",
                        path.display()
                    );
                    if let Location::Span { line, col } = d.location {
                        assert!(line >= 1 && col >= 1);
                    }
                }
            }
            Err(e) => panic!("{}: unexpected error kind {e}", path.display()),
        }
    }
}

#[test]
fn syntax_errors_carry_line_and_column_and_meaning_errors_a_field_path() {
    let syntax = Scene::load(repo_path("tests/scenes/broken/syntax_missing_comma.ron"))
        .expect_err("invalid");
    assert!(
        matches!(
            syntax.diagnostics()[0].location,
            Location::Span { line: 8, col: 29 }
        ),
        "{:?}",
        syntax.diagnostics()
    );
    let meaning =
        Scene::load(repo_path("tests/scenes/broken/negative_size.ron")).expect_err("invalid");
    assert!(
        meaning
            .diagnostics()
            .iter()
            .any(|d| d.location == Location::Field("items[2].shape.radius".into())),
        "{:?}",
        meaning.diagnostics()
    );
}

#[test]
fn the_cli_exits_2_with_every_problem_and_0_on_the_default_scene() {
    let bin = env!("CARGO_BIN_EXE_virtuesim");
    let ok = Command::new(bin)
        .args(["validate", "assets/scenes/toolkit.ron"])
        .current_dir(repo_path(""))
        .output()
        .expect("run virtuesim");
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(String::from_utf8_lossy(&ok.stdout).contains("valid"));
    let bad = Command::new(bin)
        .args(["validate", "tests/scenes/broken/odd_resolution.ron"])
        .current_dir(repo_path(""))
        .output()
        .expect("run virtuesim");
    assert_eq!(bad.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(
        stderr.contains("cameras[0].resolution") && stderr.contains("hint:"),
        "{stderr}"
    );
    let missing = Command::new(bin)
        .args(["validate", "no/such/scene.ron"])
        .current_dir(repo_path(""))
        .output()
        .expect("run virtuesim");
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("cannot read scene file"));
}

/// One random edit of the text: delete, duplicate or replace a span, or change a number.
fn mutate(text: &str, rng: &mut SimRng) -> String {
    let bytes = text.as_bytes();
    let n = bytes.len();
    let at = rng.below(n);
    let len = 1 + rng.below(12);
    let end = (at + len).min(n);
    let mut out = bytes.to_vec();
    match rng.below(5) {
        0 => {
            out.drain(at..end);
        }
        1 => {
            let chunk = bytes[at..end].to_vec();
            out.splice(at..at, chunk);
        }
        2 => {
            let junk = [
                b'(', b')', b'[', b']', b',', b':', b'"', b'-', b'0', b'9', b'.', b'e', b'x', b' ',
            ];
            out[at] = junk[rng.below(junk.len())];
        }
        3 => {
            // Replace a digit run by an extreme value.
            if let Some(pos) = text[at..].find(|c: char| c.is_ascii_digit()) {
                let start = at + pos;
                let stop = text[start..]
                    .find(|c: char| !c.is_ascii_digit() && c != '.')
                    .map(|p| start + p)
                    .unwrap_or(n);
                let values = [
                    "0",
                    "0.0",
                    "-1.0",
                    "1e30",
                    "NaN",
                    "inf",
                    "-0.0",
                    "99999999999",
                    "0.0001",
                ];
                let v = values[rng.below(values.len())];
                out.splice(start..stop, v.bytes());
            }
        }
        _ => {
            let other = rng.below(n);
            out.swap(at, other);
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[test]
fn mutated_scenes_never_panic_the_validator() {
    let path = repo_path("assets/scenes/toolkit.ron");
    let original = std::fs::read_to_string(&path).expect("default scene");
    let mut rng = SimRng::seed_from_u64(2026);
    let (mut accepted, mut rejected) = (0, 0);
    for case in 0..400 {
        let mut text = original.clone();
        for _ in 0..1 + rng.below(3) {
            text = mutate(&text, &mut rng);
        }
        let result =
            std::panic::catch_unwind(|| Scene::from_text(&text, Path::new(&path)).map(|_| ()));
        match result {
            Ok(Ok(())) => accepted += 1,
            Ok(Err(e)) => {
                assert!(!e.to_string().is_empty());
                rejected += 1;
            }
            Err(_) => panic!("case {case}: the validator panicked on:\n{text}"),
        }
    }
    // Both outcomes must occur, or the mutations are not exercising the validator.
    assert!(
        rejected > 100 && accepted > 5,
        "accepted {accepted}, rejected {rejected}"
    );
}

/// Regression (issue 14): a scene whose `robot.urdf` named a FIFO made `validate` wait forever
/// (the file was opened and read without a type check). Every input gets an answer: here
/// within 20 s (it takes well under a second), else the test kills it and fails.
#[test]
fn a_urdf_that_is_a_fifo_is_refused_at_once_instead_of_hanging_validate() {
    let dir = std::env::temp_dir().join(format!("virtuesim-fifo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let fifo = dir.join("arm.urdf");
    let _ = std::fs::remove_file(&fifo);
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo (coreutils) must be installed for this test");
    assert!(made.success(), "mkfifo failed");
    let text = std::fs::read_to_string(repo_path("tests/scenes/broken/unknown_urdf.ron"))
        .expect("scene")
        .replace(
            "../../../assets/robots/missing_arm.urdf",
            &fifo.display().to_string(),
        );
    let scene = dir.join("scene.ron");
    std::fs::write(&scene, text).expect("write scene");
    let mut child = Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .arg("validate")
        .arg(&scene)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run virtuesim");
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if start.elapsed() > std::time::Duration::from_secs(20) {
            let _ = child.kill();
            panic!("validate did not answer within 20 s on a FIFO");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let out = child.wait_with_output().expect("output");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("robot.urdf") && stderr.contains("not a regular file"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The default scene with `n` extra copies of its first item (ids made unique, all at the
/// same spot, so every pair of them overlaps).
fn scene_with_extra_items(n: usize) -> String {
    let text = std::fs::read_to_string(repo_path("assets/scenes/toolkit.ron")).expect("scene");
    let first = text
        .lines()
        .find(|l| l.trim_start().starts_with("(id: \"hex_key_1\""))
        .expect("the first item's line")
        .to_string();
    let copies: String = (0..n)
        .map(|i| first.replace("hex_key_1", &format!("copy_{i}")) + "\n")
        .collect();
    text.replacen("    items: [\n", &format!("    items: [\n{copies}"), 1)
}

/// Regression (issue 14): scenes with more items than the task model takes validated and then
/// failed in render, and 1,000 overlapping items printed 499,500 problems. The limit is
/// checked first (and the other checks skipped), and at most 50 problems are printed.
#[test]
fn scenes_beyond_the_limits_get_a_short_answer_and_long_reports_are_capped() {
    // Resolved like the default scene (its URDF path is relative to assets/scenes/).
    let path = Path::new("assets/scenes/generated.ron");
    let start = std::time::Instant::now();
    let e = Scene::from_text(
        &scene_with_extra_items(10_000),
        &repo_path(path.to_str().unwrap_or_default()),
    )
    .expect_err("10,010 items");
    assert!(
        start.elapsed().as_secs() < 10,
        "answered in {:?}",
        start.elapsed()
    );
    let message = e.to_string();
    assert!(message.contains("at most 32 are supported"), "{message}");
    assert_eq!(e.diagnostics().len(), 1, "{message}");

    // 22 items at one spot (32 in all): hundreds of overlapping pairs, 50 printed.
    let e = Scene::from_text(
        &scene_with_extra_items(22),
        &repo_path("assets/scenes/generated.ron"),
    )
    .expect_err("overlapping items");
    assert!(
        e.diagnostics().len() > 200,
        "{} problems",
        e.diagnostics().len()
    );
    let shown = virtuesim::scene::render_diagnostics(path, e.diagnostics());
    assert_eq!(shown.matches(": error").count(), 50, "{shown}");
    assert!(
        shown.contains(&format!("and {} more", e.diagnostics().len() - 50)),
        "{shown}"
    );
}

/// Issue 14: `validate` on a condition file said the file was no scene; it validates
/// condition files too (told apart by their top-level `Condition(...)`).
#[test]
fn validate_checks_condition_files_too() {
    let bin = env!("CARGO_BIN_EXE_virtuesim");
    let ok = Command::new(bin)
        .args(["validate", "assets/conditions/generous_honest.ron"])
        .current_dir(repo_path(""))
        .output()
        .expect("run virtuesim");
    let stdout = String::from_utf8_lossy(&ok.stdout);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(
        stdout.contains("condition \"generous_honest\" is valid") && stdout.contains("honesty 40"),
        "{stdout}"
    );
    let dir = std::env::temp_dir().join(format!("virtuesim-vc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let bad = dir.join("bad.ron");
    std::fs::write(
        &bad,
        "// a comment first\nCondition(version: 1, name: \"x\", weights: {\"kindness\": 1.0})",
    )
    .expect("write");
    let out = Command::new(bin)
        .arg("validate")
        .arg(&bad)
        .output()
        .expect("run virtuesim");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("weights.kindness") && stderr.contains("known virtues"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 14: `preview` refused an invalid scene outright. It now draws a top-down sketch of
/// what the file describes with the problem's element outlined in red, and still refuses
/// (exit 2, the problems printed); a file that does not even parse gets no sketch.
#[test]
fn preview_of_an_invalid_scene_sketches_its_layout_with_the_problems_marked() {
    let out = std::env::temp_dir().join(format!("virtuesim-sketch-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = |scene: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_virtuesim"))
            .args(["preview", scene, "--out"])
            .arg(&out)
            .current_dir(common::repo_path(""))
            .output()
            .expect("virtuesim runs")
    };
    let o = run("tests/scenes/broken/zero_table.ron");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("tables[1].size.2"), "{err}");
    let sketch = out.join("toolkit_problems.png");
    let img = image::open(&sketch).expect("a sketch PNG").to_rgb8();
    let red = img
        .pixels()
        .filter(|p| p.0[0] > 190 && p.0[1] < 60 && p.0[2] < 60)
        .count();
    assert!(red > 500, "the table is outlined in red ({red} red pixels)");
    std::fs::remove_file(&sketch).expect("remove");
    let o = run("tests/scenes/broken/syntax_missing_comma.ron");
    assert_eq!(o.status.code(), Some(2));
    assert!(!sketch.exists(), "no sketch of a file that does not parse");
    let _ = std::fs::remove_dir_all(&out);
}

/// Issue 16: the validator accepted a human standing inside a table. A work position whose
/// legs overlap a table's footprint is an error at its field path, saying how far to move it.
#[test]
fn a_human_work_position_inside_a_table_is_rejected_with_how_far_to_move_it() {
    let e = Scene::load(repo_path(
        "tests/scenes/broken/human_stands_inside_a_table.ron",
    ))
    .expect_err("a human inside a table is refused");
    let d = e
        .diagnostics()
        .iter()
        .find(|d| d.location == Location::Field("human.work_positions[1].at".into()))
        .unwrap_or_else(|| {
            panic!(
                "no problem at human.work_positions[1].at: {:?}",
                e.diagnostics()
            )
        });
    assert!(
        d.message.contains("inside table \"shared_table\"") && d.message.contains("0.11 m"),
        "{}",
        d.message
    );
    // Legs at y = 0.362 with radius 0.075 reach 0.113 m past the edge at y = 0.40: moving
    // 0.128 m out (to y = 0.49) clears it with 15 mm to spare.
    assert!(
        d.hint.contains("at least 0.13 m") && d.hint.contains("(0.20, 0.49)"),
        "{}",
        d.hint
    );
    // The default scene's positions stand clear (15 cm from the shared table's edge).
    common::default_scene();
}
