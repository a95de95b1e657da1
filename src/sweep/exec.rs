//! Runs one point of a sweep: its scene, then the action (a rollout, a match, an
//! optimisation, a load study, a one-repetition maximum or a profile), as the command of the same name would, on one
//! thread and seeded by the point's own seed. The result is a JSON object without wall
//! times, so that it is the same wherever and whenever the point runs.

use std::path::PathBuf;

use serde_json::Value;

use super::file::{Action, MethodSpec, ProfileGoal, Until};
use super::plan::{score_terms, Plan, Point};
use crate::analysis;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::predict::{self, loads, one_rep_max};
use crate::rollout::{simulate, RolloutOptions, StopAt};
use crate::search::{self, defaults, Goal, Method, ProfileReport, SearchOptions, SearchReport};

/// The library method of a sweep file's method; `default_cooling` is simulated annealing's
/// cooling when the file gives none ([`defaults::cooling`] of the goal, as the commands).
pub fn method(m: &MethodSpec, default_cooling: f64) -> Method {
    match *m {
        MethodSpec::Cmaes { population, sigma } => Method::Cmaes {
            population: Some(population),
            sigma,
        },
        MethodSpec::Sa {
            t0,
            cooling,
            per_variable,
            cycles,
            t_min,
        } => Method::Annealing {
            t0,
            cooling: cooling.unwrap_or(default_cooling),
            per_variable,
            cycles: cycles.unwrap_or_else(|| search::default_cycles(per_variable)),
            t_min,
            // A point runs on one thread; the chain's result does not depend on it.
            lookahead: 1,
        },
        MethodSpec::Grid { step_ms, window_ms } => Method::Grid {
            step: step_ms,
            window: window_ms,
        },
    }
}

/// Where a point's search keeps its checkpoint, so that a killed point resumes mid-search.
#[derive(Debug, Clone)]
pub struct PointCheckpoint {
    /// The checkpoint file (a `match`/`optimize`/`profile` point) or directory (a `loads` point).
    pub path: PathBuf,
    /// Seconds between saves.
    pub every_s: f64,
}

fn to_value<T: serde::Serialize>(v: &T) -> Result<Value> {
    serde_json::to_value(v).map_err(|e| Error::internal(format!("JSON: {e}")))
}

/// Removes every `wall_s`, `evaluations_per_s` and `rollouts` from a result: timings differ
/// from run to run, and the rollouts simulated depend on whether a search resumed from a
/// checkpoint; the tables must not.
pub fn strip_timings(v: &mut Value) {
    match v {
        Value::Object(m) => {
            m.remove("wall_s");
            m.remove("evaluations_per_s");
            m.remove("rollouts");
            m.values_mut().for_each(strip_timings);
        }
        Value::Array(a) => a.iter_mut().for_each(strip_timings),
        _ => {}
    }
}

fn search_options(
    method: Method,
    seed: u64,
    budget: usize,
    checkpoint: Option<&PointCheckpoint>,
) -> Result<SearchOptions> {
    let mut o = SearchOptions {
        method,
        seed,
        budget,
        threads: 1,
        checkpoint: None,
        resume: None,
        stop_after: None,
        stop_at: None,
        cancel: None,
    };
    if let Some(c) = checkpoint {
        o.checkpoint = Some((c.path.clone(), c.every_s));
        if c.path.is_file() {
            let text = std::fs::read_to_string(&c.path).map_err(|source| Error::Io {
                path: c.path.clone(),
                source,
            })?;
            // A checkpoint that does not parse (never written whole: writes are atomic) or
            // belongs to another search is ignored and the point starts afresh.
            if let Ok(cp) = serde_json::from_str::<search::Checkpoint>(&text) {
                o.resume = Some(cp);
            }
        }
    }
    Ok(o)
}

/// Runs a search and reports it as `match`/`optimize --json` does (without wall times).
fn run_search(
    sc: &crate::scene::Scene,
    goal: Goal,
    options: SearchOptions,
    initial_activation: bool,
) -> Result<Value> {
    let vars = search::variables(sc, &goal, initial_activation);
    let result = match search::search(sc, &vars, &goal, &options, &|_, _| {}) {
        Err(Error::CheckpointMismatch) if options.resume.is_some() => {
            let mut fresh = options.clone();
            fresh.resume = None;
            search::search(sc, &vars, &goal, &fresh, &|_, _| {})?
        }
        r => r?,
    };
    let best_scene = search::apply(sc, &vars, &result.best_x);
    let best = simulate(&Model::try_build(&best_scene)?, RolloutOptions::landing());
    let best_run = analysis::summarize_measured(&best, best_scene.measurement.as_ref());
    SearchReport::new(sc, &goal, &vars, &options, &result, best_run, None).point_value()
}

/// Points of a `match`/`optimize` search answered from the checkpoint of an earlier, killed
/// run of the point (0 when it starts afresh).
pub fn resumed_points(checkpoint: Option<&PointCheckpoint>) -> usize {
    checkpoint
        .and_then(|c| std::fs::read_to_string(&c.path).ok())
        .and_then(|t| serde_json::from_str::<search::Checkpoint>(&t).ok())
        .map_or(0, |cp| cp.points.len())
}

/// Runs a point: its scene and action. The result has no wall times ([`strip_timings`]).
pub fn run_point(
    plan: &Plan,
    point: &Point,
    checkpoint: Option<&PointCheckpoint>,
) -> Result<Value> {
    let sc = plan.scene(point)?;
    let mut v = match &plan.file.action {
        Action::Run { until } => run_value(&sc, *until)?,
        Action::Match {
            method: m,
            budget,
            score,
        } => {
            let terms = score_terms(&sc, score).map_err(|m| Error::option("score", m))?;
            search::check_targets(&sc, &terms)?;
            let o = search_options(
                method(m, defaults::MATCH_COOLING),
                point.seed,
                *budget,
                checkpoint,
            )?;
            run_search(&sc, Goal::Match(terms), o, false)?
        }
        Action::Optimize {
            method: m,
            budget,
            initial_activation,
        } => {
            let o = search_options(
                method(m, defaults::OPTIMIZE_COOLING),
                point.seed,
                *budget,
                checkpoint,
            )?;
            run_search(&sc, Goal::Optimize, o, *initial_activation)?
        }
        Action::Loads {
            loads: list,
            method: m,
            budget,
        } => {
            let options = loads::LoadsOptions {
                search: search_options(
                    method(m, defaults::OPTIMIZE_COOLING),
                    point.seed,
                    *budget,
                    None,
                )?,
                checkpoints: checkpoint.map(|c| predict::Checkpoints {
                    dir: c.path.clone(),
                    every_s: c.every_s,
                    resume_from: Some(c.path.clone()),
                }),
            };
            to_value(&loads::run(&sc, list, &options, &|_| {})?)?
        }
        Action::OneRepMax { .. } => {
            one_rep_max_value(&sc, &plan.file.action, point.seed, checkpoint)?
        }
        Action::Profile { .. } => profile_value(&sc, &plan.file.action, point.seed)?,
    };
    strip_timings(&mut v);
    Ok(v)
}

/// The result of a `Run` point: the summary of `run --json` and the flight.
fn run_value(sc: &crate::scene::Scene, until: Until) -> Result<Value> {
    let stop = match until {
        Until::ToeOff => StopAt::ToeOff,
        Until::Landing => StopAt::Landing,
        Until::End => StopAt::End,
    };
    let measured = crate::scene::load_measured_grf(sc)?;
    let result = simulate(&Model::try_build(sc)?, RolloutOptions::jump(stop));
    let summary = analysis::summarize_against(&result, measured.as_ref(), sc.measurement.as_ref());
    let extras = analysis::extras(&result);
    let mut v = to_value(&summary)?;
    if let Value::Object(m) = &mut v {
        m.insert("flight_time_s".into(), to_value(&extras.flight_time_s)?);
        m.insert("flight_height_m".into(), to_value(&extras.flight_height_m)?);
    }
    Ok(v)
}

/// The options of a `OneRepMax` point for its scene `sc` (as `squatjump one-rep-max` with
/// the action's settings, on one thread), and the scene with the lifts' end time.
pub fn one_rep_max_options(
    sc: &crate::scene::Scene,
    action: &Action,
    seed: u64,
    checkpoint: Option<&PointCheckpoint>,
) -> Result<(crate::scene::Scene, one_rep_max::OneRepMaxOptions)> {
    let Action::OneRepMax {
        method: m,
        budget,
        posture,
        submaximal,
        start_kg,
        step_kg,
        resolution_kg,
        max_kg,
        end_s,
        retries,
    } = action
    else {
        return Err(Error::internal("a one-rep-max point of another action"));
    };
    let mut lift_scene = sc.clone();
    lift_scene.integration.end_s = *end_s;
    crate::scene::validate_scene(&lift_scene).map_err(|(field, message)| {
        Error::option(
            "end_s",
            format!("the point scene with end_s {end_s}: {field}: {message}"),
        )
    })?;
    let search = search_options(method(m, defaults::OPTIMIZE_COOLING), seed, *budget, None)?;
    let mut o = one_rep_max::OneRepMaxOptions::with_defaults(search);
    o.checkpoints = checkpoint.map(|c| predict::Checkpoints {
        dir: c.path.clone(),
        every_s: c.every_s,
        resume_from: Some(c.path.clone()),
    });
    o.start_kg = *start_kg;
    o.step_kg = *step_kg;
    o.resolution_kg = *resolution_kg;
    o.max_kg = *max_kg;
    o.posture = posture.then(|| search::HalfSquat::for_scene(&lift_scene));
    o.submaximal = *submaximal;
    o.retries = *retries;
    Ok((lift_scene, o))
}

/// The result of a `OneRepMax` point: the report of `one-rep-max --json`.
fn one_rep_max_value(
    sc: &crate::scene::Scene,
    action: &Action,
    seed: u64,
    checkpoint: Option<&PointCheckpoint>,
) -> Result<Value> {
    let (lift_scene, options) = one_rep_max_options(sc, action, seed, checkpoint)?;
    let (report, _) = one_rep_max::run(&lift_scene, &options, &|_, _, _| {})?;
    to_value(&report)
}

/// The result of a `Profile` point: the profile of the scene's own timings.
fn profile_value(sc: &crate::scene::Scene, action: &Action, seed: u64) -> Result<Value> {
    let Action::Profile {
        goal,
        score,
        tolerance,
        step_ms,
        budget,
        span_ms,
        interval_budget,
    } = action
    else {
        return Err(Error::internal("a profile point of another action"));
    };
    let goal = match goal {
        ProfileGoal::Match => {
            let terms = score_terms(sc, score).map_err(|m| Error::option("score", m))?;
            search::check_targets(sc, &terms)?;
            Goal::Match(terms)
        }
        ProfileGoal::Optimize => Goal::Optimize,
    };
    let vars = search::variables(sc, &goal, false);
    let x = search::current(sc, &vars);
    let best_score = search::score(sc, &vars, &goal, &x);
    let options = search::ProfileOptions {
        tolerance: *tolerance,
        step: *step_ms,
        inner_budget: *budget,
        budget: *interval_budget,
        span: span_ms.map(|ms| ms * 1e-3),
        only: None,
        seed,
        threads: 1,
    };
    let p = search::profile(sc, &vars, &goal, &x, best_score, &options, &|_, _| {})?;
    ProfileReport::new(sc, &goal, &vars, &x, best_score, p).point_value()
}

/// The value at a dotted path of a result (`angles_toe_off_rad.knee`, `points.0.load_kg`);
/// JSON null where the path leads nowhere.
pub fn lookup(v: &Value, path: &str) -> Value {
    let mut here = v;
    for key in path.split('.') {
        here = match here {
            Value::Object(m) => match m.get(key) {
                Some(x) => x,
                None => return Value::Null,
            },
            Value::Array(a) => match key.parse::<usize>().ok().and_then(|i| a.get(i)) {
                Some(x) => x,
                None => return Value::Null,
            },
            _ => return Value::Null,
        };
    }
    here.clone()
}
