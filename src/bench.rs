//! Rollout throughput: batches of rollouts with activation timings drawn by seed inside the
//! scene's search bounds (so that contact histories differ), run on a thread pool of a given
//! size and timed one by one. Used by `squatjump bench` and the criterion benchmarks.

use std::time::Instant;

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::model::Model;
use crate::rollout::{
    simulate, BatchError, BatchSnapshot, HoldSnapshot, Protocol, RolloutOptions, StopAt,
};
use crate::scene::{Joints, Ramp, Scene};

/// The original package's wall time for one rollout, s.
pub const ORIGINAL_ROLLOUT_S: f64 = 2.0;

/// A value drawn uniformly on a 1 ms grid within [lo, hi] (docs/model.md §10's resolution).
fn draw_ms(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    let (lo_ms, hi_ms) = ((lo * 1e3).round() as u64, (hi * 1e3).round() as u64);
    let n = hi_ms.saturating_sub(lo_ms) + 1;
    (lo_ms + rng.next_u64() % n) as f64 * 1e-3
}

/// `n` activation timings drawn by `seed` inside the scene's search bounds: ramps for all
/// three joints, onsets for knee and ankle (the hip is the reference, onset 0), initial
/// activations as in the scene.
pub fn draw_timings(scene: &Scene, n: usize, seed: u64) -> Vec<Joints<Ramp>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let b = scene.search_bounds;
    let base = scene.activation.timing;
    (0..n)
        .map(|_| {
            let mut t = base;
            t.hip.ramp_s = draw_ms(&mut rng, b.ramp_s);
            t.hip.onset_s = 0.0;
            t.knee.ramp_s = draw_ms(&mut rng, b.ramp_s);
            t.knee.onset_s = draw_ms(&mut rng, b.onset_s);
            t.ankle.ramp_s = draw_ms(&mut rng, b.ramp_s);
            t.ankle.onset_s = draw_ms(&mut rng, b.onset_s);
            t
        })
        .collect()
}

/// One timed rollout of a batch.
#[derive(Debug, Clone, Copy)]
pub struct Timed {
    /// Physics steps taken.
    pub steps: usize,
    /// Simulated time, s.
    pub sim_s: f64,
    /// Wall time of this rollout (building its model included), s; of a rollout stepped in
    /// a group, its group's wall time over the group's size.
    pub wall_s: f64,
    /// Rollouts stepped together in this rollout's world (1: alone), consecutive in a batch.
    pub group: usize,
    /// Jump height, m (`None` without a jump) — the same for a seed whatever the threads.
    pub jump_height_m: Option<f64>,
}

/// Runs one rollout per timing on a pool of `threads` threads, calling `tick` after each.
/// Results come back in the order of `timings`.
pub fn run_batch(
    scene: &Scene,
    timings: &[Joints<Ramp>],
    threads: usize,
    stop: StopAt,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<Timed>> {
    run_batch_with(scene, timings, threads, stop, Start::FromZero, tick)
}

/// How [`run_batch_with`] starts its rollouts. The results are bit-identical whichever it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// Each rollout from t = 0 in a clone of its model's world.
    FromZero,
    /// Each rollout from one [`HoldSnapshot`] of the scene: the hold is simulated once (its
    /// wall time is not in any rollout's `wall_s`), and each rollout's `steps` are the steps it
    /// took itself (the push-off and after); `sim_s` is still its whole simulated time.
    FromHold,
    /// From the hold, this many rollouts at a time stepped in one world
    /// ([`BatchSnapshot`]); each rollout's `wall_s` is its group's wall time over the
    /// group's size. Scenes that cannot be batched (a compliant plate, multibody joints)
    /// run as `FromHold`.
    Together(usize),
}

/// [`run_batch`], with the rollouts started as `start` says.
pub fn run_batch_with(
    scene: &Scene,
    timings: &[Joints<Ramp>],
    threads: usize,
    stop: StopAt,
    start: Start,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<Timed>> {
    let base = match start {
        Start::FromZero => None,
        Start::FromHold | Start::Together(_) => Some(Model::try_build(scene)?),
    };
    let together = match (start, &base) {
        (Start::Together(k), Some(base)) if k > 1 => match BatchSnapshot::new(base, k) {
            Ok(b) => Some(b),
            Err(BatchError::NotCopyable) => None,
            Err(e) => return Err(Error::internal(format!("batch of {k}: {e}"))),
        },
        _ => None,
    };
    // One rollout per world from the hold: asked for, or the scene cannot be batched.
    let snapshot = match (&base, &together) {
        (Some(base), None) => Some(
            HoldSnapshot::new(base).map_err(|e| Error::internal(format!("hold snapshot: {e}")))?,
        ),
        _ => None,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::internal(format!("thread pool of {threads}: {e}")))?;
    let options = RolloutOptions {
        protocol: Protocol::SquatJump(stop),
        ..RolloutOptions::default()
    };
    let skipped = match (&together, &snapshot) {
        (Some(b), _) => b.steps().0,
        (None, Some(s)) => s.steps().0,
        (None, None) => 0,
    };
    let model_of = |timing: &Joints<Ramp>| {
        let mut sc = scene.clone();
        sc.activation.timing = *timing;
        Model::build(&sc)
    };
    let timed = |result: &crate::rollout::RolloutResult, wall_s: f64, group: usize| Timed {
        steps: result.steps - skipped,
        sim_s: result.steps as f64 * result.dt,
        wall_s,
        group,
        jump_height_m: crate::analysis::summarize(result).jump_height_m,
    };
    if let Some(batch) = &together {
        let groups: Vec<&[Joints<Ramp>]> = timings.chunks(batch.copies()).collect();
        let done: Vec<Vec<Timed>> = pool.install(|| {
            groups
                .par_iter()
                .map(|group| {
                    let start = Instant::now();
                    let models: Vec<Model> = group.iter().map(model_of).collect();
                    let refs: Vec<&Model> = models.iter().collect();
                    let results = batch
                        .run(&refs, options)
                        .expect("same scene, other timings");
                    let wall_s = start.elapsed().as_secs_f64() / group.len() as f64;
                    results
                        .iter()
                        .map(|r| {
                            tick();
                            timed(r, wall_s, group.len())
                        })
                        .collect()
                })
                .collect()
        });
        return Ok(done.into_iter().flatten().collect());
    }
    Ok(pool.install(|| {
        timings
            .par_iter()
            .map(|timing| {
                let start = Instant::now();
                let model = model_of(timing);
                let result = match &snapshot {
                    None => simulate(&model, options),
                    Some(snap) => snap
                        .rollout(&model, options)
                        .expect("same scene, other timings")
                        .run(),
                };
                let wall_s = start.elapsed().as_secs_f64();
                tick();
                timed(&result, wall_s, 1)
            })
            .collect()
    }))
}

/// What `squatjump bench --json` reports.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// Rollouts run.
    pub rollouts: usize,
    /// Threads of the pool.
    pub threads: usize,
    /// Wall time of the whole batch, s.
    pub wall_s: f64,
    /// Rollouts per wall second.
    pub rollouts_per_s: f64,
    /// Physics steps per wall second (all threads).
    pub steps_per_s: f64,
    /// Wall time of one step on one thread, µs (sum of rollout times over steps).
    pub us_per_step: f64,
    /// Simulated seconds per wall second (all threads).
    pub sim_s_per_wall_s: f64,
    /// Median wall time of one rollout, ms (of rollouts stepped in groups, each one's
    /// group time over the group's size: see `median_group_ms`).
    pub median_rollout_ms: f64,
    /// 10th and 90th percentiles of one rollout's wall time, ms (as `median_rollout_ms`).
    pub rollout_ms_p10_p90: [f64; 2],
    /// Mean wall time of one rollout, ms.
    pub mean_rollout_ms: f64,
    /// Most rollouts stepped together in one world (1: each rollout alone, timed itself).
    pub rollouts_per_group: usize,
    /// Groups timed (the rollouts when each is alone).
    pub groups: usize,
    /// Median wall time of one group of rollouts stepped together, ms (`None`: alone).
    pub median_group_ms: Option<f64>,
    /// 10th and 90th percentiles of one group's wall time, ms (`None`: alone).
    pub group_ms_p10_p90: Option<[f64; 2]>,
    /// Mean steps per rollout.
    pub mean_steps: f64,
    /// Throughput over the original package's 2 s per rollout.
    pub speedup_vs_original: f64,
}

/// The `q` quantile of some values (the nearest rank; 0 of none).
fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        0.0
    } else {
        v[((v.len() - 1) as f64 * q).round() as usize]
    }
}

/// Summarises a timed batch.
pub fn report(timed: &[Timed], threads: usize, wall_s: f64) -> BenchReport {
    let n = timed.len().max(1) as f64;
    let steps: usize = timed.iter().map(|t| t.steps).sum();
    let sim: f64 = timed.iter().map(|t| t.sim_s).sum();
    let busy: f64 = timed.iter().map(|t| t.wall_s).sum();
    let ms: Vec<f64> = timed.iter().map(|t| t.wall_s * 1e3).collect();
    // One time per group: a group's rollouts are consecutive and share its time.
    let mut group_ms = Vec::new();
    let mut i = 0;
    while i < timed.len() {
        let g = timed[i].group.max(1);
        group_ms.push(timed[i].wall_s * g as f64 * 1e3);
        i += g;
    }
    let per_group = timed.iter().map(|t| t.group).max().unwrap_or(1).max(1);
    let grouped = per_group > 1;
    let rollouts_per_s = timed.len() as f64 / wall_s;
    BenchReport {
        rollouts: timed.len(),
        threads,
        wall_s,
        rollouts_per_s,
        steps_per_s: steps as f64 / wall_s,
        us_per_step: busy / steps.max(1) as f64 * 1e6,
        sim_s_per_wall_s: sim / wall_s,
        median_rollout_ms: quantile(&ms, 0.5),
        rollout_ms_p10_p90: [quantile(&ms, 0.1), quantile(&ms, 0.9)],
        mean_rollout_ms: busy / n * 1e3,
        rollouts_per_group: per_group,
        groups: group_ms.len(),
        median_group_ms: grouped.then(|| quantile(&group_ms, 0.5)),
        group_ms_p10_p90: grouped.then(|| [quantile(&group_ms, 0.1), quantile(&group_ms, 0.9)]),
        mean_steps: steps as f64 / n,
        speedup_vs_original: rollouts_per_s * ORIGINAL_ROLLOUT_S,
    }
}
