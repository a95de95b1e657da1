//! The `squatjump` command line: a thin layer over the library.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use rayon::prelude::*;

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
    /// `squatjump subject`, or scenes/subject_athlete_toe_deg.ron, the toe read in N m/deg).
    #[arg(long, value_name = "FILE")]
    subject: Option<PathBuf>,
    /// Time step, s.
    #[arg(long)]
    dt: Option<f64>,
    /// Torque-generator model.
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
    /// Extra barbell load, kg (SPEC 4 and 15; 0 removes the barbell).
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
        if let Some(path) = &self.subject {
            o.push(Override::Subject(path.clone()));
        }
        if let Some(dt) = self.dt {
            o.push(Override::Dt(dt));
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
    /// Simulated annealing (SPEC 10's original method).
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
    /// Find the activation timings whose toe-off matches the measured one (SPEC 10).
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
    /// Find the activation timings that maximise the jump height (SPEC 11).
    Optimize {
        #[command(flatten)]
        search: SearchArgs,
        /// Also search the three initial activation levels (0.001 to 1).
        #[arg(long)]
        initial_activation: bool,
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

fn goal_name(goal: &Goal) -> &'static str {
    match goal {
        Goal::Match(_) => "match",
        Goal::Optimize => "optimize",
    }
}

fn goal_terms(goal: &Goal) -> Vec<&'static str> {
    match goal {
        Goal::Match(terms) => terms.iter().map(|t| t.name()).collect(),
        Goal::Optimize => Vec::new(),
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
    let method = match a.method {
        MethodArg::Grid => Method::Grid {
            step: a.grid_step_ms,
            window: a.window_ms,
        },
        MethodArg::Sa => Method::Annealing {
            t0: a.sa_t0,
            cooling: a.sa_cooling.unwrap_or(match goal {
                Goal::Match(_) => 0.1,
                Goal::Optimize => 0.2,
            }),
            per_variable: a.sa_per_variable,
            t_min: a.sa_t_min,
        },
        MethodArg::Cmaes => Method::Cmaes {
            population: Some(a.population),
            sigma: a.sigma,
        },
    };
    anyhow::ensure!(a.budget > 0, "--budget must be at least 1");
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
    let checkpoint = a
        .checkpoint
        .clone()
        .or_else(|| a.resume.clone())
        .map(|p| (p, a.checkpoint_every_s));
    let threads = a
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let options = SearchOptions {
        method,
        seed: a.seed,
        budget: a.budget,
        threads,
        checkpoint,
        resume,
        stop_after: a.stop_after,
    };
    let bar = progress(a.budget as u64, "evaluations");
    let result = search::search(sc, &vars, &goal, &options, &|n, best| {
        bar.set_position(n as u64);
        bar.set_message(format!("best {best:.4}"));
    })?;
    bar.finish_and_clear();
    let best_scene = search::apply(sc, &vars, &result.best_x);
    let best = squatjump::simulate(&Model::build(&best_scene), landing());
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
    if a.json {
        println!("{json}");
    } else {
        let kind = match goal {
            Goal::Match(_) => "matching (score in deg-equivalents, docs/model.md §10)",
            Goal::Optimize => {
                "jump-height optimisation (score: -h in cm, 10 cm off per limit violation)"
            }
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
        Command::Compare { mut scene, json } => {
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
            let runs: Vec<output::ContactRun> = scenes
                .par_iter()
                .zip(names.par_iter())
                .map(|(sc, name)| {
                    let result = squatjump::simulate(&Model::build(sc), landing());
                    output::ContactRun {
                        contact: name.clone(),
                        summary: analysis::summarize_against(&result, measured.as_ref()),
                    }
                })
                .collect();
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
            anyhow::ensure!(
                best_score < search::FAILURE_SCORE,
                "the timings of {} do not jump in this scene",
                timings_from.display()
            );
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
        Command::FitTorque(args) => cli_fit::fit_torque(&args)?,
        Command::Subject(args) => cli_fit::subject(&args)?,
        Command::Run { scene, json, csv } => {
            let sc = squatjump::load_scene(&scene.scene, &scene.overrides())?;
            let measured = squatjump::scene::load_measured_grf(&sc)?;
            let model = Model::build(&sc);
            let result = squatjump::simulate(&model, landing());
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
            if json {
                println!("{}", serde_json::to_string_pretty(&summary)?);
            } else {
                print!(
                    "{}",
                    output::human_summary(&sc, &summary, &analysis::extras(&result))
                );
            }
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

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", error_line(&e));
            ExitCode::FAILURE
        }
    }
}
