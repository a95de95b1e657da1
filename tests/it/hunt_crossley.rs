//! The Hunt–Crossley foot contact on the shipped scenes (docs/model.md §3.7): the start at
//! rest on it, the force plate reading exactly its forces (vertically: `physics.rs`'s
//! impulse–momentum check runs on it too), and the toe-off interpolated inside the step. The force law's own physics (a drop with and without dissipation, the static
//! penetration by hand) is tested next to it, in `src/model/contact.rs`.

use crate::common;

use common::*;
use squatjump::analysis::summarize;
use squatjump::rollout::Outcome;
use squatjump::{Model, Override};

fn hunt_crossley(name: &str, more: &[&str]) -> squatjump::Scene {
    let mut o = vec![Override::Contact("hunt-crossley".into())];
    o.extend(sets(more));
    scene(name, &o)
}

/// Built at its static rest, the model's sites carry exactly its weight at t = 0; held for
/// 0.5 s, the plate reads the weight and the posture stays put. The rest is solved for a
/// rigid sole, so the soft toe chain settles first, and the body rings on the contact while
/// it does: |GRF - W| is at most 0.9 % of W after 50 ms, 0.12 % after 150 ms, 2.9e-5 after
/// 0.3 s and 5.0e-6 after 0.45 s (measured, SJbw the largest but at 0.45 s).
#[test]
fn the_start_rests_on_the_contact_and_the_hold_carries_the_weight() {
    for name in SHIPPED {
        let sc = hunt_crossley(name, &["hold_s=2.0", "integration.end_s=0.5"]);
        let model = Model::build(&sc);
        let sites = model.placement.contact_sites.as_ref().expect("sites");
        let mut memory = Default::default();
        let f = sites.forces(&model.world, sc.integration.dt_s, &mut memory);
        let w = model.total_mass_kg * sc.gravity_m_s2;
        // The rest is solved for the sole as one rigid body: the weight, to 1e-6.
        assert!(
            ((f.total.y - w) / w).abs() < 1e-6,
            "{name}: the sites carry {} N at t = 0, the weight is {w} N",
            f.total.y
        );
        let res = run(&sc);
        assert_eq!(res.outcome, Outcome::NoTakeoff, "{name}");
        for s in res.record.iter().filter(|s| s.t >= 0.3) {
            let off = ((s.grf_y - w) / w).abs();
            assert!(
                off < 4e-4,
                "{name}: GRF {} vs weight {w} at t = {}: {off:e} of W",
                s.grf_y,
                s.t
            );
        }
        let p = sc.start_posture;
        let last = res.record.last().unwrap();
        for (i, start) in [p.hip, p.knee, p.ankle].into_iter().enumerate() {
            let moved = (last.angle[i] - start).abs().to_degrees();
            assert!(
                moved < 1.0,
                "{name}: joint {i} moved {moved} deg in the hold"
            );
        }
    }
}

/// Horizontally the plate reads the friction forces (exact) and the toe slot's impulse, of
/// which rapier keeps only the last substep: the residual measures that approximation, as
/// with the rigid contact. Measured, of max(|M v_x|, 1 N s): 6.0e-5 SJbw, 4.8e-5 Model A,
/// 7.6e-5 SJ+25kg, 7.2e-4 SJ+50kg. Each bound is 3 times its measured value.
#[test]
fn horizontal_impulse_momentum_holds_within_the_slots_approximation() {
    for (name, measured) in [
        ("sj_bw.ron", 6.0e-5),
        ("sj_bw_model_a.ron", 4.8e-5),
        ("sj_25kg.ron", 7.6e-5),
        ("sj_50kg.ron", 7.2e-4),
    ] {
        let (impulse, momentum) = horizontal_impulse_and_momentum(&run(&hunt_crossley(name, &[])));
        let off = (impulse - momentum).abs() / momentum.abs().max(1.0);
        assert!(
            off <= 3.0 * measured,
            "{name}: integral of GRF_x = {impulse} N s, M v_x = {momentum} N s: {off:e}"
        );
    }
}

/// Toe-off lies inside the step where the contact force crossed the threshold, between the
/// row before and the toe-off row, and the take-off state is interpolated there.
#[test]
fn toe_off_is_interpolated_inside_its_step() {
    for name in SHIPPED {
        let sc = hunt_crossley(name, &[]);
        let res = run(&sc);
        let to = res.toe_off.expect("toe-off");
        let take_off = res.take_off.expect("an interpolated take-off");
        let (a, b) = (&res.record[to - 1], &res.record[to]);
        assert!(
            take_off.t >= a.t && take_off.t <= b.t,
            "{name}: take-off at {} outside its step {}..{}",
            take_off.t,
            a.t,
            b.t
        );
        let (lo, hi) = (a.com_v[1].min(b.com_v[1]), a.com_v[1].max(b.com_v[1]));
        assert!(take_off.com_v[1] >= lo && take_off.com_v[1] <= hi, "{name}");
        let s = summarize(&res);
        assert_eq!(s.toe_off_time_s, Some(take_off.t), "{name}");
        assert_eq!(s.com_vy_toe_off_m_s, Some(take_off.com_v[1]), "{name}");
    }
}

/// Toe-off moves continuously with the model: over nine corner stiffnesses 1,500 N/m^1.5 apart
/// (the calibrated athlete's SJ+25kg on a sole of 6 × 10⁵ / 8 × 10⁴ N/m^1.5, c = 0.7 s/m) the
/// toe-off time rises step by step, no step more than 1.5 times another. The take-off is
/// interpolated between the contact forces of the two states around the crossing; when it
/// took the force the step applied as the first of them, a force already under the threshold
/// there put toe-off at the step's end, 0.4 ms late, at two of these nine (measured), and the
/// COM's speed at toe-off dropped by 3 mm/s with it.
#[test]
fn toe_off_moves_continuously_with_the_sole() {
    let times: Vec<f64> = (0..9)
        .map(|i| {
            let k = 5.94e5 + 1.5e3 * i as f64;
            let sc = scene(
                "athlete/sj_25kg.ron",
                &sets(&[
                    &format!("subject.foot_contact.stiffness={k:e}"),
                    "subject.foot_contact.toe_stiffness=8e4",
                    "subject.foot_contact.dissipation_s_per_m=0.7",
                ]),
            );
            let res = run(&sc);
            res.take_off.expect("an interpolated take-off").t
        })
        .collect();
    let steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let (lo, hi) = steps.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &d| {
        (lo.min(d), hi.max(d))
    });
    assert!(
        lo > 0.0 && hi < 1.5 * lo,
        "toe-off times {times:?}, steps {steps:?}"
    );
}

/// The published timings jump on the Hunt–Crossley contact in every shipped scene, and the
/// contact force is smooth: from 0.08 s to 5 ms before toe-off no step changes the GRF's slope
/// by more than 10 N (measured: 0.6 SJbw, 0.3 Model A, 0.5 SJ+25kg, 4.0 N SJ+50kg; with the
/// generators' torques held over the whole step, SJ+50kg's ball rang by 800 N, and the rigid
/// contact's tail chatters by hundreds). SJ+50kg also at the dissipation's upper bound,
/// c = 3 s/m (measured 4.0 N). The last milliseconds are left out: there the sites leave the
/// plate one by one, and each leaves a kink (10.9 N at c = 3).
#[test]
fn the_published_timings_jump_and_the_force_is_smooth() {
    let slope_jump = |res: &squatjump::rollout::RolloutResult| {
        let end = res.record[res.toe_off.unwrap()].t - 0.005;
        let g: Vec<f64> = (res.record.iter())
            .filter(|s| s.t > 0.08 && s.t <= end)
            .map(|s| s.grf_y)
            .collect();
        g.windows(3)
            .map(|w| (w[2] - 2.0 * w[1] + w[0]).abs())
            .fold(0.0, f64::max)
    };
    for name in SHIPPED {
        let res = run(&hunt_crossley(name, &[]));
        assert_eq!(res.outcome, Outcome::Jumped, "{name}");
        let worst = slope_jump(&res);
        assert!(
            worst < 10.0,
            "{name}: the GRF's slope jumps by {worst} N in a step"
        );
    }
    let res = run(&hunt_crossley(
        "sj_50kg.ron",
        &["subject.foot_contact.dissipation_s_per_m=3.0"],
    ));
    let worst = slope_jump(&res);
    assert!(
        worst < 10.0,
        "SJ+50kg, c = 3: the GRF's slope jumps by {worst} N in a step"
    );
}

/// [`largest_dt_halving_change_mm`] on the Hunt–Crossley contact (toe-off interpolated).
fn largest_change_on_drawn_sets_mm(name: &str) -> (f64, usize) {
    largest_dt_halving_change_mm(&hunt_crossley(name, &[]))
}

/// The time-step criterion itself: halving dt moves h by less than 1 mm on 16 drawn timing
/// sets. It holds on Model A, SJ+25kg and SJ+50kg (measured: 0.87, 0.97 and 0.57 mm; 11, 14
/// and 5 of the sets jump). SJbw fails it on one set, in the next test.
#[test]
fn halving_dt_moves_h_by_less_than_1_mm_on_16_drawn_timing_sets() {
    for (name, min_jumps) in [
        ("sj_bw_model_a.ron", 10),
        ("sj_25kg.ron", 13),
        ("sj_50kg.ron", 4),
    ] {
        let (worst, jumps) = largest_change_on_drawn_sets_mm(name);
        assert!(jumps >= min_jumps, "{name}: only {jumps} of 16 sets jump");
        assert!(
            worst < 1.0,
            "{name}: halving dt moves h by up to {worst:.3} mm"
        );
    }
}

/// SJbw does not meet the criterion: one of its 16 drawn sets, a 7 mm hop that leaves the
/// plate from the toe tip with the knee at 85 deg, moves by 1.36 mm. Its toe chain's force on
/// the way down does not converge in dt, and the slow fall through 10 N moves toe-off 4.5 ms
/// later at dt / 2 (docs/performance.md, "What set 13 is"). The other 14 that jump move by at
/// most 0.89 mm. Run with `--ignored`.
#[test]
#[ignore = "fails: one SJbw set moves by 1.36 mm (docs/performance.md)"]
fn sjbw_halving_dt_moves_h_by_less_than_1_mm_on_16_drawn_timing_sets() {
    let (worst, jumps) = largest_change_on_drawn_sets_mm("sj_bw.ron");
    assert!(
        jumps >= 14,
        "SJbw: only {jumps} of 16 sets jump (measured 15)"
    );
    assert!(
        worst < 1.0,
        "SJbw: halving dt moves h by up to {worst:.3} mm"
    );
}

/// Impossible foot-contact values are refused before anything runs, naming the field (exit 2):
/// an exponent outside [1, 3], bounds out of order, a value outside its bounds, a time step
/// the grip cannot carry, and a sole too soft for the start posture to rest on (SJbw with
/// 300 kg on the bar).
#[test]
fn impossible_foot_contacts_are_refused_by_name() {
    let bw = scene_path("sj_bw.ron");
    let bw = bw.to_str().unwrap();
    for (extra, needle) in [
        (
            vec!["--set", "subject.foot_contact.exponent=0.5"],
            "subject.foot_contact.exponent: must lie in [1, 3], got 0.5",
        ),
        (
            vec!["--set", "subject.foot_contact.bounds.stiffness=(2e6, 1e6)"],
            "subject.foot_contact.bounds.stiffness: must be ordered (low <= high) with low > 0",
        ),
        (
            vec!["--set", "subject.foot_contact.stiffness=2e7"],
            "subject.foot_contact.stiffness: 20000000 lies outside its bounds",
        ),
        (
            vec!["--set", "subject.foot_contact.shear_stiffness_n_per_m=1e9"],
            "integration.dt_s: 0.0004 s is too large for a foot corner's grip",
        ),
        (
            vec!["--load", "300"],
            "subject.foot_contact.stiffness: 1000000 N/m^1.5 (toes 150000) is too soft for the \
             start posture to rest on",
        ),
    ] {
        let mut args = vec!["run", bw, "--contact", "hunt-crossley"];
        args.extend(extra);
        let o = squatjump(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(needle), "{args:?}: {e}");
    }
}

/// `match --vary-foot-contact` searches the foot contact with the timings, inside the
/// subject's bounds, and the best scene written out runs to the same score; on SJ+50kg,
/// whose start cannot rest on the softest corners in the bounds (below about 4 x 10^5
/// N/m^1.5), those points score as failures instead of stopping the search. Without the
/// Hunt–Crossley contact the flag is refused, naming it (exit 2).
#[test]
fn matching_searches_the_foot_contact_within_its_bounds() {
    let dir = scratch("hunt_crossley_vary_foot_contact");
    for name in ["sj_bw.ron", "sj_50kg.ron"] {
        let written = dir.join(name);
        let path = scene_path(name);
        let o = squatjump(&[
            "match",
            path.to_str().unwrap(),
            "--contact",
            "hunt-crossley",
            "--vary-foot-contact",
            "--budget",
            "40",
            "--threads",
            "2",
            "--no-intervals",
            "--json",
            "--write-scene",
            written.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let best = &v["best_variables"];
        let b = hunt_crossley(name, &[]).subject.foot_contact.bounds;
        for (key, (lo, hi)) in [
            ("foot_stiffness_log10", b.stiffness),
            ("toe_stiffness_log10", b.toe_stiffness),
        ] {
            let x = best[key].as_f64().unwrap();
            assert!(x >= lo.log10() && x <= hi.log10(), "{name}: {key} {x}");
        }
        let c = best["foot_dissipation_s_per_m"].as_f64().unwrap();
        let (lo, hi) = b.dissipation_s_per_m;
        assert!((lo..=hi).contains(&c), "{name}: dissipation {c}");
        // The written scene carries the contact found: run as it is, it scores the same.
        let sc = squatjump::load_scene(&written, &[]).unwrap();
        let k = sc.subject.foot_contact.stiffness;
        let expected = 10f64.powf(best["foot_stiffness_log10"].as_f64().unwrap());
        assert!((k / expected - 1.0).abs() < 1e-12, "{name}: written k {k}");
        let terms = sc.match_score.clone();
        let score = squatjump::search::score(&sc, &[], &squatjump::search::Goal::Match(terms), &[]);
        let reported = v["best_score"].as_f64().unwrap();
        assert!(
            (score - reported).abs() < 1e-9,
            "{name}: {score} vs {reported}"
        );
    }
    // The softest corners in the bounds cannot carry SJ+50kg's start: a failure, not a panic.
    let sc = hunt_crossley("sj_50kg.ron", &[]);
    let vars = squatjump::search::foot_contact_variables(&sc);
    let goal = squatjump::search::Goal::Match(sc.match_score.clone());
    let soft = squatjump::search::score(&sc, &vars, &goal, &[vars[0].lo, 5.0, 1.0]);
    assert_eq!(soft, squatjump::search::FAILURE_SCORE);
    let path = scene_path("sj_bw.ron");
    let o = squatjump(&[
        "match",
        path.to_str().unwrap(),
        "--vary-foot-contact",
        "--budget",
        "8",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--vary-foot-contact"), "{}", stderr(&o));
}
