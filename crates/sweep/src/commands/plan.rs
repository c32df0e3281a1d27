//! `sweep plan`: what a spec would run, and how long it would take.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::error::SweepError;
use crate::plan::Plan;
use crate::runner::execute;
use crate::spec::Spec;

/// The most sample runs of the estimate, and the time after which no more rounds of them start.
const SAMPLE_RUNS: usize = 24;
const SAMPLE_BUDGET: Duration = Duration::from_secs(3);

/// The van der Corput sequence in base 2: j's bits reversed behind the binary point, so that
/// every prefix of it is spread over [0, 1).
fn van_der_corput(j: usize) -> f64 {
    (j as u64).reverse_bits() as f64 / 2f64.powi(64)
}

/// The runs of the estimate: up to [`SAMPLE_RUNS`] of the plan's `n`, in an order whose every
/// prefix is spread over the plan (a sampled design's grid points and samples alike).
fn sample_runs(n: usize) -> Vec<usize> {
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    // Dyadic points fill every index of a short plan within 2n of them.
    for j in 0..(4 * n.max(SAMPLE_RUNS)) {
        let i = (van_der_corput(j) * n as f64) as usize;
        if seen.insert(i) {
            out.push(i);
            if out.len() == n.min(SAMPLE_RUNS) {
                break;
            }
        }
    }
    out
}

/// `sweep plan`: run count, axes, first runs and a time estimate from sample runs spread over
/// the plan, run `--jobs` at a time as `sweep run` runs them (so that what runs beside each
/// other cost counts), round after round for about `SAMPLE_BUDGET`.
pub fn plan(spec_path: &Path, force: bool, jobs: Option<usize>, stop: &AtomicBool) -> Result<String, SweepError> {
    let spec = Spec::load(spec_path)?;
    let plan = Plan::build(spec, force, stop)?;
    let threads = jobs.unwrap_or_else(rayon::current_num_threads).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SweepError::Usage(format!("cannot start {threads} threads: {e}")))?;
    let t0 = Instant::now();
    let mut done = 0;
    for round in sample_runs(plan.len).chunks(threads) {
        pool.install(|| round.par_iter().for_each(|&i| drop(execute(&plan.run(i), &plan.spec.solver))));
        done += round.len();
        if t0.elapsed() > SAMPLE_BUDGET {
            break;
        }
    }
    let estimate = crate::report::Estimate {
        per_run: t0.elapsed().as_secs_f64() * threads as f64 / done.max(1) as f64,
        threads,
        samples: done,
    };
    Ok(crate::report::plan(&plan, &estimate))
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_sample_runs_are_distinct_and_every_prefix_is_spread() {
        for n in [1, 2, 3, 7, 24, 25, 533, 2688] {
            let s = super::sample_runs(n);
            assert_eq!(s.len(), n.min(super::SAMPLE_RUNS), "n = {n}");
            assert!(s.iter().all(|&i| i < n));
            // The first 2^k are n/2^k apart (to a run), from the plan's start.
            for k in 0..4u32 {
                let m = 1usize << k;
                if m <= s.len() && n >= 2 * m {
                    let mut first = s[..m].to_vec();
                    first.sort_unstable();
                    assert_eq!(first[0], 0);
                    assert!(first.windows(2).all(|w| w[1] - w[0] + 1 >= n / m), "n = {n}, first {m}: {first:?}");
                }
            }
        }
    }
}
