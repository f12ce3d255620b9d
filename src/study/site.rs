//! `virtuesim study`: a render folder → a self-contained static study folder.
//!
//! ```text
//! <out>/index.html style.css study.js   the participant's page (assets/study_site/, built in)
//! <out>/study-config.js                 the design as a script (`file://` cannot fetch JSON)
//! <out>/study.json                      the design (StudyDesign)
//! <out>/videos/<condition>.mp4          the render's videos, checked against its manifest
//! <out>/orders.csv                      the counterbalanced orders
//! <out>/export/                         for survey platforms: videos.csv, survey.csv,
//!                                       orders.csv, transcripts/<condition>.txt
//! <out>/responses/                      what `--serve` collects
//! ```
//! The folder is built in a staging folder beside `out` and moved into place whole; a folder
//! that already holds responses is never replaced.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::captions::{read_captions, transcript};
use super::design::{ConditionVideo, DESIGN_FILE, StudyDesign};
use super::orders::williams_square;
use super::survey::{ATTENTION_CONSTRUCT, Survey, SurveyError};
use crate::cleanup::TempPath;

/// The page's files, built into the binary so a study folder can be made from anywhere.
const PAGE_FILES: [(&str, &str); 3] = [
    (
        "index.html",
        include_str!("../../assets/study_site/index.html"),
    ),
    (
        "style.css",
        include_str!("../../assets/study_site/style.css"),
    ),
    ("study.js", include_str!("../../assets/study_site/study.js")),
];

/// Where `--serve` keeps responses inside a study folder.
pub const RESPONSES_DIR: &str = "responses";

/// Why a study folder could not be made.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("{path}: {message}\n    hint: {hint}")]
    Render {
        path: PathBuf,
        message: String,
        hint: String,
    },
    #[error(transparent)]
    Survey(#[from] SurveyError),
    #[error(
        "{0} holds responses: a study folder with data is never replaced\n    hint: choose another --out, or move the responses away first"
    )]
    HasResponses(PathBuf),
    #[error("{0}")]
    Io(String),
}

fn io(what: &str, path: &Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::Io(format!("cannot {what} {}: {e}", path.display()))
}

/// What was written.
#[derive(Debug)]
pub struct StudySummary {
    pub out: PathBuf,
    pub design: StudyDesign,
}

/// Builds the study folder `out` from the render in `render_dir` and the survey file.
pub fn build_study(
    render_dir: &Path,
    survey: &Path,
    out: &Path,
) -> Result<StudySummary, StudyError> {
    let survey = Survey::load(survey)?;
    let manifest = read_manifest(render_dir)?;
    refuse_folder_with_responses(out)?;
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(|e| io("create", parent, e))?;
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let staging = TempPath::new(parent.join(format!(".{name}.staging-{}", std::process::id())));
    let _ = std::fs::remove_dir_all(staging.path());
    let design = design_from(render_dir, &manifest, survey)?;
    write_folder(staging.path(), render_dir, &manifest, &design)?;
    publish(staging, out)?;
    Ok(StudySummary {
        out: out.to_path_buf(),
        design,
    })
}

fn render_error(path: &Path, message: impl Into<String>, hint: &str) -> StudyError {
    StudyError::Render {
        path: path.to_path_buf(),
        message: message.into(),
        hint: hint.into(),
    }
}

fn read_manifest(render_dir: &Path) -> Result<Value, StudyError> {
    let path = render_dir.join("manifest.json");
    let text = crate::input::read_text(&path, crate::input::MAX_INPUT_BYTES).map_err(|e| {
        render_error(
            &path,
            format!("cannot read it ({e})"),
            "give the folder `virtuesim render` wrote, e.g. videos/toolkit",
        )
    })?;
    serde_json::from_str(&text).map_err(|e| {
        render_error(
            &path,
            format!("not a render manifest: {e}"),
            "render again with `virtuesim render`",
        )
    })
}

fn refuse_folder_with_responses(out: &Path) -> Result<(), StudyError> {
    let responses = out.join(RESPONSES_DIR);
    let has_any = std::fs::read_dir(&responses)
        .map(|mut d| d.next().is_some())
        .unwrap_or(false);
    if has_any {
        return Err(StudyError::HasResponses(out.to_path_buf()));
    }
    if out.exists() && !out.join(DESIGN_FILE).is_file() {
        return Err(render_error(
            out,
            "exists and is not a study folder",
            "choose a new --out (a study folder is replaced whole)",
        ));
    }
    Ok(())
}

/// The conditions of the manifest, their videos checked, with factors and orders.
fn design_from(
    render_dir: &Path,
    manifest: &Value,
    survey: Survey,
) -> Result<StudyDesign, StudyError> {
    let mpath = render_dir.join("manifest.json");
    let list = manifest["conditions"]
        .as_array()
        .filter(|l| l.len() >= 2)
        .ok_or_else(|| {
            render_error(
                &mpath,
                "fewer than two conditions",
                "a study compares conditions: render at least two",
            )
        })?;
    let mut conditions = Vec::new();
    for (i, c) in list.iter().enumerate() {
        conditions.push(condition_video(render_dir, &mpath, i, c)?);
    }
    let factors = factors_of(&conditions);
    for c in &mut conditions {
        c.levels = factors
            .iter()
            .map(|f| (f.clone(), c.weights.get(f).copied().unwrap_or(0.0) > 0.0))
            .collect();
    }
    for construct in &survey.constructs {
        if let Some(f) = &construct.factor
            && !factors.contains(f)
        {
            return Err(render_error(
                &mpath,
                format!(
                    "the survey's construct `{}` measures factor `{f}`, which the render's conditions do not vary",
                    construct.id
                ),
                &format!(
                    "factors of this render: {}; render conditions that vary it, or change the survey",
                    if factors.is_empty() {
                        "none".to_string()
                    } else {
                        factors.join(", ")
                    }
                ),
            ));
        }
    }
    let names: Vec<&String> = conditions.iter().map(|c| &c.condition).collect();
    let orders = williams_square(conditions.len())
        .into_iter()
        .map(|row| row.into_iter().map(|i| names[i].clone()).collect())
        .collect();
    Ok(StudyDesign {
        format: 1,
        scene: manifest["scene"].as_str().unwrap_or("").to_string(),
        program_version: env!("CARGO_PKG_VERSION").to_string(),
        videos_have_audio: manifest["audio"].as_bool().unwrap_or(false),
        factors,
        conditions,
        orders,
        survey,
    })
}

/// Weight names that are 0 in some conditions and > 0 in others, sorted.
fn factors_of(conditions: &[ConditionVideo]) -> Vec<String> {
    let mut names: Vec<&String> = conditions.iter().flat_map(|c| c.weights.keys()).collect();
    names.sort();
    names.dedup();
    names
        .into_iter()
        .filter(|n| {
            let on = |c: &ConditionVideo| c.weights.get(*n).copied().unwrap_or(0.0) > 0.0;
            conditions.iter().any(on) && !conditions.iter().all(on)
        })
        .cloned()
        .collect()
}

fn condition_video(
    render_dir: &Path,
    mpath: &Path,
    i: usize,
    c: &Value,
) -> Result<ConditionVideo, StudyError> {
    let field = |k: &str| {
        c[k].as_str().map(str::to_string).ok_or_else(|| {
            render_error(
                mpath,
                format!("conditions[{i}].{k} is missing"),
                "render again with `virtuesim render`",
            )
        })
    };
    let condition = field("condition")?;
    crate::input::check_plain_name(&condition).map_err(|why| {
        render_error(
            mpath,
            format!("conditions[{i}].condition: {why}"),
            crate::input::PLAIN_NAME_HINT,
        )
    })?;
    let video_name = field("video")?;
    let video = render_dir.join(Path::new(&video_name).file_name().unwrap_or_default());
    let bytes = crate::input::read_bytes(&video, 4 << 30).map_err(|e| {
        render_error(
            &video,
            format!("cannot read the video ({e})"),
            "render again: the folder lacks a video its manifest lists",
        )
    })?;
    let hash = blake3::hash(&bytes).to_hex().to_string();
    if Some(hash.as_str()) != c["video_blake3"].as_str() {
        return Err(render_error(
            &video,
            "differs from the video the manifest lists (blake3)",
            "the folder was changed after the render: render again",
        ));
    }
    let info = crate::video::probe::probe(&video)
        .map_err(|e| render_error(&video, e.to_string(), "./scripts/setup.sh installs ffmpeg"))?;
    if info.codec != "h264" || (info.has_audio && info.audio_codec.as_deref() != Some("aac")) {
        return Err(render_error(
            &video,
            format!(
                "codecs {} / {:?}: browsers need H.264 and AAC",
                info.codec, info.audio_codec
            ),
            "render with `virtuesim render`, which writes H.264/AAC",
        ));
    }
    let captions = read_captions(&video, info.has_subtitles)
        .map_err(|m| render_error(&video, m, "./scripts/setup.sh installs ffmpeg"))?;
    let weights = c["weights"]
        .as_object()
        .map(|m| {
            m.iter()
                .filter_map(|(k, v)| Some((k.clone(), v.as_f64()?)))
                .collect()
        })
        .unwrap_or_default();
    let metrics = c["metrics"]
        .as_object()
        .map(|m| {
            m.iter()
                .filter(|(_, v)| v.is_number() || v.is_null())
                .map(|(k, v)| (k.clone(), v.as_f64()))
                .collect()
        })
        .unwrap_or_default();
    Ok(ConditionVideo {
        label: c["label"].as_str().unwrap_or(&condition).to_string(),
        video: format!("videos/{condition}.mp4"),
        duration_s: info.duration_s,
        video_blake3: hash,
        weights,
        levels: BTreeMap::new(),
        captions,
        metrics,
        condition,
    })
}

fn write(path: &Path, text: &str) -> Result<(), StudyError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| io("create", dir, e))?;
    }
    std::fs::write(path, text).map_err(|e| io("write", path, e))
}

fn write_folder(
    dir: &Path,
    render_dir: &Path,
    manifest: &Value,
    design: &StudyDesign,
) -> Result<(), StudyError> {
    for (name, text) in PAGE_FILES {
        write(&dir.join(name), text)?;
    }
    let json = serde_json::to_string_pretty(design).map_err(|e| StudyError::Io(e.to_string()))?;
    write(&dir.join(DESIGN_FILE), &format!("{json}\n"))?;
    write(
        &dir.join("study-config.js"),
        &format!("window.VIRTUESIM_STUDY = {json};\n"),
    )?;
    let orders = orders_csv(design);
    write(&dir.join("orders.csv"), &orders)?;
    write(&dir.join("export/orders.csv"), &orders)?;
    write(&dir.join("export/videos.csv"), &videos_csv(design))?;
    write(&dir.join("export/survey.csv"), &survey_csv(&design.survey))?;
    std::fs::create_dir_all(dir.join("videos")).map_err(|e| io("create", dir, e))?;
    std::fs::create_dir_all(dir.join(RESPONSES_DIR)).map_err(|e| io("create", dir, e))?;
    for (c, m) in design
        .conditions
        .iter()
        .zip(manifest["conditions"].as_array().into_iter().flatten())
    {
        write(
            &dir.join(format!("export/transcripts/{}.txt", c.condition)),
            &transcript(&c.captions),
        )?;
        let from = render_dir.join(
            Path::new(m["video"].as_str().unwrap_or(""))
                .file_name()
                .unwrap_or_default(),
        );
        let to = dir.join(&c.video);
        std::fs::copy(&from, &to).map_err(|e| io("copy", &from, e))?;
    }
    Ok(())
}

/// `row,participants,position_1..n`: participant p sees row (p − 1) mod rows.
fn orders_csv(design: &StudyDesign) -> String {
    let n = design.conditions.len();
    let rows = design.orders.len();
    let mut out = String::from("row,participants");
    for k in 1..=n {
        let _ = write!(out, ",position_{k}");
    }
    out.push('\n');
    for (r, order) in design.orders.iter().enumerate() {
        let _ = writeln!(out, "{r},{}+{rows}k,{}", r + 1, order.join(","));
    }
    out
}

fn videos_csv(design: &StudyDesign) -> String {
    let mut out = String::from("condition,file,duration_s,blake3,captions");
    for f in &design.factors {
        let _ = write!(out, ",{f}_on");
    }
    out.push('\n');
    for c in &design.conditions {
        let _ = write!(
            out,
            "{},{},{:.3},{},{}",
            c.condition,
            c.video,
            c.duration_s,
            c.video_blake3,
            c.captions.len()
        );
        for f in &design.factors {
            let _ = write!(out, ",{}", u8::from(c.levels[f]));
        }
        out.push('\n');
    }
    out
}

/// The statements in the order shown, for importing into a survey platform.
fn survey_csv(survey: &Survey) -> String {
    let mut out = String::from("position,item,construct,reverse,scale_min,scale_max,text\n");
    for (k, id) in survey.shown_order().iter().enumerate() {
        let (construct, reverse, text) = match survey.item(id) {
            Some(item) => (item.construct.as_str(), item.reverse, item.text.as_str()),
            None => (
                ATTENTION_CONSTRUCT,
                false,
                survey.attention_check.text.as_str(),
            ),
        };
        let _ = writeln!(
            out,
            "{},{id},{construct},{},{},{},\"{}\"",
            k + 1,
            u8::from(reverse),
            survey.scale.min,
            survey.scale.max,
            text.replace('"', "\"\"")
        );
    }
    out
}

/// Moves the staged folder to `out`, replacing a previous study folder (without responses).
fn publish(staging: TempPath, out: &Path) -> Result<(), StudyError> {
    let old = TempPath::new(out.with_file_name(format!(
        ".{}.old-{}",
        out.file_name().unwrap_or_default().to_string_lossy(),
        std::process::id()
    )));
    if out.exists() {
        std::fs::rename(out, old.path()).map_err(|e| io("move aside", out, e))?;
    }
    if let Err(e) = std::fs::rename(staging.path(), out) {
        // Put the previous folder back: a failed run changes nothing.
        let _ = std::fs::rename(old.path(), out);
        return Err(io("move into place", out, e));
    }
    staging.keep();
    let _ = std::fs::remove_dir_all(old.path());
    Ok(())
}
