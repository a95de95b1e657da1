//! What a rollout is asked to do: when it stops, which torques drive it, and the boundaries
//! inside one step that a probe can observe.

use std::f64::consts::PI;

#[cfg(doc)]
use super::{Outcome, Rollout};

/// When a rollout stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StopAt {
    /// At toe-off (all a jump-height or toe-off-kinematics score needs).
    ToeOff,
    /// At landing after the flight, or the end time.
    Landing,
    /// At the scene's end time, whatever happens.
    End,
    /// A lift (docs/model.md §13): at standing ([`Outcome::Stood`]), at the first vertical GRF
    /// below the toe-off threshold after the hold (a flight phase: [`Outcome::Jumped`], with
    /// `toe_off` at that row), or at the end time ([`Outcome::NoTakeoff`]).
    Standing(Standing),
}

/// What counts as standing at the end of a lift: hip and knee within `angle_tol_rad` of
/// pi (upright), and the bar point (the barbell's centre, or the hip without a barbell) no
/// lower than its height in upright standing (hip = knee = pi, ankle 0, sole flat) minus
/// `height_tol_m`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Standing {
    /// Largest |pi - angle| of hip and knee that counts as upright, rad.
    pub angle_tol_rad: f64,
    /// Largest shortfall of the bar point below its standing height, m.
    pub height_tol_m: f64,
}

impl Standing {
    /// How far a posture is outside the standing tolerances: the root sum of squares of the
    /// hip and knee excess over `angle_tol_rad` (in deg) and the bar-point shortfall beyond
    /// `height_tol_m` (in cm). Zero exactly when the posture counts as standing.
    pub fn deviation(&self, hip_rad: f64, knee_rad: f64, bar_shortfall_m: f64) -> f64 {
        let angle = |a: f64| ((PI - a).abs() - self.angle_tol_rad).max(0.0).to_degrees();
        let height = (bar_shortfall_m - self.height_tol_m).max(0.0) * 100.0;
        (angle(hip_rad).powi(2) + angle(knee_rad).powi(2) + height.powi(2)).sqrt()
    }
}

/// Which torques drive the joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drive {
    /// Holding torques until `hold_s`, then the torque generators (docs/model.md §7).
    Model,
    /// No joint torques at all (passive model).
    Passive,
}

/// Boundaries inside one step, for [`Rollout::step_probed`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepPhase {
    /// squatjump has computed the joint torques and hands them to rapier's bodies
    /// (`add_torque`: rapier records the bodies as modified, which allocates its list of
    /// modified bodies once per step, since the pipeline takes that list away every step).
    ApplyTorques,
    /// The torques are applied; rapier's pipeline step begins.
    PhysicsStart,
    /// rapier's pipeline step has returned; squatjump measures and records.
    PhysicsEnd,
    /// Toe-off: squatjump hands rapier the slot release and the flight's toe iterations
    /// (rapier records the modified joint and bodies).
    ReleaseStart,
    /// The release is done.
    ReleaseEnd,
}

/// Options of a rollout.
#[derive(Debug, Clone, Copy)]
pub struct RolloutOptions {
    /// When to stop.
    pub stop: StopAt,
    /// Which torques act.
    pub drive: Drive,
}

impl RolloutOptions {
    /// Through the flight to landing, driven by the model: what `squatjump run` and a
    /// search's best run simulate (the flight time needs the landing).
    pub const fn landing() -> Self {
        RolloutOptions {
            stop: StopAt::Landing,
            drive: Drive::Model,
        }
    }
}

impl Default for RolloutOptions {
    fn default() -> Self {
        RolloutOptions {
            stop: StopAt::Landing,
            drive: Drive::Model,
        }
    }
}
