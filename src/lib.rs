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
//! Load a shipped scene, build its model, and step a [`Rollout`] of the squat-jump protocol
//! one time step at a time, reading the joint angles, the vertical ground reaction force and
//! the velocity of the centre of mass as it goes, until toe-off. The library's summary of that
//! rollout ([`analysis::summarize`]) gives the toe-off time and the jump height, exactly those
//! of `squatjump run` (which goes on to landing: [`simulate`] with the default options).
//!
//! ```
//! use squatjump::rollout::{Rollout, RolloutOptions, StopAt};
//! use squatjump::{analysis, load_scene, simulate, Model};
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/sj_bw.ron");
//! let scene = load_scene(path.as_ref(), &[])?; // no overrides
//! let model = Model::build(&scene); // the rapier world at the start posture
//!
//! // The squat jump (hold, push-off, flight, landing), stopped at toe-off.
//! let mut rollout = Rollout::new(&model, RolloutOptions::jump(StopAt::ToeOff));
//! let mut peak_grf_n: f64 = 0.0;
//! loop {
//!     let running = rollout.step(); // one time step (scene.integration.dt_s)
//!     let s = rollout.latest().expect("a step was taken");
//!     let [hip, knee, ankle] = s.angle; // joint angles, rad (pi = extended hip and knee)
//!     let com_vy = s.com_v[1]; // vertical velocity of the system's centre of mass, m/s
//!     assert!(hip.is_finite() && knee.is_finite() && ankle.is_finite() && com_vy.is_finite());
//!     peak_grf_n = peak_grf_n.max(s.grf_y); // vertical ground reaction force, N
//!     if !running {
//!         break; // toe-off: the first row with the GRF under the threshold (10 N), confirmed
//!     }
//! }
//! let toe_off = *rollout.toe_off().expect("SJbw leaves the ground");
//! // The body weight (62.69 kg) is carried during the hold; the push-off presses harder.
//! assert!(peak_grf_n > model.total_mass_kg * scene.gravity_m_s2);
//!
//! // The library's summary of the rollout: the jump height from the toe-off velocity.
//! let summary = analysis::summarize(&rollout.finish());
//! assert_eq!(summary.toe_off_time_s, Some(toe_off.t));
//! let jump_height_m = summary.jump_height_m.expect("a jump");
//! assert!(jump_height_m > 0.05 && jump_height_m < 0.5, "{jump_height_m}");
//!
//! // The same jump as `squatjump run scenes/sj_bw.ron` computes it.
//! let run = analysis::summarize(&simulate(&model, RolloutOptions::default()));
//! assert_eq!(run.toe_off_time_s, summary.toe_off_time_s);
//! assert_eq!(run.jump_height_m, summary.jump_height_m);
//! # Ok::<(), squatjump::Error>(())
//! ```
//!
//! Your own joint torques: a [`rollout::Controller`] (any closure from a
//! [`rollout::ControlInput`] to three torques) drives a rollout through
//! [`Rollout::step_with`] or [`Rollout::run_with`], in place of the generators or on top of
//! them (`examples/controller.rs`).
//!
//! More: `examples/step.rs` (stepping as a program printing a table every 10 ms),
//! `examples/controller.rs` (a user's controller driving a jump) and `examples/sweep.rs` (one
//! scene value varied in code, the rollouts run in parallel with rayon); `cargo run --release
//! --example step`.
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
pub mod serve;
pub mod subject_builder;
pub mod sweep;

pub use error::{Error, Result};
pub use model::Model;
pub use rollout::{
    simulate, Drive, Outcome, Protocol, Rollout, RolloutOptions, RolloutResult, StopAt,
};
pub use scene::{load_scene, Override, Scene};
