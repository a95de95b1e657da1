//! Bad scenes and overrides fail with a clear error, and the common errors read exactly so.

use super::fails_with;
use crate::common;
use common::{scene_path, scratch, squatjump, stderr, stdout};
use std::path::Path;

fn broken(dir: &Path, name: &str, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(scene_path("sj_bw.ron")).unwrap();
    assert!(text.contains(from), "{from}");
    let path = dir.join(name);
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path.to_str().unwrap().to_string()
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
