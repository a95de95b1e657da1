//! The command-line layer: the shared arguments, one module per command (or per pair of
//! commands that belong together), standard output, progress bars, and errors with their exit codes.

pub(crate) mod args;
pub(crate) mod bench;
pub(crate) mod calibrate;
pub(crate) mod compare;
pub(crate) mod compare_models;
pub(crate) mod exit;
pub(crate) mod fit;
pub(crate) mod loads;
pub(crate) mod one_rep_max;
pub(crate) mod out;
pub(crate) mod profile;
pub(crate) mod progress;
pub(crate) mod run;
pub(crate) mod search;
pub(crate) mod serve;
pub(crate) mod sweep;
