//! Searches over activation timings: matching a measured toe-off (docs/model.md §10) and maximising the
//! jump height (docs/model.md §11), by exhaustive grid, simulated annealing or CMA-ES.
//!
//! The grid and CMA-ES evaluate candidates in parallel in batches; every random draw happens
//! in the sequential driver and results come back in batch order. The annealing chain is
//! sequential and is made parallel by speculation that leaves it unchanged
//! ([`annealing`]). So a seed gives the same answer whatever the thread count. Rollouts stop at toe-off, which is all a score needs. Every
//! evaluated point is kept (so repeated points cost nothing) and can be checkpointed
//! atomically; resuming replays the deterministic search, answering from the checkpoint,
//! and so ends exactly where an uninterrupted run ends.

pub mod annealing;
pub mod calibrate;
mod checkpoint;
mod cmaes;
pub mod defaults;
mod driver;
mod evaluator;
mod grid;
pub mod lift;
mod objective;
pub mod profile;
mod report;
mod variables;

pub use crate::scene::ScoreTerm;
pub use checkpoint::{fingerprint, Checkpoint, SavedResult};
pub use driver::{check_method, default_cycles, search, Method, SearchOptions, SearchResult};
pub use objective::{check_targets, match_score, score, term_values, FAILURE_SCORE};
pub use profile::{check_interval_budget, profile, Interval, ProfileOptions, ProfileResult};
pub use report::{goal_name, goal_terms, interval_maps, named_values, ProfileReport, SearchReport};
use variables::snap;
pub use variables::{
    apply, current, foot_contact_variables, plateau_variables, posture_variables, variables, Goal,
    HalfSquat, Part, Variable,
};
