//! The searches through the binary: reports, runnable scenes, checkpoints resumed after a
//! kill, and the keys of `loads` and `one-rep-max`.

use super::{fails_with, has_keys, json};
use crate::common;
use common::{scene_path, scratch};
use std::process::Command;

#[test]
fn match_and_optimize_report_write_a_runnable_scene_and_resume() {
    let dir = scratch("search_cli");
    let bw = scene_path("sj_bw.ron");
    let bw = bw.to_str().unwrap();
    let written = dir.join("best.ron");
    let out = dir.join("result.json");
    let v = json(&[
        "match",
        bw,
        "--budget",
        "48",
        "--threads",
        "2",
        "--json",
        "--write-scene",
        written.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--profile-budget",
        "8",
        "--profile-span-ms",
        "3",
        "--profile-step-ms",
        "2",
    ]);
    for k in [
        "goal",
        "score_terms",
        "activation_clock",
        "hold_s",
        "intervals",
        "intervals_others_fixed",
        "best_variables",
        "best_score",
        "jump_height_m",
        "evaluations",
        "wall_s",
        "evaluations_per_s",
        "method",
        "seed",
        "best_run",
    ] {
        assert!(!v[k].is_null(), "{k}: {v}");
    }
    assert_eq!(v["method"], "cmaes");
    assert_eq!(v["goal"], "match");
    assert_eq!(v["best_variables"].as_object().unwrap().len(), 5);
    // The variables at a bound name variables of the search, and a side.
    for (name, side) in v["variables_at_bounds"]
        .as_object()
        .expect("variables_at_bounds")
    {
        assert!(v["best_variables"].get(name).is_some(), "{name}: {v}");
        assert!(side == "lower" || side == "upper", "{name}: {side}");
    }
    // Every interval holds its best value, the profile holds the others-fixed one.
    for (name, best) in v["best_variables"].as_object().unwrap() {
        let best = best.as_f64().unwrap();
        let get = |key: &str, i: usize| v[key][name][i].as_f64().unwrap();
        assert!(
            get("intervals", 0) <= get("intervals_others_fixed", 0),
            "{name}: {v}"
        );
        assert!(
            get("intervals_others_fixed", 0) <= best + 1e-12,
            "{name}: {v}"
        );
        assert!(
            best <= get("intervals_others_fixed", 1) + 1e-12,
            "{name}: {v}"
        );
        assert!(
            get("intervals_others_fixed", 1) <= get("intervals", 1),
            "{name}: {v}"
        );
    }
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(saved, v);
    // `profile` from the saved result gives the same intervals.
    let p = json(&[
        "profile",
        bw,
        "--timings-from",
        out.to_str().unwrap(),
        "--profile-budget",
        "8",
        "--profile-span-ms",
        "3",
        "--profile-step-ms",
        "2",
        "--threads",
        "1",
        "--json",
    ]);
    assert_eq!(p["intervals"], v["intervals"]);
    assert_eq!(p["intervals_others_fixed"], v["intervals_others_fixed"]);
    assert_eq!(p["best_score"], v["best_score"]);
    // The written scene runs to the reported best run.
    let again = json(&["run", written.to_str().unwrap(), "--json"]);
    assert_eq!(again, v["best_run"]);
    // Optimisation with the initial activations as variables.
    let o = json(&[
        "optimize",
        bw,
        "--budget",
        "30",
        "--method",
        "sa",
        "--sa-per-variable",
        "3",
        "--initial-activation",
        "--no-intervals",
        "--json",
    ]);
    assert_eq!(o["best_variables"].as_object().unwrap().len(), 8);
    assert!(o["intervals"].is_null());
    let h = o["jump_height_m"].as_f64().unwrap();
    let broken = !o["best_run"]["limit_violations"]
        .as_array()
        .unwrap()
        .is_empty();
    let expect = -100.0 * (h - if broken { 0.10 } else { 0.0 });
    assert!(
        (o["best_score"].as_f64().unwrap() - expect).abs() < 1e-9,
        "{o}"
    );
    // Interrupted and resumed through the CLI: the same answer as in one go.
    let cp = dir.join("cp.json");
    let args = [
        "match",
        bw,
        "--method",
        "sa",
        "--sa-per-variable",
        "5",
        "--budget",
        "120",
        "--no-intervals",
        "--json",
    ];
    let whole = json(&args);
    let mut part = args.to_vec();
    part.extend(["--checkpoint", cp.to_str().unwrap(), "--stop-after", "60"]);
    let first = json(&part);
    assert_eq!(first["interrupted"], true);
    let mut rest = args.to_vec();
    rest.extend(["--resume", cp.to_str().unwrap()]);
    let resumed = json(&rest);
    assert_eq!(resumed["best_variables"], whole["best_variables"]);
    assert_eq!(resumed["best_score"], whole["best_score"]);
    // Errors: an unknown score term, a grid over the budget, a broken checkpoint.
    fails_with(&["match", bw, "--score", "hip_angle,elbow"], &["elbow"]);
    fails_with(
        &["match", bw, "--method", "grid", "--budget", "100"],
        &["grid has", "budget"],
    );
    std::fs::write(&cp, "{ not json").unwrap();
    fails_with(
        &["match", bw, "--resume", cp.to_str().unwrap()],
        &["cp.json", "checkpoint"],
    );
    fails_with(
        &[
            "match",
            scene_path("sj_50kg.ron").to_str().unwrap(),
            "--score",
            "hip_vy",
        ],
        &["`hip_vy` is scored but the scene has no measured value for it"],
    );
}

/// SIGKILL at a random moment of the run (three times), after the first checkpoint was
/// written: the file is always a whole checkpoint, and resuming from it ends exactly where an
/// uninterrupted run ends.
#[test]
fn killing_a_search_leaves_a_valid_checkpoint_to_resume_from() {
    let dir = scratch("kill");
    let bw = scene_path("sj_bw.ron");
    let bw = bw.to_str().unwrap();
    let cp = dir.join("cp.json");
    let args = [
        "match",
        bw,
        "--method",
        "sa",
        "--sa-per-variable",
        "10",
        "--budget",
        "400",
        "--checkpoint-every-s",
        "0",
        "--no-intervals",
        "--json",
    ];
    let started = std::time::Instant::now();
    let whole = json(&args);
    let whole_s = started.elapsed().as_secs_f64();
    // A random fraction of the run, different at every test run (printed to reproduce).
    let mut state = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .subsec_nanos() as u64
        | 1;
    let mut random = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    // Three kills inside the run. On a loaded machine a run can end before its kill (it may
    // be faster than the timed one); such an attempt is not counted, and at most 8 are made.
    let mut kills = 0;
    for attempt in 0..8 {
        if kills == 3 {
            break;
        }
        let _ = std::fs::remove_file(&cp);
        let mut child = Command::new(env!("CARGO_BIN_EXE_squatjump"))
            .args(args)
            .args(["--checkpoint", cp.to_str().unwrap()])
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        while !cp.exists() && t0.elapsed().as_secs_f64() < 60.0 {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        let to_first = t0.elapsed().as_secs_f64();
        // Within the first 30 % of the rest of the run: on the shared machine a run's length
        // varies by 2x with the load (0.6 once let a 9.4 s run finish before the kill).
        let delay = random() * 0.3 * (whole_s - to_first).max(0.0);
        std::thread::sleep(std::time::Duration::from_secs_f64(delay));
        let running = child.try_wait().unwrap().is_none();
        let _ = child.kill(); // SIGKILL: no chance to clean up
        let _ = child.wait();
        assert!(
            cp.exists(),
            "attempt {attempt}: no checkpoint {to_first:.3} s into the run"
        );
        if !running {
            println!(
                "attempt {attempt}: the search finished before the kill ({delay:.3} s after its \
                 first checkpoint; the timed run took {whole_s:.3} s): not counted"
            );
            continue;
        }
        kills += 1;
        let text = std::fs::read_to_string(&cp).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).expect("a whole checkpoint");
        let saved = v["points"].as_array().expect("points").len();
        println!(
            "attempt {attempt}: killed {:.3} s in ({delay:.3} s after the first checkpoint), \
             {saved} points saved",
            t0.elapsed().as_secs_f64()
        );
        let mut rest = args.to_vec();
        rest.extend(["--resume", cp.to_str().unwrap()]);
        let resumed = json(&rest);
        assert_eq!(resumed["best_variables"], whole["best_variables"]);
        assert_eq!(resumed["best_score"], whole["best_score"]);
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .collect();
        // A temporary file may remain only from the killed processes, never a partial cp.json.
        assert!(leftovers.len() <= attempt + 1);
    }
    assert_eq!(
        kills, 3,
        "only {kills} of 8 runs were killed before they finished"
    );
}

#[test]
fn loads_reports_the_documented_keys_and_resumes_per_load_checkpoints() {
    let dir = scratch("loads_cli");
    let bw = scene_path("sj_bw.ron");
    let ck = dir.join("ck");
    let base = [
        "loads",
        bw.to_str().unwrap(),
        "--loads",
        "0,20,30",
        "--budget",
        "48",
        "--threads",
        "2",
        "--json",
    ];
    let whole = json(&base);
    has_keys(
        &whole,
        &[
            "points",
            "b0_m",
            "b1_m_per_kg",
            "se_b0",
            "se_b1",
            "r2",
            "zero_height_load_kg",
            "zero_height_load_ci_kg",
            "no_takeoff_loads",
            "residuals_m",
            "t_b1",
        ],
    );
    let points = whole["points"].as_array().unwrap();
    assert_eq!(points.len(), 3);
    for p in points {
        has_keys(
            p,
            &[
                "load_kg",
                "jump_height_m",
                "timings",
                "limit_violations",
                "outcome",
            ],
        );
        assert!(p["timings"]["knee_onset_s"].is_f64());
    }
    assert!(whole["b1_m_per_kg"].as_f64().unwrap() < 0.0);
    assert_eq!(whole["zero_height_load_ci_kg"].as_array().unwrap().len(), 2);
    // Interrupted after 24 evaluations per load, then resumed from the directory: the same
    // study as the uninterrupted one.
    let mut first = base.to_vec();
    first.extend(["--checkpoint", ck.to_str().unwrap(), "--stop-after", "24"]);
    let part = json(&first);
    assert_eq!(part["interrupted"], true);
    for l in ["0", "20", "30"] {
        assert!(ck.join(format!("load_{l}kg.json")).exists(), "{l} kg");
    }
    let mut second = base.to_vec();
    second.extend(["--resume", ck.to_str().unwrap()]);
    let resumed = json(&second);
    assert_eq!(resumed["interrupted"], false);
    let pairs = whole["points"]
        .as_array()
        .unwrap()
        .iter()
        .zip(resumed["points"].as_array().unwrap());
    for (w, r) in pairs {
        // Everything but the wall time and the rollouts simulated (the resumed run answers
        // from the checkpoints).
        for k in [
            "load_kg",
            "jump_height_m",
            "timings",
            "limit_violations",
            "outcome",
            "best_score",
            "seed",
            "evaluations",
        ] {
            assert_eq!(w[k], r[k], "{k}");
        }
    }
    assert_eq!(resumed["b1_m_per_kg"], whole["b1_m_per_kg"]);
    // Bad loads are refused clearly.
    fails_with(
        &[
            "loads",
            bw.to_str().unwrap(),
            "--loads",
            "0,-5",
            "--budget",
            "8",
        ],
        &["-5", "load"],
    );
}

#[test]
fn one_rep_max_reports_the_documented_keys() {
    let s50 = scene_path("sj_50kg.ron");
    let v = json(&[
        "one-rep-max",
        s50.to_str().unwrap(),
        "--budget",
        "24",
        "--start-kg",
        "60",
        "--step-kg",
        "30",
        "--threads",
        "2",
        "--json",
    ]);
    has_keys(
        &v,
        &[
            "one_rep_max_kg",
            "timings",
            "final_angles_rad",
            "arrival",
            "lifted",
            "failed",
            "standing",
            "bounds",
        ],
    );
    let attempts: Vec<&serde_json::Value> = v["lifted"]
        .as_array()
        .unwrap()
        .iter()
        .chain(v["failed"].as_array().unwrap())
        .collect();
    assert!(!attempts.is_empty());
    for a in attempts {
        has_keys(
            a,
            &[
                "load_kg",
                "lifted",
                "budget",
                "evaluations",
                "outcome",
                "timings",
            ],
        );
        assert_eq!(a["budget"], 24);
        assert!(a["evaluations"].as_u64().unwrap() >= 24);
    }
    assert_eq!(v["failed"][0]["load_kg"], 60.0);
    assert!(v.get("first_lift").is_none(), "absent unless asked for");
    // Interrupted in its first load, then resumed from the checkpoint directory: the same
    // attempts as the uninterrupted run.
    let dir = scratch("one_rep_max_cli");
    let ck = dir.join("ck");
    let base = [
        "one-rep-max",
        s50.to_str().unwrap(),
        "--budget",
        "24",
        "--start-kg",
        "60",
        "--step-kg",
        "30",
        "--threads",
        "2",
        "--json",
    ];
    let mut first = base.to_vec();
    first.extend(["--checkpoint", ck.to_str().unwrap(), "--stop-after", "12"]);
    let part = json(&first);
    assert_eq!(part["interrupted"], true);
    assert!(ck.join("load_60kg.json").exists());
    let mut second = base.to_vec();
    second.extend(["--resume", ck.to_str().unwrap()]);
    let resumed = json(&second);
    assert_eq!(resumed["interrupted"], false);
    let strip = |v: &serde_json::Value| -> Vec<serde_json::Value> {
        let mut all: Vec<serde_json::Value> = Vec::new();
        for list in ["lifted", "failed"] {
            for a in v[list].as_array().unwrap() {
                let mut a = a.clone();
                a["wall_s"] = serde_json::Value::Null;
                a["rollouts"] = serde_json::Value::Null;
                all.push(a);
            }
        }
        all
    };
    assert_eq!(strip(&resumed), strip(&v));
    assert_eq!(resumed["one_rep_max_kg"], v["one_rep_max_kg"]);
    fails_with(
        &[
            "one-rep-max",
            s50.to_str().unwrap(),
            "--lift-ramp-s",
            "0.5,0.2",
        ],
        &["--lift-ramp-s"],
    );
}

/// `--first-lift`: each lifted load's search ends at its first lift, well inside its budget,
/// and the report says so (the key is absent without it).
#[test]
fn one_rep_max_first_lift_ends_each_lifted_load_at_its_first_lift() {
    let s50 = scene_path("sj_50kg.ron");
    let v = json(&[
        "one-rep-max",
        s50.to_str().unwrap(),
        "--posture",
        "--submaximal",
        "--sigma",
        "0.03",
        "--start-kg",
        "60",
        "--step-kg",
        "2",
        "--max-kg",
        "62",
        "--budget",
        "600",
        "--first-lift",
        "--threads",
        "2",
        "--json",
    ]);
    assert_eq!(v["first_lift"], true);
    assert_eq!(v["one_rep_max_kg"], 62.0, "{v}");
    for a in v["lifted"].as_array().unwrap() {
        let n = a["evaluations"].as_u64().unwrap();
        assert!(0 < n && n < 600, "{a}");
    }
}
