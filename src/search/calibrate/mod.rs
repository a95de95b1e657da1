//! Calibration (docs/model.md §20): one subject for several conditions. The parameters the
//! conditions share (the athlete's body: foot contact, tendons), named by their `--set` paths
//! in a calibration file, are searched together with each condition's own variables (its
//! timings, and its fall when the fall is on), minimising the root mean square of the
//! conditions' matching scores.
//!
//! A candidate's conditions are scored in parallel inside the search's pool, each from t = 0
//! (the shared parameters change the start's rest); the search itself is the same driver as
//! `match`'s, so it is deterministic whatever the thread count, checkpointed and resumable.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::scene::{load_scene, value_at, with_values, Override, Scene};

mod intervals;
mod report;

pub use intervals::{shared_intervals, IntervalOptions, SharedInterval};
pub use report::{is_toe_off_term, CalibrationReport, ConditionReport, TermReport};

use super::checkpoint::fingerprint_text;
use super::driver::{drive, Problem};
use super::{score, variables, Goal, Method, Part, ScoreTerm, SearchOptions, SearchResult};
use super::{Variable, FAILURE_SCORE};

/// A calibration file, as written.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationFile {
    /// The conditions, each a scene file (relative to the calibration file).
    pub conditions: Vec<ConditionFile>,
    /// The shared parameters searched. Empty: the timings alone, each condition its own.
    #[serde(default)]
    pub shared: Vec<SharedFile>,
    /// The subject file the calibrated scenes refer to, written beside them.
    pub subject_file: String,
}

/// One condition of a calibration file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ConditionFile {
    /// The scene file, relative to the calibration file.
    pub scene: String,
    /// The terms its score compares; `None`: the scene's `match_score` and the push-off
    /// terms `PropulsiveTime` and `PeakGrf` where the scene has targets for them.
    #[serde(default)]
    pub score: Option<Vec<ScoreTerm>>,
    /// Whether its timings (and fall) are searched; `false` keeps the scene's, so that only
    /// the shared parameters move (a recovery test on synthetic data).
    #[serde(default = "searched")]
    pub search_timings: bool,
}

fn searched() -> bool {
    true
}

/// One shared parameter of a calibration file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SharedFile {
    /// The dotted `--set` path of a number in every condition's scene.
    pub path: String,
    /// Its bounds (lo, hi), in its own unit.
    pub bounds: (f64, f64),
    /// How it is searched: evenly in the value, or in its base-10 logarithm.
    #[serde(default)]
    pub scale: Scale,
}

/// How a shared parameter is searched.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
pub enum Scale {
    /// Evenly in the value.
    #[default]
    Linear,
    /// Evenly in its base-10 logarithm (a stiffness whose bounds span decades).
    Log,
}

/// A condition, loaded: its scene (the calibration file's, with the command's overrides),
/// its score terms and its own variables.
#[derive(Debug, Clone)]
pub struct Condition {
    /// The scene file.
    pub file: PathBuf,
    /// The loaded scene.
    pub scene: Scene,
    /// The terms its score compares.
    pub terms: Vec<ScoreTerm>,
    /// Its own variables: the timings, and the fall when the fall is on.
    pub vars: Vec<Variable>,
}

/// A shared parameter, checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Shared {
    /// The dotted path.
    pub path: String,
    /// Bounds, in the parameter's unit.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// How it is searched.
    pub scale: Scale,
}

impl Shared {
    /// The parameter's value at a search coordinate.
    pub fn value(&self, coordinate: f64) -> f64 {
        match self.scale {
            Scale::Linear => coordinate,
            Scale::Log => 10f64.powf(coordinate),
        }
    }

    fn coordinate(&self, value: f64) -> f64 {
        match self.scale {
            Scale::Linear => value,
            Scale::Log => value.log10(),
        }
    }
}

/// A calibration, loaded and checked.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The calibration file.
    pub file: PathBuf,
    /// The conditions.
    pub conditions: Vec<Condition>,
    /// The shared parameters.
    pub shared: Vec<Shared>,
    /// The subject file the calibrated scenes refer to.
    pub subject_file: String,
}

/// The default score terms of a condition: the scene's `match_score` and the push-off terms
/// that it has targets for.
pub fn default_terms(scene: &Scene) -> Vec<ScoreTerm> {
    let mut terms = scene.match_score.clone();
    let t = &scene.targets;
    for (term, have) in [
        (ScoreTerm::PropulsiveTime, t.propulsive_s.is_some()),
        (ScoreTerm::PeakGrf, t.peak_grf_n.is_some()),
    ] {
        if have && !terms.contains(&term) {
            terms.push(term);
        }
    }
    terms
}

/// Reads and checks a calibration file. `scenes`, when not empty, replaces its conditions'
/// scene files (with the default score terms); `overrides` apply to every condition's scene,
/// and `terms`, when not empty, replaces every condition's score terms.
pub fn load_calibration(
    file: &Path,
    scenes: &[PathBuf],
    overrides: &[Override],
    terms: &[ScoreTerm],
) -> Result<Calibration> {
    let text = crate::scene::read(file)?;
    let raw: CalibrationFile = crate::scene::parse(file, &text)?;
    let invalid = |field: String, message: String| Error::Invalid {
        path: file.to_path_buf(),
        field,
        message,
    };
    let dir = crate::scene::scene_dir(file);
    let listed: Vec<(PathBuf, Option<Vec<ScoreTerm>>, bool)> = if scenes.is_empty() {
        (raw.conditions.iter())
            .map(|c| (dir.join(&c.scene), c.score.clone(), c.search_timings))
            .collect()
    } else {
        scenes.iter().map(|p| (p.clone(), None, true)).collect()
    };
    if listed.is_empty() {
        return Err(invalid(
            "conditions".into(),
            "no condition to calibrate".into(),
        ));
    }
    let conditions = load_conditions(listed, overrides, terms, &invalid)?;
    let shared = check_shared(&raw.shared, &conditions, &invalid)?;
    Ok(Calibration {
        file: file.to_path_buf(),
        conditions,
        shared,
        subject_file: raw.subject_file,
    })
}

/// An error of the calibration file: its field and what is wrong.
type Invalid<'a> = dyn Fn(String, String) -> Error + 'a;

/// Loads the listed conditions (scene file, score terms, whether its timings are searched):
/// each scene with the overrides, its terms checked against its targets, its own variables
/// named `CONDITION.variable`; two conditions of one name are refused.
fn load_conditions(
    listed: Vec<(PathBuf, Option<Vec<ScoreTerm>>, bool)>,
    overrides: &[Override],
    terms: &[ScoreTerm],
    invalid: &Invalid,
) -> Result<Vec<Condition>> {
    let mut conditions = Vec::new();
    for (i, (path, score, search_timings)) in listed.into_iter().enumerate() {
        let scene = load_scene(&path, overrides)?;
        let terms = match (terms.is_empty(), score) {
            (false, _) => terms.to_vec(),
            (true, Some(t)) => t,
            (true, None) => default_terms(&scene),
        };
        if terms.is_empty() {
            return Err(invalid(
                format!("conditions[{i}].score"),
                "no quantity to score".into(),
            ));
        }
        super::check_targets(&scene, &terms)?;
        let own = if search_timings {
            variables(&scene, &Goal::Match(terms.clone()), false)
        } else {
            Vec::new()
        };
        let vars = own
            .into_iter()
            .map(|v| Variable {
                name: format!("{}.{}", scene.name, v.name),
                ..v
            })
            .collect();
        conditions.push(Condition {
            file: path,
            scene,
            terms,
            vars,
        });
    }
    for (i, a) in conditions.iter().enumerate() {
        if conditions[..i].iter().any(|b| b.scene.name == a.scene.name) {
            return Err(invalid(
                "conditions".into(),
                format!("two conditions are named `{}`", a.scene.name),
            ));
        }
    }
    Ok(conditions)
}

/// Checks the shared parameters of the file against the conditions: finite bounds, positive
/// for a `Log` one, each path named once and holding one value in every condition.
fn check_shared(
    raw: &[SharedFile],
    conditions: &[Condition],
    invalid: &Invalid,
) -> Result<Vec<Shared>> {
    let mut shared = Vec::new();
    for (i, s) in raw.iter().enumerate() {
        let field = format!("shared[{i}]");
        let (lo, hi) = s.bounds;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(invalid(
                format!("{field}.bounds"),
                format!("need finite lo < hi, got ({lo}, {hi})"),
            ));
        }
        if s.scale == Scale::Log && lo <= 0.0 {
            return Err(invalid(
                format!("{field}.bounds"),
                format!("a Log parameter needs positive bounds, got ({lo}, {hi})"),
            ));
        }
        if raw[..i].iter().any(|o| o.path == s.path) {
            return Err(invalid(
                format!("{field}.path"),
                format!("`{}` is named twice", s.path),
            ));
        }
        check_shared_path(conditions, &s.path, (lo, hi))
            .map_err(|m| invalid(format!("{field}.path"), m))?;
        shared.push(Shared {
            path: s.path.clone(),
            lo,
            hi,
            scale: s.scale,
        });
    }
    Ok(shared)
}

/// Checks that a shared path names a number with the same value in every condition, inside
/// the bounds. A point whose values a condition's scene refuses (a foot too soft to rest on)
/// scores as a failure.
fn check_shared_path(
    conditions: &[Condition],
    path: &str,
    (lo, hi): (f64, f64),
) -> std::result::Result<(), String> {
    let mut first: Option<(f64, &str)> = None;
    for c in conditions {
        let v = value_at(&c.scene, path).map_err(|m| format!("{}: {m}", c.scene.name))?;
        match first {
            None => first = Some((v, &c.scene.name)),
            Some((f, name)) if f != v => {
                return Err(format!(
                    "`{path}` is shared but differs between the conditions: {f} in {name}, \
                     {v} in {}",
                    c.scene.name
                ))
            }
            Some(_) => {}
        }
        if !(lo..=hi).contains(&v) {
            return Err(format!(
                "`{path}` is {v} in {}, outside the bounds ({lo}, {hi})",
                c.scene.name
            ));
        }
    }
    Ok(())
}

impl Calibration {
    /// Every searched variable: the shared parameters (named by their paths, a `Log` one
    /// searched as its log10), then each condition's own (named `CONDITION.variable`).
    pub fn variables(&self) -> Vec<Variable> {
        let shared = self.shared.iter().map(|s| Variable {
            name: s.path.clone(),
            joint: crate::scene::Joint::Hip,
            part: match s.scale {
                Scale::Linear => Part::Shared,
                Scale::Log => Part::SharedLog10,
            },
            lo: s.coordinate(s.lo),
            hi: s.coordinate(s.hi),
            resolution: 1e-3 * (s.coordinate(s.hi) - s.coordinate(s.lo)),
        });
        shared
            .chain(self.conditions.iter().flat_map(|c| c.vars.iter().cloned()))
            .collect()
    }

    /// The calibration's starting point: the scenes' values.
    pub fn start(&self) -> Vec<f64> {
        let first = &self.conditions[0].scene;
        let shared = self
            .shared
            .iter()
            .map(|s| s.coordinate(value_at(first, &s.path).unwrap_or(s.lo)));
        shared
            .chain((self.conditions.iter()).flat_map(|c| super::current(&c.scene, &c.vars)))
            .collect()
    }

    /// The shared parameters' values at a point, as (path, value).
    pub fn shared_values<'a>(&'a self, x: &[f64]) -> Vec<(&'a str, f64)> {
        (self.shared.iter().zip(x))
            .map(|(s, &c)| (s.path.as_str(), s.value(c)))
            .collect()
    }

    /// A condition's own part of a point.
    pub fn condition_point<'x>(&self, c: usize, x: &'x [f64]) -> &'x [f64] {
        let start = self.shared.len()
            + (self.conditions[..c].iter())
                .map(|c| c.vars.len())
                .sum::<usize>();
        &x[start..start + self.conditions[c].vars.len()]
    }

    /// Condition `c`'s scene at a point: the shared parameters and its own variables set.
    pub fn condition_scene(&self, c: usize, x: &[f64]) -> Result<Scene> {
        let cond = &self.conditions[c];
        let sc =
            with_values(&cond.scene, &self.shared_values(x)).map_err(|message| Error::Invalid {
                path: self.file.clone(),
                field: "shared".into(),
                message,
            })?;
        Ok(super::apply(&sc, &cond.vars, self.condition_point(c, x)))
    }

    /// Condition `c`'s matching score at a point ([`FAILURE_SCORE`] where its scene is
    /// impossible or it does not jump).
    pub fn condition_score(&self, c: usize, x: &[f64]) -> f64 {
        let goal = Goal::Match(self.conditions[c].terms.clone());
        self.condition_scene(c, x)
            .map_or(FAILURE_SCORE, |sc| score(&sc, &[], &goal, &[]))
    }

    /// The calibration's score at a point: [`combined_score`] of every condition's, the
    /// conditions scored in parallel (in the current rayon pool).
    pub fn point_score(&self, x: &[f64]) -> f64 {
        let scores: Vec<f64> = (0..self.conditions.len())
            .into_par_iter()
            .map(|c| self.condition_score(c, x))
            .collect();
        combined_score(&scores)
    }

    /// The fingerprint of a calibration search: its conditions, terms, shared parameters,
    /// method and seed.
    pub fn fingerprint(&self, method: &Method, seed: u64) -> String {
        let conditions: Vec<String> = (self.conditions.iter())
            .map(|c| {
                format!(
                    "{}|{:?}|{}",
                    serde_json::to_string(&c.scene).unwrap_or_default(),
                    c.terms,
                    serde_json::to_string(&c.vars).unwrap_or_default()
                )
            })
            .collect();
        fingerprint_text(&format!(
            "calibrate|{}|{}|{}|{seed}",
            conditions.join("|"),
            serde_json::to_string(&self.shared).unwrap_or_default(),
            serde_json::to_string(method).unwrap_or_default()
        ))
    }
}

/// The calibration's score of the conditions' scores: their root mean square,
/// [`FAILURE_SCORE`] when any failed.
pub fn combined_score(scores: &[f64]) -> f64 {
    if scores.is_empty()
        || scores
            .iter()
            .any(|s| !(s.is_finite() && *s < FAILURE_SCORE))
    {
        return FAILURE_SCORE;
    }
    (scores.iter().map(|s| s * s).sum::<f64>() / scores.len() as f64).sqrt()
}

/// Runs a calibration: a search over [`Calibration::variables`] from
/// [`Calibration::start`], each candidate's conditions scored in parallel. Grid searches are
/// refused (a grid over every condition's timings at once is far too large).
pub fn calibrate(
    cal: &Calibration,
    options: &SearchOptions,
    progress: &(dyn Fn(usize, f64) + Sync),
) -> Result<SearchResult> {
    if matches!(options.method, Method::Grid { .. }) {
        return Err(Error::option(
            "method",
            "a calibration searches by cmaes or sa, not by grid",
        ));
    }
    let vars = cal.variables();
    let n = cal.conditions.len();
    let scorer = |xs: &[&[f64]]| -> Vec<f64> {
        let jobs: Vec<(usize, usize)> = (0..xs.len())
            .flat_map(move |i| (0..n).map(move |c| (i, c)))
            .collect();
        let scores: Vec<f64> = jobs
            .par_iter()
            .map(|&(i, c)| cal.condition_score(c, xs[i]))
            .collect();
        scores.chunks(n).map(combined_score).collect()
    };
    let goal = Goal::Match(cal.conditions[0].terms.clone());
    let problem = Problem {
        scene: &cal.conditions[0].scene,
        vars: &vars,
        goal: &goal,
        start: cal.start(),
        fingerprint: cal.fingerprint(&options.method, options.seed),
        batch_scorer: Some(&scorer),
    };
    drive(&problem, options, progress)
}
