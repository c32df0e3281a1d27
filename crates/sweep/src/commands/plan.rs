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
const SAMPLE_RUNS: usize = 64;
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
/// the plan, run `--jobs` at a time (so that what runs beside each other costs counts), each
/// timed alone, round after round for about `SAMPLE_BUDGET`.
pub fn plan(spec_path: &Path, force: bool, jobs: Option<usize>, stop: &AtomicBool) -> Result<String, SweepError> {
    let spec = Spec::load(spec_path)?;
    let plan = Plan::build(spec, force, stop)?;
    let threads = jobs.unwrap_or_else(rayon::current_num_threads).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SweepError::Usage(format!("cannot start {threads} threads: {e}")))?;
    // Each run timed alone while `threads` run beside each other (a round waits for its
    // slowest, where `sweep run`'s threads take the next run at once); the first round warms up
    // (threads, allocations) and counts only where it is all.
    let runs = sample_runs(plan.len);
    let timed = |i: usize| {
        let t = Instant::now();
        drop(execute(&plan.run(i), &plan.spec.solver));
        t.elapsed().as_secs_f64()
    };
    let run_round = |round: &[usize]| pool.install(|| round.par_iter().map(|&i| timed(i)).collect::<Vec<f64>>());
    let mut rounds = runs.chunks(threads);
    let t0 = Instant::now();
    let first = run_round(rounds.next().unwrap_or(&[]));
    let (mut spent, mut done) = (0.0, 0);
    for round in rounds {
        spent += run_round(round).iter().sum::<f64>();
        done += round.len();
        if t0.elapsed() > SAMPLE_BUDGET {
            break;
        }
    }
    if done == 0 {
        (spent, done) = (first.iter().sum(), first.len());
    }
    let estimate = crate::report::Estimate { per_run: spent / done.max(1) as f64, threads, samples: done };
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
