//! The report directory: plots (SVG and PNG), the summary JSON, the CSV record(s) and
//! `report.html`, one self-contained page (inline SVG, CSS and script; no network) with the
//! summary table, the plots and an animated stick figure. The directory is built beside
//! its destination and renamed into place, so that a failed run leaves no half-written
//! report.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::analysis;
use crate::error::{Error, Result};
use crate::output::charts::{self, PlotRun};
use crate::output::figure::{self, Figure};
use crate::output::plots::{self, Chart};
use crate::output::{record_csv, summary_rows};
use crate::rollout::RolloutResult;
use crate::scene::{GrfCurve, Scene};

/// The page's style sheet.
const CSS: &str = include_str!("report.css");
/// The page's script: the stick-figure animation and its self-test (`?selftest=1`).
const JS: &str = include_str!("report.js");

/// One run in a report.
#[derive(Debug, Clone, Copy)]
pub struct ReportRun<'a> {
    /// Label (legend and table column): "simulated", or the contact setting's name.
    pub label: &'a str,
    /// The scene it ran (its targets give the measured column).
    pub scene: &'a Scene,
    /// The rollout; record its poses ([`crate::rollout::simulate_with_poses`]) to get the
    /// stick figure.
    pub result: &'a RolloutResult,
}

/// What a report shows.
#[derive(Debug, Clone)]
pub struct Report<'a> {
    /// Page title, e.g. "SJbw — run".
    pub title: String,
    /// Lines of text under the title (method, seed, best timings...).
    pub notes: Vec<String>,
    /// The runs: one, or several overlaid (`compare`).
    pub runs: Vec<ReportRun<'a>>,
    /// The scene's measured GRF curve, if any (times relative to toe-off, s; N).
    pub measured_grf: Option<&'a GrfCurve>,
    /// The command's JSON object (what `--json` prints), written as `summary.json`.
    pub summary_json: serde_json::Value,
    /// A search's convergence, plotted as `convergence`.
    pub history: Option<Convergence<'a>>,
    /// More charts, drawn after the others (e.g. a load-height regression).
    pub extra_charts: Vec<Chart>,
    /// Heading of the summary table's measured column (`None`: "measured"; see
    /// [`crate::output::Condition::measured_label`] for values from another load).
    pub measured_heading: Option<String>,
}

/// A search's progress.
#[derive(Debug, Clone)]
pub struct Convergence<'a> {
    /// (evaluations so far, best score) after every improvement.
    pub history: &'a [(usize, f64)],
    /// Evaluations in all.
    pub evaluations: usize,
    /// What the score is (its unit), for the axis label.
    pub score: String,
}

/// One plot in `plots.json`: its files and size.
#[derive(Debug, Clone, Serialize)]
pub struct PlotEntry {
    /// File stem (`NAME.svg`, `NAME.png`).
    pub name: String,
    /// Chart title.
    pub title: String,
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// Legend labels of the series, per panel.
    pub series: Vec<Vec<String>>,
}

/// Builds a directory atomically: `fill` writes into a fresh temporary sibling of `dir`,
/// which then replaces `dir` (a previous report there is removed only after the new one is
/// complete). On any error the temporary directory is removed and `dir` is left as it was.
pub fn write_dir_atomic(dir: &Path, fill: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Error::Io { path, source }
    };
    let name = dir
        .file_name()
        .ok_or_else(|| Error::BadPath {
            path: dir.to_path_buf(),
            message: "not a directory name".into(),
        })?
        .to_string_lossy()
        .into_owned();
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if dir.exists() && !dir.is_dir() {
        return Err(Error::BadPath {
            path: dir.to_path_buf(),
            message: "exists and is not a directory".into(),
        });
    }
    std::fs::create_dir_all(&parent).map_err(io(&parent))?;
    let pid = std::process::id();
    let tmp = parent.join(format!(".{name}.tmp-{pid}"));
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(io(&tmp))?;
    }
    std::fs::create_dir(&tmp).map_err(io(&tmp))?;
    let built = fill(&tmp).and_then(|()| {
        if dir.exists() {
            let old = parent.join(format!(".{name}.old-{pid}"));
            std::fs::rename(dir, &old).map_err(io(dir))?;
            if let Err(e) = std::fs::rename(&tmp, dir) {
                let _ = std::fs::rename(&old, dir);
                return Err(io(dir)(e));
            }
            std::fs::remove_dir_all(&old).map_err(io(&old))
        } else {
            std::fs::rename(&tmp, dir).map_err(io(dir))
        }
    });
    if built.is_err() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    built
}

/// A file name made of a label: letters, digits, `-` and `_` kept, the rest `_`.
fn file_label(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// HTML-escapes text.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// JSON for a `<script type="application/json">` element (no `</` inside).
fn script_json(v: &impl Serialize) -> Result<String> {
    let s = serde_json::to_string(v).map_err(|e| Error::internal(format!("JSON: {e}")))?;
    Ok(s.replace("</", "<\\/"))
}

/// Every chart of a report, in page order.
pub fn report_charts(report: &Report) -> Vec<Chart> {
    let runs: Vec<PlotRun> = report
        .runs
        .iter()
        .map(|r| PlotRun {
            label: r.label,
            result: r.result,
        })
        .collect();
    let mut out = match report.runs.first() {
        Some(first) => charts::run_charts(first.scene, &runs, report.measured_grf),
        None => Vec::new(),
    };
    if let Some(c) = &report.history {
        out.push(charts::convergence_chart(
            c.history,
            c.evaluations,
            &c.score,
        ));
    }
    out.extend(report.extra_charts.iter().cloned());
    out
}

/// Writes the report directory `dir` (atomically, see [`write_dir_atomic`]) and says where
/// on standard error (so that a `--json` standard output stays pure JSON).
pub fn write_report(dir: &Path, report: &Report) -> Result<()> {
    write_dir_atomic(dir, |tmp| fill_report(tmp, report))?;
    eprintln!("report written to {}", dir.join("report.html").display());
    Ok(())
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<()> {
    let path = dir.join(name);
    std::fs::write(&path, bytes).map_err(|source| Error::Io { path, source })
}

fn fill_report(dir: &Path, report: &Report) -> Result<()> {
    let json = serde_json::to_string_pretty(&report.summary_json)
        .map_err(|e| Error::internal(format!("JSON: {e}")))?;
    write(dir, "summary.json", json.as_bytes())?;
    let mut csv_files = Vec::new();
    for r in &report.runs {
        let name = if report.runs.len() == 1 {
            "record.csv".to_string()
        } else {
            format!("record-{}.csv", file_label(r.label))
        };
        write(dir, &name, &record_csv(&r.result.record)?)?;
        csv_files.push(name);
    }
    let charts = report_charts(report);
    let mut entries = Vec::new();
    let mut svgs = Vec::new();
    for c in &charts {
        let svg = plots::svg(c)?;
        write(dir, &format!("{}.svg", c.name), svg.as_bytes())?;
        plots::png(c, &dir.join(format!("{}.png", c.name)))?;
        let (width, height) = c.size();
        entries.push(PlotEntry {
            name: c.name.clone(),
            title: c.title.clone(),
            width,
            height,
            series: c
                .panels
                .iter()
                .map(|p| p.series.iter().map(|s| s.label.clone()).collect())
                .collect(),
        });
        svgs.push(svg);
    }
    let manifest = serde_json::to_string_pretty(&entries)
        .map_err(|e| Error::internal(format!("JSON: {e}")))?;
    write(dir, "plots.json", manifest.as_bytes())?;
    let figures: Vec<Figure> = report
        .runs
        .iter()
        .filter_map(|r| figure::figure(r.label, r.scene, r.result))
        .collect();
    let html = page(report, &entries, &svgs, &figures, &csv_files)?;
    write(dir, "report.html", html.as_bytes())
}

/// The summary table: one column per run, then the measured values and the unit.
fn summary_table(report: &Report) -> String {
    if report.runs.is_empty() {
        return String::new();
    }
    let columns: Vec<Vec<crate::output::SummaryRow>> = report
        .runs
        .iter()
        .map(|r| {
            let s = analysis::summarize_against(
                r.result,
                report.measured_grf,
                r.scene.measurement.as_ref(),
            );
            summary_rows(r.scene, &s, &analysis::extras(r.result))
        })
        .collect();
    let fmt = |v: Option<f64>, prec: usize| v.map_or("–".to_string(), |v| format!("{v:.prec$}"));
    let mut h = String::from("<table id=\"summary\"><thead><tr><th>quantity</th>");
    for r in &report.runs {
        h.push_str(&format!("<th>{}</th>", escape(r.label)));
    }
    h.push_str(&format!(
        "<th>{}</th><th class=\"unit\">unit</th></tr></thead><tbody>\n",
        escape(report.measured_heading.as_deref().unwrap_or("measured"))
    ));
    h.push_str(&format!(
        "<tr data-key=\"outcome\"><td>outcome</td>{}<td></td><td class=\"unit\"></td></tr>\n",
        report
            .runs
            .iter()
            .map(|r| format!("<td>{}</td>", r.result.outcome.name()))
            .collect::<String>()
    ));
    for (i, (label, _, measured, prec, unit)) in columns[0].iter().enumerate() {
        let key = if i == 0 {
            "jump_height_m".to_string()
        } else {
            format!("row{i}")
        };
        // The unit has its own column, and moves into the label on narrow screens.
        h.push_str(&format!(
            "<tr data-key=\"{key}\"><td>{}<span class=\"u\"> ({})</span></td>",
            escape(label),
            escape(unit)
        ));
        for col in &columns {
            let v = col.get(i).and_then(|row| row.1);
            h.push_str(&format!("<td class=\"num\">{}</td>", fmt(v, *prec)));
        }
        h.push_str(&format!(
            "<td class=\"num measured\">{}</td><td class=\"unit\">{}</td></tr>\n",
            fmt(*measured, *prec),
            escape(unit)
        ));
    }
    h.push_str("</tbody></table>");
    h
}

/// Gives an inline SVG a viewBox (so that CSS can scale it) if plotters left it out.
fn scalable(svg: &str, w: u32, h: u32) -> String {
    let body = svg.find("<svg").map_or(svg, |i| &svg[i..]).to_string();
    if body[..body.find('>').unwrap_or(0)].contains("viewBox") {
        body
    } else {
        body.replacen("<svg", &format!("<svg viewBox=\"0 0 {w} {h}\""), 1)
    }
}

fn page(
    report: &Report,
    entries: &[PlotEntry],
    svgs: &[String],
    figures: &[Figure],
    csv_files: &[String],
) -> Result<String> {
    let title = escape(&report.title);
    let mut h = String::with_capacity(1 << 20);
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    h.push_str(&format!("<title>{title}</title>\n"));
    // Catch errors before anything else runs (the self-test reports them).
    h.push_str(
        "<script>window.__errors=[];window.addEventListener('error',function(e){\
         window.__errors.push(String(e.message||e));});(function(){var c=console.error;\
         console.error=function(){window.__errors.push(Array.prototype.join.call(arguments,' '));\
         return c.apply(console,arguments);};})();</script>\n",
    );
    h.push_str(&format!(
        "<style>\n{CSS}</style>\n</head>\n<body>\n<main>\n"
    ));
    h.push_str(&format!("<header><h1>{title}</h1>"));
    if !report.notes.is_empty() {
        h.push_str("<ul class=\"notes\">");
        for n in &report.notes {
            h.push_str(&format!("<li>{}</li>", escape(n)));
        }
        h.push_str("</ul>");
    }
    h.push_str("</header>\n");
    if !figures.is_empty() {
        h.push_str(
            "<section id=\"animation\"><h2>The jump</h2>\n<div class=\"controls\">\
             <button id=\"play\" type=\"button\">Play</button>\
             <input id=\"slider\" type=\"range\" min=\"0\" max=\"0\" value=\"0\" aria-label=\"time\">\
             <span id=\"time\" class=\"num\"></span>\
             <label>speed <select id=\"speed\">\
             <option value=\"0.05\">0.05×</option><option value=\"0.1\">0.1×</option>\
             <option value=\"0.25\" selected>0.25×</option><option value=\"0.5\">0.5×</option>\
             <option value=\"1\">1×</option></select></label>",
        );
        if figures.len() > 1 {
            h.push_str("<label>run <select id=\"run\">");
            for (i, f) in figures.iter().enumerate() {
                h.push_str(&format!(
                    "<option value=\"{i}\">{}</option>",
                    escape(&f.label)
                ));
            }
            h.push_str("</select></label>");
        }
        h.push_str(
            "</div>\n<div class=\"stage\"><canvas id=\"figure\" width=\"400\" height=\"400\">\
             </canvas></div>\n<p class=\"legend\">Segments, foot and toe links in the body's \
             recorded poses; the barbell and its plates; the force plate; the ground reaction \
             force as a red arrow from the centre of pressure (length: body weight = 0.4 m). \
             Time is relative to toe-off.</p>\n</section>\n",
        );
    }
    h.push_str("<section id=\"summary-section\"><h2>Summary</h2>\n<div class=\"table-wrap\">");
    h.push_str(&summary_table(report));
    h.push_str("</div></section>\n<section id=\"plots\"><h2>Plots</h2>\n");
    for (e, svg) in entries.iter().zip(svgs) {
        h.push_str(&format!(
            "<figure id=\"plot-{n}\" class=\"plot\"><div class=\"svg-wrap\">{}</div>\
             <figcaption>{} — <a href=\"{n}.svg\">SVG</a> · <a href=\"{n}.png\">PNG</a>\
             </figcaption></figure>\n",
            scalable(svg, e.width, e.height),
            escape(&e.title),
            n = escape(&e.name)
        ));
    }
    h.push_str("</section>\n<section id=\"files\"><h2>Files</h2><ul>");
    for f in csv_files
        .iter()
        .map(String::as_str)
        .chain(["summary.json", "plots.json"])
    {
        h.push_str(&format!("<li><a href=\"{0}\">{0}</a></li>", escape(f)));
    }
    h.push_str("</ul></section>\n</main>\n");
    h.push_str(&format!(
        "<script type=\"application/json\" id=\"figure-data\">{}</script>\n",
        script_json(&figures)?
    ));
    h.push_str(&format!("<script>\n{JS}</script>\n"));
    h.push_str("<pre id=\"selftest-result\" hidden></pre>\n</body>\n</html>\n");
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_fill_leaves_nothing_and_keeps_the_old_directory() {
        let base = std::env::temp_dir().join(format!("sj-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        std::fs::create_dir_all(&base).unwrap();
        let dir = base.join("report");
        let failing = |tmp: &Path| {
            std::fs::write(tmp.join("half.txt"), b"half").unwrap();
            Err(Error::internal("boom"))
        };
        assert!(write_dir_atomic(&dir, failing).is_err());
        assert!(!dir.exists());
        assert_eq!(
            std::fs::read_dir(&base).unwrap().count(),
            0,
            "temporary left"
        );
        write_dir_atomic(&dir, |tmp| write(tmp, "a.txt", b"first")).unwrap();
        assert!(write_dir_atomic(&dir, failing).is_err());
        assert_eq!(std::fs::read(dir.join("a.txt")).unwrap(), b"first");
        write_dir_atomic(&dir, |tmp| write(tmp, "b.txt", b"second")).unwrap();
        assert!(!dir.join("a.txt").exists() && dir.join("b.txt").exists());
        assert_eq!(std::fs::read_dir(&base).unwrap().count(), 1);
        std::fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn escaping() {
        assert_eq!(escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
        assert_eq!(
            script_json(&"</script>").unwrap(),
            "\"<\\/script>\"".to_string()
        );
    }
}
