//! Writers that share a dataset claim each run before computing it: however small the sweep,
//! concurrent `--resume` writers compute every run once, and a dead writer's claims are taken
//! over by the living.

use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use crate::common::*;

fn spawn(args: &[&str]) -> Child {
    bin().args(args).stderr(Stdio::piped()).spawn().unwrap()
}

/// Three identical `sweep run --resume` of 60 short runs started at once (the sweep below a
/// part's 256 runs, where writers saw each other's runs only at their last commit): the runs
/// they computed add up to 60, none computed twice, and the dataset equals one process's.
#[test]
fn concurrent_writers_of_a_small_sweep_compute_each_run_once() {
    let t = tempfile::tempdir().unwrap();
    let spec = write_spec(t.path(), "small", &short_spec("small", 60));
    let (s, one, shared) = (spec.to_str().unwrap(), t.path().join("one"), t.path().join("shared"));
    ok(&["run", s, "--out", one.to_str().unwrap(), "--quiet"]);
    let out = shared.to_str().unwrap();
    let writers: Vec<Child> =
        (0..3).map(|_| spawn(&["run", s, "--out", out, "--resume", "--jobs", "1", "--quiet"])).collect();
    let reports: Vec<String> = writers
        .into_iter()
        .map(|c| {
            let o = c.wait_with_output().unwrap();
            assert!(o.status.success(), "{}", stderr(&o));
            stderr(&o)
        })
        .collect();
    let ran: Vec<usize> = reports.iter().map(|r| count_before(r, " run now")).collect();
    for r in &reports {
        assert!(!r.contains("computed twice") || count_before(r, " computed twice") == 0, "a run computed twice: {r}");
    }
    assert_eq!(ran.iter().sum::<usize>(), 60, "runs computed by the three writers: {ran:?}\n{reports:#?}");
    assert_same(&rows(&one.join("runs")), &rows(&shared.join("runs")), "three writers sharing the work");
    assert_eq!(status(&shared).0, Some(0));
    eprintln!("60 runs computed {ran:?} by three concurrent writers");
}

/// A writer SIGKILLed while another shares its sweep: the other takes over the runs the dead
/// one had claimed, finishes complete, and a dead writer's claims file is removed by the next
/// command that opens the dataset.
#[test]
fn a_dead_writers_claims_are_taken_over() {
    let t = tempfile::tempdir().unwrap();
    let spec = write_spec(t.path(), "takeover", &grid("takeover", 40, serde_json::json!({"span": {"seconds": 1.0}})));
    let (s, out) = (spec.to_str().unwrap(), t.path().join("out"));
    let o = out.to_str().unwrap();
    let mut a = spawn(&["run", s, "--out", o, "--resume", "--jobs", "1", "--quiet"]);
    let dir = out.join("runs");
    wait_for_journalled(&dir, 3);
    let b = spawn(&["run", s, "--out", o, "--resume", "--jobs", "1", "--quiet"]);
    // Both claim; a dies with a claim in flight.
    let state = sweep::dataset::names::state_dir(&dir);
    let start = Instant::now();
    while sweep::dataset::state_files(&dir).unwrap().iter().filter(|n| n.starts_with("claims-")).count() < 2 {
        assert!(start.elapsed() < Duration::from_secs(60), "the second writer never claimed a run");
        std::thread::sleep(Duration::from_millis(2));
    }
    a.kill().unwrap();
    a.wait().unwrap();
    let ob = b.wait_with_output().unwrap();
    assert!(ob.status.success(), "{}", stderr(&ob));
    let stored = rows(&dir);
    let mut ids: Vec<_> = stored.iter().map(|r| r.run_id).collect();
    ids.dedup();
    assert_eq!((stored.len(), ids.len()), (40, 40), "every run once, the dead writer's claimed ones too");
    // The dead writer's journal and claims are left, `status` says so, and the next opener
    // recovers and removes them.
    assert!(sweep::dataset::state_files(&dir).unwrap().iter().any(|n| n.starts_with("claims-")), "{state:?}");
    let (_, text) = status(&out);
    assert!(text.contains("1 claims file(s) of dead writers"), "{text}");
    let r = ok(&["run", s, "--out", o, "--resume", "--quiet"]);
    assert!(r.contains("removed 1 claims file(s) of dead writers"), "{r}");
    assert!(!sweep::dataset::state_files(&dir).unwrap().iter().any(|n| n.starts_with("claims-")));
    assert_eq!(status(&out).0, Some(0));
}
