//! The shipped scenes: each loads, and the condition files agree on everything that is not
//! part of their condition (SPEC 4, 5, 7, 9), so that no shared value drifts between copies.

mod common;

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
            assert_eq!(r.initial, 0.0, "{name}: published runs start from a0 = 0");
        }
    }
}

#[test]
fn shipped_conditions_match_the_spec_tables() {
    // SPEC 2: total mass 62.69 kg (42.62 + 12.67 + 5.08 + 2.07 + 5 x 0.05).
    let bw = scene("sj_bw.ron", &[]);
    assert!((bw.total_mass_kg() - 62.69).abs() < 1e-9);
    assert!(bw.barbell.is_none());
    let kg25 = scene("sj_25kg.ron", &[]);
    let kg50 = scene("sj_50kg.ron", &[]);
    assert_eq!(kg25.barbell.unwrap().mass_kg, 25.0);
    assert_eq!(kg50.barbell.unwrap().mass_kg, 50.0);
    // SPEC 4: the shipped barbell inertias are those of the load rule.
    for s in [&kg25, &kg50] {
        let b = s.barbell.unwrap();
        let rule = squatjump::scene::Barbell::for_load(b.mass_kg, b.distance_from_hip_m).unwrap();
        assert!(
            (b.inertia_kg_m2 - rule.inertia_kg_m2).abs() < 1e-4,
            "{b:?} vs {rule:?}"
        );
    }
    // SPEC 5 start postures.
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
