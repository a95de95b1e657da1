//! The sweep file: a RON description of a parameter study (base scene, parameters to vary,
//! the action per point, what to record), parsed strictly: an unknown field, a missing one or
//! a value of the wrong type is an error naming the file, the line and the column.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::predict::one_rep_max::defaults as one_rep_max;
use crate::search::defaults;

/// A sweep file as written (`sweeps/*.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Name of the study (outputs and the Slurm job name).
    pub name: String,
    /// The base scene, relative to the sweep file.
    pub scene: String,
    /// `--set PATH=VALUE` overrides applied to the base scene before the parameters (RON
    /// values, as on the command line).
    #[serde(default)]
    pub overrides: Vec<String>,
    /// Seed of the study: each point's seed derives from it and the point's index.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// The parameters varied. The grid parameters (`List`, `Texts`, `Range`, `LogRange`) are
    /// combined as a full factorial, the first varying slowest; the random ones (`Uniform`,
    /// `LogUniform`, `Normal`) are drawn per point from the point's seed.
    pub parameters: Vec<Parameter>,
    /// Random replicates per grid cell (each draws the random parameters anew); 1 without
    /// random parameters.
    #[serde(default = "default_draws")]
    pub draws: usize,
    /// What to do at each point.
    pub action: Action,
    /// What to record in the tables: dotted paths into the point's result (`jump_height_m`,
    /// `angles_toe_off_rad.knee`, `best_variables.knee_ramp_s`, `points.0.jump_height_m`).
    /// Empty: the action's default columns.
    #[serde(default)]
    pub record: Vec<String>,
}

fn default_seed() -> u64 {
    1
}

fn default_draws() -> usize {
    1
}

/// One varied scene value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// Dotted scene path, as for `--set` (e.g. `subject.generators.strength.knee`).
    pub path: String,
    /// Its values.
    pub values: Values,
}

/// The values of a parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Values {
    /// These numbers (grid).
    List(Vec<f64>),
    /// These RON value texts, exactly as after `--set PATH=` (grid), e.g. `["Start", "Release"]`.
    Texts(Vec<String>),
    /// `count` numbers evenly spaced from `from` to `to`, both included (grid).
    Range {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// Number of values (at least 2).
        count: usize,
    },
    /// `count` numbers geometrically spaced from `from` to `to`, both included (grid; both > 0).
    LogRange {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// Number of values (at least 2).
        count: usize,
    },
    /// A number drawn uniformly in [lo, hi) at each point (random).
    Uniform {
        /// Lowest value.
        lo: f64,
        /// Highest value.
        hi: f64,
    },
    /// A number whose logarithm is uniform in [ln lo, ln hi) (random; both > 0).
    LogUniform {
        /// Lowest value.
        lo: f64,
        /// Highest value.
        hi: f64,
    },
    /// A normally distributed number (random).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (>= 0).
        sd: f64,
    },
}

impl Values {
    /// Whether the values are drawn at random per point (not a grid axis).
    pub fn is_random(&self) -> bool {
        matches!(
            self,
            Values::Uniform { .. } | Values::LogUniform { .. } | Values::Normal { .. }
        )
    }
}

/// Where a `Run` rollout stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Until {
    /// At toe-off.
    ToeOff,
    /// Through the flight to landing (as `squatjump run`).
    #[default]
    Landing,
    /// At the scene's end time.
    End,
}

/// A search method and its settings (the defaults of `match`/`optimize`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MethodSpec {
    /// CMA-ES.
    Cmaes {
        /// Population size.
        #[serde(default = "default_population")]
        population: usize,
        /// Initial step size, as a fraction of each range.
        #[serde(default = "default_sigma")]
        sigma: f64,
    },
    /// Simulated annealing.
    Sa {
        /// Initial temperature.
        #[serde(default = "default_t0")]
        t0: f64,
        /// Cooling fraction per temperature (`None`: 0.1 for matching, 0.2 otherwise).
        #[serde(default)]
        cooling: Option<f64>,
        /// Moves of each variable per temperature (N_S × N_T).
        #[serde(default = "default_per_variable")]
        per_variable: usize,
        /// N_S: cycles between step-length adjustments (`None`: 10 when it divides
        /// `per_variable`, else `per_variable`, as the commands).
        #[serde(default)]
        cycles: Option<usize>,
        /// Stop below this temperature.
        #[serde(default = "default_t_min")]
        t_min: f64,
    },
    /// Every point of a grid.
    Grid {
        /// Step, ms.
        #[serde(default = "default_step_ms")]
        step_ms: u32,
        /// Only within this many ms of the scene's timings (`None`: the whole bounds).
        #[serde(default)]
        window_ms: Option<u32>,
    },
}

impl Default for MethodSpec {
    fn default() -> Self {
        MethodSpec::Cmaes {
            population: default_population(),
            sigma: default_sigma(),
        }
    }
}

fn default_population() -> usize {
    defaults::POPULATION
}
fn default_sigma() -> f64 {
    defaults::SIGMA
}
fn default_t0() -> f64 {
    defaults::T0
}
fn default_per_variable() -> usize {
    defaults::PER_VARIABLE
}
fn default_t_min() -> f64 {
    defaults::T_MIN
}
fn default_step_ms() -> u32 {
    defaults::GRID_STEP_MS
}
fn default_tolerance() -> f64 {
    defaults::INTERVAL_TOLERANCE
}
fn default_profile_step_ms() -> u32 {
    defaults::PROFILE_STEP_MS
}
fn default_profile_budget() -> usize {
    defaults::PROFILE_BUDGET
}
fn default_interval_budget() -> usize {
    defaults::INTERVAL_BUDGET
}
fn is_default_interval_budget(n: &usize) -> bool {
    *n == defaults::INTERVAL_BUDGET
}

fn default_start_kg() -> f64 {
    one_rep_max::START_KG
}
fn default_step_kg() -> f64 {
    one_rep_max::STEP_KG
}
fn default_resolution_kg() -> f64 {
    one_rep_max::RESOLUTION_KG
}
fn default_max_kg() -> f64 {
    one_rep_max::MAX_KG
}
fn default_end_s() -> f64 {
    one_rep_max::END_S
}

/// What a profile measures the score of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ProfileGoal {
    /// The matching score (docs/model.md §10).
    Match,
    /// Minus the jump height in cm (docs/model.md §11).
    Optimize,
}

/// The action at each point (each as the command of the same name).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Action {
    /// One rollout and its summary (`squatjump run`).
    Run {
        /// Where the rollout stops.
        #[serde(default)]
        until: Until,
    },
    /// Timings that match the measured toe-off (`squatjump match`, docs/model.md §10).
    Match {
        /// Method.
        #[serde(default)]
        method: MethodSpec,
        /// Evaluations.
        budget: usize,
        /// Score terms (`hip_angle`, ...; empty: the scene's `match_score`).
        #[serde(default)]
        score: Vec<String>,
    },
    /// Timings that maximise the jump height (`squatjump optimize`, docs/model.md §11).
    Optimize {
        /// Method.
        #[serde(default)]
        method: MethodSpec,
        /// Evaluations.
        budget: usize,
        /// Also search the three initial activation levels.
        #[serde(default)]
        initial_activation: bool,
    },
    /// Jump height against load and its regression (`squatjump loads`, docs/model.md §12).
    Loads {
        /// Extra loads, kg.
        loads: Vec<f64>,
        /// Method.
        #[serde(default)]
        method: MethodSpec,
        /// Evaluations per load.
        budget: usize,
    },
    /// The heaviest load lifted to standing and the static ceiling (`squatjump one-rep-max`,
    /// docs/model.md §13), its other settings at the command's defaults.
    OneRepMax {
        /// Method.
        #[serde(default)]
        method: MethodSpec,
        /// Evaluations per load.
        budget: usize,
        /// The posture mode: the start posture searched within the point scene's
        /// `half_squat` (`--posture`).
        #[serde(default)]
        posture: bool,
        /// Submaximal lifts from this lowest plateau (`--submaximal --plateau-min`; `None`:
        /// maximal lifts).
        #[serde(default)]
        submaximal: Option<f64>,
        /// First load tried, kg.
        #[serde(default = "default_start_kg")]
        start_kg: f64,
        /// Bracketing step, kg.
        #[serde(default = "default_step_kg")]
        step_kg: f64,
        /// Bisection resolution, kg.
        #[serde(default = "default_resolution_kg")]
        resolution_kg: f64,
        /// Heaviest load tried, kg.
        #[serde(default = "default_max_kg")]
        max_kg: f64,
        /// End time of each lift, s.
        #[serde(default = "default_end_s")]
        end_s: f64,
        /// Searches of a failed load after the first (`--retries`).
        #[serde(default)]
        retries: usize,
    },
    /// How well the point scene's own timings are determined (`squatjump profile`,
    /// docs/model.md §10.1), about the timings the scene holds.
    Profile {
        /// The score.
        goal: ProfileGoal,
        /// Score terms of a `Match` goal (empty: the scene's `match_score`).
        #[serde(default)]
        score: Vec<String>,
        /// Score tolerance above the best.
        #[serde(default = "default_tolerance")]
        tolerance: f64,
        /// Step of the walks, ms.
        #[serde(default = "default_profile_step_ms")]
        step_ms: u32,
        /// Evaluations of each re-optimisation.
        #[serde(default = "default_profile_budget")]
        budget: usize,
        /// Farthest distance walked, ms (`None`: the bounds).
        #[serde(default)]
        span_ms: Option<f64>,
        /// Most evaluations of all the walks together (`squatjump profile
        /// --interval-budget`). Left out of the file's fingerprint at its default, so the
        /// results directories of files without it stay valid.
        #[serde(
            default = "default_interval_budget",
            skip_serializing_if = "is_default_interval_budget"
        )]
        interval_budget: usize,
    },
}

impl Action {
    /// The command name of the action.
    pub fn name(&self) -> &'static str {
        match self {
            Action::Run { .. } => "run",
            Action::Match { .. } => "match",
            Action::Optimize { .. } => "optimize",
            Action::Loads { .. } => "loads",
            Action::OneRepMax { .. } => "one-rep-max",
            Action::Profile { .. } => "profile",
        }
    }
}

/// RON's message in the words of the file format.
fn plain(message: &str) -> String {
    message
        .replace("Unexpected missing field named", "missing field")
        .replace("Unexpected field named", "unknown field")
        .replace("Unexpected variant named", "unknown variant")
        .replace("in `SweepFile`", "in the sweep")
        .replace("`SweepFile`", "the sweep")
        .replace("Expected float", "expected a number")
}

/// Parses a sweep file's text; `path` names it in errors.
pub fn parse(path: &Path, text: &str) -> Result<SweepFile> {
    ron::from_str(text).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        line: e.span.start.line,
        col: e.span.start.col,
        message: plain(&e.code.to_string()),
    })
}

/// Reads and parses a sweep file.
pub fn read(path: &Path) -> Result<SweepFile> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(path, &text)
}
