//! How well a search's best point is determined: for each variable, the interval around the
//! best value inside which the score stays within a tolerance of the best, with the other
//! variables held fixed, and with them re-optimised at every value (a profile).
//!
//! Each variable and direction is one sequential walk outwards from the best value; the walks
//! run in parallel and each is deterministic (its inner searches are seeded from the seed, the
//! variable and the direction), so the intervals do not depend on the thread count. The
//! evaluations are bounded: each walk gets an equal share of [`ProfileOptions::budget`], fixed
//! before the walks start (never a counter shared between them), and a walk that runs out
//! reports its end as open and unresolved.

use rayon::prelude::*;
use serde::Serialize;

use super::{apply, score, search, snap, Goal, Method, SearchOptions, Variable};
use crate::error::{Error, Result};
use crate::scene::Scene;

/// Settings of [`profile`].
#[derive(Debug, Clone)]
pub struct ProfileOptions {
    /// Score tolerance: the interval holds the values whose score is at most best + this.
    pub tolerance: f64,
    /// Step of the profile walk, in units of the variable's resolution (the edge is then
    /// bisected down to one resolution).
    pub step: u32,
    /// Evaluations of each inner re-optimisation (CMA-ES over the other variables).
    pub inner_budget: usize,
    /// Most evaluations of all the walks together, inner re-optimisations included. Each of
    /// the walks (two per variable) gets `budget / walks`; a walk stops before an evaluation
    /// (or a re-optimisation, at its most: the inner budget rounded up to whole generations,
    /// plus two) that its share cannot pay for.
    pub budget: usize,
    /// Farthest distance from the best value that a walk goes, in the variable's units
    /// (`None`: to the bounds). An interval that reaches it is reported as open there.
    pub span: Option<f64>,
    /// Indices of the variables to profile (`None`: all).
    pub only: Option<Vec<usize>>,
    /// Seed of the inner searches.
    pub seed: u64,
    /// Threads of the walk pool.
    pub threads: usize,
}

/// The interval of one variable.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Interval {
    /// The variable's name.
    pub name: String,
    /// Its best value.
    pub best: f64,
    /// [lowest, highest] value within the tolerance with the other variables held at the
    /// best point.
    pub fixed: [f64; 2],
    /// [lowest, highest] value within the tolerance with the other variables re-optimised.
    pub profile: [f64; 2],
    /// Whether each end of `profile` is where the walk stopped (a bound or the span) rather
    /// than where the score left the tolerance: the true interval may be wider there.
    pub profile_open: [bool; 2],
    /// The same for `fixed`.
    pub fixed_open: [bool; 2],
    /// Whether each end of `profile` is unresolved because its walk ran out of its share of
    /// the budget: the end is then open (the last value found inside), and the true end
    /// lies farther out.
    pub budget_exhausted: [bool; 2],
    /// The same for `fixed`.
    pub fixed_budget_exhausted: [bool; 2],
    /// Evaluations of each end's walk (others fixed and re-optimised), each at most the
    /// walk's share of the budget.
    pub walk_evaluations: [usize; 2],
}

/// What [`profile`] found.
#[derive(Debug, Clone, Serialize)]
pub struct ProfileResult {
    /// The score tolerance used.
    pub tolerance: f64,
    /// The best score the intervals are measured from.
    pub best_score: f64,
    /// One interval per profiled variable.
    pub intervals: Vec<Interval>,
    /// Objective calls, inner searches included.
    pub evaluations: usize,
    /// The most evaluations allowed ([`ProfileOptions::budget`]).
    pub budget: usize,
    /// The lowest score any walk met, and where, when it is below `best_score`: the search
    /// had not converged, and the intervals are relative to a best that is not the best.
    pub better: Option<(f64, Vec<f64>)>,
    /// Wall time, s.
    pub wall_s: f64,
}

/// One direction's walk of one variable.
struct Walk {
    lowest: Option<(f64, Vec<f64>)>,
    fixed_end: f64,
    fixed_open: bool,
    fixed_exhausted: bool,
    profile_end: f64,
    profile_open: bool,
    profile_exhausted: bool,
    evaluations: usize,
}

/// Profiles the search variables around `best_x` (whose score is `best_score`).
/// `progress(walks done, walks)` is called as walks finish.
pub fn profile(
    scene: &Scene,
    vars: &[Variable],
    goal: &Goal,
    best_x: &[f64],
    best_score: f64,
    options: &ProfileOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<ProfileResult> {
    let start = std::time::Instant::now();
    if best_x.len() != vars.len() {
        return Err(Error::internal(format!(
            "the profile needs {} values, got {}",
            vars.len(),
            best_x.len()
        )));
    }
    if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
        return Err(Error::option(
            "tolerance",
            format!("must be a number > 0, got {}", options.tolerance),
        ));
    }
    let which: Vec<usize> = options
        .only
        .clone()
        .unwrap_or_else(|| (0..vars.len()).collect());
    let tasks: Vec<(usize, f64)> = which.iter().flat_map(|&i| [(i, -1.0), (i, 1.0)]).collect();
    check_interval_budget(options.budget, tasks.len())?;
    let share = options.budget / tasks.len();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads.max(1))
        .build()
        .map_err(|e| Error::internal(format!("thread pool: {e}")))?;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let level = best_score + options.tolerance;
    let walks: Vec<Result<Walk>> = pool.install(|| {
        tasks
            .par_iter()
            .map(|&(i, dir)| {
                let w = walk(scene, vars, goal, best_x, (level, share), i, dir, options);
                let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(n, tasks.len());
                w
            })
            .collect()
    });
    let mut walks = walks.into_iter();
    let mut intervals = Vec::new();
    let mut evaluations = 0;
    let mut better: Option<(f64, Vec<f64>)> = None;
    for &i in &which {
        let (lo, hi) = (walks.next(), walks.next());
        let (lo, hi) = match (lo, hi) {
            (Some(lo), Some(hi)) => (lo?, hi?),
            _ => unreachable!("two walks per variable"),
        };
        evaluations += lo.evaluations + hi.evaluations;
        for w in [&lo, &hi] {
            if let Some((s, x)) = &w.lowest {
                if *s < best_score && better.as_ref().is_none_or(|b| *s < b.0) {
                    better = Some((*s, x.clone()));
                }
            }
        }
        intervals.push(Interval {
            name: vars[i].name.clone(),
            best: best_x[i],
            fixed: [lo.fixed_end, hi.fixed_end],
            profile: [lo.profile_end, hi.profile_end],
            profile_open: [lo.profile_open, hi.profile_open],
            fixed_open: [lo.fixed_open, hi.fixed_open],
            budget_exhausted: [lo.profile_exhausted, hi.profile_exhausted],
            fixed_budget_exhausted: [lo.fixed_exhausted, hi.fixed_exhausted],
            walk_evaluations: [lo.evaluations, hi.evaluations],
        });
    }
    Ok(ProfileResult {
        tolerance: options.tolerance,
        best_score,
        intervals,
        evaluations,
        budget: options.budget,
        better,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// Refuses an interval budget below the number of walks (`walks`, two per variable), which
/// would leave a walk nothing.
pub fn check_interval_budget(budget: usize, walks: usize) -> Result<()> {
    if budget < walks {
        return Err(Error::option(
            "interval_budget",
            format!(
                "must be at least the number of walks, {walks} (two per variable), got {budget}"
            ),
        ));
    }
    Ok(())
}

/// Deterministic seed of one walk's inner searches.
fn walk_seed(seed: u64, var: usize, dir: f64, k: usize) -> u64 {
    let d = if dir < 0.0 { 1 } else { 2 };
    seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ ((var as u64) << 40) ^ (d << 32) ^ k as u64
}

/// One walk of a variable from its best value in one direction: what it reads, and the
/// lowest score and the evaluations it has counted so far.
struct Walker<'a> {
    scene: &'a Scene,
    vars: &'a [Variable],
    goal: &'a Goal,
    best_x: &'a [f64],
    level: f64,
    /// The variable walked.
    i: usize,
    /// -1 or +1.
    dir: f64,
    o: &'a ProfileOptions,
    /// How far the walk may go: the span, or the variable's bound.
    limit: f64,
    /// This walk's share of the budget.
    share: usize,
    evaluations: usize,
    lowest: Option<(f64, Vec<f64>)>,
}

impl Walker<'_> {
    /// The value `k` resolutions from the best, clamped to the limit.
    fn value_at(&self, k: usize) -> f64 {
        let v = &self.vars[self.i];
        let x = snap(v, self.best_x[self.i] + self.dir * k as f64 * v.resolution);
        if self.dir < 0.0 {
            x.max(self.limit)
        } else {
            x.min(self.limit)
        }
    }

    /// Whether the share still pays for `cost` more evaluations.
    fn affords(&self, cost: usize) -> bool {
        self.evaluations + cost <= self.share
    }

    /// The most evaluations one re-optimisation over `others` costs: CMA-ES stops at the
    /// first generation at or past the inner budget; then the two candidate points.
    fn inner_cost(&self, others: usize) -> usize {
        let lambda = super::cmaes::default_population(others).max(1);
        self.o.inner_budget.max(1).div_ceil(lambda) * lambda + 2
    }

    fn note(&mut self, s: f64, p: &[f64]) {
        if self.lowest.as_ref().is_none_or(|l| s < l.0) {
            self.lowest = Some((s, p.to_vec()));
        }
    }

    /// Others fixed: one resolution at a time until the score leaves the level or the limit
    /// is reached (or the share of the budget spent). Returns the last value inside, whether
    /// the walk stayed open, and whether the budget stopped it.
    fn fixed(&mut self) -> (f64, bool, bool) {
        let (i, best) = (self.i, self.best_x[self.i]);
        let (mut fixed_end, mut fixed_open) = (best, true);
        let mut k = 1;
        loop {
            let x = self.value_at(k);
            if x == fixed_end {
                break; // reached the limit
            }
            if !self.affords(1) {
                return (fixed_end, true, true);
            }
            let mut p = self.best_x.to_vec();
            p[i] = x;
            self.evaluations += 1;
            let s = score(self.scene, self.vars, self.goal, &p);
            self.note(s, &p);
            if s > self.level {
                fixed_open = false;
                break;
            }
            fixed_end = x;
            k += 1;
        }
        (fixed_end, fixed_open, false)
    }

    /// The profile value at `x` (`k` resolutions out): the best of an inner search over the
    /// other variables (`others`) started from the previous optimum `warm`, and of the best
    /// point's others; with the point that has it.
    fn inner(
        &mut self,
        others: &[Variable],
        x: f64,
        k: usize,
        warm: &[f64],
    ) -> Result<(f64, Vec<f64>)> {
        let (scene, vars, goal, i) = (self.scene, self.vars, self.goal, self.i);
        let mut at_best = self.best_x.to_vec();
        at_best[i] = x;
        let mut at_warm = warm.to_vec();
        at_warm[i] = x;
        let base = apply(scene, vars, &at_warm);
        let options = SearchOptions {
            method: Method::Cmaes {
                population: None,
                sigma: 0.05,
            },
            seed: walk_seed(self.o.seed, i, self.dir, k),
            budget: self.o.inner_budget.max(1),
            threads: 1,
            checkpoint: None,
            resume: None,
            stop_after: None,
            stop_at: None,
            cancel: None,
        };
        let r = search(&base, others, goal, &options, &|_, _| {})?;
        self.evaluations += r.evaluations + 2;
        let mut best_point = at_warm.clone();
        let mut value = score(scene, vars, goal, &at_warm);
        let b = score(scene, vars, goal, &at_best);
        if b < value {
            value = b;
            best_point = at_best;
        }
        if r.best_score < value {
            value = r.best_score;
            let mut rest = r.best_x.iter();
            best_point = (self.best_x.iter())
                .enumerate()
                .map(|(j, b)| if j == i { x } else { *rest.next().unwrap_or(b) })
                .collect();
        }
        self.note(value, &best_point);
        Ok((value, best_point))
    }

    /// Others re-optimised: `step` resolutions at a time from the fixed walk's end (its values
    /// are inside the profile too: the profile is never worse), then the edge bisected down to
    /// one resolution. Returns the last value inside, whether the walk stayed open, and
    /// whether the budget stopped it (before a re-optimisation its share cannot pay for).
    fn reoptimised(&mut self, fixed_end: f64) -> Result<(f64, bool, bool)> {
        let (i, best) = (self.i, self.best_x[self.i]);
        let v = &self.vars[i];
        let others: Vec<Variable> = (self.vars.iter())
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, w)| w.clone())
            .collect();
        let cost = self.inner_cost(others.len());
        let mut warm: Vec<f64> = self.best_x.to_vec();
        let step = self.o.step.max(1) as usize;
        let (mut inside_k, mut profile_open) = (
            ((fixed_end - best) / (self.dir * v.resolution)).round() as usize,
            true,
        );
        let mut outside_k = None;
        let mut k = inside_k + step;
        loop {
            let x = self.value_at(k);
            if x == self.value_at(inside_k) {
                break; // the limit
            }
            if !self.affords(cost) {
                return Ok((self.value_at(inside_k), true, true));
            }
            let (value, point) = self.inner(&others, x, k, &warm)?;
            if value > self.level {
                outside_k = Some(k);
                profile_open = false;
                break;
            }
            warm = point;
            inside_k = k;
            k += step;
        }
        // Bisect the edge down to one resolution.
        if let Some(mut out) = outside_k {
            while out - inside_k > 1 {
                if !self.affords(cost) {
                    return Ok((self.value_at(inside_k), true, true));
                }
                let mid = (out + inside_k) / 2;
                let (value, point) = self.inner(&others, self.value_at(mid), mid, &warm)?;
                if value > self.level {
                    out = mid;
                } else {
                    warm = point;
                    inside_k = mid;
                }
            }
        }
        Ok((self.value_at(inside_k), profile_open, false))
    }
}

/// Walks variable `i` from its best value in direction `dir` (-1 or +1) until the score
/// leaves `level`: first with the others fixed (one resolution at a time), then with the
/// others re-optimised (`step` resolutions at a time, the edge bisected), within `share`
/// evaluations (`(level, share)`).
#[allow(clippy::too_many_arguments)]
fn walk(
    scene: &Scene,
    vars: &[Variable],
    goal: &Goal,
    best_x: &[f64],
    (level, share): (f64, usize),
    i: usize,
    dir: f64,
    o: &ProfileOptions,
) -> Result<Walk> {
    let v = &vars[i];
    let best = best_x[i];
    let limit = match (o.span, dir < 0.0) {
        (Some(s), true) => snap(v, best - s),
        (Some(s), false) => snap(v, best + s),
        (None, true) => v.lo,
        (None, false) => v.hi,
    };
    let mut w = Walker {
        scene,
        vars,
        goal,
        best_x,
        level,
        i,
        dir,
        o,
        limit,
        share,
        evaluations: 0,
        lowest: None,
    };
    let (fixed_end, fixed_open, fixed_exhausted) = w.fixed();
    // The profile is never worse than the others fixed: a fixed walk that ran out leaves the
    // profile's end unresolved at the same value.
    let (profile_end, profile_open, profile_exhausted) = if fixed_exhausted {
        (fixed_end, true, true)
    } else {
        w.reoptimised(fixed_end)?
    };
    Ok(Walk {
        lowest: w.lowest,
        fixed_end,
        fixed_open,
        fixed_exhausted,
        profile_end,
        profile_open,
        profile_exhausted,
        evaluations: w.evaluations,
    })
}
