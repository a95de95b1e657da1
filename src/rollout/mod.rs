//! One rollout: steps a clone of a model's world with a fixed time step, applies the drive's
//! (or a controller's) torques, measures the force plate, records every step and asks its
//! protocol for the events (toe-off, landing, standing) and failures (no take-off, fall,
//! divergence) of docs/model.md §8.
//!
//! A rollout's parts: its state (`State`: what changes from step to step, and what a hold
//! snapshot or a batch clones), its protocol's detectors (`Detectors`), its record (`Record`)
//! and its scratch (the physics pipeline).
//!
//! The per-step path ([`Rollout::step`]) allocates nothing: the record is preallocated and
//! everything else lives on the stack. The record is sized to what the rollout can need
//! ([`record_capacity`]); a push-off or flight longer than that grows it in the step that
//! fills it (amortised doubling).

mod batch;
mod control;
mod detect;
mod free_flight;
mod measure;
mod options;
mod protocol;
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
pub use control::{ControlInput, Controller};
pub use options::{Drive, RolloutOptions, StepPhase};
pub use protocol::{
    ballistic_rise_m, xcom_x, Phase, Protocol, Standing, StopAt, MEASURED_FLIGHT_S,
};
pub use record::{
    record_capacity, ConstraintErrors, Divergence, Landing, Outcome, Pose, RolloutResult, Sample,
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

impl Kinematics {
    const ZERO: Kinematics = Kinematics {
        angle: [0.0; 3],
        omega: [0.0; 3],
        com: [0.0; 2],
        com_v: [0.0; 2],
        hip_vy: 0.0,
        barbell_vy: None,
        upper_sin: 1.0,
        finite: true,
        max_speed: 0.0,
    };
}

/// What a rollout carries from one step to the next: the clock, the kinematics, the
/// generators' state, the start measurements, the toe slot and the largest errors seen. A
/// [`HoldSnapshot`] (and each copy of a [`BatchSnapshot`]) clones it at the end of the hold.
#[derive(Clone)]
struct State {
    /// Steps taken.
    steps: usize,
    /// Current time, s.
    t: f64,
    kin: Kinematics,
    /// COM height at the start, m.
    start_com_y: f64,
    /// Height of the bar point at the start, m ([`Rollout::bar_point_y`]).
    start_bar_y: f64,
    /// Whether the toe is still held by its slot (until toe-off).
    slot_attached: bool,
    /// The anatomical range the flight limit torques keep (fixed at toe-off), rad.
    flight_range: [[f64; 2]; 3],
    /// Anatomical limits broken during the push-off, as bits.
    limit_flags: u8,
    constraint: ConstraintErrors,
    /// The generators' changing state (tendons, docs/model.md §18).
    actuators: crate::actuators::ActuatorState,
    /// The Hunt–Crossley contact's forces of the current state (the next step applies
    /// them), with that contact.
    contact: crate::model::contact::ContactForces,
    /// The contact's friction anchors.
    contact_memory: crate::model::contact::ContactMemory,
}

impl State {
    fn new() -> State {
        State {
            steps: 0,
            t: 0.0,
            kin: Kinematics::ZERO,
            start_com_y: 0.0,
            start_bar_y: 0.0,
            slot_attached: true,
            flight_range: [[0.0, 2.0 * PI], [0.0, 2.0 * PI], [-PI, PI]],
            limit_flags: 0,
            constraint: ConstraintErrors::default(),
            actuators: Default::default(),
            contact: Default::default(),
            contact_memory: Default::default(),
        }
    }
}

/// The state of the protocol's event detectors. Nothing in it is set during the hold (every
/// event waits for its end), so a rollout continued from a hold snapshot starts it afresh
/// ([`Protocol::start`]).
#[derive(Debug, Clone, Copy, Default)]
struct Detectors {
    toe_off: Option<usize>,
    toe_off_candidate: Option<usize>,
    /// The contact force the events saw at the candidate's row, N.
    candidate_grf_y: f64,
    /// The contact force the events saw at the row before the candidate's (at or above the
    /// threshold, or the candidate would have started there), N.
    candidate_before_grf_y: f64,
    /// The contact force the events saw at the last row after the hold, N (0 before any).
    previous_grf_y: f64,
    /// The interpolated take-off state ([`RolloutResult::take_off`]).
    take_off: Option<Sample>,
    landing: Option<usize>,
    landed_on: Option<Landing>,
    outcome: Option<Outcome>,
    divergence: Option<Divergence>,
    /// Limits broken inside the current toe-off candidate's confirmation window.
    pending_limit_flags: u8,
    /// Height of the bar point in upright standing, in the world, m ([`Protocol::Lift`]).
    standing_bar_y: f64,
    closest_to_standing: Option<(usize, f64)>,
}

/// What a rollout records: one sample per step, and the body poses when asked for.
#[derive(Clone, Default)]
struct Record {
    samples: Vec<Sample>,
    /// Body poses, one per sample, when [`Rollout::record_poses`] asked for them (empty
    /// otherwise).
    poses: Vec<Pose>,
}

/// What a rollout only reuses: rapier's pipeline (its buffers kept from step to step).
struct Scratch {
    pipeline: PhysicsPipeline,
}

/// One rollout (what changes while it runs), over an immutable [`Model`].
pub struct Rollout<'m> {
    model: &'m Model,
    /// Where the model's parts are in `world`: the model's own placement, or its copy's in a
    /// batch ([`BatchSnapshot`]).
    place: &'m Placement,
    /// The world being stepped (a clone of the model's).
    pub world: Box<World>,
    options: RolloutOptions,
    /// Length of the protocol's hold, s.
    hold_s: f64,
    state: State,
    events: Detectors,
    record: Record,
    scratch: Scratch,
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
            options,
            hold_s: options.protocol.hold_s(&model.scene),
            state: State::new(),
            events: Detectors::default(),
            record: Record {
                samples: Vec::with_capacity(record_capacity(model, options.protocol)),
                poses: Vec::new(),
            },
            scratch: Scratch {
                pipeline: PhysicsPipeline::new(),
            },
        }
    }

    /// Measures the start: the kinematics, the generators' state, the start COM and bar
    /// point heights, and the protocol's detectors.
    fn start_here(&mut self) {
        self.state.kin = self.kinematics();
        let angle = &self.state.kin.angle;
        self.state.actuators = self.model.generators.start_state(angle);
        self.state.start_com_y = self.state.kin.com[1];
        self.state.start_bar_y = self.bar_point_y();
        self.update_contact();
        self.events = self.options.protocol.start(self);
    }

    /// With the Hunt–Crossley contact, its forces of the current state (what the next
    /// pipeline step applies, and at a step's end the force the events see).
    fn update_contact(&mut self) {
        if let Some(sites) = &self.place.contact_sites {
            // Held over one pipeline step: the time step over the force updates.
            let dt = float(self.model.params.dt);
            self.state.contact = sites.forces(&self.world, dt, &mut self.state.contact_memory);
        }
    }

    /// Whether time `t` (s) lies inside the protocol's hold.
    fn in_hold(&self, t: f64) -> bool {
        t < self.hold_s - 1e-12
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
        self.record.poses = Vec::with_capacity(self.model.max_steps + 1);
        self
    }

    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.state.steps
    }

    /// Current time, s.
    pub fn t(&self) -> f64 {
        self.state.t
    }

    /// The record so far, one row per step.
    pub fn record(&self) -> &[Sample] {
        &self.record.samples
    }

    /// Rows the record holds before it must grow ([`record_capacity`] at the start).
    pub fn record_rows_reserved(&self) -> usize {
        self.record.samples.capacity()
    }

    /// The body poses so far, one per row of the record, when [`Rollout::record_poses`]
    /// asked for them (empty otherwise).
    pub fn poses(&self) -> &[Pose] {
        &self.record.poses
    }

    /// The protocol's phase at the current time.
    pub fn phase(&self) -> Phase {
        self.options.protocol.phase(self)
    }

    /// The torque generators' state after the last step: each tendon's contractile angle,
    /// velocity, stretch and torque (docs/model.md §18).
    pub fn actuators(&self) -> &crate::actuators::ActuatorState {
        &self.state.actuators
    }

    /// The last row of the record: the state at the end of the last step, and the joint
    /// torques, activations and ground reaction that acted during it (`None` before the
    /// first step).
    pub fn latest(&self) -> Option<&Sample> {
        self.record.samples.last()
    }

    /// The toe-off row (docs/model.md §8.3), once toe-off is detected and confirmed: its
    /// time, s, and its COM velocity, m/s, give the jump height v² / (2 g).
    pub fn toe_off(&self) -> Option<&Sample> {
        if let Some(s) = &self.events.take_off {
            return Some(s);
        }
        self.events.toe_off.map(|i| &self.record.samples[i])
    }

    /// How the rollout ended, or `None` while it still runs.
    pub fn outcome(&self) -> Option<Outcome> {
        self.events.outcome
    }

    /// Steps until the rollout ends and returns its result.
    pub fn run(mut self) -> RolloutResult {
        while self.step() {}
        self.finish()
    }

    /// Steps with `controller`'s torques ([`Rollout::step_with`]) until the rollout ends and
    /// returns its result.
    pub fn run_with(mut self, controller: &mut dyn Controller) -> RolloutResult {
        while self.step_with(controller) {}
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
            if self.state.limit_flags & bit != 0 {
                limit_violations.push(text.to_string());
            }
        }
        let scene = &self.model.scene;
        let e = self.events;
        RolloutResult {
            divergence: e.divergence,
            outcome: e.outcome.unwrap_or(if e.toe_off.is_some() {
                Outcome::Jumped
            } else {
                Outcome::NoTakeoff
            }),
            record: self.record.samples,
            poses: self.record.poses,
            toe_off: e.toe_off,
            take_off: e.take_off,
            landing: e.landing,
            landed_on: e.landed_on,
            limit_violations,
            constraint: self.state.constraint,
            steps: self.state.steps,
            dt: scene.integration.dt_s,
            hold_s: self.hold_s,
            activation_clock: scene.activation.clock,
            total_mass_kg: self.model.total_mass_kg,
            gravity_m_s2: scene.gravity_m_s2,
            closest_to_standing: e.closest_to_standing,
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
