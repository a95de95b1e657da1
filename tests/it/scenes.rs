//! The shipped scenes: each loads, and the condition files agree on everything that is not
//! part of their condition (docs/model.md §4, §5, §7, §9), so that no shared value drifts between copies.

use crate::common;

use common::{scene, SHIPPED};

#[test]
fn condition_files_agree_outside_their_condition() {
    let base = scene("sj_bw.ron", &[]);
    for name in SHIPPED {
        let s = scene(name, &[]);
        assert_eq!(s.subject, base.subject, "{name}: subject");
        assert_eq!(s.hold_s, base.hold_s, "{name}: hold_s");
        assert_eq!(s.contact, base.contact, "{name}: contact");
        assert_eq!(
            s.contact_settings, base.contact_settings,
            "{name}: contact_settings"
        );
        assert_eq!(s.friction, base.friction, "{name}: friction");
        assert_eq!(s.toe_off_threshold_n, base.toe_off_threshold_n, "{name}");
        assert_eq!(s.toe_off_confirm_s, base.toe_off_confirm_s, "{name}");
        assert_eq!(s.gravity_m_s2, base.gravity_m_s2, "{name}");
        assert_eq!(
            s.flight_limit_stiffness_nm_per_rad, base.flight_limit_stiffness_nm_per_rad,
            "{name}"
        );
        assert_eq!(
            s.flight_limit_damping_nms_per_rad, base.flight_limit_damping_nms_per_rad,
            "{name}"
        );
        assert_eq!(s.activation.clock, base.activation.clock, "{name}");
        let (a, b) = (s.integration, base.integration);
        assert_eq!(
            (
                a.dt_s,
                a.solver_iterations,
                a.toe_extra_iterations,
                a.joints,
                a.allowed_penetration_m
            ),
            (
                b.dt_s,
                b.solver_iterations,
                b.toe_extra_iterations,
                b.joints,
                b.allowed_penetration_m
            ),
            "{name}: integration"
        );
        for r in s.activation.timing.as_array() {
            assert_eq!(
                r.initial,
                squatjump::scene::Initial::Level(0.0),
                "{name}: published runs start from a0 = 0"
            );
        }
    }
}

#[test]
fn shipped_conditions_match_the_spec_tables() {
    // docs/model.md §2: total mass 62.69 kg (42.62 + 12.67 + 5.08 + 2.07 + 5 x 0.05).
    let bw = scene("sj_bw.ron", &[]);
    assert!((bw.total_mass_kg() - 62.69).abs() < 1e-9);
    assert!(bw.barbell.is_none());
    let kg25 = scene("sj_25kg.ron", &[]);
    let kg50 = scene("sj_50kg.ron", &[]);
    assert_eq!(kg25.barbell.unwrap().mass_kg, 25.0);
    assert_eq!(kg50.barbell.unwrap().mass_kg, 50.0);
    // docs/model.md §4: the shipped barbell inertias are those of the load rule.
    for s in [&kg25, &kg50] {
        let b = s.barbell.unwrap();
        let rule = squatjump::scene::Barbell::for_load(b.mass_kg, b.distance_from_hip_m).unwrap();
        assert!(
            (b.inertia_kg_m2 - rule.inertia_kg_m2).abs() < 1e-4,
            "{b:?} vs {rule:?}"
        );
    }
    // docs/model.md §5 start postures.
    let p = |s: &squatjump::Scene| {
        (
            s.start_posture.hip,
            s.start_posture.knee,
            s.start_posture.ankle,
        )
    };
    assert_eq!(p(&bw), (1.58, 1.55, -0.49));
    assert_eq!(p(&kg25), (1.73, 1.61, -0.48));
    assert_eq!(p(&kg50), (1.74, 1.51, -0.53));
}

/// The published timings (ms): rise time R after the hold and onset d, hip, knee, ankle
/// (docs/model.md §7), for each shipped scene.
const PUBLISHED: [(&str, [[f64; 2]; 3]); 4] = [
    ("sj_bw.ron", [[78.0, 0.0], [140.0, 5.0], [120.0, 45.0]]),
    (
        "sj_bw_model_a.ron",
        [[99.0, 0.0], [171.0, 8.0], [160.0, 14.0]],
    ),
    ("sj_25kg.ron", [[102.0, 0.0], [123.0, 5.0], [106.0, 42.0]]),
    ("sj_50kg.ron", [[76.0, 0.0], [76.0, 10.0], [280.0, 52.0]]),
];

#[test]
fn shipped_ramps_are_the_published_rise_times_plus_the_hold_and_inside_the_bounds() {
    for (name, timings) in PUBLISHED {
        let s = scene(name, &[]);
        assert_eq!(s.hold_s, 0.075, "{name}");
        for (r, [rise_ms, onset_ms]) in s.activation.timing.as_array().into_iter().zip(timings) {
            let script = rise_ms * 1e-3 + 0.075;
            assert!(
                (r.ramp_s - script).abs() < 1e-9,
                "{name}: {r:?} vs r = {script}"
            );
            assert!((r.onset_s - onset_ms * 1e-3).abs() < 1e-9, "{name}: {r:?}");
            for (which, b) in [("search", s.search_bounds), ("optimize", s.optimize_bounds)] {
                assert!(
                    b.ramp_s[0] <= r.ramp_s && r.ramp_s <= b.ramp_s[1],
                    "{name}: {which} bounds {b:?} miss {r:?}"
                );
                assert!(
                    b.onset_s[0] <= r.onset_s && r.onset_s <= b.onset_s[1],
                    "{name}: {which} bounds {b:?} miss {r:?}"
                );
            }
        }
        assert_eq!(s.search_bounds.ramp_s, [0.090, 0.360], "{name}");
        assert_eq!(s.search_bounds.onset_s, [0.0, 0.060], "{name}");
        assert_eq!(s.optimize_bounds.ramp_s, [0.090, 0.360], "{name}");
        assert_eq!(s.optimize_bounds.onset_s, [0.0, 0.056], "{name}");
    }
}

#[test]
fn the_degree_reading_of_the_toe_differs_only_in_its_spring() {
    let rad = scene("sj_bw.ron", &[]);
    // The stiffer toe needs a step of at most 0.17 ms (validation says so): the step first.
    let deg = scene(
        "sj_bw.ron",
        &[
            squatjump::Override::Dt(0.00015),
            squatjump::Override::Subject(common::scene_path("subject_athlete_toe_deg.ron")),
        ],
    );
    assert_eq!(deg.subject.toe.stiffness_nm_per_rad, 57.30);
    assert_eq!(deg.subject.toe.damping_nms_per_rad, 5.730);
    let mut same = deg.subject.clone();
    same.name = rad.subject.name.clone();
    same.toe.stiffness_nm_per_rad = rad.subject.toe.stiffness_nm_per_rad;
    same.toe.damping_nms_per_rad = rad.subject.toe.damping_nms_per_rad;
    assert_eq!(same, rad.subject);
}
