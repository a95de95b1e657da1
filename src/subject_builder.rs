//! Building a subject from anthropometrics (docs/model.md §15): segment masses from Chandler's
//! regressions on body weight, centres of mass, cadaver moments of inertia summed over the
//! parts of each segment and doubled for the lumped legs (docs/model.md §2), and the foot and
//! toe laid out like the shipped subject's (docs/model.md §3).

use serde::Serialize;

use crate::error::{Error, Result};
use crate::scene::{Foot, Segment, Subject, Toe};

/// Gravity used to turn the regressions' weights (N) into masses (kg), m/s^2 (docs/model.md §1).
pub const G: f64 = 9.807;

/// Body weight of the shipped athlete, N (docs/model.md §2).
pub const ATHLETE_BODY_WEIGHT_N: f64 = 606.13;

/// One row of Chandler's regressions: weight = `slope` bw + `offset` (N), the centre of mass at
/// `com_fraction` of the length from the proximal end, and the cadaver mean moment of inertia
/// about the centre of mass (somersault axis, one segment, kg m^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Regression {
    /// Multiplies body weight.
    pub slope: f64,
    /// Added, N.
    pub offset: f64,
    /// Centre of mass as a fraction of the length from the proximal end.
    pub com_fraction: f64,
    /// Cadaver mean moment of inertia, kg m^2.
    pub inertia_kg_m2: f64,
}

impl Regression {
    /// The segment's weight for a body weight, N.
    pub fn weight_n(&self, bw_n: f64) -> f64 {
        self.slope * bw_n + self.offset
    }
}

/// Head (COM from the vertex).
pub const HEAD: Regression = Regression {
    slope: 0.032,
    offset: 18.70,
    com_fraction: 0.663,
    inertia_kg_m2: 0.0164,
};
/// Trunk (COM from C1).
pub const TRUNK: Regression = Regression {
    slope: 0.532,
    offset: -6.93,
    com_fraction: 0.522,
    inertia_kg_m2: 1.0876,
};
/// Upper arm (COM from the shoulder).
pub const UPPER_ARM: Regression = Regression {
    slope: 0.022,
    offset: 4.76,
    com_fraction: 0.507,
    inertia_kg_m2: 0.0133,
};
/// Forearm (COM from the elbow).
pub const FOREARM: Regression = Regression {
    slope: 0.013,
    offset: 2.41,
    com_fraction: 0.417,
    inertia_kg_m2: 0.0065,
};
/// Hand (COM from the wrist).
pub const HAND: Regression = Regression {
    slope: 0.005,
    offset: 0.75,
    com_fraction: 0.515,
    inertia_kg_m2: 0.0008,
};
/// Thigh (COM from the hip).
pub const THIGH: Regression = Regression {
    slope: 0.127,
    offset: -14.82,
    com_fraction: 0.398,
    inertia_kg_m2: 0.1157,
};
/// Shank (COM from the knee).
pub const SHANK: Regression = Regression {
    slope: 0.044,
    offset: -1.75,
    com_fraction: 0.413,
    inertia_kg_m2: 0.0392,
};
/// Foot (COM from the heel).
pub const FOOT: Regression = Regression {
    slope: 0.009,
    offset: 2.48,
    com_fraction: 0.40,
    inertia_kg_m2: 0.003,
};

/// Segment lengths from the markers (m): hip to vertex, knee to hip, ankle to knee, heel to
/// shoe tip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Lengths {
    /// Upper body, greater trochanter to vertex.
    pub upper_body: f64,
    /// Thigh, knee to greater trochanter.
    pub thigh: f64,
    /// Shank, lateral malleolus to knee.
    pub shank: f64,
    /// Foot with shoe, heel to toe tip.
    pub foot: f64,
}

/// Where the segments' centres of mass go.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ComRule {
    /// Chandler's fractions for thigh (39.8 % from the hip) and shank (41.3 % from the knee);
    /// the upper body at the shipped subject's 0.35/0.86 of its length from the hip (the
    /// regressions give the parts' COMs but not where head, trunk and arms sit on the fused
    /// segment).
    Chandler,
    /// The shipped subject's fractions for all three (the source's model: thigh 0.01 m and
    /// shank 0.01 m from their centres, docs/model.md §2), as fractions of the length.
    Source,
}

/// Everything measured on a new subject.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Anthropometrics {
    /// Body weight, N (body mass times [`G`]).
    pub body_weight_n: f64,
    /// Segment lengths, m.
    pub lengths: Lengths,
    /// Mass of the pair of shoes, kg (the shipped subject wears 0.70 kg).
    pub shoe_mass_kg: f64,
    /// Centre-of-mass rule.
    pub com_rule: ComRule,
    /// Scale each part's cadaver inertia by (its mass / the athlete's) (length / the
    /// athlete's)^2 instead of using the cadaver means as they are.
    pub scale_inertias: bool,
}

/// The shipped athlete's segment lengths (docs/model.md §2), the reference of the scaled
/// inertias and of the source COM rule.
pub const ATHLETE_LENGTHS: Lengths = Lengths {
    upper_body: 0.86,
    thigh: 0.39,
    shank: 0.42,
    foot: 0.25,
};

/// Centre of mass of the upper body from the hip, as a fraction of its length (0.35/0.86).
pub const UPPER_BODY_COM_FRACTION: f64 = 0.35 / 0.86;

/// The source's thigh and shank COMs from the lower joint as fractions of the length.
const SOURCE_THIGH_COM: f64 = 0.205 / 0.39;
const SOURCE_SHANK_COM: f64 = 0.22 / 0.42;

/// A value rounded to 6 significant digits (for tidy subject files).
fn tidy(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let digits = 5 - v.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits);
    (v * scale).round() / scale
}

/// Segment masses of a body weight (kg): upper body (head, trunk, two arms), both thighs,
/// both shanks and both bare feet.
pub fn masses_kg(bw_n: f64) -> [f64; 4] {
    let arm = UPPER_ARM.weight_n(bw_n) + FOREARM.weight_n(bw_n) + HAND.weight_n(bw_n);
    [
        (HEAD.weight_n(bw_n) + TRUNK.weight_n(bw_n) + 2.0 * arm) / G,
        2.0 * THIGH.weight_n(bw_n) / G,
        2.0 * SHANK.weight_n(bw_n) / G,
        2.0 * FOOT.weight_n(bw_n) / G,
    ]
}

/// A part's inertia, scaled to the subject if asked.
fn inertia(r: &Regression, a: &Anthropometrics, length: f64, ref_length: f64) -> f64 {
    if !a.scale_inertias {
        return r.inertia_kg_m2;
    }
    let ratio_m = r.weight_n(a.body_weight_n) / r.weight_n(ATHLETE_BODY_WEIGHT_N);
    r.inertia_kg_m2 * ratio_m * (length / ref_length).powi(2)
}

/// Parses `upper_body=0.86,thigh=0.39,shank=0.42,foot=0.25` (all four, any order), m.
pub fn parse_lengths(text: &str) -> Result<Lengths> {
    let pairs = crate::fit::parse_assignments(&[text.to_string()], "--lengths")?;
    let get = |name: &str| -> Result<f64> {
        let mut found = pairs.iter().filter(|(n, _)| n == name);
        match (found.next(), found.next()) {
            (Some((_, v)), None) => Ok(*v),
            (None, _) => Err(Error::Override {
                what: format!("--lengths {text}"),
                message: format!("no `{name}=` (give upper_body, thigh, shank and foot, in m)"),
            }),
            (Some(_), Some(_)) => Err(Error::Override {
                what: format!("--lengths {text}"),
                message: format!("`{name}` given twice"),
            }),
        }
    };
    if let Some((n, _)) = pairs
        .iter()
        .find(|(n, _)| !["upper_body", "thigh", "shank", "foot"].contains(&n.as_str()))
    {
        return Err(Error::Override {
            what: format!("--lengths {text}"),
            message: format!(
                "unknown segment `{n}` (the segments are upper_body, thigh, shank, foot)"
            ),
        });
    }
    Ok(Lengths {
        upper_body: get("upper_body")?,
        thigh: get("thigh")?,
        shank: get("shank")?,
        foot: get("foot")?,
    })
}

/// Checks the measurements; the error names the option at fault.
fn check(a: &Anthropometrics) -> Result<()> {
    let bad = |what: &str, v: f64| Error::Override {
        what: what.into(),
        message: format!("must be a finite number > 0, got {v}"),
    };
    let l = &a.lengths;
    for (name, v) in [
        ("--body-mass", a.body_weight_n),
        ("--lengths upper_body", l.upper_body),
        ("--lengths thigh", l.thigh),
        ("--lengths shank", l.shank),
        ("--lengths foot", l.foot),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(name, v));
        }
    }
    if !(a.shoe_mass_kg.is_finite() && a.shoe_mass_kg >= 0.0) {
        return Err(Error::Override {
            what: "--shoe-mass".into(),
            message: format!("must be a finite number >= 0, got {}", a.shoe_mass_kg),
        });
    }
    if masses_kg(a.body_weight_n).iter().any(|m| *m <= 0.0) {
        return Err(Error::Override {
            what: "--body-mass".into(),
            message: "too small for the regressions (a segment mass comes out <= 0)".into(),
        });
    }
    Ok(())
}

/// Builds a subject: segments from the measurements, the foot and toe from `template`'s
/// layout scaled to the foot length, and `template`'s torque generators.
///
/// Foot rule: the feet with shoes weigh the two bare feet of the regression plus the shoes;
/// the toe links take the template's share of that mass (0.25 of 2.32 kg for the shipped
/// subject, so the athlete with 0.70 kg shoes gets back its 2.07 kg polygon and five 0.05 kg
/// links) and the polygon the rest. The polygon's inertia is the two cadaver feet (0.006
/// kg m^2); the outline, ankle, COM, sole and link lengths scale with the foot length.
pub fn build(a: &Anthropometrics, template: &Subject, name: &str) -> Result<Subject> {
    check(a)?;
    let bw = a.body_weight_n;
    let l = &a.lengths;
    let r = &ATHLETE_LENGTHS;
    let [m_ub, m_th, m_sh, m_ft] = masses_kg(bw);
    let i_ub = inertia(&HEAD, a, l.upper_body, r.upper_body)
        + inertia(&TRUNK, a, l.upper_body, r.upper_body)
        + 2.0
            * (inertia(&UPPER_ARM, a, l.upper_body, r.upper_body)
                + inertia(&FOREARM, a, l.upper_body, r.upper_body)
                + inertia(&HAND, a, l.upper_body, r.upper_body));
    let i_th = 2.0 * inertia(&THIGH, a, l.thigh, r.thigh);
    let i_sh = 2.0 * inertia(&SHANK, a, l.shank, r.shank);
    let i_ft = 2.0 * inertia(&FOOT, a, l.foot, r.foot);
    let (f_th, f_sh) = match a.com_rule {
        ComRule::Chandler => (1.0 - THIGH.com_fraction, 1.0 - SHANK.com_fraction),
        ComRule::Source => (SOURCE_THIGH_COM, SOURCE_SHANK_COM),
    };
    let seg = |length: f64, mass: f64, com: f64, i: f64| Segment {
        length_m: tidy(length),
        mass_kg: tidy(mass),
        com_from_lower_joint_m: tidy(com * length),
        inertia_kg_m2: tidy(i),
    };
    let tf = &template.foot;
    let tt = &template.toe;
    let t_len = tf.sole_length_m + tt.links as f64 * tt.link_length_m;
    let s = l.foot / t_len;
    let feet = m_ft + a.shoe_mass_kg;
    let t_toe = tt.links as f64 * tt.link_mass_kg;
    let toe_share = t_toe / (tf.mass_kg + t_toe);
    let link_mass = toe_share * feet / tt.links as f64;
    let link_length = tt.link_length_m * s;
    let sc = |p: [f64; 2]| [tidy(p[0] * s), tidy(p[1] * s)];
    let mut subject = Subject {
        name: name.to_string(),
        upper_body: seg(l.upper_body, m_ub, UPPER_BODY_COM_FRACTION, i_ub),
        thighs: seg(l.thigh, m_th, f_th, i_th),
        shanks: seg(l.shank, m_sh, f_sh, i_sh),
        foot: Foot {
            sole_length_m: tidy(tf.sole_length_m * s),
            mass_kg: tidy(feet - link_mass * tt.links as f64),
            inertia_kg_m2: tidy(i_ft),
            ankle: sc(tf.ankle),
            com: sc(tf.com),
            outline: tf.outline.iter().map(|p| sc(*p)).collect(),
        },
        toe: Toe {
            links: tt.links,
            link_length_m: tidy(link_length),
            link_mass_kg: tidy(link_mass),
            link_inertia_kg_m2: tidy(link_mass * link_length * link_length / 12.0),
            link_thickness_m: tidy(tt.link_thickness_m * s),
            ..tt.clone()
        },
        generators: template.generators.clone(),
        segment_radius_m: tidy(template.segment_radius_m * s),
        tendons: template.tendons,
        foot_contact: template.foot_contact,
    };
    // The sole's heel and ball must stay exactly on the outline after rounding.
    let ball = subject.foot.sole_length_m;
    for p in &mut subject.foot.outline {
        if (p[0] - ball).abs() < 1e-6 && p[1].abs() < 1e-12 {
            p[0] = ball;
        }
    }
    crate::scene::validate_subject(&subject)
        .map_err(|(field, message)| Error::InvalidSubject { field, message })?;
    Ok(subject)
}

/// The subject as a RON subject file, headed by comments giving the measurements and rules.
pub fn to_ron(subject: &Subject, a: &Anthropometrics, generators_from: &str) -> Result<String> {
    let body = ron::ser::to_string_pretty(subject, ron::ser::PrettyConfig::default())
        .map_err(|e| Error::internal(format!("subject as RON: {e}")))?;
    let l = &a.lengths;
    Ok(format!(
        "// Built by `squatjump subject` (docs/model.md §15): body weight {:.2} N ({:.2} kg),\n\
         // lengths upper_body {} m, thigh {} m, shank {} m, foot {} m, shoes {} kg;\n\
         // Chandler's regressions, COM rule {:?}, cadaver inertias {}, doubled for the legs\n\
         // (docs/model.md §2); foot and toe laid out like the shipped subject's, scaled to the\n\
         // foot length (docs/model.md §3). Generators from {generators_from}.\n\
         // All SI: m, kg, kg m^2, rad, rad/s, N m.\n{body}\n",
        a.body_weight_n,
        a.body_weight_n / G,
        l.upper_body,
        l.thigh,
        l.shank,
        l.foot,
        a.shoe_mass_kg,
        a.com_rule,
        if a.scale_inertias {
            "scaled by mass and length squared"
        } else {
            "as the means"
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn athlete_masses_from_body_weight() {
        let [ub, th, sh, ft] = masses_kg(ATHLETE_BODY_WEIGHT_N);
        assert!((ub - 42.62).abs() < 0.01, "{ub}");
        assert!((th - 12.67).abs() < 0.01, "{th}");
        assert!((sh - 5.08).abs() < 0.01, "{sh}");
        // The bare feet of the regression: 1.62 kg (docs/model.md §2).
        assert!((ft - 1.62).abs() < 0.01, "{ft}");
    }

    #[test]
    fn tidy_keeps_six_significant_digits() {
        assert_eq!(tidy(12.676543), 12.6765);
        assert_eq!(tidy(4.16666667e-7), 4.16667e-7);
        assert_eq!(tidy(-0.0150000001), -0.015);
    }
}
