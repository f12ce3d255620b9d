//! The participant's page of a study folder, run in headless Chromium (issue 17): a tiny study
//! is rendered (with audio), made into a study folder with `virtuesim study` and served with
//! `virtuesim study --serve`; participant 3 goes through consent, instructions, all four
//! videos (each checked in the page to have really played, with sound and captions, and to
//! refuse seeking, pausing and speeding up) and their surveys, and the server's responses file
//! is checked against the study's order and the answers given. A second test opens the same
//! folder from disk (file://): it plays with captions and, with no server to send to, the final
//! page offers the answers as a download. Screenshots of every page are kept under
//! `target/study-browser/`.
//!
//! Needs Chromium and chromedriver: `./scripts/setup.sh` installs them. Without them the tests
//! fail (they are never skipped).

mod common;

use common::{output_text as text, virtuesim};
#[path = "common/webdriver.rs"]
mod webdriver;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::sync::OnceLock;
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use virtuesim::study::responses::HEADER;
use webdriver::{Options, Session};

trait Must<T> {
    fn must(self, what: &str) -> T;
}

impl<T> Must<T> for Result<T, String> {
    fn must(self, what: &str) -> T {
        self.unwrap_or_else(|e| panic!("{what}: {e}"))
    }
}

/// Where the screenshots go: `target/study-browser/`.
fn artefacts() -> PathBuf {
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR"));
    tmp.parent().unwrap_or(tmp).join("study-browser")
}

/// The study folder both tests use, made once.
struct Study {
    site: PathBuf,
    design: Value,
}

impl Study {
    fn survey(&self) -> &Value {
        &self.design["survey"]
    }

    /// Statement ids as shown (Survey::shown_order): the attention check at its position.
    fn shown(&self) -> Vec<String> {
        let s = self.survey();
        let mut ids: Vec<String> = s["items"]
            .as_array()
            .expect("survey items")
            .iter()
            .map(|i| i["id"].as_str().expect("item id").to_string())
            .collect();
        let at =
            (s["attention_check"]["position"].as_u64().expect("position") as usize).min(ids.len());
        ids.insert(at, self.attention().to_string());
        ids
    }

    fn attention(&self) -> &str {
        self.survey()["attention_check"]["id"]
            .as_str()
            .expect("attention id")
    }

    /// The order participant `p` sees (StudyDesign::order_of): row (p − 1) mod rows.
    fn order_of(&self, p: u64) -> Vec<String> {
        let orders = self.design["orders"].as_array().expect("orders");
        orders[(p as usize - 1) % orders.len()]
            .as_array()
            .expect("order row")
            .iter()
            .map(|c| c.as_str().expect("condition").to_string())
            .collect()
    }

    fn condition(&self, name: &str) -> &Value {
        self.design["conditions"]
            .as_array()
            .expect("conditions")
            .iter()
            .find(|c| c["condition"] == name)
            .unwrap_or_else(|| panic!("no condition {name}"))
    }

    fn scale(&self) -> (i64, i64) {
        let s = &self.survey()["scale"];
        (
            s["min"].as_i64().expect("min"),
            s["max"].as_i64().expect("max"),
        )
    }

    /// The answer participant `p` gives to the `k`-th shown statement of the video at
    /// `position` (from 1): a fixed pattern over the scale; the attention check answered right.
    fn answer(&self, p: u64, position: usize, k: usize) -> i64 {
        if self.shown()[k] == self.attention() {
            return self.survey()["attention_check"]["answer"]
                .as_i64()
                .expect("answer");
        }
        let (min, max) = self.scale();
        min + ((3 * k + 2 * position + p as usize) as i64) % (max - min + 1)
    }
}

fn study() -> &'static Study {
    static STUDY: OnceLock<Result<Study, String>> = OnceLock::new();
    STUDY
        .get_or_init(prepare)
        .as_ref()
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Renders the tiny study (with audio) and makes its study folder.
fn prepare() -> Result<Study, String> {
    // Before the slow part: without a browser the tests cannot run at all.
    webdriver::find_browser()?;
    let t0 = Instant::now();
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("study-browser");
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).map_err(|e| format!("create {}: {e}", root.display()))?;
    let render = root.join("render");
    let o = virtuesim()
        .args([
            "render",
            "--resolution",
            "320x180",
            "--fps",
            "10",
            "--max-seconds",
            "4",
        ])
        .args(["--sims", "300", "--jobs", "2", "--out"])
        .arg(&render)
        .output()
        .map_err(|e| format!("run virtuesim render: {e}"))?;
    if !o.status.success() {
        return Err(format!("virtuesim render failed:\n{}", text(&o)));
    }
    let t_render = t0.elapsed();
    let site = root.join("site");
    let o = virtuesim()
        .arg("study")
        .arg(&render)
        .arg("--out")
        .arg(&site)
        .output()
        .map_err(|e| format!("run virtuesim study: {e}"))?;
    if !o.status.success() {
        return Err(format!("virtuesim study failed:\n{}", text(&o)));
    }
    let json = std::fs::read_to_string(site.join("study.json"))
        .map_err(|e| format!("read {}/study.json: {e}", site.display()))?;
    let design: Value = serde_json::from_str(&json).map_err(|e| format!("study.json: {e}"))?;
    eprintln!(
        "study-browser: render {:.1} s, study folder {:.1} s",
        t_render.as_secs_f64(),
        (t0.elapsed() - t_render).as_secs_f64()
    );
    Ok(Study { site, design })
}

/// `virtuesim study --serve SITE --port 0`, killed on drop.
struct Server {
    child: Child,
    url: String,
    _lines: Receiver<String>,
}

impl Server {
    fn start(site: &Path) -> Server {
        let mut child = virtuesim()
            .args(["study", "--serve"])
            .arg(site)
            .args(["--port", "0"])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start virtuesim study --serve");
        let (tx, rx) = channel();
        for stream in [
            child
                .stdout
                .take()
                .map(|s| Box::new(s) as Box<dyn std::io::Read + Send>),
            child
                .stderr
                .take()
                .map(|s| Box::new(s) as Box<dyn std::io::Read + Send>),
        ]
        .into_iter()
        .flatten()
        {
            let tx = tx.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(stream).lines().map_while(Result::ok) {
                    eprintln!("server: {line}");
                    let _ = tx.send(line);
                }
            });
        }
        let deadline = Instant::now() + Duration::from_secs(30);
        let mut seen = Vec::new();
        let url = loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match rx.recv_timeout(left) {
                Ok(line) => {
                    if line.starts_with("serving ")
                        && let Some(url) = line
                            .split_whitespace()
                            .rev()
                            .find(|w| w.starts_with("http://127.0.0.1:"))
                    {
                        break url.to_string();
                    }
                    seen.push(line);
                }
                Err(_) => {
                    let _ = child.kill();
                    panic!(
                        "virtuesim study --serve printed no `serving <dir> on http://127.0.0.1:<port>/` line in 30 s:\n{}",
                        seen.join("\n")
                    );
                }
            }
        };
        Server {
            child,
            url,
            _lines: rx,
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn open_browser(name: &str, download_dir: Option<PathBuf>) -> Session {
    let dir = artefacts();
    std::fs::create_dir_all(&dir).expect("create target/study-browser");
    Session::start(&Options {
        download_dir,
        log: Some(dir.join(format!("{name}-chromedriver.log"))),
        ..Options::default()
    })
    .unwrap_or_else(|e| panic!("cannot start headless Chromium: {e}"))
}

/// Waits until the page's section `id` is the one shown.
fn wait_page(s: &Session, id: &str, timeout: Duration) {
    let script = format!(
        "const e = document.getElementById({id:?}); return !!e && !e.hidden && e.getClientRects().length > 0;"
    );
    if let Err(e) = s.wait_for(&format!("page #{id}"), timeout, &script) {
        let shown = s
            .execute(
                "return Array.from(document.querySelectorAll('.page')).filter(p => !p.hidden).map(p => p.id + ': ' + p.innerText.slice(0, 300));",
                &[],
            )
            .unwrap_or(Value::Null);
        panic!("{e}\nshown instead: {shown}");
    }
}

fn js(s: &Session, script: &str) -> Value {
    s.execute(script, &[]).must("page script")
}

fn inner_text(s: &Session, id: &str) -> String {
    js(
        s,
        &format!("const e = document.getElementById({id:?}); return e ? e.innerText : null;"),
    )
    .as_str()
    .unwrap_or_default()
    .to_string()
}

/// Saves a screenshot as `target/study-browser/<name>.png` and checks it is a real picture of
/// the browser's 1280-wide viewport: it decodes, has the window's size, and is not blank.
fn screenshot(s: &Session, name: &str) {
    let path = artefacts().join(format!("{name}.png"));
    let png = s.save_screenshot(&path).must("screenshot");
    let img = image::load_from_memory_with_format(&png, image::ImageFormat::Png)
        .unwrap_or_else(|e| panic!("{}: not a PNG: {e}", path.display()))
        .to_rgba8();
    let (w, h) = img.dimensions();
    assert_eq!(w, 1280, "{}: {w}×{h}", path.display());
    assert!(
        (700..=900).contains(&h),
        "{}: {w}×{h}, not ~1280×900",
        path.display()
    );
    let mut counts = std::collections::HashMap::new();
    for p in img.pixels() {
        *counts.entry(p.0).or_insert(0usize) += 1;
    }
    let most = counts.values().copied().max().unwrap_or(0);
    let other = (w * h) as usize - most;
    assert!(
        counts.len() >= 16 && other * 200 >= (w * h) as usize,
        "{}: a blank picture ({} colours, {other} pixels off the main colour)",
        path.display(),
        counts.len()
    );
}

/// What the page's video element says about its playback.
const VIDEO_FACTS: &str = r#"
const v = document.getElementById('video');
if (!v) return null;
const q = v.getVideoPlaybackQuality ? v.getVideoPlaybackQuality() : null;
const t = v.textTracks.length > 0 ? v.textTracks[0] : null;
let played = 0;
for (let i = 0; i < v.played.length; i++) played += v.played.end(i) - v.played.start(i);
return {
  ended: v.ended, paused: v.paused, currentTime: v.currentTime, duration: v.duration,
  totalVideoFrames: q ? q.totalVideoFrames : 0, decodedFrames: v.webkitDecodedFrameCount || 0,
  audioBytes: v.webkitAudioDecodedByteCount || 0,
  tracks: v.textTracks.length, kind: t ? t.kind : null, mode: t ? t.mode : null,
  cues: t && t.cues ? t.cues.length : -1,
  controls: v.controls, hasControlsAttr: v.hasAttribute('controls'), muted: v.muted,
  pip: v.disablePictureInPicture && v.hasAttribute('disablepictureinpicture'),
  inline: v.playsInline, src: v.currentSrc, rate: v.playbackRate,
  seeksUndone: Number(v.dataset.seeksUndone || 0), played: played,
  error: v.error ? v.error.code : 0
};
"#;

/// A sample taken while the video plays.
const PLAYING: &str = r#"
const v = document.getElementById('video');
const t = v && v.textTracks.length > 0 ? v.textTracks[0] : null;
return {
  t: v ? v.currentTime : -1, ended: v ? v.ended : false, paused: v ? v.paused : true,
  survey: !document.getElementById('survey').hidden,
  watch: !document.getElementById('watch').hidden,
  cues: t && t.activeCues ? Array.from(t.activeCues).map(c => c.text) : [],
  error: v && v.error ? v.error.code : 0,
  status: document.getElementById('video-status').innerText
};
"#;

/// What was checked about one video's playback.
struct Watched {
    captions_seen: Vec<String>,
}

/// On the video page of `position` (from 1) of `n`: checks the element, presses Play, and
/// follows the playback to the survey, trying (by position) a seek forward, a pause and a
/// faster rate, which the page must undo. Screenshots the first video mid-play as `shot`.
fn watch_video(
    s: &Session,
    st: &Study,
    cond: &str,
    position: usize,
    n: usize,
    shot: Option<&str>,
) -> Watched {
    wait_page(s, "watch", Duration::from_secs(15));
    let heading = inner_text(s, "watch-heading");
    assert_eq!(
        heading,
        format!("Video {position} of {n}"),
        "video page heading"
    );
    let facts = js(s, VIDEO_FACTS);
    assert_eq!(facts["controls"], false, "no native controls: {facts}");
    assert_eq!(
        facts["hasControlsAttr"], false,
        "no native controls: {facts}"
    );
    assert_eq!(
        facts["muted"], false,
        "the page must not mute the video: {facts}"
    );
    assert_eq!(facts["pip"], true, "disablepictureinpicture: {facts}");
    assert_eq!(facts["inline"], true, "playsinline: {facts}");
    let survey_hidden = js(s, "return document.getElementById('survey').hidden;");
    assert_eq!(
        survey_hidden, true,
        "the survey is hidden before the video plays"
    );
    let c = st.condition(cond);
    let duration = c["duration_s"].as_f64().expect("duration_s");
    s.click_css("#play").must("press Play");

    let deadline = Instant::now() + Duration::from_secs_f64(duration + 30.0);
    let mut captions_seen: Vec<String> = Vec::new();
    let (mut tried_seek, mut tried_pause, mut tried_rate, mut shot_taken) =
        (false, false, false, shot.is_none());
    let mut last = Value::Null;
    loop {
        assert!(
            Instant::now() < deadline,
            "video {position} ({cond}) did not end in {:.0} s; last sample {last}",
            duration + 30.0
        );
        let p = js(s, PLAYING);
        assert_eq!(
            p["error"], 0,
            "video {position} ({cond}) failed to play: {p}"
        );
        for cue in p["cues"].as_array().into_iter().flatten() {
            let cue = cue.as_str().unwrap_or_default().to_string();
            if !captions_seen.contains(&cue) {
                captions_seen.push(cue);
            }
        }
        if p["survey"] == true {
            assert_eq!(
                p["ended"], true,
                "video {position}: the survey was shown before the video ended: {p}"
            );
            assert_eq!(p["watch"], false, "one page at a time: {p}");
            break;
        }
        let t = p["t"].as_f64().unwrap_or(0.0);
        let captioned = p["cues"].as_array().is_some_and(|c| !c.is_empty());
        if !shot_taken && t > 0.3 * duration && (captioned || t > 0.75 * duration) {
            screenshot(s, shot.expect("shot name"));
            shot_taken = true;
        }
        if position == 1 && !tried_seek && t > 0.8 && t < duration - 2.0 {
            // A participant (or a script) skipping ahead: undone.
            tried_seek = true;
            let before = js(s, "const v = document.getElementById('video'); const t = v.currentTime; v.currentTime = v.duration - 0.5; return t;")
                .as_f64()
                .unwrap_or(0.0);
            std::thread::sleep(Duration::from_millis(400));
            let f = js(s, VIDEO_FACTS);
            let now = f["currentTime"].as_f64().unwrap_or(f64::NAN);
            assert!(
                f["seeksUndone"].as_u64() >= Some(1) && now < before + 1.2 && now < duration - 1.0,
                "the seek from {before:.2} s to {:.2} s was not undone: {f}",
                duration - 0.5
            );
        }
        if position == 2 && !tried_pause && t > 1.0 && t < duration - 1.5 {
            tried_pause = true;
            js(s, "document.getElementById('video').pause(); return true;");
            std::thread::sleep(Duration::from_millis(500));
            let f = js(s, VIDEO_FACTS);
            assert!(
                f["paused"] == false || f["ended"] == true,
                "a pause was not undone: {f}"
            );
        }
        if position == 3 && !tried_rate && t > 1.0 && t < duration - 1.5 {
            tried_rate = true;
            js(
                s,
                "document.getElementById('video').playbackRate = 4; return true;",
            );
            std::thread::sleep(Duration::from_millis(200));
            let f = js(s, VIDEO_FACTS);
            assert_eq!(f["rate"], 1.0, "a faster rate was not undone: {f}");
        }
        last = p;
        std::thread::sleep(Duration::from_millis(100));
    }
    assert!(shot_taken, "no mid-play screenshot of video {position}");

    // It really played: to its end, with frames decoded, sound decoded and captions shown.
    let f = js(s, VIDEO_FACTS);
    let what = format!("video {position} ({cond}): {f}");
    assert_eq!(f["ended"], true, "{what}");
    let d = f["duration"].as_f64().expect("duration");
    assert!(
        (d - duration).abs() < 0.3,
        "{what}: duration vs study.json {duration}"
    );
    assert!(
        (f["currentTime"].as_f64().unwrap_or(0.0) - d).abs() < 0.15,
        "{what}: not at its end"
    );
    assert!(
        f["played"].as_f64().unwrap_or(0.0) > d - 0.75,
        "{what}: not played through"
    );
    assert!(
        f["totalVideoFrames"].as_u64() > Some(0) || f["decodedFrames"].as_u64() > Some(0),
        "{what}: no video frame decoded"
    );
    assert!(
        f["audioBytes"].as_u64() > Some(0),
        "{what}: no audio decoded"
    );
    let video = c["video"].as_str().expect("video");
    assert!(
        f["src"].as_str().is_some_and(|src| src.ends_with(video)),
        "{what}: not {video}"
    );
    let cues = c["captions"].as_array().expect("captions").len();
    assert_eq!(f["tracks"], 1, "{what}: one captions track");
    assert_eq!(f["kind"], "captions", "{what}");
    assert_eq!(f["mode"], "showing", "{what}");
    assert_eq!(
        f["cues"].as_u64(),
        Some(cues as u64),
        "{what}: cues vs study.json"
    );
    Watched { captions_seen }
}

/// On the survey page after video `position`: checks it, answers every statement with the
/// pattern of [`Study::answer`] (by mouse clicks on the radio buttons), and submits.
fn answer_survey(s: &Session, st: &Study, p: u64, position: usize, n: usize, shot: Option<&str>) {
    answer_survey_by(s, st, p, position, n, shot, false)
}

/// [`answer_survey`], by mouse or (`keyboard`) by the space key on each radio button and the
/// Enter key on the submit button.
fn answer_survey_by(
    s: &Session,
    st: &Study,
    p: u64,
    position: usize,
    n: usize,
    shot: Option<&str>,
    keyboard: bool,
) {
    wait_page(s, "survey", Duration::from_secs(10));
    let title = st.survey()["title"].as_str().unwrap_or_default();
    assert_eq!(inner_text(s, "survey-heading"), title, "survey title");
    assert!(
        inner_text(s, "survey-about").contains(&format!("video {position} of {n}")),
        "which video the survey is about"
    );
    let shown = st.shown();
    let (min, max) = st.scale();
    let names = js(
        s,
        "return Array.from(document.querySelectorAll('#survey-items fieldset')).map(f => { const r = Array.from(f.querySelectorAll('input[type=radio]')); return [r[0].name, r.map(x => Number(x.value)), r.every(x => x.labels.length === 1)]; });",
    );
    let names = names.as_array().expect("statements");
    assert_eq!(names.len(), shown.len(), "one fieldset per shown statement");
    for (k, row) in names.iter().enumerate() {
        assert_eq!(row[0], shown[k].as_str(), "statement {k} in shown order");
        assert_eq!(
            row[1],
            json!((min..=max).collect::<Vec<_>>()),
            "scale of {}",
            shown[k]
        );
        assert_eq!(row[2], true, "every radio has its label: {}", shown[k]);
    }
    let anchors = inner_text(s, "survey");
    for anchor in ["low", "high"] {
        let a = st.survey()["scale"][anchor].as_str().unwrap_or_default();
        assert!(
            anchors.contains(a),
            "the scale's anchor `{a}` is on the page"
        );
    }
    for (k, id) in shown.iter().enumerate() {
        let disabled = js(
            s,
            "return document.getElementById('survey-submit').disabled;",
        );
        assert_eq!(
            disabled, true,
            "submit enabled with statement {k} ({id}) unanswered"
        );
        let v = st.answer(p, position, k);
        let css = format!("input[name=\"{id}\"][value=\"{v}\"]");
        if keyboard {
            let radio = s.find(&css).must("radio button");
            s.send_keys(&radio, " ").must("answer by keyboard");
        } else {
            s.click_css(&css).must("answer");
        }
        let checked = js(
            s,
            &format!("return document.querySelector({css:?}).checked;"),
        );
        assert_eq!(checked, true, "answer {v} to {id} is checked");
    }
    let disabled = js(
        s,
        "return document.getElementById('survey-submit').disabled;",
    );
    assert_eq!(
        disabled, false,
        "submit disabled with every statement answered"
    );
    if let Some(name) = shot {
        js(s, "window.scrollTo(0, 0); return true;");
        screenshot(s, name);
    }
    if keyboard {
        let submit = s.find("#survey-submit").must("submit button");
        s.send_keys(&submit, "\u{E007}").must("submit by Enter");
    } else {
        s.click_css("#survey-submit").must("submit the survey");
    }
}

/// The crate's own check of a responses text (as the server runs it): known statements and
/// coding, on the scale, complete, in the participant's order.
fn crate_check(st: &Study, csv: &str, origin: &str) -> Vec<u32> {
    let design =
        virtuesim::study::StudyDesign::load(&st.site).unwrap_or_else(|e| panic!("study.json: {e}"));
    let rows = virtuesim::study::parse_responses(csv, origin).unwrap_or_else(|e| panic!("{e}"));
    virtuesim::study::check_responses(&rows, &design, true, origin)
        .unwrap_or_else(|e| panic!("{e}"))
        .into_iter()
        .collect()
}

/// The responses file's rows (cells), header checked.
fn csv_rows(text: &str, origin: &str) -> Vec<Vec<String>> {
    let mut lines = text.lines().map(|l| l.trim_end_matches('\r'));
    let header = HEADER.join(",");
    assert_eq!(lines.next(), Some(header.as_str()), "{origin}: header");
    lines
        .filter(|l| !l.is_empty())
        .map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>())
        .inspect(|r| assert_eq!(r.len(), 12, "{origin}: a row of {} cells: {r:?}", r.len()))
        .collect()
}

/// Checks participant `p`'s rows: every video of their order × every shown statement, in
/// order, with the answers given, the statements' coding and plausible times.
fn check_rows(st: &Study, p: u64, rows: &[Vec<String>], origin: &str) {
    let order = st.order_of(p);
    let shown = st.shown();
    let mine: Vec<&Vec<String>> = rows.iter().filter(|r| r[0] == p.to_string()).collect();
    assert_eq!(
        mine.len(),
        order.len() * shown.len(),
        "{origin}: rows of participant {p}"
    );
    let items = st.survey()["items"].as_array().expect("items");
    for (i, cond) in order.iter().enumerate() {
        let duration = st.condition(cond)["duration_s"]
            .as_f64()
            .expect("duration_s");
        for (k, id) in shown.iter().enumerate() {
            let r = mine[i * shown.len() + k];
            let at = format!("{origin}: row {:?}", r);
            assert_eq!(r[1], (i + 1).to_string(), "{at}: position");
            assert_eq!(
                &r[2],
                cond,
                "{at}: condition (order row {})",
                (p - 1) as usize % st.design["orders"].as_array().expect("orders").len()
            );
            assert_eq!(&r[3], id, "{at}: statement");
            let (construct, reverse) = match items.iter().find(|it| it["id"] == id.as_str()) {
                Some(it) => (
                    it["construct"].as_str().expect("construct").to_string(),
                    it["reverse"].as_bool().unwrap_or(false),
                ),
                None => ("attention_check".to_string(), false),
            };
            assert_eq!(r[4], construct, "{at}: construct");
            assert_eq!(r[5], if reverse { "1" } else { "0" }, "{at}: reverse");
            assert_eq!(r[6], st.answer(p, i + 1, k).to_string(), "{at}: response");
            for c in &r[7..10] {
                assert!(
                    c.len() == 24 && c.ends_with('Z') && c.as_bytes()[10] == b'T',
                    "{at}: `{c}` is not an ISO time"
                );
            }
            assert!(r[7] <= r[8] && r[8] <= r[9], "{at}: times out of order");
            let watch: f64 = r[10].parse().expect("watch_s");
            let survey: f64 = r[11].parse().expect("survey_s");
            assert!(
                r[10].split('.').nth(1).map(str::len) == Some(3),
                "{at}: watch_s with 3 decimals"
            );
            assert!(
                r[11].split('.').nth(1).map(str::len) == Some(3),
                "{at}: survey_s with 3 decimals"
            );
            assert!(
                watch >= duration - 0.5 && watch < duration + 10.0,
                "{at}: watch_s {watch} for a {duration} s video"
            );
            assert!((0.0..600.0).contains(&survey), "{at}: survey_s {survey}");
        }
    }
}

/// Goes through the videos of participant `p` from position `from` (1-based) to the last,
/// each with its survey; returns the captions seen showing.
fn watch_and_answer(s: &Session, st: &Study, p: u64, from: usize) -> Vec<String> {
    let n = st.order_of(p).len();
    (from..=n)
        .flat_map(|position| watch_and_answer_one(s, st, p, position, None))
        .collect()
}

#[test]
fn a_participant_runs_the_served_study_in_chromium_and_the_server_stores_the_answers() {
    let t0 = Instant::now();
    let st = study();
    let p = 3;
    let server = Server::start(&st.site);
    let s = open_browser("served", None);
    let url = format!("{}?p={p}", server.url);
    s.goto(&url).must("open the study");

    // Consent: the survey's text, two choices.
    wait_page(&s, "consent", Duration::from_secs(10));
    let consent = inner_text(&s, "consent-text");
    let expected = st.survey()["consent"].as_str().unwrap_or_default();
    assert_eq!(
        consent.split_whitespace().collect::<Vec<_>>(),
        expected.split_whitespace().collect::<Vec<_>>(),
        "consent text"
    );
    assert!(inner_text(&s, "consent").contains("I do not agree"));
    screenshot(&s, "consent");
    s.click_css("#consent-agree").must("agree");

    // ?p=3 fills the participant number in: straight to the instructions.
    wait_page(&s, "instructions", Duration::from_secs(10));
    assert!(
        inner_text(&s, "instructions").contains("Participant 3"),
        "the participant number from ?p=3"
    );
    screenshot(&s, "instructions");
    s.click_css("#instructions-continue").must("continue");

    // Video 1 and its survey, then a reload: the page continues with video 2.
    let order = st.order_of(p);
    let mut captions = watch_and_answer_one(&s, st, p, 1, Some(("video", "survey")));
    wait_page(&s, "watch", Duration::from_secs(10));
    s.goto(&url).must("reload");
    wait_page(&s, "watch", Duration::from_secs(10));
    assert_eq!(
        inner_text(&s, "watch-heading"),
        format!("Video 2 of {}", order.len()),
        "a reload continues where the participant stopped"
    );
    let kept = js(&s, "return window.virtuesimStudy.state().rows.length;");
    assert_eq!(
        kept.as_u64(),
        Some(st.shown().len() as u64),
        "the first video's answers survive the reload"
    );
    captions.extend(watch_and_answer(&s, st, p, 2));
    assert!(
        !captions.is_empty(),
        "no caption was ever showing during playback"
    );

    // The final page: thanks, saved on the server, a download offered.
    wait_page(&s, "final", Duration::from_secs(10));
    let thanks = st.survey()["thanks"].as_str().unwrap_or_default();
    assert!(
        inner_text(&s, "final").contains(thanks.trim()),
        "the survey's thanks"
    );
    s.wait_for(
        "#save-status `Saved.`",
        Duration::from_secs(30),
        "return document.getElementById('save-status').innerText.trim() === 'Saved.';",
    )
    .unwrap_or_else(|e| panic!("{e}: #save-status says `{}`", inner_text(&s, "save-status")));
    let download = js(
        &s,
        "const b = document.getElementById('download'); return !b.hidden && !b.disabled && b.getClientRects().length > 0;",
    );
    assert_eq!(download, true, "the download is offered");
    screenshot(&s, "final");
    let left = js(
        &s,
        "return Object.keys(localStorage).filter(k => k.startsWith('virtuesim'));",
    );
    assert_eq!(
        left,
        json!([]),
        "the saved progress is cleared once the server has the answers"
    );

    // The page's CSV and the server's file hold the same rows.
    let page_csv = js(&s, "return window.virtuesimStudy.csv();");
    let page_rows = csv_rows(page_csv.as_str().expect("csv text"), "the page's CSV");
    check_rows(st, p, &page_rows, "the page's CSV");
    let file = st.site.join("responses").join("responses.csv");
    let stored =
        std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let stored_rows = csv_rows(&stored, &file.display().to_string());
    check_rows(st, p, &stored_rows, &file.display().to_string());
    assert_eq!(crate_check(st, &stored, "responses.csv"), [p as u32]);
    let stored_mine: Vec<&Vec<String>> = stored_rows
        .iter()
        .filter(|r| r[0] == p.to_string())
        .collect();
    for (a, b) in page_rows.iter().zip(&stored_mine) {
        assert_eq!(&a[..10], &b[..10], "page vs server");
        for c in 10..12 {
            let (x, y): (f64, f64) = (
                a[c].parse().expect("seconds"),
                b[c].parse().expect("seconds"),
            );
            assert!((x - y).abs() < 0.0015, "page vs server: {a:?} {b:?}");
        }
    }

    // Sending the same answers again is accepted (idempotent), as the page's retries need.
    let port: u16 = server
        .url
        .trim_start_matches("http://127.0.0.1:")
        .trim_end_matches('/')
        .parse()
        .expect("port");
    let (status, body) = webdriver::http(
        port,
        "POST",
        "/api/responses",
        "text/csv",
        page_csv.as_str().unwrap_or_default().as_bytes(),
        Duration::from_secs(10),
    )
    .must("POST the same answers again");
    assert_eq!(
        status,
        200,
        "re-sending identical rows: {}",
        String::from_utf8_lossy(&body)
    );
    let after = std::fs::read_to_string(&file).expect("responses file");
    assert_eq!(
        csv_rows(&after, "responses.csv").len(),
        stored_rows.len(),
        "stored once"
    );

    // With the server gone, sending again fails after its retries: the page says so and
    // offers the download and another try.
    drop(server);
    js(&s, "window.virtuesimStudy.send(); return true;");
    s.wait_for(
        "#send-again after failed tries",
        Duration::from_secs(30),
        "return !document.getElementById('send-again').hidden;",
    )
    .unwrap_or_else(|e| panic!("{e}: #save-status says `{}`", inner_text(&s, "save-status")));
    let status = inner_text(&s, "save-status");
    assert!(
        status.contains("could not be sent") && status.contains("Download my answers"),
        "`{status}`"
    );
    screenshot(&s, "final-send-failed");
    drop(s);
    eprintln!(
        "study-browser: served study in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
}

/// One video and its survey (position `position`).
fn watch_and_answer_one(
    s: &Session,
    st: &Study,
    p: u64,
    position: usize,
    shots: Option<(&str, &str)>,
) -> Vec<String> {
    let order = st.order_of(p);
    let cond = &order[position - 1];
    let w = watch_video(s, st, cond, position, order.len(), shots.map(|s| s.0));
    answer_survey(s, st, p, position, order.len(), shots.map(|s| s.1));
    w.captions_seen
}

fn file_url(path: &Path) -> String {
    let mut url = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => {
                url.push(b as char)
            }
            _ => url.push_str(&format!("%{b:02X}")),
        }
    }
    url
}

#[test]
fn the_study_folder_opened_from_disk_plays_with_captions_and_offers_the_download() {
    let t0 = Instant::now();
    let st = study();
    let p = 2;
    let downloads = artefacts().join("downloads");
    let _ = std::fs::remove_dir_all(&downloads);
    std::fs::create_dir_all(&downloads).expect("downloads folder");
    let s = open_browser("file", Some(downloads.clone()));

    // A folder without study-config.js, and one with a broken one: the page says so.
    let broken = Path::new(env!("CARGO_TARGET_TMPDIR")).join("study-browser-broken");
    let _ = std::fs::remove_dir_all(&broken);
    std::fs::create_dir_all(&broken).expect("broken folder");
    for f in ["index.html", "style.css", "study.js"] {
        std::fs::copy(st.site.join(f), broken.join(f)).expect("copy the page");
    }
    s.goto(&file_url(&broken.join("index.html")))
        .must("open a folder without its config");
    wait_page(&s, "error", Duration::from_secs(10));
    assert!(
        inner_text(&s, "error").contains("study-config.js"),
        "names the missing file: {}",
        inner_text(&s, "error")
    );
    let mut design = st.design.clone();
    design["orders"][0] = json!(["nobody"]);
    std::fs::write(
        broken.join("study-config.js"),
        format!("window.VIRTUESIM_STUDY = {design};\n"),
    )
    .expect("write config");
    s.goto(&file_url(&broken.join("index.html")))
        .must("open a folder with a broken config");
    wait_page(&s, "error", Duration::from_secs(10));
    assert!(
        inner_text(&s, "error").contains("orders[0]"),
        "names the problem: {}",
        inner_text(&s, "error")
    );
    let _ = std::fs::remove_dir_all(&broken);

    // The real folder from disk. Declining records nothing.
    s.goto(&file_url(&st.site.join("index.html")))
        .must("open the study from disk");
    wait_page(&s, "consent", Duration::from_secs(10));
    s.click_css("#consent-decline").must("decline");
    wait_page(&s, "declined", Duration::from_secs(10));
    assert!(
        inner_text(&s, "declined").contains("Nothing has been recorded"),
        "the declined page"
    );
    let stored = js(
        &s,
        "return Object.keys(localStorage).filter(k => k.startsWith('virtuesim')).length;",
    );
    assert_eq!(stored, 0, "nothing stored after declining");

    // Consent, then the participant number typed in.
    s.goto(&file_url(&st.site.join("index.html")))
        .must("open the study from disk again");
    wait_page(&s, "consent", Duration::from_secs(10));
    s.click_css("#consent-agree").must("agree");
    wait_page(&s, "participant", Duration::from_secs(10));
    let input = s.find("#participant-input").must("participant input");
    s.send_keys(&input, "0").must("type");
    s.click_css("#participant-start").must("start");
    assert!(
        !inner_text(&s, "participant-problem").is_empty(),
        "0 is refused with a message"
    );
    js(
        &s,
        "document.getElementById('participant-input').value = ''; return true;",
    );
    s.send_keys(&input, &p.to_string()).must("type");
    screenshot(&s, "participant");
    s.click_css("#participant-start").must("start");
    wait_page(&s, "instructions", Duration::from_secs(10));
    s.click_css("#instructions-continue").must("continue");

    // Every video (the first one with captions checked), then the surveys.
    let order = st.order_of(p);
    let captions = watch_and_answer_one(&s, st, p, 1, None);
    let first = st.condition(&order[0]);
    for cue in first["captions"].as_array().expect("captions") {
        let (start, end) = (
            cue["start_s"].as_f64().unwrap_or(0.0),
            cue["end_s"].as_f64().unwrap_or(0.0),
        );
        if end - start >= 0.5 {
            let text = cue["text"].as_str().unwrap_or_default();
            assert!(
                captions.iter().any(|c| c == text),
                "caption `{text}` ({start}–{end} s) was never showing; seen {captions:?}"
            );
        }
    }

    // A phone's width: nothing wider than the screen on the survey page.
    wait_page(&s, "watch", Duration::from_secs(10));
    watch_video(&s, st, &order[1], 2, order.len(), None);
    s.set_window_size(390, 844).must("phone width");
    std::thread::sleep(Duration::from_millis(300));
    let fits = js(
        &s,
        "return [document.documentElement.scrollWidth, window.innerWidth];",
    );
    assert!(
        fits[0].as_u64() <= fits[1].as_u64(),
        "the survey is wider than a phone: {fits}"
    );
    let png = s.screenshot().must("phone screenshot");
    std::fs::write(artefacts().join("survey-phone.png"), png).expect("write survey-phone.png");
    s.set_window_size(1280, 900).must("back to 1280×900");
    std::thread::sleep(Duration::from_millis(300));
    answer_survey(&s, st, p, 2, order.len(), None);
    watch_and_answer_one(&s, st, p, 3, None);
    // The last survey by keyboard only.
    watch_video(&s, st, &order[3], 4, order.len(), None);
    answer_survey_by(&s, st, p, 4, order.len(), None, true);

    // No server: the final page says so and offers the file.
    wait_page(&s, "final", Duration::from_secs(10));
    let status = inner_text(&s, "save-status");
    assert!(
        status.contains("Download my answers"),
        "the final page explains the download: `{status}`"
    );
    let send_again = js(&s, "return document.getElementById('send-again').hidden;");
    assert_eq!(send_again, true, "nothing to send again from disk");
    let page_csv = js(&s, "return window.virtuesimStudy.csv();");
    let page_csv = page_csv.as_str().expect("csv text").to_string();
    check_rows(
        st,
        p,
        &csv_rows(&page_csv, "the page's CSV"),
        "the page's CSV",
    );
    s.click_css("#download").must("download");
    let file = downloads.join(format!("responses_P{p}.csv"));
    let deadline = Instant::now() + Duration::from_secs(15);
    while !file.is_file() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(100));
    }
    let names: Vec<String> = std::fs::read_dir(&downloads)
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    let downloaded = std::fs::read_to_string(&file)
        .unwrap_or_else(|e| panic!("{}: {e} (downloads: {names:?})", file.display()));
    assert_eq!(
        downloaded, page_csv,
        "the downloaded file is the page's CSV"
    );
    assert_eq!(crate_check(st, &downloaded, "responses_P2.csv"), [p as u32]);
    screenshot(&s, "final-offline");
    // The answers stay in the browser until they reach a server.
    let kept = js(
        &s,
        "return Object.keys(localStorage).filter(k => k.startsWith('virtuesim')).length;",
    );
    assert!(
        kept.as_u64() >= Some(1),
        "the answers are kept in the browser: {kept}"
    );
    drop(s);
    eprintln!(
        "study-browser: study from disk in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
}
