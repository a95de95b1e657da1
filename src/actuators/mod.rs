//! Torque generators (docs/model.md §6, §7, §18): each joint's activation over time, its
//! contractile surface (Model A or B) and, as an option, a series elastic tendon, evaluated
//! every step from the joint state. No physics engine here.
//!
//! The immutable part is [`TorqueGenerators`] (in the [`crate::Model`]); what changes during
//! a rollout (each tendon's contractile angle) is an [`ActuatorState`] that the rollout owns.
//! Neither allocates per step.

pub mod activation;
pub mod model_a;
pub mod model_b;
pub mod tendon;

pub use activation::{activation, activation_with_fall, fall_start, quintic};
pub use model_a::{
    model_a_cc_torque, model_a_torque, torque_velocity_concentric,
    torque_velocity_concentric_inverse,
};
pub use model_b::{
    differential_activation, model_b_torque, model_b_velocity_torque,
    model_b_velocity_torque_inverse, torque_velocity, torque_velocity_inverse,
};
pub use tendon::{implicit_step, TendonStep};

use crate::scene::{
    check::Invalid, statics, ActivationClock, ActivationSettings, Generators, Initial, Joint,
    Joints, Scene, Tendon, TorqueModel,
};

/// Torque-angle factor (docs/model.md §6.1): `1 - k2 (theta - theta_opt)^2`, clamped to >= 0.
pub fn torque_angle(k2: f64, theta_opt: f64, theta: f64) -> f64 {
    let d = theta - theta_opt;
    (1.0 - k2 * d * d).max(0.0)
}

/// A root of `f` between `a` and `b`, where `f(a)` and `f(b)` do not have the same strict
/// sign: Brent's method (Brent 1973, the `zeroin` algorithm: inverse quadratic
/// interpolation, secant and bisection steps, never leaving the bracket), to a bracket of a
/// few ulps. Allocation-free.
pub fn bracketed_root(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a), f(b));
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let (mut c, mut fc) = (b, fb);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 1e-300;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let q = fa / fc;
                let r = fb / fc;
                (
                    s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0)),
                    (q - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
    }
    b
}

/// What changes in the torque generators during one rollout (docs/model.md §18): for each
/// joint (hip, knee, ankle) with a tendon, its stretch (the state the steps integrate) and the
/// last step's solve. Fixed size; the rollout owns it, apart from the immutable model. Without
/// a tendon a joint's entries stay at their start values.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ActuatorState {
    /// Angle of each contractile component at the end of the last step, rad: the joint angle
    /// at its start plus the stretch, advanced by the contractile velocity.
    pub cc_angle: [f64; 3],
    /// Angular velocity of each contractile component over the last step, rad/s.
    pub cc_omega: [f64; 3],
    /// Tendon stretch at the end of the last step, rad (CC angle − joint angle): each step
    /// adds (contractile velocity − joint velocity at the step's start) × dt.
    pub stretch: [f64; 3],
    /// Tendon (spring) torque of the last step, N m.
    pub torque: [f64; 3],
    /// For a joint whose initial level is `Hold`: the level at which its generator gives the
    /// holding torque of the last hold step (docs/model.md §7); before the hold, the level
    /// worked out at the start posture. A numeric level is read from the model instead.
    pub initial: [f64; 3],
}

/// The three torque generators of a model, ready to evaluate every step (what never changes
/// during a rollout).
#[derive(Debug, Clone)]
pub struct TorqueGenerators {
    model: TorqueModel,
    gens: Generators,
    activation: ActivationSettings,
    /// Each joint's initial activation level, `Hold` resolved.
    initial: [f64; 3],
    hold_s: f64,
    /// Tendon stiffness of each joint, N m/rad, when the scene has tendons.
    tendon_k: Option<[f64; 3]>,
}

impl TorqueGenerators {
    /// From the scene's generators, chosen model and activation, with the initial levels
    /// `initial` (hip, knee, ankle) in place of the activation's (no tendons).
    pub fn new(
        model: TorqueModel,
        gens: &Generators,
        activation: &ActivationSettings,
        hold_s: f64,
        initial: [f64; 3],
    ) -> Self {
        TorqueGenerators {
            model,
            gens: gens.clone(),
            activation: *activation,
            initial,
            hold_s,
            tendon_k: None,
        }
    }

    /// The scene's generators with its tendons, each `Hold` initial level resolved
    /// ([`hold_levels`]); an error names the joint whose `Hold` is above full activation.
    pub fn for_scene(scene: &Scene) -> Result<Self, Invalid> {
        let a = &scene.activation;
        // The statics (and on the Hunt–Crossley contact, its rest) only where a joint asks.
        let any_hold = (a.timing.as_array().iter()).any(|r| r.initial == Initial::Hold);
        let levels = if any_hold {
            hold_levels(scene)
        } else {
            Joints::from_fn(|_| 0.0)
        };
        let mut initial = [0.0; 3];
        for (i, j) in Joint::ALL.into_iter().enumerate() {
            initial[i] = match a.timing.get(j).initial {
                Initial::Level(x) => x,
                Initial::Hold if *levels.get(j) > 1.0 => {
                    return Err((
                        format!("activation.timing.{}.initial", j.name()),
                        format!(
                            "Hold needs {:.3} of full activation: the {} generator cannot hold \
                             the start posture",
                            levels.get(j),
                            j.name()
                        ),
                    ))
                }
                Initial::Hold => *levels.get(j),
            };
        }
        Ok(TorqueGenerators::new(
            scene.torque_model,
            &scene.subject.generators,
            a,
            scene.hold_s,
            initial,
        )
        .with_tendons(scene.tendons()))
    }

    /// With the scene's tendons (docs/model.md §18), if it has any.
    pub fn with_tendons(mut self, tendons: Option<&Joints<Tendon>>) -> Self {
        self.tendon_k = tendons.map(|t| {
            Joint::ALL.map(|j| {
                let t0 = match self.model {
                    TorqueModel::A => self.gens.model_a.get(j).t0,
                    TorqueModel::B => self.gens.model_b.get(j).t0,
                };
                t.get(j)
                    .stiffness(self.gens.legs * self.gens.strength.get(j) * t0)
            })
        });
        self
    }

    /// Tendon stiffness of joint `j`, N m/rad, or `None` without tendons.
    pub fn tendon_stiffness(&self, j: Joint) -> Option<f64> {
        self.tendon_k.map(|k| k[j as usize])
    }

    /// The state at t = 0 for joint angles `angle` (rad): every tendon slack, each contractile
    /// component at its joint's angle (the hold then sets the stretches, [`Self::hold`]).
    pub fn start_state(&self, angle: &[f64; 3]) -> ActuatorState {
        ActuatorState {
            cc_angle: *angle,
            initial: self.initial,
            ..ActuatorState::default()
        }
    }

    /// During the hold (docs/model.md §7, §18): the joints carry the holding torques `torque`
    /// (N m) at angles `angle` (rad); each tendon is stretched by torque / k with its
    /// contractile component at rest, so the release starts from that equilibrium.
    ///
    /// A `Hold` initial level becomes the level at which the generator, at rest (ω = 0) at its
    /// contractile angle, gives that torque, at most 1: so the release starts from the hold's
    /// torque on whatever contact the posture settled on.
    pub fn hold(&self, state: &mut ActuatorState, angle: &[f64; 3], torque: &[f64; 3]) {
        if let Some(k) = self.tendon_k {
            for i in 0..3 {
                let stretch = torque[i] / k[i];
                state.stretch[i] = stretch;
                state.cc_angle[i] = angle[i] + stretch;
                state.cc_omega[i] = 0.0;
                state.torque[i] = torque[i];
            }
        }
        for (i, j) in Joint::ALL.into_iter().enumerate() {
            if self.activation.timing.get(j).initial == Initial::Hold {
                let theta = if self.tendon_k.is_some() {
                    state.cc_angle[i]
                } else {
                    angle[i]
                };
                let full = self.torque(j, 1.0, theta, 0.0);
                state.initial[i] = if torque[i] <= 0.0 {
                    0.0
                } else if full > 0.0 {
                    (torque[i] / full).min(1.0)
                } else {
                    1.0
                };
            }
        }
    }

    /// After the hold: activations and joint torques (N m) for the step from `t` to `t + dt`
    /// (s), from the joint angles (rad) and angular velocities (rad/s) at `t`. Without a
    /// tendon a joint's torque is its generator's surface at the joint's state (docs/model.md
    /// §6); with one it is the spring torque of the implicit step ([`implicit_step`]) from the
    /// stretch the state holds (the contractile angle is the joint angle plus that stretch),
    /// and the stretch becomes the step's end-of-step stretch. Integrating the stretch itself,
    /// not the contractile angle, keeps a stiff tendon from feeling rapier's joint motion of
    /// the step before: k times that one-step difference would be a large torque.
    pub fn drive(
        &self,
        state: &mut ActuatorState,
        t: f64,
        dt: f64,
        angle: &[f64; 3],
        omega: &[f64; 3],
    ) -> ([f64; 3], [f64; 3]) {
        let mut act = [0.0; 3];
        let mut torque = [0.0; 3];
        for (i, j) in Joint::ALL.into_iter().enumerate() {
            // A level is this model's own (a search's point may set it on a shared hold); a
            // `Hold` is what the hold found.
            let a0 = match self.activation.timing.get(j).initial {
                Initial::Level(a) => a,
                Initial::Hold => state.initial[i],
            };
            act[i] = self.activation(j, a0, t);
            match self.tendon_k {
                None => torque[i] = self.torque(j, act[i], angle[i], omega[i]),
                Some(k) => {
                    let stretch = state.stretch[i];
                    let theta_cc = angle[i] + stretch;
                    let scale = self.gens.legs * self.gens.strength.get(j) * act[i];
                    let step = match self.model {
                        TorqueModel::A => {
                            let p = self.gens.model_a.get(j);
                            let amp = scale * torque_angle(p.k2, p.theta_opt, theta_cc);
                            let cc = |w: f64| {
                                amp * torque_velocity_concentric(
                                    p.t0,
                                    p.omega_c,
                                    p.omega_max,
                                    w.max(0.0),
                                )
                            };
                            implicit_step(k[i], stretch, omega[i], dt, cc, amp * p.t0)
                        }
                        TorqueModel::B => {
                            let p = self.gens.model_b.get(j);
                            let ratio = self.gens.eccentric_slope_ratio;
                            let amp = scale * torque_angle(p.k2, p.theta_opt, theta_cc);
                            let cc = |w: f64| amp * model_b_velocity_torque(p, ratio, w);
                            implicit_step(k[i], stretch, omega[i], dt, cc, amp * p.tmax)
                        }
                    };
                    state.cc_angle[i] = theta_cc + step.cc_omega * dt;
                    state.cc_omega[i] = step.cc_omega;
                    state.stretch[i] = step.stretch;
                    state.torque[i] = step.torque;
                    torque[i] = step.torque;
                }
            }
        }
        (act, torque)
    }

    /// Activation of joint `j` from the initial level `a0` at simulation time `t`
    /// (respecting the clock origin), with its fall (docs/model.md §18) when the scene has one.
    pub fn activation(&self, j: Joint, a0: f64, t: f64) -> f64 {
        let tc = match self.activation.clock {
            ActivationClock::Start => t,
            ActivationClock::Release => t - self.hold_s,
        };
        let ramp = self.activation.timing.get(j);
        match &self.activation.fall {
            None => activation(ramp, a0, tc),
            Some(f) => activation_with_fall(ramp, a0, f.timing.get(j), tc),
        }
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

/// The activation level per joint at which each generator at the start posture (ω = 0,
/// Model B's differential activation at ω = 0 included, no tendon stretch) gives the joint's
/// holding torque (docs/model.md §7): the holding torque over the generator's torque at full
/// activation (a generator's torque is proportional to its activation). 0 where the holding
/// torque is not an extension (gravity already turns the joint the generator's way); above
/// 1 where the posture cannot be held, and infinite where the generator gives nothing there.
pub fn hold_levels(scene: &Scene) -> Joints<f64> {
    let needed = statics::start_holding_torques(scene);
    let full = rest_torques(scene, &scene.start_posture);
    Joints::from_fn(|j| {
        let (need, full) = (*needed.get(j), *full.get(j));
        if need <= 0.0 {
            0.0
        } else if full > 0.0 {
            need / full
        } else {
            f64::INFINITY
        }
    })
}

/// The scene's generators' torques (N m) at the joint angles `angles` (rad), at full
/// activation and rest (ω = 0): both legs, the strength factor, and for Model B the
/// differential activation at ω = 0.
pub fn rest_torques(scene: &Scene, angles: &Joints<f64>) -> Joints<f64> {
    let gens = TorqueGenerators::new(
        scene.torque_model,
        &scene.subject.generators,
        &scene.activation,
        scene.hold_s,
        // Full activation throughout: the timing is not used here.
        [1.0; 3],
    );
    Joints::from_fn(|j| gens.torque(j, 1.0, *angles.get(j), 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn bracketed_root_finds_roots_to_rounding() {
        let r = bracketed_root(|x| x * x - 2.0, 0.0, 2.0);
        close(r, 2f64.sqrt(), 4e-16);
        let r = bracketed_root(|x| (x - 1e-3).powi(3), -5.0, 7.0);
        close(r, 1e-3, 1e-5);
        let r = bracketed_root(|x| (-x).exp() - x, 10.0, -3.0);
        close(r, 0.567_143_290_409_783_8, 1e-15);
        assert_eq!(bracketed_root(|x| x - 3.0, 3.0, 9.0), 3.0);
    }
}
