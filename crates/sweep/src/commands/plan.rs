//! `sweep plan`: what a spec would run, and how long it would take.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use crate::error::SweepError;
use crate::plan::Plan;
use crate::runner::execute;
use crate::spec::Spec;

/// `sweep plan`: run count, axes, first runs and a time estimate from a few sample runs.
pub fn plan(spec_path: &Path, force: bool, jobs: Option<usize>, stop: &AtomicBool) -> Result<String, SweepError> {
    let spec = Spec::load(spec_path)?;
    let plan = Plan::build(spec, force, stop)?;
    // Timed on up to 3 runs spread over the plan.
    let n = plan.len;
    let samples: std::collections::BTreeSet<usize> = [0, n / 2, n.saturating_sub(1)].into_iter().collect();
    let t0 = Instant::now();
    for &i in &samples {
        execute(&plan.run(i), &plan.spec.solver);
    }
    let estimate = crate::report::Estimate {
        per_run: t0.elapsed().as_secs_f64() / samples.len() as f64,
        threads: jobs.unwrap_or_else(rayon::current_num_threads),
        samples: samples.len(),
    };
    Ok(crate::report::plan(&plan, &estimate))
}
