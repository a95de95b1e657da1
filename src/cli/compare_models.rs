//! `squatjump compare-models`: the docs/model.md §18 comparison of Model B, Model B with
//! tendons, and Model B with tendons and a falling activation, matched on each condition with
//! the same budget and seed, printed as one table.

use std::path::PathBuf;

use super::out::{out, outln};
use squatjump::compare_models::{compare_models, table, Variant};
use squatjump::search::{Method, SearchOptions};
use squatjump::{output, Override};

/// Arguments of `compare-models`.
#[derive(clap::Args)]
pub(crate) struct CompareModelsArgs {
    /// The condition scenes (default: the three shipped conditions).
    #[arg(default_values = ["scenes/sj_bw.ron", "scenes/sj_25kg.ron", "scenes/sj_50kg.ron"])]
    pub(crate) scenes: Vec<PathBuf>,
    /// Evaluations of each search (CMA-ES may go one generation past it).
    #[arg(long, default_value_t = 2000)]
    pub(crate) budget: usize,
    /// Seed of every search.
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Threads (default: the machine's cores). The result does not depend on it.
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// CMA-ES population.
    #[arg(long, default_value_t = squatjump::search::defaults::POPULATION)]
    pub(crate) population: usize,
    /// CMA-ES initial step, as a fraction of each range.
    #[arg(long, default_value_t = squatjump::search::defaults::SIGMA)]
    pub(crate) sigma: f64,
    /// Tendon stretch at maximal isometric torque, rad, for hip, knee and ankle (default:
    /// 0.09,0.13,0.22, docs/model.md §18).
    #[arg(long, value_delimiter = ',', value_name = "HIP,KNEE,ANKLE")]
    pub(crate) tendon_stretch: Option<Vec<f64>>,
    /// Time step, s (default: each scene's).
    #[arg(long)]
    pub(crate) dt: Option<f64>,
    /// Also write the runs as JSON to this file.
    #[arg(long, value_name = "FILE")]
    pub(crate) out: Option<PathBuf>,
}

/// Runs the comparison and prints its table.
pub(crate) fn compare_models_command(a: &CompareModelsArgs) -> anyhow::Result<()> {
    let overrides: Vec<Override> = a.dt.map(Override::Dt).into_iter().collect();
    let scenes = a
        .scenes
        .iter()
        .map(|p| super::args::load(p, &overrides))
        .collect::<squatjump::Result<Vec<_>>>()?;
    let threads = a
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    anyhow::ensure!(threads > 0, "--threads must be at least 1");
    let options = SearchOptions {
        method: Method::Cmaes {
            population: Some(a.population),
            sigma: a.sigma,
        },
        seed: a.seed,
        budget: a.budget,
        threads,
        checkpoint: None,
        resume: None,
        stop_after: None,
        stop_at: None,
        cancel: None,
    };
    squatjump::search::check_method(&options.method)?;
    let total = (scenes.len() * Variant::ALL.len() * a.budget) as u64;
    let bar = super::progress::progress(total, "evaluations");
    let done = std::sync::atomic::AtomicU64::new(0);
    let base = std::sync::atomic::AtomicU64::new(0);
    let start = std::time::Instant::now();
    let tendons = match &a.tendon_stretch {
        None => squatjump::scene::DEFAULT_TENDONS,
        Some(v) => {
            anyhow::ensure!(v.len() == 3, "--tendon-stretch takes three values");
            squatjump::scene::Joints {
                hip: squatjump::scene::Tendon::stretch(v[0]),
                knee: squatjump::scene::Tendon::stretch(v[1]),
                ankle: squatjump::scene::Tendon::stretch(v[2]),
            }
        }
    };
    if let Some(t) = scenes.first().map(|s| {
        let mut s = s.clone();
        s.tendons = Some(tendons);
        s
    }) {
        squatjump::scene::validate_scene(&t)
            .map_err(|(field, message)| anyhow::anyhow!("--tendon-stretch: {field}: {message}"))?;
    }
    let runs = compare_models(
        &scenes,
        tendons,
        &options,
        &|condition, variant| {
            let d = done.load(std::sync::atomic::Ordering::Relaxed);
            base.store(d, std::sync::atomic::Ordering::Relaxed);
            bar.set_message(format!("{condition}, {}", variant.label()));
            eprintln!(
                "compare-models: {condition}, {} ({:.0} s)",
                variant.label(),
                start.elapsed().as_secs_f64()
            );
        },
        &|n, _best| {
            let b = base.load(std::sync::atomic::Ordering::Relaxed);
            done.store(b + n as u64, std::sync::atomic::Ordering::Relaxed);
            bar.set_position(b + n as u64);
        },
    )?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    if let Some(path) = &a.out {
        output::write_atomic(path, serde_json::to_string_pretty(&runs)?.as_bytes())?;
    }
    outln!(
        "compare-models: CMA-ES (population {}, sigma {}), budget {} per search, seed {}, {} \
         thread(s), tendon stretch at maximal isometric torque {:.2} / {:.2} / {:.2} rad, {:.0} s",
        a.population,
        a.sigma,
        a.budget,
        a.seed,
        threads,
        tendons.hip.stretch_at_max_isometric_rad.unwrap_or(f64::NAN),
        tendons
            .knee
            .stretch_at_max_isometric_rad
            .unwrap_or(f64::NAN),
        tendons
            .ankle
            .stretch_at_max_isometric_rad
            .unwrap_or(f64::NAN),
        wall
    )?;
    out!("{}", table(&scenes, &runs))?;
    for r in &runs {
        let vars: Vec<String> = r
            .best_variables
            .iter()
            .map(|(n, v)| {
                if n.ends_with("_s") {
                    format!("{n} {:.1} ms", v * 1e3)
                } else {
                    format!("{n} {v:.3}")
                }
            })
            .collect();
        outln!(
            "{} / {}: score {:.3}, h {:.3} m, {} evaluations in {:.0} s; {}",
            r.condition,
            r.variant.label(),
            r.best_score,
            r.summary.jump_height_m.unwrap_or(f64::NAN),
            r.evaluations,
            r.wall_s,
            vars.join(", ")
        )?;
    }
    Ok(())
}
