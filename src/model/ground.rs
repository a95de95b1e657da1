//! The ground and the force plate: a fixed ground with a rigid plate, or a compliant plate (a
//! body on a vertical spring-damper) that starts in its static equilibrium under the model.

use crate::engine::rapier::prelude::*;
use crate::engine::{real, vec2};
use crate::scene::{ContactModel, Scene};

use super::{Sets, FOOT_GROUP, GROUND_GROUP};

/// What the ground's build hands to the rest of the model.
pub(super) struct Plate {
    /// The fixed ground body.
    pub ground: RigidBodyHandle,
    /// The plate's body, when the plate is compliant.
    pub plate: Option<RigidBodyHandle>,
    /// The plate's collider (the force plate's surface).
    pub collider: ColliderHandle,
    /// How far the compliant plate (and the model on it) starts below y = 0, m.
    pub sink: f64,
}

/// Builds the ground and force plate. The plate's top is y = 0 when unloaded; a compliant
/// plate starts in its static equilibrium under the model, `sink` below, and so does the
/// model, so that the start is at rest.
pub(super) fn build(sets: &mut Sets, scene: &Scene) -> Plate {
    let ground_groups = InteractionGroups::new(GROUND_GROUP, FOOT_GROUP, InteractionTestMode::And);
    let (bodies, colliders) = (&mut sets.bodies, &mut sets.colliders);
    let ground = bodies.insert(RigidBodyBuilder::fixed().build());
    let plate_shape = |half_height: f64| {
        ColliderBuilder::cuboid(2.0, real(half_height))
            .translation(vec2(0.0, -half_height))
            .friction(real(scene.friction))
            .collision_groups(ground_groups)
    };
    let weight = scene.total_mass_kg() * scene.gravity_m_s2;
    match scene.contact_model() {
        ContactModel::CompliantPlate {
            stiffness_n_per_m: k,
            damping_ns_per_m: c,
            plate_mass_kg: m,
        } => {
            let sink = weight / k;
            let plate = bodies.insert(
                RigidBodyBuilder::dynamic()
                    .translation(vec2(0.0, -sink))
                    .additional_mass_properties(MassProperties::new(
                        Vector::ZERO,
                        real(m),
                        real(m * 0.1),
                    ))
                    .can_sleep(false)
                    .build(),
            );
            let collider =
                colliders.insert_with_parent(plate_shape(0.05).density(0.0).build(), plate, bodies);
            // Vertical spring-damper; the target pre-loads the plate's own weight.
            let spring = PrismaticJointBuilder::new(vec2(0.0, 1.0))
                .motor_model(MotorModel::ForceBased)
                .motor_position(real(m * scene.gravity_m_s2 / k), real(k), real(c))
                .contacts_enabled(false);
            sets.joints.insert(ground, plate, spring, true);
            Plate {
                ground,
                plate: Some(plate),
                collider,
                sink,
            }
        }
        _ => {
            let collider = colliders.insert_with_parent(plate_shape(0.5).build(), ground, bodies);
            Plate {
                ground,
                plate: None,
                collider,
                sink: 0.0,
            }
        }
    }
}
