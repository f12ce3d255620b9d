//! Regression test for issue 13 (golden logs that replayed under the test profile diverged
//! under the release profile): no code that reaches the simulation, the planner, the belief or
//! an output file may call the platform's libm. Such calls go through `virtuesim::math`
//! (the `libm` crate), whose results are the same bits in every build and on every CPU.
//!
//! `render/` and `video/` are exempt: they only make pixels and sound, which no log records.

use std::path::{Path, PathBuf};

/// Float methods whose result std leaves to the platform's libm or to LLVM (`powi`,
/// `mul_add`'s fused or unfused fallback). `powi(2)` with a literal 2 is exact (one
/// multiplication) and allowed.
const PLATFORM_MATH: &[&str] = &[
    "exp", "exp2", "exp_m1", "ln", "ln_1p", "log", "log2", "log10", "powf", "powi", "sin", "cos",
    "tan", "sin_cos", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "asinh", "acosh",
    "atanh", "hypot", "cbrt", "mul_add", "gamma", "ln_gamma",
];

const EXEMPT: &[&str] = &["src/render/", "src/video/", "src/math.rs"];

/// Every `file:line: text` in `source` that calls a platform math method.
fn platform_math_calls(name: &str, source: &str) -> Vec<String> {
    let mut found = Vec::new();
    for (i, line) in source.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        for f in PLATFORM_MATH {
            for pattern in [format!(".{f}("), format!("f32::{f}("), format!("f64::{f}(")] {
                let mut rest = code;
                while let Some(at) = rest.find(&pattern) {
                    let after = &rest[at + pattern.len()..];
                    let literal_square = *f == "powi" && after.starts_with("2)");
                    if !literal_square {
                        found.push(format!("{name}:{}: {}", i + 1, line.trim()));
                    }
                    rest = after;
                }
            }
        }
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn release_and_test_builds_diverged_no_platform_libm_in_simulation_or_planning_code() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    assert!(files.len() > 50, "found only {} source files", files.len());
    let mut found = Vec::new();
    for f in &files {
        let rel = f
            .strip_prefix(root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if EXEMPT.iter().any(|e| rel.starts_with(e)) {
            continue;
        }
        let source = std::fs::read_to_string(f).unwrap();
        found.extend(platform_math_calls(&rel, &source));
    }
    assert!(
        found.is_empty(),
        "platform libm calls (use virtuesim::math instead, see src/math.rs):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_scanner_finds_a_planted_platform_call() {
    let planted = "fn f(z: f64) -> f64 {\n    let w = 1.0 / (1.0 + z.exp());\n    w * f32::atan2(1.0, 2.0) as f64 // .sin( in a comment is fine\n}\n";
    let found = platform_math_calls("planted.rs", planted);
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(found[0].starts_with("planted.rs:2:"), "{found:?}");
    assert!(found[1].starts_with("planted.rs:3:"), "{found:?}");
    assert!(platform_math_calls("ok.rs", "let v = (x - m).powi(2);").is_empty());
    assert_eq!(platform_math_calls("bad.rs", "let v = g.powi(n);").len(), 1);
}
