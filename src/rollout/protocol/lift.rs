//! The lift of the one-repetition maximum (docs/model.md §13): hold → lift → standing. Its
//! events are standing (hip, knee and bar point within [`Standing`]'s tolerances, balanced
//! over the sole, and stopped there where [`Standing::stop`] asks it) and a
//! flight phase (the first vertical GRF below the toe-off threshold after the hold), which a
//! lift does not allow: either ends it.

use std::f64::consts::PI;

use super::StepEnd;
use crate::rollout::record::Outcome;
use crate::rollout::{standing_rise, Rollout};

/// What counts as standing at the end of a lift: hip and knee within `angle_tol_rad` of
/// pi (upright), the bar point (the barbell's centre, or the hip without a barbell) no
/// lower than its height in upright standing (hip = knee = pi, ankle 0, sole flat) minus
/// `height_tol_m`, and balance: the system's extrapolated centre of mass ([`xcom_x`]) over
/// the sole, heel to ball, so that the lifter is not falling off his feet as he stands.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Standing {
    /// Largest |pi - angle| of hip and knee that counts as upright, rad.
    pub angle_tol_rad: f64,
    /// Largest shortfall of the bar point below its standing height, m.
    pub height_tol_m: f64,
    /// Whether standing also asks that the lift stop there: the COM's ballistic rise at
    /// standing ([`ballistic_rise_m`]) within `height_tol_m`, so that it is not thrown up
    /// through standing into a hop. Off in the source's criterion (and by default), which
    /// ends a lift at standing whatever its speed.
    #[serde(default)]
    pub stop: bool,
}

impl Standing {
    /// How far a state is outside the standing tolerances: the root sum of squares of the
    /// hip and knee excess over `angle_tol_rad` (in deg), the bar-point shortfall beyond
    /// `height_tol_m` (in cm), the extrapolated centre of mass's distance outside the
    /// sole (`xcom_outside_m`, in cm) and, with [`Standing::stop`], the COM's ballistic rise
    /// beyond `height_tol_m` (`ballistic_rise_m`, in cm). Zero exactly when the state counts
    /// as standing.
    pub fn deviation(
        &self,
        hip_rad: f64,
        knee_rad: f64,
        bar_shortfall_m: f64,
        xcom_outside_m: f64,
        ballistic_rise_m: f64,
    ) -> f64 {
        let angle = |a: f64| ((PI - a).abs() - self.angle_tol_rad).max(0.0).to_degrees();
        let height = (bar_shortfall_m - self.height_tol_m).max(0.0) * 100.0;
        let balance = xcom_outside_m.max(0.0) * 100.0;
        let thrown = if self.stop {
            (ballistic_rise_m - self.height_tol_m).max(0.0) * 100.0
        } else {
            0.0
        };
        (angle(hip_rad).powi(2)
            + angle(knee_rad).powi(2)
            + height.powi(2)
            + balance.powi(2)
            + thrown.powi(2))
        .sqrt()
    }
}

/// The extrapolated centre of mass (Hof, Gazendam and Sinke 2005) along the ground, m: the
/// system COM's x plus its horizontal velocity over the inverted pendulum's eigenfrequency,
/// x + vx sqrt(h / g), with h the COM's height. Where it lies over the base of support, the
/// body can stop over its feet; past the heel or the ball it falls off them.
pub fn xcom_x(com: [f64; 2], com_v: [f64; 2], gravity_m_s2: f64) -> f64 {
    com[0] + com_v[0] * (com[1].max(0.0) / gravity_m_s2).sqrt()
}

/// The least height the system COM still rises, m: v²/2g of its upward velocity `com_vy`
/// (0 when it moves down), since the ground can push it but cannot pull it down faster than
/// gravity. A lift that reaches standing with more of it than it has left to extend goes on
/// into a hop (or onto its toes) unless its activations fall: standing, as the source's
/// criterion has it, does not ask that the lift stop there.
pub fn ballistic_rise_m(com_vy: f64, gravity_m_s2: f64) -> f64 {
    com_vy.max(0.0).powi(2) / (2.0 * gravity_m_s2)
}

/// Height of the bar point in upright standing, in the world, m: its height at the start
/// plus [`standing_rise`].
pub(super) fn standing_bar_y(r: &Rollout<'_>) -> f64 {
    r.state.start_bar_y + standing_rise(&r.model.scene)
}

/// The lift's detectors at the end of a step: the anatomical limits, a fall, a flight phase
/// and standing (tracking the row closest to it).
pub(super) fn detect(r: &mut Rollout<'_>, standing: Standing, at: StepEnd) -> Option<Outcome> {
    r.track_limits(at.pushing);
    if r.fell() {
        return Some(Outcome::Fell);
    }
    if !at.after_hold {
        return None;
    }
    if at.grf_y < r.model.scene.toe_off_threshold_n {
        // A plate unloading under a falling body is a collapse, not a flight.
        if r.collapsed_at(at.row) {
            return Some(Outcome::Fell);
        }
        // A lift allows no flight phase: the first dip ends it.
        r.events.toe_off = Some(at.row);
        return Some(Outcome::Jumped);
    }
    let shortfall = r.events.standing_bar_y - r.bar_point_y();
    // The sole as the start placed it: heel at x = 0, ball at the sole's length.
    let row = &r.record.samples[at.row];
    let g = r.model.scene.gravity_m_s2;
    let xcom = xcom_x(row.com, row.com_v, g);
    let outside = (-xcom).max(xcom - r.model.scene.subject.foot.sole_length_m);
    let rise = ballistic_rise_m(row.com_v[1], g);
    let k = &r.state.kin;
    let d = standing.deviation(k.angle[0], k.angle[1], shortfall, outside, rise);
    let closest = &mut r.events.closest_to_standing;
    if closest.is_none_or(|(_, best)| d < best) {
        *closest = Some((at.row, d));
    }
    (d == 0.0).then_some(Outcome::Stood)
}
