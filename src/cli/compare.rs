//! `squatjump compare`: one scene run once per contact setting, side by side.

use std::path::PathBuf;

use rayon::prelude::*;

use squatjump::{analysis, output, Model, Override, RolloutOptions};

use super::args::SceneArgs;
use super::out::{out, outln};

#[derive(clap::Args)]
/// `squatjump compare`.
pub(crate) struct CompareArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Print a JSON array of `run --json` objects, each with a `contact` key.
    #[arg(long)]
    json: bool,
    /// Write a report directory with the settings overlaid on each plot, a stick figure
    /// per setting, summary.json and one CSV per setting.
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
}

/// Runs `squatjump compare`.
pub(crate) fn compare(a: &CompareArgs) -> anyhow::Result<()> {
    let mut overrides = a.scene.overrides();
    // `--contact` is a list here: each setting is applied on its own, below.
    let contacts = a.scene.changes.contact.clone();
    overrides.retain(|o| !matches!(o, Override::Contact(_)));
    let base = super::args::load(&a.scene.scene, &overrides)?;
    let shipped = super::args::load(&a.scene.scene, &[])?;
    let condition = output::Condition::new(&shipped, &overrides, &base);
    let names: Vec<String> = match contacts {
        None => base.contact_settings.keys().cloned().collect(),
        Some(list) => list.split(',').map(|n| n.trim().to_string()).collect(),
    };
    let measured = squatjump::scene::load_measured_grf(&base)?;
    // Each setting is the base scene with `--contact NAME` applied, validated as such.
    let scenes = names
        .iter()
        .map(|name| {
            let mut with = overrides.clone();
            with.push(Override::Contact(name.clone()));
            super::args::load(&a.scene.scene, &with)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let simulate = if a.report.is_some() {
        squatjump::rollout::simulate_with_poses
    } else {
        squatjump::simulate
    };
    let results: Vec<squatjump::RolloutResult> = scenes
        .par_iter()
        .map(|sc| simulate(&Model::build(sc), RolloutOptions::landing()))
        .collect();
    let runs: Vec<output::ContactRun> = results
        .iter()
        .zip(&names)
        .map(|(result, name)| output::ContactRun {
            contact: name.clone(),
            summary: analysis::summarize_against(
                result,
                measured.as_ref(),
                base.measurement.as_ref(),
            ),
        })
        .collect();
    if let Some(dir) = &a.report {
        output::report::write_report(
            dir,
            &output::report::Report {
                title: format!(
                    "{} — contact settings compared",
                    condition.title(&base.name)
                ),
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
                measured_heading: condition.report_heading(),
            },
        )?;
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&runs)?)?;
    } else {
        out!("{}", output::compare_table_of(&base, &condition, &runs))?;
    }
    Ok(())
}
