//! How well a calibration knows its shared parameters: for each, the values around the best
//! whose combined score stays within a tolerance of the best, with everything else held, and
//! with every condition's timings re-optimised at each value (a profile over the timings; the
//! other shared parameters stay at their best values).
//!
//! Given the shared parameters the conditions are independent, so re-optimising the timings is
//! one small CMA-ES per condition; those run in parallel, each seeded from the parameter, the
//! direction, the step and the condition, so the intervals do not depend on the thread count.

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::Serialize;

use super::{combined_score, Calibration};
use crate::error::{Error, Result};
use crate::search::{search, Goal, Method, SearchOptions};

/// How the intervals are walked.
#[derive(Debug, Clone, Copy)]
pub struct IntervalOptions {
    /// The score tolerance above the best.
    pub tolerance: f64,
    /// Steps of the walk with the timings re-optimised, per direction, at most; each is 1/20
    /// of the parameter's searched range.
    pub max_steps: usize,
    /// Evaluations of each condition's re-optimisation (CMA-ES, σ = 0.05 of each range).
    pub inner_budget: usize,
    /// The seed the inner searches derive theirs from.
    pub seed: u64,
    /// Threads.
    pub threads: usize,
}

/// The intervals of one shared parameter, in its own unit.
#[derive(Debug, Clone, Serialize)]
pub struct SharedInterval {
    /// The best value.
    pub best: f64,
    /// [lo, hi], everything else held at the best point (walked in 1/100 of the range).
    pub others_fixed: [f64; 2],
    /// [lo, hi], every condition's timings re-optimised at each value (walked in 1/20 of the
    /// range): never narrower than `others_fixed` by more than a step.
    pub timings_reoptimised: [f64; 2],
    /// Whether each end of `timings_reoptimised` is where the walk stopped (a bound, or its
    /// most steps) with the score still inside the tolerance: the interval may be wider.
    pub open: [bool; 2],
    /// Rollouts the walks simulated.
    pub rollouts: usize,
}

/// The intervals of every shared parameter around the best point `x` (score `best`).
pub fn shared_intervals(
    cal: &Calibration,
    x: &[f64],
    best: f64,
    options: &IntervalOptions,
) -> Result<BTreeMap<String, SharedInterval>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads.max(1))
        .build()
        .map_err(|e| Error::internal(format!("thread pool: {e}")))?;
    let vars = cal.variables();
    let mut out = BTreeMap::new();
    for (i, s) in cal.shared.iter().enumerate() {
        let (lo, hi) = (vars[i].lo, vars[i].hi);
        let limit = best + options.tolerance;
        let mut rollouts = 0;
        let mut fixed = [x[i]; 2];
        let mut profiled = [x[i]; 2];
        let mut open = [false; 2];
        for (d, sign) in [-1.0f64, 1.0].into_iter().enumerate() {
            // Others fixed: one candidate per step, its conditions in parallel.
            let step = (hi - lo) / 100.0;
            for k in 1..=100 {
                let c = (x[i] + sign * k as f64 * step).clamp(lo, hi);
                let mut p = x.to_vec();
                p[i] = c;
                rollouts += cal.conditions.len();
                if pool.install(|| cal.point_score(&p)) > limit {
                    break;
                }
                fixed[d] = c;
                if c == lo || c == hi {
                    break;
                }
            }
            // The timings re-optimised, each condition on its own, from the previous step's
            // optimum.
            let step = (hi - lo) / 20.0;
            let mut here = x.to_vec();
            open[d] = true;
            for k in 1..=options.max_steps {
                let c = (x[i] + sign * k as f64 * step).clamp(lo, hi);
                here[i] = c;
                let seed = options.seed ^ ((i as u64) << 40) ^ ((d as u64) << 32) ^ k as u64;
                let (score, next, n) = pool.install(|| reoptimise(cal, &here, options, seed))?;
                rollouts += n;
                if score > limit {
                    open[d] = false;
                    break;
                }
                profiled[d] = c;
                here = next;
                if c == lo || c == hi {
                    break;
                }
            }
        }
        let value = |c: f64| s.value(c);
        out.insert(
            s.path.clone(),
            SharedInterval {
                best: value(x[i]),
                others_fixed: [value(fixed[0]), value(fixed[1])],
                timings_reoptimised: [value(profiled[0]), value(profiled[1])],
                open,
                rollouts,
            },
        );
    }
    Ok(out)
}

/// Re-optimises every condition's timings at the shared values of `x`, from its timings:
/// (the combined score, the point with the better timings, rollouts).
fn reoptimise(
    cal: &Calibration,
    x: &[f64],
    options: &IntervalOptions,
    seed: u64,
) -> Result<(f64, Vec<f64>, usize)> {
    let found: Vec<Result<(f64, Vec<f64>, usize)>> = (0..cal.conditions.len())
        .into_par_iter()
        .map(|c| {
            let cond = &cal.conditions[c];
            let at = cal.condition_point(c, x).to_vec();
            let held = cal.condition_score(c, x);
            if cond.vars.is_empty() {
                return Ok((held, at, 1));
            }
            let scene = cal.condition_scene(c, x)?;
            let search_options = SearchOptions {
                method: Method::Cmaes {
                    population: Some(8),
                    sigma: 0.05,
                },
                seed: seed ^ (c as u64) << 48,
                budget: options.inner_budget,
                threads: 1,
                checkpoint: None,
                resume: None,
                stop_after: None,
                stop_at: None,
                cancel: None,
            };
            let goal = Goal::Match(cond.terms.clone());
            let r = search(&scene, &cond.vars, &goal, &search_options, &|_, _| {})?;
            // Never worse than the timings it started from.
            Ok(if r.best_score < held {
                (r.best_score, r.best_x, r.rollouts + 1)
            } else {
                (held, at, r.rollouts + 1)
            })
        })
        .collect();
    let mut point = x[..cal.shared.len()].to_vec();
    let (mut scores, mut rollouts) = (Vec::new(), 0);
    for f in found {
        let (s, own, n) = f?;
        scores.push(s);
        point.extend(own);
        rollouts += n;
    }
    Ok((combined_score(&scores), point, rollouts))
}
