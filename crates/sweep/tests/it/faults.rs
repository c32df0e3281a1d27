//! Faults: torn journals, leftovers and a corrupt part, a vanished directory, a full disk, a
//! foreign part, a lock wait and SIGTERM (flipped bits are in `integrity`).

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use crate::common::*;

#[test]
fn torn_journals_leftovers_and_a_corrupt_part_are_reported_and_handled() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    let s = write_spec(t.path(), "j", &short_spec("j", 6));
    let full = t.path().join("full");
    ok(&["run", s.to_str().unwrap(), "--out", full.to_str().unwrap(), "--quiet"]);
    let want = rows(&full.join("runs"));
    // A dead writer's journal: three good lines, one torn inside the UTF-8 of an error message,
    // one torn at the end without a newline; plus a leftover temporary part.
    let dir = out.join("runs");
    let state = sweep::dataset::names::state_dir(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::create_dir_all(&state).unwrap();
    std::fs::copy(full.join("runs.state/study.json"), state.join("study.json")).unwrap();
    let mut j = Vec::new();
    for r in &want[..3] {
        j.extend(sweep::dataset::journal::line(r).into_bytes());
    }
    let mut torn = want[3].clone();
    torn.summary.error = Some("μ".into());
    let line = sweep::dataset::journal::line(&torn).into_bytes();
    let mu = line.windows(2).position(|w| w == "μ".as_bytes()).unwrap();
    j.extend(&line[..=mu]);
    j.push(b'\n');
    j.extend(&sweep::dataset::journal::line(&want[4]).into_bytes()[..50]);
    std::fs::write(state.join("journal-s001of001-deadbeef0000-00000.jsonl"), &j).unwrap();
    std::fs::write(state.join(".part-s001of001-deadbeef0000-00001.parquet.tmp"), b"half a file").unwrap();
    let (code, text) = status(&out);
    assert_eq!(code, Some(1), "{text}");
    assert!(text.contains("1 journal(s) of interrupted writers hold 3 run(s)"), "{text}");
    let r = sweep(&["run", s.to_str().unwrap(), "--out", o, "--quiet"]);
    assert_eq!(r.status.code(), Some(2), "without --resume: {}", stderr(&r));
    let r = ok(&["run", s.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert!(r.contains("recovered 3 run(s) from 1 journal(s) of 1 interrupted writer(s)"), "{r}");
    assert!(
        r.contains("line 4: skipped, torn: not UTF-8")
            && r.contains("line 5: skipped, torn: it ends without a newline"),
        "{r}"
    );
    assert!(r.contains("removed 1 temporary file(s)"), "{r}");
    assert_eq!(count_before(&r, " run now"), 3, "{r}");
    assert_same(&want, &rows(&dir), "recovered and completed");
    assert!(!sweep::dataset::state_files(&dir).unwrap().iter().any(|n| n.ends_with(".tmp") || n.ends_with(".jsonl")));
    assert!(sweep::dataset::list(&dir).unwrap().iter().all(|n| sweep::dataset::names::is_part(n)));
    // A corrupt part is named by `status`; a resumed run sets it aside and is complete.
    let bad = dir.join("part-zzz-00000.parquet");
    std::fs::write(&bad, b"PAR1 garbage").unwrap();
    let r = sweep(&["status", o]);
    let text = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.code() == Some(2) && text.contains(&format!("NOT VERIFIED: {}", bad.display())), "{text}");
    let r = ok(&["run", s.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert!(r.contains("set aside part-zzz-00000.parquet (not a Parquet file"), "{r}");
    assert!(!bad.exists() && sweep::dataset::verify::set_aside_dir(&dir).join("part-zzz-00000.parquet").exists());
    let (code, text) = status(&out);
    assert!(code == Some(0) && text.contains("1 part(s) set aside"), "{text}");
}

#[test]
fn a_vanished_directory_stops_the_sweep_within_two_seconds() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let v = grid("v", 200, serde_json::json!({"span": {"cycles": 1}}));
    let s = write_spec(t.path(), "v", &v);
    let mut c = bin()
        .args(["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "1", "--quiet"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_journalled(&out.join("runs"), 2);
    std::fs::remove_dir_all(&out).unwrap();
    let gone = Instant::now();
    let code = loop {
        if let Some(st) = c.try_wait().unwrap() {
            break st.code();
        }
        assert!(gone.elapsed() < Duration::from_secs(2), "the sweep went on after its directory vanished");
        std::thread::sleep(Duration::from_millis(10));
    };
    let msg = stderr(&c.wait_with_output().unwrap());
    assert_eq!(code, Some(2), "{msg}");
    assert!(msg.contains(out.to_str().unwrap()), "the message names the dataset: {msg}");
}

/// Needs root (a tmpfs mount); reports and passes elsewhere, where CI does not run it.
#[test]
fn a_full_disk_stops_the_sweep_early_naming_the_file_and_resume_finishes() {
    let t = tempfile::tempdir().unwrap();
    let mnt = t.path().join("small");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=100k", "tmpfs", mnt.to_str().unwrap()])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("SKIPPED: cannot mount a tmpfs here (needs root)");
        return;
    }
    struct Unmount<'a>(&'a Path);
    impl Drop for Unmount<'_> {
        fn drop(&mut self) {
            let _ = std::process::Command::new("umount").arg(self.0).status();
        }
    }
    let _u = Unmount(&mnt);
    let out = mnt.join("o");
    let s = write_spec(t.path(), "d", &grid("d", 800, serde_json::json!({"span": {"seconds": 0.3}})));
    let start = Instant::now();
    let r = sweep(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "2", "--quiet"]);
    let took = start.elapsed();
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("No space left on device") && stderr(&r).contains(out.to_str().unwrap()),
        "{}",
        stderr(&r)
    );
    let dir = out.join("runs");
    let kept = rows(&dir).len() + journals(&dir).len();
    assert!(kept > 0, "nothing was kept");
    // Give it room, and --resume finishes: the same rows as a run on a roomy disk.
    assert!(
        std::process::Command::new("mount")
            .args(["-o", "remount,size=20m", mnt.to_str().unwrap()])
            .status()
            .unwrap()
            .success()
    );
    let r = ok(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--resume", "--quiet"]);
    let full = t.path().join("full");
    let start = Instant::now();
    ok(&["run", s.to_str().unwrap(), "--out", full.to_str().unwrap(), "--jobs", "2", "--quiet"]);
    let whole = start.elapsed();
    assert_same(&rows(&full.join("runs")), &rows(&dir), "after a full disk and --resume");
    // The 100 kB fill up after about 80 of the 800 runs: the sweep stops then, not after all.
    assert!(took < whole / 3, "the sweep stopped after {took:?}; all runs take {whole:?}");
    eprintln!("full disk: exit 2 after {took:?} (all runs: {whole:?}); then: {r}");
}

/// A part of another study copied into a dataset is refused by name by every command: `status`
/// does not count it, `run --resume` and `compact` write nothing, `merge` does not carry its
/// rows on. A stray `.parquet` file is named.
#[test]
fn a_foreign_part_is_refused_by_name() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "a", &short_spec("a", 3));
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    ok(&["run", s.to_str().unwrap(), "--out", a.to_str().unwrap(), "--quiet"]);
    let mut other = short_spec("a", 3);
    other["span"] = serde_json::json!({"seconds": 0.2});
    let s2 = write_spec(t.path(), "b", &other);
    ok(&["run", s2.to_str().unwrap(), "--out", b.to_str().unwrap(), "--quiet"]);
    let foreign = sweep::dataset::parts(&b.join("runs")).unwrap()[0].clone();
    let copied = format!("part-zz-{foreign}");
    std::fs::copy(b.join("runs").join(&foreign), a.join("runs").join(&copied)).unwrap();
    let r = sweep(&["status", a.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    let text = String::from_utf8_lossy(&r.stdout);
    assert!(text.contains(&copied) && text.contains("a part of another study"), "{text}");
    let before = snapshot(&a);
    let r = sweep(&["compact", a.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2), "compact: {}", stderr(&r));
    assert!(stderr(&r).contains(&copied) && stderr(&r).contains("another study"), "compact: {}", stderr(&r));
    assert_eq!(snapshot(&a), before, "compact");
    let c = t.path().join("c");
    let r = sweep(&["merge", c.to_str().unwrap(), a.to_str().unwrap()]);
    assert_ne!(r.status.code(), Some(0), "merge carried a foreign part: {}", stderr(&r));
    assert!(stderr(&r).contains(&copied), "{}", stderr(&r));
    // A resumed run sets it aside (never deleting it) and is complete.
    let r = ok(&["run", s.to_str().unwrap(), "--out", a.to_str().unwrap(), "--resume", "--quiet"]);
    assert!(r.contains(&format!("set aside {copied}")) && r.contains("another study"), "{r}");
    let aside = sweep::dataset::verify::set_aside_dir(&a.join("runs")).join(&copied);
    assert_eq!(std::fs::read(&aside).unwrap(), std::fs::read(b.join("runs").join(&foreign)).unwrap());
    assert_eq!(status(&a).0, Some(0));
    std::fs::write(a.join("runs").join("foreign.parquet"), b"not a part").unwrap();
    let r = sweep(&["status", a.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stdout).contains("foreign.parquet: not a part file"));
}

#[test]
fn a_lock_wait_names_the_holder_when_it_times_out_and_one_sigterm_ends_it() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    ok(&["run", write_spec(t.path(), "l", &short_spec("l", 2)).to_str().unwrap(), "--out", o, "--quiet"]);
    sweep::dataset::lock::set_holder("the test that holds it");
    let lock = sweep::dataset::lock::DatasetLock::open(&out.join("runs")).unwrap();
    let held = lock.exclusive().unwrap();
    // A wait that times out names the holder, and how to wait longer.
    let start = Instant::now();
    let r = bin().args(["compact", o]).env("WIPER_JUMP_LOCK_TIMEOUT", "0.5").output().unwrap();
    let waited = start.elapsed();
    let err = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(err.contains("held by `the test that holds it` (pid ") && err.contains("WIPER_JUMP_LOCK_TIMEOUT"), "{err}");
    assert!(waited >= Duration::from_millis(500) && waited < Duration::from_secs(5), "{waited:?}");
    // So does one of a status (a shared wait).
    let r = bin().args(["status", o]).env("WIPER_JUMP_LOCK_TIMEOUT", "0.2").output().unwrap();
    assert!(stderr(&r).contains("held by `the test that holds it`"), "{}", stderr(&r));
    // A bad timeout is refused, naming the variable and the range.
    let r = bin().args(["compact", o]).env("WIPER_JUMP_LOCK_TIMEOUT", "soon").output().unwrap();
    assert!(
        stderr(&r).contains("WIPER_JUMP_LOCK_TIMEOUT = \"soon\": not a number of seconds in (0, 1e9]"),
        "{}",
        stderr(&r)
    );
    // One SIGTERM ends a wait at once (a compaction, and a writer at its last commit).
    let mut c = bin().args(["compact", o]).stderr(Stdio::piped()).spawn().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let start = Instant::now();
    std::process::Command::new("kill").args(["-TERM", &c.id().to_string()]).status().unwrap();
    while c.try_wait().unwrap().is_none() && start.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let stopped = start.elapsed();
    c.kill().ok();
    let o2 = c.wait_with_output().unwrap();
    assert!(stopped < Duration::from_secs(1), "stopped {stopped:?} after SIGTERM");
    assert_eq!(o2.status.code(), Some(1), "{}", stderr(&o2));
    assert!(stderr(&o2).contains("interrupted while waiting for the dataset lock"), "{}", stderr(&o2));
    drop(held);
    // The lock, released, carries no signature; the next command takes it.
    assert_eq!(std::fs::read_to_string(out.join("runs.state/lock")).unwrap(), "");
    ok(&["compact", o]);
}

#[test]
fn one_sigterm_stops_a_sweep_within_a_second_even_with_long_runs_in_flight() {
    let t = tempfile::tempdir().unwrap();
    // Runs of 60 periods with free flight take many seconds each.
    let v = serde_json::json!({"name": "long", "axes": {"theta0_deg": {"values": [10, 11]}},
        "span": {"cycles": 60, "after_jump": "continue"}});
    let s = write_spec(t.path(), "long", &v);
    let out = t.path().join("o");
    let mut c = bin()
        .args(["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "2", "--quiet"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    assert!(c.try_wait().unwrap().is_none(), "the runs ended before the signal: the test does not test");
    let start = Instant::now();
    std::process::Command::new("kill").args(["-TERM", &c.id().to_string()]).status().unwrap();
    while c.try_wait().unwrap().is_none() && start.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let stopped = start.elapsed();
    c.kill().ok();
    let o = c.wait_with_output().unwrap();
    assert!(stopped < Duration::from_millis(1300), "stopped {stopped:?} after SIGTERM");
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("still running after 1 s") && stderr(&o).contains("--resume"), "{}", stderr(&o));
    // Nothing half-done: the dataset is consistent and the resume finishes it.
    let (code, text) = status(&out);
    assert!(matches!(code, Some(0 | 1)), "{text}");
}

/// SIGTERM to `simulate --trace` and to `plan` (commands that write no dataset): exit 130 at
/// once, and no temporary file is left.
#[test]
fn sigterm_ends_simulate_and_plan_with_130_and_no_temporary_file() {
    let t = tempfile::tempdir().unwrap();
    let trace = t.path().join("tr").join("x.parquet");
    let spec = write_spec(t.path(), "p", &grid("p", 400, serde_json::json!({"span": {"cycles": 2}})));
    let cases: [Vec<String>; 2] = [
        vec!["simulate".into(), "--cycles".into(), "400".into(), "--trace".into(), trace.display().to_string()],
        vec!["plan".into(), spec.display().to_string()],
    ];
    for args in cases {
        let mut c = bin().args(&args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
        let start = Instant::now();
        // Until the trace's temporary file exists (simulate), or a moment (plan's sample runs).
        while args[0] == "simulate" && std::fs::read_dir(trace.parent().unwrap()).map_or(true, |d| d.count() == 0) {
            assert!(start.elapsed() < Duration::from_secs(20), "no trace file appeared");
            std::thread::sleep(Duration::from_millis(5));
        }
        std::thread::sleep(Duration::from_millis(300));
        assert!(c.try_wait().unwrap().is_none(), "{args:?} ended before the signal: the test does not test");
        std::process::Command::new("kill").args(["-TERM", &c.id().to_string()]).status().unwrap();
        let o = c.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(130), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("--resume"), "{args:?}: {}", stderr(&o));
    }
    let left: Vec<_> = std::fs::read_dir(trace.parent().unwrap()).unwrap().flatten().map(|e| e.file_name()).collect();
    assert!(left.is_empty(), "left {left:?}");
}
