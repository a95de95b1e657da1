//! The `squatjump` command line: a thin layer over the library.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use rayon::prelude::*;

use squatjump::predict::{self, loads, one_rep_max};
use squatjump::scene::TorqueModel;
use squatjump::search::{self, Goal, Method, ScoreTerm, SearchOptions};
use squatjump::{analysis, bench, output, Model, Override, RolloutOptions, StopAt};

mod cli_fit;

#[derive(Parser)]
#[command(
    name = "squatjump",
    version,
    about = "Torque-driven squat-jump simulator on rapier2d"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum ModelArg {
    A,
    B,
}

/// Changes to the scene without editing it.
#[derive(clap::Args)]
struct SceneArgs {
    /// The scene file (RON).
    scene: PathBuf,
    /// Use this subject file instead of the scene's subject (e.g. one built by
    /// `squatjump subject`, or scenes/subject_athlete_toe_deg.ron, the toe read in N m/deg, with
    /// `--dt 0.00015`).
    #[arg(long, value_name = "FILE")]
    subject: Option<PathBuf>,
    /// Time step, s.
    #[arg(long)]
    dt: Option<f64>,
    /// Torque-generator model.
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
    /// Extra barbell load, kg (docs/model.md §4 and §15; 0 removes the barbell).
    #[arg(long)]
    load: Option<f64>,
    /// Contact setting, by name (a key of the scene's `contact_settings`).
    #[arg(long)]
    contact: Option<String>,
    /// Any scene value: a dotted path and a RON value, e.g. `integration.end_s=1.2`.
    /// Repeatable; applied after the other overrides, in order.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
}

impl SceneArgs {
    fn overrides(&self) -> Vec<Override> {
        let mut o = Vec::new();
        // The time step first: a stiffer subject may need the smaller step to be valid.
        if let Some(dt) = self.dt {
            o.push(Override::Dt(dt));
        }
        if let Some(path) = &self.subject {
            o.push(Override::Subject(path.clone()));
        }
        if let Some(m) = self.model {
            o.push(Override::Model(match m {
                ModelArg::A => TorqueModel::A,
                ModelArg::B => TorqueModel::B,
            }));
        }
        if let Some(l) = self.load {
            o.push(Override::Load(l));
        }
        if let Some(c) = &self.contact {
            o.push(Override::Contact(c.clone()));
        }
        o.extend(self.set.iter().cloned().map(Override::Set));
        o
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum Until {
    /// Stop each rollout at toe-off (what searches need).
    ToeOff,
    /// Continue through the flight to landing.
    Landing,
    /// Run to the scene's end time.
    End,
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    /// Every point of a grid (exhaustive).
    Grid,
    /// Simulated annealing (docs/model.md §10's original method).
    Sa,
    /// CMA-ES.
    Cmaes,
}

/// Settings shared by `match` and `optimize`.
#[derive(clap::Args)]
struct SearchArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Search method.
    #[arg(long, value_enum, default_value = "cmaes")]
    method: MethodArg,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Most evaluations (objective calls). CMA-ES stops at the first generation boundary at
    /// or past it, so it may evaluate up to one generation (`--population`) more.
    #[arg(long, default_value_t = 20_000)]
    budget: usize,
    /// Threads (default: the machine's cores). The result does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Print one JSON object instead of the human summary.
    #[arg(long)]
    json: bool,
    /// Also write the JSON result to this file.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Write the scene with the best timings found, runnable with `squatjump run`.
    #[arg(long, value_name = "FILE")]
    write_scene: Option<PathBuf>,
    /// Save the search state to this file (atomically, every --checkpoint-every-s).
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// Write a report directory: plots (SVG, PNG), report.html with the stick figure,
    /// summary.json, the best run's CSV and the convergence curve.
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
    /// Seconds between checkpoint saves.
    #[arg(long, default_value_t = 2.0)]
    checkpoint_every_s: f64,
    /// Continue the search saved in this checkpoint (and keep saving to it unless
    /// --checkpoint names another file).
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
    /// Stop after this many evaluations as if interrupted, saving the checkpoint (for tests).
    #[arg(long, hide = true)]
    stop_after: Option<usize>,
    /// Grid: step, ms.
    #[arg(long, default_value_t = 1)]
    grid_step_ms: u32,
    /// Grid: only within this many ms of the scene's timings (default: the whole bounds).
    #[arg(long)]
    window_ms: Option<u32>,
    /// Simulated annealing: initial temperature.
    #[arg(long, default_value_t = 10.0)]
    sa_t0: f64,
    /// Simulated annealing: cooling fraction per temperature (default 0.1 for match, 0.2
    /// for optimize).
    #[arg(long)]
    sa_cooling: Option<f64>,
    /// Simulated annealing: candidates per variable and temperature.
    #[arg(long, default_value_t = 50)]
    sa_per_variable: usize,
    /// Simulated annealing: stop below this temperature.
    #[arg(long, default_value_t = 0.01)]
    sa_t_min: f64,
    /// CMA-ES: population size. The toe-off score is rugged (toe-off falls on whole steps),
    /// and a population of 24 beats the textbook 4 + 3 ln n = 8 on it (README).
    #[arg(long, default_value_t = 24)]
    population: usize,
    /// CMA-ES: initial step size, as a fraction of each range.
    #[arg(long, default_value_t = 0.3)]
    sigma: f64,
    /// Skip the intervals of how well each variable is determined (they cost about as much
    /// as the search).
    #[arg(long)]
    no_intervals: bool,
    #[command(flatten)]
    profile: ProfileArgs,
}

/// How the intervals around a best point are found.
#[derive(clap::Args)]
struct ProfileArgs {
    /// Intervals: the score tolerance above the best (score units: deg-equivalents for
    /// `match`, cm of jump height for `optimize`).
    #[arg(long, default_value_t = 0.5)]
    interval_tol: f64,
    /// Intervals: step of the profile walk, ms (the edge is then bisected to 1 ms).
    #[arg(long, default_value_t = 8)]
    profile_step_ms: u32,
    /// Intervals: evaluations of each re-optimisation of the other variables (CMA-ES).
    #[arg(long, default_value_t = 80)]
    profile_budget: usize,
    /// Intervals: farthest distance walked from the best value, ms (default: the bounds).
    #[arg(long)]
    profile_span_ms: Option<f64>,
}

impl ProfileArgs {
    fn options(&self, seed: u64, threads: usize) -> search::ProfileOptions {
        search::ProfileOptions {
            tolerance: self.interval_tol,
            step: self.profile_step_ms,
            inner_budget: self.profile_budget,
            span: self.profile_span_ms.map(|ms| ms * 1e-3),
            only: None,
            seed,
            threads,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Find the activation timings whose toe-off matches the measured one (docs/model.md §10).
    Match {
        #[command(flatten)]
        search: SearchArgs,
        /// Quantities to score (default: the scene's `match_score`): hip_angle,
        /// knee_angle, ankle_angle, hip_vy, com_vy, barbell_vy (at toe-off), and the push-off
        /// terms peak_grf, peak_grf_time (time of the peak before toe-off) and
        /// propulsive_time, each scaled by the scene's `match_scales`.
        #[arg(long, value_delimiter = ',')]
        score: Vec<String>,
    },
    /// Find the activation timings that maximise the jump height (docs/model.md §11).
    Optimize {
        #[command(flatten)]
        search: SearchArgs,
        /// Also search the three initial activation levels (0.001 to 1).
        #[arg(long)]
        initial_activation: bool,
    },
    /// Optimise the jump height at each extra load and fit H = b0 + b1 * load (docs/model.md
    /// §12): the load at which the model can no longer leave the ground. The search flags are
    /// those of `optimize`, per load (each load's seed derives from --seed and the load);
    /// loads run in parallel. --checkpoint and --resume name a DIRECTORY holding one
    /// checkpoint per load.
    Loads {
        #[command(flatten)]
        search: SearchArgs,
        /// Extra loads, kg, comma-separated (0: no barbell; mass and inertia from
        /// docs/model.md §4 and §15).
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "0,10,15,20,25,30,35,40,45,50,55"
        )]
        loads: Vec<f64>,
    },
    /// The heaviest extra load the model lifts from the scene's start posture to standing
    /// with no flight phase (docs/model.md §13; half-squat one-repetition maximum). Each load's
    /// timings are searched (the search flags, per load; each load's seed derives from --seed
    /// and the load); the load is bracketed in --step-kg steps from --start-kg, then bisected
    /// to --resolution-kg. --checkpoint and --resume name a DIRECTORY holding one checkpoint
    /// per load; --write-scene writes the scene of the heaviest lift.
    OneRepMax {
        #[command(flatten)]
        search: SearchArgs,
        /// Standing: hip and knee within this many degrees of 180 deg.
        #[arg(long, default_value_t = 5.0)]
        angle_tol_deg: f64,
        /// Standing: the barbell (the hip without one) at most this far below its height in
        /// upright standing (hip = knee = 180 deg, ankle 0, sole flat), m.
        #[arg(long, default_value_t = 0.02)]
        height_tol_m: f64,
        /// Bounds of the lift's ramp times, s (LO,HI; they replace the scene's
        /// `search_bounds`: a lift may activate more slowly than a jump).
        #[arg(long, value_delimiter = ',', num_args = 2, default_values_t = [0.09, 1.5])]
        lift_ramp_s: Vec<f64>,
        /// Bounds of the lift's knee and ankle onsets, s (LO,HI).
        #[arg(long, value_delimiter = ',', num_args = 2, default_values_t = [0.0, 0.8])]
        lift_onset_s: Vec<f64>,
        /// First load tried, kg.
        #[arg(long, default_value_t = 100.0)]
        start_kg: f64,
        /// Bracketing step, kg.
        #[arg(long, default_value_t = 20.0)]
        step_kg: f64,
        /// Bisect to this resolution, kg.
        #[arg(long, default_value_t = 1.0)]
        resolution_kg: f64,
        /// Heaviest load tried, kg.
        #[arg(long, default_value_t = 400.0)]
        max_kg: f64,
        /// End time of each lift, s (a lift not standing by then fails; `--set
        /// integration.end_s=...` overrides it too).
        #[arg(long, default_value_t = 3.0)]
        end_s: f64,
        /// Write the per-step record of the heaviest lift to this CSV file.
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
    },
    /// How well the timings of a `match` or `optimize` result are determined: for each
    /// variable, the interval around the best value inside which the score stays within
    /// --interval-tol of the best, with the others held fixed and with them re-optimised.
    Profile {
        #[command(flatten)]
        scene: SceneArgs,
        /// The JSON result of `match` or `optimize` (`--out FILE` or `--json`).
        #[arg(long, value_name = "RESULT.json")]
        timings_from: PathBuf,
        #[command(flatten)]
        profile: ProfileArgs,
        /// Seed of the re-optimisations.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Threads (default: the machine's cores). The result does not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Print one JSON object instead of the human summary.
        #[arg(long)]
        json: bool,
    },
    /// Measure rollout throughput: N rollouts with activation timings drawn by seed inside
    /// the scene's search bounds, on T threads.
    Bench {
        #[command(flatten)]
        scene: SceneArgs,
        /// Number of rollouts.
        #[arg(long, default_value_t = 256)]
        rollouts: usize,
        /// Threads (default: the machine's cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Where each rollout stops.
        #[arg(long, value_enum, default_value = "toe-off")]
        until: Until,
        /// Seed of the drawn timings.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Print one JSON object instead of the human report.
        #[arg(long)]
        json: bool,
    },
    /// Run a scene once per contact setting (in parallel) and compare the force plate and
    /// the jump side by side. `--contact` takes a comma-separated list here (default: every
    /// setting of the scene).
    Compare {
        #[command(flatten)]
        scene: SceneArgs,
        /// Print a JSON array of `run --json` objects, each with a `contact` key.
        #[arg(long)]
        json: bool,
        /// Write a report directory with the settings overlaid on each plot, a stick figure
        /// per setting, summary.json and one CSV per setting.
        #[arg(long, value_name = "DIR")]
        report: Option<PathBuf>,
    },
    /// Fit a torque generator to dynamometer points (docs/model.md §14): a CSV with a header
    /// row and the columns angle_rad, velocity_rad_s, torque_nm (one leg). Model B by
    /// simulated annealing and CMA-ES on the weighted cost, Model A by bounded least squares.
    FitTorque(Box<cli_fit::FitArgs>),
    /// Build a subject file from body mass and segment lengths (docs/model.md §15).
    Subject(Box<cli_fit::SubjectArgs>),
    /// Run one squat jump and print its summary.
    Run {
        #[command(flatten)]
        scene: SceneArgs,
        /// Print one JSON object instead of the human summary.
        #[arg(long)]
        json: bool,
        /// Write the per-step record to this CSV file (and FILE.json beside it: the scene's
        /// settings, activation clock included, and the summary).
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
        /// Write the per-step record as an OpenSim storage file (.sto; angles in rad).
        #[arg(long, value_name = "FILE")]
        sto: Option<PathBuf>,
        /// Write a report directory: plots (SVG, PNG), report.html (summary table, plots,
        /// animated stick figure; open it in a browser), summary.json and record.csv.
        #[arg(long, value_name = "DIR")]
        report: Option<PathBuf>,
    },
}

fn until_name(u: Until) -> &'static str {
    match u {
        Until::ToeOff => "toe-off",
        Until::Landing => "landing",
        Until::End => "end",
    }
}

/// A progress bar on stderr when it is a terminal; hidden otherwise (CI, pipes).
fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
        "{{bar:40}} {{pos}}/{{len}} {what} {{per_sec}} eta {{eta}}"
    )) {
        bar.set_style(style);
    }
    bar
}

/// Rollouts that continue through the flight to landing (for the flight time).
fn landing() -> RolloutOptions {
    RolloutOptions {
        stop: StopAt::Landing,
        ..RolloutOptions::default()
    }
}

/// The result of `match` / `optimize --json`.
#[derive(serde::Serialize)]
struct SearchReport {
    goal: &'static str,
    score_terms: Vec<&'static str>,
    method: &'static str,
    seed: u64,
    best_variables: std::collections::BTreeMap<String, f64>,
    best_score: f64,
    jump_height_m: Option<f64>,
    evaluations: usize,
    rollouts: usize,
    wall_s: f64,
    evaluations_per_s: f64,
    interrupted: bool,
    /// {name: [lo, hi]}: the others re-optimised (a profile); absent with --no-intervals.
    #[serde(skip_serializing_if = "Option::is_none")]
    intervals: Option<std::collections::BTreeMap<String, [f64; 2]>>,
    /// {name: [lo, hi]}: the others held at the best point.
    #[serde(skip_serializing_if = "Option::is_none")]
    intervals_others_fixed: Option<std::collections::BTreeMap<String, [f64; 2]>>,
    /// The intervals in full (tolerance, open ends, evaluations).
    #[serde(skip_serializing_if = "Option::is_none")]
    profile: Option<search::ProfileResult>,
    activation_clock: &'static str,
    hold_s: f64,
    best_run: analysis::RunSummary,
}

impl SearchArgs {
    /// The search method of these flags; `default_cooling` is simulated annealing's cooling
    /// when `--sa-cooling` is not given.
    fn method(&self, default_cooling: f64) -> Method {
        match self.method {
            MethodArg::Grid => Method::Grid {
                step: self.grid_step_ms,
                window: self.window_ms,
            },
            MethodArg::Sa => Method::Annealing {
                t0: self.sa_t0,
                cooling: self.sa_cooling.unwrap_or(default_cooling),
                per_variable: self.sa_per_variable,
                t_min: self.sa_t_min,
            },
            MethodArg::Cmaes => Method::Cmaes {
                population: Some(self.population),
                sigma: self.sigma,
            },
        }
    }

    /// The search options of these flags, without checkpoint or resume.
    fn options(&self, default_cooling: f64) -> anyhow::Result<SearchOptions> {
        anyhow::ensure!(self.budget > 0, "--budget must be at least 1");
        let threads = self
            .threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        anyhow::ensure!(threads > 0, "--threads must be at least 1");
        Ok(SearchOptions {
            method: self.method(default_cooling),
            seed: self.seed,
            budget: self.budget,
            threads,
            checkpoint: None,
            resume: None,
            stop_after: self.stop_after,
        })
    }

    /// `--checkpoint DIR` and `--resume DIR` of the per-load studies: one checkpoint file per
    /// load in the directory; resuming keeps saving to the resumed directory unless
    /// `--checkpoint` names another.
    fn checkpoint_dirs(&self) -> Option<predict::Checkpoints> {
        let dir = self.checkpoint.clone().or_else(|| self.resume.clone())?;
        Some(predict::Checkpoints {
            dir,
            every_s: self.checkpoint_every_s,
            resume_from: self.resume.clone(),
        })
    }
}

/// The scene with a goal's timing variables set from a result's `timings` (name -> value, s).
fn with_timings(
    scene: &squatjump::Scene,
    goal: &Goal,
    timings: &std::collections::BTreeMap<String, f64>,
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

/// `loads --report DIR`: the best run at the lightest load that jumped (figure and plots),
/// and the load–height points with the regression line and the zero-height load.
fn loads_report(
    dir: &std::path::Path,
    sc: &squatjump::Scene,
    report: &loads::LoadsReport,
) -> anyhow::Result<()> {
    let first = report
        .points
        .iter()
        .find(|p| p.jump_height_m.is_some())
        .ok_or_else(|| RunFailed("--report: no load jumped, so there is nothing to show".into()))?;
    let loaded = predict::with_load(sc, first.load_kg);
    let best_scene = with_timings(&loaded, &Goal::Optimize, &first.timings)?;
    let best = squatjump::rollout::simulate_with_poses(&Model::build(&best_scene), landing());
    let points: Vec<(f64, f64)> = report
        .points
        .iter()
        .filter_map(|p| p.jump_height_m.map(|h| (p.load_kg, h)))
        .collect();
    let chart = output::charts::load_height_chart(
        &points,
        report.b0_m.zip(report.b1_m_per_kg),
        report.zero_height_load_kg,
    );
    let mut notes = vec![format!(
        "jump height optimised at each load by {}; the figure is the best run at {} kg",
        report.method, first.load_kg
    )];
    notes.extend(report.messages.iter().cloned());
    output::report::write_report(
        dir,
        &output::report::Report {
            title: format!("{} — jump height against load", sc.name),
            notes,
            runs: vec![output::report::ReportRun {
                label: "best",
                scene: &best_scene,
                result: &best,
            }],
            measured_grf: None,
            summary_json: serde_json::to_value(report)?,
            history: None,
            extra_charts: vec![chart],
        },
    )?;
    Ok(())
}

/// `one-rep-max --report DIR`: the lift of the heaviest load lifted (figure and plots).
fn one_rep_max_report(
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
    let mut loaded = predict::with_load(sc, kg);
    loaded.search_bounds = options.bounds;
    let best_scene = with_timings(&loaded, &Goal::Lift(options.standing), t)?;
    let lift = squatjump::rollout::simulate_with_poses(
        &Model::build(&best_scene),
        RolloutOptions {
            stop: StopAt::Standing(options.standing),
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
        },
    )?;
    Ok(())
}

fn goal_name(goal: &Goal) -> &'static str {
    match goal {
        Goal::Match(_) => "match",
        Goal::Optimize => "optimize",
        Goal::Lift(_) => "lift",
    }
}

fn goal_terms(goal: &Goal) -> Vec<&'static str> {
    match goal {
        Goal::Match(terms) => terms.iter().map(|t| t.name()).collect(),
        Goal::Optimize | Goal::Lift(_) => Vec::new(),
    }
}

/// Runs the profile with a progress bar.
fn run_profile(
    sc: &squatjump::Scene,
    vars: &[search::Variable],
    goal: &Goal,
    best_x: &[f64],
    best_score: f64,
    options: &search::ProfileOptions,
) -> anyhow::Result<search::ProfileResult> {
    let walks = 2 * vars.len();
    let bar = progress(walks as u64, "interval walks");
    let r = search::profile(sc, vars, goal, best_x, best_score, options, &|n, _| {
        bar.set_position(n as u64)
    })?;
    bar.finish_and_clear();
    Ok(r)
}

type IntervalMaps = (
    std::collections::BTreeMap<String, [f64; 2]>,
    std::collections::BTreeMap<String, [f64; 2]>,
);

fn interval_maps(p: &search::ProfileResult) -> IntervalMaps {
    (
        p.intervals
            .iter()
            .map(|i| (i.name.clone(), i.profile))
            .collect(),
        p.intervals
            .iter()
            .map(|i| (i.name.clone(), i.fixed))
            .collect(),
    )
}

fn run_search(
    sc: &squatjump::Scene,
    goal: Goal,
    a: &SearchArgs,
    initial_activation: bool,
) -> anyhow::Result<()> {
    let vars = search::variables(sc, &goal, initial_activation);
    let mut options = a.options(match goal {
        Goal::Optimize => 0.2,
        _ => 0.1,
    })?;
    let resume = match &a.resume {
        None => None,
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            Some(
                serde_json::from_str::<search::Checkpoint>(&text)
                    .map_err(|e| anyhow::anyhow!("{}: not a checkpoint: {e}", path.display()))?,
            )
        }
    };
    options.checkpoint = a
        .checkpoint
        .clone()
        .or_else(|| a.resume.clone())
        .map(|p| (p, a.checkpoint_every_s));
    options.resume = resume;
    let threads = options.threads;
    let bar = progress(a.budget as u64, "evaluations");
    let result = search::search(sc, &vars, &goal, &options, &|n, best| {
        bar.set_position(n as u64);
        bar.set_message(format!("best {best:.4}"));
    })?;
    bar.finish_and_clear();
    let best_scene = search::apply(sc, &vars, &result.best_x);
    let best_model = Model::try_build(&best_scene).map_err(|e| Internal(e.to_string()))?;
    let best = squatjump::rollout::simulate_with_poses(&best_model, landing());
    let best_run = analysis::summarize(&best);
    let profile = if a.no_intervals || result.interrupted {
        None
    } else {
        Some(run_profile(
            sc,
            &vars,
            &goal,
            &result.best_x,
            result.best_score,
            &a.profile.options(a.seed, threads),
        )?)
    };
    let maps = profile.as_ref().map(interval_maps);
    let report = SearchReport {
        goal: goal_name(&goal),
        score_terms: goal_terms(&goal),
        method: options.method.name(),
        seed: a.seed,
        best_variables: vars
            .iter()
            .zip(&result.best_x)
            .map(|(v, x)| (v.name.clone(), *x))
            .collect(),
        best_score: result.best_score,
        jump_height_m: best_run.jump_height_m,
        evaluations: result.evaluations,
        rollouts: result.rollouts,
        wall_s: result.wall_s,
        evaluations_per_s: result.evaluations as f64 / result.wall_s.max(1e-9),
        interrupted: result.interrupted,
        intervals: maps.as_ref().map(|m| m.0.clone()),
        intervals_others_fixed: maps.map(|m| m.1),
        profile,
        activation_clock: sc.activation.clock.name(),
        hold_s: sc.hold_s,
        best_run,
    };
    let json = serde_json::to_string_pretty(&report)?;
    if let Some(path) = &a.out {
        output::write_atomic(path, json.as_bytes())?;
    }
    if let Some(path) = &a.write_scene {
        output::write_atomic(path, squatjump::scene::to_ron(&best_scene)?.as_bytes())?;
    }
    if let Some(dir) = &a.report {
        let measured = squatjump::scene::load_measured_grf(&best_scene)?;
        let what = goal_name(&goal);
        let mut notes = vec![format!(
            "{} by {}, seed {}: {} evaluations, best score {:.4}",
            what, report.method, a.seed, report.evaluations, report.best_score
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
                    scene: &best_scene,
                    result: &best,
                }],
                measured_grf: measured.as_ref(),
                summary_json: serde_json::to_value(&report)?,
                history: Some(output::report::Convergence {
                    history: &result.history,
                    evaluations: result.evaluations,
                    score: score.to_string(),
                }),
                extra_charts: Vec::new(),
            },
        )?;
    }
    if a.json {
        println!("{json}");
    } else {
        let kind = match goal {
            Goal::Match(_) => "matching (score in deg-equivalents, docs/model.md §10)",
            Goal::Optimize => {
                "jump-height optimisation (score: -h in cm, 10 cm off per limit violation)"
            }
            Goal::Lift(_) => "lift (distance from standing, docs/model.md §13)",
        };
        println!(
            "{} — {kind} by {}, seed {}{}",
            sc.name,
            report.method,
            a.seed,
            if result.interrupted {
                " (interrupted: resume from the checkpoint)"
            } else {
                ""
            }
        );
        println!(
            "  {} evaluations ({} rollouts) in {:.2} s, {:.0} evaluations/s, {threads} thread(s)",
            report.evaluations, report.rollouts, report.wall_s, report.evaluations_per_s
        );
        println!("  best score {:.4}", report.best_score);
        for (v, x) in vars.iter().zip(&result.best_x) {
            match v.part {
                search::Part::Initial => println!("  {:<16} {:>8.3}", v.name, x),
                _ => println!("  {:<16} {:>8.1} ms", v.name, x * 1e3),
            }
        }
        if let Some(p) = &report.profile {
            print!("{}", output::intervals_text(p, &vars));
        }
        print!(
            "{}",
            output::human_summary(&best_scene, &report.best_run, &analysis::extras(&best))
        );
    }
    if !result.interrupted {
        require_jump(
            &format!("the best timings found for {}", sc.name),
            &report.best_run,
        )?;
    }
    Ok(())
}

fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Bench {
            scene,
            rollouts,
            threads,
            until,
            seed,
            json,
        } => {
            let sc = squatjump::load_scene(&scene.scene, &scene.overrides())?;
            anyhow::ensure!(rollouts > 0, "--rollouts must be at least 1");
            let threads = threads
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            anyhow::ensure!(threads > 0, "--threads must be at least 1");
            let stop = match until {
                Until::ToeOff => StopAt::ToeOff,
                Until::Landing => StopAt::Landing,
                Until::End => StopAt::End,
            };
            let timings = bench::draw_timings(&sc, rollouts, seed);
            let bar = progress(rollouts as u64, "rollouts");
            let start = std::time::Instant::now();
            let timed = bench::run_batch(&sc, &timings, threads, stop, &|| bar.inc(1))?;
            let wall = start.elapsed().as_secs_f64();
            bar.finish_and_clear();
            let report = bench::report(&timed, threads, wall);
            if json {
                #[derive(serde::Serialize)]
                struct BenchJson<'a> {
                    #[serde(flatten)]
                    report: &'a bench::BenchReport,
                    activation_clock: &'static str,
                    hold_s: f64,
                }
                let out = BenchJson {
                    report: &report,
                    activation_clock: sc.activation.clock.name(),
                    hold_s: sc.hold_s,
                };
                println!("{}", serde_json::to_string_pretty(&out)?);
            } else {
                print!(
                    "{}",
                    output::bench_text(&sc, &report, until_name(until), seed)
                );
            }
        }
        Command::Compare {
            mut scene,
            json,
            report,
        } => {
            let contacts = scene.contact.take();
            let base = squatjump::load_scene(&scene.scene, &scene.overrides())?;
            let names: Vec<String> = match contacts {
                None => base.contact_settings.keys().cloned().collect(),
                Some(list) => list.split(',').map(|n| n.trim().to_string()).collect(),
            };
            let measured = squatjump::scene::load_measured_grf(&base)?;
            // Each setting is the base scene with `--contact NAME` applied, validated as such.
            let scenes = names
                .iter()
                .map(|name| {
                    let mut overrides = scene.overrides();
                    overrides.push(Override::Contact(name.clone()));
                    squatjump::load_scene(&scene.scene, &overrides)
                })
                .collect::<Result<Vec<_>, _>>()?;
            let simulate = if report.is_some() {
                squatjump::rollout::simulate_with_poses
            } else {
                squatjump::simulate
            };
            let results: Vec<squatjump::RolloutResult> = scenes
                .par_iter()
                .map(|sc| simulate(&Model::build(sc), landing()))
                .collect();
            let runs: Vec<output::ContactRun> = results
                .iter()
                .zip(&names)
                .map(|(result, name)| output::ContactRun {
                    contact: name.clone(),
                    summary: analysis::summarize_against(result, measured.as_ref()),
                })
                .collect();
            if let Some(dir) = &report {
                output::report::write_report(
                    dir,
                    &output::report::Report {
                        title: format!("{} — contact settings compared", base.name),
                        notes: vec![format!(
                            "model {:?}, dt {} s, settings: {}",
                            base.torque_model,
                            base.integration.dt_s,
                            names.join(", ")
                        )],
                        runs: scenes
                            .iter()
                            .zip(&names)
                            .zip(&results)
                            .map(|((scene, label), result)| output::report::ReportRun {
                                label,
                                scene,
                                result,
                            })
                            .collect(),
                        measured_grf: measured.as_ref(),
                        summary_json: serde_json::to_value(&runs)?,
                        history: None,
                        extra_charts: Vec::new(),
                    },
                )?;
            }
            if json {
                println!("{}", serde_json::to_string_pretty(&runs)?);
            } else {
                print!("{}", output::compare_table(&base, &runs));
            }
        }
        Command::Match { search, score } => {
            let sc = squatjump::load_scene(&search.scene.scene, &search.scene.overrides())?;
            let terms = if score.is_empty() {
                sc.match_score.clone()
            } else {
                score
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
            squatjump::search::check_targets(&sc, &terms)?;
            run_search(&sc, Goal::Match(terms), &search, false)?;
        }
        Command::Profile {
            scene,
            timings_from,
            profile,
            seed,
            threads,
            json,
        } => {
            let sc = squatjump::load_scene(&scene.scene, &scene.overrides())?;
            let text = std::fs::read_to_string(&timings_from)
                .map_err(|e| anyhow::anyhow!("{}: {e}", timings_from.display()))?;
            let saved = search::SavedResult::parse(&text)
                .map_err(|m| anyhow::anyhow!("{}: {m}", timings_from.display()))?;
            let goal = saved.goal()?;
            if let Goal::Match(terms) = &goal {
                search::check_targets(&sc, terms)?;
            }
            let vars = search::variables(&sc, &goal, saved.has_initial_activation());
            let best_x = saved.values(&vars)?;
            let best_score = search::score(&sc, &vars, &goal, &best_x);
            if best_score >= search::FAILURE_SCORE {
                return Err(RunFailed(format!(
                    "the timings of {} do not jump in this scene",
                    timings_from.display()
                ))
                .into());
            }
            let threads = threads
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            let p = run_profile(
                &sc,
                &vars,
                &goal,
                &best_x,
                best_score,
                &profile.options(seed, threads),
            )?;
            if json {
                let (profiled, fixed) = interval_maps(&p);
                let v = serde_json::json!({
                    "goal": goal_name(&goal),
                    "score_terms": goal_terms(&goal),
                    "best_variables": vars.iter().zip(&best_x).map(|(v, x)| (v.name.clone(), *x)).collect::<std::collections::BTreeMap<_, _>>(),
                    "best_score": best_score,
                    "intervals": profiled,
                    "intervals_others_fixed": fixed,
                    "profile": p,
                    "activation_clock": sc.activation.clock.name(),
                    "hold_s": sc.hold_s,
                });
                println!("{}", serde_json::to_string_pretty(&v)?);
            } else {
                println!(
                    "{} — {} ({}), activation clock {}, hold {} s, score {:.4} at the given timings",
                    sc.name,
                    goal_name(&goal),
                    goal_terms(&goal).join(", "),
                    sc.activation.clock.name(),
                    sc.hold_s,
                    best_score
                );
                print!("{}", output::intervals_text(&p, &vars));
            }
        }
        Command::Optimize {
            search,
            initial_activation,
        } => {
            let sc = squatjump::load_scene(&search.scene.scene, &search.scene.overrides())?;
            run_search(&sc, Goal::Optimize, &search, initial_activation)?;
        }
        Command::Loads { search, loads } => {
            anyhow::ensure!(
                search.scene.load.is_none(),
                "--load does not apply to `loads`: give the loads with --loads"
            );
            anyhow::ensure!(
                search.write_scene.is_none(),
                "--write-scene does not apply to `loads`"
            );
            let sc = squatjump::load_scene(&search.scene.scene, &search.scene.overrides())?;
            let options = loads::LoadsOptions {
                search: search.options(0.2)?,
                checkpoints: search.checkpoint_dirs(),
            };
            let bar = progress((search.budget * loads.len()) as u64, "evaluations");
            let report = loads::run(&sc, &loads, &options, &|n| bar.set_position(n as u64))?;
            bar.finish_and_clear();
            let json = serde_json::to_string_pretty(&report)?;
            if let Some(path) = &search.out {
                output::write_atomic(path, json.as_bytes())?;
            }
            if search.json {
                println!("{json}");
                // The human report lists these; beside JSON they go to stderr.
                for m in &report.messages {
                    eprintln!("note: {m}");
                }
            } else {
                print!(
                    "{}",
                    output::predict::loads_text(&sc, &report, options.search.threads)
                );
            }
            if let Some(dir) = &search.report {
                loads_report(dir, &sc, &report)?;
            }
        }
        Command::OneRepMax {
            search,
            angle_tol_deg,
            height_tol_m,
            lift_ramp_s,
            lift_onset_s,
            start_kg,
            step_kg,
            resolution_kg,
            max_kg,
            end_s,
            csv,
        } => {
            let pair = |v: &[f64], flag: &str| -> anyhow::Result<[f64; 2]> {
                anyhow::ensure!(
                    v.len() == 2 && v.iter().all(|x| x.is_finite()) && 0.0 <= v[0] && v[0] < v[1],
                    "{flag}: give LO,HI in s with 0 <= LO < HI"
                );
                Ok([v[0], v[1]])
            };
            let bounds = squatjump::scene::SearchBounds {
                ramp_s: pair(&lift_ramp_s, "--lift-ramp-s")?,
                onset_s: pair(&lift_onset_s, "--lift-onset-s")?,
            };
            anyhow::ensure!(bounds.ramp_s[0] > 0.0, "--lift-ramp-s: ramps must be > 0");
            anyhow::ensure!(
                search.scene.load.is_none(),
                "--load does not apply to `one-rep-max`: see --start-kg"
            );
            anyhow::ensure!(
                angle_tol_deg >= 0.0 && height_tol_m >= 0.0,
                "--angle-tol-deg and --height-tol-m must be >= 0"
            );
            let mut overrides = vec![Override::Set(format!("integration.end_s={end_s:?}"))];
            overrides.extend(search.scene.overrides());
            let sc = squatjump::load_scene(&search.scene.scene, &overrides)?;
            let options = one_rep_max::OneRepMaxOptions {
                search: search.options(0.2)?,
                checkpoints: search.checkpoint_dirs(),
                standing: squatjump::rollout::Standing {
                    angle_tol_rad: angle_tol_deg.to_radians(),
                    height_tol_m,
                },
                bounds,
                start_kg,
                step_kg,
                resolution_kg,
                max_kg,
            };
            let bar = progress(search.budget as u64, "evaluations");
            let (report, lift) = one_rep_max::run(&sc, &options, &|load, n, best| {
                bar.set_position(n as u64);
                bar.set_message(format!("{load} kg, best {best:.3}"));
            })?;
            bar.finish_and_clear();
            let json = serde_json::to_string_pretty(&report)?;
            if let Some(path) = &search.out {
                output::write_atomic(path, json.as_bytes())?;
            }
            if let (Some(path), Some(lift)) = (&csv, &lift) {
                output::write_atomic(path, &output::record_csv(&lift.record)?)?;
            }
            if let (Some(path), Some(kg), Some(t)) =
                (&search.write_scene, report.one_rep_max_kg, &report.timings)
            {
                let mut loaded = predict::with_load(&sc, kg);
                loaded.search_bounds = options.bounds;
                let best = with_timings(&loaded, &Goal::Lift(options.standing), t)?;
                output::write_atomic(path, squatjump::scene::to_ron(&best)?.as_bytes())?;
            }
            if search.json {
                println!("{json}");
            } else {
                print!("{}", output::predict::one_rep_max_text(&sc, &report));
            }
            if csv.is_some() && lift.is_none() {
                eprintln!("note: no load was lifted, so no CSV was written");
            }
            if let Some(dir) = &search.report {
                one_rep_max_report(dir, &sc, &report, &options)?;
            }
        }
        Command::FitTorque(args) => cli_fit::fit_torque(&args)?,
        Command::Subject(args) => cli_fit::subject(&args)?,
        Command::Run {
            scene,
            json,
            csv,
            sto,
            report,
        } => {
            let sc = squatjump::load_scene(&scene.scene, &scene.overrides())?;
            let measured = squatjump::scene::load_measured_grf(&sc)?;
            let model = Model::try_build(&sc).map_err(|e| Internal(e.to_string()))?;
            let result = if report.is_some() {
                squatjump::rollout::simulate_with_poses(&model, landing())
            } else {
                squatjump::simulate(&model, landing())
            };
            let summary = analysis::summarize_against(&result, measured.as_ref());
            if let Some(path) = csv {
                output::write_atomic(&path, &output::record_csv(&result.record)?)?;
                // FILE.json beside FILE.csv: the scene's settings and the summary.
                let mut sidecar = path.clone().into_os_string();
                sidecar.push(".json");
                output::write_atomic(
                    std::path::Path::new(&sidecar),
                    &output::run_settings_json(&sc, &summary)?,
                )?;
            }
            if let Some(path) = sto {
                output::write_atomic(&path, &output::sto::record_sto(&sc.name, &result.record))?;
            }
            if let Some(dir) = &report {
                output::report::write_report(
                    dir,
                    &output::report::Report {
                        title: format!("{} — run", sc.name),
                        notes: vec![format!(
                            "model {:?}, contact {}, dt {} s, hold {} s, outcome {}",
                            sc.torque_model,
                            sc.contact,
                            sc.integration.dt_s,
                            sc.hold_s,
                            summary.outcome.name()
                        )],
                        runs: vec![output::report::ReportRun {
                            label: "simulated",
                            scene: &sc,
                            result: &result,
                        }],
                        measured_grf: measured.as_ref(),
                        summary_json: serde_json::to_value(&summary)?,
                        history: None,
                        extra_charts: Vec::new(),
                    },
                )?;
            }
            if json {
                println!("{}", serde_json::to_string_pretty(&summary)?);
            } else {
                print!(
                    "{}",
                    output::human_summary(&sc, &summary, &analysis::extras(&result))
                );
            }
            require_jump(&format!("the run of {}", sc.name), &summary)?;
        }
    }
    Ok(())
}

/// The error and its causes on one line, each cause once: a cause whose text the message
/// already shows (the library's errors print their operating-system reason themselves) is
/// not repeated.
fn error_line(e: &anyhow::Error) -> String {
    let mut line = e.to_string();
    for cause in e.chain().skip(1) {
        let text = cause.to_string();
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
    }
    line
}

/// Exit code of bad input: a scene, subject, CSV, checkpoint or option that is malformed or
/// impossible, or a file that cannot be read or written (clap's own usage errors are 2 too).
const EXIT_BAD_INPUT: u8 = 2;
/// Exit code of a run that was asked for a jump and produced none (no take-off, a fall, a
/// divergence), or a search whose best point does not jump.
const EXIT_RUN_FAILED: u8 = 3;
/// Exit code of an internal error: a bug in squatjump (a panic, a result it cannot write out).
const EXIT_INTERNAL: u8 = 4;

/// A run that was asked for a jump and did not produce one (exit code 3).
#[derive(Debug)]
struct RunFailed(String);

impl std::fmt::Display for RunFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RunFailed {}

/// A failure that is squatjump's fault, not the input's (exit code 4).
#[derive(Debug)]
struct Internal(String);

impl std::fmt::Display for Internal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "internal error (a bug in squatjump, please report it): {}",
            self.0
        )
    }
}

impl std::error::Error for Internal {}

/// The "did not jump" error of a run's outcome, if it did not jump.
fn require_jump(what: &str, s: &analysis::RunSummary) -> anyhow::Result<()> {
    if s.outcome == squatjump::Outcome::Jumped {
        return Ok(());
    }
    let at = s.diverged_at.map_or(String::new(), |d| {
        format!(
            " at t = {:.4} s ({}: {}, {:.3e})",
            d.t_s, d.body, d.quantity, d.value
        )
    });
    Err(RunFailed(format!(
        "{what} did not jump: outcome {}{at}",
        s.outcome.name()
    ))
    .into())
}

/// The exit code of an error (see README "Errors and exit codes").
fn exit_code(e: &anyhow::Error) -> u8 {
    if e.downcast_ref::<RunFailed>().is_some() {
        EXIT_RUN_FAILED
    } else if e.downcast_ref::<Internal>().is_some()
        || e.downcast_ref::<serde_json::Error>().is_some()
    {
        // serde_json errors reach here only from serialising a result (inputs are parsed
        // with their own messages).
        EXIT_INTERNAL
    } else {
        EXIT_BAD_INPUT
    }
}

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        eprintln!("error: internal error (a bug in squatjump, please report it): {info}");
    }));
    let outcome = std::panic::catch_unwind(|| {
        // Test hook: the internal-error exit, reached as a bug would reach it.
        if std::env::var_os("SQUATJUMP_TEST_INTERNAL_ERROR").is_some() {
            panic!("SQUATJUMP_TEST_INTERNAL_ERROR is set");
        }
        run()
    });
    match outcome {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) => {
            eprintln!("error: {}", error_line(&e));
            ExitCode::from(exit_code(&e))
        }
        Err(_) => ExitCode::from(EXIT_INTERNAL),
    }
}
