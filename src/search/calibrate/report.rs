//! The report of a calibration: the combined score, the shared parameters, and per condition
//! its score, every term beside the athlete's value, its timings and its best run.

use std::collections::BTreeMap;

use serde::Serialize;

use super::Calibration;
use crate::analysis::{summarize_measured, RunSummary};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::rollout::{simulate_with_poses, RolloutOptions};
use crate::scene::{Scene, ScoreTerm};
use crate::search::{match_score, term_values, SearchOptions, SearchResult};

/// Whether a score term is read at toe-off (an angle or a velocity), not off the push-off.
pub fn is_toe_off_term(term: ScoreTerm) -> bool {
    !matches!(
        term,
        ScoreTerm::PeakGrf | ScoreTerm::PeakGrfTime | ScoreTerm::PropulsiveTime
    )
}

/// One score term of a condition's best run.
#[derive(Debug, Clone, Serialize)]
pub struct TermReport {
    /// The term's name (`knee_angle`).
    pub term: &'static str,
    /// Whether the calibration scored it.
    pub scored: bool,
    /// The simulated value (deg, m/s, N, s), as the scene's `measurement` measures it.
    pub simulated: Option<f64>,
    /// The athlete's.
    pub target: Option<f64>,
    /// Weight × (simulated − target), in deg-equivalents.
    pub weighted_difference: Option<f64>,
}

/// One condition of a calibration's best point.
#[derive(Debug, Clone, Serialize)]
pub struct ConditionReport {
    /// The scene's name.
    pub name: String,
    /// The scene file.
    pub file: String,
    /// The terms the calibration scored.
    pub score_terms: Vec<&'static str>,
    /// Its matching score over them.
    pub score: f64,
    /// The score over the scored terms read at toe-off alone (angles and velocities).
    pub toe_off_score: f64,
    /// The score over every toe-off term the scene has a target for (the barbell's velocity
    /// included where it has one, scored or not).
    pub toe_off_score_all_targets: f64,
    /// Every term with a target, scored or not.
    pub terms: Vec<TermReport>,
    /// Its own variables at the best point (s for times), by name.
    pub variables: BTreeMap<String, f64>,
    /// The summary of its best run, to landing.
    pub best_run: RunSummary,
}

/// The report of a calibration (`calibrate --json`).
#[derive(Debug, Clone, Serialize)]
pub struct CalibrationReport {
    /// The calibration file.
    pub calibration: String,
    /// The search method's name.
    pub method: &'static str,
    /// The seed.
    pub seed: u64,
    /// The root mean square of the conditions' scores at the best point.
    pub score: f64,
    /// Each shared parameter's value at the best point, by its path.
    pub shared: BTreeMap<String, f64>,
    /// The shared parameters' bounds, by path.
    pub shared_bounds: BTreeMap<String, [f64; 2]>,
    /// Name -> `"lower"` or `"upper"` for every variable (shared or a condition's) within 2 %
    /// of its range from that bound.
    pub variables_at_bounds: BTreeMap<String, &'static str>,
    /// How well each shared parameter is known ([`super::shared_intervals`]); absent
    /// without them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shared_intervals: Option<BTreeMap<String, super::SharedInterval>>,
    /// The conditions.
    pub conditions: Vec<ConditionReport>,
    /// Objective calls (candidates; each simulates every condition).
    pub evaluations: usize,
    /// Candidates simulated.
    pub rollouts: usize,
    /// Wall time, s.
    pub wall_s: f64,
    /// Evaluations per second of wall time.
    pub evaluations_per_s: f64,
    /// Whether the search stopped early.
    pub interrupted: bool,
}

impl Calibration {
    /// The calibrated scenes at a point: each condition's scene with the shared parameters
    /// and its own variables set.
    pub fn scenes(&self, x: &[f64]) -> Result<Vec<Scene>> {
        (0..self.conditions.len())
            .map(|c| self.condition_scene(c, x))
            .collect()
    }

    /// The report of a calibration's result: each condition's best run simulated to landing.
    pub fn report(
        &self,
        options: &SearchOptions,
        result: &SearchResult,
    ) -> Result<CalibrationReport> {
        let x = &result.best_x;
        let vars = self.variables();
        let mut conditions = Vec::new();
        for (c, cond) in self.conditions.iter().enumerate() {
            let scene = self.condition_scene(c, x)?;
            let model = Model::try_build(&scene).map_err(|e| Error::internal(e.to_string()))?;
            let run = simulate_with_poses(&model, RolloutOptions::landing());
            let best_run = summarize_measured(&run, scene.measurement.as_ref());
            let with_target: Vec<ScoreTerm> = ScoreTerm::ALL
                .into_iter()
                .filter(|t| term_values(&scene, *t, &best_run).1.is_some())
                .filter(|t| *t != ScoreTerm::BarbellVy || scene.barbell.is_some())
                .collect();
            let terms = (with_target.iter())
                .map(|&t| {
                    let (simulated, target, weight) = term_values(&scene, t, &best_run);
                    TermReport {
                        term: t.name(),
                        scored: cond.terms.contains(&t),
                        simulated,
                        target,
                        weighted_difference: simulated.zip(target).map(|(s, m)| weight * (s - m)),
                    }
                })
                .collect();
            let toe_off: Vec<ScoreTerm> = cond
                .terms
                .iter()
                .copied()
                .filter(|t| is_toe_off_term(*t))
                .collect();
            let toe_off_all: Vec<ScoreTerm> = with_target
                .iter()
                .copied()
                .filter(|t| is_toe_off_term(*t))
                .collect();
            let own = self.condition_point(c, x);
            let prefix = format!("{}.", cond.scene.name);
            conditions.push(ConditionReport {
                name: cond.scene.name.clone(),
                file: cond.file.display().to_string(),
                score_terms: cond.terms.iter().map(|t| t.name()).collect(),
                score: self.condition_score(c, x),
                toe_off_score: match_score(&scene, &toe_off, &best_run),
                toe_off_score_all_targets: match_score(&scene, &toe_off_all, &best_run),
                terms,
                variables: (cond.vars.iter().zip(own))
                    .map(|(v, &value)| {
                        (
                            v.name.strip_prefix(&prefix).unwrap_or(&v.name).to_string(),
                            value,
                        )
                    })
                    .collect(),
                best_run,
            });
        }
        Ok(CalibrationReport {
            calibration: self.file.display().to_string(),
            method: options.method.name(),
            seed: options.seed,
            score: result.best_score,
            shared: (self.shared_values(x).into_iter())
                .map(|(p, v)| (p.to_string(), v))
                .collect(),
            shared_bounds: (self.shared.iter())
                .map(|s| (s.path.clone(), [s.lo, s.hi]))
                .collect(),
            variables_at_bounds: (vars.iter().zip(x))
                .filter_map(|(v, &value)| v.near_bound(value).map(|b| (v.name.clone(), b)))
                .collect(),
            shared_intervals: None,
            conditions,
            evaluations: result.evaluations,
            rollouts: result.rollouts,
            wall_s: result.wall_s,
            evaluations_per_s: result.evaluations as f64 / result.wall_s.max(1e-9),
            interrupted: result.interrupted,
        })
    }
}
