//! Helpers shared by the end-to-end tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use squatjump::search::{Method, SearchOptions};
use squatjump::{
    load_scene, Model, Override, Protocol, RolloutOptions, RolloutResult, Scene, StopAt,
};

/// The shipped scenes.
pub const SHIPPED: [&str; 4] = [
    "sj_bw.ron",
    "sj_bw_model_a.ron",
    "sj_25kg.ron",
    "sj_50kg.ron",
];

/// Path of a shipped scene.
pub fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

/// Loads a shipped scene with overrides.
pub fn scene(name: &str, overrides: &[Override]) -> Scene {
    load_scene(&scene_path(name), overrides).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// `--set` overrides from strings.
pub fn sets(exprs: &[&str]) -> Vec<Override> {
    exprs
        .iter()
        .map(|s| Override::Set((*s).to_string()))
        .collect()
}

/// The largest change of the jump height (mm) when dt is halved, over 16 activation timing
/// sets drawn by seed 1 inside `base`'s search bounds (`bench::draw_timings`), each run to
/// toe-off; and how many sets jump at both steps (some do not leave the ground at all).
pub fn largest_dt_halving_change_mm(base: &Scene) -> (f64, usize) {
    let options = RolloutOptions {
        protocol: Protocol::SquatJump(StopAt::ToeOff),
        ..RolloutOptions::default()
    };
    let h = |sc: &Scene| {
        squatjump::analysis::summarize(&squatjump::simulate(&Model::build(sc), options))
            .jump_height_m
    };
    let (mut worst, mut jumps) = (0.0f64, 0);
    for timing in squatjump::bench::draw_timings(base, 16, 1) {
        let mut a = base.clone();
        a.activation.timing = timing;
        let mut b = a.clone();
        b.integration.dt_s = a.integration.dt_s / 2.0;
        if let (Some(h1), Some(h2)) = (h(&a), h(&b)) {
            worst = worst.max((h1 - h2).abs() * 1e3);
            jumps += 1;
        }
    }
    (worst, jumps)
}

/// Runs a scene to landing.
pub fn run(scene: &Scene) -> RolloutResult {
    let model = Model::build(scene);
    squatjump::simulate(
        &model,
        RolloutOptions {
            protocol: Protocol::SquatJump(StopAt::Landing),
            ..RolloutOptions::default()
        },
    )
}

/// The horizontal impulse the force plate read over the push-off (the integral of GRF_x to the
/// toe-off row, N s) and the horizontal momentum M v_x at that row, N s.
pub fn horizontal_impulse_and_momentum(res: &RolloutResult) -> (f64, f64) {
    let to = res.toe_off.expect("toe-off");
    let impulse: f64 = res.record[..=to].iter().map(|s| s.grf_x * res.dt).sum();
    (impulse, res.total_mass_kg * res.record[to].com_v[0])
}

/// A scratch directory for a test, emptied first.
pub fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Search options of the tests: seed 5, no checkpoint, no resume, no early stop.
pub fn search_options(method: Method, budget: usize, threads: usize) -> SearchOptions {
    SearchOptions {
        method,
        seed: 5,
        budget,
        threads,
        checkpoint: None,
        resume: None,
        stop_after: None,
        stop_at: None,
        cancel: None,
    }
}

/// Simulated annealing from T0 = 10 with these settings, N_S = 10 cycles per step-length
/// adjustment, a lookahead of 2.
pub fn annealing(per_variable: usize, cooling: f64, t_min: f64) -> Method {
    Method::Annealing {
        t0: 10.0,
        cooling,
        per_variable,
        cycles: 10,
        t_min,
        lookahead: 2,
    }
}

/// Runs the binary with `args` from the package root, outside any Slurm array (a sweep reads
/// its shard from `SLURM_ARRAY_TASK_*`).
pub fn squatjump(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_squatjump"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .env_remove("SLURM_ARRAY_TASK_MIN")
        .output()
        .expect("run squatjump")
}

/// A run's standard output, as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A run's standard error, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The lowest point of the segments' axes (ankle, knee, hip, vertex) over a record of poses,
/// relative to the floor (the plate's top at the start), m.
pub fn lowest_axis_point_m(scene: &squatjump::Scene, poses: &[squatjump::rollout::Pose]) -> f64 {
    let s = &scene.subject;
    let lengths = [s.shanks.length_m, s.thighs.length_m, s.upper_body.length_m];
    let floor = poses.first().map_or(0.0, |p| f64::from(p.plate_top_y));
    let mut lowest = f64::INFINITY;
    for p in poses {
        for (seg, l) in p.segments[1..].iter().zip(lengths) {
            let (y, a) = (f64::from(seg[1]), f64::from(seg[2]));
            lowest = lowest.min(y).min(y + l * a.sin());
        }
    }
    lowest - floor
}
