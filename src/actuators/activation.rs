//! Activation of a torque generator over time (docs/model.md §7, §18): the quintic rise from
//! the initial level to the ramp's plateau (full activation unless the ramp says less) and,
//! as an option, the quintic fall to a lower level after it.

use crate::scene::{FallRamp, Ramp};

/// The quintic smooth step of docs/model.md §7, `z^3 (6 z^2 - 15 z + 10)` on z clamped to [0, 1].
pub fn quintic(z: f64) -> f64 {
    let z = z.clamp(0.0, 1.0);
    z * z * z * (z * (6.0 * z - 15.0) + 10.0)
}

/// Activation of one generator at time `t_clock` on its own clock (docs/model.md §7): from
/// the initial level `a0` (the ramp's, `Hold` resolved) to the ramp's plateau (1 unless the
/// ramp says less) over `ramp_s`, starting at `onset_s`.
pub fn activation(r: &Ramp, a0: f64, t_clock: f64) -> f64 {
    a0 + (r.plateau - a0) * quintic((t_clock - r.onset_s) / r.ramp_s)
}

/// Time on the activation clock at which the fall of docs/model.md §18 starts, s: `delay_s`
/// after full activation (`onset_s + ramp_s`).
pub fn fall_start(r: &Ramp, fall: &FallRamp) -> f64 {
    r.onset_s + r.ramp_s + fall.delay_s
}

/// Activation with a fall (docs/model.md §18): the rise of [`activation`], then, from
/// [`fall_start`], the same quintic down from the plateau to `fall.level` over `fall.ramp_s`.
pub fn activation_with_fall(r: &Ramp, a0: f64, fall: &FallRamp, t_clock: f64) -> f64 {
    let down = quintic((t_clock - fall_start(r, fall)) / fall.ramp_s);
    activation(r, a0, t_clock) - (r.plateau - fall.level) * down
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Initial;

    fn close(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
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
        const A0: f64 = 0.2;
        let r = Ramp {
            ramp_s: 0.1,
            onset_s: 0.02,
            initial: Initial::Level(0.2),
            plateau: 1.0,
        };
        close(activation(&r, A0, 0.0), 0.2, 0.0);
        close(activation(&r, A0, 0.02), 0.2, 1e-15);
        close(activation(&r, A0, 0.07), 0.2 + 0.8 * 0.5, 1e-12);
        close(activation(&r, A0, 0.12), 1.0, 1e-12);
        close(activation(&r, A0, 5.0), 1.0, 0.0);
    }

    #[test]
    fn a_submaximal_ramp_rises_to_its_plateau_and_falls_from_it() {
        let r = Ramp {
            ramp_s: 0.1,
            onset_s: 0.0,
            initial: Initial::Level(0.1),
            plateau: 0.6,
        };
        close(activation(&r, 0.1, 0.0), 0.1, 0.0);
        close(activation(&r, 0.1, 0.05), 0.1 + 0.5 * 0.5, 1e-12);
        close(activation(&r, 0.1, 0.1), 0.6, 1e-12);
        close(activation(&r, 0.1, 9.0), 0.6, 0.0);
        // A start above the plateau ramps down to it.
        close(activation(&r, 0.9, 0.1), 0.6, 1e-12);
        let f = FallRamp {
            level: 0.2,
            ramp_s: 0.05,
            delay_s: 0.0,
        };
        close(activation_with_fall(&r, 0.1, &f, 0.1), 0.6, 1e-12);
        close(
            activation_with_fall(&r, 0.1, &f, 0.125),
            0.6 - 0.4 * 0.5,
            1e-12,
        );
        close(activation_with_fall(&r, 0.1, &f, 1.0), 0.2, 1e-12);
    }

    #[test]
    fn fall_starts_after_full_activation_and_ends_at_its_level() {
        const A0: f64 = 0.0;
        let r = Ramp {
            ramp_s: 0.1,
            onset_s: 0.02,
            initial: Initial::Level(0.0),
            plateau: 1.0,
        };
        let f = FallRamp {
            level: 0.3,
            ramp_s: 0.05,
            delay_s: 0.04,
        };
        // Full at 0.12 s, falling from 0.16 s, half-way (quintic(0.5) = 0.5) at 0.185 s.
        close(fall_start(&r, &f), 0.16, 1e-15);
        close(
            activation_with_fall(&r, 0.0, &f, 0.07),
            activation(&r, A0, 0.07),
            0.0,
        );
        close(activation_with_fall(&r, 0.0, &f, 0.14), 1.0, 0.0);
        close(activation_with_fall(&r, 0.0, &f, 0.16), 1.0, 1e-15);
        close(
            activation_with_fall(&r, 0.0, &f, 0.185),
            1.0 - 0.7 * 0.5,
            1e-12,
        );
        close(activation_with_fall(&r, 0.0, &f, 0.21), 0.3, 1e-12);
        close(activation_with_fall(&r, 0.0, &f, 3.0), 0.3, 1e-15);
        // The fall is the same quintic: zero slope where it starts and ends.
        let h = 1e-6;
        for t in [0.16, 0.21] {
            let slope = (activation_with_fall(&r, 0.0, &f, t + h)
                - activation_with_fall(&r, 0.0, &f, t - h))
                / h;
            assert!(slope.abs() < 1e-4, "slope {slope} at {t}");
        }
    }
}
