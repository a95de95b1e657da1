//! Reports through the `squatjump` binary: plot files (valid SVG and PNG of the stated size,
//! not blank), the OpenSim storage file against the CSV, atomic report directories, and
//! report.html in real headless Chromium (no console errors, summary table, the animation
//! advances, no horizontal scrollbar at 390 px).

use crate::common;

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use common::{scene_path, scratch, squatjump};

/// The report of one SJbw run, written once for every test of this file.
struct Fixture {
    dir: PathBuf,
    report: PathBuf,
    sto: PathBuf,
    csv: PathBuf,
    summary: serde_json::Value,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let dir = scratch("report-sj-bw");
        let report = dir.join("report");
        let (sto, csv) = (dir.join("run.sto"), dir.join("run.csv"));
        let bw = scene_path("sj_bw.ron");
        let o = squatjump(&[
            "run",
            bw.to_str().unwrap(),
            "--json",
            "--report",
            report.to_str().unwrap(),
            "--sto",
            sto.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let summary = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
        Fixture {
            dir,
            report,
            sto,
            csv,
            summary,
        }
    })
}

/// A decoded PNG as RGBA rows.
struct Image {
    width: u32,
    height: u32,
    rgba: Vec<[u8; 4]>,
}

fn decode_png(path: &Path) -> Image {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut decoder = png::Decoder::new(file);
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder
        .read_info()
        .unwrap_or_else(|e| panic!("{}: not a PNG: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG frame");
    let channels = info.color_type.samples();
    assert_eq!(info.bit_depth, png::BitDepth::Eight, "{}", path.display());
    let rgba = buf[..info.buffer_size()]
        .chunks(info.line_size)
        .flat_map(|line| {
            line[..info.width as usize * channels]
                .chunks(channels)
                .map(|p| match channels {
                    1 => [p[0], p[0], p[0], 255],
                    2 => [p[0], p[0], p[0], p[1]],
                    3 => [p[0], p[1], p[2], 255],
                    _ => [p[0], p[1], p[2], p[3]],
                })
        })
        .collect();
    Image {
        width: info.width,
        height: info.height,
        rgba,
    }
}

/// Points of an SVG polyline.
fn polyline_points(n: &roxmltree::Node) -> usize {
    n.attribute("points")
        .map_or(0, |p| p.split_whitespace().count())
}

#[test]
fn each_plot_is_a_valid_svg_and_png_of_its_stated_size_with_data() {
    let f = fixture();
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(f.report.join("plots.json")).unwrap()).unwrap();
    let names: Vec<&str> = manifest
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["name"].as_str().unwrap())
        .collect();
    for expected in [
        "grf",
        "angles",
        "angular_velocities",
        "activations",
        "torques",
        "joint_powers",
        "global_power",
        "com",
    ] {
        assert!(names.contains(&expected), "no {expected} plot in {names:?}");
    }
    let steps = f.summary["steps"].as_u64().unwrap() as usize;
    for e in manifest.as_array().unwrap() {
        let name = e["name"].as_str().unwrap();
        let (w, h) = (e["width"].as_u64().unwrap(), e["height"].as_u64().unwrap());
        let series: usize = e["series"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p.as_array().unwrap().len())
            .sum();
        assert!(series > 0, "{name}: no series");
        // SVG: parses, has the stated size and one long polyline per series.
        let text = std::fs::read_to_string(f.report.join(format!("{name}.svg"))).unwrap();
        let doc = roxmltree::Document::parse(&text)
            .unwrap_or_else(|err| panic!("{name}.svg does not parse: {err}"));
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        assert_eq!(root.attribute("width"), Some(w.to_string().as_str()));
        assert_eq!(root.attribute("height"), Some(h.to_string().as_str()));
        let long = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline") && polyline_points(n) >= 100.min(steps / 2))
            .count();
        assert!(
            long >= series,
            "{name}.svg: {long} data polylines for {series} series"
        );
        // PNG: the stated size, and the plot area is not one colour.
        let img = decode_png(&f.report.join(format!("{name}.png")));
        assert_eq!((img.width as u64, img.height as u64), (w, h), "{name}.png");
        let mut colours = HashSet::new();
        for y in img.height / 8..img.height * 9 / 10 {
            for x in img.width / 6..img.width * 19 / 20 {
                colours.insert(img.rgba[(y * img.width + x) as usize]);
            }
        }
        assert!(
            colours.len() > 2,
            "{name}.png: {} colours in the plot area",
            colours.len()
        );
        // The title is drawn (with the bundled font: no system fonts are looked up).
        let title_ink = (0..img.width * 30)
            .filter(|&i| img.rgba[i as usize][..3] != [255, 255, 255])
            .count();
        assert!(
            title_ink > 100,
            "{name}.png: {title_ink} pixels of title text"
        );
        let (r, g, b) = squatjump::output::plots::PALETTE[0];
        let data_pixels = img.rgba.iter().filter(|p| p[..3] == [r, g, b]).count();
        assert!(
            data_pixels > 100,
            "{name}.png: {data_pixels} pixels of the first series"
        );
    }
}

#[test]
fn sto_header_rows_and_values_equal_the_csv() {
    let f = fixture();
    let sto = std::fs::read_to_string(&f.sto).unwrap();
    let mut lines = sto.lines();
    assert_eq!(lines.next(), Some("SJbw"));
    assert_eq!(lines.next(), Some("version=1"));
    let n_rows: usize = lines
        .next()
        .and_then(|l| l.strip_prefix("nRows="))
        .expect("nRows=")
        .parse()
        .unwrap();
    let n_cols: usize = lines
        .next()
        .and_then(|l| l.strip_prefix("nColumns="))
        .expect("nColumns=")
        .parse()
        .unwrap();
    assert_eq!(lines.next(), Some("inDegrees=no"));
    assert_eq!(lines.next(), Some("endheader"));
    let labels: Vec<&str> = lines.next().unwrap().split('\t').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split('\t').collect()).collect();

    let mut csv = csv::Reader::from_path(&f.csv).unwrap();
    let header: Vec<String> = csv.headers().unwrap().iter().map(String::from).collect();
    let records: Vec<csv::StringRecord> = csv.records().map(|r| r.unwrap()).collect();
    assert_eq!(labels[0], "time");
    assert_eq!(header[0], "t");
    assert_eq!(&labels[1..], &header[1..]);
    assert_eq!(n_cols, labels.len());
    assert_eq!(n_rows, rows.len());
    assert_eq!(n_rows, records.len());
    assert_eq!(n_rows, f.summary["steps"].as_u64().unwrap() as usize);
    let mut nan = 0;
    for (i, (s, c)) in rows.iter().zip(&records).enumerate() {
        assert_eq!(s.len(), n_cols, "row {i}");
        for (j, (a, b)) in s.iter().zip(c.iter()).enumerate() {
            if b.is_empty() {
                assert_eq!(*a, "NaN", "row {i} column {}", labels[j]);
                nan += 1;
            } else {
                let (x, y): (f64, f64) = (a.parse().unwrap(), b.parse().unwrap());
                assert_eq!(x, y, "row {i} column {}", labels[j]);
            }
        }
    }
    // SJbw has no barbell: its column is NaN in every row.
    assert!(nan >= n_rows, "{nan} NaN cells");
    // And the same report's CSV is the same record.
    assert_eq!(
        std::fs::read(&f.csv).unwrap(),
        std::fs::read(f.report.join("record.csv")).unwrap()
    );
}

#[test]
fn the_report_directory_holds_the_summary_and_a_self_contained_page() {
    let f = fixture();
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(f.report.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary, f.summary, "summary.json is the --json object");
    let html = std::fs::read_to_string(f.report.join("report.html")).unwrap();
    for external in ["http://", "https://", "<script src", "<link", "@import"] {
        let hits: Vec<&str> = html
            .match_indices(external)
            .map(|(i, _)| &html[i..(i + 60).min(html.len())])
            .filter(|s| !s.starts_with("http://www.w3.org/"))
            .collect();
        assert!(hits.is_empty(), "external reference {external}: {hits:?}");
    }
    assert!(html.matches("<svg").count() >= 8, "inline SVG plots");
    // Nothing but the report itself next to it: the temporary directory was renamed.
    let entries: Vec<String> = std::fs::read_dir(&f.dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        entries.iter().all(|e| !e.starts_with('.')),
        "left over: {entries:?}"
    );
}

#[test]
fn failed_runs_leave_no_report_directory() {
    let dir = scratch("report-failed");
    let report = dir.join("report");
    let bw = scene_path("sj_bw.ron");
    for args in [
        vec!["run", "no-such-scene.ron"],
        vec!["run", bw.to_str().unwrap(), "--set", "integration.dt_s=-1"],
        vec![
            "compare",
            bw.to_str().unwrap(),
            "--contact",
            "no-such-setting",
        ],
        vec!["optimize", bw.to_str().unwrap(), "--budget", "0"],
    ] {
        let mut a = args.clone();
        a.extend(["--report", report.to_str().unwrap()]);
        let o = squatjump(&a);
        assert!(!o.status.success(), "{a:?} succeeded");
        assert!(!report.exists(), "{a:?} left a report");
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert!(left.is_empty(), "{a:?} left {left:?}");
    }
    // A report in the way of a later failed run stays whole.
    let o = squatjump(&[
        "run",
        bw.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let before = std::fs::read(report.join("report.html")).unwrap();
    let o = squatjump(&[
        "run",
        bw.to_str().unwrap(),
        "--set",
        "integration.dt_s=-1",
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert_eq!(std::fs::read(report.join("report.html")).unwrap(), before);
}

/// Long polylines in an SVG file.
fn data_polylines(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline") && polyline_points(n) >= 20)
        .count()
}

#[test]
fn compare_overlays_the_settings_and_searches_plot_their_convergence() {
    let dir = scratch("report-compare-search");
    let bw = scene_path("sj_bw.ron");
    let cmp = dir.join("compare");
    let o = squatjump(&[
        "compare",
        bw.to_str().unwrap(),
        "--contact",
        "rigid,soft",
        "--report",
        cmp.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(cmp.join("record-rigid.csv").exists() && cmp.join("record-soft.csv").exists());
    assert!(
        data_polylines(&cmp.join("grf.svg")) >= 2,
        "two settings on grf.svg"
    );
    assert!(
        data_polylines(&cmp.join("angles.svg")) >= 6,
        "two settings x three joints"
    );
    let html = std::fs::read_to_string(cmp.join("report.html")).unwrap();
    assert!(html.contains("<th>rigid</th>") && html.contains("<th>soft</th>"));
    for (cmd, budget) in [("optimize", "48"), ("match", "48")] {
        let out = dir.join(cmd);
        let o = squatjump(&[
            cmd,
            bw.to_str().unwrap(),
            "--budget",
            budget,
            "--population",
            "8",
            "--threads",
            "2",
            "--no-intervals",
            "--report",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        assert!(summary["best_score"].is_number(), "{cmd}: {summary}");
        let svg = std::fs::read_to_string(out.join("convergence.svg")).unwrap();
        roxmltree::Document::parse(&svg).unwrap();
        assert_eq!(decode_png(&out.join("convergence.png")).width, 800);
        assert!(out.join("grf.png").exists() && out.join("report.html").exists());
    }
}

// ---- headless Chromium ----

/// Chromium, or `None` outside CI (in CI, where `CI` is set, a missing Chromium fails).
pub(super) fn chromium() -> Option<PathBuf> {
    let found = std::env::var_os("CHROMIUM")
        .map(PathBuf::from)
        .into_iter()
        .chain(["/usr/bin/chromium", "/usr/bin/chromium-browser"].map(PathBuf::from))
        .find(|p| p.exists());
    if found.is_none() {
        assert!(
            std::env::var_os("CI").is_none(),
            "Chromium not found (/usr/bin/chromium): .ci/run installs the Debian package `chromium`"
        );
        eprintln!("SKIPPED: no Chromium here (apt-get install chromium); CI fails instead");
    }
    found
}

/// The flags every headless Chromium of the tests runs with: no sandbox (CI runs as root), no
/// GPU, and nothing fetched from the network on its own.
pub(super) const HEADLESS_FLAGS: [&str; 7] = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
];

/// Runs headless Chromium with a fresh profile; returns (stdout, stderr). Killed after 90 s.
fn run_chromium(chrome: &Path, profile: &Path, args: &[String]) -> (String, String) {
    let _ = std::fs::remove_dir_all(profile);
    let mut child = Command::new(chrome)
        .args(HEADLESS_FLAGS)
        .args(["--enable-logging=stderr", "--v=0"])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start chromium");
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if start.elapsed() > Duration::from_secs(90) {
            let _ = child.kill();
            panic!("chromium {args:?} did not finish in 90 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let o = child.wait_with_output().unwrap();
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn file_url(p: &Path, query: &str) -> String {
    format!("file://{}?{query}", p.canonicalize().unwrap().display())
}

/// JavaScript errors Chromium logged to stderr.
fn console_errors(stderr: &str) -> Vec<&str> {
    stderr
        .lines()
        .filter(|l| l.contains("CONSOLE") || l.contains("Uncaught"))
        .filter(|l| l.contains("Uncaught") || l.contains("Error"))
        .collect()
}

fn screenshot(chrome: &Path, work: &Path, name: &str, url: &str, budget_ms: u32) -> Image {
    let png = work.join(format!("{name}.png"));
    let (_, err) = run_chromium(
        chrome,
        &work.join(format!("profile-{name}")),
        &[
            "--window-size=390,800".into(),
            format!("--virtual-time-budget={budget_ms}"),
            format!("--screenshot={}", png.display()),
            url.to_string(),
        ],
    );
    assert!(
        console_errors(&err).is_empty(),
        "{name}: {:?}",
        console_errors(&err)
    );
    let img = decode_png(&png);
    assert_eq!((img.width, img.height), (390, 800), "{name}");
    img
}

fn differing_pixels(a: &Image, b: &Image) -> usize {
    a.rgba.iter().zip(&b.rgba).filter(|(p, q)| p != q).count()
}

#[test]
fn the_report_works_in_headless_chromium() {
    let Some(chrome) = chromium() else {
        return;
    };
    let f = fixture();
    let work = scratch("report-chromium");
    let page = f.report.join("report.html");
    // The page's own self-test, in a phone-width and a desktop-width frame: each posts its
    // JSON (errors caught from the first script on, page and viewport widths, the summary
    // row, canvas hashes at two slider positions and while playing) to this harness.
    let harness = work.join("harness.html");
    let selftest = file_url(&page, "selftest=1");
    std::fs::write(
        &harness,
        format!(
            "<!DOCTYPE html><html><body style=\"margin:0\">\
             <iframe id=\"phone\" src=\"{selftest}\" style=\"width:390px;height:800px;border:0\"></iframe>\
             <iframe id=\"desktop\" src=\"{selftest}\" style=\"width:1280px;height:900px;border:0\"></iframe>\
             <pre id=\"results\"></pre><script>\
             var got={{}};window.addEventListener('message',function(e){{\
             var k=e.source===document.getElementById('phone').contentWindow?'phone':'desktop';\
             got[k]=JSON.parse(e.data);\
             document.getElementById('results').textContent=JSON.stringify(got);}});\
             </script></body></html>"
        ),
    )
    .unwrap();
    let (dom, err) = run_chromium(
        &chrome,
        &work.join("profile-harness"),
        &[
            "--window-size=1400,1800".into(),
            "--virtual-time-budget=10000".into(),
            "--dump-dom".into(),
            file_url(&harness, "x=1"),
        ],
    );
    assert!(
        console_errors(&err).is_empty(),
        "{:?}",
        console_errors(&err)
    );
    let start = dom.find("<pre id=\"results\">").expect("results element") + 18;
    let end = start + dom[start..].find("</pre>").unwrap();
    let text = dom[start..end]
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    let results: serde_json::Value =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text:?}"));
    let scene = common::scene("sj_bw.ron", &[]);
    let h = f.summary["jump_height_m"].as_f64().unwrap();
    for (view, width) in [("phone", 390), ("desktop", 1280)] {
        let r = &results[view];
        assert!(r.is_object(), "{view}: no self-test result in {text}");
        assert_eq!(r["errors"], serde_json::json!([]), "{view}: console errors");
        assert_eq!(r["inner_width"], width, "{view}: viewport");
        let (sw, cw) = (
            r["scroll_width"].as_u64().unwrap(),
            r["client_width"].as_u64().unwrap(),
        );
        assert!(sw <= cw, "{view}: page {sw} px wide in a {cw} px viewport");
        assert_eq!(r["table_visible"], true, "{view}");
        let row = r["jump_height_row"].as_array().expect("jump height row");
        assert!(row[0].as_str().unwrap().starts_with("jump height"));
        assert_eq!(row[1].as_str().unwrap(), format!("{h:.3}"));
        assert_eq!(
            row[2].as_str().unwrap(),
            format!("{:.3}", scene.targets.jump_height_m.unwrap())
        );
        assert!(r["frames"].as_u64().unwrap() > 100, "{view}: frames");
        assert_ne!(r["hash_first"], r["hash_middle"], "{view}: slider");
        let frames = r["play_frames"].as_array().unwrap();
        assert!(
            frames[1].as_u64().unwrap() > frames[0].as_u64().unwrap(),
            "{view}: playing did not advance: {frames:?}"
        );
        assert_ne!(r["play_hashes"][0], r["play_hashes"][1], "{view}: play");
    }
    // Real screenshots at 390 px: two slider positions, and two moments while playing.
    let frames = results["phone"]["frames"].as_u64().unwrap();
    let a = screenshot(
        &chrome,
        &work,
        "frame-first",
        &file_url(&page, "frame=0"),
        1000,
    );
    let b = screenshot(
        &chrome,
        &work,
        "frame-later",
        &file_url(&page, &format!("frame={}", frames * 2 / 3)),
        1000,
    );
    let n = (a.width * a.height) as usize;
    let d = differing_pixels(&a, &b);
    assert!(d > n / 200, "slider positions: {d} of {n} pixels differ");
    let p1 = screenshot(
        &chrome,
        &work,
        "play-early",
        &file_url(&page, "play=1"),
        300,
    );
    let p2 = screenshot(
        &chrome,
        &work,
        "play-late",
        &file_url(&page, "play=1"),
        1500,
    );
    let d = differing_pixels(&p1, &p2);
    assert!(d > n / 200, "while playing: {d} of {n} pixels differ");
}

#[test]
fn loads_report_plots_the_load_height_regression() {
    let dir = common::scratch("report_loads");
    let out = dir.join("loads");
    let bw = common::scene_path("sj_bw.ron");
    let o = squatjump(&[
        "loads",
        bw.to_str().unwrap(),
        "--loads",
        "0,20,40",
        "--budget",
        "16",
        "--population",
        "8",
        "--threads",
        "2",
        "--report",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["points"].as_array().unwrap().len(), 3);
    // The three load-height points (circles) on a chart that parses.
    let svg = std::fs::read_to_string(out.join("load_height.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let circles = doc
        .descendants()
        .filter(|n| n.has_tag_name("circle"))
        .count();
    assert!(circles >= 3, "{circles} circles");
    assert_eq!(decode_png(&out.join("load_height.png")).width, 800);
    assert!(out.join("report.html").exists() && out.join("grf.svg").exists());
}
