//! The search driver: the methods and their settings, and `search`, which runs one.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};
use std::time::Instant;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::scene::Scene;

use super::annealing::{annealing, Schedule};
use super::checkpoint::{fingerprint, Checkpoint};
use super::cmaes::cmaes_search;
use super::evaluator::{key, BatchScorer, EvalState, Evaluator};
use super::grid::grid;
use super::{Goal, Variable};

/// The search methods.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Method {
    /// Every point of a grid: `step` apart, within `window` of the scene's values (or over
    /// the whole bounds without a window).
    Grid {
        /// Grid step, in units of each variable's resolution (1 = 1 ms).
        step: u32,
        /// Half-width of the window around the scene's values, in resolutions; `None`: bounds.
        window: Option<u32>,
    },
    /// Simulated annealing (docs/model.md §10): the sequential chain of Corana et al. (1987)
    /// and Goffe et al. (1994), see [`super::annealing`], with the original temperatures.
    Annealing {
        /// Initial temperature (score units).
        t0: f64,
        /// Fraction by which the temperature falls at each reduction.
        cooling: f64,
        /// Moves of each variable per temperature (N_S × N_T), a multiple of `cycles`.
        per_variable: usize,
        /// N_S: cycles (one move of every variable) between step-length adjustments.
        cycles: usize,
        /// Stop at or below this temperature.
        t_min: f64,
        /// Proposals evaluated at a time, in parallel, by speculation. The result does not
        /// depend on it (nor is it part of a checkpoint's fingerprint); the rollouts do.
        #[serde(skip)]
        lookahead: usize,
    },
    /// CMA-ES (crate `cmaes`), in coordinates normalised to the bounds.
    Cmaes {
        /// Population size (`None`: the default 4 + 3 ln n).
        population: Option<usize>,
        /// Initial step size, as a fraction of each range.
        sigma: f64,
    },
}

impl Method {
    /// Short name.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Grid { .. } => "grid",
            Method::Annealing { .. } => "sa",
            Method::Cmaes { .. } => "cmaes",
        }
    }
}

/// How a search runs.
#[derive(Debug, Clone)]
pub struct SearchOptions {
    /// The method and its settings.
    pub method: Method,
    /// Seed of every random draw.
    pub seed: u64,
    /// Most evaluations (objective calls); CMA-ES may go up to one generation past it (it
    /// stops at the first generation boundary at or past the budget).
    pub budget: usize,
    /// Threads of the evaluation pool.
    pub threads: usize,
    /// Where to save the search state, and how often (s).
    pub checkpoint: Option<(PathBuf, f64)>,
    /// Evaluations answered from an earlier, interrupted run.
    pub resume: Option<Checkpoint>,
    /// Stop (as if interrupted) after this many evaluations, saving the checkpoint.
    pub stop_after: Option<usize>,
    /// End the search, finished (not interrupted), at the end of the first batch (a CMA-ES
    /// generation) whose best score is at or below this: a lift search's 0 ends it at its
    /// first lift. `None`: the search spends its budget.
    pub stop_at: Option<f64>,
    /// Stop (as if interrupted) at the next batch once this flag is set: a caller's cancel
    /// (the `serve` page's).
    pub cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// The outcome of a search.
#[derive(Debug, Clone)]
pub struct SearchResult {
    /// Best point found.
    pub best_x: Vec<f64>,
    /// Its score.
    pub best_score: f64,
    /// Objective calls.
    pub evaluations: usize,
    /// Rollouts simulated: one per distinct point not answered from the checkpoint (a point
    /// asked for again, in the same batch or later, is answered from the cache).
    pub rollouts: usize,
    /// Of the rollouts, those whose point the search never counted as an evaluation:
    /// simulated annealing's speculative proposals after one the chain accepted (0 for the
    /// grid and CMA-ES). `rollouts - discarded` are the chain's own.
    pub discarded: usize,
    /// Wall time, s.
    pub wall_s: f64,
    /// Whether the search stopped early (`stop_after`).
    pub interrupted: bool,
    /// (evaluations so far, best score) after every batch in which the best improved (for
    /// the annealing chain, at every evaluation that improved it).
    pub history: Vec<(usize, f64)>,
}

/// Runs a search. `progress(evaluations, best score)` is called after every batch (for the
/// annealing chain, every parallel round).
pub fn search(
    scene: &Scene,
    vars: &[Variable],
    goal: &Goal,
    options: &SearchOptions,
    progress: &(dyn Fn(usize, f64) + Sync),
) -> Result<SearchResult> {
    let fp = fingerprint(scene, vars, goal, &options.method, options.seed);
    let problem = Problem {
        scene,
        vars,
        goal,
        start: super::current(scene, vars),
        fingerprint: fp,
        batch_scorer: None,
    };
    drive(&problem, options, progress)
}

/// What a search searches: the points of `vars` from `start`, scored by `batch_scorer` or,
/// without one, by the rollouts of `scene` towards `goal`.
pub(super) struct Problem<'a> {
    pub(super) scene: &'a Scene,
    pub(super) vars: &'a [Variable],
    pub(super) goal: &'a Goal,
    /// The starting point of CMA-ES (and the grid's window centre).
    pub(super) start: Vec<f64>,
    /// Names the search in its checkpoint.
    pub(super) fingerprint: String,
    pub(super) batch_scorer: Option<&'a BatchScorer<'a>>,
}

/// Runs the search of a problem: the resumed points, the pool, the method, the best.
pub(super) fn drive(
    problem: &Problem,
    options: &SearchOptions,
    progress: &(dyn Fn(usize, f64) + Sync),
) -> Result<SearchResult> {
    let (scene, vars, goal) = (problem.scene, problem.vars, problem.goal);
    let start = Instant::now();
    check_method(&options.method)?;
    let fp = problem.fingerprint.clone();
    let mut cache = HashMap::new();
    let mut order = Vec::new();
    if let Some(cp) = &options.resume {
        if cp.fingerprint != fp {
            return Err(Error::CheckpointMismatch);
        }
        for (x, s) in &cp.points {
            let k = key(x);
            if !cache.contains_key(&k) {
                cache.insert(k.clone(), Arc::new(OnceLock::from(*s)));
                order.push(k);
            }
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads.max(1))
        .build()
        .map_err(|e| Error::internal(format!("thread pool: {e}")))?;
    let ev = Evaluator {
        scene,
        vars,
        goal,
        pool,
        state: std::sync::Mutex::new(EvalState {
            cache,
            order,
            ..EvalState::default()
        }),
        budget: options.budget,
        stop_after: options.stop_after,
        stop_at: options.stop_at,
        cancel: options.cancel.clone(),
        checkpoint: options.checkpoint.clone(),
        fingerprint: fp,
        last_save: std::sync::Mutex::new(Instant::now()),
        progress,
        interrupted: std::sync::atomic::AtomicBool::new(false),
        holds: Default::default(),
        batch_scorer: problem.batch_scorer,
    };
    match &options.method {
        Method::Grid { step, window } => grid(&ev, &problem.start, vars, *step, *window)?,
        Method::Annealing {
            t0,
            cooling,
            per_variable,
            cycles,
            t_min,
            lookahead,
        } => {
            let schedule = Schedule {
                t0: *t0,
                cooling: *cooling,
                cycles: *cycles,
                adjustments: per_variable / cycles,
                t_min: *t_min,
            };
            annealing(&ev, vars, schedule, options.seed, *lookahead)
        }
        Method::Cmaes { population, sigma } => {
            cmaes_search(&ev, &problem.start, vars, *population, *sigma, options.seed)?
        }
    }
    ev.save()?;
    let discarded = ev.discarded();
    let st = ev.lock();
    let (best_x, best_score) = st.best.clone().ok_or_else(|| {
        let why = if ev.is_interrupted() {
            "the search was cancelled or stopped before it evaluated anything"
        } else {
            "the search evaluated nothing (a budget of 0?)"
        };
        Error::option("budget", why)
    })?;
    Ok(SearchResult {
        best_x,
        best_score,
        evaluations: st.evaluations,
        rollouts: st.rollouts,
        discarded,
        wall_s: start.elapsed().as_secs_f64(),
        interrupted: ev.is_interrupted(),
        history: st.history.clone(),
    })
}

/// N_S when none is given: [`super::defaults::cycles`].
pub fn default_cycles(per_variable: usize) -> usize {
    super::defaults::cycles(per_variable)
}

/// Refuses settings with which a method would never end or never move: annealing needs at
/// least one candidate per variable, a whole number of step-length adjustments per
/// temperature, a lookahead of at least 1, a cooling fraction strictly between 0 and 1 and
/// 0 < t_min < t0; CMA-ES a positive finite step size and a population of at least 2.
pub fn check_method(method: &Method) -> Result<()> {
    let bad = |option: &'static str, m: String| Err(Error::option(option, m));
    match *method {
        Method::Grid { .. } => Ok(()),
        Method::Annealing {
            t0,
            cooling,
            per_variable,
            cycles,
            t_min,
            lookahead,
        } => {
            if per_variable == 0 {
                return bad("per_variable", "must be at least 1".into());
            }
            if cycles == 0 || per_variable % cycles != 0 {
                return bad(
                    "cycles",
                    format!(
                        "must be at least 1 and divide per_variable ({per_variable}), got {cycles}"
                    ),
                );
            }
            if lookahead == 0 {
                return bad("lookahead", "must be at least 1".into());
            }
            if !(cooling > 0.0 && cooling < 1.0) {
                return bad(
                    "cooling",
                    format!("must be between 0 and 1 (exclusive), got {cooling}"),
                );
            }
            if !(t_min > 0.0 && t_min.is_finite()) {
                return bad("t_min", format!("must be positive, got {t_min}"));
            }
            if !(t0.is_finite() && t0 > t_min) {
                return bad(
                    "t0",
                    format!("must be finite and above t_min ({t_min}), got {t0}"),
                );
            }
            Ok(())
        }
        Method::Cmaes { population, sigma } => {
            if !(sigma > 0.0 && sigma.is_finite()) {
                return bad("sigma", format!("must be positive, got {sigma}"));
            }
            if population.is_some_and(|p| p < 2) {
                return bad("population", "must be at least 2".into());
            }
            Ok(())
        }
    }
}
