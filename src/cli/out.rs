//! Standard output of the commands: every write locked, flushed and checked, so that a full
//! disk is an error of its own (exit code 5) and a closed pipe ends the command quietly.

use std::io::Write;
use std::path::Path;

use squatjump::output;

/// A write to standard output that failed: a full disk (exit code 5), or a reader that
/// closed the pipe (`| head`; exit code 0, nothing said).
#[derive(Debug)]
pub(crate) struct StdoutError(pub(crate) std::io::Error);

impl StdoutError {
    /// Whether the reader closed the pipe: the output is no longer wanted, not a failure.
    pub(crate) fn is_closed_pipe(&self) -> bool {
        self.0.kind() == std::io::ErrorKind::BrokenPipe
    }
}

impl std::fmt::Display for StdoutError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "writing to standard output: {}", self.0)
    }
}

impl std::error::Error for StdoutError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.0)
    }
}

/// Writes `text` to standard output and flushes it; a failure is a [`StdoutError`].
pub(crate) fn stdout(text: impl AsRef<[u8]>) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(text.as_ref())
        .and_then(|()| stdout.flush())
        .map_err(|e| StdoutError(e).into())
}

/// Writes a command's output file: `-` is standard output ([`stdout`]), any other path is
/// written by [`output::write_atomic`].
/// A command's human report: on standard output, or on standard error when standard output
/// carries a file written to `-`.
pub(crate) fn report_text(text: &str, to_stderr: bool) -> anyhow::Result<()> {
    if to_stderr {
        eprint!("{text}");
        Ok(())
    } else {
        stdout(text)
    }
}

pub(crate) fn write_output(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    if output::is_stdout(path) {
        stdout(bytes)
    } else {
        Ok(output::write_atomic(path, bytes)?)
    }
}

/// `print!` to standard output through [`stdout`]: evaluates to its `anyhow::Result<()>`.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::out::stdout(format!($($arg)*))
    };
}

/// `println!` to standard output through [`stdout`]: evaluates to its `anyhow::Result<()>`.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::out::stdout(format!("{}\n", format_args!($($arg)*)))
    };
}

pub(crate) use {out, outln};
