//! The evaluator: scores points in parallel batches, remembers every point (the memo),
//! counts evaluations and rollouts, and keeps the best.

use std::collections::{HashMap, HashSet};
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};
use std::time::Instant;

use rayon::prelude::*;

use crate::model::Model;
use crate::rollout::{simulate, BatchError, BatchSnapshot, HoldSnapshot, RolloutResult};
use crate::scene::Scene;

use super::objective::{score_result, to_toe_off};
use super::{apply, score, Goal, Variable};

/// At most this many of a search's rollouts step together in one world (a group per thread;
/// `bench --per-world` measures the gain).
pub const MAX_PER_WORLD: usize = 16;

/// The hold of a search's scene, simulated once: for one rollout at a time a
/// [`HoldSnapshot`], for several in one world a [`BatchSnapshot`].
enum Hold {
    One(Box<HoldSnapshot>),
    Many(Box<BatchSnapshot>),
}

/// The search's holds, one per group size, built when first needed (`None`: the scene's hold
/// ends its rollouts, so every rollout runs from t = 0).
#[derive(Default)]
pub(super) struct Holds {
    by_size: std::sync::Mutex<HashMap<usize, Arc<Option<Hold>>>>,
}

impl Holds {
    fn get(&self, scene: &Scene, size: usize) -> Arc<Option<Hold>> {
        let mut m = self.by_size.lock().unwrap_or_else(|p| p.into_inner());
        m.entry(size)
            .or_insert_with(|| {
                let Ok(base) = Model::try_build(scene) else {
                    return Arc::new(None);
                };
                let one = || {
                    HoldSnapshot::new(&base)
                        .ok()
                        .map(|h| Hold::One(Box::new(h)))
                };
                Arc::new(match size {
                    1 => one(),
                    k => match BatchSnapshot::new(&base, k) {
                        Ok(b) => Some(Hold::Many(Box::new(b))),
                        Err(BatchError::NotCopyable) => one(),
                        Err(_) => None,
                    },
                })
            })
            .clone()
    }
}

/// Scores a batch of points, in order, inside the evaluator's pool: a search whose points are
/// not one scene's variables (a calibration's, over several scenes at once).
pub type BatchScorer<'a> = dyn Fn(&[&[f64]]) -> Vec<f64> + Sync + 'a;

/// Signals that the search must stop now (budget or `stop_after`).
pub(super) struct Stop;

/// What the evaluator changes while it runs.
#[derive(Default)]
pub(super) struct EvalState {
    /// Every point asked for, with its score once known. A point is entered (empty) before
    /// its rollout starts, so a second call for it waits for that rollout instead of running
    /// its own.
    pub(super) cache: HashMap<Vec<u64>, Arc<OnceLock<f64>>>,
    pub(super) order: Vec<Vec<u64>>,
    pub(super) evaluations: usize,
    pub(super) rollouts: usize,
    pub(super) best: Option<(Vec<f64>, f64)>,
    /// (evaluations so far, new best score) at every improvement of the best.
    pub(super) history: Vec<(usize, f64)>,
    /// Every point counted as an evaluation.
    pub(super) asked: HashSet<Vec<u64>>,
    /// Every point this run simulated, in order.
    pub(super) simulated: Vec<Vec<u64>>,
}

/// Evaluates points (in parallel batches), remembers every point, counts, checkpoints.
pub(super) struct Evaluator<'a> {
    pub(super) scene: &'a Scene,
    pub(super) vars: &'a [Variable],
    pub(super) goal: &'a Goal,
    pub(super) pool: rayon::ThreadPool,
    pub(super) state: std::sync::Mutex<EvalState>,
    pub(super) budget: usize,
    pub(super) stop_after: Option<usize>,
    /// [`super::SearchOptions::stop_at`].
    pub(super) stop_at: Option<f64>,
    pub(super) cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    pub(super) checkpoint: Option<(PathBuf, f64)>,
    pub(super) fingerprint: String,
    pub(super) last_save: std::sync::Mutex<Instant>,
    pub(super) progress: &'a (dyn Fn(usize, f64) + Sync),
    pub(super) interrupted: std::sync::atomic::AtomicBool,
    /// The scene's hold, simulated once.
    pub(super) holds: Holds,
    /// Scores points instead of the scene's rollouts; `scene` and `goal` then go unused.
    pub(super) batch_scorer: Option<&'a BatchScorer<'a>>,
}

pub(super) fn key(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Whether (score a at x) beats (score b at y): lower score, ties broken by the point, so that
/// the best does not depend on the order in which parallel evaluations finish.
pub(super) fn better(a: f64, x: &[f64], b: f64, y: &[f64]) -> bool {
    a < b || (a == b && key(x) < key(y))
}

impl Evaluator<'_> {
    pub(super) fn lock(&self) -> std::sync::MutexGuard<'_, EvalState> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The score of a point: from the cache, or its rollout (simulated outside the lock, once
    /// per point however many threads ask for it at the same time).
    pub(super) fn value(&self, x: &[f64]) -> f64 {
        let cell = {
            let mut st = self.lock();
            let k = key(x);
            match st.cache.get(&k) {
                Some(c) => c.clone(),
                None => {
                    let c = Arc::new(OnceLock::new());
                    st.cache.insert(k.clone(), c.clone());
                    st.order.push(k);
                    c
                }
            }
        };
        *cell.get_or_init(|| {
            let s = self.simulate(&[x]).pop().unwrap_or(super::FAILURE_SCORE);
            let mut st = self.lock();
            st.rollouts += 1;
            st.simulated.push(key(x));
            s
        })
    }

    /// Counts one objective call of score `s` at `x` and keeps the best.
    pub(super) fn count(&self, x: &[f64], s: f64) {
        let mut st = self.lock();
        st.evaluations += 1;
        st.asked.insert(key(x));
        if st.best.as_ref().is_none_or(|(bx, b)| better(s, x, *b, bx)) {
            st.best = Some((x.to_vec(), s));
        }
    }

    /// One objective call: [`Evaluator::value`], counted.
    pub(super) fn eval_one(&self, x: &[f64]) -> f64 {
        let s = self.value(x);
        self.count(x, s);
        s
    }

    pub(super) fn evaluations(&self) -> usize {
        self.lock().evaluations
    }

    /// Evaluates the points in parallel, results in order. Points beyond the budget (or
    /// `stop_after`) are cut before any is evaluated, so the same points are evaluated
    /// whatever the thread count.
    pub(super) fn batch(&self, xs: &[Vec<f64>]) -> std::result::Result<Vec<f64>, Stop> {
        if self.cancelled() {
            self.interrupted
                .store(true, std::sync::atomic::Ordering::Relaxed);
            return Err(Stop);
        }
        let limit = self
            .stop_after
            .unwrap_or(usize::MAX)
            .min(self.budget)
            .saturating_sub(self.evaluations());
        if limit == 0 {
            return Err(Stop);
        }
        let xs = &xs[..xs.len().min(limit)];
        // Each distinct point of the batch is simulated once (SA on a 1 ms grid proposes the
        // same point several times in one batch); every call is then counted, in order.
        let mut seen = HashSet::new();
        let distinct: Vec<&Vec<f64>> = xs.iter().filter(|x| seen.insert(key(x))).collect();
        self.prefetch(&distinct);
        let values: HashMap<Vec<u64>, f64> =
            distinct.iter().map(|x| (key(x), self.value(x))).collect();
        let scores: Vec<f64> = xs
            .iter()
            .map(|x| {
                let s = values[&key(x)];
                self.count(x, s);
                s
            })
            .collect();
        self.after_batch();
        Ok(scores)
    }

    /// Simulates the points never asked for before, in groups ([`Evaluator::simulate`]), and
    /// enters their scores, so that [`Evaluator::value`] finds them.
    pub(super) fn prefetch(&self, xs: &[&Vec<f64>]) {
        let fresh: Vec<&Vec<f64>> = {
            let mut st = self.lock();
            let st = &mut *st;
            (xs.iter().copied())
                .filter(|x| {
                    let k = key(x);
                    if st.cache.contains_key(&k) {
                        return false;
                    }
                    st.cache.insert(k.clone(), Arc::new(OnceLock::new()));
                    st.order.push(k);
                    true
                })
                .collect()
        };
        let slices: Vec<&[f64]> = fresh.iter().map(|x| x.as_slice()).collect();
        let scores = self.simulate(&slices);
        let mut st = self.lock();
        for (x, s) in fresh.iter().zip(scores) {
            let k = key(x);
            // The cell was entered empty above; nothing else fills it.
            let _ = st.cache[&k].set(s);
            st.rollouts += 1;
            st.simulated.push(k);
        }
    }

    /// Simulates and scores points: in groups that step together in one world, one group
    /// per thread (at most [`MAX_PER_WORLD`] a group), each continued from the scene's hold
    /// snapshot. Every rollout is bit-identical to one run alone from t = 0, so the scores do
    /// not depend on the grouping or the thread count. The lift's rollouts run alone.
    fn simulate(&self, xs: &[&[f64]]) -> Vec<f64> {
        if xs.is_empty() {
            return Vec::new();
        }
        if let Some(scorer) = self.batch_scorer {
            return self.pool.install(|| scorer(xs));
        }
        if matches!(self.goal, Goal::Lift(_)) {
            return self.pool.install(|| {
                xs.par_iter()
                    .map(|x| score(self.scene, self.vars, self.goal, x))
                    .collect()
            });
        }
        let threads = self.pool.current_num_threads().max(1);
        let size = xs.len().div_ceil(threads).clamp(1, MAX_PER_WORLD);
        let hold = self.holds.get(self.scene, size);
        let groups: Vec<&[&[f64]]> = xs.chunks(size).collect();
        let scores: Vec<Vec<f64>> = self.pool.install(|| {
            groups
                .par_iter()
                .map(|g| self.score_group(g, &hold))
                .collect()
        });
        scores.into_iter().flatten().collect()
    }

    /// One group of [`Evaluator::simulate`].
    fn score_group(&self, xs: &[&[f64]], hold: &Option<Hold>) -> Vec<f64> {
        let built: Vec<Option<Model>> = xs
            .iter()
            .map(|x| Model::try_build(&apply(self.scene, self.vars, x)).ok())
            .collect();
        // A point the scene's validation refuses (a foot contact too soft to rest on) fails;
        // the others run as a group.
        if built.iter().any(Option::is_none) {
            return (xs.iter().zip(&built))
                .map(|(x, m)| match m {
                    Some(_) => super::score(self.scene, self.vars, self.goal, x),
                    None => super::FAILURE_SCORE,
                })
                .collect();
        }
        let models: Vec<Model> = built.into_iter().flatten().collect();
        let options = to_toe_off(self.scene);
        let results: Option<Vec<RolloutResult>> = match hold {
            Some(Hold::Many(b)) => b.run(&models.iter().collect::<Vec<_>>(), options).ok(),
            Some(Hold::One(h)) => models
                .iter()
                .map(|m| h.rollout(m, options).ok().map(|r| r.run()))
                .collect(),
            None => None,
        };
        let results =
            results.unwrap_or_else(|| models.iter().map(|m| simulate(m, options)).collect());
        (results.iter())
            .map(|r| score_result(self.scene, self.goal, r))
            .collect()
    }

    /// Adds (evaluations, best score) to the history if the best improved since its last
    /// entry; returns them.
    pub(super) fn note_history(&self) -> (usize, f64) {
        let mut st = self.lock();
        let (n, best) = (st.evaluations, st.best.as_ref().map_or(f64::NAN, |b| b.1));
        if st.history.last().is_none_or(|&(_, b)| best < b) {
            st.history.push((n, best));
        }
        (n, best)
    }

    /// Rollouts of this run whose point was never counted as an evaluation (simulated
    /// annealing's discarded speculation).
    pub(super) fn discarded(&self) -> usize {
        let st = self.lock();
        st.simulated
            .iter()
            .filter(|k| !st.asked.contains(*k))
            .count()
    }

    /// Progress, history, periodic checkpoint, interruption.
    pub(super) fn after_batch(&self) {
        let (n, best) = self.note_history();
        (self.progress)(n, best);
        if let Some((_, every)) = &self.checkpoint {
            let due = self
                .last_save
                .lock()
                .map_or(true, |t| t.elapsed().as_secs_f64() >= *every);
            if due {
                // A failed periodic save is retried at the next batch and at the end.
                let _ = self.save();
            }
        }
        if self.stop_after.is_some_and(|s| n >= s) {
            self.interrupted
                .store(true, std::sync::atomic::Ordering::Relaxed);
        }
    }

    /// Whether the caller's cancel flag is set.
    fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }

    pub(super) fn is_interrupted(&self) -> bool {
        self.interrupted.load(std::sync::atomic::Ordering::Relaxed) || self.cancelled()
    }

    /// Whether the search ends: interrupted, its budget spent, or its best score at or below
    /// [`Evaluator::stop_at`] (the state read under one lock).
    pub(super) fn done(&self) -> bool {
        if self.is_interrupted() {
            return true;
        }
        let state = self.lock();
        let reached = (self.stop_at.zip(state.best.as_ref())).is_some_and(|(at, b)| b.1 <= at);
        state.evaluations >= self.budget || reached
    }
}
