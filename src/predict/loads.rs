//! Jump height against load (docs/model.md §12): the jump-height optimisation of §11 at each
//! extra load (loads searched in parallel, each with its own seed and checkpoint), then the
//! least-squares line H = b0 + b1 * load and the load at which it reaches H = 0.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::Serialize;

use super::regression::{fit, LinearFit};
use super::{check_load, load_options, named, with_load, Checkpoints};
use crate::analysis::summarize;
use crate::error::{Error, Result};
use crate::model::Model;
use crate::rollout::{simulate, Outcome, Protocol, RolloutOptions, StopAt};
use crate::scene::Scene;
use crate::search::{self, Goal, SearchOptions, FAILURE_SCORE};

/// How a load study runs.
#[derive(Debug, Clone)]
pub struct LoadsOptions {
    /// Template of every load's search: method, budget and `stop_after`; `seed` is the
    /// study's seed, from which each load derives its own ([`super::load_seed`]); `threads`
    /// are shared out between the loads running at once. Its checkpoint and resume are
    /// ignored (see `checkpoints`).
    pub search: SearchOptions,
    /// Per-load checkpoints in a directory.
    pub checkpoints: Option<Checkpoints>,
}

/// The optimised jump at one load.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadPoint {
    /// Extra load, kg.
    pub load_kg: f64,
    /// Jump height of the best run, v^2 / (2 g) at toe-off, m (`None` when it did not jump).
    pub jump_height_m: Option<f64>,
    /// The best timings (s), by variable name.
    pub timings: BTreeMap<String, f64>,
    /// Anatomical limits the best run breaks.
    pub limit_violations: Vec<String>,
    /// How the best run ended: "jumped"; "no_takeoff" (it never left the ground, or its GRF
    /// fell below the threshold only while the COM moved down); "fell"; "diverged".
    pub outcome: Outcome,
    /// Why a load did not jump, where the outcome alone does not say.
    pub note: Option<String>,
    /// Whether the point is in the regression (jumped, no limit broken).
    pub in_fit: bool,
    /// The search's best score (minus the height in cm, docs/model.md §11).
    pub best_score: f64,
    /// Seed of this load's search.
    pub seed: u64,
    /// Objective calls of this load's search.
    pub evaluations: usize,
    /// Rollouts simulated (not answered from the cache or a checkpoint).
    pub rollouts: usize,
    /// Wall time of this load's search, s.
    pub wall_s: f64,
    /// Whether this load's search stopped early (`stop_after`): resume it.
    pub interrupted: bool,
}

/// The result of a load study: `squatjump loads --json`. Fit values are `null` when fewer
/// than three loads jumped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadsReport {
    /// One point per load, in the order given.
    pub points: Vec<LoadPoint>,
    /// Intercept: the fitted jump height without load, m.
    pub b0_m: Option<f64>,
    /// Slope: jump height per kg of load, m/kg.
    pub b1_m_per_kg: Option<f64>,
    /// Standard error of b0, m.
    pub se_b0: Option<f64>,
    /// Standard error of b1, m/kg.
    pub se_b1: Option<f64>,
    /// t statistic of b0.
    pub t_b0: Option<f64>,
    /// t statistic of b1.
    pub t_b1: Option<f64>,
    /// 95 % interval of b0, m.
    pub ci_b0_m: Option<[f64; 2]>,
    /// 95 % interval of b1, m/kg.
    pub ci_b1_m_per_kg: Option<[f64; 2]>,
    /// Student t quantile (0.975, n - 2) of the intervals.
    pub t_975: Option<f64>,
    /// Coefficient of determination.
    pub r2: Option<f64>,
    /// Residuals of the fitted points (in the order of `fit_loads_kg`), m.
    pub residuals_m: Vec<f64>,
    /// Loads in the fit, kg.
    pub fit_loads_kg: Vec<f64>,
    /// The load at which the fitted height is 0, -b0 / b1, kg.
    pub zero_height_load_kg: Option<f64>,
    /// Its standard error by the delta method, kg.
    pub zero_height_load_se_kg: Option<f64>,
    /// Its 95 % interval, kg.
    pub zero_height_load_ci_kg: Option<[f64; 2]>,
    /// Loads at which no timing set left the ground moving upwards (their outcome says how
    /// the best run ended instead), kg.
    pub no_takeoff_loads: Vec<f64>,
    /// What was left out of the fit, and why; why there is no fit.
    pub messages: Vec<String>,
    /// Search method.
    pub method: &'static str,
    /// The study's seed.
    pub seed: u64,
    /// Evaluations allowed per load.
    pub budget: usize,
    /// Activation clock origin of the scene ("start" or "release").
    pub activation_clock: &'static str,
    /// Hold before the push-off, s.
    pub hold_s: f64,
    /// Whether any load's search stopped early.
    pub interrupted: bool,
    /// Wall time of the study, s.
    pub wall_s: f64,
}

/// Runs the study: optimises the jump at each load (in parallel), then fits the line.
/// `progress(evaluations so far over all loads)` is called as the searches go.
pub fn run(
    scene: &Scene,
    loads: &[f64],
    options: &LoadsOptions,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<LoadsReport> {
    let start = std::time::Instant::now();
    if loads.is_empty() {
        return Err(Error::option("loads", "give at least one load"));
    }
    for (i, &l) in loads.iter().enumerate() {
        check_load(l)?;
        if loads[..i].contains(&l) {
            return Err(Error::option(
                "loads",
                format!("load {l} kg is given twice"),
            ));
        }
    }
    let threads = options.search.threads.max(1);
    let per_load = (threads / loads.len()).max(1);
    let outer = (threads / per_load).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(outer)
        .build()
        .map_err(|e| Error::internal(format!("thread pool: {e}")))?;
    let done: Vec<AtomicUsize> = loads.iter().map(|_| AtomicUsize::new(0)).collect();
    let report = |i: usize, n: usize| {
        done[i].store(n, Ordering::Relaxed);
        progress(done.iter().map(|d| d.load(Ordering::Relaxed)).sum());
    };
    let points = pool.install(|| {
        loads
            .par_iter()
            .enumerate()
            .map(|(i, &load)| {
                let o = load_options(
                    &options.search,
                    options.checkpoints.as_ref(),
                    load,
                    per_load,
                )?;
                point(scene, load, &o, &|n| report(i, n))
            })
            .collect::<Result<Vec<LoadPoint>>>()
    })?;
    let mut r = report_of(scene, points, &options.search);
    r.wall_s = start.elapsed().as_secs_f64();
    Ok(r)
}

/// Optimises the jump at one load.
fn point(
    scene: &Scene,
    load_kg: f64,
    o: &SearchOptions,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<LoadPoint> {
    let sc = with_load(scene, load_kg);
    let vars = search::variables(&sc, &Goal::Optimize, false);
    // A start posture the generators cannot hold under this load (a `Hold` start above full
    // activation): no jump, unsearched.
    if let Err(e) = Model::try_build(&sc) {
        return Ok(LoadPoint {
            load_kg,
            jump_height_m: None,
            timings: named(&vars, &search::current(&sc, &vars)),
            limit_violations: Vec::new(),
            outcome: Outcome::Fell,
            note: Some(format!("the model cannot start under this load: {e}")),
            in_fit: false,
            best_score: search::FAILURE_SCORE,
            seed: o.seed,
            evaluations: 0,
            rollouts: 0,
            wall_s: 0.0,
            interrupted: false,
        });
    }
    let res = search::search(&sc, &vars, &Goal::Optimize, o, &|n, _| progress(n))?;
    let best = search::apply(&sc, &vars, &res.best_x);
    let run = simulate(
        &Model::build(&best),
        RolloutOptions {
            protocol: Protocol::SquatJump(StopAt::ToeOff),
            ..RolloutOptions::default()
        },
    );
    let s = summarize(&run);
    // A collapse (the plate unloading while the COM falls) is the rollout's `Fell`, so a
    // `Jumped` best run left the plate moving upwards.
    let jumped = s.outcome == Outcome::Jumped && res.best_score < FAILURE_SCORE;
    Ok(LoadPoint {
        load_kg,
        jump_height_m: if jumped { s.jump_height_m } else { None },
        timings: named(&vars, &res.best_x),
        limit_violations: s.limit_violations.clone(),
        outcome: s.outcome,
        note: None,
        in_fit: jumped && s.limit_violations.is_empty() && s.jump_height_m.is_some(),
        best_score: res.best_score,
        seed: o.seed,
        evaluations: res.evaluations,
        rollouts: res.rollouts,
        wall_s: res.wall_s,
        interrupted: res.interrupted,
    })
}

/// The report of a set of points of a scene: the fit over those `in_fit`, and messages for
/// the rest (`wall_s` is left at 0).
pub fn report_of(scene: &Scene, points: Vec<LoadPoint>, search: &SearchOptions) -> LoadsReport {
    let mut messages = Vec::new();
    let mut no_takeoff_loads = Vec::new();
    for p in &points {
        if p.interrupted {
            messages.push(format!(
                "load {} kg: the search was interrupted after {} evaluations (resume it)",
                p.load_kg, p.evaluations
            ));
        }
        if p.in_fit {
            continue;
        }
        if p.jump_height_m.is_none() {
            no_takeoff_loads.push(p.load_kg);
            messages.push(format!(
                "load {} kg: no take-off — no timing set left the ground moving upwards in {} \
                 evaluations (best run: {}{}); left out of the fit",
                p.load_kg,
                p.evaluations,
                p.outcome.name(),
                p.note.as_ref().map_or(String::new(), |n| format!(", {n}"))
            ));
        } else {
            messages.push(format!(
                "load {} kg: the best run breaks {}; left out of the fit",
                p.load_kg,
                p.limit_violations.join(", ")
            ));
        }
    }
    let (x, y): (Vec<f64>, Vec<f64>) = points
        .iter()
        .filter(|p| p.in_fit)
        .filter_map(|p| p.jump_height_m.map(|h| (p.load_kg, h)))
        .unzip();
    let f: Option<LinearFit> = match fit(&x, &y) {
        Ok(f) => Some(f),
        Err(e) => {
            messages.push(format!("no regression: {e}"));
            None
        }
    };
    let g = |v: fn(&LinearFit) -> f64| f.as_ref().map(v);
    LoadsReport {
        b0_m: g(|f| f.b0),
        b1_m_per_kg: g(|f| f.b1),
        se_b0: g(|f| f.se_b0),
        se_b1: g(|f| f.se_b1),
        t_b0: g(|f| f.t_b0),
        t_b1: g(|f| f.t_b1),
        ci_b0_m: f.as_ref().map(|f| f.ci_b0),
        ci_b1_m_per_kg: f.as_ref().map(|f| f.ci_b1),
        t_975: g(|f| f.t_975),
        r2: g(|f| f.r2),
        residuals_m: f.as_ref().map_or(Vec::new(), |f| f.residuals.clone()),
        fit_loads_kg: if f.is_some() { x } else { Vec::new() },
        zero_height_load_kg: f.as_ref().and_then(|f| f.zero_x),
        zero_height_load_se_kg: f.as_ref().and_then(|f| f.se_zero_x),
        zero_height_load_ci_kg: f.as_ref().and_then(|f| f.ci_zero_x),
        no_takeoff_loads,
        messages,
        method: search.method.name(),
        seed: search.seed,
        budget: search.budget,
        activation_clock: scene.activation.clock.name(),
        hold_s: scene.hold_s,
        interrupted: points.iter().any(|p| p.interrupted),
        wall_s: 0.0,
        points,
    }
}
