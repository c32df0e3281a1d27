//! Errors of the sweep engine, each telling the user what to fix.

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
    #[error("Arrow: {0}")]
    Arrow(#[from] arrow_schema::ArrowError),
    #[error("Parquet: {0}")]
    Parquet(#[from] parquet::errors::ParquetError),
    #[error("{0}")]
    Usage(String),
}

impl SweepError {
    pub fn spec(path: impl Into<String>, msg: impl Into<String>) -> Self {
        SweepError::Spec { path: path.into(), msg: msg.into() }
    }
}
