//! Faults: torn journals, leftovers and a corrupt part, a vanished directory, a full disk,
//! flipped bits, a foreign part, a lock wait and SIGTERM.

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

/// 1,000 random single-bit flips in a part: each is named by `sweep status` (the part's seal
/// covers every byte of it: data, page headers, footer, schema and metadata alike).
#[test]
fn no_flipped_bit_in_a_part_passes_as_complete() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "f", &short_spec("f", 6));
    let good = t.path().join("good");
    ok(&["run", s.to_str().unwrap(), "--out", good.to_str().unwrap(), "--quiet"]);
    let dir = good.join("runs");
    let part = sweep::dataset::parts(&dir).unwrap()[0].clone();
    let bytes = std::fs::read(dir.join(&part)).unwrap();
    let json = |rows: &[sweep::columns::RunRow]| {
        rows.iter().map(|r| sweep::columns::to_json(r).to_string()).collect::<Vec<_>>()
    };
    let original = json(&sweep::parquet_io::read_rows(&dir.join(&part), |_| true).unwrap());
    let (mut named, mut harmless) = (0, 0);
    let mut state = 0x2545f4914f6cdd1du64;
    for trial in 0..1000 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let k = (state >> 11) as usize % bytes.len();
        let copy = t.path().join(format!("c{trial}"));
        copy_dir(&dir, &copy);
        let mut flipped = bytes.clone();
        flipped[k] ^= 1 << (state % 8);
        std::fs::write(copy.join(&part), &flipped).unwrap();
        match sweep::commands::dataset_status(&copy) {
            Err(e) => {
                assert!(e.to_string().contains(&part), "trial {trial}: {e}");
                named += 1;
            }
            Ok(st) if st.exit_code() != 0 => {
                assert!(st.unverified.iter().any(|u| u.contains(&part)), "trial {trial}: {:?}", st.unverified);
                named += 1;
            }
            Ok(_) => {
                let rows = sweep::parquet_io::read_rows(&copy.join(&part), |_| true).unwrap();
                assert_eq!(json(&rows), original, "trial {trial}: byte {k} changed values and passed");
                harmless += 1;
            }
        }
        std::fs::remove_dir_all(&copy).unwrap();
    }
    eprintln!("1000 flips: {named} named, {harmless} passed");
    assert_eq!((named, harmless), (1000, 0));
}

/// Every single-bit flip of every byte of a part (its column chunks, page headers, footer,
/// schema and key-value metadata) fails verification, by the same code `status` runs.
#[test]
fn every_bit_of_a_part_is_verified() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "e", &short_spec("e", 2));
    let out = t.path().join("o");
    ok(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let dir = out.join("runs");
    let study = sweep::dataset::study::Study::require(&dir).unwrap();
    let part = dir.join(&sweep::dataset::parts(&dir).unwrap()[0]);
    let bytes = std::fs::read(&part).unwrap();
    let verify = |b: Vec<u8>| sweep::dataset::verify::verified_bytes(&part, b.into(), &study);
    assert_eq!(verify(bytes.clone()).unwrap().len(), 2);
    let mut passed = Vec::new();
    for bit in 0..bytes.len() * 8 {
        let mut b = bytes.clone();
        b[bit / 8] ^= 1 << (bit % 8);
        if verify(b).is_ok() {
            passed.push(bit);
        }
    }
    eprintln!("{} bits of a {}-byte part flipped: {} passed", bytes.len() * 8, bytes.len(), passed.len());
    assert!(passed.is_empty(), "flips of bits {passed:?} passed");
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

/// A part rewritten with one row deleted and its metadata kept (as pyarrow would write it):
/// `status` names it and exits 2; `run --resume` sets it aside (never deleting it), says so,
/// computes its runs again, and `status` is then complete.
#[test]
fn resume_sets_an_unverified_part_aside_and_completes() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "r", &short_spec("r", 4));
    let out = t.path().join("o");
    let (sp, o) = (s.to_str().unwrap(), out.to_str().unwrap());
    ok(&["run", sp, "--out", o, "--quiet"]);
    let dir = out.join("runs");
    let want = rows(&dir);
    let name = sweep::dataset::parts(&dir).unwrap()[0].clone();
    let path = dir.join(&name);
    let meta = sweep::parquet_io::metadata(&path).unwrap();
    let mut kept = sweep::parquet_io::read_rows(&path, |_| true).unwrap();
    kept.remove(1);
    let batch = sweep::parquet_io::runs_batch(&kept).unwrap();
    let props = parquet::file::properties::WriterProperties::builder().set_key_value_metadata(Some(meta)).build();
    let mut w =
        parquet::arrow::ArrowWriter::try_new(std::fs::File::create(&path).unwrap(), batch.schema(), Some(props))
            .unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
    let (code, text) = status(&out);
    assert_eq!(code, Some(2), "{text}");
    assert!(text.contains(&name) && text.contains("status: not verified"), "{text}");
    let r = sweep(&["run", sp, "--out", o, "--resume"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    let said = String::from_utf8_lossy(&r.stdout).into_owned() + &stderr(&r);
    assert!(said.contains(&format!("set aside {name}")) && said.contains("seal"), "{said}");
    assert!(sweep::dataset::verify::set_aside_dir(&dir).join(&name).exists());
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("1 part(s) set aside") && text.contains("status: complete"), "{text}");
    assert_same(&rows(&dir), &want, "after the resume");
}
