//! `squatjump run`: one squat jump, its summary, and its CSV, STO and report outputs.

use std::path::{Path, PathBuf};

use squatjump::scene::shipped;
use squatjump::{analysis, output, Model, RolloutOptions};

use super::args::OverrideArgs;
use super::exit::{require_jump, Internal};

#[derive(clap::Args)]
/// `squatjump run`.
pub(crate) struct RunArgs {
    /// The scene file (RON), or the name of a shipped scene (sj_bw, sj_bw_model_a, sj_25kg,
    /// sj_50kg) when no such file exists; default: sj_bw, the body-weight jump SJbw.
    scene: Option<PathBuf>,
    #[command(flatten)]
    changes: OverrideArgs,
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
}

/// Runs `squatjump run`.
pub(crate) fn run(a: &RunArgs) -> anyhow::Result<()> {
    let overrides = a.changes.overrides();
    let sc = match &a.scene {
        Some(path) => super::args::load(path, &overrides)?,
        None => match shipped::scene(Path::new(shipped::DEFAULT_SCENE)) {
            Some(s) => squatjump::scene::load_shipped(s, &overrides)?,
            None => return Err(Internal("the default scene is not shipped".into()).into()),
        },
    };
    let measured = squatjump::scene::load_measured_grf(&sc)?;
    let model = Model::try_build(&sc).map_err(|e| Internal(e.to_string()))?;
    let result = if a.report.is_some() {
        squatjump::rollout::simulate_with_poses(&model, RolloutOptions::landing())
    } else {
        squatjump::simulate(&model, RolloutOptions::landing())
    };
    let summary = analysis::summarize_against(&result, measured.as_ref());
    if let Some(path) = &a.csv {
        output::write_atomic(path, &output::record_csv(&result.record)?)?;
        // FILE.json beside FILE.csv: the scene's settings and the summary.
        let mut sidecar = path.clone().into_os_string();
        sidecar.push(".json");
        output::write_atomic(
            Path::new(&sidecar),
            &output::run_settings_json(&sc, &summary)?,
        )?;
    }
    if let Some(path) = &a.sto {
        output::write_atomic(path, &output::sto::record_sto(&sc.name, &result.record))?;
    }
    if let Some(dir) = &a.report {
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
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print!(
            "{}",
            output::human_summary(&sc, &summary, &analysis::extras(&result))
        );
    }
    require_jump(&format!("the run of {}", sc.name), &summary)
}
