//! `virtuesim study` through the binary: the study folder from a real render (videos probed,
//! captions read back), the balanced orders, its failure paths (a folder with responses is
//! never replaced; a bad survey or a changed render writes nothing), the server that stores
//! whole participants only, and the simulated participants.

mod common;

use common::{output_text as text, virtuesim};

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Output, Stdio};
use std::sync::OnceLock;

use virtuesim::study::design::StudyDesign;
use virtuesim::study::{parse_responses, read_responses, write_responses};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "virtuesim-study-site-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A real render of the four default conditions: small, short, with speech audio.
fn render() -> &'static Path {
    static RENDER: OnceLock<PathBuf> = OnceLock::new();
    RENDER.get_or_init(|| {
        let out = scratch("render");
        let o = virtuesim()
            .args([
                "render",
                "--resolution",
                "160x90",
                "--fps",
                "10",
                "--max-seconds",
                "5",
                "--sims",
                "300",
                "--jobs",
                "2",
                "--out",
            ])
            .arg(&out)
            .output()
            .expect("run virtuesim render");
        assert!(o.status.success(), "render failed: {}", text(&o));
        out
    })
}

fn build(out: &Path, extra: &[&str]) -> Output {
    virtuesim()
        .arg("study")
        .arg(render())
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .expect("run virtuesim study")
}

/// A study folder built once and shared by the tests that only read it.
fn study() -> &'static Path {
    static STUDY: OnceLock<PathBuf> = OnceLock::new();
    STUDY.get_or_init(|| {
        let out = scratch("shared").join("study");
        let o = build(&out, &[]);
        assert!(o.status.success(), "{}", text(&o));
        out
    })
}

/// Every file under `dir` with its bytes, sorted: a folder's whole content.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((p.clone(), std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn the_study_folder_holds_the_page_the_videos_with_captions_and_balanced_orders() {
    let dir = study();
    for f in [
        "index.html",
        "style.css",
        "study.js",
        "study-config.js",
        "study.json",
        "orders.csv",
        "export/videos.csv",
        "export/survey.csv",
        "export/orders.csv",
    ] {
        assert!(dir.join(f).is_file(), "missing {f}");
    }
    let design = StudyDesign::load(dir).expect("design");
    assert_eq!(design.conditions.len(), 4);
    assert_eq!(
        design.factors,
        ["generosity", "honesty"],
        "the factors come from the render's weights"
    );
    assert!(design.videos_have_audio);
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(render().join("manifest.json")).unwrap()).unwrap();
    for (c, m) in design
        .conditions
        .iter()
        .zip(manifest["conditions"].as_array().unwrap())
    {
        let bytes = std::fs::read(dir.join(&c.video)).unwrap();
        assert_eq!(
            blake3::hash(&bytes).to_hex().as_str(),
            m["video_blake3"].as_str().unwrap(),
            "{} is the render's video",
            c.condition
        );
        let info = virtuesim::video::probe::probe(&dir.join(&c.video)).unwrap();
        assert_eq!(
            (info.codec.as_str(), info.audio_codec.as_deref()),
            ("h264", Some("aac"))
        );
        assert!((c.duration_s - info.duration_s).abs() < 1e-9);
        assert!(
            !c.captions.is_empty(),
            "{}: the human's question is captioned",
            c.condition
        );
        assert!(
            c.captions
                .iter()
                .all(|q| q.start_s < q.end_s && q.end_s <= c.duration_s + 0.05)
        );
        let transcript =
            std::fs::read_to_string(dir.join(format!("export/transcripts/{}.txt", c.condition)))
                .unwrap();
        assert!(transcript.contains(&c.captions[0].text), "{transcript}");
        assert_eq!(c.levels["generosity"], c.weights["generosity"] > 0.0);
    }
    // Balanced: each condition once per position; each ordered pair once.
    let mut pairs = std::collections::BTreeMap::new();
    for row in &design.orders {
        for w in row.windows(2) {
            *pairs.entry((w[0].clone(), w[1].clone())).or_insert(0) += 1;
        }
    }
    assert_eq!(pairs.len(), 12);
    assert!(pairs.values().all(|&n| n == 1), "{pairs:?}");
    let config = std::fs::read_to_string(dir.join("study-config.js")).unwrap();
    let json = config
        .strip_prefix("window.VIRTUESIM_STUDY = ")
        .and_then(|s| s.trim_end().strip_suffix(';'))
        .expect("a script assigning the design");
    assert_eq!(
        serde_json::from_str::<StudyDesign>(json).unwrap(),
        design,
        "the page reads the same design"
    );
    let orders = std::fs::read_to_string(dir.join("orders.csv")).unwrap();
    assert!(
        orders.starts_with("row,participants,position_1,position_2,position_3,position_4\n0,1+4k,"),
        "{orders}"
    );
}

#[test]
fn a_study_folder_with_responses_is_never_replaced() {
    let out = scratch("kept").join("study");
    assert!(build(&out, &[]).status.success());
    std::fs::write(out.join("responses/responses.csv"), "participant data").unwrap();
    let before = snapshot(&out);
    let o = build(&out, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("holds responses"), "{}", text(&o));
    assert_eq!(snapshot(&out), before, "the refused run changed the folder");
}

#[test]
fn a_bad_survey_or_a_changed_render_writes_nothing() {
    let dir = scratch("bad");
    let survey = dir.join("survey.ron");
    let good = std::fs::read_to_string(common::repo_path("assets/surveys/default.ron")).unwrap();
    std::fs::write(&survey, good.replace("max: 7,", "max: 7,,")).unwrap();
    let out = dir.join("study");
    let o = build(&out, &["--survey", survey.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let msg = text(&o);
    assert!(
        msg.contains("survey.ron:") && msg.contains("error"),
        "{msg}"
    );
    std::fs::write(
        &survey,
        good.replace(
            "construct: \"warmth\", reverse: true",
            "construct: \"warm\", reverse: true",
        ),
    )
    .unwrap();
    let msg = text(&build(&out, &["--survey", survey.to_str().unwrap()]));
    assert!(
        msg.contains("items[11].construct") && msg.contains("unknown construct `warm`"),
        "{msg}"
    );
    // A render whose video no longer matches its manifest.
    let changed = dir.join("render");
    std::fs::create_dir_all(&changed).unwrap();
    for e in std::fs::read_dir(render()).unwrap().flatten() {
        if e.path().is_file() {
            std::fs::copy(e.path(), changed.join(e.file_name())).unwrap();
        }
    }
    std::fs::OpenOptions::new()
        .append(true)
        .open(changed.join("honest.mp4"))
        .unwrap()
        .write_all(b"x")
        .unwrap();
    let o = virtuesim()
        .arg("study")
        .arg(&changed)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("differs from the video the manifest lists"),
        "{}",
        text(&o)
    );
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert!(
        !out.exists() && left.len() == 2,
        "something was left behind: {left:?}"
    );
}

struct Server {
    child: Child,
    addr: String,
    _stdout: BufReader<std::process::ChildStdout>,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn serve(dir: &Path) -> Server {
    let mut child = virtuesim()
        .args(["study", "--serve"])
        .arg(dir)
        .args(["--port", "0"])
        .stdout(Stdio::piped())
        .spawn()
        .expect("start the server");
    let mut line = String::new();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    stdout.read_line(&mut line).unwrap();
    let addr = line
        .split("http://")
        .nth(1)
        .and_then(|r| r.trim().strip_suffix('/'))
        .unwrap_or_else(|| panic!("no address in {line:?}"))
        .to_string();
    Server {
        child,
        addr,
        _stdout: stdout,
    }
}

/// One HTTP request; the status and body.
fn request(addr: &str, head: &str, body: &[u8]) -> (u16, String) {
    let mut s = TcpStream::connect(addr).unwrap();
    s.write_all(
        format!(
            "{head}\r\nHost: {addr}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
            body.len()
        )
        .as_bytes(),
    )
    .unwrap();
    let _ = s.write_all(body);
    let mut reply = Vec::new();
    let _ = s.read_to_end(&mut reply);
    let reply = String::from_utf8_lossy(&reply).into_owned();
    let status = reply
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    (
        status,
        reply.split("\r\n\r\n").nth(1).unwrap_or("").to_string(),
    )
}

fn simulated(dir: &Path, n: u32, seed: u64) -> Vec<virtuesim::study::ResponseRow> {
    let o = virtuesim()
        .args([
            "study",
            "--simulate",
            &n.to_string(),
            "--no-power",
            "--seed",
            &seed.to_string(),
        ])
        .arg(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    read_responses(&dir.join("simulated/responses.csv")).unwrap()
}

#[test]
fn the_server_stores_whole_participants_and_refuses_bad_submissions() {
    let dir = scratch("served").join("study");
    assert!(build(&dir, &[]).status.success());
    let rows = simulated(&dir, 12, 7);
    let server = serve(&dir);
    let of = |p: u32| {
        write_responses(
            &rows
                .iter()
                .filter(|r| r.participant == p)
                .cloned()
                .collect::<Vec<_>>(),
        )
    };
    let post = |body: &str| {
        request(
            &server.addr,
            "POST /api/responses HTTP/1.1\r\nContent-Type: text/csv",
            body.as_bytes(),
        )
    };
    assert_eq!(post(&of(3)).0, 200);
    assert_eq!(
        post(&of(3)).0,
        200,
        "a re-sent identical submission is acknowledged"
    );
    let mut changed = rows
        .iter()
        .filter(|r| r.participant == 3)
        .cloned()
        .collect::<Vec<_>>();
    changed[0].response = if changed[0].response == 1 { 2 } else { 1 };
    let (status, body) = post(&write_responses(&changed));
    assert_eq!(status, 409, "{body}");
    let truncated: String = of(4).lines().take(20).map(|l| format!("{l}\n")).collect();
    let (status, body) = post(&truncated);
    assert!(
        status == 400 && body.contains("incomplete"),
        "{status} {body}"
    );
    let (status, body) = post(&of(5).replace(",honest,", ",bogus,"));
    assert!(
        status == 400 && body.contains("unknown condition"),
        "{status} {body}"
    );
    let (status, _) = post(&format!(
        "{}{}",
        of(6),
        of(7)
            .lines()
            .skip(1)
            .map(|l| format!("{l}\n"))
            .collect::<String>()
    ));
    assert_eq!(status, 400, "two participants in one submission");
    // Participant 8 in another participant's order (positions swapped).
    let swapped = of(8)
        .replace(",1,", ",X,")
        .replace(",2,", ",1,")
        .replace(",X,", ",2,");
    assert_eq!(post(&swapped).0, 400);
    assert_eq!(
        request(
            &server.addr,
            "POST /api/responses HTTP/1.1",
            &vec![b'a'; 2 << 20]
        )
        .0,
        413
    );
    assert_eq!(
        request(&server.addr, "GET /responses/responses.csv HTTP/1.1", b"").0,
        403
    );
    assert_eq!(
        request(&server.addr, "GET /../study.json HTTP/1.1", b"").0,
        400
    );
    assert_eq!(
        request(&server.addr, "DELETE /study.json HTTP/1.1", b"").0,
        405
    );
    let (status, page) = request(&server.addr, "GET / HTTP/1.1", b"");
    assert_eq!(status, 200);
    assert_eq!(
        page.as_bytes(),
        std::fs::read(dir.join("index.html")).unwrap()
    );
    // Many participants at once: every one stored whole.
    let handles: Vec<_> = (9..=12)
        .map(|p| {
            let body = of(p);
            let addr = server.addr.clone();
            std::thread::spawn(move || {
                request(&addr, "POST /api/responses HTTP/1.1", body.as_bytes()).0
            })
        })
        .collect();
    for h in handles {
        assert_eq!(h.join().unwrap(), 200);
    }
    let stored = read_responses(&dir.join("responses/responses.csv")).unwrap();
    let mut participants: Vec<u32> = stored.iter().map(|r| r.participant).collect();
    participants.dedup();
    participants.sort_unstable();
    assert_eq!(participants, [3, 9, 10, 11, 12]);
    for p in participants {
        let theirs: Vec<_> = stored
            .iter()
            .filter(|r| r.participant == p)
            .cloned()
            .collect();
        let expected: Vec<_> = rows
            .iter()
            .filter(|r| r.participant == p)
            .cloned()
            .collect();
        assert_eq!(
            theirs, expected,
            "participant {p} stored whole and unchanged"
        );
    }
    drop(server);
    // Stopped and started again: what was acknowledged is there, and the page keeps working.
    let server = serve(&dir);
    assert_eq!(
        request(
            &server.addr,
            "POST /api/responses HTTP/1.1",
            of(1).as_bytes()
        )
        .0,
        200
    );
    assert_eq!(
        read_responses(&dir.join("responses/responses.csv"))
            .unwrap()
            .len(),
        stored.len() + of(1).lines().count() - 1
    );
}

#[test]
fn simulated_participants_are_reproducible_and_follow_their_orders() {
    let dir = study();
    let sim = scratch("sim").join("study");
    // A copy, so that this test's simulated/ folder is its own.
    std::fs::create_dir_all(&sim).unwrap();
    std::fs::copy(dir.join("study.json"), sim.join("study.json")).unwrap();
    let a = simulated(&sim, 8, 3);
    let b = simulated(&sim, 8, 3);
    let c = simulated(&sim, 8, 4);
    assert_eq!(a, b, "same seed, same responses");
    assert_ne!(a, c, "another seed, other responses");
    let design = StudyDesign::load(&sim).unwrap();
    let participants = virtuesim::study::check_responses(&a, &design, true, "simulated")
        .expect("complete, in their orders");
    assert_eq!(participants.len(), 8);
    let text = std::fs::read_to_string(sim.join("simulated/responses.csv")).unwrap();
    assert_eq!(
        parse_responses(&text, "x").unwrap(),
        c,
        "the file is the last run's"
    );
}

fn model_file(dir: &Path, constructs: &str) -> PathBuf {
    let path = dir.join("participants.ron");
    std::fs::write(
        &path,
        format!(
            "Participants(format: 1, participant_sd: 0.7, sensitivity_sd: 0.3, response_sd: 0.9, inattentive: 0.0,
             survey_seconds: (mean: 40.0, sd: 5.0), constructs: {{ {constructs} }})"
        ),
    )
    .unwrap();
    path
}

#[test]
fn power_follows_the_simulated_effect_of_each_factor_and_stays_at_alpha_without_one() {
    use virtuesim::study::participants::PerceptionModel;
    use virtuesim::study::power::power_analysis;
    let dir = scratch("power");
    let mut design = StudyDesign::load(study()).unwrap();
    // The short render's episodes barely differ: give the generous conditions two items given.
    for c in &mut design.conditions {
        let given = if c.levels["generosity"] { 2.0 } else { 0.0 };
        c.metrics.insert("items_given".into(), Some(given));
        c.metrics.insert("false_claims".into(), Some(0.0));
    }
    let effects = |generosity: &str| {
        format!(
            "\"generosity\": (base: 3.0, effects: {{ {generosity} }}), \"honesty\": (base: 5.0), \"competence\": (base: 4.8), \"warmth\": (base: 4.0)"
        )
    };
    let null = PerceptionModel::load(&model_file(&dir, &effects("")), &design).unwrap();
    let power = power_analysis(&design, &null, 100, 1, |_| {});
    for row in &power.rows {
        for (effect, p) in &row.power {
            assert!(
                *p <= 0.12,
                "no simulated effect, yet power {p} for {effect} at {}",
                row.participants
            );
        }
    }
    assert!(power.needed.values().all(Option::is_none));
    let real = PerceptionModel::load(&model_file(&dir, &effects("\"items_given\": 0.5")), &design)
        .unwrap();
    let power = power_analysis(&design, &real, 100, 1, |_| {});
    let needed = power.needed["generosity"].expect("an effect of one scale point is found");
    assert!(needed <= 24, "needed {needed}");
    let at = power
        .rows
        .iter()
        .find(|r| r.participants == needed)
        .unwrap();
    assert!(
        at.power["honesty"] <= 0.12 && at.power["generosity×honesty"] <= 0.12,
        "{:?}",
        at.power
    );
    // A metric the render does not have is named.
    let err = PerceptionModel::load(&model_file(&dir, &effects("\"items_gven\": 0.5")), &design)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("constructs.generosity.effects.items_gven") && err.contains("items_given"),
        "{err}"
    );
}

#[test]
fn validate_checks_survey_files_like_scenes() {
    let o = virtuesim()
        .args(["validate", "assets/surveys/default.ron"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("12 statements on 4 constructs"),
        "{}",
        text(&o)
    );
    let dir = scratch("validate");
    let bad = dir.join("survey.ron");
    let good = std::fs::read_to_string(common::repo_path("assets/surveys/default.ron")).unwrap();
    std::fs::write(&bad, good.replace("answer: 2", "answer: 8")).unwrap();
    let o = virtuesim().arg("validate").arg(&bad).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("error at `attention_check.answer`: 8 is not on the scale"),
        "{}",
        text(&o)
    );
}
