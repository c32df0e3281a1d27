//! `sweep run` and `sweep boundary`: a spec's runs, or its boundary search, into a dataset.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use super::output::Told;
use crate::error::SweepError;
use crate::execute::run_sweep;
use crate::plan::Plan;
use crate::runner::RunArgs;
use crate::shard::Shard;
use crate::spec::Spec;

/// Most worker threads (`--jobs`).
pub const MAX_JOBS: usize = 1024;

/// Default output directory of a spec: `results/<name>`.
pub fn default_out(spec: &Spec) -> PathBuf {
    PathBuf::from("results").join(&spec.name)
}

/// Options of the commands that write a runs dataset (`sweep run`, `sweep boundary`), as the
/// command line's flags (their help is these comments) and the Python package's arguments give
/// them.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct Request {
    /// Output directory (default: `results/<name>`).
    #[arg(long, help = "Output directory (default: results/<name>)")]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = parse_jobs, allow_hyphen_values = true)]
    pub jobs: Option<usize>,
    /// Finish an interrupted sweep, or work alongside other writers: skip the runs already stored
    /// and recover the journals of interrupted writers.
    #[arg(long)]
    pub resume: bool,
    /// Run shard K of N (1 ≤ K ≤ N): every N-th run (for boundary, block of lines) from the K-th.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
    /// Allow plans above the run cap.
    #[arg(long)]
    pub force: bool,
}

/// `--jobs N`: a whole number from 1 to [`MAX_JOBS`], said so for anything else (`-1`, `two`).
pub fn parse_jobs(s: &str) -> Result<usize, String> {
    s.trim()
        .parse::<usize>()
        .ok()
        .filter(|j| (1..=MAX_JOBS).contains(j))
        .ok_or_else(|| format!("must be a whole number between 1 and {MAX_JOBS}, got {s}"))
}

impl Request {
    /// Checks the options and resolves them against the spec.
    pub fn resolve(&self, spec: &Spec) -> Result<RunArgs, SweepError> {
        let shard = self.shard.as_deref().map(Shard::parse).transpose()?.unwrap_or(Shard::ALL);
        if let Some(j) = self.jobs.filter(|&j| j == 0 || j > MAX_JOBS) {
            return Err(SweepError::Usage(format!("--jobs must be between 1 and {MAX_JOBS}, got {j}")));
        }
        let out = self.out.clone().unwrap_or_else(|| default_out(spec));
        Ok(RunArgs { out, jobs: self.jobs, resume: self.resume, shard, quiet: self.quiet })
    }
}

/// `sweep run`: its report (exit status 1 if interrupted).
pub fn run(spec_path: &Path, req: &Request, stop: Arc<AtomicBool>) -> Result<Told, SweepError> {
    let spec = Spec::load(spec_path)?;
    let args = req.resolve(&spec)?;
    let plan = Plan::build(spec, req.force, &stop)?;
    let r = run_sweep(&plan, &args, stop)?;
    Ok(Told::report(crate::report::run(&r), r.interrupted))
}

/// `sweep boundary`: its report (exit status 1 if interrupted).
pub fn boundary(spec_path: &Path, req: &Request, stop: Arc<AtomicBool>) -> Result<Told, SweepError> {
    let spec = Spec::load(spec_path)?;
    let args = req.resolve(&spec)?;
    let r = crate::boundary::run_boundary(&spec, &args, req.force, stop)?;
    Ok(Told::report(crate::report::boundary(&r), r.interrupted))
}
