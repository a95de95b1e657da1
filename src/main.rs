//! The `squatjump` command line: a thin layer over the library.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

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

fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Run { scene, json, csv } => {
            let sc = squatjump::load_scene(&scene.scene, &scene.overrides())?;
            let model = Model::build(&sc);
            let result = squatjump::simulate(
                &model,
                RolloutOptions {
                    stop: StopAt::Landing,
                    ..RolloutOptions::default()
                },
            );
            let summary = analysis::summarize(&result);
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
