//! The scene format: condition, activation, contact, integration, bounds and targets.

use super::*;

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
    /// Initial activation level a0: a level from 0 to 1, or `Hold`, the level at which the
    /// generator holds the start posture (docs/model.md §7).
    pub initial: Initial,
    /// The level the ramp rises to, in (0, 1]: 1 (the default, not written) is a maximal
    /// effort; below 1 a submaximal one, as a heavy lift's knee and ankle may be
    /// (docs/model.md §7, §13).
    #[serde(
        default = "full_activation",
        skip_serializing_if = "is_full_activation"
    )]
    pub plateau: f64,
}

fn full_activation() -> f64 {
    1.0
}

fn is_full_activation(level: &f64) -> bool {
    *level == 1.0
}

/// A generator's initial activation level (docs/model.md §7): a number from 0 to 1, or
/// `Hold`, the level at which the generator at the start posture (ω = 0, Model B's
/// differential activation included) gives the joint's holding torque, so that the release
/// starts without a step in the torque. The model resolves `Hold` when it is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Initial {
    /// This level, 0..1.
    Level(f64),
    /// The level that holds the start posture.
    Hold,
}

impl Initial {
    /// The level, if it is a number (`None` for `Hold`).
    pub fn level(self) -> Option<f64> {
        match self {
            Initial::Level(a) => Some(a),
            Initial::Hold => None,
        }
    }
}

impl Serialize for Initial {
    fn serialize<Se: serde::Serializer>(&self, s: Se) -> std::result::Result<Se::Ok, Se::Error> {
        match self {
            Initial::Level(a) => s.serialize_f64(*a),
            Initial::Hold => s.serialize_unit_variant("Initial", 1, "Hold"),
        }
    }
}

impl<'de> Deserialize<'de> for Initial {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Initial, D::Error> {
        // Untagged, so that RON's bare `Hold` reaches us as its name.
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Repr {
            Level(f64),
            Word(String),
        }
        match Repr::deserialize(d) {
            Ok(Repr::Level(a)) => Ok(Initial::Level(a)),
            Ok(Repr::Word(w)) if w == "Hold" => Ok(Initial::Hold),
            Ok(Repr::Word(w)) => Err(serde::de::Error::custom(format!(
                "`{w}`: expected an activation level from 0 to 1 or `Hold`"
            ))),
            Err(_) => Err(serde::de::Error::custom(
                "expected an activation level from 0 to 1 or `Hold`",
            )),
        }
    }
}

/// Activation of the three generators.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActivationSettings {
    /// Clock origin.
    pub clock: ActivationClock,
    /// Per-joint ramps.
    pub timing: Joints<Ramp>,
    /// Falling activation after full activation (docs/model.md §18); `None`: none.
    #[serde(default)]
    pub fall: Option<Fall>,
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
    /// Hunt–Crossley forces between the sole's contact sites and a fixed plate, with the
    /// subject's `foot_contact` parameters (docs/model.md §3.7): a force law squatjump applies,
    /// not a contact rapier solves. The toe slot still holds the tip horizontally.
    HuntCrossley {
        /// How many times per time step the contact forces are evaluated: each is held over
        /// one pipeline step of dt / `force_updates`.
        force_updates: usize,
        /// rapier's substeps in each of those pipeline steps (in place of the scene's
        /// `integration.solver_iterations`).
        solver_iterations: usize,
    },
}

/// Most force updates of the Hunt–Crossley contact per time step.
pub const MAX_FORCE_UPDATES: usize = 16;

impl ContactModel {
    /// Whether this is the Hunt–Crossley contact.
    pub fn is_hunt_crossley(&self) -> bool {
        matches!(self, ContactModel::HuntCrossley { .. })
    }

    /// Pipeline steps per time step: the Hunt–Crossley contact's force updates, 1 otherwise.
    pub fn pipeline_steps(&self) -> usize {
        match self {
            ContactModel::HuntCrossley { force_updates, .. } => *force_updates,
            _ => 1,
        }
    }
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
    /// A series elastic tendon per generator (docs/model.md §18), replacing the subject's;
    /// `None`: the subject's tendons, if it has any ([`Scene::tendons`]).
    #[serde(default)]
    pub tendons: Option<Joints<Tendon>>,
    /// How the lab measured the athlete: with it, scores and reports compare the simulated
    /// values sampled and filtered so with the targets (docs/model.md §10.2); `None` (the
    /// default): the raw simulated values.
    #[serde(default)]
    pub measurement: Option<Measurement>,
    /// The half squat a lift starts from in the 1RM's posture mode (docs/model.md §13);
    /// `None` (the default): [`HalfSquatKnee::DEFAULT`], the knee at 90 ± 5 deg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_squat: Option<HalfSquatKnee>,
}

/// The knee of a half squat (docs/model.md §13): where the 1RM's posture mode looks for a
/// lift's start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HalfSquatKnee {
    /// The knee angle, deg.
    pub knee_deg: f64,
    /// How far the knee may be from it, deg.
    pub knee_tol_deg: f64,
}

impl HalfSquatKnee {
    /// The knee at 90 ± 5 deg.
    pub const DEFAULT: HalfSquatKnee = HalfSquatKnee {
        knee_deg: 90.0,
        knee_tol_deg: 5.0,
    };
}

/// A scene as written on disk.
pub type SceneFile = SceneOf<SubjectSource>;
/// A loaded, validated scene with its subject resolved.
pub type Scene = SceneOf<Subject>;

impl Scene {
    /// The half squat of the 1RM's posture mode: the scene's, else the knee at 90 ± 5 deg.
    pub fn half_squat(&self) -> HalfSquatKnee {
        self.half_squat.unwrap_or(HalfSquatKnee::DEFAULT)
    }

    /// The tendons the generators act through: the scene's own, else the subject's (`None`:
    /// none, the generators act at the joints).
    pub fn tendons(&self) -> Option<&Joints<Tendon>> {
        self.tendons.as_ref().or(self.subject.tendons.as_ref())
    }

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

/// How the lab measured the athlete (docs/model.md §10.2): the simulated kinematics and GRF
/// are sampled and filtered this way before any comparison with the targets. Every field has
/// the athlete's lab's value as its default, so `measurement: Some(())` is that lab.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Measurement {
    /// Motion capture: joint angles and angular velocities.
    pub kinematics: Sampling,
    /// Force plate: the vertical GRF.
    pub force: Sampling,
}

impl Default for Measurement {
    /// The athlete's lab: motion capture at 120 Hz, low-passed at 6 Hz by a zero-lag
    /// Butterworth filter of 4th order (a 2nd-order filter run forwards and backwards); the
    /// force plate at 960 Hz, unfiltered (the methods' 3 Hz for it is ambiguous).
    fn default() -> Measurement {
        Measurement {
            kinematics: Sampling {
                rate_hz: 120.0,
                cutoff_hz: Some(6.0),
                order: 2,
            },
            force: Sampling {
                rate_hz: 960.0,
                cutoff_hz: None,
                order: 2,
            },
        }
    }
}

/// A sampled, optionally low-passed channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sampling {
    /// Sample rate, Hz (at most the simulation's 1 / dt).
    pub rate_hz: f64,
    /// Cut-off of the Butterworth low-pass filter run forwards and backwards (zero lag), Hz;
    /// `None`: sampled only.
    pub cutoff_hz: Option<f64>,
    /// Order of the filter in one direction (the zero-lag result is of twice the order).
    pub order: usize,
}
