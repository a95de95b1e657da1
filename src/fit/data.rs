//! Dynamometer points for torque fitting: the CSV reader, the crank-to-joint-angle correction,
//! the measured isometric optimum and the velocity weights (docs/model.md §14).

use std::path::Path;

use crate::error::{Error, Result};

/// One dynamometer sample of one leg: joint angle (rad, docs/model.md §1 conventions), joint
/// angular velocity (rad/s, positive = concentric) and torque (N m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Joint angle, rad.
    pub angle_rad: f64,
    /// Joint angular velocity, rad/s (positive = extension / plantar flexion).
    pub velocity_rad_s: f64,
    /// Measured torque, N m.
    pub torque_nm: f64,
    /// The 1-based line of the CSV file it came from (0 when made in code).
    pub line: usize,
}

/// The CSV column names, in the order documented.
pub const COLUMNS: [&str; 3] = ["angle_rad", "velocity_rad_s", "torque_nm"];

/// Reads points from CSV text with a header row naming the columns `angle_rad`,
/// `velocity_rad_s` and `torque_nm` (any order; other columns are ignored). `path` names the
/// file in errors, which give the line and the column at fault.
pub fn parse_points(path: &Path, text: &str) -> Result<Vec<Point>> {
    let bad = |line: usize, message: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        col: 1,
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_reader(text.as_bytes());
    let headers = reader.headers().map_err(|e| bad(1, e.to_string()))?.clone();
    let mut index = [0usize; 3];
    for (k, name) in COLUMNS.iter().enumerate() {
        index[k] = headers
            .iter()
            .position(|h| h.trim() == *name)
            .ok_or_else(|| {
                bad(
                    1,
                    format!(
                        "no column `{name}` in the header (the columns must be {})",
                        COLUMNS.join(", ")
                    ),
                )
            })?;
    }
    // The line of a record from its byte offset, past any blank lines before it (the csv
    // crate's own line count does not count blank lines).
    let line_of = |byte: u64| {
        let b = text.as_bytes();
        let mut end = (byte as usize).min(b.len());
        while end < b.len() && (b[end] == b'\n' || b[end] == b'\r') {
            end += 1;
        }
        1 + b[..end].iter().filter(|&&c| c == b'\n').count()
    };
    let mut points = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| line_of(p.byte()));
            bad(line, e.to_string())
        })?;
        let line = record.position().map_or(0, |p| line_of(p.byte()));
        if record.iter().all(|c| c.trim().is_empty()) {
            continue;
        }
        let mut v = [0.0; 3];
        for (k, name) in COLUMNS.iter().enumerate() {
            let cell = record.get(index[k]).unwrap_or("").trim();
            if cell.is_empty() {
                return Err(bad(line, format!("`{name}` is empty")));
            }
            let x: f64 = cell
                .parse()
                .map_err(|_| bad(line, format!("`{name}` is not a number: `{cell}`")))?;
            if !x.is_finite() {
                return Err(bad(line, format!("`{name}` is not finite: `{cell}`")));
            }
            v[k] = x;
        }
        points.push(Point {
            angle_rad: v[0],
            velocity_rad_s: v[1],
            torque_nm: v[2],
            line,
        });
    }
    Ok(points)
}

/// Reads a points CSV file (see [`parse_points`]).
pub fn read_points(path: &Path) -> Result<Vec<Point>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_points(path, &text)
}

/// A crank-to-joint-angle correction, a quadratic in degrees (docs/model.md §14):
/// `joint_deg = a crank_deg^2 + b crank_deg + c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrankCorrection {
    /// Quadratic coefficient, 1/deg.
    pub a: f64,
    /// Linear coefficient.
    pub b: f64,
    /// Constant, deg.
    pub c: f64,
}

impl CrankCorrection {
    /// The published hip polynomial: y = -0.0031 x^2 + 1.5604 x - 9.3697 (deg).
    pub const HIP: CrankCorrection = CrankCorrection {
        a: -0.0031,
        b: 1.5604,
        c: -9.3697,
    };
    /// The published knee polynomial: y = -0.0071 x^2 + 2.7996 x - 89.267 (deg).
    pub const KNEE: CrankCorrection = CrankCorrection {
        a: -0.0071,
        b: 2.7996,
        c: -89.267,
    };

    /// Maps one point's crank angle (rad) and crank velocity (rad/s) to the joint's: the angle
    /// through the polynomial (in degrees), the velocity by the chain rule,
    /// `omega_joint = (dy/dx) omega_crank`.
    pub fn apply(&self, p: &Point) -> Point {
        let x = p.angle_rad.to_degrees();
        let y = self.a * x * x + self.b * x + self.c;
        let slope = 2.0 * self.a * x + self.b;
        Point {
            angle_rad: y.to_radians(),
            velocity_rad_s: slope * p.velocity_rad_s,
            ..*p
        }
    }
}

/// How the points are weighted by angular velocity in the cost (the w_i of docs/model.md §14).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VelocityWeights {
    /// Every velocity counts the same in total: the points are grouped by velocity (bins of
    /// `bin_rad_s`, centred on multiples of it) and each gets `N / (groups * group size)`, so
    /// the weights average 1. The dynamometer gives many isometric points (every 10 deg) and
    /// few at the fastest speeds; this keeps the isometric points from dominating the fit.
    PerVelocity {
        /// Width of a velocity group, rad/s.
        bin_rad_s: f64,
    },
    /// Every point weighs 1.
    Uniform,
}

/// The weight of each point (mean 1).
pub fn velocity_weights(points: &[Point], rule: VelocityWeights) -> Vec<f64> {
    match rule {
        VelocityWeights::Uniform => vec![1.0; points.len()],
        VelocityWeights::PerVelocity { bin_rad_s } => {
            let bin = |p: &Point| (p.velocity_rad_s / bin_rad_s).round() as i64;
            let mut counts = std::collections::BTreeMap::<i64, usize>::new();
            for p in points {
                *counts.entry(bin(p)).or_default() += 1;
            }
            let (n, g) = (points.len() as f64, counts.len() as f64);
            points
                .iter()
                .map(|p| n / (g * counts[&bin(p)] as f64))
                .collect()
        }
    }
}

/// The measured isometric optimum: the angle (rad) and torque (N m) of the largest isometric
/// torque, where isometric means |velocity| <= `tol_rad_s`. `None` without isometric points.
pub fn measured_optimum(points: &[Point], tol_rad_s: f64) -> Option<(f64, f64)> {
    points
        .iter()
        .filter(|p| p.velocity_rad_s.abs() <= tol_rad_s)
        .max_by(|a, b| a.torque_nm.total_cmp(&b.torque_nm))
        .map(|p| (p.angle_rad, p.torque_nm))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Vec<Point>> {
        parse_points(Path::new("d.csv"), text)
    }

    #[test]
    fn reads_columns_in_any_order_with_lines() {
        let p = parse("torque_nm,angle_rad,velocity_rad_s\n100,1.5,0\n\n90, 1.6 ,1.0\n").unwrap();
        assert_eq!(p.len(), 2);
        assert_eq!(
            (p[0].angle_rad, p[0].velocity_rad_s, p[0].torque_nm),
            (1.5, 0.0, 100.0)
        );
        assert_eq!((p[1].line, p[1].angle_rad), (4, 1.6));
    }

    #[test]
    fn errors_name_the_line_and_the_column() {
        let e = parse("angle_rad,torque_nm\n1,2\n").unwrap_err().to_string();
        assert!(
            e.starts_with("d.csv:1:1: no column `velocity_rad_s`"),
            "{e}"
        );
        let e = parse("angle_rad,velocity_rad_s,torque_nm\n1,0,2\n1,x,2\n")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "d.csv:3:1: `velocity_rad_s` is not a number: `x`");
        let e = parse("angle_rad,velocity_rad_s,torque_nm\n1,0,NaN\n")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "d.csv:2:1: `torque_nm` is not finite: `NaN`");
    }

    #[test]
    fn crank_correction_maps_angle_and_velocity() {
        // Knee at a crank angle of 100 deg: y = -71 + 279.96 - 89.267 = 119.693 deg,
        // dy/dx = -1.42 + 2.7996 = 1.3796.
        let p = Point {
            angle_rad: 100f64.to_radians(),
            velocity_rad_s: 2.0,
            torque_nm: 50.0,
            line: 0,
        };
        let q = CrankCorrection::KNEE.apply(&p);
        assert!((q.angle_rad.to_degrees() - 119.693).abs() < 1e-9);
        assert!((q.velocity_rad_s - 2.0 * 1.3796).abs() < 1e-12);
        assert_eq!(q.torque_nm, 50.0);
    }

    #[test]
    fn per_velocity_weights_equalise_groups() {
        let mk = |w: f64| Point {
            angle_rad: 1.0,
            velocity_rad_s: w,
            torque_nm: 1.0,
            line: 0,
        };
        let pts = [mk(0.0), mk(0.0), mk(0.0), mk(1.01), mk(0.99)];
        let w = velocity_weights(&pts, VelocityWeights::PerVelocity { bin_rad_s: 0.1 });
        // Two groups of 3 and 2 points: 5/(2*3) and 5/(2*2).
        assert!((w[0] - 5.0 / 6.0).abs() < 1e-12 && (w[3] - 1.25).abs() < 1e-12);
        assert!((w.iter().sum::<f64>() - 5.0).abs() < 1e-12);
    }
}
