//! The `squatjump` command line: a thin layer over the library.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use rayon::prelude::*;

use squatjump::scene::TorqueModel;
use squatjump::{analysis, output, Model, Override, RolloutOptions, StopAt};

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

#[derive(Subcommand)]
enum Command {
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
