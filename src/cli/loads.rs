//! `squatjump loads`: the jump height optimised at each extra load, and the load at which
//! the model no longer leaves the ground.

use squatjump::predict::{self, loads};
use squatjump::search::{self, Goal};
use squatjump::{output, Model, RolloutOptions};

use super::args::{dash, one_on_stdout, SearchArgs};
use super::exit::RunFailed;
use super::out::{outln, report_text};
use super::progress::progress;
use super::search::with_timings;

/// `squatjump loads`.
#[derive(clap::Args)]
pub(crate) struct LoadsArgs {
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
}

/// Runs `squatjump loads`.
pub(crate) fn loads(a: &LoadsArgs) -> anyhow::Result<()> {
    let search = &a.search;
    anyhow::ensure!(
        search.scene.changes.load.is_none(),
        "--load does not apply to `loads`: give the loads with --loads"
    );
    anyhow::ensure!(
        search.write_scene.is_none(),
        "--write-scene does not apply to `loads`"
    );
    let text_to_stderr = one_on_stdout(&[(dash(&search.out), "--out -")], search.json)?;
    let sc = search.scene.load()?;
    let options = loads::LoadsOptions {
        search: search.options(search::defaults::OPTIMIZE_COOLING)?,
        checkpoints: search.checkpoint_dirs(),
    };
    let bar = progress((search.budget * a.loads.len()) as u64, "evaluations");
    let report = loads::run(&sc, &a.loads, &options, &|n| bar.set_position(n as u64))?;
    bar.finish_and_clear();
    let json = serde_json::to_string_pretty(&report)?;
    if let Some(path) = &search.out {
        super::out::write_output(path, json.as_bytes())?;
    }
    if search.json {
        outln!("{json}")?;
        // The human report lists these; beside JSON they go to stderr.
        for m in &report.messages {
            eprintln!("note: {m}");
        }
    } else {
        let text = output::predict::loads_text(&sc, &report, options.search.threads);
        report_text(&text, text_to_stderr)?;
    }
    if let Some(dir) = &search.report {
        loads_report(dir, &sc, &report)?;
    }
    Ok(())
}

/// `loads --report DIR`: the best run at the lightest load that jumped (figure and plots),
/// and the load–height points with the regression line and the zero-height load.
pub(crate) fn loads_report(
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
    let best = squatjump::rollout::simulate_with_poses(
        &Model::build(&best_scene),
        RolloutOptions::landing(),
    );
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
            measured_heading: None,
        },
    )?;
    Ok(())
}
