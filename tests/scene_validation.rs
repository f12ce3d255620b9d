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
