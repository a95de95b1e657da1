//! Physics checks of the rapier model that can fail: conservation laws, statics,
//! impulse-momentum, time-step convergence, constraint errors, determinism, outcomes.

use crate::common;

use common::{horizontal_impulse_and_momentum, run, scene, sets, SHIPPED};
use squatjump::analysis::{net_vertical_impulse, summarize};
use squatjump::engine::DVec2;
use squatjump::rollout::Rollout;
use squatjump::{Model, Outcome, Override};

#[test]
fn free_flight_com_falls_at_g_and_angular_momentum_is_conserved() {
    let sc = scene("sj_bw.ron", &sets(&["integration.end_s=0.4"]));
    let model = Model::build(&sc);
    let (a, drift) = Rollout::free_flight_drift(&model, DVec2::new(0.8, 4.0), 3.0, 600)
        .expect("free flight ended early");
    let g = sc.gravity_m_s2;
    // Measured (f64, dt 0.4 ms): |a_y + g| 4.4e-13 m/s^2, |a_x| 2.3e-14 m/s^2, angular
    // momentum drift 1.7e-5 of L; the tolerances are about 3 to 5 times those.
    let (ey, ex, dl) = ((a.y + g).abs(), a.x.abs(), drift.abs());
    assert!(
        ey <= 2e-12,
        "COM vertical acceleration off g by {ey:e} m/s^2 (measured 4.4e-13)"
    );
    assert!(
        ex <= 1e-13,
        "COM horizontal acceleration {ex:e} m/s^2 (measured 2.3e-14)"
    );
    assert!(
        dl <= 5e-5,
        "angular momentum about the COM drifts by {dl:e} of itself (measured 1.7e-5)"
    );
}

#[test]
fn static_hold_carries_body_weight_and_keeps_the_posture() {
    for name in SHIPPED {
        let sc = scene(name, &sets(&["hold_s=2.0", "integration.end_s=0.55"]));
        let res = run(&sc);
        assert_eq!(res.outcome, Outcome::NoTakeoff, "{name}");
        let w = res.total_mass_kg * res.gravity_m_s2;
        let first = res.record[0];
        // Measured: |GRF - W| at most 5.4e-5 W (SJ+25kg), the joints within 0.0075 deg.
        for s in res.record.iter().filter(|s| s.t >= 0.05) {
            let off = ((s.grf_y - w) / w).abs();
            assert!(
                off <= 1.5e-4,
                "{name}: GRF {} vs weight {w} at t = {}: {off:e} of W (measured at most \
                 5.4e-5)",
                s.grf_y,
                s.t
            );
        }
        let p = sc.start_posture;
        let last = res.record.last().unwrap();
        for (i, start) in [p.hip, p.knee, p.ankle].into_iter().enumerate() {
            for s in [&first, last] {
                let moved = (s.angle[i] - start).abs().to_degrees();
                assert!(
                    moved < 0.02,
                    "{name}: joint {i} moved {moved} deg by t = {} (measured at most 0.0075)",
                    s.t
                );
            }
        }
    }
}

/// The force plate extracts every vertical impulse (all substeps, signs, colliders), or with
/// the Hunt–Crossley contact reads the forces applied over each step: either way an
/// accounting identity, so the tolerance is a few times the rounding measured (at most
/// 1.3e-13 of M v, SJ+50kg, with both contacts): a missed substep, collider or force fails.
#[test]
fn impulse_momentum_holds_over_the_push_off() {
    for contact in ["rigid", "hunt-crossley"] {
        for name in SHIPPED {
            let res = run(&scene(name, &[Override::Contact(contact.into())]));
            let to = res.toe_off.expect("toe-off");
            let impulse = net_vertical_impulse(&res, to);
            let momentum = res.total_mass_kg * res.record[to].com_v[1];
            let off = ((impulse - momentum) / momentum).abs();
            assert!(
                off <= 5e-13,
                "{name} ({contact}): integral of (GRF - W) = {impulse} N s, M v = {momentum} \
                 N s: {off:e} of M v (measured at most 1.3e-13)"
            );
        }
    }
}

/// Horizontally the plate reads the contacts' friction impulses (summed over the substeps)
/// and the toe slot's, of which rapier keeps only the last substep, scaled to the step: the
/// residual against M v_x measures that approximation (5.6e-5 of M v_x for SJbw, 2.2e-4
/// Model A, 1.8e-4 SJ+25kg, 8.8e-4 SJ+50kg). Each tolerance is 3 times its measured value.
#[test]
fn horizontal_impulse_momentum_holds_over_the_push_off() {
    for (name, measured) in [
        ("sj_bw.ron", 5.6e-5),
        ("sj_bw_model_a.ron", 2.2e-4),
        ("sj_25kg.ron", 1.8e-4),
        ("sj_50kg.ron", 8.8e-4),
    ] {
        let (impulse, momentum) = horizontal_impulse_and_momentum(&run(&scene(name, &[])));
        let off = ((impulse - momentum) / momentum).abs();
        assert!(
            off <= 3.0 * measured,
            "{name}: integral of GRF_x = {impulse} N s, M v_x = {momentum} N s: {off:e} of \
             M v_x (measured {measured:e})"
        );
    }
}

#[test]
fn halving_the_time_step_changes_jump_height_by_under_1_mm() {
    for name in SHIPPED {
        let base = scene(name, &[]);
        let dt = base.integration.dt_s;
        let h1 = summarize(&run(&base)).jump_height_m.expect("jump");
        let half = scene(name, &[squatjump::Override::Dt(dt / 2.0)]);
        let h2 = summarize(&run(&half)).jump_height_m.expect("jump");
        assert!(
            (h1 - h2).abs() < 1e-3,
            "{name}: h(dt = {dt}) = {h1}, h(dt/2) = {h2}"
        );
    }
}

/// The same halving on 16 activation timing sets drawn by seed inside each shipped scene's
/// search bounds (`bench::draw_timings`, seed 1), to toe-off. This does NOT meet the 1 mm
/// criterion: measured (dt 0.4 ms, 4 substeps) the largest change is 1.33 mm (SJbw), 1.71 mm
/// (Model A), 1.22 mm (SJ+25kg), 0.69 mm (SJ+50kg); 13 of the 64 sets move by 0.5 mm or more.
/// The velocity converges at first order, but the instant the GRF's tail crosses the 10 N
/// threshold moves by up to 1.6 ms with dt (docs/performance.md, "What was tried"). The bound
/// is 1.5 times the largest measured change, so that a loss of accuracy fails; `cargo run
/// --release --example diag_convergence` prints every set.
#[test]
fn halving_the_time_step_on_16_drawn_timing_sets_stays_within_its_measured_bound() {
    // The drawn sets that jump at both steps, of 16: a set whose plate unloads while the COM
    // falls is a collapse (outcome fell), not a jump of h = 0 as it once counted. Measured:
    // 15 (SJbw), 9 (Model A), 15 (SJ+25kg), 5 (SJ+50kg).
    for (name, measured_mm, min_jumps) in [
        ("sj_bw.ron", 1.33, 14),
        ("sj_bw_model_a.ron", 1.71, 8),
        ("sj_25kg.ron", 1.22, 14),
        ("sj_50kg.ron", 0.69, 4),
    ] {
        let (worst, jumps) = common::largest_dt_halving_change_mm(&scene(name, &[]));
        assert!(jumps >= min_jumps, "{name}: only {jumps} of 16 sets jump");
        assert!(
            worst <= 1.5 * measured_mm,
            "{name}: halving dt moves h by up to {worst:.3} mm (measured {measured_mm})"
        );
    }
}

/// Largest constraint errors over a run to landing, as measured (dt 0.4 ms, 4 substeps):
/// main joints and ball at most 5.8e-6 m; the toe's inner joints and its largest bend per
/// scene. Gaps may reach 3 times the measured value; the bend 1.25 times (an angle cannot
/// grow tenfold, and 90 deg is a folded toe).
#[test]
fn joints_hold_together_and_the_toe_never_folds() {
    for (name, toe_gap, bend_deg) in [
        ("sj_bw.ron", 6.9e-5, 49.3),
        ("sj_bw_model_a.ron", 7.0e-5, 39.1),
        ("sj_25kg.ron", 7.6e-4, 33.6),
        ("sj_50kg.ron", 7.6e-5, 68.9),
    ] {
        let res = run(&scene(name, &[]));
        let c = res.constraint;
        for (j, gap) in [
            ("hip", c.main_joint_gap_m.hip),
            ("knee", c.main_joint_gap_m.knee),
            ("ankle", c.main_joint_gap_m.ankle),
            ("ball", c.ball_gap_m),
        ] {
            assert!(
                gap < 1.75e-5,
                "{name}: {j} anchors {gap:e} m apart (measured at most 5.8e-6)"
            );
        }
        assert!(
            c.toe_gap_m < 3.0 * toe_gap,
            "{name}: toe joints {:e} m apart (measured {toe_gap:e})",
            c.toe_gap_m
        );
        let bend = c.toe_bend_rad.to_degrees();
        assert!(
            bend < 1.25 * bend_deg,
            "{name}: a toe joint bent {bend} deg (measured {bend_deg})"
        );
    }
}

#[test]
fn two_runs_give_bit_identical_records() {
    let sc = scene("sj_25kg.ron", &[]);
    let a = run(&sc);
    let b = run(&sc);
    assert_eq!(a.record.len(), b.record.len());
    let bits = |s: &squatjump::rollout::Sample| {
        let mut v: Vec<u64> = vec![s.t.to_bits(), s.grf_x.to_bits(), s.grf_y.to_bits()];
        for x in s
            .angle
            .iter()
            .chain(&s.omega)
            .chain(&s.torque)
            .chain(&s.com)
            .chain(&s.com_v)
        {
            v.push(x.to_bits());
        }
        v
    };
    for (x, y) in a.record.iter().zip(&b.record) {
        assert_eq!(bits(x), bits(y), "records differ at t = {}", x.t);
    }
}

#[test]
fn every_shipped_scene_jumps_and_loads_jump_lower() {
    let h = |name: &str| {
        let s = summarize(&run(&scene(name, &[])));
        assert_eq!(s.outcome, Outcome::Jumped, "{name}");
        s.jump_height_m.unwrap()
    };
    let bw = h("sj_bw.ron");
    let a = h("sj_bw_model_a.ron");
    let kg25 = h("sj_25kg.ron");
    let kg50 = h("sj_50kg.ron");
    // A load jumps lower, and a heavier one lower still (same subject, same timings). Model A
    // against Model B has no physical order (two fits of the same athlete): it must jump.
    assert!(kg50 < kg25 && kg25 < bw, "bw {bw}, +25 {kg25}, +50 {kg50}");
    assert!(a > 0.0, "Model A jumps {a} m");
}

#[test]
fn collapse_is_reported_as_a_fall_and_an_explosion_as_divergence() {
    // Almost no strength: the model sinks into the squat and collapses.
    let weak = scene(
        "sj_bw.ron",
        &sets(&[
            "subject.generators.strength=(hip: 0.01, knee: 0.01, ankle: 0.01)",
            "integration.end_s=0.6",
        ]),
    );
    let s = summarize(&run(&weak));
    assert_eq!(s.outcome, Outcome::Fell);
    assert!(s.jump_height_m.is_none() && s.toe_off_time_s.is_none());
    // An explosion: the thighs thrown at 10 km/s exceed 100 m/s in the first step. (An absurd
    // strength such as 1e4 no longer passes validation.)
    let mut model = Model::build(&scene("sj_bw.ron", &[]));
    let thighs = model.placement.handles.thighs;
    model.world.bodies[thighs].set_linvel(squatjump::engine::vec2(1e4, 0.0), true);
    let s = summarize(&squatjump::simulate(
        &model,
        squatjump::RolloutOptions::default(),
    ));
    assert_eq!(s.outcome, Outcome::Diverged);
    for v in [
        s.jump_height_m,
        s.com_vy_toe_off_m_s,
        s.toe_off_time_s,
        s.peak_grf_n,
        s.propulsive_time_s,
    ] {
        assert!(v.is_none(), "a diverged run reports no figures: {s:?}");
    }
    assert!(s.peak_torque_nm.is_none() && s.angles_toe_off_rad.is_none());
}
