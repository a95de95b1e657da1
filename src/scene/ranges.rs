//! The plausible range of every magnitude of a subject and a scene, in one table
//! (docs/model.md §19): a value far outside any human body, shoe or experiment is refused
//! with its range in the error, while unusual but possible values (a child, a heavy
//! athlete, another planet's gravity) pass. A non-finite value passes here: the per-field
//! checks name it as such.

use super::check::Invalid;
use super::{Joint, Scene, Subject};

/// A closed range of one kind of magnitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plausible {
    /// Smallest plausible value.
    pub lo: f64,
    /// Largest plausible value.
    pub hi: f64,
    /// Unit as printed after the numbers.
    pub unit: &'static str,
    /// What the range allows, as the error explains it.
    pub why: &'static str,
}

/// Length of a body segment (upper body, thighs, shanks), m.
pub const SEGMENT_LENGTH_M: Plausible = Plausible {
    lo: 0.05,
    hi: 2.5,
    unit: "m",
    why: "a segment of a human body",
};
/// Mass of a body segment or of the foot, kg.
pub const SEGMENT_MASS_KG: Plausible = Plausible {
    lo: 0.05,
    hi: 500.0,
    unit: "kg",
    why: "a segment of a human body",
};
/// Moment of inertia of a body segment or of the foot about its centre of mass, kg m².
pub const SEGMENT_INERTIA_KG_M2: Plausible = Plausible {
    lo: 1e-5,
    hi: 100.0,
    unit: "kg m^2",
    why: "a segment of a human body",
};
/// Length of the sole from heel to ball, m.
pub const SOLE_LENGTH_M: Plausible = Plausible {
    lo: 0.05,
    hi: 0.6,
    unit: "m",
    why: "a foot or shoe, a child's to the largest",
};
/// Any coordinate of a point of the foot (ankle, centre of mass, outline) in its own frame, m.
pub const FOOT_POINT_M: Plausible = Plausible {
    lo: -1.0,
    hi: 1.0,
    unit: "m",
    why: "a point of a foot in its own frame",
};
/// Length of one toe link, m.
pub const TOE_LINK_LENGTH_M: Plausible = Plausible {
    lo: 1e-3,
    hi: 0.1,
    unit: "m",
    why: "one link of a toe",
};
/// Mass of one toe link, kg.
pub const TOE_LINK_MASS_KG: Plausible = Plausible {
    lo: 1e-3,
    hi: 5.0,
    unit: "kg",
    why: "one link of a toe",
};
/// Moment of inertia of one toe link, kg m².
pub const TOE_LINK_INERTIA_KG_M2: Plausible = Plausible {
    lo: 1e-10,
    hi: 1e-2,
    unit: "kg m^2",
    why: "one link of a toe",
};
/// Thickness of a toe link's collider, m.
pub const TOE_LINK_THICKNESS_M: Plausible = Plausible {
    lo: 5e-4,
    hi: 0.05,
    unit: "m",
    why: "one link of a toe",
};
/// Rotational stiffness of a toe joint, N m/rad.
pub const TOE_STIFFNESS_NM_PER_RAD: Plausible = Plausible {
    lo: 1e-3,
    hi: 1e4,
    unit: "N m/rad",
    why: "a toe joint, limp to stiff",
};
/// Rotational damping of a toe joint, N m s/rad.
pub const TOE_DAMPING_NMS_PER_RAD: Plausible = Plausible {
    lo: 0.0,
    hi: 1e3,
    unit: "N m s/rad",
    why: "a toe joint",
};
/// Strength factor of a torque generator (a scale on its torque surface).
pub const STRENGTH_FACTOR: Plausible = Plausible {
    lo: 0.01,
    hi: 20.0,
    unit: "",
    why: "a scale on a measured torque surface",
};
/// Ratio of the eccentric to the concentric slope of the torque–velocity curve at ω = 0.
pub const ECCENTRIC_SLOPE_RATIO: Plausible = Plausible {
    lo: 0.1,
    hi: 100.0,
    unit: "",
    why: "a torque-velocity curve",
};
/// Gravitational acceleration, m/s².
pub const GRAVITY_M_S2: Plausible = Plausible {
    lo: 0.1,
    hi: 100.0,
    unit: "m/s^2",
    why: "gravity on a body people could jump on",
};
/// Distance of the barbell's centre from the hip along the upper body, m.
pub const BARBELL_DISTANCE_M: Plausible = Plausible {
    lo: -2.5,
    hi: 2.5,
    unit: "m",
    why: "a bar held by a human body",
};
/// Moment of inertia of the barbell about its centre, kg m².
pub const BARBELL_INERTIA_KG_M2: Plausible = Plausible {
    lo: 0.0,
    hi: 1000.0,
    unit: "kg m^2",
    why: "a barbell",
};

/// Every entry of the table with its name in docs/model.md §19: the one list the docs and
/// the tests read.
pub const TABLE: [(&str, Plausible); 16] = [
    ("segment length", SEGMENT_LENGTH_M),
    ("segment and foot mass", SEGMENT_MASS_KG),
    ("segment and foot inertia", SEGMENT_INERTIA_KG_M2),
    ("sole length", SOLE_LENGTH_M),
    ("foot point coordinate", FOOT_POINT_M),
    ("toe link length", TOE_LINK_LENGTH_M),
    ("toe link mass", TOE_LINK_MASS_KG),
    ("toe link inertia", TOE_LINK_INERTIA_KG_M2),
    ("toe link thickness", TOE_LINK_THICKNESS_M),
    ("toe stiffness", TOE_STIFFNESS_NM_PER_RAD),
    ("toe damping", TOE_DAMPING_NMS_PER_RAD),
    ("generator strength factor", STRENGTH_FACTOR),
    ("eccentric slope ratio", ECCENTRIC_SLOPE_RATIO),
    ("gravity", GRAVITY_M_S2),
    ("barbell distance from the hip", BARBELL_DISTANCE_M),
    ("barbell inertia", BARBELL_INERTIA_KG_M2),
];

impl Plausible {
    /// `Ok` when `v` lies in the range, else the rejection of `field` naming the range.
    pub fn check(&self, field: &str, v: f64) -> Result<(), Invalid> {
        // A non-finite value is the per-field checks' to report ("must be a finite number").
        if !v.is_finite() || (self.lo..=self.hi).contains(&v) {
            return Ok(());
        }
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        Err((
            field.into(),
            format!(
                "{v:?}{unit} is outside the plausible range {:?}-{:?}{unit} of {} (docs/model.md §19)",
                self.lo, self.hi, self.why
            ),
        ))
    }
}

/// A subject's magnitudes against the table (field paths relative to the subject).
pub fn subject(s: &Subject) -> Result<(), Invalid> {
    for (name, seg) in [
        ("upper_body", &s.upper_body),
        ("thighs", &s.thighs),
        ("shanks", &s.shanks),
    ] {
        SEGMENT_LENGTH_M.check(&format!("{name}.length_m"), seg.length_m)?;
        SEGMENT_MASS_KG.check(&format!("{name}.mass_kg"), seg.mass_kg)?;
        SEGMENT_INERTIA_KG_M2.check(&format!("{name}.inertia_kg_m2"), seg.inertia_kg_m2)?;
    }
    let f = &s.foot;
    SOLE_LENGTH_M.check("foot.sole_length_m", f.sole_length_m)?;
    SEGMENT_MASS_KG.check("foot.mass_kg", f.mass_kg)?;
    SEGMENT_INERTIA_KG_M2.check("foot.inertia_kg_m2", f.inertia_kg_m2)?;
    for v in f.ankle {
        FOOT_POINT_M.check("foot.ankle", v)?;
    }
    for v in f.com {
        FOOT_POINT_M.check("foot.com", v)?;
    }
    for &v in f.outline.iter().flatten() {
        FOOT_POINT_M.check("foot.outline", v)?;
    }
    let t = &s.toe;
    TOE_LINK_LENGTH_M.check("toe.link_length_m", t.link_length_m)?;
    TOE_LINK_MASS_KG.check("toe.link_mass_kg", t.link_mass_kg)?;
    TOE_LINK_INERTIA_KG_M2.check("toe.link_inertia_kg_m2", t.link_inertia_kg_m2)?;
    TOE_LINK_THICKNESS_M.check("toe.link_thickness_m", t.link_thickness_m)?;
    TOE_STIFFNESS_NM_PER_RAD.check("toe.stiffness_nm_per_rad", t.stiffness_nm_per_rad)?;
    TOE_DAMPING_NMS_PER_RAD.check("toe.damping_nms_per_rad", t.damping_nms_per_rad)?;
    let g = &s.generators;
    for j in Joint::ALL {
        STRENGTH_FACTOR.check(
            &format!("generators.strength.{}", j.name()),
            *g.strength.get(j),
        )?;
    }
    ECCENTRIC_SLOPE_RATIO.check("generators.eccentric_slope_ratio", g.eccentric_slope_ratio)
}

/// A scene's own magnitudes against the table, and the toe-off threshold against the
/// weight that the static hold puts on the plate (field paths from the scene).
pub fn scene(s: &Scene) -> Result<(), Invalid> {
    GRAVITY_M_S2.check("gravity_m_s2", s.gravity_m_s2)?;
    if let Some(b) = &s.barbell {
        BARBELL_DISTANCE_M.check("barbell.distance_from_hip_m", b.distance_from_hip_m)?;
        BARBELL_INERTIA_KG_M2.check("barbell.inertia_kg_m2", b.inertia_kg_m2)?;
    }
    toe_off_threshold(s)
}

/// The toe-off threshold must lie below the weight on the plate during the static hold
/// (the whole model's weight, body and barbell): a threshold at or above it would read the
/// hold itself as flight, and the first row of the push-off as toe-off.
pub fn toe_off_threshold(s: &Scene) -> Result<(), Invalid> {
    let weight_n = s.total_mass_kg() * s.gravity_m_s2;
    if !s.toe_off_threshold_n.is_finite() || s.toe_off_threshold_n < weight_n {
        return Ok(());
    }
    Err((
        "toe_off_threshold_n".into(),
        format!(
            "{} N is not below the {weight_n:.1} N that the static hold puts on the plate \
             (the model's weight), so the hold itself would read as flight; give a threshold \
             below it (force plates use 10-50 N)",
            s.toe_off_threshold_n
        ),
    ))
}
