//! Time-step convergence of the jump height: for each shipped scene, its own timings and `N`
//! timing sets drawn by seed inside its search bounds (`bench::draw_timings`), the jump height
//! at the scene's dt and at dt / 2, and the largest change. The full version of the check
//! `tests/it/physics.rs` runs on 16 sets of SJbw.
//!
//! `cargo run --release --example diag_convergence [-- --sets N --seed S --interpolate --scene NAME --set FIELD=VALUE ...]`
//! (`--scene`: only that shipped scene, repeatable)
//! (`--interpolate`: toe-off at the threshold crossing inside the step, GRF and COM velocity
//! linear across it, instead of at the end of the step)

use std::path::Path;

use squatjump::analysis::summarize;
use squatjump::bench::draw_timings;
use squatjump::{load_scene, simulate, Model, Override, Protocol, RolloutOptions, Scene, StopAt};

/// Jump height, m, and toe-off time, s: at the end of the toe-off step, or (`interpolate`) at
/// the threshold crossing inside it, with the GRF and the COM velocity linear between the
/// rows before and at toe-off.
fn height(scene: &Scene, interpolate: bool) -> (Option<f64>, Option<f64>) {
    let r = simulate(
        &Model::build(scene),
        RolloutOptions {
            protocol: Protocol::SquatJump(StopAt::ToeOff),
            ..RolloutOptions::default()
        },
    );
    let s = summarize(&r);
    match (interpolate, r.toe_off) {
        // A rollout that interpolates its own toe-off (the Hunt–Crossley contact) is not
        // interpolated again: its rows' GRF is the force applied over each step.
        (true, Some(i)) if i > 0 && r.take_off.is_none() => {
            let (a, b) = (&r.record[i - 1], &r.record[i]);
            let thr = scene.toe_off_threshold_n;
            let f = ((a.grf_y - thr) / (a.grf_y - b.grf_y)).clamp(0.0, 1.0);
            let v = a.com_v[1] + f * (b.com_v[1] - a.com_v[1]);
            let h = v.max(0.0).powi(2) / (2.0 * scene.gravity_m_s2);
            (Some(h), Some(a.t + f * (b.t - a.t)))
        }
        _ => (s.jump_height_m, s.toe_off_time_s),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (mut sets, mut seed, mut overrides, mut interpolate) = (16usize, 1u64, Vec::new(), false);
    let mut only: Vec<String> = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().cloned().unwrap_or_default();
        match a.as_str() {
            "--sets" => sets = value().parse().expect("--sets N"),
            "--seed" => seed = value().parse().expect("--seed S"),
            "--set" => overrides.push(Override::Set(value())),
            "--interpolate" => interpolate = true,
            "--scene" => only.push(value()),
            other => {
                eprintln!("diag_convergence: unknown argument {other}\nusage: diag_convergence [--sets N] [--seed S] [--interpolate] [--scene NAME]... [--set FIELD=VALUE]...");
                std::process::exit(2);
            }
        }
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let names = ["sj_bw", "sj_bw_model_a", "sj_25kg", "sj_50kg"];
    for name in names
        .into_iter()
        .filter(|n| only.is_empty() || only.iter().any(|o| o == n))
    {
        let scene = load_scene(&dir.join(format!("{name}.ron")), &overrides).unwrap();
        let dt = scene.integration.dt_s;
        let mut timings = vec![scene.activation.timing];
        timings.extend(draw_timings(&scene, sets, seed));
        let (mut worst, mut over) = (0.0f64, 0);
        for (i, t) in timings.iter().enumerate() {
            let mut a = scene.clone();
            a.activation.timing = *t;
            let mut b = a.clone();
            b.integration.dt_s = dt / 2.0;
            let ((h1, t1), (h2, t2)) = (height(&a, interpolate), height(&b, interpolate));
            match (h1, h2) {
                (Some(h1), Some(h2)) => {
                    let d = (h2 - h1) * 1e3;
                    worst = worst.max(d.abs());
                    over += usize::from(d.abs() >= 0.5);
                    println!(
                        "{name} set {i:2}: h {:.4} m, dh {d:+.3} mm, toe-off {:.5} / {:.5} s",
                        h1,
                        t1.unwrap_or(f64::NAN),
                        t2.unwrap_or(f64::NAN)
                    );
                    if d.abs() >= 1.0 {
                        println!("    timing {t:?}");
                    }
                }
                _ => println!("{name} set {i:2}: no jump ({h1:?}, {h2:?})"),
            }
        }
        println!(
            "{name}: dt {dt} s, largest |dh| {worst:.3} mm over {} sets ({over} at 0.5 mm or more)",
            timings.len()
        );
    }
}
