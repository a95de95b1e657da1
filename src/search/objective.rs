//! The objective of a search: the score of one point (docs/model.md §10, §11, §13).

use std::path::PathBuf;

use crate::analysis::RunSummary;
use crate::analysis::{summarize_measured, Measured};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::rollout::{simulate, Outcome, Protocol, RolloutOptions, RolloutResult, StopAt};
use crate::scene::Scene;

use super::{apply, lift, Goal, ScoreTerm, Variable};

/// Score of a run that did not jump (or diverged, or fell): finite, and worse than any jump.
pub const FAILURE_SCORE: f64 = 1.0e4;

/// Evaluates one point: the rollout to toe-off and its score (lower is better). Matching:
/// the score of [`match_score`]. Optimising: minus the jump height in cm, 10 cm worse for an
/// anatomical-limit violation.
pub fn score(scene: &Scene, vars: &[Variable], goal: &Goal, x: &[f64]) -> f64 {
    if let Goal::Lift(standing) = goal {
        let sc = apply(scene, vars, x);
        // The posture mode's constraint: a start that can be held, its COM over the foot.
        if vars.iter().any(|v| v.part.is_posture()) {
            if let Some(p) = lift::posture_penalty(&sc) {
                return p;
            }
        }
        return lift::score(&sc, *standing);
    }
    let sc = apply(scene, vars, x);
    // A point the scene's validation refuses (a foot contact too soft to rest on) fails.
    let Ok(model) = Model::try_build(&sc) else {
        return FAILURE_SCORE;
    };
    score_result(scene, goal, &simulate(&model, to_toe_off(scene)))
}

/// The options of a search's rollouts (all goals but the lift): to toe-off, generator
/// torques; with the scene's `measurement`, on into the flight as far as its filter needs
/// (`StopAt::Measured`).
pub(super) fn to_toe_off(scene: &Scene) -> RolloutOptions {
    let stop = if scene.measurement.is_some() {
        StopAt::Measured
    } else {
        StopAt::ToeOff
    };
    RolloutOptions {
        protocol: Protocol::SquatJump(stop),
        ..RolloutOptions::default()
    }
}

/// The score of a rollout to toe-off ([`score`] without the rollout); not for
/// [`Goal::Lift`], whose rollout is another ([`lift::score`]).
pub(super) fn score_result(scene: &Scene, goal: &Goal, result: &RolloutResult) -> f64 {
    if result.outcome != Outcome::Jumped {
        return FAILURE_SCORE;
    }
    let s = summarize_measured(result, scene.measurement.as_ref());
    let value = match goal {
        Goal::Optimize => {
            let h = s.jump_height_m.unwrap_or(0.0);
            let penalty = if s.limit_violations.is_empty() {
                0.0
            } else {
                0.10
            };
            -(h - penalty) * 100.0
        }
        Goal::Lift(_) => unreachable!("the lift is scored by lift::score"),
        Goal::Match(terms) => match_score(scene, terms, &s),
    };
    if value.is_finite() {
        value
    } else {
        FAILURE_SCORE
    }
}

/// The simulated value, the measured value and the weight of one score term (docs/model.md
/// §10): angles in deg (weight 1), velocities in m/s (weight 50), the push-off terms weighted
/// 10 / scale so that one scale counts like 10 deg.
pub fn term_values(
    scene: &Scene,
    term: ScoreTerm,
    s: &RunSummary,
) -> (Option<f64>, Option<f64>, f64) {
    let t = &scene.targets;
    let m = &scene.match_scales;
    // Measured as the lab measured the athlete, where the scene says how (docs/model.md
    // §10.2): the toe-off angles and the peak GRF; the velocities at toe-off stay the
    // simulation's.
    let (a, peak_grf) = match s.measured_as {
        Measured::Off => (s.angles_toe_off_rad, s.peak_grf_n),
        Measured::On(m) => (m.map(|m| m.angles_toe_off_rad), m.map(|m| m.peak_grf_n)),
    };
    match term {
        ScoreTerm::HipAngle => (a.map(|a| a.hip.to_degrees()), t.hip_angle_deg, 1.0),
        ScoreTerm::KneeAngle => (a.map(|a| a.knee.to_degrees()), t.knee_angle_deg, 1.0),
        ScoreTerm::AnkleAngle => (a.map(|a| a.ankle.to_degrees()), t.ankle_angle_deg, 1.0),
        ScoreTerm::HipVy => (s.hip_vy_toe_off_m_s, t.hip_vy_m_s, 50.0),
        ScoreTerm::ComVy => (s.com_vy_toe_off_m_s, t.com_vy_m_s, 50.0),
        ScoreTerm::BarbellVy => (s.barbell_vy_toe_off_m_s, t.barbell_vy_m_s, 50.0),
        ScoreTerm::PeakGrf => (peak_grf, t.peak_grf_n, 10.0 / m.peak_grf_n),
        ScoreTerm::PeakGrfTime => (
            s.time_of_peak_grf_before_toe_off_s,
            t.peak_grf_before_toe_off_s,
            10.0 / m.peak_grf_time_s,
        ),
        ScoreTerm::PropulsiveTime => (
            s.propulsive_time_s,
            t.propulsive_s,
            10.0 / m.propulsive_time_s,
        ),
    }
}

/// The matching score of a run (docs/model.md §10): the RMS of the weighted differences over
/// the terms that have both a simulated and a measured value, in deg-equivalents.
/// [`FAILURE_SCORE`] when no term has both.
pub fn match_score(scene: &Scene, terms: &[ScoreTerm], s: &RunSummary) -> f64 {
    let mut sum = 0.0;
    let mut n = 0usize;
    for &term in terms {
        if let (Some(sim), Some(target), weight) = term_values(scene, term, s) {
            sum += (weight * (sim - target)).powi(2);
            n += 1;
        }
    }
    if n == 0 {
        return FAILURE_SCORE;
    }
    (sum / n as f64).sqrt()
}

/// Checks that the scene has a target for every score term.
pub fn check_targets(scene: &Scene, terms: &[ScoreTerm]) -> Result<()> {
    let t = &scene.targets;
    for term in terms {
        let have = match term {
            ScoreTerm::HipAngle => t.hip_angle_deg.is_some(),
            ScoreTerm::KneeAngle => t.knee_angle_deg.is_some(),
            ScoreTerm::AnkleAngle => t.ankle_angle_deg.is_some(),
            ScoreTerm::HipVy => t.hip_vy_m_s.is_some(),
            ScoreTerm::ComVy => t.com_vy_m_s.is_some(),
            ScoreTerm::BarbellVy => t.barbell_vy_m_s.is_some() && scene.barbell.is_some(),
            ScoreTerm::PeakGrf => t.peak_grf_n.is_some(),
            ScoreTerm::PeakGrfTime => t.peak_grf_before_toe_off_s.is_some(),
            ScoreTerm::PropulsiveTime => t.propulsive_s.is_some(),
        };
        if !have {
            return Err(Error::Invalid {
                path: PathBuf::from(&scene.name),
                field: "match_score".into(),
                message: format!(
                    "`{}` is scored but the scene has no measured value for it",
                    term.name()
                ),
            });
        }
    }
    if terms.is_empty() {
        return Err(Error::Invalid {
            path: PathBuf::from(&scene.name),
            field: "match_score".into(),
            message: "no quantity to score".into(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{JointValues, MeasuredAs};
    use crate::scene::load_scene;

    /// With the scene's `measurement`, the angle and peak GRF terms compare the measured
    /// values; the velocity terms stay the simulation's; without it, all are raw.
    #[test]
    fn the_terms_compare_the_measured_values_where_the_scene_says_how() {
        let scene = load_scene(std::path::Path::new("scenes/sj_bw.ron"), &[]).unwrap();
        let jump = crate::rollout::simulate(&Model::build(&scene), to_toe_off(&scene));
        let raw = RunSummary {
            angles_toe_off_rad: Some(JointValues::from([3.0, 3.0, 0.5])),
            peak_grf_n: Some(1500.0),
            com_vy_toe_off_m_s: Some(2.0),
            ..crate::analysis::summarize(&jump)
        };
        let lab = RunSummary {
            measured_as: Measured::On(Some(MeasuredAs {
                angles_toe_off_rad: JointValues::from([2.9, 2.8, 0.6]),
                peak_omega_rad_s: JointValues::from([10.0, 11.0, 12.0]),
                peak_grf_n: 1400.0,
            })),
            ..raw.clone()
        };
        let value = |s: &RunSummary, term| term_values(&scene, term, s).0.unwrap();
        assert_eq!(value(&raw, ScoreTerm::KneeAngle), 3.0f64.to_degrees());
        assert_eq!(value(&lab, ScoreTerm::KneeAngle), 2.8f64.to_degrees());
        assert_eq!(value(&raw, ScoreTerm::PeakGrf), 1500.0);
        assert_eq!(value(&lab, ScoreTerm::PeakGrf), 1400.0);
        assert_eq!(value(&lab, ScoreTerm::ComVy), 2.0);
        // Measured, but nothing to measure (no toe-off): no value, so the term fails.
        let none = RunSummary {
            measured_as: Measured::On(None),
            ..raw.clone()
        };
        assert!(term_values(&scene, ScoreTerm::HipAngle, &none).0.is_none());
    }
}
