//! Rollout throughput: one rollout of each shipped scene (to toe-off and to landing), building
//! and cloning the world. Throughput is in physics steps, so criterion reports steps/s.
//!
//! `cargo bench --bench rollout`

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use squatjump::rollout::Rollout;
use squatjump::{load_scene, simulate, Model, RolloutOptions, StopAt};

const SCENES: [&str; 4] = ["sj_bw", "sj_bw_model_a", "sj_25kg", "sj_50kg"];

fn model(name: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(format!("{name}.ron"));
    Model::build(&load_scene(&path, &[]).expect("shipped scene"))
}

fn rollouts(c: &mut Criterion) {
    for name in SCENES {
        let m = model(name);
        for (label, stop) in [("toe-off", StopAt::ToeOff), ("landing", StopAt::Landing)] {
            let options = RolloutOptions {
                stop,
                ..RolloutOptions::default()
            };
            let steps = simulate(&m, options).steps as u64;
            let mut g = c.benchmark_group(format!("rollout/{label}"));
            g.throughput(Throughput::Elements(steps));
            g.sample_size(20);
            g.bench_function(name, |b| b.iter(|| black_box(simulate(&m, options).steps)));
            g.finish();
        }
    }
}

fn setup(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/sj_bw.ron");
    let scene = load_scene(&path, &[]).unwrap();
    c.bench_function("setup/build_model", |b| {
        b.iter(|| black_box(Model::build(&scene).max_steps))
    });
    let m = Model::build(&scene);
    c.bench_function("setup/clone_world", |b| {
        b.iter(|| black_box(Rollout::new(&m, RolloutOptions::default()).steps))
    });
}

criterion_group!(benches, rollouts, setup);
criterion_main!(benches);
