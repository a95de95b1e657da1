//! The half-squat one-repetition maximum (docs/model.md §13): the heaviest extra load the
//! model lifts from the scene's start posture to standing with no flight phase. Each load's
//! activation timings are searched (minimising the distance from standing,
//! [`crate::search::lift`]); the load is bracketed upwards or downwards from a start load
//! in steps, then bisected to the resolution. The report carries the start posture's static
//! ceiling ([`super::ceiling`]) beside it.

use std::collections::BTreeMap;

use serde::Serialize;

use super::arrival::{arrival, Arrival};
use super::ceiling::{self, LiftCeiling};
use super::{check_load, load_options, named, with_load, Checkpoints};
use crate::analysis::JointValues;
use crate::error::{Error, Result};
use crate::rollout::{standing_rise, Outcome, RolloutResult, Standing};
use crate::scene::{Scene, SearchBounds};
use crate::search::{self, lift, Goal, SearchOptions};

/// How the one-repetition maximum is searched.
#[derive(Debug, Clone)]
pub struct OneRepMaxOptions {
    /// Template of every load's search: method, budget, `stop_after` and threads; each load
    /// derives its seed from `seed` ([`super::load_seed`]). Checkpoint and resume are ignored
    /// (see `checkpoints`).
    pub search: SearchOptions,
    /// Per-load checkpoints in a directory.
    pub checkpoints: Option<Checkpoints>,
    /// What counts as standing.
    pub standing: Standing,
    /// Bounds of the lift's activation timings (they replace the scene's `search_bounds`):
    /// a lift may use slower activations than a jump.
    pub bounds: SearchBounds,
    /// First load tried, kg.
    pub start_kg: f64,
    /// Bracketing step, kg.
    pub step_kg: f64,
    /// Bisect until the lifted and failed loads are this close, kg.
    pub resolution_kg: f64,
    /// Heaviest load tried, kg.
    pub max_kg: f64,
    /// The posture mode: the start posture is searched with the timings, within this half
    /// squat ([`search::posture_variables`]); `None`: the scene's own start posture.
    pub posture: Option<search::HalfSquat>,
    /// Submaximal lifts: each joint's activation plateau is searched with the timings, from
    /// this lowest level to full ([`search::plateau_variables`]); `None`: every ramp rises
    /// to the scene's plateau (full activation unless the scene says less).
    pub submaximal: Option<f64>,
    /// A load that fails is searched again up to this many times, from the same warm start
    /// with the next seeds ([`retry_seed`]), before it counts as failed (0: once).
    pub retries: usize,
    /// Each load's search ends at its first lift (the end of the first generation that
    /// lifts; [`SearchOptions::stop_at`] 0) instead of spending its budget. With small load
    /// steps and a small CMA-ES step size the climb then follows one family of lifts
    /// upwards from lift to lift (continuation), at the cost of one or two generations a
    /// lifted load.
    pub first_lift: bool,
}

/// The study's settings when none is given, by `squatjump one-rep-max` and a sweep's
/// `OneRepMax` action alike ([`OneRepMaxOptions::with_defaults`]).
pub mod defaults {
    /// Standing: hip and knee within this many deg of 180 deg.
    pub const ANGLE_TOL_DEG: f64 = 5.0;
    /// Standing: the bar point at most this far below its standing height, m.
    pub const HEIGHT_TOL_M: f64 = 0.02;
    /// Bounds of the lift's ramps, s: a lift may activate more slowly than a jump.
    pub const LIFT_RAMP_S: [f64; 2] = [0.09, 1.5];
    /// Bounds of the lift's knee and ankle onsets, s.
    pub const LIFT_ONSET_S: [f64; 2] = [0.0, 0.8];
    /// First load tried, kg.
    pub const START_KG: f64 = 100.0;
    /// Bracketing step, kg.
    pub const STEP_KG: f64 = 20.0;
    /// Bisection resolution, kg.
    pub const RESOLUTION_KG: f64 = 1.0;
    /// Heaviest load tried, kg.
    pub const MAX_KG: f64 = 400.0;
    /// End time of each lift, s.
    pub const END_S: f64 = 3.0;
    /// Submaximal lifts: the lowest plateau searched.
    pub const PLATEAU_MIN: f64 = 0.3;
}

impl OneRepMaxOptions {
    /// The default study ([`defaults`]: the scene's own start posture, maximal lifts) with
    /// these search settings.
    pub fn with_defaults(search: SearchOptions) -> OneRepMaxOptions {
        OneRepMaxOptions {
            search,
            checkpoints: None,
            standing: Standing {
                angle_tol_rad: defaults::ANGLE_TOL_DEG.to_radians(),
                height_tol_m: defaults::HEIGHT_TOL_M,
                stop: false,
            },
            bounds: SearchBounds {
                ramp_s: defaults::LIFT_RAMP_S,
                onset_s: defaults::LIFT_ONSET_S,
            },
            start_kg: defaults::START_KG,
            step_kg: defaults::STEP_KG,
            resolution_kg: defaults::RESOLUTION_KG,
            max_kg: defaults::MAX_KG,
            posture: None,
            submaximal: None,
            retries: 0,
            first_lift: false,
        }
    }
}

/// The run seed of a load's `retry`-th search (0: the first search, the run's own seed).
pub fn retry_seed(seed: u64, retry: usize) -> u64 {
    seed.wrapping_add(retry as u64)
}

/// One searched load.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Attempt {
    /// Extra load, kg.
    pub load_kg: f64,
    /// Whether some timing set reached standing with no flight phase and no limit broken.
    pub lifted: bool,
    /// Best score: 0 when lifted, else the closest approach to standing ([`lift::score`]).
    pub best_score: f64,
    /// How the best run ended: "stood", "no_takeoff" (end time, not standing), "jumped" (a
    /// flight phase), "fell", "diverged".
    pub outcome: Outcome,
    /// The best timings (s), by variable name.
    pub timings: BTreeMap<String, f64>,
    /// Anatomical limits the best run breaks ([`lift::limits_broken`]; a lift that breaks
    /// one fails).
    pub limit_violations: Vec<String>,
    /// Joint angles at the end of the best run (at standing when lifted), rad.
    pub final_angles_rad: Option<JointValues>,
    /// Time at the end of the best run, s.
    pub final_time_s: Option<f64>,
    /// Evaluations allowed.
    pub budget: usize,
    /// Objective calls made (CMA-ES may stop before the budget once it has converged).
    pub evaluations: usize,
    /// Rollouts simulated.
    pub rollouts: usize,
    /// Seed of this load's search.
    pub seed: u64,
    /// Wall time of this load's search, s.
    pub wall_s: f64,
    /// Whether the search stopped early (`stop_after`): resume it.
    pub interrupted: bool,
    /// Why the load failed for its start: the start posture cannot be held under it (a
    /// `Hold` start above full activation), so it was not searched; in the posture mode, no
    /// searched start could be held. Absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cannot_hold: Option<String>,
    /// Searches made after the first failed (`retries` of the options; absent when none):
    /// the attempt is the first that lifted, else the one closest to standing, and its
    /// evaluations, rollouts and wall time are those of all the searches.
    #[serde(skip_serializing_if = "is_zero")]
    pub retries: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// The result: `squatjump one-rep-max --json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OneRepMaxReport {
    /// The heaviest load lifted, kg (`None` if none was).
    pub one_rep_max_kg: Option<f64>,
    /// Its timings (s).
    pub timings: Option<BTreeMap<String, f64>>,
    /// Joint angles at standing of its lift, rad.
    pub final_angles_rad: Option<JointValues>,
    /// The lightest load that failed, kg.
    pub failed_kg: Option<f64>,
    /// Every lifted load, in the order searched.
    pub lifted: Vec<Attempt>,
    /// Every failed load, in the order searched.
    pub failed: Vec<Attempt>,
    /// The standing tolerances.
    pub standing: Standing,
    /// Bounds of the lift's activation timings, s.
    pub bounds: SearchBounds,
    /// Rise of the bar point from the start posture to standing, m.
    pub standing_rise_m: f64,
    /// The static ceiling of the start posture, kg ([`ceiling`]): the heaviest extra load
    /// the generators hold there at full activation and rest (`None`: no ceiling below
    /// [`ceiling::MAX_CEILING_KG`]). A reference: a lift may exceed it by changing posture
    /// or with momentum, and the search does not use it.
    pub static_ceiling_kg: Option<f64>,
    /// The posture mode's best start posture (hip, knee, ankle), deg: the heaviest lift's.
    /// Absent in the default mode. The ceiling and the standing rise are computed there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_posture_deg: Option<[f64; 3]>,
    /// The static ceiling in full: the start posture's limiting joint and torques, and the
    /// lowest ceiling on the straight path in joint space to standing, with its posture.
    pub static_ceiling: LiftCeiling,
    /// The posture mode's best start statically: the highest static ceiling of the half
    /// squat's postures that can be held ([`ceiling::best_half_squat_ceiling`]), whatever
    /// the search finds. Absent in the default mode.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best_half_squat_ceiling: Option<ceiling::StaticCeiling>,
    /// How the heaviest lift arrives at standing, and whether its activations, run on past
    /// standing, take it off the ground ([`arrival`]). `None` without a lift.
    pub arrival: Option<Arrival>,
    /// Search method.
    pub method: &'static str,
    /// The run's seed.
    pub seed: u64,
    /// Whether each load's search ended at its first lift ([`OneRepMaxOptions::first_lift`];
    /// absent when not).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub first_lift: bool,
    /// What the bracket says (e.g. lifted up to the heaviest load tried).
    pub messages: Vec<String>,
    /// Whether a search stopped early: the bracket is unfinished.
    pub interrupted: bool,
    /// Wall time, s.
    pub wall_s: f64,
}

/// The variables a load's lift searches: the timings within the lift's bounds, and the start
/// posture and the plateaus in their modes.
fn lift_variables(sc: &Scene, options: &OneRepMaxOptions) -> Vec<search::Variable> {
    let mut vars = search::variables(sc, &Goal::Lift(options.standing), false);
    if let Some(h) = &options.posture {
        vars.extend(search::posture_variables(h));
    }
    if let Some(lowest) = options.submaximal {
        vars.extend(search::plateau_variables(lowest));
    }
    vars
}

/// The scene of a lift as searched: `scene` with the load, the lift's bounds and every value
/// of `timings` (an attempt's, by name: timings, start posture, plateaus). An error names a
/// variable the timings lack.
pub fn lift_scene(
    scene: &Scene,
    load_kg: f64,
    options: &OneRepMaxOptions,
    timings: &BTreeMap<String, f64>,
) -> Result<Scene> {
    let mut sc = with_load(scene, load_kg);
    sc.search_bounds = options.bounds;
    let vars = lift_variables(&sc, options);
    let x = vars
        .iter()
        .map(|v| {
            timings.get(&v.name).copied().ok_or_else(|| {
                Error::option(
                    "timings",
                    format!("the lift's timings have no `{}`", v.name),
                )
            })
        })
        .collect::<Result<Vec<f64>>>()?;
    Ok(search::apply(&sc, &vars, &x))
}

/// Searches the timings of one load and replays the best lift. The search starts from
/// `start` (timings by name, s) where given, else from the scene's timings. A load whose
/// start posture cannot be held (with a `Hold` start, a level above full activation) fails
/// unsearched, without a rollout: its `cannot_hold` says why.
pub fn attempt(
    scene: &Scene,
    load_kg: f64,
    options: &OneRepMaxOptions,
    start: Option<&BTreeMap<String, f64>>,
    progress: &(dyn Fn(usize, f64) + Sync),
) -> Result<(Attempt, Option<RolloutResult>)> {
    check_load(load_kg)?;
    let mut sc = with_load(scene, load_kg);
    sc.search_bounds = options.bounds;
    let goal = Goal::Lift(options.standing);
    let vars = lift_variables(&sc, options);
    // The scene's own start must hold the load; in the posture mode each candidate start is
    // built (and held) in its own rollout, and one that cannot be held scores as a failure.
    if options.posture.is_none() {
        if let Err(e) = crate::model::Model::try_build(&sc) {
            let timings = named(&vars, &search::current(&sc, &vars));
            return Ok((unheld(load_kg, timings, e.to_string(), None), None));
        }
    }
    if let Some(start) = start {
        let here = search::current(&sc, &vars);
        let x: Vec<f64> = vars
            .iter()
            .zip(here)
            .map(|(v, c)| start.get(&v.name).copied().unwrap_or(c))
            .collect();
        sc = search::apply(&sc, &vars, &x);
    }
    let mut o = load_options(
        &options.search,
        options.checkpoints.as_ref(),
        load_kg,
        options.search.threads,
    )?;
    if options.first_lift {
        o.stop_at = Some(0.0);
    }
    let res = match options.submaximal {
        Some(_) => submaximal_search(&mut sc, &vars, &goal, &o, progress)?,
        None => search::search(&sc, &vars, &goal, &o, progress)?,
    };
    let best = search::apply(&sc, &vars, &res.best_x);
    let run = match lift::simulate_lift(&best, options.standing) {
        Ok(run) => run,
        // The posture mode found no start that can be held under this load.
        Err(e) if options.posture.is_some() => {
            let timings = named(&vars, &res.best_x);
            return Ok((
                unheld(load_kg, timings, e.to_string(), Some((&o, &res))),
                None,
            ));
        }
        Err(e) => return Err(e),
    };
    let last = run.record.last();
    Ok((
        Attempt {
            load_kg,
            lifted: lift::lifted(&run, options.standing),
            best_score: res.best_score,
            outcome: run.outcome,
            timings: named(&vars, &res.best_x),
            limit_violations: lift::limits_broken(&run, options.standing),
            final_angles_rad: last.map(|s| s.angle.into()),
            final_time_s: last.map(|s| s.t),
            budget: o.budget,
            evaluations: res.evaluations,
            rollouts: res.rollouts,
            seed: o.seed,
            wall_s: res.wall_s,
            interrupted: res.interrupted,
            cannot_hold: None,
            retries: 0,
        },
        Some(run),
    ))
}

/// A failed attempt whose start cannot be held under the load (`why`): unsearched, or
/// searched with `searched`'s options and result when no candidate start could be held.
fn unheld(
    load_kg: f64,
    timings: BTreeMap<String, f64>,
    why: String,
    searched: Option<(&SearchOptions, &search::SearchResult)>,
) -> Attempt {
    Attempt {
        load_kg,
        lifted: false,
        best_score: search::FAILURE_SCORE,
        outcome: Outcome::Fell,
        timings,
        limit_violations: Vec::new(),
        final_angles_rad: None,
        final_time_s: None,
        budget: searched.map_or(0, |(o, _)| o.budget),
        evaluations: searched.map_or(0, |(_, r)| r.evaluations),
        rollouts: searched.map_or(0, |(_, r)| r.rollouts),
        seed: searched.map_or(0, |(o, _)| o.seed),
        wall_s: searched.map_or(0.0, |(_, r)| r.wall_s),
        interrupted: searched.is_some_and(|(_, r)| r.interrupted),
        cannot_hold: Some(why),
        retries: 0,
    }
}

/// A submaximal lift's search in two stages (docs/model.md §13): the maximal lift first
/// (the plateaus held at the scene's, half the budget, no checkpoint: it is rerun alike on a
/// resume), then every variable from its best point with the rest of the budget. The better
/// of the two is the result, its evaluations the sum; `sc` becomes the second stage's start.
fn submaximal_search(
    sc: &mut Scene,
    vars: &[search::Variable],
    goal: &Goal,
    o: &search::SearchOptions,
    progress: &(dyn Fn(usize, f64) + Sync),
) -> Result<search::SearchResult> {
    let maximal: Vec<search::Variable> = vars
        .iter()
        .filter(|v| v.part != search::Part::Plateau)
        .cloned()
        .collect();
    let first_budget = o.budget / 2;
    let first = search::search(
        sc,
        &maximal,
        goal,
        &search::SearchOptions {
            budget: first_budget,
            checkpoint: None,
            resume: None,
            ..o.clone()
        },
        progress,
    )?;
    *sc = search::apply(sc, &maximal, &first.best_x);
    let second = search::search(
        sc,
        vars,
        goal,
        &search::SearchOptions {
            budget: o.budget - first_budget,
            ..o.clone()
        },
        &|n, best| progress(first_budget + n, best.min(first.best_score)),
    )?;
    let mut res = second;
    if first.best_score < res.best_score {
        // The first stage's best is the second's start, `sc`.
        res.best_x = search::current(sc, vars);
        res.best_score = first.best_score;
    }
    res.evaluations += first.evaluations;
    res.rollouts += first.rollouts;
    res.wall_s += first.wall_s;
    res.interrupted |= first.interrupted;
    Ok(res)
}

/// Brackets and bisects the load. Each load's search starts from the best timings found so
/// far (the heaviest lift, or the failed attempt closest to standing; the scene's timings for
/// the first load), so the attempts are a deterministic sequence. `progress(load,
/// evaluations, best score)` is called as each load's search goes. Returns the report and
/// the rollout of the heaviest lift.
pub fn run(
    scene: &Scene,
    options: &OneRepMaxOptions,
    progress: &(dyn Fn(f64, usize, f64) + Sync),
) -> Result<(OneRepMaxReport, Option<RolloutResult>)> {
    let start = std::time::Instant::now();
    let o = options;
    check_load(o.start_kg)?;
    check_load(o.max_kg)?;
    if !(o.step_kg > 0.0 && o.resolution_kg > 0.0 && o.step_kg.is_finite()) {
        return Err(Error::option(
            "step_kg",
            "the step and the resolution must be positive numbers of kg",
        ));
    }
    let mut b = Bracket {
        scene,
        o,
        progress,
        lifted: Vec::new(),
        failed: Vec::new(),
        messages: Vec::new(),
        lo: None,
        hi: None,
    };
    let interrupted = b.run()?.is_none();
    let Bracket {
        lifted,
        failed,
        messages,
        lo,
        hi,
        ..
    } = b;
    let best = lifted
        .iter()
        .filter(|(a, _)| Some(a.load_kg) == lo)
        .max_by(|a, b| a.0.load_kg.total_cmp(&b.0.load_kg))
        .cloned();
    // The posture mode's ceiling and rise are those of the heaviest lift's own start.
    let at = match (&o.posture, &best) {
        (Some(h), Some((a, _))) => {
            let vars = search::posture_variables(h);
            let here = search::current(scene, &vars);
            let x: Vec<f64> = (vars.iter().zip(here))
                .map(|(v, c)| a.timings.get(&v.name).copied().unwrap_or(c))
                .collect();
            search::apply(scene, &vars, &x)
        }
        _ => scene.clone(),
    };
    let ceiling = ceiling::lift_ceiling(&at);
    let arrival = match &best {
        Some((a, r)) => arrival(&lift_scene(scene, a.load_kg, o, &a.timings)?, r)?,
        None => None,
    };
    let report = OneRepMaxReport {
        arrival,
        start_posture_deg: o.posture.and(best.as_ref()).map(|_| {
            let p = at.start_posture;
            [p.hip, p.knee, p.ankle].map(f64::to_degrees)
        }),
        one_rep_max_kg: best.as_ref().map(|(a, _)| a.load_kg),
        timings: best.as_ref().map(|(a, _)| a.timings.clone()),
        final_angles_rad: best.as_ref().and_then(|(a, _)| a.final_angles_rad),
        failed_kg: hi,
        standing: o.standing,
        bounds: o.bounds,
        standing_rise_m: standing_rise(&with_load(&at, o.start_kg)),
        static_ceiling_kg: ceiling.start.ceiling_kg,
        static_ceiling: ceiling,
        best_half_squat_ceiling: o
            .posture
            .as_ref()
            .and_then(|h| ceiling::best_half_squat_ceiling(&with_load(scene, o.start_kg), h)),
        method: o.search.method.name(),
        seed: o.search.seed,
        first_lift: o.first_lift,
        messages,
        interrupted,
        wall_s: start.elapsed().as_secs_f64(),
        lifted: lifted.iter().map(|(a, _)| a.clone()).collect(),
        failed,
    };
    Ok((report, best.map(|(_, r)| r)))
}

/// The load bracket of [`run`]: the attempts so far, and the heaviest load lifted (`lo`) and
/// the lightest failed (`hi`).
struct Bracket<'a> {
    scene: &'a Scene,
    o: &'a OneRepMaxOptions,
    progress: &'a (dyn Fn(f64, usize, f64) + Sync),
    lifted: Vec<(Attempt, RolloutResult)>,
    failed: Vec<Attempt>,
    messages: Vec<String>,
    lo: Option<f64>,
    hi: Option<f64>,
}

impl Bracket<'_> {
    fn round(&self, x: f64) -> f64 {
        (x / self.o.resolution_kg).round() * self.o.resolution_kg
    }

    /// One load's attempt: `Some(lifted)`, or `None` when its search was interrupted.
    fn try_load(&mut self, load: f64) -> Result<Option<bool>> {
        // Warm start: the heaviest lift so far, else the failed attempt closest to standing.
        let warm = (self.lifted.iter())
            .map(|(a, _)| a)
            .max_by(|a, b| a.load_kg.total_cmp(&b.load_kg))
            .or_else(|| {
                (self.failed.iter())
                    .filter(|a| !a.interrupted)
                    .min_by(|a, b| a.best_score.total_cmp(&b.best_score))
            })
            .map(|a| a.timings.clone());
        let progress = self.progress;
        let (a, r) =
            self.attempt_with_retries(load, warm.as_ref(), &|n, best| progress(load, n, best))?;
        if a.interrupted {
            self.failed.push(a);
            return Ok(None);
        }
        let ok = a.lifted;
        match r {
            Some(r) if ok => self.lifted.push((a, r)),
            _ => self.failed.push(a),
        }
        Ok(Some(ok))
    }

    /// One load's search and, while it fails and retries remain, its searches with the next
    /// seeds from the same warm start (each retry with its own checkpoint directory,
    /// `retry_N`): the first that lifts, else the failure closest to standing.
    fn attempt_with_retries(
        &self,
        load: f64,
        warm: Option<&BTreeMap<String, f64>>,
        progress: &(dyn Fn(usize, f64) + Sync),
    ) -> Result<(Attempt, Option<RolloutResult>)> {
        let (mut best, mut run) = attempt(self.scene, load, self.o, warm, progress)?;
        let (mut evaluations, mut rollouts, mut wall_s) =
            (best.evaluations, best.rollouts, best.wall_s);
        let mut retries = 0;
        while !best.lifted
            && !best.interrupted
            && best.cannot_hold.is_none()
            && retries < self.o.retries
        {
            retries += 1;
            let mut o = self.o.clone();
            o.search.seed = retry_seed(self.o.search.seed, retries);
            o.checkpoints = self.o.checkpoints.as_ref().map(|c| Checkpoints {
                dir: c.dir.join(format!("retry_{retries}")),
                every_s: c.every_s,
                resume_from: c
                    .resume_from
                    .as_ref()
                    .map(|d| d.join(format!("retry_{retries}"))),
            });
            let done = evaluations;
            let (a, r) = attempt(self.scene, load, &o, warm, &|n, b| progress(done + n, b))?;
            evaluations += a.evaluations;
            rollouts += a.rollouts;
            wall_s += a.wall_s;
            if a.lifted || a.interrupted || a.best_score < best.best_score {
                (best, run) = (a, r);
            }
        }
        best.evaluations = evaluations;
        best.rollouts = rollouts;
        best.wall_s = wall_s;
        best.retries = retries;
        Ok((best, run))
    }

    /// Brackets the load from the start load, then bisects the bracket. `None` when a search
    /// was interrupted.
    fn run(&mut self) -> Result<Option<()>> {
        let Some(first) = self.try_load(self.o.start_kg)? else {
            return Ok(None);
        };
        let bracketed = if first {
            self.lo = Some(self.o.start_kg);
            self.up()?
        } else {
            self.hi = Some(self.o.start_kg);
            self.down()?
        };
        match bracketed {
            None => Ok(None),
            Some(false) => Ok(Some(())),
            Some(true) => self.bisect(),
        }
    }

    /// Steps up from a lift until a load fails: `Some(true)` once bracketed, `Some(false)`
    /// when the next step exceeds the heaviest load tried, `None` when interrupted.
    fn up(&mut self) -> Result<Option<bool>> {
        loop {
            let next = self.round(self.lo.unwrap_or(0.0) + self.o.step_kg);
            if next > self.o.max_kg {
                self.messages.push(format!(
                    "lifted {} kg; the next step exceeds the heaviest load tried ({} kg)",
                    self.lo.unwrap_or(0.0),
                    self.o.max_kg
                ));
                return Ok(Some(false));
            }
            match self.try_load(next)? {
                None => return Ok(None),
                Some(true) => self.lo = Some(next),
                Some(false) => {
                    self.hi = Some(next);
                    return Ok(Some(true));
                }
            }
        }
    }

    /// Steps down from a failure until a load is lifted: `Some(true)` once bracketed,
    /// `Some(false)` when even 0 kg failed, `None` when interrupted.
    fn down(&mut self) -> Result<Option<bool>> {
        loop {
            let h = self.hi.unwrap_or(0.0);
            if h <= 0.0 {
                self.messages.push("even 0 kg was not lifted".into());
                return Ok(Some(false));
            }
            let next = self.round((h - self.o.step_kg).max(0.0));
            match self.try_load(next)? {
                None => return Ok(None),
                Some(true) => {
                    self.lo = Some(next);
                    return Ok(Some(true));
                }
                Some(false) => self.hi = Some(next),
            }
        }
    }

    /// Bisection between the lifted `lo` and the failed `hi`, down to the resolution. `None`
    /// when interrupted.
    fn bisect(&mut self) -> Result<Option<()>> {
        while let (Some(l), Some(h)) = (self.lo, self.hi) {
            let steps = ((h - l) / self.o.resolution_kg).round() as i64;
            if steps <= 1 {
                break;
            }
            let mid = l + (steps / 2) as f64 * self.o.resolution_kg;
            match self.try_load(mid)? {
                None => return Ok(None),
                Some(true) => self.lo = Some(mid),
                Some(false) => self.hi = Some(mid),
            }
        }
        Ok(Some(()))
    }
}
