//! Records the program's revision (the git commit, "-dirty" with uncommitted changes to the
//! sources, "unknown" outside a git checkout) as `VIRTUESIM_REVISION`, for the agent
//! fingerprint that logs and manifests carry.

use std::process::Command;

fn git(args: &[&str]) -> Option<std::process::Output> {
    Command::new("git").args(args).output().ok()
}

fn main() {
    for path in [
        ".git/HEAD",
        ".git/index",
        "src",
        "assets",
        "shaders",
        "Cargo.toml",
        "Cargo.lock",
    ] {
        println!("cargo:rerun-if-changed={path}");
    }
    let revision = git(&["rev-parse", "HEAD"])
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .filter(|r| !r.is_empty());
    let revision = match revision {
        Some(r) => {
            let dirty = git(&[
                "status",
                "--porcelain",
                "--",
                "src",
                "assets",
                "shaders",
                "Cargo.toml",
                "Cargo.lock",
                "build.rs",
            ])
            .is_some_and(|o| !o.stdout.is_empty());
            if dirty { format!("{r}-dirty") } else { r }
        }
        None => "unknown".to_string(),
    };
    println!("cargo:rustc-env=VIRTUESIM_REVISION={revision}");
}
