//! Simple linear regression y = b0 + b1 x by ordinary least squares, in closed form, with the
//! standard errors, t statistics, 95 % intervals, R^2, residuals and the x at which the line
//! crosses zero (its uncertainty by the delta method), as docs/model.md §12 asks.

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A fitted line y = b0 + b1 x and its statistics (units: those of x and y).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinearFit {
    /// Number of points.
    pub n: usize,
    /// Intercept (units of y).
    pub b0: f64,
    /// Slope (units of y per unit of x).
    pub b1: f64,
    /// Standard error of the intercept.
    pub se_b0: f64,
    /// Standard error of the slope.
    pub se_b1: f64,
    /// t statistic of the intercept, b0 / se_b0.
    pub t_b0: f64,
    /// t statistic of the slope, b1 / se_b1.
    pub t_b1: f64,
    /// 95 % interval of the intercept, b0 -+ t se_b0.
    pub ci_b0: [f64; 2],
    /// 95 % interval of the slope.
    pub ci_b1: [f64; 2],
    /// Two-sided 95 % quantile of Student's t with n - 2 degrees of freedom.
    pub t_975: f64,
    /// Residual standard deviation, sqrt(SSE / (n - 2)) (units of y).
    pub sigma: f64,
    /// Coefficient of determination, 1 - SSE / SST.
    pub r2: f64,
    /// Residuals y_i - (b0 + b1 x_i), in the order of the points.
    pub residuals: Vec<f64>,
    /// The x at which the line crosses y = 0, -b0 / b1 (`None` for a flat line).
    pub zero_x: Option<f64>,
    /// Standard error of `zero_x` by the delta method (with the covariance of b0 and b1).
    pub se_zero_x: Option<f64>,
    /// 95 % interval of `zero_x`, zero_x -+ t se_zero_x.
    pub ci_zero_x: Option<[f64; 2]>,
}

/// Two-sided 95 % quantile of Student's t distribution with `df` degrees of freedom (the
/// 0.975 quantile), from `statrs`.
pub fn t_975(df: f64) -> Option<f64> {
    StudentsT::new(0.0, 1.0, df)
        .ok()
        .map(|t| t.inverse_cdf(0.975))
}

/// Fits y = b0 + b1 x to the points. Needs at least three points (for the standard errors)
/// with at least two distinct x.
pub fn fit(x: &[f64], y: &[f64]) -> Result<LinearFit, String> {
    let n = x.len();
    if n != y.len() {
        return Err(format!("{} x values but {} y values", n, y.len()));
    }
    if n < 3 {
        return Err(format!(
            "{n} point(s): a line with standard errors needs at least 3"
        ));
    }
    if x.iter().chain(y).any(|v| !v.is_finite()) {
        return Err("a value is not finite".into());
    }
    let nf = n as f64;
    let mx = x.iter().sum::<f64>() / nf;
    let my = y.iter().sum::<f64>() / nf;
    let sxx: f64 = x.iter().map(|xi| (xi - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(xi, yi)| (xi - mx) * (yi - my)).sum();
    let syy: f64 = y.iter().map(|yi| (yi - my).powi(2)).sum();
    if sxx <= 0.0 {
        return Err("all x values are equal: no slope".into());
    }
    let b1 = sxy / sxx;
    let b0 = my - b1 * mx;
    let residuals: Vec<f64> = x
        .iter()
        .zip(y)
        .map(|(xi, yi)| yi - (b0 + b1 * xi))
        .collect();
    let sse: f64 = residuals.iter().map(|r| r * r).sum();
    let df = nf - 2.0;
    let s2 = sse / df;
    let var_b1 = s2 / sxx;
    let var_b0 = s2 * (1.0 / nf + mx * mx / sxx);
    let cov = -mx * s2 / sxx;
    let (se_b0, se_b1) = (var_b0.sqrt(), var_b1.sqrt());
    let t = t_975(df).ok_or("no t quantile")?;
    let ci = |b: f64, se: f64| [b - t * se, b + t * se];
    let r2 = if syy > 0.0 { 1.0 - sse / syy } else { 1.0 };
    let (zero_x, se_zero_x) = if b1 != 0.0 {
        // x0 = -b0 / b1; gradient (d x0 / d b0, d x0 / d b1) = (-1 / b1, b0 / b1^2).
        let (g0, g1) = (-1.0 / b1, b0 / (b1 * b1));
        let var = g0 * g0 * var_b0 + g1 * g1 * var_b1 + 2.0 * g0 * g1 * cov;
        (Some(-b0 / b1), Some(var.max(0.0).sqrt()))
    } else {
        (None, None)
    };
    Ok(LinearFit {
        n,
        b0,
        b1,
        se_b0,
        se_b1,
        t_b0: b0 / se_b0,
        t_b1: b1 / se_b1,
        ci_b0: ci(b0, se_b0),
        ci_b1: ci(b1, se_b1),
        t_975: t,
        sigma: s2.sqrt(),
        r2,
        residuals,
        zero_x,
        se_zero_x,
        ci_zero_x: zero_x.zip(se_zero_x).map(|(z, se)| ci(z, se)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // x = 0..4, y = (1, 3, 2, 5, 4), by hand: mean x 2, mean y 3, Sxx = 10, Sxy = 8, so
    // b1 = 0.8 and b0 = 3 - 0.8 * 2 = 1.4; fitted (1.4, 2.2, 3.0, 3.8, 4.6), residuals
    // (-0.4, 0.8, -1.0, 1.2, -0.6), SSE = 3.6, s^2 = 3.6 / 3 = 1.2, SST = 10 so R^2 = 0.64;
    // se_b1 = sqrt(1.2 / 10) = sqrt(0.12), se_b0 = sqrt(1.2 (1/5 + 4/10)) = sqrt(0.72);
    // cov(b0, b1) = -2 * 1.2 / 10 = -0.24. Zero at x0 = -1.4 / 0.8 = -1.75; delta method with
    // g = (-1/0.8, 1.4/0.64) = (-1.25, 2.1875): var = 1.5625 * 0.72 + 4.78515625 * 0.12
    // + 2 * (-1.25) * 2.1875 * (-0.24) = 1.125 + 0.57421875 + 1.3125 = 3.01171875.
    // t(0.975, 3) = 3.182446305283706, by bisection on the closed-form CDF of 3 degrees of
    // freedom, 1/2 + (t/sqrt3 / (1 + t^2/3) + atan(t/sqrt3)) / pi (tables: 3.182).
    #[test]
    fn a_small_data_set_gives_the_hand_computed_answers() {
        let f = fit(&[0.0, 1.0, 2.0, 3.0, 4.0], &[1.0, 3.0, 2.0, 5.0, 4.0]).unwrap();
        let close =
            |a: f64, b: f64, what: &str| assert!((a - b).abs() < 1e-9, "{what}: {a} vs {b}");
        close(f.b1, 0.8, "b1");
        close(f.b0, 1.4, "b0");
        close(f.se_b1, 0.12f64.sqrt(), "se_b1");
        close(f.se_b0, 0.72f64.sqrt(), "se_b0");
        close(f.r2, 0.64, "r2");
        close(f.sigma, 1.2f64.sqrt(), "sigma");
        for (r, e) in f.residuals.iter().zip([-0.4, 0.8, -1.0, 1.2, -0.6]) {
            close(*r, e, "residual");
        }
        close(f.t_b1, 0.8 / 0.12f64.sqrt(), "t_b1");
        close(f.t_975, 3.182446305283706, "t quantile");
        close(
            f.ci_b1[0],
            0.8 - 3.182446305283706 * 0.12f64.sqrt(),
            "ci_b1",
        );
        close(f.zero_x.unwrap(), -1.75, "zero x");
        close(f.se_zero_x.unwrap(), 3.01171875f64.sqrt(), "se zero x");
    }

    // A decreasing data set like a load study: x = (0, 10, 20, 30), y = (0.30, 0.26, 0.23,
    // 0.17). By hand: mean x 15, mean y 0.24, Sxx = 500, Sxy = -15*0.06 - 5*0.02 + 5*(-0.01)
    // + 15*(-0.07) = -0.9 - 0.1 - 0.05 - 1.05 = -2.1, b1 = -0.0042, b0 = 0.24 + 0.063 = 0.303;
    // residuals (-0.003, -0.001, 0.011, -0.007), SSE = 1.8e-4, s^2 = 9e-5, SST = 9e-3,
    // R^2 = 0.98; zero at 0.303 / 0.0042 = 72.142857142857...; t(0.975, 2) from the
    // closed-form CDF of 2 degrees of freedom, 1/2 + t / (2 sqrt(2 + t^2)) = 0.975:
    // t = sqrt(1.805 / 0.0975) = 4.302652729749464.
    #[test]
    fn a_decreasing_line_crosses_zero_where_it_should() {
        let f = fit(&[0.0, 10.0, 20.0, 30.0], &[0.30, 0.26, 0.23, 0.17]).unwrap();
        let close =
            |a: f64, b: f64, what: &str| assert!((a - b).abs() < 1e-9, "{what}: {a} vs {b}");
        close(f.b1, -0.0042, "b1");
        close(f.b0, 0.303, "b0");
        close(f.r2, 0.98, "r2");
        close(f.se_b1, (9e-5f64 / 500.0).sqrt(), "se_b1");
        close(f.se_b0, (9e-5f64 * (0.25 + 225.0 / 500.0)).sqrt(), "se_b0");
        close(f.zero_x.unwrap(), 0.303 / 0.0042, "zero x");
        close(f.t_975, 4.302652729749464, "t quantile");
        for (r, e) in f.residuals.iter().zip([-0.003, -0.001, 0.011, -0.007]) {
            close(*r, e, "residual");
        }
        let [lo, hi] = f.ci_zero_x.unwrap();
        assert!(lo < f.zero_x.unwrap() && f.zero_x.unwrap() < hi);
    }

    #[test]
    fn too_few_or_degenerate_points_are_refused() {
        assert!(fit(&[0.0, 1.0], &[1.0, 2.0]).is_err());
        assert!(fit(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]).is_err());
        assert!(fit(&[0.0, 1.0, 2.0], &[1.0, f64::NAN, 3.0]).is_err());
    }
}
