//! The Hunt–Crossley foot contact (docs/model.md §3.7): the sole's contact sites, taken from
//! the foot's and the toe links' collider shapes; the force law; the static rest of the start
//! posture on it; and the contact forces on the bodies for a world's current state, with the
//! force plate's reading of them.

use crate::engine::rapier::prelude::*;
use crate::engine::{float, from_d, real, to_d, DVec2};
use crate::scene::FootContact;

use super::World;

/// Most bodies that carry contact sites: the foot and up to 20 toe links.
pub const MAX_CONTACT_BODIES: usize = 21;

/// Most contact sites: the foot polygon's corners (the outline has at most 32 points) and
/// up to 20 toe links.
pub const MAX_SITES: usize = 52;

/// Share of a site's own body's effective mass that its damping is taken implicitly against
/// (docs/model.md §3.7). The damping force b δ̇ / (1 + b h / m) over a pipeline step of h
/// cannot overshoot as long as the true effective mass at the site is at least m; joints only
/// add mass, but the ankle's torque–velocity slope, applied explicitly, acts on the foot as a
/// further damper. Half leaves a margin for it; the damping it leaves out vanishes with h.
pub const IMPLICIT_MASS_SHARE: f64 = 0.5;

/// One contact site: a point fixed in a body, with its stiffness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSite {
    /// Index of its body in [`ContactSites::bodies`].
    pub body: usize,
    /// The site in its body's frame.
    pub local: Vector,
    /// Stiffness k, N/m^n.
    pub stiffness: f64,
    /// Whether the site carries friction (the foot polygon's corners; the toe's horizontal
    /// hold is the toe slot).
    pub friction: bool,
}

/// The sole's contact sites and the law between them and the plate. Immutable during a
/// rollout.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSites {
    /// The bodies that carry sites: the foot, then the toe links ball to tip.
    pub bodies: Vec<RigidBodyHandle>,
    /// The sites: the foot polygon's corners, then each toe link's distal sole corner.
    pub sites: Vec<ContactSite>,
    /// Exponent n.
    pub exponent: f64,
    /// Dissipation c, s/m.
    pub dissipation_s_per_m: f64,
    /// Friction coefficient of the friction sites.
    pub friction: f64,
    /// Shear stiffness of a friction site's stiction spring, N/m.
    pub shear_stiffness_n_per_m: f64,
    /// The plate's collider (a fixed box whose top is y = 0).
    pub plate: ColliderHandle,
}

/// What the contact remembers from step to step: where each friction site stuck to the
/// plate (its stiction spring's anchor), `NaN` out of contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactMemory {
    /// Anchor of each site on the plate (world x, y), m.
    pub anchor: [[f64; 2]; MAX_SITES],
}

impl Default for ContactMemory {
    fn default() -> Self {
        ContactMemory {
            anchor: [[f64::NAN; 2]; MAX_SITES],
        }
    }
}

/// The normal force of one site and its elastic part k δ^n, N: k δ^n (1 + 3/2 c δ̇) for a
/// penetration δ > 0 (m) at the rate δ̇ (m/s, positive pressing in), never negative (the
/// contact never pulls), zero out of contact. The damping part b δ̇ (b = 3/2 c k δ^n) is
/// taken linearly implicitly over a step of `dt_s` (s) against a mass of inverse `inv_mass`
/// (1/kg): b δ̇ / (1 + b dt / m) (a zero step gives the law itself).
#[inline]
pub fn hunt_crossley(
    k: f64,
    n: f64,
    c: f64,
    depth: f64,
    depth_rate: f64,
    dt_s: f64,
    inv_mass: f64,
) -> (f64, f64) {
    if depth <= 0.0 {
        return (0.0, 0.0);
    }
    let elastic = k * depth.powf(n);
    let b = 1.5 * c * elastic;
    let damping = b * depth_rate / (1.0 + b * dt_s * inv_mass);
    ((elastic + damping).max(0.0), elastic)
}

/// The contact forces for one state of the world: what each site-carrying body gets, and
/// what the force plate reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForces {
    /// Force (N) and moment about the body's centre of mass (N m) on each body of
    /// [`ContactSites::bodies`], in that order.
    pub on_body: [(DVec2, f64); MAX_CONTACT_BODIES],
    /// Total force on the model, N.
    pub total: DVec2,
    /// Sum of the sites' normal forces, N.
    pub normal_n: f64,
    /// Centre of pressure x on the plate's surface, m (`None` without a normal force).
    pub cop_x: Option<f64>,
    /// Power of the normal force's dissipative part, W: its force (the applied normal force
    /// less the elastic k δ^n) times the rate δ̇ of penetration; over time, the energy the
    /// contact's dissipation takes out of the model.
    pub dissipation_w: f64,
}

impl Default for ContactForces {
    fn default() -> Self {
        ContactForces {
            on_body: [(DVec2::ZERO, 0.0); MAX_CONTACT_BODIES],
            total: DVec2::ZERO,
            normal_n: 0.0,
            cop_x: None,
            dissipation_w: 0.0,
        }
    }
}

impl ContactSites {
    /// The sites of a built world: every corner of the foot polygon's collider, and the
    /// distal sole corner of each toe link's box (its proximal one is the previous link's,
    /// or the ball), from the colliders' shapes.
    pub(super) fn from_colliders(
        world_bodies: &RigidBodySet,
        colliders: &ColliderSet,
        foot: RigidBodyHandle,
        toe: &[RigidBodyHandle],
        plate: ColliderHandle,
        c: &FootContact,
        friction: f64,
    ) -> ContactSites {
        let mut sites = Vec::new();
        let mut bodies = Vec::with_capacity(1 + toe.len());
        for (i, &b) in std::iter::once(&foot).chain(toe).enumerate() {
            bodies.push(b);
            for &ch in world_bodies[b].colliders() {
                let col = &colliders[ch];
                let to_body = col.position_wrt_parent().copied().unwrap_or_default();
                let shape = col.shape();
                if let Some(poly) = shape.as_convex_polygon() {
                    for &p in poly.points() {
                        sites.push(ContactSite {
                            body: i,
                            local: to_body * p,
                            stiffness: c.stiffness,
                            friction: true,
                        });
                    }
                } else if let Some(cuboid) = shape.as_cuboid() {
                    let h = cuboid.half_extents;
                    sites.push(ContactSite {
                        body: i,
                        local: to_body * Vector::new(h.x, -h.y),
                        stiffness: c.toe_stiffness,
                        friction: false,
                    });
                }
            }
        }
        ContactSites {
            bodies,
            sites,
            exponent: c.exponent,
            dissipation_s_per_m: c.dissipation_s_per_m,
            friction,
            shear_stiffness_n_per_m: c.shear_stiffness_n_per_m,
            plate,
        }
    }

    /// The same sites on other bodies (a batch's copy of the model): `map` gives each body's
    /// and the plate's handle in the other world.
    pub fn remapped(
        &self,
        body: impl Fn(RigidBodyHandle) -> RigidBodyHandle,
        plate: ColliderHandle,
    ) -> ContactSites {
        ContactSites {
            bodies: self.bodies.iter().map(|&b| body(b)).collect(),
            plate,
            ..self.clone()
        }
    }

    /// The contact forces of the world's current state: each site's penetration into the
    /// plate's collider and its rate (a parry2d point projection on the plate's shape), the
    /// Hunt–Crossley force along the plate's surface normal and, at the friction sites, the
    /// stiction spring's force along it, summed per body. The forces are held over the next
    /// step of `dt_s` (s): their damping parts are taken linearly implicitly over it against
    /// the site's own body (docs/model.md §3.7), and `memory` moves the friction anchors.
    pub fn forces(&self, world: &World, dt_s: f64, memory: &mut ContactMemory) -> ContactForces {
        let mut out = ContactForces::default();
        let Some(plate) = world.colliders.get(self.plate) else {
            return out;
        };
        let (shape, plate_pose) = (plate.shape(), plate.position());
        let mut moment = 0.0;
        for (i, site) in self.sites.iter().enumerate() {
            let rb = &world.bodies[self.bodies[site.body]];
            let p = rb.position() * site.local;
            let proj = shape.project_point(plate_pose, p, false);
            let out_of_plate = to_d(proj.point - p);
            let depth = if proj.is_inside {
                out_of_plate.length()
            } else {
                0.0
            };
            if depth <= 0.0 {
                memory.anchor[i] = [f64::NAN; 2];
                continue;
            }
            let normal = out_of_plate / depth;
            let tangent = DVec2::new(normal.y, -normal.x);
            let arm = to_d(p - rb.center_of_mass());
            let v = to_d(rb.velocity_at_point(p));
            // The inverse of the mass the damping is taken implicitly against, along a
            // direction: the site's own body's, 1/m + (r x d)^2 / I, over IMPLICIT_MASS_SHARE.
            let inv_mass = float(rb.mass()).recip();
            let inv_inertia = float(rb.mass_properties().effective_world_inv_inertia);
            let inv_m =
                |d: DVec2| (inv_mass + arm.perp_dot(d).powi(2) * inv_inertia) / IMPLICIT_MASS_SHARE;
            let depth_rate = -v.dot(normal);
            let (f_n, elastic) = hunt_crossley(
                site.stiffness,
                self.exponent,
                self.dissipation_s_per_m,
                depth,
                depth_rate,
                dt_s,
                inv_m(normal),
            );
            let surface = to_d(proj.point);
            let f_t = if site.friction {
                self.stiction(
                    &mut memory.anchor[i],
                    surface,
                    tangent,
                    v,
                    f_n,
                    dt_s,
                    inv_m(tangent),
                )
            } else {
                0.0
            };
            let force = normal * f_n + tangent * f_t;
            let slot = &mut out.on_body[site.body];
            slot.0 += force;
            slot.1 += arm.perp_dot(force);
            out.total += force;
            out.normal_n += f_n;
            moment += f_n * surface.x;
            out.dissipation_w += (f_n - elastic) * depth_rate;
        }
        out.cop_x = (out.normal_n > 0.0).then(|| moment / out.normal_n);
        out
    }

    /// A friction site's tangential force, N, along `tangent`: a stiction spring from its
    /// anchor on the plate (set where the site touched down) with critical damping against
    /// the site's own mass, taken linearly implicitly over the step, and capped at the
    /// friction coefficient times the normal force `f_n`, the anchor sliding along when the
    /// cap holds (Coulomb sliding).
    #[allow(clippy::too_many_arguments)]
    fn stiction(
        &self,
        anchor: &mut [f64; 2],
        surface: DVec2,
        tangent: DVec2,
        v: DVec2,
        f_n: f64,
        dt_s: f64,
        inv_m: f64,
    ) -> f64 {
        if anchor[0].is_nan() {
            *anchor = [surface.x, surface.y];
        }
        let k = self.shear_stiffness_n_per_m;
        let stretch = (surface - DVec2::new(anchor[0], anchor[1])).dot(tangent);
        let d = 2.0 * (k / inv_m).sqrt();
        let f = -k * stretch - d * v.dot(tangent) / (1.0 + d * dt_s * inv_m);
        let cap = self.friction * f_n;
        if f.abs() <= cap {
            return f;
        }
        let f = cap.copysign(f);
        // Sliding: the anchor follows so that the spring alone carries the cap.
        let a = surface + tangent * (f / k);
        *anchor = [a.x, a.y];
        f
    }

    /// Applies contact forces to the world's bodies, replacing the forces they held (rapier
    /// keeps a user force until it is reset); the moments are added to the torques already
    /// set this step (the joint torques reset them first).
    pub fn apply(&self, world: &mut World, forces: &ContactForces) {
        for (i, &b) in self.bodies.iter().enumerate() {
            let rb = &mut world.bodies[b];
            let (f, m) = forces.on_body[i];
            rb.reset_forces(true);
            rb.add_force(from_d(f), true);
            rb.add_torque(real(m), true);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::vec2;

    /// A box of `mass` kg (half extents 0.1 x 0.02 m) with its sole sites at x = -0.1 and
    /// x = 0.1 of its centre, over a fixed plate whose top is y = 0, its sole `height` m up;
    /// its centre of mass on the sole line, `com_x` along it from the box's middle.
    fn drop_world(mass: f64, height: f64, com_x: f64, c: f64) -> (World, ContactSites) {
        let mut w = World::empty();
        let ground = w.bodies.insert(RigidBodyBuilder::fixed().build());
        let plate = w.colliders.insert_with_parent(
            ColliderBuilder::cuboid(2.0, 0.5)
                .translation(vec2(0.0, -0.5))
                .build(),
            ground,
            &mut w.bodies,
        );
        let body = w.bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(vec2(0.0, height + 0.02))
                .additional_mass_properties(MassProperties::new(
                    vec2(com_x, -0.02),
                    real(mass),
                    real(mass * 0.1 * 0.1 / 3.0),
                ))
                .can_sleep(false)
                .build(),
        );
        w.colliders.insert_with_parent(
            ColliderBuilder::cuboid(0.1, 0.02)
                .density(0.0)
                .collision_groups(InteractionGroups::none())
                .build(),
            body,
            &mut w.bodies,
        );
        let colliders = &w.colliders;
        w.bodies[body].recompute_mass_properties_from_colliders(colliders);
        let site = |x: f64| ContactSite {
            body: 0,
            local: vec2(x, -0.02),
            stiffness: 1e5,
            friction: false,
        };
        let sites = ContactSites {
            bodies: vec![body],
            sites: vec![site(-0.1), site(0.1)],
            exponent: 1.5,
            dissipation_s_per_m: c,
            friction: 0.0,
            shear_stiffness_n_per_m: 1e5,
            plate,
        };
        (w, sites)
    }

    /// Steps the drop world for `steps` steps of `dt`, the contact forces of each state held
    /// over the next step; returns the mechanical energy (kinetic, m g y of the centre of
    /// mass, and the sites' elastic k δ^(n+1) / (n + 1)) before and after, and the
    /// dissipation integral.
    fn drop(w: &mut World, sites: &ContactSites, dt: f64, steps: usize) -> (f64, f64, f64) {
        let g = 9.81;
        let params = IntegrationParameters {
            dt: real(dt),
            ..IntegrationParameters::default()
        };
        let mut pipeline = PhysicsPipeline::new();
        let mut memory = ContactMemory::default();
        let energy = |w: &World| {
            let rb = &w.bodies[sites.bodies[0]];
            let m = float(rb.mass());
            let v = to_d(rb.linvel());
            let i = 1.0 / float(rb.mass_properties().effective_world_inv_inertia);
            let om = float(rb.angvel());
            // The sites' elastic energy, k δ^(n+1) / (n + 1), with the plate's top at y = 0.
            let elastic: f64 = (sites.sites.iter())
                .map(|s| (-float((rb.position() * s.local).y)).max(0.0))
                .map(|d| 1e5 * d.powf(2.5) / 2.5)
                .sum();
            0.5 * m * v.length_squared()
                + 0.5 * i * om * om
                + m * g * float(rb.center_of_mass().y)
                + elastic
        };
        let e0 = energy(w);
        let mut dissipated = 0.0;
        for _ in 0..steps {
            let f = sites.forces(w, dt, &mut memory);
            // `apply` adds its moments to the torques of the step: none here.
            w.bodies[sites.bodies[0]].reset_torques(true);
            sites.apply(w, &f);
            dissipated += f.dissipation_w * dt;
            pipeline.step(
                vec2(0.0, -g),
                &params,
                &mut w.islands,
                &mut w.broad_phase,
                &mut w.narrow_phase,
                &mut w.bodies,
                &mut w.colliders,
                &mut w.impulse_joints,
                &mut w.multibody_joints,
                &mut w.soft_bodies,
                &mut w.ccd,
                &(),
                &(),
            );
        }
        (e0, energy(w), dissipated)
    }

    /// Dropped 5 cm without dissipation, the box bounces back with its energy, to first
    /// order in the step: each contact's force is held over a step from its start, which
    /// gains energy. After three bounces (0.5 s) the gain is 1.9 % of the drop's energy at
    /// dt = 0.1 ms (measured) and halves with dt.
    #[test]
    fn a_drop_without_dissipation_conserves_energy_to_first_order() {
        let drop_energy = 10.0 * 9.81 * 0.05;
        let gain = |dt: f64| {
            let (mut w, sites) = drop_world(10.0, 0.05, 0.0, 0.0);
            let (e0, e1, dissipated) = drop(&mut w, &sites, dt, (0.5 / dt) as usize);
            assert_eq!(dissipated, 0.0);
            (e1 - e0) / drop_energy
        };
        let (g1, g2) = (gain(1e-4), gain(5e-5));
        eprintln!("energy gain {g1:e} at 0.1 ms, {g2:e} at 50 us");
        assert!(g1.abs() < 0.025, "gain {:.2} % at 0.1 ms", 100.0 * g1);
        let ratio = g2 / g1;
        assert!(
            (0.4..0.6).contains(&ratio),
            "halving dt takes the gain from {g1:e} to {g2:e} of the drop's energy"
        );
    }

    /// With dissipation the box loses energy, and what it loses is the dissipation integral
    /// (the power of the force's damping part, integrated): to first order in the step, the
    /// two differ by 0.3 % of the loss at dt = 50 us (measured), and halving dt halves that.
    #[test]
    fn with_dissipation_the_energy_lost_is_the_dissipation_integral() {
        let mismatch = |dt: f64| {
            let (mut w, sites) = drop_world(10.0, 0.05, 0.0, 1.0);
            let (e0, e1, dissipated) = drop(&mut w, &sites, dt, (0.5 / dt) as usize);
            let lost = e0 - e1;
            assert!(lost > 0.1 * 10.0 * 9.81 * 0.05, "lost only {lost} J");
            eprintln!("dt {dt}: lost {lost} J, dissipation integral {dissipated} J");
            (lost - dissipated) / lost
        };
        let (m1, m2) = (mismatch(5e-5), mismatch(2.5e-5));
        assert!(m1.abs() < 0.01, "mismatch {:.2} % at 50 us", 100.0 * m1);
        let ratio = m2 / m1;
        assert!(
            (0.4..0.6).contains(&ratio),
            "halving dt takes the mismatch from {m1:e} to {m2:e} of the loss"
        );
    }

    /// Settled on the plate with its centre of mass a quarter of the way from the heel
    /// site, the box presses each site by its share of the weight worked out by hand:
    /// moments about the heel give the ball W/4 and the heel 3W/4, so the heel sinks
    /// (3W/4k)^(1/n) and the ball (W/4k)^(1/n): within 1.6e-7 of it measured (the turn it
    /// rests at moves the shares at second order), 1e-5 allowed.
    #[test]
    fn the_static_penetration_is_the_share_of_the_weight_over_k() {
        let (mut w, sites) = drop_world(10.0, 0.0, -0.05, 1.0);
        drop(&mut w, &sites, 1e-4, 20000);
        let weight = 10.0 * 9.81;
        let rb = &w.bodies[sites.bodies[0]];
        for (site, share) in sites.sites.iter().zip([0.75, 0.25]) {
            let depth = -float((rb.position() * site.local).y);
            let want = (share * weight / site.stiffness).powf(1.0 / sites.exponent);
            assert!(
                (depth - want).abs() < 1e-5 * want,
                "site at {:?}: sinks {depth} m, by hand {want} m",
                site.local
            );
        }
    }

    /// The law: zero out of contact, k δ^n at rest, the 3/2 c δ̇ factor, never pulling; taken
    /// implicitly, the damping part is b δ̇ / (1 + b dt / m).
    #[test]
    fn the_force_law() {
        assert_eq!(
            hunt_crossley(1e5, 1.5, 1.0, -0.001, 0.0, 0.0, 0.0),
            (0.0, 0.0)
        );
        let (f, elastic) = hunt_crossley(1e5, 1.5, 0.0, 0.004, 3.0, 0.0, 0.0);
        assert!((f - 1e5 * 0.004f64.powf(1.5)).abs() < 1e-9);
        assert_eq!(f, elastic);
        let (g, _) = hunt_crossley(1e5, 1.5, 2.0, 0.004, 0.1, 0.0, 0.0);
        assert!((g - f * 1.3).abs() < 1e-9);
        assert_eq!(hunt_crossley(1e5, 1.5, 2.0, 0.004, -1.0, 0.0, 0.0).0, 0.0);
        let b = 3.0 * f;
        let (h, _) = hunt_crossley(1e5, 1.5, 2.0, 0.004, 0.1, 0.01, 1.0);
        assert!((h - (f + b * 0.1 / (1.0 + b * 0.01))).abs() < 1e-9);
    }
}
