//! The activation start `Hold` (docs/model.md §7): each generator starts at the level at
//! which it holds the start posture, so that with the `Release` clock the joint torques run
//! on from the hold's without a step; a `Hold` the generator cannot reach is refused by name;
//! `Hold` is written back as it was read.

use crate::common;

use common::*;
use squatjump::scene::{parse_scene, to_ron, Initial};
use squatjump::{Model, Override};

const ALL_HOLD: [&str; 4] = [
    "activation.clock=Release",
    "activation.timing.hip.initial=Hold",
    "activation.timing.knee.initial=Hold",
    "activation.timing.ankle.initial=Hold",
];

/// At release the joint torques step from the holding torques (the inverse statics of the
/// held posture) to the generators' at their `Hold` levels, which the last hold step set to
/// give those torques at rest: they differ only by the first step's joint speeds, by less
/// than 0.2 % of each holding torque or 0.1 N m where that is smaller (a near-balanced
/// ankle: SJ+25kg's 1.3 N m steps by 0.034 N m) (measured: at most 2.4e-5 on rigid contact, 1.6e-3 on the
/// Hunt–Crossley contact, SJ+50kg's hip, whose torque changes by 0.44 N m over the next step
/// anyway). Leaving out Model B's differential activation at ω = 0 (0.986 at the knee) would
/// step by 1.4 %. The default start (the `Start` clock from 0) steps by tens of N m.
#[test]
fn with_hold_the_torques_run_on_from_the_hold_without_a_step() {
    for name in SHIPPED {
        for contact in ["rigid", "hunt-crossley"] {
            let mut o = vec![Override::Contact(contact.into())];
            o.extend(sets(&ALL_HOLD));
            let sc = scene(name, &o);
            let res = run(&sc);
            let rec = &res.record;
            // The hold's rows have no activation; the first with one is the release's step.
            let first = rec
                .iter()
                .position(|s| s.act.iter().any(|a| *a > 0.0))
                .unwrap();
            assert!((rec[first - 1].t - sc.hold_s).abs() < 0.6 * sc.integration.dt_s);
            let (held, released) = (&rec[first - 1], &rec[first]);
            for i in 0..3 {
                let (h, r) = (held.torque[i], released.torque[i]);
                if h <= 0.0 {
                    // Gravity needs no extension here (SJ+50kg's ankle on the Hunt–Crossley
                    // contact: -5 N m); the generator cannot pull, so it starts at 0.
                    assert!(
                        released.act[i] == 0.0 && r == 0.0,
                        "{name} {contact} joint {i}: {h} -> {r}"
                    );
                    continue;
                }
                assert!(
                    (r - h).abs() < 2e-3 * h.max(50.0),
                    "{name} {contact} joint {i}: {h} -> {r} N m"
                );
                assert!(
                    released.act[i] > 0.0 && released.act[i] < 1.0,
                    "{name} {contact} joint {i}"
                );
            }
            // The default start for contrast: the knee's torque steps by more than 10 N m.
            let plain = run(&scene(name, &[Override::Contact(contact.into())]));
            let (h, r) = (&plain.record[first - 1], &plain.record[first]);
            assert!(
                (r.torque[1] - h.torque[1]).abs() > 10.0,
                "{name} {contact}: the default start steps"
            );
        }
    }
}

/// A load the knee cannot hold at the start posture (SJ+50kg's knee holds about 92 kg
/// statically) makes its `Hold` above full activation: refused, naming the field, exit 2.
#[test]
fn a_hold_above_full_activation_is_refused_by_name() {
    let o = squatjump(&[
        "run",
        scene_path("sj_50kg.ron").to_str().unwrap(),
        "--load",
        "120",
        "--set",
        "activation.timing.knee.initial=Hold",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("activation.timing.knee.initial") && err.contains("Hold needs"),
        "{err}"
    );
    assert!(Model::try_build(&scene(
        "sj_50kg.ron",
        &[
            Override::Load(120.0),
            Override::Set("activation.timing.knee.initial=Hold".into())
        ]
    ))
    .is_err());
}

/// `Hold` goes through a written scene as `Hold`, and the scene runs to the same jump.
#[test]
fn hold_is_written_back_as_hold() {
    let sc = scene("sj_bw.ron", &sets(&ALL_HOLD));
    let text = to_ron(&sc).unwrap();
    assert!(text.contains("initial: Hold"), "{text}");
    let back = parse_scene(std::path::Path::new("written.ron"), &text, &[]).unwrap();
    assert_eq!(back.activation.timing.knee.initial, Initial::Hold);
    let (a, b) = (run(&sc), run(&back));
    assert_eq!(a.record.len(), b.record.len());
    assert_eq!(
        a.record.last().unwrap().com[1].to_bits(),
        b.record.last().unwrap().com[1].to_bits()
    );
}
