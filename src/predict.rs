//! Predictions built on the searches: the jump height against the barbell load, its linear
//! regression and the load of no take-off (docs/model.md §12), and the half-squat
//! one-repetition maximum (§13). Each load is its own seeded, checkpointed search.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::scene::{Barbell, Scene, DEFAULT_BARBELL_DISTANCE_M};
use crate::search::{Checkpoint, SearchOptions, Variable};

pub mod arrival;
pub mod ceiling;
pub mod loads;
pub mod one_rep_max;
pub mod regression;

/// The scene with an extra load of `load_kg` on the shoulders: mass and inertia from
/// [`Barbell::for_load`] (docs/model.md §4 and §15), at the scene's barbell distance from the
/// hip (or the default 0.60 m); 0 kg removes the barbell.
pub fn with_load(scene: &Scene, load_kg: f64) -> Scene {
    let mut s = scene.clone();
    let d = scene
        .barbell
        .map_or(DEFAULT_BARBELL_DISTANCE_M, |b| b.distance_from_hip_m);
    s.barbell = Barbell::for_load(load_kg, d);
    s
}

/// Checks that a load is a finite number of kg, at least 0.
pub fn check_load(load_kg: f64) -> Result<()> {
    if load_kg.is_finite() && load_kg >= 0.0 {
        Ok(())
    } else {
        Err(Error::option(
            "load",
            format!("must be a finite number of kg >= 0, got {load_kg}"),
        ))
    }
}

/// The seed of one load's search: SplitMix64 of the run's seed mixed with the load's bits,
/// so that each load has its own stream whatever the order, thread or run that searches it.
pub fn load_seed(seed: u64, load_kg: f64) -> u64 {
    let mut z = seed ^ (load_kg + 0.0).to_bits().rotate_left(17) ^ 0x9e37_79b9_7f4a_7c15;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Where the per-load checkpoints go: one file per load in a directory.
#[derive(Debug, Clone)]
pub struct Checkpoints {
    /// Directory the checkpoints are saved to (created if missing).
    pub dir: PathBuf,
    /// Seconds between saves.
    pub every_s: f64,
    /// Directory whose checkpoints are resumed (a load without a file starts afresh).
    pub resume_from: Option<PathBuf>,
}

/// The checkpoint file of one load: `load_<kg>kg.json` (e.g. `load_27.5kg.json`).
pub fn checkpoint_file(dir: &Path, load_kg: f64) -> PathBuf {
    dir.join(format!("load_{load_kg}kg.json"))
}

/// The search options of one load: the template's method, budget and `stop_after`, the
/// load's own seed ([`load_seed`]), `threads` threads, and its checkpoint file.
pub fn load_options(
    template: &SearchOptions,
    checkpoints: Option<&Checkpoints>,
    load_kg: f64,
    threads: usize,
) -> Result<SearchOptions> {
    let mut o = template.clone();
    o.seed = load_seed(template.seed, load_kg);
    o.threads = threads.max(1);
    o.checkpoint = None;
    o.resume = None;
    if let Some(c) = checkpoints {
        std::fs::create_dir_all(&c.dir).map_err(|source| Error::Io {
            path: c.dir.clone(),
            source,
        })?;
        o.checkpoint = Some((checkpoint_file(&c.dir, load_kg), c.every_s));
        if let Some(from) = &c.resume_from {
            let path = checkpoint_file(from, load_kg);
            if path.exists() {
                let cp = Checkpoint::read(&path)?;
                o.resume = Some(cp);
            }
        }
    }
    Ok(o)
}

/// The variables' values by name (s for times), as in `optimize --json`.
pub fn named(vars: &[Variable], x: &[f64]) -> BTreeMap<String, f64> {
    vars.iter()
        .zip(x)
        .map(|(v, x)| (v.name.clone(), *x))
        .collect()
}
