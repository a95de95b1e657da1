//! How much of the flight the lab's measurement needs (docs/model.md §10.2): a scene run to
//! landing and measured as its `measurement` says (the athlete's lab if it has none) with
//! 0 to 0.3 s of the flight, against the raw values.
//!
//! `cargo run --release --example diag_measured -- SCENE [--set FIELD=VALUE ...]`

use std::path::Path;

use squatjump::analysis::{measured_over, summarize};
use squatjump::{load_scene, simulate, Model, Override, RolloutOptions};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: diag_measured SCENE [--set FIELD=VALUE]...");
        std::process::exit(2);
    };
    let sets: Vec<Override> = (args[1..].chunks(2))
        .filter(|c| c[0] == "--set" && c.len() == 2)
        .map(|c| Override::Set(c[1].clone()))
        .collect();
    let scene = load_scene(Path::new(path), &sets).unwrap_or_else(|e| {
        eprintln!("diag_measured: {e}");
        std::process::exit(2)
    });
    let lab = scene.measurement.unwrap_or_default();
    let r = simulate(&Model::build(&scene), RolloutOptions::landing());
    let raw = summarize(&r);
    let (a, w) = (raw.angles_toe_off_rad, raw.peak_omega_rad_s);
    println!("flight (s)  toe-off angles (deg)      peak ω (deg/s)        peak GRF (N)");
    if let (Some(a), Some(w), Some(g)) = (a, w, raw.peak_grf_n) {
        let d = f64::to_degrees;
        println!(
            "raw         {:6.1} {:6.1} {:6.1}   {:6.0} {:6.0} {:6.0}   {g:6.0}",
            d(a.hip),
            d(a.knee),
            d(a.ankle),
            d(w.hip),
            d(w.knee),
            d(w.ankle)
        );
    }
    for flight in [0.0, 0.05, 0.1, 0.15, 0.2, 0.3] {
        let Some(m) = measured_over(&r, &lab, flight) else {
            println!("{flight:<10}  nothing to measure");
            continue;
        };
        let (a, w, d) = (m.angles_toe_off_rad, m.peak_omega_rad_s, f64::to_degrees);
        println!(
            "{flight:<10}  {:6.1} {:6.1} {:6.1}   {:6.0} {:6.0} {:6.0}   {:6.0}",
            d(a.hip),
            d(a.knee),
            d(a.ankle),
            d(w.hip),
            d(w.knee),
            d(w.ankle),
            m.peak_grf_n
        );
    }
}
