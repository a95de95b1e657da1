//! Bounded nonlinear least squares for Model A (docs/model.md §6.4 and §14): Levenberg–Marquardt
//! (crate `levenberg-marquardt`, a MINPACK port) in variables mapped onto the bounds by the
//! sine transform u = (1 + sin z) / 2, from a centred and several seeded starts.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn};
use rand_chacha::ChaCha8Rng;

use super::anneal::unit;

/// Residuals of a unit-box point: `residuals(u, out)` fills one residual per point.
pub type Residuals<'a> = dyn Fn(&[f64], &mut [f64]) + 'a;

struct Problem<'a> {
    z: DVector<f64>,
    m: usize,
    residuals: &'a Residuals<'a>,
}

fn to_unit(z: &DVector<f64>) -> Vec<f64> {
    z.iter().map(|v| 0.5 * (1.0 + v.sin())).collect()
}

impl Problem<'_> {
    fn eval(&self, z: &DVector<f64>) -> DVector<f64> {
        let mut r = vec![0.0; self.m];
        (self.residuals)(&to_unit(z), &mut r);
        DVector::from_vec(r)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, z: &DVector<f64>) {
        self.z.copy_from(z);
    }

    fn params(&self) -> DVector<f64> {
        self.z.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let r = self.eval(&self.z);
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let n = self.z.len();
        let mut j = DMatrix::zeros(self.m, n);
        for k in 0..n {
            let h = 1e-6;
            let (mut zp, mut zm) = (self.z.clone(), self.z.clone());
            zp[k] += h;
            zm[k] -= h;
            let d = (self.eval(&zp) - self.eval(&zm)) / (2.0 * h);
            j.set_column(k, &d);
        }
        Some(j)
    }
}

/// Minimises the sum of squared residuals over [0, 1]^n from the centre and `starts` seeded
/// random starts; returns (best point, RMS residual, residual evaluations).
pub fn least_squares(
    residuals: &Residuals<'_>,
    n: usize,
    m: usize,
    rng: &mut ChaCha8Rng,
    starts: usize,
) -> (Vec<f64>, f64, usize) {
    let mut best: Option<(Vec<f64>, f64)> = None;
    let mut evals = 0usize;
    for s in 0..=starts {
        let u0: Vec<f64> = (0..n)
            .map(|_| if s == 0 { 0.5 } else { 0.05 + 0.9 * unit(rng) })
            .collect();
        let z0 = DVector::from_iterator(n, u0.iter().map(|u| (2.0 * u - 1.0).asin()));
        let problem = Problem {
            z: z0,
            m,
            residuals,
        };
        let (problem, report) = LevenbergMarquardt::new().minimize(problem);
        evals += report.number_of_evaluations * (1 + 2 * n);
        let u = to_unit(&problem.z);
        let mut r = vec![0.0; m];
        residuals(&u, &mut r);
        let ss: f64 = r.iter().map(|v| v * v).sum();
        if ss.is_finite() && best.as_ref().is_none_or(|b| ss < b.1) {
            best = Some((u, ss));
        }
    }
    let (u, ss) = best.unwrap_or_else(|| (vec![0.5; n], f64::NAN));
    (u, (ss / m.max(1) as f64).sqrt(), evals)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::rand_core::SeedableRng;

    #[test]
    fn fits_a_line_inside_bounds_and_stops_at_a_bound() {
        // y = 2 + 3 t on t in 0..1 with a in [0, 4] (u0 * 4) and b in [0, 2] (u1 * 2): the best
        // bounded slope is b = 2, then a = 2.5.
        let ts: Vec<f64> = (0..11).map(|i| i as f64 / 10.0).collect();
        let res = |u: &[f64], out: &mut [f64]| {
            for (o, t) in out.iter_mut().zip(&ts) {
                *o = 4.0 * u[0] + 2.0 * u[1] * t - (2.0 + 3.0 * t);
            }
        };
        let (u, _, _) = least_squares(&res, 2, ts.len(), &mut ChaCha8Rng::seed_from_u64(1), 3);
        assert!((2.0 * u[1] - 2.0).abs() < 1e-4, "{u:?}");
        assert!((4.0 * u[0] - 2.5).abs() < 1e-3, "{u:?}");
    }
}
