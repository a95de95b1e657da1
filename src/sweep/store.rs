//! The results directory of a sweep: a manifest (`sweep.json`: the plan and its fingerprint),
//! one result file per point (`points/NNNNNNN.json`, written atomically), per-point search
//! checkpoints (`checkpoints/`), and the driver that runs a shard's missing points in parallel.
//! Shards share nothing but the directory, and each file there is written whole or not at all.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::exec::{lookup, resumed_points, run_point, PointCheckpoint};
use super::plan::{ParamValue, Plan, Point, Shard};
use crate::error::{Error, Result};
use crate::output::write_atomic;

/// Default seconds between saves of a point's search checkpoint.
pub const CHECKPOINT_EVERY_S: f64 = 10.0;

/// The manifest of a results directory (`DIR/sweep.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The study's name.
    pub name: String,
    /// Its fingerprint ([`Plan::fingerprint`]).
    pub fingerprint: String,
    /// The action's command name.
    pub action: String,
    /// The varied scene paths (parameter columns).
    pub parameters: Vec<String>,
    /// The recorded columns.
    pub record: Vec<String>,
    /// Every point.
    pub points: Vec<Point>,
}

impl Manifest {
    /// The manifest of a plan.
    pub fn of(plan: &Plan) -> Manifest {
        Manifest {
            name: plan.file.name.clone(),
            fingerprint: plan.fingerprint.clone(),
            action: plan.file.action.name().to_string(),
            parameters: plan.parameter_names(),
            record: plan.record.clone(),
            points: plan.points.clone(),
        }
    }
}

/// Whether a point succeeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The action ran (whatever the jump's outcome).
    Ok,
    /// The action failed with an error.
    Failed,
}

/// One point's result file (`DIR/points/NNNNNNN.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointResult {
    /// Fingerprint of the study it belongs to.
    pub fingerprint: String,
    /// The point's index.
    pub index: usize,
    /// The point's seed.
    pub seed: u64,
    /// Parameter values by path.
    pub parameters: Vec<(String, ParamValue)>,
    /// Whether the action ran.
    pub status: Status,
    /// The error of a failed point.
    pub error: Option<String>,
    /// The recorded columns, by name (null where the result has no such value).
    pub record: Vec<(String, Value)>,
    /// The whole result of the action (no wall times).
    pub result: Value,
    /// Wall time of the point, s (not in the tables).
    pub wall_s: f64,
    /// Points of its search answered from the checkpoint of a killed run (not in the tables).
    pub resumed_points: usize,
}

/// The manifest's path in a results directory.
pub fn manifest_path(dir: &Path) -> PathBuf {
    dir.join("sweep.json")
}

/// The result file of a point.
pub fn point_path(dir: &Path, index: usize) -> PathBuf {
    dir.join("points").join(format!("{index:07}.json"))
}

/// The search checkpoint of a point.
pub fn checkpoint_path(dir: &Path, index: usize) -> PathBuf {
    dir.join("checkpoints").join(format!("{index:07}.json"))
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Reads a results directory's manifest.
pub fn read_manifest(dir: &Path) -> Result<Manifest> {
    let path = manifest_path(dir);
    let text = std::fs::read_to_string(&path).map_err(io(&path))?;
    serde_json::from_str(&text).map_err(|e| Error::Parse {
        path: path.clone(),
        line: e.line(),
        col: e.column(),
        message: format!("not a sweep manifest: {e}"),
    })
}

/// Prepares a results directory for a plan: creates it and writes the manifest, or checks
/// that the manifest there is this plan's (a directory of another study is refused).
pub fn prepare(dir: &Path, plan: &Plan) -> Result<()> {
    for d in [
        dir.to_path_buf(),
        dir.join("points"),
        dir.join("checkpoints"),
    ] {
        std::fs::create_dir_all(&d).map_err(io(&d))?;
    }
    let path = manifest_path(dir);
    if path.exists() {
        let m = read_manifest(dir)?;
        if m.fingerprint != plan.fingerprint {
            return Err(Error::OtherSweep {
                dir: dir.to_path_buf(),
                message: format!(
                    "`{}`, fingerprint {}; this sweep is `{}`, {}",
                    m.name, m.fingerprint, plan.file.name, plan.fingerprint
                ),
            });
        }
        return Ok(());
    }
    let text = serde_json::to_vec_pretty(&Manifest::of(plan))
        .map_err(|e| Error::internal(format!("JSON: {e}")))?;
    write_atomic(&path, &text)
}

/// Reads a point's result file: `None` when it is missing, does not parse, or belongs to
/// another study or index.
pub fn read_point(dir: &Path, index: usize, fingerprint: &str) -> Option<PointResult> {
    let text = std::fs::read_to_string(point_path(dir, index)).ok()?;
    let r: PointResult = serde_json::from_str(&text).ok()?;
    (r.fingerprint == fingerprint && r.index == index).then_some(r)
}

/// Whether a point is done: its result file is whole, of this study, and succeeded.
pub fn is_done(dir: &Path, index: usize, fingerprint: &str) -> bool {
    read_point(dir, index, fingerprint).is_some_and(|r| r.status == Status::Ok)
}

/// What a shard's run did.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct ShardReport {
    /// Points of the shard.
    pub points: usize,
    /// Points already done in the directory, skipped.
    pub skipped: usize,
    /// Points run now that succeeded.
    pub ran: usize,
    /// Points run now that failed (index, error).
    pub failed: Vec<(usize, String)>,
}

/// Runs one point and writes its result file (atomically), then removes its checkpoint; a
/// search point saves its checkpoint every `checkpoint_every_s` and resumes from it.
pub fn run_and_write(
    dir: &Path,
    plan: &Plan,
    point: &Point,
    checkpoint_every_s: f64,
) -> Result<PointResult> {
    let start = Instant::now();
    let cp_path = checkpoint_path(dir, point.index);
    let checkpoint = PointCheckpoint {
        path: cp_path.clone(),
        every_s: checkpoint_every_s,
    };
    let resumed = match plan.file.action {
        super::file::Action::Match { .. } | super::file::Action::Optimize { .. } => {
            resumed_points(Some(&checkpoint))
        }
        _ => 0,
    };
    let outcome = run_point(plan, point, Some(&checkpoint));
    let (status, error, result) = match outcome {
        Ok(v) => (Status::Ok, None, v),
        Err(e) => (Status::Failed, Some(e.to_string()), Value::Null),
    };
    let record = plan
        .record
        .iter()
        .map(|r| (r.clone(), lookup(&result, r)))
        .collect();
    let r = PointResult {
        fingerprint: plan.fingerprint.clone(),
        index: point.index,
        seed: point.seed,
        parameters: plan
            .parameter_names()
            .into_iter()
            .zip(point.values.iter().cloned())
            .collect(),
        status,
        error,
        record,
        result,
        wall_s: start.elapsed().as_secs_f64(),
        resumed_points: resumed,
    };
    let text = serde_json::to_vec_pretty(&r).map_err(|e| Error::internal(format!("JSON: {e}")))?;
    write_atomic(&point_path(dir, point.index), &text)?;
    if cp_path.is_dir() {
        let _ = std::fs::remove_dir_all(&cp_path);
    } else {
        let _ = std::fs::remove_file(&cp_path);
    }
    Ok(r)
}

/// Runs the points of a shard that are not done in `dir`, `threads` at a time (each point on
/// one thread). `progress(points finished of the shard's, the shard's total)` is called as
/// they finish. Points already done are skipped, so a killed run resumes where it stopped; a
/// search point killed mid-search resumes from its checkpoint (saved every
/// `checkpoint_every_s`).
pub fn run_shard(
    dir: &Path,
    plan: &Plan,
    shard: Shard,
    threads: usize,
    checkpoint_every_s: f64,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<ShardReport> {
    prepare(dir, plan)?;
    let mine: Vec<&Point> = plan
        .points
        .iter()
        .filter(|p| shard.contains(p.index))
        .collect();
    let todo: Vec<&Point> = mine
        .iter()
        .copied()
        .filter(|p| !is_done(dir, p.index, &plan.fingerprint))
        .collect();
    let skipped = mine.len() - todo.len();
    let done = AtomicUsize::new(skipped);
    progress(skipped, mine.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| Error::internal(format!("thread pool: {e}")))?;
    let results: Vec<Result<PointResult>> = pool.install(|| {
        todo.par_iter()
            .map(|p| {
                let r = run_and_write(dir, plan, p, checkpoint_every_s);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, mine.len());
                r
            })
            .collect()
    });
    let mut report = ShardReport {
        points: mine.len(),
        skipped,
        ..ShardReport::default()
    };
    for r in results {
        let r = r?;
        match r.status {
            Status::Ok => report.ran += 1,
            Status::Failed => report.failed.push((r.index, r.error.unwrap_or_default())),
        }
    }
    Ok(report)
}
