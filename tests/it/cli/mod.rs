//! End-to-end tests through the `squatjump` binary: outputs, overrides and bad input, the
//! other commands, the searches' outputs and checkpoints, and scenes found by name.

mod commands;
mod errors;
mod outputs;
mod scenes;
mod searches;

use crate::common::{squatjump, stderr, stdout};

/// The binary's JSON output for `args`, which must succeed.
pub(super) fn json(args: &[&str]) -> serde_json::Value {
    let o = squatjump(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_str(&stdout(&o)).expect("JSON")
}

/// `args` fail without a panic, with every one of `needles` on stderr and nothing on stdout.
pub(super) fn fails_with(args: &[&str], needles: &[&str]) {
    let o = squatjump(args);
    let err = stderr(&o);
    assert!(!o.status.success(), "{args:?} should fail");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: expected `{n}` in: {err}");
    }
    assert!(stdout(&o).is_empty(), "nothing printed on stdout on error");
}

/// The keys of a JSON object.
fn keys(v: &serde_json::Value) -> Vec<String> {
    v.as_object().unwrap().keys().cloned().collect()
}

/// `v` has every key of `want` (and perhaps others).
pub(super) fn has_keys(v: &serde_json::Value, want: &[&str]) {
    let k = keys(v);
    for w in want {
        assert!(k.iter().any(|x| x == w), "no key {w} in {k:?}");
    }
}
