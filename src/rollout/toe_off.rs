//! Toe-off and the flight: the anatomical limits checked during the push-off, the slot
//! release at toe-off, and the passive limit torques of the flight (docs/model.md §8.7).

use std::f64::consts::PI;

use crate::scene::ANKLE_LIMIT_RAD;

use super::Rollout;

/// Anatomical limit flags of docs/model.md §8.7, as bits.
pub(super) const HIP_OVER_PI: u8 = 1;
pub(super) const KNEE_OVER_PI: u8 = 2;
pub(super) const ANKLE_BELOW: u8 = 4;
pub(super) const ANKLE_ABOVE: u8 = 8;

/// Lower end of the hip's and the knee's range kept by the flight limit torques, rad (34 deg;
/// docs/model.md §8.7): far below any squat, so it acts only on a flight posture folding up.
/// Not a scene field; widened to the toe-off angle when the push-off is already below it.
pub const FLIGHT_LOWER_LIMIT_RAD: f64 = 0.6;

impl Rollout<'_> {
    /// The anatomical limits (docs/model.md §8.7) that the current posture breaks, as bits.
    pub(super) fn limits_broken(&self) -> u8 {
        let a = self.state.kin.angle;
        let mut flags = 0;
        if a[0] > PI {
            flags |= HIP_OVER_PI;
        }
        if a[1] > PI {
            flags |= KNEE_OVER_PI;
        }
        if a[2] < -ANKLE_LIMIT_RAD {
            flags |= ANKLE_BELOW;
        }
        if a[2] > ANKLE_LIMIT_RAD {
            flags |= ANKLE_ABOVE;
        }
        flags
    }

    /// Toe-off: releases the toe slot, and fixes the anatomical range (docs/model.md §8.7) that the
    /// passive limit torques of the flight keep, widened to the toe-off angle where the
    /// push-off already went past it so that the limit never yanks the model.
    pub(super) fn release_toe_slot(&mut self) {
        let h = &self.place.handles;
        if let Some(j) = self.world.impulse_joints.get_mut(h.toe_slot, true) {
            j.data.set_enabled(false);
        }
        self.state.slot_attached = false;
        let extra = self.model.scene.integration.toe_extra_iterations;
        if extra.flight != extra.push_off {
            for &link in &h.toe {
                self.world.bodies[link].set_additional_solver_iterations(extra.flight);
            }
        }
        let [hip, knee, ankle] = self.state.kin.angle;
        let lo = FLIGHT_LOWER_LIMIT_RAD;
        self.state.flight_range = [
            [hip.min(lo), hip.max(PI)],
            [knee.min(lo), knee.max(PI)],
            [ankle.min(-ANKLE_LIMIT_RAD), ankle.max(ANKLE_LIMIT_RAD)],
        ];
    }

    /// Passive joint-limit torques of the flight: a spring-damper that acts only outside the
    /// anatomical range (as OpenSim's CoordinateLimitForce), N m.
    pub(super) fn flight_limit_torques(&self) -> [f64; 3] {
        let scene = &self.model.scene;
        let (k, b) = (
            scene.flight_limit_stiffness_nm_per_rad,
            scene.flight_limit_damping_nms_per_rad,
        );
        let mut t = [0.0; 3];
        for (i, tau) in t.iter_mut().enumerate() {
            let [lo, hi] = self.state.flight_range[i];
            let (theta, omega) = (self.state.kin.angle[i], self.state.kin.omega[i]);
            if theta > hi {
                *tau = -k * (theta - hi) - b * omega;
            } else if theta < lo {
                *tau = -k * (theta - lo) - b * omega;
            }
        }
        t
    }
}
