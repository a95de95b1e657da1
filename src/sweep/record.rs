//! What a sweep point's result holds: the keys `record` may name, and the columns recorded
//! when the sweep file names none.

use super::file::Action;
use crate::search::{ProfileReport, SearchReport};

/// The top-level result keys each action can record (what `record` may start with).
pub fn result_keys(action: &Action) -> &'static [&'static str] {
    const RUN: &[&str] = &[
        "outcome",
        "landing",
        "activation_clock",
        "hold_s",
        "jump_height_m",
        "com_vy_toe_off_m_s",
        "toe_off_time_s",
        "angles_toe_off_rad",
        "hip_vy_toe_off_m_s",
        "barbell_vy_toe_off_m_s",
        "propulsive_time_s",
        "peak_grf_n",
        "time_of_peak_grf_before_toe_off_s",
        "grf_rmse_n",
        "peak_torque_nm",
        "peak_power_w",
        "peak_omega_rad_s",
        "limit_violations",
        "total_mass_kg",
        "steps",
        "diverged_at",
        "measured_as",
        "flight_time_s",
        "flight_height_m",
    ];
    const SEARCH: &[&str] = &SearchReport::POINT_KEYS;
    const LOADS: &[&str] = &[
        "points",
        "b0_m",
        "b1_m_per_kg",
        "se_b0",
        "se_b1",
        "t_b0",
        "t_b1",
        "ci_b0_m",
        "ci_b1_m_per_kg",
        "t_975",
        "r2",
        "residuals_m",
        "fit_loads_kg",
        "zero_height_load_kg",
        "zero_height_load_se_kg",
        "zero_height_load_ci_kg",
        "no_takeoff_loads",
        "messages",
        "method",
        "seed",
        "budget",
    ];
    const PROFILE: &[&str] = &ProfileReport::POINT_KEYS;
    const ONE_REP_MAX: &[&str] = &[
        "one_rep_max_kg",
        "timings",
        "final_angles_rad",
        "failed_kg",
        "lifted",
        "failed",
        "standing",
        "bounds",
        "standing_rise_m",
        "static_ceiling_kg",
        "start_posture_deg",
        "static_ceiling",
        "best_half_squat_ceiling",
        "arrival",
        "method",
        "seed",
        "messages",
        "interrupted",
    ];
    match action {
        Action::Run { .. } => RUN,
        Action::Match { .. } | Action::Optimize { .. } => SEARCH,
        Action::Loads { .. } => LOADS,
        Action::OneRepMax { .. } => ONE_REP_MAX,
        Action::Profile { .. } => PROFILE,
    }
}

/// The columns recorded when the sweep file names none.
pub fn default_record(action: &Action) -> Vec<String> {
    let v: &[&str] = match action {
        Action::Run { .. } => &[
            "outcome",
            "jump_height_m",
            "toe_off_time_s",
            "com_vy_toe_off_m_s",
            "peak_grf_n",
            "propulsive_time_s",
        ],
        Action::Match { .. } => &[
            "best_score",
            "jump_height_m",
            "best_variables",
            "evaluations",
        ],
        Action::Optimize { .. } => &[
            "best_score",
            "jump_height_m",
            "best_variables",
            "evaluations",
        ],
        Action::Loads { .. } => &["b0_m", "b1_m_per_kg", "r2", "zero_height_load_kg"],
        Action::OneRepMax { .. } => &[
            "one_rep_max_kg",
            "failed_kg",
            "static_ceiling_kg",
            "static_ceiling.start.limiting_joint",
            "start_posture_deg",
        ],
        Action::Profile { .. } => &["best_score", "intervals"],
    };
    v.iter().map(|s| s.to_string()).collect()
}
