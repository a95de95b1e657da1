//! The last milliseconds before toe-off, part by part: why the jump height of a drawn timing
//! set moves by more than 1 mm when dt is halved (docs/performance.md, "What was tried").
//!
//! For one scene and one timing set it runs the push-off at the scene's dt, dt / 2 and dt / 4
//! and prints, for each step of the last `--window` seconds before toe-off: the vertical and
//! horizontal GRF (N) and the vertical contact force on each part, the foot polygon and toe
//! links 1 to 5 from the ball (N, contact impulse over the step / dt). Then the toe-off time,
//! the COM vertical velocity and the jump height at each dt.
//!
//! `cargo run --release --example diag_toe_off_tail [-- SCENE [--timing-set K] [--window S] [--set FIELD=VALUE ...]]`
//! (`SCENE` a path or a shipped scene's name, default `sj_bw`; `--timing-set 0` the scene's own
//! timings, `K` ≥ 1 the K-th set `bench::draw_timings(scene, 16, 1)` draws, as
//! `examples/diag_convergence.rs` numbers them; default window 0.004 s)

use std::path::{Path, PathBuf};

use squatjump::analysis::summarize;
use squatjump::bench::draw_timings;
use squatjump::rollout::Rollout;
use squatjump::{load_scene, Model, Override, Protocol, RolloutOptions, StopAt};

/// One step's vertical contact force on each model part (foot polygon, toe links), N.
fn part_forces(r: &Rollout<'_>, model: &Model) -> Vec<f64> {
    let w = &r.world;
    let h = &model.placement.handles;
    let plate = h.plate_collider;
    let dt = model.scene.integration.dt_s;
    let parts: Vec<_> = std::iter::once(h.foot)
        .chain(h.toe.iter().copied())
        .collect();
    let mut force = vec![0.0; parts.len()];
    for pair in w.narrow_phase.contact_pairs_with(plate) {
        let (other, sign) = if pair.collider1 == plate {
            (pair.collider2, 1.0)
        } else {
            (pair.collider1, -1.0)
        };
        let Some(body) = w.colliders.get(other).and_then(|c| c.parent()) else {
            continue;
        };
        let Some(i) = parts.iter().position(|&b| b == body) else {
            continue;
        };
        for m in pair.solver_manifolds() {
            let ny = m.data.normal.y;
            for p in &m.points {
                force[i] += sign * ny * p.data.impulse / dt;
            }
        }
    }
    force
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (mut scene_arg, mut set, mut window, mut overrides) =
        ("sj_bw".to_string(), 4usize, 0.004, Vec::new());
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().cloned().unwrap_or_default();
        match a.as_str() {
            "--timing-set" => set = value().parse().expect("--timing-set K"),
            "--window" => window = value().parse().expect("--window S"),
            "--set" => overrides.push(Override::Set(value())),
            other if !other.starts_with('-') => scene_arg = other.to_string(),
            other => {
                eprintln!("diag_toe_off_tail: unknown argument {other}\nusage: diag_toe_off_tail [SCENE] [--timing-set K] [--window S] [--set FIELD=VALUE]...");
                std::process::exit(2);
            }
        }
    }
    let path = if Path::new(&scene_arg).exists() {
        PathBuf::from(&scene_arg)
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{scene_arg}.ron"))
    };
    let scene = load_scene(&path, &overrides).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let timing = match set {
        0 => scene.activation.timing,
        k => draw_timings(&scene, 16.max(k), 1)[k - 1],
    };
    let mut summary = Vec::new();
    for factor in [1.0, 0.5, 0.25] {
        let mut s = scene.clone();
        s.activation.timing = timing;
        s.integration.dt_s *= factor;
        let model = Model::build(&s);
        let options = RolloutOptions {
            protocol: Protocol::SquatJump(StopAt::ToeOff),
            ..RolloutOptions::default()
        };
        // The push-off once to find toe-off, then again printing its last `window` s.
        let first = Rollout::new(&model, options).run();
        let Some(to) = first.toe_off else {
            println!("dt {} s: no toe-off", s.integration.dt_s);
            continue;
        };
        let t_to = first.record[to].t;
        println!(
            "dt {} s (t, vertical GRF, horizontal GRF | foot polygon, toe links 1-5 from the ball; N)",
            s.integration.dt_s
        );
        let mut r = Rollout::new(&model, options);
        while r.step() {
            if r.t() < t_to - window - 1e-12 {
                continue;
            }
            let row = r.record().last().expect("a step records a row");
            let parts: Vec<String> = part_forces(&r, &model)
                .iter()
                .map(|f| format!("{f:6.1}"))
                .collect();
            println!(
                "  {:.5} {:7.1} {:7.1} | {}",
                r.t(),
                row.grf_y,
                row.grf_x,
                parts.join(" ")
            );
        }
        let sm = summarize(&first);
        summary.push((
            s.integration.dt_s,
            t_to,
            sm.com_vy_toe_off_m_s,
            sm.jump_height_m,
        ));
    }
    for (dt, t, v, h) in summary {
        println!(
            "dt {dt:.6} s: toe-off {t:.5} s, COM vy {:.5} m/s, jump height {:.2} mm",
            v.unwrap_or(f64::NAN),
            h.unwrap_or(f64::NAN) * 1e3
        );
    }
}
