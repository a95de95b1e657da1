//! The foot and the toe: the foot polygon (the heel's and the sole's contact), and the chain
//! of toe links along the sole line from the ball (docs/model.md §3.1, §3.2).

use crate::engine::rapier::prelude::*;
use crate::engine::{real, vec2, DVec2};
use crate::scene::{ContactModel, Scene};

use super::{dynamic, Frame, Sets, StartPose, FOOT_GROUP, GROUND_GROUP};

/// Collision groups of the foot's and the toe's colliders: they touch the ground only, and
/// nothing with the Hunt–Crossley contact (whose forces squatjump computes itself, so that
/// rapier neither detects nor solves those pairs).
fn foot_groups(scene: &Scene) -> InteractionGroups {
    let filter = match scene.contact_model() {
        ContactModel::HuntCrossley { .. } => Group::NONE,
        _ => GROUND_GROUP,
    };
    InteractionGroups::new(FOOT_GROUP, filter, InteractionTestMode::And)
}

/// The foot body and its polygon collider; an outline without a convex hull is the field
/// and what is wrong with it.
pub(super) fn build_foot(
    sets: &mut Sets,
    scene: &Scene,
    pose: &StartPose,
    frame: &Frame,
) -> Result<RigidBodyHandle, (String, String)> {
    let f = &scene.subject.foot;
    let foot = sets.bodies.insert(dynamic(
        DVec2::ZERO,
        pose.phi_foot,
        DVec2::new(f.com[0], f.com[1]),
        f.mass_kg,
        f.inertia_kg_m2,
        frame,
    ));
    let outline: Vec<Vector> = f.outline.iter().map(|p| vec2(p[0], p[1])).collect();
    let foot_shape = ColliderBuilder::convex_hull(&outline)
        .ok_or_else(|| {
            (
                "subject.foot.outline".to_string(),
                "has no convex hull (points too close together)".to_string(),
            )
        })?
        .density(0.0)
        .friction(real(scene.friction))
        .collision_groups(foot_groups(scene))
        .build();
    (sets.colliders).insert_with_parent(foot_shape, foot, &mut sets.bodies);
    Ok(foot)
}

/// The toe links along the sole line from the ball, ball to tip, each with its box collider
/// and the push-off's extra solver iterations.
pub(super) fn build_toe(sets: &mut Sets, scene: &Scene, frame: &Frame) -> Vec<RigidBodyHandle> {
    let (f, t) = (&scene.subject.foot, &scene.subject.toe);
    let l = t.link_length_m;
    let mut toe = Vec::with_capacity(t.links);
    for i in 0..t.links {
        let x0 = f.sole_length_m + i as f64 * l;
        let mut rb = dynamic(
            DVec2::new(x0, 0.0),
            0.0,
            DVec2::new(0.5 * l, 0.0),
            t.link_mass_kg,
            t.link_inertia_kg_m2,
            frame,
        );
        rb.set_additional_solver_iterations(scene.integration.toe_extra_iterations.push_off);
        let h = sets.bodies.insert(rb);
        sets.colliders.insert_with_parent(
            ColliderBuilder::cuboid(real(0.5 * l), real(0.5 * t.link_thickness_m))
                .translation(vec2(0.5 * l, 0.5 * t.link_thickness_m))
                .density(0.0)
                .friction(real(scene.friction))
                .collision_groups(foot_groups(scene))
                .build(),
            h,
            &mut sets.bodies,
        );
        toe.push(h);
    }
    toe
}
