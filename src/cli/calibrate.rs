//! `squatjump calibrate`: one subject for several conditions (docs/model.md §20), its report
//! and the calibrated subject and scenes it writes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use squatjump::search::calibrate::{
    load_calibration, Calibration, CalibrationReport, IntervalOptions,
};
use squatjump::search::{self, defaults, Method, ScoreTerm, SearchOptions};

use super::args::{MethodArg, OverrideArgs};
use super::out::{outln, report_text, write_output};
use super::progress::phase_progress;

/// The calibration file `calibrate` reads when none is given.
pub(crate) const DEFAULT_CALIBRATION: &str = "scenes/athlete/setup/calibration.ron";

/// `squatjump calibrate`.
#[derive(clap::Args)]
pub(crate) struct CalibrateArgs {
    /// Scene files to calibrate together (default: the calibration file's conditions).
    scenes: Vec<PathBuf>,
    /// The calibration file (RON): the conditions, the shared parameters and their bounds.
    #[arg(long, value_name = "FILE", default_value = DEFAULT_CALIBRATION)]
    calibration: PathBuf,
    #[command(flatten)]
    changes: OverrideArgs,
    /// Quantities every condition scores (default: each condition's, from the calibration
    /// file), as `match --score` names them.
    #[arg(long, value_delimiter = ',')]
    score: Vec<String>,
    /// Search method (cmaes or sa; a grid over every condition at once is refused).
    #[arg(long, value_enum, default_value = "cmaes")]
    method: MethodArg,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Most evaluations (candidates; each simulates every condition).
    #[arg(long, default_value_t = 3000)]
    budget: usize,
    /// Threads (default: the machine's cores). The result does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// CMA-ES: population size.
    #[arg(long, default_value_t = defaults::POPULATION)]
    population: usize,
    /// CMA-ES: initial step size, as a fraction of each range.
    #[arg(long, default_value_t = defaults::SIGMA)]
    sigma: f64,
    /// Print one JSON object instead of the human summary.
    #[arg(long)]
    json: bool,
    /// Also write the JSON result to this file (`-`: standard output).
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Write the calibrated subject file and one scene per condition, referring to it, into
    /// this directory (each file atomically).
    #[arg(long, value_name = "DIR")]
    write: Option<PathBuf>,
    /// Write a report directory: one folder per condition with its best run's plots, stick
    /// figure and report.html (summary.json is its part of the result), and the convergence
    /// curve; calibration.json beside them is the whole result.
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
    /// Save the search state to this file (atomically, every --checkpoint-every-s).
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// Seconds between checkpoint saves.
    #[arg(long, default_value_t = 2.0)]
    checkpoint_every_s: f64,
    /// Continue the calibration saved in this checkpoint (and keep saving to it unless
    /// --checkpoint names another file).
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
    /// Skip the intervals of how well each shared parameter is known, walked after the
    /// search (each step of a walk re-optimises every condition's timings).
    #[arg(long)]
    no_intervals: bool,
    /// Intervals: the score tolerance above the best (deg-equivalents).
    #[arg(long, default_value_t = defaults::INTERVAL_TOLERANCE)]
    interval_tol: f64,
    /// Intervals: evaluations of each condition's re-optimisation at each step (CMA-ES).
    #[arg(long, default_value_t = defaults::PROFILE_BUDGET)]
    profile_budget: usize,
    /// Stop after this many evaluations as if interrupted, saving the checkpoint (for tests).
    #[arg(long, hide = true)]
    stop_after: Option<usize>,
}

/// Runs `squatjump calibrate`.
pub(crate) fn calibrate(a: &CalibrateArgs) -> anyhow::Result<()> {
    let text_to_stderr =
        super::args::one_on_stdout(&[(super::args::dash(&a.out), "--out -")], a.json)?;
    let terms = (a.score.iter())
        .map(|n| {
            ScoreTerm::parse(n).ok_or_else(|| {
                anyhow::anyhow!(
                    "--score: `{n}` is none of {}",
                    ScoreTerm::ALL.map(ScoreTerm::name).join(", ")
                )
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let cal = load_calibration(&a.calibration, &a.scenes, &a.changes.overrides(), &terms)?;
    for c in &cal.conditions {
        super::args::check_generators(&c.scene, &c.file)?;
    }
    let options = options(a)?;
    let bar = phase_progress("calibrate", a.budget as u64, "candidates");
    let result = search::calibrate::calibrate(&cal, &options, &|n, best| {
        bar.set_position(n as u64);
        bar.set_message(format!("best {best:.4}"));
    })?;
    bar.finish_and_clear();
    let mut report = cal.report(&options, &result)?;
    if !a.no_intervals && !result.interrupted {
        eprintln!(
            "intervals: {} shared parameter(s), each step re-optimising {} conditions' timings \
             ({} evaluations each); --no-intervals skips them",
            cal.shared.len(),
            cal.conditions.len(),
            a.profile_budget
        );
        let interval_options = IntervalOptions {
            tolerance: a.interval_tol,
            max_steps: 20,
            inner_budget: a.profile_budget,
            seed: a.seed,
            threads: options.threads,
        };
        report.shared_intervals = Some(search::calibrate::shared_intervals(
            &cal,
            &result.best_x,
            result.best_score,
            &interval_options,
        )?);
    }
    let json = serde_json::to_string_pretty(&report)?;
    if let Some(path) = &a.out {
        write_output(path, json.as_bytes())?;
    }
    if let Some(dir) = &a.write {
        write_calibrated(dir, &cal, &result.best_x, a)?;
    }
    if let Some(dir) = &a.report {
        write_calibration_report(dir, &cal, &report, &result)?;
    }
    if a.json {
        outln!("{json}")?;
    } else {
        report_text(
            &calibration_text(&cal, &report, options.threads),
            text_to_stderr,
        )?;
    }
    Ok(())
}

fn options(a: &CalibrateArgs) -> anyhow::Result<SearchOptions> {
    anyhow::ensure!(a.budget > 0, "--budget must be at least 1");
    let threads = a
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    anyhow::ensure!(threads > 0, "--threads must be at least 1");
    let method = match a.method {
        MethodArg::Cmaes => Method::Cmaes {
            population: Some(a.population),
            sigma: a.sigma,
        },
        MethodArg::Sa => Method::Annealing {
            t0: defaults::T0,
            cooling: defaults::cooling(&search::Goal::Match(Vec::new())),
            per_variable: defaults::PER_VARIABLE,
            cycles: search::default_cycles(defaults::PER_VARIABLE),
            t_min: defaults::T_MIN,
            lookahead: threads,
        },
        MethodArg::Grid => anyhow::bail!("--method grid: a calibration searches by cmaes or sa"),
    };
    Ok(SearchOptions {
        method,
        seed: a.seed,
        budget: a.budget,
        threads,
        checkpoint: a
            .checkpoint
            .clone()
            .or_else(|| a.resume.clone())
            .map(|p| (p, a.checkpoint_every_s)),
        resume: a
            .resume
            .as_deref()
            .map(search::Checkpoint::read)
            .transpose()?,
        stop_after: a.stop_after,
        stop_at: None,
        cancel: None,
    })
}

/// Writes the calibrated subject file and each condition's scene into `dir`.
fn write_calibrated(
    dir: &Path,
    cal: &Calibration,
    x: &[f64],
    a: &CalibrateArgs,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)
        .map_err(|e| anyhow::anyhow!("--write {}: cannot create it: {e}", dir.display()))?;
    let scenes = cal.scenes(x)?;
    let header = format!(
        "// Written by `squatjump calibrate --calibration {} --seed {} --budget {}`\n\
         // (docs/model.md §20). Every condition of the calibration refers to this subject.\n",
        a.calibration.display(),
        a.seed,
        a.budget
    );
    let subject = squatjump::scene::subject_to_ron(&scenes[0].subject)?;
    write_output(
        &dir.join(&cal.subject_file),
        format!("{header}{subject}\n").as_bytes(),
    )?;
    for (c, scene) in cal.conditions.iter().zip(&scenes) {
        let name = c.file.file_name().map_or_else(
            || PathBuf::from(format!("{}.ron", scene.name)),
            PathBuf::from,
        );
        let text = squatjump::scene::to_ron_with_subject_file(scene, &cal.subject_file)?;
        write_output(&dir.join(name), format!("{header}{text}\n").as_bytes())?;
    }
    Ok(())
}

/// `--report DIR`: a report folder per condition, and the whole result beside them.
fn write_calibration_report(
    dir: &Path,
    cal: &Calibration,
    report: &CalibrationReport,
    result: &search::SearchResult,
) -> anyhow::Result<()> {
    use squatjump::output::report::{write_report, Convergence, Report, ReportRun};
    std::fs::create_dir_all(dir)
        .map_err(|e| anyhow::anyhow!("--report {}: cannot create it: {e}", dir.display()))?;
    let scenes = cal.scenes(&result.best_x)?;
    let shared: Vec<String> = (report.shared.iter())
        .map(|(k, v)| format!("{k} = {v:.5e}"))
        .collect();
    for ((c, scene), r) in cal.conditions.iter().zip(&scenes).zip(&report.conditions) {
        let model =
            squatjump::Model::try_build(scene).map_err(|e| super::exit::Internal(e.to_string()))?;
        let run =
            squatjump::rollout::simulate_with_poses(&model, squatjump::RolloutOptions::landing());
        let measured = squatjump::scene::load_measured_grf(scene)?;
        let mut notes = vec![
            format!(
                "calibration {} by {}, seed {}: {} candidates, RMS score {:.4}",
                report.calibration, report.method, report.seed, report.evaluations, report.score
            ),
            format!(
                "{}: score {:.4}, toe-off terms {:.4}",
                r.name, r.score, r.toe_off_score
            ),
        ];
        notes.extend(shared.iter().cloned());
        notes.extend((r.variables.iter()).map(|(k, v)| format!("{k} = {:.1} ms", v * 1e3)));
        let stem = c
            .file
            .file_stem()
            .map_or_else(|| r.name.clone(), |s| s.to_string_lossy().into_owned());
        write_report(
            &dir.join(stem),
            &Report {
                title: format!("{} — calibrated athlete, best run", r.name),
                notes,
                runs: vec![ReportRun {
                    label: "calibrated",
                    scene,
                    result: &run,
                }],
                measured_grf: measured.as_ref(),
                summary_json: serde_json::to_value(r)?,
                history: Some(Convergence {
                    history: &result.history,
                    evaluations: result.evaluations,
                    score: "RMS of the conditions' scores, deg".into(),
                }),
                extra_charts: Vec::new(),
                measured_heading: None,
            },
        )?;
    }
    write_output(
        &dir.join("calibration.json"),
        serde_json::to_string_pretty(report)?.as_bytes(),
    )?;
    Ok(())
}

/// The human summary of a calibration.
fn calibration_text(cal: &Calibration, r: &CalibrationReport, threads: usize) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "calibration {} — {} conditions by {}, seed {}{}",
        r.calibration,
        r.conditions.len(),
        r.method,
        r.seed,
        if r.interrupted {
            " (interrupted: resume from the checkpoint)"
        } else {
            ""
        }
    );
    let _ = writeln!(
        t,
        "  {} candidates in {:.1} s, {:.1} candidates/s, {threads} thread(s)",
        r.evaluations, r.wall_s, r.evaluations_per_s
    );
    let _ = writeln!(t, "  score (RMS of the conditions' scores) {:.4}", r.score);
    let _ = writeln!(t, "shared parameters:");
    for s in &cal.shared {
        let v = r.shared[&s.path];
        let bound = r
            .variables_at_bounds
            .get(&s.path)
            .map_or(String::new(), |b| format!("  (at its {b} bound)"));
        let _ = writeln!(
            t,
            "  {:<44} {v:>12.5e}  in [{:e}, {:e}]{bound}",
            s.path, s.lo, s.hi
        );
        if let Some(i) = r.shared_intervals.as_ref().and_then(|m| m.get(&s.path)) {
            let [lo, hi] = i.timings_reoptimised;
            let [flo, fhi] = i.others_fixed;
            let _ = writeln!(
                t,
                "    within the tolerance: {}{lo:.4e} to {}{hi:.4e} with the timings \
                 re-optimised, {flo:.4e} to {fhi:.4e} with all else held",
                if i.open[0] { "≤ " } else { "" },
                if i.open[1] { "≥ " } else { "" },
            );
        }
    }
    for c in &r.conditions {
        let _ = writeln!(
            t,
            "{}: score {:.3}, toe-off terms {:.3} (every toe-off target: {:.3})",
            c.name, c.score, c.toe_off_score, c.toe_off_score_all_targets
        );
        for term in &c.terms {
            let show = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.3}"));
            let _ = writeln!(
                t,
                "  {:<16} {:>10} (athlete {:>9}){}",
                term.term,
                show(term.simulated),
                show(term.target),
                if term.scored { "" } else { "  not scored" }
            );
        }
        let timings: Vec<String> = (c.variables.iter())
            .map(|(k, v)| format!("{k} {:.1} ms", v * 1e3))
            .collect();
        let _ = writeln!(t, "  timings: {}", timings.join(", "));
        for (name, b) in &r.variables_at_bounds {
            if let Some(v) = name.strip_prefix(&format!("{}.", c.name)) {
                let _ = writeln!(t, "  {v} is at its {b} bound");
            }
        }
        if let Some(w) = c.best_run.peak_omega_rad_s {
            let _ = writeln!(
                t,
                "  peak joint speeds {:.0}/{:.0}/{:.0} deg/s (hip/knee/ankle)",
                w.hip.to_degrees(),
                w.knee.to_degrees(),
                w.ankle.to_degrees()
            );
        }
    }
    t
}
