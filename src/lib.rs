//! squatjump: a subject-specific, torque-driven planar squat-jump simulator on rapier2d.
//!
//! The model (an athlete's hip, knee and ankle torque generators driving four rigid segments,
//! a foot that rolls onto a springy five-link toe, a force plate) is documented in
//! `docs/model.md`, whose numbered sections the doc comments cite as "docs/model.md §n". All
//! quantities are SI (m, kg, s, rad, N, N m, W); angles follow docs/model.md §1.
//!
//! The pipeline, one module per stage:
//! [`scene`] (parse, validate) → [`model`] (build the rapier world) → [`actuators`] (torque
//! surfaces, activation) → [`rollout`] (step, record, toe-off) → [`analysis`] (metrics) →
//! [`search`] (matching, optimisation) → [`output`] (CSV, JSON, human summary).
//!
//! # Quick start: load a scene and step it
//!
//! Load a shipped scene, build its model, and step a [`Rollout`] one time step at a time,
//! reading the joint angles, the vertical ground reaction force and the velocity of the
//! centre of mass as it goes, until toe-off. The toe-off time and jump height found this way
//! are exactly those of `squatjump run` ([`simulate`] and [`analysis::summarize`]).
//!
//! ```
//! use squatjump::rollout::{Rollout, RolloutOptions, Sample, StopAt};
//! use squatjump::{analysis, load_scene, simulate, Model};
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/sj_bw.ron");
//! let scene = load_scene(path.as_ref(), &[])?; // no overrides
//! let model = Model::build(&scene); // the rapier world at the start posture
//!
//! let options = RolloutOptions {
//!     protocol: Protocol::SquatJump(StopAt::Landing), // through the flight to landing, as `squatjump run`
//!     ..RolloutOptions::default()
//! };
//! let mut rollout = Rollout::new(&model, options);
//! let mut toe_off: Option<Sample> = None;
//! let mut peak_grf_n: f64 = 0.0;
//! loop {
//!     let running = rollout.step(); // one time step (scene.integration.dt_s)
//!     let s = rollout.latest().expect("a step was taken");
//!     let [hip, knee, ankle] = s.angle; // joint angles, rad (pi = extended hip and knee)
//!     let grf_y = s.grf_y; // vertical ground reaction force, N
//!     let com_vy = s.com_v[1]; // vertical velocity of the system's centre of mass, m/s
//!     assert!(hip.is_finite() && knee.is_finite() && ankle.is_finite() && com_vy.is_finite());
//!     if toe_off.is_none() {
//!         peak_grf_n = peak_grf_n.max(grf_y);
//!         if let Some(t) = rollout.toe_off() {
//!             toe_off = Some(*t); // the first row with the GRF under the threshold (10 N)
//!         }
//!     }
//!     if !running {
//!         break;
//!     }
//! }
//! let toe_off = toe_off.expect("SJbw leaves the ground");
//! let jump_height_m = toe_off.com_v[1].max(0.0).powi(2) / (2.0 * scene.gravity_m_s2);
//! // The body weight (62.69 kg) is carried during the hold; the push-off presses harder.
//! assert!(peak_grf_n > model.total_mass_kg * scene.gravity_m_s2);
//! assert!(jump_height_m > 0.05 && jump_height_m < 0.5, "{jump_height_m}");
//!
//! // The same jump as `squatjump run scenes/sj_bw.ron` computes it.
//! let run = analysis::summarize(&simulate(&model, options));
//! assert_eq!(run.toe_off_time_s, Some(toe_off.t));
//! assert_eq!(run.jump_height_m, Some(jump_height_m));
//! # Ok::<(), squatjump::Error>(())
//! ```
//!
//! More: `examples/step.rs` (the same as a program printing a table every 10 ms) and
//! `examples/sweep.rs` (one scene value varied in code, the rollouts run in parallel with
//! rayon); `cargo run --release --example step`.
#![warn(missing_docs)]

pub mod actuators;
pub mod analysis;
pub mod bench;
pub mod compare_models;
pub mod engine;
pub mod error;
pub mod fit;
pub mod model;
pub mod output;
pub mod predict;
pub mod rollout;
pub mod scene;
pub mod search;
pub mod subject_builder;
pub mod sweep;

pub use error::{Error, Result};
pub use model::Model;
pub use rollout::{
    simulate, Drive, Outcome, Protocol, Rollout, RolloutOptions, RolloutResult, StopAt,
};
pub use scene::{load_scene, Override, Scene};
