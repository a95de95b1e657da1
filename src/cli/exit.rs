//! Errors as the command line shows them, and the exit codes.

use squatjump::analysis;

/// The error and its causes on one line, each cause once: a cause whose text the message
/// already shows (the library's errors print their operating-system reason themselves) is
/// not repeated.
pub(crate) fn error_line(e: &anyhow::Error) -> String {
    let mut line = e.to_string();
    for cause in e.chain().skip(1) {
        let text = cause.to_string();
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
    }
    line
}

/// Exit code of bad input: a scene, subject, CSV, checkpoint or option that is malformed or
/// impossible, or a file that cannot be read or written (clap's own usage errors are 2 too).
pub(crate) const EXIT_BAD_INPUT: u8 = 2;
/// Exit code of a run that was asked for a jump and produced none (no take-off, a fall, a
/// divergence), or a search whose best point does not jump.
pub(crate) const EXIT_RUN_FAILED: u8 = 3;
/// Exit code of an internal error: a bug in squatjump (a panic, a result it cannot write out).
pub(crate) const EXIT_INTERNAL: u8 = 4;

/// A run that was asked for a jump and did not produce one (exit code 3).
#[derive(Debug)]
pub(crate) struct RunFailed(pub(crate) String);

impl std::fmt::Display for RunFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RunFailed {}

/// A failure that is squatjump's fault, not the input's (exit code 4).
#[derive(Debug)]
pub(crate) struct Internal(pub(crate) String);

impl std::fmt::Display for Internal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "internal error (a bug in squatjump, please report it): {}",
            self.0
        )
    }
}

impl std::error::Error for Internal {}

/// The "did not jump" error of a run's outcome, if it did not jump.
pub(crate) fn require_jump(what: &str, s: &analysis::RunSummary) -> anyhow::Result<()> {
    if s.outcome == squatjump::Outcome::Jumped {
        return Ok(());
    }
    let at = s.diverged_at.map_or(String::new(), |d| {
        format!(
            " at t = {:.4} s ({}: {}, {:.3e})",
            d.t_s, d.body, d.quantity, d.value
        )
    });
    Err(RunFailed(format!(
        "{what} did not jump: outcome {}{at}",
        s.outcome.name()
    ))
    .into())
}

/// The exit code of an error (see README "Errors and exit codes").
pub(crate) fn exit_code(e: &anyhow::Error) -> u8 {
    if e.downcast_ref::<RunFailed>().is_some() {
        EXIT_RUN_FAILED
    } else if e.downcast_ref::<Internal>().is_some()
        || e.downcast_ref::<serde_json::Error>().is_some()
    {
        // serde_json errors reach here only from serialising a result (inputs are parsed
        // with their own messages).
        EXIT_INTERNAL
    } else {
        EXIT_BAD_INPUT
    }
}
