//! Writes an analysis folder: every file into a hidden staging folder beside it, then the
//! staging folder renamed into place, so that a failed or interrupted run leaves no half
//! written folder, and a previous analysis stays until the new one is complete.

use std::path::{Path, PathBuf};

use crate::cleanup::TempPath;
use crate::study::StudyDesign;

use super::analyze::Analysis;
use super::error::AnalysisError;
use super::{plots, report, tables};

/// The files of an analysis folder (docs/analysis.md).
pub const OUTPUT_FILES: [&str; 10] = [
    "scores.csv",
    "reliability.csv",
    "rq1_manova.csv",
    "rq1_univariate.csv",
    "means.csv",
    "rq2_confusion.csv",
    "rq2_accuracy.csv",
    "means.png",
    "confusion.png",
    "report.html",
];

fn write_error(path: &Path, message: impl std::fmt::Display) -> AnalysisError {
    AnalysisError::Write {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

/// Refuses an `out` that exists and is not an analysis folder (a file, or a folder with
/// other files in it), since publishing replaces the whole folder.
pub fn check_out(out: &Path) -> Result<(), AnalysisError> {
    if !out.exists() {
        return Ok(());
    }
    if !out.is_dir() {
        return Err(write_error(out, "it is a file, not a folder"));
    }
    let entries = std::fs::read_dir(out).map_err(|e| write_error(out, e))?;
    let mut foreign: Vec<String> = entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !OUTPUT_FILES.contains(&n.as_str()))
        .collect();
    foreign.sort();
    if foreign.is_empty() {
        Ok(())
    } else {
        foreign.truncate(5);
        Err(AnalysisError::OutNotAnalysis {
            path: out.to_path_buf(),
            names: foreign.join(", "),
        })
    }
}

/// Writes the analysis into `out` (created, or replaced if it holds a previous analysis).
/// Returns the file names written.
pub fn write_outputs(
    analysis: &Analysis,
    design: &StudyDesign,
    out: &Path,
) -> Result<Vec<&'static str>, AnalysisError> {
    check_out(out)?;
    let absolute = std::path::absolute(out).map_err(|e| write_error(out, e))?;
    let (Some(parent), Some(name)) = (absolute.parent(), absolute.file_name()) else {
        return Err(write_error(out, "not a folder that can be created"));
    };
    let name = name.to_string_lossy().into_owned();
    std::fs::create_dir_all(parent).map_err(|e| write_error(parent, e))?;
    // A killed run's staging folders (this program's `.NAME.PID.partial` names) go first.
    crate::cleanup::sweep_stale(parent, &[]);
    let pid = std::process::id();
    let staging = TempPath::new(parent.join(format!(".{name}.{pid}.partial")));
    let _ = std::fs::remove_dir_all(staging.path());
    std::fs::create_dir(staging.path()).map_err(|e| write_error(staging.path(), e))?;
    let dir = staging.path();
    let texts = [
        ("scores.csv", tables::scores_csv(analysis)),
        ("reliability.csv", tables::reliability_csv(analysis)),
        ("rq1_manova.csv", tables::manova_csv(analysis)),
        ("rq1_univariate.csv", tables::univariate_csv(analysis)),
        ("means.csv", tables::means_csv(analysis, design)),
        ("rq2_confusion.csv", tables::confusion_csv(analysis)),
        ("rq2_accuracy.csv", tables::accuracy_csv(analysis)),
        ("report.html", report::report_html(analysis, design)),
    ];
    for (file, text) in &texts {
        let path = dir.join(file);
        std::fs::write(&path, text).map_err(|e| write_error(&path, e))?;
    }
    let means = dir.join("means.png");
    plots::write_means_plot(analysis, design, &means).map_err(|e| write_error(&means, e))?;
    let confusion = dir.join("confusion.png");
    plots::write_confusion_plot(analysis, &confusion).map_err(|e| write_error(&confusion, e))?;
    publish(
        staging,
        &absolute,
        &parent.join(format!(".{name}.{pid}.old.partial")),
    )?;
    Ok(OUTPUT_FILES.to_vec())
}

/// Renames `staging` to `out`; a previous `out` is moved aside to `old` first, put back if
/// the rename fails, and removed once the new folder is in place.
fn publish(staging: TempPath, out: &Path, old: &PathBuf) -> Result<(), AnalysisError> {
    let had_previous = out.exists();
    if had_previous {
        let _ = std::fs::remove_dir_all(old);
        std::fs::rename(out, old).map_err(|e| {
            write_error(out, format!("cannot move the previous analysis aside: {e}"))
        })?;
    }
    if let Err(e) = std::fs::rename(staging.path(), out) {
        if had_previous {
            let _ = std::fs::rename(old, out);
        }
        return Err(write_error(
            out,
            format!("cannot move the new analysis into place: {e}"),
        ));
    }
    staging.keep();
    if had_previous {
        let _ = std::fs::remove_dir_all(old);
    }
    Ok(())
}
