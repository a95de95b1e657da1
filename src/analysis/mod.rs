//! Metrics of a finished rollout (docs/model.md §8.3–§8.8, §16): jump height, toe-off kinematics,
//! propulsive phase, peaks of force, torque and power, and impulse-momentum bookkeeping.

use serde::Serialize;

use crate::rollout::{Outcome, RolloutResult};
use crate::scene::{GrfCurve, Measurement};

mod measured;
pub use measured::{measured_as, measured_over, MeasuredAs};

/// Hip, knee and ankle values in JSON.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointValues {
    /// Hip.
    pub hip: f64,
    /// Knee.
    pub knee: f64,
    /// Ankle.
    pub ankle: f64,
}

impl From<[f64; 3]> for JointValues {
    fn from(a: [f64; 3]) -> Self {
        JointValues {
            hip: a[0],
            knee: a[1],
            ankle: a[2],
        }
    }
}

/// The summary of one run: exactly the keys of `squatjump run --json`. SI units, rad;
/// `None` (JSON null) where a value does not apply.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// "jumped" | "no_takeoff" | "fell" | "diverged".
    pub outcome: Outcome,
    /// After a jump, what met the ground first: "feet", or "fell" (another part of the body:
    /// the flight-time figures then do not apply); null before a landing or without a jump.
    pub landing: Option<crate::rollout::Landing>,
    /// Origin of the activation clock: "start" (t = 0) or "release" (the end of the hold).
    pub activation_clock: &'static str,
    /// Duration of the static hold at the start, s.
    pub hold_s: f64,
    /// v^2 / (2 g) with v the system COM vertical velocity at toe-off, m.
    pub jump_height_m: Option<f64>,
    /// System COM vertical velocity at toe-off, m/s.
    pub com_vy_toe_off_m_s: Option<f64>,
    /// Time of toe-off, s.
    pub toe_off_time_s: Option<f64>,
    /// Joint angles at toe-off, rad.
    pub angles_toe_off_rad: Option<JointValues>,
    /// Hip vertical velocity at toe-off, m/s.
    pub hip_vy_toe_off_m_s: Option<f64>,
    /// Barbell vertical velocity at toe-off, m/s (null without a barbell).
    pub barbell_vy_toe_off_m_s: Option<f64>,
    /// Propulsive phase, end of the hold to toe-off, s.
    pub propulsive_time_s: Option<f64>,
    /// Peak vertical GRF over the push-off (from the end of the hold to toe-off), N.
    pub peak_grf_n: Option<f64>,
    /// Time from the peak vertical GRF to toe-off, s.
    pub time_of_peak_grf_before_toe_off_s: Option<f64>,
    /// RMS difference between the simulated vertical GRF and the scene's measured curve
    /// (aligned at toe-off, over the measured samples the simulation covers), N.
    pub grf_rmse_n: Option<f64>,
    /// Peak |torque| per joint over the push-off, N m.
    pub peak_torque_nm: Option<JointValues>,
    /// Peak joint power per joint over the push-off, W.
    pub peak_power_w: Option<JointValues>,
    /// Peak joint angular velocity per joint over the push-off (extension and plantar
    /// flexion positive), rad/s.
    pub peak_omega_rad_s: Option<JointValues>,
    /// Anatomical limits broken during the push-off.
    pub limit_violations: Vec<String>,
    /// Total mass (body + barbell), kg.
    pub total_mass_kg: f64,
    /// Steps simulated.
    pub steps: usize,
    /// Where a diverged run blew up (time, body, quantity, value); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diverged_at: Option<crate::rollout::Divergence>,
    /// The run measured as the scene's `measurement` says (docs/model.md §10.2); absent
    /// without one (and `null` when the run has no toe-off to measure up to).
    #[serde(skip_serializing_if = "Measured::is_off")]
    pub measured_as: Measured,
}

/// A run measured as the lab measured the athlete, if the scene says how.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
#[serde(untagged)]
pub enum Measured {
    /// The scene has no `measurement`.
    #[default]
    Off,
    /// The values measured so (`None`: no toe-off, or too few samples for the filter).
    On(Option<MeasuredAs>),
}

impl Measured {
    /// Whether the scene has no `measurement`.
    pub fn is_off(&self) -> bool {
        matches!(self, Measured::Off)
    }
}

/// Figures of a run that are not in the JSON summary but in the human one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunExtras {
    /// Time of the peak GRF, s.
    pub peak_grf_time_s: Option<f64>,
    /// Flight time from toe-off to landing, s.
    pub flight_time_s: Option<f64>,
    /// Height from the flight time, g t^2 / 8, m.
    pub flight_height_m: Option<f64>,
}

/// Index range of the push-off rows: from the first row at or after the hold to toe-off
/// (or the end of the record without toe-off).
pub fn push_off_rows(r: &RolloutResult) -> std::ops::Range<usize> {
    let start = r
        .record
        .iter()
        .position(|s| s.t > r.hold_s + 1e-12)
        .unwrap_or(r.record.len());
    let end = r.toe_off.map_or(r.record.len(), |i| i + 1);
    start..end.max(start)
}

/// The JSON summary of a run, with the GRF error against a measured curve if one is given,
/// and measured as the lab measured the athlete if `measurement` is given.
pub fn summarize_against(
    r: &RolloutResult,
    measured: Option<&GrfCurve>,
    measurement: Option<&Measurement>,
) -> RunSummary {
    let mut s = summarize_measured(r, measurement);
    s.grf_rmse_n = measured.and_then(|m| grf_rmse(r, m));
    s
}

/// The JSON summary of a run, measured as the lab measured the athlete if `measurement` is
/// given.
pub fn summarize_measured(r: &RolloutResult, measurement: Option<&Measurement>) -> RunSummary {
    let mut s = summarize(r);
    if let Some(m) = measurement {
        s.measured_as = Measured::On(measured_as(r, m));
    }
    s
}

/// RMS difference between the simulated vertical GRF (linearly interpolated) and a measured
/// curve whose times are relative to toe-off, over the measured samples that fall within the
/// simulated record up to toe-off, N. `None` without toe-off or without overlap.
pub fn grf_rmse(r: &RolloutResult, measured: &GrfCurve) -> Option<f64> {
    if r.outcome != Outcome::Jumped {
        return None;
    }
    let rec = &r.record[..=r.toe_off?];
    let t_toe = rec.last()?.t;
    let (mut sum, mut n) = (0.0, 0usize);
    for &(t_rel, f) in measured {
        let t = t_toe + t_rel;
        if t < rec[0].t || t > t_toe + 1e-12 {
            continue;
        }
        let i = rec.partition_point(|s| s.t < t).min(rec.len() - 1);
        let sim = if i == 0 {
            rec[0].grf_y
        } else {
            let (a, b) = (&rec[i - 1], &rec[i]);
            a.grf_y + (b.grf_y - a.grf_y) * (t - a.t) / (b.t - a.t)
        };
        sum += (sim - f).powi(2);
        n += 1;
    }
    (n > 0).then(|| (sum / n as f64).sqrt())
}

/// The JSON summary of a run.
pub fn summarize(r: &RolloutResult) -> RunSummary {
    let g = r.gravity_m_s2;
    let valid = r.outcome != Outcome::Diverged;
    let toe = if r.outcome == Outcome::Jumped {
        r.take_off.or(r.toe_off.map(|i| r.record[i]))
    } else {
        None
    };
    let rows = push_off_rows(r);
    let push = &r.record[rows];
    let peaks = |f: &dyn Fn(&crate::rollout::Sample, usize) -> f64| -> JointValues {
        let mut m = [f64::NEG_INFINITY; 3];
        for s in push {
            for (i, v) in m.iter_mut().enumerate() {
                *v = v.max(f(s, i));
            }
        }
        m.into()
    };
    let have_push = valid && !push.is_empty();
    RunSummary {
        outcome: r.outcome,
        landing: r.landed_on.filter(|_| r.outcome == Outcome::Jumped),
        activation_clock: r.activation_clock.name(),
        hold_s: r.hold_s,
        jump_height_m: toe.map(|s| s.com_v[1].max(0.0).powi(2) / (2.0 * g)),
        com_vy_toe_off_m_s: toe.map(|s| s.com_v[1]),
        toe_off_time_s: toe.map(|s| s.t),
        angles_toe_off_rad: toe.map(|s| s.angle.into()),
        hip_vy_toe_off_m_s: toe.map(|s| s.hip_vy),
        barbell_vy_toe_off_m_s: toe.and_then(|s| s.barbell_vy),
        propulsive_time_s: toe.map(|s| s.t - r.hold_s),
        peak_grf_n: have_push.then(|| push.iter().map(|s| s.grf_y).fold(f64::MIN, f64::max)),
        time_of_peak_grf_before_toe_off_s: toe.zip(peak_time(push)).map(|(s, p)| s.t - p),
        grf_rmse_n: None,
        peak_torque_nm: have_push.then(|| peaks(&|s, i| s.torque[i].abs())),
        peak_power_w: have_push.then(|| peaks(&|s, i| s.power[i])),
        peak_omega_rad_s: have_push.then(|| peaks(&|s, i| s.omega[i])),
        limit_violations: r.limit_violations.clone(),
        total_mass_kg: r.total_mass_kg,
        steps: r.steps,
        diverged_at: r.divergence,
        measured_as: Measured::Off,
    }
}

/// Time of the largest vertical GRF among the rows (the first, if it repeats).
fn peak_time(rows: &[crate::rollout::Sample]) -> Option<f64> {
    rows.iter()
        .fold(
            None,
            |best: Option<&crate::rollout::Sample>, s| match best {
                Some(b) if b.grf_y >= s.grf_y => Some(b),
                _ => Some(s),
            },
        )
        .map(|s| s.t)
}

/// Peak-GRF time and flight figures.
pub fn extras(r: &RolloutResult) -> RunExtras {
    let push = &r.record[push_off_rows(r)];
    let peak = peak_time(push);
    // A flight time only when the flight ended on the feet (docs/model.md §3.6).
    let flight = match (r.toe_off, r.landing, r.landed_on) {
        (Some(a), Some(b), Some(crate::rollout::Landing::Feet)) if r.outcome == Outcome::Jumped => {
            Some(r.record[b].t - r.record[a].t)
        }
        _ => None,
    };
    RunExtras {
        peak_grf_time_s: (r.outcome != Outcome::Diverged).then_some(peak).flatten(),
        flight_time_s: flight,
        flight_height_m: flight.map(|t| r.gravity_m_s2 * t * t / 8.0),
    }
}

/// Net vertical impulse of the ground over the push-off minus gravity's, N s: the integral of
/// (GRF_y - m g) from t = 0 to toe-off. By impulse-momentum it equals the total mass times
/// the COM vertical velocity at toe-off (the model starts at rest).
pub fn net_vertical_impulse(r: &RolloutResult, upto: usize) -> f64 {
    let w = r.total_mass_kg * r.gravity_m_s2;
    r.record[..=upto].iter().map(|s| (s.grf_y - w) * r.dt).sum()
}
