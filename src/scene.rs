//! Scene files: the RON description of a subject and a condition, parsed, merged and validated.
//!
//! A scene file (`scenes/sj_bw.ron`) describes one condition (barbell, start posture, torque
//! model, activation timings, contact, integration, measured targets) and refers to a subject
//! file (`scenes/subject_athlete.ron`: segments, foot, toe, torque generators) by a path
//! relative to the scene file, or holds the subject inline. [`load_scene`] reads both, applies
//! command-line overrides ([`Override`]) and validates every value, so that everything
//! downstream can trust a [`Scene`]. All quantities are SI (m, kg, s, rad, N, N m).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

pub mod check;

/// A value for each of the three actuated joints.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joints<T> {
    /// Hip (extensors).
    pub hip: T,
    /// Knee (extensors).
    pub knee: T,
    /// Ankle (plantar flexors).
    pub ankle: T,
}

impl<T> Joints<T> {
    /// The three values in the order hip, knee, ankle.
    pub fn as_array(&self) -> [&T; 3] {
        [&self.hip, &self.knee, &self.ankle]
    }
    /// Builds from a function of the joint.
    pub fn from_fn(mut f: impl FnMut(Joint) -> T) -> Self {
        Joints {
            hip: f(Joint::Hip),
            knee: f(Joint::Knee),
            ankle: f(Joint::Ankle),
        }
    }
    /// The value for one joint.
    pub fn get(&self, j: Joint) -> &T {
        match j {
            Joint::Hip => &self.hip,
            Joint::Knee => &self.knee,
            Joint::Ankle => &self.ankle,
        }
    }
}

/// One of the three actuated joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Joint {
    /// Hip.
    Hip,
    /// Knee.
    Knee,
    /// Ankle.
    Ankle,
}

impl Joint {
    /// Hip, knee, ankle.
    pub const ALL: [Joint; 3] = [Joint::Hip, Joint::Knee, Joint::Ankle];
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Joint::Hip => "hip",
            Joint::Knee => "knee",
            Joint::Ankle => "ankle",
        }
    }
}

/// A long rigid segment (upper body, thighs, shanks).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// Length between its two joint centres (upper body: hip to vertex).
    pub length_m: f64,
    /// Mass (both legs lumped for thighs and shanks).
    pub mass_kg: f64,
    /// Distance of the centre of mass from the segment's lower joint (hip for the upper body,
    /// knee for the thighs, ankle for the shanks), along the segment axis.
    pub com_from_lower_joint_m: f64,
    /// Moment of inertia about the centre of mass.
    pub inertia_kg_m2: f64,
}

/// The rigid foot polygon (heel to ball), in its own frame: heel at (0, 0), sole along +x.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Foot {
    /// Heel to ball of the foot along the sole.
    pub sole_length_m: f64,
    /// Mass of the foot polygon (both feet with shoes).
    pub mass_kg: f64,
    /// Moment of inertia about its centre of mass.
    pub inertia_kg_m2: f64,
    /// Ankle joint centre in the foot frame.
    pub ankle: [f64; 2],
    /// Centre of mass in the foot frame.
    pub com: [f64; 2],
    /// Contact outline of the shoe (convex, counter-clockwise) in the foot frame; it must
    /// contain the sole line from (0, 0) to (sole_length_m, 0) and nothing below it.
    pub outline: Vec<[f64; 2]>,
}

/// The flexible toe ("flexbeam"): a chain of rigid links from the ball to the shoe tip.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Toe {
    /// Number of links.
    pub links: usize,
    /// Length of one link.
    pub link_length_m: f64,
    /// Mass of one link.
    pub link_mass_kg: f64,
    /// Moment of inertia of one link about its centre of mass.
    pub link_inertia_kg_m2: f64,
    /// Thickness of a link's contact box (it lies on the sole line, above it).
    pub link_thickness_m: f64,
    /// Rotational stiffness of every toe joint, N m/rad.
    pub stiffness_nm_per_rad: f64,
    /// Rotational damping of every toe joint, N m s/rad.
    pub damping_nms_per_rad: f64,
}

/// Model A torque generator of one leg (docs/model.md §6.4): concentric hyperbola times a quadratic
/// torque-angle factor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelAParams {
    /// Curvature of the torque-angle parabola, 1/rad^2.
    pub k2: f64,
    /// Optimal joint angle, rad (docs/model.md §1 conventions).
    pub theta_opt: f64,
    /// Isometric torque, N m.
    pub t0: f64,
    /// Concentric asymptote, rad/s.
    pub omega_c: f64,
    /// Velocity of zero torque, rad/s.
    pub omega_max: f64,
}

/// Model B torque generator of one leg (docs/model.md §6.4): Yeadon's 4-parameter torque-velocity
/// function, differential activation and a quadratic torque-angle factor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelBParams {
    /// Lowest differential activation (eccentric side).
    pub a_min: f64,
    /// Centre of the differential-activation sigmoid, rad/s.
    pub omega_1: f64,
    /// Width of the sigmoid, rad/s.
    pub m: f64,
    /// Curvature of the torque-angle parabola, 1/rad^2.
    pub k2: f64,
    /// Optimal joint angle, rad.
    pub theta_opt: f64,
    /// Isometric torque, N m.
    pub t0: f64,
    /// Maximal eccentric torque, N m.
    pub tmax: f64,
    /// Concentric asymptote, rad/s.
    pub omega_c: f64,
    /// Velocity of zero torque, rad/s.
    pub omega_max: f64,
}

/// The torque generators of a subject (one leg; doubled in the model).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Generators {
    /// Model A parameters.
    pub model_a: Joints<ModelAParams>,
    /// Model B parameters.
    pub model_b: Joints<ModelBParams>,
    /// Strength factors S (docs/model.md §6.5).
    pub strength: Joints<f64>,
    /// Ratio k of eccentric to concentric slope at omega = 0 (docs/model.md §6.2).
    pub eccentric_slope_ratio: f64,
    /// Legs lumped into one model leg (2 in docs/model.md §6.1).
    pub legs: f64,
}

/// A subject: body segments, foot, toe and torque generators.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Subject {
    /// Who this is.
    pub name: String,
    /// Head, trunk and arms, hip to vertex.
    pub upper_body: Segment,
    /// Both thighs, knee to hip.
    pub thighs: Segment,
    /// Both shanks, ankle to knee.
    pub shanks: Segment,
    /// Both feet with shoes, heel to ball.
    pub foot: Foot,
    /// The toes, ball to shoe tip.
    pub toe: Toe,
    /// Torque generators.
    pub generators: Generators,
}

/// Where a scene's subject comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SubjectSource {
    /// A subject file, relative to the scene file.
    File(String),
    /// The subject written out in the scene.
    Inline(Box<Subject>),
}

/// A barbell on the shoulders, rigidly attached to the upper body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Barbell {
    /// Extra load (bar plus plates).
    pub mass_kg: f64,
    /// Moment of inertia about its own centre of mass.
    pub inertia_kg_m2: f64,
    /// Position of its centre of mass on the upper-body axis, measured from the hip.
    pub distance_from_hip_m: f64,
}

impl Barbell {
    /// The barbell of docs/model.md §4 and §15 for an extra load (kg): a bar alone under 20 kg, then a
    /// 20 kg bar plus plates whose radius grows linearly from 0.08 m (5 kg) to 0.17 m (30 kg).
    /// Returns `None` for no load.
    pub fn for_load(load_kg: f64, distance_from_hip_m: f64) -> Option<Barbell> {
        if load_kg <= 0.0 {
            return None;
        }
        const BAR_MASS: f64 = 20.0;
        const BAR_RADIUS: f64 = 0.025;
        let inertia = if load_kg < BAR_MASS {
            0.5 * load_kg * BAR_RADIUS * BAR_RADIUS
        } else {
            let plates = load_kg - BAR_MASS;
            let s = ((plates - 5.0) / 25.0).clamp(0.0, 1.0);
            let r = 0.08 + s * (0.17 - 0.08);
            0.5 * BAR_MASS * BAR_RADIUS * BAR_RADIUS + 0.5 * plates * r * r
        };
        Some(Barbell {
            mass_kg: load_kg,
            inertia_kg_m2: inertia,
            distance_from_hip_m,
        })
    }
}

/// Which torque-generator model drives the joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TorqueModel {
    /// 5-parameter concentric model (docs/model.md §6.4, Model A).
    A,
    /// 9-parameter model with eccentric branch and differential activation (Model B).
    B,
}

/// Origin of the activation clock (docs/model.md §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ActivationClock {
    /// The clock starts at t = 0 (the original runs): part of each ramp is spent in the hold.
    Start,
    /// The clock starts at the end of the hold.
    Release,
}

impl ActivationClock {
    /// Lower-case name used in outputs.
    pub fn name(self) -> &'static str {
        match self {
            ActivationClock::Start => "start",
            ActivationClock::Release => "release",
        }
    }
}

/// Activation timing of one generator (docs/model.md §7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ramp {
    /// Rise time of the quintic ramp, s.
    pub ramp_s: f64,
    /// Onset delay, s.
    pub onset_s: f64,
    /// Initial activation level a0 (0..1).
    pub initial: f64,
}

/// Activation of the three generators.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActivationSettings {
    /// Clock origin.
    pub clock: ActivationClock,
    /// Per-joint ramps.
    pub timing: Joints<Ramp>,
}

/// Most steps a scene may ask for (`integration.end_s / integration.dt_s`): a rollout
/// records every step, about 230 bytes each.
pub const MAX_STEPS: usize = 1_000_000;

/// A contact-compliance model of the foot-ground interface (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ContactModel {
    /// As close to rigid contact as rapier allows stably: stiff contact constraints and a
    /// small allowed penetration.
    Rigid,
    /// rapier's own default contact softness.
    RapierDefault,
    /// rapier's contact softness set from a natural frequency (Hz) and damping ratio.
    Soft {
        /// Natural frequency of the contact constraint, Hz.
        natural_frequency_hz: f64,
        /// Damping ratio (1 = critical).
        damping_ratio: f64,
    },
    /// A force-plate body under the feet, held to the fixed ground by a vertical
    /// spring-damper (a compliant prismatic joint), with rigid contact on top: a foot-ground
    /// layer standing for shoe, heel pad and soft tissue. Its static deflection under a weight
    /// W is W / stiffness.
    CompliantPlate {
        /// Vertical stiffness, N/m.
        stiffness_n_per_m: f64,
        /// Vertical damping, N s/m.
        damping_ns_per_m: f64,
        /// Mass of the plate, kg (its own weight is carried by a pre-load of the spring, so
        /// that the unloaded plate rests with its top at y = 0).
        plate_mass_kg: f64,
    },
}

/// Which rapier joints join the segments and the toe links (the toe slot is always an
/// impulse joint: it closes a loop with the ground).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum JointKind {
    /// Impulse joints: constraints solved with the contacts (momentum-conserving).
    Impulse,
    /// Multibody joints: reduced coordinates, no joint drift.
    Multibody,
}

/// Extra solver iterations of the toe links (rapier's per-body additional iterations), before
/// and after toe-off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToeIterations {
    /// During the hold and the push-off.
    pub push_off: usize,
    /// In the flight, where the free toe whips round when the posture changes quickly.
    pub flight: usize,
}

/// The integrator's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Integration {
    /// Fixed time step, s.
    pub dt_s: f64,
    /// rapier substeps (solver iterations) per step.
    pub solver_iterations: usize,
    /// Extra solver iterations asked for the light toe links. rapier runs
    /// `solver_iterations + max(additional iterations)` substeps for a whole connected island,
    /// and every body of the model is jointed together: these are extra substeps for the
    /// whole model (docs/model.md §8.2).
    pub toe_extra_iterations: ToeIterations,
    /// Simulated time at which a rollout ends, s.
    pub end_s: f64,
    /// Joint formulation.
    pub joints: JointKind,
    /// Penetration the contact solver leaves uncorrected, m (rapier's
    /// `normalized_allowed_linear_error`; rapier's own default is 0.005 m). The `Rigid` and
    /// `CompliantPlate` contact settings use at most `model::RIGID_ALLOWED_PENETRATION_M`
    /// (0.1 mm) whatever this says.
    pub allowed_penetration_m: f64,
}

/// Bounds of the activation timings that searches (and the throughput benchmark) draw from
/// (docs/model.md §10, §11), s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchBounds {
    /// Ramp (rise) time, [lowest, highest], s.
    pub ramp_s: [f64; 2],
    /// Onset delay of knee and ankle, [lowest, highest], s (the hip is the reference, 0).
    pub onset_s: [f64; 2],
}

/// The athlete's measured toe-off values for this condition (docs/model.md §9), where known.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Targets {
    /// COM vertical velocity at toe-off, m/s.
    pub com_vy_m_s: Option<f64>,
    /// Jump height from that velocity, m.
    pub jump_height_m: Option<f64>,
    /// Peak vertical GRF, N.
    pub peak_grf_n: Option<f64>,
    /// Time of the peak GRF before toe-off, s.
    pub peak_grf_before_toe_off_s: Option<f64>,
    /// Propulsive phase, s.
    pub propulsive_s: Option<f64>,
    /// Flight time, s.
    pub flight_s: Option<f64>,
    /// Hip angle at toe-off, deg.
    pub hip_angle_deg: Option<f64>,
    /// Knee angle at toe-off, deg.
    pub knee_angle_deg: Option<f64>,
    /// Ankle angle at toe-off, deg.
    pub ankle_angle_deg: Option<f64>,
    /// Hip vertical velocity at toe-off, m/s.
    pub hip_vy_m_s: Option<f64>,
    /// Barbell vertical velocity at toe-off, m/s.
    pub barbell_vy_m_s: Option<f64>,
    /// Peak joint angular velocities during the push-off (hip, knee, ankle), deg/s.
    pub peak_omega_deg_s: Option<Joints<f64>>,
}

/// A quantity of the matching score (docs/model.md §10): a toe-off value or a push-off
/// figure of the simulated jump, compared with the athlete's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ScoreTerm {
    /// Hip angle at toe-off (deg).
    HipAngle,
    /// Knee angle at toe-off (deg).
    KneeAngle,
    /// Ankle angle at toe-off (deg).
    AnkleAngle,
    /// Hip vertical velocity at toe-off (m/s, weight 50).
    HipVy,
    /// System COM vertical velocity at toe-off (m/s, weight 50).
    ComVy,
    /// Barbell vertical velocity at toe-off (m/s, weight 50).
    BarbellVy,
    /// Peak vertical GRF over the push-off (N, scaled by `match_scales.peak_grf_n`).
    PeakGrf,
    /// Time of the peak vertical GRF before toe-off (s, scaled by
    /// `match_scales.peak_grf_time_s`).
    PeakGrfTime,
    /// Propulsive time, end of the hold to toe-off (s, scaled by
    /// `match_scales.propulsive_time_s`).
    PropulsiveTime,
}

impl ScoreTerm {
    /// Every term, in the order of [`ScoreTerm::name`]'s list.
    pub const ALL: [ScoreTerm; 9] = [
        ScoreTerm::HipAngle,
        ScoreTerm::KneeAngle,
        ScoreTerm::AnkleAngle,
        ScoreTerm::HipVy,
        ScoreTerm::ComVy,
        ScoreTerm::BarbellVy,
        ScoreTerm::PeakGrf,
        ScoreTerm::PeakGrfTime,
        ScoreTerm::PropulsiveTime,
    ];

    /// The command-line name (`hip_angle`, `com_vy`, `peak_grf`, ...).
    pub fn name(self) -> &'static str {
        match self {
            ScoreTerm::HipAngle => "hip_angle",
            ScoreTerm::KneeAngle => "knee_angle",
            ScoreTerm::AnkleAngle => "ankle_angle",
            ScoreTerm::HipVy => "hip_vy",
            ScoreTerm::ComVy => "com_vy",
            ScoreTerm::BarbellVy => "barbell_vy",
            ScoreTerm::PeakGrf => "peak_grf",
            ScoreTerm::PeakGrfTime => "peak_grf_time",
            ScoreTerm::PropulsiveTime => "propulsive_time",
        }
    }

    /// Parses a command-line name.
    pub fn parse(name: &str) -> Option<ScoreTerm> {
        ScoreTerm::ALL.into_iter().find(|t| t.name() == name.trim())
    }

    /// The toe-off terms of the original scores (angles and velocities at toe-off).
    pub fn is_toe_off(self) -> bool {
        !matches!(
            self,
            ScoreTerm::PeakGrf | ScoreTerm::PeakGrfTime | ScoreTerm::PropulsiveTime
        )
    }
}

/// How the push-off terms of the matching score are scaled (docs/model.md §10): a difference
/// of one scale counts like 10 deg of a toe-off angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatchScales {
    /// Peak vertical GRF, N.
    pub peak_grf_n: f64,
    /// Time of the peak GRF before toe-off, s.
    pub peak_grf_time_s: f64,
    /// Propulsive time, s.
    pub propulsive_time_s: f64,
}

/// A scene, generic in how its subject is held: [`SceneFile`] as written on disk (a subject
/// source), [`Scene`] once loaded (the subject itself).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneOf<S> {
    /// Name of the condition, e.g. "SJbw".
    pub name: String,
    /// The subject.
    pub subject: S,
    /// Barbell, or `None` for body weight only.
    pub barbell: Option<Barbell>,
    /// Start posture (hip, knee, ankle angles, rad), soles flat on the ground.
    pub start_posture: Joints<f64>,
    /// Which torque model drives the joints.
    pub torque_model: TorqueModel,
    /// Activation of the generators.
    pub activation: ActivationSettings,
    /// Duration of the static hold at the start, s.
    pub hold_s: f64,
    /// Name of the contact setting in use (a key of `contact_settings`).
    pub contact: String,
    /// Named contact settings this scene offers.
    pub contact_settings: BTreeMap<String, ContactModel>,
    /// Coefficient of friction of the foot, toe and plate.
    pub friction: f64,
    /// Vertical GRF below which the foot has left the plate, N.
    pub toe_off_threshold_n: f64,
    /// How long the GRF must stay below the threshold to confirm toe-off, s.
    pub toe_off_confirm_s: f64,
    /// Stiffness of the passive joint-limit torques that keep the flight posture within the
    /// anatomical range (after toe-off only), N m/rad.
    pub flight_limit_stiffness_nm_per_rad: f64,
    /// Damping of those torques, N m s/rad.
    pub flight_limit_damping_nms_per_rad: f64,
    /// Gravitational acceleration, m/s^2 (downwards).
    pub gravity_m_s2: f64,
    /// Integrator settings.
    pub integration: Integration,
    /// Bounds of the activation timings for matching (docs/model.md §10) and for the benchmark.
    pub search_bounds: SearchBounds,
    /// Bounds of the activation timings for the jump-height optimisation (docs/model.md §11).
    pub optimize_bounds: SearchBounds,
    /// The quantities the matching score compares (docs/model.md §10).
    pub match_score: Vec<ScoreTerm>,
    /// Scales of the push-off score terms (docs/model.md §10).
    pub match_scales: MatchScales,
    /// A measured vertical GRF curve (CSV with columns `t`, s relative to toe-off, and
    /// `grf_y`, N), relative to the scene file; once loaded, the resolved path.
    pub measured_grf: Option<String>,
    /// The athlete's measured values.
    pub targets: Targets,
}

/// A scene as written on disk.
pub type SceneFile = SceneOf<SubjectSource>;
/// A loaded, validated scene with its subject resolved.
pub type Scene = SceneOf<Subject>;

impl Scene {
    /// The contact model in use.
    pub fn contact_model(&self) -> ContactModel {
        // Validation guarantees the key exists.
        self.contact_settings
            .get(&self.contact)
            .copied()
            .unwrap_or(ContactModel::RapierDefault)
    }

    /// Total mass of the model (body and barbell), kg.
    pub fn total_mass_kg(&self) -> f64 {
        let s = &self.subject;
        s.upper_body.mass_kg
            + s.thighs.mass_kg
            + s.shanks.mass_kg
            + s.foot.mass_kg
            + s.toe.links as f64 * s.toe.link_mass_kg
            + self.barbell.map_or(0.0, |b| b.mass_kg)
    }
}

/// A command-line change to a loaded scene.
#[derive(Debug, Clone, PartialEq)]
pub enum Override {
    /// `--subject`: replace the scene's subject by the one in this subject file.
    Subject(PathBuf),
    /// `--dt`: the time step, s.
    Dt(f64),
    /// `--model`: the torque model.
    Model(TorqueModel),
    /// `--load`: the extra barbell load per docs/model.md §4 and §15, kg (0 = none).
    Load(f64),
    /// `--contact`: the name of a contact setting.
    Contact(String),
    /// `--set PATH=VALUE`: a dotted path into the scene and a RON value.
    Set(String),
}

impl std::fmt::Display for Override {
    /// The override as written on the command line, e.g. `--set integration.dt_s=0.001`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Override::Subject(path) => write!(f, "--subject {}", path.display()),
            Override::Dt(dt) => write!(f, "--dt {dt}"),
            Override::Model(TorqueModel::A) => write!(f, "--model a"),
            Override::Model(TorqueModel::B) => write!(f, "--model b"),
            Override::Load(kg) => write!(f, "--load {kg}"),
            Override::Contact(name) => write!(f, "--contact {name}"),
            Override::Set(expr) => write!(f, "--set {expr}"),
        }
    }
}

/// Default position of a barbell on the upper-body axis when `--load` adds one to a scene
/// that has none (docs/model.md §4).
pub const DEFAULT_BARBELL_DISTANCE_M: f64 = 0.60;

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })
}

fn parse<T: serde::de::DeserializeOwned>(path: &Path, text: &str) -> Result<T> {
    ron::from_str(text).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        line: e.span.start.line,
        col: e.span.start.col,
        message: plain_ron_message(&e.code.to_string()),
    })
}

/// RON's message in the words of the file format: no internal type names.
fn plain_ron_message(message: &str) -> String {
    message
        .replace("Unexpected missing field named", "missing field")
        .replace("Unexpected field named", "unknown field")
        .replace("Unexpected variant named", "unknown variant")
        .replace("in `SceneOf`", "in the scene")
        .replace("struct `SceneOf`", "the scene `( ... )`")
        .replace("`SceneOf`", "the scene")
}

/// Parses a scene from RON text; `path` names it in errors and anchors a subject file.
pub fn parse_scene(path: &Path, text: &str, overrides: &[Override]) -> Result<Scene> {
    let file: SceneFile = parse(path, text)?;
    let (subject, subject_path) = match file.subject.clone() {
        SubjectSource::Inline(s) => (*s, path.to_path_buf()),
        SubjectSource::File(rel) => {
            let p = path.parent().unwrap_or(Path::new(".")).join(rel);
            let text = std::fs::read_to_string(&p).map_err(|e| Error::Invalid {
                path: path.to_path_buf(),
                field: "subject".into(),
                message: format!("cannot read the subject file `{}`: {e}", p.display()),
            })?;
            let s: Subject = parse(&p, &text)?;
            (s, p)
        }
    };
    validate_subject(&subject).map_err(|(field, message)| Error::Invalid {
        path: subject_path.clone(),
        field: format!("subject.{field}"),
        message,
    })?;
    let mut scene = Scene {
        name: file.name,
        subject,
        barbell: file.barbell,
        start_posture: file.start_posture,
        torque_model: file.torque_model,
        activation: file.activation,
        hold_s: file.hold_s,
        contact: file.contact,
        contact_settings: file.contact_settings,
        friction: file.friction,
        toe_off_threshold_n: file.toe_off_threshold_n,
        toe_off_confirm_s: file.toe_off_confirm_s,
        flight_limit_stiffness_nm_per_rad: file.flight_limit_stiffness_nm_per_rad,
        flight_limit_damping_nms_per_rad: file.flight_limit_damping_nms_per_rad,
        gravity_m_s2: file.gravity_m_s2,
        integration: file.integration,
        search_bounds: file.search_bounds,
        optimize_bounds: file.optimize_bounds,
        match_score: file.match_score,
        match_scales: file.match_scales,
        measured_grf: file
            .measured_grf
            .map(|rel| scene_dir(path).join(rel).to_string_lossy().into_owned()),
        targets: file.targets,
    };
    // Validate what the file says before overrides, so that errors name the file.
    validate_scene(&scene).map_err(|(field, message)| Error::Invalid {
        path: path.to_path_buf(),
        field,
        message,
    })?;
    // Validate after each override, so that an impossible value names the override that set it.
    for o in overrides {
        apply_override(&mut scene, o)?;
        validate_scene(&scene).map_err(|(field, message)| Error::Override {
            what: o.to_string(),
            message: format!("{field}: {message}"),
        })?;
    }
    Ok(scene)
}

/// Reads and validates a subject file (errors name the file and the field).
pub fn load_subject(path: &Path) -> Result<Subject> {
    parse_subject(path, &read(path)?)
}

/// Parses and validates a subject from RON text; `path` names it in errors.
pub fn parse_subject(path: &Path, text: &str) -> Result<Subject> {
    let s: Subject = parse(path, text)?;
    validate_subject(&s).map_err(|(field, message)| Error::Invalid {
        path: path.to_path_buf(),
        field,
        message,
    })?;
    Ok(s)
}

/// Reads, merges, overrides and validates a scene file.
pub fn load_scene(path: &Path, overrides: &[Override]) -> Result<Scene> {
    let text = read(path)?;
    parse_scene(path, &text, overrides)
}

/// A measured vertical GRF curve: (time relative to toe-off, s; force, N), in time order.
pub type GrfCurve = Vec<(f64, f64)>;

/// Reads the scene's measured GRF curve, if it names one: a CSV with a header row and the
/// columns `t` (s, relative to toe-off) and `grf_y` (N), times strictly increasing.
pub fn load_measured_grf(scene: &Scene) -> Result<Option<GrfCurve>> {
    let Some(path) = &scene.measured_grf else {
        return Ok(None);
    };
    let path = Path::new(path);
    let bad = |line: usize, message: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        col: 1,
        message,
    };
    let text = read(path)?;
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let headers = reader.headers().map_err(|e| bad(1, e.to_string()))?.clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h.trim() == name)
            .ok_or_else(|| {
                bad(
                    1,
                    format!("no column `{name}` (the columns must be t, grf_y)"),
                )
            })
    };
    let (it, ig) = (col("t")?, col("grf_y")?);
    let mut curve: GrfCurve = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let line = i + 2;
        let record = record.map_err(|e| bad(line, e.to_string()))?;
        let num = |j: usize, name: &str| -> Result<f64> {
            let v: f64 = record
                .get(j)
                .unwrap_or("")
                .trim()
                .parse()
                .map_err(|_| bad(line, format!("`{name}` is not a number")))?;
            if !v.is_finite() {
                return Err(bad(line, format!("`{name}` is not finite")));
            }
            Ok(v)
        };
        let (t, f) = (num(it, "t")?, num(ig, "grf_y")?);
        if let Some(&(t_prev, _)) = curve.last() {
            if t <= t_prev {
                return Err(bad(line, format!("t = {t} does not increase")));
            }
        }
        curve.push((t, f));
    }
    if curve.len() < 2 {
        return Err(bad(1, "needs at least two samples".into()));
    }
    Ok(Some(curve))
}

fn apply_override(scene: &mut Scene, o: &Override) -> Result<()> {
    match o {
        Override::Subject(path) => scene.subject = load_subject(path)?,
        Override::Dt(dt) => scene.integration.dt_s = *dt,
        Override::Model(m) => scene.torque_model = *m,
        Override::Load(kg) => {
            if !kg.is_finite() || *kg < 0.0 {
                return Err(Error::Override {
                    what: format!("--load {kg}"),
                    message: "the load must be a finite number of kg >= 0".into(),
                });
            }
            let d = scene
                .barbell
                .map_or(DEFAULT_BARBELL_DISTANCE_M, |b| b.distance_from_hip_m);
            scene.barbell = Barbell::for_load(*kg, d);
        }
        Override::Contact(name) => {
            if !scene.contact_settings.contains_key(name) {
                return Err(Error::Override {
                    what: format!("--contact {name}"),
                    message: format!(
                        "no contact setting of that name; this scene has: {}",
                        scene
                            .contact_settings
                            .keys()
                            .cloned()
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                });
            }
            scene.contact = name.clone();
        }
        Override::Set(expr) => set_path(scene, expr)?,
    }
    Ok(())
}

/// Applies `PATH=VALUE`: a dotted path into the scene (`integration.dt_s`,
/// `subject.thighs.mass_kg`, `activation.timing.hip.ramp_s`, `contact_settings.soft`) and a
/// value in RON syntax (`0.0005`, `Some((mass_kg: 30.0, ...))`, `Soft(natural_frequency_hz:
/// 20.0, damping_ratio: 1.0)`).
fn set_path(scene: &mut Scene, expr: &str) -> Result<()> {
    let err = |message: String| Error::Override {
        what: format!("--set {expr}"),
        message,
    };
    let (path, value) = expr
        .split_once('=')
        .ok_or_else(|| err("expected PATH=VALUE".into()))?;
    let path = path.trim();
    let keys: Vec<&str> = path.split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(err("empty component in the path".into()));
    }
    // Work on a JSON value of the scene (lossless for f64 and enum tags): navigate by field
    // names, replace, and read it back typed, so serde checks types and variants as for a file.
    let mut root = serde_json::to_value(&*scene).map_err(|e| err(e.to_string()))?;
    let new = ron_value_to_json(value.trim())
        .map_err(|m| err(format!("value `{}`: {m}", value.trim())))?;
    let mut slot = &mut root;
    for (i, key) in keys.iter().enumerate() {
        let here = if i == 0 {
            "the scene".to_string()
        } else {
            format!("`{}`", keys[..i].join("."))
        };
        let map = match slot {
            serde_json::Value::Object(m) => m,
            _ => return Err(err(format!("{here} has no fields"))),
        };
        slot = map
            .get_mut(*key)
            .ok_or_else(|| err(format!("no field `{key}` in {here}")))?;
    }
    *slot = new;
    *scene = serde_json::from_value(root).map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// Reads a RON value into JSON. RON's self-describing parse drops enum variant names, so a
/// bare `Name` (unit variant) or `Name(...)` (struct variant) at the top is handled here;
/// `Some(..)`, `None`, numbers, strings, lists, maps and plain structs go through RON.
fn ron_value_to_json(text: &str) -> std::result::Result<serde_json::Value, String> {
    let is_ident = |s: &str| {
        s.chars().next().is_some_and(|c| c.is_ascii_uppercase())
            && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    let parse = |t: &str| {
        ron::from_str::<serde_json::Value>(t)
            .map_err(|e| format!("{} (column {})", e.code, e.span.start.col))
    };
    let bare_word = text.chars().next().is_some_and(|c| c.is_ascii_lowercase())
        && text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if bare_word && text != "true" && text != "false" {
        return Err(
            "not a RON value (a number needs digits, a string double quotes, an enum \
                    variant its capitalised name, e.g. `Release`)"
                .into(),
        );
    }
    if is_ident(text) && text != "None" {
        return Ok(serde_json::Value::String(text.to_string()));
    }
    if let Some(open) = text.find('(') {
        let name = text[..open].trim();
        if is_ident(name) && name != "Some" && text.ends_with(')') {
            let inner = parse(&text[open..])?;
            let mut m = serde_json::Map::new();
            m.insert(name.to_string(), inner);
            return Ok(serde_json::Value::Object(m));
        }
    }
    parse(text)
}

type Invalid = (String, String);

fn finite_positive(field: &str, v: f64) -> std::result::Result<(), Invalid> {
    if !v.is_finite() {
        return Err((field.into(), format!("must be a finite number, got {v}")));
    }
    if v <= 0.0 {
        return Err((field.into(), format!("must be > 0, got {v}")));
    }
    Ok(())
}

fn finite(field: &str, v: f64) -> std::result::Result<(), Invalid> {
    if !v.is_finite() {
        return Err((field.into(), format!("must be a finite number, got {v}")));
    }
    Ok(())
}

fn in_range(field: &str, v: f64, lo: f64, hi: f64) -> std::result::Result<(), Invalid> {
    finite(field, v)?;
    if v < lo || v > hi {
        return Err((field.into(), format!("must lie in [{lo}, {hi}], got {v}")));
    }
    Ok(())
}

fn validate_segment(name: &str, s: &Segment) -> std::result::Result<(), Invalid> {
    finite_positive(&format!("{name}.length_m"), s.length_m)?;
    finite_positive(&format!("{name}.mass_kg"), s.mass_kg)?;
    finite_positive(&format!("{name}.inertia_kg_m2"), s.inertia_kg_m2)?;
    in_range(
        &format!("{name}.com_from_lower_joint_m"),
        s.com_from_lower_joint_m,
        0.0,
        s.length_m,
    )
}

/// Checks a subject's values; the error is (dotted field path, message).
pub fn validate_subject(s: &Subject) -> std::result::Result<(), Invalid> {
    validate_segment("upper_body", &s.upper_body)?;
    validate_segment("thighs", &s.thighs)?;
    validate_segment("shanks", &s.shanks)?;
    let f = &s.foot;
    finite_positive("foot.sole_length_m", f.sole_length_m)?;
    finite_positive("foot.mass_kg", f.mass_kg)?;
    finite_positive("foot.inertia_kg_m2", f.inertia_kg_m2)?;
    for (i, v) in f.ankle.iter().chain(f.com.iter()).enumerate() {
        finite(if i < 2 { "foot.ankle" } else { "foot.com" }, *v)?;
    }
    if f.ankle[1] <= 0.0 {
        return Err((
            "foot.ankle".into(),
            "the ankle must lie above the sole".into(),
        ));
    }
    validate_outline(f)?;
    let t = &s.toe;
    if t.links == 0 || t.links > 20 {
        return Err((
            "toe.links".into(),
            format!("must be 1 to 20, got {}", t.links),
        ));
    }
    finite_positive("toe.link_length_m", t.link_length_m)?;
    finite_positive("toe.link_mass_kg", t.link_mass_kg)?;
    finite_positive("toe.link_inertia_kg_m2", t.link_inertia_kg_m2)?;
    finite_positive("toe.link_thickness_m", t.link_thickness_m)?;
    finite_positive("toe.stiffness_nm_per_rad", t.stiffness_nm_per_rad)?;
    in_range(
        "toe.damping_nms_per_rad",
        t.damping_nms_per_rad,
        0.0,
        f64::MAX,
    )?;
    let g = &s.generators;
    for j in Joint::ALL {
        let n = j.name();
        let a = g.model_a.get(j);
        in_range(&format!("generators.model_a.{n}.k2"), a.k2, 0.0, f64::MAX)?;
        finite(&format!("generators.model_a.{n}.theta_opt"), a.theta_opt)?;
        finite_positive(&format!("generators.model_a.{n}.t0"), a.t0)?;
        finite_positive(&format!("generators.model_a.{n}.omega_c"), a.omega_c)?;
        finite_positive(&format!("generators.model_a.{n}.omega_max"), a.omega_max)?;
        let b = g.model_b.get(j);
        let p = format!("generators.model_b.{n}");
        in_range(&format!("{p}.a_min"), b.a_min, -1.0, 1.0)?;
        finite(&format!("{p}.omega_1"), b.omega_1)?;
        finite_positive(&format!("{p}.m"), b.m)?;
        in_range(&format!("{p}.k2"), b.k2, 0.0, f64::MAX)?;
        finite(&format!("{p}.theta_opt"), b.theta_opt)?;
        finite_positive(&format!("{p}.t0"), b.t0)?;
        finite_positive(&format!("{p}.tmax"), b.tmax)?;
        if b.tmax < b.t0 {
            return Err((
                format!("{p}.tmax"),
                format!("must be >= t0 ({}), got {}", b.t0, b.tmax),
            ));
        }
        finite_positive(&format!("{p}.omega_c"), b.omega_c)?;
        finite_positive(&format!("{p}.omega_max"), b.omega_max)?;
        finite_positive(&format!("generators.strength.{n}"), *g.strength.get(j))?;
    }
    finite_positive("generators.eccentric_slope_ratio", g.eccentric_slope_ratio)?;
    finite_positive("generators.legs", g.legs)?;
    check::generators(s)
}

/// The one validation of a finished scene, subject included (field paths from the scene,
/// e.g. `subject.thighs.mass_kg`): every value on its own, then the checks across values
/// ([`check::physical`]: bounds, the start posture against the ground, the time step against
/// the stiffest spring). Loading, every override, the searches and `Model::build` all pass
/// through it, so a scene that reaches the simulation has passed it.
pub fn validate_scene(s: &Scene) -> std::result::Result<(), Invalid> {
    validate_subject(&s.subject)
        .map_err(|(field, message)| (format!("subject.{field}"), message))?;
    validate(s)?;
    check::physical(s)
}

fn validate_outline(f: &Foot) -> std::result::Result<(), Invalid> {
    let o = &f.outline;
    let field = "foot.outline";
    if o.len() < 3 {
        return Err((field.into(), "needs at least 3 points".into()));
    }
    for p in o {
        finite(field, p[0])?;
        finite(field, p[1])?;
        if p[1] < -1e-12 {
            return Err((
                field.into(),
                format!("point ({}, {}) lies below the sole line y = 0", p[0], p[1]),
            ));
        }
    }
    let has = |x: f64| {
        o.iter()
            .any(|p| (p[0] - x).abs() < 1e-9 && p[1].abs() < 1e-9)
    };
    if !has(0.0) || !has(f.sole_length_m) {
        return Err((
            field.into(),
            format!(
                "must contain the heel (0, 0) and the ball ({}, 0)",
                f.sole_length_m
            ),
        ));
    }
    let n = o.len();
    for i in 0..n {
        let (a, b, c) = (o[i], o[(i + 1) % n], o[(i + 2) % n]);
        let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
        if cross <= 0.0 {
            return Err((
                field.into(),
                format!(
                    "must be convex and counter-clockwise; it turns the wrong way at point {} ({}, {})",
                    (i + 1) % n,
                    b[0],
                    b[1]
                ),
            ));
        }
    }
    let area = 0.5
        * (0..n)
            .map(|i| o[i][0] * o[(i + 1) % n][1] - o[(i + 1) % n][0] * o[i][1])
            .sum::<f64>();
    if area < 1e-6 {
        return Err((
            field.into(),
            format!(
                "encloses {area:.3e} m^2: not a shoe (at least 1e-6 m^2, a shoe is some 0.02 m^2)"
            ),
        ));
    }
    Ok(())
}

/// Anatomical range of the start posture (rad): hip and knee in (0, pi], ankle within
/// +-40 deg (docs/model.md §8.7).
pub const ANKLE_LIMIT_RAD: f64 = 40.0 * std::f64::consts::PI / 180.0;

/// Checks a scene's condition values; the error is (dotted field path, message).
pub fn validate(s: &Scene) -> std::result::Result<(), Invalid> {
    use std::f64::consts::PI;
    if let Some(b) = &s.barbell {
        finite_positive("barbell.mass_kg", b.mass_kg)?;
        in_range("barbell.inertia_kg_m2", b.inertia_kg_m2, 0.0, f64::MAX)?;
        finite("barbell.distance_from_hip_m", b.distance_from_hip_m)?;
    }
    let p = &s.start_posture;
    in_range("start_posture.hip", p.hip, 0.1, PI)?;
    in_range("start_posture.knee", p.knee, 0.1, PI)?;
    in_range(
        "start_posture.ankle",
        p.ankle,
        -ANKLE_LIMIT_RAD,
        ANKLE_LIMIT_RAD,
    )?;
    for j in Joint::ALL {
        let r = s.activation.timing.get(j);
        let n = j.name();
        finite_positive(&format!("activation.timing.{n}.ramp_s"), r.ramp_s)?;
        in_range(
            &format!("activation.timing.{n}.onset_s"),
            r.onset_s,
            0.0,
            10.0,
        )?;
        in_range(
            &format!("activation.timing.{n}.initial"),
            r.initial,
            0.0,
            1.0,
        )?;
    }
    in_range("hold_s", s.hold_s, 0.0, 10.0)?;
    if s.contact_settings.is_empty() {
        return Err(("contact_settings".into(), "defines no setting".into()));
    }
    for (name, c) in &s.contact_settings {
        let field = |f: &str| format!("contact_settings.{name}.{f}");
        match c {
            ContactModel::Soft {
                natural_frequency_hz,
                damping_ratio,
            } => {
                finite_positive(&field("natural_frequency_hz"), *natural_frequency_hz)?;
                finite_positive(&field("damping_ratio"), *damping_ratio)?;
            }
            ContactModel::CompliantPlate {
                stiffness_n_per_m,
                damping_ns_per_m,
                plate_mass_kg,
            } => {
                finite_positive(&field("stiffness_n_per_m"), *stiffness_n_per_m)?;
                in_range(&field("damping_ns_per_m"), *damping_ns_per_m, 0.0, 1e7)?;
                finite_positive(&field("plate_mass_kg"), *plate_mass_kg)?;
                let sink = s.total_mass_kg() * s.gravity_m_s2 / stiffness_n_per_m;
                if sink > 0.25 {
                    return Err((
                        field("stiffness_n_per_m"),
                        format!(
                            "the plate would sink {sink:.3} m under the model's weight; at most 0.25 m"
                        ),
                    ));
                }
            }
            ContactModel::Rigid | ContactModel::RapierDefault => {}
        }
    }
    if !s.contact_settings.contains_key(&s.contact) {
        return Err((
            "contact".into(),
            format!(
                "`{}` is not one of contact_settings ({})",
                s.contact,
                s.contact_settings
                    .keys()
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    in_range("friction", s.friction, 0.0, 10.0)?;
    finite_positive("toe_off_threshold_n", s.toe_off_threshold_n)?;
    in_range("toe_off_confirm_s", s.toe_off_confirm_s, 0.0, 0.1)?;
    in_range(
        "flight_limit_stiffness_nm_per_rad",
        s.flight_limit_stiffness_nm_per_rad,
        0.0,
        1e6,
    )?;
    in_range(
        "flight_limit_damping_nms_per_rad",
        s.flight_limit_damping_nms_per_rad,
        0.0,
        1e5,
    )?;
    finite_positive("gravity_m_s2", s.gravity_m_s2)?;
    let i = &s.integration;
    finite_positive("integration.dt_s", i.dt_s)?;
    if i.dt_s > 0.01 {
        return Err((
            "integration.dt_s".into(),
            format!("must be at most 0.01 s, got {}", i.dt_s),
        ));
    }
    if i.solver_iterations == 0 || i.solver_iterations > 64 {
        return Err((
            "integration.solver_iterations".into(),
            format!("must be 1 to 64, got {}", i.solver_iterations),
        ));
    }
    for (name, n) in [
        ("push_off", i.toe_extra_iterations.push_off),
        ("flight", i.toe_extra_iterations.flight),
    ] {
        if n > 64 {
            return Err((
                format!("integration.toe_extra_iterations.{name}"),
                format!("must be 0 to 64, got {n}"),
            ));
        }
    }
    finite_positive("integration.end_s", i.end_s)?;
    in_range(
        "integration.allowed_penetration_m",
        i.allowed_penetration_m,
        0.0,
        0.01,
    )?;
    // A rollout's record holds a row (about 230 bytes) per step: at most about 230 MB.
    if i.end_s / i.dt_s > MAX_STEPS as f64 {
        return Err((
            "integration.end_s".into(),
            format!(
                "{:.0} steps, more than {MAX_STEPS} (a rollout records every step): lower \
                 end_s or raise dt_s",
                (i.end_s / i.dt_s).ceil()
            ),
        ));
    }
    for (which, b) in [
        ("search_bounds", &s.search_bounds),
        ("optimize_bounds", &s.optimize_bounds),
    ] {
        for (name, [lo, hi], min) in [("ramp_s", b.ramp_s, 1e-3), ("onset_s", b.onset_s, 0.0)] {
            let field = format!("{which}.{name}");
            if lo > hi {
                return Err((
                    field,
                    format!("the lower bound {lo} is above the upper bound {hi}"),
                ));
            }
            in_range(&field, lo, min, 10.0)?;
            in_range(&field, hi, lo, 10.0)?;
        }
    }
    let m = &s.match_scales;
    finite_positive("match_scales.peak_grf_n", m.peak_grf_n)?;
    finite_positive("match_scales.peak_grf_time_s", m.peak_grf_time_s)?;
    finite_positive("match_scales.propulsive_time_s", m.propulsive_time_s)?;
    let t = &s.targets;
    for (name, v) in [
        ("targets.com_vy_m_s", t.com_vy_m_s),
        ("targets.jump_height_m", t.jump_height_m),
        ("targets.peak_grf_n", t.peak_grf_n),
        (
            "targets.peak_grf_before_toe_off_s",
            t.peak_grf_before_toe_off_s,
        ),
        ("targets.propulsive_s", t.propulsive_s),
        ("targets.flight_s", t.flight_s),
        ("targets.hip_angle_deg", t.hip_angle_deg),
        ("targets.knee_angle_deg", t.knee_angle_deg),
        ("targets.ankle_angle_deg", t.ankle_angle_deg),
        ("targets.hip_vy_m_s", t.hip_vy_m_s),
        ("targets.barbell_vy_m_s", t.barbell_vy_m_s),
        (
            "targets.peak_omega_deg_s.hip",
            t.peak_omega_deg_s.map(|p| p.hip),
        ),
        (
            "targets.peak_omega_deg_s.knee",
            t.peak_omega_deg_s.map(|p| p.knee),
        ),
        (
            "targets.peak_omega_deg_s.ankle",
            t.peak_omega_deg_s.map(|p| p.ankle),
        ),
    ] {
        if let Some(v) = v {
            finite(name, v)?;
        }
    }
    Ok(())
}

/// The directory a scene path refers to for relative files.
pub fn scene_dir(path: &Path) -> PathBuf {
    path.parent().unwrap_or(Path::new(".")).to_path_buf()
}

/// A loaded scene as RON text, with its subject written out inline: a file `squatjump run`
/// reads back to the same scene.
pub fn to_ron(scene: &Scene) -> Result<String> {
    let file: SceneFile = SceneOf {
        name: scene.name.clone(),
        subject: SubjectSource::Inline(Box::new(scene.subject.clone())),
        barbell: scene.barbell,
        start_posture: scene.start_posture,
        torque_model: scene.torque_model,
        activation: scene.activation,
        hold_s: scene.hold_s,
        contact: scene.contact.clone(),
        contact_settings: scene.contact_settings.clone(),
        friction: scene.friction,
        toe_off_threshold_n: scene.toe_off_threshold_n,
        toe_off_confirm_s: scene.toe_off_confirm_s,
        flight_limit_stiffness_nm_per_rad: scene.flight_limit_stiffness_nm_per_rad,
        flight_limit_damping_nms_per_rad: scene.flight_limit_damping_nms_per_rad,
        gravity_m_s2: scene.gravity_m_s2,
        integration: scene.integration,
        search_bounds: scene.search_bounds,
        optimize_bounds: scene.optimize_bounds,
        match_score: scene.match_score.clone(),
        match_scales: scene.match_scales,
        measured_grf: scene.measured_grf.clone(),
        targets: scene.targets,
    };
    ron::ser::to_string_pretty(&file, ron::ser::PrettyConfig::default())
        .map_err(|e| Error::Output(format!("scene as RON: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn barbell_inertia_matches_spec_table() {
        // docs/model.md §4: +25 kg -> 0.0223, +50 kg -> 0.4398 (bar 0.00625 + plates).
        let b25 = Barbell::for_load(25.0, 0.6).unwrap();
        assert!((b25.inertia_kg_m2 - 0.0223).abs() < 1e-4, "{b25:?}");
        let b50 = Barbell::for_load(50.0, 0.6).unwrap();
        assert!((b50.inertia_kg_m2 - 0.4398).abs() < 1e-4, "{b50:?}");
        let b10 = Barbell::for_load(10.0, 0.6).unwrap();
        assert!((b10.inertia_kg_m2 - 0.5 * 10.0 * 0.025 * 0.025).abs() < 1e-12);
        assert!(Barbell::for_load(0.0, 0.6).is_none());
    }
}
