//! The searched variables: which part of which generator's activation (or of the foot
//! contact) each sets, its bounds and grid, and how a point of them is put into a scene.

use serde::Serialize;

use crate::scene::{Initial, Joint, Scene};

use super::ScoreTerm;

/// What a search looks for.
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// Minimise the matching score (docs/model.md §10) against the scene's targets over these terms.
    Match(Vec<ScoreTerm>),
    /// Maximise the jump height (docs/model.md §11), 0.10 m off for an anatomical-limit violation.
    Optimize,
    /// Reach standing without a flight phase (docs/model.md §13): score [`super::lift::score`].
    Lift(crate::rollout::Standing),
}

/// Which part of a generator's activation a variable sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Part {
    /// Ramp (rise) time, s.
    Ramp,
    /// Onset delay, s.
    Onset,
    /// Initial activation a0.
    Initial,
    /// The level the ramp rises to (a submaximal lift's plateau, docs/model.md §13).
    Plateau,
    /// End level a_end of the activation's fall (docs/model.md §18).
    FallLevel,
    /// Duration r_down of the activation's fall, s.
    FallRamp,
    /// Delay d_down of the activation's fall after full activation, s.
    FallDelay,
    /// The Hunt–Crossley stiffness of each foot polygon corner, as its base-10 logarithm
    /// (log10 of N/m^n): a stiffness's bounds span two decades, searched evenly by decade.
    FootStiffnessLog10,
    /// The Hunt–Crossley stiffness of each toe link's site, as its base-10 logarithm.
    ToeStiffnessLog10,
    /// The Hunt–Crossley dissipation c, s/m.
    FootDissipation,
    /// A calibration's shared parameter, named by its `--set` path (docs/model.md §20).
    Shared,
    /// A calibration's shared parameter searched as its base-10 logarithm.
    SharedLog10,
    /// The start posture's hip angle, rad (the 1RM's posture mode, docs/model.md §13).
    StartHip,
    /// The start posture's knee angle, rad.
    StartKnee,
    /// The start posture's ankle angle, rad.
    StartAnkle,
}

impl Part {
    /// Whether the variable is an activation level (no unit) rather than a time (s).
    pub fn is_level(self) -> bool {
        matches!(self, Part::Initial | Part::Plateau | Part::FallLevel)
    }

    /// Whether the variable is one of the foot contact's parameters (not a joint's).
    pub fn is_foot_contact(self) -> bool {
        matches!(
            self,
            Part::FootStiffnessLog10 | Part::ToeStiffnessLog10 | Part::FootDissipation
        )
    }

    /// Whether the variable is a calibration's shared parameter (set by its path, not by
    /// [`apply`]).
    pub fn is_shared(self) -> bool {
        matches!(self, Part::Shared | Part::SharedLog10)
    }

    /// Whether the variable is a start posture angle (the 1RM's posture mode).
    pub fn is_posture(self) -> bool {
        matches!(self, Part::StartHip | Part::StartKnee | Part::StartAnkle)
    }

    /// A value of the variable as outputs show it: (value, unit). Times in ms, a stiffness
    /// as itself (10^x, N/m^1.5 at the default exponent), levels and dissipation as they are.
    pub fn shown(self, x: f64) -> (f64, &'static str) {
        match self {
            Part::Initial | Part::Plateau | Part::FallLevel => (x, ""),
            Part::FootStiffnessLog10 | Part::ToeStiffnessLog10 => (10f64.powf(x), " N/m^n"),
            Part::FootDissipation => (x, " s/m"),
            Part::Shared => (x, ""),
            Part::SharedLog10 => (10f64.powf(x), ""),
            Part::StartHip | Part::StartKnee | Part::StartAnkle => (x.to_degrees(), " deg"),
            Part::Ramp | Part::Onset | Part::FallRamp | Part::FallDelay => (x * 1e3, " ms"),
        }
    }
}

/// One searched variable: a joint's ramp, onset, initial activation or fall, or a foot contact
/// parameter, and its bounds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Variable {
    /// Name in outputs, e.g. `knee_onset_s`.
    pub name: String,
    /// The joint of an activation part (`Hip` for a foot contact part, which has none).
    #[serde(skip)]
    pub joint: Joint,
    /// The part.
    pub part: Part,
    /// Lowest value.
    pub lo: f64,
    /// Highest value.
    pub hi: f64,
    /// Resolution of the grid and of simulated annealing's draws (1 ms for times).
    pub resolution: f64,
}

/// A value within this share of its variable's range from a bound is reported as at that
/// bound: the bound, not the data, may have stopped it.
pub const NEAR_BOUND_SHARE: f64 = 0.02;

impl Variable {
    /// `"lower"` or `"upper"` when `x` lies within `NEAR_BOUND_SHARE` (2 %) of the range from
    /// that bound, else `None`.
    pub fn near_bound(&self, x: f64) -> Option<&'static str> {
        let margin = NEAR_BOUND_SHARE * (self.hi - self.lo);
        if x <= self.lo + margin {
            Some("lower")
        } else if x >= self.hi - margin {
            Some("upper")
        } else {
            None
        }
    }
}

/// The variables of a search: ramps of the three joints, onsets of knee and ankle (the hip is
/// the reference, onset 0), and with `initial_activation` the three initial levels.
pub fn variables(scene: &Scene, goal: &Goal, initial_activation: bool) -> Vec<Variable> {
    let b = match goal {
        Goal::Match(_) | Goal::Lift(_) => scene.search_bounds,
        Goal::Optimize => scene.optimize_bounds,
    };
    let var = |joint: Joint, part: Part, [lo, hi]: [f64; 2]| {
        let suffix = match part {
            Part::Ramp => "ramp_s",
            Part::Onset => "onset_s",
            Part::Initial => "initial",
            Part::FallLevel => "fall_level",
            Part::FallRamp => "fall_ramp_s",
            Part::FallDelay => "fall_delay_s",
            other => unreachable!("{other:?} variables are made elsewhere"),
        };
        Variable {
            name: format!("{}_{suffix}", joint.name()),
            joint,
            part,
            lo,
            hi,
            resolution: 1e-3,
        }
    };
    let mut v = Vec::new();
    for j in Joint::ALL {
        v.push(var(j, Part::Ramp, b.ramp_s));
        if j != Joint::Hip {
            v.push(var(j, Part::Onset, b.onset_s));
        }
    }
    if initial_activation {
        v.extend(Joint::ALL.map(|j| var(j, Part::Initial, [0.001, 1.0])));
    }
    // docs/model.md §18: with a falling activation, its level, duration and delay per joint,
    // within the scene's bounds.
    if let Some(f) = &scene.activation.fall {
        let b = &f.bounds;
        for j in Joint::ALL {
            v.push(var(j, Part::FallLevel, b.level));
            v.push(var(j, Part::FallRamp, b.ramp_s));
            v.push(var(j, Part::FallDelay, b.delay_s));
        }
    }
    v
}

/// The foot contact's variables (docs/model.md §3.7), within the subject's `foot_contact`
/// bounds: the stiffness of the foot's corners and of the toe's sites (each as its log10, on a
/// 0.001 grid: 0.23 % steps) and the dissipation (0.001 s/m grid). For a scene on the
/// Hunt–Crossley contact, which alone uses them.
pub fn foot_contact_variables(scene: &Scene) -> Vec<Variable> {
    let b = scene.subject.foot_contact.bounds;
    let log = |(lo, hi): (f64, f64)| (lo.log10(), hi.log10());
    [
        (
            "foot_stiffness_log10",
            Part::FootStiffnessLog10,
            log(b.stiffness),
        ),
        (
            "toe_stiffness_log10",
            Part::ToeStiffnessLog10,
            log(b.toe_stiffness),
        ),
        (
            "foot_dissipation_s_per_m",
            Part::FootDissipation,
            b.dissipation_s_per_m,
        ),
    ]
    .into_iter()
    .map(|(name, part, (lo, hi))| Variable {
        name: name.into(),
        joint: Joint::Hip,
        part,
        lo,
        hi,
        resolution: 1e-3,
    })
    .collect()
}

/// Where the 1RM's posture mode looks for its start (docs/model.md §13): a half squat, the
/// knee within `knee_tol_deg` of `knee_deg`, the hip and the ankle within their ranges (deg).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HalfSquat {
    /// The knee angle of the half squat, deg (90).
    pub knee_deg: f64,
    /// How far the knee may be from it, deg (5).
    pub knee_tol_deg: f64,
    /// The hip angle's range, deg.
    pub hip_deg: [f64; 2],
    /// The ankle angle's range, deg.
    pub ankle_deg: [f64; 2],
}

impl Default for HalfSquat {
    /// Knee 90 ± 5 deg; hip 60–150 deg (trunk from well forward to nearly upright); ankle
    /// −40 to 0 deg (shank from forward at the ankle's anatomical limit, which a start
    /// posture may not pass, to vertical).
    fn default() -> Self {
        HalfSquat {
            knee_deg: 90.0,
            knee_tol_deg: 5.0,
            hip_deg: [60.0, 150.0],
            ankle_deg: [-crate::scene::ANKLE_LIMIT_RAD.to_degrees(), 0.0],
        }
    }
}

impl HalfSquat {
    /// The half squat of a scene ([`Scene::half_squat`]), with the default hip and ankle
    /// ranges.
    pub fn for_scene(scene: &Scene) -> HalfSquat {
        let knee = scene.half_squat();
        HalfSquat {
            knee_deg: knee.knee_deg,
            knee_tol_deg: knee.knee_tol_deg,
            ..HalfSquat::default()
        }
    }
}

/// The start posture's variables of the 1RM's posture mode (rad, on a 0.001 rad grid).
pub fn posture_variables(h: &HalfSquat) -> Vec<Variable> {
    let rad = |[lo, hi]: [f64; 2]| [lo.to_radians(), hi.to_radians()];
    [
        ("start_hip_rad", Joint::Hip, Part::StartHip, rad(h.hip_deg)),
        (
            "start_knee_rad",
            Joint::Knee,
            Part::StartKnee,
            rad([h.knee_deg - h.knee_tol_deg, h.knee_deg + h.knee_tol_deg]),
        ),
        (
            "start_ankle_rad",
            Joint::Ankle,
            Part::StartAnkle,
            rad(h.ankle_deg),
        ),
    ]
    .into_iter()
    .map(|(name, joint, part, [lo, hi])| Variable {
        name: name.into(),
        joint,
        part,
        lo,
        hi,
        resolution: 1e-3,
    })
    .collect()
}

/// The plateaus of a submaximal lift (docs/model.md §13): each joint's level, searched
/// between `lowest` and full activation (on a 0.001 grid).
pub fn plateau_variables(lowest: f64) -> Vec<Variable> {
    Joint::ALL
        .map(|joint| Variable {
            name: format!("{}_plateau", joint.name()),
            joint,
            part: Part::Plateau,
            lo: lowest,
            hi: 1.0,
            resolution: 1e-3,
        })
        .to_vec()
}

/// The scene with the variables set to `x`.
pub fn apply(scene: &Scene, vars: &[Variable], x: &[f64]) -> Scene {
    let mut s = scene.clone();
    for (v, &value) in vars.iter().zip(x) {
        let c = &mut s.subject.foot_contact;
        match v.part {
            Part::FootStiffnessLog10 => c.stiffness = 10f64.powf(value),
            Part::ToeStiffnessLog10 => c.toe_stiffness = 10f64.powf(value),
            Part::FootDissipation => c.dissipation_s_per_m = value,
            _ => {}
        }
        let p = &mut s.start_posture;
        match v.part {
            Part::StartHip => p.hip = value,
            Part::StartKnee => p.knee = value,
            Part::StartAnkle => p.ankle = value,
            _ => {}
        }
        if v.part.is_foot_contact() || v.part.is_shared() || v.part.is_posture() {
            continue;
        }
        let a = &mut s.activation;
        let t = match v.joint {
            Joint::Hip => &mut a.timing.hip,
            Joint::Knee => &mut a.timing.knee,
            Joint::Ankle => &mut a.timing.ankle,
        };
        let fall = a.fall.as_mut().map(|f| match v.joint {
            Joint::Hip => &mut f.timing.hip,
            Joint::Knee => &mut f.timing.knee,
            Joint::Ankle => &mut f.timing.ankle,
        });
        match (v.part, fall) {
            (Part::Ramp, _) => t.ramp_s = value,
            (Part::Onset, _) => t.onset_s = value,
            (Part::Initial, _) => t.initial = Initial::Level(value),
            (Part::Plateau, _) => t.plateau = value,
            (Part::FallLevel, Some(f)) => f.level = value,
            (Part::FallRamp, Some(f)) => f.ramp_s = value,
            (Part::FallDelay, Some(f)) => f.delay_s = value,
            // A fall variable without a fall in the scene sets nothing ([`variables`] makes
            // them only for a scene with one); the other parts are set above.
            _ => {}
        }
    }
    s.activation.timing.hip.onset_s = s.activation.timing.hip.onset_s.max(0.0);
    s
}

/// The current values of the variables in the scene.
pub fn current(scene: &Scene, vars: &[Variable]) -> Vec<f64> {
    // A `Hold` initial level is searched from the level it stands for.
    let hold = crate::actuators::hold_levels(scene);
    vars.iter()
        .map(|v| {
            let t = scene.activation.timing.get(v.joint);
            let fall = scene.activation.fall.map(|f| *f.timing.get(v.joint));
            let c = &scene.subject.foot_contact;
            match (v.part, fall) {
                (Part::FootStiffnessLog10, _) => c.stiffness.log10(),
                (Part::ToeStiffnessLog10, _) => c.toe_stiffness.log10(),
                (Part::FootDissipation, _) => c.dissipation_s_per_m,
                (Part::Ramp, _) => t.ramp_s,
                (Part::Onset, _) => t.onset_s,
                (Part::Initial, _) => t.initial.level().unwrap_or(*hold.get(v.joint)),
                (Part::Plateau, _) => t.plateau,
                (Part::FallLevel, Some(f)) => f.level,
                (Part::FallRamp, Some(f)) => f.ramp_s,
                (Part::FallDelay, Some(f)) => f.delay_s,
                (Part::StartHip, _) => scene.start_posture.hip,
                (Part::StartKnee, _) => scene.start_posture.knee,
                (Part::StartAnkle, _) => scene.start_posture.ankle,
                (Part::Shared | Part::SharedLog10, _) | (_, None) => f64::NAN,
            }
        })
        .collect()
}

/// Snaps a value to a variable's grid (its resolution) within its bounds.
pub(super) fn snap(v: &Variable, x: f64) -> f64 {
    let steps = ((x.clamp(v.lo, v.hi) - v.lo) / v.resolution).round();
    (v.lo + steps * v.resolution).clamp(v.lo, v.hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Within 2 % of the range from a bound is at it; just past that is not.
    #[test]
    fn a_value_within_two_percent_of_the_range_is_at_its_bound() {
        let v = Variable {
            name: "ankle_ramp_s".into(),
            joint: Joint::Ankle,
            part: Part::Ramp,
            lo: 0.09,
            hi: 0.36,
            resolution: 0.001,
        };
        let margin = 0.02 * 0.27;
        assert_eq!(v.near_bound(0.36), Some("upper"));
        assert_eq!(v.near_bound(0.36 - 0.99 * margin), Some("upper"));
        assert_eq!(v.near_bound(0.36 - 1.01 * margin), None);
        assert_eq!(v.near_bound(0.09 + 0.99 * margin), Some("lower"));
        assert_eq!(v.near_bound(0.09 + 1.01 * margin), None);
        assert_eq!(v.near_bound(0.2), None);
    }

    /// The foot contact's variables span the subject's bounds (the stiffnesses by decade),
    /// and a point put into a scene reads back the same.
    #[test]
    fn foot_contact_variables_round_trip_through_a_scene() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/sj_bw.ron");
        let scene = crate::scene::load_scene(&path, &[]).unwrap();
        let vars = foot_contact_variables(&scene);
        let b = scene.subject.foot_contact.bounds;
        assert_eq!(vars.len(), 3);
        assert_eq!(
            (vars[0].lo, vars[0].hi),
            (b.stiffness.0.log10(), b.stiffness.1.log10())
        );
        assert_eq!(
            (vars[1].lo, vars[1].hi),
            (b.toe_stiffness.0.log10(), b.toe_stiffness.1.log10())
        );
        assert_eq!((vars[2].lo, vars[2].hi), b.dissipation_s_per_m);
        let x = [5.5, 5.0, 1.25];
        let s = apply(&scene, &vars, &x);
        let c = s.subject.foot_contact;
        assert!((c.stiffness - 10f64.powf(5.5)).abs() < 1e-6);
        assert!((c.toe_stiffness - 1e5).abs() < 1e-6);
        assert_eq!(c.dissipation_s_per_m, 1.25);
        // The timings are untouched.
        assert_eq!(s.activation, scene.activation);
        let back = current(&s, &vars);
        for (a, b) in back.iter().zip(x) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }
}
