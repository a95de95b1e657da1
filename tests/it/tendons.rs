//! Tendons and falling activation (docs/model.md §18): the stiff limit, the hold, the
//! tendon's energy bookkeeping, the physics checks with both options on, and the search
//! variables of the fall.

use crate::common;

use common::{scene, sets, squatjump, SHIPPED};
use squatjump::analysis::{net_vertical_impulse, summarize};
use squatjump::rollout::{Rollout, RolloutResult};
use squatjump::scene::{Joints, Tendon, DEFAULT_FALL, DEFAULT_TENDONS};
use squatjump::search::{self, Goal, Part};
use squatjump::{Model, Outcome, Protocol, RolloutOptions, Scene, StopAt};

fn to_toe_off(sc: &Scene) -> RolloutResult {
    squatjump::simulate(
        &Model::build(sc),
        RolloutOptions {
            protocol: Protocol::SquatJump(StopAt::ToeOff),
            ..RolloutOptions::default()
        },
    )
}

fn with_tendons(mut sc: Scene, t: Joints<Tendon>) -> Scene {
    sc.tendons = Some(t);
    sc
}

fn with_fall(mut sc: Scene) -> Scene {
    sc.activation.fall = Some(DEFAULT_FALL);
    sc
}

/// Acceptance 1: with k = 1e7 N m/rad at every joint the tendon hands the joint the
/// contractile torque at (almost) the joint's own state, so the rollout is Model B's without
/// a tendon: jump height within 0.5 mm and toe-off angles within 0.1 deg, on every shipped
/// scene with Model B (`--model b` for the Model A scene: as a contractile component Model A
/// is flat on its eccentric side, where without a tendon it mirrors the concentric branch,
/// docs/model.md §18).
#[test]
fn a_very_stiff_tendon_reproduces_the_generator_without_one() {
    let stiff = Joints {
        hip: Tendon::stiff(1e7),
        knee: Tendon::stiff(1e7),
        ankle: Tendon::stiff(1e7),
    };
    for name in SHIPPED {
        let b = scene(
            name,
            &[squatjump::Override::Model(squatjump::scene::TorqueModel::B)],
        );
        let plain = summarize(&to_toe_off(&b));
        let tendon = summarize(&to_toe_off(&with_tendons(b, stiff)));
        assert_eq!(plain.outcome, Outcome::Jumped, "{name}");
        assert_eq!(tendon.outcome, Outcome::Jumped, "{name} with tendons");
        let (h0, h1) = (plain.jump_height_m.unwrap(), tendon.jump_height_m.unwrap());
        assert!(
            (h0 - h1).abs() < 5e-4,
            "{name}: h {h0} without tendons, {h1} with k = 1e7"
        );
        let (a0, a1) = (
            plain.angles_toe_off_rad.unwrap(),
            tendon.angles_toe_off_rad.unwrap(),
        );
        for (j, x, y) in [
            ("hip", a0.hip, a1.hip),
            ("knee", a0.knee, a1.knee),
            ("ankle", a0.ankle, a1.ankle),
        ] {
            let d = (x - y).abs().to_degrees();
            assert!(d < 0.1, "{name}: {j} at toe-off differs by {d} deg");
        }
    }
}

/// Steps a rollout to toe-off, returning its result and, per row of the record, the
/// actuator state after that step.
fn stepped(sc: &Scene) -> (RolloutResult, Vec<squatjump::actuators::ActuatorState>) {
    let model = Model::build(sc);
    let mut r = Rollout::new(
        &model,
        RolloutOptions {
            protocol: Protocol::SquatJump(StopAt::ToeOff),
            ..RolloutOptions::default()
        },
    );
    let mut states = Vec::new();
    loop {
        let more = r.step();
        if r.record().len() > states.len() {
            states.push(*r.actuators());
        }
        if !more {
            break;
        }
    }
    (r.finish(), states)
}

/// Acceptance 3: over the push-off (the end of the hold to toe-off), the contractile work
/// (sum of T omega_cc dt) equals the joint torques' work on the bodies (sum of T times each
/// step's change of joint angle, as rapier moved the bodies) plus the change of the tendon's
/// strain energy k s^2 / 2 (s = CC angle - joint angle, from the state), within 1 %, per joint
/// and on every shipped scene, tendons at their defaults.
#[test]
fn tendon_energy_balances_over_the_push_off() {
    for name in SHIPPED {
        for fall in [false, true] {
            let mut sc = with_tendons(scene(name, &[]), DEFAULT_TENDONS);
            if fall {
                sc = with_fall(sc);
            }
            let model = Model::build(&sc);
            let (res, states) = stepped(&sc);
            let to = res.toe_off.unwrap_or_else(|| panic!("{name}: no toe-off"));
            let dt = res.dt;
            // The first step after the hold (the rollout's test: t >= hold_s - 1e-12).
            let first = ((sc.hold_s - 1e-12) / dt).ceil() as usize;
            for (i, j) in squatjump::scene::Joint::ALL.into_iter().enumerate() {
                let k = model.generators.tendon_stiffness(j).unwrap();
                let (mut w_cc, mut w_joint) = (0.0, 0.0);
                let rows = res.record[first - 1..=to].windows(2);
                for (state, row) in states[first..=to].iter().zip(rows) {
                    let t = state.torque[i];
                    assert_eq!(t, row[1].torque[i], "{name}: applied torque");
                    w_cc += t * state.cc_omega[i] * dt;
                    // The joint velocity the step's torque acted over (rapier's, at its start).
                    w_joint += t * row[0].omega[i] * dt;
                }
                let (s0, s1) = (states[first - 1].stretch[i], states[to].stretch[i]);
                let d_energy = 0.5 * k * (s1 * s1 - s0 * s0);
                let off = (w_cc - w_joint - d_energy) / w_cc.abs();
                // Backward Euler's numerical dissipation: k/2 times the sum of the squared
                // stretch increments. With it the balance is exact to rounding.
                let dissipated: f64 = (first..=to)
                    .map(|n| 0.5 * k * (states[n].stretch[i] - states[n - 1].stretch[i]).powi(2))
                    .sum();
                let exact = (w_cc - w_joint - d_energy - dissipated) / w_cc.abs();
                println!(
                    "{name} fall {fall} {}: W_cc {w_cc:.3} J, W_joint {w_joint:.3} J, dE \
                     {d_energy:.3} J, off {off:.2e}, dissipated {dissipated:.4} J, exact \
                     {exact:.1e}",
                    j.name()
                );
                assert!(
                    exact.abs() < 1e-12,
                    "{name} (fall {fall}), {}: the balance with the integrator's dissipation is \
                     off by {exact:e} of the contractile work",
                    j.name()
                );
                if !fall {
                    assert!(
                        off.abs() < 0.01,
                        "{name}, {}: contractile work {w_cc} J, joint work {w_joint} J, strain \
                         energy change {d_energy} J: {off:e} of the contractile work",
                        j.name()
                    );
                }
            }
        }
    }
}

/// Acceptance 2: standing still with tendons. After the hold the generators hold the posture
/// alone: each joint's activation is set to the level at which its contractile component,
/// isometric at the angle the hold leaves it, makes the holding torque, and never rises. The
/// tendons start at holding torque / k (docs/model.md §18), so the release is an equilibrium
/// and every joint stays within 0.1 deg for 0.5 s (a slack or mis-stretched tendon drops the
/// model at once).
#[test]
fn standing_still_with_tendons_keeps_the_posture() {
    for name in SHIPPED {
        let base = with_tendons(
            scene(
                name,
                &sets(&["activation.clock=Release", "integration.end_s=0.6"]),
            ),
            DEFAULT_TENDONS,
        );
        // The holding torques and CC angles the hold leaves: one short run.
        let (hold, states) = {
            let mut probe = base.clone();
            probe.integration.end_s = probe.hold_s;
            let model = Model::build(&probe);
            let mut r = Rollout::new(&model, RolloutOptions::default());
            while r.step() {}
            (r.record().last().unwrap().torque, *r.actuators())
        };
        let mut sc = base.clone();
        let model0 = Model::build(&sc);
        for (i, j) in squatjump::scene::Joint::ALL.into_iter().enumerate() {
            let full = model0.generators.torque(j, 1.0, states.cc_angle[i], 0.0);
            let t = match j {
                squatjump::scene::Joint::Hip => &mut sc.activation.timing.hip,
                squatjump::scene::Joint::Knee => &mut sc.activation.timing.knee,
                squatjump::scene::Joint::Ankle => &mut sc.activation.timing.ankle,
            };
            t.initial = squatjump::scene::Initial::Level(hold[i] / full);
            t.onset_s = 10.0;
        }
        let res = squatjump::simulate(
            &Model::build(&sc),
            RolloutOptions {
                protocol: Protocol::SquatJump(StopAt::End),
                ..RolloutOptions::default()
            },
        );
        let p = sc.start_posture;
        let mut worst: f64 = 0.0;
        for s in res.record.iter().filter(|s| s.t <= sc.hold_s + 0.5) {
            for (i, start) in [p.hip, p.knee, p.ankle].into_iter().enumerate() {
                worst = worst.max((s.angle[i] - start).abs().to_degrees());
            }
        }
        println!(
            "{name}: hold {hold:?}, worst {worst} deg, outcome {:?}",
            res.outcome
        );
        assert!(
            worst < 0.1,
            "{name}: a joint moved {worst} deg from the start posture within 0.5 s"
        );
    }
}

/// Acceptance 4, with tendons (defaults) and a falling activation (half-way down over 100 ms,
/// 50 ms after full activation) on: impulse-momentum over the push-off (an identity of the
/// force plate: to rounding, as without them), halving the time step moves the jump height by
/// under 1 mm, and the joints hold together as in the physics tests. The time step: with the
/// tendons alone, from the shipped 0.4 ms; with the fall too, from 0.2 ms. At 0.4 ms the
/// fall puts SJbw at 1.2 mm: the jump height is read at the toe-off row, and one step later
/// is v dt = 0.9 mm lower, so a toe-off one row earlier or later moves it by that much
/// (docs/model.md §18).
#[test]
fn physics_checks_hold_with_tendons_and_a_falling_activation() {
    for name in SHIPPED {
        let on =
            |o: &[squatjump::Override]| with_fall(with_tendons(scene(name, o), DEFAULT_TENDONS));
        let sc = on(&[]);
        let res = to_toe_off(&sc);
        let to = res.toe_off.unwrap_or_else(|| panic!("{name}: no toe-off"));
        let impulse = net_vertical_impulse(&res, to);
        let momentum = res.total_mass_kg * res.record[to].com_v[1];
        let off = ((impulse - momentum) / momentum).abs();
        println!("{name}: impulse-momentum {off:e}");
        assert!(
            off <= 1e-3,
            "{name}: impulse {impulse} N s vs M v {momentum} N s"
        );
        let dt = sc.integration.dt_s;
        let h = |sc: &Scene| summarize(&to_toe_off(sc)).jump_height_m.unwrap();
        // Tendons alone at the shipped step; with the fall too from half of it (see the
        // docstring).
        let tendons = |o: &[squatjump::Override]| with_tendons(scene(name, o), DEFAULT_TENDONS);
        let (h1, h2) = (
            h(&tendons(&[])),
            h(&tendons(&[squatjump::Override::Dt(dt / 2.0)])),
        );
        println!("{name}: tendons: h {h1} at dt, {h2} at dt/2");
        assert!(
            (h1 - h2).abs() < 1e-3,
            "{name}, tendons: h {h1} at dt, {h2} at dt / 2"
        );
        let (h1, h2) = (
            h(&on(&[squatjump::Override::Dt(dt / 2.0)])),
            h(&on(&[squatjump::Override::Dt(dt / 4.0)])),
        );
        println!("{name}: both: h {h1} at dt/2, {h2} at dt/4");
        assert!(
            (h1 - h2).abs() < 1e-3,
            "{name}, both: h {h1} at dt / 2, {h2} at dt / 4"
        );
        let c = res.constraint;
        for (j, gap) in [
            ("hip", c.main_joint_gap_m.hip),
            ("knee", c.main_joint_gap_m.knee),
            ("ankle", c.main_joint_gap_m.ankle),
            ("ball", c.ball_gap_m),
        ] {
            println!("{name}: {j} gap {gap:e}");
            assert!(gap < 1.75e-5, "{name}: {j} anchors {gap:e} m apart");
        }
        println!(
            "{name}: toe gap {:e}, bend {}",
            c.toe_gap_m,
            c.toe_bend_rad.to_degrees()
        );
        assert!(
            c.toe_gap_m < 2.3e-3,
            "{name}: toe joints {:e} m apart",
            c.toe_gap_m
        );
        assert!(c.toe_bend_rad.to_degrees() < 86.0, "{name}: toe folded");
    }
}

/// The fall's variables: named for what they set, bounded by the scene, applied and read back.
#[test]
fn the_fall_adds_named_bounded_search_variables() {
    let plain = scene("sj_bw.ron", &[]);
    let n0 = search::variables(&plain, &Goal::Match(vec![]), false).len();
    let sc = with_fall(plain);
    let vars = search::variables(&sc, &Goal::Match(vec![]), false);
    assert_eq!(vars.len(), n0 + 9);
    let b = DEFAULT_FALL.bounds;
    for j in ["hip", "knee", "ankle"] {
        for (suffix, part, bounds) in [
            ("fall_level", Part::FallLevel, b.level),
            ("fall_ramp_s", Part::FallRamp, b.ramp_s),
            ("fall_delay_s", Part::FallDelay, b.delay_s),
        ] {
            let name = format!("{j}_{suffix}");
            let v = vars.iter().find(|v| v.name == name).expect(&name);
            assert_eq!((v.part, v.lo, v.hi), (part, bounds[0], bounds[1]), "{name}");
        }
    }
    let x: Vec<f64> = vars.iter().map(|v| 0.25 * v.lo + 0.75 * v.hi).collect();
    let applied = search::apply(&sc, &vars, &x);
    assert_eq!(search::current(&applied, &vars), x);
    assert_eq!(applied.activation.fall.unwrap().timing.knee.level, 0.75);
    // The run's summary names the options that are on.
    assert_eq!(
        squatjump::output::model_label(&sc),
        "B with falling activation"
    );
    let both = with_tendons(sc, DEFAULT_TENDONS);
    assert_eq!(
        squatjump::output::model_label(&both),
        "B with tendons and falling activation"
    );
    assert_eq!(
        squatjump::output::model_label(&scene("sj_bw.ron", &[])),
        "B"
    );
}

/// `match` works unchanged with both options set from the command line: the fall's variables
/// appear in the result by name, within their bounds, and the best run jumps.
#[test]
fn match_searches_the_fall_with_tendons_on() {
    let tendons = "tendons=Some((hip: (stretch_at_max_isometric_rad: Some(0.09)), knee: \
                   (stretch_at_max_isometric_rad: Some(0.13)), ankle: (stiffness_nm_per_rad: \
                   Some(3000.0))))";
    let fall = "activation.fall=Some((timing: (hip: (level: 0.5, ramp_s: 0.1, delay_s: 0.05), \
                knee: (level: 0.5, ramp_s: 0.1, delay_s: 0.05), ankle: (level: 0.5, ramp_s: \
                0.1, delay_s: 0.05)), bounds: (level: (0.2, 0.9), ramp_s: (0.05, 0.2), \
                delay_s: (0.0, 0.1))))";
    let o = squatjump(&[
        "match",
        "scenes/sj_bw.ron",
        "--set",
        tendons,
        "--set",
        fall,
        "--budget",
        "24",
        "--threads",
        "1",
        "--no-intervals",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let best = &v["best_variables"];
    for j in ["hip", "knee", "ankle"] {
        let level = best[format!("{j}_fall_level")].as_f64().unwrap();
        let ramp = best[format!("{j}_fall_ramp_s")].as_f64().unwrap();
        let delay = best[format!("{j}_fall_delay_s")].as_f64().unwrap();
        assert!((0.2..=0.9).contains(&level), "{j}: level {level}");
        assert!((0.05..=0.2).contains(&ramp), "{j}: ramp {ramp}");
        assert!((0.0..=0.1).contains(&delay), "{j}: delay {delay}");
    }
    assert_eq!(v["best_run"]["outcome"], "jumped");
    // A tendon given both a stiffness and a stretch is refused, naming the field.
    let o = squatjump(&[
        "run",
        "scenes/sj_bw.ron",
        "--set",
        "tendons=Some((hip: (stiffness_nm_per_rad: Some(1000.0), stretch_at_max_isometric_rad: \
         Some(0.1)), knee: (stiffness_nm_per_rad: Some(1000.0)), ankle: \
         (stiffness_nm_per_rad: Some(1000.0))))",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("tendons.hip"), "{err}");
}

/// `compare-models` prints one table: the athlete's row and the three models' rows for the
/// condition, each with a finite score.
#[test]
fn compare_models_prints_the_three_models_beside_the_athlete() {
    let o = squatjump(&[
        "compare-models",
        "scenes/sj_bw.ron",
        "--budget",
        "24",
        "--threads",
        "1",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("| SJbw | athlete | — | 168.9 | 173.9 | 32.9 |"),
        "{out}"
    );
    for label in ["B", "B + tendons", "B + tendons + fall"] {
        let row = out
            .lines()
            .find(|l| l.starts_with(&format!("| SJbw | {label} |")))
            .unwrap_or_else(|| panic!("no row for {label}: {out}"));
        let score: f64 = row.split('|').nth(3).unwrap().trim().parse().unwrap();
        assert!(score.is_finite() && score > 0.0 && score < 100.0, "{row}");
    }
}

/// A rollout started from the hold snapshot (which carries the tendons' stretch at the end
/// of the hold) is bit-identical to one from t = 0, with tendons and a fall on, for other
/// timings and fall values than the snapshot's.
#[test]
fn the_hold_snapshot_carries_the_tendons() {
    let base = with_fall(with_tendons(scene("sj_bw.ron", &[]), DEFAULT_TENDONS));
    let snap = squatjump::rollout::HoldSnapshot::new(&Model::build(&base)).unwrap();
    let mut other = base.clone();
    other.activation.timing.knee.ramp_s = 0.25;
    other.activation.fall.as_mut().unwrap().timing.ankle.level = 0.2;
    let model = Model::build(&other);
    let options = RolloutOptions {
        protocol: Protocol::SquatJump(StopAt::ToeOff),
        ..RolloutOptions::default()
    };
    let from_snap = snap.rollout(&model, options).unwrap().run();
    let from_start = squatjump::simulate(&model, options);
    assert_eq!(from_snap.record.len(), from_start.record.len());
    for (a, b) in from_snap.record.iter().zip(&from_start.record) {
        assert_eq!(a, b, "rows differ at t = {}", a.t);
    }
    assert_eq!(from_snap.toe_off, from_start.toe_off);
}

/// The tendons belong to the subject like the sole: tendons in the subject file run bit for
/// bit as the same tendons in the scene; a scene's own tendons replace the subject's; and a
/// subject file's impossible tendon is refused naming `subject.tendons`.
#[test]
fn tendons_in_the_subject_file_are_the_athletes() {
    let dir = common::scratch("tendons-in-subject");
    let base = scene("sj_bw.ron", &[]);
    let mut subject = base.subject.clone();
    subject.tendons = Some(DEFAULT_TENDONS);
    let subject_file = dir.join("subject.ron");
    std::fs::write(
        &subject_file,
        squatjump::scene::subject_to_ron(&subject).unwrap(),
    )
    .unwrap();
    let from_subject = scene(
        "sj_bw.ron",
        &[squatjump::Override::Subject(subject_file.clone())],
    );
    assert_eq!(from_subject.tendons, None);
    assert_eq!(from_subject.tendons(), Some(&DEFAULT_TENDONS));
    let in_scene = with_tendons(base.clone(), DEFAULT_TENDONS);
    let (a, b) = (to_toe_off(&from_subject), to_toe_off(&in_scene));
    assert_eq!(a.record.len(), b.record.len());
    for (x, y) in a.record.iter().zip(&b.record) {
        assert_eq!(x.angle, y.angle);
        assert_eq!(x.grf_y.to_bits(), y.grf_y.to_bits());
    }
    // The scene's own tendons win: stiff ones give the rollout without a tendon's lag.
    let stiff = Joints {
        hip: Tendon::stiff(1e7),
        knee: Tendon::stiff(1e7),
        ankle: Tendon::stiff(1e7),
    };
    let replaced = with_tendons(from_subject.clone(), stiff);
    let c = to_toe_off(&replaced);
    let d = to_toe_off(&with_tendons(base.clone(), stiff));
    assert_eq!(
        summarize(&c).jump_height_m.map(f64::to_bits),
        summarize(&d).jump_height_m.map(f64::to_bits)
    );
    assert_ne!(summarize(&c).jump_height_m, summarize(&a).jump_height_m);
    // An impossible tendon in the subject file is refused by its field.
    let text = std::fs::read_to_string(&subject_file).unwrap();
    let bad = text.replacen(
        "stretch_at_max_isometric_rad: Some(",
        "stretch_at_max_isometric_rad: Some(-",
        1,
    );
    assert_ne!(bad, text, "the written subject names the stretch");
    std::fs::write(&subject_file, bad).unwrap();
    let o = squatjump(&["run", "sj_bw", "--subject", subject_file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = common::stderr(&o);
    assert!(err.contains("tendons"), "{err}");
}
