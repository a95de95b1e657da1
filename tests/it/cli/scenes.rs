//! Scenes found by name: the shipped scenes from any folder, a file on disk first.

use super::json;
use crate::common;
use common::{scene_path, scratch, stderr, stdout};
use std::path::Path;
use std::process::Command;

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
