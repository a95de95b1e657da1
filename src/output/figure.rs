//! The stick figure's data for the report's animation: the model's geometry (in its bodies'
//! frames) and the recorded body poses and ground reaction at regularly spaced frames.

use serde::Serialize;

use crate::output::charts::toe_off_time;
use crate::rollout::RolloutResult;
use crate::scene::Scene;

/// Most frames of an animation (the record is thinned by a regular stride).
pub const MAX_FRAMES: usize = 400;

/// Rounds to 0.1 mm / 0.1 mrad / 0.1 mN-ish: keeps the page small.
fn r4(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

/// Geometry and frames of one run's stick figure. Lengths m, angles rad, forces N.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    /// Which run (legend label).
    pub label: String,
    /// Shoe outline in the foot frame (heel at the origin, sole along +x).
    pub foot_outline: Vec<[f64; 2]>,
    /// Heel to ball along the sole.
    pub sole_length_m: f64,
    /// Ankle joint centre in the foot frame.
    pub ankle: [f64; 2],
    /// Shank length (ankle to knee).
    pub shanks_m: f64,
    /// Thigh length (knee to hip).
    pub thighs_m: f64,
    /// Upper-body length (hip to vertex).
    pub upper_m: f64,
    /// Length of one toe link.
    pub toe_link_m: f64,
    /// Number of toe links.
    pub toe_links: usize,
    /// Barbell centre on the upper-body axis from the hip (`None`: no barbell).
    pub barbell_from_hip_m: Option<f64>,
    /// Radius of the weight plates drawn on the bar (`None`: no barbell).
    pub plate_radius_m: Option<f64>,
    /// Body weight plus load, N (scales the GRF arrow).
    pub weight_n: f64,
    /// Frame index of toe-off.
    pub toe_off_frame: Option<usize>,
    /// Time of each frame relative to toe-off, s.
    pub t: Vec<f64>,
    /// Per frame: foot, shanks, thighs, upper body as x, y, angle (12 numbers).
    pub segments: Vec<f64>,
    /// Per frame: each toe link's x, y, angle (3 per link).
    pub toe: Vec<f64>,
    /// Per frame: height of the force plate's top.
    pub plate_top_y: Vec<f64>,
    /// Per frame: GRF x, GRF y and the centre of pressure x (`null`: nothing presses).
    pub grf: Vec<Option<f64>>,
}

/// The radius of the plates drawn for a barbell of `mass_kg` (the rule of
/// `Barbell::for_load`: a 2.5 cm bar alone under 20 kg, then plates of 8 to 17 cm).
pub fn plate_radius_m(mass_kg: f64) -> f64 {
    if mass_kg < 20.0 {
        0.025
    } else {
        0.08 + ((mass_kg - 25.0) / 25.0).clamp(0.0, 1.0) * 0.09
    }
}

/// The stick figure of a run, or `None` if its poses were not recorded.
pub fn figure(label: &str, scene: &Scene, r: &RolloutResult) -> Option<Figure> {
    if r.poses.is_empty() || r.poses.len() != r.record.len() {
        return None;
    }
    let s = &scene.subject;
    let n = r.record.len();
    let stride = n.div_ceil(MAX_FRAMES).max(1);
    let mut rows: Vec<usize> = (0..n).step_by(stride).collect();
    if let Some(i) = r.toe_off {
        if let Err(at) = rows.binary_search(&i) {
            rows.insert(at, i);
        }
    }
    let t0 = toe_off_time(r);
    let mut f = Figure {
        label: label.to_string(),
        foot_outline: s.foot.outline.clone(),
        sole_length_m: s.foot.sole_length_m,
        ankle: s.foot.ankle,
        shanks_m: s.shanks.length_m,
        thighs_m: s.thighs.length_m,
        upper_m: s.upper_body.length_m,
        toe_link_m: s.toe.link_length_m,
        toe_links: s.toe.links,
        barbell_from_hip_m: scene.barbell.map(|b| b.distance_from_hip_m),
        plate_radius_m: scene.barbell.map(|b| plate_radius_m(b.mass_kg)),
        weight_n: r.total_mass_kg * r.gravity_m_s2,
        toe_off_frame: r.toe_off.and_then(|i| rows.iter().position(|&k| k == i)),
        t: Vec::with_capacity(rows.len()),
        segments: Vec::with_capacity(rows.len() * 12),
        toe: Vec::with_capacity(rows.len() * 3 * s.toe.links),
        plate_top_y: Vec::with_capacity(rows.len()),
        grf: Vec::with_capacity(rows.len() * 3),
    };
    for &i in &rows {
        let (p, smp) = (&r.poses[i], &r.record[i]);
        f.t.push(r4(smp.t - t0));
        for seg in &p.segments {
            f.segments.extend(seg.iter().map(|&v| r4(v as f64)));
        }
        for link in &p.toe[..(p.toe_links as usize).min(s.toe.links)] {
            f.toe.extend(link.iter().map(|&v| r4(v as f64)));
        }
        f.plate_top_y.push(r4(p.plate_top_y as f64));
        f.grf
            .extend([Some(smp.grf_x), Some(smp.grf_y), smp.cop_x].map(|v| v.map(r4)));
    }
    Some(f)
}
