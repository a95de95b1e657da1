//! `squatjump run`: one squat jump, its summary, and its CSV, STO and report outputs.

use std::path::{Path, PathBuf};

use squatjump::scene::shipped;
use squatjump::{analysis, output, Model, RolloutOptions};

use super::args::{dash, one_on_stdout, OverrideArgs};
use super::exit::{require_jump, Internal};
use super::out::{outln, report_text};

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
    /// settings, activation clock included, and the summary). `-`: standard output (no
    /// FILE.json; the human summary goes to standard error). A FIFO or device is written
    /// in place (no FILE.json), a symbolic link's target replaced atomically.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Write the per-step record as an OpenSim storage file (.sto; angles in rad).
    /// `-`: standard output.
    #[arg(long, value_name = "FILE")]
    sto: Option<PathBuf>,
    /// Write a report directory: plots (SVG, PNG), report.html (summary table, plots,
    /// animated stick figure; open it in a browser), summary.json and record.csv.
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
}

/// The scene a run names (the default scene if none), with `overrides` applied.
fn load_run_scene(
    scene: Option<&Path>,
    overrides: &[squatjump::Override],
) -> anyhow::Result<squatjump::Scene> {
    Ok(match scene {
        Some(path) => super::args::load(path, overrides)?,
        None => match shipped::scene(Path::new(shipped::DEFAULT_SCENE)) {
            Some(s) => squatjump::scene::load_shipped(s, overrides)?,
            None => return Err(Internal("the default scene is not shipped".into()).into()),
        },
    })
}

/// Runs `squatjump run`. `-` as the CSV or storage file is standard output; the human
/// summary then goes to standard error, and `--json` beside it is refused (two documents on
/// one stream).
pub(crate) fn run(a: &RunArgs) -> anyhow::Result<()> {
    let text_to_stderr = one_on_stdout(
        &[(dash(&a.csv), "--csv -"), (dash(&a.sto), "--sto -")],
        a.json,
    )?;
    let overrides = a.changes.overrides();
    let sc = load_run_scene(a.scene.as_deref(), &overrides)?;
    let shipped = load_run_scene(a.scene.as_deref(), &[])?;
    let condition = output::Condition::new(&shipped, &overrides, &sc);
    let measured = squatjump::scene::load_measured_grf(&sc)?;
    let model = Model::try_build(&sc).map_err(|e| Internal(e.to_string()))?;
    let result = if a.report.is_some() {
        squatjump::rollout::simulate_with_poses(&model, RolloutOptions::landing())
    } else {
        squatjump::simulate(&model, RolloutOptions::landing())
    };
    let summary = analysis::summarize_against(&result, measured.as_ref(), sc.measurement.as_ref());
    if let Some(path) = &a.csv {
        write_csv(path, &sc, &summary, &result)?;
    }
    if let Some(path) = &a.sto {
        super::out::write_output(path, &output::sto::record_sto(&sc.name, &result.record))?;
    }
    if let Some(dir) = &a.report {
        output::report::write_report(
            dir,
            &output::report::Report {
                title: format!("{} — run", condition.title(&sc.name)),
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
                measured_heading: condition.report_heading(),
            },
        )?;
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&summary)?)?;
    } else {
        let text = output::human_summary_of(&sc, &condition, &summary, &analysis::extras(&result));
        report_text(&text, text_to_stderr)?;
    }
    require_jump(&format!("the run of {}", sc.name), &summary)
}

/// Writes the per-step record to `path` and, beside a regular file, FILE.json: the scene's
/// settings and the summary; none beside standard output or a special file (a FIFO, a
/// device).
fn write_csv(
    path: &Path,
    sc: &squatjump::Scene,
    summary: &analysis::RunSummary,
    result: &squatjump::RolloutResult,
) -> anyhow::Result<()> {
    let sidecar = output::is_regular_or_new(path).then(|| {
        let mut s = path.to_path_buf().into_os_string();
        s.push(".json");
        PathBuf::from(s)
    });
    super::out::write_output(path, &output::record_csv(&result.record)?)?;
    match sidecar {
        Some(p) => output::write_atomic(&p, &output::run_settings_json(sc, summary)?)?,
        None if output::is_stdout(path) => {}
        None => eprintln!(
            "note: {} is not a regular file, so no settings JSON is written beside it",
            path.display()
        ),
    }
    Ok(())
}
