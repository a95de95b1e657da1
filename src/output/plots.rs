//! Draws a [`Chart`] (stacked panels of line and point series, with marks) as SVG text or
//! a PNG file with plotters, using a font bundled in the binary so that text renders on a
//! machine with no system fonts.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, Result};

/// DejaVu Sans (Bitstream Vera licence, `assets/fonts/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Width of every chart, px.
pub const WIDTH: u32 = 800;
/// Height of a one-panel chart, px.
pub const SINGLE_HEIGHT: u32 = 420;
/// Height of each panel of a chart with several panels, px.
pub const PANEL_HEIGHT: u32 = 250;

/// Most points drawn per series (longer series are thinned by a regular stride).
pub const MAX_POINTS: usize = 1200;

/// Colours of the series, by index (wrapping).
pub const PALETTE: [(u8, u8, u8); 8] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (255, 127, 14),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (23, 190, 207),
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesKind {
    /// A solid line through the points.
    Line,
    /// A dashed line through the points.
    Dashed,
    /// A dot at each point.
    Points,
}

/// One series of (x, y) points, in the panel's units.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text (empty: not in the legend).
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// Index into [`PALETTE`].
    pub color: usize,
    /// How it is drawn.
    pub kind: SeriesKind,
}

/// A reference drawn over the data, in black, with its label beside it.
#[derive(Debug, Clone)]
pub enum Mark {
    /// A point (a measured value at a time), drawn as a cross.
    Point {
        /// x, in the panel's units.
        x: f64,
        /// y, in the panel's units.
        y: f64,
        /// Text beside it.
        label: String,
    },
    /// A horizontal dashed line.
    HLine {
        /// y, in the panel's units.
        y: f64,
        /// Text at its right end.
        label: String,
    },
    /// A vertical dotted grey line (e.g. toe-off at t = 0).
    VLine {
        /// x, in the panel's units.
        x: f64,
        /// Text near its foot.
        label: String,
    },
}

/// One panel: its own y axis, series and marks; the x axis is the chart's.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// Label of the y axis (with its unit).
    pub y_label: String,
    /// The data.
    pub series: Vec<Series>,
    /// References over the data.
    pub marks: Vec<Mark>,
}

/// A chart: panels stacked vertically that share an x label.
#[derive(Debug, Clone)]
pub struct Chart {
    /// File stem (`grf` gives `grf.svg` and `grf.png`).
    pub name: String,
    /// Title of the whole chart.
    pub title: String,
    /// Label of the x axis (with its unit).
    pub x_label: String,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}

impl Chart {
    /// Width and height of the drawn chart, px.
    pub fn size(&self) -> (u32, u32) {
        let h = match self.panels.len() {
            0 | 1 => SINGLE_HEIGHT,
            n => 40 + n as u32 * PANEL_HEIGHT,
        };
        (WIDTH, h)
    }
}

/// Registers the bundled font with plotters (once per process).
fn register_font() -> Result<()> {
    static DONE: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| "the bundled font does not load".to_string())
    })
    .clone()
    .map_err(Error::Internal)
}

/// The chart as SVG text.
pub fn svg(chart: &Chart) -> Result<String> {
    register_font()?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, chart.size()).into_drawing_area();
        draw(&root, chart, Joins::Polyline).map_err(|e| plot_error(chart, e))?;
        root.present()
            .map_err(|e| plot_error(chart, e.to_string()))?;
    }
    Ok(text)
}

/// Draws the chart into a PNG file.
pub fn png(chart: &Chart, path: &Path) -> Result<()> {
    register_font()?;
    let root = BitMapBackend::new(path, chart.size()).into_drawing_area();
    draw(&root, chart, Joins::Segments).map_err(|e| plot_error(chart, e))?;
    root.present()
        .map_err(|e| plot_error(chart, format!("{}: {e}", path.display())))
}

fn plot_error(chart: &Chart, e: String) -> Error {
    Error::internal(format!("plot `{}`: {e}", chart.name))
}

/// Every `stride`-th point, so that at most [`MAX_POINTS`] remain (the last one kept).
pub fn thin(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let stride = points.len().div_ceil(MAX_POINTS).max(1);
    let mut out: Vec<(f64, f64)> = points.iter().step_by(stride).copied().collect();
    if let (Some(&last), Some(&kept)) = (points.last(), out.last()) {
        if kept != last {
            out.push(last);
        }
    }
    out
}

/// An axis tick: no trailing zeros, no "-0".
fn tick(v: &f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".into()
    } else {
        s.into()
    }
}

fn color(i: usize) -> RGBColor {
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    RGBColor(r, g, b)
}

/// The range of some values, padded by 5 % (and widened when it is empty or flat).
fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return 0.0..1.0;
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.05 * span
    } else {
        0.5 * lo.abs().max(1.0)
    };
    (lo - pad)..(hi + pad)
}

/// How a line series is stroked.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Joins {
    /// One polyline (SVG: the viewer joins the segments, with a miter limit).
    Polyline,
    /// Each segment on its own: the bitmap backend widens a polyline with unlimited miter
    /// joins, so a curve that reverses sharply (a stiff contact's spikes) would draw spikes
    /// far past the plot area, through the axes and the title.
    Segments,
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart,
    joins: Joins,
) -> std::result::Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(&chart.title, ("sans-serif", 22)).map_err(e)?;
    let n = chart.panels.len().max(1);
    let areas = root.split_evenly((n, 1));
    let xs = range(chart.panels.iter().flat_map(|p| {
        p.series
            .iter()
            .flat_map(|s| s.points.iter().map(|q| q.0))
            .chain(p.marks.iter().filter_map(|m| match m {
                Mark::Point { x, .. } | Mark::VLine { x, .. } => Some(*x),
                Mark::HLine { .. } => None,
            }))
    }));
    for (panel, area) in chart.panels.iter().zip(&areas) {
        let ys = range(
            panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|q| q.1))
                .chain(panel.marks.iter().filter_map(|m| match m {
                    Mark::Point { y, .. } | Mark::HLine { y, .. } => Some(*y),
                    Mark::VLine { .. } => None,
                })),
        );
        let mut builder = ChartBuilder::on(area);
        if !panel.title.is_empty() {
            builder.caption(&panel.title, ("sans-serif", 16));
        }
        let mut c = builder
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(xs.clone(), ys.clone())
            .map_err(e)?;
        c.configure_mesh()
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .x_desc(&chart.x_label)
            .y_desc(&panel.y_label)
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        let mut legend = false;
        for s in &panel.series {
            let col = color(s.color);
            let pts: Vec<(f64, f64)> = thin(&s.points)
                .into_iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            let style = col.stroke_width(2);
            let anno = match s.kind {
                SeriesKind::Line if joins == Joins::Segments => c
                    .draw_series(
                        pts.windows(2)
                            .map(|w| PathElement::new(vec![w[0], w[1]], style)),
                    )
                    .map_err(e)?,
                SeriesKind::Line => c.draw_series(LineSeries::new(pts, style)).map_err(e)?,
                SeriesKind::Dashed => c
                    .draw_series(DashedLineSeries::new(pts, 8, 5, style))
                    .map_err(e)?,
                SeriesKind::Points => c
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 4, col.filled())))
                    .map_err(e)?,
            };
            if !s.label.is_empty() {
                legend = true;
                anno.label(s.label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                });
            }
        }
        draw_marks(&mut c, &panel.marks, &xs, &ys)?;
        if legend {
            c.configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(180, 180, 180))
                .label_font(("sans-serif", 12))
                .draw()
                .map_err(e)?;
        }
    }
    Ok(())
}

/// The marks of a panel: crosses with labels at points, dashed horizontal and vertical lines.
fn draw_marks<DB: DrawingBackend>(
    c: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    marks: &[Mark],
    xs: &std::ops::Range<f64>,
    ys: &std::ops::Range<f64>,
) -> std::result::Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let label_style = ("sans-serif", 12).into_font().color(&BLACK);
    for m in marks {
        match m {
            Mark::Point { x, y, label } => {
                c.draw_series(std::iter::once(
                    EmptyElement::at((*x, *y))
                        + Cross::new((0, 0), 6, BLACK.stroke_width(2))
                        + Text::new(label.clone(), (8, -14), label_style.clone()),
                ))
                .map_err(e)?;
            }
            Mark::HLine { y, label } => {
                c.draw_series(DashedLineSeries::new(
                    [(xs.start, *y), (xs.end, *y)],
                    6,
                    4,
                    BLACK.stroke_width(1),
                ))
                .map_err(e)?;
                c.draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (xs.start + 0.02 * (xs.end - xs.start), *y),
                    label_style.clone(),
                )))
                .map_err(e)?;
            }
            Mark::VLine { x, label } => {
                let grey = RGBColor(120, 120, 120);
                c.draw_series(DashedLineSeries::new(
                    [(*x, ys.start), (*x, ys.end)],
                    3,
                    3,
                    grey.stroke_width(1),
                ))
                .map_err(e)?;
                c.draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (*x, ys.start + 0.08 * (ys.end - ys.start)),
                    ("sans-serif", 12).into_font().color(&grey),
                )))
                .map_err(e)?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_ends_and_bounds_the_count() {
        let pts: Vec<(f64, f64)> = (0..5001).map(|i| (i as f64, 0.0)).collect();
        let t = thin(&pts);
        assert!(t.len() <= MAX_POINTS + 1, "{}", t.len());
        assert_eq!(t[0], pts[0]);
        assert_eq!(*t.last().unwrap(), pts[5000]);
        let few = &pts[..10];
        assert_eq!(thin(few), few.to_vec());
    }

    #[test]
    fn flat_and_empty_ranges_are_widened() {
        let r = range([2.0, 2.0].into_iter());
        assert!(r.start < 2.0 && r.end > 2.0);
        assert_eq!(range(std::iter::empty()), 0.0..1.0);
        assert_eq!(tick(&-0.00001), "0");
        assert_eq!(tick(&1600.0), "1600");
        assert_eq!(tick(&-0.25), "-0.25");
        let r = range([0.0, 10.0, f64::NAN].into_iter());
        assert!((r.start + 0.5).abs() < 1e-12 && (r.end - 10.5).abs() < 1e-12);
    }
}
