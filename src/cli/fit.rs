//! The `fit-torque` and `subject` commands: argument types and thin handlers over
//! [`squatjump::fit`] and [`squatjump::subject_builder`].

use std::path::PathBuf;

use clap::ValueEnum;

use squatjump::fit::{self, CrankCorrection, FitModel, FitOptions, VelocityWeights};
use squatjump::output;
use squatjump::scene::Joint;
use squatjump::subject_builder::{self, Anthropometrics, ComRule};

use super::out::{out, outln};

/// The joint of `--joint`.
#[derive(Clone, Copy, ValueEnum)]
pub enum JointArg {
    /// Hip extensors.
    Hip,
    /// Knee extensors.
    Knee,
    /// Ankle plantar flexors.
    Ankle,
}

/// The surface of `--model`.
#[derive(Clone, Copy, ValueEnum)]
pub enum FitModelArg {
    /// Model A (5 parameters).
    A,
    /// Model B (9 parameters, Tmax derived).
    B,
}

/// The rule of `--velocity-weights`.
#[derive(Clone, Copy, ValueEnum)]
pub enum WeightsArg {
    /// Each velocity counts the same in total (points grouped by --velocity-bin).
    PerVelocity,
    /// Every point weighs 1.
    Uniform,
}

/// The rule of `--com-rule`.
#[derive(Clone, Copy, ValueEnum)]
pub enum ComRuleArg {
    /// Chandler's thigh and shank COM fractions.
    Chandler,
    /// The shipped subject's COM fractions (the source's model values).
    Source,
}

/// `squatjump fit-torque`.
#[derive(clap::Args)]
pub struct FitArgs {
    /// The points: CSV with a header row and columns angle_rad, velocity_rad_s, torque_nm.
    data: PathBuf,
    /// The joint (chooses the default bounds and the subject-file block).
    #[arg(long, value_enum)]
    joint: JointArg,
    /// The surface: a (5 parameters, concentric and isometric points) or b (9, all points).
    #[arg(long, value_enum)]
    model: FitModelArg,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Most cost evaluations per method.
    #[arg(long, default_value_t = 60_000)]
    budget: usize,
    /// The angle column is a crank angle: map it (and the velocity, by the chain rule) with
    /// the published hip or knee polynomial of docs/model.md §14 (in degrees).
    #[arg(long, value_enum, conflicts_with = "crank_quadratic")]
    crank_correction: Option<CrankArg>,
    /// Any crank correction joint_deg = A crank_deg^2 + B crank_deg + C, as `A,B,C`.
    #[arg(long, value_name = "A,B,C", allow_hyphen_values = true)]
    crank_quadratic: Option<String>,
    /// Measured isometric optimum angle, rad (default: the angle of the largest isometric
    /// torque in the data). Centre of the theta_opt bounds.
    #[arg(long, value_name = "RAD", allow_hyphen_values = true)]
    theta_opt_measured: Option<f64>,
    /// Measured isometric peak, N m (default: the largest isometric torque). Centre of the T0
    /// bounds (+-20 %).
    #[arg(long, value_name = "NM")]
    t0_measured: Option<f64>,
    /// |velocity| at or below which a point is isometric, rad/s.
    #[arg(long, default_value_t = 0.05)]
    isometric_tol: f64,
    /// Velocity weights of the cost.
    #[arg(long, value_enum, default_value = "per-velocity")]
    velocity_weights: WeightsArg,
    /// Width of a velocity group for per-velocity weights, rad/s.
    #[arg(long, default_value_t = 0.1)]
    velocity_bin: f64,
    /// Hold parameters at values instead of fitting them, e.g. `k2=0.17,theta_opt=1.75`.
    #[arg(long, value_name = "NAME=VALUE", allow_hyphen_values = true)]
    fix: Vec<String>,
    /// Replace a parameter's bounds, `NAME=LO:HI` (repeatable).
    #[arg(long, value_name = "NAME=LO:HI", allow_hyphen_values = true)]
    bound: Vec<String>,
    /// Model B: Tmax as a multiple of T0 (the published fits have 1.4).
    #[arg(long, default_value_t = 1.4)]
    tmax_ratio: f64,
    /// Strength factor S of the joint (docs/model.md §6.5), written into the subject with
    /// --write-subject (default: leave the subject's).
    #[arg(long)]
    strength: Option<f64>,
    /// The subject file that --write-subject copies.
    #[arg(
        long,
        value_name = "FILE",
        default_value = "scenes/subject_athlete.ron"
    )]
    subject: PathBuf,
    /// Write a copy of --subject with the fitted block (and --strength) in place.
    #[arg(long, value_name = "FILE")]
    write_subject: Option<PathBuf>,
    /// Print one JSON object instead of the human summary.
    #[arg(long)]
    json: bool,
}

/// The polynomial of `--crank-correction`.
#[derive(Clone, Copy, ValueEnum)]
pub enum CrankArg {
    /// y = -0.0031 x^2 + 1.5604 x - 9.3697 (deg).
    Hip,
    /// y = -0.0071 x^2 + 2.7996 x - 89.267 (deg).
    Knee,
}

/// `squatjump subject`.
#[derive(clap::Args)]
pub struct SubjectArgs {
    /// Body mass, kg (body weight = mass x 9.807 m/s^2).
    #[arg(
        long,
        required_unless_present = "body_weight",
        conflicts_with = "body_weight"
    )]
    body_mass: Option<f64>,
    /// Body weight, N (instead of --body-mass).
    #[arg(long)]
    body_weight: Option<f64>,
    /// Segment lengths, m: `upper_body=..,thigh=..,shank=..,foot=..` (hip to vertex, knee to
    /// hip, ankle to knee, heel to shoe tip).
    #[arg(long)]
    lengths: String,
    /// Mass of the pair of shoes, kg (the shipped athlete's: 0.70).
    #[arg(long, default_value_t = 0.0)]
    shoe_mass: f64,
    /// Subject file whose torque generators (and toe springs, foot outline shape) are used.
    #[arg(
        long,
        value_name = "SUBJECT.ron",
        default_value = "scenes/subject_athlete.ron"
    )]
    generators_from: PathBuf,
    /// Where the segments' centres of mass go.
    #[arg(long, value_enum, default_value = "chandler")]
    com_rule: ComRuleArg,
    /// Scale the cadaver inertias by mass and length squared relative to the athlete.
    #[arg(long)]
    scale_inertias: bool,
    /// The subject's name in the file.
    #[arg(long, default_value = "new subject")]
    name: String,
    /// The subject file to write.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Print the subject as JSON instead of the summary.
    #[arg(long)]
    json: bool,
}

fn joint(j: JointArg) -> Joint {
    match j {
        JointArg::Hip => Joint::Hip,
        JointArg::Knee => Joint::Knee,
        JointArg::Ankle => Joint::Ankle,
    }
}

/// Runs `fit-torque`.
pub fn fit_torque(a: &FitArgs) -> anyhow::Result<()> {
    let model = match a.model {
        FitModelArg::A => FitModel::A,
        FitModelArg::B => FitModel::B,
    };
    // Display only: the I/O error's source is already in its message.
    let mut points = fit::data::read_points(&a.data)?;
    let correction = match (a.crank_correction, &a.crank_quadratic) {
        (Some(CrankArg::Hip), _) => Some(CrankCorrection::HIP),
        (Some(CrankArg::Knee), _) => Some(CrankCorrection::KNEE),
        (None, Some(q)) => {
            let c: Vec<f64> = q
                .split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| {
                    anyhow::anyhow!("--crank-quadratic {q}: expected three numbers A,B,C")
                })?;
            anyhow::ensure!(
                c.len() == 3 && c.iter().all(|v| v.is_finite()),
                "--crank-quadratic {q}: expected three finite numbers A,B,C"
            );
            Some(CrankCorrection {
                a: c[0],
                b: c[1],
                c: c[2],
            })
        }
        (None, None) => None,
    };
    if let Some(c) = correction {
        points = points.iter().map(|p| c.apply(p)).collect();
    }
    anyhow::ensure!(a.budget >= 100, "--budget must be at least 100");
    anyhow::ensure!(
        a.tmax_ratio.is_finite() && a.tmax_ratio >= 1.0,
        "--tmax-ratio must be a finite number >= 1"
    );
    anyhow::ensure!(
        a.velocity_bin.is_finite() && a.velocity_bin > 0.0,
        "--velocity-bin must be > 0"
    );
    if let Some(s) = a.strength {
        anyhow::ensure!(
            s.is_finite() && s > 0.0,
            "--strength must be a finite number > 0"
        );
    }
    let mut options = FitOptions::new(joint(a.joint), model);
    options.seed = a.seed;
    options.budget = a.budget;
    options.isometric_tol_rad_s = a.isometric_tol;
    options.velocity_weights = match a.velocity_weights {
        WeightsArg::PerVelocity => VelocityWeights::PerVelocity {
            bin_rad_s: a.velocity_bin,
        },
        WeightsArg::Uniform => VelocityWeights::Uniform,
    };
    options.settings.tmax_ratio = a.tmax_ratio;
    options.fixed = fit::parse_assignments(&a.fix, "--fix")?;
    for b in &a.bound {
        let parsed = b.split_once('=').and_then(|(n, r)| {
            let (lo, hi) = r.split_once(':')?;
            Some((
                n.trim().to_string(),
                lo.trim().parse().ok()?,
                hi.trim().parse().ok()?,
            ))
        });
        options
            .bounds
            .push(parsed.ok_or_else(|| anyhow::anyhow!("--bound {b}: expected NAME=LO:HI"))?);
    }
    let measured = fit::data::measured_optimum(&points, a.isometric_tol);
    options.measured_optimum = match (a.theta_opt_measured, a.t0_measured) {
        (None, None) => None,
        (theta, t0) => {
            let from_data = measured.ok_or_else(|| {
                anyhow::anyhow!(
                    "{}: no isometric points: give both --theta-opt-measured and --t0-measured",
                    a.data.display()
                )
            });
            let theta = match theta {
                Some(t) => t,
                None => from_data.as_ref().map_err(|e| anyhow::anyhow!("{e}"))?.0,
            };
            let t0 = match t0 {
                Some(t) => t,
                None => from_data.as_ref().map_err(|e| anyhow::anyhow!("{e}"))?.1,
            };
            Some((theta, t0))
        }
    };
    let report = fit::fit(&a.data, &points, &options)?;
    if let Some(out) = &a.write_subject {
        let text = std::fs::read_to_string(&a.subject)
            .map_err(|e| anyhow::anyhow!("{}: {e}", a.subject.display()))?;
        let new = fit::subject_with_fit(&a.subject, &text, &report, a.strength)?;
        output::write_atomic(out, new.as_bytes())?;
    }
    if a.json {
        let v = fit::report::to_json(&report, a.strength);
        outln!("{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        out!("{}", fit::report::human(&report, a.strength))?;
        if let Some(out) = &a.write_subject {
            outln!(
                "wrote {} (a copy of {})",
                out.display(),
                a.subject.display()
            )?;
        }
    }
    Ok(())
}

/// Runs `subject`.
pub fn subject(a: &SubjectArgs) -> anyhow::Result<()> {
    let bw = match (a.body_mass, a.body_weight) {
        (Some(m), _) => m * subject_builder::G,
        (None, Some(w)) => w,
        (None, None) => anyhow::bail!("give --body-mass KG or --body-weight N"),
    };
    let anthro = Anthropometrics {
        body_weight_n: bw,
        lengths: subject_builder::parse_lengths(&a.lengths)?,
        shoe_mass_kg: a.shoe_mass,
        com_rule: match a.com_rule {
            ComRuleArg::Chandler => ComRule::Chandler,
            ComRuleArg::Source => ComRule::Source,
        },
        scale_inertias: a.scale_inertias,
    };
    let template = squatjump::scene::load_subject(&a.generators_from)?;
    let s = subject_builder::build(&anthro, &template, &a.name)?;
    let text = subject_builder::to_ron(&s, &anthro, &a.generators_from.display().to_string())?;
    output::write_atomic(&a.out, text.as_bytes())?;
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&s)?)?;
        return Ok(());
    }
    let total = s.upper_body.mass_kg
        + s.thighs.mass_kg
        + s.shanks.mass_kg
        + s.foot.mass_kg
        + s.toe.links as f64 * s.toe.link_mass_kg;
    outln!(
        "{}: body weight {:.2} N ({:.2} kg), model mass {:.2} kg",
        s.name,
        bw,
        bw / subject_builder::G,
        total
    )?;
    outln!(
        "{:<12} {:>9} {:>9} {:>14} {:>12}",
        "segment",
        "length m",
        "mass kg",
        "COM from low m",
        "I kg m^2"
    )?;
    for (n, g) in [
        ("upper body", &s.upper_body),
        ("thighs", &s.thighs),
        ("shanks", &s.shanks),
    ] {
        outln!(
            "{:<12} {:>9.3} {:>9.3} {:>14.4} {:>12.5}",
            n,
            g.length_m,
            g.mass_kg,
            g.com_from_lower_joint_m,
            g.inertia_kg_m2
        )?;
    }
    outln!(
        "{:<12} {:>9.3} {:>9.3} {:>14} {:>12.5}",
        "foot",
        s.foot.sole_length_m,
        s.foot.mass_kg,
        "(polygon)",
        s.foot.inertia_kg_m2
    )?;
    outln!(
        "{:<12} {:>9.3} {:>9.3} {:>14} {:>12.3e}",
        format!("toe {}x", s.toe.links),
        s.toe.link_length_m,
        s.toe.link_mass_kg,
        "(per link)",
        s.toe.link_inertia_kg_m2
    )?;
    outln!(
        "generators from {}; wrote {}",
        a.generators_from.display(),
        a.out.display()
    )?;
    Ok(())
}
