//! `virtuesim sweep` and `virtuesim merge` (issue 18): bad grids and shards refused before
//! anything runs (exit 2, nothing written); a sweep run in three parts and merged writes
//! sweep.csv and thresholds.csv byte for byte as the unsharded sweep; a missing, repeated or
//! foreign part is refused naming it (and the command that reruns a missing one).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The tiny grid every run here uses: 2 × 2 weights, 2 seeds, short episodes.
pub const GRID: &str = "generosity=0:4:2,honesty=0:40:2";
const SETTINGS: [&str; 8] = [
    "--seeds",
    "2",
    "--max-seconds",
    "8",
    "--sims",
    "300",
    "--jobs",
    "2",
];

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("virtuesim-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn virtuesim(args: &[&str], out: &Path) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .current_dir(common::repo_path(""))
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("virtuesim runs");
    eprintln!(
        "virtuesim {}: {:?}\n{}\n{}",
        args.join(" "),
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn sweep(extra: &[&str], out: &Path) -> Output {
    let mut args = vec!["sweep", "--weights", GRID];
    args.extend(SETTINGS);
    args.extend(extra);
    virtuesim(&args, out)
}

#[test]
fn bad_grids_and_shards_are_refused_before_anything_is_written() {
    for (weights, says) in [
        ("generosity=0:8", "three fields"),
        ("honesty=a:b:c", "not a finite number"),
        ("generosity=0:8:0", "is 0"),
        ("kindness=0:1:2", "known virtues: generosity, honesty"),
    ] {
        let out = scratch("sweep-bad");
        let o = virtuesim(&["sweep", "--weights", weights, "--seeds", "2"], &out);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{weights}: {stderr}");
        assert!(stderr.contains(says), "{weights}: {stderr}");
        assert!(!out.exists(), "{weights}: nothing written");
    }
    let out = scratch("sweep-bad-shard");
    let o = virtuesim(&["sweep", "--weights", GRID, "--shard", "3/2"], &out);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--shard `3/2`"), "{stderr}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn a_sharded_and_merged_sweep_is_byte_identical_to_an_unsharded_one() {
    let whole = scratch("sweep-whole");
    let o = sweep(&[], &whole);
    assert_eq!(o.status.code(), Some(0));
    let parts = scratch("sweep-parts");
    for k in 1..=3 {
        let o = sweep(&["--shard", &format!("{k}/3")], &parts);
        assert_eq!(o.status.code(), Some(0), "part {k}");
    }
    let part = |k: u32| parts.join(format!("part-{k}-of-3.json"));
    let part_args =
        |ks: &[u32]| -> Vec<String> { ks.iter().map(|k| part(*k).display().to_string()).collect() };
    let merge = |ks: &[u32], out: &Path| {
        let names = part_args(ks);
        let mut args = vec!["merge"];
        args.extend(names.iter().map(String::as_str));
        virtuesim(&args, out)
    };

    // Missing, repeated and foreign parts first: refused, nothing written.
    let refused = scratch("sweep-refused");
    let o = merge(&[1, 3], &refused);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("missing part: 2") && stderr.contains("--shard 2/3"),
        "{stderr}"
    );
    let o = merge(&[1, 2, 2, 3], &refused);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("both part 2 of 3"), "{stderr}");
    let foreign = refused.with_extension("foreign.json");
    let text = std::fs::read_to_string(part(2)).expect("part 2");
    std::fs::write(&foreign, text.replace("\"seeds\": 2", "\"seeds\": 3")).expect("write");
    let mut args = vec!["merge".to_string()];
    args.extend(part_args(&[1]));
    args.push(foreign.display().to_string());
    args.extend(part_args(&[3]));
    let o = virtuesim(
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
        &refused,
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("another sweep") && stderr.contains("seeds"),
        "{stderr}"
    );
    assert!(!refused.join("sweep.csv").exists(), "nothing written");
    let _ = std::fs::remove_file(&foreign);

    // In any order, the parts give the unsharded run's files.
    let o = merge(&[3, 1, 2], &parts);
    assert_eq!(o.status.code(), Some(0));
    for f in ["sweep.csv", "thresholds.csv"] {
        let a = std::fs::read(whole.join(f)).expect(f);
        let b = std::fs::read(parts.join(f)).expect(f);
        assert!(
            a == b,
            "{f} differs:\n{}\n---\n{}",
            String::from_utf8_lossy(&a),
            String::from_utf8_lossy(&b)
        );
    }
    let csv = std::fs::read_to_string(whole.join("sweep.csv")).expect("sweep.csv");
    let header = csv.lines().next().unwrap_or_default();
    assert!(
        header.starts_with("scene,seed,weight_generosity,weight_honesty,items_offered,"),
        "{header}"
    );
    assert_eq!(
        csv.lines().count(),
        1 + 4 * 2,
        "one row per grid point × seed"
    );
    let thresholds = std::fs::read_to_string(whole.join("thresholds.csv")).expect("thresholds");
    // Two virtues × two intended effects each × two values of the other weight.
    assert_eq!(thresholds.lines().count(), 1 + 2 * 2 * 2, "{thresholds}");
    for png in [
        "items_given_vs_generosity.png",
        "false_claims_vs_honesty.png",
    ] {
        let img = image::open(whole.join(png)).expect(png);
        assert_eq!(img.width(), 1000, "{png}");
    }
    for d in [&whole, &parts, &refused] {
        let _ = std::fs::remove_dir_all(d);
    }
}
