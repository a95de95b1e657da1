//! The `serve` page in headless Chromium, driven through the DevTools protocol (a small
//! WebSocket client of its own, below): the page loads and runs the jump, typing a timing
//! into its input reruns it and the jump height in the DOM becomes what `run --json` gives
//! for that timing, every resource comes from the server, and a screenshot is not blank.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use super::common::{scratch, squatjump, stdout};
use super::report::{chromium, HEADLESS_FLAGS};
use super::serve::Served;

/// A WebSocket connection speaking text frames (RFC 6455), enough for the DevTools protocol.
struct Socket {
    stream: TcpStream,
    next_id: u64,
}

impl Socket {
    /// Opens `ws://127.0.0.1:PORT/PATH`.
    fn connect(url: &str) -> Socket {
        let rest = url.strip_prefix("ws://").expect("a ws:// URL");
        let (addr, path) = rest.split_at(rest.find('/').unwrap());
        let mut stream = TcpStream::connect(addr).unwrap();
        stream
            .set_read_timeout(Some(Duration::from_secs(60)))
            .unwrap();
        write!(
            stream,
            "GET {path} HTTP/1.1\r\nHost: {addr}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n"
        )
        .unwrap();
        let mut head = Vec::new();
        let mut byte = [0u8; 1];
        while !head.ends_with(b"\r\n\r\n") {
            stream.read_exact(&mut byte).unwrap();
            head.push(byte[0]);
        }
        let head = String::from_utf8_lossy(&head);
        assert!(
            head.starts_with("HTTP/1.1 101"),
            "no WebSocket upgrade: {head}"
        );
        Socket { stream, next_id: 1 }
    }

    fn send(&mut self, text: &str) {
        let payload = text.as_bytes();
        let mask = [0x37u8, 0xfa, 0x21, 0x3d];
        let mut frame = vec![0x81u8];
        match payload.len() {
            n if n < 126 => frame.push(0x80 | n as u8),
            n if n < 65536 => {
                frame.push(0x80 | 126);
                frame.extend_from_slice(&(n as u16).to_be_bytes());
            }
            n => {
                frame.push(0x80 | 127);
                frame.extend_from_slice(&(n as u64).to_be_bytes());
            }
        }
        frame.extend_from_slice(&mask);
        frame.extend(payload.iter().enumerate().map(|(i, b)| b ^ mask[i % 4]));
        self.stream.write_all(&frame).unwrap();
    }

    /// The next text message (fragments joined; control frames skipped).
    fn receive(&mut self) -> String {
        let mut message = Vec::new();
        loop {
            let mut h = [0u8; 2];
            self.stream.read_exact(&mut h).unwrap();
            let (fin, opcode) = (h[0] & 0x80 != 0, h[0] & 0x0f);
            let mut len = (h[1] & 0x7f) as u64;
            if len == 126 {
                let mut b = [0u8; 2];
                self.stream.read_exact(&mut b).unwrap();
                len = u16::from_be_bytes(b) as u64;
            } else if len == 127 {
                let mut b = [0u8; 8];
                self.stream.read_exact(&mut b).unwrap();
                len = u64::from_be_bytes(b);
            }
            let mut payload = vec![0u8; len as usize];
            self.stream.read_exact(&mut payload).unwrap();
            match opcode {
                0x8 => panic!("the browser closed the DevTools connection"),
                0x9 | 0xA => continue,
                _ => message.extend_from_slice(&payload),
            }
            if fin {
                return String::from_utf8(message).unwrap();
            }
        }
    }

    /// Calls a DevTools method and returns its result (events in between are skipped).
    fn call(&mut self, method: &str, params: serde_json::Value) -> serde_json::Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(&serde_json::json!({ "id": id, "method": method, "params": params }).to_string());
        loop {
            let v: serde_json::Value = serde_json::from_str(&self.receive()).unwrap();
            if v["id"] == id {
                assert!(v.get("error").is_none(), "{method}: {v}");
                return v["result"].clone();
            }
        }
    }

    /// Evaluates a JavaScript expression in the page and returns its value.
    fn eval(&mut self, expression: &str) -> serde_json::Value {
        let r = self.call(
            "Runtime.evaluate",
            serde_json::json!({ "expression": expression, "returnByValue": true }),
        );
        assert!(r.get("exceptionDetails").is_none(), "{expression}: {r}");
        r["result"]["value"].clone()
    }

    /// Types `text` into `element` (a JavaScript expression naming it) as a user does:
    /// focus, select all (Ctrl+A), type.
    fn type_into(&mut self, element: &str, text: &str) {
        self.eval(&format!("{element}.focus(), true"));
        for kind in ["keyDown", "keyUp"] {
            self.call(
                "Input.dispatchKeyEvent",
                serde_json::json!({ "type": kind, "modifiers": 2, "key": "a", "code": "KeyA", "windowsVirtualKeyCode": 65, "commands": ["selectAll"] }),
            );
        }
        self.call("Input.insertText", serde_json::json!({ "text": text }));
    }

    /// Waits until `condition` (JavaScript) is true, for at most 60 s.
    fn wait_for(&mut self, condition: &str) {
        let start = Instant::now();
        // Before the page has loaded, the condition may throw: not yet.
        let guarded = format!(
            "(() => {{ try {{ return !!({condition}); }} catch (e) {{ return false; }} }})()"
        );
        while self.eval(&guarded) != serde_json::Value::Bool(true) {
            let status = self.eval("(() => { try { return document.getElementById('status').textContent + ' | ' + document.getElementById('error').textContent; } catch (e) { return 'not loaded'; } })()");
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "timed out on {condition}: {status}"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

/// Headless Chromium on a page, with its DevTools port; killed when dropped.
struct Browser(Child);

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Starts Chromium on `url` and connects to that page's DevTools socket.
fn open(chrome: &Path, url: &str) -> (Browser, Socket) {
    let profile = scratch("serve_browser_profile");
    let mut child = Command::new(chrome)
        .args(HEADLESS_FLAGS)
        .args(["--remote-debugging-port=0", "--window-size=1400,1100"])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start chromium");
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut browser_ws = String::new();
    let mut line = String::new();
    while browser_ws.is_empty() {
        line.clear();
        assert!(
            err.read_line(&mut line).unwrap() > 0,
            "chromium gave no DevTools address"
        );
        if let Some(u) = line.trim().strip_prefix("DevTools listening on ") {
            browser_ws = u.to_string();
        }
    }
    // Keep reading Chromium's log so that it never blocks on a full pipe.
    std::thread::spawn(move || for _ in err.lines() {});
    let browser = Browser(child);
    let devtools = browser_ws.split('/').nth(2).unwrap().to_string();
    let start = Instant::now();
    let page_ws = loop {
        let body = devtools_list(&devtools);
        let list: serde_json::Value = serde_json::from_str(&body).unwrap();
        let page = list
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["type"] == "page" && t["url"].as_str().unwrap_or("").starts_with(url));
        if let Some(p) = page {
            break p["webSocketDebuggerUrl"].as_str().unwrap().to_string();
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no page target: {body}"
        );
        std::thread::sleep(Duration::from_millis(100));
    };
    (browser, Socket::connect(&page_ws))
}

/// The DevTools target list (`GET /json/list`): the body, read to its Content-Length (the
/// browser may keep the connection open).
fn devtools_list(devtools: &str) -> String {
    let mut s = TcpStream::connect(devtools).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    write!(
        s,
        "GET /json/list HTTP/1.1\r\nHost: {devtools}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut reader = BufReader::new(s);
    let mut length = 0;
    loop {
        let mut line = String::new();
        reader.read_line(&mut line).unwrap();
        if line.trim().is_empty() {
            break;
        }
        if let Some((k, v)) = line.split_once(':') {
            if k.eq_ignore_ascii_case("content-length") {
                length = v.trim().parse().unwrap();
            }
        }
    }
    let mut body = vec![0u8; length];
    reader.read_exact(&mut body).unwrap();
    String::from_utf8(body).unwrap()
}

/// Standard base64 (the screenshot's encoding).
fn base64_decode(s: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let bytes: Vec<u8> = s
        .bytes()
        .filter(|&c| c != b'=' && !c.is_ascii_whitespace())
        .map(value)
        .collect();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let n = chunk
            .iter()
            .enumerate()
            .fold(0u32, |acc, (i, &v)| acc | (v as u32) << (18 - 6 * i));
        out.extend_from_slice(&n.to_be_bytes()[1..chunk.len()]);
    }
    out
}

#[test]
fn the_page_reruns_the_jump_when_a_timing_is_typed_in_headless_chromium() {
    let Some(chrome) = chromium() else {
        return;
    };
    let served = Served::start(Path::new(env!("CARGO_MANIFEST_DIR")), &[]);
    let url = format!("http://127.0.0.1:{}/", served.port);
    let (_browser, mut page) = open(&chrome, &url);
    page.call("Runtime.enable", serde_json::json!({}));
    // The first run, to landing, is drawn.
    page.wait_for("document.body.dataset.until === 'landing' && document.getElementById('jump-height').dataset.m !== ''");
    let before = page.eval("document.getElementById('jump-height').dataset.m");
    let runs = page
        .eval("Number(document.body.dataset.runs)")
        .as_u64()
        .unwrap();
    // Type 20 ms into the ankle onset's box, as a user does: focus, select all, type.
    let input = r#"document.querySelector('input[type=number][data-path="activation.timing.ankle.onset_s"]')"#;
    page.type_into(input, "20");
    assert_eq!(page.eval(&format!("{input}.value")), "20");
    page.wait_for(&format!(
        "Number(document.body.dataset.runs) >= {} && document.body.dataset.until === 'landing'",
        runs + 2
    ));
    let after = page.eval("document.getElementById('jump-height').dataset.m");
    let cli: serde_json::Value = serde_json::from_str(&stdout(&squatjump(&[
        "run",
        "sj_bw",
        "--json",
        "--set",
        "activation.timing.ankle.onset_s=0.02",
    ])))
    .unwrap();
    let expected = cli["jump_height_m"].as_f64().unwrap();
    let shown: f64 = after.as_str().unwrap().parse().unwrap();
    assert_eq!(shown, expected, "the page's jump height is run --json's");
    assert_ne!(after, before, "the jump height changed");
    let shown_cm = page.eval("document.getElementById('jump-height').textContent");
    assert_eq!(shown_cm, format!("{:.1} cm", 100.0 * expected).as_str());
    // Nothing came from anywhere but the server, and the page logged no error.
    let foreign = page.eval(&format!(
        "performance.getEntriesByType('resource').map(e => e.name).filter(n => !n.startsWith('{url}'))"
    ));
    assert_eq!(foreign, serde_json::json!([]));
    assert_eq!(page.eval("document.getElementById('error').hidden"), true);
    // A search from the page: its best timings land in the inputs and are run.
    let runs = page
        .eval("Number(document.body.dataset.runs)")
        .as_u64()
        .unwrap();
    page.eval("document.getElementById('budget').value = '24', document.getElementById('match').click(), true");
    page.wait_for(&format!(
        "document.body.dataset.search === 'done' && Number(document.body.dataset.runs) >= {} && document.body.dataset.until === 'landing'",
        runs + 2
    ));
    let status = page.eval("document.getElementById('search-status').textContent");
    assert!(
        status
            .as_str()
            .unwrap()
            .starts_with("match: done, 24 of 24"),
        "{status}"
    );
    assert_ne!(
        page.eval(&format!("{input}.value")),
        "20",
        "the search's ankle onset replaced the typed one"
    );
    // A screenshot that is not blank: many colours, a fair share of non-background pixels.
    let shot = page.call(
        "Page.captureScreenshot",
        serde_json::json!({ "format": "png" }),
    );
    let png = base64_decode(shot["data"].as_str().unwrap());
    let decoder = png::Decoder::new(std::io::Cursor::new(png));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let pixels: Vec<&[u8]> = buf[..info.buffer_size()].chunks(channels).collect();
    let background = pixels[0];
    let inked = pixels.iter().filter(|p| p[..3] != background[..3]).count();
    let mut colours: Vec<[u8; 3]> = pixels.iter().map(|p| [p[0], p[1], p[2]]).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        inked * 20 > pixels.len(),
        "only {inked} of {} pixels drawn",
        pixels.len()
    );
    assert!(colours.len() > 50, "{} colours", colours.len());
    // An impossible value typed in: the server's refusal shows on the page in the CLI's words.
    page.type_into(input, "-5");
    page.wait_for("!document.getElementById('error').hidden");
    let shown = page.eval("document.getElementById('error').textContent");
    let cli = squatjump(&[
        "run",
        "sj_bw",
        "--set",
        "activation.timing.ankle.onset_s=-0.005",
    ]);
    assert_eq!(cli.status.code(), Some(2));
    assert_eq!(
        shown.as_str().unwrap(),
        String::from_utf8_lossy(&cli.stderr).trim()
    );
}
