//! The sweep crate's integration tests, in one binary: one link of arrow and parquet instead of
//! seven, and the test harness runs the long tests of every module beside each other.

mod boundary_runs;
mod claims;
mod common;
mod compaction;
mod concurrency;
mod contact;
mod docs_examples;
mod faults;
mod integrity;
mod maintenance;
mod rare;
mod readme;
mod report;
mod sampled;
mod spec_and_plan;
mod studies;
mod surrogate;
mod sweep_runs;
mod versions;
