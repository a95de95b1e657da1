//! The static ceiling of a lift (docs/model.md §13, `src/predict/ceiling.rs`): at the SJ+50kg
//! start posture, and at the lowest posture of its path to standing, it matches a computation
//! written out here from the scene's numbers (segment masses and centres of mass, the bar
//! point, Model B's surfaces), bisected on the load here, and it names the same limiting
//! joint; its holding torques are the simulated hold's; and `one-rep-max --json` carries it.

use crate::common;

use std::f64::consts::{FRAC_PI_2, PI};

use common::{scene, scene_path, squatjump, stderr, stdout};
use squatjump::predict::ceiling;
use squatjump::rollout::Rollout;
use squatjump::scene::{Joint, Joints, TorqueModel};
use squatjump::{Model, RolloutOptions, Scene};

/// Needed (holding) torques at the joint angles `p` (rad) with `load` kg of barbell, N m
/// (hip, knee, ankle), from summed moments: each segment's centre of mass placed from the
/// joint angles with the sole flat (docs/model.md §1, §5), the bar point on the upper-body
/// axis at the scene's distance from the hip. Positive = extension (plantar flexion).
fn needed(sc: &Scene, p: &Joints<f64>, load: f64) -> [f64; 3] {
    let s = &sc.subject;
    let g = sc.gravity_m_s2;
    let shank = p.ankle + FRAC_PI_2;
    let thigh = PI + shank - p.knee;
    let upper = p.hip - PI + thigh;
    let ankle_x = s.foot.ankle[0];
    let knee_x = ankle_x + s.shanks.length_m * shank.cos();
    let hip_x = knee_x + s.thighs.length_m * thigh.cos();
    let d = sc.barbell.unwrap().distance_from_hip_m;
    let shank_com = ankle_x + s.shanks.com_from_lower_joint_m * shank.cos();
    let thigh_com = knee_x + s.thighs.com_from_lower_joint_m * thigh.cos();
    let upper_com = hip_x + s.upper_body.com_from_lower_joint_m * upper.cos();
    let bar = hip_x + d * upper.cos();
    let mu = s.upper_body.mass_kg;
    let (mt, ms) = (s.thighs.mass_kg, s.shanks.mass_kg);
    let hip = g * (mu * (upper_com - hip_x) + load * (bar - hip_x));
    let knee = -g * (mu * (upper_com - knee_x) + load * (bar - knee_x) + mt * (thigh_com - knee_x));
    let ankle = g
        * (mu * (upper_com - ankle_x)
            + load * (bar - ankle_x)
            + mt * (thigh_com - ankle_x)
            + ms * (shank_com - ankle_x));
    [hip, knee, ankle]
}

/// Available torques at the joint angles `p` (rad), N m: Model B at full activation and
/// ω = 0 for both legs, T0 · torque-angle · differential activation at 0 · strength
/// (docs/model.md §6; T_ω(0) = T0).
fn available(sc: &Scene, p: &Joints<f64>) -> [f64; 3] {
    let gens = &sc.subject.generators;
    [
        (&gens.model_b.hip, p.hip, gens.strength.hip),
        (&gens.model_b.knee, p.knee, gens.strength.knee),
        (&gens.model_b.ankle, p.ankle, gens.strength.ankle),
    ]
    .map(|(b, theta, strength)| {
        let angle = (1.0 - b.k2 * (theta - b.theta_opt).powi(2)).max(0.0);
        let adiff = b.a_min + (1.0 - b.a_min) / (1.0 + (b.omega_1 / b.m).exp());
        gens.legs * strength * b.t0 * angle * adiff
    })
}

/// The heaviest load (kg) every joint holds at `p`, bisected here to 1e-7 kg between 0 and
/// 5,000 kg, with the joint that gives way just above it (`None`: no ceiling below 5,000 kg).
fn ceiling_here(sc: &Scene, p: &Joints<f64>) -> Option<(f64, &'static str)> {
    let have = available(sc, p);
    let holds = |load: f64| (0..3).all(|i| needed(sc, p, load)[i] <= have[i]);
    assert!(holds(0.0), "{p:?}");
    let (mut lo, mut hi) = (0.0, 5000.0);
    if holds(hi) {
        return None;
    }
    while hi - lo > 1e-7 {
        let mid = 0.5 * (lo + hi);
        if holds(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let over = needed(sc, p, hi);
    let joint = (0..3).find(|&i| over[i] > have[i]).unwrap();
    Some((lo, ["hip", "knee", "ankle"][joint]))
}

fn close(what: &str, a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (tol {tol})");
}

#[test]
fn the_static_ceiling_matches_summed_moments_bisected_here() {
    let sc = scene("sj_50kg.ron", &[]);
    assert_eq!(sc.torque_model, TorqueModel::B);
    let start = sc.start_posture;
    let (kg, joint) = ceiling_here(&sc, &start).unwrap();
    let lib = ceiling::static_ceiling(&sc, &start);
    println!("here {kg:.4} kg ({joint}), library {lib:?}");
    close("start ceiling, kg", lib.ceiling_kg.unwrap(), kg, 1e-3);
    assert_eq!(lib.limiting_joint, Some(joint));
    assert_eq!(joint, "knee");
    // The inverse statics of the posture (needed / available N m, both legs): at 50 kg hip
    // 130/385, knee 209/279, ankle 16/610; at 100 kg 217, 292, 37; at 145 kg 295, 367, 55.
    // So the knee holds about 92 kg.
    close("knee ceiling, kg", kg, 92.0, 1.0);
    let have = available(&sc, &start);
    for (i, (j, want)) in [
        (Joint::Hip, 385.0),
        (Joint::Knee, 279.0),
        (Joint::Ankle, 610.0),
    ]
    .into_iter()
    .enumerate()
    {
        close("available", *lib.available_torque_nm.get(j), have[i], 1e-9);
        close("available", have[i], want, 1.0);
    }
    for (load, want) in [
        (50.0, [130.0, 209.0, 16.0]),
        (100.0, [217.0, 292.0, 37.0]),
        (145.0, [295.0, 367.0, 55.0]),
    ] {
        let here = needed(&sc, &start, load);
        let lib = ceiling::holding_torques(&sc, &start, load);
        println!(
            "{load} kg: needed/available N m hip {:.1}/{:.1}, knee {:.1}/{:.1}, ankle {:.1}/{:.1}",
            here[0], have[0], here[1], have[1], here[2], have[2]
        );
        for (i, j) in Joint::ALL.into_iter().enumerate() {
            close(&format!("{j:?} at {load} kg"), *lib.get(j), here[i], 1e-9);
            close(&format!("{j:?} at {load} kg"), here[i], want[i], 1.0);
        }
    }
    // At the ceiling the knee's needed torque meets its available torque.
    close(
        "knee at the ceiling",
        lib.needed_torque_nm.knee,
        have[1],
        1e-3,
    );
}

#[test]
fn the_path_minimum_matches_the_straight_path_bisected_here() {
    // The straight path in joint space from the start posture to standing (hip = knee = pi,
    // ankle 0), its postures evenly spaced: the lowest ceiling of them all, bisected here,
    // is the library's, at the same posture, limited by the same joint.
    let sc = scene("sj_50kg.ron", &[]);
    let lib = ceiling::lift_ceiling(&sc);
    let n = lib.path_postures - 1;
    assert!(n >= 50, "{n}");
    let (a, b) = (sc.start_posture, ceiling::STANDING_ANGLES_RAD);
    let mut lowest: Option<(f64, &str, f64)> = None;
    for k in 0..=n {
        let s = k as f64 / n as f64;
        let p = Joints {
            hip: a.hip + s * (b.hip - a.hip),
            knee: a.knee + s * (b.knee - a.knee),
            ankle: a.ankle + s * (b.ankle - a.ankle),
        };
        if let Some((kg, joint)) = ceiling_here(&sc, &p) {
            if lowest.is_none_or(|(l, _, _)| kg < l) {
                lowest = Some((kg, joint, s));
            }
        }
    }
    let (kg, joint, s) = lowest.unwrap();
    let m = &lib.path_minimum;
    println!(
        "here {kg:.4} kg ({joint}) at {s}, library {:?} ({:?}) at {}: {:?}",
        m.ceiling_kg, m.limiting_joint, lib.path_minimum_fraction, m.angles_rad
    );
    close("path minimum, kg", m.ceiling_kg.unwrap(), kg, 1e-3);
    assert_eq!(m.limiting_joint, Some(joint));
    close("where", lib.path_minimum_fraction, s, 1e-12);
    assert!(kg <= lib.start.ceiling_kg.unwrap() + 1e-3);
    // Standing, the path's end: every segment above the ankle, no ceiling.
    assert_eq!(ceiling_here(&sc, &b), None);
}

#[test]
fn the_holding_torques_are_the_simulated_holds() {
    // Each step of the hold applies the inverse statics of the posture at the step's start
    // (docs/model.md §7), the barbell folded into the upper body: the library's, with the
    // scene's 50 kg, at the previous row's posture (the start posture for the first row).
    // The library places the sole flat; the rigid contact lets the foot turn a little in the
    // hold, which turns everything above the ankle with it, as the ankle angle plus the
    // foot's angle would with the sole flat: the shanks' angle (recorded in f32) gives it.
    let sc = scene("sj_50kg.ron", &[]);
    let load = sc.barbell.unwrap().mass_kg;
    let model = Model::build(&sc);
    let mut r = Rollout::new(&model, RolloutOptions::default()).record_poses();
    let mut angles = sc.start_posture;
    let (mut worst, mut worst_flat, mut foot) = (0.0_f64, 0.0_f64, 0.0_f64);
    let hold_steps = (sc.hold_s / sc.integration.dt_s).floor() as usize;
    for step in 0..hold_steps {
        let flat = Joints {
            ankle: angles.ankle - foot,
            ..angles
        };
        assert!(r.step());
        let row = r.latest().unwrap();
        assert_eq!(row.act, [0.0; 3], "step {step} is in the hold");
        let lib = ceiling::holding_torques(&sc, &angles, load);
        let lib_flat = ceiling::holding_torques(&sc, &flat, load);
        for (i, j) in Joint::ALL.into_iter().enumerate() {
            let d = (row.torque[i] - lib.get(j)).abs();
            worst = worst.max(d);
            worst_flat = worst_flat.max((row.torque[i] - lib_flat.get(j)).abs());
            let tol = if step == 0 { 1e-9 } else { 2e-3 };
            assert!(
                d <= tol,
                "step {step}, {j:?}: simulated {}, library {}",
                row.torque[i],
                lib.get(j)
            );
        }
        let pose = r.poses().last().unwrap();
        foot = f64::from(pose.segments[0][2]);
        angles = Joints {
            hip: row.angle[0],
            knee: row.angle[1],
            ankle: f64::from(pose.segments[1][2]) - FRAC_PI_2,
        };
    }
    println!(
        "{hold_steps} hold steps, largest difference {worst:.2e} N m \
         ({worst_flat:.2e} N m with the foot's turn ignored; foot at the end {foot:.2e} rad)"
    );
}

#[test]
fn one_rep_max_json_carries_the_static_ceiling() {
    // One load (0 kg, the heaviest allowed) with the smallest budget: fast; the ceiling does
    // not depend on the search.
    let s50 = scene_path("sj_50kg.ron");
    let args = [
        "one-rep-max",
        s50.to_str().unwrap(),
        "--budget",
        "8",
        "--start-kg",
        "0",
        "--max-kg",
        "0",
        "--threads",
        "2",
        "--json",
    ];
    let o = squatjump(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let lib = ceiling::lift_ceiling(&scene("sj_50kg.ron", &[]));
    let kg = v["static_ceiling_kg"].as_f64().unwrap();
    assert_eq!(Some(kg), lib.start.ceiling_kg);
    let c = &v["static_ceiling"];
    assert_eq!(c["start"]["ceiling_kg"].as_f64(), Some(kg));
    assert_eq!(c["start"]["limiting_joint"], "knee");
    for key in [
        "needed_torque_nm",
        "available_torque_nm",
        "joint_ceilings_kg",
    ] {
        for j in ["hip", "knee", "ankle"] {
            assert!(c["start"][key][j].is_number(), "{key}.{j}: {c}");
        }
    }
    assert_eq!(
        c["path_minimum"]["ceiling_kg"].as_f64(),
        lib.path_minimum.ceiling_kg
    );
    assert_eq!(
        c["path_minimum"]["limiting_joint"].as_str(),
        lib.path_minimum.limiting_joint
    );
    assert!(c["path_minimum"]["angles_rad"]["hip"].is_number());
    assert_eq!(
        c["path_minimum_fraction"].as_f64(),
        Some(lib.path_minimum_fraction)
    );
    assert_eq!(c["path_postures"].as_u64(), Some(lib.path_postures as u64));
    // The summary says it too.
    let mut text = args.to_vec();
    text.pop();
    let o = squatjump(&text);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains(&format!(
            "static ceiling of the start posture: {kg:.1} kg (knee-limited)"
        )),
        "{out}"
    );
    assert!(
        out.contains("lowest static ceiling on the straight path"),
        "{out}"
    );
}
