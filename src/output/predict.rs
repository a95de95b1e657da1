//! Human reports of the load study and the one-repetition maximum (docs/model.md §12, §13).

use std::fmt::Write;

use crate::predict::arrival::Arrival;
use crate::predict::ceiling::{LiftCeiling, StaticCeiling};
use crate::predict::loads::LoadsReport;
use crate::predict::one_rep_max::{Attempt, OneRepMaxReport};
use crate::scene::Scene;

/// The athlete's half-squat one-repetition maximum (docs/model.md §9): lifted, kg.
pub const ATHLETE_LIFTED_KG: f64 = 145.0;

/// The load study as a table and the regression.
pub fn loads_text(scene: &Scene, r: &LoadsReport, threads: usize) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{} — jump height against load (docs/model.md §12), {} seed {}, budget {} per load, \
         {threads} thread(s), {:.1} s{}",
        scene.name,
        r.method,
        r.seed,
        r.budget,
        r.wall_s,
        if r.interrupted {
            " (interrupted: resume from the checkpoints)"
        } else {
            ""
        }
    );
    let _ = writeln!(
        o,
        "  {:>9} {:>11} {:>11} {:>12} {:>13}  limits",
        "load (kg)", "height (m)", "outcome", "evaluations", "residual (m)"
    );
    for p in &r.points {
        let residual = r
            .fit_loads_kg
            .iter()
            .position(|&l| l == p.load_kg)
            .and_then(|i| r.residuals_m.get(i))
            .map_or("-".to_string(), |v| format!("{v:+.4}"));
        let _ = writeln!(
            o,
            "  {:>9} {:>11} {:>11} {:>12} {:>13}  {}",
            p.load_kg,
            p.jump_height_m.map_or("-".into(), |h| format!("{h:.4}")),
            p.outcome.name(),
            p.evaluations,
            residual,
            if p.limit_violations.is_empty() {
                "-".to_string()
            } else {
                p.limit_violations.join(", ")
            }
        );
    }
    if let (Some(b0), Some(b1), Some(se0), Some(se1), Some(t0), Some(t1), Some(c0), Some(c1)) = (
        r.b0_m,
        r.b1_m_per_kg,
        r.se_b0,
        r.se_b1,
        r.t_b0,
        r.t_b1,
        r.ci_b0_m,
        r.ci_b1_m_per_kg,
    ) {
        let _ = writeln!(
            o,
            "  H = b0 + b1 load over {} loads (95 % intervals with t = {:.3}):",
            r.fit_loads_kg.len(),
            r.t_975.unwrap_or(f64::NAN)
        );
        let _ = writeln!(
            o,
            "    b0 = {b0:.4} m        (se {se0:.4}, t {t0:.1}, 95 % {:.4} to {:.4})",
            c0[0], c0[1]
        );
        let _ = writeln!(
            o,
            "    b1 = {:.3} mm/kg    (se {:.3}, t {t1:.1}, 95 % {:.3} to {:.3})",
            b1 * 1e3,
            se1 * 1e3,
            c1[0] * 1e3,
            c1[1] * 1e3
        );
        let _ = writeln!(o, "    R^2 = {:.4}", r.r2.unwrap_or(f64::NAN));
    }
    if let Some(z) = r.zero_height_load_kg {
        let ci = r.zero_height_load_ci_kg.map_or(String::new(), |c| {
            format!(", 95 % {:.1} to {:.1} kg", c[0], c[1])
        });
        let _ = writeln!(
            o,
            "  H = 0 at {z:.1} kg (se {:.1} kg by the delta method{ci})",
            r.zero_height_load_se_kg.unwrap_or(f64::NAN)
        );
    }
    if !r.no_takeoff_loads.is_empty() {
        let list: Vec<String> = r.no_takeoff_loads.iter().map(|l| format!("{l}")).collect();
        let _ = writeln!(o, "  no take-off at: {} kg", list.join(", "));
    }
    for m in &r.messages {
        let _ = writeln!(o, "  note: {m}");
    }
    o
}

fn attempt_row(o: &mut String, a: &Attempt) {
    let _ = writeln!(
        o,
        "  {:>9} {:>7} {:>10.3} {:>11} {:>7}/{:<7} {:>8}",
        a.load_kg,
        if a.lifted { "lifted" } else { "failed" },
        a.best_score,
        a.outcome.name(),
        a.evaluations,
        a.budget,
        a.final_time_s.map_or("-".into(), |t| format!("{t:.3}"))
    );
}

/// The one-repetition maximum: every load tried, the result beside the athlete's.
pub fn one_rep_max_text(scene: &Scene, r: &OneRepMaxReport) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{} — one-repetition maximum from {} (docs/model.md §13), {} seed {}, \
         {:.1} s{}",
        scene.name,
        if r.start_posture_deg.is_some() {
            "a searched half-squat posture"
        } else {
            "the start posture"
        },
        r.method,
        r.seed,
        r.wall_s,
        if r.interrupted {
            " (interrupted: resume from the checkpoints)"
        } else {
            ""
        }
    );
    let _ = writeln!(
        o,
        "  standing: hip and knee within {:.1} deg of 180 deg, bar at most {:.3} m below its \
         standing height ({:.3} m above the start), balanced (the extrapolated COM over the \
         sole); no GRF below the toe-off threshold",
        r.standing.angle_tol_rad.to_degrees(),
        r.standing.height_tol_m,
        r.standing_rise_m
    );
    let _ = writeln!(
        o,
        "  lift timings searched within ramps {:.0}-{:.0} ms, knee and ankle onsets {:.0}-{:.0} ms",
        r.bounds.ramp_s[0] * 1e3,
        r.bounds.ramp_s[1] * 1e3,
        r.bounds.onset_s[0] * 1e3,
        r.bounds.onset_s[1] * 1e3
    );
    let _ = writeln!(
        o,
        "  {:>9} {:>7} {:>10} {:>11} {:>15} {:>8}",
        "load (kg)", "result", "best score", "best run", "evals/budget", "end (s)"
    );
    let mut all: Vec<&Attempt> = r.lifted.iter().chain(&r.failed).collect();
    all.sort_by(|a, b| a.load_kg.total_cmp(&b.load_kg));
    for a in all {
        attempt_row(&mut o, a);
    }
    match r.one_rep_max_kg {
        Some(kg) => {
            let _ = writeln!(
                o,
                "  1RM: {kg} kg{} (the athlete: {ATHLETE_LIFTED_KG} kg lifted, 150-155 kg failed)",
                r.failed_kg
                    .map_or(String::new(), |f| format!(", failed at {f} kg"))
            );
        }
        None => {
            let _ = writeln!(o, "  1RM: no load was lifted");
        }
    }
    if let Some(t) = &r.timings {
        let list: Vec<String> = t
            .iter()
            .filter(|(k, _)| !k.ends_with("_rad"))
            .map(|(k, v)| match k.ends_with("_s") {
                true => format!("{k} {:.1} ms", v * 1e3),
                // An activation level (a plateau, a fall's end level), 0 to 1.
                false => format!("{k} {v:.3}"),
            })
            .collect();
        let _ = writeln!(o, "  timings: {}", list.join(", "));
    }
    if let Some([hip, knee, ankle]) = r.start_posture_deg {
        let _ = writeln!(
            o,
            "  its start posture (searched): hip {hip:.1} deg, knee {knee:.1} deg, ankle {ankle:.1} deg"
        );
    }
    if let Some(a) = r.final_angles_rad {
        let _ = writeln!(
            o,
            "  at standing: hip {:.1} deg, knee {:.1} deg, ankle {:.1} deg",
            a.hip.to_degrees(),
            a.knee.to_degrees(),
            a.ankle.to_degrees()
        );
    }
    if let Some(a) = &r.arrival {
        arrival_line(&mut o, a);
    }
    ceiling_lines(&mut o, &r.static_ceiling);
    if let Some(b) = &r.best_half_squat_ceiling {
        let _ = writeln!(
            o,
            "  highest static ceiling of the half squat's postures that can be held: {} at hip \
             {:.1} deg, knee {:.1} deg, ankle {:.1} deg",
            ceiling_words(b),
            b.angles_rad.hip.to_degrees(),
            b.angles_rad.knee.to_degrees(),
            b.angles_rad.ankle.to_degrees()
        );
    }
    let mut failed: Vec<&Attempt> = r.failed.iter().collect();
    failed.sort_by(|a, b| a.load_kg.total_cmp(&b.load_kg));
    for a in failed {
        if let Some(why) = &a.cannot_hold {
            let _ = writeln!(o, "  note: {} kg was not searched: {why}", a.load_kg);
        }
    }
    for m in &r.messages {
        let _ = writeln!(o, "  note: {m}");
    }
    o
}

/// How the lift arrives at standing, and whether its activations run on take it off the
/// ground: standing as the lift counts it does not ask that it stop there.
fn arrival_line(o: &mut String, a: &Arrival) {
    let after = match (a.flight_after_s, a.flight_s) {
        (Some(t), Some(f)) => format!(
            "it leaves the ground {:.0} ms later and flies {:.0} ms (a hop, not a stop)",
            t * 1e3,
            f * 1e3
        ),
        (Some(t), None) => format!("it leaves the ground {:.0} ms later", t * 1e3),
        (None, _) => "it stays on the ground".into(),
    };
    let _ = writeln!(
        o,
        "  arrival: the COM rises at {:.2} m/s at standing (at least {:.1} cm more); run on \
         past standing with its activations, {after}",
        a.com_vy_m_s,
        a.ballistic_rise_m * 100.0
    );
}

/// A posture's ceiling in words: the load and its limiting joint, or no ceiling.
fn ceiling_words(c: &StaticCeiling) -> String {
    match (c.ceiling_kg, c.limiting_joint) {
        (Some(kg), Some(j)) => format!("{kg:.1} kg ({j}-limited)"),
        _ => "none (every joint holds the heaviest load tried)".into(),
    }
}

/// The static ceiling's lines (docs/model.md §13): the start posture's with each joint's
/// needed and available torques at it, and the path's lowest with its posture.
fn ceiling_lines(o: &mut String, c: &LiftCeiling) {
    let s = &c.start;
    let torques: Vec<String> = [
        ("hip", s.needed_torque_nm.hip, s.available_torque_nm.hip),
        ("knee", s.needed_torque_nm.knee, s.available_torque_nm.knee),
        (
            "ankle",
            s.needed_torque_nm.ankle,
            s.available_torque_nm.ankle,
        ),
    ]
    .iter()
    .map(|(j, need, have)| format!("{j} {need:.0}/{have:.0}"))
    .collect();
    let _ = writeln!(
        o,
        "  static ceiling of the start posture: {}; needed/available N m there: {} \
         (full activation, at rest; a reference, not a bound: a lift can exceed it by changing \
         posture or with momentum)",
        ceiling_words(s),
        torques.join(", ")
    );
    let m = &c.path_minimum;
    let _ = writeln!(
        o,
        "  lowest static ceiling on the straight path to standing ({} postures): {} at hip \
         {:.1} deg, knee {:.1} deg, ankle {:.1} deg ({:.0} % of the way)",
        c.path_postures,
        ceiling_words(m),
        m.angles_rad.hip.to_degrees(),
        m.angles_rad.knee.to_degrees(),
        m.angles_rad.ankle.to_degrees(),
        c.path_minimum_fraction * 100.0
    );
}
