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

pub mod contact;
mod foot;
mod ground;
mod joints;
mod segments;

use crate::engine::rapier::prelude::*;
use crate::engine::{from_d, real, vec2, DVec2};

use crate::actuators::TorqueGenerators;
use crate::error::{Error, Result};
pub use crate::scene::{start_pose, StartPose};
use crate::scene::{ContactModel, Joints, Scene};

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
                contact_sites: (p.contact_sites.as_ref())
                    .map(|s| s.remapped(|h| body[&h], collider[&h.plate_collider])),
                body_colliders: p.body_colliders.iter().map(|c| collider[c]).collect(),
                floor_collider: collider[&p.floor_collider],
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
    /// rapier pipeline steps per time step: the Hunt–Crossley contact's force updates (its
    /// forces evaluated before each), 1 otherwise. [`Model::params`] steps dt over this.
    pub pipeline_steps: usize,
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
    /// The Hunt–Crossley contact's sites, with that contact setting (docs/model.md §3.7).
    pub contact_sites: Option<contact::ContactSites>,
    /// The capsules of the shanks, thighs and upper body, and the barbell's disc: the parts
    /// that meet the ground only when the body falls (docs/model.md §3.6).
    pub body_colliders: Vec<ColliderHandle>,
    /// The floor around the plate, which the body colliders meet (never the feet).
    pub floor_collider: ColliderHandle,
}

/// Collision group of the foot and toe colliders.
const FOOT_GROUP: Group = Group::GROUP_1;
/// Collision group of the ground.
const GROUND_GROUP: Group = Group::GROUP_2;
/// Collision group of the shanks', thighs' and upper body's capsules and the barbell's disc.
const BODY_GROUP: Group = Group::GROUP_3;
/// Collision group of the floor around the plate.
const FLOOR_GROUP: Group = Group::GROUP_4;

/// Most uncorrected penetration of the `Rigid` and `CompliantPlate` contact settings, m: a
/// larger scene `integration.allowed_penetration_m` is lowered to it (docs/model.md §3.5).
pub const RIGID_ALLOWED_PENETRATION_M: f64 = 1e-4;

/// rapier's integration parameters for a scene: with the `Rigid` and `CompliantPlate`
/// contact settings the allowed penetration is at most [`RIGID_ALLOWED_PENETRATION_M`].
pub fn integration_parameters(scene: &Scene) -> IntegrationParameters {
    // The Hunt–Crossley contact runs its force updates as pipeline steps of their own, each
    // with the setting's substeps (docs/model.md §3.7).
    let (pipeline_dt, substeps) = match scene.contact_model() {
        ContactModel::HuntCrossley {
            force_updates,
            solver_iterations,
        } => (
            scene.integration.dt_s / force_updates as f64,
            solver_iterations,
        ),
        _ => (scene.integration.dt_s, scene.integration.solver_iterations),
    };
    let mut p = IntegrationParameters {
        dt: real(pipeline_dt),
        num_solver_iterations: substeps,
        normalized_allowed_linear_error: real(scene.integration.allowed_penetration_m),
        // Contact recycling reuses a manifold while the colliders move less than a few
        // centimetres; a foot rolling about the ball of its polygon then bounces on stale
        // contact points (a GRF chattering between 100 and 1300 N, step to step). Off.
        contact_recycling: false,
        ..IntegrationParameters::default()
    };
    let substep = pipeline_dt / substeps as f64;
    match scene.contact_model() {
        ContactModel::RapierDefault => {}
        // The compliant plate carries the compliance in its spring; its contact is rigid.
        // The Hunt–Crossley contact is not rapier's: its setting here is for the body's
        // colliders on the floor, rigid as with `Rigid`.
        ContactModel::Rigid
        | ContactModel::CompliantPlate { .. }
        | ContactModel::HuntCrossley { .. } => {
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
    ///
    /// The parts are built in a fixed order (the handles, and so rapier's solver order,
    /// follow it): the ground and plate, the foot, the segments above it, the toe links, then
    /// the joints.
    pub fn try_build(scene: &Scene) -> Result<Model> {
        crate::scene::validate_scene(scene).map_err(|e| invalid(scene, e))?;
        if !scene.contact_model().is_hunt_crossley() {
            return Model::build_at(scene, None);
        }
        // On the Hunt–Crossley contact the start posture rests pre-penetrated, sunk and
        // turned about the heel (validation made sure that it can).
        let rest = crate::scene::rest::start_rest(scene).ok_or_else(|| {
            invalid(
                scene,
                (
                    "subject.foot_contact.stiffness".into(),
                    "too soft for the start posture to rest on".into(),
                ),
            )
        })?;
        Model::build_at(
            scene,
            Some(Frame {
                sink: rest.sink_m,
                tilt: rest.tilt_rad,
            }),
        )
    }

    /// Builds the world of a validated scene with its start posture placed by `frame` (the
    /// compliant plate's sink when `None`).
    fn build_at(scene: &Scene, frame: Option<Frame>) -> Result<Model> {
        let pose = start_pose(scene);
        let mut sets = Sets::default();
        let plate = ground::build(&mut sets, scene);
        let frame = frame.unwrap_or(Frame {
            sink: plate.sink,
            tilt: 0.0,
        });
        let foot =
            foot::build_foot(&mut sets, scene, &pose, &frame).map_err(|e| invalid(scene, e))?;
        let segs = segments::build(&mut sets, scene, &pose, &frame);
        let toe = foot::build_toe(&mut sets, scene, &frame);
        let bodies = joints::Bodies {
            ground: plate.ground,
            foot,
            shanks: segs.shanks,
            thighs: segs.thighs,
            upper_body: segs.upper_body,
            toe: &toe,
        };
        let joints = joints::build(&mut sets, scene, &pose, &bodies, &frame);
        // Last, so that the parts above keep their handles (and rapier its solver order).
        let body_contact =
            segments::build_colliders(&mut sets, scene, &segs, plate.ground, plate.sink);
        let mut bodies_set = sets.bodies;
        let colliders = sets.colliders;
        // rapier folds the additional mass properties in at the first step; do it now so that
        // masses and centres of mass are right before it (holding torques, COM).
        let handles: Vec<RigidBodyHandle> = bodies_set.iter().map(|(h, _)| h).collect();
        for h in handles {
            bodies_set[h].recompute_mass_properties_from_colliders(&colliders);
        }
        let contact_colliders = std::iter::once(foot)
            .chain(toe.iter().copied())
            .flat_map(|b| bodies_set[b].colliders().to_vec())
            .collect();
        let contact_sites = scene.contact_model().is_hunt_crossley().then(|| {
            contact::ContactSites::from_colliders(
                &bodies_set,
                &colliders,
                foot,
                &toe,
                plate.collider,
                &scene.subject.foot_contact,
                scene.friction,
            )
        });
        let world = World {
            bodies: bodies_set,
            colliders,
            impulse_joints: sets.joints,
            multibody_joints: sets.multibody_joints,
            soft_bodies: SoftBodySet::default(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            ccd: CCDSolver::new(),
        };
        let generators = TorqueGenerators::for_scene(scene).map_err(|e| invalid(scene, e))?;
        let max_steps = (scene.integration.end_s / scene.integration.dt_s).ceil() as usize;
        let (foot, shanks, thighs, upper_body) = (foot, segs.shanks, segs.thighs, segs.upper_body);
        Ok(Model {
            scene: scene.clone(),
            world,
            placement: Placement {
                handles: Handles {
                    plate: plate.plate,
                    plate_collider: plate.collider,
                    segments: [foot, shanks, thighs, upper_body]
                        .into_iter()
                        .chain(toe.iter().copied())
                        .collect(),
                    foot,
                    shanks,
                    thighs,
                    upper_body,
                    toe,
                    toe_slot: joints.toe_slot,
                },
                main_joint_anchors: joints.main,
                toe_joint_anchors: joints.toe,
                contact_colliders,
                contact_sites,
                body_colliders: body_contact.colliders,
                floor_collider: body_contact.floor,
            },
            params: integration_parameters(scene),
            gravity: vec2(0.0, -scene.gravity_m_s2),
            generators,
            total_mass_kg: scene.total_mass_kg(),
            barbell_local: segs.barbell_local,
            max_steps,
            pipeline_steps: scene.contact_model().pipeline_steps(),
        })
    }
}

/// A scene's validation failure as the error naming the scene.
fn invalid(scene: &Scene, (field, message): (String, String)) -> Error {
    Error::Invalid {
        path: std::path::PathBuf::from(format!("scene `{}`", scene.name)),
        field,
        message,
    }
}

/// The sets a model's world is built into, part by part.
#[derive(Default)]
struct Sets {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
}

/// Where the start posture is put in the world: turned about the heel by `tilt` (rad,
/// positive lifts the toes), then sunk by `sink` (m): the plate's sink under a compliant
/// plate, the static rest on the Hunt–Crossley contact ([`contact::static_rest`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Frame {
    sink: f64,
    tilt: f64,
}

impl Frame {
    /// A point of the unturned start posture (heel at the origin) in the world.
    fn point(&self, p: DVec2) -> DVec2 {
        if self.tilt == 0.0 {
            return p + DVec2::new(0.0, -self.sink);
        }
        let (s, c) = self.tilt.sin_cos();
        DVec2::new(c * p.x - s * p.y, s * p.x + c * p.y - self.sink)
    }

    /// An angle of the unturned start posture in the world.
    fn angle(&self, a: f64) -> f64 {
        a + self.tilt
    }
}

/// A dynamic body at `translation` and `angle` of the unturned start posture, placed in the
/// world by `frame`, with its centre of mass `com` in its frame, `mass` and `inertia`.
fn dynamic(
    translation: DVec2,
    angle: f64,
    com: DVec2,
    mass: f64,
    inertia: f64,
    frame: &Frame,
) -> RigidBody {
    RigidBodyBuilder::dynamic()
        .translation(from_d(frame.point(translation)))
        .rotation(real(frame.angle(angle)))
        .additional_mass_properties(MassProperties::new(from_d(com), real(mass), real(inertia)))
        .can_sleep(false)
        .build()
}
