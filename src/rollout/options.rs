//! What a rollout is asked to do: which protocol it runs, which torques drive it, and the
//! boundaries inside one step that a probe can observe.

use super::protocol::{Protocol, StopAt};
#[cfg(doc)]
use super::Rollout;

/// Which torques drive the joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drive {
    /// Holding torques during the protocol's hold, then the torque generators (docs/model.md
    /// §7).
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RolloutOptions {
    /// What the subject does: its phases, events and when the rollout stops.
    pub protocol: Protocol,
    /// Which torques act.
    pub drive: Drive,
}

impl RolloutOptions {
    /// A squat jump driven by the model, stopped at `stop`.
    pub const fn jump(stop: StopAt) -> Self {
        RolloutOptions {
            protocol: Protocol::SquatJump(stop),
            drive: Drive::Model,
        }
    }

    /// Through the flight to landing, driven by the model: what `squatjump run` and a
    /// search's best run simulate (the flight time needs the landing).
    pub const fn landing() -> Self {
        RolloutOptions::jump(StopAt::Landing)
    }
}

impl Default for RolloutOptions {
    /// A squat jump driven by the model, to landing (as `squatjump run`).
    fn default() -> Self {
        RolloutOptions::landing()
    }
}
