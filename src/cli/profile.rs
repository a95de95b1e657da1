//! `squatjump profile`: how well the timings of a `match` or `optimize` result are
//! determined, as intervals around the best value.

use std::path::PathBuf;

use squatjump::output;
use squatjump::search::{self, goal_name, goal_terms, Goal};

use super::args::{ProfileArgs, SceneArgs};
use super::exit::RunFailed;
use super::out::{out, outln};
use super::search::run_profile;

/// `squatjump profile`.
#[derive(clap::Args)]
pub(crate) struct ProfileCommandArgs {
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
}

/// Runs `squatjump profile`.
pub(crate) fn profile(a: &ProfileCommandArgs) -> anyhow::Result<()> {
    let sc = a.scene.load()?;
    let text = std::fs::read_to_string(&a.timings_from)
        .map_err(|e| anyhow::anyhow!("{}: {e}", a.timings_from.display()))?;
    let saved = search::SavedResult::parse(&text)
        .map_err(|m| anyhow::anyhow!("{}: {m}", a.timings_from.display()))?;
    let goal = saved.goal()?;
    if let Goal::Match(terms) = &goal {
        search::check_targets(&sc, terms)?;
    }
    let mut vars = search::variables(&sc, &goal, saved.has_initial_activation());
    if saved.has_foot_contact() {
        vars.extend(search::foot_contact_variables(&sc));
    }
    let best_x = saved.values(&vars)?;
    let best_score = search::score(&sc, &vars, &goal, &best_x);
    if best_score >= search::FAILURE_SCORE {
        return Err(RunFailed(format!(
            "the timings of {} do not jump in this scene",
            a.timings_from.display()
        ))
        .into());
    }
    let threads = a
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let p = run_profile(
        &sc,
        &vars,
        &goal,
        (&best_x, best_score),
        &a.profile.options(a.seed, threads),
        None,
    )?;
    if a.json {
        let report = search::ProfileReport::new(&sc, &goal, &vars, &best_x, best_score, p);
        outln!("{}", serde_json::to_string_pretty(&report.value()?)?)?;
    } else {
        outln!(
            "{} — {} ({}), activation clock {}, hold {} s, score {:.4} at the given timings",
            sc.name,
            goal_name(&goal),
            goal_terms(&goal).join(", "),
            sc.activation.clock.name(),
            sc.hold_s,
            best_score
        )?;
        out!("{}", output::intervals_text(&p, &vars))?;
    }
    Ok(())
}
