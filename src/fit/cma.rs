//! CMA-ES (crate `cmaes`) over the unit box for torque fits: the box is enforced by clamping
//! with a quadratic penalty on the distance outside, and a few seeded restarts from random
//! means guard against a local minimum.

use std::cell::Cell;

use cmaes::{CMAESOptions, DVector};
use rand_chacha::ChaCha8Rng;

use super::anneal::unit;

/// Settings of [`cmaes_min`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CmaOptions {
    /// Most cost evaluations over all restarts.
    pub budget: usize,
    /// Independent runs, each with `budget / restarts` evaluations.
    pub restarts: usize,
    /// Initial step size in unit-box coordinates.
    pub sigma: f64,
}

impl Default for CmaOptions {
    fn default() -> Self {
        CmaOptions {
            budget: 60_000,
            restarts: 6,
            sigma: 0.25,
        }
    }
}

/// Minimises `f` over [0, 1]^n; returns (best point, best value, evaluations). Each restart
/// draws its start from `rng` and seeds the crate with `seed + restart`.
pub fn cmaes_min(
    f: &dyn Fn(&[f64]) -> f64,
    n: usize,
    rng: &mut ChaCha8Rng,
    seed: u64,
    opts: &CmaOptions,
) -> (Vec<f64>, f64, usize) {
    let evals = Cell::new(0usize);
    let clamp = |u: &DVector<f64>| -> (Vec<f64>, f64) {
        let mut outside = 0.0;
        let x = u
            .iter()
            .map(|&v| {
                let c = v.clamp(0.0, 1.0);
                outside += (v - c) * (v - c);
                c
            })
            .collect();
        (x, outside)
    };
    let objective = |u: &DVector<f64>| -> f64 {
        evals.set(evals.get() + 1);
        let (x, outside) = clamp(u);
        f(&x) * (1.0 + 1e3 * outside) + 1e3 * outside
    };
    let mut best: Option<(Vec<f64>, f64)> = None;
    let restarts = opts.restarts.max(1);
    let per_run = (opts.budget / restarts).max(10);
    for r in 0..restarts {
        let start: Vec<f64> = (0..n).map(|_| 0.15 + 0.7 * unit(rng)).collect();
        let built = CMAESOptions::new(start, opts.sigma)
            .seed(seed.wrapping_add(r as u64))
            .max_function_evals(per_run)
            .tol_fun(1e-12)
            .tol_x(1e-10)
            .build(objective);
        let Ok(mut cma) = built else {
            continue;
        };
        let result = cma.run();
        if let Some(ind) = result.overall_best {
            let (x, _) = clamp(&ind.point);
            let v = f(&x);
            if best.as_ref().is_none_or(|b| v < b.1) {
                best = Some((x, v));
            }
        }
    }
    let (x, v) = best.unwrap_or_else(|| {
        let x = vec![0.5; n];
        let v = f(&x);
        (x, v)
    });
    (x, v, evals.get())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::rand_core::SeedableRng;

    #[test]
    fn finds_a_minimum_on_the_boundary_and_repeats_by_seed() {
        // Unconstrained minimum at x0 = 1.3: the box gives x0 = 1.
        let f = |x: &[f64]| (x[0] - 1.3).powi(2) + (x[1] - 0.4).powi(2);
        let opts = CmaOptions {
            budget: 6000,
            ..CmaOptions::default()
        };
        let run = |seed| cmaes_min(&f, 2, &mut ChaCha8Rng::seed_from_u64(seed), seed, &opts);
        let (x, v, _) = run(5);
        assert!(
            (x[0] - 1.0).abs() < 1e-6 && (x[1] - 0.4).abs() < 1e-4,
            "{x:?}"
        );
        assert!((v - 0.09).abs() < 1e-6);
        assert_eq!(run(5).0, x);
    }
}
