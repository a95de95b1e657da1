//! Torque generators and activation: the torque surfaces of docs/model.md §6 and the quintic ramps of
//! docs/model.md §7. Pure functions of angle, angular velocity and time; no physics engine here.

use crate::scene::{
    ActivationClock, ActivationSettings, Generators, Joint, ModelAParams, ModelBParams, Ramp,
    TorqueModel,
};

/// Torque-angle factor (docs/model.md §6.1): `1 - k2 (theta - theta_opt)^2`, clamped to >= 0.
pub fn torque_angle(k2: f64, theta_opt: f64, theta: f64) -> f64 {
    let d = theta - theta_opt;
    (1.0 - k2 * d * d).max(0.0)
}

/// Concentric branch of the torque-velocity function (docs/model.md §6.2), N m, for omega >= 0;
/// zero beyond omega_max.
pub fn torque_velocity_concentric(t0: f64, omega_c: f64, omega_max: f64, omega: f64) -> f64 {
    let tc = t0 * omega_c / omega_max;
    let c = tc * (omega_max + omega_c);
    (c / (omega_c + omega) - tc).max(0.0)
}

/// Yeadon's 4-parameter torque-velocity function (docs/model.md §6.2), N m: concentric hyperbola for
/// omega >= 0, eccentric hyperbola tending to `tmax` for omega < 0, with `k` the ratio of
/// eccentric to concentric slope at omega = 0.
pub fn torque_velocity(
    t0: f64,
    tmax: f64,
    omega_c: f64,
    omega_max: f64,
    k: f64,
    omega: f64,
) -> f64 {
    if omega >= 0.0 {
        return torque_velocity_concentric(t0, omega_c, omega_max, omega);
    }
    let omega_e = (tmax - t0) / (k * t0) * omega_max * omega_c / (omega_max + omega_c);
    if omega_e <= 0.0 {
        // tmax == t0: flat eccentric branch.
        return t0;
    }
    let e = -(tmax - t0) * omega_e;
    e / (omega_e - omega) + tmax
}

/// Differential activation (docs/model.md §6.3, Model B).
pub fn differential_activation(a_min: f64, omega_1: f64, m: f64, omega: f64) -> f64 {
    a_min + (1.0 - a_min) / (1.0 + (-(omega - omega_1) / m).exp())
}

/// Model A torque of one leg at full activation, N m (for omega < 0 the concentric branch at
/// |omega|, as the original scripts did).
pub fn model_a_torque(p: &ModelAParams, theta: f64, omega: f64) -> f64 {
    torque_angle(p.k2, p.theta_opt, theta)
        * torque_velocity_concentric(p.t0, p.omega_c, p.omega_max, omega.abs())
}

/// Model B torque of one leg at full activation, N m.
pub fn model_b_torque(p: &ModelBParams, k: f64, theta: f64, omega: f64) -> f64 {
    torque_angle(p.k2, p.theta_opt, theta)
        * differential_activation(p.a_min, p.omega_1, p.m, omega)
        * torque_velocity(p.t0, p.tmax, p.omega_c, p.omega_max, k, omega)
}

/// The quintic smooth step of docs/model.md §7, `z^3 (6 z^2 - 15 z + 10)` on z clamped to [0, 1].
pub fn quintic(z: f64) -> f64 {
    let z = z.clamp(0.0, 1.0);
    z * z * z * (z * (6.0 * z - 15.0) + 10.0)
}

/// Activation of one generator at time `t_clock` on its own clock (docs/model.md §7).
pub fn activation(r: &Ramp, t_clock: f64) -> f64 {
    r.initial + (1.0 - r.initial) * quintic((t_clock - r.onset_s) / r.ramp_s)
}

/// The three torque generators of a model, ready to evaluate every step (what never changes
/// during a rollout).
#[derive(Debug, Clone)]
pub struct TorqueGenerators {
    model: TorqueModel,
    gens: Generators,
    activation: ActivationSettings,
    hold_s: f64,
}

impl TorqueGenerators {
    /// From the scene's generators, chosen model and activation.
    pub fn new(
        model: TorqueModel,
        gens: &Generators,
        activation: &ActivationSettings,
        hold_s: f64,
    ) -> Self {
        TorqueGenerators {
            model,
            gens: gens.clone(),
            activation: *activation,
            hold_s,
        }
    }

    /// Activation of joint `j` at simulation time `t` (respecting the clock origin).
    pub fn activation(&self, j: Joint, t: f64) -> f64 {
        let tc = match self.activation.clock {
            ActivationClock::Start => t,
            ActivationClock::Release => t - self.hold_s,
        };
        activation(self.activation.timing.get(j), tc)
    }

    /// Torque of joint `j` for the model (both legs, strength factor and activation applied),
    /// N m; positive = extension / plantar flexion.
    pub fn torque(&self, j: Joint, act: f64, theta: f64, omega: f64) -> f64 {
        let one_leg = self.full_activation_torque(j, theta, omega);
        self.gens.legs * self.gens.strength.get(j) * act * one_leg
    }

    /// One leg's torque at full activation without the strength factor, N m.
    pub fn full_activation_torque(&self, j: Joint, theta: f64, omega: f64) -> f64 {
        match self.model {
            TorqueModel::A => model_a_torque(self.gens.model_a.get(j), theta, omega),
            TorqueModel::B => model_b_torque(
                self.gens.model_b.get(j),
                self.gens.eccentric_slope_ratio,
                theta,
                omega,
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HIP_A: ModelAParams = ModelAParams {
        k2: 0.26,
        theta_opt: 1.66,
        t0: 157.6,
        omega_c: 8.3,
        omega_max: 34.91,
    };
    const KNEE_B: ModelBParams = ModelBParams {
        a_min: 0.92,
        omega_1: -1.27,
        m: 0.84,
        k2: 0.86,
        theta_opt: 2.18,
        t0: 230.82,
        tmax: 323.15,
        omega_c: 5.58,
        omega_max: 34.91,
    };

    fn close(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
    }

    #[test]
    fn torque_angle_peak_and_clamp() {
        close(torque_angle(0.26, 1.66, 1.66), 1.0, 1e-15);
        // 1 - 0.26 * 0.5^2 = 0.935
        close(torque_angle(0.26, 1.66, 2.16), 0.935, 1e-12);
        assert_eq!(torque_angle(1.14, -0.15, 3.0), 0.0);
    }

    #[test]
    fn concentric_hand_computed_points() {
        // Hip Model A at omega = 5 rad/s: Tc = 157.6*8.3/34.91 = 37.4700...,
        // C = Tc * 43.21 = 1619.08..., T = C/13.3 - Tc.
        let tc = 157.6 * 8.3 / 34.91;
        let c = tc * (34.91 + 8.3);
        let expect = c / (8.3 + 5.0) - tc;
        close(
            torque_velocity_concentric(157.6, 8.3, 34.91, 5.0),
            expect,
            1e-12,
        );
        close(expect, 84.26539, 1e-4);
        close(
            torque_velocity_concentric(157.6, 8.3, 34.91, 0.0),
            157.6,
            1e-12,
        );
        close(
            torque_velocity_concentric(157.6, 8.3, 34.91, 34.91),
            0.0,
            1e-10,
        );
        assert_eq!(torque_velocity_concentric(157.6, 8.3, 34.91, 50.0), 0.0);
    }

    #[test]
    fn model_a_uses_abs_omega_when_eccentric() {
        close(
            model_a_torque(&HIP_A, 1.9, -3.0),
            model_a_torque(&HIP_A, 1.9, 3.0),
            1e-12,
        );
        close(model_a_torque(&HIP_A, 1.66, 0.0), 157.6, 1e-12);
    }

    #[test]
    fn eccentric_branch_continuity_limit_and_slope_ratio() {
        let (t0, tmax, wc, wm, k) = (230.82, 323.15, 5.58, 34.91, 4.3);
        let f = |w| torque_velocity(t0, tmax, wc, wm, k, w);
        close(f(0.0), t0, 1e-12);
        close(f(-1e-9), t0, 1e-6);
        close(f(-1e7), tmax, 1e-2);
        close(f(wm), 0.0, 1e-9);
        // Slopes at 0: eccentric slope / concentric slope = k.
        let h = 1e-6;
        let conc = (f(h) - f(0.0)) / h;
        let ecc = (f(0.0) - f(-h)) / h;
        close(ecc / conc, k, 1e-3);
        // Hand-computed eccentric point at omega = -2 rad/s.
        let we = (tmax - t0) / (k * t0) * wm * wc / (wm + wc);
        let e = -(tmax - t0) * we;
        close(f(-2.0), e / (we + 2.0) + tmax, 1e-12);
        assert!(f(-2.0) > t0 && f(-2.0) < tmax);
    }

    #[test]
    fn model_b_isometric_at_optimum_includes_differential_activation() {
        let a = differential_activation(0.92, -1.27, 0.84, 0.0);
        close(a, 0.92 + 0.08 / (1.0 + (-1.27f64 / 0.84).exp()), 1e-12);
        close(model_b_torque(&KNEE_B, 4.3, 2.18, 0.0), 230.82 * a, 1e-9);
        // Far eccentric: a_diff -> a_min.
        close(
            differential_activation(0.92, -1.27, 0.84, -100.0),
            0.92,
            1e-12,
        );
    }

    #[test]
    fn quintic_endpoints_derivatives_and_clamping() {
        close(quintic(0.0), 0.0, 0.0);
        close(quintic(1.0), 1.0, 1e-15);
        close(quintic(0.5), 0.5, 1e-15);
        assert_eq!(quintic(-3.0), 0.0);
        assert_eq!(quintic(7.0), 1.0);
        let h = 1e-5;
        for z in [0.0, 1.0] {
            let d1 = (quintic(z + h) - quintic(z - h)) / (2.0 * h);
            let d2 = (quintic(z + h) - 2.0 * quintic(z) + quintic(z - h)) / (h * h);
            // Inside [0, 1] the analytic derivative 30 z^2 (z-1)^2 and 60 z (2z^2-3z+1) vanish.
            assert!(d1.abs() < 1e-4, "d1 at {z}: {d1}");
            assert!(d2.abs() < 1e-2, "d2 at {z}: {d2}");
        }
        // Analytic first derivative in the middle.
        let z: f64 = 0.3;
        let d1 = (quintic(z + h) - quintic(z - h)) / (2.0 * h);
        close(d1, 30.0 * z * z * (z - 1.0) * (z - 1.0), 1e-6);
    }

    #[test]
    fn activation_onset_and_initial_level() {
        let r = Ramp {
            ramp_s: 0.1,
            onset_s: 0.02,
            initial: 0.2,
        };
        close(activation(&r, 0.0), 0.2, 0.0);
        close(activation(&r, 0.02), 0.2, 1e-15);
        close(activation(&r, 0.07), 0.2 + 0.8 * 0.5, 1e-12);
        close(activation(&r, 0.12), 1.0, 1e-12);
        close(activation(&r, 5.0), 1.0, 0.0);
    }
}
