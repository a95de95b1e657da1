//! The cost of a torque surface against dynamometer points: the weighted RMS difference of
//! docs/model.md §14 (points above the surface weigh w1, below w2, times velocity weights) and
//! the goodness-of-fit figures reported beside it.

use serde::Serialize;

use super::data::Point;

/// Weight of the points whose measured torque exceeds the surface (w1 of docs/model.md §14).
pub const W_ABOVE: f64 = 100.0;
/// Weight of the points below the surface (w2).
pub const W_BELOW: f64 = 1.0;

/// How the denominator of the docs/model.md §14 cost is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CostForm {
    /// As printed: `n w1 sum_i w_i + m w2 sum_j w_j` (the counts multiply the weight sums).
    #[default]
    Printed,
    /// The weighted mean square: `w1 sum_i w_i + w2 sum_j w_j`.
    Normalised,
}

/// The docs/model.md §14 cost, N m:
/// `sqrt((n+m)/(n+m-f)) * sqrt((w1 sum_i w_i x_i^2 + w2 sum_j w_j y_j^2)
/// / (n w1 sum_i w_i + m w2 sum_j w_j))`, with the n points above the surface (differences
/// x_i), the m points below (y_j), velocity weights `weights` and `f` fitted parameters. The
/// denominator is read as `form` says.
/// `model(point)` is the surface's torque at the point.
pub fn weighted_cost(
    points: &[Point],
    weights: &[f64],
    f: usize,
    form: CostForm,
    model: impl Fn(&Point) -> f64,
) -> f64 {
    let (mut n, mut m) = (0usize, 0usize);
    let (mut sx, mut sy, mut wx, mut wy) = (0.0, 0.0, 0.0, 0.0);
    for (p, w) in points.iter().zip(weights) {
        let d = p.torque_nm - model(p);
        if d > 0.0 {
            n += 1;
            sx += w * d * d;
            wx += w;
        } else {
            m += 1;
            sy += w * d * d;
            wy += w;
        }
    }
    let total = (n + m) as f64;
    let dof = (total - f as f64).max(1.0);
    let den = match form {
        CostForm::Printed => n as f64 * W_ABOVE * wx + m as f64 * W_BELOW * wy,
        CostForm::Normalised => W_ABOVE * wx + W_BELOW * wy,
    };
    if den <= 0.0 {
        return 0.0;
    }
    (total / dof).sqrt() * ((W_ABOVE * sx + W_BELOW * sy) / den).sqrt()
}

/// How well a surface fits its points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FitStats {
    /// The minimised cost (docs/model.md §14 weighted cost for Model B, the RMS residual for
    /// Model A's least squares), N m.
    pub cost: f64,
    /// Coefficient of determination, 1 - SS_res / SS_tot (unweighted).
    pub r2: f64,
    /// Unweighted RMS of measured minus surface torque, N m.
    pub rms_nm: f64,
    /// Weighted RMS, N m: the root of (w1 sum w_i x_i^2 + w2 sum w_j y_j^2) divided by
    /// (w1 sum w_i + w2 sum w_j), the weighted mean square of docs/model.md §14 without its
    /// count factors.
    pub weighted_rms_nm: f64,
    /// Fraction of the points whose measured torque is above the surface.
    pub fraction_above: f64,
}

/// The figures of [`FitStats`] for a surface; `cost` is filled in as given.
pub fn stats(
    points: &[Point],
    weights: &[f64],
    cost: f64,
    model: impl Fn(&Point) -> f64,
) -> FitStats {
    let n = points.len().max(1) as f64;
    let mean = points.iter().map(|p| p.torque_nm).sum::<f64>() / n;
    let (mut ss_res, mut ss_tot, mut above) = (0.0, 0.0, 0usize);
    let (mut num, mut den) = (0.0, 0.0);
    for (p, w) in points.iter().zip(weights) {
        let d = p.torque_nm - model(p);
        ss_res += d * d;
        ss_tot += (p.torque_nm - mean).powi(2);
        let wk = if d > 0.0 {
            above += 1;
            W_ABOVE * w
        } else {
            W_BELOW * w
        };
        num += wk * d * d;
        den += wk;
    }
    FitStats {
        cost,
        r2: if ss_tot > 0.0 {
            1.0 - ss_res / ss_tot
        } else {
            f64::NAN
        },
        rms_nm: (ss_res / n).sqrt(),
        weighted_rms_nm: if den > 0.0 { (num / den).sqrt() } else { 0.0 },
        fraction_above: above as f64 / n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(t: f64) -> Point {
        Point {
            angle_rad: 0.0,
            velocity_rad_s: 0.0,
            torque_nm: t,
            line: 0,
        }
    }

    #[test]
    fn cost_by_hand() {
        // Surface at 10: points 12 (above, x = 2) and 7 (below, y = -3), weights 1, f = 0:
        // sqrt((100*4 + 9) / (1*100*1 + 1*1*1)) = sqrt(409/101).
        let pts = [pt(12.0), pt(7.0)];
        let c = weighted_cost(&pts, &[1.0, 1.0], 0, CostForm::Printed, |_| 10.0);
        assert!((c - (409.0f64 / 101.0).sqrt()).abs() < 1e-12);
        // f = 1 multiplies by sqrt(2/1).
        let c1 = weighted_cost(&pts, &[1.0, 1.0], 1, CostForm::Printed, |_| 10.0);
        assert!((c1 - c * 2f64.sqrt()).abs() < 1e-12);
        let s = stats(&pts, &[1.0, 1.0], c, |_| 10.0);
        assert!((s.rms_nm - (13.0f64 / 2.0).sqrt()).abs() < 1e-12);
        assert!((s.fraction_above - 0.5).abs() < 1e-12);
        // Mean 9.5, SS_tot = 2 * 2.5^2 = 12.5, SS_res = 13.
        assert!((s.r2 - (1.0 - 13.0 / 12.5)).abs() < 1e-12);
    }

    #[test]
    fn raising_the_surface_over_a_cloud_lowers_the_cost() {
        // A symmetric cloud around 100: the cost is lower with the surface near its top than
        // through its middle (the point of w1 = 100).
        let pts: Vec<Point> = (0..21).map(|i| pt(95.0 + 0.5 * i as f64)).collect();
        let w = vec![1.0; pts.len()];
        for form in [CostForm::Printed, CostForm::Normalised] {
            let mid = weighted_cost(&pts, &w, 0, form, |_| 100.0);
            let high = weighted_cost(&pts, &w, 0, form, |_| 103.5);
            assert!(high < mid, "{form:?}: {high} vs {mid}");
        }
    }
}
