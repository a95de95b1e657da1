//! Errors as the command line shows them, and the exit codes.

use squatjump::analysis;

use super::out::StdoutError;

/// The error and its causes on one line, each cause once: a cause whose text the message
/// already shows (the library's errors print their operating-system reason themselves) is
/// not repeated.
pub(crate) fn error_line(e: &anyhow::Error) -> String {
    let mut line = match e.downcast_ref::<squatjump::Error>() {
        Some(squatjump::Error::InvalidOption { option, message }) => {
            format!("{}: {message}", flag(option))
        }
        _ => e.to_string(),
    };
    for cause in e.chain().skip(1) {
        let text = cause.to_string();
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
    }
    line
}

/// The library's options and the flags that set them, where the names differ.
const FLAGS: [(&str, &str); 16] = [
    ("per_variable", "--sa-per-variable"),
    ("cycles", "--sa-cycles"),
    ("lookahead", "--sa-lookahead"),
    ("cooling", "--sa-cooling"),
    ("t_min", "--sa-t-min"),
    ("t0", "--sa-t0"),
    ("tolerance", "--interval-tol"),
    ("step_kg", "--step-kg"),
    ("budget", "--budget"),
    ("threads", "--threads"),
    ("sigma", "--sigma"),
    ("population", "--population"),
    ("loads", "--loads"),
    ("plot", "--plot"),
    ("port", "--port"),
    ("workers", "--workers"),
];

/// The command-line flag of a library option (the option itself if no flag sets it).
fn flag(option: &str) -> String {
    FLAGS
        .iter()
        .find(|(o, _)| *o == option)
        .map_or_else(|| option.to_string(), |(_, f)| f.to_string())
}

/// Exit code of bad input: a scene, subject, CSV, checkpoint or option that is malformed or
/// impossible, or a file that cannot be read or written (clap's own usage errors are 2 too).
pub(crate) const EXIT_BAD_INPUT: u8 = 2;
/// Exit code of a run that was asked for a jump and produced none (no take-off, a fall, a
/// divergence), or a search whose best point does not jump.
pub(crate) const EXIT_RUN_FAILED: u8 = 3;
/// Exit code of an internal error: a bug in squatjump (a panic, a result it cannot write out).
pub(crate) const EXIT_INTERNAL: u8 = 4;
/// Exit code of an output error: standard output could not be written (a full disk, an I/O
/// error). A reader that closed the pipe (`| head`) is no error: exit code 0, quietly.
pub(crate) const EXIT_OUTPUT: u8 = 5;
/// Exit code of success, and of a command whose reader closed standard output early.
pub(crate) const EXIT_OK: u8 = 0;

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

/// The exit code of an error (see README "Errors and exit codes"): the one place causes
/// map to codes. A run that did not jump is 3; squatjump's own failures (the command line's
/// [`Internal`], the library's [`squatjump::Error::Internal`], a result that cannot be
/// serialised) are 4; standard output that cannot be written is 5, and 0 (nothing to say:
/// [`EXIT_OK`]) when its reader closed the pipe; every other library error is the input's
/// (a scene, an override, an option, a file, a checkpoint), 2.
pub(crate) fn exit_code(e: &anyhow::Error) -> u8 {
    if let Some(out) = e.downcast_ref::<StdoutError>() {
        return if out.is_closed_pipe() {
            EXIT_OK
        } else {
            EXIT_OUTPUT
        };
    }
    if e.downcast_ref::<RunFailed>().is_some() {
        return EXIT_RUN_FAILED;
    }
    if e.downcast_ref::<Internal>().is_some() || e.downcast_ref::<serde_json::Error>().is_some() {
        // serde_json errors reach here only from serialising a result (inputs are parsed
        // with their own messages).
        return EXIT_INTERNAL;
    }
    match e.downcast_ref::<squatjump::Error>() {
        Some(squatjump::Error::Internal(_)) => EXIT_INTERNAL,
        Some(
            squatjump::Error::Io { .. }
            | squatjump::Error::Parse { .. }
            | squatjump::Error::Invalid { .. }
            | squatjump::Error::Override { .. }
            | squatjump::Error::UnknownScene { .. }
            | squatjump::Error::InvalidOption { .. }
            | squatjump::Error::CheckpointMismatch
            | squatjump::Error::NotACheckpoint { .. }
            | squatjump::Error::SavedResult(_)
            | squatjump::Error::OtherSweep { .. }
            | squatjump::Error::BadPath { .. }
            | squatjump::Error::InvalidSubject { .. },
        )
        | None => EXIT_BAD_INPUT,
    }
}
