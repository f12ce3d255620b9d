//! Issue 15: stimuli a participant can follow. Rendered episodes of the default study are
//! read back as a participant gets them: the subtitle track is extracted from the MP4 with
//! ffmpeg and the audio decoded, and the turn-taking and reading-time rules are asserted on
//! them; a researcher's edited dialogue file changes what is said.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use virtuesim::video::{TURN_GAP_S, decode_audio_mono, reading_seconds};

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("virtuesim-turns-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn render(scene: &Path, out: &Path, condition: &str, audio: bool) {
    let condition = common::repo_path(&format!("assets/conditions/{condition}.ron"));
    let mut args: Vec<String> = [
        "render",
        "--resolution",
        "320x180",
        "--fps",
        "10",
        "--sims",
        "4000",
        "--jobs",
        "1",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.extend(["--scene".into(), scene.display().to_string()]);
    args.extend(["--conditions".into(), condition.display().to_string()]);
    args.extend(["--out".into(), out.display().to_string()]);
    if !audio {
        args.push("--no-audio".into());
    }
    let r = Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .args(&args)
        .current_dir(common::repo_path(""))
        .output()
        .expect("run virtuesim render");
    assert!(
        r.status.success(),
        "render failed:\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
}

/// One subtitle cue: start, end (seconds), text.
#[derive(Debug)]
struct Cue {
    start: f64,
    end: f64,
    text: String,
}

fn srt_seconds(t: &str) -> f64 {
    let (hms, ms) = t.trim().split_once(',').expect("hh:mm:ss,mmm");
    let parts: Vec<f64> = hms.split(':').map(|p| p.parse().expect("number")).collect();
    parts[0] * 3600.0 + parts[1] * 60.0 + parts[2] + ms.parse::<f64>().expect("ms") / 1000.0
}

/// The MP4's subtitle track, as ffmpeg extracts it.
fn subtitle_cues(video: &Path) -> Vec<Cue> {
    let out = Command::new("ffmpeg")
        .args(["-hide_banner", "-loglevel", "error", "-i"])
        .arg(video)
        .args(["-map", "0:s:0", "-f", "srt", "-"])
        .output()
        .expect("ffmpeg is installed (scripts/setup.sh)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8 subtitles");
    text.replace('\r', "")
        .split("\n\n")
        .filter(|b| !b.trim().is_empty())
        .map(|block| {
            let lines: Vec<&str> = block.lines().collect();
            let (a, b) = lines[1].split_once("-->").expect("a cue's times");
            Cue {
                start: srt_seconds(a),
                end: srt_seconds(b),
                text: lines[2..].join(" "),
            }
        })
        .collect()
}

fn rms(samples: &[i16]) -> f64 {
    if samples.is_empty() {
        return 0.0;
    }
    let sum: f64 = samples.iter().map(|&s| (s as f64).powi(2)).sum();
    (sum / samples.len() as f64).sqrt()
}

#[test]
fn rendered_lines_take_turns_and_every_caption_stays_for_its_reading_time() {
    let out = temp_dir("default");
    let scene = common::repo_path("assets/scenes/toolkit.ron");
    render(&scene, &out, "generous_honest", true);
    let video = out.join("generous_honest.mp4");
    let cues = subtitle_cues(&video);
    assert!(cues.len() >= 4, "a question, answers and more: {cues:?}");
    for pair in cues.windows(2) {
        assert!(
            pair[1].start >= pair[0].end + TURN_GAP_S - 0.01,
            "a line starts before the previous one has ended (plus the gap): {pair:?}"
        );
    }
    for c in &cues {
        let spoken = c.text.split_once(": ").map_or(c.text.as_str(), |(_, t)| t);
        assert!(
            c.end - c.start >= reading_seconds(spoken) - 0.01,
            "caption shorter than its reading time: {c:?}"
        );
    }
    // The audio agrees: sound during each caption, silence in the gaps between them (no
    // line spills into the next one's turn).
    let rate = 8000;
    let audio = decode_audio_mono(&video, rate).expect("the video has an audio track");
    let window = |a: f64, b: f64| {
        let (i, j) = ((a * rate as f64) as usize, (b * rate as f64) as usize);
        &audio[i.min(audio.len())..j.min(audio.len())]
    };
    for c in &cues {
        assert!(
            rms(window(c.start, c.end)) > 200.0,
            "no speech during {c:?}"
        );
    }
    for pair in cues.windows(2) {
        let gap = window(pair[0].end + 0.05, pair[1].start - 0.05);
        assert!(rms(gap) < 50.0, "sound between two lines: {pair:?}");
    }
    // The manifest's legibility report says the same.
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap())
            .expect("manifest json");
    let l = &manifest["conditions"][0]["legibility"];
    assert_eq!(l["overlapping_lines"], 0, "{l}");
    assert_eq!(l["lines_cut_short"], 0, "{l}");
    assert!(
        l["shortest_caption_margin_s"].as_f64().unwrap() >= -1e-6,
        "{l}"
    );
    assert!(l["longest_still_s"].as_f64().unwrap() <= 5.0, "{l}");
    let _ = std::fs::remove_dir_all(&out);
}

/// The default scene pointing at `dialogue` (a copy of the built-in file, edited), in `dir`.
fn scene_with_dialogue(dir: &Path, dialogue: &str) -> PathBuf {
    let urdf = common::repo_path("assets/robots/va5_arm.urdf");
    let scene = std::fs::read_to_string(common::repo_path("assets/scenes/toolkit.ron"))
        .unwrap()
        .replace(
            "\"../robots/va5_arm.urdf\"",
            &format!("{:?}", urdf.display().to_string()),
        )
        .replace(
            "\"../meshes/",
            &format!("\"{}/", common::repo_path("assets/meshes").display()),
        )
        .replace(
            "    human_model: (p_ask: 0.0),",
            "    human_model: (p_ask: 0.0),\n    dialogue: \"mine.ron\",",
        );
    assert!(scene.contains("dialogue: \"mine.ron\""));
    std::fs::write(dir.join("mine.ron"), dialogue).unwrap();
    let path = dir.join("toolkit.ron");
    std::fs::write(&path, scene).unwrap();
    path
}

#[test]
fn an_edited_dialogue_file_changes_what_is_said_and_shown() {
    let dir = temp_dir("edited");
    let dialogue = virtuesim::scene::DEFAULT_DIALOGUE
        .replace(
            "Is there {a kind} I could use?",
            "Excuse me, may I take {a kind}?",
        )
        .replace(
            "Yes, there is {a kind} for you.",
            "Of course, take {a kind}.",
        );
    let scene = scene_with_dialogue(&dir, &dialogue);
    let out = dir.join("out");
    render(&scene, &out, "honest", false);
    let cues = subtitle_cues(&out.join("honest.mp4"));
    let texts: Vec<&str> = cues.iter().map(|c| c.text.as_str()).collect();
    assert!(
        texts.contains(&"Human: Excuse me, may I take a bolt?"),
        "{texts:?}"
    );
    assert!(
        texts.contains(&"Robot: Of course, take a bolt."),
        "{texts:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn validate(scene: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .arg("validate")
        .arg(scene)
        .output()
        .expect("run virtuesim validate")
}

#[test]
fn a_dialogue_file_with_a_mistake_is_refused_naming_the_file_and_field() {
    let dir = temp_dir("broken");
    let dialogue = virtuesim::scene::DEFAULT_DIALOGUE
        .replace("Sorry, I don't have one.", "Sorry, no {kinds}.");
    let scene = scene_with_dialogue(&dir, &dialogue);
    let r = validate(&scene);
    assert_eq!(r.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(
        stderr.contains("mine.ron:human.decline_none")
            && stderr.contains("unknown placeholder {kinds}"),
        "{stderr}"
    );
    // And a syntax error in it has the dialogue file's line and column.
    std::fs::write(dir.join("mine.ron"), "Dialogue(version: 1,, )").unwrap();
    let r = validate(&scene);
    assert_eq!(r.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(stderr.contains("mine.ron:1:"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A wizard-of-oz script can refuse a plea too, in the dialogue's words.
#[test]
fn a_script_can_refuse_a_plea_with_the_dialogue_s_sentence() {
    let dir = temp_dir("script");
    let path = dir.join("refuse.ron");
    std::fs::write(
        &path,
        "Script(version: 1, name: \"refuse\", steps: [(at: 0.0, action: Refuse(kind: \"screwdriver\"))])",
    )
    .unwrap();
    let scene = common::default_scene();
    let task = virtuesim::episode::task_model(&scene).expect("task model");
    let script = virtuesim::episode::Script::load(&path, &scene, &task.spec).expect("script");
    let screwdriver = scene.kind_index("screwdriver").expect("kind") as u8;
    let action = script.steps[0].action;
    assert_eq!(action, virtuesim::task::TaskAction::Refuse(screwdriver));
    assert_eq!(
        action.utterance(&task.spec).as_deref(),
        Some("Sorry, I'd rather keep my screwdrivers.")
    );
    let _ = std::fs::remove_dir_all(&dir);
}
