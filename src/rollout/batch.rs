//! Several rollouts stepped in one world: one rapier pipeline step advances every copy of the
//! model, so that the pipeline's per-world work (island staging, narrow-phase bookkeeping,
//! the sets) is shared. Each copy's parts collide only with the shared ground, so each copy
//! is an island of its own and steps exactly as it would alone (`tests/it/bench.rs` checks every
//! row of every rollout against single rollouts).
//!
//! A [`BatchSnapshot`] holds `copies` copies of a model at the end of its hold (the hold
//! stepped once for all of them, as [`HoldSnapshot`] does for one); [`BatchSnapshot::run`]
//! continues up to that many models built from the same scene with other activation timings,
//! in lock-step, each retired (its bodies disabled) when it ends.

use crate::engine::rapier::prelude::*;
use crate::model::{Model, Placement, World};

use super::options::RolloutOptions;
use super::protocol::Protocol;
use super::record::RolloutResult;
use super::snapshot::{HoldSnapshot, SnapshotError};
use super::step::Applied;
use super::Rollout;

/// `copies` copies of a model at the end of its hold, in one world.
#[derive(Clone)]
pub struct BatchSnapshot {
    world: World,
    places: Vec<Placement>,
    /// Each copy's state at the end of the hold (its world left empty: `world` holds them
    /// all).
    holds: Vec<HoldSnapshot>,
}

/// Why a model cannot be batched.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BatchError {
    /// Its world cannot hold copies of it ([`World::with_copies`]: multibody joints or a
    /// compliant plate).
    NotCopyable,
    /// No copies asked for.
    NoCopies,
    /// The hold could not be simulated (or the model does not match the snapshot).
    Snapshot(SnapshotError),
}

impl std::fmt::Display for BatchError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BatchError::NotCopyable => write!(
                f,
                "this model cannot be batched (multibody joints or a compliant plate)"
            ),
            BatchError::NoCopies => write!(f, "a batch needs at least one copy"),
            BatchError::Snapshot(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for BatchError {}

/// Steps every running member of a batch once, in one pipeline step of `world`; a member
/// that ends is retired: its bodies and toe slot are disabled, so that they no longer cost
/// anything. Returns false once no member runs.
/// `applied` is the caller's buffer (so that the steps allocate nothing).
fn step_members(
    world: &mut Box<World>,
    pipeline: &mut PhysicsPipeline,
    members: &mut [Rollout<'_>],
    applied: &mut Vec<Option<Applied>>,
) -> bool {
    applied.clear();
    for m in members.iter_mut() {
        if m.events.outcome.is_some() {
            applied.push(None);
            continue;
        }
        std::mem::swap(world, &mut m.world);
        applied.push(Some(m.apply_torques(None, &mut |_| {})));
        std::mem::swap(world, &mut m.world);
    }
    let Some(first) = members.iter().find(|m| m.events.outcome.is_none()) else {
        return false;
    };
    let model = first.model;
    world.step(pipeline, model);
    for _ in 1..model.pipeline_steps {
        for (m, a) in members.iter_mut().zip(applied.iter_mut()) {
            let Some(a) = a else { continue };
            std::mem::swap(world, &mut m.world);
            m.next_force_update(a);
            std::mem::swap(world, &mut m.world);
        }
        world.step(pipeline, model);
    }
    for (m, a) in members.iter_mut().zip(applied.iter()) {
        let Some(a) = *a else { continue };
        std::mem::swap(world, &mut m.world);
        let running = m.after_physics(a, |_| {});
        std::mem::swap(world, &mut m.world);
        if !running {
            retire(world, m.place);
        }
    }
    true
}

/// Takes the copy at `place` out of the simulation of a shared world: its bodies and its toe
/// slot disabled.
fn retire(world: &mut World, place: &Placement) {
    let h = &place.handles;
    for &b in &h.segments {
        if let Some(rb) = world.bodies.get_mut(b) {
            rb.set_enabled(false);
        }
    }
    if let Some(j) = world.impulse_joints.get_mut(h.toe_slot, false) {
        j.data.set_enabled(false);
    }
}

impl BatchSnapshot {
    /// Builds `copies` copies of `model` in one world and steps their hold once (generator
    /// torques, as [`HoldSnapshot::new`]).
    pub fn new(model: &Model, copies: usize) -> Result<BatchSnapshot, BatchError> {
        if copies == 0 {
            return Err(BatchError::NoCopies);
        }
        let (world, places) = World::with_copies(model, copies).ok_or(BatchError::NotCopyable)?;
        let mut world = Box::new(world);
        let options = HoldSnapshot::hold_options();
        let mut members: Vec<Rollout<'_>> = Vec::with_capacity(copies);
        for place in &places {
            let empty = Box::new(World::empty());
            let mut r = Rollout::bare(model, options, place, empty);
            std::mem::swap(&mut world, &mut r.world);
            r.start_here();
            std::mem::swap(&mut world, &mut r.world);
            members.push(r);
        }
        let mut pipeline = PhysicsPipeline::new();
        let mut applied = Vec::with_capacity(copies);
        while members[0].in_hold(members[0].state.t) {
            step_members(&mut world, &mut pipeline, &mut members, &mut applied);
            if let Some(ended) = members.iter().find_map(|m| m.events.outcome) {
                return Err(BatchError::Snapshot(SnapshotError::HoldEnded(ended)));
            }
        }
        let holds = members
            .into_iter()
            // Each member's own world is empty: `world` holds every copy.
            .map(HoldSnapshot::of)
            .collect();
        Ok(BatchSnapshot {
            world: *world,
            places,
            holds,
        })
    }

    /// Steps the snapshot covers (the hold), and its time, s (as [`HoldSnapshot::steps`]).
    pub fn steps(&self) -> (usize, f64) {
        self.holds[0].steps()
    }

    /// How many rollouts one [`BatchSnapshot::run`] can take.
    pub fn copies(&self) -> usize {
        self.places.len()
    }

    /// Runs one rollout of each model (at most [`BatchSnapshot::copies`]; all built from the
    /// snapshot's scene with any activation timings) from the end of the hold, in one world,
    /// and returns their results in order: the same as
    /// `HoldSnapshot::new(model)?.rollout(models[i], options)?.run()` for each, bit for bit.
    /// Copies beyond `models.len()` are retired at once. [`Protocol::Lift`] is refused (as
    /// `Drive::Passive`): its standing height is measured from a single world.
    pub fn run(
        &self,
        models: &[&Model],
        options: RolloutOptions,
    ) -> Result<Vec<RolloutResult>, BatchError> {
        if models.len() > self.copies() || matches!(options.protocol, Protocol::Lift(_)) {
            return Err(BatchError::Snapshot(SnapshotError::OtherScene));
        }
        let mut world = Box::new(self.world.clone());
        let mut members = Vec::with_capacity(models.len());
        for (i, model) in models.iter().enumerate() {
            let place = &self.places[i];
            let r = self.holds[i]
                .continue_in(model, options, place, Box::new(World::empty()), false)
                .map_err(BatchError::Snapshot)?;
            members.push(r);
        }
        super::STARTED.fetch_add(members.len(), std::sync::atomic::Ordering::Relaxed);
        // Unused copies: taken out before the first step.
        for place in &self.places[models.len()..] {
            retire(&mut world, place);
        }
        let mut pipeline = PhysicsPipeline::new();
        let mut applied = Vec::with_capacity(members.len());
        while step_members(&mut world, &mut pipeline, &mut members, &mut applied) {}
        Ok(members.into_iter().map(Rollout::finish).collect())
    }
}
