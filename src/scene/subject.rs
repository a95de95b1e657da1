//! The subject: segments, foot, toe, torque-generator parameters and the barbell.

use super::*;

/// A value for each of the three actuated joints.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joints<T> {
    /// Hip (extensors).
    pub hip: T,
    /// Knee (extensors).
    pub knee: T,
    /// Ankle (plantar flexors).
    pub ankle: T,
}

impl<T> Joints<T> {
    /// The three values in the order hip, knee, ankle.
    pub fn as_array(&self) -> [&T; 3] {
        [&self.hip, &self.knee, &self.ankle]
    }
    /// Builds from a function of the joint.
    pub fn from_fn(mut f: impl FnMut(Joint) -> T) -> Self {
        Joints {
            hip: f(Joint::Hip),
            knee: f(Joint::Knee),
            ankle: f(Joint::Ankle),
        }
    }
    /// The value for one joint.
    pub fn get(&self, j: Joint) -> &T {
        match j {
            Joint::Hip => &self.hip,
            Joint::Knee => &self.knee,
            Joint::Ankle => &self.ankle,
        }
    }
}

/// One of the three actuated joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Joint {
    /// Hip.
    Hip,
    /// Knee.
    Knee,
    /// Ankle.
    Ankle,
}

impl Joint {
    /// Hip, knee, ankle.
    pub const ALL: [Joint; 3] = [Joint::Hip, Joint::Knee, Joint::Ankle];
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Joint::Hip => "hip",
            Joint::Knee => "knee",
            Joint::Ankle => "ankle",
        }
    }
}

/// A long rigid segment (upper body, thighs, shanks).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// Length between its two joint centres (upper body: hip to vertex).
    pub length_m: f64,
    /// Mass (both legs lumped for thighs and shanks).
    pub mass_kg: f64,
    /// Distance of the centre of mass from the segment's lower joint (hip for the upper body,
    /// knee for the thighs, ankle for the shanks), along the segment axis.
    pub com_from_lower_joint_m: f64,
    /// Moment of inertia about the centre of mass.
    pub inertia_kg_m2: f64,
}

/// The rigid foot polygon (heel to ball), in its own frame: heel at (0, 0), sole along +x.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Foot {
    /// Heel to ball of the foot along the sole.
    pub sole_length_m: f64,
    /// Mass of the foot polygon (both feet with shoes).
    pub mass_kg: f64,
    /// Moment of inertia about its centre of mass.
    pub inertia_kg_m2: f64,
    /// Ankle joint centre in the foot frame.
    pub ankle: [f64; 2],
    /// Centre of mass in the foot frame.
    pub com: [f64; 2],
    /// Contact outline of the shoe (convex, counter-clockwise) in the foot frame; it must
    /// contain the sole line from (0, 0) to (sole_length_m, 0) and nothing below it.
    pub outline: Vec<[f64; 2]>,
}

/// The flexible toe ("flexbeam"): a chain of rigid links from the ball to the shoe tip.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Toe {
    /// Number of links.
    pub links: usize,
    /// Length of one link.
    pub link_length_m: f64,
    /// Mass of one link.
    pub link_mass_kg: f64,
    /// Moment of inertia of one link about its centre of mass.
    pub link_inertia_kg_m2: f64,
    /// Thickness of a link's contact box (it lies on the sole line, above it).
    pub link_thickness_m: f64,
    /// Rotational stiffness of every toe joint, N m/rad.
    pub stiffness_nm_per_rad: f64,
    /// Rotational damping of every toe joint, N m s/rad.
    pub damping_nms_per_rad: f64,
}

/// Model A torque generator of one leg (docs/model.md §6.4): concentric hyperbola times a quadratic
/// torque-angle factor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelAParams {
    /// Curvature of the torque-angle parabola, 1/rad^2.
    pub k2: f64,
    /// Optimal joint angle, rad (docs/model.md §1 conventions).
    pub theta_opt: f64,
    /// Isometric torque, N m.
    pub t0: f64,
    /// Concentric asymptote, rad/s.
    pub omega_c: f64,
    /// Velocity of zero torque, rad/s.
    pub omega_max: f64,
}

/// Model B torque generator of one leg (docs/model.md §6.4): Yeadon's 4-parameter torque-velocity
/// function, differential activation and a quadratic torque-angle factor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelBParams {
    /// Lowest differential activation (eccentric side).
    pub a_min: f64,
    /// Centre of the differential-activation sigmoid, rad/s.
    pub omega_1: f64,
    /// Width of the sigmoid, rad/s.
    pub m: f64,
    /// Curvature of the torque-angle parabola, 1/rad^2.
    pub k2: f64,
    /// Optimal joint angle, rad.
    pub theta_opt: f64,
    /// Isometric torque, N m.
    pub t0: f64,
    /// Maximal eccentric torque, N m.
    pub tmax: f64,
    /// Concentric asymptote, rad/s.
    pub omega_c: f64,
    /// Velocity of zero torque, rad/s.
    pub omega_max: f64,
}

/// The torque generators of a subject (one leg; doubled in the model).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Generators {
    /// Model A parameters.
    pub model_a: Joints<ModelAParams>,
    /// Model B parameters.
    pub model_b: Joints<ModelBParams>,
    /// Strength factors S (docs/model.md §6.5).
    pub strength: Joints<f64>,
    /// Ratio k of eccentric to concentric slope at omega = 0 (docs/model.md §6.2).
    pub eccentric_slope_ratio: f64,
    /// Legs lumped into one model leg (2 in docs/model.md §6.1).
    pub legs: f64,
}

/// A subject: body segments, foot, toe and torque generators.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Subject {
    /// Who this is.
    pub name: String,
    /// Head, trunk and arms, hip to vertex.
    pub upper_body: Segment,
    /// Both thighs, knee to hip.
    pub thighs: Segment,
    /// Both shanks, ankle to knee.
    pub shanks: Segment,
    /// Both feet with shoes, heel to ball.
    pub foot: Foot,
    /// The toes, ball to shoe tip.
    pub toe: Toe,
    /// Torque generators.
    pub generators: Generators,
    /// Radius of the capsules that give the shanks, thighs and upper body their contact with
    /// the ground (docs/model.md §3.6), m; 0.05 when a subject file leaves it out.
    #[serde(default = "default_segment_radius_m")]
    pub segment_radius_m: f64,
    /// The heel pad and the shoe as a Hunt–Crossley contact, the parameters of the
    /// `HuntCrossley` contact setting (docs/model.md §3.7); a subject file that leaves it out
    /// gets [`FootContact::default`], the values measured for heel pad and shoe.
    #[serde(default)]
    pub foot_contact: FootContact,
    /// A series elastic tendon per generator (docs/model.md §18.1), the athlete's like his
    /// sole; `None` (the default): the generators act at the joints directly. A scene's own
    /// `tendons` replace these ([`crate::scene::Scene::tendons`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tendons: Option<Joints<crate::scene::Tendon>>,
}

/// The Hunt–Crossley contact of the sole on the plate (docs/model.md §3.7): at each contact
/// site a normal force k δ^n (1 + 3/2 c δ̇), never pulling, with δ the site's penetration
/// into the plate and δ̇ its rate. The sites are the foot polygon's corners (heel and ball
/// on the sole) and each toe link's distal sole corner; both feet are lumped, as in the rest
/// of the model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootContact {
    /// Stiffness k of each corner of the foot polygon (heel pad and shoe under the heel, and
    /// under the ball), N/m^n.
    pub stiffness: f64,
    /// Stiffness k of each toe link's site (the toes and the shoe's toe box), N/m^n.
    pub toe_stiffness: f64,
    /// Exponent n of the penetration (1.5: Hertz's contact of a sphere on a plane; 1: a
    /// linear spring).
    pub exponent: f64,
    /// Dissipation c, s/m: the damping force is 3/2 c δ̇ times the elastic force.
    pub dissipation_s_per_m: f64,
    /// Shear stiffness of the sole's grip at each corner of the foot polygon, N/m: a
    /// stiction spring from where the corner touched down, critically damped, capped at the
    /// scene's friction coefficient times the normal force (then it slides).
    pub shear_stiffness_n_per_m: f64,
    /// Where searches and calibration may move them.
    pub bounds: FootContactBounds,
}

/// Bounds of the foot contact's parameters for searches (low, high), in their units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootContactBounds {
    /// Of [`FootContact::stiffness`], N/m^n.
    pub stiffness: (f64, f64),
    /// Of [`FootContact::toe_stiffness`], N/m^n.
    pub toe_stiffness: (f64, f64),
    /// Of [`FootContact::dissipation_s_per_m`], s/m.
    pub dissipation_s_per_m: (f64, f64),
}

impl Default for FootContact {
    /// Heel pad and athletic shoe in series (docs/model.md §3.7).
    fn default() -> FootContact {
        FootContact {
            stiffness: 1.0e6,
            toe_stiffness: 1.5e5,
            exponent: 1.5,
            dissipation_s_per_m: 1.0,
            shear_stiffness_n_per_m: 1.0e5,
            bounds: FootContactBounds {
                stiffness: (1.5e5, 1.0e7),
                toe_stiffness: (2.0e4, 1.0e6),
                dissipation_s_per_m: (0.0, 3.0),
            },
        }
    }
}

/// The segment capsules' radius of a subject file that gives none, m.
pub const DEFAULT_SEGMENT_RADIUS_M: f64 = 0.05;

fn default_segment_radius_m() -> f64 {
    DEFAULT_SEGMENT_RADIUS_M
}

/// Where a scene's subject comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SubjectSource {
    /// A subject file, relative to the scene file.
    File(String),
    /// The subject written out in the scene.
    Inline(Box<Subject>),
}

/// A barbell on the shoulders, rigidly attached to the upper body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Barbell {
    /// Extra load (bar plus plates).
    pub mass_kg: f64,
    /// Moment of inertia about its own centre of mass.
    pub inertia_kg_m2: f64,
    /// Position of its centre of mass on the upper-body axis, measured from the hip.
    pub distance_from_hip_m: f64,
}

/// Mass of the bar without plates, kg (docs/model.md §4).
const BAR_MASS_KG: f64 = 20.0;
/// Radius of the bar, m.
const BAR_RADIUS_M: f64 = 0.025;

/// Radius of the plates that make up `plates_kg` on a bar: linear from 0.08 m (5 kg) to
/// 0.17 m (30 kg), clamped outside.
fn plate_radius_m(plates_kg: f64) -> f64 {
    let s = ((plates_kg - 5.0) / 25.0).clamp(0.0, 1.0);
    0.08 + s * (0.17 - 0.08)
}

impl Barbell {
    /// Radius of the disc that gives the barbell its contact with the ground (docs/model.md
    /// §3.6): its plates' radius by the model of [`Barbell::for_load`], the bar's own under
    /// 20 kg, m.
    pub fn disc_radius_m(&self) -> f64 {
        if self.mass_kg < BAR_MASS_KG {
            BAR_RADIUS_M
        } else {
            plate_radius_m(self.mass_kg - BAR_MASS_KG)
        }
    }

    /// The barbell of docs/model.md §4 and §15 for an extra load (kg): a bar alone under 20 kg, then a
    /// 20 kg bar plus plates whose radius grows linearly from 0.08 m (5 kg) to 0.17 m (30 kg).
    /// Returns `None` for no load.
    pub fn for_load(load_kg: f64, distance_from_hip_m: f64) -> Option<Barbell> {
        if load_kg <= 0.0 {
            return None;
        }
        let inertia = if load_kg < BAR_MASS_KG {
            0.5 * load_kg * BAR_RADIUS_M * BAR_RADIUS_M
        } else {
            let plates = load_kg - BAR_MASS_KG;
            let r = plate_radius_m(plates);
            0.5 * BAR_MASS_KG * BAR_RADIUS_M * BAR_RADIUS_M + 0.5 * plates * r * r
        };
        Some(Barbell {
            mass_kg: load_kg,
            inertia_kg_m2: inertia,
            distance_from_hip_m,
        })
    }
}
