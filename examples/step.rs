//! Steps one scene from code and prints a short table every 10 ms: joint angles, vertical
//! ground reaction force and the vertical velocity of the centre of mass, until landing; marks
//! toe-off and ends with the jump height. The program form of the quick start in `src/lib.rs`.
//!
//! `cargo run --release --example step [-- SCENE.ron]` (default `scenes/sj_bw.ron`).

use std::path::PathBuf;

use squatjump::rollout::{Protocol, Rollout, RolloutOptions, StopAt};
use squatjump::{load_scene, Model};

fn main() -> Result<(), squatjump::Error> {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/sj_bw.ron"));
    let scene = load_scene(&path, &[])?;
    let model = Model::build(&scene);
    let mut rollout = Rollout::new(
        &model,
        RolloutOptions {
            protocol: Protocol::SquatJump(StopAt::Landing),
            ..RolloutOptions::default()
        },
    );
    // One row every 10 ms of simulated time.
    let every = (0.010 / scene.integration.dt_s).round().max(1.0) as usize;
    println!(
        "{} — dt {} s, hold {} s, toe-off under {} N",
        scene.name, scene.integration.dt_s, scene.hold_s, scene.toe_off_threshold_n
    );
    println!(
        "{:>7} {:>7} {:>7} {:>7} {:>8} {:>8}",
        "t (s)", "hip", "knee", "ankle", "GRF", "COM vy"
    );
    println!(
        "{:>7} {:>7} {:>7} {:>7} {:>8} {:>8}",
        "", "deg", "deg", "deg", "N", "m/s"
    );
    let mut toe_off_seen = false;
    loop {
        let running = rollout.step();
        let Some(s) = rollout.latest().copied() else {
            break;
        };
        let toe_off_now = !toe_off_seen && rollout.toe_off().is_some();
        if rollout.steps() % every == 0 || toe_off_now || !running {
            let [hip, knee, ankle] = s.angle.map(f64::to_degrees);
            println!(
                "{:>7.3} {:>7.1} {:>7.1} {:>7.1} {:>8.0} {:>8.3}",
                s.t, hip, knee, ankle, s.grf_y, s.com_v[1]
            );
        }
        if toe_off_now {
            toe_off_seen = true;
            let t = rollout.toe_off().expect("toe-off");
            let h = t.com_v[1].max(0.0).powi(2) / (2.0 * scene.gravity_m_s2);
            println!(
                "  toe-off at {:.4} s: COM vy {:.3} m/s, jump height {:.3} m",
                t.t, t.com_v[1], h
            );
        }
        if !running {
            break;
        }
    }
    let outcome = rollout.outcome().map_or("running", |o| o.name());
    println!("outcome: {outcome} after {} steps", rollout.steps());
    Ok(())
}
