//! Errors of the sweep engine, each telling the user what to fix and naming the file it concerns.

use std::path::PathBuf;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum SweepError {
    #[error("{0}")]
    Param(#[from] wiper_core::ParamError),
    #[error("sweep spec: {path} {msg}")]
    Spec { path: String, msg: String },
    #[error("cannot read {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("I/O error on {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// A Parquet or Arrow error while writing or reading one file.
    #[error("{path}: {msg}")]
    File { path: PathBuf, msg: String },
    /// The dataset refuses the request (another study, a live writer, a corrupt part, …).
    #[error("{dir}: {msg}")]
    Dataset { dir: PathBuf, msg: String },
    #[error("{0}")]
    Usage(String),
    /// Cancelled by a signal before anything was written.
    #[error("interrupted")]
    Interrupted,
    /// Interrupted while waiting for the dataset lock of `dir`.
    #[error(
        "{dir}: interrupted while waiting for the dataset lock; what is journalled stays, and --resume recovers it"
    )]
    LockWaitInterrupted { dir: PathBuf },
}

impl SweepError {
    pub fn spec(path: impl Into<String>, msg: impl Into<String>) -> Self {
        SweepError::Spec { path: path.into(), msg: msg.into() }
    }

    /// A closure mapping an I/O error on `path` to [`SweepError::Io`].
    pub fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
        move |source| SweepError::Io { path: path.to_path_buf(), source }
    }

    /// A closure mapping a Parquet or Arrow error on `path` to [`SweepError::File`].
    pub fn file<E: std::fmt::Display>(path: &std::path::Path) -> impl FnOnce(E) -> SweepError + '_ {
        move |e| SweepError::File { path: path.to_path_buf(), msg: e.to_string() }
    }

    pub fn dataset(dir: &std::path::Path, msg: impl Into<String>) -> Self {
        SweepError::Dataset { dir: dir.to_path_buf(), msg: msg.into() }
    }

    /// Whether the input was bad (a spec, a parameter, an option), not the work impossible.
    pub fn bad_input(&self) -> bool {
        matches!(self, SweepError::Param(_) | SweepError::Spec { .. } | SweepError::Usage(_))
    }

    /// Whether a signal interrupted the command (before anything was written, or while it waited
    /// for a dataset lock): the command line exits 1, the Python package raises KeyboardInterrupt.
    pub fn interrupted(&self) -> bool {
        matches!(self, SweepError::Interrupted | SweepError::LockWaitInterrupted { .. })
    }
}
