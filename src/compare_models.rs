//! The model comparison of docs/model.md §18: the same matching search (docs/model.md §10)
//! for each condition with Model B, Model B with tendons, and Model B with tendons and a
//! falling activation, all with the same method, budget and seed, and one table of the best
//! runs beside the athlete's values (docs/model.md §9).

use serde::Serialize;

use crate::analysis::{summarize, JointValues, RunSummary};
use crate::error::Result;
use crate::model::Model;
use crate::rollout::{simulate, Protocol, RolloutOptions, StopAt};
use crate::scene::{Joints, Scene, Tendon, TorqueModel, DEFAULT_FALL};
use crate::search::{self, Goal, SearchOptions};

/// One of the compared generator models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// Model B (docs/model.md §6.4) acting at the joints.
    B,
    /// Model B as the contractile component of tendons (by default
    /// [`crate::scene::DEFAULT_TENDONS`]).
    BTendons,
    /// Model B with those tendons and a falling activation searched within
    /// [`DEFAULT_FALL`]'s bounds.
    BTendonsFall,
}

impl Variant {
    /// The three, in table order.
    pub const ALL: [Variant; 3] = [Variant::B, Variant::BTendons, Variant::BTendonsFall];

    /// Label in the table.
    pub fn label(self) -> &'static str {
        match self {
            Variant::B => "B",
            Variant::BTendons => "B + tendons",
            Variant::BTendonsFall => "B + tendons + fall",
        }
    }

    /// The scene with this variant's generators: Model B, `tendons` and the default fall as
    /// the variant says (a scene's own tendons or fall are replaced, or removed).
    pub fn apply(self, scene: &Scene, tendons: Joints<Tendon>) -> Scene {
        let mut s = scene.clone();
        s.torque_model = TorqueModel::B;
        s.tendons = (self != Variant::B).then_some(tendons);
        // Variant B has none: not the subject's either.
        s.subject.tendons = None;
        s.activation.fall = (self == Variant::BTendonsFall).then_some(DEFAULT_FALL);
        s
    }
}

/// The best match of one condition with one variant.
#[derive(Debug, Clone, Serialize)]
pub struct ComparedRun {
    /// The condition (the scene's name).
    pub condition: String,
    /// The variant.
    pub variant: Variant,
    /// Best matching score (deg-equivalents, docs/model.md §10).
    pub best_score: f64,
    /// The best variables by name (s for times, levels without unit).
    pub best_variables: Vec<(String, f64)>,
    /// Evaluations the search made.
    pub evaluations: usize,
    /// Wall time of the search, s.
    pub wall_s: f64,
    /// The best run's summary (to landing).
    pub summary: RunSummary,
    /// The best run's peak joint angular velocities over the push-off, deg/s.
    pub peak_omega_deg_s: Option<JointValues>,
}

/// Runs the comparison: for each scene and each [`Variant`] (with `tendons` where it has
/// them), a matching search over the scene's `match_score` terms with `options`, then the
/// best timings to landing. `progress(condition, variant)` is called before each search,
/// `search_progress` as the search's own progress.
pub fn compare_models(
    scenes: &[Scene],
    tendons: Joints<Tendon>,
    options: &SearchOptions,
    progress: &dyn Fn(&str, Variant),
    search_progress: &(dyn Fn(usize, f64) + Sync),
) -> Result<Vec<ComparedRun>> {
    let mut out = Vec::new();
    for scene in scenes {
        search::check_targets(scene, &scene.match_score)?;
        for variant in Variant::ALL {
            progress(&scene.name, variant);
            let sc = variant.apply(scene, tendons);
            let goal = Goal::Match(sc.match_score.clone());
            let vars = search::variables(&sc, &goal, false);
            let found = search::search(&sc, &vars, &goal, options, search_progress)?;
            let best_scene = search::apply(&sc, &vars, &found.best_x);
            let best = simulate(
                &Model::build(&best_scene),
                RolloutOptions {
                    protocol: Protocol::SquatJump(StopAt::Landing),
                    ..RolloutOptions::default()
                },
            );
            let peak = summarize(&best).peak_omega_rad_s.map(|w| JointValues {
                hip: w.hip.to_degrees(),
                knee: w.knee.to_degrees(),
                ankle: w.ankle.to_degrees(),
            });
            out.push(ComparedRun {
                condition: scene.name.clone(),
                variant,
                best_score: found.best_score,
                best_variables: vars
                    .iter()
                    .zip(&found.best_x)
                    .map(|(v, x)| (v.name.clone(), *x))
                    .collect(),
                evaluations: found.evaluations,
                wall_s: found.wall_s,
                summary: summarize(&best),
                peak_omega_deg_s: peak,
            });
        }
    }
    Ok(out)
}

fn cell(v: Option<f64>, prec: usize) -> String {
    v.map_or("—".to_string(), |x| format!("{x:.prec$}"))
}

/// Peak joint angular velocities as "hip / knee / ankle" (deg/s), or a dash.
fn omega_cell(w: Option<(f64, f64, f64)>) -> String {
    w.map_or("—".to_string(), |(hip, knee, ankle)| {
        format!("{hip:.0} / {knee:.0} / {ankle:.0}")
    })
}

/// The comparison as one table (Markdown): per condition the athlete's row, then each
/// variant's best run: score, toe-off angles (deg), COM and hip vertical velocity (m/s),
/// push-off (s), peak GRF (N) and its time before toe-off (s), peak joint angular velocities
/// (deg/s).
pub fn table(scenes: &[Scene], runs: &[ComparedRun]) -> String {
    let mut t = String::from(
        "| condition | model | score | hip (deg) | knee (deg) | ankle (deg) | COM vy (m/s) \
         | hip vy (m/s) | push-off (s) | peak GRF (N) | peak before toe-off (s) \
         | peak ω hip / knee / ankle (deg/s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for scene in scenes {
        let m = &scene.targets;
        t.push_str(&format!(
            "| {} | athlete | — | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            scene.name,
            cell(m.hip_angle_deg, 1),
            cell(m.knee_angle_deg, 1),
            cell(m.ankle_angle_deg, 1),
            cell(m.com_vy_m_s, 3),
            cell(m.hip_vy_m_s, 3),
            cell(m.propulsive_s, 3),
            cell(m.peak_grf_n, 0),
            cell(m.peak_grf_before_toe_off_s, 3),
            omega_cell(m.peak_omega_deg_s.map(|w| (w.hip, w.knee, w.ankle))),
        ));
        for r in runs.iter().filter(|r| r.condition == scene.name) {
            let s = &r.summary;
            let a = s.angles_toe_off_rad;
            t.push_str(&format!(
                "| {} | {} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                scene.name,
                r.variant.label(),
                r.best_score,
                cell(a.map(|a| a.hip.to_degrees()), 1),
                cell(a.map(|a| a.knee.to_degrees()), 1),
                cell(a.map(|a| a.ankle.to_degrees()), 1),
                cell(s.com_vy_toe_off_m_s, 3),
                cell(s.hip_vy_toe_off_m_s, 3),
                cell(s.propulsive_time_s, 3),
                cell(s.peak_grf_n, 0),
                cell(s.time_of_peak_grf_before_toe_off_s, 3),
                omega_cell(r.peak_omega_deg_s.map(|w| (w.hip, w.knee, w.ankle))),
            ));
        }
    }
    t
}
