//! The event detectors every protocol shares: divergence, the anatomical limits of the
//! push-off, a fall, and the end time. The protocols' own (toe-off, landing, standing) are in
//! `protocol/`.

use super::record::Outcome;
use super::step::MAX_SPEED_M_S;
use super::Rollout;

impl Rollout<'_> {
    /// Divergence: a non-finite state or GRF, or a body faster than [`MAX_SPEED_M_S`], ends
    /// the rollout ([`Outcome::Diverged`]) and names where. Returns true if it did.
    pub(super) fn diverged(&mut self, grf_y: f64) -> bool {
        let k = &self.state.kin;
        let diverged = !k.finite || !grf_y.is_finite() || k.max_speed > MAX_SPEED_M_S;
        if !diverged {
            return false;
        }
        self.events.divergence = Some(self.divergence_at(grf_y));
        self.events.outcome = Some(Outcome::Diverged);
        true
    }

    /// The anatomical limits broken by this row, once the hold is over (`pushing`). Rows
    /// inside a toe-off candidate's confirmation window are flagged aside: they belong to the
    /// push-off only if the candidate is reset.
    pub(super) fn track_limits(&mut self, pushing: bool) {
        if !pushing {
            return;
        }
        let flags = self.limits_broken();
        if self.events.toe_off_candidate.is_none() {
            self.state.limit_flags |= flags;
        } else {
            self.events.pending_limit_flags |= flags;
        }
    }

    /// A fall: the COM below half its start height, or the upper body past horizontal.
    pub(super) fn fell(&self) -> bool {
        let k = &self.state.kin;
        let upright = k.upper_sin > 0.0;
        k.com[1] < 0.5 * self.state.start_com_y || !upright || self.body_on_ground()
    }

    /// A plate unloading while the COM moves down is a collapse, not a take-off: the body
    /// falls off its own feet (docs/model.md §8.3).
    pub(super) fn collapsed_at(&self, row: usize) -> bool {
        self.record.samples[row].com_v[1] <= 0.0
    }

    /// The end time: the outcome once the model's last step is taken.
    pub(super) fn end_time(&self) -> Option<Outcome> {
        (self.state.steps >= self.model.max_steps).then_some(if self.events.toe_off.is_some() {
            Outcome::Jumped
        } else {
            Outcome::NoTakeoff
        })
    }
}
