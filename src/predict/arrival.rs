//! How a lift arrives at standing, and what its own activations do after it (docs/model.md
//! §13): the COM's upward speed there, the least it still rises, and whether the lift, run on
//! past standing, leaves the ground. Standing with no flight phase before it (the source's
//! criterion) does not ask that the lift stop at standing; this says whether it does.

use serde::Serialize;

use crate::error::Result;
use crate::model::Model;
use crate::rollout::{ballistic_rise_m, simulate, Protocol, RolloutOptions, RolloutResult, StopAt};
use crate::scene::Scene;

/// The arrival of a lift at standing and its continuation with the same activations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Arrival {
    /// The system COM's vertical velocity at standing (up positive), m/s.
    pub com_vy_m_s: f64,
    /// The least height the COM still rises from standing, v²/2g ([`ballistic_rise_m`]), m.
    pub ballistic_rise_m: f64,
    /// With the lift's activations run on past standing (its scene as a squat jump to
    /// landing): the time from standing to the first vertical GRF below the toe-off
    /// threshold, s. `None`: the feet stay on the ground to the end time.
    pub flight_after_s: Option<f64>,
    /// That flight's duration to landing, s (`None` without a flight, or with no landing
    /// before the end time).
    pub flight_s: Option<f64>,
    /// The COM's highest point after standing, above its height at standing, m.
    pub com_rise_after_m: f64,
}

/// The arrival of `lift` (a lift rollout that stood) on `lift_scene`, the scene it was run
/// on: its last row's COM velocity, and the scene run again as a squat jump to landing (the
/// same dynamics and activations; the lift protocol stops at standing, this does not).
/// `None` when the lift did not end at a row (an empty record).
pub fn arrival(lift_scene: &Scene, lift: &RolloutResult) -> Result<Option<Arrival>> {
    let Some(stood) = lift.record.last() else {
        return Ok(None);
    };
    let on = simulate(
        &Model::try_build(lift_scene)?,
        RolloutOptions {
            protocol: Protocol::SquatJump(StopAt::Landing),
            ..RolloutOptions::default()
        },
    );
    let t = |i: Option<usize>| i.and_then(|i| on.record.get(i)).map(|s| s.t);
    let toe_off = t(on.toe_off);
    let com_rise_after_m = (on.record.iter())
        .filter(|s| s.t >= stood.t)
        .map(|s| s.com[1] - stood.com[1])
        .fold(0.0, f64::max);
    Ok(Some(Arrival {
        com_vy_m_s: stood.com_v[1],
        ballistic_rise_m: ballistic_rise_m(stood.com_v[1], lift.gravity_m_s2),
        flight_after_s: toe_off.map(|t| t - stood.t),
        flight_s: toe_off.zip(t(on.landing)).map(|(up, down)| down - up),
        com_rise_after_m,
    }))
}
