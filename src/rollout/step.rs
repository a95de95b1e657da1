//! One time step of a rollout: the torques, rapier's pipeline step, the record row, and the
//! events (toe-off, landing) and failures detected at its end.

use crate::engine::rapier::prelude::*;
use crate::engine::{float, real};

use super::options::{Drive, StepPhase, StopAt};
use super::record::{Outcome, Sample};
use super::Rollout;

/// What the torque phase of a step hands to the rest of it: the step's start time, s, and
/// the activations and joint torques (N m) it applied.
#[derive(Debug, Clone, Copy)]
pub(super) struct Applied {
    t0: f64,
    act: [f64; 3],
    torque: [f64; 3],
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
        self.step_probed(|_| {})
    }

    /// [`Rollout::step`], calling `probe` at the boundaries between squatjump's own work and
    /// rapier's pipeline step (so that a test can tell whose allocations are whose).
    pub fn step_probed(&mut self, mut probe: impl FnMut(StepPhase)) -> bool {
        if self.outcome.is_some() {
            return false;
        }
        let applied = self.apply_torques(&mut probe);
        probe(StepPhase::PhysicsStart);
        self.world.step(&mut self.pipeline, self.model);
        probe(StepPhase::PhysicsEnd);
        self.after_physics(applied, probe)
    }

    /// The first part of a step: the torques from the state at its start, applied to the
    /// bodies. Returns what [`Rollout::after_physics`] needs.
    pub(super) fn apply_torques(&mut self, probe: &mut impl FnMut(StepPhase)) -> Applied {
        let model = self.model;
        let scene = &model.scene;
        let t0 = self.t;
        // Torques from the state at the start of the step.
        let (act, torque) = match self.options.drive {
            Drive::Passive => ([0.0; 3], [0.0; 3]),
            Drive::Model if t0 < scene.hold_s - 1e-12 => {
                let hold = self.holding_torques();
                (model.generators).hold(&mut self.actuators, &self.kin.angle, &hold);
                ([0.0; 3], hold)
            }
            Drive::Model => {
                let (k, dt) = (&self.kin, scene.integration.dt_s);
                let (act, mut torque) =
                    (model.generators).drive(&mut self.actuators, t0, dt, &k.angle, &k.omega);
                if !self.slot_attached {
                    let limit = self.flight_limit_torques();
                    for (t, l) in torque.iter_mut().zip(limit) {
                        *t += l;
                    }
                }
                (act, torque)
            }
        };
        let h = &self.place.handles;
        let [t_hip, t_knee, t_ankle] = torque;
        probe(StepPhase::ApplyTorques);
        {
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
        Applied { t0, act, torque }
    }

    /// The rest of a step, after rapier's pipeline step: the force plate, the kinematics, the
    /// record row and the events. Returns false when the rollout has ended.
    pub(super) fn after_physics(
        &mut self,
        applied: Applied,
        mut probe: impl FnMut(StepPhase),
    ) -> bool {
        let Applied { t0, act, torque } = applied;
        let model = self.model;
        let scene = &model.scene;
        self.steps += 1;
        self.t = self.steps as f64 * scene.integration.dt_s;
        let (grf_x, grf_y, cop_x) = self.ground_reaction();
        self.kin = self.kinematics();
        let k = self.kin;
        if !k.finite || !grf_y.is_finite() || k.max_speed > MAX_SPEED_M_S {
            self.divergence = Some(self.divergence_at(grf_y));
            self.outcome = Some(Outcome::Diverged);
            return false;
        }
        self.track_constraints();
        self.record.push(Sample {
            t: self.t,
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
        if self.poses.capacity() > self.poses.len() {
            let pose = self.pose();
            self.poses.push(pose);
        }
        let row = self.record.len() - 1;
        let pushing = self.t >= scene.hold_s - 1e-12;
        match self.toe_off {
            None => {
                if pushing {
                    // Rows inside a toe-off candidate's confirmation window are flagged
                    // aside: they belong to the push-off only if the candidate is reset.
                    let flags = self.limits_broken();
                    if self.toe_off_candidate.is_none() {
                        self.limit_flags |= flags;
                    } else {
                        self.pending_limit_flags |= flags;
                    }
                }
                let upright = k.upper_sin > 0.0;
                if k.com[1] < 0.5 * self.start_com_y || !upright {
                    self.outcome = Some(Outcome::Fell);
                    return false;
                }
                // Toe-off: the first row after the hold whose GRF is below the threshold and
                // after which it stays below for the confirmation window (a toe grazing the
                // plate around the threshold does not end the push-off).
                // The model stays in its push-off state (toe slot attached, push-off toe
                // iterations, no flight limit torques) until the candidate is confirmed, so a
                // reset candidate leaves no trace on the push-off.
                if pushing && t0 >= scene.hold_s - 1e-12 {
                    if grf_y < scene.toe_off_threshold_n {
                        if let StopAt::Standing(_) = self.options.stop {
                            // A lift allows no flight phase: the first dip ends it.
                            self.toe_off = Some(row);
                            self.outcome = Some(Outcome::Jumped);
                            return false;
                        }
                        if self.toe_off_candidate.is_none() {
                            self.toe_off_candidate = Some(row);
                            self.pending_limit_flags = 0;
                        }
                    } else if self.toe_off_candidate.take().is_some() {
                        self.limit_flags |= self.pending_limit_flags;
                        self.pending_limit_flags = 0;
                    }
                    if let StopAt::Standing(standing) = self.options.stop {
                        let shortfall = self.standing_bar_y - self.bar_point_y();
                        let d = standing.deviation(k.angle[0], k.angle[1], shortfall);
                        if self.closest_to_standing.is_none_or(|(_, best)| d < best) {
                            self.closest_to_standing = Some((row, d));
                        }
                        if d == 0.0 {
                            self.outcome = Some(Outcome::Stood);
                            return false;
                        }
                    }
                }
                if let Some(c) = self.toe_off_candidate {
                    if self.t - self.record[c].t >= scene.toe_off_confirm_s - 1e-12 {
                        self.toe_off = Some(c);
                        if self.slot_attached {
                            probe(StepPhase::ReleaseStart);
                            self.release_toe_slot();
                            probe(StepPhase::ReleaseEnd);
                        }
                        if self.options.stop == StopAt::ToeOff {
                            self.outcome = Some(Outcome::Jumped);
                            return false;
                        }
                    }
                }
            }
            Some(to) => {
                let flying = self.t - self.record[to].t;
                if self.landing.is_none()
                    && flying > 0.02
                    && k.com_v[1] < 0.0
                    && grf_y > scene.toe_off_threshold_n
                {
                    self.landing = Some(row);
                    if self.options.stop == StopAt::Landing {
                        self.outcome = Some(Outcome::Jumped);
                        return false;
                    }
                }
            }
        }
        if self.steps >= model.max_steps {
            self.outcome = Some(if self.toe_off.is_some() {
                Outcome::Jumped
            } else {
                Outcome::NoTakeoff
            });
            return false;
        }
        true
    }
}
