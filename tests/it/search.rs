//! Matching and optimisation: recovery of known timings by each method, determinism across
//! thread counts, checkpoint and resume, and the optimiser against the published timings.

use crate::common;

use common::scene;
use squatjump::analysis::summarize;
use squatjump::search::{self, Goal, Method, ScoreTerm, SearchOptions, SearchResult};
use squatjump::{Model, Protocol, RolloutOptions, Scene, StopAt};

const TERMS: [ScoreTerm; 5] = [
    ScoreTerm::HipAngle,
    ScoreTerm::KneeAngle,
    ScoreTerm::AnkleAngle,
    ScoreTerm::HipVy,
    ScoreTerm::ComVy,
];

/// Known timings (s): hip ramp, knee ramp and onset, ankle ramp and onset.
const TRUTH: [f64; 5] = [0.110, 0.150, 0.010, 0.140, 0.030];

/// The toe-off terms and the push-off terms (peak GRF, its time, the propulsive time).
const PUSH_OFF_TERMS: [ScoreTerm; 8] = [
    ScoreTerm::HipAngle,
    ScoreTerm::KneeAngle,
    ScoreTerm::AnkleAngle,
    ScoreTerm::HipVy,
    ScoreTerm::ComVy,
    ScoreTerm::PeakGrf,
    ScoreTerm::PeakGrfTime,
    ScoreTerm::PropulsiveTime,
];

/// SJbw whose measured toe-off and push-off are the simulated ones of the known timings.
fn target_scene() -> (Scene, Vec<search::Variable>) {
    let sc = scene("sj_bw.ron", &[]);
    let goal = Goal::Match(TERMS.to_vec());
    let vars = search::variables(&sc, &goal, false);
    let truth = search::apply(&sc, &vars, &TRUTH);
    let r = squatjump::simulate(
        &Model::build(&truth),
        RolloutOptions {
            protocol: Protocol::SquatJump(StopAt::ToeOff),
            ..RolloutOptions::default()
        },
    );
    let s = summarize(&r);
    let a = s.angles_toe_off_rad.unwrap();
    let mut target = sc.clone();
    target.targets.hip_angle_deg = Some(a.hip.to_degrees());
    target.targets.knee_angle_deg = Some(a.knee.to_degrees());
    target.targets.ankle_angle_deg = Some(a.ankle.to_degrees());
    target.targets.hip_vy_m_s = s.hip_vy_toe_off_m_s;
    target.targets.com_vy_m_s = s.com_vy_toe_off_m_s;
    target.targets.peak_grf_n = s.peak_grf_n;
    target.targets.peak_grf_before_toe_off_s = s.time_of_peak_grf_before_toe_off_s;
    target.targets.propulsive_s = s.propulsive_time_s;
    assert!(search::score(&target, &vars, &goal, &TRUTH) < 1e-9);
    let all = Goal::Match(PUSH_OFF_TERMS.to_vec());
    assert!(search::score(&target, &vars, &all, &TRUTH) < 1e-9);
    (target, vars)
}

fn options(method: Method, budget: usize, threads: usize) -> SearchOptions {
    SearchOptions {
        method,
        seed: 3,
        budget,
        threads,
        checkpoint: None,
        resume: None,
        stop_after: None,
        stop_at: None,
        cancel: None,
    }
}

fn run(sc: &Scene, vars: &[search::Variable], o: &SearchOptions) -> SearchResult {
    search::search(sc, vars, &Goal::Match(TERMS.to_vec()), o, &|_, _| {}).unwrap()
}

fn run_push_off(sc: &Scene, vars: &[search::Variable], o: &SearchOptions) -> SearchResult {
    let goal = Goal::Match(PUSH_OFF_TERMS.to_vec());
    search::search(sc, vars, &goal, o, &|_, _| {}).unwrap()
}

fn profile_options(only: Option<Vec<usize>>, span: f64, threads: usize) -> search::ProfileOptions {
    search::ProfileOptions {
        tolerance: 0.5,
        step: 2,
        inner_budget: 60,
        budget: usize::MAX, // unbounded: the walks go to their ends
        span: Some(span),
        only,
        seed: 5,
        threads,
    }
}

fn assert_recovered(name: &str, r: &SearchResult) {
    assert!(
        r.best_score < 0.5,
        "{name}: score {} after {} evaluations",
        r.best_score,
        r.evaluations
    );
    for (x, t) in r.best_x.iter().zip(TRUTH) {
        assert!(
            (x - t).abs() <= 0.005,
            "{name}: {:?} vs the known {:?} (score {})",
            r.best_x,
            TRUTH,
            r.best_score
        );
    }
}

const SA: Method = Method::Annealing {
    t0: 10.0,
    cooling: 0.2,
    per_variable: 20,
    cycles: 10,
    t_min: 0.05,
    lookahead: 2,
};

const CMA: Method = Method::Cmaes {
    population: Some(24),
    sigma: 0.3,
};

#[test]
fn the_grid_recovers_the_timings_with_the_push_off_terms() {
    let (target, vars) = target_scene();
    // Grid: a 6 ms grid, +-6 ms around a start 2-3 ms off the truth (243 points). The truth
    // is not on it; the push-off terms make the grid point nearest the truth the best.
    let off = [0.003, -0.002, 0.002, -0.003, 0.002];
    let start: Vec<f64> = TRUTH.iter().zip(off).map(|(t, o)| t + o).collect();
    let near = search::apply(&target, &vars, &start);
    let grid = run_push_off(
        &near,
        &vars,
        &options(
            Method::Grid {
                step: 6,
                window: Some(6),
            },
            243,
            2,
        ),
    );
    assert_eq!(grid.evaluations, 243);
    assert_recovered("grid", &grid);
}

#[test]
fn the_push_off_terms_do_not_identify_the_timings_either() {
    // A finding, not a defect of a method: timings up to 31 ms from the known ones (knee ramp
    // 119 instead of 150 ms, knee onset 28 instead of 10 ms; CMA-ES with a population of 48 on
    // the 1 ms grid found them) match the known toe-off AND its push-off (peak GRF, its time,
    // the propulsive time) to a score of 0.05, far inside the recovery criterion of 0.5.
    let (target, vars) = target_scene();
    let other = [0.107, 0.119, 0.028, 0.162, 0.017];
    let goal = Goal::Match(PUSH_OFF_TERMS.to_vec());
    let s = search::score(&target, &vars, &goal, &other);
    let far = other
        .iter()
        .zip(TRUTH)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "score {s} at timings {:.1} ms from the known ones",
        far * 1e3
    );
    assert!(s < 0.1, "{s}");
    assert!(far > 0.030, "{far}");
}

#[test]
fn toe_off_kinematics_alone_leave_a_ramp_undetermined_by_the_profile() {
    // The profile of the hip and ankle ramps around the known timings, toe-off terms only,
    // walked at most 14 ms each way: the re-optimised score stays within +0.5 of the best
    // over more than 10 ms of at least one ramp.
    let (target, vars) = target_scene();
    let goal = Goal::Match(TERMS.to_vec());
    let p = search::profile(
        &target,
        &vars,
        &goal,
        &TRUTH,
        0.0,
        &profile_options(Some(vec![0, 3]), 0.014, 2),
        &|_, _| {},
    )
    .unwrap();
    let widths: Vec<f64> = p
        .intervals
        .iter()
        .map(|i| i.profile[1] - i.profile[0])
        .collect();
    println!("{:#?}", p.intervals);
    assert!(
        widths.iter().any(|w| *w > 0.010),
        "profile widths {widths:?} s"
    );
    for i in &p.intervals {
        assert!(
            i.profile[0] <= i.fixed[0] && i.fixed[1] <= i.profile[1],
            "{i:?}"
        );
    }
}

#[test]
fn with_the_push_off_terms_every_interval_holds_the_truth_and_is_reproducible() {
    let (target, vars) = target_scene();
    let goal = Goal::Match(PUSH_OFF_TERMS.to_vec());
    // From a best 1 ms off the truth (as a search ends), walked at most 8 ms each way.
    let best: Vec<f64> = TRUTH.iter().map(|t| t + 0.001).collect();
    let best_score = search::score(&target, &vars, &goal, &best);
    let go = |threads| {
        search::profile(
            &target,
            &vars,
            &goal,
            &best,
            best_score,
            &profile_options(None, 0.008, threads),
            &|_, _| {},
        )
        .unwrap()
    };
    let two = go(2);
    println!("score {best_score}: {:#?}", two.intervals);
    for (i, t) in two.intervals.iter().zip(TRUTH) {
        assert!(
            i.profile[0] <= t + 1e-12 && t <= i.profile[1] + 1e-12,
            "{} = {t} outside {:?}",
            i.name,
            i.profile
        );
    }
    let one = go(1);
    assert_eq!(one.intervals, two.intervals);
    assert_eq!(one.evaluations, two.evaluations);
}

#[test]
fn toe_off_kinematics_do_not_identify_the_timings() {
    // A finding, not a defect of a method: timings 13 ms away from the known ones (hip ramp
    // 122.8 instead of 110 ms, ankle ramp 128.3 instead of 140 ms; CMA-ES found them with a
    // score of 1e-5) match the known toe-off far inside the recovery criterion of 0.5, so no
    // search can promise the known timings back from toe-off kinematics alone.
    let (target, vars) = target_scene();
    let other = [0.1228, 0.1501, 0.0124, 0.1283, 0.0393];
    let goal = Goal::Match(TERMS.to_vec());
    let s = search::score(&target, &vars, &goal, &other);
    println!("score at the other timings: {s}");
    assert!(s < 0.1, "{s}");
    let far = other
        .iter()
        .zip(TRUTH)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(far > 0.010, "{far}");
}

#[test]
fn the_same_seed_gives_the_same_search_on_one_and_two_threads() {
    let (target, vars) = target_scene();
    for method in [SA, CMA] {
        let one = run(&target, &vars, &options(method.clone(), 600, 1));
        let two = run(&target, &vars, &options(method.clone(), 600, 2));
        let bits = |r: &SearchResult| {
            (
                r.best_x.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                r.best_score.to_bits(),
            )
        };
        assert_eq!(bits(&one), bits(&two), "{}", method.name());
        assert_eq!(one.evaluations, two.evaluations);
        assert_eq!(one.history, two.history);
    }
}

#[test]
fn a_checkpointed_and_resumed_search_ends_as_an_uninterrupted_one() {
    let (target, vars) = target_scene();
    let dir = common::scratch("resume");
    for method in [SA, CMA] {
        let whole = run(&target, &vars, &options(method.clone(), 800, 2));
        let path = dir.join(format!("{}.json", method.name()));
        let mut first = options(method.clone(), 800, 2);
        first.checkpoint = Some((path.clone(), 0.0));
        first.stop_after = Some(400);
        let part = run(&target, &vars, &first);
        assert!(part.interrupted && part.evaluations < 800);
        let saved: search::Checkpoint =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(saved.evaluations, part.evaluations);
        let mut second = options(method.clone(), 800, 1);
        second.resume = Some(saved);
        let resumed = run(&target, &vars, &second);
        assert_eq!(resumed.best_x, whole.best_x, "{}", method.name());
        assert_eq!(resumed.best_score.to_bits(), whole.best_score.to_bits());
        assert_eq!(resumed.evaluations, whole.evaluations);
        // The resumed run simulated only what the first part had not.
        assert_eq!(
            part.rollouts + resumed.rollouts,
            whole.rollouts,
            "{}",
            method.name()
        );
    }
    // A checkpoint of another search is refused.
    let other: search::Checkpoint =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sa.json")).unwrap()).unwrap();
    let mut wrong = options(SA, 800, 2);
    wrong.seed = 99;
    wrong.resume = Some(other);
    assert!(search::search(
        &target,
        &vars,
        &Goal::Match(TERMS.to_vec()),
        &wrong,
        &|_, _| {}
    )
    .is_err());
}

#[test]
fn optimisation_beats_the_published_timings_without_breaking_limits() {
    for name in common::SHIPPED {
        let sc = scene(name, &[]);
        let published = summarize(&common::run(&sc)).jump_height_m.unwrap();
        let vars = search::variables(&sc, &Goal::Optimize, false);
        let r = search::search(
            &sc,
            &vars,
            &Goal::Optimize,
            &options(CMA, 600, 2),
            &|_, _| {},
        )
        .unwrap();
        let best = search::apply(&sc, &vars, &r.best_x);
        let s = summarize(&common::run(&best));
        let h = s.jump_height_m.unwrap();
        assert!(
            h >= published,
            "{name}: optimised {h} m < published {published} m"
        );
        assert!(
            s.limit_violations.is_empty(),
            "{name}: {:?}",
            s.limit_violations
        );
        // The score is minus the height in cm.
        assert!(
            (r.best_score + h * 100.0).abs() < 1e-6,
            "{name}: {} vs {h}",
            r.best_score
        );
    }
}

#[test]
fn a_run_that_does_not_jump_scores_a_finite_failure() {
    // So weak that it collapses (an absurd strength that explodes no longer passes validation).
    let sc = scene(
        "sj_bw.ron",
        &common::sets(&[
            "subject.generators.strength=(hip: 0.01, knee: 0.01, ankle: 0.01)",
            "integration.end_s=0.6",
        ]),
    );
    for goal in [Goal::Match(TERMS.to_vec()), Goal::Optimize] {
        let vars = search::variables(&sc, &goal, false);
        let x = search::current(&sc, &vars);
        let s = search::score(&sc, &vars, &goal, &x);
        assert_eq!(s, search::FAILURE_SCORE, "{goal:?}");
    }
}

/// Searches run their rollouts from the scene's hold snapshot: in groups stepped together in
/// one world (the grid's batches, the annealing chain's speculation) or one at a time
/// (CMA-ES). Whichever, the best score of each is the score of its point simulated alone from
/// t = 0, bit for bit, and a grid's result (its 162 points simulated in groups) is the same on
/// one thread and on two.
#[test]
fn search_scores_are_those_of_single_rollouts_from_the_start() {
    let sc = scene("sj_bw.ron", &[]);
    let goal = Goal::Optimize;
    let vars = search::variables(&sc, &goal, false);
    let grid = Method::Grid {
        step: 8,
        window: Some(8),
    };
    let chain = Method::Annealing {
        t0: 1.0,
        cooling: 0.5,
        per_variable: 2,
        cycles: 2,
        t_min: 1e-3,
        lookahead: 8,
    };
    let cmaes = Method::Cmaes {
        population: None,
        sigma: 0.2,
    };
    let mut grid_best = Vec::new();
    for (method, threads) in [(grid.clone(), 1), (grid, 2), (chain, 2), (cmaes, 2)] {
        let name = method.name();
        let budget = if name == "grid" { 162 } else { 48 };
        let o = options(method, budget, threads);
        let r = search::search(&sc, &vars, &goal, &o, &|_, _| {}).unwrap();
        assert!(r.rollouts >= 24, "{name}: {} rollouts", r.rollouts);
        let alone = search::score(&sc, &vars, &goal, &r.best_x);
        assert_eq!(
            alone.to_bits(),
            r.best_score.to_bits(),
            "{name} on {threads} threads: best {} but {alone} alone from t = 0",
            r.best_score
        );
        if name == "grid" {
            grid_best.push((r.best_x.clone(), r.best_score.to_bits(), r.history.clone()));
        }
    }
    assert_eq!(
        grid_best[0], grid_best[1],
        "the grid on one and two threads"
    );
}

#[test]
fn a_cancelled_search_stops_at_its_next_batch_with_its_best_so_far() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let (sc, vars) = target_scene();
    for method in [
        Method::Cmaes {
            population: Some(8),
            sigma: 0.3,
        },
        common::annealing(10, 0.5, 0.1),
    ] {
        let name = method.name();
        // Cancelled before it starts: nothing is evaluated (the error says so), or only the
        // annealing chain's start, which it scores before its first batch.
        let flag = Arc::new(AtomicBool::new(true));
        let o = SearchOptions {
            cancel: Some(Arc::clone(&flag)),
            ..options(method.clone(), 400, 2)
        };
        let goal = Goal::Match(TERMS.to_vec());
        match search::search(&sc, &vars, &goal, &o, &|_, _| {}) {
            Err(e) => assert!(e.to_string().contains("cancelled"), "{name}: {e}"),
            Ok(r) => assert!(r.interrupted && r.evaluations <= 1, "{name}: {r:?}"),
        }
        // Cancelled from its progress after the first improvement: it stops soon after,
        // short of its budget, with the best point it had.
        flag.store(false, Ordering::Relaxed);
        let r = search::search(&sc, &vars, &goal, &o, &|_, _| {
            flag.store(true, Ordering::Relaxed)
        })
        .unwrap();
        assert!(r.interrupted, "{name}");
        assert!(
            r.evaluations > 0 && r.evaluations < 400,
            "{name}: {}",
            r.evaluations
        );
        let at_best = search::score(&sc, &vars, &goal, &r.best_x);
        assert_eq!(
            at_best, r.best_score,
            "{name}: the best point scores its best score"
        );
    }
}

/// A search given `stop_at` ends, finished and not interrupted, at the end of the first
/// batch (CMA-ES generation) whose best is at or below it: it is the same search as the one
/// that spends its budget, cut where that one's best first reaches the score. (The 1RM's
/// `first_lift` is `stop_at` 0, a lift search's score of a lift.)
#[test]
fn a_search_with_a_score_to_stop_at_is_the_full_search_cut_there() {
    let (sc, vars) = target_scene();
    let cma = Method::Cmaes {
        population: Some(8),
        sigma: 0.3,
    };
    let full = run(&sc, &vars, &options(cma.clone(), 160, 2));
    assert!(full.history.len() >= 3, "{:?}", full.history);
    // A score the full search reaches half-way along its improvements.
    let k = full.history.len() / 2;
    let (at, score) = full.history[k];
    let cut = SearchOptions {
        stop_at: Some(score),
        ..options(cma, 160, 2)
    };
    let first = run(&sc, &vars, &cut);
    println!(
        "{:?}; stopped at {score} after {}",
        full.history, first.evaluations
    );
    assert!(at < full.evaluations, "the full search went on past it");
    assert_eq!(first.evaluations, at);
    assert_eq!(first.history, full.history[..=k]);
    assert_eq!(first.best_score, score);
    assert!(!first.interrupted);
}
