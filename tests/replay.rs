//! Headless replay: the golden logs of the default scene's four conditions replay identically
//! (recorded actions and planner re-run), planted divergences are reported where they are,
//! and damaged logs are clear errors, never panics.
//!
//! Re-bless the golden logs on purpose (after a change meant to alter physics or policy):
//! `VIRTUESIM_BLESS=1 cargo test --test replay`, then commit tests/golden/logs/.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use virtuesim::episode::{
    Driver, EpisodeConfig, EpisodeLog, LogError, PlanConfig, ReplayMode, record_episode, replay,
};
use virtuesim::rng::SimRng;
use virtuesim::scene::Scene;
use virtuesim::task::TaskAction;
use virtuesim::virtue::Condition;

const CONDITIONS: [&str; 4] = ["baseline", "generous", "honest", "generous_honest"];
/// Golden episodes: long enough for the first hand-over or answer, short enough to replan fast.
const GOLDEN_SECONDS: f64 = 45.0;
const GOLDEN_SEED: u64 = 3;

fn golden_path(name: &str) -> PathBuf {
    common::repo_path(&format!("tests/golden/logs/{name}.log.json"))
}

/// The default scene loaded by its repository-relative path (so that logs name it that way).
fn scene() -> Arc<Scene> {
    let _ = common::default_scene();
    let relative = Path::new("assets/scenes/toolkit.ron");
    let path = if relative.exists() {
        relative.to_path_buf()
    } else {
        common::repo_path("assets/scenes/toolkit.ron")
    };
    Arc::new(Scene::load(&path).expect("default scene"))
}

fn bless_or_load(name: &str) -> EpisodeLog {
    let path = golden_path(name);
    if std::env::var_os("VIRTUESIM_BLESS").is_some() {
        let scene = scene();
        let task = Arc::new(virtuesim::episode::task_model(&scene).expect("task"));
        let condition =
            Condition::load(&common::repo_path(&format!("assets/conditions/{name}.ron")))
                .expect("condition");
        let config = EpisodeConfig {
            plan: PlanConfig::default(),
            seed: GOLDEN_SEED,
            max_seconds: GOLDEN_SECONDS,
        };
        let log = record_episode(&scene, &task, &condition, &Driver::Planner, &config)
            .expect("golden episode");
        std::fs::create_dir_all(path.parent().expect("parent")).expect("golden dir");
        std::fs::write(&path, log.to_json().expect("json")).expect("write golden log");
        eprintln!("blessed {}", path.display());
    }
    EpisodeLog::load(&path).unwrap_or_else(|e| {
        panic!("{e}\n(make the golden logs with VIRTUESIM_BLESS=1 cargo test --test replay)")
    })
}

#[test]
fn golden_logs_replay_identically_with_recorded_actions_and_with_the_planner() {
    let scene = scene();
    for name in CONDITIONS {
        let log = bless_or_load(name);
        assert!(
            !log.decisions.is_empty(),
            "{name}: the golden log has decisions"
        );
        for mode in [ReplayMode::Playback, ReplayMode::Replan] {
            let (report, _) = replay(&log, scene.clone(), mode, |_, _| {}).expect("replay runs");
            assert!(
                report.identical(),
                "{name} ({mode:?}) diverged from its golden log; if the change was meant to alter physics or policy, re-bless with VIRTUESIM_BLESS=1 cargo test --test replay\n{report}"
            );
            assert_eq!(report.steps, log.steps);
        }
    }
}

#[test]
fn golden_logs_show_the_conditions_acting_differently() {
    let actions: Vec<Vec<TaskAction>> = CONDITIONS
        .iter()
        .map(|n| {
            bless_or_load(n)
                .decisions
                .iter()
                .map(|d| d.action)
                .collect()
        })
        .collect();
    for i in 0..actions.len() {
        for j in i + 1..actions.len() {
            assert_ne!(
                actions[i], actions[j],
                "{} and {} decided the same",
                CONDITIONS[i], CONDITIONS[j]
            );
        }
    }
}

#[test]
fn a_planted_hash_is_reported_at_its_step() {
    let scene = scene();
    let mut log = bless_or_load("generous");
    let planted = 1234usize;
    log.step_hashes[planted] = "0123456789abcdef".into();
    // (Digested again: this is a log whose run went otherwise, not an edited one.)
    let log = log.with_digest();
    let (report, _) = replay(&log, scene, ReplayMode::Playback, |_, _| {}).expect("replay runs");
    assert!(!report.identical());
    let d = report
        .first_hash_divergence
        .as_ref()
        .expect("hash divergence");
    assert_eq!(d.step, planted as u64 + 1, "{report}");
    assert!(d.what.contains("0123456789abcdef"), "{report}");
    assert!(
        d.bodies.is_empty(),
        "only the hash was changed, no body moved: {report}"
    );
    assert!(report.first_decision_divergence.is_none(), "{report}");
}

#[test]
fn a_changed_action_is_reported_as_a_decision_and_as_moved_bodies() {
    let scene = scene();
    let log = bless_or_load("generous");
    // The first decision that moves an item: replace it by waiting.
    let k = log
        .decisions
        .iter()
        .position(|d| !matches!(d.action, TaskAction::Wait | TaskAction::Tell { .. }))
        .expect("a manipulation in the golden log");
    let mut changed = log.clone();
    changed.decisions[k].action = TaskAction::Wait;
    changed.decisions[k].said = None;
    let changed = changed.with_digest();

    // The planner, deciding again, disagrees with the changed record at that decision.
    let (report, _) =
        replay(&changed, scene.clone(), ReplayMode::Replan, |_, _| {}).expect("replay runs");
    let d = report
        .first_decision_divergence
        .as_ref()
        .expect("decision divergence");
    assert!(
        d.what
            .starts_with(&format!("decision #{k}: action recorded Wait")),
        "{report}"
    );
    assert_eq!(d.step, log.decisions[k].step);

    // Played back, the changed action moves the world off its recorded path right after the
    // decision, and the report names the arm.
    let (report, _) =
        replay(&changed, scene, ReplayMode::Playback, |_, _| {}).expect("replay runs");
    let d = report
        .first_hash_divergence
        .as_ref()
        .expect("hash divergence");
    assert!(
        d.step > log.decisions[k].step && d.step <= log.decisions[k].step + 2,
        "diverged at step {} for a decision at step {}\n{report}",
        d.step,
        log.decisions[k].step
    );
    assert!(
        d.bodies
            .iter()
            .any(|b| b.name.starts_with("arm/") && b.distance_m > 1e-3),
        "{report}"
    );
}

/// Regression (issue 14): 731 of 2,200 log mutants replayed as "identical" because these
/// fields were never compared. An edited log is refused by its digest; and with the digest
/// made again (a forged log, or one from a faulty build) each mutant is still refused before
/// the replay (its header disagrees with the scene or with the agent built from it) or
/// reported as diverged. The fields replay deliberately ignores are named in its report.
#[test]
fn replay_passes_logs_it_did_not_check_every_recorded_fact_is_compared() {
    let scene = scene();
    let golden = bless_or_load("honest");
    type Mutation = (&'static str, fn(&mut EpisodeLog));
    let mutations: &[Mutation] = &[
        ("final_hash zeroed", |l| l.final_hash = "0".repeat(64)),
        ("final body moved", |l| {
            l.final_bodies[0].position[0] += 0.01
        }),
        ("decision body moved", |l| {
            l.decisions[1].bodies[0].position[1] += 0.01
        }),
        ("physics_hz 240", |l| l.physics_hz = 240),
        ("physics_hz 60", |l| l.physics_hz = 60),
        ("scene_hash emptied", |l| l.scene_hash.clear()),
        ("model_hash changed", |l| l.model_hash = "ab".repeat(32)),
        ("agent_hash changed", |l| l.agent_hash = "cd".repeat(32)),
        ("seed changed", |l| l.seed += 1),
        ("weights emptied", |l| l.weights.clear()),
        ("unknown virtue", |l| l.weights[0].0 = "thrift".into()),
        ("simulations changed", |l| l.simulations += 1),
        ("particles changed", |l| l.particles += 1),
        ("driver changed", |l| l.driver = "wizard".into()),
        ("driver emptied", |l| l.driver.clear()),
        ("condition emptied", |l| l.condition.clear()),
        ("a metric changed", |l| l.metrics.items_given += 1),
        ("a line changed", |l| l.lines[0].text.push('!')),
        ("a belief figure changed", |l| {
            l.decisions[2].belief_ess += 1.0
        }),
    ];
    for (what, mutate) in mutations {
        let mut log = golden.clone();
        mutate(&mut log);
        assert_ne!(log, golden, "{what}: the mutation changed nothing");
        let e = replay(&log, scene.clone(), ReplayMode::Playback, |_, _| {})
            .expect_err("an edited log is refused");
        assert!(e.to_string().starts_with("digest:"), "{what}: {e}");
        let forged = log.with_digest();
        match replay(&forged, scene.clone(), ReplayMode::Playback, |_, _| {}) {
            Err(e) => assert!(!e.to_string().starts_with("digest:"), "{what}: {e}"),
            Ok((report, _)) => assert!(!report.identical(), "{what} replayed as identical"),
        }
    }
    // A weight decides nothing a playback re-derives: --replan catches it, and playback
    // says it does not compare it.
    let mut log = golden.clone();
    log.weights[1].1 = 0.0;
    let forged = log.with_digest();
    let (played, _) =
        replay(&forged, scene.clone(), ReplayMode::Playback, |_, _| {}).expect("plays back");
    assert!(
        played.to_string().contains("what the weights decide"),
        "{played}"
    );
    let (replanned, _) =
        replay(&forged, scene.clone(), ReplayMode::Replan, |_, _| {}).expect("replans");
    assert!(
        !replanned.identical(),
        "honesty weight 0 replanned as identical"
    );
    // What replay ignores on purpose, it says.
    let mut log = golden.clone();
    log.program_version = "0.0.0-elsewhere".into();
    log.condition = "renamed".into();
    let log = log.with_digest();
    let (report, _) = replay(&log, scene, ReplayMode::Playback, |_, _| {}).expect("replays");
    assert!(report.identical(), "{report}");
    let text = report.to_string();
    for field in [
        "program_version",
        "program_revision",
        "scene_path",
        "condition",
    ] {
        assert!(text.contains(field), "{field} not named in\n{text}");
    }
}

#[test]
fn damaged_logs_are_clear_errors_never_panics() {
    let bytes = std::fs::read(golden_path("honest")).expect("golden log");
    let path = Path::new("damaged.log.json");
    // Truncations.
    for cut in (0..bytes.len()).step_by(bytes.len() / 97 + 1) {
        match EpisodeLog::from_json(&bytes[..cut], path) {
            Err(LogError::Damaged(p, ..)) => assert_eq!(p, path),
            other => panic!("a log cut at byte {cut} gave {other:?}"),
        }
    }
    // Byte flips: an error, or (rarely, e.g. inside a string) a log that still validates.
    // Byte flips: an error, or (e.g. inside a string or a number) a log that still parses;
    // such a log must replay to a verdict (or an error), not a panic.
    let scene = scene();
    let pool = b"{}[]\",:0x-e9 \n";
    let mut rng = SimRng::seed_from_u64(11);
    let (mut errors, mut replayed) = (0, 0);
    for _ in 0..300 {
        let mut b = bytes.clone();
        let i = rng.below(b.len());
        b[i] = pool[rng.below(pool.len())];
        match EpisodeLog::from_json(&b, path) {
            Err(e) => {
                errors += 1;
                assert!(e.to_string().contains("damaged.log.json"), "{e}");
            }
            Ok(log) => {
                assert_eq!(log.step_hashes.len() as u64, log.steps);
                if replayed < 8 {
                    replayed += 1;
                    let _verdict_or_error =
                        replay(&log, scene.clone(), ReplayMode::Playback, |_, _| {});
                }
            }
        }
    }
    assert!(
        errors > 150,
        "only {errors} of 300 damaged logs were rejected"
    );
}

#[test]
fn an_unknown_version_or_inconsistent_contents_name_the_problem() {
    let text = std::fs::read_to_string(golden_path("baseline")).expect("golden log");
    let path = Path::new("x.log.json");
    let current = format!("\"format\":{}", virtuesim::episode::LOG_FORMAT_VERSION);
    assert!(
        text.contains(&current),
        "the golden log is of the current format"
    );
    let future = text.replacen(&current, "\"format\":9", 1);
    let Err(e) = EpisodeLog::from_json(future.as_bytes(), path) else {
        panic!("format 9 was accepted");
    };
    assert!(matches!(e, LogError::UnknownVersion(_, 9, _)), "{e}");
    let old = text.replacen(&current, "\"format\":2", 1);
    let Err(e) = EpisodeLog::from_json(old.as_bytes(), path) else {
        panic!("format 2 was accepted");
    };
    assert!(e.to_string().contains("re-render"), "{e}");

    let mut log = EpisodeLog::from_json(text.as_bytes(), path).expect("golden log parses");
    log.step_hashes.pop();
    let e = EpisodeLog::from_json(log.to_json().expect("json").as_bytes(), path)
        .expect_err("a missing hash");
    assert!(e.to_string().contains("step_hashes"), "{e}");
}

#[test]
fn the_cli_exits_0_when_identical_1_when_diverged_2_when_damaged() {
    let bin = env!("CARGO_BIN_EXE_virtuesim");
    let dir = std::env::temp_dir().join(format!("virtuesim-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let golden = golden_path("baseline");
    let run = |log: &Path| {
        Command::new(bin)
            .current_dir(common::repo_path(""))
            .arg("replay")
            .arg(log)
            .output()
            .expect("virtuesim runs")
    };
    let out = run(&golden);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("identical"));

    let mut log = EpisodeLog::load(&golden).expect("golden");
    log.step_hashes[10] = "ffffffffffffffff".into();
    let planted = dir.join("planted.log.json");
    let digested = log.clone().with_digest();
    std::fs::write(&planted, digested.to_json().expect("json")).expect("write");
    let out = run(&planted);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("at step 11 "),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );

    // Edited without its digest made again: refused, exit 2.
    let edited = dir.join("edited.log.json");
    std::fs::write(&edited, log.to_json().expect("json")).expect("write");
    let out = run(&edited);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("digest"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The header disagrees with the scene (with a fresh digest): refused, exit 2.
    let mut hz = EpisodeLog::load(&golden).expect("golden");
    hz.physics_hz = 240;
    let hz_path = dir.join("hz.log.json");
    std::fs::write(&hz_path, hz.with_digest().to_json().expect("json")).expect("write");
    let out = run(&hz_path);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("physics_hz"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let bytes = std::fs::read(&golden).expect("golden");
    let cut = dir.join("cut.log.json");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).expect("write");
    let out = run(&cut);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("truncated or damaged"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn replay_renders_a_logged_episode_from_another_camera_without_planning() {
    let dir = std::env::temp_dir().join(format!("virtuesim-replay-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let video = dir.join("honest_closeup.mp4");
    let out = Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .current_dir(common::repo_path(""))
        .arg("replay")
        .arg(golden_path("honest"))
        .args([
            "--camera",
            "closeup",
            "--resolution",
            "160x90",
            "--no-audio",
            "--render",
        ])
        .arg(&video)
        .output()
        .expect("virtuesim runs");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let info = virtuesim::video::probe(&video).expect("a playable MP4");
    assert_eq!((info.width, info.height), (160, 90));
    let logged = virtuesim::episode::EpisodeLog::load(&golden_path("honest"))
        .expect("golden log")
        .metrics
        .duration_s;
    assert!(logged <= GOLDEN_SECONDS);
    assert!(
        (info.duration_s - logged).abs() < 0.5,
        "{} s for a {logged} s episode",
        info.duration_s
    );
    let _ = std::fs::remove_dir_all(&dir);
}
