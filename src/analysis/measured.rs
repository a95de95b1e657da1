//! The simulated values measured as the lab measured the athlete (docs/model.md §10.2): the
//! record sampled at the lab's rates and low-passed by a zero-lag Butterworth filter, then
//! the toe-off angles, the peak joint angular velocities and the peak GRF read off it.

use butterworth::{Cutoff, Filter};
use serde::Serialize;

use super::JointValues;
use crate::rollout::{RolloutResult, Sample, MEASURED_FLIGHT_S};
use crate::scene::{Measurement, Sampling};

/// What the lab would have read off the simulated jump.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeasuredAs {
    /// Joint angles at toe-off (a frame falls on it), rad.
    pub angles_toe_off_rad: JointValues,
    /// Peak joint angular velocities over the push-off, rad/s.
    pub peak_omega_rad_s: JointValues,
    /// Peak vertical GRF over the push-off, N.
    pub peak_grf_n: f64,
}

/// The record measured as `m` says: `None` without a toe-off, or with too few samples for the
/// filter. The frames run from the first row through toe-off (the take-off state, where the
/// rollout interpolated one) into the flight, up to [`MEASURED_FLIGHT_S`] past toe-off or the
/// record's end, so that a search's rollout (stopped there, `StopAt::Measured`) measures
/// exactly what a run to landing does; the filter pads the ends by odd reflection, as
/// MATLAB's `filtfilt` does.
pub fn measured_as(r: &RolloutResult, m: &Measurement) -> Option<MeasuredAs> {
    measured_over(r, m, MEASURED_FLIGHT_S)
}

/// [`measured_as`] with `flight_s` of the flight measured instead of [`MEASURED_FLIGHT_S`]
/// (to see how much the flight matters, `examples/diag_measured.rs`).
pub fn measured_over(r: &RolloutResult, m: &Measurement, flight_s: f64) -> Option<MeasuredAs> {
    let to = r.toe_off?;
    let take_off = r.take_off.unwrap_or(r.record[to]);
    let until = take_off.t + flight_s + 1e-9;
    let rows: Vec<&Sample> = (r.record[..to].iter())
        .chain(std::iter::once(&take_off))
        .chain(r.record[to + 1..].iter().take_while(|s| s.t <= until))
        .collect();
    let start = r.hold_s;
    let push_off = |t: f64| t > start && t <= take_off.t + 1e-9;
    // Motion capture.
    let (times, channels) = sample(&rows, take_off.t, m.kinematics.rate_hz, |s| {
        [
            s.angle[0], s.angle[1], s.angle[2], s.omega[0], s.omega[1], s.omega[2],
        ]
    });
    let filtered = low_pass(&m.kinematics, channels)?;
    let at_toe_off = times.iter().position(|t| (t - take_off.t).abs() < 1e-9)?;
    let angles = [0, 1, 2].map(|c| filtered[c][at_toe_off]);
    let peak = |c: &[f64], times: &[f64]| {
        (times.iter().zip(c))
            .filter(|(t, _)| push_off(**t))
            .map(|(_, v)| *v)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let omega = [3, 4, 5].map(|c| peak(&filtered[c], &times));
    // Force plate.
    let (force_times, [force]) = sample(&rows, take_off.t, m.force.rate_hz, |s| [s.grf_y]);
    let [grf] = low_pass(&m.force, [force])?;
    let peak_grf = peak(&grf, &force_times);
    (omega.iter().all(|w| w.is_finite()) && peak_grf.is_finite()).then(|| MeasuredAs {
        angles_toe_off_rad: angles.into(),
        peak_omega_rad_s: omega.into(),
        peak_grf_n: peak_grf,
    })
}

/// The channels `pick` of the rows sampled at `rate_hz`, linearly between rows, with a frame
/// at time `at` and the others every 1 / rate from it, over the rows' span: the frame times
/// and one series per channel.
fn sample<const N: usize>(
    rows: &[&Sample],
    at: f64,
    rate_hz: f64,
    pick: impl Fn(&Sample) -> [f64; N],
) -> (Vec<f64>, [Vec<f64>; N]) {
    let (first, last) = (rows[0].t, rows[rows.len() - 1].t);
    let before = ((at - first) * rate_hz + 1e-9).floor() as usize;
    let after = ((last - at) * rate_hz + 1e-9).floor() as usize;
    let n = before + after + 1;
    let mut times = Vec::with_capacity(n);
    let mut out: [Vec<f64>; N] = std::array::from_fn(|_| Vec::with_capacity(n));
    let mut i = 0;
    for k in 0..n {
        let t = at + (k as f64 - before as f64) / rate_hz;
        while i + 2 < rows.len() && rows[i + 1].t < t {
            i += 1;
        }
        let (a, b) = (rows[i], rows[(i + 1).min(rows.len() - 1)]);
        let f = if b.t > a.t {
            ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (va, vb) = (pick(a), pick(b));
        for c in 0..N {
            out[c].push(va[c] + f * (vb[c] - va[c]));
        }
        times.push(t);
    }
    (times, out)
}

/// Each series low-passed as `s` says, by one filter (unchanged without a cut-off); `None`
/// when they are too short for the filter's padding.
fn low_pass<const N: usize>(s: &Sampling, series: [Vec<f64>; N]) -> Option<[Vec<f64>; N]> {
    let Some(fc) = s.cutoff_hz else {
        return Some(series);
    };
    let filter = Filter::new(s.order, s.rate_hz, Cutoff::LowPass(fc)).ok()?;
    let mut out: [Vec<f64>; N] = std::array::from_fn(|_| Vec::new());
    for (o, c) in out.iter_mut().zip(&series) {
        *o = filter.bidirectional(c).ok()?;
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sine of 2 Hz passes a 6 Hz zero-lag low-pass at 120 Hz nearly untouched (|H|^2 of a
    /// 2nd-order Butterworth at f/fc = 1/3 is 1 / (1 + (1/3)^4) = 0.9878) and without lag; one of 30 Hz is
    /// removed (|H|^2 = 0.0016).
    #[test]
    fn the_zero_lag_low_pass_keeps_slow_motion_and_removes_fast() {
        let s = Sampling {
            rate_hz: 120.0,
            cutoff_hz: Some(6.0),
            order: 2,
        };
        let t: Vec<f64> = (0..240).map(|k| k as f64 / 120.0).collect();
        let slow: Vec<f64> = t
            .iter()
            .map(|t| (2.0 * std::f64::consts::TAU * t).sin())
            .collect();
        let fast: Vec<f64> = t
            .iter()
            .map(|t| (30.0 * std::f64::consts::TAU * t).sin())
            .collect();
        let [fs, ff] = low_pass(&s, [slow.clone(), fast]).unwrap();
        // Away from the ends (the padding's reach).
        for k in 30..210 {
            assert!(
                (fs[k] - 0.9878 * slow[k]).abs() < 0.003,
                "slow at {k}: {} vs {}",
                fs[k],
                slow[k]
            );
            assert!(ff[k].abs() < 0.01, "fast at {k}: {}", ff[k]);
        }
    }

    /// Sampling is linear between rows, and one frame falls on the time asked for.
    #[test]
    fn sampling_interpolates_between_rows() {
        let row = |t: f64, a: f64| Sample {
            t,
            angle: [a, 0.0, 0.0],
            ..Sample::default()
        };
        let rows: Vec<Sample> = (1..=10).map(|i| row(i as f64 * 0.1, i as f64)).collect();
        let refs: Vec<&Sample> = rows.iter().collect();
        let (times, [a]) = sample(&refs, 0.65, 4.0, |s| [s.angle[0]]);
        // 0.15, 0.4, 0.65, 0.9
        assert_eq!(times.len(), 4);
        assert!((times[2] - 0.65).abs() < 1e-12 && (times[0] - 0.15).abs() < 1e-12);
        for (t, v) in times.iter().zip(&a) {
            assert!((v - t * 10.0).abs() < 1e-9, "{t}: {v}");
        }
    }
}
