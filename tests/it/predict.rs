//! Load predictions and the one-repetition maximum (docs/model.md §12, §13): the jump height
//! falls with load, a load past the no-take-off load is reported and left out of the fit,
//! studies are reproducible whatever the thread count, and the 1RM grows with strength and
//! its lift really stands without leaving the ground.

use crate::common;

use std::f64::consts::PI;

use common::scene;
use squatjump::predict::loads::{self, LoadsOptions};
use squatjump::predict::one_rep_max::{self, OneRepMaxOptions};
use squatjump::rollout::{Rollout, Standing};
use squatjump::scene::SearchBounds;
use squatjump::search::{Method, SearchOptions};
use squatjump::{Model, Outcome, Protocol, RolloutOptions, Scene, StopAt};

const CMA: Method = Method::Cmaes {
    population: Some(24),
    sigma: 0.3,
};

fn options(budget: usize, threads: usize) -> SearchOptions {
    SearchOptions {
        method: CMA,
        seed: 1,
        budget,
        threads,
        checkpoint: None,
        resume: None,
        stop_after: None,
        stop_at: None,
        cancel: None,
    }
}

/// The optimiser's tolerance at a budget of 200 CMA-ES evaluations per load: on SJbw without
/// load it reaches 0.2530 m where 3000 evaluations reach 0.2555 m (docs/results.md), 2.5 mm short;
/// twice that is allowed between neighbouring loads.
const OPTIMISER_TOLERANCE_M: f64 = 0.005;

#[test]
fn jump_height_falls_with_load_and_a_load_past_no_take_off_is_left_out() {
    let sc = scene("sj_bw.ron", &[]);
    let o = LoadsOptions {
        search: options(200, 2),
        checkpoints: None,
    };
    let r = loads::run(&sc, &[0.0, 20.0, 40.0, 300.0], &o, &|_| {}).unwrap();
    let h: Vec<f64> = r.points[..3]
        .iter()
        .map(|p| p.jump_height_m.unwrap())
        .collect();
    println!("heights {h:?}, messages {:?}", r.messages);
    for w in h.windows(2) {
        assert!(
            w[1] < w[0] + OPTIMISER_TOLERANCE_M,
            "not lower with load: {h:?}"
        );
    }
    // The fall is real, not within the tolerance: 20 kg costs centimetres.
    assert!(h[0] - h[2] > 0.05, "{h:?}");
    for p in &r.points[..3] {
        assert_eq!(p.outcome, Outcome::Jumped);
        assert!(
            p.limit_violations.is_empty(),
            "{} kg: {:?}",
            p.load_kg,
            p.limit_violations
        );
        assert!(p.in_fit);
    }
    // 300 kg (five times the body mass): no take-off, said so, and out of the fit. The best
    // run collapses (the plate unloads while the COM falls): its outcome is a fall.
    let heavy = &r.points[3];
    assert_eq!(heavy.outcome, Outcome::Fell, "{heavy:?}");
    assert_eq!(heavy.jump_height_m, None);
    assert!(!heavy.in_fit);
    assert_eq!(r.no_takeoff_loads, vec![300.0]);
    assert!(
        r.messages
            .iter()
            .any(|m| m.contains("300 kg") && m.contains("no take-off")),
        "{:?}",
        r.messages
    );
    // The fit is over the three jumps: a line through them, checked against its own points.
    assert_eq!(r.fit_loads_kg, vec![0.0, 20.0, 40.0]);
    let (b0, b1) = (r.b0_m.unwrap(), r.b1_m_per_kg.unwrap());
    for ((l, hi), res) in [0.0, 20.0, 40.0].iter().zip(&h).zip(&r.residuals_m) {
        assert!((hi - (b0 + b1 * l) - res).abs() < 1e-12);
    }
    assert!(b1 < 0.0);
    let z = r.zero_height_load_kg.unwrap();
    assert!((b0 + b1 * z).abs() < 1e-12);
    let [lo, hi] = r.zero_height_load_ci_kg.unwrap();
    assert!(lo < z && z < hi);
}

#[test]
fn a_load_study_is_the_same_on_one_and_two_threads() {
    let sc = scene("sj_bw.ron", &[]);
    let go = |threads| {
        let o = LoadsOptions {
            search: options(48, threads),
            checkpoints: None,
        };
        loads::run(&sc, &[0.0, 30.0], &o, &|_| {}).unwrap()
    };
    let (one, two) = (go(1), go(2));
    for (a, b) in one.points.iter().zip(&two.points) {
        assert_eq!(a.timings, b.timings);
        assert_eq!(
            a.jump_height_m.map(f64::to_bits),
            b.jump_height_m.map(f64::to_bits)
        );
        assert_eq!(a.seed, b.seed);
    }
    // Each load has its own seed.
    assert_ne!(one.points[0].seed, one.points[1].seed);
}

/// Lift options: bracket from 60 kg in 10 kg steps, bisect to 1 kg.
fn lift_options(budget: usize) -> OneRepMaxOptions {
    OneRepMaxOptions {
        search: options(budget, 2),
        checkpoints: None,
        standing: Standing {
            angle_tol_rad: 5f64.to_radians(),
            height_tol_m: 0.02,
            stop: false,
        },
        bounds: SearchBounds {
            ramp_s: [0.09, 1.5],
            onset_s: [0.0, 0.8],
        },
        start_kg: 60.0,
        step_kg: 10.0,
        resolution_kg: 1.0,
        max_kg: 400.0,
        posture: None,
        submaximal: None,
        retries: 0,
        first_lift: false,
    }
}

/// Height of the bar above the ankle in a posture (hip, knee, ankle; sole flat), from the
/// segment lengths by trigonometry, m.
fn bar_above_ankle(sc: &Scene, hip: f64, knee: f64, ankle: f64) -> f64 {
    let s = &sc.subject;
    let shank = ankle + PI / 2.0;
    let thigh = PI + shank - knee;
    let upper = hip - PI + thigh;
    let d = sc.barbell.unwrap().distance_from_hip_m;
    s.shanks.length_m * shank.sin() + s.thighs.length_m * thigh.sin() + d * upper.sin()
}

#[test]
fn the_one_rep_max_grows_with_strength_and_its_lift_stands_without_flight() {
    let budget = 150;
    // A failed load is searched twice (its seed and the next), so that a load fails only
    // when two searches from the heaviest lift so far both fail.
    let o = OneRepMaxOptions {
        retries: 1,
        ..lift_options(budget)
    };
    // At a time step of 0.5 ms, where this search effort was measured (docs/results.md: the 1RM found
    // with 150 evaluations per load moves by several kg with the time step, and at 0.4 ms it
    // does not separate the two strengths).
    let base = scene(
        "sj_50kg.ron",
        &common::sets(&["integration.end_s=3.0", "integration.dt_s=0.0005"]),
    );
    let strong = scene(
        "sj_50kg.ron",
        &common::sets(&[
            "integration.end_s=3.0",
            "integration.dt_s=0.0005",
            "subject.generators.strength=(hip: 1.5, knee: 1.5, ankle: 5.37)",
        ]),
    );
    let (r, lift) = one_rep_max::run(&base, &o, &|_, _, _| {}).unwrap();
    let (rs, _) = one_rep_max::run(&strong, &o, &|_, _, _| {}).unwrap();
    let (m, ms) = (r.one_rep_max_kg.unwrap(), rs.one_rep_max_kg.unwrap());
    println!(
        "1RM {m} kg (failed {:?}), 1.5x stronger {ms} kg",
        r.failed_kg
    );
    assert!(ms > m, "stronger {ms} kg vs {m} kg");
    assert_eq!(r.failed_kg, Some(m + 1.0));
    // Every load was searched with at least the budget.
    for a in r.failed.iter().chain(&r.lifted) {
        assert!(a.evaluations >= budget, "{a:?}");
    }

    // The reported lift, replayed step by step: the GRF never falls below the toe-off
    // threshold after the hold, and the last row stands (hip and knee within 5 deg of
    // 180 deg, the bar within 2 cm of its standing height, balanced).
    let lift = lift.unwrap();
    assert_eq!(lift.outcome, Outcome::Stood);
    let loaded = squatjump::predict::with_load(&base, m);
    let thr = loaded.toe_off_threshold_n;
    for s in lift.record.iter().filter(|s| s.t > loaded.hold_s + 1e-9) {
        assert!(s.grf_y >= thr, "GRF {} N at {} s", s.grf_y, s.t);
    }
    let last = lift.record.last().unwrap();
    assert!((PI - last.angle[0]).abs() <= 5f64.to_radians() + 1e-12);
    assert!((PI - last.angle[1]).abs() <= 5f64.to_radians() + 1e-12);
    // Balanced as it stands: the extrapolated COM over the sole, heel (x = 0) to ball.
    let xcom = squatjump::rollout::xcom_x(last.com, last.com_v, loaded.gravity_m_s2);
    assert!(
        (0.0..=loaded.subject.foot.sole_length_m).contains(&xcom),
        "extrapolated COM {xcom} m"
    );
    // The bar's height, read from the rapier world at the end of an independent replay of the
    // best timings, against the standing height from the segment lengths.
    let timed = {
        let mut s = loaded.clone();
        s.search_bounds = o.bounds;
        let vars =
            squatjump::search::variables(&s, &squatjump::search::Goal::Lift(o.standing), false);
        let t = r.timings.as_ref().unwrap();
        let x: Vec<f64> = vars.iter().map(|v| t[&v.name]).collect();
        squatjump::search::apply(&s, &vars, &x)
    };
    let model = Model::build(&timed);
    let bar = |ro: &Rollout| {
        let ub = &ro.world.bodies[model.placement.handles.upper_body];
        (ub.position() * model.barbell_local.unwrap()).y
    };
    let mut ro = Rollout::new(
        &model,
        RolloutOptions {
            protocol: Protocol::SquatJump(StopAt::End),
            ..RolloutOptions::default()
        },
    );
    let y0 = bar(&ro);
    while ro.steps() < lift.steps && ro.step() {}
    assert_eq!(ro.record().last().unwrap(), last, "the replay is the lift");
    let p = loaded.start_posture;
    let rise_needed = (loaded.subject.shanks.length_m
        + loaded.subject.thighs.length_m
        + loaded.barbell.unwrap().distance_from_hip_m)
        - bar_above_ankle(&loaded, p.hip, p.knee, p.ankle);
    let rise = bar(&ro) - y0;
    println!("bar rose {rise:.4} m of {rise_needed:.4} m");
    assert!(rise >= rise_needed - 0.02, "{rise} < {rise_needed} - 0.02");

    // Its arrival, as reported: the last row's COM velocity, and a continuation whose COM
    // rises at least v²/2g (the ground cannot pull it down faster than gravity).
    let a = r.arrival.expect("the heaviest lift's arrival");
    println!("arrival {a:?}");
    assert_eq!(a.com_vy_m_s, last.com_v[1]);
    let dt = loaded.integration.dt_s;
    let g = loaded.gravity_m_s2;
    assert!(
        a.com_rise_after_m >= a.ballistic_rise_m - g * dt * dt,
        "{a:?}"
    );

    // Every failed load was searched twice (a retry), with twice the effort of a lift.
    // (Whether a heavier load always fails is the search's stability, which this budget does
    // not give: a search from this lift's timings at 5 kg more, with its own seed, stood;
    // docs/results.md.)
    for a in &r.failed {
        assert_eq!(a.retries, 1, "{a:?}");
        assert!(a.evaluations >= 2 * budget, "{a:?}");
    }
}

/// With a `Hold` start (the calibrated athlete), a load whose start posture the generators
/// cannot hold fails unsearched, saying why, instead of stopping the 1RM; `loads` leaves such
/// a load out of its fit the same way.
#[test]
fn a_load_the_start_cannot_hold_fails_unsearched() {
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/athlete/sj_50kg.ron");
    let scene = scene.to_str().unwrap();
    // `one-rep-max --json` of 100 kg alone, with `extra` flags.
    let at_100_kg = |extra: &[&str]| {
        let mut args = vec![
            "one-rep-max",
            scene,
            "--budget",
            "8",
            "--start-kg",
            "100",
            "--max-kg",
            "100",
            "--threads",
            "2",
            "--json",
        ];
        args.extend_from_slice(extra);
        let o = crate::common::squatjump(&args);
        assert!(o.status.success(), "{}", crate::common::stderr(&o));
        serde_json::from_str::<serde_json::Value>(&crate::common::stdout(&o)).unwrap()
    };
    let v = at_100_kg(&[]);
    let at_100 = (v["failed"].as_array().unwrap().iter())
        .find(|a| a["load_kg"] == 100.0)
        .expect("100 kg failed");
    let why = at_100["cannot_hold"].as_str().expect("cannot_hold");
    assert!(why.contains("cannot hold the start posture"), "{why}");
    assert_eq!(at_100["evaluations"], 0);
    // In the posture mode the same load is searched: each candidate start holds it or not
    // on its own (the scene's start is only where the search begins).
    let p = at_100_kg(&["--posture", "--step-kg", "100"]);
    let posture_100 = (p["lifted"].as_array().unwrap().iter())
        .chain(p["failed"].as_array().unwrap())
        .find(|a| a["load_kg"] == 100.0)
        .expect("100 kg tried");
    assert!(
        posture_100["evaluations"].as_u64().unwrap() >= 8,
        "{posture_100}"
    );
    // A load that was searched says nothing of the kind.
    let searched = (v["failed"].as_array().unwrap().iter())
        .find(|a| a["load_kg"] == 0.0)
        .expect("0 kg tried");
    assert!(searched.get("cannot_hold").is_none());
    let o = crate::common::squatjump(&[
        "loads",
        scene,
        "--budget",
        "8",
        "--loads",
        "100",
        "--threads",
        "2",
        "--no-intervals",
        "--json",
    ]);
    assert!(o.status.success(), "{}", crate::common::stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&crate::common::stdout(&o)).unwrap();
    let p = &v["points"][0];
    assert_eq!(p["in_fit"], false);
    assert!(p["note"]
        .as_str()
        .unwrap()
        .contains("cannot start under this load"));
}

/// The posture mode searches the start posture with the timings: its knee stays within the
/// half squat's 90 ± 5 deg, its other angles within their ranges, and a start whose centre
/// of mass leaves the sole scores worse than any lift (the constraint that it can be held).
#[test]
fn the_posture_mode_searches_a_half_squat_that_can_be_held() {
    use squatjump::search::{lift, posture_variables, HalfSquat};
    let base = scene("sj_50kg.ron", &[]);
    let half = HalfSquat::default();
    // A trunk laid far forward puts the COM past the ball: penalised, graded by the distance.
    let mut forward = base.clone();
    forward.start_posture.hip = 40f64.to_radians();
    forward.start_posture.ankle = -50f64.to_radians();
    let p = lift::posture_penalty(&forward).expect("the COM is off the sole");
    assert!(
        (lift::POSTURE_PENALTY..=squatjump::search::FAILURE_SCORE).contains(&p),
        "{p}"
    );
    assert!(
        lift::posture_penalty(&base).is_none(),
        "SJ+50kg's own start is held"
    );
    let o = OneRepMaxOptions {
        posture: Some(half),
        ..lift_options(48)
    };
    let (a, best) = one_rep_max::attempt(&base, 60.0, &o, None, &|_, _| {}).unwrap();
    // Rebuilt from the reported values (the start posture included), it is the same lift.
    let rebuilt = one_rep_max::lift_scene(&base, 60.0, &o, &a.timings).unwrap();
    let replay = lift::simulate_lift(&rebuilt, o.standing).unwrap();
    assert_eq!(replay.record, best.unwrap().record);
    let vars = posture_variables(&half);
    for v in &vars {
        let x = a.timings[&v.name];
        assert!(
            v.lo <= x && x <= v.hi,
            "{}: {x} outside [{}, {}]",
            v.name,
            v.lo,
            v.hi
        );
    }
    let knee = a.timings["start_knee_rad"].to_degrees();
    assert!((85.0..=95.0).contains(&knee), "knee {knee}");
    // The best point of the search is a start that can be held.
    let mut at = base.clone();
    at.start_posture.hip = a.timings["start_hip_rad"];
    at.start_posture.knee = a.timings["start_knee_rad"];
    at.start_posture.ankle = a.timings["start_ankle_rad"];
    assert!(
        a.best_score < lift::POSTURE_PENALTY,
        "score {}",
        a.best_score
    );
    assert!(lift::posture_penalty(&at).is_none());
}

#[test]
fn a_submaximal_lift_searches_each_joint_s_plateau_and_its_activations_stay_under_it() {
    use squatjump::search::plateau_variables;
    let base = scene("sj_50kg.ron", &[]);
    let o = OneRepMaxOptions {
        submaximal: Some(0.3),
        ..lift_options(48)
    };
    let (a, best) = one_rep_max::attempt(&base, 60.0, &o, None, &|_, _| {}).unwrap();
    let mut at = base.clone();
    for v in plateau_variables(0.3) {
        let x = a.timings[&v.name];
        assert!((0.3..=1.0).contains(&x), "{}: {x}", v.name);
    }
    at.activation.timing.hip.plateau = a.timings["hip_plateau"];
    at.activation.timing.knee.plateau = a.timings["knee_plateau"];
    at.activation.timing.ankle.plateau = a.timings["ankle_plateau"];
    let plateaus = [
        at.activation.timing.hip.plateau,
        at.activation.timing.knee.plateau,
        at.activation.timing.ankle.plateau,
    ];
    let best = best.expect("the best lift's rollout");
    // The source's start begins at 0: every activation rises to its plateau and never past it.
    let top: Vec<f64> = (0..3)
        .map(|j| best.record.iter().map(|s| s.act[j]).fold(0.0, f64::max))
        .collect();
    for j in 0..3 {
        assert!(
            top[j] <= plateaus[j] + 1e-12,
            "joint {j}: {} over {}",
            top[j],
            plateaus[j]
        );
    }
    // The lift as `--report` and `--write-scene` rebuild it from the reported timings
    // (plateaus included) is the searched lift, step for step.
    let rebuilt = one_rep_max::lift_scene(&base, 60.0, &o, &a.timings).unwrap();
    let replay = squatjump::search::lift::simulate_lift(&rebuilt, o.standing).unwrap();
    assert_eq!(replay.record, best.record);
    // The search starts from the maximal lift of half its budget, so it is never worse.
    let (maximal, _) =
        one_rep_max::attempt(&base, 60.0, &lift_options(24), None, &|_, _| {}).unwrap();
    assert!(
        a.best_score <= maximal.best_score,
        "submaximal {} against maximal at half the budget {}",
        a.best_score,
        maximal.best_score
    );
    assert_eq!(a.evaluations, 48);
    // An impossible plateau is refused by name.
    for bad in ["0.0", "1.5", "-0.2"] {
        let set = format!("activation.timing.knee.plateau={bad}");
        let e = squatjump::scene::apply_overrides(&base, &common::sets(&[&set])).unwrap_err();
        assert!(
            e.to_string().contains("activation.timing.knee.plateau"),
            "{e}"
        );
    }
    // A plateau of 1 is the default ramp, bit for bit.
    let mut full = base.clone();
    full.activation.timing.knee.plateau = 1.0;
    assert_eq!(common::run(&full).record, common::run(&base).record);
}

/// The half squat of the posture mode is a scene value (`half_squat`, the knee at 90 ± 5 deg
/// without one): the searched knee follows it, `--knee-deg` overrides it, and an impossible
/// one is refused by name.
#[test]
fn the_half_squat_is_a_scene_value_the_posture_mode_follows() {
    use squatjump::search::HalfSquat;
    let published = scene("sj_50kg.ron", &[]);
    assert_eq!(published.half_squat, None);
    assert_eq!(HalfSquat::for_scene(&published), HalfSquat::default());
    let lift = scene(
        "half_squat.ron",
        &common::sets(&["half_squat.knee_deg=100.0"]),
    );
    let h = HalfSquat::for_scene(&lift);
    assert_eq!((h.knee_deg, h.knee_tol_deg), (100.0, 5.0));
    let o = OneRepMaxOptions {
        posture: Some(h),
        ..lift_options(8)
    };
    let (a, _) = one_rep_max::attempt(&lift, 20.0, &o, None, &|_, _| {}).unwrap();
    let knee = a.timings["start_knee_rad"].to_degrees();
    assert!((95.0..=105.0).contains(&knee), "knee {knee}");
    let path = common::scene_path("half_squat.ron");
    let cli = |extra: &[&str]| {
        let mut args = vec![
            "one-rep-max",
            path.to_str().unwrap(),
            "--posture",
            "--budget",
            "8",
            "--start-kg",
            "20",
            "--max-kg",
            "20",
            "--threads",
            "1",
            "--json",
        ];
        args.extend_from_slice(extra);
        common::squatjump(&args)
    };
    // --knee-deg overrides the scene's 90 deg.
    let o = cli(&["--knee-deg", "100"]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let attempt = v["lifted"].get(0).or(v["failed"].get(0)).unwrap();
    let knee = attempt["timings"]["start_knee_rad"]
        .as_f64()
        .unwrap()
        .to_degrees();
    assert!((95.0..=105.0).contains(&knee), "knee {knee}");
    for bad in ["half_squat.knee_deg=178.0", "half_squat.knee_tol_deg=-1.0"] {
        let o = cli(&["--set", bad]);
        let e = common::stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{bad}: {e}");
        let field = bad.split('=').next().unwrap();
        assert!(e.contains(field), "{bad}: {e}");
    }
}

/// A load that fails is searched again with the next seeds from the same start: the attempt
/// counts its retries and all their evaluations, and is never worse than the first search.
#[test]
fn a_failed_load_is_retried_with_the_next_seeds_and_never_scores_worse() {
    let base = scene("sj_50kg.ron", &[]);
    let at = |retries: usize| {
        let o = OneRepMaxOptions {
            start_kg: 150.0,
            max_kg: 150.0,
            retries,
            ..lift_options(16)
        };
        one_rep_max::run(&base, &o, &|_, _, _| {}).unwrap().0
    };
    let (once, thrice) = (at(0), at(2));
    let (first, retried) = (&once.failed[0], &thrice.failed[0]);
    assert_eq!((first.retries, retried.retries), (0, 2));
    assert!(retried.evaluations >= 3 * 16, "{}", retried.evaluations);
    assert!(
        retried.best_score <= first.best_score,
        "retried {} against once {}",
        retried.best_score,
        first.best_score
    );
    assert_eq!(one_rep_max::retry_seed(7, 0), 7);
    assert_ne!(one_rep_max::retry_seed(7, 1), 7);
}

/// A lift that reaches the standing angles and bar height while its centre of mass runs off
/// behind the heel does not stand: standing needs balance, the extrapolated COM over the
/// sole. These timings (199 kg from a 102 deg knee, the bar 0.60 m above the hip) were a
/// search's "1RM" before balance counted: they straighten hip and knee with the extrapolated
/// COM half a metre behind the heel, the lifter thrown backwards.
#[test]
fn a_lift_falling_off_its_heels_as_it_straightens_does_not_stand() {
    use squatjump::rollout::xcom_x;
    use squatjump::search::lift;
    let mut sc = squatjump::predict::with_load(
        &scene(
            "half_squat.ron",
            &common::sets(&["barbell.distance_from_hip_m=0.6", "integration.end_s=3.0"]),
        ),
        199.0,
    );
    sc.start_posture.hip = 2.1353856515257257;
    sc.start_posture.knee = 1.7807378379574896;
    sc.start_posture.ankle = -0.5046498129654162;
    let t = &mut sc.activation.timing;
    (t.hip.ramp_s, t.knee.ramp_s, t.ankle.ramp_s) =
        (0.09, 0.10631333995398977, 0.17195706209890924);
    (t.hip.onset_s, t.knee.onset_s, t.ankle.onset_s) = (0.0, 0.0, 0.0);
    t.ankle.plateau = 0.5197277147153823;
    let standing = lift_options(0).standing;
    let r = lift::simulate_lift(&sc, standing).unwrap();
    assert_ne!(r.outcome, Outcome::Stood);
    assert!(!lift::lifted(&r, standing));
    // It does pass the standing angles, behind its heels.
    let tol = 5f64.to_radians();
    let upright = r
        .record
        .iter()
        .find(|s| (PI - s.angle[0]).abs() <= tol && (PI - s.angle[1]).abs() <= tol)
        .expect("hip and knee reach the standing angles");
    let xcom = xcom_x(upright.com, upright.com_v, sc.gravity_m_s2);
    assert!(xcom < -0.2, "extrapolated COM {xcom} m, the heel at 0");
    // Balance is measured so: at rest the extrapolated COM is the COM; moving, it leads it
    // by v sqrt(h / g).
    assert_eq!(xcom_x([0.1, 1.0], [0.0, 0.0], 9.81), 0.1);
    let lead = xcom_x([0.1, 0.981], [0.5, 0.0], 9.81) - 0.1;
    assert!((lead - 0.5 * 0.1f64.sqrt()).abs() < 1e-12, "{lead}");
}

/// How a lift arrives at standing: the heaviest lift of SJ+50kg's set-up at 600 evaluations
/// per load (130 kg, its own half squat, submaximal; docs/results.md) reaches standing with
/// its COM rising at almost 1 m/s, and its activations, run on past standing, throw it off
/// the ground a few ms later. The report says so (`arrival`), and the physics holds: the
/// ground cannot pull, so the COM rises at least v²/2g more after standing.
#[test]
fn the_heaviest_lift_arrives_thrown_and_its_own_activations_take_it_off_the_ground() {
    use squatjump::predict::arrival::arrival;
    use squatjump::rollout::ballistic_rise_m;
    use squatjump::search::{lift, HalfSquat};
    let sc = scene("sj_50kg.ron", &common::sets(&["integration.end_s=3.0"]));
    let o = OneRepMaxOptions {
        posture: Some(HalfSquat::default()),
        submaximal: Some(0.3),
        ..lift_options(600)
    };
    let timings: std::collections::BTreeMap<String, f64> = [
        ("ankle_onset_s", 0.02912838902217717),
        ("ankle_plateau", 0.9432153893843702),
        ("ankle_ramp_s", 0.5052248525262406),
        ("hip_plateau", 0.9884238988748679),
        ("hip_ramp_s", 0.09),
        ("knee_onset_s", 0.0),
        ("knee_plateau", 0.9722414649942002),
        ("knee_ramp_s", 0.10477399929657846),
        ("start_ankle_rad", -0.5417488773626433),
        ("start_hip_rad", 1.847678569178946),
        ("start_knee_rad", 1.6553665977198928),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    let lifted = one_rep_max::lift_scene(&sc, 130.0, &o, &timings).unwrap();
    let r = lift::simulate_lift(&lifted, o.standing).unwrap();
    assert!(lift::lifted(&r, o.standing), "{:?}", r.outcome);
    let stood = r.record.last().unwrap();
    let a = arrival(&lifted, &r).unwrap().unwrap();
    println!("{a:?}");
    assert_eq!(a.com_vy_m_s, stood.com_v[1]);
    assert!(a.com_vy_m_s > 0.8, "{a:?}");
    let g = lifted.gravity_m_s2;
    assert_eq!(a.ballistic_rise_m, a.com_vy_m_s.powi(2) / (2.0 * g));
    assert_eq!(
        ballistic_rise_m(-0.5, g),
        0.0,
        "a COM moving down has no rise to come"
    );
    // Run on, it leaves the ground within 20 ms and flies for more than 0.1 s.
    let up = a.flight_after_s.expect("a flight after standing");
    assert!((0.0..0.02).contains(&up), "{a:?}");
    assert!(a.flight_s.expect("a landing") > 0.1, "{a:?}");
    // At most g of deceleration: the COM rises at least v²/2g (within the step's g dt²).
    let dt = lifted.integration.dt_s;
    assert!(
        a.com_rise_after_m >= a.ballistic_rise_m - g * dt * dt,
        "{a:?}"
    );
    // Asked to stop at standing (`--stop`), the same lift does not stand: it passes the
    // standing angles moving up too fast, and then leaves the ground.
    let stop = Standing {
        stop: true,
        ..o.standing
    };
    let thrown = lift::simulate_lift(&lifted, stop).unwrap();
    assert_eq!(thrown.outcome, Outcome::Jumped);
    assert!(!lift::lifted(&thrown, stop));
    assert_eq!(
        thrown.record[..r.record.len()],
        r.record[..],
        "the same lift"
    );
}
