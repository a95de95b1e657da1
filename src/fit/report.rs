//! What a torque fit prints: the RON block to paste into a subject file, the JSON object and
//! the human table (docs/model.md §14).

use std::fmt::Write as _;

use serde_json::{json, Map, Value};

use super::params::{self, FitModel};
use super::{FitReport, MethodResult};

/// The RON value of a method's parameters, e.g. `(k2: 0.2600, theta_opt: 1.6600, ...)`, as a
/// subject file's `generators.model_a.<joint>` / `model_b.<joint>` holds it.
pub fn ron_value(report: &FitReport, m: &MethodResult) -> String {
    let named = params::named(report.options.model, &m.x, &report.options.settings);
    let items: Vec<String> = named
        .iter()
        .map(|(n, v)| format!("{n}: {}", number(*v)))
        .collect();
    format!("({})", items.join(", "))
}

/// A number in RON with four decimals (always with a decimal point).
pub fn number(v: f64) -> String {
    format!("{v:.4}")
}

/// The block ready to paste into a subject file: a comment line saying where it came from,
/// then `joint: (...)`, and the strength factor as a comment when one is given.
pub fn ron_block(report: &FitReport, strength: Option<f64>) -> String {
    let m = report.best();
    let o = &report.options;
    let section = match o.model {
        FitModel::A => "model_a",
        FitModel::B => "model_b",
    };
    let mut s = format!(
        "// squatjump fit-torque: {} Model {:?} by {} (seed {}, docs/model.md §14);\n\
         // paste into generators.{section} of a subject file.\n",
        o.joint.name(),
        o.model,
        m.method,
        o.seed
    );
    let _ = writeln!(s, "{}: {},", o.joint.name(), ron_value(report, m));
    if let Some(st) = strength {
        let _ = writeln!(
            s,
            "// and in generators.strength: {}: {}",
            o.joint.name(),
            number(st)
        );
    }
    s
}

fn method_json(report: &FitReport, m: &MethodResult) -> Value {
    let o = &report.options;
    let parameters: Map<String, Value> = params::named(o.model, &m.x, &o.settings)
        .into_iter()
        .map(|(n, v)| (n.to_string(), json!(v)))
        .collect();
    let (theta, torque) = params::optimum(o.model, &m.x, &o.settings);
    json!({
        "parameters": parameters,
        "r2": m.stats.r2,
        "rms_nm": m.stats.rms_nm,
        "weighted_rms_nm": m.stats.weighted_rms_nm,
        "fraction_above": m.stats.fraction_above,
        "cost": m.stats.cost,
        "method": m.method,
        "seed": o.seed,
        "evaluations": m.evaluations,
        "fitted_optimum": {"theta_rad": theta, "torque_nm": torque},
    })
}

/// The `--json` object: the best method's `parameters` (name: SI value), `r2`, `rms_nm`,
/// `weighted_rms_nm`, `fraction_above`, `cost`, `method`, `seed`, `evaluations` and
/// `fitted_optimum` at the top, with `joint`, `model`, `points`, `fitted_parameters`,
/// `fixed`, `measured_optimum` and every method's object under `methods`.
pub fn to_json(report: &FitReport, strength: Option<f64>) -> Value {
    let mut top = method_json(report, report.best());
    let o = &report.options;
    let (theta, torque, from_data) = report.measured_optimum;
    let fixed: Map<String, Value> = report
        .params
        .iter()
        .filter_map(|p| p.fixed.map(|v| (p.name.to_string(), json!(v))))
        .collect();
    if let Value::Object(map) = &mut top {
        map.insert("joint".into(), json!(o.joint.name()));
        map.insert("model".into(), json!(format!("{:?}", o.model)));
        map.insert("points".into(), json!(report.points.len()));
        map.insert("fitted_parameters".into(), json!(report.fitted()));
        map.insert("fixed".into(), Value::Object(fixed));
        map.insert("strength".into(), json!(strength));
        map.insert(
            "measured_optimum".into(),
            json!({"theta_rad": theta, "torque_nm": torque,
                   "from": if from_data { "data" } else { "options" }}),
        );
        map.insert(
            "methods".into(),
            Value::Array(
                report
                    .methods
                    .iter()
                    .map(|m| method_json(report, m))
                    .collect(),
            ),
        );
    }
    top
}

/// The human summary: the data, every method's figures, the optimum beside the measured one,
/// and the RON block of the best.
pub fn human(report: &FitReport, strength: Option<f64>) -> String {
    let o = &report.options;
    let mut s = String::new();
    let fixed: Vec<String> = report
        .params
        .iter()
        .filter_map(|p| p.fixed.map(|v| format!("{} = {}", p.name, number(v))))
        .collect();
    let _ = writeln!(
        s,
        "{} Model {:?}: {} points, {} fitted parameters{}, seed {}",
        o.joint.name(),
        o.model,
        report.points.len(),
        report.fitted(),
        if fixed.is_empty() {
            String::new()
        } else {
            format!(" (fixed: {})", fixed.join(", "))
        },
        o.seed
    );
    let (theta, torque, from_data) = report.measured_optimum;
    let _ = writeln!(
        s,
        "measured isometric optimum: {torque:.1} N m at {theta:.3} rad ({:.1} deg; {})",
        theta.to_degrees(),
        if from_data {
            "from the isometric points"
        } else {
            "as given"
        }
    );
    let _ = writeln!(
        s,
        "{:<20} {:>9} {:>7} {:>8} {:>9} {:>7} {:>22} {:>7}",
        "method", "cost N m", "R^2", "RMS N m", "wRMS N m", "above", "fitted optimum", "evals"
    );
    for m in &report.methods {
        let (th, t) = params::optimum(o.model, &m.x, &o.settings);
        let _ = writeln!(
            s,
            "{:<20} {:>9.3} {:>7.4} {:>8.2} {:>9.2} {:>6.1}% {:>8.1} N m at {:.3} rad {:>7}",
            m.method,
            m.stats.cost,
            m.stats.r2,
            m.stats.rms_nm,
            m.stats.weighted_rms_nm,
            100.0 * m.stats.fraction_above,
            t,
            th,
            m.evaluations
        );
    }
    let names: Vec<&str> = params::named(o.model, &report.best().x, &o.settings)
        .iter()
        .map(|(n, _)| *n)
        .collect();
    let _ = writeln!(s, "{:<20} {}", "parameters", names.join("  "));
    for m in &report.methods {
        let vals: Vec<String> = params::named(o.model, &m.x, &o.settings)
            .iter()
            .map(|(n, v)| format!("{:>w$}", format!("{v:.3}"), w = n.len()))
            .collect();
        let _ = writeln!(s, "{:<20} {}", m.method, vals.join("  "));
    }
    let _ = writeln!(s, "best: {}\n", report.best().method);
    s.push_str(&ron_block(report, strength));
    s
}
