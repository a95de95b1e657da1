//! Honest outcomes (no jump that did not happen): impossible thresholds and absurd
//! magnitudes are refused with their range, through the CLI and the library.

mod common;

use common::{scene_path, sets};
use squatjump::scene::ranges;

fn run_with(set: &str) -> std::process::Output {
    let bw = scene_path("sj_bw.ron");
    common::squatjump(&["run", bw.to_str().unwrap(), "--set", set])
}

/// `--set subject.shanks.length_m=1e308` ran and reported `jumped` with 0.000 m: now it is
/// bad input (exit 2) whose message names the field and the range.
#[test]
fn an_absurd_segment_length_is_refused_with_its_range() {
    let out = run_with("subject.shanks.length_m=1e308");
    assert_eq!(out.status.code(), Some(2));
    let err = common::stderr(&out);
    assert!(err.contains("subject.shanks.length_m"), "{err}");
    assert!(err.contains("1e308 m"), "{err}");
    assert!(err.contains("0.05-2.5 m"), "{err}");
    assert!(common::stdout(&out).is_empty());
}

/// A toe-off threshold the static hold would trip (800 N against 615 N of weight) reported
/// `jumped` with h 0.000: now it is refused, naming the weight on the plate.
#[test]
fn a_threshold_the_static_hold_would_trip_is_refused() {
    let out = run_with("toe_off_threshold_n=800.0");
    assert_eq!(out.status.code(), Some(2));
    let err = common::stderr(&out);
    assert!(err.contains("toe_off_threshold_n"), "{err}");
    assert!(err.contains("614.8 N"), "{err}");
    // Just below the weight is still a valid (if odd) threshold: the range is the hold's.
    let sc = common::scene("sj_bw.ron", &[]);
    let weight = sc.total_mass_kg() * sc.gravity_m_s2;
    assert!(squatjump::load_scene(
        &scene_path("sj_bw.ron"),
        &sets(&[&format!("toe_off_threshold_n={:?}", weight - 1.0)])
    )
    .is_ok());
    assert!(squatjump::load_scene(
        &scene_path("sj_bw.ron"),
        &sets(&[&format!("toe_off_threshold_n={weight:?}")])
    )
    .is_err());
    // With a barbell the weight includes it: 800 N is fine under +50 kg.
    assert!(squatjump::load_scene(
        &scene_path("sj_50kg.ron"),
        &sets(&["toe_off_threshold_n=800.0"])
    )
    .is_ok());
}

/// Each magnitude of the examples, just outside its range, is refused by name; just
/// inside, it loads.
#[test]
fn every_range_refuses_just_outside_and_accepts_just_inside() {
    let cases: &[(&str, ranges::Plausible)] = &[
        ("subject.thighs.length_m", ranges::SEGMENT_LENGTH_M),
        ("subject.upper_body.mass_kg", ranges::SEGMENT_MASS_KG),
        (
            "subject.shanks.inertia_kg_m2",
            ranges::SEGMENT_INERTIA_KG_M2,
        ),
        ("subject.generators.strength.knee", ranges::STRENGTH_FACTOR),
        ("subject.toe.link_mass_kg", ranges::TOE_LINK_MASS_KG),
        ("gravity_m_s2", ranges::GRAVITY_M_S2),
    ];
    for (field, r) in cases {
        let load = |v: f64| {
            squatjump::load_scene(
                &scene_path("sj_bw.ron"),
                &sets(&[&format!("{field}={v:?}")]),
            )
        };
        let above = load(r.hi * 1.01);
        let e = above.expect_err(field).to_string();
        assert!(e.contains(field) && e.contains("plausible range"), "{e}");
        // (A segment shorter than its centre-of-mass offset fails that check first.)
        if r.lo > 0.0 && !field.ends_with("length_m") {
            let e = load(r.lo * 0.99).expect_err(field).to_string();
            assert!(e.contains(field) && e.contains("plausible range"), "{e}");
        }
        // At the ends the range itself refuses nothing (another check may: a 500 kg trunk
        // sinks the compliant plate too far).
        for v in [r.lo, r.hi] {
            if let Err(e) = load(v) {
                assert!(
                    !e.to_string().contains("plausible range"),
                    "{field} at {v}: {e}"
                );
            }
        }
    }
}

/// Unusual but possible bodies stay allowed: a child (segments 0.6x as long, masses 0.35x)
/// and a heavy athlete (masses 2x), and gravity on the Moon.
#[test]
fn a_child_a_heavy_athlete_and_the_moon_are_allowed() {
    let base = common::scene("sj_bw.ron", &[]);
    let s = &base.subject;
    let mut child = Vec::new();
    let mut heavy = Vec::new();
    for (name, seg) in [
        ("upper_body", &s.upper_body),
        ("thighs", &s.thighs),
        ("shanks", &s.shanks),
    ] {
        child.push(format!("subject.{name}.length_m={:?}", 0.6 * seg.length_m));
        child.push(format!(
            "subject.{name}.com_from_lower_joint_m={:?}",
            0.6 * seg.com_from_lower_joint_m
        ));
        child.push(format!("subject.{name}.mass_kg={:?}", 0.35 * seg.mass_kg));
        child.push(format!(
            "subject.{name}.inertia_kg_m2={:?}",
            0.35 * 0.36 * seg.inertia_kg_m2
        ));
        heavy.push(format!("subject.{name}.mass_kg={:?}", 2.0 * seg.mass_kg));
    }
    for (what, overrides) in [
        ("child", child),
        ("heavy", heavy),
        ("moon", vec!["gravity_m_s2=1.62".to_string()]),
    ] {
        let o: Vec<&str> = overrides.iter().map(String::as_str).collect();
        if let Err(e) = squatjump::load_scene(&scene_path("sj_bw.ron"), &sets(&o)) {
            panic!("{what}: {e}");
        }
    }
}

/// Every shipped scene and subject lies inside every range (the table does not refuse the
/// athlete it was made for).
#[test]
fn the_shipped_scenes_lie_inside_the_ranges() {
    for name in common::SHIPPED {
        common::scene(name, &[]);
    }
    for (name, r) in ranges::TABLE {
        assert!(
            r.lo <= r.hi && r.lo.is_finite() && r.hi.is_finite(),
            "{name}"
        );
    }
}
