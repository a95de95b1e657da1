//! The charts of a report, built from recorded runs: force plate, joint kinematics,
//! activations, torques, powers, centre of mass, and a search's convergence. Time is
//! relative to toe-off, as a force-plate lab plots it, with the athlete's measured values
//! marked.

use crate::output::plots::{Chart, Mark, Panel, Series, SeriesKind};
use crate::rollout::{RolloutResult, Sample};
use crate::scene::{GrfCurve, Joint, Scene, Targets};

/// One recorded run to plot, with its legend label.
#[derive(Debug, Clone, Copy)]
pub struct PlotRun<'a> {
    /// Legend label (the contact setting for `compare`, "simulated" for one run).
    pub label: &'a str,
    /// The rollout.
    pub result: &'a RolloutResult,
}

/// Time of a run's toe-off row, s (0 without toe-off: the axis is then the run's own time).
pub fn toe_off_time(r: &RolloutResult) -> f64 {
    r.toe_off.map_or(0.0, |i| r.record[i].t)
}

/// The x label of the time charts.
fn time_label(runs: &[PlotRun]) -> String {
    if runs.iter().all(|r| r.result.toe_off.is_some()) {
        "time relative to toe-off (s)".into()
    } else {
        "time relative to toe-off (s; from the start for runs without toe-off)".into()
    }
}

/// A series over time of one value of each sample.
fn series(run: &PlotRun, color: usize, label: String, f: impl Fn(&Sample) -> f64) -> Series {
    let t0 = toe_off_time(run.result);
    Series {
        label,
        points: run.result.record.iter().map(|s| (s.t - t0, f(s))).collect(),
        color,
        kind: SeriesKind::Line,
    }
}

fn toe_off_line() -> Mark {
    Mark::VLine {
        x: 0.0,
        label: "toe-off".into(),
    }
}

/// Legend text of run `i`: its label when several runs overlay, else the joint name.
fn legend(runs: &[PlotRun], i: usize) -> String {
    runs[i].label.to_string()
}

/// A chart of one panel per joint with one value of each sample per joint.
#[allow(clippy::too_many_arguments)]
fn joint_chart(
    name: &str,
    title: &str,
    unit: &str,
    runs: &[PlotRun],
    value: impl Fn(&Sample, usize) -> f64,
    marks: impl Fn(Joint) -> Vec<Mark>,
) -> Chart {
    let panels = Joint::ALL
        .into_iter()
        .enumerate()
        .map(|(j, joint)| {
            let series = runs
                .iter()
                .enumerate()
                .map(|(i, run)| {
                    // One run: a colour per joint; several: a colour per run.
                    let color = if runs.len() == 1 { j } else { i };
                    series(run, color, legend(runs, i), |s| value(s, j))
                })
                .collect();
            let mut m = marks(joint);
            m.push(toe_off_line());
            Panel {
                title: joint.name().to_string(),
                y_label: unit.to_string(),
                series,
                marks: m,
            }
        })
        .collect();
    Chart {
        name: name.into(),
        title: title.into(),
        x_label: time_label(runs),
        panels,
    }
}

/// A one-panel chart of one value of each sample.
fn single_chart(
    name: &str,
    title: &str,
    unit: &str,
    runs: &[PlotRun],
    value: impl Fn(&Sample) -> f64,
    mut marks: Vec<Mark>,
) -> Chart {
    marks.push(toe_off_line());
    Chart {
        name: name.into(),
        title: title.into(),
        x_label: time_label(runs),
        panels: vec![Panel {
            title: String::new(),
            y_label: unit.into(),
            series: runs
                .iter()
                .enumerate()
                .map(|(i, r)| series(r, i, legend(runs, i), &value))
                .collect(),
            marks,
        }],
    }
}

/// The time charts of a report, in order: GRF, angles, angular velocities, activations,
/// torques, joint powers, global power, centre of mass. `measured` is the scene's measured
/// GRF curve, if it has one (times relative to toe-off).
pub fn run_charts(scene: &Scene, runs: &[PlotRun], measured: Option<&GrfCurve>) -> Vec<Chart> {
    let t = &scene.targets;
    let grf = grf_chart(t, runs, measured);
    let angle_target = |j: Joint| match j {
        Joint::Hip => t.hip_angle_deg,
        Joint::Knee => t.knee_angle_deg,
        Joint::Ankle => t.ankle_angle_deg,
    };
    let angles = joint_chart(
        "angles",
        "Joint angles",
        "deg",
        runs,
        |s, j| s.angle[j].to_degrees(),
        |j| {
            angle_target(j)
                .map(|a| Mark::Point {
                    x: 0.0,
                    y: a,
                    label: format!("measured at toe-off {a:.1} deg"),
                })
                .into_iter()
                .collect()
        },
    );
    let velocities = joint_chart(
        "angular_velocities",
        "Joint angular velocities (positive: extension, plantar flexion)",
        "deg/s",
        runs,
        |s, j| s.omega[j].to_degrees(),
        |j| {
            t.peak_omega_deg_s
                .map(|p| Mark::HLine {
                    y: *p.get(j),
                    label: format!("measured peak {:.0} deg/s", p.get(j)),
                })
                .into_iter()
                .collect()
        },
    );
    let none = |_: Joint| Vec::new();
    let activations = joint_chart(
        "activations",
        "Activations",
        "activation (0-1)",
        runs,
        |s, j| s.act[j],
        none,
    );
    let torques = joint_chart(
        "torques",
        "Joint torques",
        "N m",
        runs,
        |s, j| s.torque[j],
        none,
    );
    let powers = joint_chart(
        "joint_powers",
        "Joint powers (torque x angular velocity)",
        "W",
        runs,
        |s, j| s.power[j],
        none,
    );
    let global = single_chart(
        "global_power",
        "Global power (vertical GRF x COM vertical velocity)",
        "W",
        runs,
        |s| s.global_power,
        Vec::new(),
    );
    let com = com_chart(t, runs);
    vec![
        grf,
        angles,
        velocities,
        activations,
        torques,
        powers,
        global,
        com,
    ]
}

/// The vertical GRF against time, with the measured peak and curve where there are any.
fn grf_chart(t: &Targets, runs: &[PlotRun], measured: Option<&GrfCurve>) -> Chart {
    let mut grf_marks = Vec::new();
    if let (Some(f), Some(before)) = (t.peak_grf_n, t.peak_grf_before_toe_off_s) {
        grf_marks.push(Mark::Point {
            x: -before,
            y: f,
            label: format!(
                "measured peak {f:.0} N, {:.0} ms before toe-off",
                before * 1e3
            ),
        });
    } else if let Some(f) = t.peak_grf_n {
        grf_marks.push(Mark::HLine {
            y: f,
            label: format!("measured peak {f:.0} N"),
        });
    }
    let mut grf = single_chart(
        "grf",
        "Vertical ground reaction force",
        "N",
        runs,
        |s| s.grf_y,
        grf_marks,
    );
    if let Some(curve) = measured {
        grf.panels[0].series.push(Series {
            label: "measured".into(),
            points: curve.clone(),
            color: 7,
            kind: SeriesKind::Dashed,
        });
    }
    grf
}

/// The centre of mass's height and vertical velocity, with the measured toe-off velocity.
fn com_chart(t: &Targets, runs: &[PlotRun]) -> Chart {
    let mut com = single_chart("com", "Centre of mass", "m", runs, |s| s.com[1], Vec::new());
    com.panels[0].title = "height".into();
    let mut vy = single_chart("", "", "m/s", runs, |s| s.com_v[1], Vec::new()).panels;
    vy[0].title = "vertical velocity".into();
    if let Some(v) = t.com_vy_m_s {
        vy[0].marks.insert(
            0,
            Mark::Point {
                x: 0.0,
                y: v,
                label: format!("measured at toe-off {v:.2} m/s"),
            },
        );
    }
    com.panels.extend(vy);
    com
}

/// The convergence curve of a search: best score against evaluations, as steps (the best
/// holds until the next improvement), out to `evaluations` in all.
pub fn convergence_chart(history: &[(usize, f64)], evaluations: usize, score: &str) -> Chart {
    let mut steps: Vec<(f64, f64)> = Vec::with_capacity(2 * history.len() + 1);
    for (i, &(n, b)) in history.iter().enumerate() {
        if i > 0 {
            steps.push((n as f64, history[i - 1].1));
        }
        steps.push((n as f64, b));
    }
    if let Some(&(n, b)) = history.last() {
        if evaluations > n {
            steps.push((evaluations as f64, b));
        }
    }
    Chart {
        name: "convergence".into(),
        title: "Search convergence".into(),
        x_label: "evaluations".into(),
        panels: vec![Panel {
            title: String::new(),
            y_label: format!("best score ({score})"),
            series: vec![
                Series {
                    label: "best so far".into(),
                    points: steps,
                    color: 0,
                    kind: SeriesKind::Line,
                },
                Series {
                    label: String::new(),
                    points: history.iter().map(|&(n, b)| (n as f64, b)).collect(),
                    color: 0,
                    kind: SeriesKind::Points,
                },
            ],
            marks: Vec::new(),
        }],
    }
}

/// The load–height chart of a load series (for `loads`): the simulated (load, jump height)
/// points, the regression line h = a + b * load given as `(a, b)` (m, m/kg), drawn out to
/// the zero-height load, and that load marked. Loads kg, heights m.
pub fn load_height_chart(
    points: &[(f64, f64)],
    line: Option<(f64, f64)>,
    zero_height_load_kg: Option<f64>,
) -> Chart {
    let mut series = vec![Series {
        label: "simulated".into(),
        points: points.to_vec(),
        color: 0,
        kind: SeriesKind::Points,
    }];
    if let Some((a, b)) = line {
        let lo = points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let hi = points
            .iter()
            .map(|p| p.0)
            .chain(zero_height_load_kg)
            .fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() && hi.is_finite() {
            series.push(Series {
                label: "regression".into(),
                points: vec![(lo, a + b * lo), (hi, a + b * hi)],
                color: 1,
                kind: SeriesKind::Dashed,
            });
        }
    }
    let marks = zero_height_load_kg
        .map(|l| Mark::Point {
            x: l,
            y: 0.0,
            label: format!("zero-height load {l:.1} kg"),
        })
        .into_iter()
        .collect();
    Chart {
        name: "load_height".into(),
        title: "Jump height against load".into(),
        x_label: "extra load (kg)".into(),
        panels: vec![Panel {
            title: String::new(),
            y_label: "jump height (m)".into(),
            series,
            marks,
        }],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn convergence_is_a_staircase_to_the_last_evaluation() {
        let c = convergence_chart(&[(8, -20.0), (16, -24.0)], 40, "-h in cm");
        assert_eq!(
            c.panels[0].series[0].points,
            vec![(8.0, -20.0), (16.0, -20.0), (16.0, -24.0), (40.0, -24.0)]
        );
    }

    #[test]
    fn the_load_height_chart_reaches_the_zero_height_load_and_draws() {
        let pts = [(0.0, 0.24), (25.0, 0.17), (50.0, 0.11)];
        let c = load_height_chart(&pts, Some((0.237, -0.0026)), Some(91.2));
        let line = &c.panels[0].series[1].points;
        assert_eq!(line[0].0, 0.0);
        assert_eq!(line[1].0, 91.2);
        assert!((line[1].1 - (0.237 - 0.0026 * 91.2)).abs() < 1e-12);
        let svg = crate::output::plots::svg(&c).unwrap();
        assert!(svg.contains("zero-height load 91.2 kg"));
        // Three dots and the dashed line's segments.
        assert!(svg.matches("<circle").count() >= 3, "{svg}");
    }
}
