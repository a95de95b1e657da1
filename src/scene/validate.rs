//! Validation: every value of a subject and a scene checked before a model is built.

use super::*;

pub(super) type Invalid = (String, String);

pub(super) fn finite_positive(field: &str, v: f64) -> std::result::Result<(), Invalid> {
    if !v.is_finite() {
        return Err((field.into(), format!("must be a finite number, got {v}")));
    }
    if v <= 0.0 {
        return Err((field.into(), format!("must be > 0, got {v}")));
    }
    Ok(())
}

pub(super) fn finite(field: &str, v: f64) -> std::result::Result<(), Invalid> {
    if !v.is_finite() {
        return Err((field.into(), format!("must be a finite number, got {v}")));
    }
    Ok(())
}

pub(super) fn in_range(field: &str, v: f64, lo: f64, hi: f64) -> std::result::Result<(), Invalid> {
    finite(field, v)?;
    if v < lo || v > hi {
        return Err((field.into(), format!("must lie in [{lo}, {hi}], got {v}")));
    }
    Ok(())
}

pub(super) fn validate_segment(name: &str, s: &Segment) -> std::result::Result<(), Invalid> {
    finite_positive(&format!("{name}.length_m"), s.length_m)?;
    finite_positive(&format!("{name}.mass_kg"), s.mass_kg)?;
    finite_positive(&format!("{name}.inertia_kg_m2"), s.inertia_kg_m2)?;
    in_range(
        &format!("{name}.com_from_lower_joint_m"),
        s.com_from_lower_joint_m,
        0.0,
        s.length_m,
    )
}

/// Checks a subject's values; the error is (dotted field path, message).
pub fn validate_subject(s: &Subject) -> std::result::Result<(), Invalid> {
    validate_segment("upper_body", &s.upper_body)?;
    validate_segment("thighs", &s.thighs)?;
    validate_segment("shanks", &s.shanks)?;
    let f = &s.foot;
    finite_positive("foot.sole_length_m", f.sole_length_m)?;
    finite_positive("foot.mass_kg", f.mass_kg)?;
    finite_positive("foot.inertia_kg_m2", f.inertia_kg_m2)?;
    for (i, v) in f.ankle.iter().chain(f.com.iter()).enumerate() {
        finite(if i < 2 { "foot.ankle" } else { "foot.com" }, *v)?;
    }
    if f.ankle[1] <= 0.0 {
        return Err((
            "foot.ankle".into(),
            "the ankle must lie above the sole".into(),
        ));
    }
    validate_outline(f)?;
    let t = &s.toe;
    if t.links == 0 || t.links > 20 {
        return Err((
            "toe.links".into(),
            format!("must be 1 to 20, got {}", t.links),
        ));
    }
    finite_positive("toe.link_length_m", t.link_length_m)?;
    finite_positive("toe.link_mass_kg", t.link_mass_kg)?;
    finite_positive("toe.link_inertia_kg_m2", t.link_inertia_kg_m2)?;
    finite_positive("toe.link_thickness_m", t.link_thickness_m)?;
    finite_positive("toe.stiffness_nm_per_rad", t.stiffness_nm_per_rad)?;
    in_range(
        "toe.damping_nms_per_rad",
        t.damping_nms_per_rad,
        0.0,
        f64::MAX,
    )?;
    let g = &s.generators;
    for j in Joint::ALL {
        let n = j.name();
        let a = g.model_a.get(j);
        in_range(&format!("generators.model_a.{n}.k2"), a.k2, 0.0, f64::MAX)?;
        finite(&format!("generators.model_a.{n}.theta_opt"), a.theta_opt)?;
        finite_positive(&format!("generators.model_a.{n}.t0"), a.t0)?;
        finite_positive(&format!("generators.model_a.{n}.omega_c"), a.omega_c)?;
        finite_positive(&format!("generators.model_a.{n}.omega_max"), a.omega_max)?;
        let b = g.model_b.get(j);
        let p = format!("generators.model_b.{n}");
        in_range(&format!("{p}.a_min"), b.a_min, -1.0, 1.0)?;
        finite(&format!("{p}.omega_1"), b.omega_1)?;
        finite_positive(&format!("{p}.m"), b.m)?;
        in_range(&format!("{p}.k2"), b.k2, 0.0, f64::MAX)?;
        finite(&format!("{p}.theta_opt"), b.theta_opt)?;
        finite_positive(&format!("{p}.t0"), b.t0)?;
        finite_positive(&format!("{p}.tmax"), b.tmax)?;
        if b.tmax < b.t0 {
            return Err((
                format!("{p}.tmax"),
                format!("must be >= t0 ({}), got {}", b.t0, b.tmax),
            ));
        }
        finite_positive(&format!("{p}.omega_c"), b.omega_c)?;
        finite_positive(&format!("{p}.omega_max"), b.omega_max)?;
        finite_positive(&format!("generators.strength.{n}"), *g.strength.get(j))?;
    }
    finite_positive("generators.eccentric_slope_ratio", g.eccentric_slope_ratio)?;
    finite_positive("generators.legs", g.legs)?;
    validate_foot_contact(&s.foot_contact)?;
    check::generators(s)?;
    ranges::subject(s)
}

/// The one validation of a finished scene, subject included (field paths from the scene,
/// e.g. `subject.thighs.mass_kg`): every value on its own, then the checks across values
/// ([`check::physical`]: bounds, the start posture against the ground, the time step against
/// the stiffest spring). Loading, every override, the searches and `Model::build` all pass
/// through it, so a scene that reaches the simulation has passed it.
pub fn validate_scene(s: &Scene) -> std::result::Result<(), Invalid> {
    validate_subject(&s.subject)
        .map_err(|(field, message)| (format!("subject.{field}"), message))?;
    // The ranges first: a value far outside any body is the cause to name, before the
    // checks across values that it also breaks (a plate sinking under a 1e6 kg trunk).
    ranges::scene(s)?;
    validate(s)?;
    if let Some(t) = &s.tendons {
        validate_tendons(t)?;
    }
    if let Some(t) = &s.subject.tendons {
        validate_tendons(t).map_err(|(field, message)| (format!("subject.{field}"), message))?;
    }
    if let Some(f) = &s.activation.fall {
        validate_fall(f)?;
    }
    if let Some(m) = &s.measurement {
        validate_measurement(m, s.integration.dt_s)?;
    }
    if let Some(h) = &s.half_squat {
        validate_half_squat(h)?;
    }
    check::physical(s)
}

/// A half squat's knee range lies inside 0–180 deg, its tolerance >= 0.
fn validate_half_squat(h: &HalfSquatKnee) -> std::result::Result<(), Invalid> {
    if !(h.knee_tol_deg.is_finite() && h.knee_tol_deg >= 0.0) {
        return Err((
            "half_squat.knee_tol_deg".into(),
            format!("must be a number of deg >= 0, got {}", h.knee_tol_deg),
        ));
    }
    let (lo, hi) = (h.knee_deg - h.knee_tol_deg, h.knee_deg + h.knee_tol_deg);
    if !(h.knee_deg.is_finite() && lo > 0.0 && hi < 180.0) {
        return Err((
            "half_squat.knee_deg".into(),
            format!(
                "the knee's range {lo}-{hi} deg (knee_deg ± knee_tol_deg) must lie inside \
                 0-180 deg, got knee_deg {}",
                h.knee_deg
            ),
        ));
    }
    Ok(())
}

/// The lab's sampling: a rate from 1 Hz to the simulation's 1 / dt, a cut-off below the
/// Nyquist frequency, a filter order from 1 to 8.
fn validate_measurement(m: &Measurement, dt_s: f64) -> std::result::Result<(), Invalid> {
    for (name, c) in [("kinematics", &m.kinematics), ("force", &m.force)] {
        let field = |f: &str| format!("measurement.{name}.{f}");
        in_range(&field("rate_hz"), c.rate_hz, 1.0, 1.0 / dt_s)?;
        if let Some(fc) = c.cutoff_hz {
            if !(fc.is_finite() && fc > 0.0 && fc < c.rate_hz / 2.0) {
                return Err((
                    field("cutoff_hz"),
                    format!(
                        "{fc} Hz: must lie above 0 and below half the sample rate ({} Hz)",
                        c.rate_hz / 2.0
                    ),
                ));
            }
        }
        if !(1..=8).contains(&c.order) {
            return Err((field("order"), format!("must be 1 to 8, got {}", c.order)));
        }
    }
    Ok(())
}

/// The foot contact's parameters: positive stiffnesses, an exponent in [1, 3], a
/// non-negative dissipation, and bounds that are ordered and hold each value.
fn validate_foot_contact(c: &FootContact) -> std::result::Result<(), Invalid> {
    finite_positive("foot_contact.stiffness", c.stiffness)?;
    finite_positive("foot_contact.toe_stiffness", c.toe_stiffness)?;
    finite_positive(
        "foot_contact.shear_stiffness_n_per_m",
        c.shear_stiffness_n_per_m,
    )?;
    in_range("foot_contact.exponent", c.exponent, 1.0, 3.0)?;
    in_range(
        "foot_contact.dissipation_s_per_m",
        c.dissipation_s_per_m,
        0.0,
        100.0,
    )?;
    let b = &c.bounds;
    for (name, (lo, hi), v, positive) in [
        ("stiffness", b.stiffness, c.stiffness, true),
        ("toe_stiffness", b.toe_stiffness, c.toe_stiffness, true),
        (
            "dissipation_s_per_m",
            b.dissipation_s_per_m,
            c.dissipation_s_per_m,
            false,
        ),
    ] {
        let field = format!("foot_contact.bounds.{name}");
        finite(&field, lo)?;
        finite(&field, hi)?;
        let low_ok = if positive { lo > 0.0 } else { lo >= 0.0 };
        if !low_ok || lo > hi {
            let low = if positive { "> 0" } else { ">= 0" };
            return Err((
                field,
                format!("must be ordered (low <= high) with low {low}, got ({lo}, {hi})"),
            ));
        }
        if v < lo || v > hi {
            return Err((
                format!("foot_contact.{name}"),
                format!("{v} lies outside its bounds ({lo}, {hi})"),
            ));
        }
    }
    Ok(())
}

pub(super) fn validate_outline(f: &Foot) -> std::result::Result<(), Invalid> {
    let o = &f.outline;
    let field = "foot.outline";
    if o.len() < 3 {
        return Err((field.into(), "needs at least 3 points".into()));
    }
    if o.len() > 32 {
        return Err((field.into(), format!("has {} points; at most 32", o.len())));
    }
    for p in o {
        finite(field, p[0])?;
        finite(field, p[1])?;
        if p[1] < -1e-12 {
            return Err((
                field.into(),
                format!("point ({}, {}) lies below the sole line y = 0", p[0], p[1]),
            ));
        }
    }
    let has = |x: f64| {
        o.iter()
            .any(|p| (p[0] - x).abs() < 1e-9 && p[1].abs() < 1e-9)
    };
    if !has(0.0) || !has(f.sole_length_m) {
        return Err((
            field.into(),
            format!(
                "must contain the heel (0, 0) and the ball ({}, 0)",
                f.sole_length_m
            ),
        ));
    }
    let n = o.len();
    for i in 0..n {
        let (a, b, c) = (o[i], o[(i + 1) % n], o[(i + 2) % n]);
        let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
        if cross <= 0.0 {
            return Err((
                field.into(),
                format!(
                    "must be convex and counter-clockwise; it turns the wrong way at point {} ({}, {})",
                    (i + 1) % n,
                    b[0],
                    b[1]
                ),
            ));
        }
    }
    let area = 0.5
        * (0..n)
            .map(|i| o[i][0] * o[(i + 1) % n][1] - o[(i + 1) % n][0] * o[i][1])
            .sum::<f64>();
    if area < 1e-6 {
        return Err((
            field.into(),
            format!(
                "encloses {area:.3e} m^2: not a shoe (at least 1e-6 m^2, a shoe is some 0.02 m^2)"
            ),
        ));
    }
    Ok(())
}

/// Anatomical range of the start posture (rad): hip and knee in (0, pi], ankle within
/// +-40 deg (docs/model.md §8.7).
pub const ANKLE_LIMIT_RAD: f64 = 40.0 * std::f64::consts::PI / 180.0;

/// Checks a scene's condition values; the error is (dotted field path, message). The parts
/// are checked in order, so the first field that fails is the one reported.
pub fn validate(s: &Scene) -> std::result::Result<(), Invalid> {
    posture_and_timing(s)?;
    contact(s)?;
    events(s)?;
    integration(s)?;
    bounds(s)?;
    match_and_targets(s)?;
    Ok(())
}

/// The barbell, the start posture, the activation timings and the hold.
fn posture_and_timing(s: &Scene) -> std::result::Result<(), Invalid> {
    use std::f64::consts::PI;
    if let Some(b) = &s.barbell {
        finite_positive("barbell.mass_kg", b.mass_kg)?;
        in_range("barbell.inertia_kg_m2", b.inertia_kg_m2, 0.0, f64::MAX)?;
        finite("barbell.distance_from_hip_m", b.distance_from_hip_m)?;
    }
    let p = &s.start_posture;
    in_range("start_posture.hip", p.hip, 0.1, PI)?;
    in_range("start_posture.knee", p.knee, 0.1, PI)?;
    in_range(
        "start_posture.ankle",
        p.ankle,
        -ANKLE_LIMIT_RAD,
        ANKLE_LIMIT_RAD,
    )?;
    for j in Joint::ALL {
        let r = s.activation.timing.get(j);
        let n = j.name();
        finite_positive(&format!("activation.timing.{n}.ramp_s"), r.ramp_s)?;
        in_range(
            &format!("activation.timing.{n}.onset_s"),
            r.onset_s,
            0.0,
            10.0,
        )?;
        if let Some(a) = r.initial.level() {
            in_range(&format!("activation.timing.{n}.initial"), a, 0.0, 1.0)?;
        }
        let plateau = format!("activation.timing.{n}.plateau");
        in_range(&plateau, r.plateau, 0.0, 1.0)?;
        if r.plateau <= 0.0 {
            return Err((
                plateau,
                "must be above 0 (a generator that never activates)".into(),
            ));
        }
    }
    in_range("hold_s", s.hold_s, 0.0, 10.0)?;
    Ok(())
}

/// The contact settings, and the scene's choice among them.
fn contact(s: &Scene) -> std::result::Result<(), Invalid> {
    if s.contact_settings.is_empty() {
        return Err(("contact_settings".into(), "defines no setting".into()));
    }
    for (name, c) in &s.contact_settings {
        let field = |f: &str| format!("contact_settings.{name}.{f}");
        match c {
            ContactModel::Soft {
                natural_frequency_hz,
                damping_ratio,
            } => {
                finite_positive(&field("natural_frequency_hz"), *natural_frequency_hz)?;
                finite_positive(&field("damping_ratio"), *damping_ratio)?;
            }
            ContactModel::CompliantPlate {
                stiffness_n_per_m,
                damping_ns_per_m,
                plate_mass_kg,
            } => {
                finite_positive(&field("stiffness_n_per_m"), *stiffness_n_per_m)?;
                in_range(&field("damping_ns_per_m"), *damping_ns_per_m, 0.0, 1e7)?;
                finite_positive(&field("plate_mass_kg"), *plate_mass_kg)?;
                let sink = s.total_mass_kg() * s.gravity_m_s2 / stiffness_n_per_m;
                if sink > 0.25 {
                    return Err((
                        field("stiffness_n_per_m"),
                        format!(
                            "the plate would sink {sink:.3} m under the model's weight; at most 0.25 m"
                        ),
                    ));
                }
            }
            ContactModel::HuntCrossley {
                force_updates,
                solver_iterations,
            } => {
                if !(1..=MAX_FORCE_UPDATES).contains(force_updates) {
                    return Err((
                        field("force_updates"),
                        format!("must be 1 to {MAX_FORCE_UPDATES}, got {force_updates}"),
                    ));
                }
                if !(1..=64).contains(solver_iterations) {
                    return Err((
                        field("solver_iterations"),
                        format!("must be 1 to 64, got {solver_iterations}"),
                    ));
                }
            }
            ContactModel::Rigid | ContactModel::RapierDefault => {}
        }
    }
    if !s.contact_settings.contains_key(&s.contact) {
        return Err((
            "contact".into(),
            format!(
                "`{}` is not one of contact_settings ({})",
                s.contact,
                s.contact_settings
                    .keys()
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    Ok(())
}

/// Friction, the toe-off detection, the flight limits and gravity.
fn events(s: &Scene) -> std::result::Result<(), Invalid> {
    in_range("friction", s.friction, 0.0, 10.0)?;
    finite_positive("toe_off_threshold_n", s.toe_off_threshold_n)?;
    in_range("toe_off_confirm_s", s.toe_off_confirm_s, 0.0, 0.1)?;
    in_range(
        "flight_limit_stiffness_nm_per_rad",
        s.flight_limit_stiffness_nm_per_rad,
        0.0,
        1e6,
    )?;
    in_range(
        "flight_limit_damping_nms_per_rad",
        s.flight_limit_damping_nms_per_rad,
        0.0,
        1e5,
    )?;
    Ok(())
}

/// The integration settings, and the number of steps they make.
fn integration(s: &Scene) -> std::result::Result<(), Invalid> {
    finite_positive("gravity_m_s2", s.gravity_m_s2)?;
    let i = &s.integration;
    finite_positive("integration.dt_s", i.dt_s)?;
    if i.dt_s > 0.01 {
        return Err((
            "integration.dt_s".into(),
            format!("must be at most 0.01 s, got {}", i.dt_s),
        ));
    }
    if i.solver_iterations == 0 || i.solver_iterations > 64 {
        return Err((
            "integration.solver_iterations".into(),
            format!("must be 1 to 64, got {}", i.solver_iterations),
        ));
    }
    for (name, n) in [
        ("push_off", i.toe_extra_iterations.push_off),
        ("flight", i.toe_extra_iterations.flight),
    ] {
        if n > 64 {
            return Err((
                format!("integration.toe_extra_iterations.{name}"),
                format!("must be 0 to 64, got {n}"),
            ));
        }
    }
    finite_positive("integration.end_s", i.end_s)?;
    in_range(
        "integration.allowed_penetration_m",
        i.allowed_penetration_m,
        0.0,
        0.01,
    )?;
    // A rollout's record holds a row (about 230 bytes) per step: at most about 230 MB.
    if i.end_s / i.dt_s > MAX_STEPS as f64 {
        return Err((
            "integration.end_s".into(),
            format!(
                "{:.0} steps, more than {MAX_STEPS} (a rollout records every step): lower \
                 end_s or raise dt_s",
                (i.end_s / i.dt_s).ceil()
            ),
        ));
    }
    Ok(())
}

/// The search and optimisation bounds.
fn bounds(s: &Scene) -> std::result::Result<(), Invalid> {
    for (which, b) in [
        ("search_bounds", &s.search_bounds),
        ("optimize_bounds", &s.optimize_bounds),
    ] {
        for (name, [lo, hi], min) in [("ramp_s", b.ramp_s, 1e-3), ("onset_s", b.onset_s, 0.0)] {
            let field = format!("{which}.{name}");
            if lo > hi {
                return Err((
                    field,
                    format!("the lower bound {lo} is above the upper bound {hi}"),
                ));
            }
            in_range(&field, lo, min, 10.0)?;
            in_range(&field, hi, lo, 10.0)?;
        }
    }
    Ok(())
}

/// The match scales and the measured targets.
fn match_and_targets(s: &Scene) -> std::result::Result<(), Invalid> {
    let m = &s.match_scales;
    finite_positive("match_scales.peak_grf_n", m.peak_grf_n)?;
    finite_positive("match_scales.peak_grf_time_s", m.peak_grf_time_s)?;
    finite_positive("match_scales.propulsive_time_s", m.propulsive_time_s)?;
    let t = &s.targets;
    for (name, v) in [
        ("targets.com_vy_m_s", t.com_vy_m_s),
        ("targets.jump_height_m", t.jump_height_m),
        ("targets.peak_grf_n", t.peak_grf_n),
        (
            "targets.peak_grf_before_toe_off_s",
            t.peak_grf_before_toe_off_s,
        ),
        ("targets.propulsive_s", t.propulsive_s),
        ("targets.flight_s", t.flight_s),
        ("targets.hip_angle_deg", t.hip_angle_deg),
        ("targets.knee_angle_deg", t.knee_angle_deg),
        ("targets.ankle_angle_deg", t.ankle_angle_deg),
        ("targets.hip_vy_m_s", t.hip_vy_m_s),
        ("targets.barbell_vy_m_s", t.barbell_vy_m_s),
        (
            "targets.peak_omega_deg_s.hip",
            t.peak_omega_deg_s.map(|p| p.hip),
        ),
        (
            "targets.peak_omega_deg_s.knee",
            t.peak_omega_deg_s.map(|p| p.knee),
        ),
        (
            "targets.peak_omega_deg_s.ankle",
            t.peak_omega_deg_s.map(|p| p.ankle),
        ),
    ] {
        if let Some(v) = v {
            finite(name, v)?;
        }
    }
    Ok(())
}
