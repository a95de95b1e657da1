//! End-to-end tests through the `squatjump` binary: outputs, overrides and bad input.

use crate::common;

use std::path::Path;
use std::process::Command;

use common::{scene_path, scratch, squatjump, stderr, stdout};

fn json(args: &[&str]) -> serde_json::Value {
    let o = squatjump(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_str(&stdout(&o)).expect("JSON")
}

#[test]
fn run_json_has_exactly_the_documented_keys() {
    let bw = scene_path("sj_bw.ron");
    let v = json(&["run", bw.to_str().unwrap(), "--json"]);
    let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    keys.sort();
    let mut expect = vec![
        "outcome",
        "landing",
        "activation_clock",
        "hold_s",
        "jump_height_m",
        "com_vy_toe_off_m_s",
        "toe_off_time_s",
        "angles_toe_off_rad",
        "hip_vy_toe_off_m_s",
        "barbell_vy_toe_off_m_s",
        "propulsive_time_s",
        "peak_grf_n",
        "time_of_peak_grf_before_toe_off_s",
        "grf_rmse_n",
        "peak_torque_nm",
        "peak_power_w",
        "peak_omega_rad_s",
        "limit_violations",
        "total_mass_kg",
        "steps",
    ];
    expect.sort();
    assert_eq!(keys, expect);
    assert_eq!(v["outcome"], "jumped");
    assert!(v["barbell_vy_toe_off_m_s"].is_null(), "no barbell in SJbw");
    assert!(
        v["grf_rmse_n"].is_null(),
        "no measured curve in the shipped scenes"
    );
    let h = v["jump_height_m"].as_f64().unwrap();
    let vy = v["com_vy_toe_off_m_s"].as_f64().unwrap();
    assert!((h - vy * vy / (2.0 * 9.807)).abs() < 1e-12);
    assert!((v["total_mass_kg"].as_f64().unwrap() - 62.69).abs() < 1e-9);
    for k in ["hip", "knee", "ankle"] {
        assert!(v["angles_toe_off_rad"][k].is_f64());
        assert!(v["peak_torque_nm"][k].as_f64().unwrap() > 0.0);
    }
    // The peak angular velocities are the record's largest over the push-off (after the
    // hold, to the toe-off row).
    let dir = scratch("run_json_peak_omega");
    let csv = dir.join("r.csv");
    let o = squatjump(&["run", bw.to_str().unwrap(), "--csv", csv.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (hold, toe_off) = (
        v["hold_s"].as_f64().unwrap(),
        v["toe_off_time_s"].as_f64().unwrap(),
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .filter(|r: &Vec<f64>| r[0] > hold + 1e-12 && r[0] <= toe_off + 1e-12)
        .collect();
    for k in ["hip", "knee", "ankle"] {
        let c = col(&format!("{k}_omega"));
        let peak = rows.iter().map(|r| r[c]).fold(f64::MIN, f64::max);
        let reported = v["peak_omega_rad_s"][k].as_f64().unwrap();
        assert!(
            (peak - reported).abs() < 1e-9 * peak.abs().max(1.0),
            "{k}: {peak} vs {reported}"
        );
    }
    let loaded = json(&["run", scene_path("sj_25kg.ron").to_str().unwrap(), "--json"]);
    assert!(loaded["barbell_vy_toe_off_m_s"].is_f64());
}

#[test]
fn human_summary_shows_measured_values() {
    let o = squatjump(&["run", scene_path("sj_bw.ron").to_str().unwrap()]);
    assert!(o.status.success());
    let s = stdout(&o);
    assert!(s.contains("outcome: jumped"), "{s}");
    assert!(s.contains("0.239"), "measured jump height shown: {s}");
    assert!(s.contains("1450"), "measured peak GRF shown: {s}");
    assert!(s.contains("activation clock start"), "{s}");
}

#[test]
fn csv_has_the_documented_columns_and_one_row_per_step() {
    let dir = scratch("csv");
    let path = dir.join("bw.csv");
    let v = json(&[
        "run",
        scene_path("sj_25kg.ron").to_str().unwrap(),
        "--json",
        "--csv",
        path.to_str().unwrap(),
    ]);
    let mut r = csv::Reader::from_path(&path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, squatjump::output::CSV_COLUMNS.to_vec());
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len() as u64, v["steps"].as_u64().unwrap());
    let t0: f64 = rows[0][0].parse().unwrap();
    assert!((t0 - 0.0004).abs() < 1e-12);
    let vy: f64 = rows[0][23].parse().unwrap();
    assert!(vy.is_finite(), "barbell_vy present with a barbell");
    // Beside it, the settings that made it and the summary.
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("bw.csv.json")).unwrap()).unwrap();
    assert_eq!(side["activation_clock"], "start");
    assert_eq!(side["hold_s"], 0.075);
    assert_eq!(side["scene"]["integration"]["dt_s"], 0.0004);
    assert_eq!(side["summary"], v);
    // No stray temporary file is left behind.
    let entries: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(entries.len(), 2);
}

#[test]
fn overrides_equal_editing_the_scene() {
    let dir = scratch("overrides");
    let bw = scene_path("sj_bw.ron");
    let text = std::fs::read_to_string(&bw).unwrap();
    let edited = text
        .replace("dt_s: 0.0004", "dt_s: 0.001")
        .replace("(ramp_s: 0.153,", "(ramp_s: 0.090,");
    assert_ne!(edited, text);
    let path = dir.join("edited.ron");
    std::fs::write(&path, edited).unwrap();
    std::fs::copy(
        scene_path("subject_athlete.ron"),
        dir.join("subject_athlete.ron"),
    )
    .unwrap();
    let by_file = json(&["run", path.to_str().unwrap(), "--json"]);
    let by_flags = json(&[
        "run",
        bw.to_str().unwrap(),
        "--json",
        "--dt",
        "0.001",
        "--set",
        "activation.timing.hip.ramp_s=0.090",
    ]);
    assert_eq!(by_file, by_flags);
    // --model and --load change the result; --load 25 on SJbw gives a barbell.
    let a = json(&["run", bw.to_str().unwrap(), "--json", "--model", "a"]);
    assert_ne!(a["jump_height_m"], by_flags["jump_height_m"]);
    let l = json(&["run", bw.to_str().unwrap(), "--json", "--load", "25"]);
    assert!((l["total_mass_kg"].as_f64().unwrap() - 87.69).abs() < 1e-9);
    assert!(l["barbell_vy_toe_off_m_s"].is_f64());
    let c = json(&["run", bw.to_str().unwrap(), "--json", "--contact", "soft"]);
    assert_ne!(c["peak_grf_n"], by_flags["peak_grf_n"]);
    let e = json(&[
        "run",
        bw.to_str().unwrap(),
        "--json",
        "--set",
        "contact_settings.soft=Soft(natural_frequency_hz: 20.0, damping_ratio: 1.0)",
        "--set",
        "contact=\"soft\"",
    ]);
    assert_eq!(e, c);
}

/// A broken copy of SJbw: `from` replaced by `to` in the scene text.
fn broken(dir: &Path, name: &str, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(scene_path("sj_bw.ron")).unwrap();
    assert!(text.contains(from), "{from}");
    let path = dir.join(name);
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path.to_str().unwrap().to_string()
}

fn fails_with(args: &[&str], needles: &[&str]) {
    let o = squatjump(args);
    let err = stderr(&o);
    assert!(!o.status.success(), "{args:?} should fail");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: expected `{n}` in: {err}");
    }
    assert!(stdout(&o).is_empty(), "nothing printed on stdout on error");
}

#[test]
fn bad_scenes_fail_with_a_clear_error_and_no_panic() {
    let dir = scratch("bad");
    std::fs::copy(
        scene_path("subject_athlete.ron"),
        dir.join("subject_athlete.ron"),
    )
    .unwrap();
    // The line of `hold_s` in the shipped scene, where the broken copies break.
    let text = std::fs::read_to_string(scene_path("sj_bw.ron")).unwrap();
    let line = 1 + text
        .lines()
        .position(|l| l.contains("hold_s: 0.075"))
        .unwrap();
    let syntax_at = format!("syntax.ron:{line}:");
    let unknown_at = format!("unknown.ron:{line}:");
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            broken(&dir, "syntax.ron", "hold_s: 0.075,", "hold_s: 0.075,,"),
            vec![&syntax_at],
        ),
        (
            broken(
                &dir,
                "unknown.ron",
                "hold_s: 0.075,",
                "hold_s: 0.075, hold_time: 1.0,",
            ),
            vec![&unknown_at, "hold_time"],
        ),
        (
            broken(&dir, "dt.ron", "dt_s: 0.0004", "dt_s: -0.001"),
            vec!["dt.ron", "integration.dt_s", "> 0"],
        ),
        (
            broken(&dir, "nan.ron", "hold_s: 0.075", "hold_s: NaN"),
            vec!["nan.ron", "hold_s", "finite"],
        ),
        (
            broken(&dir, "ramp.ron", "(ramp_s: 0.153,", "(ramp_s: 0.0,"),
            vec!["activation.timing.hip.ramp_s"],
        ),
        (
            broken(&dir, "angle.ron", "knee: 1.55", "knee: 3.5"),
            vec!["start_posture.knee"],
        ),
        (
            broken(&dir, "ankle.ron", "ankle: -0.49", "ankle: -0.9"),
            vec!["start_posture.ankle"],
        ),
        (
            broken(
                &dir,
                "contact.ron",
                "contact: \"rigid\"",
                "contact: \"jelly\"",
            ),
            vec!["contact", "jelly"],
        ),
        (
            broken(&dir, "type.ron", "friction: 1.0", "friction: \"high\""),
            vec!["type.ron:"],
        ),
        (
            broken(
                &dir,
                "nosubject.ron",
                "File(\"subject_athlete.ron\")",
                "File(\"nobody.ron\")",
            ),
            vec!["nobody.ron"],
        ),
        (
            dir.join("missing.ron").to_str().unwrap().to_string(),
            vec!["missing.ron", "No such file"],
        ),
    ];
    for (path, needles) in &cases {
        fails_with(&["run", path], needles);
    }
    // A broken subject file is named with its own line.
    let subj = std::fs::read_to_string(scene_path("subject_athlete.ron")).unwrap();
    let bad = dir.join("badsubject");
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::write(
        bad.join("subject_athlete.ron"),
        subj.replacen("mass_kg: 12.67", "mass_kg: -12.67", 1),
    )
    .unwrap();
    std::fs::copy(scene_path("sj_bw.ron"), bad.join("sj_bw.ron")).unwrap();
    fails_with(
        &["run", bad.join("sj_bw.ron").to_str().unwrap()],
        &["subject_athlete.ron", "subject.thighs.mass_kg", "> 0"],
    );
}

#[test]
fn bad_overrides_fail_with_a_clear_error() {
    let bw = scene_path("sj_bw.ron");
    let bw = bw.to_str().unwrap();
    fails_with(
        &["run", bw, "--set", "integration.dtt=0.001"],
        &["no field `dtt`"],
    );
    fails_with(&["run", bw, "--set", "integration.dt_s"], &["PATH=VALUE"]);
    fails_with(
        &["run", bw, "--set", "integration.dt_s=abc"],
        &["value `abc`"],
    );
    fails_with(&["run", bw, "--dt", "0"], &["integration.dt_s"]);
    fails_with(&["run", bw, "--contact", "jelly"], &["jelly", "rigid"]);
    fails_with(&["run", bw, "--load=-5"], &["--load"]);
    fails_with(&["run", bw, "--dt", "NaN"], &["integration.dt_s", "finite"]);
}

/// The whole of stderr of a failing command.
fn error_of(args: &[&str]) -> String {
    let o = squatjump(args);
    assert!(!o.status.success(), "{args:?} should fail");
    assert!(stdout(&o).is_empty(), "nothing printed on stdout on error");
    stderr(&o)
}

#[test]
fn the_common_errors_read_exactly_so() {
    let dir = scratch("messages");
    std::fs::copy(
        scene_path("subject_athlete.ron"),
        dir.join("subject_athlete.ron"),
    )
    .unwrap();
    let bw = scene_path("sj_bw.ron");
    let bw = bw.to_str().unwrap();
    let not_found = std::io::Error::from_raw_os_error(2).to_string();

    // A missing file: named once, with the operating system's reason once.
    let missing = dir.join("missing.ron");
    let missing = missing.to_str().unwrap();
    assert_eq!(
        error_of(&["run", missing]),
        format!("error: {missing}: {not_found}\n")
    );
    // A missing subject file: the scene that names it, and the file as resolved.
    let nobody = broken(
        &dir,
        "nosubject.ron",
        "File(\"subject_athlete.ron\")",
        "File(\"nobody.ron\")",
    );
    assert_eq!(
        error_of(&["run", &nobody]),
        format!(
            "error: {nobody}: subject: cannot read the subject file `{}`: {not_found}\n",
            dir.join("nobody.ron").display()
        )
    );
    // Malformed RON: file, line and column of the fault.
    let text = std::fs::read_to_string(scene_path("sj_bw.ron")).unwrap();
    let (line, col) = text
        .lines()
        .enumerate()
        .find_map(|(i, l)| l.find("hold_s: 0.075,").map(|c| (i + 1, c + 1)))
        .unwrap();
    let syntax = broken(&dir, "syntax.ron", "hold_s: 0.075,", "hold_s: 0.075,,");
    let second_comma = col + "hold_s: 0.075,".len();
    assert_eq!(
        error_of(&["run", &syntax]),
        format!("error: {syntax}:{line}:{second_comma}: Expected identifier\n")
    );
    // An unknown field, in the words of the file (no internal type names).
    let unknown = broken(
        &dir,
        "unknown.ron",
        "hold_s: 0.075,",
        "hold_s: 0.075, hold_time: 1.0,",
    );
    let e = error_of(&["run", &unknown]);
    let at = col + "hold_s: 0.075, ".len();
    assert!(
        e.starts_with(&format!(
            "error: {unknown}:{line}:{at}: unknown field `hold_time` in the scene, expected one of \
             `name`, `subject`,"
        )),
        "{e}"
    );
    // An impossible value in the file: file, field, what is wrong.
    let dt = broken(&dir, "dt.ron", "dt_s: 0.0004", "dt_s: -0.001");
    assert_eq!(
        error_of(&["run", &dt]),
        format!("error: {dt}: integration.dt_s: must be > 0, got -0.001\n")
    );
    // Overrides: the override itself is named.
    for (args, message) in [
        (
            vec!["--set", "subject.thighs.mass_kg=-1"],
            "override `--set subject.thighs.mass_kg=-1`: subject.thighs.mass_kg: must be > 0, \
             got -1",
        ),
        (
            vec!["--dt", "0"],
            "override `--dt 0`: integration.dt_s: must be > 0, got 0",
        ),
        (
            vec!["--set", "hold_s=-1"],
            "override `--set hold_s=-1`: hold_s: must lie in [0, 10], got -1",
        ),
        (
            vec!["--set", "integration.dtt=0.001"],
            "override `--set integration.dtt=0.001`: no field `dtt` in `integration`",
        ),
        (
            vec!["--set", "integration.dt_s"],
            "override `--set integration.dt_s`: expected PATH=VALUE",
        ),
        (
            vec!["--set", "activation.clock=release"],
            "override `--set activation.clock=release`: value `release`: not a RON value (a \
             number needs digits, a string double quotes, an enum variant its capitalised name, \
             e.g. `Release`)",
        ),
        (
            vec!["--set", "torque_model=C"],
            "override `--set torque_model=C`: unknown variant `C`, expected `A` or `B`",
        ),
        (
            vec!["--contact", "jelly"],
            "override `--contact jelly`: no contact setting of that name; this scene has: \
             compliant-plate, hunt-crossley, rapier-default, rigid, soft",
        ),
    ] {
        let mut all = vec!["run", bw];
        all.extend(args);
        assert_eq!(error_of(&all), format!("error: {message}\n"), "{all:?}");
    }
    // Of several overrides, the first that makes the scene impossible is named.
    assert_eq!(
        error_of(&[
            "run",
            bw,
            "--set",
            "integration.end_s=0.5",
            "--set",
            "integration.dt_s=0.02",
            "--set",
            "hold_s=-1",
        ]),
        "error: override `--set integration.dt_s=0.02`: integration.dt_s: must be at most \
         0.01 s, got 0.02\n"
    );
}

#[test]
fn stepping_from_code_gives_the_toe_off_and_jump_height_of_run() {
    // The quick start of src/lib.rs, against the binary.
    use squatjump::rollout::Rollout;
    let bw = scene_path("sj_bw.ron");
    let v = json(&["run", bw.to_str().unwrap(), "--json"]);
    let scene = squatjump::load_scene(&bw, &[]).unwrap();
    let model = squatjump::Model::build(&scene);
    let mut rollout = Rollout::new(&model, squatjump::RolloutOptions::default());
    let mut toe_off = None;
    loop {
        let running = rollout.step();
        if toe_off.is_none() {
            toe_off = rollout.toe_off().copied();
        }
        if !running {
            break;
        }
    }
    let toe_off = toe_off.expect("SJbw jumps");
    let h = toe_off.com_v[1].powi(2) / (2.0 * scene.gravity_m_s2);
    assert_eq!(v["toe_off_time_s"].as_f64(), Some(toe_off.t));
    assert_eq!(v["jump_height_m"].as_f64(), Some(h));
    assert_eq!(v["steps"].as_u64(), Some(rollout.steps() as u64));
    // Independently: toe-off is the first row after the hold under the 10 N threshold.
    let first = rollout
        .record()
        .iter()
        .zip(&rollout.record()[1..])
        .find(|(before, s)| before.t >= scene.hold_s - 1e-12 && s.grf_y < 10.0)
        .map(|(_, s)| s.t);
    assert_eq!(first, Some(toe_off.t));
}

#[test]
fn compare_runs_each_setting_as_run_would() {
    let bw = scene_path("sj_bw.ron");
    let bw = bw.to_str().unwrap();
    let v = json(&[
        "compare",
        bw,
        "--contact",
        "rigid,compliant-plate",
        "--json",
    ]);
    let runs = v.as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for (r, name) in runs.iter().zip(["rigid", "compliant-plate"]) {
        assert_eq!(r["contact"], name);
        let mut alone = json(&["run", bw, "--json", "--contact", name]);
        alone["contact"] = serde_json::Value::String(name.into());
        assert_eq!(r, &alone, "{name}");
    }
    let table = squatjump(&["compare", bw, "--contact", "rigid,soft"]);
    assert!(table.status.success());
    let text = stdout(&table);
    assert!(text.contains("rigid") && text.contains("soft") && text.contains("measured"));
    fails_with(&["compare", bw, "--contact", "rigid,jelly"], &["jelly"]);
}

#[test]
fn switching_contact_on_the_command_line_equals_editing_the_scene() {
    let dir = scratch("contact_edit");
    std::fs::copy(
        scene_path("subject_athlete.ron"),
        dir.join("subject_athlete.ron"),
    )
    .unwrap();
    let text = std::fs::read_to_string(scene_path("sj_25kg.ron")).unwrap();
    for name in ["compliant-plate", "soft", "rapier-default"] {
        let path = dir.join(format!("{name}.ron"));
        let edited = text.replace("contact: \"rigid\"", &format!("contact: \"{name}\""));
        assert_ne!(edited, text);
        std::fs::write(&path, edited).unwrap();
        let by_file = json(&["run", path.to_str().unwrap(), "--json"]);
        let by_flag = json(&[
            "run",
            scene_path("sj_25kg.ron").to_str().unwrap(),
            "--json",
            "--contact",
            name,
        ]);
        assert_eq!(by_file, by_flag, "{name}");
    }
}

#[test]
fn a_measured_grf_curve_is_scored_and_a_broken_one_rejected() {
    let dir = scratch("measured_grf");
    std::fs::copy(
        scene_path("subject_athlete.ron"),
        dir.join("subject_athlete.ron"),
    )
    .unwrap();
    let text = std::fs::read_to_string(scene_path("sj_bw.ron")).unwrap();
    let scene = dir.join("with_curve.ron");
    std::fs::write(
        &scene,
        text.replace("measured_grf: None", "measured_grf: Some(\"grf.csv\")"),
    )
    .unwrap();
    // A flat curve at body weight over the last 0.1 s before toe-off.
    let w = 62.69 * 9.807;
    let mut csv = String::from("t,grf_y\n");
    for i in 0..=100 {
        csv.push_str(&format!("{},{w}\n", -0.1 + i as f64 * 0.001));
    }
    std::fs::write(dir.join("grf.csv"), &csv).unwrap();
    let v = json(&["run", scene.to_str().unwrap(), "--json"]);
    let rmse = v["grf_rmse_n"].as_f64().expect("an RMSE");
    assert!(rmse > 100.0, "the push-off is far from body weight: {rmse}");
    let human = stdout(&squatjump(&["run", scene.to_str().unwrap()]));
    assert!(human.contains("GRF RMSE"), "{human}");
    std::fs::write(dir.join("grf.csv"), "t,grf_y\n-0.1,600\n-0.05,abc\n").unwrap();
    fails_with(&["run", scene.to_str().unwrap()], &["grf.csv:3:", "grf_y"]);
    std::fs::write(dir.join("grf.csv"), "time,force\n-0.1,600\n").unwrap();
    fails_with(
        &["run", scene.to_str().unwrap()],
        &["grf.csv:1:", "no column `t`"],
    );
    std::fs::remove_file(dir.join("grf.csv")).unwrap();
    fails_with(&["run", scene.to_str().unwrap()], &["grf.csv"]);
}

#[test]
fn bench_reports_throughput_keys() {
    let v = json(&[
        "bench",
        scene_path("sj_25kg.ron").to_str().unwrap(),
        "--rollouts",
        "6",
        "--threads",
        "2",
        "--json",
    ]);
    for k in [
        "rollouts",
        "threads",
        "wall_s",
        "rollouts_per_s",
        "steps_per_s",
        "us_per_step",
        "sim_s_per_wall_s",
        "median_rollout_ms",
    ] {
        assert!(v[k].is_number(), "{k}: {v}");
    }
    assert_eq!(v["rollouts"], 6);
    assert_eq!(v["threads"], 2);
    fails_with(
        &[
            "bench",
            scene_path("sj_25kg.ron").to_str().unwrap(),
            "--rollouts",
            "0",
        ],
        &["--rollouts"],
    );
}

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

fn keys(v: &serde_json::Value) -> Vec<String> {
    v.as_object().unwrap().keys().cloned().collect()
}

fn has_keys(v: &serde_json::Value, want: &[&str]) {
    let k = keys(v);
    for w in want {
        assert!(k.iter().any(|x| x == w), "no key {w} in {k:?}");
    }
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

/// Runs the binary in a folder with no `scenes/` in it.
fn squatjump_in(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_squatjump"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run squatjump")
}

#[test]
fn run_with_no_scene_runs_the_shipped_sj_bw_from_any_folder() {
    let dir = scratch("shipped-default");
    let o = squatjump_in(&dir, &["run", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let shipped: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let bw = scene_path("sj_bw.ron");
    assert_eq!(shipped, json(&["run", bw.to_str().unwrap(), "--json"]));
}

#[test]
fn a_shipped_scene_runs_by_name_and_a_file_on_disk_wins() {
    let dir = scratch("shipped-by-name");
    let disk = json(&["run", scene_path("sj_50kg.ron").to_str().unwrap(), "--json"]);
    for name in ["sj_50kg", "sj_50kg.ron", "scenes/sj_50kg.ron"] {
        let o = squatjump_in(&dir, &["run", name, "--json"]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(v, disk, "{name}");
    }
    // A file of that name in the folder is run instead of the shipped scene.
    let text = std::fs::read_to_string(scene_path("sj_50kg.ron")).unwrap();
    std::fs::copy(
        scene_path("subject_athlete.ron"),
        dir.join("subject_athlete.ron"),
    )
    .unwrap();
    std::fs::write(
        dir.join("sj_50kg.ron"),
        text.replacen("hold_s: 0.075,", "hold_s: -1.0,", 1),
    )
    .unwrap();
    let o = squatjump_in(&dir, &["run", "sj_50kg.ron"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("sj_50kg.ron: hold_s"), "{}", stderr(&o));
    // Errors in a shipped scene's overrides name the override, as for a file.
    let o = squatjump_in(&dir, &["run", "sj_bw", "--set", "hold_s=-1"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        "error: override `--set hold_s=-1`: hold_s: must lie in [0, 10], got -1\n"
    );
}

#[test]
fn an_unknown_scene_name_lists_the_shipped_scenes() {
    let dir = scratch("shipped-unknown");
    let o = squatjump_in(&dir, &["run", "sj_75kg"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(stdout(&o).is_empty());
    assert!(e.starts_with("error: sj_75kg: "), "{e}");
    assert!(
        e.contains("sj_bw, sj_bw_model_a, sj_25kg, sj_50kg"),
        "the shipped names are listed: {e}"
    );
    // Every command that takes a scene finds a shipped one by name.
    let o = squatjump_in(
        &dir,
        &["bench", "sj_bw", "--rollouts", "2", "--threads", "1"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
}
