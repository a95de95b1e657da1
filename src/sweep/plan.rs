//! The plan of a sweep: its points expanded deterministically from the sweep file (grid
//! parameters as a full factorial, random ones drawn from each point's seed), each point's
//! scene validated up front, the assignment of points to shards, and the study's fingerprint.

use std::path::{Path, PathBuf};

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::file::{Action, SweepFile, Values};
use crate::error::{Error, Result};
use crate::scene::{self, Override, Scene, ScoreTerm};

pub use super::record::{default_record, result_keys};

/// Most points a sweep may have (a typing-error guard: 10 million).
pub const MAX_POINTS: usize = 10_000_000;

/// The value of one parameter at one point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ParamValue {
    /// A number.
    Number(f64),
    /// A RON value text (from `Texts`).
    Text(String),
}

impl ParamValue {
    /// The value as RON text for `--set PATH=VALUE`: integers without a fraction (so that
    /// they also set integer fields), other numbers in Rust's shortest round-trip form.
    pub fn ron(&self) -> String {
        match self {
            ParamValue::Number(v) => number_text(*v),
            ParamValue::Text(t) => t.clone(),
        }
    }
}

/// A number as RON text that parses back to the same f64.
pub fn number_text(v: f64) -> String {
    if v.is_finite() && v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v:?}")
    }
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Index in the sweep, from 0 (the result file's name and the table's row).
    pub index: usize,
    /// The point's seed (searches, profiles), from the sweep seed and the index only.
    pub seed: u64,
    /// One value per parameter, in the sweep file's order.
    pub values: Vec<ParamValue>,
}

/// A parsed, expanded and validated sweep.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The sweep file as parsed.
    pub file: SweepFile,
    /// Where the sweep file is.
    pub sweep_path: PathBuf,
    /// The base scene's path (resolved against the sweep file's folder).
    pub scene_path: PathBuf,
    /// The base scene's text.
    pub scene_text: String,
    /// The base scene with the sweep's fixed overrides.
    pub base: Scene,
    /// Every point, in index order.
    pub points: Vec<Point>,
    /// The record columns (the file's, or the action's defaults).
    pub record: Vec<String>,
    /// Fingerprint of the study (sweep file, base scene, points): result files of another
    /// study are refused.
    pub fingerprint: String,
}

/// SplitMix64: a well-mixed 64-bit hash step.
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of point `index` of a sweep seeded `seed`: depends on these two only, never on the
/// shard, the thread or the order in which points run.
pub fn point_seed(seed: u64, index: usize) -> u64 {
    splitmix64(seed ^ splitmix64(index as u64))
}

/// The seed of a point's random parameter draws (a stream apart from [`point_seed`]).
fn draw_seed(seed: u64, index: usize) -> u64 {
    splitmix64(point_seed(seed, index) ^ 0x5851_f42d_4c95_7f2d)
}

/// A uniform number in [0, 1).
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// FNV-1a of a text, as 16 hex digits.
pub fn fnv(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Shard `k` of `n`: the points whose index is `k` modulo `n` (round robin, so that a cost
/// that grows along a parameter is shared out evenly).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 0 ..= n - 1.
    pub k: usize,
    /// Number of shards, >= 1.
    pub n: usize,
}

impl Shard {
    /// The whole sweep as one shard.
    pub const ALL: Shard = Shard { k: 0, n: 1 };

    /// Parses `K/N` (K = 0 … N − 1, as Slurm's array task ids).
    pub fn parse(text: &str) -> std::result::Result<Shard, String> {
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| format!("--shard `{text}`: expected K/N (e.g. 0/4) or `slurm`"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| format!("--shard `{text}`: K is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("--shard `{text}`: N is not a whole number"))?;
        Shard::new(k, n).map_err(|m| format!("--shard `{text}`: {m}"))
    }

    /// Shard `k` of `n`, checked.
    pub fn new(k: usize, n: usize) -> std::result::Result<Shard, String> {
        if n == 0 {
            return Err("N must be at least 1".into());
        }
        if k >= n {
            return Err(format!("K must be 0 … N − 1 = {}, got {k}", n - 1));
        }
        Ok(Shard { k, n })
    }

    /// The shard of a Slurm array task: K = `SLURM_ARRAY_TASK_ID` − `SLURM_ARRAY_TASK_MIN`
    /// (0 when unset), N = `SLURM_ARRAY_TASK_COUNT`, read through `var`.
    pub fn from_slurm(var: impl Fn(&str) -> Option<String>) -> std::result::Result<Shard, String> {
        let get = |name: &str| -> std::result::Result<usize, String> {
            let v = var(name).ok_or_else(|| {
                format!(
                    "--shard slurm: {name} is not set (run it inside a Slurm array job, \
                     `sbatch --array=0-N`, or give --shard K/N)"
                )
            })?;
            v.trim()
                .parse()
                .map_err(|_| format!("--shard slurm: {name} = `{v}` is not a whole number"))
        };
        let id = get("SLURM_ARRAY_TASK_ID")?;
        let count = get("SLURM_ARRAY_TASK_COUNT")?;
        let min = match var("SLURM_ARRAY_TASK_MIN") {
            Some(_) => get("SLURM_ARRAY_TASK_MIN")?,
            None => 0,
        };
        let k = id.checked_sub(min).ok_or_else(|| {
            format!("--shard slurm: SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}")
        })?;
        Shard::new(k, count).map_err(|m| {
            format!(
                "--shard slurm: task {id} of an array of {count} from {min}: {m} (submit the \
                 array as --array=0-{})",
                count.saturating_sub(1)
            )
        })
    }

    /// Whether the point of this index belongs to the shard.
    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k
    }
}

/// The values of a grid parameter (`None` for a random one).
fn grid_values(v: &Values) -> std::result::Result<Option<Vec<ParamValue>>, String> {
    let spaced = |from: f64, to: f64, count: usize, log: bool| {
        if !(from.is_finite() && to.is_finite()) {
            return Err("from and to must be finite numbers".to_string());
        }
        if count < 2 {
            return Err(format!("count must be at least 2, got {count}"));
        }
        if log && !(from > 0.0 && to > 0.0) {
            return Err("a LogRange needs from > 0 and to > 0".to_string());
        }
        Ok((0..count)
            .map(|i| {
                let f = i as f64 / (count - 1) as f64;
                let x = if i == count - 1 {
                    to
                } else if log {
                    (from.ln() + f * (to.ln() - from.ln())).exp()
                } else {
                    from + f * (to - from)
                };
                ParamValue::Number(x)
            })
            .collect())
    };
    match v {
        Values::List(xs) => {
            if xs.is_empty() {
                return Err("the list is empty".into());
            }
            if let Some(x) = xs.iter().find(|x| !x.is_finite()) {
                return Err(format!("{x} is not a finite number"));
            }
            Ok(Some(xs.iter().map(|&x| ParamValue::Number(x)).collect()))
        }
        Values::Texts(ts) => {
            if ts.is_empty() {
                return Err("the list is empty".into());
            }
            Ok(Some(ts.iter().cloned().map(ParamValue::Text).collect()))
        }
        Values::Range { from, to, count } => spaced(*from, *to, *count, false).map(Some),
        Values::LogRange { from, to, count } => spaced(*from, *to, *count, true).map(Some),
        Values::Uniform { lo, hi } | Values::LogUniform { lo, hi } => {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(format!("needs finite lo < hi, got lo {lo}, hi {hi}"));
            }
            if matches!(v, Values::LogUniform { .. }) && *lo <= 0.0 {
                return Err(format!("a LogUniform needs lo > 0, got {lo}"));
            }
            Ok(None)
        }
        Values::Normal { mean, sd } => {
            if !(mean.is_finite() && sd.is_finite() && *sd >= 0.0) {
                return Err(format!("needs a finite mean and sd >= 0, got {mean}, {sd}"));
            }
            Ok(None)
        }
    }
}

/// A random parameter's draw.
fn draw(rng: &mut ChaCha8Rng, v: &Values) -> f64 {
    match *v {
        Values::Uniform { lo, hi } => lo + unit(rng) * (hi - lo),
        Values::LogUniform { lo, hi } => (lo.ln() + unit(rng) * (hi.ln() - lo.ln())).exp(),
        Values::Normal { mean, sd } => {
            // Box–Muller on (0, 1] × [0, 1).
            let u1 = 1.0 - unit(rng);
            let u2 = unit(rng);
            mean + sd * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        }
        _ => unreachable!("grid values are not drawn"),
    }
}

/// Expands the points of a sweep file: the full factorial of the grid parameters (the first
/// varying slowest), each cell repeated `draws` times with the random parameters drawn from
/// the point's own seed. Errors name the parameter.
pub fn expand(file: &SweepFile, sweep_path: &Path) -> Result<Vec<Point>> {
    let bad = |field: String, message: String| Error::Invalid {
        path: sweep_path.to_path_buf(),
        field,
        message,
    };
    if file.draws == 0 {
        return Err(bad("draws".into(), "must be at least 1".into()));
    }
    let mut axes: Vec<Option<Vec<ParamValue>>> = Vec::new();
    for (i, p) in file.parameters.iter().enumerate() {
        let field = format!("parameters[{i}] `{}`", p.path);
        if p.path.trim().is_empty() || p.path.contains('=') {
            return Err(bad(
                field,
                "the path must be a dotted scene path, e.g. `subject.generators.strength.knee`"
                    .into(),
            ));
        }
        if file.parameters[..i].iter().any(|q| q.path == p.path) {
            return Err(bad(field, "this path is varied twice".into()));
        }
        axes.push(grid_values(&p.values).map_err(|m| bad(field, m))?);
    }
    let any_random = axes.iter().any(Option::is_none);
    if file.draws > 1 && !any_random {
        return Err(bad(
            "draws".into(),
            format!(
                "{} draws, but no parameter is random (Uniform, LogUniform, Normal)",
                file.draws
            ),
        ));
    }
    let cells = axes
        .iter()
        .flatten()
        .try_fold(1usize, |n, a| n.checked_mul(a.len()))
        .and_then(|n| n.checked_mul(file.draws))
        .filter(|&n| n <= MAX_POINTS)
        .ok_or_else(|| {
            bad(
                "parameters".into(),
                format!("more than {MAX_POINTS} points"),
            )
        })?;
    let mut points = Vec::with_capacity(cells);
    for index in 0..cells {
        let mut rest = index / file.draws;
        // Digits of the cell number, the last grid axis fastest.
        let mut digits = vec![0usize; axes.len()];
        for (d, axis) in digits.iter_mut().zip(&axes).rev() {
            if let Some(a) = axis {
                *d = rest % a.len();
                rest /= a.len();
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(draw_seed(file.seed, index));
        let values = axes
            .iter()
            .zip(&digits)
            .zip(&file.parameters)
            .map(|((axis, &d), p)| match axis {
                Some(a) => a[d].clone(),
                None => ParamValue::Number(draw(&mut rng, &p.values)),
            })
            .collect();
        points.push(Point {
            index,
            seed: point_seed(file.seed, index),
            values,
        });
    }
    Ok(points)
}

/// The overrides of a point: the sweep's fixed overrides, then one `--set` per parameter.
pub fn overrides(file: &SweepFile, point: &Point) -> Vec<Override> {
    let mut o: Vec<Override> = file.overrides.iter().cloned().map(Override::Set).collect();
    o.extend(
        file.parameters
            .iter()
            .zip(&point.values)
            .map(|(p, v)| Override::Set(format!("{}={}", p.path, v.ron()))),
    );
    o
}

/// The score terms of a match goal: the names given, or the scene's `match_score`.
pub fn score_terms(scene: &Scene, names: &[String]) -> std::result::Result<Vec<ScoreTerm>, String> {
    if names.is_empty() {
        return Ok(scene.match_score.clone());
    }
    names
        .iter()
        .map(|n| {
            ScoreTerm::parse(n).ok_or_else(|| {
                format!(
                    "score term `{n}` is none of {}",
                    ScoreTerm::ALL.map(ScoreTerm::name).join(", ")
                )
            })
        })
        .collect()
}

/// Checks a `OneRepMax` action's loads, end time and lowest plateau; `bad` names the field.
fn check_one_rep_max(action: &Action, bad: &dyn Fn(&str, String) -> Error) -> Result<()> {
    let Action::OneRepMax {
        submaximal,
        start_kg,
        step_kg,
        resolution_kg,
        max_kg,
        end_s,
        ..
    } = action
    else {
        return Ok(());
    };
    for (name, kg) in [("start_kg", start_kg), ("max_kg", max_kg)] {
        crate::predict::check_load(*kg).map_err(|e| bad(name, e.to_string()))?;
    }
    for (name, kg) in [("step_kg", step_kg), ("resolution_kg", resolution_kg)] {
        if !(kg.is_finite() && *kg > 0.0) {
            return Err(bad(
                name,
                format!("must be a positive number of kg, got {kg}"),
            ));
        }
    }
    if !(end_s.is_finite() && *end_s > 0.0) {
        return Err(bad(
            "end_s",
            format!("must be a positive number of s, got {end_s}"),
        ));
    }
    match submaximal {
        Some(p) if !(*p > 0.0 && *p <= 1.0) => Err(bad(
            "submaximal",
            format!("the lowest plateau must lie in (0, 1], got {p}"),
        )),
        _ => Ok(()),
    }
}

/// Checks the action's settings (budgets, methods, loads, score terms) against the base
/// scene. Errors name the field of the sweep file.
fn check_action(path: &Path, action: &Action, base: &Scene) -> Result<()> {
    let bad = |field: &str, message: String| Error::Invalid {
        path: path.to_path_buf(),
        field: format!("action.{field}"),
        message,
    };
    let check_method = |m: &super::file::MethodSpec, goal_default: f64| {
        crate::search::check_method(&super::exec::method(m, goal_default))
            .map_err(|e| bad("method", e.to_string()))
    };
    let check_budget = |budget: usize| match budget {
        0 => Err(bad("budget", "must be at least 1".into())),
        _ => Ok(()),
    };
    match action {
        Action::Run { .. } => {}
        Action::Match {
            method,
            budget,
            score,
        } => {
            check_budget(*budget)?;
            check_method(method, crate::search::defaults::MATCH_COOLING)?;
            let terms = score_terms(base, score).map_err(|m| bad("score", m))?;
            crate::search::check_targets(base, &terms).map_err(|e| bad("score", e.to_string()))?;
        }
        Action::Optimize { method, budget, .. } => {
            check_budget(*budget)?;
            check_method(method, crate::search::defaults::OPTIMIZE_COOLING)?;
        }
        Action::Loads {
            loads,
            method,
            budget,
        } => {
            check_budget(*budget)?;
            if loads.is_empty() {
                return Err(bad("loads", "give at least one load".into()));
            }
            for (i, &l) in loads.iter().enumerate() {
                crate::predict::check_load(l).map_err(|e| bad("loads", e.to_string()))?;
                if loads[..i].contains(&l) {
                    return Err(bad("loads", format!("load {l} kg is given twice")));
                }
            }
            check_method(method, crate::search::defaults::OPTIMIZE_COOLING)?;
        }
        Action::OneRepMax { method, budget, .. } => {
            check_budget(*budget)?;
            check_method(method, crate::search::defaults::OPTIMIZE_COOLING)?;
            check_one_rep_max(action, &bad)?;
        }
        Action::Profile {
            goal,
            score,
            tolerance,
            step_ms,
            budget,
            span_ms,
            interval_budget,
        } => {
            let walks =
                2 * crate::search::variables(base, &crate::search::Goal::Optimize, false).len();
            if *interval_budget < walks {
                return Err(bad(
                    "interval_budget",
                    format!("must be at least the number of walks, {walks} (two per variable), got {interval_budget}"),
                ));
            }
            if !(tolerance.is_finite() && *tolerance > 0.0) {
                return Err(bad("tolerance", format!("must be > 0, got {tolerance}")));
            }
            if *step_ms == 0 {
                return Err(bad("step_ms", "must be at least 1".into()));
            }
            check_budget(*budget)?;
            if let Some(s) = span_ms {
                if !(s.is_finite() && *s > 0.0) {
                    return Err(bad("span_ms", format!("must be > 0, got {s}")));
                }
            }
            if *goal == super::file::ProfileGoal::Match {
                let terms = score_terms(base, score).map_err(|m| bad("score", m))?;
                crate::search::check_targets(base, &terms)
                    .map_err(|e| bad("score", e.to_string()))?;
            } else if !score.is_empty() {
                return Err(bad(
                    "score",
                    "score terms apply to a Match goal only".into(),
                ));
            }
        }
    }
    Ok(())
}

impl Plan {
    /// Reads a sweep file, expands its points and validates every point's scene: a value that
    /// makes a scene impossible is an error naming the parameter, the value and the point.
    pub fn load(sweep_path: &Path) -> Result<Plan> {
        let file = super::file::read(sweep_path)?;
        Plan::new(file, sweep_path)
    }

    /// The plan of a parsed sweep file found at `sweep_path` (which anchors the scene path).
    pub fn new(file: SweepFile, sweep_path: &Path) -> Result<Plan> {
        let dir = sweep_path.parent().unwrap_or(Path::new("."));
        let scene_path = dir.join(&file.scene);
        let scene_text = std::fs::read_to_string(&scene_path).map_err(|e| Error::Invalid {
            path: sweep_path.to_path_buf(),
            field: "scene".into(),
            message: format!("cannot read the scene `{}`: {e}", scene_path.display()),
        })?;
        let fixed: Vec<Override> = file.overrides.iter().cloned().map(Override::Set).collect();
        let base = scene::parse_scene(&scene_path, &scene_text, &fixed)?;
        check_action(sweep_path, &file.action, &base)?;
        let keys = result_keys(&file.action);
        for (i, r) in file.record.iter().enumerate() {
            let first = r.split('.').next().unwrap_or("");
            if !keys.contains(&first) {
                return Err(Error::Invalid {
                    path: sweep_path.to_path_buf(),
                    field: format!("record[{i}]"),
                    message: format!(
                        "`{r}`: a {} result has no `{first}`; it has {}",
                        file.action.name(),
                        keys.join(", ")
                    ),
                });
            }
        }
        let record = if file.record.is_empty() {
            default_record(&file.action)
        } else {
            file.record.clone()
        };
        let points = expand(&file, sweep_path)?;
        for point in &points {
            validate_point(&file, sweep_path, &scene_path, &scene_text, point)?;
        }
        // The measured curve's path depends on where the sweep was read from (relative or
        // absolute, this machine or a cluster node): its file name stands for it.
        let mut anchored = base.clone();
        anchored.measured_grf = anchored.measured_grf.map(|p| {
            Path::new(&p)
                .file_name()
                .map_or(p.clone(), |n| n.to_string_lossy().into_owned())
        });
        let fingerprint = fnv(&format!(
            "{}|{}|{}",
            serde_json::to_string(&file).unwrap_or_default(),
            serde_json::to_string(&anchored).unwrap_or_default(),
            serde_json::to_string(&points).unwrap_or_default()
        ));
        Ok(Plan {
            file,
            sweep_path: sweep_path.to_path_buf(),
            scene_path,
            scene_text,
            base,
            points,
            record,
            fingerprint,
        })
    }

    /// The scene of a point: the base scene with the point's overrides, validated.
    pub fn scene(&self, point: &Point) -> Result<Scene> {
        scene::parse_scene(
            &self.scene_path,
            &self.scene_text,
            &overrides(&self.file, point),
        )
    }

    /// The varied paths, in order (the tables' parameter columns).
    pub fn parameter_names(&self) -> Vec<String> {
        self.file
            .parameters
            .iter()
            .map(|p| p.path.clone())
            .collect()
    }
}

/// Checks one point's scene; an error names the parameter (or fixed override) whose value
/// made the scene impossible, the value and the point.
fn validate_point(
    file: &SweepFile,
    sweep_path: &Path,
    scene_path: &Path,
    scene_text: &str,
    point: &Point,
) -> Result<()> {
    let o = overrides(file, point);
    match scene::parse_scene(scene_path, scene_text, &o) {
        Ok(sc) => crate::model::Model::try_build(&sc)
            .map(|_| ())
            .map_err(|e| Error::Invalid {
                path: sweep_path.to_path_buf(),
                field: format!("point {}", point.index),
                message: e.to_string(),
            }),
        Err(Error::Override { what, message }) => {
            let fixed = file.overrides.len();
            let which = o.iter().position(|x| x.to_string() == what);
            let field = match which {
                Some(i) if i < fixed => format!("overrides[{i}]"),
                Some(i) => {
                    let p = &file.parameters[i - fixed];
                    format!(
                        "parameter `{}` = {} (point {})",
                        p.path,
                        point.values[i - fixed].ron(),
                        point.index
                    )
                }
                None => format!("point {}", point.index),
            };
            Err(Error::Invalid {
                path: sweep_path.to_path_buf(),
                field,
                message: format!("{what}: {message}"),
            })
        }
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::file::{Parameter, Until};

    fn file(parameters: Vec<Parameter>, draws: usize) -> SweepFile {
        SweepFile {
            name: "t".into(),
            scene: "unused.ron".into(),
            overrides: Vec::new(),
            seed: 9,
            parameters,
            draws,
            action: Action::Run {
                until: Until::ToeOff,
            },
            record: Vec::new(),
        }
    }

    fn p(path: &str, values: Values) -> Parameter {
        Parameter {
            path: path.into(),
            values,
        }
    }

    #[test]
    fn points_are_a_factorial_with_the_first_parameter_slowest_and_draws_innermost() {
        let f = file(
            vec![
                p("a", Values::List(vec![1.0, 2.0])),
                p(
                    "b",
                    Values::Range {
                        from: 0.0,
                        to: 1.0,
                        count: 3,
                    },
                ),
                p("c", Values::Uniform { lo: 5.0, hi: 6.0 }),
            ],
            2,
        );
        let pts = expand(&f, Path::new("t.ron")).unwrap();
        assert_eq!(pts.len(), 2 * 3 * 2);
        let num = |v: &ParamValue| match v {
            ParamValue::Number(x) => *x,
            ParamValue::Text(_) => f64::NAN,
        };
        let grid: Vec<(f64, f64)> = pts
            .iter()
            .map(|q| (num(&q.values[0]), num(&q.values[1])))
            .collect();
        assert_eq!(grid[0], (1.0, 0.0));
        assert_eq!(grid[1], (1.0, 0.0)); // the second draw of the same cell
        assert_eq!(grid[2], (1.0, 0.5));
        assert_eq!(grid[6], (2.0, 0.0));
        assert_eq!(grid[11], (2.0, 1.0));
        // Each point's draw and seed come from the sweep seed and its index alone.
        for q in &pts {
            assert_eq!(q.seed, point_seed(9, q.index));
            let c = num(&q.values[2]);
            assert!((5.0..6.0).contains(&c), "{c}");
        }
        assert_ne!(num(&pts[0].values[2]), num(&pts[1].values[2]));
        let again = expand(&f, Path::new("t.ron")).unwrap();
        assert_eq!(pts, again);
        let mut reseeded = f.clone();
        reseeded.seed = 10;
        let other = expand(&reseeded, Path::new("t.ron")).unwrap();
        assert_ne!(num(&pts[0].values[2]), num(&other[0].values[2]));
    }

    #[test]
    fn numbers_become_set_values_that_parse_back_exactly() {
        for v in [0.1 + 0.2, 3.0, -1.0, 1e-7, 2.864, 123456.789] {
            let text = number_text(v);
            let back: f64 = ron::from_str(&text).unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v} as `{text}`");
        }
        assert_eq!(number_text(3.0), "3");
    }

    #[test]
    fn shards_cover_every_point_once_and_slurm_variables_give_the_shard() {
        let n = 5;
        for i in 0..23 {
            let owners = (0..n)
                .filter(|&k| Shard::new(k, n).unwrap().contains(i))
                .count();
            assert_eq!(owners, 1, "point {i}");
        }
        let env = |id: &'static str, count: &'static str, min: Option<&'static str>| {
            move |k: &str| match k {
                "SLURM_ARRAY_TASK_ID" => Some(id.to_string()),
                "SLURM_ARRAY_TASK_COUNT" => Some(count.to_string()),
                "SLURM_ARRAY_TASK_MIN" => min.map(str::to_string),
                _ => None,
            }
        };
        assert_eq!(
            Shard::from_slurm(env("3", "4", Some("0"))),
            Ok(Shard { k: 3, n: 4 })
        );
        assert_eq!(
            Shard::from_slurm(env("4", "4", Some("1"))),
            Ok(Shard { k: 3, n: 4 })
        );
        assert!(Shard::from_slurm(env("4", "4", None)).is_err());
        assert!(Shard::from_slurm(|_| None)
            .unwrap_err()
            .contains("SLURM_ARRAY_TASK_ID is not set"));
        assert_eq!(Shard::parse("1/3"), Ok(Shard { k: 1, n: 3 }));
        assert!(Shard::parse("3/3").is_err() && Shard::parse("0/0").is_err());
    }
}
