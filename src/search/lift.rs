//! The lift objective of the one-repetition maximum (docs/model.md §13): how far a rollout of
//! activation timings stays from standing, with no flight phase allowed.

use std::f64::consts::PI;

use crate::model::Model;
use crate::rollout::{simulate, Outcome, Protocol, RolloutOptions, RolloutResult, Standing};
use crate::scene::Scene;

use super::FAILURE_SCORE;

/// Added to the score of a lift that leaves the ground (a vertical GRF below the toe-off
/// threshold after the hold), so that any flight scores worse than any grounded attempt.
pub const FLIGHT_PENALTY: f64 = 100.0;

/// Added to the score of a lift that breaks an anatomical limit (docs/model.md §8.7).
pub const LIMIT_PENALTY: f64 = 50.0;

/// The rollout of a lift: from the start posture until standing, a flight phase or the end
/// time. An error for a scene whose model cannot be built: with a `Hold` start, a load whose
/// start posture the generators cannot hold.
pub fn simulate_lift(scene: &Scene, standing: Standing) -> crate::error::Result<RolloutResult> {
    Ok(simulate(
        &Model::try_build(scene)?,
        RolloutOptions {
            protocol: Protocol::Lift(standing),
            ..RolloutOptions::default()
        },
    ))
}

/// The anatomical limits (docs/model.md §8.7) a lift breaks. Hip and knee count as over
/// 180 deg only beyond the standing tolerance (a lift stops once both are within it, so a
/// joint that locks out first may pass 180 deg by up to the tolerance); the ankle limits
/// are those of the rollout.
pub fn limits_broken(result: &RolloutResult, standing: Standing) -> Vec<String> {
    let over = |i: usize| {
        result
            .record
            .iter()
            .filter(|s| s.t > result.hold_s + 1e-12)
            .any(|s| s.angle[i] > PI + standing.angle_tol_rad)
    };
    let mut v: Vec<String> = result
        .limit_violations
        .iter()
        .filter(|l| l.starts_with("ankle"))
        .cloned()
        .collect();
    let tol = standing.angle_tol_rad.to_degrees();
    for (i, joint) in [(0, "hip"), (1, "knee")] {
        if over(i) {
            v.insert(0, format!("{joint} > 180 + {tol:.1} deg"));
        }
    }
    v
}

/// Whether a lift rollout counts as lifted: it stood, never left the ground and broke no
/// anatomical limit ([`limits_broken`]).
pub fn lifted(result: &RolloutResult, standing: Standing) -> bool {
    result.outcome == Outcome::Stood && limits_broken(result, standing).is_empty()
}

/// Score of a lift rollout (lower is better; 0 exactly when [`lifted`]): the smallest
/// [`Standing::deviation`] reached (deg for hip and knee beyond the tolerance, cm for the
/// bar point's shortfall and for the extrapolated COM outside the sole), plus [`FLIGHT_PENALTY`] for a flight phase and [`LIMIT_PENALTY`]
/// for a broken limit ([`limits_broken`]); [`FAILURE_SCORE`] for a fall or a diverged run.
pub fn score_result(result: &RolloutResult, standing: Standing) -> f64 {
    let closest = result.closest_to_standing.map(|(_, d)| d);
    let base = match result.outcome {
        Outcome::Stood => 0.0,
        Outcome::NoTakeoff => closest.unwrap_or(FAILURE_SCORE),
        Outcome::Jumped => FLIGHT_PENALTY + closest.unwrap_or(FAILURE_SCORE - FLIGHT_PENALTY),
        Outcome::Fell | Outcome::Diverged => return FAILURE_SCORE,
    };
    let limits = if limits_broken(result, standing).is_empty() {
        0.0
    } else {
        LIMIT_PENALTY
    };
    let s = base + limits;
    if s.is_finite() {
        s.min(FAILURE_SCORE)
    } else {
        FAILURE_SCORE
    }
}

/// Added to the score of a posture-mode start whose centre of mass lies outside the sole:
/// more than any lift's score, so that every posture that can be held scores better.
pub const POSTURE_PENALTY: f64 = 1000.0;

/// The posture mode's constraint (docs/model.md §13): `None` when the start posture's system
/// COM (body and barbell) lies horizontally between heel and ball, else [`POSTURE_PENALTY`]
/// plus 10⁴ per metre outside (at most [`FAILURE_SCORE`]), so that the search is led back.
pub fn posture_penalty(scene: &Scene) -> Option<f64> {
    let x = crate::scene::rest::start_com(scene).x;
    let outside = (-x).max(x - scene.subject.foot.sole_length_m);
    (outside > 0.0).then(|| (POSTURE_PENALTY + 1e4 * outside).min(FAILURE_SCORE))
}

/// Score of the lift of a scene (its activation timings as they are): [`score_result`] of
/// [`simulate_lift`], [`FAILURE_SCORE`] for a scene that cannot be built.
pub fn score(scene: &Scene, standing: Standing) -> f64 {
    simulate_lift(scene, standing).map_or(FAILURE_SCORE, |r| score_result(&r, standing))
}
