//! The start posture's geometry: the segment angles and joint centres of a scene's start
//! posture with the heel at the origin and the sole flat on y = 0 (the frames of
//! `model`). Validation checks it against the ground, the static rest weighs it, and the
//! model places its bodies by it.

use std::f64::consts::{FRAC_PI_2, PI};

use crate::engine::DVec2;

use super::{Joints, Scene, Subject};

/// World positions and segment angles of the start posture.
#[derive(Debug, Clone, Copy)]
pub struct StartPose {
    /// Foot angle (0: sole flat).
    pub phi_foot: f64,
    /// Shank angle.
    pub phi_shanks: f64,
    /// Thigh angle.
    pub phi_thighs: f64,
    /// Upper-body angle.
    pub phi_upper: f64,
    /// Ankle joint centre.
    pub ankle: DVec2,
    /// Knee joint centre.
    pub knee: DVec2,
    /// Hip joint centre.
    pub hip: DVec2,
}

/// The unit vector at angle `a` (rad) from world +x.
pub fn direction(a: f64) -> DVec2 {
    DVec2::new(a.cos(), a.sin())
}

/// Places the segments for a start posture with the heel at the origin and the sole flat.
pub fn start_pose(scene: &Scene) -> StartPose {
    pose_at(&scene.subject, &scene.start_posture)
}

/// Places the segments of `s` at the joint angles `p` (rad) with the heel at the origin and
/// the sole flat: the foot, and so the ankle, stay where they are whatever the angles.
pub fn pose_at(s: &Subject, p: &Joints<f64>) -> StartPose {
    let phi_foot = 0.0;
    let phi_shanks = p.ankle + FRAC_PI_2 + phi_foot;
    let phi_thighs = PI + phi_shanks - p.knee;
    let phi_upper = p.hip - PI + phi_thighs;
    let ankle = DVec2::new(s.foot.ankle[0], s.foot.ankle[1]);
    let knee = ankle + direction(phi_shanks) * s.shanks.length_m;
    let hip = knee + direction(phi_thighs) * s.thighs.length_m;
    StartPose {
        phi_foot,
        phi_shanks,
        phi_thighs,
        phi_upper,
        ankle,
        knee,
        hip,
    }
}
