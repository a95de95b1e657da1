//! What a rollout records and returns: the per-step samples, body poses, the outcome and
//! the result, and how much record a rollout preallocates.

use crate::engine::float;
use crate::engine::rapier::prelude::*;
use crate::model::Model;
use crate::scene::{ActivationClock, Joints};

use super::protocol::Protocol;
#[cfg(doc)]
use super::protocol::StopAt;
use super::Rollout;

/// One row of the record: the state at the end of a step, and the torques, activations and
/// ground reaction that acted during it. SI units, rad.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sample {
    /// Time at the end of the step, s.
    pub t: f64,
    /// Joint angles (hip, knee, ankle), rad.
    pub angle: [f64; 3],
    /// Joint angular velocities, rad/s (positive = extension / plantar flexion).
    pub omega: [f64; 3],
    /// Generator activations during the step (0 in the hold when torques are holding).
    pub act: [f64; 3],
    /// Joint torques applied during the step, N m (holding or generator torques).
    pub torque: [f64; 3],
    /// Joint powers T * omega, W.
    pub power: [f64; 3],
    /// Horizontal ground reaction force on the body (contact friction plus the toe slot), N.
    pub grf_x: f64,
    /// Vertical ground reaction force on the body, N.
    pub grf_y: f64,
    /// System centre of mass (body + barbell), m.
    pub com: [f64; 2],
    /// System centre-of-mass velocity, m/s.
    pub com_v: [f64; 2],
    /// Vertical velocity of the hip joint centre, m/s.
    pub hip_vy: f64,
    /// Vertical velocity of the barbell, m/s (`None` without a barbell).
    pub barbell_vy: Option<f64>,
    /// Global power: vertical GRF times COM vertical velocity, W.
    pub global_power: f64,
    /// Centre of pressure on the plate (x), m; `None` when nothing presses on it.
    pub cop_x: Option<f64>,
}

impl Sample {
    /// The row a fraction `alpha` (0 to 1) of the way from `a` to `b`, every quantity
    /// linearly interpolated: the state between two steps' ends.
    pub fn lerp(a: &Sample, b: &Sample, alpha: f64) -> Sample {
        let l = |x: f64, y: f64| x + (y - x) * alpha;
        let l3 = |x: [f64; 3], y: [f64; 3]| [l(x[0], y[0]), l(x[1], y[1]), l(x[2], y[2])];
        let l2 = |x: [f64; 2], y: [f64; 2]| [l(x[0], y[0]), l(x[1], y[1])];
        let lo = |x: Option<f64>, y: Option<f64>| match (x, y) {
            (Some(x), Some(y)) => Some(l(x, y)),
            _ => y,
        };
        Sample {
            t: l(a.t, b.t),
            angle: l3(a.angle, b.angle),
            omega: l3(a.omega, b.omega),
            act: l3(a.act, b.act),
            torque: l3(a.torque, b.torque),
            power: l3(a.power, b.power),
            grf_x: l(a.grf_x, b.grf_x),
            grf_y: l(a.grf_y, b.grf_y),
            com: l2(a.com, b.com),
            com_v: l2(a.com_v, b.com_v),
            hip_vy: l(a.hip_vy, b.hip_vy),
            barbell_vy: lo(a.barbell_vy, b.barbell_vy),
            global_power: l(a.global_power, b.global_power),
            cop_x: lo(a.cop_x, b.cop_x),
        }
    }
}

/// Most toe links a [`Pose`] holds (the scene allows 1 to 20).
pub const MAX_TOE_LINKS: usize = 20;

/// Where the model's bodies are at the end of a step, for drawing it: each body's frame
/// origin (x, y, m) and rotation (rad) as `[x, y, angle]`, in f32 (plenty for a figure).
/// Recorded only on request ([`Rollout::record_poses`]), in a buffer allocated up front.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Foot, shanks, thighs and upper body (frames as in [`crate::model`]).
    pub segments: [[f32; 3]; 4],
    /// Toe links, ball to tip; the first `toe_links` are used.
    pub toe: [[f32; 3]; MAX_TOE_LINKS],
    /// Number of toe links.
    pub toe_links: u8,
    /// Height of the force plate's top, m (0 unless the plate is compliant).
    pub plate_top_y: f32,
}

/// How a rollout ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Left the ground: toe-off was detected.
    Jumped,
    /// Reached the end time without leaving the ground.
    NoTakeoff,
    /// Collapsed before toe-off: the COM below half its start height, the upper body past
    /// horizontal, a part of the body above the feet on the ground, or the plate unloading
    /// while the COM moves down (the body falling off its feet, not a take-off).
    Fell,
    /// The state became non-finite or a velocity exploded.
    Diverged,
    /// Reached standing without a flight phase ([`Protocol::Lift`] only).
    Stood,
}

impl Outcome {
    /// The name used in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Jumped => "jumped",
            Outcome::NoTakeoff => "no_takeoff",
            Outcome::Fell => "fell",
            Outcome::Diverged => "diverged",
            Outcome::Stood => "stood",
        }
    }
}

/// What met the ground first after a flight (docs/model.md §3.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Landing {
    /// The feet: the vertical GRF back over the toe-off threshold, the COM falling.
    Feet,
    /// Another part of the body (a shank, thigh, the upper body or the barbell) touched the
    /// floor or the plate before the feet did: the flight's figures do not apply.
    Fell,
}

impl Landing {
    /// The name used in outputs.
    pub fn name(self) -> &'static str {
        match self {
            Landing::Feet => "feet",
            Landing::Fell => "fell",
        }
    }
}

/// Where a diverged rollout blew up: the first step whose state failed the check.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Divergence {
    /// Simulated time of that step, s.
    pub t_s: f64,
    /// The body whose state failed ("foot", "shanks", "thighs", "upper_body", "toe link N"
    /// as "toe"), or "ground reaction" for the GRF.
    pub body: &'static str,
    /// What failed: "position not finite", "velocity not finite", "angular velocity not
    /// finite", "speed over 100 m/s", "vertical GRF not finite".
    pub quantity: &'static str,
    /// The offending value (the speed in m/s, or the non-finite value).
    pub value: f64,
}

/// Largest constraint errors seen during a rollout.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ConstraintErrors {
    /// Largest gap between the two anchors of hip, knee, ankle, m.
    pub main_joint_gap_m: Joints<f64>,
    /// Largest gap at the ball (foot - first toe link), m.
    pub ball_gap_m: f64,
    /// Largest gap at the joints inside the toe, m.
    pub toe_gap_m: f64,
    /// Largest bend of any toe joint from straight, rad.
    pub toe_bend_rad: f64,
}

/// What a finished rollout produced.
#[derive(Debug, Clone)]
pub struct RolloutResult {
    /// How it ended.
    pub outcome: Outcome,
    /// Where it diverged, if it did.
    pub divergence: Option<Divergence>,
    /// The per-step record.
    pub record: Vec<Sample>,
    /// Body poses, one per row of `record`, if they were recorded (else empty).
    pub poses: Vec<Pose>,
    /// Index in `record` of the toe-off row.
    pub toe_off: Option<usize>,
    /// The state at toe-off interpolated inside the step where the contact force crossed
    /// the threshold (with the Hunt–Crossley contact, whose force is a function of the
    /// state; docs/model.md §8.3). `None` otherwise: the toe-off row is the take-off state.
    pub take_off: Option<Sample>,
    /// Index in `record` of the landing row.
    pub landing: Option<usize>,
    /// What landed at that row: the feet, or another part of the body.
    pub landed_on: Option<Landing>,
    /// Anatomical limits broken during the push-off (docs/model.md §8.7), e.g. "knee > 180 deg".
    pub limit_violations: Vec<String>,
    /// Largest constraint errors.
    pub constraint: ConstraintErrors,
    /// Steps taken.
    pub steps: usize,
    /// Time step, s.
    pub dt: f64,
    /// End of the protocol's hold ([`Protocol::hold_s`]), s.
    pub hold_s: f64,
    /// Origin of the activation clock the run used.
    pub activation_clock: ActivationClock,
    /// Total mass, kg.
    pub total_mass_kg: f64,
    /// Gravity, m/s^2.
    pub gravity_m_s2: f64,
    /// [`Protocol::Lift`] only: the lift's row closest to standing and its
    /// [`Standing::deviation`](super::Standing::deviation) (0 when the lift reached standing).
    pub closest_to_standing: Option<(usize, f64)>,
}

/// Push-off time preallocated in the record past the hold, s (toe-off comes well within it:
/// the searches' slowest timings leave the plate about 0.5 s after the hold).
pub const RECORD_PUSH_OFF_S: f64 = 1.0;

/// Flight time preallocated in the record after the push-off with [`StopAt::Landing`], s
/// (a 1 m jump flies 0.9 s).
pub const RECORD_FLIGHT_S: f64 = 1.0;

/// Rows preallocated in the record of a rollout of `protocol`: up to the hold plus
/// [`RECORD_PUSH_OFF_S`] for a squat jump to toe-off, plus [`RECORD_FLIGHT_S`] more to
/// landing, the whole end time with [`StopAt::End`] and for a lift (which may take its whole
/// end time); never more than the end time.
pub fn record_capacity(model: &Model, protocol: Protocol) -> usize {
    let i = &model.scene.integration;
    let span = protocol.record_span_s(&model.scene);
    ((span / i.dt_s).ceil() as usize).min(model.max_steps) + 1
}

impl Rollout<'_> {
    /// The poses of the model's bodies now.
    pub(super) fn pose(&self) -> Pose {
        let h = &self.place.handles;
        let b = &self.world.bodies;
        let frame = |handle: RigidBodyHandle| {
            let rb = &b[handle];
            let (p, r) = (rb.translation(), rb.rotation());
            [
                float(p.x) as f32,
                float(p.y) as f32,
                float(r.sin()).atan2(float(r.cos())) as f32,
            ]
        };
        let mut toe = [[0.0f32; 3]; MAX_TOE_LINKS];
        for (slot, &link) in toe.iter_mut().zip(&h.toe) {
            *slot = frame(link);
        }
        let plate_top_y = h.plate.map_or(0.0, |p| float(b[p].translation().y) as f32);
        Pose {
            segments: [
                frame(h.foot),
                frame(h.shanks),
                frame(h.thighs),
                frame(h.upper_body),
            ],
            toe,
            toe_links: h.toe.len().min(MAX_TOE_LINKS) as u8,
            plate_top_y,
        }
    }
}
