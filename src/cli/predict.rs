//! The `loads` and `one-rep-max` reports.

use crate::*;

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
pub(crate) fn one_rep_max_report(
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
            protocol: Protocol::Lift(options.standing),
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
