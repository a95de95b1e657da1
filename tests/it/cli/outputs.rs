//! The run command's outputs: its JSON keys, its summary and its CSV.

use super::json;
use crate::common;
use common::{scene_path, scratch, squatjump, stderr, stdout};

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
