//! Simulated annealing over the unit box (the method the published Model B fits used,
//! docs/model.md §6.4 and §14): Metropolis moves one variable at a time, Goffe's step-length
//! control, cooling by a constant factor, restarting each temperature from the best point.

use rand_chacha::rand_core::Rng;
use rand_chacha::ChaCha8Rng;

/// Settings of [`anneal`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnnealOptions {
    /// Most cost evaluations over all chains.
    pub budget: usize,
    /// Candidate moves per variable and temperature.
    pub per_variable: usize,
    /// Temperature kept per stage (T <- cooling * T).
    pub cooling: f64,
    /// A chain ends at this fraction of its initial temperature.
    pub t_min_ratio: f64,
}

impl Default for AnnealOptions {
    fn default() -> Self {
        AnnealOptions {
            budget: 60_000,
            per_variable: 20,
            cooling: 0.92,
            t_min_ratio: 1e-5,
        }
    }
}

/// A uniform number in [0, 1).
pub(crate) fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// Minimises `f` over [0, 1]^n: annealing chains from random starts while a whole chain
/// fits in the budget (at least one); returns (best point, best value, evaluations). On the
/// fits of docs/model.md §14 two chains of this schedule did better than one slower chain.
pub fn anneal(
    f: &dyn Fn(&[f64]) -> f64,
    n: usize,
    rng: &mut ChaCha8Rng,
    opts: &AnnealOptions,
) -> (Vec<f64>, f64, usize) {
    let mut evals = 0usize;
    let mut best: Option<(Vec<f64>, f64)> = None;
    // A chain takes about ln(t_min_ratio) / ln(cooling) temperatures of n * per_variable moves.
    let temps = (opts.t_min_ratio.ln() / opts.cooling.ln()).ceil().max(1.0) as usize;
    let chain = temps * n.max(1) * opts.per_variable.max(1);
    while best.is_none() || evals + chain <= opts.budget {
        let (x, v, e) = chain_from_random(f, n, rng, opts, opts.budget.saturating_sub(evals));
        evals += e;
        if best.as_ref().is_none_or(|b| v < b.1) {
            best = Some((x, v));
        }
    }
    let (x, v) = best.unwrap_or_default();
    (x, v, evals)
}

/// One annealing chain from a random start, within the budget. The initial temperature is
/// the cost at the start.
fn chain_from_random(
    f: &dyn Fn(&[f64]) -> f64,
    n: usize,
    rng: &mut ChaCha8Rng,
    opts: &AnnealOptions,
    budget: usize,
) -> (Vec<f64>, f64, usize) {
    let mut x: Vec<f64> = (0..n).map(|_| unit(rng)).collect();
    let mut fx = f(&x);
    let mut evals = 1usize;
    let mut best = (x.clone(), fx);
    let mut step = vec![0.5; n];
    let t_start = fx.abs().max(1e-9);
    let mut t = t_start;
    while t > opts.t_min_ratio * t_start && evals < budget {
        for i in 0..n {
            let mut accepted = 0usize;
            for _ in 0..opts.per_variable {
                let mut c = x.clone();
                let moved = x[i] + (2.0 * unit(rng) - 1.0) * step[i];
                c[i] = if (0.0..=1.0).contains(&moved) {
                    moved
                } else {
                    unit(rng)
                };
                let fc = f(&c);
                evals += 1;
                let delta = fc - fx;
                if delta <= 0.0 || unit(rng) < (-delta / t).exp() {
                    x = c;
                    fx = fc;
                    accepted += 1;
                    if fx < best.1 {
                        best = (x.clone(), fx);
                    }
                }
            }
            // Goffe et al.: keep about half of the moves accepted.
            let ratio = accepted as f64 / opts.per_variable.max(1) as f64;
            if ratio > 0.6 {
                step[i] *= 1.0 + 2.0 * (ratio - 0.6) / 0.4;
            } else if ratio < 0.4 {
                step[i] /= 1.0 + 2.0 * (0.4 - ratio) / 0.4;
            }
            step[i] = step[i].clamp(1e-9, 1.0);
        }
        x.clone_from(&best.0);
        fx = best.1;
        t *= opts.cooling;
    }
    (best.0, best.1, evals)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::rand_core::SeedableRng;

    #[test]
    fn finds_the_minimum_of_a_shifted_bowl_and_repeats_by_seed() {
        let f = |x: &[f64]| (x[0] - 0.3).powi(2) + 4.0 * (x[1] - 0.8).powi(2) + 1.0;
        let opts = AnnealOptions::default();
        let run = |seed| anneal(&f, 2, &mut ChaCha8Rng::seed_from_u64(seed), &opts);
        let (x, v, evals) = run(3);
        assert!(
            (x[0] - 0.3).abs() < 1e-3 && (x[1] - 0.8).abs() < 1e-3,
            "{x:?}"
        );
        assert!((v - 1.0).abs() < 1e-5 && evals <= opts.budget + 2 * opts.per_variable);
        assert_eq!(run(3).0, x);
    }
}
