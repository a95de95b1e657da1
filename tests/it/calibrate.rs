//! `squatjump calibrate` (docs/model.md §20): one subject over several conditions. The same
//! seed gives the same calibration on 1 and 2 threads; a killed calibration resumes to the
//! uninterrupted result; the scenes it writes reproduce its per-condition scores; the shipped
//! athlete scenes reproduce the shipped calibration; a bad calibration file is refused by name.

use std::path::{Path, PathBuf};
use std::process::Command;

use squatjump::search::calibrate::{
    load_calibration, shared_intervals, Calibration, IntervalOptions, Scale,
};
use squatjump::search::{self, Goal, Method, ScoreTerm};

use crate::common::{scratch, search_options, squatjump, stderr, stdout};

fn shipped_calibration() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/athlete/setup/calibration.ron")
}

fn cmaes() -> Method {
    Method::Cmaes {
        population: Some(12),
        sigma: 0.3,
    }
}

fn load(file: &Path) -> Calibration {
    load_calibration(file, &[], &[], &[]).unwrap_or_else(|e| panic!("{e}"))
}

/// A condition scene's matching score over `terms`, from the scene alone (what `run` runs).
fn scene_score(scene: &squatjump::Scene, terms: &[ScoreTerm]) -> f64 {
    search::score(scene, &[], &Goal::Match(terms.to_vec()), &[])
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = squatjump(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_str(&stdout(&o)).expect("JSON")
}

/// The shipped calibration names the three conditions and the three foot contact
/// parameters; its variables are the shared ones and then every condition's timings.
#[test]
fn the_shipped_calibration_loads_with_its_shared_and_own_variables() {
    let cal = load(&shipped_calibration());
    let names: Vec<&str> = cal
        .conditions
        .iter()
        .map(|c| c.scene.name.as_str())
        .collect();
    assert_eq!(names, ["SJbw", "SJ+25kg", "SJ+50kg"]);
    let vars = cal.variables();
    assert_eq!(vars.len(), 3 + 3 * 5);
    assert_eq!(vars[0].name, "subject.foot_contact.stiffness");
    assert_eq!(vars[3].name, "SJbw.hip_ramp_s");
    // The start is the scenes' own values: the shared ones as their log10 where so searched.
    let start = cal.start();
    assert!((start[0] - 1.0e6f64.log10()).abs() < 1e-12);
    assert_eq!(start[2], 1.0);
    for c in 0..3 {
        let sc = cal.condition_scene(c, &start).unwrap();
        let scene = &cal.conditions[c].scene;
        assert_eq!(sc.activation, scene.activation);
        // A Log parameter goes through its log10 and back: equal to rounding.
        for s in &cal.shared {
            let (a, b) = (
                squatjump::scene::value_at(&sc, &s.path).unwrap(),
                squatjump::scene::value_at(scene, &s.path).unwrap(),
            );
            assert!((a - b).abs() <= 1e-15 * b.abs(), "{}: {a} vs {b}", s.path);
        }
    }
}

/// The same seed gives bit for bit the same calibration on one thread and on two.
#[test]
fn a_calibration_is_the_same_on_one_and_two_threads() {
    let cal = load(&shipped_calibration());
    let run = |threads| {
        search::calibrate::calibrate(&cal, &search_options(cmaes(), 24, threads), &|_, _| {})
            .unwrap()
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.best_x, two.best_x);
    assert_eq!(one.best_score.to_bits(), two.best_score.to_bits());
    assert_eq!(one.history, two.history);
    assert!(one.best_score < search::FAILURE_SCORE);
}

/// The scenes `--write` writes, all referring to one subject file, reproduce the
/// calibration's per-condition scores to 1e-9, and the subject carries the shared values;
/// `--report` writes a report per condition.
#[test]
fn the_written_scenes_reproduce_the_calibration_per_condition() {
    let dir = scratch("calibrate-write");
    let cal_file = shipped_calibration();
    let report = json(&[
        "calibrate",
        "--calibration",
        cal_file.to_str().unwrap(),
        "--budget",
        "12",
        "--population",
        "12",
        "--threads",
        "2",
        "--write",
        dir.to_str().unwrap(),
        "--report",
        dir.join("report").to_str().unwrap(),
        "--no-intervals",
        "--json",
    ]);
    let cal = load(&cal_file);
    // The report: a folder per condition, its summary that condition's part of the result.
    for (c, name) in ["sj_bw", "sj_25kg", "sj_50kg"].iter().enumerate() {
        let folder = dir.join("report").join(name);
        assert!(folder.join("report.html").is_file(), "{name}");
        assert!(folder.join("convergence.svg").is_file(), "{name}");
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["score"], report["conditions"][c]["score"]);
    }
    let whole: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("report/calibration.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(whole["score"], report["score"]);
    for (c, cond) in cal.conditions.iter().enumerate() {
        let file = dir.join(cond.file.file_name().unwrap());
        let text = std::fs::read_to_string(&file).unwrap();
        assert!(text.contains("subject: File(\"subject.ron\")"), "{text}");
        let scene = squatjump::load_scene(&file, &[]).unwrap();
        let want = report["conditions"][c]["score"].as_f64().unwrap();
        let got = scene_score(&scene, &cond.terms);
        assert!(
            (got - want).abs() <= 1e-9,
            "{}: {got} vs {want}",
            cond.scene.name
        );
        for (path, value) in report["shared"].as_object().unwrap() {
            let v = squatjump::scene::value_at(&scene, path).unwrap();
            assert_eq!(v, value.as_f64().unwrap(), "{path}");
        }
    }
    // The combined score is the RMS of the conditions'.
    let scores: Vec<f64> = (0..3)
        .map(|c| report["conditions"][c]["score"].as_f64().unwrap())
        .collect();
    let rms = search::calibrate::combined_score(&scores);
    assert!((rms - report["score"].as_f64().unwrap()).abs() < 1e-12);
}

/// SIGKILL after the first checkpoint: the file is a whole checkpoint, and resuming from it
/// ends exactly where an uninterrupted calibration ends.
#[test]
fn a_killed_calibration_resumes_to_the_uninterrupted_result() {
    let dir = scratch("calibrate-kill");
    let cal_file = shipped_calibration();
    let cp = dir.join("cp.json");
    let args = [
        "calibrate",
        "--calibration",
        cal_file.to_str().unwrap(),
        "--budget",
        "72",
        "--population",
        "12",
        "--threads",
        "2",
        "--checkpoint-every-s",
        "0",
        "--no-intervals",
        "--json",
    ];
    let whole = json(&args);
    let mut killed = false;
    for attempt in 0..4 {
        let _ = std::fs::remove_file(&cp);
        let mut child = Command::new(env!("CARGO_BIN_EXE_squatjump"))
            .args(args)
            .args(["--checkpoint", cp.to_str().unwrap()])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        while !cp.exists() && t0.elapsed().as_secs_f64() < 120.0 {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        let running = child.try_wait().unwrap().is_none();
        let _ = child.kill(); // SIGKILL: no chance to clean up
        let _ = child.wait();
        if !running {
            println!("attempt {attempt}: finished before the kill, not counted");
            continue;
        }
        killed = true;
        let text = std::fs::read_to_string(&cp).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).expect("a whole checkpoint");
        assert!(v["evaluations"].as_u64().unwrap() < 72);
        let mut rest = args.to_vec();
        rest.extend(["--resume", cp.to_str().unwrap()]);
        let resumed = json(&rest);
        assert_eq!(resumed["score"], whole["score"]);
        assert_eq!(resumed["shared"], whole["shared"]);
        for c in 0..3 {
            assert_eq!(
                resumed["conditions"][c]["variables"],
                whole["conditions"][c]["variables"]
            );
        }
        break;
    }
    assert!(killed, "no run was killed before it finished");
}

/// A bad calibration file is refused with exit 2, naming the file and what is wrong.
#[test]
fn a_bad_calibration_file_is_refused_by_name() {
    let dir = scratch("calibrate-bad");
    let athlete = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/athlete/setup");
    let write = |name: &str, text: String| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let scene = |s: &str| format!("(scene: {:?})", athlete.join(s).display().to_string());
    // SJ+25kg on another gravity than SJbw's.
    let other_gravity = format!(
        "(scene: {:?})",
        write(
            "g.ron",
            std::fs::read_to_string(athlete.join("sj_25kg.ron"))
                .unwrap()
                .replace("gravity_m_s2: 9.807", "gravity_m_s2: 9.81")
                .replace(
                    "File(\"subject.ron\")",
                    &format!(
                        "File({:?})",
                        athlete.join("subject.ron").display().to_string()
                    )
                )
        )
        .display()
        .to_string()
    );
    let cases = [
        (
            "unknown.ron",
            format!(
                "(\n  conditions: [{}],\n  subject_file: \"s.ron\",\n  shard: 1,\n)",
                scene("sj_bw.ron")
            ),
            vec!["unknown.ron", "4:", "unknown field"],
        ),
        (
            "nopath.ron",
            format!(
                "(conditions: [{}], shared: [(path: \"subject.foot_contact.stiff\", \
                 bounds: (1e5, 1e7))], subject_file: \"s.ron\")",
                scene("sj_bw.ron")
            ),
            vec!["nopath.ron", "shared[0].path", "no field `stiff`"],
        ),
        (
            "bounds.ron",
            format!(
                "(conditions: [{}], shared: [(path: \"subject.foot_contact.stiffness\", \
                 bounds: (1e7, 1e5), scale: Log)], subject_file: \"s.ron\")",
                scene("sj_bw.ron")
            ),
            vec!["bounds.ron", "shared[0].bounds", "lo < hi"],
        ),
        (
            "outside.ron",
            format!(
                "(conditions: [{}], shared: [(path: \"subject.foot_contact.dissipation_s_per_m\", \
                 bounds: (2.0, 3.0))], subject_file: \"s.ron\")",
                scene("sj_bw.ron")
            ),
            vec!["outside.ron", "shared[0].path", "outside the bounds"],
        ),
        (
            "differ.ron",
            format!(
                "(conditions: [{}, {}], shared: [(path: \"gravity_m_s2\", bounds: (9.0, 10.0))], \
                 subject_file: \"s.ron\")",
                scene("sj_bw.ron"),
                other_gravity,
            ),
            vec!["differ.ron", "differs between the conditions"],
        ),
    ];
    for (name, text, want) in cases {
        let p = write(name, text);
        let o = squatjump(&["calibrate", "--calibration", p.to_str().unwrap()]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        for w in want {
            assert!(err.contains(w), "{name}: no `{w}` in: {err}");
        }
    }
    let missing = squatjump(&["calibrate", "--calibration", "no/such/calibration.ron"]);
    assert_ne!(missing.status.code(), Some(0));
    assert!(stderr(&missing).contains("no/such/calibration.ron"));
}

/// The synthetic athlete: each condition of the shipped calibration simulated at `truth`
/// (shared coordinates, then every condition's timings), its targets replaced by what the
/// simulation gave, written into `dir` with the starting subject (so the calibration starts
/// away from the truth). Returns the calibration file, whose conditions keep their timings
/// unless `search_timings`.
fn synthetic_calibration(dir: &Path, truth: &[f64], search_timings: bool) -> PathBuf {
    let cal = load(&shipped_calibration());
    let mut conditions = Vec::new();
    for (c, cond) in cal.conditions.iter().enumerate() {
        let truth_scene = cal.condition_scene(c, truth).unwrap();
        let model = squatjump::Model::try_build(&truth_scene).unwrap();
        let run = squatjump::simulate(&model, squatjump::RolloutOptions::landing());
        let s = squatjump::analysis::summarize(&run);
        let a = s.angles_toe_off_rad.expect("the synthetic athlete jumps");
        // The scene as the calibration starts from it: the starting subject, and the truth's
        // timings when they are kept.
        let mut scene = truth_scene.clone();
        scene.subject = cond.scene.subject.clone();
        if search_timings {
            // The search starts from the starting scene's timings, not from the truth's.
            scene.activation = cond.scene.activation;
        }
        let t = &mut scene.targets;
        t.hip_angle_deg = Some(a.hip.to_degrees());
        t.knee_angle_deg = Some(a.knee.to_degrees());
        t.ankle_angle_deg = Some(a.ankle.to_degrees());
        t.hip_vy_m_s = s.hip_vy_toe_off_m_s;
        t.com_vy_m_s = s.com_vy_toe_off_m_s;
        t.propulsive_s = s.propulsive_time_s;
        t.peak_grf_n = s.peak_grf_n;
        let file = dir.join(format!("synthetic_{c}.ron"));
        std::fs::write(&file, squatjump::scene::to_ron(&scene).unwrap()).unwrap();
        let terms: Vec<String> = cond.terms.iter().map(|t| format!("{t:?}")).collect();
        conditions.push(format!(
            "(scene: {:?}, score: Some([{}]), search_timings: {search_timings})",
            file.display().to_string(),
            terms.join(", ")
        ));
    }
    let shared: Vec<String> = (cal.shared.iter())
        .map(|s| {
            format!(
                "(path: {:?}, bounds: ({:e}, {:e}), scale: {:?})",
                s.path, s.lo, s.hi, s.scale
            )
        })
        .collect();
    let file = dir.join("synthetic.ron");
    std::fs::write(
        &file,
        format!(
            "(conditions: [{}], shared: [{}], subject_file: \"subject.ron\")",
            conditions.join(", "),
            shared.join(", ")
        ),
    )
    .unwrap();
    file
}

/// The known point of the synthetic athlete: a sole softer and more damped than the
/// starting one (6 × 10⁵ and 8 × 10⁴ N/m^1.5 against 10⁶ and 1.5 × 10⁵; c = 0.7 s/m against
/// 1.0), and the shipped athlete's timings.
fn synthetic_truth(cal: &Calibration) -> Vec<f64> {
    let shipped = |c: &squatjump::search::calibrate::Condition| {
        let name = c.file.file_name().unwrap();
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes/athlete")
            .join(name);
        squatjump::load_scene(&path, &[]).unwrap()
    };
    let mut truth = vec![6.0e5f64.log10(), 8.0e4f64.log10(), 0.7];
    for c in &cal.conditions {
        truth.extend(search::current(&shipped(c), &c.vars));
    }
    truth
}

/// On synthetic data (the three conditions simulated from a known sole and known timings)
/// the calibration of the shared parameters recovers each within 10 % of its known value.
/// The timings are held at their known values here (from the default sole, 240 candidates); the full
/// recovery, timings searched too, is `synthetic_recovery_with_the_timings_searched`.
#[test]
fn calibration_recovers_a_known_sole_from_synthetic_data() {
    let dir = scratch("calibrate-synthetic");
    let cal = load(&shipped_calibration());
    let truth = synthetic_truth(&cal);
    let file = synthetic_calibration(&dir, &truth, false);
    let synthetic = load(&file);
    assert_eq!(synthetic.variables().len(), 3);
    let options = search_options(cmaes(), 240, 2);
    let r = search::calibrate::calibrate(&synthetic, &options, &|_, _| {}).unwrap();
    let found = synthetic.shared_values(&r.best_x);
    let known = cal.shared_values(&truth);
    for ((path, f), (_, k)) in found.iter().zip(&known) {
        let err = (f - k).abs() / k.abs();
        println!(
            "{path}: found {f:.5e}, known {k:.5e} ({:.2} %)",
            100.0 * err
        );
        assert!(err < 0.10, "{path}: {f} against the known {k}");
    }
    assert!(r.best_score < 0.5, "score {}", r.best_score);
    // The intervals: with the timings held (none searched) both walks are of one function,
    // in steps of 1/100 and 1/20 of the range. Each contains the best, each end scores within
    // the tolerance, and the step past an end that is not at a bound leaves it.
    let tolerance = 0.3;
    let options = IntervalOptions {
        tolerance,
        max_steps: 20,
        inner_budget: 8,
        seed: 1,
        threads: 2,
    };
    let intervals = shared_intervals(&synthetic, &r.best_x, r.best_score, &options).unwrap();
    let vars = synthetic.variables();
    let score_at = |i: usize, c: f64| {
        let mut p = r.best_x.clone();
        p[i] = c;
        synthetic.point_score(&p)
    };
    for (i, s) in synthetic.shared.iter().enumerate() {
        let iv = &intervals[&s.path];
        println!("{}: {iv:?}", s.path);
        let coordinate = |v: f64| match s.scale {
            Scale::Linear => v,
            Scale::Log => v.log10(),
        };
        let (lo, hi) = (vars[i].lo, vars[i].hi);
        let b = coordinate(iv.best);
        for (ends, step) in [(iv.others_fixed, 0.01), (iv.timings_reoptimised, 0.05)] {
            let [e0, e1] = ends.map(coordinate);
            assert!(e0 <= b && b <= e1, "{iv:?}");
            for (end, sign) in [(e0, -1.0), (e1, 1.0)] {
                assert!(score_at(i, end) <= r.best_score + tolerance, "{iv:?}");
                let past = end + sign * step * (hi - lo);
                if (lo..=hi).contains(&past) && (past - b).abs() < 20.0 * step * (hi - lo) {
                    assert!(
                        score_at(i, past) > r.best_score + tolerance,
                        "{iv:?} at {past}"
                    );
                }
            }
        }
    }
}

/// The full synthetic recovery: every condition's timings searched too (18 variables; about
/// 4.5 minutes on 2 cores).
/// Each shared parameter is recovered within 10 % of its known value, or else the data cannot
/// pin it that closely: its interval (the calibration's own, 0.5 above the best RMS with every
/// condition's timings re-optimised) holds the known value and reaches more than 10 % from
/// it. The RMS itself ends within 0.5 of the known point's 0 (docs/results.md, "The calibrated
/// athlete", has the measured figures).
#[test]
fn synthetic_recovery_with_the_timings_searched() {
    let dir = scratch("calibrate-synthetic-full");
    let cal = load(&shipped_calibration());
    let truth = synthetic_truth(&cal);
    let synthetic = load(&synthetic_calibration(&dir, &truth, true));
    let options = search_options(
        Method::Cmaes {
            population: Some(24),
            sigma: 0.3,
        },
        6000,
        2,
    );
    let r = search::calibrate::calibrate(&synthetic, &options, &|_, _| {}).unwrap();
    println!("score {:.4}", r.best_score);
    let at_truth = synthetic.point_score(&truth);
    println!("score at the known point {at_truth:.4}");
    assert!(at_truth < 1e-9, "the known point scores {at_truth}");
    let tolerance = squatjump::search::defaults::INTERVAL_TOLERANCE;
    assert!(r.best_score < tolerance, "score {}", r.best_score);
    let intervals = shared_intervals(
        &synthetic,
        &r.best_x,
        r.best_score,
        &IntervalOptions {
            tolerance,
            max_steps: 20,
            inner_budget: squatjump::search::defaults::PROFILE_BUDGET,
            seed: 1,
            threads: 2,
        },
    )
    .unwrap();
    let found = synthetic.shared_values(&r.best_x);
    let known = cal.shared_values(&truth);
    for ((path, f), (_, k)) in found.iter().zip(&known) {
        let err = (f - k).abs() / k.abs();
        let [lo, hi] = intervals[*path].timings_reoptimised;
        println!(
            "{path}: found {f:.5e}, known {k:.5e} ({:.2} %), interval {lo:.4e} - {hi:.4e}",
            100.0 * err
        );
        let unpinned = lo <= *k && *k <= hi && (lo < 0.9 * k || hi > 1.1 * k);
        assert!(
            err < 0.10 || unpinned,
            "{path}: {f} is {:.1} % off the known {k}, and its interval {lo} - {hi} pins it \
             closer",
            100.0 * err
        );
    }
}

/// The shipped athlete (`scenes/athlete/`, written by the calibration recorded in
/// `scenes/athlete/calibration.json`): every scene refers to the one subject file and
/// reproduces its recorded score to 1e-9.
#[test]
fn the_shipped_athlete_scenes_reproduce_the_shipped_calibration() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/athlete");
    let text = std::fs::read_to_string(dir.join("calibration.json")).unwrap();
    let report: serde_json::Value = serde_json::from_str(&text).unwrap();
    let conditions = report["conditions"].as_array().unwrap();
    assert_eq!(conditions.len(), 3);
    for c in conditions {
        let name = Path::new(c["file"].as_str().unwrap()).file_name().unwrap();
        let file = dir.join(name);
        let text = std::fs::read_to_string(&file).unwrap();
        assert!(text.contains("subject: File(\"subject.ron\")"));
        let scene = squatjump::load_scene(&file, &[]).unwrap();
        let terms: Vec<ScoreTerm> = (c["score_terms"].as_array().unwrap().iter())
            .map(|t| ScoreTerm::parse(t.as_str().unwrap()).unwrap())
            .collect();
        let want = c["score"].as_f64().unwrap();
        let got = scene_score(&scene, &terms);
        assert!((got - want).abs() <= 1e-9, "{name:?}: {got} against {want}");
    }
}

/// The shipped athlete on every condition: the toe-off terms score below 2.5, the push-off
/// lasts within 20 % of the athlete's and the peak GRF is within 10 % of his, with one
/// subject whose foot contact lies inside its documented bounds (docs/model.md §3.7).
#[test]
fn the_shipped_athlete_comes_close_on_every_condition() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/athlete");
    let subject = squatjump::scene::load_subject(&dir.join("subject.ron")).unwrap();
    let c = subject.foot_contact;
    let b = c.bounds;
    assert!((b.stiffness.0..=b.stiffness.1).contains(&c.stiffness));
    assert!((b.toe_stiffness.0..=b.toe_stiffness.1).contains(&c.toe_stiffness));
    assert!((b.dissipation_s_per_m.0..=b.dissipation_s_per_m.1).contains(&c.dissipation_s_per_m));
    for (file, toe_off_terms) in [
        (
            "sj_bw.ron",
            &["hip_angle", "knee_angle", "ankle_angle", "hip_vy", "com_vy"][..],
        ),
        (
            "sj_25kg.ron",
            &["hip_angle", "knee_angle", "ankle_angle", "hip_vy", "com_vy"],
        ),
        (
            "sj_50kg.ron",
            &["hip_angle", "knee_angle", "ankle_angle", "com_vy"],
        ),
    ] {
        let scene = squatjump::load_scene(&dir.join(file), &[]).unwrap();
        assert_eq!(scene.subject, subject, "{file}");
        let model = squatjump::Model::try_build(&scene).unwrap();
        let run = squatjump::simulate(&model, squatjump::RolloutOptions::landing());
        let s = squatjump::analysis::summarize(&run);
        let terms: Vec<ScoreTerm> = toe_off_terms
            .iter()
            .map(|t| ScoreTerm::parse(t).unwrap())
            .collect();
        let toe_off = search::match_score(&scene, &terms, &s);
        let t = &scene.targets;
        let push_off = s.propulsive_time_s.unwrap() / t.propulsive_s.unwrap() - 1.0;
        let grf = s.peak_grf_n.unwrap() / t.peak_grf_n.unwrap() - 1.0;
        println!(
            "{file}: toe-off score {toe_off:.3}, push-off {:+.1} %, peak GRF {:+.1} %",
            100.0 * push_off,
            100.0 * grf
        );
        assert!(toe_off < 2.5, "{file}: toe-off score {toe_off}");
        assert!(push_off.abs() < 0.20, "{file}: push-off off by {push_off}");
        assert!(grf.abs() < 0.10, "{file}: peak GRF off by {grf}");
    }
}
