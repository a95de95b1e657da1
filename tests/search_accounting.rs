//! A search's accounting: each distinct point is simulated once and `rollouts` counts the
//! simulations actually run.
//!
//! One binary with one test: the independent count of rollouts is process-wide.

mod common;

use common::{annealing, scene, search_options};
use squatjump::rollout::rollouts_started;
use squatjump::search::{self, Goal};

/// Simulated annealing on the 1 ms grid proposes the same point several times within one
/// batch; each distinct point must be simulated once, and `rollouts` must be the number of
/// simulations run (counted independently, by the rollouts this process started).
#[test]
fn each_distinct_point_is_simulated_once_and_rollouts_counts_them() {
    let sc = scene("sj_bw.ron", &[]);
    let goal = Goal::Match(sc.match_score.clone());
    let vars = search::variables(&sc, &goal, false);
    let before = rollouts_started();
    let r = search::search(
        &sc,
        &vars,
        &goal,
        &search_options(annealing(20, 0.1, 0.01), 200, 4),
        &|_, _| {},
    )
    .unwrap();
    let simulated = rollouts_started() - before;
    assert_eq!(r.evaluations, 200);
    assert!(
        r.rollouts < r.evaluations,
        "no point was asked for twice ({} rollouts, {} evaluations): the test tests nothing",
        r.rollouts,
        r.evaluations
    );
    assert_eq!(
        simulated, r.rollouts,
        "{simulated} rollouts simulated, the search reports {}",
        r.rollouts
    );
}
