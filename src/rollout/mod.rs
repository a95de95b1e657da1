//! One rollout: steps a clone of a model's world with a fixed time step, applies the hold
//! and generator torques, measures the force plate, records every step and detects the
//! events (toe-off, landing) and failures (no take-off, fall, divergence) of docs/model.md §8.
//!
//! The per-step path ([`Rollout::step`]) allocates nothing: the record is preallocated and
//! everything else lives on the stack. The record is sized to what the rollout can need
//! ([`record_capacity`]); a push-off or flight longer than that grows it in the step that
//! fills it (amortised doubling).

mod batch;
mod free_flight;
mod measure;
mod options;
mod record;
mod snapshot;
mod step;
mod toe_off;

use std::f64::consts::PI;

use crate::engine::float;
use crate::engine::rapier::prelude::*;

use crate::model::{Model, Placement, World};
use crate::scene::Scene;

pub use batch::{BatchError, BatchSnapshot};
pub use options::{Drive, RolloutOptions, Standing, StepPhase, StopAt};
pub use record::{
    record_capacity, ConstraintErrors, Divergence, Outcome, Pose, RolloutResult, Sample,
    MAX_TOE_LINKS, RECORD_FLIGHT_S, RECORD_PUSH_OFF_S,
};
pub use snapshot::{HoldSnapshot, SnapshotError};
pub use step::MAX_SPEED_M_S;
pub use toe_off::FLIGHT_LOWER_LIMIT_RAD;
use toe_off::{ANKLE_ABOVE, ANKLE_BELOW, HIP_OVER_PI, KNEE_OVER_PI};

/// Kinematics of the model at one instant.
#[derive(Debug, Clone, Copy)]
struct Kinematics {
    angle: [f64; 3],
    omega: [f64; 3],
    com: [f64; 2],
    com_v: [f64; 2],
    hip_vy: f64,
    barbell_vy: Option<f64>,
    /// Sine of the upper body's angle: positive while it points above horizontal.
    upper_sin: f64,
    finite: bool,
    max_speed: f64,
}

/// The state of one rollout (what changes while it runs), over an immutable [`Model`].
pub struct Rollout<'m> {
    model: &'m Model,
    /// Where the model's parts are in `world`: the model's own placement, or its copy's in a
    /// batch ([`BatchSnapshot`]).
    place: &'m Placement,
    /// The world being stepped (a clone of the model's).
    pub world: Box<World>,
    pipeline: PhysicsPipeline,
    options: RolloutOptions,
    /// Steps taken.
    pub steps: usize,
    /// Current time, s.
    pub t: f64,
    /// The record, one row per step.
    pub record: Vec<Sample>,
    /// Body poses, one per row of the record, when [`Rollout::record_poses`] asked for them
    /// (empty otherwise).
    pub poses: Vec<Pose>,
    kin: Kinematics,
    start_com_y: f64,
    toe_off: Option<usize>,
    toe_off_candidate: Option<usize>,
    landing: Option<usize>,
    outcome: Option<Outcome>,
    divergence: Option<Divergence>,
    limit_flags: u8,
    /// Limits broken inside the current toe-off candidate's confirmation window.
    pending_limit_flags: u8,
    constraint: ConstraintErrors,
    slot_attached: bool,
    flight_range: [[f64; 2]; 3],
    /// Height of the bar point in upright standing, in the world, m (`StopAt::Standing`).
    standing_bar_y: f64,
    closest_to_standing: Option<(usize, f64)>,
    /// The generators' changing state (tendons, docs/model.md §18).
    actuators: crate::actuators::ActuatorState,
}

/// Rollouts started in this process.
static STARTED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// How many rollouts this process has started so far, on every thread (an independent count
/// for checking a search's accounting of the simulations it ran). A rollout continued from a
/// hold snapshot counts; simulating the hold of a snapshot does not.
pub fn rollouts_started() -> usize {
    STARTED.load(std::sync::atomic::Ordering::Relaxed)
}

impl<'m> Rollout<'m> {
    /// A rollout at t = 0 on a fresh clone of the model's world.
    pub fn new(model: &'m Model, options: RolloutOptions) -> Self {
        STARTED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let mut r = Rollout::bare(
            model,
            options,
            &model.placement,
            Box::new(model.world.clone()),
        );
        r.start_here();
        r
    }

    /// A rollout of `model` whose parts are at `place` in `world`, with nothing measured yet
    /// (not counted by [`rollouts_started`]).
    fn bare(
        model: &'m Model,
        options: RolloutOptions,
        place: &'m Placement,
        world: Box<World>,
    ) -> Self {
        Rollout {
            model,
            place,
            world,
            pipeline: PhysicsPipeline::new(),
            options,
            steps: 0,
            t: 0.0,
            record: Vec::with_capacity(record_capacity(model, options.stop)),
            poses: Vec::new(),
            kin: Kinematics {
                angle: [0.0; 3],
                omega: [0.0; 3],
                com: [0.0; 2],
                com_v: [0.0; 2],
                hip_vy: 0.0,
                barbell_vy: None,
                upper_sin: 1.0,
                finite: true,
                max_speed: 0.0,
            },
            start_com_y: 0.0,
            toe_off: None,
            toe_off_candidate: None,
            landing: None,
            outcome: None,
            divergence: None,
            limit_flags: 0,
            pending_limit_flags: 0,
            constraint: ConstraintErrors::default(),
            slot_attached: true,
            flight_range: [[0.0, 2.0 * PI], [0.0, 2.0 * PI], [-PI, PI]],
            standing_bar_y: 0.0,
            closest_to_standing: None,
            actuators: Default::default(),
        }
    }

    /// Measures the start: the kinematics, the generators' state, the start COM height and
    /// (`StopAt::Standing`) the standing bar height.
    fn start_here(&mut self) {
        self.kin = self.kinematics();
        self.actuators = self.model.generators.start_state(&self.kin.angle);
        self.start_com_y = self.kin.com[1];
        if let StopAt::Standing(_) = self.options.stop {
            self.standing_bar_y = self.bar_point_y() + standing_rise(&self.model.scene);
        }
    }

    /// Height of the bar point: the barbell's centre, or the hip joint without a barbell, m.
    fn bar_point_y(&self) -> f64 {
        let upper = &self.world.bodies[self.place.handles.upper_body];
        match self.model.barbell_local {
            Some(p) => float((upper.position() * p).y),
            None => float(upper.translation().y),
        }
    }

    /// Also record the body poses at every step (for drawing the model), into a buffer
    /// allocated here for the whole rollout, so that the steps still allocate nothing.
    pub fn record_poses(mut self) -> Self {
        self.poses = Vec::with_capacity(self.model.max_steps + 1);
        self
    }

    /// The torque generators' state after the last step: each tendon's contractile angle,
    /// velocity, stretch and torque (docs/model.md §18).
    pub fn actuators(&self) -> &crate::actuators::ActuatorState {
        &self.actuators
    }

    /// torques, activations and ground reaction that acted during it (`None` before the
    /// first step).
    pub fn latest(&self) -> Option<&Sample> {
        self.record.last()
    }

    /// The toe-off row (docs/model.md §8.3), once toe-off is detected and confirmed: its
    /// time, s, and its COM velocity, m/s, give the jump height v² / (2 g).
    pub fn toe_off(&self) -> Option<&Sample> {
        self.toe_off.map(|i| &self.record[i])
    }

    /// How the rollout ended, or `None` while it still runs.
    pub fn outcome(&self) -> Option<Outcome> {
        self.outcome
    }

    /// Steps until the rollout ends and returns its result.
    pub fn run(mut self) -> RolloutResult {
        while self.step() {}
        self.finish()
    }

    /// The result so far (ends the rollout).
    pub fn finish(self) -> RolloutResult {
        let mut limit_violations = Vec::new();
        for (bit, text) in [
            (HIP_OVER_PI, "hip > 180 deg"),
            (KNEE_OVER_PI, "knee > 180 deg"),
            (ANKLE_BELOW, "ankle < -40 deg"),
            (ANKLE_ABOVE, "ankle > 40 deg"),
        ] {
            if self.limit_flags & bit != 0 {
                limit_violations.push(text.to_string());
            }
        }
        let scene = &self.model.scene;
        RolloutResult {
            divergence: self.divergence,
            outcome: self.outcome.unwrap_or(if self.toe_off.is_some() {
                Outcome::Jumped
            } else {
                Outcome::NoTakeoff
            }),
            record: self.record,
            poses: self.poses,
            toe_off: self.toe_off,
            landing: self.landing,
            limit_violations,
            constraint: self.constraint,
            steps: self.steps,
            dt: scene.integration.dt_s,
            hold_s: scene.hold_s,
            activation_clock: scene.activation.clock,
            total_mass_kg: self.model.total_mass_kg,
            gravity_m_s2: scene.gravity_m_s2,
            closest_to_standing: self.closest_to_standing,
        }
    }
}

/// How much higher the bar point (the barbell's centre, or the hip) is in upright standing
/// (hip = knee = pi, ankle 0, sole flat: every segment vertical above the ankle) than in the
/// scene's start posture, m.
pub fn standing_rise(scene: &Scene) -> f64 {
    let s = &scene.subject;
    let d = scene.barbell.map_or(0.0, |b| b.distance_from_hip_m);
    let upright = s.foot.ankle[1] + s.shanks.length_m + s.thighs.length_m + d;
    let p = crate::model::start_pose(scene);
    upright - (p.hip.y + d * p.phi_upper.sin())
}

/// Runs one rollout of a model, recording the body poses as well (for drawing it).
pub fn simulate_with_poses(model: &Model, options: RolloutOptions) -> RolloutResult {
    Rollout::new(model, options).record_poses().run()
}

/// Runs one rollout of a model.
pub fn simulate(model: &Model, options: RolloutOptions) -> RolloutResult {
    Rollout::new(model, options).run()
}
