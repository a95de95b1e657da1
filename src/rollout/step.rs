//! One time step of a rollout: the torques (the drive's, or a controller's), rapier's
//! pipeline step, the record row, and the protocol's event detectors at its end.

use crate::engine::rapier::prelude::*;
use crate::engine::{float, real};

use super::control::{ControlInput, Controller};
use super::options::{Drive, StepPhase};
use super::protocol::StepEnd;
use super::record::Sample;
use super::Rollout;

/// What the torque phase of a step hands to the rest of it: the step's start time, s, and
/// the activations and joint torques (N m) it applied.
#[derive(Debug, Clone, Copy)]
pub(super) struct Applied {
    t0: f64,
    act: [f64; 3],
    torque: [f64; 3],
    /// Whether a controller set the torques (held over the step's force updates).
    controlled: bool,
    /// The Hunt–Crossley contact's horizontal and vertical force over the step (N) and its
    /// centre of pressure x (m), with that contact: while the step runs, the sums of the
    /// forces and of the normal force's moment about x = 0 (N m) over its force updates.
    contact: Option<ContactSum>,
}

/// The Hunt–Crossley forces applied over a step's force updates, summed.
#[derive(Debug, Clone, Copy, Default)]
struct ContactSum {
    /// Force updates summed.
    updates: usize,
    /// Horizontal and vertical force, N.
    force: [f64; 2],
    /// Normal force and its moment about x = 0 on the plate (N, N m), for the centre of
    /// pressure.
    normal_n: f64,
    moment_nm: f64,
}

impl ContactSum {
    fn add(&mut self, f: &crate::model::contact::ContactForces) {
        self.updates += 1;
        self.force[0] += f.total.x;
        self.force[1] += f.total.y;
        self.normal_n += f.normal_n;
        self.moment_nm += f.cop_x.map_or(0.0, |x| x * f.normal_n);
    }

    /// The mean over the updates: horizontal and vertical force (N), centre of pressure x (m).
    fn mean(&self) -> (f64, f64, Option<f64>) {
        let n = self.updates.max(1) as f64;
        let cop = (self.normal_n > 0.0).then(|| self.moment_nm / self.normal_n);
        (self.force[0] / n, self.force[1] / n, cop)
    }
}

/// A body faster than this has diverged, m/s.
pub const MAX_SPEED_M_S: f64 = 100.0;

impl Rollout<'_> {
    /// Holding torques of docs/model.md §7: the gravitational moments of everything above each joint
    /// (inverse statics of the current posture), N m.
    pub(super) fn holding_torques(&self) -> [f64; 3] {
        let h = &self.place.handles;
        let b = &self.world.bodies;
        let g = self.model.scene.gravity_m_s2;
        let moment =
            |rb: &RigidBody, x: f64| float(rb.mass()) * g * (float(rb.center_of_mass().x) - x);
        let (shanks, thighs, upper) = (&b[h.shanks], &b[h.thighs], &b[h.upper_body]);
        let hip_x = float(upper.translation().x);
        let knee_x = float(thighs.translation().x);
        let ankle_x = float(shanks.translation().x);
        let hip = moment(upper, hip_x);
        let knee = -(moment(upper, knee_x) + moment(thighs, knee_x));
        let ankle = moment(upper, ankle_x) + moment(thighs, ankle_x) + moment(shanks, ankle_x);
        [hip, knee, ankle]
    }

    /// Advances one time step. Returns false when the rollout has ended.
    pub fn step(&mut self) -> bool {
        self.step_inner(None, |_| {})
    }

    /// Advances one time step with `controller`'s joint torques instead of the drive's (the
    /// controller sees the drive's in [`ControlInput::drive_torques`], and may return them,
    /// scaled, added to or ignored). Returns false when the rollout has ended.
    pub fn step_with(&mut self, controller: &mut dyn Controller) -> bool {
        self.step_inner(Some(controller), |_| {})
    }

    /// [`Rollout::step`], calling `probe` at the boundaries between squatjump's own work and
    /// rapier's pipeline step (so that a test can tell whose allocations are whose).
    pub fn step_probed(&mut self, probe: impl FnMut(StepPhase)) -> bool {
        self.step_inner(None, probe)
    }

    /// [`Rollout::step_with`], calling `probe` as [`Rollout::step_probed`] does.
    pub fn step_with_probed(
        &mut self,
        controller: &mut dyn Controller,
        probe: impl FnMut(StepPhase),
    ) -> bool {
        self.step_inner(Some(controller), probe)
    }

    fn step_inner(
        &mut self,
        controller: Option<&mut dyn Controller>,
        mut probe: impl FnMut(StepPhase),
    ) -> bool {
        if self.events.outcome.is_some() {
            return false;
        }
        let mut applied = self.apply_torques(controller, &mut probe);
        probe(StepPhase::PhysicsStart);
        self.world.step(&mut self.scratch.pipeline, self.model);
        for _ in 1..self.model.pipeline_steps {
            self.next_force_update(&mut applied);
            self.world.step(&mut self.scratch.pipeline, self.model);
        }
        probe(StepPhase::PhysicsEnd);
        self.after_physics(applied, probe)
    }

    /// Between two pipeline steps of one time step (the Hunt–Crossley contact's force
    /// updates): the contact forces and the drive's torques of the state now (a controller's
    /// torques are held over the whole step), applied, and the forces summed into `applied`.
    /// The record keeps the torques and activations of the step's start.
    pub(super) fn next_force_update(&mut self, applied: &mut Applied) {
        self.update_contact();
        let torque = if applied.controlled {
            applied.torque
        } else {
            let updates = applied.contact.map_or(1, |c| c.updates);
            let dt = self.pipeline_dt();
            self.state.kin = self.kinematics();
            self.drive_for(applied.t0 + updates as f64 * dt, dt).1
        };
        self.set_joint_torques(torque);
        self.apply_contact(applied);
    }

    /// The drive's activations and torques for the first pipeline step of a step starting
    /// now (the whole step, but with the Hunt–Crossley contact's force updates).
    fn drive(&mut self) -> ([f64; 3], [f64; 3]) {
        let t0 = self.state.t;
        self.drive_for(t0, self.pipeline_dt())
    }

    /// The time one pipeline step covers, s: the time step over the force updates.
    fn pipeline_dt(&self) -> f64 {
        self.model.scene.integration.dt_s / self.model.pipeline_steps as f64
    }

    /// The drive's activations and torques from the state's kinematics, for `dt` (s) from
    /// time `t0` (s).
    fn drive_for(&mut self, t0: f64, dt: f64) -> ([f64; 3], [f64; 3]) {
        let model = self.model;
        match self.options.drive {
            Drive::Passive => ([0.0; 3], [0.0; 3]),
            Drive::Model if self.in_hold(t0) => {
                let hold = self.holding_torques();
                let s = &mut self.state;
                (model.generators).hold(&mut s.actuators, &s.kin.angle, &hold);
                ([0.0; 3], hold)
            }
            Drive::Model => {
                let s = &mut self.state;
                let (k, a) = (&s.kin, &mut s.actuators);
                let (act, mut torque) = (model.generators).drive(a, t0, dt, &k.angle, &k.omega);
                if !self.state.slot_attached {
                    let limit = self.flight_limit_torques();
                    for (t, l) in torque.iter_mut().zip(limit) {
                        *t += l;
                    }
                }
                (act, torque)
            }
        }
    }

    /// The first part of a step: the torques from the state at its start (the drive's, or
    /// the controller's), applied to the bodies. Returns what [`Rollout::after_physics`]
    /// needs.
    pub(super) fn apply_torques(
        &mut self,
        controller: Option<&mut dyn Controller>,
        probe: &mut impl FnMut(StepPhase),
    ) -> Applied {
        let t0 = self.state.t;
        let (act, mut torque) = self.drive();
        let controlled = controller.is_some();
        if let Some(c) = controller {
            let k = &self.state.kin;
            torque = c.torques(&ControlInput {
                t_s: t0,
                dt_s: self.model.scene.integration.dt_s,
                phase: self.phase(),
                angle: k.angle,
                omega: k.omega,
                com: k.com,
                com_v: k.com_v,
                activation: act,
                drive_torques: torque,
            });
        }
        probe(StepPhase::ApplyTorques);
        self.set_joint_torques(torque);
        let mut applied = Applied {
            t0,
            act,
            torque,
            controlled,
            contact: self
                .place
                .contact_sites
                .as_ref()
                .map(|_| ContactSum::default()),
        };
        self.apply_contact(&mut applied);
        applied
    }

    /// The joint torques (N m: hip, knee, ankle) on the segments, replacing the torques they
    /// held.
    fn set_joint_torques(&mut self, [t_hip, t_knee, t_ankle]: [f64; 3]) {
        let h = &self.place.handles;
        let b = &mut self.world.bodies;
        b[h.upper_body].reset_torques(true);
        b[h.upper_body].add_torque(real(t_hip), true);
        b[h.thighs].reset_torques(true);
        b[h.thighs].add_torque(real(-t_hip - t_knee), true);
        b[h.shanks].reset_torques(true);
        b[h.shanks].add_torque(real(t_knee + t_ankle), true);
        b[h.foot].reset_torques(true);
        b[h.foot].add_torque(real(-t_ankle), true);
    }

    /// With the Hunt–Crossley contact, its forces of the current state on the bodies (held
    /// over the next pipeline step's substeps; the toe links' torques reset first), summed
    /// into `applied`.
    fn apply_contact(&mut self, applied: &mut Applied) {
        let (Some(sites), Some(sum)) = (self.place.contact_sites.as_ref(), &mut applied.contact)
        else {
            return;
        };
        for &link in &self.place.handles.toe {
            self.world.bodies[link].reset_torques(true);
        }
        sites.apply(&mut self.world, &self.state.contact);
        sum.add(&self.state.contact);
    }

    /// The rest of a step, after rapier's pipeline step: the force plate, the kinematics, the
    /// divergence check, the record row, the protocol's detectors and the end time. Returns
    /// false when the rollout has ended.
    pub(super) fn after_physics(
        &mut self,
        applied: Applied,
        mut probe: impl FnMut(StepPhase),
    ) -> bool {
        self.state.steps += 1;
        self.state.t = self.state.steps as f64 * self.model.scene.integration.dt_s;
        let (grf_x, grf_y, cop_x) = self.ground_reaction(applied.contact.map(|c| c.mean()));
        // The contact force the events see: the Hunt–Crossley force of the state the step
        // ended in (a function of the state, the one the next step applies); the impulse
        // over the step otherwise.
        let mut event_grf_y = grf_y;
        if applied.contact.is_some() {
            self.update_contact();
            event_grf_y = self.state.contact.total.y;
        }
        self.state.kin = self.kinematics();
        if self.diverged(grf_y) {
            return false;
        }
        self.track_constraints();
        self.push_sample(applied, grf_x, grf_y, cop_x);
        let at = StepEnd {
            row: self.record.samples.len() - 1,
            grf_y: event_grf_y,
            pushing: !self.in_hold(self.state.t),
            after_hold: !self.in_hold(self.state.t) && !self.in_hold(applied.t0),
        };
        let protocol = self.options.protocol;
        let ended = protocol
            .detect(self, at, &mut probe)
            .or_else(|| self.end_time());
        self.events.outcome = ended;
        ended.is_none()
    }

    /// Appends the step's row to the record (and the pose, when poses are recorded).
    fn push_sample(&mut self, applied: Applied, grf_x: f64, grf_y: f64, cop_x: Option<f64>) {
        let Applied { act, torque, .. } = applied;
        let k = self.state.kin;
        self.record.samples.push(Sample {
            t: self.state.t,
            angle: k.angle,
            omega: k.omega,
            act,
            torque,
            power: [
                torque[0] * k.omega[0],
                torque[1] * k.omega[1],
                torque[2] * k.omega[2],
            ],
            grf_x,
            grf_y,
            com: k.com,
            com_v: k.com_v,
            hip_vy: k.hip_vy,
            barbell_vy: k.barbell_vy,
            global_power: grf_y * k.com_v[1],
            cop_x,
        });
        if self.record.poses.capacity() > self.record.poses.len() {
            let pose = self.pose();
            self.record.poses.push(pose);
        }
    }
}
