//! Fitting torque generators to dynamometer points (docs/model.md §14): Model B by simulated
//! annealing and by CMA-ES on the weighted cost, Model A by bounded least squares, with the
//! figures that say how well each surface fits.
//!
//! [`fit`] takes the points of one joint of one leg and returns every method's parameters;
//! [`report`] formats them (RON block, JSON, text) and [`ron_edit`] writes them into a copy of
//! a subject file.

pub mod anneal;
pub mod cma;
pub mod cost;
pub mod data;
pub mod lsq;
pub mod params;
pub mod report;
pub mod ron_edit;

use std::path::Path;

use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::scene::Joint;

pub use cost::FitStats;
pub use data::{CrankCorrection, Point, VelocityWeights};
pub use params::{FitModel, FitSettings, Param};

/// Everything a fit needs besides the points.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// The joint (chooses the default bounds).
    pub joint: Joint,
    /// Model A or B.
    pub model: FitModel,
    /// Seed of every random draw (starts, annealing moves, CMA-ES samples).
    pub seed: u64,
    /// Most cost evaluations per method.
    pub budget: usize,
    /// How points are weighted by velocity.
    pub velocity_weights: VelocityWeights,
    /// |velocity| at or below which a point counts as isometric, rad/s.
    pub isometric_tol_rad_s: f64,
    /// The measured isometric optimum (angle rad, torque N m); `None`: from the data.
    pub measured_optimum: Option<(f64, f64)>,
    /// Parameters held at a value, by name.
    pub fixed: Vec<(String, f64)>,
    /// Bounds replacing the defaults, by name: (name, lo, hi).
    pub bounds: Vec<(String, f64, f64)>,
    /// Tmax ratio and eccentric slope ratio.
    pub settings: FitSettings,
}

impl FitOptions {
    /// Defaults for a joint and model: seed 1, 60 000 evaluations per method, weights per
    /// velocity in 0.1 rad/s groups, isometric below 0.05 rad/s.
    pub fn new(joint: Joint, model: FitModel) -> Self {
        FitOptions {
            joint,
            model,
            seed: 1,
            budget: 60_000,
            velocity_weights: VelocityWeights::PerVelocity { bin_rad_s: 0.1 },
            isometric_tol_rad_s: 0.05,
            measured_optimum: None,
            fixed: Vec::new(),
            bounds: Vec::new(),
            settings: FitSettings::default(),
        }
    }
}

/// One method's result.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodResult {
    /// `simulated-annealing`, `cmaes`, `levenberg-marquardt`, or `evaluate` when every
    /// parameter is fixed.
    pub method: &'static str,
    /// The full parameter vector (order [`params::MODEL_A_NAMES`] / [`params::MODEL_B_NAMES`]).
    pub x: Vec<f64>,
    /// How well it fits.
    pub stats: FitStats,
    /// Cost (or residual) evaluations used.
    pub evaluations: usize,
}

/// The result of [`fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct FitReport {
    /// The options it ran with.
    pub options: FitOptions,
    /// The parameters and their bounds (after fixes and bound changes).
    pub params: Vec<Param>,
    /// The points fitted (Model A: the concentric and isometric ones).
    pub points: Vec<Point>,
    /// The measured isometric optimum (angle rad, torque N m) and whether it came from the
    /// data (`true`) or the options.
    pub measured_optimum: (f64, f64, bool),
    /// Every method's result, in the order run.
    pub methods: Vec<MethodResult>,
    /// Index into `methods` of the lowest cost.
    pub best: usize,
}

impl FitReport {
    /// The best method's result.
    pub fn best(&self) -> &MethodResult {
        &self.methods[self.best]
    }

    /// Number of fitted (not fixed) parameters.
    pub fn fitted(&self) -> usize {
        self.params.iter().filter(|p| p.fixed.is_none()).count()
    }
}

/// An [`Error::Invalid`] about the fit's data at `path`.
fn invalid(path: &Path, field: &str, message: String) -> Error {
    Error::Invalid {
        path: path.to_path_buf(),
        field: field.into(),
        message,
    }
}

/// The points a model fits: Model A only the concentric and isometric ones (velocity at or
/// above `-isometric_tol_rad_s`), Model B all.
fn used_points(points: &[Point], options: &FitOptions) -> Vec<Point> {
    let tol = options.isometric_tol_rad_s;
    match options.model {
        FitModel::A => points
            .iter()
            .filter(|p| p.velocity_rad_s >= -tol)
            .copied()
            .collect(),
        FitModel::B => points.to_vec(),
    }
}

/// The measured isometric optimum (angle, rad; torque, N m) and whether it came from the
/// data (rather than the options).
fn measured_optimum(
    path: &Path,
    points: &[Point],
    options: &FitOptions,
) -> Result<(f64, f64, bool)> {
    let tol = options.isometric_tol_rad_s;
    let (theta_meas, t0_meas, from_data) = match options.measured_optimum {
        Some((a, t)) => (a, t, false),
        None => {
            let (a, t) = data::measured_optimum(points, tol).ok_or_else(|| {
                invalid(
                    path,
                    "points",
                    format!(
                        "no isometric point (|velocity_rad_s| <= {tol}) to take the measured \
                         optimum from; give it as options"
                    ),
                )
            })?;
            (a, t, true)
        }
    };
    if !(t0_meas.is_finite() && t0_meas > 0.0 && theta_meas.is_finite()) {
        return Err(invalid(
            path,
            "points",
            format!(
                "the measured isometric optimum must be finite with a positive torque, got \
                 {t0_meas} N m at {theta_meas} rad"
            ),
        ));
    }
    Ok((theta_meas, t0_meas, from_data))
}

/// The model's parameters with their default bounds around the measured optimum, then the
/// options' bounds and fixed values.
fn parameters(
    path: &Path,
    options: &FitOptions,
    theta_meas: f64,
    t0_meas: f64,
) -> Result<Vec<Param>> {
    let mut params = params::default_bounds(options.model, options.joint, theta_meas, t0_meas);
    let find = |params: &mut Vec<Param>, name: &str| -> Result<usize> {
        params.iter().position(|p| p.name == name).ok_or_else(|| {
            invalid(
                path,
                "parameters",
                format!(
                    "no parameter `{name}` in Model {:?}; they are {}",
                    options.model,
                    params.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
                ),
            )
        })
    };
    for (name, lo, hi) in &options.bounds {
        let i = find(&mut params, name)?;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(invalid(
                path,
                "parameters",
                format!("bounds of `{name}` must be finite with lo < hi, got {lo}..{hi}"),
            ));
        }
        params[i].lo = *lo;
        params[i].hi = *hi;
    }
    for (name, v) in &options.fixed {
        let i = find(&mut params, name)?;
        if !v.is_finite() {
            return Err(invalid(
                path,
                "parameters",
                format!("`{name}` = {v} is not finite"),
            ));
        }
        params[i].fixed = Some(*v);
    }
    Ok(params)
}

/// Fits a surface to one joint's points; `path` names the data in errors.
pub fn fit(path: &Path, points: &[Point], options: &FitOptions) -> Result<FitReport> {
    let used = used_points(points, options);
    let (theta_meas, t0_meas, from_data) = measured_optimum(path, points, options)?;
    let params = parameters(path, options, theta_meas, t0_meas)?;
    let free: Vec<usize> = (0..params.len())
        .filter(|&i| params[i].fixed.is_none())
        .collect();
    let f = free.len();
    if used.len() <= f {
        let which = match options.model {
            FitModel::A => "concentric and isometric points",
            FitModel::B => "points",
        };
        return Err(invalid(
            path,
            "points",
            format!(
                "{} {which}, but Model {:?} needs more points than its {f} fitted parameters",
                used.len(),
                options.model
            ),
        ));
    }
    let methods = run_methods(&used, &params, &free, options);
    let best = (0..methods.len())
        .min_by(|&a, &b| methods[a].stats.cost.total_cmp(&methods[b].stats.cost))
        .unwrap_or(0);
    Ok(FitReport {
        options: options.clone(),
        params,
        points: used,
        measured_optimum: (theta_meas, t0_meas, from_data),
        methods,
        best,
    })
}

/// Runs the model's fitting methods over the free parameters (`free`, indices into `params`,
/// searched in the unit cube of their bounds): Model B simulated annealing then CMA-ES, Model
/// A Levenberg-Marquardt, or only an evaluation when every parameter is fixed.
fn run_methods(
    used: &[Point],
    params: &[Param],
    free: &[usize],
    options: &FitOptions,
) -> Vec<MethodResult> {
    let f = free.len();
    let weights = data::velocity_weights(used, options.velocity_weights);
    let settings = options.settings;
    let full = |u: &[f64]| -> Vec<f64> {
        let mut x: Vec<f64> = params
            .iter()
            .map(|p| p.fixed.unwrap_or(0.5 * (p.lo + p.hi)))
            .collect();
        for (k, &i) in free.iter().enumerate() {
            x[i] = params[i].lo + u[k] * (params[i].hi - params[i].lo);
        }
        x
    };
    let surface = |x: &[f64], p: &Point| {
        params::torque(options.model, x, &settings, p.angle_rad, p.velocity_rad_s)
    };
    let cost = |u: &[f64]| {
        let x = full(u);
        cost::weighted_cost(used, &weights, f, settings.cost_form, |p| surface(&x, p))
    };
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let mut methods = Vec::new();
    let mut finish = |method, u: Vec<f64>, c: f64, evaluations| {
        let x = full(&u);
        let stats = cost::stats(used, &weights, c, |p| surface(&x, p));
        methods.push(MethodResult {
            method,
            x,
            stats,
            evaluations,
        });
    };
    match options.model {
        // Every parameter fixed: only evaluate that surface (e.g. a published one).
        _ if f == 0 => finish("evaluate", Vec::new(), cost(&[]), 1),
        FitModel::B => {
            let sa = anneal::AnnealOptions {
                budget: options.budget,
                ..Default::default()
            };
            let (u, c, n) = anneal::anneal(&cost, f, &mut rng, &sa);
            finish("simulated-annealing", u, c, n);
            let cm = cma::CmaOptions {
                budget: options.budget,
                ..Default::default()
            };
            let (u, c, n) = cma::cmaes_min(&cost, f, &mut rng, options.seed, &cm);
            finish("cmaes", u, c, n);
        }
        FitModel::A => {
            let sw: Vec<f64> = weights.iter().map(|w| w.sqrt()).collect();
            let residuals = |u: &[f64], out: &mut [f64]| {
                let x = full(u);
                for ((o, p), w) in out.iter_mut().zip(used).zip(&sw) {
                    *o = w * (surface(&x, p) - p.torque_nm);
                }
            };
            let (u, rms, n) = lsq::least_squares(&residuals, f, used.len(), &mut rng, 8);
            finish("levenberg-marquardt", u, rms, n);
        }
    }
    methods
}

/// `name=value` pairs separated by commas or given one per item (`k2=0.17`), for the command
/// line's `--fix` and `--lengths`; `what` names the option in errors.
pub fn parse_assignments(items: &[String], what: &str) -> Result<Vec<(String, f64)>> {
    let mut out = Vec::new();
    for item in items.iter().flat_map(|s| s.split(',')) {
        let item = item.trim();
        if item.is_empty() {
            continue;
        }
        let bad = |message: String| Error::Override {
            what: format!("{what} {item}"),
            message,
        };
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| bad("expected NAME=VALUE".into()))?;
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{}` is not a number", value.trim())))?;
        if !v.is_finite() {
            return Err(bad(format!("`{}` is not finite", value.trim())));
        }
        out.push((name.trim().to_string(), v));
    }
    Ok(out)
}

/// A copy of a subject file's text (`path` names it in errors) with the best fitted
/// parameters in `generators.model_a.<joint>` or `generators.model_b.<joint>` and, if given,
/// the strength factor in `generators.strength.<joint>`; every comment is kept. The result is
/// parsed and validated before it is returned.
pub fn subject_with_fit(
    path: &Path,
    text: &str,
    report: &FitReport,
    strength: Option<f64>,
) -> Result<String> {
    let joint = report.options.joint.name();
    let section = match report.options.model {
        FitModel::A => "model_a",
        FitModel::B => "model_b",
    };
    let missing = |field: String| Error::Invalid {
        path: path.to_path_buf(),
        field,
        message: "not found in the subject file".into(),
    };
    let value = report::ron_value(report, report.best());
    let mut out = ron_edit::replace_value(text, &["generators", section, joint], &value)
        .ok_or_else(|| missing(format!("generators.{section}.{joint}")))?;
    if let Some(s) = strength {
        out = ron_edit::replace_value(&out, &["generators", "strength", joint], &report::number(s))
            .ok_or_else(|| missing(format!("generators.strength.{joint}")))?;
    }
    let subject: crate::scene::Subject = ron::from_str(&out).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        line: e.span.start.line,
        col: e.span.start.col,
        message: format!("after inserting the fit: {}", e.code),
    })?;
    crate::scene::validate_subject(&subject).map_err(|(field, message)| Error::Invalid {
        path: path.to_path_buf(),
        field: format!("{field} (after inserting the fit)"),
        message,
    })?;
    Ok(out)
}
