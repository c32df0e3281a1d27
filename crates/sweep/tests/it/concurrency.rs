//! Many writers on one dataset at once, killed and resumed at random: the dataset must hold every
//! run exactly once, as one uninterrupted process stores them, with the same boundary table.
//!
//! Three shards of `sweep run`, an unsharded `sweep run` over the same plan and a `sweep
//! boundary` search, all started together into one directory, SIGKILLed or SIGTERMed at seeded
//! random moments, resumed concurrently in random order until all finish. Every time, the
//! dataset must hold every run exactly once, with values identical to one uninterrupted process,
//! and the same boundary table.
//!
//! `WIPER_CONCURRENCY_ROUNDS` sets the number of trials (default 6; the ignored test runs 60,
//! with the seed `WIPER_CONCURRENCY_SEED` if set).

use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use crate::common::*;

/// A small deterministic generator (xorshift64*), so that the kill times are the same every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

fn spec() -> serde_json::Value {
    serde_json::json!({
        "name": "conc",
        "axes": {
            "h_d": {"values": [0.004, 0.006]},
            "theta0_deg": {"range": {"start": 4, "stop": 14, "step": 0.5}}
        },
        "span": {"seconds": 1.9},
        // What the writers store is under test, not the solver's accuracy: rtol 1e-6 is faster.
        "solver": {"rtol": 1e-6, "atol": 1e-7},
        // Continuation (one line scanned, one continued), not the scan of the own grid.
        "boundary": {"axis": "theta0_deg", "tol": 0.05, "scan_every": 2}
    })
}

/// The writers of one trial.
fn writer_args(spec: &str, out: &str) -> Vec<Vec<String>> {
    let mut v: Vec<Vec<String>> = (1..=3)
        .map(|k| {
            ["run", spec, "--out", out, "--shard", &format!("{k}/3"), "--resume", "--jobs", "1", "--quiet"]
                .map(String::from)
                .to_vec()
        })
        .collect();
    v.push(["run", spec, "--out", out, "--resume", "--jobs", "1", "--quiet"].map(String::from).to_vec());
    v.push(["boundary", spec, "--out", out, "--resume", "--jobs", "1", "--quiet"].map(String::from).to_vec());
    v
}

enum Fate {
    Live,
    Kill(Duration),
    Term(Duration),
}

/// Starts `writers` at once, applies each fate, and waits for all; returns how many were
/// interrupted (and so must run again).
fn round(writers: &[&Vec<String>], fates: &[Fate]) -> Vec<bool> {
    let start = Instant::now();
    let mut children: Vec<(Child, &Fate, bool)> = writers
        .iter()
        .zip(fates)
        .map(|(a, f)| (bin().args(a.iter()).stderr(Stdio::piped()).spawn().unwrap(), f, false))
        .collect();
    loop {
        let mut running = 0;
        for (c, fate, signalled) in children.iter_mut() {
            if c.try_wait().unwrap().is_some() {
                continue;
            }
            running += 1;
            match fate {
                Fate::Kill(t) if !*signalled && start.elapsed() >= *t => {
                    c.kill().unwrap();
                    *signalled = true;
                }
                Fate::Term(t) if !*signalled && start.elapsed() >= *t => {
                    std::process::Command::new("kill").args(["-TERM", &c.id().to_string()]).status().unwrap();
                    *signalled = true;
                }
                _ => {}
            }
        }
        if running == 0 {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    children
        .into_iter()
        .map(|(c, _, _)| {
            let o = c.wait_with_output().unwrap();
            let code = o.status.code();
            // 0: done; 1: interrupted by SIGTERM; 130: still running a second after it; None:
            // SIGKILL. Nothing else is acceptable.
            assert!(matches!(code, Some(0 | 1 | 130) | None), "a writer failed ({code:?}): {}", stderr(&o));
            code != Some(0)
        })
        .collect()
}

/// One trial; returns how many writers were interrupted along it.
fn trial(t: &Path, spec: &str, rng: &mut Rng, reference: &[sweep::columns::RunRow], table: &[u8], n: usize) -> usize {
    let out = t.join(format!("trial{n}"));
    let out_s = out.to_str().unwrap().to_string();
    let all = writer_args(spec, &out_s);
    let mut pending: Vec<&Vec<String>> = all.iter().collect();
    let (mut rounds, mut interrupted) = (0, 0);
    while !pending.is_empty() {
        rounds += 1;
        // Resume in a random order; later rounds kill less, and the last one not at all.
        for i in (1..pending.len()).rev() {
            pending.swap(i, rng.below(i as u64 + 1) as usize);
        }
        let fates: Vec<Fate> = pending
            .iter()
            .map(|_| {
                let t = Duration::from_millis(rng.below(900));
                match if rounds >= 4 { 9 } else { rng.below(3 + rounds) } {
                    0 => Fate::Kill(t),
                    1 => Fate::Term(t),
                    _ => Fate::Live,
                }
            })
            .collect();
        let again = round(&pending, &fates);
        interrupted += again.iter().filter(|a| **a).count();
        pending = pending.into_iter().zip(again).filter(|(_, a)| *a).map(|(w, _)| w).collect();
    }
    let dir = out.join("runs");
    let got = rows(&dir);
    if got.len() != reference.len() {
        let mut ids: Vec<String> = got.iter().map(|r| r.run_id.to_string()).collect();
        ids.sort();
        let dups: Vec<&String> = ids.windows(2).filter(|w| w[0] == w[1]).map(|w| &w[0]).collect();
        let want: std::collections::HashSet<_> = reference.iter().map(|r| r.run_id).collect();
        let extra: Vec<(String, u64)> =
            got.iter().filter(|r| !want.contains(&r.run_id)).map(|r| (r.run_id.to_string(), r.index)).collect();
        let keep = t.join(format!("kept-trial{n}"));
        let _ = std::process::Command::new("cp").args(["-a", out.to_str().unwrap(), keep.to_str().unwrap()]).status();
        panic!(
            "trial {n}: {} rows for {}; duplicated {dups:?}; not in the reference {extra:?}; files {:?}; copy at {}",
            got.len(),
            reference.len(),
            sweep::dataset::list(&dir).unwrap(),
            keep.display()
        );
    }
    assert_same(reference, &got, &format!("trial {n} ({rounds} rounds)"));
    let st = sweep(&["status", &out_s]);
    let text = String::from_utf8_lossy(&st.stdout).to_string();
    assert_eq!(st.status.code(), Some(0), "trial {n}: {text}");
    assert!(journals(&dir).is_empty(), "trial {n}: journals left");
    assert!(
        !sweep::dataset::state_files(&dir).unwrap().iter().any(|f| sweep::dataset::names::is_temp(f)),
        "trial {n}: temporary files left"
    );
    assert_eq!(boundary_data(&out.join("boundary.parquet")), table, "trial {n}: boundary table differs");
    interrupted
}

/// The data (not the metadata) of a boundary table, as CSV-like text bytes.
fn boundary_data(path: &Path) -> Vec<u8> {
    let f = std::fs::File::open(path).unwrap();
    let batches: Vec<_> = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f)
        .unwrap()
        .build()
        .unwrap()
        .map(Result::unwrap)
        .collect();
    format!("{batches:?}").into_bytes()
}

fn trials(n: usize, seed: u64) {
    let t = tempfile::tempdir().unwrap().keep();
    let t = &t;
    let spec = write_spec(t, "conc", &spec());
    let spec = spec.to_str().unwrap();
    // One uninterrupted process: the sweep, then the boundary search.
    let reference = t.join("reference");
    let r = reference.to_str().unwrap();
    ok(&["run", spec, "--out", r, "--quiet"]);
    ok(&["boundary", spec, "--out", r, "--quiet"]);
    let want = rows(&reference.join("runs"));
    assert!(want.len() > 42, "the boundary search adds runs to the grid's 42");
    let table = boundary_data(&reference.join("boundary.parquet"));
    let mut rng = Rng(seed);
    let interrupted: usize = (0..n).map(|i| trial(t, spec, &mut rng, &want, &table, i)).sum();
    let _ = std::fs::remove_dir_all(t);
    eprintln!(
        "{n} trials of 5 concurrent writers ({interrupted} interrupted mid-way), each row-for-row equal to one uninterrupted process"
    );
    assert!(interrupted >= n, "only {interrupted} writers interrupted in {n} trials: the test does not test");
}

#[test]
fn concurrent_writers_killed_and_resumed_store_every_run_once() {
    let n = std::env::var("WIPER_CONCURRENCY_ROUNDS").ok().and_then(|s| s.parse().ok()).unwrap_or(6);
    trials(n, 0x5eed_0001);
}

#[test]
#[ignore = "long: 60 trials (about 2 minutes on 2 cores); run with --ignored"]
fn concurrent_writers_many_trials() {
    let seed = std::env::var("WIPER_CONCURRENCY_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x5eed_0002);
    trials(60, seed);
}
