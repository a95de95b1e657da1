//! Merges a results directory into one table (CSV and JSON), one row per planned point in
//! index order, with the missing and failed points listed; and draws a sensitivity chart of
//! a recorded column against each numeric parameter.

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::Value;

use super::plan::ParamValue;
use super::store::{read_manifest, read_point, Manifest, Status};
use crate::error::{Error, Result};
use crate::output::plots::{self, Chart, Panel, Series, SeriesKind};
use crate::output::write_atomic;

/// One row of the merged table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The point's index.
    pub index: usize,
    /// Its seed.
    pub seed: u64,
    /// `ok`, `failed` or `missing`.
    pub status: &'static str,
    /// Parameter values, in the manifest's order.
    pub parameters: Vec<ParamValue>,
    /// Recorded values, in the manifest's order (null for a missing or failed point).
    pub record: Vec<Value>,
    /// The error of a failed point.
    pub error: Option<String>,
}

/// The merged table (`DIR/table.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table {
    /// The study's name.
    pub name: String,
    /// Its fingerprint.
    pub fingerprint: String,
    /// The action's command name.
    pub action: String,
    /// Parameter columns (scene paths).
    pub parameters: Vec<String>,
    /// Recorded columns.
    pub record: Vec<String>,
    /// One row per planned point.
    pub rows: Vec<Row>,
    /// Indices of the points with no result file.
    pub missing: Vec<usize>,
    /// Indices of the points whose action failed.
    pub failed: Vec<usize>,
}

/// Collects a results directory's point files into a table (reads only; see [`fn@write`]).
pub fn collect(dir: &Path) -> Result<Table> {
    let m: Manifest = read_manifest(dir)?;
    let mut rows = Vec::with_capacity(m.points.len());
    let (mut missing, mut failed) = (Vec::new(), Vec::new());
    for p in &m.points {
        let r = read_point(dir, p.index, &m.fingerprint);
        let (status, record, error) = match r {
            None => {
                missing.push(p.index);
                ("missing", vec![Value::Null; m.record.len()], None)
            }
            Some(r) => {
                let values = m
                    .record
                    .iter()
                    .map(|name| {
                        r.record
                            .iter()
                            .find(|(n, _)| n == name)
                            .map_or(Value::Null, |(_, v)| v.clone())
                    })
                    .collect();
                match r.status {
                    Status::Ok => ("ok", values, None),
                    Status::Failed => {
                        failed.push(p.index);
                        ("failed", values, r.error)
                    }
                }
            }
        };
        rows.push(Row {
            index: p.index,
            seed: p.seed,
            status,
            parameters: p.values.clone(),
            record,
            error,
        });
    }
    Ok(Table {
        name: m.name,
        fingerprint: m.fingerprint,
        action: m.action,
        parameters: m.parameters,
        record: m.record,
        rows,
        missing,
        failed,
    })
}

/// A JSON value as one CSV cell: empty for null, numbers in shortest round-trip form,
/// strings bare, lists and objects as compact JSON.
fn cell(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        Value::Number(n) => n.to_string(),
        Value::Bool(b) => b.to_string(),
        other => other.to_string(),
    }
}

/// The table as CSV: `index, seed, <parameters>, status, <record>, error`.
pub fn csv(t: &Table) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["index".to_string(), "seed".to_string()];
    header.extend(t.parameters.iter().cloned());
    header.push("status".into());
    header.extend(t.record.iter().cloned());
    header.push("error".into());
    let err = |e: csv::Error| Error::internal(format!("CSV: {e}"));
    w.write_record(&header).map_err(err)?;
    for r in &t.rows {
        let mut line = vec![r.index.to_string(), r.seed.to_string()];
        line.extend(r.parameters.iter().map(|p| match p {
            ParamValue::Number(x) => Value::from(*x).to_string(),
            ParamValue::Text(s) => s.clone(),
        }));
        line.push(r.status.to_string());
        line.extend(r.record.iter().map(cell));
        line.push(r.error.clone().unwrap_or_default());
        w.write_record(&line).map_err(err)?;
    }
    w.into_inner()
        .map_err(|e| Error::internal(format!("CSV: {e}")))
}

/// Where [`fn@write`] puts the tables.
pub fn table_paths(dir: &Path) -> (PathBuf, PathBuf) {
    (dir.join("table.csv"), dir.join("table.json"))
}

/// Collects the directory and writes `DIR/table.csv` and `DIR/table.json` (atomically).
pub fn write(dir: &Path) -> Result<Table> {
    let t = collect(dir)?;
    let (c, j) = table_paths(dir);
    write_atomic(&c, &csv(&t)?)?;
    let json = serde_json::to_vec_pretty(&t).map_err(|e| Error::internal(format!("JSON: {e}")))?;
    write_atomic(&j, &json)?;
    Ok(t)
}

/// How [`sensitivity_chart`] lays the table out: the recorded column `y` against the
/// parameter `x`, one line per value of the parameter `series` and one panel per value of
/// the parameter `panels` (each optional), every line the mean over the parameters not
/// shown.
#[derive(Debug, Clone, Default)]
pub struct PlotSpec {
    /// The recorded column on the y axis.
    pub y: String,
    /// The parameter on the x axis (default: the first parameter).
    pub x: Option<String>,
    /// The parameter whose values are the lines (default: the second, if any).
    pub series: Option<String>,
    /// The parameter whose values are the panels (default: the third, if any).
    pub panels: Option<String>,
}

/// The distinct numbers of a column, sorted.
fn distinct(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// The plot's axes in the table: the recorded column of y, and the parameters of x, the
/// series and the panels.
struct Axes {
    y: usize,
    x: usize,
    series: Option<usize>,
    panels: Option<usize>,
}

/// The [`Axes`] a plot names, checked against the table.
fn axes(t: &Table, spec: &PlotSpec) -> Result<Axes> {
    let y = t.record.iter().position(|r| *r == spec.y).ok_or_else(|| {
        Error::option(
            "plot",
            format!(
                "`{}`: not a recorded column; the table has {}",
                spec.y,
                t.record.join(", ")
            ),
        )
    })?;
    let param = |name: &str| {
        t.parameters.iter().position(|p| p == name).ok_or_else(|| {
            Error::option(
                "plot",
                format!(
                    "`{name}`: not a parameter of the sweep; it has {}",
                    t.parameters.join(", ")
                ),
            )
        })
    };
    let pick = |given: &Option<String>, default: usize| -> Result<Option<usize>> {
        match given {
            Some(n) => param(n).map(Some),
            None => Ok((default < t.parameters.len()).then_some(default)),
        }
    };
    let x = pick(&spec.x, 0)?.ok_or_else(|| Error::option("plot", "the sweep varies nothing"))?;
    let series = if spec.x.is_some() && spec.series.is_none() {
        None
    } else {
        pick(&spec.series, 1)?
    };
    let panels = if spec.x.is_some() && spec.panels.is_none() {
        None
    } else {
        pick(&spec.panels, 2)?
    };
    Ok(Axes {
        y,
        x,
        series,
        panels,
    })
}

/// A chart of a recorded column against the parameters ([`PlotSpec`]): rows that are not
/// `ok`, or whose value is not a number, are left out.
pub fn sensitivity_chart(t: &Table, spec: &PlotSpec) -> Result<Chart> {
    let Axes {
        y: c,
        x,
        series,
        panels,
    } = axes(t, spec)?;
    let num = |r: &Row, j: usize| match r.parameters[j] {
        ParamValue::Number(v) => Some(v),
        ParamValue::Text(_) => None,
    };
    let rows: Vec<(&Row, f64, f64)> = t
        .rows
        .iter()
        .filter(|r| r.status == "ok")
        .filter_map(|r| Some((r, num(r, x)?, r.record[c].as_f64()?)))
        .collect();
    if rows.is_empty() {
        return Err(Error::option(
            "plot",
            format!(
                "`{}`: no point has numbers for `{}` and `{}`",
                spec.y, t.parameters[x], spec.y
            ),
        ));
    }
    let levels = |j: Option<usize>| match j {
        Some(j) => distinct(rows.iter().filter_map(|(r, _, _)| num(r, j)))
            .into_iter()
            .map(Some)
            .collect(),
        None => vec![None],
    };
    let mut out = Vec::new();
    for panel in levels(panels) {
        let in_panel: Vec<&(&Row, f64, f64)> = rows
            .iter()
            .filter(|(r, _, _)| panel.is_none() || num(r, panels.unwrap_or(0)) == panel)
            .collect();
        let mut lines = Vec::new();
        for (k, s) in levels(series).into_iter().enumerate() {
            let pts: Vec<(f64, f64)> = in_panel
                .iter()
                .filter(|(r, _, _)| s.is_none() || num(r, series.unwrap_or(0)) == s)
                .map(|(_, x, y)| (*x, *y))
                .collect();
            let means: Vec<(f64, f64)> = distinct(pts.iter().map(|p| p.0))
                .into_iter()
                .map(|xv| {
                    let ys: Vec<f64> = pts.iter().filter(|p| p.0 == xv).map(|p| p.1).collect();
                    (xv, ys.iter().sum::<f64>() / ys.len() as f64)
                })
                .collect();
            if means.is_empty() {
                continue;
            }
            let label = match (series, s) {
                (Some(j), Some(v)) => format!("{} = {v}", t.parameters[j]),
                _ => spec.y.clone(),
            };
            lines.push(Series {
                label,
                points: means,
                color: k,
                kind: SeriesKind::Line,
            });
        }
        let title = match (panels, panel) {
            (Some(j), Some(v)) => format!("{} = {v}", t.parameters[j]),
            _ => String::new(),
        };
        out.push(Panel {
            title,
            y_label: spec.y.clone(),
            series: lines,
            marks: Vec::new(),
        });
    }
    let shown: Vec<usize> = [Some(x), series, panels].into_iter().flatten().collect();
    let others: Vec<&str> = (0..t.parameters.len())
        .filter(|j| !shown.contains(j))
        .map(|j| t.parameters[j].as_str())
        .collect();
    let title = if others.is_empty() {
        format!("{}: {}", t.name, spec.y)
    } else {
        format!("{}: {} (mean over {})", t.name, spec.y, others.join(", "))
    };
    Ok(Chart {
        name: "sensitivity".into(),
        title,
        x_label: t.parameters[x].clone(),
        panels: out,
    })
}

/// Draws the chart as `DIR/NAME.svg` and `DIR/NAME.png` (each written atomically).
pub fn write_chart(dir: &Path, chart: &Chart) -> Result<(PathBuf, PathBuf)> {
    let svg = dir.join(format!("{}.svg", chart.name));
    write_atomic(&svg, plots::svg(chart)?.as_bytes())?;
    let png = dir.join(format!("{}.png", chart.name));
    let tmp = dir.join(format!(
        ".{}.png.tmp-{}.png",
        chart.name,
        std::process::id()
    ));
    plots::png(chart, &tmp)?;
    std::fs::rename(&tmp, &png).map_err(|source| Error::Io {
        path: png.clone(),
        source,
    })?;
    Ok((svg, png))
}
