//! The throughput benchmark's batches: seeded, in order, identical whatever the thread count.

mod common;

use squatjump::bench::{draw_timings, report, run_batch};
use squatjump::StopAt;

#[test]
fn batches_are_reproducible_across_thread_counts_and_inside_the_bounds() {
    let sc = common::scene("sj_bw.ron", &[]);
    let timings = draw_timings(&sc, 12, 7);
    assert_eq!(timings, draw_timings(&sc, 12, 7));
    assert_ne!(timings, draw_timings(&sc, 12, 8));
    let b = sc.search_bounds;
    for t in &timings {
        for r in t.as_array() {
            assert!(r.ramp_s >= b.ramp_s[0] - 1e-12 && r.ramp_s <= b.ramp_s[1] + 1e-12);
            assert!(r.onset_s >= b.onset_s[0] - 1e-12 && r.onset_s <= b.onset_s[1] + 1e-12);
            // 1 ms resolution.
            assert!(((r.ramp_s * 1e3).round() - r.ramp_s * 1e3).abs() < 1e-9);
        }
        assert_eq!(t.hip.onset_s, 0.0);
    }
    let one = run_batch(&sc, &timings, 1, StopAt::ToeOff, &|| {}).unwrap();
    let two = run_batch(&sc, &timings, 2, StopAt::ToeOff, &|| {}).unwrap();
    let key = |v: &[squatjump::bench::Timed]| -> Vec<(usize, Option<u64>)> {
        v.iter()
            .map(|t| (t.steps, t.jump_height_m.map(f64::to_bits)))
            .collect()
    };
    assert_eq!(key(&one), key(&two));
    // Contact histories differ: not every rollout takes the same number of steps.
    assert!(one.iter().any(|t| t.steps != one[0].steps));
    let r = report(&one, 1, one.iter().map(|t| t.wall_s).sum());
    assert_eq!(r.rollouts, 12);
    assert!(r.us_per_step > 0.0 && r.rollouts_per_s > 0.0);
    assert!(
        (r.us_per_step * 1e-6 * r.steps_per_s - 1.0).abs() < 1e-9,
        "one thread: consistent"
    );
}
