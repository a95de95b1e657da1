//! A user's own controller driving a squat jump (the library as a sandbox, like MuJoCo's
//! `ctrl`): the torque generators' torques scaled by a factor after the hold, and the same
//! with a PD assist toward full extension added. The jump height and the rest of the summary
//! are the library's (`analysis::summarize`).
//!
//! `cargo run --release --example controller [-- SCENE.ron]` (default `scenes/sj_bw.ron`).

use std::f64::consts::PI;
use std::path::PathBuf;

use squatjump::rollout::{ControlInput, Phase, Rollout, RolloutOptions, StopAt};
use squatjump::{analysis, load_scene, Model};

/// The generators' torques times `factor` after the hold (the holding torques unchanged, so
/// that the start posture is held as usual).
struct Scaled {
    factor: f64,
}

impl squatjump::rollout::Controller for Scaled {
    fn torques(&mut self, c: &ControlInput) -> [f64; 3] {
        match c.phase {
            Phase::Hold => c.drive_torques,
            _ => c.drive_torques.map(|t| self.factor * t),
        }
    }
}

fn main() -> Result<(), squatjump::Error> {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/sj_bw.ron"));
    let scene = load_scene(&path, &[])?;
    let model = Model::build(&scene);
    let options = RolloutOptions::jump(StopAt::Landing);
    println!("{}: jumps with the generators' torques scaled", scene.name);
    println!(
        "{:>8} {:>10} {:>10} {:>10}",
        "factor", "outcome", "toe-off s", "height m"
    );
    for factor in [0.8, 0.9, 1.0, 1.1] {
        let result = Rollout::new(&model, options).run_with(&mut Scaled { factor });
        let s = analysis::summarize(&result);
        println!(
            "{factor:>8.2} {:>10} {:>10} {:>10}",
            s.outcome.name(),
            s.toe_off_time_s.map_or("-".into(), |t| format!("{t:.4}")),
            s.jump_height_m.map_or("-".into(), |h| format!("{h:.4}")),
        );
    }
    // A closure is a controller too: during the push-off, a PD assist pulls hip and knee
    // toward full extension (pi) and the ankle toward 0.3 rad of plantar flexion, on top of
    // the generators (the assist's gains are the user's own choice).
    let (kp, kd) = (40.0, 2.0);
    let target = [PI, PI, 0.3];
    let mut assist = |c: &ControlInput| {
        let mut t = c.drive_torques;
        if c.phase == Phase::PushOff {
            for i in 0..3 {
                t[i] += kp * (target[i] - c.angle[i]) - kd * c.omega[i];
            }
        }
        t
    };
    let result = Rollout::new(&model, options).run_with(&mut assist);
    let s = analysis::summarize(&result);
    println!(
        "with a PD assist (kp {kp} N m/rad, kd {kd} N m s/rad): {}, jump height {}",
        s.outcome.name(),
        s.jump_height_m.map_or("-".into(), |h| format!("{h:.4} m")),
    );
    Ok(())
}
