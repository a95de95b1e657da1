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
    /// An output could not be produced.
    #[error("{0}")]
    Output(String),
}

/// Result with the library's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
