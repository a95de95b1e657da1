//! Overrides, the library against the binary, `compare`, contact switches, a measured GRF
//! curve and `bench`.

use super::{fails_with, json};
use crate::common;
use common::{scene_path, scratch, squatjump, stdout};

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
