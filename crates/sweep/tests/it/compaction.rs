//! `sweep compact` killed at any moment, cut in its swap, beside writers and a boundary search,
//! and what readers of the runs directory see meanwhile.

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use crate::common::*;

#[test]
fn compaction_killed_at_any_moment_loses_no_row() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    let s = write_spec(t.path(), "c", &short_spec("c", 24));
    ok(&["run", s.to_str().unwrap(), "--out", o, "--quiet"]);
    let dir = out.join("runs");
    let want = rows(&dir);
    // Many parts: the one part copied 60 times (duplicates) and the runs spread over a few.
    let p = sweep::dataset::parts(&dir).unwrap()[0].clone();
    for i in 0..60 {
        std::fs::copy(dir.join(&p), dir.join(format!("part-copy{i:04}-00000.parquet"))).unwrap();
    }
    // How long one compaction of it takes (on a copy): the kills are spread over that time.
    let probe = t.path().join("probe");
    copy_dir(&dir, &probe.join("runs"));
    let start = Instant::now();
    ok(&["compact", probe.to_str().unwrap(), "--max-rows", "7"]);
    let full = start.elapsed();
    let mut kills = 0;
    for k in 0..12u32 {
        let mut c = bin().args(["compact", o, "--max-rows", "7"]).stderr(Stdio::null()).spawn().unwrap();
        let start = Instant::now();
        let at = full * (2 * k + 1) / 24;
        while start.elapsed() < at && c.try_wait().unwrap().is_none() {
            std::thread::sleep(Duration::from_millis(1));
        }
        if c.try_wait().unwrap().is_none() {
            c.kill().unwrap();
            kills += 1;
        }
        c.wait().unwrap();
        // Whatever the moment, status sees every run (maybe duplicated, never missing).
        let (code, text) = status(&out);
        assert!(matches!(code, Some(0) | Some(3)), "after kill {k}: {text}");
        assert!(text.contains("total: 24 expected, 24 stored, 0 missing"), "after kill {k}: {text}");
        let mut got = rows(&dir);
        got.dedup_by(|a, b| a.run_id == b.run_id);
        assert_same(&want, &got, &format!("after kill {k}"));
    }
    eprintln!("{kills} of 12 compactions killed, at moments spread over one compaction's {full:?}");
    assert!(kills >= 3, "only {kills} compactions were killed mid-way: the test does not test");
    ok(&["compact", o, "--max-rows", "7"]);
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    assert_eq!(sweep::dataset::parts(&dir).unwrap().len(), 4, "24 rows in parts of at most 7");
    assert_same(&want, &rows(&dir), "compacted");
}

#[test]
fn a_writer_keeps_journalling_while_another_process_holds_the_lock() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let s = write_spec(t.path(), "w", &grid("w", 700, serde_json::json!({"span": {"seconds": 0.05}})));
    let dir = out.join("runs");
    // Create the dataset, then hold its lock as a compaction would.
    ok(&[
        "run",
        write_spec(t.path(), "w0", &grid("w", 1, serde_json::json!({"span": {"seconds": 0.05}}))).to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let lock = sweep::dataset::lock::DatasetLock::open(&dir).unwrap();
    let mut c = bin()
        .args(["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "1", "--resume", "--quiet"])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for_journalled(&dir, 1);
    let held = lock.exclusive().unwrap();
    // The writer cannot commit at 256 runs, but goes on journalling.
    wait_for_journalled(&dir, 400);
    let lines: usize = journals(&dir)
        .iter()
        .map(|j| {
            std::fs::read(sweep::dataset::names::state_dir(&dir).join(j))
                .unwrap()
                .iter()
                .filter(|b| **b == b'\n')
                .count()
        })
        .sum();
    assert!(lines >= 400, "{lines} runs journalled while the lock was held");
    c.kill().unwrap();
    c.wait().unwrap();
    drop(held);
    let r = ok(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--resume", "--quiet"]);
    assert!(count_before(&r, " run(s) from ") >= 400, "{r}");
    assert_eq!(status(&out).0, Some(0));
}

#[test]
fn a_boundary_search_runs_alongside_compactions() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    let v = serde_json::json!({
        "name": "bc", "axes": {"h_d": {"values": [0.004, 0.006]}, "theta0_deg": {"range": {"start": 4, "stop": 12, "step": 1}}},
        // Every line scanned (`scan_every` 1): a search long enough for compactions to run alongside.
        "span": {"seconds": 2.5}, "boundary": {"axis": "theta0_deg", "tol": 0.002, "scan_every": 1}
    });
    let s = write_spec(t.path(), "bc", &v);
    ok(&["run", s.to_str().unwrap(), "--out", o, "--quiet"]);
    ok(&["compact", o, "--max-rows", "2"]);
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let compactor = {
        let (stop, o) = (stop.clone(), o.to_string());
        std::thread::spawn(move || {
            let mut n = 0;
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                assert!(sweep(&["compact", &o, "--max-rows", "3"]).status.success());
                n += 1;
            }
            n
        })
    };
    let r = sweep(&["boundary", s.to_str().unwrap(), "--out", o, "--resume", "--jobs", "1", "--quiet"]);
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let compactions = compactor.join().unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    eprintln!("{compactions} compactions ran alongside the search");
    assert!(compactions >= 2, "only {compactions} compactions ran alongside");
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    // Another boundary section supersedes the first: the status is complete again after it.
    let mut v2 = v.clone();
    v2["boundary"]["tol"] = serde_json::json!(0.1);
    ok(&["boundary", write_spec(t.path(), "bc2", &v2).to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    assert_eq!(text.matches("boundary `bc`").count(), 1, "{text}");
}

/// What a reader of `runs/*.parquet` reads: the ids of every part listed, or `None` where a
/// listed part vanished before it was read (a reader then reads again).
/// The run ids of every file in `dir`, as a reader of the directory sees them (`None` when a
/// file vanished between the listing and its read); a file that is not a part of the study
/// (so would break or mislead a directory reader) panics.
fn glob_read(dir: &Path) -> Option<Vec<sweep::id::RunId>> {
    let (mut ids, study) = (Vec::new(), sweep::dataset::study::Study::load(dir).ok()??.fingerprint());
    for name in sweep::dataset::list(dir).ok()? {
        assert!(sweep::dataset::names::is_part(&name), "{name} in {}: not a part", dir.display());
        match sweep::parquet_io::read_ids(&dir.join(&name), &study) {
            Ok(v) => ids.extend(v),
            Err(sweep::error::SweepError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
                return None;
            }
            Err(e) => panic!("{e}"),
        }
    }
    ids.sort_unstable();
    Some(ids)
}

/// Reads `dir` as a glob reader would until `stop`; returns (reads, reads that saw a run twice,
/// the first read that missed a run of `want` or saw one of no run, if any).
fn read_along(
    dir: std::path::PathBuf,
    want: Vec<sweep::id::RunId>,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> std::thread::JoinHandle<(usize, usize, Option<String>)> {
    std::thread::spawn(move || {
        let (mut reads, mut twice, mut wrong) = (0, 0, None);
        while !stop.load(std::sync::atomic::Ordering::Relaxed) {
            let Some(mut ids) = glob_read(&dir) else { continue };
            reads += 1;
            let n = ids.len();
            ids.dedup();
            twice += usize::from(ids.len() < n);
            if wrong.is_none() && !ids.iter().all(|id| want.binary_search(id).is_ok()) {
                wrong = Some(format!("read {reads}: a run of no plan"));
            }
            if wrong.is_none() && ids.len() < want.len() {
                wrong = Some(format!("read {reads}: {} of {} runs", ids.len(), want.len()));
            }
        }
        (reads, twice, wrong)
    })
}

#[test]
fn readers_never_miss_a_run_while_compactions_are_killed_and_never_see_one_twice_from_a_merge() {
    let t = tempfile::tempdir().unwrap();
    let out = one_run_per_part(t.path(), 24);
    let o = out.to_str().unwrap();
    let dir = out.join("runs");
    assert_eq!(sweep::dataset::parts(&dir).unwrap().len(), 24);
    let mut want = glob_read(&dir).unwrap();
    want.dedup();
    assert_eq!(want.len(), 24);
    let values = rows(&dir);

    // Compactions killed at seeded moments, each followed by a reader's look before the next
    // command repairs what the kill left.
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let reader = read_along(dir.clone(), want.clone(), stop.clone());
    let (mut kills, mut swaps, mut cut_swaps) = (0, Vec::new(), 0);
    for k in 0..24u64 {
        // 24 parts → 4 → 24 → …: every compaction rewrites every part.
        let max_rows = if k % 2 == 0 { "7" } else { "1" };
        let mut c = bin().args(["compact", o, "--max-rows", max_rows]).stderr(Stdio::piped()).spawn().unwrap();
        // Killed at 24 moments spread over a compaction (every fourth let finish).
        let at = if k % 4 == 3 { Duration::from_secs(60) } else { Duration::from_micros(6_000 * (k * 7 % 24)) };
        let start = Instant::now();
        while start.elapsed() < at && c.try_wait().unwrap().is_none() {
            std::thread::sleep(Duration::from_micros(200));
        }
        if c.try_wait().unwrap().is_none() {
            c.kill().unwrap();
            kills += 1;
        }
        let done = c.wait_with_output().unwrap();
        let err = stderr(&done);
        if let Some(us) = err.split("replaced the old in one exchange of directories (").nth(1) {
            swaps.push(us.split(' ').next().unwrap().parse::<f64>().unwrap());
        }
        std::thread::sleep(Duration::from_millis(5));
        let (code, text) = status(&out);
        assert_eq!(code, Some(0), "after compaction {k}: {text}");
        cut_swaps += usize::from(text.contains("killed after their commit"));
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let (reads, twice, wrong) = reader.join().unwrap();
    eprintln!(
        "{reads} reads along 24 compactions ({kills} killed, {cut_swaps} after their commit): {twice} saw a run twice; exchanges took {swaps:?} µs"
    );
    assert!(wrong.is_none(), "{}", wrong.unwrap());
    assert_eq!(twice, 0, "a reader saw a run twice during a compaction");
    assert!(!swaps.is_empty(), "no compaction exchanged its directories");
    assert!(kills >= 8 && reads >= 100, "{kills} kills, {reads} reads: the test does not test");
    assert_same(&values, &rows(&dir), "after the compactions");

    // Merges into a new dataset, killed and repeated until it holds every run: each part is
    // published whole and holds only runs the destination lacks.
    let into = t.path().join("m");
    let into_runs = into.join("runs");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let (tx, rx) = std::sync::mpsc::channel();
    let watcher = {
        let (dir, stop) = (into_runs.clone(), stop.clone());
        std::thread::spawn(move || {
            let (mut reads, mut twice) = (0, 0);
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                if let Some(mut ids) = glob_read(&dir) {
                    reads += 1;
                    let n = ids.len();
                    ids.dedup();
                    twice += usize::from(ids.len() < n);
                }
            }
            tx.send((reads, twice)).unwrap();
        })
    };
    let mut merges = 0;
    loop {
        merges += 1;
        let mut c =
            bin().args(["merge", into.to_str().unwrap(), o, "--max-rows", "1"]).stderr(Stdio::null()).spawn().unwrap();
        std::thread::sleep(Duration::from_millis(3 * merges));
        let killed = c.try_wait().unwrap().is_none();
        if killed {
            c.kill().unwrap();
        }
        c.wait().unwrap();
        if !killed && status(&into).0 == Some(0) {
            break;
        }
        assert!(merges < 200, "the merge never finished");
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    watcher.join().unwrap();
    let (reads, twice) = rx.recv().unwrap();
    eprintln!("{reads} reads along {merges} merges: {twice} saw a run twice");
    assert_eq!(twice, 0, "a reader saw a run twice during a merge");
    assert!(merges >= 3 && reads >= 100, "{merges} merges, {reads} reads: the test does not test");
    assert_same(&values, &rows(&into_runs), "merged");
}

/// Where the filesystem cannot exchange directories, the swap renames the parts one by one: a
/// compaction killed in the middle of that is completed by `status` the same way.
#[test]
fn a_compaction_cut_in_its_swap_is_reported_and_completed_by_status() {
    let t = tempfile::tempdir().unwrap();
    let out = one_run_per_part(t.path(), 12);
    let dir = out.join("runs");
    let values = rows(&dir);
    // The state a SIGKILL in the middle of a swap leaves: the old parts all visible, two of the
    // four new ones renamed into place, the log that lists them.
    let before = t.path().join("before");
    copy_dir(&dir, &before);
    ok(&["compact", out.to_str().unwrap(), "--max-rows", "3"]);
    let new = sweep::dataset::parts(&dir).unwrap();
    let old = sweep::dataset::parts(&before).unwrap();
    assert_eq!((old.len(), new.len()), (12, 4));
    let temp = |n: &str| format!(".{n}.tmp");
    let state = sweep::dataset::names::state_dir(&dir);
    for (i, n) in new.iter().enumerate() {
        if i >= 2 {
            std::fs::rename(dir.join(n), state.join(temp(n))).unwrap();
        }
    }
    for n in &old {
        std::fs::copy(before.join(n), dir.join(n)).unwrap();
    }
    let log = serde_json::json!({"new": new.iter().map(|n| [temp(n), n.clone()]).collect::<Vec<_>>(), "old": old});
    std::fs::write(state.join("compact-compact-0123456789ab.json"), log.to_string()).unwrap();
    // Readers now see six runs twice, until the next command.
    let ids = glob_read(&dir).unwrap();
    assert_eq!(ids.len(), 18, "12 runs, 6 of them twice");
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("completed 1 compaction(s) killed after their commit"), "{text}");
    assert_eq!(glob_read(&dir).unwrap().len(), 12);
    assert_eq!(sweep::dataset::parts(&dir).unwrap(), new);
    assert_same(&values, &rows(&dir), "after the completed compaction");
    assert!(
        sweep::dataset::state_files(&dir).unwrap().iter().all(|n| !n.ends_with(".tmp") && !n.starts_with("compact"))
    );
    assert!(sweep::dataset::list(&dir).unwrap().iter().all(|n| sweep::dataset::names::is_part(n)));
}

/// A compaction killed anywhere in its exchange of directories: while it staged the new parts
/// beside the runs directory (some in `next/`, some still under their temporary names), or after
/// the exchange with the old directory not yet removed. In each state a reader sees every run
/// exactly once, and `status` completes it.
#[test]
fn a_compaction_killed_anywhere_in_its_exchange_leaves_each_run_once() {
    let t = tempfile::tempdir().unwrap();
    let out = one_run_per_part(t.path(), 12);
    let dir = out.join("runs");
    let values = rows(&dir);
    let before = t.path().join("before");
    copy_dir(&dir, &before);
    ok(&["compact", out.to_str().unwrap(), "--max-rows", "3"]);
    let after = t.path().join("after");
    copy_dir(&dir, &after);
    let (old, new) = (sweep::dataset::parts(&before).unwrap(), sweep::dataset::parts(&after).unwrap());
    assert_eq!((old.len(), new.len()), (12, 4));
    let temp = |n: &str| format!(".{n}.tmp");
    let state = sweep::dataset::names::state_dir(&dir);
    let next = state.join("next");
    let log = serde_json::json!({"new": new.iter().map(|n| [temp(n), n.clone()]).collect::<Vec<_>>(), "old": old});
    for staged in [0, 2, 4, 5] {
        // 0, 2 or 4 new parts staged (the rest under their temporary names); 5: exchanged, the
        // old directory still in `next/`.
        let _ = std::fs::remove_dir_all(&dir);
        let _ = std::fs::remove_dir_all(&next);
        std::fs::create_dir_all(&next).unwrap();
        let (inside, beside) = if staged == 5 { (&after, &before) } else { (&before, &after) };
        copy_dir(inside, &dir);
        for (i, n) in sweep::dataset::parts(beside).unwrap().iter().enumerate() {
            let to = if staged == 5 || i < staged { next.join(n) } else { state.join(temp(n)) };
            std::fs::copy(beside.join(n), to).unwrap();
        }
        std::fs::write(state.join("compact-compact-0123456789ab.json"), log.to_string()).unwrap();
        assert_eq!(glob_read(&dir).unwrap().len(), 12, "staged {staged}: a reader sees each run once");
        let (code, text) = status(&out);
        assert_eq!(code, Some(0), "staged {staged}: {text}");
        assert!(text.contains("completed 1 compaction(s) killed after their commit"), "{text}");
        assert_eq!(sweep::dataset::parts(&dir).unwrap(), new, "staged {staged}");
        assert_same(&values, &rows(&dir), "after the completed compaction");
        assert!(!next.exists(), "staged {staged}: next/ left");
        let left = sweep::dataset::state_files(&dir).unwrap();
        assert!(left.iter().all(|n| !n.ends_with(".tmp") && !n.starts_with("compact")), "{left:?}");
    }
}
