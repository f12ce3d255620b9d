//! Two failure paths of issue 14 that the first release already handled, kept so with
//! tests: spoken text never reaches a shell or an option parser, and a full disk is a clear
//! error that leaves no file under the final name (nor a temporary one).

use std::path::PathBuf;

use virtuesim::video::Utterance;
use virtuesim::video::speech::synthesize;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("virtuesim-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

#[test]
fn spoken_text_that_looks_like_a_command_is_spoken_literally_and_runs_nothing() {
    let dir = scratch("speech-literal");
    let marker = |n: u32| dir.join(format!("pwned{n}"));
    let texts = [
        format!("$(touch {})", marker(1).display()),
        format!("`touch {}`", marker(2).display()),
        format!("; touch {}", marker(3).display()),
        format!("-w {}", marker(4).display()),
        "--help".to_string(),
    ];
    let utterances: Vec<Utterance> = texts
        .iter()
        .enumerate()
        .map(|(i, t)| Utterance {
            start_s: i as f64,
            text: t.clone(),
            speaker: "Robot".into(),
            voice: virtuesim::scene::default_robot_voice(),
            caption_s: 1.5,
        })
        .collect();
    let clips = synthesize(&utterances, &dir).expect("espeak-ng speaks every line");
    assert_eq!(clips.len(), texts.len());
    for c in &clips {
        assert!(
            c.duration_s > 0.3,
            "{:?} was spoken ({} s)",
            c.utterance.text,
            c.duration_s
        );
    }
    for n in 1..=4 {
        assert!(
            !marker(n).exists(),
            "pwned{n} was created: a line was executed"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_full_disk_is_a_clear_error_and_leaves_no_file_under_the_final_name() {
    let dir = scratch("full-disk");
    let target = dir.join("manifest.json");
    // The temporary file write_atomically makes is a link to /dev/full: every write fails
    // with "no space left on device", as on a full disk.
    let tmp = dir.join(format!("manifest.{}.partial", std::process::id()));
    std::os::unix::fs::symlink("/dev/full", &tmp).expect("symlink");
    let e = virtuesim::episode::write_atomically(&target, &[b'x'; 4096])
        .expect_err("a full disk is an error");
    let message = format!("{e:#}");
    assert!(message.contains("No space left"), "{message}");
    assert!(!target.exists(), "nothing under the final name");
    assert!(
        std::fs::symlink_metadata(&tmp).is_err(),
        "the temporary file was removed"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 14: an `--out` that cannot be written is refused before anything runs (exit 2),
/// for render and check alike. (Under /proc nothing can be created, even by root.)
#[test]
fn an_out_folder_that_cannot_be_written_is_refused_up_front() {
    for command in ["render", "check"] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_virtuesim"))
            .args([command, "--out", "/proc/virtuesim-out/x"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("virtuesim runs");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{command}: {err}");
        assert!(err.contains("cannot write in /proc"), "{command}: {err}");
    }
}
