//! A minimal W3C WebDriver client for the browser tests: starts `chromedriver`, opens a
//! headless Chromium session and drives it over plain HTTP/1.1 (`std::net::TcpStream` and
//! `serde_json`, no other crate). Dropping the [`Session`] deletes the session and kills
//! chromedriver.
#![allow(dead_code)]

use std::io::{Read, Write};
use std::net::{Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

/// What to do when Chromium or chromedriver is missing.
pub const SETUP_HINT: &str =
    "./scripts/setup.sh installs them (the Debian packages `chromium chromium-driver`)";

/// The key of an element reference in WebDriver's JSON.
const ELEMENT_KEY: &str = "element-6066-11e4-a52e-4f735466cecf";

/// The first of `names` found on PATH (or in the usual system folders).
pub fn find_program(names: &[&str]) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let mut dirs: Vec<PathBuf> = std::env::split_paths(&path).collect();
    dirs.extend(
        [
            "/usr/bin",
            "/usr/local/bin",
            "/usr/lib/chromium",
            "/snap/bin",
        ]
        .map(PathBuf::from),
    );
    for name in names {
        for dir in &dirs {
            let candidate = dir.join(name);
            if candidate.is_file() {
                return Some(candidate);
            }
        }
    }
    None
}

/// The Chromium binary and chromedriver, or a message naming what is missing and how to
/// install it.
pub fn find_browser() -> Result<(PathBuf, PathBuf), String> {
    let browser = find_program(&[
        "chromium",
        "chromium-browser",
        "google-chrome",
        "google-chrome-stable",
    ]);
    let driver = find_program(&["chromedriver"]);
    match (browser, driver) {
        (Some(b), Some(d)) => Ok((b, d)),
        (b, d) => {
            let mut missing = Vec::new();
            if b.is_none() {
                missing.push("Chromium (chromium)");
            }
            if d.is_none() {
                missing.push("chromedriver (chromium-driver)");
            }
            Err(format!(
                "the browser tests need {} on PATH: {SETUP_HINT}",
                missing.join(" and ")
            ))
        }
    }
}

/// A free TCP port on 127.0.0.1 (free when asked; the caller binds it soon after).
pub fn free_port() -> u16 {
    TcpListener::bind((Ipv4Addr::LOCALHOST, 0))
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free local port")
}

/// One HTTP/1.1 exchange with a server on 127.0.0.1 (`Connection: close`): the status and the
/// body.
pub fn http(
    port: u16,
    method: &str,
    path: &str,
    content_type: &str,
    body: &[u8],
    timeout: Duration,
) -> Result<(u16, Vec<u8>), String> {
    let addr = SocketAddr::from((Ipv4Addr::LOCALHOST, port));
    let mut stream = TcpStream::connect_timeout(&addr, Duration::from_secs(5))
        .map_err(|e| format!("connect to 127.0.0.1:{port}: {e}"))?;
    stream.set_read_timeout(Some(timeout)).ok();
    stream.set_write_timeout(Some(timeout)).ok();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\nAccept: */*\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream
        .write_all(head.as_bytes())
        .and_then(|_| stream.write_all(body))
        .map_err(|e| format!("{method} {path}: send: {e}"))?;
    // The header, then the body: Content-Length bytes, chunks, or up to the end of the
    // connection (chromedriver keeps it open despite `Connection: close`).
    let mut raw = Vec::new();
    let mut buf = [0u8; 16384];
    let split = loop {
        if let Some(at) = raw.windows(4).position(|w| w == b"\r\n\r\n") {
            break at;
        }
        let n = stream
            .read(&mut buf)
            .map_err(|e| format!("{method} {path}: read: {e}"))?;
        if n == 0 {
            return Err(format!(
                "{method} {path}: no HTTP header in {} bytes",
                raw.len()
            ));
        }
        raw.extend_from_slice(&buf[..n]);
    };
    let head = String::from_utf8_lossy(&raw[..split]).into_owned();
    let mut body = raw[split + 4..].to_vec();
    let header = |name: &str| {
        head.lines().skip(1).find_map(|l| {
            let (k, v) = l.split_once(':')?;
            k.trim()
                .eq_ignore_ascii_case(name)
                .then(|| v.trim().to_string())
        })
    };
    let chunked =
        header("transfer-encoding").is_some_and(|v| v.to_ascii_lowercase().contains("chunked"));
    let length = header("content-length").and_then(|v| v.parse::<usize>().ok());
    loop {
        let complete = match length {
            _ if chunked => dechunk(&body).is_some(),
            Some(n) => body.len() >= n,
            None => false,
        };
        if complete {
            break;
        }
        let n = stream
            .read(&mut buf)
            .map_err(|e| format!("{method} {path}: read body: {e}"))?;
        if n == 0 {
            break;
        }
        body.extend_from_slice(&buf[..n]);
    }
    if let (Some(n), false) = (length, chunked) {
        body.truncate(n);
    }
    let status: u16 = head
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| {
            format!(
                "{method} {path}: bad status line `{}`",
                head.lines().next().unwrap_or("")
            )
        })?;
    if chunked {
        body = dechunk(&body).ok_or_else(|| format!("{method} {path}: bad chunked body"))?;
    }
    Ok((status, body))
}

fn dechunk(mut data: &[u8]) -> Option<Vec<u8>> {
    let mut out = Vec::new();
    loop {
        let eol = data.windows(2).position(|w| w == b"\r\n")?;
        let size_text = std::str::from_utf8(&data[..eol]).ok()?;
        let size = usize::from_str_radix(size_text.split(';').next()?.trim(), 16).ok()?;
        data = &data[eol + 2..];
        if size == 0 {
            return Some(out);
        }
        out.extend_from_slice(data.get(..size)?);
        data = data.get(size + 2..)?;
    }
}

/// Standard base64 (with or without padding; whitespace ignored).
pub fn base64_decode(text: &str) -> Result<Vec<u8>, String> {
    fn value(c: u8) -> Option<u32> {
        match c {
            b'A'..=b'Z' => Some((c - b'A') as u32),
            b'a'..=b'z' => Some((c - b'a') as u32 + 26),
            b'0'..=b'9' => Some((c - b'0') as u32 + 52),
            b'+' => Some(62),
            b'/' => Some(63),
            _ => None,
        }
    }
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    for c in text.bytes() {
        if c.is_ascii_whitespace() {
            continue;
        }
        if c == b'=' {
            break;
        }
        let v = value(c).ok_or_else(|| format!("`{}` is not base64", c as char))?;
        acc = (acc << 6) | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Ok(out)
}

/// How to open the browser.
#[derive(Clone, Debug)]
pub struct Options {
    /// Chromium's window, in CSS pixels.
    pub width: u32,
    pub height: u32,
    /// Where downloads go (without asking); `None` leaves Chromium's default.
    pub download_dir: Option<PathBuf>,
    /// chromedriver's log (kept for a failing test's diagnosis).
    pub log: Option<PathBuf>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            width: 1280,
            height: 900,
            download_dir: None,
            log: None,
        }
    }
}

/// A running chromedriver.
struct Driver {
    child: Child,
    port: u16,
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// An element of the page.
#[derive(Clone, Debug)]
pub struct Element {
    id: String,
    /// The selector it was found by (for messages).
    pub css: String,
}

impl Element {
    /// The element as a script argument.
    pub fn arg(&self) -> Value {
        json!({ ELEMENT_KEY: self.id })
    }
}

/// A browser session. Dropping it closes the browser and chromedriver.
pub struct Session {
    driver: Driver,
    id: String,
}

impl Session {
    /// Starts chromedriver and a headless Chromium session.
    pub fn start(options: &Options) -> Result<Session, String> {
        let (browser, chromedriver) = find_browser()?;
        let port = free_port();
        let mut cmd = Command::new(&chromedriver);
        cmd.arg(format!("--port={port}"))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null());
        if let Some(log) = &options.log {
            cmd.arg(format!("--log-path={}", log.display()));
        }
        let child = cmd
            .spawn()
            .map_err(|e| format!("cannot start {}: {e}; {SETUP_HINT}", chromedriver.display()))?;
        let mut driver = Driver { child, port };
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            if let Ok((200, body)) = http(
                port,
                "GET",
                "/status",
                "application/json",
                b"",
                Duration::from_secs(5),
            ) && serde_json::from_slice::<Value>(&body)
                .ok()
                .and_then(|v| v["value"]["ready"].as_bool())
                == Some(true)
            {
                break;
            }
            if let Ok(Some(status)) = driver.child.try_wait() {
                return Err(format!(
                    "chromedriver exited at start ({status}); {SETUP_HINT}"
                ));
            }
            if Instant::now() > deadline {
                return Err("chromedriver did not become ready in 30 s".into());
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        let mut chrome = json!({
            "binary": browser.to_string_lossy(),
            "args": [
                "--headless=new",
                "--no-sandbox",
                "--disable-gpu",
                "--autoplay-policy=no-user-gesture-required",
                format!("--window-size={},{}", options.width, options.height),
                "--mute-audio",
                "--disable-dev-shm-usage",
                "--no-first-run",
                "--no-default-browser-check",
                "--disable-background-timer-throttling",
                "--disable-renderer-backgrounding",
            ],
        });
        if let Some(dir) = &options.download_dir {
            chrome["prefs"] = json!({
                "download.default_directory": dir.to_string_lossy(),
                "download.prompt_for_download": false,
                "download.directory_upgrade": true,
                "safebrowsing.enabled": false,
            });
        }
        let caps = json!({
            "capabilities": {
                "alwaysMatch": {
                    "browserName": "chrome",
                    "pageLoadStrategy": "normal",
                    "goog:chromeOptions": chrome,
                }
            }
        });
        let reply = command(
            port,
            "POST",
            "/session",
            Some(&caps),
            Duration::from_secs(90),
        )
        .map_err(|e| {
            format!(
                "cannot open a Chromium session ({}): {e}",
                browser.display()
            )
        })?;
        let id = reply["sessionId"]
            .as_str()
            .ok_or_else(|| format!("no sessionId in {reply}"))?
            .to_string();
        let session = Session { driver, id };
        session.set_timeouts(60_000, 60_000)?;
        Ok(session)
    }

    fn call(&self, method: &str, path: &str, body: Option<&Value>) -> Result<Value, String> {
        let path = format!("/session/{}{path}", self.id);
        command(
            self.driver.port,
            method,
            &path,
            body,
            Duration::from_secs(120),
        )
    }

    /// Script and page-load timeouts, in ms.
    pub fn set_timeouts(&self, script_ms: u64, page_load_ms: u64) -> Result<(), String> {
        self.call(
            "POST",
            "/timeouts",
            Some(&json!({ "script": script_ms, "pageLoad": page_load_ms, "implicit": 0 })),
        )
        .map(|_| ())
    }

    /// Opens `url` (waits for the page's load event).
    pub fn goto(&self, url: &str) -> Result<(), String> {
        self.call("POST", "/url", Some(&json!({ "url": url })))
            .map(|_| ())
    }

    /// The current page's URL.
    pub fn url(&self) -> Result<String, String> {
        let v = self.call("GET", "/url", None)?;
        Ok(v.as_str().unwrap_or_default().to_string())
    }

    /// The first element matching the CSS selector.
    pub fn find(&self, css: &str) -> Result<Element, String> {
        let v = self.call(
            "POST",
            "/element",
            Some(&json!({ "using": "css selector", "value": css })),
        )?;
        let id = v[ELEMENT_KEY]
            .as_str()
            .ok_or_else(|| format!("find `{css}`: no element reference in {v}"))?;
        Ok(Element {
            id: id.to_string(),
            css: css.to_string(),
        })
    }

    /// Every element matching the CSS selector.
    pub fn find_all(&self, css: &str) -> Result<Vec<Element>, String> {
        let v = self.call(
            "POST",
            "/elements",
            Some(&json!({ "using": "css selector", "value": css })),
        )?;
        Ok(v.as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|e| e[ELEMENT_KEY].as_str())
                    .map(|id| Element {
                        id: id.to_string(),
                        css: css.to_string(),
                    })
                    .collect()
            })
            .unwrap_or_default())
    }

    /// Clicks the element (scrolled into view, as a user would).
    pub fn click(&self, element: &Element) -> Result<(), String> {
        self.call(
            "POST",
            &format!("/element/{}/click", element.id),
            Some(&json!({})),
        )
        .map(|_| ())
        .map_err(|e| format!("click `{}`: {e}", element.css))
    }

    /// Finds and clicks the first element matching `css`.
    pub fn click_css(&self, css: &str) -> Result<(), String> {
        let e = self.find(css)?;
        self.click(&e)
    }

    /// Types `text` into the element.
    pub fn send_keys(&self, element: &Element, text: &str) -> Result<(), String> {
        self.call(
            "POST",
            &format!("/element/{}/value", element.id),
            Some(&json!({ "text": text })),
        )
        .map(|_| ())
        .map_err(|e| format!("type into `{}`: {e}", element.css))
    }

    /// The element's rendered text.
    pub fn text(&self, element: &Element) -> Result<String, String> {
        let v = self.call("GET", &format!("/element/{}/text", element.id), None)?;
        Ok(v.as_str().unwrap_or_default().to_string())
    }

    /// Runs `script` (a function body; `arguments` are `args`) and returns its value.
    pub fn execute(&self, script: &str, args: &[Value]) -> Result<Value, String> {
        self.call(
            "POST",
            "/execute/sync",
            Some(&json!({ "script": script, "args": args })),
        )
        .map_err(|e| format!("script failed: {e}\n--- script:\n{script}"))
    }

    /// Runs `script` asynchronously: it calls `arguments[arguments.length - 1](value)` when done.
    pub fn execute_async(&self, script: &str, args: &[Value]) -> Result<Value, String> {
        self.call(
            "POST",
            "/execute/async",
            Some(&json!({ "script": script, "args": args })),
        )
        .map_err(|e| format!("async script failed: {e}\n--- script:\n{script}"))
    }

    /// Polls `script` (a function body returning a value) until it returns something truthy
    /// (not null, false, 0 or ""), and returns that value.
    pub fn wait_for(&self, what: &str, timeout: Duration, script: &str) -> Result<Value, String> {
        let deadline = Instant::now() + timeout;
        loop {
            let v = self.execute(script, &[])?;
            let truthy = match &v {
                Value::Null => false,
                Value::Bool(b) => *b,
                Value::Number(n) => n.as_f64() != Some(0.0),
                Value::String(s) => !s.is_empty(),
                _ => true,
            };
            if truthy {
                return Ok(v);
            }
            if Instant::now() > deadline {
                return Err(format!(
                    "timed out after {timeout:?} waiting for {what} (last: {v})"
                ));
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// Resizes the browser window (CSS pixels).
    pub fn set_window_size(&self, width: u32, height: u32) -> Result<(), String> {
        self.call(
            "POST",
            "/window/rect",
            Some(&json!({ "width": width, "height": height })),
        )
        .map(|_| ())
    }

    /// A screenshot of the viewport, as PNG bytes.
    pub fn screenshot(&self) -> Result<Vec<u8>, String> {
        let v = self.call("GET", "/screenshot", None)?;
        base64_decode(
            v.as_str()
                .ok_or_else(|| format!("screenshot: not a string: {v}"))?,
        )
    }

    /// Saves a screenshot to `path` and returns its PNG bytes.
    pub fn save_screenshot(&self, path: &Path) -> Result<Vec<u8>, String> {
        let png = self.screenshot()?;
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| format!("create {}: {e}", dir.display()))?;
        }
        std::fs::write(path, &png).map_err(|e| format!("write {}: {e}", path.display()))?;
        Ok(png)
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        let _ = self.call("DELETE", "", None);
    }
}

/// One WebDriver command: its `value`, or the error WebDriver reported.
fn command(
    port: u16,
    method: &str,
    path: &str,
    body: Option<&Value>,
    timeout: Duration,
) -> Result<Value, String> {
    let bytes = body.map(|b| b.to_string()).unwrap_or_default();
    let (status, reply) = http(
        port,
        method,
        path,
        "application/json; charset=utf-8",
        bytes.as_bytes(),
        timeout,
    )?;
    let v: Value = serde_json::from_slice(&reply).map_err(|e| {
        format!(
            "{method} {path}: HTTP {status}, not JSON ({e}): {}",
            String::from_utf8_lossy(&reply)
        )
    })?;
    let value = v.get("value").cloned().unwrap_or(Value::Null);
    if status != 200 {
        let error = value["error"].as_str().unwrap_or("unknown error");
        let message = value["message"].as_str().unwrap_or("");
        return Err(format!("{method} {path}: HTTP {status} {error}: {message}"));
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes_with_and_without_padding() {
        assert_eq!(base64_decode("aGVsbG8=").unwrap(), b"hello");
        assert_eq!(base64_decode("aGVsbG8").unwrap(), b"hello");
        assert_eq!(base64_decode("aGk=").unwrap(), b"hi");
        assert_eq!(base64_decode("AAEC/w==").unwrap(), [0, 1, 2, 255]);
        assert!(base64_decode("a*b").is_err());
    }

    #[test]
    fn chunked_bodies_are_joined() {
        assert_eq!(
            dechunk(b"3\r\nabc\r\n2\r\nde\r\n0\r\n\r\n").unwrap(),
            b"abcde"
        );
    }
}
