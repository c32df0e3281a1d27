//! Sweep throughput: 200 Table 1 runs (θ0 from 0 to 20°, one round trip each) through the runner
//! with 1 and with 2 worker threads, side by side. Run: `cargo bench -p sweep`. The runs/s of
//! each and the speed-up from the second core are printed first; divan then times both. Each
//! run is claimed as a dataset's writer claims it.
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use rayon::prelude::*;
use sweep::dataset::claims::Claims;
use sweep::halt::Halt;
use sweep::plan::{Plan, PlannedRun};
use sweep::progress::Progress;
use sweep::runner::{Workers, run_many};
use sweep::skip::Skip;
use sweep::spec::Spec;

fn plan() -> Plan {
    let v = serde_json::json!({"name": "bench", "axes": {"theta0_deg": {"linspace": {"start": 0, "stop": 20, "num": 200}}}});
    Plan::build(Spec::from_value(v).unwrap(), false, &AtomicBool::new(false)).unwrap()
}

fn sweep(runs: &[PlannedRun], plan: &Plan, jobs: usize) -> usize {
    let (tx, rx) = std::sync::mpsc::channel();
    let progress = Progress::new(runs.len() as u64, "bench", true);
    let (halt, skip) = (Halt::default(), Skip::default());
    // Every run claimed, as a writer of a dataset claims it (a file append under a lock).
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("runs");
    std::fs::create_dir_all(sweep::dataset::names::state_dir(&dir)).unwrap();
    let claims = Claims::new(&dir, "bench", "", Default::default());
    let w = Workers {
        solver: &plan.spec.solver,
        jobs: Some(jobs),
        tx: &tx,
        progress: &progress,
        halt: &halt,
        skip: &skip,
        claims: &claims,
    };
    let rows = run_many(runs.par_iter().cloned(), &w, |_| ()).unwrap();
    drop(tx);
    assert_eq!(rx.iter().count(), runs.len());
    rows.len()
}

fn main() {
    let p = plan();
    let runs: Vec<PlannedRun> = (0..p.len).map(|i| p.run(i)).collect();
    let mut rate = [0.0; 2];
    for _ in 0..2 {
        for (k, jobs) in [1, 2].into_iter().enumerate() {
            let t = Instant::now();
            sweep(&runs, &p, jobs);
            rate[k] = f64::max(rate[k], runs.len() as f64 / t.elapsed().as_secs_f64());
        }
    }
    println!(
        "200 runs: --jobs 1 {:.1} runs/s, --jobs 2 {:.1} runs/s, speed-up {:.2}x (best of 2, interleaved)",
        rate[0],
        rate[1],
        rate[1] / rate[0]
    );
    divan::main();
}

#[divan::bench(args = [1, 2], sample_count = 3, sample_size = 1)]
fn sweep_200_runs(b: divan::Bencher, jobs: usize) {
    let p = plan();
    let runs: Vec<PlannedRun> = (0..p.len).map(|i| p.run(i)).collect();
    b.bench(|| sweep(&runs, &p, jobs));
}
