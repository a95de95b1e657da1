//! Builds the rapier2d world of a scene: four segments, a five-link spring toe, the toe slot,
//! the ground, and the constants a rollout needs (masses, frames, generators).
//!
//! Body frames (all rotations are the angle of the body's local +x axis from world +x):
//! - foot: origin at the heel on the sole, +x along the sole towards the toes;
//! - shanks: origin at the ankle, +x towards the knee;
//! - thighs: origin at the knee, +x towards the hip;
//! - upper body: origin at the hip, +x towards the head (the barbell is part of this body);
//! - toe link i: origin at its proximal joint, +x towards the tip.
//!
//! With phi_f, phi_s, phi_t, phi_u the foot, shank, thigh and upper-body angles, the joint
//! angles of docs/model.md §1 are hip = pi + phi_u - phi_t, knee = pi + phi_s - phi_t and
//! ankle = phi_s - phi_f - pi/2.
//!
//! A [`Model`] never changes during a rollout: a rollout clones its [`World`] and steps the
//! clone.

use std::f64::consts::{FRAC_PI_2, PI};

use crate::engine::rapier::prelude::*;
use crate::engine::{from_d, real, vec2, DVec2};

use crate::actuators::TorqueGenerators;
use crate::error::{Error, Result};
use crate::scene::{ContactModel, JointKind, Joints, Scene};

/// Everything rapier steps: the sets and the pipeline's persistent structures.
#[derive(Clone)]
pub struct World {
    /// Rigid bodies.
    pub bodies: RigidBodySet,
    /// Colliders.
    pub colliders: ColliderSet,
    /// Impulse joints.
    pub impulse_joints: ImpulseJointSet,
    /// Multibody joints (unused, required by the pipeline).
    pub multibody_joints: MultibodyJointSet,
    /// Soft bodies (unused, required by the pipeline).
    pub soft_bodies: SoftBodySet,
    /// Island manager.
    pub islands: IslandManager,
    /// Broad phase.
    pub broad_phase: BroadPhaseBvh,
    /// Narrow phase (holds the contact pairs, and so the contact impulses).
    pub narrow_phase: NarrowPhase,
    /// Continuous collision detection (off for every body).
    pub ccd: CCDSolver,
}

impl World {
    /// An empty world (no bodies, colliders or joints).
    pub fn empty() -> World {
        World {
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::default(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            ccd: CCDSolver::new(),
        }
    }

    /// One rapier pipeline step of everything in the world, with the model's gravity and
    /// integration parameters.
    pub fn step(&mut self, pipeline: &mut PhysicsPipeline, model: &Model) {
        pipeline.step(
            model.gravity,
            &model.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
    }

    /// One world holding `copies` copies of a model's world at t = 0, on one shared ground,
    /// and where each copy is. The model's parts collide only with the ground, so the copies
    /// never touch one another and each is an island of its own. `None` when the model
    /// cannot be copied so: multibody joints, or a compliant plate (a body of each copy that
    /// every copy's feet would touch).
    pub fn with_copies(model: &Model, copies: usize) -> Option<(World, Vec<Placement>)> {
        let src = &model.world;
        let h = &model.placement.handles;
        if h.plate.is_some() || src.multibody_joints.iter().next().is_some() {
            return None;
        }
        let mut w = World::empty();
        // The fixed bodies (the ground) and their colliders, inserted with the first copy and
        // shared by all.
        let mut shared_bodies = std::collections::HashMap::new();
        let mut shared_colliders = std::collections::HashMap::new();
        let mut places = Vec::with_capacity(copies);
        for _ in 0..copies {
            let mut body = shared_bodies.clone();
            let mut collider = shared_colliders.clone();
            for (handle, rb) in src.bodies.iter() {
                if body.contains_key(&handle) {
                    continue;
                }
                let n = w.bodies.insert(rb.clone());
                body.insert(handle, n);
                for &c in rb.colliders() {
                    let nc =
                        w.colliders
                            .insert_with_parent(src.colliders[c].clone(), n, &mut w.bodies);
                    collider.insert(c, nc);
                    if rb.is_fixed() {
                        shared_colliders.insert(c, nc);
                    }
                }
                if rb.is_fixed() {
                    shared_bodies.insert(handle, n);
                }
            }
            let mut slot = None;
            for (jh, j) in src.impulse_joints.iter() {
                let n = w
                    .impulse_joints
                    .insert(body[&j.body1()], body[&j.body2()], j.data, true);
                if jh == h.toe_slot {
                    slot = Some(n);
                }
            }
            let b = |x: &RigidBodyHandle| body[x];
            let anchors = |a: &JointAnchors| JointAnchors {
                body1: body[&a.body1],
                body2: body[&a.body2],
                ..*a
            };
            let p = &model.placement;
            places.push(Placement {
                handles: Handles {
                    plate: None,
                    plate_collider: collider[&h.plate_collider],
                    segments: h.segments.iter().map(b).collect(),
                    foot: b(&h.foot),
                    shanks: b(&h.shanks),
                    thighs: b(&h.thighs),
                    upper_body: b(&h.upper_body),
                    toe: h.toe.iter().map(b).collect(),
                    toe_slot: slot.expect("the model has a toe slot"),
                },
                main_joint_anchors: Joints {
                    hip: anchors(&p.main_joint_anchors.hip),
                    knee: anchors(&p.main_joint_anchors.knee),
                    ankle: anchors(&p.main_joint_anchors.ankle),
                },
                toe_joint_anchors: p.toe_joint_anchors.iter().map(anchors).collect(),
                contact_colliders: p.contact_colliders.iter().map(|c| collider[c]).collect(),
            });
        }
        Some((w, places))
    }
}

/// Handles of the model's parts in its [`World`].
#[derive(Debug, Clone)]
pub struct Handles {
    /// The compliant force-plate body, with the `CompliantPlate` contact setting.
    pub plate: Option<RigidBodyHandle>,
    /// The collider the feet stand on: the ground's top, or the compliant plate. The force
    /// plate reads its contacts.
    pub plate_collider: ColliderHandle,
    /// The model's own bodies (foot, shanks, thighs, upper body, toe links), not the plate.
    pub segments: Vec<RigidBodyHandle>,
    /// Foot polygon.
    pub foot: RigidBodyHandle,
    /// Shanks.
    pub shanks: RigidBodyHandle,
    /// Thighs.
    pub thighs: RigidBodyHandle,
    /// Upper body (with the barbell).
    pub upper_body: RigidBodyHandle,
    /// Toe links, ball to tip.
    pub toe: Vec<RigidBodyHandle>,
    /// The vertical slot holding the toe tip until toe-off.
    pub toe_slot: ImpulseJointHandle,
}

/// A joint's anchor on each of its two bodies, in the bodies' frames.
#[derive(Debug, Clone, Copy)]
pub struct JointAnchors {
    /// First body.
    pub body1: RigidBodyHandle,
    /// Anchor in the first body's frame.
    pub anchor1: Vector,
    /// Second body.
    pub body2: RigidBodyHandle,
    /// Anchor in the second body's frame.
    pub anchor2: Vector,
}

/// A built model: the world at the start posture and what a rollout needs to drive and
/// measure it. Immutable during rollouts.
#[derive(Clone)]
pub struct Model {
    /// The scene it was built from.
    pub scene: Scene,
    /// The world at t = 0.
    pub world: World,
    /// Where the model's parts are in its world.
    pub placement: Placement,
    /// rapier's integration parameters (time step, substeps, contact softness).
    pub params: IntegrationParameters,
    /// Gravity vector, m/s^2.
    pub gravity: Vector,
    /// The torque generators.
    pub generators: TorqueGenerators,
    /// Total mass (body + barbell), kg.
    pub total_mass_kg: f64,
    /// Barbell centre in the upper-body frame, if there is a barbell.
    pub barbell_local: Option<Vector>,
    /// Number of steps of a full rollout (to `integration.end_s`).
    pub max_steps: usize,
}

/// Where one copy of the model lives in a world: the handles of its parts, its joints'
/// anchors, and the colliders whose contacts with the plate the force plate reads. A model's
/// own world holds one copy ([`Model::placement`]); a batch's world holds several
/// ([`World::with_copies`]).
#[derive(Debug, Clone)]
pub struct Placement {
    /// Handles of the parts.
    pub handles: Handles,
    /// Anchors of hip, knee, ankle (for constraint-error checks).
    pub main_joint_anchors: Joints<JointAnchors>,
    /// Anchors of the toe joints, ball first.
    pub toe_joint_anchors: Vec<JointAnchors>,
    /// The foot polygon's and the toe links' colliders, foot first then ball to tip: the
    /// force plate sums their contacts in this order, whatever else the world holds.
    pub contact_colliders: Vec<ColliderHandle>,
}

/// Collision group of the foot and toe colliders.
const FOOT_GROUP: Group = Group::GROUP_1;
/// Collision group of the ground.
const GROUND_GROUP: Group = Group::GROUP_2;

/// World positions and segment angles of the start posture.
#[derive(Debug, Clone, Copy)]
pub struct StartPose {
    /// Foot angle (0: sole flat).
    pub phi_foot: f64,
    /// Shank angle.
    pub phi_shanks: f64,
    /// Thigh angle.
    pub phi_thighs: f64,
    /// Upper-body angle.
    pub phi_upper: f64,
    /// Ankle joint centre.
    pub ankle: DVec2,
    /// Knee joint centre.
    pub knee: DVec2,
    /// Hip joint centre.
    pub hip: DVec2,
}

/// Places the segments for a start posture with the heel at the origin and the sole flat.
pub fn start_pose(scene: &Scene) -> StartPose {
    let s = &scene.subject;
    let p = &scene.start_posture;
    let phi_foot = 0.0;
    let phi_shanks = p.ankle + FRAC_PI_2 + phi_foot;
    let phi_thighs = PI + phi_shanks - p.knee;
    let phi_upper = p.hip - PI + phi_thighs;
    let dir = |a: f64| DVec2::new(a.cos(), a.sin());
    let ankle = DVec2::new(s.foot.ankle[0], s.foot.ankle[1]);
    let knee = ankle + dir(phi_shanks) * s.shanks.length_m;
    let hip = knee + dir(phi_thighs) * s.thighs.length_m;
    StartPose {
        phi_foot,
        phi_shanks,
        phi_thighs,
        phi_upper,
        ankle,
        knee,
        hip,
    }
}

/// Most uncorrected penetration of the `Rigid` and `CompliantPlate` contact settings, m: a
/// larger scene `integration.allowed_penetration_m` is lowered to it (docs/model.md §3.5).
pub const RIGID_ALLOWED_PENETRATION_M: f64 = 1e-4;

/// rapier's integration parameters for a scene: with the `Rigid` and `CompliantPlate`
/// contact settings the allowed penetration is at most [`RIGID_ALLOWED_PENETRATION_M`].
pub fn integration_parameters(scene: &Scene) -> IntegrationParameters {
    let mut p = IntegrationParameters {
        dt: real(scene.integration.dt_s),
        num_solver_iterations: scene.integration.solver_iterations,
        normalized_allowed_linear_error: real(scene.integration.allowed_penetration_m),
        // Contact recycling reuses a manifold while the colliders move less than a few
        // centimetres; a foot rolling about the ball of its polygon then bounces on stale
        // contact points (a GRF chattering between 100 and 1300 N, step to step). Off.
        contact_recycling: false,
        ..IntegrationParameters::default()
    };
    let substep = scene.integration.dt_s / scene.integration.solver_iterations as f64;
    match scene.contact_model() {
        ContactModel::RapierDefault => {}
        // The compliant plate carries the compliance in its spring; its contact is rigid.
        ContactModel::Rigid | ContactModel::CompliantPlate { .. } => {
            // As stiff as the substep allows stably: a quarter of the substep rate, strongly
            // damped, and at most 0.1 mm of uncorrected penetration.
            let f = (0.25 / substep).min(1000.0);
            let c = SpringCoefficients::new(real(f), 5.0);
            p.contact_softness = c;
            p.static_contact_softness = c;
            p.normalized_allowed_linear_error = p
                .normalized_allowed_linear_error
                .min(real(RIGID_ALLOWED_PENETRATION_M));
        }
        ContactModel::Soft {
            natural_frequency_hz,
            damping_ratio,
        } => {
            let c = SpringCoefficients::new(real(natural_frequency_hz), real(damping_ratio));
            p.contact_softness = c;
            p.static_contact_softness = c;
        }
    }
    p
}

impl Model {
    /// Builds the world of a scene at its start posture. The scene is validated first
    /// ([`crate::scene::validate_scene`]; a loaded scene always passes it).
    ///
    /// # Panics
    /// On a scene that fails validation (one changed in code after loading, into an
    /// impossible value), with the field and what is wrong; [`Model::try_build`] returns the
    /// error instead.
    pub fn build(scene: &Scene) -> Model {
        Model::try_build(scene).unwrap_or_else(|e| panic!("Model::build: {e}"))
    }

    /// Validates a scene ([`crate::scene::validate_scene`]) and builds its world at the start
    /// posture; an invalid scene is an [`Error::Invalid`] naming the field.
    pub fn try_build(scene: &Scene) -> Result<Model> {
        let invalid = |(field, message): (String, String)| Error::Invalid {
            path: std::path::PathBuf::from(format!("scene `{}`", scene.name)),
            field,
            message,
        };
        crate::scene::validate_scene(scene).map_err(invalid)?;
        let s = &scene.subject;
        let pose = start_pose(scene);
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut joints = ImpulseJointSet::new();
        let foot_groups =
            InteractionGroups::new(FOOT_GROUP, GROUND_GROUP, InteractionTestMode::And);
        let ground_groups =
            InteractionGroups::new(GROUND_GROUP, FOOT_GROUP, InteractionTestMode::And);

        // Ground and force plate. The plate's top is y = 0 when unloaded; a compliant plate
        // starts in its static equilibrium under the model, `sink` below, and so does the
        // model, so that the start is at rest.
        let ground = bodies.insert(RigidBodyBuilder::fixed().build());
        let plate_shape = |half_height: f64| {
            ColliderBuilder::cuboid(2.0, real(half_height))
                .translation(vec2(0.0, -half_height))
                .friction(real(scene.friction))
                .collision_groups(ground_groups)
        };
        let weight = scene.total_mass_kg() * scene.gravity_m_s2;
        let (plate, plate_collider, sink) = match scene.contact_model() {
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
                let collider = colliders.insert_with_parent(
                    plate_shape(0.05).density(0.0).build(),
                    plate,
                    &mut bodies,
                );
                // Vertical spring-damper; the target pre-loads the plate's own weight.
                let spring = PrismaticJointBuilder::new(vec2(0.0, 1.0))
                    .motor_model(MotorModel::ForceBased)
                    .motor_position(real(m * scene.gravity_m_s2 / k), real(k), real(c))
                    .contacts_enabled(false);
                joints.insert(ground, plate, spring, true);
                (Some(plate), collider, sink)
            }
            _ => {
                let collider =
                    colliders.insert_with_parent(plate_shape(0.5).build(), ground, &mut bodies);
                (None, collider, 0.0)
            }
        };
        let down = DVec2::new(0.0, -sink);

        let dynamic = |translation: DVec2, angle: f64, com: DVec2, mass: f64, inertia: f64| {
            RigidBodyBuilder::dynamic()
                .translation(from_d(translation + down))
                .rotation(real(angle))
                .additional_mass_properties(MassProperties::new(
                    from_d(com),
                    real(mass),
                    real(inertia),
                ))
                .can_sleep(false)
                .build()
        };

        // Foot polygon.
        let f = &s.foot;
        let foot = bodies.insert(dynamic(
            DVec2::ZERO,
            pose.phi_foot,
            DVec2::new(f.com[0], f.com[1]),
            f.mass_kg,
            f.inertia_kg_m2,
        ));
        let outline: Vec<Vector> = f.outline.iter().map(|p| vec2(p[0], p[1])).collect();
        let foot_shape = ColliderBuilder::convex_hull(&outline)
            .ok_or_else(|| {
                invalid((
                    "subject.foot.outline".into(),
                    "has no convex hull (points too close together)".into(),
                ))
            })?
            .density(0.0)
            .friction(real(scene.friction))
            .collision_groups(foot_groups)
            .build();
        colliders.insert_with_parent(foot_shape, foot, &mut bodies);

        // Shanks, thighs, upper body (with barbell): no colliders.
        let seg = |g: &crate::scene::Segment| DVec2::new(g.com_from_lower_joint_m, 0.0);
        let shanks = bodies.insert(dynamic(
            pose.ankle,
            pose.phi_shanks,
            seg(&s.shanks),
            s.shanks.mass_kg,
            s.shanks.inertia_kg_m2,
        ));
        let thighs = bodies.insert(dynamic(
            pose.knee,
            pose.phi_thighs,
            seg(&s.thighs),
            s.thighs.mass_kg,
            s.thighs.inertia_kg_m2,
        ));
        let (ub_com, ub_mass, ub_inertia, barbell_local) = match scene.barbell {
            None => (
                s.upper_body.com_from_lower_joint_m,
                s.upper_body.mass_kg,
                s.upper_body.inertia_kg_m2,
                None,
            ),
            Some(b) => {
                let (m1, x1) = (s.upper_body.mass_kg, s.upper_body.com_from_lower_joint_m);
                let (m2, x2) = (b.mass_kg, b.distance_from_hip_m);
                let m = m1 + m2;
                let x = (m1 * x1 + m2 * x2) / m;
                let i = s.upper_body.inertia_kg_m2
                    + m1 * (x1 - x).powi(2)
                    + b.inertia_kg_m2
                    + m2 * (x2 - x).powi(2);
                (x, m, i, Some(vec2(x2, 0.0)))
            }
        };
        let upper_body = bodies.insert(dynamic(
            pose.hip,
            pose.phi_upper,
            DVec2::new(ub_com, 0.0),
            ub_mass,
            ub_inertia,
        ));

        // Toe links along the sole line from the ball.
        let t = &s.toe;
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
            );
            rb.set_additional_solver_iterations(scene.integration.toe_extra_iterations.push_off);
            let h = bodies.insert(rb);
            colliders.insert_with_parent(
                ColliderBuilder::cuboid(real(0.5 * l), real(0.5 * t.link_thickness_m))
                    .translation(vec2(0.5 * l, 0.5 * t.link_thickness_m))
                    .density(0.0)
                    .friction(real(scene.friction))
                    .collision_groups(foot_groups)
                    .build(),
                h,
                &mut bodies,
            );
            toe.push(h);
        }

        let revolute = |a1: Vector, a2: Vector| {
            RevoluteJointBuilder::new()
                .local_anchor1(a1)
                .local_anchor2(a2)
                .contacts_enabled(false)
        };
        let anchors = |body1, anchor1, body2, anchor2| JointAnchors {
            body1,
            anchor1,
            body2,
            anchor2,
        };
        let ankle_a = anchors(foot, vec2(f.ankle[0], f.ankle[1]), shanks, Vector::ZERO);
        let knee_a = anchors(shanks, vec2(s.shanks.length_m, 0.0), thighs, Vector::ZERO);
        let hip_a = anchors(
            thighs,
            vec2(s.thighs.length_m, 0.0),
            upper_body,
            Vector::ZERO,
        );
        let mut multibody_joints = MultibodyJointSet::new();
        let kind = scene.integration.joints;
        // The joints are not addressed after the build (the rollout reads the bodies), so
        // their handles are not kept.
        let mut insert = |a: &JointAnchors, builder: GenericJoint| match kind {
            JointKind::Impulse => {
                joints.insert(a.body1, a.body2, builder, true);
            }
            JointKind::Multibody => {
                multibody_joints
                    .insert(a.body1, a.body2, builder, true)
                    .expect("the segments and toe links form a tree");
            }
        };
        // The joint frame of body 1 is turned by the start angle between the two bodies, so
        // that a joint coordinate of zero is the start posture (multibody joints place their
        // links from the coordinates; impulse joints are indifferent).
        let posed = |a: &JointAnchors, relative: f64| {
            let mut j: GenericJoint = revolute(a.anchor1, a.anchor2).build().into();
            j.local_frame1.rotation = Rotation::new(real(relative));
            j
        };
        insert(&ankle_a, posed(&ankle_a, pose.phi_shanks - pose.phi_foot));
        insert(&knee_a, posed(&knee_a, pose.phi_thighs - pose.phi_shanks));
        insert(&hip_a, posed(&hip_a, pose.phi_upper - pose.phi_thighs));

        let mut toe_joint_anchors = Vec::with_capacity(t.links);
        for i in 0..t.links {
            let a = if i == 0 {
                anchors(foot, vec2(f.sole_length_m, 0.0), toe[0], Vector::ZERO)
            } else {
                anchors(toe[i - 1], vec2(l, 0.0), toe[i], Vector::ZERO)
            };
            let builder = revolute(a.anchor1, a.anchor2)
                .motor_model(MotorModel::ForceBased)
                .motor_position(
                    0.0,
                    real(t.stiffness_nm_per_rad),
                    real(t.damping_nms_per_rad),
                );
            insert(&a, builder.build().into());
            toe_joint_anchors.push(a);
        }
        // The toe tip slides vertically in a slot fixed to the ground, free to rotate.
        let tip = vec2(f.sole_length_m + t.links as f64 * l, -sink);
        // Contacts must stay enabled: a joint with contacts disabled also disables contact
        // between its two bodies, here the last toe link and the ground.
        let slot = PinSlotJointBuilder::new(vec2(0.0, 1.0))
            .local_anchor1(tip)
            .local_anchor2(vec2(l, 0.0))
            .contacts_enabled(true);
        let toe_slot = joints.insert(ground, toe[t.links - 1], slot, true);

        // rapier folds the additional mass properties in at the first step; do it now so that
        // masses and centres of mass are right before it (holding torques, COM).
        let handles: Vec<RigidBodyHandle> = bodies.iter().map(|(h, _)| h).collect();
        for h in handles {
            bodies[h].recompute_mass_properties_from_colliders(&colliders);
        }
        let contact_colliders = std::iter::once(foot)
            .chain(toe.iter().copied())
            .flat_map(|b| bodies[b].colliders().to_vec())
            .collect();
        let world = World {
            bodies,
            colliders,
            impulse_joints: joints,
            multibody_joints,
            soft_bodies: SoftBodySet::default(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            ccd: CCDSolver::new(),
        };
        let params = integration_parameters(scene);
        let generators = TorqueGenerators::new(
            scene.torque_model,
            &s.generators,
            &scene.activation,
            scene.hold_s,
        )
        .with_tendons(scene.tendons.as_ref());
        let max_steps = (scene.integration.end_s / scene.integration.dt_s).ceil() as usize;
        Ok(Model {
            scene: scene.clone(),
            world,
            placement: Placement {
                handles: Handles {
                    plate,
                    plate_collider,
                    segments: [foot, shanks, thighs, upper_body]
                        .into_iter()
                        .chain(toe.iter().copied())
                        .collect(),
                    foot,
                    shanks,
                    thighs,
                    upper_body,
                    toe,
                    toe_slot,
                },
                main_joint_anchors: Joints {
                    hip: hip_a,
                    knee: knee_a,
                    ankle: ankle_a,
                },
                toe_joint_anchors,
                contact_colliders,
            },
            params,
            gravity: vec2(0.0, -scene.gravity_m_s2),
            generators,
            total_mass_kg: scene.total_mass_kg(),
            barbell_local,
            max_steps,
        })
    }
}
