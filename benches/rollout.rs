//! Rollout throughput: one physics step; one rollout of each shipped scene (to toe-off and to
//! the scene's end time, throughput in steps so criterion reports steps/s); building and cloning the world;
//! a batch of 64 rollouts on 1 and on 2 threads (throughput in rollouts/s), rerunning the hold
//! in every rollout and starting every rollout from one hold snapshot; taking the snapshot.
//!
//! `cargo bench --bench rollout`

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use squatjump::rollout::Rollout;
use squatjump::{load_scene, simulate, Model, Protocol, RolloutOptions, StopAt};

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
        for (label, stop) in [("toe-off", StopAt::ToeOff), ("end", StopAt::End)] {
            let options = RolloutOptions {
                protocol: Protocol::SquatJump(stop),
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
        b.iter(|| black_box(Rollout::new(&m, RolloutOptions::default()).steps()))
    });
}

/// 64 rollouts of SJbw to toe-off, timings drawn by seed, on 1 and on 2 threads.
fn batches(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/sj_bw.ron");
    let scene = load_scene(&path, &[]).unwrap();
    let timings = squatjump::bench::draw_timings(&scene, 64, 1);
    let mut g = c.benchmark_group("batch64/toe-off");
    g.throughput(Throughput::Elements(64));
    g.sample_size(10);
    for threads in [1, 2] {
        use squatjump::bench::Start;
        for (label, start) in [
            ("rerun-hold", Start::FromZero),
            ("hold-snapshot", Start::FromHold),
            ("16-per-world", Start::Together(16)),
        ] {
            g.bench_function(format!("{threads}-thread/{label}"), |b| {
                b.iter(|| {
                    squatjump::bench::run_batch_with(
                        &scene,
                        &timings,
                        threads,
                        StopAt::ToeOff,
                        start,
                        &|| {},
                    )
                    .unwrap()
                    .len()
                })
            });
        }
    }
    g.finish();
    let m = Model::build(&scene);
    c.bench_function("setup/hold_snapshot", |b| {
        b.iter(|| black_box(squatjump::rollout::HoldSnapshot::new(&m).unwrap().steps()))
    });
    c.bench_function("setup/hold_snapshot_16_per_world", |b| {
        b.iter(|| {
            black_box(
                squatjump::rollout::BatchSnapshot::new(&m, 16)
                    .unwrap()
                    .copies(),
            )
        })
    });
}

fn step(c: &mut Criterion) {
    // One physics step in the middle of the SJbw push-off (state advanced to t = 0.15 s).
    let m = model("sj_bw");
    let mut g = c.benchmark_group("step");
    g.bench_function("sj_bw_push_off", |b| {
        b.iter_batched_ref(
            || {
                let mut r = Rollout::new(&m, RolloutOptions::default());
                while r.t() < 0.15 {
                    r.step();
                }
                r
            },
            |r| black_box(r.step()),
            criterion::BatchSize::SmallInput,
        )
    });
    g.finish();
}

criterion_group!(benches, rollouts, setup, batches, step);
criterion_main!(benches);
