//! Sweeps: a local run and the same sweep run as shards and merged give identical tables;
//! a shard killed mid-way and rerun completes with no duplicated or corrupt point; bad sweep
//! files and shard settings are refused with errors that name what is wrong.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{scene_path, scratch, squatjump, stderr};

fn ok(args: &[&str]) -> Output {
    let o = squatjump(args);
    assert!(
        o.status.success(),
        "squatjump {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Runs shard `shard` ("K/N") of the sweep file `sweep` into `out` on one thread.
fn shard(sweep: &str, out: &Path, which: &str) -> Output {
    ok(&[
        "sweep",
        sweep,
        "--out",
        out.to_str().unwrap(),
        "--shard",
        which,
        "--threads",
        "1",
    ])
}

/// Writes a sweep file into `dir`; `body` is everything after the scene line.
fn sweep_file(dir: &Path, name: &str, scene: &str, body: &str) -> PathBuf {
    let path = dir.join(name);
    let text = format!(
        "(\n    name: \"{name}\",\n    scene: \"{}\",\n{body}\n)\n",
        scene_path(scene).display()
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// 12 rollouts to toe-off: knee strength × knee onset (grid) × two draws of the thigh mass.
const RUN_SWEEP: &str = r#"    seed: 7,
    parameters: [
        (path: "subject.generators.strength.knee", values: List([0.9, 1.1])),
        (path: "activation.timing.knee.onset_s", values: Range(from: 0.0, to: 0.04, count: 3)),
        (path: "subject.thighs.mass_kg", values: Uniform(lo: 12.0, hi: 13.5)),
    ],
    draws: 2,
    action: Run(until: ToeOff),
    record: ["outcome", "jump_height_m", "toe_off_time_s", "peak_grf_n", "angles_toe_off_rad.knee"],"#;

/// Three small optimisations (CMA-ES, 24 + 24 evaluations each), seeded per point.
const SEARCH_SWEEP: &str = r#"    seed: 3,
    parameters: [
        (path: "subject.generators.strength.hip", values: List([0.9, 1.0, 1.1])),
    ],
    action: Optimize(method: Cmaes(population: 12), budget: 24),
    record: ["best_score", "jump_height_m", "best_variables.knee_ramp_s", "seed"],"#;

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn table(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&read(&dir.join("table.json"))).unwrap()
}

/// Point files in a results directory (temporary files left out).
fn point_files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir.join("points"))
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| !n.starts_with('.'))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn a_local_sweep_and_its_shards_merged_give_identical_tables() {
    let dir = scratch("sweep-identical");
    for (name, body, shards) in [
        ("runs.ron", RUN_SWEEP, 3),
        ("searches.ron", SEARCH_SWEEP, 2),
    ] {
        let sweep = sweep_file(&dir, name, "sj_bw.ron", body);
        let local = dir.join(format!("{name}-local"));
        let sharded = dir.join(format!("{name}-sharded"));
        let sweep_s = sweep.to_str().unwrap();
        ok(&[
            "sweep",
            sweep_s,
            "--out",
            local.to_str().unwrap(),
            "--threads",
            "2",
        ]);
        for k in 0..shards {
            shard(sweep_s, &sharded, &format!("{k}/{shards}"));
        }
        // A shard run does not merge: the merge is its own command.
        assert!(!sharded.join("table.csv").exists());
        ok(&["sweep-merge", sharded.to_str().unwrap()]);
        for f in ["table.csv", "table.json"] {
            assert_eq!(
                read(&local.join(f)),
                read(&sharded.join(f)),
                "{name}: {f} differs between the local run and {shards} shards"
            );
        }
        let t = table(&local);
        let rows = t["rows"].as_array().unwrap();
        assert!(rows.iter().all(|r| r["status"] == "ok"), "{t}");
        assert!(t["missing"].as_array().unwrap().is_empty());
        // The points differ (the parameters reach the scenes) ...
        let heights: Vec<f64> = rows
            .iter()
            .map(|r| r["record"][1].as_f64().unwrap())
            .collect();
        let spread = heights.iter().cloned().fold(f64::MIN, f64::max)
            - heights.iter().cloned().fold(f64::MAX, f64::min);
        assert!(spread > 1e-3, "{name}: jump heights {heights:?}");
        if name == "runs.ron" {
            assert_eq!(rows.len(), 12);
            // ... and each is the run the command line gives with the same overrides.
            for i in [0usize, 7, 11] {
                let p = rows[i]["parameters"].as_array().unwrap();
                let sets = [
                    format!("subject.generators.strength.knee={}", p[0]),
                    format!("activation.timing.knee.onset_s={}", p[1]),
                    format!("subject.thighs.mass_kg={:?}", p[2].as_f64().unwrap()),
                ];
                let mut args = vec!["run", sweep_s_scene(), "--json"];
                for s in &sets {
                    args.extend(["--set", s.as_str()]);
                }
                let o = squatjump(&args);
                let run: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
                assert_eq!(rows[i]["record"][1], run["jump_height_m"], "point {i}");
                assert_eq!(rows[i]["record"][2], run["toe_off_time_s"], "point {i}");
            }
            // The random draws come from the point, not the shard: two draws per grid cell
            // differ, and every mass lies in its range.
            let masses: Vec<f64> = rows
                .iter()
                .map(|r| r["parameters"][2].as_f64().unwrap())
                .collect();
            assert!(
                masses.iter().all(|m| (12.0..13.5).contains(m)),
                "{masses:?}"
            );
            assert_ne!(masses[0], masses[1]);
        } else {
            // Each point's search has its own seed, from the sweep seed and its index.
            let seeds: Vec<u64> = rows.iter().map(|r| r["seed"].as_u64().unwrap()).collect();
            assert!(seeds[0] != seeds[1] && seeds[1] != seeds[2], "{seeds:?}");
            assert_eq!(rows[1]["record"][3].as_u64(), Some(seeds[1]));
        }
    }
}

fn sweep_s_scene() -> &'static str {
    concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/sj_bw.ron")
}

/// A random number in [0, 1), different at every test run (printed to reproduce).
fn random() -> f64 {
    let mut s = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .subsec_nanos() as u64
        | 1;
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    (s >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn a_shard_killed_mid_way_and_rerun_completes_without_duplicated_or_corrupt_points() {
    let dir = scratch("sweep-kill");
    let body = r#"    parameters: [
        (path: "subject.generators.strength.ankle", values: Range(from: 3.0, to: 4.0, count: 6)),
        (path: "activation.timing.ankle.onset_s", values: List([0.0, 0.02, 0.04, 0.06])),
    ],
    action: Run(until: Landing),"#;
    let sweep = sweep_file(&dir, "kill.ron", "sj_bw.ron", body);
    let sweep_s = sweep.to_str().unwrap();
    let whole = dir.join("whole");
    let started = std::time::Instant::now();
    shard(sweep_s, &whole, "0/2");
    let whole_s = started.elapsed().as_secs_f64();
    shard(sweep_s, &whole, "1/2");
    ok(&["sweep-merge", whole.to_str().unwrap()]);

    let killed = dir.join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_squatjump"))
        .args([
            "sweep",
            sweep_s,
            "--out",
            killed.to_str().unwrap(),
            "--shard",
            "0/2",
        ])
        .args(["--threads", "1"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while point_files(&killed).is_empty() && t0.elapsed().as_secs_f64() < 60.0 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let to_first = t0.elapsed().as_secs_f64();
    let delay = random() * 0.5 * (whole_s - to_first).max(0.0);
    std::thread::sleep(std::time::Duration::from_secs_f64(delay));
    let running = child.try_wait().unwrap().is_none();
    let _ = child.kill(); // SIGKILL
    let _ = child.wait();
    let partial = point_files(&killed);
    println!(
        "killed {:.3} s in ({delay:.3} s after the first point; the shard takes {whole_s:.3} s): {} of 12 points written",
        t0.elapsed().as_secs_f64(),
        partial.len()
    );
    assert!(running, "the shard finished before the kill");
    assert!(
        !partial.is_empty() && partial.len() < 12,
        "not a partial state: {} points",
        partial.len()
    );
    // Every file there is whole (atomic writes): it parses and is one of shard 0's points.
    for f in &partial {
        let v: serde_json::Value =
            serde_json::from_str(&read(&killed.join("points").join(f))).expect("a whole file");
        assert_eq!(v["index"].as_u64().unwrap() % 2, 0, "{f}");
    }
    // Rerun the shard: it skips the points done and runs the rest; then the other shard.
    let o = shard(sweep_s, &killed, "0/2");
    let said = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        said.contains(&format!("{} skipped", partial.len())),
        "the rerun should skip the {} points done: {said}",
        partial.len()
    );
    shard(sweep_s, &killed, "1/2");
    ok(&["sweep-merge", killed.to_str().unwrap()]);
    let names = point_files(&killed);
    assert_eq!(names.len(), 24, "{names:?}");
    let t = table(&killed);
    let idx: Vec<u64> = t["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["index"].as_u64().unwrap())
        .collect();
    assert_eq!(
        idx,
        (0..24).collect::<Vec<u64>>(),
        "each point once, in order"
    );
    assert_eq!(
        read(&killed.join("table.csv")),
        read(&whole.join("table.csv"))
    );
    // Temporary files may remain only from the killed process.
    let pid = child.id().to_string();
    for e in std::fs::read_dir(killed.join("points")).unwrap().flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        if n.starts_with('.') {
            assert!(n.ends_with(&format!(".tmp-{pid}")), "stray {n}");
        }
    }
}

#[test]
fn merging_a_sweep_with_missing_points_fails_unless_allowed() {
    let dir = scratch("sweep-missing");
    let body = r#"    parameters: [(path: "activation.timing.hip.ramp_s", values: List([0.15, 0.2, 0.25, 0.3]))],
    action: Run(until: ToeOff),"#;
    let sweep = sweep_file(&dir, "m.ron", "sj_bw.ron", body);
    let out = dir.join("out");
    ok(&[
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--shard",
        "1/2",
    ]);
    let o = squatjump(&["sweep-merge", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("2 of 4 points missing") && e.contains("0, 2"),
        "{e}"
    );
    ok(&["sweep-merge", out.to_str().unwrap(), "--allow-missing"]);
    let t = table(&out);
    assert_eq!(t["missing"], serde_json::json!([0, 2]));
    assert_eq!(t["rows"][0]["status"], "missing");
    assert_eq!(t["rows"][1]["status"], "ok");
}

#[test]
fn bad_sweep_files_and_shards_are_refused_with_clear_errors() {
    let dir = scratch("sweep-bad");
    let good = r#"    parameters: [(path: "subject.thighs.mass_kg", values: List([12.0, 13.0]))],
    action: Run(until: ToeOff),"#;
    let cases: [(&str, String, &[&str]); 7] = [
        (
            "unknown field",
            format!("{good}\n    colour: \"red\","),
            &["unknown field", "colour", "unknown.ron:6:"],
        ),
        (
            "impossible value",
            r#"    parameters: [(path: "subject.thighs.mass_kg", values: List([12.0, -1.0]))],
    action: Run(until: ToeOff),"#
                .into(),
            &[
                "parameter `subject.thighs.mass_kg` = -1 (point 1)",
                "must be > 0",
            ],
        ),
        (
            "no such path",
            r#"    parameters: [(path: "subject.thighs.weight", values: List([12.0]))],
    action: Run(until: ToeOff),"#
                .into(),
            &["parameter `subject.thighs.weight`", "no field `weight`"],
        ),
        (
            "record",
            format!("{good}\n    record: [\"jump_hieght_m\"],"),
            &["record[0]", "jump_hieght_m", "jump_height_m"],
        ),
        (
            "range",
            r#"    parameters: [(path: "hold_s", values: Range(from: 0.05, to: 0.1, count: 1))],
    action: Run(until: ToeOff),"#
                .into(),
            &["parameters[0] `hold_s`", "count must be at least 2"],
        ),
        (
            "budget",
            r#"    parameters: [(path: "hold_s", values: List([0.05]))],
    action: Optimize(budget: 0),"#
                .into(),
            &["action.budget", "at least 1"],
        ),
        (
            "wrong type",
            r#"    parameters: [(path: "hold_s", values: List(["a"]))],
    action: Run(until: ToeOff),"#
                .into(),
            &["wrong type.ron:4:"],
        ),
    ];
    for (what, body, needles) in cases {
        let name = format!("{}.ron", what.split(' ').next().unwrap());
        let name = if what == "wrong type" {
            "wrong type.ron".to_string()
        } else {
            name
        };
        let sweep = sweep_file(&dir, &name, "sj_bw.ron", &body);
        let o = squatjump(&[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            dir.join("o").to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{what}: {}", stderr(&o));
        let e = stderr(&o);
        for n in needles {
            assert!(e.contains(n), "{what}: `{n}` not in: {e}");
        }
        assert!(e.contains(&name), "{what}: the file is not named: {e}");
        assert!(
            !dir.join("o").join("sweep.json").exists(),
            "{what}: wrote results"
        );
    }
    let sweep = sweep_file(&dir, "good.ron", "sj_bw.ron", good);
    let s = sweep.to_str().unwrap();
    let out = dir.join("o2");
    let out = out.to_str().unwrap();
    for (shard, needle) in [
        ("2/2", "K must be 0"),
        ("1", "expected K/N"),
        ("slurm", "SLURM_ARRAY_TASK_ID is not set"),
    ] {
        let o = squatjump(&["sweep", s, "--out", out, "--shard", shard]);
        assert_eq!(o.status.code(), Some(2), "{shard}");
        assert!(stderr(&o).contains(needle), "{shard}: {}", stderr(&o));
    }
    // Slurm's variables give the shard.
    let o = Command::new(env!("CARGO_BIN_EXE_squatjump"))
        .args(["sweep", s, "--out", out, "--shard", "slurm"])
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "2")
        .env("SLURM_ARRAY_TASK_MIN", "0")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        point_files(Path::new(out)),
        vec!["0000001.json".to_string()]
    );
    // A directory of another sweep is refused.
    let other = sweep_file(
        &dir,
        "other.ron",
        "sj_bw.ron",
        &good.replace("13.0", "13.5"),
    );
    let o = squatjump(&["sweep", other.to_str().unwrap(), "--out", out]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("another sweep"), "{}", stderr(&o));
}

#[test]
fn the_slurm_script_has_the_array_and_the_estimates() {
    let dir = scratch("sweep-script");
    let body = r#"    parameters: [(path: "subject.generators.strength.knee", values: Range(from: 0.8, to: 1.2, count: 5))],
    action: Optimize(budget: 100),"#;
    let sweep = sweep_file(&dir, "s.ron", "sj_bw.ron", body);
    let out = dir.join("results");
    let o = ok(&[
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--slurm-script",
        "--tasks",
        "3",
        "--cpus-per-task",
        "2",
    ]);
    let s = String::from_utf8(o.stdout).unwrap();
    assert!(s.starts_with("#!/bin/bash\n"), "{s}");
    for needle in [
        "#SBATCH --array=0-2\n",
        "#SBATCH --cpus-per-task=2\n",
        "--shard slurm",
        "sweep-merge",
    ] {
        assert!(s.contains(needle), "`{needle}` not in:\n{s}");
    }
    // The time limit is the estimate's: a task of 2 points on 2 CPUs runs one point's time,
    // 124 rollouts to toe-off (CMA-ES's budget and one generation) and one to landing.
    let line = |key: &str| {
        s.lines()
            .find(|l| l.starts_with(key))
            .unwrap_or_else(|| panic!("{key}:\n{s}"))
            .to_string()
    };
    let number_after = |key: &str, unit: &str| -> f64 {
        s.split(key)
            .nth(1)
            .and_then(|r| r.split(unit).next())
            .and_then(|x| x.trim().parse().ok())
            .unwrap_or_else(|| panic!("no `{key}` in:\n{s}"))
    };
    let toe_off_ms = number_after("one rollout to toe-off ", " ms");
    let landing_ms = number_after("one landing rollout ", " ms");
    assert!(
        toe_off_ms > 0.5 && toe_off_ms < 2000.0,
        "{toe_off_ms} ms per rollout"
    );
    assert!(
        landing_ms > toe_off_ms,
        "{landing_ms} ms to landing, {toe_off_ms} to toe-off"
    );
    let point_s = 124.0 * toe_off_ms * 1e-3 + landing_ms * 1e-3;
    let t = line("#SBATCH --time=");
    let hms: Vec<f64> = t["#SBATCH --time=".len()..]
        .split(':')
        .map(|x| x.parse().unwrap())
        .collect();
    let limit_s = hms[0] * 3600.0 + hms[1] * 60.0 + hms[2];
    let want = 2.0 * point_s + 300.0;
    assert!(
        limit_s >= want - 1.0 && limit_s <= want + 61.0,
        "--time {limit_s} s for a point of {point_s:.2} s (want 2 x that + 300 s, rounded up)"
    );
    let mem: u64 = line("#SBATCH --mem=")["#SBATCH --mem=".len()..]
        .trim_end_matches('M')
        .parse()
        .unwrap();
    assert!((256..=65536).contains(&mem), "{mem} MB");
    // It runs no point, but prepares DIR, where Slurm writes the tasks' logs.
    assert!(out.join("sweep.json").is_file());
    assert!(std::fs::read_dir(out.join("points"))
        .unwrap()
        .next()
        .is_none());
}

#[test]
fn a_search_point_killed_mid_search_resumes_from_its_checkpoint() {
    let dir = scratch("sweep-checkpoint");
    let body = r#"    parameters: [(path: "subject.generators.strength.knee", values: List([1.05]))],
    action: Optimize(method: Cmaes(population: 12), budget: 180),
    record: ["best_score", "best_variables", "evaluations"],"#;
    let sweep = sweep_file(&dir, "cp.ron", "sj_bw.ron", body);
    let sweep_s = sweep.to_str().unwrap();
    let whole = dir.join("whole");
    ok(&["sweep", sweep_s, "--out", whole.to_str().unwrap()]);
    let killed = dir.join("killed");
    let cp = killed.join("checkpoints").join("0000000.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_squatjump"))
        .args(["sweep", sweep_s, "--out", killed.to_str().unwrap()])
        .args(["--threads", "1", "--checkpoint-every-s", "0"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !cp.exists() && t0.elapsed().as_secs_f64() < 60.0 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    std::thread::sleep(std::time::Duration::from_secs_f64(0.3 * random()));
    let running = child.try_wait().unwrap().is_none();
    let _ = child.kill(); // SIGKILL
    let _ = child.wait();
    assert!(running, "the point finished before the kill");
    assert!(
        point_files(&killed).is_empty(),
        "the point was written before the kill"
    );
    let saved: serde_json::Value = serde_json::from_str(&read(&cp)).expect("a whole checkpoint");
    let n = saved["points"].as_array().unwrap().len();
    assert!(n > 0, "an empty checkpoint");
    ok(&[
        "sweep",
        sweep_s,
        "--out",
        killed.to_str().unwrap(),
        "--threads",
        "1",
    ]);
    let point: serde_json::Value =
        serde_json::from_str(&read(&killed.join("points").join("0000000.json"))).unwrap();
    assert_eq!(point["resumed_points"].as_u64(), Some(n as u64), "{point}");
    assert!(
        !cp.exists(),
        "the checkpoint is removed once the point is written"
    );
    assert_eq!(
        read(&killed.join("table.csv")),
        read(&whole.join("table.csv"))
    );
}

/// `record` accepts exactly the keys a point's result has: the list that validates `record`
/// ([`squatjump::sweep::plan::result_keys`]) is checked against the result of a real `run`
/// point, so a key added to the run summary cannot be left unrecordable.
#[test]
fn the_recordable_keys_of_a_run_point_are_the_keys_of_its_result() {
    let dir = scratch("sweep_keys");
    let path = sweep_file(
        &dir,
        "keys.ron",
        "sj_bw.ron",
        "    parameters: [(path: \"integration.dt_s\", values: List([0.0004]))],\n    action: Run(until: Landing),",
    );
    let plan = squatjump::sweep::plan::Plan::load(&path).expect("the sweep loads");
    let result = squatjump::sweep::exec::run_point(&plan, &plan.points[0], None).unwrap();
    let mut got: Vec<&str> = result
        .as_object()
        .expect("a JSON object")
        .keys()
        .map(|k| k.as_str())
        .collect();
    got.sort();
    // `diverged_at` is written only for a run that diverged, `measured_as` only with a
    // scene `measurement`.
    let mut want: Vec<&str> = squatjump::sweep::plan::result_keys(&plan.file.action)
        .iter()
        .copied()
        .filter(|k| *k != "diverged_at" && *k != "measured_as")
        .collect();
    want.sort();
    assert_eq!(got, want);
}

/// A `OneRepMax` point is `one-rep-max --json` of the point scene with the point's seed on
/// one thread (wall times aside); the knee angle it sweeps is the scene's `half_squat`,
/// which bounds the posture mode's searched knee; and every key of its result is recordable.
#[test]
fn a_one_rep_max_point_is_the_command_on_the_point_scene() {
    let dir = scratch("sweep_one_rep_max");
    let path = sweep_file(
        &dir,
        "lift.ron",
        "half_squat.ron",
        "    parameters: [(path: \"half_squat.knee_deg\", values: List([100.0]))],\n    \
         action: OneRepMax(method: Cmaes(population: 8), budget: 8, posture: true, \
         submaximal: Some(0.5), start_kg: 0.0, step_kg: 20.0, max_kg: 20.0, \
         resolution_kg: 10.0),",
    );
    let plan = squatjump::sweep::plan::Plan::load(&path).expect("the sweep loads");
    let point = &plan.points[0];
    let got = squatjump::sweep::exec::run_point(&plan, point, None).unwrap();
    let scene = scene_path("half_squat.ron");
    let seed = point.seed.to_string();
    let o = ok(&[
        "one-rep-max",
        scene.to_str().unwrap(),
        "--set",
        "half_squat.knee_deg=100.0",
        "--posture",
        "--submaximal",
        "--plateau-min",
        "0.5",
        "--population",
        "8",
        "--budget",
        "8",
        "--start-kg",
        "0",
        "--step-kg",
        "20",
        "--max-kg",
        "20",
        "--resolution-kg",
        "10",
        "--seed",
        &seed,
        "--threads",
        "1",
        "--json",
    ]);
    let mut want: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    squatjump::sweep::exec::strip_timings(&mut want);
    assert_eq!(got, want);
    // The searched knee lies within the point's half squat, 100 ± 5 deg.
    let attempts = got["lifted"]
        .as_array()
        .unwrap()
        .iter()
        .chain(got["failed"].as_array().unwrap());
    let mut n = 0;
    for a in attempts {
        let knee = a["timings"]["start_knee_rad"]
            .as_f64()
            .unwrap()
            .to_degrees();
        assert!((95.0..=105.0).contains(&knee), "knee {knee} deg");
        n += 1;
    }
    assert!(n >= 1, "no load searched: {got}");
    // Every key of the result is recordable, and every recordable key is in it
    // (`start_posture_deg` is left out of a report without a lift).
    let mut keys: Vec<&str> = got
        .as_object()
        .unwrap()
        .keys()
        .map(|k| k.as_str())
        .collect();
    keys.sort();
    let mut recordable: Vec<&str> = squatjump::sweep::plan::result_keys(&plan.file.action)
        .iter()
        .copied()
        .filter(|k| got.get(*k).is_some() || *k != "start_posture_deg")
        .collect();
    recordable.sort();
    assert_eq!(keys, recordable);
}

/// A `OneRepMax` action with an impossible setting is refused by the name of the setting,
/// before any point runs.
#[test]
fn a_one_rep_max_sweep_with_an_impossible_setting_is_refused_by_name() {
    let dir = scratch("sweep_one_rep_max_bad");
    for (setting, field) in [
        ("submaximal: Some(1.5)", "submaximal"),
        ("step_kg: 0.0", "step_kg"),
        ("max_kg: -1.0", "max_kg"),
        ("end_s: 0.0", "end_s"),
        ("budget: 0", "budget"),
    ] {
        let budget = if setting.starts_with("budget") {
            ""
        } else {
            "budget: 8, "
        };
        let path = sweep_file(
            &dir,
            "bad.ron",
            "half_squat.ron",
            &format!(
                "    parameters: [(path: \"half_squat.knee_deg\", values: List([90.0]))],\n    \
                 action: OneRepMax({budget}{setting}),"
            ),
        );
        let o = squatjump(&["sweep", path.to_str().unwrap(), "--check"]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{setting}: {e}");
        assert!(e.contains(field) && e.contains("bad.ron"), "{setting}: {e}");
    }
}
