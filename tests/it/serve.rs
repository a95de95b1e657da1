//! `squatjump serve` over loopback: the page and its assets, the API's status codes, bad
//! input in the CLI's words, no file named by a request, foreign hosts and origins refused,
//! 50 concurrent runs answered as `run --json` answers them, the shipped scenes from any
//! folder, a scene from the command line, and Ctrl-C. The browser test is in
//! `serve_browser.rs`.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use super::common::{scratch, squatjump, stdout};

/// A running `squatjump serve` on a free port, killed when dropped.
pub(super) struct Served {
    child: Child,
    pub(super) port: u16,
    stderr: Option<std::thread::JoinHandle<String>>,
}

impl Served {
    /// Starts `squatjump serve --port 0 ARGS` in `dir` and waits for its address.
    pub(super) fn start(dir: &Path, args: &[&str]) -> Served {
        let mut child = Command::new(env!("CARGO_BIN_EXE_squatjump"))
            .arg("serve")
            .args(["--port", "0"])
            .args(args)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start squatjump serve");
        let mut err = BufReader::new(child.stderr.take().unwrap());
        let mut line = String::new();
        err.read_line(&mut line).unwrap();
        // The rest of standard error is kept, so that the server can write to it till its end.
        let rest = std::thread::spawn(move || {
            let mut text = String::new();
            let _ = err.read_to_string(&mut text);
            text
        });
        let port = line
            .split("http://127.0.0.1:")
            .nth(1)
            .and_then(|rest| rest.split('/').next())
            .and_then(|p| p.parse().ok())
            .unwrap_or_else(|| panic!("no address in {line:?}"));
        Served {
            child,
            port,
            stderr: Some(rest),
        }
    }

    /// Sends SIGINT (Ctrl-C) and waits for the exit; the exit status and what it wrote to
    /// standard error after its address.
    fn interrupt(mut self) -> (std::process::ExitStatus, String) {
        let pid = self.child.id().to_string();
        assert!(Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success());
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                let text = self.stderr.take().unwrap().join().unwrap();
                return (status, text);
            }
            assert!(
                start.elapsed() < Duration::from_secs(10),
                "serve did not stop on SIGINT"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// An answer: status, headers (lower-case names), body.
pub(super) struct Answer {
    pub(super) status: u16,
    headers: Vec<(String, String)>,
    pub(super) body: Vec<u8>,
}

impl Answer {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    pub(super) fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }

    fn json(&self) -> serde_json::Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|e| panic!("{e}: {}", self.text()))
    }
}

/// One HTTP/1.1 request with `Connection: close`; `host` is the Host header.
pub(super) fn request(
    port: u16,
    method: &str,
    path: &str,
    host: &str,
    extra: &[(&str, &str)],
    body: &[u8],
) -> Answer {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    let mut head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\nContent-Length: {}\r\n",
        body.len()
    );
    for (k, v) in extra {
        head.push_str(&format!("{k}: {v}\r\n"));
    }
    head.push_str("\r\n");
    s.write_all(head.as_bytes()).unwrap();
    // A refused body may be cut off by the server: a reset is then no failure.
    let _ = s.write_all(body);
    let mut raw = Vec::new();
    let _ = s.read_to_end(&mut raw);
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("no header end");
    let head = String::from_utf8_lossy(&raw[..split]).into_owned();
    let mut lines = head.lines();
    let status = lines
        .next()
        .unwrap()
        .split(' ')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
        .collect();
    let mut body = raw[split + 4..].to_vec();
    if headers
        .iter()
        .any(|(k, v)| k == "transfer-encoding" && v.contains("chunked"))
    {
        body = dechunk(&body);
    }
    Answer {
        status,
        headers,
        body,
    }
}

fn dechunk(mut b: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let eol = b.windows(2).position(|w| w == b"\r\n").unwrap();
        let n = usize::from_str_radix(std::str::from_utf8(&b[..eol]).unwrap().trim(), 16).unwrap();
        if n == 0 {
            return out;
        }
        out.extend_from_slice(&b[eol + 2..eol + 2 + n]);
        b = &b[eol + 4 + n..];
    }
}

fn get(port: u16, path: &str) -> Answer {
    request(port, "GET", path, &format!("127.0.0.1:{port}"), &[], b"")
}

pub(super) fn post(port: u16, path: &str, body: &str) -> Answer {
    let origin = format!("http://127.0.0.1:{port}");
    request(
        port,
        "POST",
        path,
        &format!("127.0.0.1:{port}"),
        &[("Content-Type", "application/json"), ("Origin", &origin)],
        body.as_bytes(),
    )
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// What `run --json` prints for these `--set`s of a scene.
fn run_json(scene: &str, sets: &[String]) -> serde_json::Value {
    let mut args = vec!["run".to_string(), scene.to_string(), "--json".to_string()];
    for s in sets {
        args.push("--set".into());
        args.push(s.clone());
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    serde_json::from_str(&stdout(&squatjump(&args))).unwrap()
}

/// The `run --json` part of a `/api/run` answer: without the keys the API adds.
fn run_part(mut v: serde_json::Value) -> serde_json::Value {
    let m = v.as_object_mut().unwrap();
    for k in [
        "record",
        "figure",
        "summary_rows",
        "title",
        "measured_label",
        "measured_grf",
        "scene",
        "overrides",
        "until",
    ] {
        assert!(m.remove(k).is_some(), "no `{k}` in the answer");
    }
    v
}

#[test]
fn the_page_and_its_assets_are_served_and_refer_to_nothing_outside() {
    let s = Served::start(root(), &[]);
    for (path, kind) in [
        ("/", "text/html"),
        ("/page.js", "text/javascript"),
        ("/page.css", "text/css"),
    ] {
        let a = get(s.port, path);
        assert_eq!(a.status, 200, "{path}");
        assert!(
            a.header("content-type").unwrap().starts_with(kind),
            "{path}"
        );
        assert!(a
            .header("content-security-policy")
            .unwrap()
            .contains("default-src 'self'"));
        let text = a.text();
        for external in ["http://", "https://", "//cdn", "@import"] {
            assert!(!text.contains(external), "{path} refers to {external}");
        }
    }
    let index = get(s.port, "/").text();
    assert!(index.contains("src=\"/page.js\"") && index.contains("href=\"/page.css\""));
    let scenes = get(s.port, "/api/scenes").json();
    assert_eq!(scenes["default"], "sj_bw");
    let names: Vec<&str> = scenes["scenes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "sj_bw",
            "sj_bw_model_a",
            "sj_25kg",
            "sj_50kg",
            "athlete/sj_bw",
            "athlete/sj_25kg",
            "athlete/sj_50kg"
        ]
    );
}

#[test]
fn bad_requests_get_their_status_and_the_cli_s_words_and_the_server_stays_up() {
    let s = Served::start(root(), &[]);
    let p = s.port;
    assert_eq!(get(p, "/nothing").status, 404);
    assert_eq!(get(p, "/api/run").status, 405);
    // Malformed JSON, an unknown field.
    let a = post(p, "/api/run", "{\"set\": [");
    assert_eq!(a.status, 400);
    assert!(
        a.text()
            .starts_with("error: the request body is not a run request"),
        "{}",
        a.text()
    );
    assert_eq!(post(p, "/api/run", r#"{"sets": []}"#).status, 400);
    // An impossible override: the CLI's own message.
    let set = "activation.timing.knee.ramp_s=-0.1";
    let a = post(p, "/api/run", &format!(r#"{{"set": ["{set}"]}}"#));
    assert_eq!(a.status, 400);
    let cli = squatjump(&["run", "sj_bw", "--set", set]);
    assert_eq!(cli.status.code(), Some(2));
    assert_eq!(a.text(), String::from_utf8_lossy(&cli.stderr));
    // An unknown scene or contact.
    assert_eq!(post(p, "/api/run", r#"{"scene": "sj_75kg"}"#).status, 400);
    let a = post(p, "/api/run", r#"{"contact": "glue"}"#);
    assert_eq!(a.status, 400);
    assert!(a.text().contains("--contact glue"), "{}", a.text());
    // Too many steps for one request.
    let a = post(p, "/api/run", r#"{"set": ["integration.end_s=30.0"]}"#);
    assert_eq!(a.status, 400);
    assert!(a.text().contains("steps"), "{}", a.text());
    // An oversized body.
    let big = format!(r#"{{"set": ["{}"]}}"#, "x".repeat(100_000));
    assert_eq!(post(p, "/api/run", &big).status, 413);
    // Overrides that name a file: nothing is read, nothing quoted.
    for set in [
        r#"measured_grf=Some(\"/etc/passwd\")"#,
        r#"subject=File(\"/etc/passwd\")"#,
    ] {
        let a = post(p, "/api/run", &format!(r#"{{"set": ["{set}"]}}"#));
        assert_eq!(a.status, 400, "{set}");
        assert!(!a.text().contains("root:"), "{}", a.text());
    }
    // A foreign Host (DNS rebinding) and a foreign Origin.
    assert_eq!(
        request(p, "GET", "/", &format!("attacker.example:{p}"), &[], b"").status,
        403
    );
    let host = format!("127.0.0.1:{p}");
    let a = request(
        p,
        "POST",
        "/api/run",
        &host,
        &[("Origin", "http://attacker.example")],
        b"{}",
    );
    assert_eq!(a.status, 403);
    // Still serving.
    assert_eq!(get(p, "/").status, 200);
    assert_eq!(post(p, "/api/run", "{}").status, 200);
}

#[test]
fn fifty_concurrent_runs_are_all_answered_as_run_json_answers_them() {
    let s = Served::start(root(), &[]);
    let sets: Vec<Vec<String>> = (0..5)
        .map(|k| {
            vec![format!(
                "activation.timing.ankle.onset_s={}",
                0.02 + 0.01 * k as f64
            )]
        })
        .collect();
    let port = s.port;
    let answers: Vec<(usize, Answer)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..50)
            .map(|i| {
                let set = &sets[i % sets.len()];
                scope.spawn(move || {
                    let body = serde_json::json!({ "set": set }).to_string();
                    (i % 5, post(port, "/api/run", &body))
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(answers.len(), 50);
    let expected: Vec<serde_json::Value> = sets.iter().map(|s| run_json("sj_bw", s)).collect();
    for (k, a) in answers {
        assert_eq!(a.status, 200, "{}", a.text());
        let v = a.json();
        let rows = v["record"]["rows"].as_array().unwrap().len();
        assert_eq!(rows as u64, v["steps"].as_u64().unwrap());
        assert_eq!(run_part(v), expected[k], "set {:?}", sets[k]);
    }
}

#[test]
fn the_downloads_are_the_run_s_scene_csv_and_json() {
    let s = Served::start(root(), &[]);
    let body = r#"{"scene": "sj_25kg", "load": 30, "contact": "compliant-plate", "set": ["activation.timing.hip.ramp_s=0.2"]}"#;
    let ron = post(s.port, "/api/scene", body);
    assert_eq!(ron.status, 200);
    assert!(ron
        .header("content-disposition")
        .unwrap()
        .contains("sj_25kg.ron"));
    let dir = scratch("serve_downloads");
    let file = dir.join("downloaded.ron");
    std::fs::write(&file, &ron.body).unwrap();
    let from_file = run_json(file.to_str().unwrap(), &[]);
    let mut cli = vec![
        "--load".to_string(),
        "30".into(),
        "--contact".into(),
        "compliant-plate".into(),
        "--set".into(),
        "activation.timing.hip.ramp_s=0.2".into(),
    ];
    cli.insert(0, "sj_25kg".into());
    cli.insert(0, "run".into());
    cli.push("--json".into());
    let args: Vec<&str> = cli.iter().map(String::as_str).collect();
    let expected: serde_json::Value = serde_json::from_str(&stdout(&squatjump(&args))).unwrap();
    assert_eq!(
        from_file, expected,
        "the downloaded scene runs as the CLI's overrides do"
    );
    let json = post(s.port, "/api/json", body);
    assert_eq!(json.json(), expected);
    let csv = post(s.port, "/api/csv", body).text();
    assert!(csv.starts_with("t,hip_angle,"));
    assert_eq!(
        csv.lines().count() as u64,
        expected["steps"].as_u64().unwrap() + 1
    );
}

#[test]
fn the_shipped_scenes_are_served_from_any_folder_and_a_scene_path_is_served_too() {
    let dir = scratch("serve_elsewhere");
    // The calibrated athlete, embedded: `run` finds it by name from a folder without scenes.
    let o = Command::new(env!("CARGO_BIN_EXE_squatjump"))
        .args(["run", "athlete/sj_bw", "--json"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let expected: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        expected,
        run_json("scenes/athlete/sj_bw.ron", &[]),
        "the embedded copy is the file"
    );
    for f in ["sj_bw.ron", "subject_athlete.ron"] {
        std::fs::copy(root().join("scenes").join(f), dir.join(f)).unwrap();
    }
    let s = Served::start(&dir, &["sj_bw.ron"]);
    let scenes = get(s.port, "/api/scenes").json();
    assert_eq!(scenes["default"], "sj_bw.ron");
    assert_eq!(scenes["scenes"][0]["name"], "sj_bw.ron");
    let a = post(s.port, "/api/run", r#"{"scene": "athlete/sj_bw"}"#);
    assert_eq!(run_part(a.json()), expected);
    let a = post(s.port, "/api/run", "{}");
    assert_eq!(a.json()["scene"], "sj_bw.ron");
    assert_eq!(run_part(a.json()), run_json("sj_bw", &[]));
}

#[test]
fn ctrl_c_stops_the_server_cleanly() {
    let s = Served::start(root(), &[]);
    assert_eq!(get(s.port, "/").status, 200);
    let (status, stderr) = s.interrupt();
    assert!(status.success(), "{status:?}: {stderr}");
    assert_eq!(stderr, "squatjump serve: stopped\n");
}

#[test]
fn a_port_in_use_is_an_error_naming_it() {
    let s = Served::start(root(), &[]);
    let port = s.port.to_string();
    let o = squatjump(&["serve", "--port", &port]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains(&format!("--port: cannot listen on 127.0.0.1:{port}")),
        "{e}"
    );
}

/// Polls `GET /api/job` until the search is no longer running (60 s at most).
fn finished_job(port: u16) -> serde_json::Value {
    let start = Instant::now();
    loop {
        let j = get(port, "/api/job").json();
        if j["state"] != "running" {
            return j;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the search did not end: {j}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn a_search_started_from_the_page_is_the_cli_s_and_can_be_cancelled() {
    let s = Served::start(root(), &[]);
    let p = s.port;
    assert_eq!(get(p, "/api/job").json()["state"], "none");
    let a = post(p, "/api/match", r#"{"budget": 48}"#);
    assert_eq!(a.status, 202, "{}", a.text());
    let done = finished_job(p);
    assert_eq!(done["state"], "done", "{done}");
    let cli: serde_json::Value = serde_json::from_str(&stdout(&squatjump(&[
        "match",
        "sj_bw",
        "--budget",
        "48",
        "--seed",
        "1",
        "--threads",
        "1",
        "--no-intervals",
        "--json",
    ])))
    .unwrap();
    assert_eq!(
        done["best_score"], cli["best_score"],
        "the page's match is the CLI's"
    );
    assert_eq!(done["evaluations"], 48);
    // Its best timings, run, are the CLI's best run.
    let sets: Vec<String> = done["values"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    assert_eq!(sets.len(), 6, "{sets:?}");
    let run = post(
        p,
        "/api/run",
        &serde_json::json!({ "set": sets }).to_string(),
    )
    .json();
    assert_eq!(run["jump_height_m"], cli["best_run"]["jump_height_m"]);
    // One search at a time; a cancel stops it with its best so far.
    assert_eq!(post(p, "/api/optimize", r#"{"budget": 20000}"#).status, 202);
    assert_eq!(post(p, "/api/match", r#"{"budget": 10}"#).status, 409);
    // Cancelled once it has a best point (a cancel before its first batch leaves none: the
    // state is then `cancelled` with no values).
    let start = Instant::now();
    while get(p, "/api/job").json()["evaluations"].as_u64() == Some(0) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the search never evaluated"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let c = request(
        p,
        "POST",
        "/api/job/cancel",
        &format!("127.0.0.1:{p}"),
        &[],
        b"",
    );
    assert_eq!(c.json()["cancelled"], true);
    let cancelled = finished_job(p);
    assert_eq!(cancelled["state"], "cancelled", "{cancelled}");
    assert!(cancelled["evaluations"].as_u64().unwrap() < 20_000);
    assert!(cancelled["values"]
        .as_object()
        .is_some_and(|v| v.len() == 6));
    // Bad budgets.
    assert_eq!(post(p, "/api/match", r#"{"budget": 0}"#).status, 400);
    assert_eq!(post(p, "/api/run", r#"{"budget": 10}"#).status, 400);
}
