//! The command-line arguments: the commands, and the options several of them share (clap).
//! Each command's own options live beside it, in `cli/<command>.rs`.

use std::path::{Path, PathBuf};

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand, ValueEnum};

use squatjump::scene::TorqueModel;
use squatjump::{search, Override, StopAt};

use super::{bench, calibrate, compare, compare_models, fit, loads, one_rep_max, profile, run};
use super::{search as search_cli, serve, sweep};

#[derive(Parser)]
#[command(
    name = "squatjump",
    version,
    about = "Torque-driven squat-jump simulator on rapier2d"
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

/// The command line's arguments, parsed. A value may be a negative number (`--load -10`):
/// it reaches the option's own check, which says what range it must be in, instead of
/// being taken for a flag.
pub(crate) fn parse() -> Cli {
    let matches = negative_numbers_allowed(Cli::command()).get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

/// `cmd` and its subcommands with every option that takes a value accepting a negative
/// number as one.
fn negative_numbers_allowed(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|arg| {
        if arg.get_action().takes_values() {
            arg.allow_negative_numbers(true)
        } else {
            arg
        }
    })
    .mut_subcommands(negative_numbers_allowed)
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum ModelArg {
    A,
    B,
}

/// A scene and the changes to it.
#[derive(clap::Args)]
pub(crate) struct SceneArgs {
    /// The scene file (RON), or the name of a shipped scene (sj_bw, sj_bw_model_a, sj_25kg,
    /// sj_50kg) when no such file exists.
    pub(crate) scene: PathBuf,
    #[command(flatten)]
    pub(crate) changes: OverrideArgs,
}

impl SceneArgs {
    /// The overrides of the flags.
    pub(crate) fn overrides(&self) -> Vec<Override> {
        self.changes.overrides()
    }

    /// The scene, loaded with the flags' overrides.
    pub(crate) fn load(&self) -> squatjump::Result<squatjump::Scene> {
        load(&self.scene, &self.overrides())
    }
}

/// A scene file, or a shipped scene by name, with overrides.
pub(crate) fn load(scene: &Path, overrides: &[Override]) -> squatjump::Result<squatjump::Scene> {
    let sc = squatjump::load_scene(scene, overrides)?;
    check_generators(&sc, scene)?;
    Ok(sc)
}

/// What only the generators can tell of a loaded scene (read from `path`): a `Hold` initial
/// level above full activation.
pub(crate) fn check_generators(sc: &squatjump::Scene, path: &Path) -> squatjump::Result<()> {
    squatjump::actuators::TorqueGenerators::for_scene(sc).map_err(|(field, message)| {
        squatjump::Error::Invalid {
            path: path.to_path_buf(),
            field,
            message,
        }
    })?;
    Ok(())
}

/// Changes to the scene without editing it.
#[derive(clap::Args)]
pub(crate) struct OverrideArgs {
    /// Use this subject file instead of the scene's subject (e.g. one built by
    /// `squatjump subject`, or scenes/subject_athlete_toe_deg.ron, the toe read in N m/deg, with
    /// `--dt 0.00015`).
    #[arg(long, value_name = "FILE")]
    pub(crate) subject: Option<PathBuf>,
    /// Time step, s.
    #[arg(long)]
    pub(crate) dt: Option<f64>,
    /// Torque-generator model.
    #[arg(long, value_enum)]
    pub(crate) model: Option<ModelArg>,
    /// Extra barbell load, kg (docs/model.md §4 and §15; 0 removes the barbell).
    #[arg(long)]
    pub(crate) load: Option<f64>,
    /// Contact setting, by name (a key of the scene's `contact_settings`).
    #[arg(long)]
    pub(crate) contact: Option<String>,
    /// Any scene value: a dotted path and a RON value, e.g. `integration.end_s=1.2`.
    /// Repeatable; applied after the other overrides, in order.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub(crate) set: Vec<String>,
}

impl OverrideArgs {
    /// The overrides, in the order they apply.
    pub(crate) fn overrides(&self) -> Vec<Override> {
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
pub(crate) enum Until {
    /// Stop each rollout at toe-off (what searches need).
    ToeOff,
    /// Continue through the flight to landing.
    Landing,
    /// Run to the scene's end time.
    End,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum MethodArg {
    /// Every point of a grid (exhaustive).
    Grid,
    /// Simulated annealing (docs/model.md §10's original method).
    Sa,
    /// CMA-ES.
    Cmaes,
}

/// Settings shared by `match` and `optimize`.
#[derive(clap::Args)]
pub(crate) struct SearchArgs {
    #[command(flatten)]
    pub(crate) scene: SceneArgs,
    /// Search method.
    #[arg(long, value_enum, default_value = "cmaes")]
    pub(crate) method: MethodArg,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Also search the foot contact, within the subject's `foot_contact` bounds: the
    /// stiffness of the foot's corners and of the toe's sites (each by its log10) and the
    /// dissipation (the hunt-crossley contact only).
    #[arg(long)]
    pub(crate) vary_foot_contact: bool,
    /// Most evaluations (objective calls) of the search. CMA-ES stops at the first generation
    /// boundary at or past it, so it may evaluate up to one generation (`--population`) more.
    /// The intervals after the search cost up to --interval-budget more (--no-intervals
    /// skips them).
    #[arg(long, default_value_t = search::defaults::BUDGET)]
    pub(crate) budget: usize,
    /// Threads (default: the machine's cores). The result does not depend on it.
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Print one JSON object instead of the human summary.
    #[arg(long)]
    pub(crate) json: bool,
    /// Also write the JSON result to this file (`-`: standard output, the human report then
    /// on standard error).
    #[arg(long, value_name = "FILE")]
    pub(crate) out: Option<PathBuf>,
    /// Write the scene with the best timings found, runnable with `squatjump run`.
    #[arg(long, value_name = "FILE")]
    pub(crate) write_scene: Option<PathBuf>,
    /// Save the search state to this file (atomically, every --checkpoint-every-s).
    #[arg(long, value_name = "FILE")]
    pub(crate) checkpoint: Option<PathBuf>,
    /// Write a report directory: plots (SVG, PNG), report.html with the stick figure,
    /// summary.json, the best run's CSV and the convergence curve.
    #[arg(long, value_name = "DIR")]
    pub(crate) report: Option<PathBuf>,
    /// Seconds between checkpoint saves.
    #[arg(long, default_value_t = 2.0)]
    pub(crate) checkpoint_every_s: f64,
    /// Continue the search saved in this checkpoint (and keep saving to it unless
    /// --checkpoint names another file).
    #[arg(long, value_name = "FILE")]
    pub(crate) resume: Option<PathBuf>,
    /// Stop after this many evaluations as if interrupted, saving the checkpoint (for tests).
    #[arg(long, hide = true)]
    pub(crate) stop_after: Option<usize>,
    /// Grid: step, ms.
    #[arg(long, default_value_t = search::defaults::GRID_STEP_MS)]
    pub(crate) grid_step_ms: u32,
    /// Grid: only within this many ms of the scene's timings (default: the whole bounds).
    #[arg(long)]
    pub(crate) window_ms: Option<u32>,
    /// Simulated annealing: initial temperature.
    #[arg(long, default_value_t = search::defaults::T0)]
    pub(crate) sa_t0: f64,
    /// Simulated annealing: cooling fraction per temperature (default 0.1 for match, 0.2
    /// for optimize).
    #[arg(long)]
    pub(crate) sa_cooling: Option<f64>,
    /// Simulated annealing: moves of each variable per temperature (N_S x N_T), a multiple
    /// of --sa-cycles.
    #[arg(long, default_value_t = search::defaults::PER_VARIABLE)]
    pub(crate) sa_per_variable: usize,
    /// Simulated annealing: N_S, cycles (one move of every variable) between step-length
    /// adjustments (Corana et al. 1987); it must divide --sa-per-variable (default: 10 if it
    /// does, else --sa-per-variable, one adjustment per temperature).
    #[arg(long)]
    pub(crate) sa_cycles: Option<usize>,
    /// Simulated annealing: proposals evaluated at a time by speculation (default: the
    /// threads). The result does not depend on it; the rollouts do.
    #[arg(long)]
    pub(crate) sa_lookahead: Option<usize>,
    /// Simulated annealing: stop below this temperature.
    #[arg(long, default_value_t = search::defaults::T_MIN)]
    pub(crate) sa_t_min: f64,
    /// CMA-ES: population size. The toe-off score is rugged (toe-off falls on whole steps),
    /// and a population of 24 beats the textbook 4 + 3 ln n = 8 on it (docs/results.md).
    #[arg(long, default_value_t = search::defaults::POPULATION)]
    pub(crate) population: usize,
    /// CMA-ES: initial step size, as a fraction of each range.
    #[arg(long, default_value_t = search::defaults::SIGMA)]
    pub(crate) sigma: f64,
    /// Skip the intervals of how well each variable is determined, run after the search (up
    /// to --interval-budget evaluations; on SJbw about as much time as the search).
    #[arg(long)]
    pub(crate) no_intervals: bool,
    #[command(flatten)]
    pub(crate) profile: ProfileArgs,
}

/// How the intervals around a best point are found.
#[derive(clap::Args)]
pub(crate) struct ProfileArgs {
    /// Intervals: the score tolerance above the best (score units: deg-equivalents for
    /// `match`, cm of jump height for `optimize`).
    #[arg(long, default_value_t = search::defaults::INTERVAL_TOLERANCE)]
    pub(crate) interval_tol: f64,
    /// Intervals: step of the profile walk, ms (the edge is then bisected to 1 ms).
    #[arg(long, default_value_t = search::defaults::PROFILE_STEP_MS)]
    pub(crate) profile_step_ms: u32,
    /// Intervals: evaluations of each re-optimisation of the other variables (CMA-ES).
    #[arg(long, default_value_t = search::defaults::PROFILE_BUDGET)]
    pub(crate) profile_budget: usize,
    /// Intervals: farthest distance walked from the best value, ms (default: the bounds).
    #[arg(long)]
    pub(crate) profile_span_ms: Option<f64>,
    /// Intervals: most evaluations of all the walks together (two walks per variable, each
    /// given an equal share). A walk that runs out reports its end as unresolved ("budget
    /// exhausted"), never a wrong value.
    #[arg(long, default_value_t = search::defaults::INTERVAL_BUDGET)]
    pub(crate) interval_budget: usize,
}

impl Until {
    /// Where the rollout stops.
    pub(crate) fn stop(self) -> StopAt {
        match self {
            Until::ToeOff => StopAt::ToeOff,
            Until::Landing => StopAt::Landing,
            Until::End => StopAt::End,
        }
    }

    /// The name, as the flag spells it.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Until::ToeOff => "toe-off",
            Until::Landing => "landing",
            Until::End => "end",
        }
    }
}

impl ProfileArgs {
    pub(crate) fn options(&self, seed: u64, threads: usize) -> search::ProfileOptions {
        search::ProfileOptions {
            tolerance: self.interval_tol,
            step: self.profile_step_ms,
            inner_budget: self.profile_budget,
            budget: self.interval_budget,
            span: self.profile_span_ms.map(|ms| ms * 1e-3),
            only: None,
            seed,
            threads,
        }
    }
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Calibrate one subject over several conditions (docs/model.md §20): the shared
    /// parameters a calibration file names (foot contact, tendons), with their bounds,
    /// searched together with every condition's own timings, minimising the RMS of the
    /// conditions' matching scores. --write DIR writes the calibrated subject and scenes.
    Calibrate(Box<calibrate::CalibrateArgs>),
    /// Match each condition with Model B, Model B with tendons, and Model B with tendons and
    /// a falling activation (docs/model.md §18), same method, budget and seed, and print one
    /// table of the best runs beside the athlete's values.
    CompareModels(compare_models::CompareModelsArgs),
    /// Find the activation timings whose toe-off matches the measured one (docs/model.md §10).
    /// Cost: the search's --budget evaluations, then the intervals' up to --interval-budget
    /// more (--no-intervals skips them).
    Match(search_cli::MatchArgs),
    /// Find the activation timings that maximise the jump height (docs/model.md §11).
    /// Cost: the search's --budget evaluations, then the intervals' up to --interval-budget
    /// more (--no-intervals skips them).
    Optimize(search_cli::OptimizeArgs),
    /// Optimise the jump height at each extra load and fit H = b0 + b1 * load (docs/model.md
    /// §12): the load at which the model can no longer leave the ground. The search flags are
    /// those of `optimize`, per load (each load's seed derives from --seed and the load);
    /// loads run in parallel. --checkpoint and --resume name a DIRECTORY holding one
    /// checkpoint per load.
    Loads(loads::LoadsArgs),
    /// The heaviest extra load the model lifts from the scene's start posture to standing
    /// with no flight phase (docs/model.md §13; half-squat one-repetition maximum). Each load's
    /// timings are searched (the search flags, per load; each load's seed derives from --seed
    /// and the load); the load is bracketed in --step-kg steps from --start-kg, then bisected
    /// to --resolution-kg. --checkpoint and --resume name a DIRECTORY holding one checkpoint
    /// per load; --write-scene writes the scene of the heaviest lift.
    OneRepMax(one_rep_max::OneRepMaxArgs),
    /// How well the timings of a `match` or `optimize` result are determined: for each
    /// variable, the interval around the best value inside which the score stays within
    /// --interval-tol of the best, with the others held fixed and with them re-optimised.
    Profile(profile::ProfileCommandArgs),
    /// Measure rollout throughput: N rollouts with activation timings drawn by seed inside
    /// the scene's search bounds, on T threads.
    Bench(bench::BenchArgs),
    /// Run a scene once per contact setting (in parallel) and compare the force plate and
    /// the jump side by side. `--contact` takes a comma-separated list here (default: every
    /// setting of the scene).
    Compare(compare::CompareArgs),
    /// Fit a torque generator to dynamometer points (docs/model.md §14): a CSV with a header
    /// row and the columns angle_rad, velocity_rad_s, torque_nm (one leg). Model B by
    /// simulated annealing and CMA-ES on the weighted cost, Model A by bounded least squares.
    FitTorque(Box<fit::FitArgs>),
    /// Build a subject file from body mass and segment lengths (docs/model.md §15).
    Subject(Box<fit::SubjectArgs>),
    /// Run a sweep file's points (docs/guide.md, "Sweeps"): all of them in parallel, or one shard
    /// (`--shard K/N`, `--shard slurm`); or print its sbatch script (`--slurm-script`).
    Sweep(Box<sweep::SweepArgs>),
    /// Merge a sweep's results directory into DIR/table.csv and DIR/table.json.
    SweepMerge(sweep::MergeArgs),
    /// Run one squat jump and print its summary.
    Run(run::RunArgs),
    /// Serve a local page (127.0.0.1 only) on which changing a timing, the load or the
    /// contact reruns the jump at once, with the stick figure, the GRF, the joint curves and
    /// the summary beside the measured values; its JSON API is in docs/guide.md. Ctrl-C stops it.
    Serve(serve::ServeArgs),
}

/// Whether an optional file flag is `-`, standard output.
pub(crate) fn dash(path: &Option<PathBuf>) -> bool {
    path.as_deref().is_some_and(squatjump::output::is_stdout)
}

/// Refuses two documents on standard output: of `writers` (whether each is on, and its flag),
/// at most one may be. Returns whether a file flag (`-`) took standard output, so that the
/// human report goes to standard error instead.
pub(crate) fn one_on_stdout(files: &[(bool, &str)], json: bool) -> squatjump::Result<bool> {
    let on: Vec<&str> = files
        .iter()
        .chain(&[(json, "--json")])
        .filter_map(|&(on, flag)| on.then_some(flag))
        .collect();
    if on.len() > 1 {
        return Err(squatjump::Error::option(
            "standard output",
            format!(
                "{} would all write to it: give a file to all but one",
                on.join(" and ")
            ),
        ));
    }
    Ok(files.iter().any(|&(on, _)| on))
}
