//! Error type of the library: every failure names the file, the place and what is wrong.

use std::path::PathBuf;

/// What went wrong while loading a scene, running it or writing its outputs.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The RON text is malformed, has an unknown field, or a value of the wrong type.
    #[error("{path}:{line}:{col}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What the parser said.
        message: String,
    },
    /// A value parses but is impossible (non-positive mass, NaN, an angle out of range ...).
    #[error("{path}: {field}: {message}")]
    Invalid {
        /// The file (the scene, or the subject file it refers to).
        path: PathBuf,
        /// Dotted path of the offending field, e.g. `subject.thighs.mass_kg`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A command-line override (`--set`, `--contact`, ...) is malformed or names no field.
    #[error("override `{what}`: {message}")]
    Override {
        /// The override as given.
        what: String,
        /// What is wrong with it.
        message: String,
    },
    /// A scene given by a bare name that is neither a file nor a shipped scene.
    #[error("{path}: {source}; nor is it the name of a shipped scene ({shipped})")]
    UnknownScene {
        /// The name as given.
        path: PathBuf,
        /// The operating system's reason the file could not be read.
        #[source]
        source: std::io::Error,
        /// The shipped scenes' names, comma-separated.
        shipped: String,
    },
    /// An option of a command or of a sweep file's action is impossible (a budget of 0, a
    /// cooling fraction of 1, a load given twice ...). `option` is the library's name of it
    /// (`budget`, `cooling`, `loads`), which is the sweep file's field; the command line
    /// shows its flag instead.
    #[error("{option}: {message}")]
    InvalidOption {
        /// The option, e.g. `budget`, `per_variable`, `tolerance`.
        option: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// A checkpoint to resume from belongs to another search (scene, goal, method, seed or
    /// variables differ).
    #[error(
        "the checkpoint belongs to another search (scene, goal, method, seed or variables differ)"
    )]
    CheckpointMismatch,
    /// A checkpoint file that is not one.
    #[error("{}: not a checkpoint: {message}", path.display())]
    NotACheckpoint {
        /// The file.
        path: PathBuf,
        /// What the JSON parser said.
        message: String,
    },
    /// A saved `match` or `optimize` result that does not fit the search asked of it (an
    /// unknown goal or score term, a missing value).
    #[error("{0}")]
    SavedResult(String),
    /// A results directory that holds the results of another sweep.
    #[error("{}: holds the results of another sweep ({message}): give another results directory", dir.display())]
    OtherSweep {
        /// The results directory.
        dir: std::path::PathBuf,
        /// Which sweep it holds, and which this is.
        message: String,
    },
    /// A path that cannot be written as asked (no file name, not a directory).
    #[error("{}: {message}", path.display())]
    BadPath {
        /// The path.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A subject built from anthropometrics that is impossible.
    #[error("the built subject is invalid: {field}: {message}")]
    InvalidSubject {
        /// Dotted path of the offending field.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A failure that is squatjump's fault, not the input's: a thread pool that cannot
    /// start, a result that cannot be serialised, a chart that cannot be drawn.
    #[error("internal error (a bug in squatjump, please report it): {0}")]
    Internal(String),
}

impl Error {
    /// Whether the failure is squatjump's fault ([`Error::Internal`]) rather than the input's.
    pub fn is_internal(&self) -> bool {
        matches!(self, Error::Internal(_))
    }

    /// An impossible option.
    pub fn option(option: &'static str, message: impl Into<String>) -> Error {
        Error::InvalidOption {
            option,
            message: message.into(),
        }
    }

    /// A failure that is squatjump's fault; `what` says what failed.
    pub fn internal(what: impl std::fmt::Display) -> Error {
        Error::Internal(what.to_string())
    }
}

/// Result with the library's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
