//! `squatjump one-rep-max`: the heaviest extra load the model lifts to standing.

use std::path::PathBuf;

use squatjump::predict::one_rep_max::{self, defaults};
use squatjump::search;
use squatjump::{output, Model, Override, RolloutOptions};

use super::args::{dash, one_on_stdout, SearchArgs};
use super::exit::RunFailed;
use super::out::{outln, report_text};
use super::progress::progress;

/// `squatjump one-rep-max`.
#[derive(clap::Args)]
pub(crate) struct OneRepMaxArgs {
    #[command(flatten)]
    search: SearchArgs,
    /// Standing: hip and knee within this many degrees of 180 deg.
    #[arg(long, default_value_t = defaults::ANGLE_TOL_DEG)]
    angle_tol_deg: f64,
    /// Standing: the barbell (the hip without one) at most this far below its height in
    /// upright standing (hip = knee = 180 deg, ankle 0, sole flat), m.
    #[arg(long, default_value_t = defaults::HEIGHT_TOL_M)]
    height_tol_m: f64,
    /// Standing also asks that the lift stop there: the COM's upward speed at standing small
    /// enough that it rises at most --height-tol-m more (v²/2g), not thrown up through standing
    /// into a hop. Off by default, as the source counted a lift; every lift reports its
    /// arrival either way.
    #[arg(long)]
    stop: bool,
    /// Bounds of the lift's ramp times, s (LO,HI; they replace the scene's
    /// `search_bounds`: a lift may activate more slowly than a jump).
    #[arg(long, value_delimiter = ',', num_args = 2, default_values_t = defaults::LIFT_RAMP_S)]
    lift_ramp_s: Vec<f64>,
    /// Bounds of the lift's knee and ankle onsets, s (LO,HI).
    #[arg(long, value_delimiter = ',', num_args = 2, default_values_t = defaults::LIFT_ONSET_S)]
    lift_onset_s: Vec<f64>,
    /// First load tried, kg.
    #[arg(long, default_value_t = defaults::START_KG)]
    start_kg: f64,
    /// Bracketing step, kg.
    #[arg(long, default_value_t = defaults::STEP_KG)]
    step_kg: f64,
    /// Bisect to this resolution, kg.
    #[arg(long, default_value_t = defaults::RESOLUTION_KG)]
    resolution_kg: f64,
    /// Heaviest load tried, kg.
    #[arg(long, default_value_t = defaults::MAX_KG)]
    max_kg: f64,
    /// End time of each lift, s (a lift not standing by then fails; `--set
    /// integration.end_s=...` overrides it too).
    #[arg(long, default_value_t = defaults::END_S)]
    end_s: f64,
    /// The posture mode: search the start posture (hip, knee, ankle) with the timings, within
    /// a half squat (--knee-deg, --knee-tol-deg), its centre of mass over the foot, instead of
    /// lifting from the scene's start posture.
    #[arg(long)]
    posture: bool,
    /// Posture mode: the half squat's knee angle, deg (default: the scene's `half_squat`,
    /// else 90).
    #[arg(long)]
    knee_deg: Option<f64>,
    /// Posture mode: how far the knee may be from --knee-deg, deg (default: the scene's
    /// `half_squat`, else 5).
    #[arg(long)]
    knee_tol_deg: Option<f64>,
    /// Submaximal lifts: search each joint's activation plateau (the level its ramp rises
    /// to) with the timings, from --plateau-min to full activation.
    #[arg(long)]
    submaximal: bool,
    /// Submaximal lifts: the lowest plateau searched (0 < LEVEL <= 1).
    #[arg(long, default_value_t = defaults::PLATEAU_MIN, value_name = "LEVEL")]
    plateau_min: f64,
    /// Search a load that fails up to N more times, from the same start with the next seeds,
    /// before it counts as failed.
    #[arg(long, default_value_t = 0, value_name = "N")]
    retries: usize,
    /// End each load's search at its first lift instead of spending its budget. With a small
    /// --step-kg and --sigma the climb follows one family of lifts upwards (continuation):
    /// `--step-kg 2 --sigma 0.03 --first-lift`.
    #[arg(long)]
    first_lift: bool,
    /// Write the per-step record of the heaviest lift to this CSV file (`-`: standard
    /// output).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
}

/// A `LO,HI` pair of bounds in s, with 0 <= LO < HI.
fn pair(v: &[f64], flag: &str) -> anyhow::Result<[f64; 2]> {
    anyhow::ensure!(
        v.len() == 2 && v.iter().all(|x| x.is_finite()) && 0.0 <= v[0] && v[0] < v[1],
        "{flag}: give LO,HI in s with 0 <= LO < HI"
    );
    Ok([v[0], v[1]])
}

/// The options of the study for the scene `sc`, checked.
fn options(
    a: &OneRepMaxArgs,
    sc: &squatjump::Scene,
) -> anyhow::Result<one_rep_max::OneRepMaxOptions> {
    let bounds = squatjump::scene::SearchBounds {
        ramp_s: pair(&a.lift_ramp_s, "--lift-ramp-s")?,
        onset_s: pair(&a.lift_onset_s, "--lift-onset-s")?,
    };
    anyhow::ensure!(bounds.ramp_s[0] > 0.0, "--lift-ramp-s: ramps must be > 0");
    anyhow::ensure!(
        a.search.scene.changes.load.is_none(),
        "--load does not apply to `one-rep-max`: see --start-kg"
    );
    let mut half_squat = search::HalfSquat::for_scene(sc);
    half_squat.knee_deg = a.knee_deg.unwrap_or(half_squat.knee_deg);
    half_squat.knee_tol_deg = a.knee_tol_deg.unwrap_or(half_squat.knee_tol_deg);
    let (knee, tol) = (half_squat.knee_deg, half_squat.knee_tol_deg);
    anyhow::ensure!(
        knee.is_finite() && tol.is_finite() && tol >= 0.0 && knee - tol > 0.0 && knee + tol < 180.0,
        "--knee-deg and --knee-tol-deg: the knee's range must lie inside 0-180 deg"
    );
    anyhow::ensure!(
        a.plateau_min > 0.0 && a.plateau_min <= 1.0,
        "--plateau-min: the lowest plateau must lie in (0, 1], got {}",
        a.plateau_min
    );
    anyhow::ensure!(
        a.angle_tol_deg >= 0.0 && a.height_tol_m >= 0.0,
        "--angle-tol-deg and --height-tol-m must be >= 0"
    );
    Ok(one_rep_max::OneRepMaxOptions {
        search: a.search.options(search::defaults::OPTIMIZE_COOLING)?,
        checkpoints: a.search.checkpoint_dirs(),
        standing: squatjump::rollout::Standing {
            angle_tol_rad: a.angle_tol_deg.to_radians(),
            height_tol_m: a.height_tol_m,
            stop: a.stop,
        },
        bounds,
        start_kg: a.start_kg,
        step_kg: a.step_kg,
        resolution_kg: a.resolution_kg,
        max_kg: a.max_kg,
        posture: a.posture.then_some(half_squat),
        submaximal: a.submaximal.then_some(a.plateau_min),
        retries: a.retries,
        first_lift: a.first_lift,
    })
}

/// Runs `squatjump one-rep-max`.
pub(crate) fn one_rep_max(a: &OneRepMaxArgs) -> anyhow::Result<()> {
    let search = &a.search;
    let text_to_stderr = one_on_stdout(
        &[
            (dash(&search.out), "--out -"),
            (dash(&a.csv), "--csv -"),
            (dash(&search.write_scene), "--write-scene -"),
        ],
        search.json,
    )?;
    let mut overrides = vec![Override::Set(format!("integration.end_s={:?}", a.end_s))];
    overrides.extend(search.scene.overrides());
    let sc = super::args::load(&search.scene.scene, &overrides)?;
    let options = options(a, &sc)?;
    let bar = progress(search.budget as u64, "evaluations");
    let (report, lift) = one_rep_max::run(&sc, &options, &|load, n, best| {
        bar.set_position(n as u64);
        bar.set_message(format!("{load} kg, best {best:.3}"));
    })?;
    bar.finish_and_clear();
    let json = serde_json::to_string_pretty(&report)?;
    if let Some(path) = &search.out {
        super::out::write_output(path, json.as_bytes())?;
    }
    if let (Some(path), Some(lift)) = (&a.csv, &lift) {
        super::out::write_output(path, &output::record_csv(&lift.record)?)?;
    }
    if let (Some(path), Some(kg), Some(t)) =
        (&search.write_scene, report.one_rep_max_kg, &report.timings)
    {
        let best = one_rep_max::lift_scene(&sc, kg, &options, t)?;
        super::out::write_output(path, squatjump::scene::to_ron(&best)?.as_bytes())?;
    }
    if search.json {
        outln!("{json}")?;
    } else {
        report_text(
            &output::predict::one_rep_max_text(&sc, &report),
            text_to_stderr,
        )?;
    }
    if a.csv.is_some() && lift.is_none() {
        eprintln!("note: no load was lifted, so no CSV was written");
    }
    if let Some(dir) = &search.report {
        one_rep_max_report(dir, &sc, &report, &options)?;
    }
    Ok(())
}

/// `one-rep-max --report DIR`: the lift of the heaviest load lifted (figure and plots).
pub(crate) fn one_rep_max_report(
    dir: &std::path::Path,
    sc: &squatjump::Scene,
    report: &one_rep_max::OneRepMaxReport,
    options: &one_rep_max::OneRepMaxOptions,
) -> anyhow::Result<()> {
    let (Some(kg), Some(t)) = (report.one_rep_max_kg, &report.timings) else {
        return Err(
            RunFailed("--report: no load was lifted, so there is nothing to show".into()).into(),
        );
    };
    let best_scene = one_rep_max::lift_scene(sc, kg, options, t)?;
    let lift = squatjump::rollout::simulate_with_poses(
        &Model::build(&best_scene),
        RolloutOptions {
            protocol: squatjump::Protocol::Lift(options.standing),
            ..RolloutOptions::default()
        },
    );
    output::report::write_report(
        dir,
        &output::report::Report {
            title: format!("{} — one-repetition maximum {kg} kg", sc.name),
            notes: vec![format!(
                "the lift of {kg} kg from the start posture to standing; {} loads failed",
                report.failed.len()
            )],
            runs: vec![output::report::ReportRun {
                label: "lift",
                scene: &best_scene,
                result: &lift,
            }],
            measured_grf: None,
            summary_json: serde_json::to_value(report)?,
            history: None,
            extra_charts: Vec::new(),
            measured_heading: None,
        },
    )?;
    Ok(())
}
