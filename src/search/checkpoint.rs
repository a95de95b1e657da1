//! Checkpoints (every evaluated point, saved atomically) and saved results.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::scene::Scene;

use super::evaluator::Evaluator;
use super::{Goal, Method, ScoreTerm, Variable};

/// A saved search state: every evaluated point and its score, with the fingerprint of the
/// search it belongs to.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Fingerprint of the scene, goal, variables and options (not the budget or threads).
    pub fingerprint: String,
    /// Evaluations so far.
    pub evaluations: usize,
    /// Every evaluated point and its score.
    pub points: Vec<(Vec<f64>, f64)>,
}

impl Checkpoint {
    /// Reads a checkpoint file ([`Error::Io`] if it cannot be read, [`Error::NotACheckpoint`]
    /// if it is not one).
    pub fn read(path: &std::path::Path) -> Result<Checkpoint> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|e| Error::NotACheckpoint {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    }
}

/// The part of a saved `match` / `optimize` JSON result that names a point: its goal, its
/// score terms and its best variables (for `squatjump profile --timings-from`).
#[derive(Debug, Clone, Deserialize)]
pub struct SavedResult {
    /// "match" or "optimize".
    pub goal: String,
    /// The matching score's terms (empty for `optimize`).
    #[serde(default)]
    pub score_terms: Vec<String>,
    /// The best point, by variable name (s for times).
    pub best_variables: std::collections::BTreeMap<String, f64>,
}

impl SavedResult {
    /// Parses the JSON text of a result.
    pub fn parse(text: &str) -> std::result::Result<SavedResult, String> {
        serde_json::from_str(text).map_err(|e| {
            format!(
                "not a `match` or `optimize` result (line {}, column {}): {e}",
                e.line(),
                e.column()
            )
        })
    }

    /// The goal it was searched for.
    pub fn goal(&self) -> Result<Goal> {
        let bad = Error::SavedResult;
        match self.goal.as_str() {
            "optimize" => Ok(Goal::Optimize),
            "match" => self
                .score_terms
                .iter()
                .map(|n| {
                    ScoreTerm::parse(n).ok_or_else(|| bad(format!("unknown score term `{n}`")))
                })
                .collect::<Result<Vec<_>>>()
                .map(Goal::Match),
            other => Err(bad(format!(
                "goal `{other}` is neither \"match\" nor \"optimize\""
            ))),
        }
    }

    /// Whether the initial activations were searched too.
    pub fn has_initial_activation(&self) -> bool {
        self.best_variables.keys().any(|k| k.ends_with("_initial"))
    }

    /// Whether the result searched the foot contact ([`super::foot_contact_variables`]).
    pub fn has_foot_contact(&self) -> bool {
        self.best_variables.contains_key("foot_stiffness_log10")
    }

    /// The values of `vars`, by name.
    pub fn values(&self, vars: &[Variable]) -> Result<Vec<f64>> {
        vars.iter()
            .map(|v| {
                self.best_variables.get(&v.name).copied().ok_or_else(|| {
                    Error::SavedResult(format!("the result has no value for `{}`", v.name))
                })
            })
            .collect()
    }
}

impl Evaluator<'_> {
    pub(super) fn checkpoint_state(&self) -> Checkpoint {
        let st = self.lock();
        Checkpoint {
            fingerprint: self.fingerprint.clone(),
            evaluations: st.evaluations,
            points: st
                .order
                .iter()
                .filter_map(|k| {
                    let s = *st.cache[k].get()?;
                    Some((k.iter().map(|b| f64::from_bits(*b)).collect(), s))
                })
                .collect(),
        }
    }

    pub(super) fn save(&self) -> Result<()> {
        if let Some((path, _)) = &self.checkpoint {
            let json = serde_json::to_vec(&self.checkpoint_state())
                .map_err(|e| Error::internal(format!("checkpoint: {e}")))?;
            crate::output::write_atomic(path, &json)?;
        }
        if let Ok(mut t) = self.last_save.lock() {
            *t = Instant::now();
        }
        Ok(())
    }
}

/// Fingerprint of a search: scene, goal, variables, method and seed (FNV-1a of their text).
pub fn fingerprint(
    scene: &Scene,
    vars: &[Variable],
    goal: &Goal,
    method: &Method,
    seed: u64,
) -> String {
    fingerprint_text(&format!(
        "{}|{:?}|{}|{}|{seed}",
        serde_json::to_string(scene).unwrap_or_default(),
        goal,
        serde_json::to_string(vars).unwrap_or_default(),
        serde_json::to_string(method).unwrap_or_default()
    ))
}

/// The FNV-1a hash of a search's text, as a checkpoint's fingerprint.
pub(super) fn fingerprint_text(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}
