//! What the flight's extra toe iterations buy and cost: SJbw to landing on its own timings
//! and 16 drawn sets (`bench::draw_timings(scene, 16, 1)`), for 32 (shipped), 16, 8, 4 and 0
//! extra solver iterations of the toe links after toe-off. Prints the wall time of the 17
//! rollouts, the diverged count and each set's flight-time height (g t² / 8), mm.
//!
//! `cargo run --release --example diag_flight_iterations [-- SCENE]` (a path or a shipped scene's
//! name, default `sj_bw`)

use std::path::{Path, PathBuf};
use std::time::Instant;

use squatjump::analysis::extras;
use squatjump::bench::draw_timings;
use squatjump::{load_scene, simulate, Model, Override, Protocol, RolloutOptions, StopAt};

fn main() {
    let arg = std::env::args().nth(1).unwrap_or_else(|| "sj_bw".into());
    let path = if Path::new(&arg).exists() {
        PathBuf::from(&arg)
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{arg}.ron"))
    };
    for flight in [32usize, 16, 8, 4, 0] {
        let set = format!("integration.toe_extra_iterations.flight={flight}");
        let scene = load_scene(&path, &[Override::Set(set)]).unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        });
        let mut timings = vec![scene.activation.timing];
        timings.extend(draw_timings(&scene, 16, 1));
        let start = Instant::now();
        let (mut heights, mut diverged) = (String::new(), 0);
        for t in &timings {
            let mut s = scene.clone();
            s.activation.timing = *t;
            let options = RolloutOptions {
                protocol: Protocol::SquatJump(StopAt::Landing),
                ..RolloutOptions::default()
            };
            let r = simulate(&Model::build(&s), options);
            diverged += usize::from(r.divergence.is_some());
            let h = extras(&r).flight_height_m.unwrap_or(f64::NAN);
            heights += &format!(" {:.1}", h * 1e3);
        }
        println!(
            "flight extra iterations {flight:2}: {:.2} s for {} rollouts, {diverged} diverged; flight-time heights, mm:{heights}",
            start.elapsed().as_secs_f64(),
            timings.len()
        );
    }
}
