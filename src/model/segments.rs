//! The segments above the foot: shanks, thighs and the upper body (with the barbell folded
//! into it), placed at the start posture; they have no colliders.

use crate::engine::rapier::prelude::*;
use crate::engine::{vec2, DVec2};
use crate::scene::Scene;

use super::{dynamic, Sets, StartPose};

/// The segments' bodies, and where the barbell sits on the upper body.
pub(super) struct Segments {
    pub shanks: RigidBodyHandle,
    pub thighs: RigidBodyHandle,
    pub upper_body: RigidBodyHandle,
    /// The barbell's centre in the upper body's frame (`None` without a barbell).
    pub barbell_local: Option<Vector>,
}

/// The upper body's centre of mass from the hip, mass and inertia, with the barbell's folded
/// in (parallel axis theorem), and the barbell's centre in its frame.
fn upper_body_with_barbell(scene: &Scene) -> (f64, f64, f64, Option<Vector>) {
    let u = &scene.subject.upper_body;
    match scene.barbell {
        None => (u.com_from_lower_joint_m, u.mass_kg, u.inertia_kg_m2, None),
        Some(b) => {
            let (m1, x1) = (u.mass_kg, u.com_from_lower_joint_m);
            let (m2, x2) = (b.mass_kg, b.distance_from_hip_m);
            let m = m1 + m2;
            let x = (m1 * x1 + m2 * x2) / m;
            let i =
                u.inertia_kg_m2 + m1 * (x1 - x).powi(2) + b.inertia_kg_m2 + m2 * (x2 - x).powi(2);
            (x, m, i, Some(vec2(x2, 0.0)))
        }
    }
}

/// Builds shanks, thighs and the upper body, in that order.
pub(super) fn build(sets: &mut Sets, scene: &Scene, pose: &StartPose, down: DVec2) -> Segments {
    let s = &scene.subject;
    let seg = |g: &crate::scene::Segment| DVec2::new(g.com_from_lower_joint_m, 0.0);
    let bodies = &mut sets.bodies;
    let shanks = bodies.insert(dynamic(
        pose.ankle,
        pose.phi_shanks,
        seg(&s.shanks),
        s.shanks.mass_kg,
        s.shanks.inertia_kg_m2,
        down,
    ));
    let thighs = bodies.insert(dynamic(
        pose.knee,
        pose.phi_thighs,
        seg(&s.thighs),
        s.thighs.mass_kg,
        s.thighs.inertia_kg_m2,
        down,
    ));
    let (ub_com, ub_mass, ub_inertia, barbell_local) = upper_body_with_barbell(scene);
    let upper_body = bodies.insert(dynamic(
        pose.hip,
        pose.phi_upper,
        DVec2::new(ub_com, 0.0),
        ub_mass,
        ub_inertia,
        down,
    ));
    Segments {
        shanks,
        thighs,
        upper_body,
        barbell_local,
    }
}
