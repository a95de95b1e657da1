//! Outputs: the per-step CSV record, the JSON summary and the human summary beside the
//! athlete's measured values. Regular files are written atomically (temporary file, then
//! rename), special files in place, `-` to standard output.
//! The submodules write files (`files`), draw the plots, write the HTML report and the
//! OpenSim storage file.

pub mod charts;
pub mod figure;
mod files;
pub mod plots;
pub mod report;
pub mod sto;

use crate::analysis::{JointValues, Measured, RunExtras, RunSummary};
use crate::error::{Error, Result};
use crate::rollout::Sample;
use crate::scene::{Joint, Measurement, Sampling, Scene};

pub mod predict;

pub use files::{is_regular_or_new, is_stdout, safe_name, write_atomic, STDOUT};

/// The CSV columns, in order (SI units, rad).
pub const CSV_COLUMNS: [&str; 26] = [
    "t",
    "hip_angle",
    "knee_angle",
    "ankle_angle",
    "hip_omega",
    "knee_omega",
    "ankle_omega",
    "hip_act",
    "knee_act",
    "ankle_act",
    "hip_torque",
    "knee_torque",
    "ankle_torque",
    "hip_power",
    "knee_power",
    "ankle_power",
    "grf_x",
    "grf_y",
    "com_x",
    "com_y",
    "com_vx",
    "com_vy",
    "hip_vy",
    "barbell_vy",
    "global_power",
    "cop_x",
];

/// The JSON written beside a CSV record: `{"scene": <the scene, subject inline>,
/// "activation_clock", "hold_s", "summary": <the run summary>}`, so that the CSV's numbers
/// can always be traced to the settings that made them.
pub fn run_settings_json(scene: &Scene, summary: &RunSummary) -> Result<Vec<u8>> {
    let v = serde_json::json!({
        "scene": scene,
        "activation_clock": scene.activation.clock.name(),
        "hold_s": scene.hold_s,
        "summary": summary,
    });
    serde_json::to_vec_pretty(&v).map_err(|e| Error::internal(format!("JSON: {e}")))
}

/// The intervals of a profile, one line per variable and version, e.g.
/// `hip_ramp_s  153.0 ms: 141.0–166.0 ms within +0.5 (others re-optimised)`; an end marked
/// `≤`/`≥` is where the walk stopped (a bound, the span or the end of its share of the
/// budget: then the line says which end is unresolved), not where the score rose.
pub fn intervals_text(
    p: &crate::search::ProfileResult,
    vars: &[crate::search::Variable],
) -> String {
    let mut out = format!(
        "  intervals within +{} of the best score {:.4}:\n",
        p.tolerance, p.best_score
    );
    for i in &p.intervals {
        let part = vars
            .iter()
            .find(|v| v.name == i.name)
            .map_or(crate::search::Part::Ramp, |v| v.part);
        let unit = part.shown(0.0).1;
        let prec = match part {
            crate::search::Part::FootStiffnessLog10 | crate::search::Part::ToeStiffnessLog10 => 0,
            p if p.is_level() || p.is_foot_contact() => 3,
            _ => 1,
        };
        let shown = |x: f64| part.shown(x).0;
        let end = |x: f64, open: bool, lo: bool| {
            let mark = if open {
                if lo {
                    "≤"
                } else {
                    "≥"
                }
            } else {
                ""
            };
            format!("{mark}{:.*}", prec, shown(x))
        };
        for (what, [lo, hi], [olo, ohi], spent) in [
            (
                "others re-optimised",
                i.profile,
                i.profile_open,
                i.budget_exhausted,
            ),
            (
                "others fixed",
                i.fixed,
                i.fixed_open,
                i.fixed_budget_exhausted,
            ),
        ] {
            let unresolved = match spent {
                [true, true] => "; both ends unresolved: budget exhausted",
                [true, false] => "; low end unresolved: budget exhausted",
                [false, true] => "; high end unresolved: budget exhausted",
                [false, false] => "",
            };
            out += &format!(
                "  {:<16} {:>7.*}{unit}: {}–{}{unit} ({what}{unresolved})\n",
                i.name,
                prec,
                shown(i.best),
                end(lo, olo, true),
                end(hi, ohi, false),
            );
        }
    }
    out += &format!(
        "  ({} evaluations of at most {} in {:.1} s)\n",
        p.evaluations, p.budget, p.wall_s
    );
    let spent = |i: &crate::search::Interval| {
        (i.budget_exhausted.iter().chain(&i.fixed_budget_exhausted)).any(|&b| b)
    };
    if p.intervals.iter().any(spent) {
        out += "  note: walks ran out of their share of the interval budget: their ends are \
                 unresolved and the intervals may be wider (raise --interval-budget)\n";
    }
    if let Some((s, _)) = &p.better {
        out += &format!(
            "  note: the walks met a better score, {s:.4}: the search had not converged\n"
        );
    }
    out
}

/// The per-step record as CSV text (header row, then one row per step; an empty cell where a
/// value does not apply, such as `barbell_vy` without a barbell).
pub fn record_csv(record: &[Sample]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::with_capacity(record.len() * 300));
    let e = |e: csv::Error| Error::internal(format!("CSV: {e}"));
    w.write_record(CSV_COLUMNS).map_err(e)?;
    let mut row: Vec<String> = Vec::with_capacity(CSV_COLUMNS.len());
    for s in record {
        row.clear();
        row.extend(
            csv_values(s)
                .iter()
                .map(|v| v.map_or(String::new(), |v| format!("{v}"))),
        );
        w.write_record(&row).map_err(e)?;
    }
    w.into_inner()
        .map_err(|err| Error::internal(format!("CSV: {}", err.error())))
}

/// One sample's values in the order of [`CSV_COLUMNS`] (`None`: the value does not apply).
pub fn csv_values(s: &Sample) -> [Option<f64>; CSV_COLUMNS.len()] {
    let mut v = [None; CSV_COLUMNS.len()];
    let values = std::iter::once(s.t)
        .chain(s.angle)
        .chain(s.omega)
        .chain(s.act)
        .chain(s.torque)
        .chain(s.power)
        .chain([
            s.grf_x, s.grf_y, s.com[0], s.com[1], s.com_v[0], s.com_v[1], s.hip_vy,
        ])
        .map(Some)
        .chain([s.barbell_vy, Some(s.global_power), s.cop_x]);
    for (slot, x) in v.iter_mut().zip(values) {
        *slot = x;
    }
    v
}

fn deg(r: f64) -> f64 {
    r.to_degrees()
}

fn opt(v: Option<f64>, prec: usize) -> String {
    v.map_or("-".to_string(), |v| format!("{:.*}", prec, v))
}

/// The torque model's name, with the options of docs/model.md §18 that are on ("B", "B with
/// tendons", "B with tendons and falling activation").
pub fn model_label(scene: &Scene) -> String {
    let mut label = format!("{:?}", scene.torque_model);
    match (scene.tendons().is_some(), scene.activation.fall.is_some()) {
        (true, true) => label.push_str(" with tendons and falling activation"),
        (true, false) => label.push_str(" with tendons"),
        (false, true) => label.push_str(" with falling activation"),
        (false, false) => {}
    }
    label
}

/// A run's condition against its scene as shipped: what the command line overrode, and
/// whether the athlete's measured values (the scene's targets, measured at the scene's
/// barbell load as shipped) belong to the load that ran.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Condition {
    /// The overrides in words, in order ("load 25 kg", "dt 0.0005 s"); empty: as shipped.
    pub overridden: Vec<String>,
    /// The condition the targets were measured at (the scene's name and its load as
    /// shipped, kg) when the run's load is another; `None`: the targets are the run's.
    pub measured_at: Option<(String, f64)>,
}

/// A scene's barbell load, kg (0 without a barbell).
fn load_kg(scene: &Scene) -> f64 {
    scene.barbell.map_or(0.0, |b| b.mass_kg)
}

impl Condition {
    /// The condition of `scene`, which is `shipped` (the scene file without overrides) with
    /// `overrides` applied.
    pub fn new(shipped: &Scene, overrides: &[crate::scene::Override], scene: &Scene) -> Self {
        use crate::scene::Override as O;
        let overridden = overrides
            .iter()
            .map(|o| match o {
                O::Subject(p) => format!("subject {}", p.display()),
                O::Dt(dt) => format!("dt {dt} s"),
                O::Model(m) => format!("model {m:?}"),
                O::Load(kg) => format!("load {kg} kg"),
                O::Contact(c) => format!("contact {c}"),
                O::Set(e) => format!("set {e}"),
            })
            .collect();
        let measured = load_kg(shipped);
        let measured_at = (measured != load_kg(scene)).then(|| (shipped.name.clone(), measured));
        Condition {
            overridden,
            measured_at,
        }
    }

    /// The run's name for headers: the scene's name, with what was overridden, e.g.
    /// "SJbw (overridden: load 25 kg)".
    pub fn title(&self, name: &str) -> String {
        if self.overridden.is_empty() {
            name.to_string()
        } else {
            format!("{name} (overridden: {})", self.overridden.join(", "))
        }
    }

    /// The report's heading of the measured values: `None` (the default, "measured") when
    /// they belong to the run's load, else [`Condition::measured_label`].
    pub fn report_heading(&self) -> Option<String> {
        self.measured_at.is_some().then(|| self.measured_label())
    }

    /// The heading of the measured values: "measured", or "measured (SJbw, 0 kg)" when they
    /// are from another load than the run's.
    pub fn measured_label(&self) -> String {
        match &self.measured_at {
            None => "measured".into(),
            Some((name, kg)) => format!("measured ({name}, {kg} kg)"),
        }
    }
}

/// The landing, when the body (not the feet) met the ground first after the flight.
fn landing_note(s: &RunSummary) -> &'static str {
    match s.landing {
        Some(crate::rollout::Landing::Fell) => {
            "; landing: fell (another part of the body met the ground before the feet: no flight-time figures)"
        }
        _ => "",
    }
}

/// The human summary of a run, with the athlete's measured values beside the simulated ones.
pub fn human_summary(scene: &Scene, s: &RunSummary, x: &RunExtras) -> String {
    human_summary_of(scene, &Condition::default(), s, x)
}

/// [`human_summary`] of a run in `condition`: the header names what was overridden, and the
/// measured column says when its values are from another load.
pub fn human_summary_of(
    scene: &Scene,
    condition: &Condition,
    s: &RunSummary,
    x: &RunExtras,
) -> String {
    let measured = condition.measured_label();
    let w = measured.chars().count().max(10);
    let mut out = format!(
        "{} — model {}, contact {}, dt {} s, activation clock {}, hold {} s\n  outcome: {}{}{}\n  {:<34} {:>10} {:>w$}\n",
        condition.title(&scene.name),
        model_label(scene),
        scene.contact,
        scene.integration.dt_s,
        scene.activation.clock.name(),
        scene.hold_s,
        s.outcome.name(),
        match (&s.diverged_at, s.limit_violations.is_empty()) {
            (Some(d), _) => format!(
                " at t = {:.4} s ({}: {}, {:.3e})",
                d.t_s, d.body, d.quantity, d.value
            ),
            (None, true) => String::new(),
            (None, false) => format!(
                " (anatomical limits broken: {})",
                s.limit_violations.join(", ")
            ),
        },
        landing_note(s),
        "",
        "simulated",
        measured
    );
    for (label, sim, measured, prec, unit) in summary_rows(scene, s, x) {
        out.push_str(&format!(
            "  {label:<34} {:>10} {:>w$}  {unit}\n",
            opt(sim, prec),
            opt(measured, prec)
        ));
    }
    if let Some(m) = &scene.measurement {
        out.push_str(&format!("  (lab): {}\n", measurement_note(m)));
    }
    out.push_str(&format!(
        "  total mass {:.2} kg, {} steps\n",
        s.total_mass_kg, s.steps
    ));
    out
}

/// How the "(lab)" rows were measured, in a line: "sampled and filtered as the lab measured
/// the athlete: kinematics at 120 Hz, low-passed at 6 Hz (zero lag, order 2 × 2); GRF at
/// 960 Hz".
pub fn measurement_note(m: &Measurement) -> String {
    let channel = |c: &Sampling| match c.cutoff_hz {
        Some(fc) => format!(
            "at {} Hz, low-passed at {fc} Hz (zero lag, order {} × 2)",
            c.rate_hz, c.order
        ),
        None => format!("at {} Hz, unfiltered", c.rate_hz),
    };
    format!(
        "sampled and filtered as the lab measured the athlete: kinematics {}; GRF {}",
        channel(&m.kinematics),
        channel(&m.force)
    )
}

/// A line of the human summary: label, simulated value, measured value, decimals, unit
/// (angles and angular velocities in deg and deg/s, the rest SI).
pub type SummaryRow = (String, Option<f64>, Option<f64>, usize, &'static str);

/// The lines of the human summary (and of the report's table): simulated beside measured.
pub fn summary_rows(scene: &Scene, s: &RunSummary, x: &RunExtras) -> Vec<SummaryRow> {
    let t = &scene.targets;
    let angle = |j: Joint| s.angles_toe_off_rad.map(|a| deg(pick(&a, j)));
    let mut rows: Vec<SummaryRow> = vec![
        (
            "jump height (from take-off velocity)".into(),
            s.jump_height_m,
            t.jump_height_m,
            3,
            "m",
        ),
        (
            "jump height (from flight time)".into(),
            x.flight_height_m,
            None,
            3,
            "m",
        ),
        (
            "COM vertical velocity at toe-off".into(),
            s.com_vy_toe_off_m_s,
            t.com_vy_m_s,
            3,
            "m/s",
        ),
        (
            "hip vertical velocity at toe-off".into(),
            s.hip_vy_toe_off_m_s,
            t.hip_vy_m_s,
            3,
            "m/s",
        ),
        (
            "barbell vertical velocity at toe-off".into(),
            s.barbell_vy_toe_off_m_s,
            t.barbell_vy_m_s,
            3,
            "m/s",
        ),
        ("toe-off time".into(), s.toe_off_time_s, None, 4, "s"),
        (
            "hip angle at toe-off".into(),
            angle(Joint::Hip),
            t.hip_angle_deg,
            1,
            "deg",
        ),
        (
            "knee angle at toe-off".into(),
            angle(Joint::Knee),
            t.knee_angle_deg,
            1,
            "deg",
        ),
        (
            "ankle angle at toe-off".into(),
            angle(Joint::Ankle),
            t.ankle_angle_deg,
            1,
            "deg",
        ),
        (
            "propulsive phase".into(),
            s.propulsive_time_s,
            t.propulsive_s,
            3,
            "s",
        ),
        ("flight time".into(), x.flight_time_s, t.flight_s, 3, "s"),
        (
            "peak vertical GRF".into(),
            s.peak_grf_n,
            t.peak_grf_n,
            0,
            "N",
        ),
        (
            "time of peak GRF before toe-off".into(),
            s.time_of_peak_grf_before_toe_off_s,
            t.peak_grf_before_toe_off_s,
            3,
            "s",
        ),
    ];
    if scene.measured_grf.is_some() {
        rows.push((
            "GRF RMSE against the measured curve".into(),
            s.grf_rmse_n,
            None,
            1,
            "N",
        ));
    }
    rows.extend(joint_peak_rows(scene, s));
    rows.extend(measured_rows(scene, s));
    rows
}

/// With the scene's `measurement`, the values the scores compare, measured as the lab
/// measured the athlete (docs/model.md §10.2), beside the raw ones above.
fn measured_rows(scene: &Scene, s: &RunSummary) -> Vec<SummaryRow> {
    let Measured::On(m) = s.measured_as else {
        return Vec::new();
    };
    let t = &scene.targets;
    let targets = [t.hip_angle_deg, t.knee_angle_deg, t.ankle_angle_deg];
    let mut rows = Vec::with_capacity(7);
    for (j, target) in Joint::ALL.into_iter().zip(targets) {
        rows.push((
            format!("{} angle at toe-off (lab)", j.name()),
            m.map(|m| deg(pick(&m.angles_toe_off_rad, j))),
            target,
            1,
            "deg",
        ));
    }
    rows.push((
        "peak vertical GRF (lab)".into(),
        m.map(|m| m.peak_grf_n),
        t.peak_grf_n,
        0,
        "N",
    ));
    for j in Joint::ALL {
        rows.push((
            format!("peak {} angular velocity (lab)", j.name()),
            m.map(|m| deg(pick(&m.peak_omega_rad_s, j))),
            t.peak_omega_deg_s.map(|p| *p.get(j)),
            0,
            "deg/s",
        ));
    }
    rows
}

/// The per-joint peaks of the human summary: torque and power per joint, then angular
/// velocity per joint beside the measured one.
fn joint_peak_rows(scene: &Scene, s: &RunSummary) -> Vec<SummaryRow> {
    let t = &scene.targets;
    let mut rows = Vec::with_capacity(9);
    for j in Joint::ALL {
        let n = j.name();
        rows.push((
            format!("peak {n} torque"),
            s.peak_torque_nm.map(|v| pick(&v, j)),
            None,
            0,
            "N m",
        ));
        rows.push((
            format!("peak {n} power"),
            s.peak_power_w.map(|v| pick(&v, j)),
            None,
            0,
            "W",
        ));
    }
    for j in Joint::ALL {
        rows.push((
            format!("peak {} angular velocity", j.name()),
            s.peak_omega_rad_s.map(|v| deg(pick(&v, j))),
            t.peak_omega_deg_s.map(|p| *p.get(j)),
            0,
            "deg/s",
        ));
    }
    rows
}

/// One joint's value.
fn pick(v: &JointValues, j: Joint) -> f64 {
    match j {
        Joint::Hip => v.hip,
        Joint::Knee => v.knee,
        Joint::Ankle => v.ankle,
    }
}

/// One row of a contact comparison: the setting's name and its run summary.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ContactRun {
    /// Name of the contact setting.
    pub contact: String,
    /// The run's summary (the keys of `run --json`).
    #[serde(flatten)]
    pub summary: RunSummary,
}

/// The contact comparison as a table, one row per setting and the athlete's values last.
pub fn compare_table(scene: &Scene, runs: &[ContactRun]) -> String {
    compare_table_of(scene, &Condition::default(), runs)
}

/// [`compare_table`] in `condition`: the header names what was overridden, and the
/// athlete's row says when its values are from another load ("measured (0 kg)").
pub fn compare_table_of(scene: &Scene, condition: &Condition, runs: &[ContactRun]) -> String {
    let t = &scene.targets;
    let mut out = format!(
        "{} — model {:?}, dt {} s, activation clock {}, hold {} s\n",
        condition.title(&scene.name),
        scene.torque_model,
        scene.integration.dt_s,
        scene.activation.clock.name(),
        scene.hold_s
    );
    let with_rmse = scene.measured_grf.is_some();
    out.push_str(&format!(
        "{:<18} {:>10} {:>8} {:>8} {:>12} {:>10} {:>8} {:>8} {:>9}{}\n",
        "contact",
        "outcome",
        "h (m)",
        "peak GRF",
        "peak→toe-off",
        "push-off",
        "hip",
        "knee",
        "ankle",
        if with_rmse { "  GRF RMSE" } else { "" }
    ));
    let row = |name: &str,
               outcome: &str,
               h: Option<f64>,
               grf: Option<f64>,
               before: Option<f64>,
               push: Option<f64>,
               angles: [Option<f64>; 3],
               rmse: Option<f64>| {
        format!(
            "{:<18} {:>10} {:>8} {:>8} {:>12} {:>10} {:>8} {:>8} {:>9}{}\n",
            name,
            outcome,
            opt(h, 3),
            opt(grf, 0),
            opt(before, 3),
            opt(push, 3),
            opt(angles[0], 1),
            opt(angles[1], 1),
            opt(angles[2], 1),
            if with_rmse {
                format!(" {:>9}", opt(rmse, 1))
            } else {
                String::new()
            }
        )
    };
    out.push_str(&format!(
        "{:<18} {:>10} {:>8} {:>8} {:>12} {:>10} {:>8} {:>8} {:>9}{}\n",
        "",
        "",
        "m",
        "N",
        "s",
        "s",
        "deg",
        "deg",
        "deg",
        if with_rmse { "         N" } else { "" }
    ));
    for r in runs {
        let s = &r.summary;
        let a = s.angles_toe_off_rad;
        out.push_str(&row(
            &r.contact,
            s.outcome.name(),
            s.jump_height_m,
            s.peak_grf_n,
            s.time_of_peak_grf_before_toe_off_s,
            s.propulsive_time_s,
            [
                a.map(|a| deg(a.hip)),
                a.map(|a| deg(a.knee)),
                a.map(|a| deg(a.ankle)),
            ],
            s.grf_rmse_n,
        ));
    }
    let measured = match &condition.measured_at {
        None => "measured".to_string(),
        Some((_, kg)) => format!("measured ({kg} kg)"),
    };
    out.push_str(&row(
        &measured,
        "",
        t.jump_height_m,
        t.peak_grf_n,
        t.peak_grf_before_toe_off_s,
        t.propulsive_s,
        [t.hip_angle_deg, t.knee_angle_deg, t.ankle_angle_deg],
        None,
    ));
    out
}

/// The human report of `squatjump bench`. Rollouts stepped together in one world are timed
/// by group, so the spread is the groups' and a rollout's time is the group's mean.
pub fn bench_text(scene: &Scene, r: &crate::bench::BenchReport, until: &str, seed: u64) -> String {
    let timing = match (r.median_group_ms, r.group_ms_p10_p90) {
        (Some(median), Some([p10, p90])) => format!(
            "\x20 {:<20} {median:>10.2} ms median, {p10:.2}–{p90:.2} ms (10–90 %, {g} groups)\n\
             \x20 one rollout          {:>10.2} ms on average (its group's time / {k}), {:.0} steps on average\n",
            format!("one group of {}", r.rollouts_per_group),
            r.mean_rollout_ms,
            r.mean_steps,
            k = r.rollouts_per_group,
            g = r.groups,
        ),
        _ => format!(
            "\x20 one rollout          {:>10.2} ms median, {:.2}–{:.2} ms (10–90 %), {:.0} steps on average\n",
            r.median_rollout_ms,
            r.rollout_ms_p10_p90[0],
            r.rollout_ms_p10_p90[1],
            r.mean_steps,
        ),
    };
    format!(
        "{} — {} rollouts to {until} on {} thread(s), timings drawn with seed {seed}\n\
         \x20 dt {} s, {} substeps, toe extra iterations {} / {} (push-off / flight)\n\
         \x20 wall time            {:>10.3} s\n\
         \x20 rollouts per second  {:>10.1}\n\
         \x20 steps per second     {:>10.0}\n\
         \x20 µs per step          {:>10.2}  (one thread)\n\
         \x20 simulated s / wall s {:>10.2}\n\
         {timing}\
         \x20 speed-up over 2 s per rollout (original package): {:.0}x\n",
        scene.name,
        r.rollouts,
        r.threads,
        scene.integration.dt_s,
        scene.integration.solver_iterations,
        scene.integration.toe_extra_iterations.push_off,
        scene.integration.toe_extra_iterations.flight,
        r.wall_s,
        r.rollouts_per_s,
        r.steps_per_s,
        r.us_per_step,
        r.sim_s_per_wall_s,
        r.speedup_vs_original,
    )
}
