//! `virtuesim study --serve`: serves a study folder over HTTP and stores each completed
//! participant's responses.
//!
//! Each participant's rows arrive in one `POST /api/responses` (CSV text) at the end of their
//! session and are checked against the design (every video and statement, the participant's
//! order). `responses/responses.csv` is then rewritten through a temporary file, synced and
//! renamed into place: the file always holds whole participants only, and a server stopped at
//! any moment loses nothing it has acknowledged. A re-sent identical submission is
//! acknowledged again (the page retries); a different one for a stored participant is refused.
//! Anything under `responses/` is never served.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use super::design::StudyDesign;
use super::responses::{ResponseRow, check_responses, parse_responses, write_responses};
use super::site::RESPONSES_DIR;

/// Largest request body accepted (a participant's rows are a few kB).
pub const MAX_BODY_BYTES: usize = 1 << 20;
const MAX_HEADER_BYTES: usize = 16 << 10;

/// A running study server's shared state.
pub struct StudyServer {
    root: PathBuf,
    design: StudyDesign,
    /// Serialises writes of the responses file.
    store: Mutex<()>,
}

/// The file the server appends participants to.
pub fn responses_file(root: &Path) -> PathBuf {
    root.join(RESPONSES_DIR).join("responses.csv")
}

struct Request {
    method: String,
    path: String,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
}

struct Reply {
    status: u16,
    content_type: &'static str,
    body: Vec<u8>,
    extra: Vec<(String, String)>,
}

impl Reply {
    fn json(status: u16, value: serde_json::Value) -> Self {
        Self {
            status,
            content_type: "application/json",
            body: value.to_string().into_bytes(),
            extra: Vec::new(),
        }
    }
    fn error(status: u16, message: impl Into<String>) -> Self {
        Self::json(
            status,
            serde_json::json!({"ok": false, "error": message.into()}),
        )
    }
}

impl StudyServer {
    pub fn new(root: &Path, design: StudyDesign) -> Self {
        Self {
            root: root.to_path_buf(),
            design,
            store: Mutex::new(()),
        }
    }

    /// Serves connections on `listener` until the process ends.
    pub fn run(self: Arc<Self>, listener: TcpListener) {
        for stream in listener.incoming().flatten() {
            let server = Arc::clone(&self);
            std::thread::spawn(move || server.handle(stream));
        }
    }

    fn handle(&self, mut stream: TcpStream) {
        let _ = stream.set_read_timeout(Some(Duration::from_secs(15)));
        let reply = match read_request(&mut stream) {
            Ok(req) => self.route(&req),
            Err(reply) => reply,
        };
        let _ = write_reply(&mut stream, &reply);
    }

    fn route(&self, req: &Request) -> Reply {
        match (req.method.as_str(), req.path.as_str()) {
            ("POST", "/api/responses") => self.store_responses(&req.body),
            (_, "/api/responses") => Reply::error(405, "POST a participant's responses here"),
            ("GET" | "HEAD", _) => {
                let mut reply = self.static_file(req);
                if req.method == "HEAD" {
                    reply.body.clear();
                }
                reply
            }
            _ => Reply::error(405, "only GET, HEAD and POST /api/responses"),
        }
    }

    fn static_file(&self, req: &Request) -> Reply {
        let Some(rel) = safe_relative(&req.path) else {
            return Reply::error(400, "bad path");
        };
        if rel.starts_with(RESPONSES_DIR) {
            return Reply::error(403, "responses are not served");
        }
        let path = self.root.join(if rel.as_os_str().is_empty() {
            Path::new("index.html")
        } else {
            &rel
        });
        let Ok(bytes) = crate::input::read_bytes(&path, 4 << 30) else {
            return Reply::error(404, "not found");
        };
        let content_type = content_type(&path);
        match header(req, "range").and_then(|r| byte_range(r, bytes.len())) {
            Some((a, b)) => Reply {
                status: 206,
                content_type,
                extra: vec![(
                    "Content-Range".into(),
                    format!("bytes {a}-{b}/{}", bytes.len()),
                )],
                body: bytes[a..=b].to_vec(),
            },
            None => Reply {
                status: 200,
                content_type,
                body: bytes,
                extra: vec![("Accept-Ranges".into(), "bytes".into())],
            },
        }
    }

    fn store_responses(&self, body: &[u8]) -> Reply {
        let Ok(text) = std::str::from_utf8(body) else {
            return Reply::error(400, "the body is not UTF-8 text");
        };
        let rows = match parse_responses(text, "request") {
            Ok(rows) if !rows.is_empty() => rows,
            Ok(_) => return Reply::error(400, "no rows"),
            Err(e) => return Reply::error(400, e.to_string()),
        };
        if let Err(why) = check_times(&rows) {
            return Reply::error(400, why);
        }
        let participants = match check_responses(&rows, &self.design, true, "request") {
            Ok(p) => p,
            Err(e) => return Reply::error(400, e.to_string()),
        };
        let [participant] = participants.into_iter().collect::<Vec<_>>()[..] else {
            return Reply::error(400, "a submission holds one participant's rows");
        };
        match self.append(participant, &rows) {
            Ok(()) => Reply::json(
                200,
                serde_json::json!({"ok": true, "participant": participant}),
            ),
            Err(reply) => reply,
        }
    }

    /// Adds the participant's rows to the responses file (whole, or not at all).
    fn append(&self, participant: u32, rows: &[ResponseRow]) -> Result<(), Reply> {
        let _guard = self.store.lock().unwrap_or_else(|p| p.into_inner());
        let file = responses_file(&self.root);
        let mut stored = match std::fs::read_to_string(&file) {
            Ok(text) => parse_responses(&text, &file.display().to_string()).map_err(|e| {
                Reply::error(500, format!("the stored responses are unreadable: {e}"))
            })?,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(Reply::error(500, format!("cannot read the responses: {e}"))),
        };
        let theirs: Vec<&ResponseRow> = stored
            .iter()
            .filter(|r| r.participant == participant)
            .collect();
        if !theirs.is_empty() {
            let same = theirs.len() == rows.len() && theirs.iter().zip(rows).all(|(a, b)| *a == b);
            return if same {
                Ok(())
            } else {
                Err(Reply::error(
                    409,
                    format!(
                        "participant {participant} is already stored with other answers: give each participant their own number"
                    ),
                ))
            };
        }
        stored.extend(rows.iter().cloned());
        write_synced(&file, write_responses(&stored).as_bytes())
            .map_err(|e| Reply::error(500, format!("cannot store the responses: {e}")))
    }
}

/// Writes `bytes` to `path` through a synced temporary file renamed into place, then syncs
/// the folder so the rename itself survives a power cut.
fn write_synced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let tmp = crate::cleanup::TempPath::new(
        path.with_extension(format!("csv.{}.partial", std::process::id())),
    );
    let mut f = std::fs::File::create(tmp.path())?;
    f.write_all(bytes)?;
    f.sync_all()?;
    std::fs::rename(tmp.path(), path)?;
    tmp.keep();
    std::fs::File::open(dir)?.sync_all()
}

/// ISO 8601 UTC times as the page writes them (`2026-12-18T12:00:00.000Z`).
fn check_times(rows: &[ResponseRow]) -> Result<(), String> {
    let iso = |t: &str| {
        let b = t.as_bytes();
        b.len() >= 20
            && b.len() <= 30
            && b[4] == b'-'
            && b[10] == b'T'
            && t.ends_with('Z')
            && t.chars().all(|c| c.is_ascii_digit() || "-:.TZ".contains(c))
    };
    for r in rows {
        for t in [&r.video_started_at, &r.video_ended_at, &r.answered_at] {
            if !iso(t) {
                return Err(format!("`{t}` is not an ISO 8601 UTC time"));
            }
        }
    }
    Ok(())
}

fn header<'a>(req: &'a Request, name: &str) -> Option<&'a str> {
    req.headers
        .iter()
        .find(|(k, _)| k == name)
        .map(|(_, v)| v.as_str())
}

/// `bytes=a-b`, `bytes=a-` or `bytes=-n` within `len`, as an inclusive range.
fn byte_range(value: &str, len: usize) -> Option<(usize, usize)> {
    let spec = value.strip_prefix("bytes=")?;
    let (a, b) = spec.split_once('-')?;
    if len == 0 || spec.contains(',') {
        return None;
    }
    let (start, end) = if a.is_empty() {
        let n: usize = b.parse().ok()?;
        (len.saturating_sub(n), len - 1)
    } else {
        let start: usize = a.parse().ok()?;
        let end = if b.is_empty() {
            len - 1
        } else {
            b.parse::<usize>().ok()?.min(len - 1)
        };
        (start, end)
    };
    (start <= end && start < len).then_some((start, end))
}

/// The request path as a relative path inside the folder; `None` for anything that could
/// leave it (`..`, absolute parts, encoded characters other than spaces).
fn safe_relative(path: &str) -> Option<PathBuf> {
    let path = path.split(['?', '#']).next()?.replace("%20", " ");
    if path.contains('%') || path.contains('\\') || !path.starts_with('/') {
        return None;
    }
    let mut rel = PathBuf::new();
    for part in path.split('/').filter(|p| !p.is_empty()) {
        if part == "." || part == ".." || part.starts_with('.') {
            return None;
        }
        rel.push(part);
    }
    Some(rel)
}

fn content_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()) {
        Some("html") => "text/html; charset=utf-8",
        Some("css") => "text/css; charset=utf-8",
        Some("js") => "text/javascript; charset=utf-8",
        Some("json") => "application/json",
        Some("mp4") => "video/mp4",
        Some("csv") => "text/csv; charset=utf-8",
        Some("txt") => "text/plain; charset=utf-8",
        Some("png") => "image/png",
        _ => "application/octet-stream",
    }
}

fn read_request(stream: &mut TcpStream) -> Result<Request, Reply> {
    let mut reader = BufReader::new(
        stream
            .try_clone()
            .map_err(|_| Reply::error(500, "socket"))?,
    );
    let mut head = Vec::new();
    loop {
        let mut line = Vec::new();
        let n = (&mut reader)
            .take((MAX_HEADER_BYTES + 1 - head.len().min(MAX_HEADER_BYTES)) as u64)
            .read_until(b'\n', &mut line)
            .map_err(|_| Reply::error(400, "incomplete request"))?;
        if n == 0 {
            return Err(Reply::error(400, "incomplete request"));
        }
        head.extend_from_slice(&line);
        if head.len() > MAX_HEADER_BYTES {
            return Err(Reply::error(431, "request headers too large"));
        }
        if line == b"\r\n" || line == b"\n" {
            break;
        }
    }
    let head = String::from_utf8(head).map_err(|_| Reply::error(400, "headers are not text"))?;
    let mut lines = head.lines();
    let mut first = lines.next().unwrap_or("").split_whitespace();
    let (Some(method), Some(path)) = (first.next(), first.next()) else {
        return Err(Reply::error(400, "bad request line"));
    };
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
        .collect();
    let mut req = Request {
        method: method.to_string(),
        path: path.to_string(),
        headers,
        body: Vec::new(),
    };
    if req.method == "POST" {
        let len: usize = header(&req, "content-length")
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| Reply::error(411, "a POST needs a Content-Length"))?;
        if len > MAX_BODY_BYTES {
            return Err(Reply::error(
                413,
                format!("the body is larger than {MAX_BODY_BYTES} bytes"),
            ));
        }
        req.body = vec![0; len];
        reader
            .read_exact(&mut req.body)
            .map_err(|_| Reply::error(400, "the body is shorter than its Content-Length"))?;
    }
    Ok(req)
}

fn write_reply(stream: &mut TcpStream, reply: &Reply) -> std::io::Result<()> {
    let reason = match reply.status {
        200 => "OK",
        206 => "Partial Content",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        409 => "Conflict",
        411 => "Length Required",
        413 => "Payload Too Large",
        431 => "Request Header Fields Too Large",
        _ => "Internal Server Error",
    };
    let mut head = format!(
        "HTTP/1.1 {} {reason}\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n",
        reply.status,
        reply.content_type,
        reply.body.len()
    );
    for (k, v) in &reply.extra {
        head.push_str(&format!("{k}: {v}\r\n"));
    }
    head.push_str("\r\n");
    stream.write_all(head.as_bytes())?;
    stream.write_all(&reply.body)?;
    stream.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_that_could_leave_the_folder_are_refused() {
        assert_eq!(
            safe_relative("/videos/a.mp4?x=1"),
            Some(PathBuf::from("videos/a.mp4"))
        );
        assert_eq!(safe_relative("/"), Some(PathBuf::new()));
        for bad in [
            "/../etc/passwd",
            "/videos/%2e%2e/x",
            "/.git/config",
            "relative",
            "/a\\b",
        ] {
            assert_eq!(safe_relative(bad), None, "{bad}");
        }
    }

    #[test]
    fn byte_ranges_are_clamped_to_the_file() {
        assert_eq!(byte_range("bytes=0-", 10), Some((0, 9)));
        assert_eq!(byte_range("bytes=2-4", 10), Some((2, 4)));
        assert_eq!(byte_range("bytes=-3", 10), Some((7, 9)));
        assert_eq!(byte_range("bytes=5-100", 10), Some((5, 9)));
        assert_eq!(byte_range("bytes=10-", 10), None);
        assert_eq!(byte_range("items=0-1", 10), None);
    }
}
