//! The squat jump (docs/model.md §8): hold → push-off → flight → landing. Its events are
//! toe-off (confirmed over a window, then the toe slot released) and landing; it stops at
//! toe-off, at landing or at the end time ([`StopAt`]).

#[cfg(doc)]
use super::Protocol;
use super::{Phase, StepEnd};
use crate::rollout::record::{Landing, Outcome, Sample, RECORD_FLIGHT_S, RECORD_PUSH_OFF_S};
use crate::rollout::{Rollout, StepPhase};
use crate::scene::Scene;

/// When a squat jump ([`Protocol::SquatJump`]) stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopAt {
    /// At toe-off (all a jump-height or toe-off-kinematics score needs).
    ToeOff,
    /// At landing after the flight, or the end time.
    Landing,
    /// At the scene's end time, whatever happens.
    End,
    /// [`MEASURED_FLIGHT_S`] after toe-off (or at landing, if sooner): the flight a filter
    /// that measures the push-off as the lab did needs past toe-off (docs/model.md §10.2).
    Measured,
}

/// Flight recorded after toe-off with [`StopAt::Measured`], s: enough for the lab's 6 Hz
/// zero-lag low-pass to see the joints slow down after toe-off. On matched SJbw timings, 0.1 s
/// gives the toe-off angles within 0.3 deg and the peak joint speeds within 1.2 % of what 0.3 s
/// gives (`examples/diag_measured.rs`); the flight's toe iterations make it cost, so no more.
pub const MEASURED_FLIGHT_S: f64 = 0.1;

/// Simulated time a squat jump stopped at `stop` is expected to need, s: the hold plus
/// [`RECORD_PUSH_OFF_S`] to toe-off, plus [`RECORD_FLIGHT_S`] more to landing, the end time
/// with [`StopAt::End`].
pub(super) fn record_span_s(stop: StopAt, hold_s: f64, scene: &Scene) -> f64 {
    match stop {
        StopAt::ToeOff => hold_s + RECORD_PUSH_OFF_S,
        StopAt::Landing => hold_s + RECORD_PUSH_OFF_S + RECORD_FLIGHT_S,
        StopAt::End => scene.integration.end_s,
        StopAt::Measured => hold_s + RECORD_PUSH_OFF_S + MEASURED_FLIGHT_S,
    }
}

/// The phase after the hold: push-off until toe-off is confirmed, flight until landing.
pub(super) fn phase(r: &Rollout<'_>) -> Phase {
    match (r.events.toe_off, r.events.landing) {
        (None, _) => Phase::PushOff,
        (Some(_), None) => Phase::Flight,
        (Some(_), Some(_)) => Phase::Landed,
    }
}

/// The squat jump's detectors at the end of a step: the push-off's (anatomical limits, fall,
/// toe-off) before toe-off, landing after it.
pub(super) fn detect(
    r: &mut Rollout<'_>,
    stop: StopAt,
    at: StepEnd,
    probe: &mut impl FnMut(StepPhase),
) -> Option<Outcome> {
    let Some(to) = r.events.toe_off else {
        r.track_limits(at.pushing);
        if r.fell() {
            return Some(Outcome::Fell);
        }
        if at.after_hold {
            toe_off_candidate(r, at);
        }
        return confirm_toe_off(r, stop, probe);
    };
    landing(r, to, stop, at)
}

/// Toe-off candidates: the first row after the hold whose GRF is below the threshold starts
/// one; a row at or above it resets it (a toe grazing the plate around the threshold does not
/// end the push-off). The model stays in its push-off state (toe slot attached, push-off toe
/// iterations, no flight limit torques) until the candidate is confirmed, so a reset
/// candidate leaves no trace on the push-off.
fn toe_off_candidate(r: &mut Rollout<'_>, at: StepEnd) {
    let e = &mut r.events;
    if at.grf_y < r.model.scene.toe_off_threshold_n {
        if e.toe_off_candidate.is_none() {
            e.toe_off_candidate = Some(at.row);
            e.candidate_grf_y = at.grf_y;
            e.candidate_before_grf_y = e.previous_grf_y;
            e.pending_limit_flags = 0;
        }
    } else if e.toe_off_candidate.take().is_some() {
        r.state.limit_flags |= e.pending_limit_flags;
        e.pending_limit_flags = 0;
    }
    e.previous_grf_y = at.grf_y;
}

/// Toe-off: a candidate below the threshold for the confirmation window is confirmed, and the
/// toe slot released.
fn confirm_toe_off(
    r: &mut Rollout<'_>,
    stop: StopAt,
    probe: &mut impl FnMut(StepPhase),
) -> Option<Outcome> {
    let c = r.events.toe_off_candidate?;
    if r.state.t - r.record.samples[c].t < r.model.scene.toe_off_confirm_s - 1e-12 {
        return None;
    }
    if r.collapsed_at(c) {
        return Some(Outcome::Fell);
    }
    r.events.toe_off = Some(c);
    r.events.take_off = take_off(r, c);
    if r.state.slot_attached {
        probe(StepPhase::ReleaseStart);
        r.release_toe_slot();
        probe(StepPhase::ReleaseEnd);
    }
    (stop == StopAt::ToeOff).then_some(Outcome::Jumped)
}

/// With the Hunt–Crossley contact, the take-off state inside the step where the contact
/// force crossed the threshold: between the state before the candidate row and the
/// candidate's, linearly in the contact force of those two states (the forces the events saw
/// at the two rows, not the force the step applied between them).
fn take_off(r: &Rollout<'_>, c: usize) -> Option<Sample> {
    r.place.contact_sites.as_ref()?;
    let rec = &r.record.samples;
    let (before, after) = (r.events.candidate_before_grf_y, r.events.candidate_grf_y);
    let threshold = r.model.scene.toe_off_threshold_n;
    if c == 0 || before < threshold || before <= after {
        return Some(rec[c]);
    }
    let alpha = ((before - threshold) / (before - after)).clamp(0.0, 1.0);
    Some(Sample::lerp(&rec[c - 1], &rec[c], alpha))
}

/// Landing: after 20 ms of flight, the COM falling and the GRF back over the threshold (on
/// the feet), or any other part of the body pressing on the floor or the plate first (a fall).
fn landing(r: &mut Rollout<'_>, to: usize, stop: StopAt, at: StepEnd) -> Option<Outcome> {
    let flying = r.state.t - r.record.samples[to].t;
    if stop == StopAt::Measured
        && (r.events.landing.is_some() || flying >= MEASURED_FLIGHT_S - 1e-12)
    {
        return Some(Outcome::Jumped);
    }
    if r.events.landing.is_some() {
        return None;
    }
    let falling = r.state.kin.com_v[1] < 0.0;
    let body = r.body_on_ground();
    let feet = flying > 0.02 && falling && at.grf_y > r.model.scene.toe_off_threshold_n;
    if body || feet {
        r.events.landing = Some(at.row);
        r.events.landed_on = Some(if body { Landing::Fell } else { Landing::Feet });
        if stop == StopAt::Landing {
            return Some(Outcome::Jumped);
        }
    }
    None
}
