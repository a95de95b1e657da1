//! Regression tests for the rollout's bookkeeping: the toe-off debounce leaves no trace on a
//! push-off whose GRF dips and recovers, and the jump height converges in solver iterations.

mod common;

use common::{run, scene, sets};
use squatjump::analysis::summarize;

/// With a debounce (`toe_off_confirm_s` > 0), a GRF that dips below the threshold and comes
/// back must leave the push-off untouched: the toe slot stays on, the push-off toe iterations
/// stay, no flight limit torques act, until the candidate is confirmed. So a run whose
/// threshold catches a dip (25 N) and a run whose threshold does not (15 N) step the same
/// push-off, bit for bit, up to the first confirmed toe-off.
#[test]
fn a_reset_toe_off_candidate_leaves_the_push_off_untouched() {
    let (catch_n, miss_n) = (25.0, 15.0);
    let with = |threshold: f64| {
        let sc = scene(
            "sj_bw.ron",
            &sets(&[
                &format!("toe_off_threshold_n={threshold}"),
                "toe_off_confirm_s=0.002",
            ]),
        );
        let hold = sc.hold_s;
        (run(&sc), hold)
    };
    let ((a, hold), (b, _)) = (with(catch_n), with(miss_n));
    let (ta, tb) = (a.toe_off.expect("toe-off"), b.toe_off.expect("toe-off"));
    // The 25 N run must see a dip below 25 N that recovers before its toe-off; that is what
    // this test is about (the SJbw toe rolls off the plate at about 20 N and back).
    let dip = a.record[..ta]
        .windows(2)
        .position(|w| w[0].t > hold && w[0].grf_y < catch_n && w[1].grf_y >= catch_n);
    let Some(dip) = dip else {
        panic!(
            "no GRF dip below {catch_n} N that recovers before toe-off at t = {} s: the test \
             scene no longer tests the debounce",
            a.record[ta].t
        )
    };
    assert!(
        a.record[..=dip]
            .iter()
            .all(|s| s.t <= hold || s.grf_y >= miss_n),
        "the {miss_n} N run would see the dip too"
    );
    // Confirmation rows: the toe-off row plus the window.
    let confirm = |r: &squatjump::RolloutResult, to: usize| {
        let t = r.record[to].t + 0.002 - 1e-12;
        r.record.iter().position(|s| s.t >= t).unwrap()
    };
    let same_until = confirm(&a, ta).min(confirm(&b, tb));
    assert!(same_until > dip + 1, "confirmed before the dip recovered");
    for (i, (x, y)) in a.record[..=same_until]
        .iter()
        .zip(&b.record[..=same_until])
        .enumerate()
    {
        assert_eq!(
            x, y,
            "row {i} (t = {} s) differs between thresholds {catch_n} N and {miss_n} N, after \
             the candidate at t = {} s was reset",
            x.t, a.record[dip].t
        );
    }
    assert_eq!(a.limit_violations, b.limit_violations);
}

/// "Extra toe iterations" are extra substeps for the whole connected island, and the solver
/// iterations (substeps) are an integration setting like dt: doubling them must move the
/// jump height by less than the dt figure's 1 mm.
#[test]
fn jump_height_converges_in_solver_iterations() {
    let h = |iterations: usize| {
        let sc = scene(
            "sj_bw.ron",
            &sets(&[&format!("integration.solver_iterations={iterations}")]),
        );
        summarize(&run(&sc)).jump_height_m.expect("jump")
    };
    let (h4, h8) = (h(4), h(8));
    assert!(
        (h4 - h8).abs() < 1e-3,
        "h(4 substeps) = {h4} m, h(8 substeps) = {h8} m: moved {} mm",
        (h4 - h8).abs() * 1e3
    );
}
