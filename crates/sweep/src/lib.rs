//! sweep: the batch engine of wiper-jump. Expands sweep specs into plans of runs, runs them in
//! parallel, reduces each to jump-onset metrics and writes Parquet datasets; finds jump boundaries.
//!
//! A dataset may be written by any number of processes at once. The binary `sweep`
//! (src/main.rs) and the Python package (crates/wiper-py) are thin front ends over
//! [`commands`], which runs every command from what a front end is given to what it tells.

pub mod bisect;
pub mod boundary;
pub mod columns;
pub mod commands;
pub mod dataset;
pub mod design;
pub mod error;
pub mod execute;
pub mod exit;
pub mod halt;
pub mod html;
pub mod id;
pub mod json;
pub mod overrides;
pub mod parquet_io;
pub mod plan;
pub mod progress;
pub mod replayed;
pub mod report;
pub mod runner;
pub mod shard;
pub mod signals;
pub mod skip;
pub mod spec;
pub mod stats;
pub mod stored;
pub mod summary;
pub mod trace;
pub mod writer;

pub use error::SweepError;
