//! The sweep on a real Slurm (issue 18): a single-node cluster on localhost
//! (scripts/slurm/local_cluster.sh), the sweep submitted as a job array of three parts
//! (scripts/slurm/sweep.sbatch) with the merge as a job that depends on it
//! (scripts/slurm/merge.sbatch, through scripts/slurm/submit.sh), and the merged files
//! compared byte for byte with an unsharded run. Slurm missing is a failure that names
//! ./scripts/setup.sh, never a skip.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

const GRID: &str = "generosity=0:4:2,honesty=0:40:2";
const SETTINGS: [&str; 6] = ["--seeds", "2", "--max-seconds", "8", "--sims", "300"];

/// The local cluster, stopped when dropped (even when the test fails).
struct Cluster {
    dir: PathBuf,
}

impl Cluster {
    fn start(dir: &Path) -> Self {
        for tool in ["munged", "slurmctld", "slurmd", "sbatch", "sinfo"] {
            let found = Command::new("sh")
                .args(["-c", &format!("command -v {tool}")])
                .output()
                .is_ok_and(|o| o.status.success());
            assert!(
                found,
                "{tool} is missing: this test needs Slurm and munge; run ./scripts/setup.sh (it installs slurm-wlm and munge)"
            );
        }
        let cluster = Self {
            dir: dir.to_path_buf(),
        };
        let o = Command::new(common::repo_path("scripts/slurm/local_cluster.sh"))
            .arg("start")
            .arg(dir)
            // A port of its own, so that another test run's cluster does not answer.
            .env(
                "SLURM_LOCAL_PORT",
                (7000 + std::process::id() % 2000).to_string(),
            )
            .output()
            .expect("local_cluster.sh runs");
        assert!(
            o.status.success(),
            "the local Slurm did not start:\n{}\n{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        cluster
    }

    fn conf(&self) -> PathBuf {
        self.dir.join("slurm.conf")
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(common::repo_path("scripts/slurm/local_cluster.sh"))
            .arg("stop")
            .arg(&self.dir)
            .status();
    }
}

#[test]
fn a_sweep_as_a_slurm_job_array_merges_to_the_unsharded_files() {
    let started = std::time::Instant::now();
    let root = std::env::temp_dir().join(format!("virtuesim-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).expect("temp dir");
    let cluster = Cluster::start(&root.join("cluster"));

    let sharded = root.join("sharded");
    let submit = Command::new(common::repo_path("scripts/slurm/submit.sh"))
        .current_dir(common::repo_path(""))
        .env("SLURM_CONF", cluster.conf())
        .env("VIRTUESIM", env!("CARGO_BIN_EXE_virtuesim"))
        .arg("3")
        .arg(&sharded)
        .args(["--wait", "--", "--weights", GRID])
        .args(SETTINGS)
        .output()
        .expect("submit.sh runs");
    let logs = || -> String {
        let mut s = String::new();
        for e in std::fs::read_dir(&sharded).into_iter().flatten().flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "out") {
                s.push_str(&format!("--- {}\n", p.display()));
                s.push_str(&std::fs::read_to_string(&p).unwrap_or_default());
            }
        }
        s
    };
    assert!(
        submit.status.success(),
        "the Slurm jobs failed:\n{}\n{}\n{}",
        String::from_utf8_lossy(&submit.stdout),
        String::from_utf8_lossy(&submit.stderr),
        logs()
    );
    let stdout = String::from_utf8_lossy(&submit.stdout);
    assert!(
        stdout.contains("sweep array job") && stdout.contains("merge job"),
        "{stdout}"
    );
    for k in 1..=3 {
        assert!(
            sharded.join(format!("part-{k}-of-3.json")).is_file(),
            "part {k} written by its array task\n{}",
            logs()
        );
    }

    let whole = root.join("whole");
    let o = Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .current_dir(common::repo_path(""))
        .args(["sweep", "--weights", GRID])
        .args(SETTINGS)
        .arg("--out")
        .arg(&whole)
        .output()
        .expect("virtuesim runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["sweep.csv", "thresholds.csv"] {
        let a = std::fs::read(whole.join(f)).expect(f);
        let b = std::fs::read(sharded.join(f)).unwrap_or_else(|e| panic!("{f}: {e}\n{}", logs()));
        assert!(
            a == b,
            "{f}: the merged Slurm run differs from the unsharded run"
        );
    }
    drop(cluster);
    let _ = std::fs::remove_dir_all(&root);
    eprintln!("slurm sweep test: {:.1} s", started.elapsed().as_secs_f64());
}
