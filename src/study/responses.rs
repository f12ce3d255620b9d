//! The responses file: one CSV row per participant × video × statement (the attention check
//! included), in the columns of [`HEADER`]. The page, the server and the simulated
//! participants write it; `virtuesim analyze` reads it.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::design::StudyDesign;
use super::survey::ATTENTION_CONSTRUCT;

/// The columns, in order.
pub const HEADER: [&str; 12] = [
    "participant",
    "position",
    "condition",
    "item",
    "construct",
    "reverse",
    "response",
    "video_started_at",
    "video_ended_at",
    "answered_at",
    "watch_s",
    "survey_s",
];

/// One response.
#[derive(Clone, Debug, PartialEq)]
pub struct ResponseRow {
    /// From 1; picks the order row.
    pub participant: u32,
    /// The video's place in the participant's order, from 1.
    pub position: u32,
    pub condition: String,
    pub item: String,
    /// The statement's construct, or `attention_check`.
    pub construct: String,
    pub reverse: bool,
    /// As given (not reverse-scored).
    pub response: i32,
    /// ISO 8601 times (UTC) when the video started and ended, and the survey was submitted.
    pub video_started_at: String,
    pub video_ended_at: String,
    pub answered_at: String,
    /// Seconds from the video's start to its end, and from its end to the survey's submission.
    pub watch_s: f64,
    pub survey_s: f64,
}

/// Why a responses file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ResponsesError {
    #[error("cannot read responses file {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{origin}:{line}: {message}\n    hint: {hint}")]
    Row {
        origin: String,
        line: usize,
        message: String,
        hint: String,
    },
    #[error("{origin}: {message}\n    hint: {hint}")]
    Design {
        origin: String,
        message: String,
        hint: String,
    },
}

/// The CSV text of `rows`, header first.
pub fn write_responses(rows: &[ResponseRow]) -> String {
    let mut out = HEADER.join(",");
    out.push('\n');
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{:.3},{:.3}",
            r.participant,
            r.position,
            r.condition,
            r.item,
            r.construct,
            u8::from(r.reverse),
            r.response,
            r.video_started_at,
            r.video_ended_at,
            r.answered_at,
            r.watch_s,
            r.survey_s
        );
    }
    out
}

/// Reads a responses file (rows in file order).
pub fn read_responses(path: &Path) -> Result<Vec<ResponseRow>, ResponsesError> {
    let text = crate::input::read_text(path, crate::input::MAX_INPUT_BYTES).map_err(|e| {
        ResponsesError::Read {
            path: path.to_path_buf(),
            source: e,
        }
    })?;
    parse_responses(&text, &path.display().to_string())
}

/// Parses a responses CSV; `origin` names it in messages. Cells are plain (ids, numbers, ISO
/// times): a quoted cell or a cell with a comma is refused rather than guessed at.
pub fn parse_responses(text: &str, origin: &str) -> Result<Vec<ResponseRow>, ResponsesError> {
    let row_error = |line: usize, message: String, hint: &str| ResponsesError::Row {
        origin: origin.to_string(),
        line,
        message,
        hint: hint.to_string(),
    };
    let mut lines = text.lines().enumerate();
    let header = lines.next().map(|(_, l)| l.trim_end_matches('\r'));
    if header != Some(HEADER.join(",").as_str()) {
        return Err(row_error(
            1,
            format!("the header is not `{}`", HEADER.join(",")),
            "a responses file starts with the header virtuesim writes (see docs/data.md)",
        ));
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        let line = line.trim_end_matches('\r');
        if line.is_empty() {
            continue;
        }
        rows.push(parse_row(line).map_err(|(m, h)| row_error(i + 1, m, h))?);
    }
    Ok(rows)
}

fn parse_row(line: &str) -> Result<ResponseRow, (String, &'static str)> {
    let cells: Vec<&str> = line.split(',').collect();
    if cells.len() != HEADER.len() || line.contains('"') {
        return Err((
            format!("{} cells where {} are expected", cells.len(), HEADER.len()),
            "one cell per column, no quotes or commas inside cells",
        ));
    }
    fn num<T: std::str::FromStr>(cells: &[&str], i: usize) -> Result<T, (String, &'static str)> {
        cells[i].trim().parse().map_err(|_| {
            (
                format!("column `{}`: `{}` is not a number", HEADER[i], cells[i]),
                "write a plain number",
            )
        })
    }
    let text = |i: usize| -> Result<String, (String, &'static str)> {
        let c = cells[i].trim();
        if c.is_empty() {
            Err((format!("column `{}` is empty", HEADER[i]), "fill it in"))
        } else {
            Ok(c.to_string())
        }
    };
    let reverse = match cells[5].trim() {
        "0" => false,
        "1" => true,
        other => {
            return Err((
                format!("column `reverse`: `{other}` is not 0 or 1"),
                "1 for a reverse-coded statement, else 0",
            ));
        }
    };
    let finite = |i: usize| -> Result<f64, (String, &'static str)> {
        let v: f64 = num(&cells, i)?;
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err((
                format!("column `{}`: {v} is not ≥ 0", HEADER[i]),
                "seconds ≥ 0",
            ))
        }
    };
    Ok(ResponseRow {
        participant: num(&cells, 0)?,
        position: num(&cells, 1)?,
        condition: text(2)?,
        item: text(3)?,
        construct: text(4)?,
        reverse,
        response: num(&cells, 6)?,
        video_started_at: text(7)?,
        video_ended_at: text(8)?,
        answered_at: text(9)?,
        watch_s: finite(10)?,
        survey_s: finite(11)?,
    })
}

/// Checks rows against the design: known conditions and statements with their constructs and
/// coding, responses on the scale, and each participant complete (every condition once, every
/// statement once per condition, positions 1..=n). With `strict_order`, positions must follow
/// the participant's row of the Latin square (the page's own files). Returns the participants.
pub fn check_responses(
    rows: &[ResponseRow],
    design: &StudyDesign,
    strict_order: bool,
    origin: &str,
) -> Result<BTreeSet<u32>, ResponsesError> {
    let fail = |message: String, hint: &str| ResponsesError::Design {
        origin: origin.to_string(),
        message,
        hint: hint.to_string(),
    };
    let survey = &design.survey;
    let mut seen: BTreeMap<u32, BTreeMap<String, (u32, BTreeSet<String>)>> = BTreeMap::new();
    for (i, r) in rows.iter().enumerate() {
        let at = format!("row {} (participant {})", i + 1, r.participant);
        if r.participant == 0 {
            return Err(fail(
                format!("{at}: participant 0"),
                "participants count from 1",
            ));
        }
        if design.condition(&r.condition).is_none() {
            return Err(fail(
                format!("{at}: unknown condition `{}`", r.condition),
                "the file belongs to another study: give its own study folder",
            ));
        }
        let (construct, reverse) = if r.item == survey.attention_check.id {
            (ATTENTION_CONSTRUCT, false)
        } else if let Some(item) = survey.item(&r.item) {
            (item.construct.as_str(), item.reverse)
        } else {
            return Err(fail(
                format!("{at}: unknown statement `{}`", r.item),
                "the file belongs to another survey: give its own study folder",
            ));
        };
        if r.construct != construct || r.reverse != reverse {
            return Err(fail(
                format!(
                    "{at}: statement `{}` is recorded as {}/{}",
                    r.item, r.construct, r.reverse
                ),
                "the survey file changed after the responses were collected",
            ));
        }
        if !(survey.scale.min..=survey.scale.max).contains(&r.response) {
            return Err(fail(
                format!("{at}: response {} is off the scale", r.response),
                "responses are integers on the survey's scale",
            ));
        }
        let per = seen.entry(r.participant).or_default();
        let (position, items) = per
            .entry(r.condition.clone())
            .or_insert_with(|| (r.position, BTreeSet::new()));
        if *position != r.position || !items.insert(r.item.clone()) {
            return Err(fail(
                format!(
                    "{at}: statement `{}` of `{}` is recorded twice",
                    r.item, r.condition
                ),
                "each participant rates each statement once per video",
            ));
        }
    }
    let shown = survey.shown_order().len();
    let n = design.conditions.len();
    for (p, per) in &seen {
        let mut positions: Vec<u32> = per.values().map(|(pos, _)| *pos).collect();
        positions.sort_unstable();
        let complete = per.len() == n
            && per.values().all(|(_, items)| items.len() == shown)
            && positions == (1..=n as u32).collect::<Vec<_>>();
        if !complete {
            return Err(fail(
                format!("participant {p} is incomplete"),
                "a participant's rows cover every video and every statement",
            ));
        }
        if strict_order {
            let order = design.order_of(*p);
            for (cond, (pos, _)) in per {
                if order.get(*pos as usize - 1) != Some(cond) {
                    return Err(fail(
                        format!(
                            "participant {p} saw `{cond}` at position {pos}, not in the order of row {}",
                            (*p as usize - 1) % design.orders.len()
                        ),
                        "the page shows the videos in the participant's row of orders.csv",
                    ));
                }
            }
        }
    }
    Ok(seen.into_keys().collect())
}
