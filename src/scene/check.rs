//! Physical plausibility of a finished scene: the checks that need more than one value at a
//! time (a time step against the stiffest spring, a posture against the ground, a torque
//! surface over its whole range, typing-error guards). [`crate::scene::validate_scene`] runs
//! them after the per-field checks, wherever a scene is finished.

use super::{ContactModel, Joint, Scene, Subject};

/// A rejection: (dotted field path, what is wrong).
pub type Invalid = (String, String);

/// Largest ω·dt allowed for any spring of the scene (ω its fastest natural frequency, rad/s;
/// dt the time step, s): 2 is the stability limit of an explicit (symplectic Euler) step,
/// where a period spans π steps; rapier's implicit joint motors stay bounded past it but
/// damp the spring away.
pub const MAX_OMEGA_DT: f64 = 2.0;

/// Barbell mass above which a load is taken for a typing error, kg.
pub const MAX_BARBELL_KG: f64 = 1000.0;

/// Isometric torque above which a generator is taken for a typing error, N m (one leg; the
/// shipped athlete's largest is 323 N m).
pub const MAX_GENERATOR_TORQUE_NM: f64 = 10_000.0;

/// Angular velocity above which a generator's parameter is taken for a typing error, rad/s.
pub const MAX_GENERATOR_OMEGA_RAD_S: f64 = 1_000.0;

/// The scene's physical checks, after the per-field ones have passed (so every value is
/// finite and every mass, length and inertia positive).
pub fn physical(s: &Scene) -> Result<(), Invalid> {
    if let Some(b) = &s.barbell {
        if b.mass_kg > MAX_BARBELL_KG {
            return Err((
                "barbell.mass_kg".into(),
                format!(
                    "{} kg is implausible (at most {MAX_BARBELL_KG} kg; the scenes are made for \
                     0-200 kg)",
                    b.mass_kg
                ),
            ));
        }
    }
    posture(s)?;
    time_step(s)?;
    if s.contact_model().is_hunt_crossley() && super::rest::start_rest(s).is_none() {
        let c = &s.subject.foot_contact;
        return Err((
            "subject.foot_contact.stiffness".into(),
            format!(
                "{} N/m^{} (toes {}) is too soft for the start posture to rest on: turned about \
                 the heel, the sites' forces would tip the body over instead of righting it (the \
                 holding torques keep the joints, nothing balances the whole body), or its weight \
                 falls outside them; raise subject.foot_contact.stiffness",
                c.stiffness, c.exponent, c.toe_stiffness
            ),
        ));
    }
    Ok(())
}

/// A subject's torque generators, past the per-field checks (field paths relative to the
/// subject). The torque surfaces must stay finite and non-negative over every angle and
/// velocity: omega_c > 0 and omega_max > 0 keep the hyperbola's pole at omega = -omega_c outside the
/// concentric range; tmax >= t0 keeps the eccentric branch above t0; the differential
/// activation (a_min in [-1, 1]) must stay >= 0 down to omega = -omega_max, else the
/// eccentric torque pushes the joint the wrong way.
pub fn generators(s: &Subject) -> Result<(), Invalid> {
    let g = &s.generators;
    for j in Joint::ALL {
        let n = j.name();
        let a = g.model_a.get(j);
        let b = g.model_b.get(j);
        let pa = format!("generators.model_a.{n}");
        let pb = format!("generators.model_b.{n}");
        for (field, v, max) in [
            (format!("{pa}.t0"), a.t0, MAX_GENERATOR_TORQUE_NM),
            (format!("{pb}.t0"), b.t0, MAX_GENERATOR_TORQUE_NM),
            (format!("{pb}.tmax"), b.tmax, 3.0 * MAX_GENERATOR_TORQUE_NM),
            (
                format!("{pa}.omega_c"),
                a.omega_c,
                MAX_GENERATOR_OMEGA_RAD_S,
            ),
            (
                format!("{pa}.omega_max"),
                a.omega_max,
                MAX_GENERATOR_OMEGA_RAD_S,
            ),
            (
                format!("{pb}.omega_c"),
                b.omega_c,
                MAX_GENERATOR_OMEGA_RAD_S,
            ),
            (
                format!("{pb}.omega_max"),
                b.omega_max,
                MAX_GENERATOR_OMEGA_RAD_S,
            ),
        ] {
            if v > max {
                return Err((field, format!("{v} is implausibly large (at most {max})")));
            }
        }
        // The differential activation rises with omega; over the eccentric range down to
        // -omega_max it is lowest at -omega_max, and must not go below zero there.
        // (docs/model.md §6.3: a_min + (1 - a_min) / (1 + exp(-(omega - omega_1) / m)).)
        let w = -b.omega_max.min(MAX_GENERATOR_OMEGA_RAD_S);
        let lowest = b.a_min + (1.0 - b.a_min) / (1.0 + (-(w - b.omega_1) / b.m).exp());
        if lowest < 0.0 {
            return Err((
                format!("{pb}.a_min"),
                format!(
                    "{} makes the differential activation fall to {lowest:.3} at omega = \
                     -omega_max ({} rad/s), so the eccentric torque turns negative inside the \
                     range; raise a_min (any a_min >= 0 will do) or m, or lower omega_1",
                    b.a_min, -b.omega_max
                ),
            ));
        }
        let strength = *g.strength.get(j);
        if strength > 100.0 {
            return Err((
                format!("generators.strength.{n}"),
                format!("{strength} is implausibly large (at most 100)"),
            ));
        }
    }
    if g.legs > 10.0 {
        return Err((
            "generators.legs".into(),
            format!("{} legs is implausible (at most 10)", g.legs),
        ));
    }
    Ok(())
}

/// Start-posture points (knee, hip, vertex, barbell) with the heel at the origin and the sole
/// flat on y = 0, as the model places them ([`super::start_pose`]).
fn posture(s: &Scene) -> Result<(), Invalid> {
    let p = &s.start_posture;
    let pose = super::start_pose(s);
    let on_upper = |l: f64| pose.hip + super::direction(pose.phi_upper) * l;
    let mut points = vec![
        ("knee", pose.knee),
        ("hip", pose.hip),
        ("vertex (head)", on_upper(s.subject.upper_body.length_m)),
    ];
    if let Some(b) = &s.barbell {
        points.push(("barbell", on_upper(b.distance_from_hip_m)));
    }
    for (what, q) in points {
        if q.y <= 0.0 {
            return Err((
                "start_posture".into(),
                format!(
                    "puts the {what} through the ground (y = {:.3} m with the sole on y = 0; \
                     hip {:.3}, knee {:.3}, ankle {:.3} rad)",
                    q.y, p.hip, p.knee, p.ankle
                ),
            ));
        }
    }
    Ok(())
}

/// A spring of the scene and how fast it rings.
#[derive(Debug, Clone, PartialEq)]
pub struct Spring {
    /// The scene value that sets its stiffness (dotted path).
    pub field: String,
    /// Its fastest natural frequency, rad/s.
    pub omega_rad_s: f64,
    /// What it is and where the frequency comes from.
    pub what: String,
    /// Why a too-large omega dt breaks it.
    pub why: &'static str,
    /// How many times per time step it is updated (the Hunt–Crossley contact's force
    /// updates; 1 for the rest): each holds over dt over this.
    pub updates_per_step: usize,
}

const IMPLICIT: &str = "rapier solves this spring implicitly, so it stays bounded, but once a \
     period spans fewer than pi steps the step's numerical damping smothers it and it no longer \
     acts as the spring it is";
const EXPLICIT: &str = "this torque is applied explicitly, and beyond that the oscillation \
     grows every step";

/// The stiff springs of the scene (toe joints, compliant plate, flight limit torques) and
/// their fastest natural frequencies, rad/s.
pub fn springs(s: &Scene) -> Vec<Spring> {
    let sub = &s.subject;
    let mut out = Vec::new();
    // Toe: each joint's spring turns a link about its proximal joint; a chain of equal
    // springs and links has its fastest mode at about twice the single link's frequency.
    let t = &sub.toe;
    let i_joint = t.link_inertia_kg_m2 + t.link_mass_kg * (0.5 * t.link_length_m).powi(2);
    let w = 2.0 * (t.stiffness_nm_per_rad / i_joint).sqrt();
    out.push(Spring {
        field: "subject.toe.stiffness_nm_per_rad".into(),
        omega_rad_s: w,
        what: format!(
            "the toe springs (k {} N m/rad on links of {:.3e} kg m^2 about their joints: \
             fastest mode of the chain 2 sqrt(k/I) = {w:.0} rad/s)",
            t.stiffness_nm_per_rad, i_joint
        ),
        why: IMPLICIT,
        updates_per_step: 1,
    });
    // Compliant plate: the unloaded plate (in flight) on its spring.
    if let ContactModel::CompliantPlate {
        stiffness_n_per_m,
        plate_mass_kg,
        ..
    } = s.contact_model()
    {
        let w = (stiffness_n_per_m / plate_mass_kg).sqrt();
        out.push(Spring {
            field: format!("contact_settings.{}.stiffness_n_per_m", s.contact),
            omega_rad_s: w,
            what: format!(
                "the compliant plate (k {stiffness_n_per_m} N/m under the unloaded \
                 {plate_mass_kg} kg plate: sqrt(k/m) = {w:.0} rad/s)"
            ),
            why: IMPLICIT,
            updates_per_step: 1,
        });
    }
    if s.contact_model().is_hunt_crossley() {
        out.extend(hunt_crossley_springs(s));
    }
    // Flight limit torques: the lightest body about a joint, the foot about the ankle.
    let f = &sub.foot;
    let (dx, dy) = (f.com[0] - f.ankle[0], f.com[1] - f.ankle[1]);
    let i_foot = f.inertia_kg_m2 + f.mass_kg * (dx * dx + dy * dy);
    let k = s.flight_limit_stiffness_nm_per_rad;
    if k > 0.0 {
        let w = (k / i_foot).sqrt();
        out.push(Spring {
            field: "flight_limit_stiffness_nm_per_rad".into(),
            omega_rad_s: w,
            what: format!(
                "the flight limit torques (k {k} N m/rad on the foot, {i_foot:.4} kg m^2 about \
                 the ankle: sqrt(k/I) = {w:.0} rad/s)"
            ),
            why: EXPLICIT,
            updates_per_step: 1,
        });
    }
    out
}

/// The Hunt–Crossley contact's stiffest springs, applied explicitly over each step
/// (docs/model.md §3.7): a toe link's site carrying its share of the whole weight (the toe
/// alone under the body, each link a share), a foot corner carrying all of it, and a foot
/// corner's stiction spring, each against its own body's mass at the site (1/m + r^2 / I).
fn hunt_crossley_springs(s: &Scene) -> Vec<Spring> {
    let (sub, c) = (&s.subject, &s.subject.foot_contact);
    let updates = s.contact_model().pipeline_steps();
    let weight = s.total_mass_kg() * s.gravity_m_s2;
    // Stiffness of k d^n at the deflection carrying `f`: n f / d.
    let stiffness = |k: f64, f: f64| c.exponent * f / (f / k).powf(1.0 / c.exponent);
    let t = &sub.toe;
    let toe_inv_mass =
        1.0 / t.link_mass_kg + (0.5 * t.link_length_m).powi(2) / t.link_inertia_kg_m2;
    let share = weight / t.links as f64;
    let k_toe = stiffness(c.toe_stiffness, share);
    let w_toe = (k_toe * toe_inv_mass).sqrt();
    let f = &sub.foot;
    let arm = (f.sole_length_m - f.com[0]).abs().max(f.com[0].abs());
    let foot_inv_mass = 1.0 / f.mass_kg + (arm * arm + f.com[1] * f.com[1]) / f.inertia_kg_m2;
    let k_foot = stiffness(c.stiffness, weight);
    let w_foot = (k_foot * foot_inv_mass).sqrt();
    let w_shear = (c.shear_stiffness_n_per_m * foot_inv_mass).sqrt();
    vec![
        Spring {
            field: "subject.foot_contact.toe_stiffness".into(),
            omega_rad_s: w_toe,
            what: format!(
                "a toe link's contact (k {} N/m^{} carrying {share:.0} N, a link's share of the \
                 weight: {k_toe:.0} N/m on its site's mass {:.4} kg: {w_toe:.0} rad/s)",
                c.toe_stiffness,
                c.exponent,
                1.0 / toe_inv_mass
            ),
            why: EXPLICIT,
            updates_per_step: updates,
        },
        Spring {
            field: "subject.foot_contact.stiffness".into(),
            omega_rad_s: w_foot,
            what: format!(
                "a foot corner's contact (k {} N/m^{} carrying the weight, {weight:.0} N: \
                 {k_foot:.0} N/m on its site's mass {:.3} kg: {w_foot:.0} rad/s)",
                c.stiffness,
                c.exponent,
                1.0 / foot_inv_mass
            ),
            why: EXPLICIT,
            updates_per_step: updates,
        },
        Spring {
            field: "subject.foot_contact.shear_stiffness_n_per_m".into(),
            omega_rad_s: w_shear,
            what: format!(
                "a foot corner's grip ({} N/m on its site's mass {:.3} kg: {w_shear:.0} rad/s)",
                c.shear_stiffness_n_per_m,
                1.0 / foot_inv_mass
            ),
            why: EXPLICIT,
            updates_per_step: updates,
        },
    ]
}

fn time_step(s: &Scene) -> Result<(), Invalid> {
    let dt = s.integration.dt_s;
    for sp in springs(s) {
        let w = sp.omega_rad_s;
        let held = dt / sp.updates_per_step as f64;
        if w * held > MAX_OMEGA_DT {
            let dt_max = MAX_OMEGA_DT / w * sp.updates_per_step as f64;
            return Err((
                "integration.dt_s".into(),
                format!(
                    "{dt} s is too large for {}: omega dt = {:.2} exceeds {MAX_OMEGA_DT} \
                     ({}); use dt <= {dt_max:.2e} s, or lower {}",
                    sp.what,
                    w * held,
                    sp.why,
                    sp.field
                ),
            ));
        }
    }
    Ok(())
}
