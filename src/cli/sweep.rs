//! `squatjump sweep` (run a sweep file's points, locally or as one shard of many, or print
//! its sbatch script) and `squatjump sweep-merge` (collect a results directory into one
//! table): the command line over the library's `sweep` module.

use std::path::{Path, PathBuf};

use squatjump::sweep::{merge, slurm, store, Plan, Shard};

use super::exit::RunFailed;
use super::out::{out, outln};
use super::progress::progress;

/// `squatjump sweep`.
#[derive(clap::Args)]
pub(crate) struct SweepArgs {
    /// The sweep file (RON; see docs/guide.md, "Sweeps").
    sweep: PathBuf,
    /// Results directory: the manifest, one result file per point and, after a whole run,
    /// table.csv and table.json.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Run only shard K of N (K = 0 … N-1: the points whose index is K modulo N), or
    /// `slurm`: K and N from SLURM_ARRAY_TASK_ID (less SLURM_ARRAY_TASK_MIN) and
    /// SLURM_ARRAY_TASK_COUNT. A shard does not merge; run `sweep-merge DIR` when all are done.
    #[arg(long, value_name = "K/N|slurm")]
    shard: Option<String>,
    /// Points run at once (each on one thread; default: SLURM_CPUS_PER_TASK inside Slurm,
    /// else the machine's cores). The results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Print an sbatch script for the sweep (a Slurm array, `--shard slurm` per task) with
    /// the time and memory per task estimated from rollouts timed on this machine; runs no
    /// point, but creates DIR with its manifest (Slurm writes the tasks' logs there).
    #[arg(long)]
    slurm_script: bool,
    /// With --slurm-script: array tasks (default: about 30 min of estimated work per task).
    #[arg(long)]
    tasks: Option<usize>,
    /// With --slurm-script: CPUs per task.
    #[arg(long, default_value_t = 1)]
    cpus_per_task: usize,
    /// Seconds between saves of a search point's checkpoint (DIR/checkpoints/), from which
    /// a point killed mid-search resumes.
    #[arg(long, default_value_t = store::CHECKPOINT_EVERY_S)]
    checkpoint_every_s: f64,
    /// Only validate the sweep (every point's scene) and print its points; runs nothing.
    #[arg(long)]
    check: bool,
}

/// `squatjump sweep-merge`.
#[derive(clap::Args)]
pub(crate) struct MergeArgs {
    /// A results directory of `squatjump sweep --out DIR`.
    dir: PathBuf,
    /// Exit 0 even when points are missing or failed (the tables list them).
    #[arg(long)]
    allow_missing: bool,
    /// Also draw COLUMN (a recorded column) against the parameters:
    /// DIR/sensitivity.svg and .png.
    #[arg(long, value_name = "COLUMN")]
    plot: Option<String>,
    /// With --plot: the parameter on the x axis (default: the first).
    #[arg(long, value_name = "PATH")]
    x: Option<String>,
    /// With --plot: the parameter whose values are the lines (default: the second).
    #[arg(long, value_name = "PATH")]
    series: Option<String>,
    /// With --plot: the parameter whose values are the panels (default: the third).
    #[arg(long, value_name = "PATH")]
    panels: Option<String>,
}

/// Index lists as ranges: `0, 2, 5-9`.
fn ranges(v: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j + 1 < v.len() && v[j + 1] == v[j] + 1 {
            j += 1;
        }
        parts.push(if j > i + 1 {
            format!("{}-{}", v[i], v[j])
        } else if j == i + 1 {
            format!("{}, {}", v[i], v[j])
        } else {
            v[i].to_string()
        });
        i = j + 1;
    }
    parts.join(", ")
}

fn absolute(p: &Path) -> anyhow::Result<PathBuf> {
    std::path::absolute(p).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))
}

/// Runs `squatjump sweep`.
pub(crate) fn sweep(a: &SweepArgs) -> anyhow::Result<()> {
    let plan = Plan::load(&a.sweep)?;
    if a.check {
        outln!(
            "{}: {} points ({}), every scene valid",
            plan.file.name,
            plan.points.len(),
            plan.file.action.name()
        )?;
        return Ok(());
    }
    let out = a
        .out
        .as_ref()
        .ok_or_else(|| anyhow::anyhow!("--out DIR is required: where the results go"))?;
    if a.slurm_script {
        anyhow::ensure!(
            a.shard.is_none(),
            "--slurm-script and --shard do not go together"
        );
        anyhow::ensure!(a.cpus_per_task > 0, "--cpus-per-task must be at least 1");
        anyhow::ensure!(a.tasks != Some(0), "--tasks must be at least 1");
        let e = slurm::estimate(&plan, a.tasks, a.cpus_per_task)?;
        // Slurm opens the tasks' log files in DIR before they start, so DIR must exist; its
        // manifest also refuses a directory of another sweep now rather than in every task.
        store::prepare(out, &plan)?;
        let exe = std::env::current_exe()?;
        let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
            .map(|h| h.trim().to_string())
            .unwrap_or_else(|_| "this machine".into());
        out!(
            "{}",
            slurm::script(
                &plan,
                &e,
                &exe,
                &absolute(&a.sweep)?,
                &absolute(out)?,
                &host
            )
        )?;
        return Ok(());
    }
    let shard = match a.shard.as_deref() {
        None => Shard::ALL,
        Some("slurm") => {
            Shard::from_slurm(|k| std::env::var(k).ok()).map_err(anyhow::Error::msg)?
        }
        Some(s) => Shard::parse(s).map_err(anyhow::Error::msg)?,
    };
    let threads = match a.threads {
        Some(0) => anyhow::bail!("--threads must be at least 1"),
        Some(t) => t,
        None => std::env::var("SLURM_CPUS_PER_TASK")
            .ok()
            .and_then(|v| v.parse().ok())
            .filter(|&t: &usize| t > 0)
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
    };
    let start = std::time::Instant::now();
    let bar = progress(0, "points");
    anyhow::ensure!(
        a.checkpoint_every_s >= 0.0 && a.checkpoint_every_s.is_finite(),
        "--checkpoint-every-s must be a finite number >= 0"
    );
    let report = store::run_shard(
        out,
        &plan,
        shard,
        threads,
        a.checkpoint_every_s,
        &|done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        },
    )?;
    bar.finish_and_clear();
    outln!(
        "{}: shard {}/{} of {} points: {} points, {} skipped (done before), {} run, {} failed, {:.2} s on {threads} thread(s)",
        plan.file.name,
        shard.k,
        shard.n,
        plan.points.len(),
        report.points,
        report.skipped,
        report.ran,
        report.failed.len(),
        start.elapsed().as_secs_f64()
    )?;
    for (i, e) in &report.failed {
        eprintln!("point {i} failed: {e}");
    }
    if shard == Shard::ALL {
        let t = merge::write(out)?;
        let (c, j) = merge::table_paths(out);
        outln!(
            "wrote {} and {} ({} rows)",
            c.display(),
            j.display(),
            t.rows.len()
        )?;
    }
    if !report.failed.is_empty() {
        return Err(RunFailed(format!(
            "{} of the shard's points failed: {}",
            report.failed.len(),
            ranges(&report.failed.iter().map(|f| f.0).collect::<Vec<_>>())
        ))
        .into());
    }
    Ok(())
}

/// Runs `squatjump sweep-merge`.
pub(crate) fn sweep_merge(a: &MergeArgs) -> anyhow::Result<()> {
    let t = merge::write(&a.dir)?;
    let (c, j) = merge::table_paths(&a.dir);
    let ok = t.rows.iter().filter(|r| r.status == "ok").count();
    outln!(
        "{}: {} points: {ok} ok, {} failed, {} missing; wrote {} and {}",
        t.name,
        t.rows.len(),
        t.failed.len(),
        t.missing.len(),
        c.display(),
        j.display()
    )?;
    for r in t.rows.iter().filter(|r| r.status == "failed") {
        eprintln!(
            "point {} failed: {}",
            r.index,
            r.error.as_deref().unwrap_or("")
        );
    }
    if let Some(y) = &a.plot {
        let spec = merge::PlotSpec {
            y: y.clone(),
            x: a.x.clone(),
            series: a.series.clone(),
            panels: a.panels.clone(),
        };
        let chart = merge::sensitivity_chart(&t, &spec)?;
        let (svg, png) = merge::write_chart(&a.dir, &chart)?;
        outln!("wrote {} and {}", svg.display(), png.display())?;
    }
    let problems: Vec<String> = [("missing", &t.missing), ("failed", &t.failed)]
        .into_iter()
        .filter(|(_, points)| !points.is_empty())
        .map(|(what, points)| {
            let (n, all) = (points.len(), t.rows.len());
            format!("{n} of {all} points {what}: {}", ranges(points))
        })
        .collect();
    if problems.is_empty() || a.allow_missing {
        for p in &problems {
            eprintln!("note: {p}");
        }
        Ok(())
    } else {
        Err(RunFailed(format!(
            "{} (rerun `squatjump sweep` with the same --out to complete it, or pass --allow-missing)",
            problems.join("; ")
        ))
        .into())
    }
}
