//! Inverse statics of a posture (docs/model.md §7): the holding torques, the gravitational
//! moments about each joint of everything above it, from the scene's masses and a posture
//! placed as the start posture is (sole flat, heel at the origin).

use super::{direction, pose_at, Barbell, Joints, Scene};
use crate::engine::DVec2;

/// Holding torques (N m, positive = extension, plantar flexion at the ankle) at the joint
/// angles `angles` (rad) with the barbell `bar`: hip = Σ m g (x − x_hip) over the upper body
/// and the barbell, knee = −Σ m g (x − x_knee) over those and the thighs, ankle =
/// Σ m g (x − x_ankle) over those and the shanks, x each part's centre of mass; both legs.
pub fn holding_torques(scene: &Scene, angles: &Joints<f64>, bar: Option<&Barbell>) -> Joints<f64> {
    holding_torques_turned(scene, angles, bar, 0.0)
}

/// [`holding_torques`] with the posture turned about the heel by `tilt_rad` (positive lifts
/// the toes), as it rests on the Hunt–Crossley contact.
pub fn holding_torques_turned(
    scene: &Scene,
    angles: &Joints<f64>,
    bar: Option<&Barbell>,
    tilt_rad: f64,
) -> Joints<f64> {
    let s = &scene.subject;
    let mut p = pose_at(s, angles);
    let (sin, cos) = tilt_rad.sin_cos();
    let turn = |v: DVec2| DVec2::new(cos * v.x - sin * v.y, sin * v.x + cos * v.y);
    (p.ankle, p.knee, p.hip) = (turn(p.ankle), turn(p.knee), turn(p.hip));
    p.phi_shanks += tilt_rad;
    p.phi_thighs += tilt_rad;
    p.phi_upper += tilt_rad;
    let g = scene.gravity_m_s2;
    let at = |from: DVec2, phi: f64, r: f64| (from + direction(phi) * r).x;
    let parts = [
        (
            s.upper_body.mass_kg,
            at(p.hip, p.phi_upper, s.upper_body.com_from_lower_joint_m),
        ),
        bar.map_or((0.0, p.hip.x), |b| {
            (b.mass_kg, at(p.hip, p.phi_upper, b.distance_from_hip_m))
        }),
        (
            s.thighs.mass_kg,
            at(p.knee, p.phi_thighs, s.thighs.com_from_lower_joint_m),
        ),
        (
            s.shanks.mass_kg,
            at(p.ankle, p.phi_shanks, s.shanks.com_from_lower_joint_m),
        ),
    ];
    let moment =
        |n: usize, x: f64| -> f64 { parts[..n].iter().map(|(m, c)| m * g * (c - x)).sum() };
    Joints {
        hip: moment(2, p.hip.x),
        knee: -moment(3, p.knee.x),
        ankle: moment(4, p.ankle.x),
    }
}

/// The holding torques of the scene's own start posture with its own barbell, N m, as the
/// model places it: on the Hunt–Crossley contact turned about the heel to its static rest
/// (`rest::start_rest`), sole flat otherwise.
pub fn start_holding_torques(scene: &Scene) -> Joints<f64> {
    let tilt = if scene.contact_model().is_hunt_crossley() {
        super::rest::start_rest(scene).map_or(0.0, |r| r.tilt_rad)
    } else {
        0.0
    };
    holding_torques_turned(scene, &scene.start_posture, scene.barbell.as_ref(), tilt)
}
