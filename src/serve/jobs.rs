//! The page's searches: one `match` or `optimize` at a time, on a thread of its own beside
//! the requests (one evaluation thread, so the page stays answered), its progress read by
//! polling and stopped by a cancel flag. A search is the CLI's with `--seed 1 --threads 1
//! --no-intervals` and CMA-ES's defaults, so its best point is the CLI's.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use crate::scene::{self, Scene};
use crate::search::{self, defaults, Goal, Method, SearchOptions};

/// Most evaluations one page search may ask for.
pub const MAX_BUDGET: usize = 20_000;

/// Which search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobKind {
    /// `match`: the timings whose toe-off best matches the athlete's (the scene's score).
    Match,
    /// `optimize`: the timings that jump highest.
    Optimize,
}

impl JobKind {
    fn name(self) -> &'static str {
        match self {
            JobKind::Match => "match",
            JobKind::Optimize => "optimize",
        }
    }
}

/// A finished search: the best values of the page's inputs and how it went.
#[derive(Debug, Clone)]
struct Outcome {
    values: BTreeMap<String, f64>,
    best_score: f64,
    evaluations: usize,
    interrupted: bool,
    wall_s: f64,
}

/// One search and its progress.
struct Job {
    id: u64,
    kind: JobKind,
    scene: String,
    budget: usize,
    evaluations: AtomicUsize,
    best: Mutex<f64>,
    cancel: Arc<AtomicBool>,
    outcome: Mutex<Option<Result<Outcome, String>>>,
}

impl Job {
    fn running(&self) -> bool {
        self.outcome.lock().is_ok_and(|o| o.is_none())
    }
}

/// The server's searches: the current (or last) one.
#[derive(Default)]
pub struct Jobs {
    current: Mutex<Option<Arc<Job>>>,
    next_id: AtomicU64,
}

impl Jobs {
    /// Starts a search of `scene` (the served scene `name` with the request's changes)
    /// whose results are reported for the input `paths`; refused (409) while one runs.
    pub fn start(
        &self,
        kind: JobKind,
        name: &str,
        scene: Scene,
        budget: usize,
        paths: Vec<String>,
    ) -> Result<serde_json::Value, (u16, String)> {
        if budget == 0 || budget > MAX_BUDGET {
            return Err((
                400,
                format!("budget: must lie in 1..={MAX_BUDGET} evaluations, got {budget}"),
            ));
        }
        let goal = match kind {
            JobKind::Match => {
                let terms = scene.match_score.clone();
                search::check_targets(&scene, &terms).map_err(|e| (400, e.to_string()))?;
                Goal::Match(terms)
            }
            JobKind::Optimize => Goal::Optimize,
        };
        let mut current = self
            .current
            .lock()
            .map_err(|_| (500, "the job lock is poisoned".to_string()))?;
        if current.as_ref().is_some_and(|j| j.running()) {
            return Err((
                409,
                "a search is running: cancel it first (POST /api/job/cancel)".into(),
            ));
        }
        let job = Arc::new(Job {
            id: self.next_id.fetch_add(1, Ordering::Relaxed) + 1,
            kind,
            scene: name.to_string(),
            budget,
            evaluations: AtomicUsize::new(0),
            best: Mutex::new(f64::NAN),
            cancel: Arc::new(AtomicBool::new(false)),
            outcome: Mutex::new(None),
        });
        *current = Some(Arc::clone(&job));
        let id = job.id;
        std::thread::spawn(move || {
            let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                run(&job, &scene, &goal, &paths)
            }))
            .unwrap_or_else(|_| {
                Err(
                    "internal error (a bug in squatjump, please report it): the search panicked"
                        .into(),
                )
            });
            // A search cancelled before its first evaluation has no best point: cancelled, with
            // no values, rather than failed.
            let result = match result {
                Err(_) if job.cancel.load(Ordering::Relaxed) => Ok(Outcome {
                    values: BTreeMap::new(),
                    best_score: f64::NAN,
                    evaluations: 0,
                    interrupted: true,
                    wall_s: 0.0,
                }),
                other => other,
            };
            if let Ok(mut o) = job.outcome.lock() {
                *o = Some(result);
            }
        });
        Ok(serde_json::json!({ "job": id }))
    }

    /// Asks the running search to stop; whether one was running.
    pub fn cancel(&self) -> bool {
        let current = self.current.lock().ok().and_then(|c| c.clone());
        match current {
            Some(j) if j.running() => {
                j.cancel.store(true, Ordering::Relaxed);
                true
            }
            _ => false,
        }
    }

    /// The current (or last) search: `state` is `none`, `running`, `done`, `cancelled` or
    /// `failed`, with its evaluations and best score so far; once finished, the best
    /// `values` of the page's inputs (a cancelled search's best so far) or the `error`.
    pub fn status(&self) -> serde_json::Value {
        let current = self.current.lock().ok().and_then(|c| c.clone());
        let Some(j) = current else {
            return serde_json::json!({ "state": "none" });
        };
        let best = j.best.lock().map_or(f64::NAN, |b| *b);
        let mut v = serde_json::json!({
            "job": j.id,
            "kind": j.kind.name(),
            "scene": j.scene,
            "budget": j.budget,
            "evaluations": j.evaluations.load(Ordering::Relaxed),
            "best_score": best.is_finite().then_some(best),
        });
        let outcome = j.outcome.lock().ok().and_then(|o| o.clone());
        let extra = match outcome {
            None => serde_json::json!({ "state": "running" }),
            Some(Err(e)) => serde_json::json!({ "state": "failed", "error": e }),
            Some(Ok(o)) => serde_json::json!({
                "state": if o.interrupted { "cancelled" } else { "done" },
                "values": o.values,
                "best_score": o.best_score.is_finite().then_some(o.best_score),
                "evaluations": o.evaluations,
                "wall_s": o.wall_s,
            }),
        };
        if let (Some(m), serde_json::Value::Object(e)) = (v.as_object_mut(), extra) {
            m.extend(e);
        }
        v
    }
}

/// Runs one search to its end (or its cancel).
fn run(job: &Job, sc: &Scene, goal: &Goal, paths: &[String]) -> Result<Outcome, String> {
    let vars = search::variables(sc, goal, false);
    let options = SearchOptions {
        method: Method::Cmaes {
            population: Some(defaults::POPULATION),
            sigma: defaults::SIGMA,
        },
        seed: 1,
        budget: job.budget,
        threads: 1,
        checkpoint: None,
        resume: None,
        stop_after: None,
        stop_at: None,
        cancel: Some(Arc::clone(&job.cancel)),
    };
    let result = search::search(sc, &vars, goal, &options, &|n, best| {
        job.evaluations.store(n, Ordering::Relaxed);
        if let Ok(mut b) = job.best.lock() {
            *b = best;
        }
    })
    .map_err(|e| e.to_string())?;
    let best = search::apply(sc, &vars, &result.best_x);
    let values = paths
        .iter()
        .filter_map(|p| scene::value_at(&best, p).ok().map(|v| (p.clone(), v)))
        .collect();
    Ok(Outcome {
        values,
        best_score: result.best_score,
        evaluations: result.evaluations,
        interrupted: result.interrupted,
        wall_s: result.wall_s,
    })
}
