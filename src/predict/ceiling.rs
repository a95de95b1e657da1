//! The static ceiling of a lift (docs/model.md §13): the heaviest extra barbell load whose
//! holding torques at a posture the torque generators give at full activation and ω = 0, the
//! joint that limits it, and the lowest such ceiling along the straight path in joint space
//! from the start posture to standing. A reference beside the 1RM, not a bound on its search.
//!
//! **Needed torques** are the inverse statics of the hold (docs/model.md §7): the
//! gravitational moments about each joint of everything above it, the barbell included (its
//! mass from [`Barbell::for_load`] at the scene's `distance_from_hip_m` along the upper-body
//! axis, §4), both legs lumped. The posture is placed as the model places its start posture
//! ([`crate::scene::pose_at`]): sole flat, heel at the origin, so the ankle stays put and only the three
//! joint angles change. **Available torques** are the generators' (Model A or B, the scene's)
//! at full activation and ω = 0, both legs and the strength factor applied: Model B's
//! differential activation at ω = 0 is included (§6.3). A tendon is not modelled here: its
//! contractile component is taken at the joint angle.
//!
//! **Sign.** The generators are extensors (plantar flexors at the ankle): they give torques
//! ≥ 0. A joint holds a load when its needed torque is at most its available torque. A needed
//! torque below 0 (gravity turning the joint towards extension, e.g. a trunk leaning behind
//! the hip) is not a limit: it is the lift's own direction, and such a joint holds any load.
//!
//! **Bisection.** Each joint's ceiling is bisected on the load between 0 and
//! [`MAX_CEILING_KG`]: the heaviest load from 0 up that the joint holds (0 when it cannot
//! hold the body alone, `None` when it holds the heaviest load tried). The bar point does not
//! move with the load (the barbell's mass model changes only its inertia, which statics does
//! not see), so a needed torque is affine in the load; a unit test checks it across the bar's
//! and the plates' ranges, which makes each joint's test monotone once it holds at 0. The
//! posture's ceiling is the lowest joint ceiling, and that joint limits it.

use serde::Serialize;

use crate::scene::{statics, Barbell, Joint, Joints, Scene, DEFAULT_BARBELL_DISTANCE_M};

/// Heaviest load the bisection tries, kg: a posture whose joints all hold it (near standing,
/// every segment nearly above the ankle) has no ceiling (`None`).
pub const MAX_CEILING_KG: f64 = 10_000.0;

/// The bisection stops when the bracket is this narrow, kg.
pub const CEILING_RESOLUTION_KG: f64 = 1e-4;

/// Intervals of the path from the start posture to standing: the path's postures are this
/// many plus one, both ends included.
pub const PATH_INTERVALS: usize = 100;

/// Standing, as the lift's protocol takes it: hip = knee = π, ankle 0 (sole flat), rad.
pub const STANDING_ANGLES_RAD: Joints<f64> = Joints {
    hip: std::f64::consts::PI,
    knee: std::f64::consts::PI,
    ankle: 0.0,
};

/// The static ceiling of one posture.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticCeiling {
    /// The posture's joint angles, rad.
    pub angles_rad: Joints<f64>,
    /// The heaviest extra load held, kg (`None`: every joint holds [`MAX_CEILING_KG`]).
    pub ceiling_kg: Option<f64>,
    /// The joint whose needed torque first reaches its available torque as the load grows
    /// (`None` without a ceiling).
    pub limiting_joint: Option<&'static str>,
    /// Each joint's own ceiling, kg (`None`: it holds [`MAX_CEILING_KG`]).
    pub joint_ceilings_kg: Joints<Option<f64>>,
    /// Holding torques at the ceiling load (at [`MAX_CEILING_KG`] without a ceiling), N m;
    /// positive = extension (plantar flexion at the ankle).
    pub needed_torque_nm: Joints<f64>,
    /// The generators' torques at full activation and ω = 0, N m.
    pub available_torque_nm: Joints<f64>,
}

/// The static ceiling of a lift: at the start posture, and the lowest along the straight path
/// in joint space from it to standing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiftCeiling {
    /// At the start posture.
    pub start: StaticCeiling,
    /// The lowest ceiling of the path's postures (the first of equal ones), with its posture.
    pub path_minimum: StaticCeiling,
    /// Where on the path the minimum is: 0 at the start posture, 1 at standing.
    pub path_minimum_fraction: f64,
    /// Postures sampled on the path, both ends included.
    pub path_postures: usize,
}

/// The barbell's distance from the hip: the scene's, or the default 0.60 m without one (as
/// [`super::with_load`] places it), m.
fn bar_distance_m(scene: &Scene) -> f64 {
    scene
        .barbell
        .map_or(DEFAULT_BARBELL_DISTANCE_M, |b| b.distance_from_hip_m)
}

/// Holding torques (N m) at the joint angles `angles` (rad) with an extra load of `load_kg`
/// in place of the scene's barbell, at the scene's bar distance (docs/model.md §7):
/// [`statics::holding_torques`] with [`Barbell::for_load`]'s barbell.
pub fn holding_torques(scene: &Scene, angles: &Joints<f64>, load_kg: f64) -> Joints<f64> {
    let bar = Barbell::for_load(load_kg, bar_distance_m(scene));
    statics::holding_torques(scene, angles, bar.as_ref())
}

/// The generators' torques (N m) at the joint angles `angles` (rad), full activation and
/// ω = 0: both legs, the strength factor, and for Model B the differential activation at 0.
pub fn available_torques(scene: &Scene, angles: &Joints<f64>) -> Joints<f64> {
    crate::actuators::rest_torques(scene, angles)
}

/// One joint's ceiling, kg: the heaviest load from 0 up whose needed torque `needed(load)`
/// is at most `available` (0 when even no load is held, `None` when [`MAX_CEILING_KG`] is).
fn joint_ceiling(needed: impl Fn(f64) -> f64, available: f64) -> Option<f64> {
    let holds = |load: f64| needed(load) <= available;
    if !holds(0.0) {
        return Some(0.0);
    }
    if holds(MAX_CEILING_KG) {
        return None;
    }
    let (mut lo, mut hi) = (0.0, MAX_CEILING_KG);
    while hi - lo > CEILING_RESOLUTION_KG {
        let mid = 0.5 * (lo + hi);
        if holds(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}

/// The static ceiling of the scene's subject and generators at the joint angles `angles`
/// (rad).
pub fn static_ceiling(scene: &Scene, angles: &Joints<f64>) -> StaticCeiling {
    let available = available_torques(scene, angles);
    let joint_ceilings_kg = Joints::from_fn(|j| {
        joint_ceiling(
            |load| *holding_torques(scene, angles, load).get(j),
            *available.get(j),
        )
    });
    let limit = Joint::ALL
        .into_iter()
        .filter_map(|j| joint_ceilings_kg.get(j).map(|c| (j, c)))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    let ceiling_kg = limit.map(|(_, c)| c);
    StaticCeiling {
        angles_rad: *angles,
        ceiling_kg,
        limiting_joint: limit.map(|(j, _)| j.name()),
        joint_ceilings_kg,
        needed_torque_nm: holding_torques(scene, angles, ceiling_kg.unwrap_or(MAX_CEILING_KG)),
        available_torque_nm: available,
    }
}

/// The posture a fraction `s` of the way from `from` to `to` in joint space (rad).
fn between(from: &Joints<f64>, to: &Joints<f64>, s: f64) -> Joints<f64> {
    Joints::from_fn(|j| from.get(j) + s * (to.get(j) - from.get(j)))
}

/// The static ceiling of the scene's lift: at its start posture, and the lowest of
/// [`PATH_INTERVALS`] + 1 postures evenly spaced on the straight path in joint space from it
/// to standing ([`STANDING_ANGLES_RAD`]), each placed with the sole flat.
pub fn lift_ceiling(scene: &Scene) -> LiftCeiling {
    let start = static_ceiling(scene, &scene.start_posture);
    let mut best = (start.clone(), 0.0);
    for k in 1..=PATH_INTERVALS {
        let s = k as f64 / PATH_INTERVALS as f64;
        let c = static_ceiling(
            scene,
            &between(&scene.start_posture, &STANDING_ANGLES_RAD, s),
        );
        let lower = match (c.ceiling_kg, best.0.ceiling_kg) {
            (Some(a), Some(b)) => a < b,
            (Some(_), None) => true,
            (None, _) => false,
        };
        if lower {
            best = (c, s);
        }
    }
    LiftCeiling {
        start,
        path_minimum: best.0,
        path_minimum_fraction: best.1,
        path_postures: PATH_INTERVALS + 1,
    }
}

/// Grid step of [`best_half_squat_ceiling`], deg.
pub const HALF_SQUAT_GRID_DEG: f64 = 1.0;

/// Values from `lo` to `hi` (deg) every [`HALF_SQUAT_GRID_DEG`], both ends included, in rad.
fn grid_rad([lo, hi]: [f64; 2]) -> Vec<f64> {
    let n = ((hi - lo) / HALF_SQUAT_GRID_DEG).round().max(0.0) as usize;
    (0..=n)
        .map(|i| (lo + (hi - lo) * i as f64 / n.max(1) as f64).to_radians())
        .collect()
}

/// The best start of a half squat, statically: the highest static ceiling over the postures
/// of its knee, hip and ankle ranges (a [`HALF_SQUAT_GRID_DEG`] grid, each range's ends
/// included) whose system centre of mass, with that ceiling's load, lies horizontally over
/// the sole (the posture mode's constraint, [`crate::search::lift::posture_penalty`]).
/// `None` when no posture of the grid can be held; a posture without a ceiling (every joint
/// holds [`MAX_CEILING_KG`]) is the best.
pub fn best_half_squat_ceiling(
    scene: &Scene,
    h: &crate::search::HalfSquat,
) -> Option<StaticCeiling> {
    let knees = grid_rad([h.knee_deg - h.knee_tol_deg, h.knee_deg + h.knee_tol_deg]);
    let (hips, ankles) = (grid_rad(h.hip_deg), grid_rad(h.ankle_deg));
    // No ceiling (every joint holds the most tried) ranks above any ceiling.
    let kg = |c: &StaticCeiling| c.ceiling_kg.unwrap_or(f64::INFINITY);
    let mut best: Option<StaticCeiling> = None;
    let mut at = scene.clone();
    for &knee in &knees {
        for &hip in &hips {
            for &ankle in &ankles {
                let angles = Joints { hip, knee, ankle };
                let c = static_ceiling(scene, &angles);
                if best.as_ref().is_some_and(|b| kg(&c) <= kg(b)) {
                    continue;
                }
                at.start_posture = angles;
                at.barbell = Barbell::for_load(
                    c.ceiling_kg.unwrap_or(MAX_CEILING_KG),
                    bar_distance_m(scene),
                );
                if crate::search::lift::posture_penalty(&at).is_none() {
                    best = Some(c);
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn sj_50kg() -> Scene {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/sj_50kg.ron");
        crate::load_scene(&path, &[]).unwrap()
    }

    fn close(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
    }

    #[test]
    fn a_vertical_trunk_needs_no_hip_torque_and_the_knee_and_ankle_hand_worked_ones() {
        // Shanks vertical (ankle 0), thighs horizontal backwards (knee pi/2), trunk vertical
        // (hip pi/2): the bar and the trunk are above the hip, so the hip needs nothing; the
        // knee carries the thighs' moment and the trunk's and the bar's at the thigh length
        // behind it; the ankle the same moments with the opposite sign.
        let sc = sj_50kg();
        let s = &sc.subject;
        let g = sc.gravity_m_s2;
        let angles = Joints {
            hip: FRAC_PI_2,
            knee: FRAC_PI_2,
            ankle: 0.0,
        };
        let load = 80.0;
        let t = holding_torques(&sc, &angles, load);
        close(t.hip, 0.0, 1e-9);
        let lt = s.thighs.length_m;
        let knee = g
            * (s.thighs.mass_kg * s.thighs.com_from_lower_joint_m
                + (s.upper_body.mass_kg + load) * lt);
        close(t.knee, knee, 1e-9);
        close(t.ankle, -knee, 1e-9);
        // Standing: every segment above the ankle, nothing needed, no ceiling.
        let up = holding_torques(&sc, &STANDING_ANGLES_RAD, 500.0);
        for v in up.as_array() {
            close(*v, 0.0, 1e-9);
        }
        assert_eq!(static_ceiling(&sc, &STANDING_ANGLES_RAD).ceiling_kg, None);
    }

    #[test]
    fn needed_torques_are_affine_in_the_load_across_the_bar_and_plate_ranges() {
        // The barbell's mass model changes with the load (bar alone, then plates of a growing
        // radius): the bar point must not, so each joint's test is monotone.
        let sc = sj_50kg();
        for angles in [
            sc.start_posture,
            between(&sc.start_posture, &STANDING_ANGLES_RAD, 0.5),
        ] {
            let t0 = holding_torques(&sc, &angles, 0.0);
            let t1 = holding_torques(&sc, &angles, 1.0);
            for load in [0.5, 10.0, 19.9, 20.0, 25.0, 50.0, 150.0, 900.0] {
                let t = holding_torques(&sc, &angles, load);
                for j in Joint::ALL {
                    let want = t0.get(j) + load * (t1.get(j) - t0.get(j));
                    close(*t.get(j), want, 1e-9 * (1.0 + want.abs()));
                }
            }
        }
    }

    #[test]
    fn available_torques_are_the_generators_at_full_activation_and_rest() {
        let sc = sj_50kg();
        let a = available_torques(&sc, &sc.start_posture);
        let p = &sc.subject.generators.model_b.knee;
        let gens = &sc.subject.generators;
        let adiff = p.a_min + (1.0 - p.a_min) / (1.0 + (p.omega_1 / p.m).exp());
        let tangle = 1.0 - p.k2 * (sc.start_posture.knee - p.theta_opt).powi(2);
        close(
            a.knee,
            gens.legs * gens.strength.knee * adiff * tangle * p.t0,
            1e-9,
        );
    }

    #[test]
    fn a_joint_that_gravity_extends_is_no_limit() {
        // The trunk leaning back behind the hip (hip past pi): the hip's needed torque is
        // below 0 and falls with the load, so the hip holds any load; the knee still limits.
        let sc = sj_50kg();
        let angles = Joints {
            hip: PI + 0.6,
            knee: 2.2,
            ankle: -0.2,
        };
        let c = static_ceiling(&sc, &angles);
        assert!(c.needed_torque_nm.hip < 0.0, "{c:?}");
        assert_eq!(c.joint_ceilings_kg.hip, None);
        assert!(
            c.ceiling_kg.is_some() && c.limiting_joint != Some("hip"),
            "{c:?}"
        );
    }

    #[test]
    fn a_joint_that_cannot_hold_the_body_gives_a_ceiling_of_0() {
        let mut sc = sj_50kg();
        sc.subject.generators.strength.knee = 0.01;
        let c = static_ceiling(&sc, &sc.start_posture);
        assert_eq!(c.ceiling_kg, Some(0.0));
        assert_eq!(c.limiting_joint, Some("knee"));
    }

    #[test]
    fn the_limit_is_where_needed_meets_available_and_the_path_minimum_is_no_higher() {
        for model in [crate::scene::TorqueModel::A, crate::scene::TorqueModel::B] {
            let mut sc = sj_50kg();
            sc.torque_model = model;
            let r = lift_ceiling(&sc);
            let c = &r.start;
            let kg = c.ceiling_kg.unwrap();
            let j = c.limiting_joint.unwrap();
            let (need, have) = match j {
                "hip" => (c.needed_torque_nm.hip, c.available_torque_nm.hip),
                "knee" => (c.needed_torque_nm.knee, c.available_torque_nm.knee),
                _ => (c.needed_torque_nm.ankle, c.available_torque_nm.ankle),
            };
            close(need, have, 0.01);
            assert!(kg > 0.0);
            assert!(r.path_minimum.ceiling_kg.unwrap() <= kg);
            assert_eq!(r.path_postures, PATH_INTERVALS + 1);
        }
    }

    #[test]
    fn the_best_half_squat_is_held_and_no_held_posture_of_a_coarser_grid_beats_it() {
        let sc = sj_50kg();
        let h = crate::search::HalfSquat::default();
        let best = best_half_squat_ceiling(&sc, &h).expect("some half squat can be held");
        let kg = best.ceiling_kg.expect("a ceiling");
        let held = |angles: Joints<f64>, load: f64| {
            let mut at = sc.clone();
            at.start_posture = angles;
            at.barbell = Barbell::for_load(load, sc.barbell.unwrap().distance_from_hip_m);
            let x = crate::scene::rest::start_com(&at).x;
            (0.0..=sc.subject.foot.sole_length_m).contains(&x)
        };
        assert!(
            held(best.angles_rad, kg),
            "the best posture's COM leaves the sole"
        );
        let knee = best.angles_rad.knee.to_degrees();
        assert!((85.0 - 1e-9..=95.0 + 1e-9).contains(&knee), "knee {knee}");
        // Every held posture of a 5 deg grid over the same ranges holds no more.
        let mut n = 0;
        for knee in [85.0f64, 90.0, 95.0] {
            for hip in (60..=150).step_by(5) {
                for ankle in (-40..=0).step_by(5) {
                    let angles = Joints {
                        hip: (hip as f64).to_radians(),
                        knee: knee.to_radians(),
                        ankle: (ankle as f64).to_radians(),
                    };
                    let c = static_ceiling(&sc, &angles).ceiling_kg.unwrap();
                    if held(angles, c) {
                        n += 1;
                        assert!(c <= kg + 1e-9, "{hip}/{knee}/{ankle}: {c} over {kg}");
                    }
                }
            }
        }
        assert!(n > 10, "only {n} postures of the coarse grid can be held");
        // The jump's own start (knee 86.5 deg) is a half squat that can be held: no higher.
        assert!(lift_ceiling(&sc).start.ceiling_kg.unwrap() <= kg);
    }
}
