//! The controller hook: a user's own joint torques, applied at every step in place of (or on
//! top of) the drive's (MuJoCo's `ctrl`). A [`Controller`] reads a [`ControlInput`] (the
//! time, the phase, the joint angles and velocities, and what the drive would apply) and
//! returns the hip, knee and ankle torques; [`Rollout::step_with`] and
//! [`Rollout::run_with`] apply them. Calling it allocates nothing.

use super::Phase;
#[cfg(doc)]
use super::{Drive, Rollout};

/// What a controller sees at the start of a step. Angles follow docs/model.md §1; every
/// joint quantity is (hip, knee, ankle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlInput {
    /// Time at the start of the step, s.
    pub t_s: f64,
    /// The time step, s.
    pub dt_s: f64,
    /// The protocol's phase at the start of the step.
    pub phase: Phase,
    /// Joint angles, rad.
    pub angle: [f64; 3],
    /// Joint angular velocities, rad/s (positive = extension / plantar flexion).
    pub omega: [f64; 3],
    /// System centre of mass, m.
    pub com: [f64; 2],
    /// System centre-of-mass velocity, m/s.
    pub com_v: [f64; 2],
    /// The generators' activations for this step (0 in the hold and with [`Drive::Passive`]).
    pub activation: [f64; 3],
    /// The torques the rollout's [`Drive`] would apply in this step, N m: the holding torques
    /// in the hold, then the generators' torques (plus the flight's passive limit torques
    /// after toe-off); zero with [`Drive::Passive`]. Returning them unchanged is the rollout
    /// without a controller, bit for bit.
    pub drive_torques: [f64; 3],
}

/// A user's own joint torques: called once per step, before rapier's pipeline step, with the
/// state at the start of the step; the torques it returns (hip, knee, ankle, N m, positive =
/// extension / plantar flexion) are the ones applied and recorded.
pub trait Controller {
    /// The joint torques for this step, N m.
    fn torques(&mut self, input: &ControlInput) -> [f64; 3];
}

/// Any closure from the input to the torques is a controller.
impl<F: FnMut(&ControlInput) -> [f64; 3]> Controller for F {
    fn torques(&mut self, input: &ControlInput) -> [f64; 3] {
        self(input)
    }
}
