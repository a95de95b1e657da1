//! squatjump: a subject-specific, torque-driven planar squat-jump simulator on rapier2d.
//!
//! The pipeline, one module per stage:
//! [`scene`] (parse, validate) → [`model`] (build the rapier world) → [`actuators`] (torque
//! surfaces, activation) → [`rollout`] (step, record, toe-off) → [`analysis`] (metrics) →
//! [`output`] (CSV, JSON, human summary). The model of `SPEC.md` is documented there and in
//! `README.md`.

pub mod actuators;
pub mod analysis;
pub mod bench;
pub mod engine;
pub mod error;
pub mod model;
pub mod output;
pub mod predict;
pub mod rollout;
pub mod scene;
pub mod search;

pub use error::{Error, Result};
pub use model::Model;
pub use rollout::{simulate, Drive, Outcome, RolloutOptions, RolloutResult, StopAt};
pub use scene::{load_scene, Override, Scene};
