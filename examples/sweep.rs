//! Varies one scene value in code, the barbell load (0 to 50 kg, with the bar and plate
//! inertia of docs/model.md §4), and runs the rollouts in parallel with rayon: toe-off time,
//! jump height and peak vertical GRF per load, with SJ+50kg's start posture and timings.
//!
//! `cargo run --release --example sweep`

use std::path::Path;

use rayon::prelude::*;
use squatjump::scene::Barbell;
use squatjump::{analysis, load_scene, simulate, Model, Protocol, RolloutOptions, StopAt};

fn main() -> Result<(), squatjump::Error> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/sj_50kg.ron");
    let base = load_scene(&path, &[])?;
    let distance = base.barbell.map_or(0.60, |b| b.distance_from_hip_m);
    let loads: Vec<f64> = (0..=10).map(|i| 5.0 * i as f64).collect();
    let options = RolloutOptions {
        protocol: Protocol::SquatJump(StopAt::ToeOff), // all the jump height needs
        ..RolloutOptions::default()
    };
    // One scene per load: the same condition with another barbell (None at 0 kg).
    let rows: Vec<(f64, analysis::RunSummary)> = loads
        .par_iter()
        .map(|&load| {
            let mut scene = base.clone();
            scene.barbell = Barbell::for_load(load, distance);
            let result = simulate(&Model::build(&scene), options);
            (load, analysis::summarize(&result))
        })
        .collect(); // in input order, whatever the thread count
    println!(
        "{} start posture and timings, rayon on {} thread(s)",
        base.name,
        rayon::current_num_threads()
    );
    println!(
        "{:>8} {:>11} {:>11} {:>9} {:>10}",
        "load kg", "outcome", "toe-off s", "h (m)", "peak GRF N"
    );
    for (load, s) in &rows {
        let f = |v: Option<f64>, p: usize| v.map_or("-".to_string(), |x| format!("{x:.p$}"));
        println!(
            "{load:>8.0} {:>11} {:>11} {:>9} {:>10}",
            s.outcome.name(),
            f(s.toe_off_time_s, 4),
            f(s.jump_height_m, 3),
            f(s.peak_grf_n, 0)
        );
    }
    Ok(())
}
