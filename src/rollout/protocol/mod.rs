//! Protocols: what the subject does in a rollout. Each protocol owns its phases after the
//! hold, the events that separate them and when the rollout stops; the rollout only steps,
//! measures and records, and asks the protocol at the end of every step (docs/model.md,
//! "Protocols: how to add one").
//!
//! - [`Protocol::SquatJump`] (`squat_jump.rs`): hold → push-off → flight → landing.
//! - [`Protocol::Lift`] (`lift.rs`): hold → lift → standing.
//!
//! Every protocol starts with the hold of docs/model.md §7 (holding torques, inverse statics
//! of the start posture) for [`Protocol::hold_s`]: that is what a
//! [`HoldSnapshot`](super::HoldSnapshot) simulates once.

mod lift;
mod squat_jump;

pub use lift::{ballistic_rise_m, xcom_x, Standing};
pub use squat_jump::{StopAt, MEASURED_FLIGHT_S};

use crate::scene::Scene;

use super::record::Outcome;
use super::{Detectors, Rollout, StepPhase};

/// What the subject does in a rollout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Protocol {
    /// A squat jump (docs/model.md §8): hold → push-off → flight → landing, stopped at toe-off,
    /// at landing or at the end time.
    SquatJump(StopAt),
    /// A lift (docs/model.md §13): hold → lift, stopped at standing ([`Outcome::Stood`]), at
    /// the first vertical GRF below the toe-off threshold after the hold (a flight phase:
    /// [`Outcome::Jumped`], with `toe_off` at that row), or at the end time
    /// ([`Outcome::NoTakeoff`]).
    Lift(Standing),
}

/// The phase a rollout is in at the start of a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// The hold (docs/model.md §7): holding torques keep the start posture.
    Hold,
    /// A squat jump's push-off: the generators drive, the feet are on the plate.
    PushOff,
    /// A squat jump's flight: after toe-off, before landing.
    Flight,
    /// A squat jump after landing (only a rollout to the end time gets here).
    Landed,
    /// A lift: the generators drive toward standing.
    Lift,
}

/// What a protocol's event detectors see at the end of a step.
#[derive(Debug, Clone, Copy)]
pub(super) struct StepEnd {
    /// The row of the record this step wrote.
    pub row: usize,
    /// Vertical ground reaction force over the step, N.
    pub grf_y: f64,
    /// The step ends at or after the end of the hold.
    pub pushing: bool,
    /// The whole step lies after the hold (it started at or after its end).
    pub after_hold: bool,
}

impl Protocol {
    /// Length of the hold this protocol starts with, s (the scene's `hold_s`).
    pub fn hold_s(&self, scene: &Scene) -> f64 {
        match self {
            Protocol::SquatJump(_) | Protocol::Lift(_) => scene.hold_s,
        }
    }

    /// Simulated time a rollout of this protocol is expected to need, s (what its record
    /// preallocates: [`record_capacity`](super::record_capacity)).
    pub(super) fn record_span_s(&self, scene: &Scene) -> f64 {
        match self {
            Protocol::SquatJump(stop) => {
                squat_jump::record_span_s(*stop, self.hold_s(scene), scene)
            }
            Protocol::Lift(_) => scene.integration.end_s,
        }
    }

    /// The detectors' state at the start of a rollout whose start was measured in `r`.
    pub(super) fn start(&self, r: &Rollout<'_>) -> Detectors {
        let mut d = Detectors::default();
        if let Protocol::Lift(_) = self {
            d.standing_bar_y = lift::standing_bar_y(r);
        }
        d
    }

    /// The phase of a rollout at its current time.
    pub(super) fn phase(&self, r: &Rollout<'_>) -> Phase {
        if r.in_hold(r.state.t) {
            return Phase::Hold;
        }
        match self {
            Protocol::SquatJump(_) => squat_jump::phase(r),
            Protocol::Lift(_) => Phase::Lift,
        }
    }

    /// Runs this protocol's event detectors at the end of a step: the outcome if the step
    /// ends the rollout (the end time aside, which the rollout checks itself).
    pub(super) fn detect(
        &self,
        r: &mut Rollout<'_>,
        at: StepEnd,
        probe: &mut impl FnMut(StepPhase),
    ) -> Option<Outcome> {
        match *self {
            Protocol::SquatJump(stop) => squat_jump::detect(r, stop, at, probe),
            Protocol::Lift(standing) => lift::detect(r, standing, at),
        }
    }
}
