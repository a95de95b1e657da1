//! CMA-ES (crate `cmaes`) in coordinates normalised to the bounds.

use crate::error::{Error, Result};

use super::evaluator::Evaluator;
use super::Variable;

/// The textbook population of CMA-ES over `n` variables, 4 + floor(3 ln n), used when none
/// is given.
pub(super) fn default_population(n: usize) -> usize {
    4 + (3.0 * (n as f64).ln()).floor() as usize
}

pub(super) fn cmaes_search(
    ev: &Evaluator,
    start: &[f64],
    vars: &[Variable],
    population: Option<usize>,
    sigma: f64,
    seed: u64,
) -> Result<()> {
    use cmaes::{CMAESOptions, DVector};
    let n = vars.len();
    let start: Vec<f64> = start
        .iter()
        .zip(vars)
        .map(|(c, v)| ((c - v.lo) / (v.hi - v.lo)).clamp(0.0, 1.0))
        .collect();
    let lambda = population.unwrap_or_else(|| default_population(n));
    let remaining = ev
        .stop_after
        .unwrap_or(usize::MAX)
        .min(ev.budget)
        .saturating_sub(ev.evaluations());
    let opts = CMAESOptions::new(start, sigma)
        .population_size(lambda)
        .seed(seed)
        .max_function_evals(remaining.max(1))
        .tol_fun(1e-10)
        .tol_x(1e-8);
    let this = ev;
    // Normalised coordinates, clamped into the bounds; the distance outside is penalised so
    // that the mean stays inside.
    let objective = |u: &DVector<f64>| -> f64 {
        let mut outside = 0.0;
        let x: Vec<f64> = vars
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let c = u[i].clamp(0.0, 1.0);
                outside += (u[i] - c).powi(2);
                v.lo + c * (v.hi - v.lo)
            })
            .collect();
        this.eval_one(&x) + 1e3 * outside
    };
    let mut cma = opts
        .build(objective)
        .map_err(|e| Error::internal(format!("CMA-ES options: {e:?}")))?;
    // One generation per batch, evaluated in parallel by the crate inside our pool.
    while !this.done() {
        let finished = this.pool.install(|| cma.next_parallel()).is_some();
        this.after_batch();
        if finished {
            break;
        }
    }
    Ok(())
}
