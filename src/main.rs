//! The `squatjump` command line: a thin layer over the library.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use rayon::prelude::*;

use squatjump::scene::TorqueModel;
use squatjump::{analysis, bench, output, Model, Override, RolloutOptions, StopAt};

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

#[derive(Subcommand)]
enum Command {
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
    /// Run one squat jump and print its summary.
    Run {
        #[command(flatten)]
        scene: SceneArgs,
        /// Print one JSON object instead of the human summary.
        #[arg(long)]
        json: bool,
        /// Write the per-step record to this CSV file.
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
                println!("{}", serde_json::to_string_pretty(&report)?);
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
        Command::Run { scene, json, csv } => {
            let sc = squatjump::load_scene(&scene.scene, &scene.overrides())?;
            let measured = squatjump::scene::load_measured_grf(&sc)?;
            let model = Model::build(&sc);
            let result = squatjump::simulate(&model, landing());
            let summary = analysis::summarize_against(&result, measured.as_ref());
            if let Some(path) = csv {
                output::write_atomic(&path, &output::record_csv(&result.record)?)?;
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

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
