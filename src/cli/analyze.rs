//! `virtuesim analyze RESPONSES.csv`: the statistics of the video study (exclusions,
//! reliability, RQ1's within-subjects MANOVA, RQ2's confusion matrix) into an analysis folder
//! with CSVs, two figures and report.html. Bad input exits 2 and writes nothing.

use std::path::{Path, PathBuf};

use virtuesim::analysis::{analyze_named, check_out, summary, write_outputs};
use virtuesim::study::design::DESIGN_FILE;
use virtuesim::study::{StudyDesign, read_responses};

use super::invalid;

#[derive(clap::Args)]
pub struct Args {
    /// The responses file (the CSV the study page, `study --serve` or `study --simulate` writes).
    responses: PathBuf,
    /// The study folder holding study.json (default: the folder of the responses file, or the
    /// one above it).
    #[arg(long)]
    study: Option<PathBuf>,
    /// Output folder (default: <study folder>/analysis); replaced as a whole when complete.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// The folder a file is in (`.` for a bare file name).
fn folder_of(file: &Path) -> PathBuf {
    match file.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if !args.responses.is_file() {
        return Err(invalid(format!(
            "error: the responses file {} {}\n    hint: give the CSV of a study's responses (e.g. <study folder>/responses.csv)",
            args.responses.display(),
            if args.responses.exists() {
                "is not a file"
            } else {
                "does not exist"
            }
        )));
    }
    let study = args.study.clone().unwrap_or_else(|| {
        // The file's own folder (a simulated run keeps a copy of study.json there), else the
        // study folder above it (`study --serve` stores responses in <study>/responses/).
        let folder = folder_of(&args.responses);
        match folder.parent() {
            Some(up) if !folder.join(DESIGN_FILE).is_file() && up.join(DESIGN_FILE).is_file() => {
                up.to_path_buf()
            }
            _ => folder,
        }
    });
    let out = args.out.clone().unwrap_or_else(|| study.join("analysis"));
    let error = |e: &dyn std::fmt::Display| invalid(format!("error: {e}"));
    check_out(&out).map_err(|e| error(&e))?;
    let design = StudyDesign::load(&study).map_err(|e| error(&e))?;
    let rows = read_responses(&args.responses).map_err(|e| error(&e))?;
    let origin = args.responses.display().to_string();
    let analysis = analyze_named(&rows, &design, &origin).map_err(|e| error(&e))?;
    print!("{}", summary(&analysis));
    write_outputs(&analysis, &design, &out).map_err(|e| error(&e))?;
    println!(
        "wrote the analysis (report.html, CSVs, means.png, confusion.png) to {}",
        out.display()
    );
    Ok(())
}
