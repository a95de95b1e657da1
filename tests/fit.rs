//! Torque fitting (docs/model.md §14) on points drawn from known surfaces, and the subject
//! builder (docs/model.md §15).

mod common;

use std::path::Path;

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use squatjump::actuators::{model_a_torque, model_b_torque};
use squatjump::fit::{self, params, FitModel, FitOptions, Point};
use squatjump::scene::{Joint, ModelAParams, ModelBParams};

/// The published knee Model B and hip Model A (docs/model.md §6.4).
const KNEE_B: ModelBParams = ModelBParams {
    a_min: 0.92,
    omega_1: -1.27,
    m: 0.84,
    k2: 0.86,
    theta_opt: 2.18,
    t0: 230.82,
    tmax: 230.82 * 1.4,
    omega_c: 5.58,
    omega_max: 34.91,
};
const HIP_A: ModelAParams = ModelAParams {
    k2: 0.26,
    theta_opt: 1.66,
    t0: 157.6,
    omega_c: 8.3,
    omega_max: 34.91,
};

/// The dynamometer's hip/knee velocities (docs/model.md §14), rad/s.
const VELOCITIES: [f64; 9] = [-3.93, -2.97, -1.98, -0.99, 1.01, 2.00, 2.99, 3.97, 4.93];

/// Points of a surface over the measured ranges: each isovelocity trial sampled at 12 angles
/// over `range`, isometric points every 10 deg over it, uniform noise of +-`noise` N m.
fn draw(surface: impl Fn(f64, f64) -> f64, range: (f64, f64), noise: f64, seed: u64) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let mut pts = Vec::new();
    let mut push = |a: f64, w: f64, u: f64| {
        pts.push(Point {
            angle_rad: a,
            velocity_rad_s: w,
            torque_nm: surface(a, w) + noise * (2.0 * u - 1.0),
            line: 0,
        })
    };
    for w in VELOCITIES {
        for k in 0..12 {
            let a = range.0 + (range.1 - range.0) * k as f64 / 11.0;
            push(a, w, u());
        }
    }
    let mut a = range.0;
    while a <= range.1 + 1e-9 {
        push(a, 0.0, u());
        a += 10f64.to_radians();
    }
    pts
}

/// RMS difference between a fitted and the true surface over the points' angles and
/// velocities, N m.
fn surface_rms(
    points: &[Point],
    fitted: impl Fn(f64, f64) -> f64,
    truth: impl Fn(f64, f64) -> f64,
) -> f64 {
    let ss: f64 = points
        .iter()
        .map(|p| {
            (fitted(p.angle_rad, p.velocity_rad_s) - truth(p.angle_rad, p.velocity_rad_s)).powi(2)
        })
        .sum();
    (ss / points.len() as f64).sqrt()
}

#[test]
fn model_b_recovers_a_known_knee_surface_by_both_methods() {
    let truth = |a, w| model_b_torque(&KNEE_B, 4.3, a, w);
    // Knee range of motion 1.4..2.9 rad, +-3 N m of noise.
    let pts = draw(truth, (1.401, 2.9), 3.0, 7);
    let options = FitOptions::new(Joint::Knee, FitModel::B);
    let report = fit::fit(Path::new("synthetic"), &pts, &options).unwrap();
    let s = options.settings;
    let w = fit::data::velocity_weights(&pts, options.velocity_weights);
    let truth_cost = fit::cost::weighted_cost(&pts, &w, 8, s.cost_form, |p| {
        truth(p.angle_rad, p.velocity_rad_s)
    });
    let true_iso = truth(KNEE_B.theta_opt, 0.0);
    assert_eq!(report.methods.len(), 2);
    for (i, m) in report.methods.iter().enumerate() {
        let b = params::model_b(&m.x, &s);
        let rms = surface_rms(&pts, |a, w| model_b_torque(&b, 4.3, a, w), truth);
        let (_, iso) = params::optimum(FitModel::B, &m.x, &s);
        println!(
            "{}: {b:?} cost {:.3} (truth {truth_cost:.3}) above {:.3} surface rms {rms:.3} \
             isometric {iso:.2} (truth {true_iso:.2}) evals {}",
            m.method, m.stats.cost, m.stats.fraction_above, m.evaluations
        );
        // Both methods: the optimum angle, the isometric torque, the surface.
        assert!(
            (b.theta_opt - KNEE_B.theta_opt).abs() < 0.03,
            "{}: theta_opt",
            m.method
        );
        assert!((b.k2 - KNEE_B.k2).abs() < 0.05, "{}: k2 {}", m.method, b.k2);
        assert!(
            (iso / true_iso - 1.0).abs() < 0.02,
            "{}: isometric {iso}",
            m.method
        );
        assert!(rms < 4.0, "{}: surface rms {rms}", m.method);
        // T0 trades off against a_diff(0) < 1: within 5 % for each method, 2 % for the best.
        let t0_tol = if i == report.best { 0.02 } else { 0.05 };
        assert!(
            (b.t0 / KNEE_B.t0 - 1.0).abs() < t0_tol,
            "{}: t0 {}",
            m.method,
            b.t0
        );
        // The weighted cost lifts the surface over the noise: most points lie below it, and the
        // minimum is below the true surface's cost.
        assert!(
            m.stats.fraction_above < 0.4,
            "{}: {}",
            m.method,
            m.stats.fraction_above
        );
        assert!(m.stats.cost < truth_cost, "{}", m.method);
        assert!((b.tmax - 1.4 * b.t0).abs() < 1e-9);
    }
    // Points up to 5 rad/s do not pin the hyperbola's far end: omega_c and omega_max within 25 %.
    let b = params::model_b(&report.best().x, &s);
    assert!(
        (b.omega_c / KNEE_B.omega_c - 1.0).abs() < 0.25,
        "omega_c {}",
        b.omega_c
    );
    assert!(
        (b.omega_max / KNEE_B.omega_max - 1.0).abs() < 0.25,
        "omega_max {}",
        b.omega_max
    );
}

#[test]
fn fits_repeat_by_seed() {
    let truth = |a, w| model_b_torque(&KNEE_B, 4.3, a, w);
    let pts = draw(truth, (1.401, 2.9), 3.0, 3);
    let mut options = FitOptions::new(Joint::Knee, FitModel::B);
    options.budget = 8000;
    let a = fit::fit(Path::new("s"), &pts, &options).unwrap();
    let b = fit::fit(Path::new("s"), &pts, &options).unwrap();
    options.seed = 2;
    let c = fit::fit(Path::new("s"), &pts, &options).unwrap();
    for k in 0..2 {
        assert_eq!(a.methods[k].x, b.methods[k].x, "{}", a.methods[k].method);
        assert_ne!(a.methods[k].x, c.methods[k].x, "{}", a.methods[k].method);
    }
}

#[test]
fn model_a_recovers_a_known_hip_surface() {
    let truth = |a, w: f64| model_a_torque(&HIP_A, a, w);
    let pts: Vec<Point> = draw(truth, (1.1 + 0.0, 2.6), 3.0, 11);
    let options = FitOptions::new(Joint::Hip, FitModel::A);
    let report = fit::fit(Path::new("synthetic"), &pts, &options).unwrap();
    let m = report.best();
    let a = params::model_a(&m.x);
    let conc: Vec<Point> = pts
        .iter()
        .filter(|p| p.velocity_rad_s >= 0.0)
        .copied()
        .collect();
    let rms = surface_rms(&conc, |t, w| model_a_torque(&a, t, w), truth);
    println!(
        "{a:?} rms {} surface rms {rms:.3} points {}",
        m.stats.rms_nm,
        report.points.len()
    );
    assert_eq!(
        report.points.len(),
        conc.len(),
        "Model A fits the concentric and isometric points"
    );
    assert!((a.t0 / HIP_A.t0 - 1.0).abs() < 0.02, "t0 {}", a.t0);
    assert!(
        (a.theta_opt - HIP_A.theta_opt).abs() < 0.03,
        "theta_opt {}",
        a.theta_opt
    );
    assert!((a.k2 - HIP_A.k2).abs() < 0.05, "k2 {}", a.k2);
    assert!(rms < 1.5, "surface rms {rms}");
    // Least squares: the residual RMS is the noise's, 3/sqrt(3) N m.
    assert!(
        (m.stats.rms_nm - 3.0 / 3f64.sqrt()).abs() < 0.3,
        "{}",
        m.stats.rms_nm
    );
}
