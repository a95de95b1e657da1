//! The reports of a search and of a profile: what `match`, `optimize` and `profile` print
//! with `--json`, and what a sweep point of those actions records (the same report without
//! the keys that vary from run to run or are fixed by the scene).

use std::collections::BTreeMap;

use serde::Serialize;

use super::{Goal, ProfileResult, SearchOptions, SearchResult, Variable};
use crate::analysis::RunSummary;
use crate::error::{Error, Result};
use crate::scene::Scene;

/// The name of a goal, as the reports spell it: `match`, `optimize` or `lift`.
pub fn goal_name(goal: &Goal) -> &'static str {
    match goal {
        Goal::Match(_) => "match",
        Goal::Optimize => "optimize",
        Goal::Lift(_) => "lift",
    }
}

/// The score terms of a goal (none but for matching).
pub fn goal_terms(goal: &Goal) -> Vec<&'static str> {
    match goal {
        Goal::Match(terms) => terms.iter().map(|t| t.name()).collect(),
        Goal::Optimize | Goal::Lift(_) => Vec::new(),
    }
}

/// Name -> value of each variable.
pub fn named_values(vars: &[Variable], x: &[f64]) -> BTreeMap<String, f64> {
    vars.iter()
        .zip(x)
        .map(|(v, x)| (v.name.clone(), *x))
        .collect()
}

/// The intervals of a profile as {name: [lo, hi]}: the others re-optimised, then the others
/// held at the best point.
pub fn interval_maps(
    p: &ProfileResult,
) -> (BTreeMap<String, [f64; 2]>, BTreeMap<String, [f64; 2]>) {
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

/// The report of a search (`match`/`optimize --json`).
#[derive(Debug, Clone, Serialize)]
pub struct SearchReport {
    /// `match` or `optimize`.
    pub goal: &'static str,
    /// The score terms of a match.
    pub score_terms: Vec<&'static str>,
    /// The search method's name.
    pub method: &'static str,
    /// The seed.
    pub seed: u64,
    /// Name -> best value of each variable.
    pub best_variables: BTreeMap<String, f64>,
    /// The best score.
    pub best_score: f64,
    /// Name -> `"lower"` or `"upper"` for each variable whose best value lies within 2 % of
    /// its range from that bound (where the bound may have stopped the search).
    pub variables_at_bounds: BTreeMap<String, &'static str>,
    /// The jump height of the best run, m.
    pub jump_height_m: Option<f64>,
    /// Objective calls.
    pub evaluations: usize,
    /// Rollouts simulated.
    pub rollouts: usize,
    /// Rollouts of simulated annealing's speculation that the chain did not use.
    pub discarded_rollouts: usize,
    /// Wall time, s.
    pub wall_s: f64,
    /// Evaluations per second of wall time.
    pub evaluations_per_s: f64,
    /// Whether the search stopped early.
    pub interrupted: bool,
    /// {name: [lo, hi]}: the others re-optimised (a profile); absent without a profile.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub intervals: Option<BTreeMap<String, [f64; 2]>>,
    /// {name: [lo, hi]}: the others held at the best point.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub intervals_others_fixed: Option<BTreeMap<String, [f64; 2]>>,
    /// The intervals in full (tolerance, open ends, evaluations).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile: Option<ProfileResult>,
    /// The scene's activation clock.
    pub activation_clock: &'static str,
    /// The scene's hold, s.
    pub hold_s: f64,
    /// The summary of the best run, to landing.
    pub best_run: RunSummary,
}

impl SearchReport {
    /// The keys a sweep point of a `match` or `optimize` action records: the report's but
    /// the wall times, the rollouts (they depend on a resumption), the speculation, the
    /// interruption, the intervals and the scene's clock and hold.
    pub const POINT_KEYS: [&'static str; 9] = [
        "goal",
        "score_terms",
        "method",
        "seed",
        "best_variables",
        "best_score",
        "jump_height_m",
        "evaluations",
        "best_run",
    ];

    /// The report of a search of `scene` for `goal` over `vars` with `options`, its result,
    /// the summary of its best run, and the profile of the best point, if one was made.
    pub fn new(
        scene: &Scene,
        goal: &Goal,
        vars: &[Variable],
        options: &SearchOptions,
        result: &SearchResult,
        best_run: RunSummary,
        profile: Option<ProfileResult>,
    ) -> SearchReport {
        let maps = profile.as_ref().map(interval_maps);
        SearchReport {
            goal: goal_name(goal),
            score_terms: goal_terms(goal),
            method: options.method.name(),
            seed: options.seed,
            best_variables: named_values(vars, &result.best_x),
            best_score: result.best_score,
            variables_at_bounds: (vars.iter().zip(&result.best_x))
                .filter_map(|(v, x)| v.near_bound(*x).map(|b| (v.name.clone(), b)))
                .collect(),
            jump_height_m: best_run.jump_height_m,
            evaluations: result.evaluations,
            rollouts: result.rollouts,
            discarded_rollouts: result.discarded,
            wall_s: result.wall_s,
            evaluations_per_s: result.evaluations as f64 / result.wall_s.max(1e-9),
            interrupted: result.interrupted,
            intervals: maps.as_ref().map(|m| m.0.clone()),
            intervals_others_fixed: maps.map(|m| m.1),
            profile,
            activation_clock: scene.activation.clock.name(),
            hold_s: scene.hold_s,
            best_run,
        }
    }

    /// The report as a sweep point records it: [`SearchReport::POINT_KEYS`] only.
    pub fn point_value(&self) -> Result<serde_json::Value> {
        only(self, &Self::POINT_KEYS)
    }
}

/// The report of a profile (`profile --json`).
#[derive(Debug, Clone, Serialize)]
pub struct ProfileReport {
    /// `match` or `optimize`.
    pub goal: &'static str,
    /// The score terms of a match.
    pub score_terms: Vec<&'static str>,
    /// Name -> value of each variable at the profiled point.
    pub best_variables: BTreeMap<String, f64>,
    /// The score there.
    pub best_score: f64,
    /// {name: [lo, hi]}: the others re-optimised.
    pub intervals: BTreeMap<String, [f64; 2]>,
    /// {name: [lo, hi]}: the others held at the point.
    pub intervals_others_fixed: BTreeMap<String, [f64; 2]>,
    /// The intervals in full.
    pub profile: ProfileResult,
    /// The scene's activation clock.
    pub activation_clock: &'static str,
    /// The scene's hold, s.
    pub hold_s: f64,
}

impl ProfileReport {
    /// The keys a sweep point of a `profile` action records: all but the scene's clock
    /// and hold.
    pub const POINT_KEYS: [&'static str; 7] = [
        "goal",
        "score_terms",
        "best_variables",
        "best_score",
        "intervals",
        "intervals_others_fixed",
        "profile",
    ];

    /// The report of the profile `profile` of `scene` for `goal` at `x` (score `score`).
    pub fn new(
        scene: &Scene,
        goal: &Goal,
        vars: &[Variable],
        x: &[f64],
        score: f64,
        profile: ProfileResult,
    ) -> ProfileReport {
        let (intervals, intervals_others_fixed) = interval_maps(&profile);
        ProfileReport {
            goal: goal_name(goal),
            score_terms: goal_terms(goal),
            best_variables: named_values(vars, x),
            best_score: score,
            intervals,
            intervals_others_fixed,
            profile,
            activation_clock: scene.activation.clock.name(),
            hold_s: scene.hold_s,
        }
    }

    /// The report as JSON, its keys in order (as every JSON object squatjump prints).
    pub fn value(&self) -> Result<serde_json::Value> {
        serde_json::to_value(self).map_err(|e| Error::internal(format!("JSON: {e}")))
    }

    /// The report as a sweep point records it: [`ProfileReport::POINT_KEYS`] only.
    pub fn point_value(&self) -> Result<serde_json::Value> {
        only(self, &Self::POINT_KEYS)
    }
}

/// A report as a JSON object with only the given keys.
fn only<T: Serialize>(report: &T, keys: &[&str]) -> Result<serde_json::Value> {
    let mut v = serde_json::to_value(report).map_err(|e| Error::internal(format!("JSON: {e}")))?;
    if let serde_json::Value::Object(m) = &mut v {
        m.retain(|k, _| keys.contains(&k.as_str()));
    }
    Ok(v)
}
