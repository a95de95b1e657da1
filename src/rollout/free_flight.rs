//! Free-flight experiments: a passive model thrown into the air without ground or toe slot,
//! and its momentum about the centre of mass.

use crate::engine::{float, real, to_d, DVec2};
use crate::model::Model;

use super::options::{Drive, RolloutOptions};
use super::protocol::{Protocol, StopAt};
use super::Rollout;

impl<'m> Rollout<'m> {
    /// Angular momentum of the model (body and barbell) about its centre of mass, kg m^2/s,
    /// and the velocity of that centre of mass, m/s (sums in f64).
    pub fn momentum_about_com(&self) -> (f64, DVec2) {
        let b = &self.world.bodies;
        let segments = || self.place.handles.segments.iter().map(|&h| &b[h]);
        let (mut m, mut c, mut p) = (0.0, DVec2::ZERO, DVec2::ZERO);
        for rb in segments() {
            let mi = float(rb.mass());
            m += mi;
            c += to_d(rb.center_of_mass()) * mi;
            p += to_d(rb.linvel()) * mi;
        }
        let (c, v) = (c / m, p / m);
        let mut l = 0.0;
        for rb in segments() {
            let r = to_d(rb.center_of_mass()) - c;
            let u = to_d(rb.linvel()) - v;
            let inertia = 1.0 / float(rb.mass_properties().local_mprops.inv_principal_inertia);
            l += inertia * float(rb.angvel()) + float(rb.mass()) * (r.x * u.y - r.y * u.x);
        }
        (l, v)
    }

    /// A passive model thrown into the air: no ground, no toe slot, no torques, every body
    /// moving as one rigid body with COM velocity `v` and angular velocity `omega`.
    pub fn thrown(model: &'m Model, v: DVec2, omega: f64) -> Self {
        let mut r = Rollout::new(
            model,
            RolloutOptions {
                protocol: Protocol::SquatJump(StopAt::End),
                drive: Drive::Passive,
            },
        );
        r.detach_from_ground();
        r.throw(v, omega);
        r
    }

    /// Steps a [`Rollout::thrown`] model `steps` times and returns the mean COM acceleration
    /// over them (m/s^2; gravity alone in an exact integrator) and the relative change of the
    /// angular momentum about the COM (0 in an exact one), or `None` if the rollout ended
    /// before `steps`.
    pub fn free_flight_drift(
        model: &'m Model,
        v: DVec2,
        omega: f64,
        steps: usize,
    ) -> Option<(DVec2, f64)> {
        let mut r = Rollout::thrown(model, v, omega);
        let (l0, v0) = r.momentum_about_com();
        let t0 = r.state.t;
        for _ in 0..steps {
            if !r.step() {
                return None;
            }
        }
        let (l1, v1) = r.momentum_about_com();
        Some(((v1 - v0) / (r.state.t - t0), (l1 - l0) / l0))
    }

    /// Removes the ground and the toe slot (for free-flight experiments).
    pub fn detach_from_ground(&mut self) {
        let h = &self.place.handles;
        let w = &mut self.world;
        w.colliders.remove(
            h.plate_collider,
            &mut w.islands,
            &mut w.bodies,
            &mut w.soft_bodies,
            true,
        );
        w.impulse_joints.remove(h.toe_slot, true);
        self.state.slot_attached = false;
    }

    /// Sets the same linear velocity and angular velocity on every body, as if the whole
    /// model were thrown as one rigid body (angular velocity about the system COM).
    pub fn throw(&mut self, v: DVec2, omega: f64) {
        let com = DVec2::new(self.state.kin.com[0], self.state.kin.com[1]);
        for &h in &self.place.handles.segments {
            let rb = &mut self.world.bodies[h];
            let r = to_d(rb.center_of_mass()) - com;
            let u = v + DVec2::new(-r.y, r.x) * omega;
            rb.set_linvel(crate::engine::from_d(u), true);
            rb.set_angvel(real(omega), true);
        }
        self.state.kin = self.kinematics();
    }
}
