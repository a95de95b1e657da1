//! The parameters a torque fit searches: their names, bounds (docs/model.md §14) and the
//! surface they define, evaluated with the torque functions of [`crate::actuators`].

use serde::Serialize;

use crate::actuators::{model_a_torque, model_b_torque};
use crate::scene::{Joint, ModelAParams, ModelBParams};

/// Which torque-generator surface is fitted (docs/model.md §6.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum FitModel {
    /// 5 parameters, concentric (and isometric) points only.
    A,
    /// 9 parameters (Tmax derived from T0, see [`FitSettings::tmax_ratio`]), every point.
    B,
}

/// Names of Model A's parameters, in the order of its parameter vector.
pub const MODEL_A_NAMES: [&str; 5] = ["k2", "theta_opt", "t0", "omega_c", "omega_max"];
/// Names of Model B's searched parameters, in the order of its parameter vector (Tmax is not
/// searched: it is `tmax_ratio * t0`).
pub const MODEL_B_NAMES: [&str; 8] = [
    "a_min",
    "omega_1",
    "m",
    "k2",
    "theta_opt",
    "t0",
    "omega_c",
    "omega_max",
];

/// One searched parameter: its name and bounds, or a fixed value.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Name as in the subject file.
    pub name: &'static str,
    /// Lower bound (SI).
    pub lo: f64,
    /// Upper bound (SI).
    pub hi: f64,
    /// Held at this value instead of fitted.
    pub fixed: Option<f64>,
}

/// Settings of the surface that are not fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitSettings {
    /// Model B's Tmax as a multiple of T0. The published Model B values are Tmax = 1.4 T0 for
    /// all three joints (270.20/193.00, 323.15/230.82, 119.36/85.25), and the eccentric plateau
    /// trades off against a_min (both lower or raise the eccentric torques), so Tmax is derived,
    /// not fitted.
    pub tmax_ratio: f64,
    /// Ratio k of eccentric to concentric slope at omega = 0 (docs/model.md §6.2).
    pub eccentric_slope_ratio: f64,
    /// How the Model B cost's denominator is read.
    pub cost_form: super::cost::CostForm,
}

impl Default for FitSettings {
    fn default() -> Self {
        FitSettings {
            tmax_ratio: 1.4,
            eccentric_slope_ratio: 4.3,
            cost_form: super::cost::CostForm::Printed,
        }
    }
}

/// The default bounds of a joint's parameters (docs/model.md §14), around the measured
/// isometric optimum (`theta_meas` rad, `t0_meas` N m).
///
/// Model B: the §14 table; theta_opt within +-0.08 rad of the measured optimum; T0 within
/// +-20 % of the measured peak; m from 0.01 (the table's 0 would divide by zero); the ankle's
/// omega_c, blank in the table, 1.0..17.46 rad/s. Model A (no published bounds): k2, omega_c and
/// omega_max as Model B; theta_opt within +-0.2 rad (the published hip optimum, 1.66 rad, is
/// 0.09 rad from the measured 1.75); T0 within +-20 %.
pub fn default_bounds(model: FitModel, joint: Joint, theta_meas: f64, t0_meas: f64) -> Vec<Param> {
    let p = |name, lo, hi| Param {
        name,
        lo,
        hi,
        fixed: None,
    };
    let (wc, wm) = match joint {
        Joint::Hip => ((1.78, 17.46), (11.85, 34.91)),
        Joint::Knee => ((5.24, 17.46), (19.49, 34.91)),
        Joint::Ankle => ((1.0, 17.46), (25.67, 34.91)),
    };
    let t0 = (0.8 * t0_meas, 1.2 * t0_meas);
    match model {
        FitModel::A => vec![
            p("k2", 0.0, 2.0),
            p("theta_opt", theta_meas - 0.2, theta_meas + 0.2),
            p("t0", t0.0, t0.1),
            p("omega_c", wc.0, wc.1),
            p("omega_max", wm.0, wm.1),
        ],
        FitModel::B => vec![
            p("a_min", -0.5, 1.0),
            p(
                "omega_1",
                -std::f64::consts::PI,
                std::f64::consts::FRAC_PI_2,
            ),
            p("m", 0.01, 1.0),
            p("k2", 0.0, 2.0),
            p("theta_opt", theta_meas - 0.08, theta_meas + 0.08),
            p("t0", t0.0, t0.1),
            p("omega_c", wc.0, wc.1),
            p("omega_max", wm.0, wm.1),
        ],
    }
}

/// Model A parameters from its full vector (order [`MODEL_A_NAMES`]).
pub fn model_a(x: &[f64]) -> ModelAParams {
    ModelAParams {
        k2: x[0],
        theta_opt: x[1],
        t0: x[2],
        omega_c: x[3],
        omega_max: x[4],
    }
}

/// Model B parameters from its full vector (order [`MODEL_B_NAMES`]), Tmax = ratio * T0.
pub fn model_b(x: &[f64], s: &FitSettings) -> ModelBParams {
    ModelBParams {
        a_min: x[0],
        omega_1: x[1],
        m: x[2],
        k2: x[3],
        theta_opt: x[4],
        t0: x[5],
        tmax: s.tmax_ratio * x[5],
        omega_c: x[6],
        omega_max: x[7],
    }
}

/// A full parameter vector's torque of one leg at full activation, N m.
pub fn torque(model: FitModel, x: &[f64], s: &FitSettings, theta: f64, omega: f64) -> f64 {
    match model {
        FitModel::A => model_a_torque(&model_a(x), theta, omega),
        FitModel::B => model_b_torque(&model_b(x, s), s.eccentric_slope_ratio, theta, omega),
    }
}

/// The fitted isometric optimum of a full vector: theta_opt (rad) and the torque there at
/// omega = 0 (N m; Model B includes the differential activation at 0).
pub fn optimum(model: FitModel, x: &[f64], s: &FitSettings) -> (f64, f64) {
    let theta = x[1 + 3 * usize::from(model == FitModel::B)];
    (theta, torque(model, x, s, theta, 0.0))
}

/// The named SI parameters of a full vector (Model B includes the derived tmax).
pub fn named(model: FitModel, x: &[f64], s: &FitSettings) -> Vec<(&'static str, f64)> {
    match model {
        FitModel::A => MODEL_A_NAMES
            .iter()
            .copied()
            .zip(x.iter().copied())
            .collect(),
        FitModel::B => {
            let b = model_b(x, s);
            vec![
                ("a_min", b.a_min),
                ("omega_1", b.omega_1),
                ("m", b.m),
                ("k2", b.k2),
                ("theta_opt", b.theta_opt),
                ("t0", b.t0),
                ("tmax", b.tmax),
                ("omega_c", b.omega_c),
                ("omega_max", b.omega_max),
            ]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vectors_map_onto_the_subject_parameters() {
        let s = FitSettings::default();
        let x = [0.92, -0.31, 0.08, 0.17, 1.68, 193.0, 4.53, 30.21];
        let b = model_b(&x, &s);
        assert_eq!((b.t0, b.omega_max, b.k2), (193.0, 30.21, 0.17));
        assert!((b.tmax - 270.2).abs() < 1e-9);
        let (th, t) = optimum(FitModel::B, &x, &s);
        assert_eq!(th, 1.68);
        assert!((t - model_b_torque(&b, 4.3, 1.68, 0.0)).abs() < 1e-12);
        let a = [0.26, 1.66, 157.6, 8.3, 34.91];
        assert_eq!(optimum(FitModel::A, &a, &s), (1.66, 157.6));
    }
}
