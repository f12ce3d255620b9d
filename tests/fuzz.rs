//! Mutation fuzzing of everything a user hands virtuesim (issue 14): scene files, episode
//! logs and command lines. Every input gets an answer, quickly: a value or a clear error, never
//! a panic or a hang, and through the binary never an exit code other than 0, 1 or 2.
//!
//! Deterministic (fixed seeds), so a failure names the mutant that caused it and reruns the
//! same. In total over 10^5 inputs: `FUZZ_SCALE=10 cargo test --release --test fuzz` runs ten
//! times as many.

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::{Duration, Instant};

use virtuesim::episode::EpisodeLog;
use virtuesim::rng::SimRng;
use virtuesim::scene::Scene;

fn scale() -> usize {
    std::env::var("FUZZ_SCALE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
}

/// Values that break assumptions: zero, negative, huge, tiny, not finite, not numbers.
const NASTY_NUMBERS: &[&str] = &[
    "0",
    "0.0",
    "-1",
    "-0.0",
    "1e9",
    "1e-9",
    "1e38",
    "-1e38",
    "NaN",
    "inf",
    "-inf",
    "65536",
    "4294967296",
    "18446744073709551615",
    "0.0001",
    "999999",
    "\"x\"",
    "()",
    "[]",
];

/// One mutation of `text`: a number swapped for a nasty one, a line dropped or doubled, a
/// byte flipped, or a cut.
fn mutate(text: &str, rng: &mut SimRng) -> String {
    let bytes = text.as_bytes();
    match rng.below(6) {
        0 | 1 => {
            // Replace the n-th number.
            let starts: Vec<usize> = (0..bytes.len())
                .filter(|&i| {
                    (bytes[i].is_ascii_digit() || bytes[i] == b'-')
                        && (i == 0 || !bytes[i - 1].is_ascii_alphanumeric() && bytes[i - 1] != b'_')
                })
                .collect();
            if starts.is_empty() {
                return text.to_string();
            }
            let s = starts[rng.below(starts.len())];
            let mut e = s + 1;
            while e < bytes.len() && (bytes[e].is_ascii_digit() || b".eE-+".contains(&bytes[e])) {
                e += 1;
            }
            let nasty = NASTY_NUMBERS[rng.below(NASTY_NUMBERS.len())];
            format!("{}{nasty}{}", &text[..s], &text[e..])
        }
        2 => {
            let lines: Vec<&str> = text.lines().collect();
            let k = rng.below(lines.len().max(1));
            let mut out: Vec<&str> = lines.clone();
            if out.is_empty() {
                return text.to_string();
            }
            if rng.below(2) == 0 {
                out.remove(k.min(out.len() - 1));
            } else if let Some(l) = lines.get(k) {
                for _ in 0..1 + rng.below(40) {
                    out.insert(k, l);
                }
            }
            out.join("\n")
        }
        3 => {
            let mut b = bytes.to_vec();
            let i = rng.below(b.len().max(1));
            if let Some(x) = b.get_mut(i) {
                *x = b"{}[]()\",:0-e9 \n\\\x00\xff"[rng.below(17)];
            }
            String::from_utf8_lossy(&b).into_owned()
        }
        4 => text[..text.len() * rng.below(100) / 100].to_string(),
        _ => {
            // Swap two lines.
            let mut lines: Vec<&str> = text.lines().collect();
            if lines.is_empty() {
                return text.to_string();
            }
            let (a, b) = (rng.below(lines.len()), rng.below(lines.len()));
            lines.swap(a, b);
            lines.join("\n")
        }
    }
}

/// Runs `f` on every input; fails with the first input that panicked or took over `limit`.
fn each_answers_quickly<T>(
    what: &str,
    inputs: impl Iterator<Item = String>,
    limit: Duration,
    f: impl Fn(&str) -> T,
) -> (usize, Duration) {
    let mut n = 0;
    let mut slowest = Duration::ZERO;
    for input in inputs {
        let started = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| f(&input)));
        let took = started.elapsed();
        assert!(
            outcome.is_ok(),
            "{what} #{n} panicked; the input:\n{}",
            input.chars().take(4000).collect::<String>()
        );
        assert!(
            took < limit,
            "{what} #{n} took {took:?}; the input:\n{}",
            input.chars().take(4000).collect::<String>()
        );
        slowest = slowest.max(took);
        n += 1;
    }
    (n, slowest)
}

#[test]
fn scene_file_mutants_get_an_answer_and_never_a_panic_or_a_hang() {
    let path = common::repo_path("assets/scenes/toolkit.ron");
    let text = std::fs::read_to_string(&path).expect("scene");
    let n = 60_000 * scale();
    let mut rng = SimRng::seed_from_u64(0xf022);
    let inputs = (0..n).map(|_| {
        // One to three mutations on top of each other.
        let mut t = text.clone();
        for _ in 0..1 + rng.below(3) {
            t = mutate(&t, &mut rng);
        }
        t
    });
    let (count, slowest) =
        each_answers_quickly("scene mutant", inputs, Duration::from_secs(2), |t| {
            let _ = Scene::from_text(t, &path);
        });
    let mut valid = 0usize;
    // The same inputs again, for how many still validate (the fuzzer must not only make
    // garbage: some mutants stay valid scenes, so the validator's search runs on them).
    let mut rng = SimRng::seed_from_u64(0xf022);
    for _ in 0..2_000.min(n) {
        let mut t = text.clone();
        for _ in 0..1 + rng.below(3) {
            t = mutate(&t, &mut rng);
        }
        valid += usize::from(Scene::from_text(&t, &path).is_ok());
    }
    eprintln!(
        "{count} scene mutants answered, slowest {slowest:?}; {valid} of the first 2000 valid"
    );
    assert_eq!(count, n);
    assert!(valid > 20 && valid < 1_900, "{valid} of 2000 mutants valid");
}

/// A short episode's log, as JSON text (made once, small, so that mutants parse fast).
fn small_log() -> String {
    let path = common::repo_path("tests/golden/logs/baseline.log.json");
    let mut log = EpisodeLog::load(&path).expect("golden log");
    // Keep its first decisions and the step hashes up to the third: still a consistent log
    // as far as loading checks.
    log.decisions.truncate(3);
    let steps = log.decisions.last().map_or(0, |d| d.step);
    log.steps = steps;
    log.step_hashes.truncate(steps as usize);
    log.to_json().expect("json")
}

#[test]
fn episode_log_mutants_are_loaded_or_refused_never_a_panic() {
    let text = small_log();
    let n = 40_000 * scale();
    let mut rng = SimRng::seed_from_u64(0x10f);
    let inputs = (0..n).map(|_| mutate(&text, &mut rng));
    let (count, slowest) =
        each_answers_quickly("log mutant", inputs, Duration::from_secs(2), |t| {
            let _ = EpisodeLog::from_json(t.as_bytes(), Path::new("mutant.log.json"));
        });
    eprintln!("{count} log mutants answered, slowest {slowest:?}");
    assert_eq!(count, n);
}

/// Arguments from which command lines are drawn: valid ones, bad values, odd tokens.
const TOKENS: &[&str] = &[
    // (Not `bench` or `preview`: with valid arguments they run long or write into the
    // repository; their arguments are the same parsers as render's.)
    "render",
    "check",
    "replay",
    "validate",
    "infer",
    "sweep",
    "merge",
    "--seeds",
    "--sims",
    "--max-seconds",
    "--resolution",
    "--fps",
    "--camera",
    "--jobs",
    "--seed",
    "--out",
    "--conditions",
    "--script",
    "--stability",
    "--scene",
    "--first-seed",
    "0",
    "1",
    "-1",
    "NaN",
    "inf",
    "1e9",
    "18446744073709551615",
    "0x0",
    "100000x100000",
    "3x3",
    "64x36",
    "abc",
    "--",
    "-",
    "",
    "\u{7f}",
    "/dev/null",
    "/dev/zero",
    "/proc",
    "/nonexistent/x",
    "assets/scenes/toolkit.ron",
    "assets/conditions/honest.ron",
    "tests/scenes",
    "tests/golden/logs/honest.log.json",
    "overhead",
    "25",
    "--help",
    "--version",
    "$(id)",
    "; rm -rf /",
    "--no-audio",
    "--overlay",
    "--demo",
    "--weights",
    "generosity=0:1:2",
    "honesty=0:1:2,honesty=0:2:2",
    "--beta-max",
    "--replan-check",
    "--shard",
    "1/2",
];

#[test]
fn random_command_lines_exit_0_1_or_2_and_never_panic_or_hang() {
    let bin = env!("CARGO_BIN_EXE_virtuesim");
    let out = std::env::temp_dir().join(format!("virtuesim-fuzz-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let n = 300 * scale();
    let mut rng = SimRng::seed_from_u64(0xc11);
    let mut codes = std::collections::BTreeMap::new();
    for i in 0..n {
        let mut args: Vec<String> = (0..1 + rng.below(6))
            .map(|_| TOKENS[rng.below(TOKENS.len())].to_string())
            .collect();
        // Whatever runs, runs short and small, into a scratch folder: a long render is no
        // hang, just slow, and is cut short here.
        if matches!(args.first().map(String::as_str), Some("render" | "check")) {
            args.extend(
                [
                    "--max-seconds",
                    "0.5",
                    "--seeds",
                    "1",
                    "--no-audio",
                    "--out",
                ]
                .iter()
                .map(|s| s.to_string()),
            );
            args.push(out.join(i.to_string()).to_string_lossy().into_owned());
        }
        // `sweep` (given --weights) runs episodes and `infer` (given logs) plans: with few
        // simulations, short episodes and a coarse likelihood grid.
        let short: &[&str] = match args.first().map(String::as_str) {
            Some("infer") => &["--sims", "20", "--resolution", "3"],
            Some("sweep") => &["--sims", "20", "--seeds", "1", "--max-seconds", "0.5"],
            _ => &[],
        };
        args.extend(short.iter().map(|s| s.to_string()));
        if args.first().map(String::as_str) == Some("sweep") {
            args.push("--out".into());
            args.push(out.join(i.to_string()).to_string_lossy().into_owned());
        }
        let started = Instant::now();
        let mut child = std::process::Command::new(bin)
            .args(&args)
            .current_dir(common::repo_path(""))
            .stdin(std::process::Stdio::null())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("spawn virtuesim");
        let status = loop {
            if let Some(s) = child.try_wait().expect("wait") {
                break s;
            }
            assert!(
                started.elapsed() < Duration::from_secs(60),
                "virtuesim {args:?} gave no answer within 60 s"
            );
            std::thread::sleep(Duration::from_millis(5));
        };
        let mut err = String::new();
        if let Some(mut e) = child.stderr.take() {
            let _ = std::io::Read::read_to_string(&mut e, &mut err);
        }
        assert!(
            !err.contains("panicked"),
            "virtuesim {args:?} panicked:\n{err}"
        );
        let code = status.code();
        assert!(
            matches!(code, Some(0..=2)),
            "virtuesim {args:?} exited {code:?}:\n{err}"
        );
        *codes.entry(code).or_insert(0) += 1;
    }
    eprintln!("{n} command lines: exit codes {codes:?}");
    let _ = std::fs::remove_dir_all(&out);
}
