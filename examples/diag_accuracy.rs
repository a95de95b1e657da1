//! Accuracy and speed of the engine build in use, on the shipped scenes: the figures behind
//! docs/rapier.md's choice of f64 over f32 and impulse over multibody joints.
//!
//! `cargo run --release --example diag_accuracy [-- --set integration.joints=Multibody]`
//! `cargo run --release --no-default-features --features f32 --example diag_accuracy`

use std::path::Path;
use std::time::Instant;

use squatjump::analysis::{net_vertical_impulse, summarize};
use squatjump::engine::{DVec2, PRECISION};
use squatjump::rollout::Rollout;
use squatjump::{load_scene, simulate, Model, Override, Protocol, RolloutOptions, StopAt};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let overrides = match parse_overrides(&args) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("diag_accuracy: {e}\nusage: diag_accuracy [--set FIELD=VALUE]...");
            std::process::exit(2);
        }
    };
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    println!("rapier scalar: {PRECISION}; overrides: {args:?}");
    println!(
        "{:<16} {:>9} {:>11} {:>10} {:>10} {:>9} {:>11}",
        "scene", "h (m)", "J-Mv (%)", "gap (mm)", "toe (mm)", "steps", "ms/rollout"
    );
    for name in ["sj_bw", "sj_bw_model_a", "sj_25kg", "sj_50kg"] {
        let scene = match load_scene(&dir.join(format!("{name}.ron")), &overrides) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("diag_accuracy: {e}");
                std::process::exit(1);
            }
        };
        let model = Model::build(&scene);
        let opts = RolloutOptions {
            protocol: Protocol::SquatJump(StopAt::Landing),
            ..RolloutOptions::default()
        };
        let r = simulate(&model, opts);
        let s = summarize(&r);
        let Some(to) = r.toe_off else {
            println!("{name:<16} no toe-off ({})", r.outcome.name());
            continue;
        };
        let mv = r.total_mass_kg * r.record[to].com_v[1];
        let residual = 100.0 * (net_vertical_impulse(&r, to) - mv) / mv;
        let c = r.constraint;
        let gap = c
            .main_joint_gap_m
            .hip
            .max(c.main_joint_gap_m.knee)
            .max(c.main_joint_gap_m.ankle)
            .max(c.ball_gap_m);
        let mut times: Vec<f64> = (0..9)
            .map(|_| {
                let t = Instant::now();
                std::hint::black_box(simulate(&model, opts).steps);
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        times.sort_by(f64::total_cmp);
        println!(
            "{:<16} {:>9.5} {:>11.4} {:>10.4} {:>10.4} {:>9} {:>11.2}",
            name,
            s.jump_height_m.unwrap_or(f64::NAN),
            residual,
            gap * 1e3,
            c.toe_gap_m * 1e3,
            r.steps,
            times[4]
        );
    }
    // Free flight: no ground, no torques, thrown with a spin.
    let Ok(scene) = load_scene(&dir.join("sj_bw.ron"), &overrides) else {
        return;
    };
    let model = Model::build(&scene);
    let Some((a, drift)) = Rollout::free_flight_drift(&model, DVec2::new(0.8, 4.0), 3.0, 600)
    else {
        println!("free flight: ended early");
        return;
    };
    println!(
        "free flight, 600 steps: COM acceleration error {:.2e} m/s^2 ({:.4} % of g), angular momentum drift {:.4} %",
        (a.y + scene.gravity_m_s2).abs().max(a.x.abs()),
        100.0 * (a.y + scene.gravity_m_s2).abs() / scene.gravity_m_s2,
        100.0 * drift
    );
}

/// `--set FIELD=VALUE` pairs; anything else, or a `--set` without its value, is an error.
fn parse_overrides(args: &[String]) -> Result<Vec<Override>, String> {
    let mut out = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--set" => match it.next() {
                Some(v) => out.push(Override::Set(v.clone())),
                None => return Err("`--set` needs FIELD=VALUE".into()),
            },
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    Ok(out)
}
