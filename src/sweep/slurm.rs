//! The sbatch script of a sweep: a Slurm array of N tasks, task K running shard K/N with
//! `--shard slurm`, its time and memory per task estimated from rollouts timed on the machine
//! that writes the script (`squatjump bench`'s batches).

use std::path::Path;

use serde::Serialize;

use super::file::{Action, MethodSpec, Until};
use super::plan::Plan;
use crate::bench;
use crate::error::Result;
use crate::rollout::StopAt;
use crate::search;

/// Rollouts timed for each kind of rollout a sweep needs.
pub const BENCH_ROLLOUTS: usize = 12;
/// Most array tasks (Slurm's default `MaxArraySize` is 1001).
pub const MAX_TASKS: usize = 1000;
/// Safety factor on the estimated time (other machines, other points, a loaded node).
pub const TIME_FACTOR: f64 = 2.0;
/// Fixed allowance per task, s: start-up, validating every point, writing results.
pub const TIME_MARGIN_S: f64 = 300.0;

/// The estimate behind the script's `--time`, `--mem` and `--array`.
#[derive(Debug, Clone, Serialize)]
pub struct Estimate {
    /// Wall time of one rollout to toe-off on one thread, s (median of the bench).
    pub toe_off_rollout_s: f64,
    /// Wall time of one rollout as a `Run` point needs it (to landing or the end), s; the
    /// toe-off figure for the search actions.
    pub run_rollout_s: f64,
    /// Rollouts to toe-off per point (an upper bound for profiles).
    pub toe_off_rollouts_per_point: f64,
    /// Longer rollouts per point (`Run`; the best run of a search).
    pub run_rollouts_per_point: f64,
    /// Estimated wall time of one point on one thread, s.
    pub point_s: f64,
    /// Points in the sweep.
    pub points: usize,
    /// Array tasks.
    pub tasks: usize,
    /// CPUs per task.
    pub cpus: usize,
    /// Points per task (the largest shard).
    pub points_per_task: usize,
    /// Estimated wall time of one task, s (before the safety factor).
    pub task_s: f64,
    /// `--time` of the script, s.
    pub time_limit_s: f64,
    /// Peak resident memory of this process after the bench, MB.
    pub measured_rss_mb: f64,
    /// `--mem` of the script, MB.
    pub mem_mb: u64,
}

/// The peak resident set size of this process, MB (Linux `VmHWM`; 0 elsewhere).
fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1).map(str::to_string))
        })
        .and_then(|kb| kb.parse::<f64>().ok())
        .map_or(0.0, |kb| kb / 1024.0)
}

/// Median wall time of `n` rollouts of the base scene (timings drawn in its search bounds).
fn time_rollouts(plan: &Plan, stop: StopAt, n: usize) -> Result<f64> {
    let timings = bench::draw_timings(&plan.base, n, 1);
    let timed = bench::run_batch(&plan.base, &timings, 1, stop, &|| {})?;
    Ok(bench::report(&timed, 1, 1.0).median_rollout_ms * 1e-3)
}

/// Evaluations a search may make: its budget, plus one generation for CMA-ES (it stops at
/// the first generation boundary at or past the budget).
fn evaluations(method: &MethodSpec, budget: usize) -> f64 {
    match method {
        MethodSpec::Cmaes { population, .. } => (budget + population) as f64,
        _ => budget as f64,
    }
}

/// Estimates a sweep's cost per point and per task from rollouts timed here. `tasks`:
/// the array size (`None`: enough tasks that each runs about 30 min of work, at most one
/// per point); `cpus`: CPUs per task.
pub fn estimate(plan: &Plan, tasks: Option<usize>, cpus: usize) -> Result<Estimate> {
    let cpus = cpus.max(1);
    let toe_off = time_rollouts(plan, StopAt::ToeOff, BENCH_ROLLOUTS)?;
    let (run_stop, run_n) = match &plan.file.action {
        Action::Run {
            until: Until::ToeOff,
        } => (StopAt::ToeOff, 0),
        Action::Run { until: Until::End } | Action::OneRepMax { .. } => {
            (StopAt::End, BENCH_ROLLOUTS / 3)
        }
        _ => (StopAt::Landing, BENCH_ROLLOUTS / 3),
    };
    let run = if run_n == 0 {
        toe_off
    } else {
        time_rollouts(plan, run_stop, run_n.max(1))?
    };
    let (short, long) = match &plan.file.action {
        Action::Run { .. } => (0.0, 1.0),
        Action::Match { method, budget, .. } | Action::Optimize { method, budget, .. } => {
            (evaluations(method, *budget), 1.0)
        }
        Action::Loads {
            loads,
            method,
            budget,
        } => (
            loads.len() as f64 * (evaluations(method, *budget) + 1.0),
            0.0,
        ),
        // A guess: the bracket and the bisection search about eight loads, each lift a
        // rollout of the scene to its end time at most.
        Action::OneRepMax { method, budget, .. } => (0.0, 8.0 * evaluations(method, *budget)),
        Action::Profile {
            step_ms,
            budget,
            interval_budget,
            ..
        } => {
            // An upper bound: every variable walked over its whole range in both
            // directions, each value re-optimised with the inner budget (plus a generation)
            // and its edge bisected.
            let goal = search::Goal::Optimize;
            let vars = search::variables(&plan.base, &goal, false);
            let values: f64 = vars
                .iter()
                .map(|v| ((v.hi - v.lo) / v.resolution / *step_ms as f64).ceil() + 2.0 * 8.0)
                .sum();
            (
                (values * (*budget as f64 + 24.0)).min(*interval_budget as f64),
                0.0,
            )
        }
    };
    let point_s = short * toe_off + long * run;
    let points = plan.points.len();
    let total = point_s * points as f64;
    let tasks = tasks
        .unwrap_or_else(|| (total / (cpus as f64 * 1800.0)).ceil() as usize)
        .clamp(1, points.clamp(1, MAX_TASKS));
    let points_per_task = points.div_ceil(tasks);
    let task_s = point_s * points_per_task.div_ceil(cpus) as f64;
    let time_limit_s = ((task_s * TIME_FACTOR + TIME_MARGIN_S) / 60.0).ceil() * 60.0;
    let measured_rss_mb = peak_rss_mb();
    // Each point runs on its own thread with its own model and record (a few MB); the
    // process's own peak covers the binary, the plan and one rollout.
    let mem_mb =
        ((2.0 * measured_rss_mb + 64.0 * cpus as f64).max(256.0) / 64.0).ceil() as u64 * 64;
    Ok(Estimate {
        toe_off_rollout_s: toe_off,
        run_rollout_s: run,
        toe_off_rollouts_per_point: short,
        run_rollouts_per_point: long,
        point_s,
        points,
        tasks,
        cpus,
        points_per_task,
        task_s,
        time_limit_s,
        measured_rss_mb,
        mem_mb,
    })
}

/// `HH:MM:SS` (days folded into hours, as sbatch accepts).
pub fn hms(s: f64) -> String {
    let s = s.max(60.0).ceil() as u64;
    format!("{:02}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}

/// A path quoted for the shell.
fn quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', r"'\''"))
}

/// The sbatch script: `exe` runs `sweep SWEEP --out DIR --shard slurm` in every task of
/// an array `0-(tasks-1)`; `host` names the machine the estimate was measured on.
pub fn script(
    plan: &Plan,
    e: &Estimate,
    exe: &Path,
    sweep: &Path,
    out: &Path,
    host: &str,
) -> String {
    let job = crate::output::safe_name(&plan.file.name);
    let mut s = String::new();
    s.push_str("#!/bin/bash\n");
    s.push_str(&format!(
        "# squatjump sweep `{}`: {} points ({}), as a Slurm array of {} tasks.\n",
        plan.file.name,
        e.points,
        plan.file.action.name(),
        e.tasks
    ));
    s.push_str(&format!(
        "# Task K runs the points whose index is K modulo {} (`--shard slurm`: K from\n\
         # SLURM_ARRAY_TASK_ID, N from SLURM_ARRAY_TASK_COUNT); each point writes its own result\n\
         # file, so tasks share nothing and a resubmitted task skips the points already done.\n",
        e.tasks
    ));
    s.push_str(&format!(
        "# Estimated by `squatjump sweep --slurm-script` on {host}, from rollouts of the base scene\n\
         # timed there as `squatjump bench` times them (one thread, timings drawn in the search\n\
         # bounds, the median of {BENCH_ROLLOUTS}):\n\
         #   one rollout to toe-off {:.1} ms; one {} rollout {:.1} ms;\n\
         #   one point: {:.0} rollouts to toe-off + {:.0} longer = {:.2} s on one thread;\n\
         #   one task: {} points on {} CPUs (one point per CPU at a time) = {:.0} s;\n\
         #   --time = {TIME_FACTOR} x that + {TIME_MARGIN_S:.0} s, rounded up to a minute;\n\
         #   --mem = 2 x the peak memory of the estimating process ({:.0} MB) + 64 MB per CPU,\n\
         #   at least 256 MB, rounded up to 64 MB.\n",
        e.toe_off_rollout_s * 1e3,
        match plan.file.action {
            Action::Run { until: Until::End } => "end-time",
            Action::Run { until: Until::ToeOff } => "toe-off",
            _ => "landing",
        },
        e.run_rollout_s * 1e3,
        e.toe_off_rollouts_per_point,
        e.run_rollouts_per_point,
        e.point_s,
        e.points_per_task,
        e.cpus,
        e.task_s,
        e.measured_rss_mb,
    ));
    s.push_str(&format!(
        "# Submit: sbatch THIS_FILE; when the array is done: {} sweep-merge {}\n",
        quote(exe),
        quote(out)
    ));
    s.push_str(&format!("#SBATCH --job-name=squatjump-{job}\n"));
    s.push_str(&format!("#SBATCH --array=0-{}\n", e.tasks - 1));
    s.push_str("#SBATCH --ntasks=1\n");
    s.push_str(&format!("#SBATCH --cpus-per-task={}\n", e.cpus));
    s.push_str(&format!("#SBATCH --time={}\n", hms(e.time_limit_s)));
    s.push_str(&format!("#SBATCH --mem={}M\n", e.mem_mb));
    s.push_str(&format!(
        "#SBATCH --output={}/slurm-%A_%a.out\n",
        out.display()
    ));
    s.push_str("set -euo pipefail\n");
    s.push_str(&format!(
        "exec {} sweep {} --out {} --shard slurm --threads \"${{SLURM_CPUS_PER_TASK:-{}}}\"\n",
        quote(exe),
        quote(sweep),
        quote(out),
        e.cpus
    ));
    s
}
