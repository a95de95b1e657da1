//! `squatjump bench`: rollout throughput, N rollouts of drawn timings on T threads.

use squatjump::{bench, output};

use super::args::{SceneArgs, Until};
use super::out::{out, outln};
use super::progress::progress;

#[derive(clap::Args)]
/// `squatjump bench`.
pub(crate) struct BenchArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Number of rollouts.
    #[arg(long, default_value_t = 256)]
    rollouts: usize,
    /// Threads (default: the machine's cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Where each rollout stops.
    #[arg(long, value_enum, default_value = "toe-off")]
    until: Until,
    /// Seed of the drawn timings.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Simulate the hold in every rollout instead of once (by default every rollout
    /// starts from one snapshot at the end of the hold; the results are the same).
    #[arg(long)]
    rerun_hold: bool,
    /// Rollouts stepped together in one world, from the hold snapshot (default 16, or 1
    /// with --rerun-hold; 1: each in its own world; the results are the same). A scene
    /// with a compliant plate or multibody joints runs one per world.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=256))]
    per_world: Option<u16>,
    /// Print one JSON object instead of the human report.
    #[arg(long)]
    json: bool,
}

/// The report of `bench --json`: the library's, with the scene's activation clock and hold.
#[derive(serde::Serialize)]
struct BenchJson<'a> {
    #[serde(flatten)]
    report: &'a bench::BenchReport,
    activation_clock: &'static str,
    hold_s: f64,
}

/// Runs `squatjump bench`.
pub(crate) fn bench(a: &BenchArgs) -> anyhow::Result<()> {
    let sc = a.scene.load()?;
    anyhow::ensure!(a.rollouts > 0, "--rollouts must be at least 1");
    let threads = a
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    anyhow::ensure!(threads > 0, "--threads must be at least 1");
    let timings = bench::draw_timings(&sc, a.rollouts, a.seed);
    let bar = progress(a.rollouts as u64, "rollouts");
    let start = std::time::Instant::now();
    anyhow::ensure!(
        !(a.rerun_hold && a.per_world.is_some_and(|k| k > 1)),
        "--rerun-hold steps each rollout in its own world: it takes no --per-world over 1"
    );
    let start_at = match (a.rerun_hold, a.per_world.unwrap_or(16)) {
        (true, _) => bench::Start::FromZero,
        (false, 1) => bench::Start::FromHold,
        (false, k) => bench::Start::Together(k as usize),
    };
    let timed = bench::run_batch_with(&sc, &timings, threads, a.until.stop(), start_at, &|| {
        bar.inc(1)
    })?;
    let wall = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let report = bench::report(&timed, threads, wall);
    if a.json {
        let out = BenchJson {
            report: &report,
            activation_clock: sc.activation.clock.name(),
            hold_s: sc.hold_s,
        };
        outln!("{}", serde_json::to_string_pretty(&out)?)?;
    } else {
        out!(
            "{}",
            output::bench_text(&sc, &report, a.until.name(), a.seed)
        )?;
    }
    Ok(())
}
