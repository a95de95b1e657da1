//! `squatjump match` and `squatjump optimize`: running a search and reporting its result,
//! and the search flags they share with `loads`, `one-rep-max` and `profile`.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use squatjump::predict;
use squatjump::search::{
    self, defaults, goal_name, Goal, Method, Part, ScoreTerm, SearchOptions, SearchReport,
};
use squatjump::{analysis, output, Model, RolloutOptions};

use super::args::{MethodArg, SearchArgs};
use super::exit::{require_jump, Internal};
use super::out::{outln, report_text};
use super::progress::phase_progress;

/// `squatjump match`.
#[derive(clap::Args)]
pub(crate) struct MatchArgs {
    #[command(flatten)]
    search: SearchArgs,
    /// Quantities to score (default: the scene's `match_score`): hip_angle,
    /// knee_angle, ankle_angle, hip_vy, com_vy, barbell_vy (at toe-off), and the push-off
    /// terms peak_grf, peak_grf_time (time of the peak before toe-off) and
    /// propulsive_time, each scaled by the scene's `match_scales`.
    #[arg(long, value_delimiter = ',')]
    score: Vec<String>,
}

/// `squatjump optimize`.
#[derive(clap::Args)]
pub(crate) struct OptimizeArgs {
    #[command(flatten)]
    search: SearchArgs,
    /// Also search the three initial activation levels (0.001 to 1).
    #[arg(long)]
    initial_activation: bool,
}

/// Runs `squatjump match`.
pub(crate) fn match_command(a: &MatchArgs) -> anyhow::Result<()> {
    let sc = a.search.scene.load()?;
    let terms = if a.score.is_empty() {
        sc.match_score.clone()
    } else {
        a.score
            .iter()
            .map(|n| {
                ScoreTerm::parse(n).ok_or_else(|| {
                    anyhow::anyhow!(
                        "--score: `{n}` is none of {}",
                        ScoreTerm::ALL.map(ScoreTerm::name).join(", ")
                    )
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?
    };
    search::check_targets(&sc, &terms)?;
    run_search(&sc, Goal::Match(terms), &a.search, false)
}

/// Runs `squatjump optimize`.
pub(crate) fn optimize(a: &OptimizeArgs) -> anyhow::Result<()> {
    let sc = a.search.scene.load()?;
    run_search(&sc, Goal::Optimize, &a.search, a.initial_activation)
}

impl SearchArgs {
    /// The search method of these flags; `default_cooling` is simulated annealing's cooling
    /// when `--sa-cooling` is not given, `threads` its lookahead without `--sa-lookahead`.
    pub(crate) fn method(&self, default_cooling: f64, threads: usize) -> Method {
        match self.method {
            MethodArg::Grid => Method::Grid {
                step: self.grid_step_ms,
                window: self.window_ms,
            },
            MethodArg::Sa => Method::Annealing {
                t0: self.sa_t0,
                cooling: self.sa_cooling.unwrap_or(default_cooling),
                per_variable: self.sa_per_variable,
                cycles: self
                    .sa_cycles
                    .unwrap_or_else(|| search::default_cycles(self.sa_per_variable)),
                t_min: self.sa_t_min,
                lookahead: self.sa_lookahead.unwrap_or(threads),
            },
            MethodArg::Cmaes => Method::Cmaes {
                population: Some(self.population),
                sigma: self.sigma,
            },
        }
    }

    /// The search options of these flags, without checkpoint or resume.
    pub(crate) fn options(&self, default_cooling: f64) -> anyhow::Result<SearchOptions> {
        anyhow::ensure!(self.budget > 0, "--budget must be at least 1");
        let threads = self
            .threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        anyhow::ensure!(threads > 0, "--threads must be at least 1");
        Ok(SearchOptions {
            method: self.method(default_cooling, threads),
            seed: self.seed,
            budget: self.budget,
            threads,
            checkpoint: None,
            resume: None,
            stop_after: self.stop_after,
            stop_at: None,
            cancel: None,
        })
    }

    /// `--checkpoint DIR` and `--resume DIR` of the per-load studies: one checkpoint file per
    /// load in the directory; resuming keeps saving to the resumed directory unless
    /// `--checkpoint` names another.
    pub(crate) fn checkpoint_dirs(&self) -> Option<predict::Checkpoints> {
        let dir = self.checkpoint.clone().or_else(|| self.resume.clone())?;
        Some(predict::Checkpoints {
            dir,
            every_s: self.checkpoint_every_s,
            resume_from: self.resume.clone(),
        })
    }
}

/// The scene with a goal's timing variables set from a result's `timings` (name -> value, s).
pub(crate) fn with_timings(
    scene: &squatjump::Scene,
    goal: &Goal,
    timings: &BTreeMap<String, f64>,
) -> anyhow::Result<squatjump::Scene> {
    let vars = search::variables(scene, goal, false);
    let x = vars
        .iter()
        .map(|v| {
            timings
                .get(&v.name)
                .copied()
                .ok_or_else(|| anyhow::anyhow!("the result has no `{}`", v.name))
        })
        .collect::<anyhow::Result<Vec<f64>>>()?;
    Ok(search::apply(scene, &vars, &x))
}

/// Runs the profile with a progress bar, after one line on stderr of what it may cost:
/// `after_search` holds the search's evaluations per second when a search ran first (the
/// line then estimates the time and names `--no-intervals`).
pub(crate) fn run_profile(
    sc: &squatjump::Scene,
    vars: &[search::Variable],
    goal: &Goal,
    (best_x, best_score): (&[f64], f64),
    options: &search::ProfileOptions,
    after_search: Option<f64>,
) -> anyhow::Result<search::ProfileResult> {
    let walks = 2 * options.only.as_ref().map_or(vars.len(), Vec::len);
    search::check_interval_budget(options.budget, walks)?;
    let most = walks * (options.budget / walks.max(1));
    let rest = match after_search {
        Some(rate) if rate > 0.0 => format!(
            " (about {:.0} s at the search's {rate:.0} evaluations/s); --no-intervals skips them",
            most as f64 / rate
        ),
        Some(_) => "; --no-intervals skips them".to_string(),
        None => String::new(),
    };
    eprintln!("intervals: {walks} walks, at most {most} evaluations{rest}");
    let bar = phase_progress("intervals", walks as u64, "walks");
    let r = search::profile(sc, vars, goal, best_x, best_score, options, &|n, _| {
        bar.set_position(n as u64)
    })?;
    bar.finish_and_clear();
    Ok(r)
}

/// Runs a search, its best run and its profile, and reports them (`match`, `optimize`).
pub(crate) fn run_search(
    sc: &squatjump::Scene,
    goal: Goal,
    a: &SearchArgs,
    initial_activation: bool,
) -> anyhow::Result<()> {
    let text_to_stderr = super::args::one_on_stdout(
        &[
            (super::args::dash(&a.out), "--out -"),
            (super::args::dash(&a.write_scene), "--write-scene -"),
        ],
        a.json,
    )?;
    let mut vars = search::variables(sc, &goal, initial_activation);
    if a.vary_foot_contact {
        if !sc.contact_model().is_hunt_crossley() {
            anyhow::bail!(
                "--vary-foot-contact: the scene's contact `{}` is not a Hunt–Crossley contact \
                 (try --contact hunt-crossley)",
                sc.contact
            );
        }
        vars.extend(search::foot_contact_variables(sc));
    }
    let mut options = a.options(defaults::cooling(&goal))?;
    if !a.no_intervals {
        // Refused before the search rather than after it.
        search::check_interval_budget(a.profile.interval_budget, 2 * vars.len())?;
    }
    options.resume = a
        .resume
        .as_deref()
        .map(search::Checkpoint::read)
        .transpose()?;
    options.checkpoint = a
        .checkpoint
        .clone()
        .or_else(|| a.resume.clone())
        .map(|p| (p, a.checkpoint_every_s));
    let bar = phase_progress("search", a.budget as u64, "evaluations");
    let result = search::search(sc, &vars, &goal, &options, &|n, best| {
        bar.set_position(n as u64);
        bar.set_message(format!("best {best:.4}"));
    })?;
    bar.finish_and_clear();
    let best_scene = search::apply(sc, &vars, &result.best_x);
    let best_model = Model::try_build(&best_scene).map_err(|e| Internal(e.to_string()))?;
    let best = squatjump::rollout::simulate_with_poses(&best_model, RolloutOptions::landing());
    let best_run = analysis::summarize_measured(&best, best_scene.measurement.as_ref());
    let profile = if a.no_intervals || result.interrupted {
        None
    } else {
        Some(run_profile(
            sc,
            &vars,
            &goal,
            (&result.best_x, result.best_score),
            &a.profile.options(a.seed, options.threads),
            Some(result.evaluations as f64 / result.wall_s.max(1e-9)),
        )?)
    };
    let report = SearchReport::new(sc, &goal, &vars, &options, &result, best_run, profile);
    let json = serde_json::to_string_pretty(&report)?;
    if let Some(path) = &a.out {
        super::out::write_output(path, json.as_bytes())?;
    }
    if let Some(path) = &a.write_scene {
        super::out::write_output(path, squatjump::scene::to_ron(&best_scene)?.as_bytes())?;
    }
    let best = BestRun {
        scene: &best_scene,
        result: &best,
    };
    if let Some(dir) = &a.report {
        write_search_report(dir, sc, &goal, &report, &best, &result)?;
    }
    if a.json {
        outln!("{json}")?;
    } else {
        let text = search_text(sc, &goal, &report, &vars, &best, options.threads);
        report_text(&text, text_to_stderr)?;
    }
    if !result.interrupted {
        require_jump(
            &format!("the best timings found for {}", sc.name),
            &report.best_run,
        )?;
    }
    Ok(())
}

/// The best point's scene and its run to landing.
struct BestRun<'a> {
    scene: &'a squatjump::Scene,
    result: &'a squatjump::RolloutResult,
}

/// `--report DIR` of a search: the best run's plots and figure, and the convergence curve.
fn write_search_report(
    dir: &std::path::Path,
    sc: &squatjump::Scene,
    goal: &Goal,
    report: &SearchReport,
    best: &BestRun,
    result: &search::SearchResult,
) -> anyhow::Result<()> {
    let measured = squatjump::scene::load_measured_grf(best.scene)?;
    let what = goal_name(goal);
    let mut notes = vec![format!(
        "{} by {}, seed {}: {} evaluations, best score {:.4}",
        what, report.method, report.seed, report.evaluations, report.best_score
    )];
    notes.extend(
        report
            .best_variables
            .iter()
            .map(|(k, v)| format!("{k} = {v:.4}")),
    );
    let score = match goal {
        Goal::Match(_) => "deg",
        Goal::Optimize => "-h in cm",
        Goal::Lift(_) => "deg / cm from standing",
    };
    output::report::write_report(
        dir,
        &output::report::Report {
            title: format!("{} — {what}, best run", sc.name),
            notes,
            runs: vec![output::report::ReportRun {
                label: "best",
                scene: best.scene,
                result: best.result,
            }],
            measured_grf: measured.as_ref(),
            summary_json: serde_json::to_value(report)?,
            history: Some(output::report::Convergence {
                history: &result.history,
                evaluations: result.evaluations,
                score: score.to_string(),
            }),
            extra_charts: Vec::new(),
            measured_heading: None,
        },
    )?;
    Ok(())
}

/// The human summary of a search: the method, the effort, the best point, its intervals
/// and its run.
fn search_text(
    sc: &squatjump::Scene,
    goal: &Goal,
    report: &SearchReport,
    vars: &[search::Variable],
    best: &BestRun,
    threads: usize,
) -> String {
    let mut text = String::new();
    let kind = match goal {
        Goal::Match(_) => "matching (score in deg-equivalents, docs/model.md §10)",
        Goal::Optimize => {
            "jump-height optimisation (score: -h in cm, 10 cm off per limit violation)"
        }
        Goal::Lift(_) => "lift (distance from standing, docs/model.md §13)",
    };
    let _ = writeln!(
        text,
        "{} — {kind} by {}, seed {}{}",
        sc.name,
        report.method,
        report.seed,
        if report.interrupted {
            " (interrupted: resume from the checkpoint)"
        } else {
            ""
        }
    );
    let _ = writeln!(
        text,
        "  {} evaluations ({} rollouts) in {:.2} s, {:.0} evaluations/s, {threads} thread(s)",
        report.evaluations, report.rollouts, report.wall_s, report.evaluations_per_s
    );
    let _ = writeln!(text, "  best score {:.4}", report.best_score);
    for v in vars {
        let x = report.best_variables[&v.name];
        let (shown, unit) = v.part.shown(x);
        let bound = match report.variables_at_bounds.get(&v.name) {
            Some(b) => {
                let limit = if *b == "lower" { v.lo } else { v.hi };
                let at = match v.part {
                    Part::FootStiffnessLog10 | Part::ToeStiffnessLog10 => format!("{limit:.3}"),
                    p if p.is_level() || p.is_foot_contact() => format!("{limit:.3}"),
                    _ => format!("{:.1}", v.part.shown(limit).0),
                };
                format!("  (at its {b} bound, {at})")
            }
            None => String::new(),
        };
        let _ = match v.part {
            Part::FootStiffnessLog10 | Part::ToeStiffnessLog10 => {
                writeln!(
                    text,
                    "  {:<16} {:>8.3}: {shown:.4e}{unit}{bound}",
                    v.name, x
                )
            }
            p if p.is_level() || p.is_foot_contact() => {
                writeln!(text, "  {:<16} {:>8.3}{unit}{bound}", v.name, x)
            }
            _ => writeln!(text, "  {:<16} {shown:>8.1}{unit}{bound}", v.name),
        };
    }
    if let Some(p) = &report.profile {
        text.push_str(&output::intervals_text(p, vars));
    }
    text.push_str(&output::human_summary(
        best.scene,
        &report.best_run,
        &analysis::extras(best.result),
    ));
    text
}
