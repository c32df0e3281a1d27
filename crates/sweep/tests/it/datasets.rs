//! A dataset knows its study and its state: refusals of another study, extensions, `sweep
//! status`, `sweep compact` (also killed mid-way), `sweep merge`, sharded boundary searches, and
//! faults (a full disk, a vanished directory, torn journals, leftovers, a corrupt part).

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use crate::common::*;

fn grid(name: &str, n: usize, extra: serde_json::Value) -> serde_json::Value {
    let mut v = short_spec(name, n);
    for (k, x) in extra.as_object().unwrap() {
        v[k] = x.clone();
    }
    v
}

fn status(out: &Path) -> (Option<i32>, String) {
    let o = sweep(&["status", out.to_str().unwrap()]);
    (o.status.code(), String::from_utf8_lossy(&o.stdout).into_owned())
}

#[test]
fn another_study_is_refused_naming_the_difference_and_nothing_is_written() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    let s = write_spec(t.path(), "a", &grid("a", 4, serde_json::json!({})));
    ok(&["run", s.to_str().unwrap(), "--out", o, "--quiet"]);
    let before = snapshot(&out);
    for (change, needle) in [
        (serde_json::json!({"span": {"seconds": 0.2}}), "span: the dataset's runs have 0.3 s, this spec 0.2 s"),
        (serde_json::json!({"span": {"cycles": 1}}), "span:"),
        (
            serde_json::json!({"solver": {"rtol": 1e-7}}),
            "solver.rtol: the dataset's runs have 0.00000001, this spec 0.0000001",
        ),
        (
            serde_json::json!({"solver": {"method": "dp5"}}),
            "solver.method: the dataset's runs have tsit5, this spec dp5",
        ),
        (serde_json::json!({"base": {"h_d": 0.004}}), "base.h_d: the dataset's runs have 0.005, this spec 0.004"),
        (serde_json::json!({"base": {"theta_c_deg": 15}}), "base.theta_c_deg"),
        (
            serde_json::json!({"profile": {"points": [[0, 0], [0.5, 3], [1, 0]]}}),
            "profile: the dataset's runs have none, this spec [[0.0,0.0],[0.5,3.0],[1.0,0.0]]",
        ),
        (
            serde_json::json!({"span": {"seconds": 0.3, "after_jump": "continue"}}),
            "span: the dataset's runs have 0.3 s, this spec 0.3 s, continued after a jump",
        ),
        (
            serde_json::json!({"solver": {"h_max": 0.01}}),
            "solver.h_max: the dataset's runs have period/200 (the default), this spec 0.01 s",
        ),
    ] {
        let v = grid("a", 4, change.clone());
        let s2 = write_spec(t.path(), "b", &v);
        for extra in [&["--resume"][..], &[][..]] {
            let mut args = vec!["run", s2.to_str().unwrap(), "--out", o, "--quiet"];
            args.extend(extra);
            let r = sweep(&args);
            assert_eq!(r.status.code(), Some(2), "{change}: {}", stderr(&r));
            assert!(
                stderr(&r).contains(needle) && stderr(&r).contains("nothing was written"),
                "{change}: {}",
                stderr(&r)
            );
        }
        let r = sweep(&["boundary", s2.to_str().unwrap(), "--out", o, "--quiet"]);
        assert_eq!(r.status.code(), Some(2), "boundary {change}");
        assert_eq!(snapshot(&out), before, "{change}: the refused request changed the dataset");
    }
    // A profile that is zero everywhere is no profile: the same study and the same runs.
    let flat = grid("a", 4, serde_json::json!({"profile": {"points": [[0, 0], [0.5, 0], [1, 0]]}}));
    let s5 = write_spec(t.path(), "flat", &flat);
    let r = ok(&["run", s5.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert_eq!(count_before(&r, " already stored"), 4, "{r}");
    // Extending the study: more values of the swept axis, and a new swept parameter.
    let more = grid("more", 6, serde_json::json!({}));
    let s3 = write_spec(t.path(), "more", &more);
    let r = ok(&["run", s3.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    // θ0 = 6 i / n: n = 6 gives 0, 1, …, 5, of which n = 4 (0, 1.5, 3, 4.5) has 0 and 3.
    assert_eq!(count_before(&r, " already stored"), 2, "{r}");
    let b = serde_json::json!({"name": "b", "axes": {"B": {"values": [5, 8]}, "theta0_deg": {"values": [0, 1.5]}}, "span": {"seconds": 0.3}});
    let s4 = write_spec(t.path(), "bx", &b);
    let r = ok(&["run", s4.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert_eq!(count_before(&r, " already stored"), 2, "B = 5 is the base value: {r}");
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        ["`a` (spec ", "`more` (spec ", "`b` (spec "].iter().all(|p| text.contains(p))
            && text.contains("6 runs, 1 shard"),
        "{text}"
    );
    assert!(text.contains("all plans: 10 expected, 10 stored, 0 missing"), "{text}");
    // Now that B is swept, a fixed B other than the base is an extension too.
    let c = grid("c", 4, serde_json::json!({"base": {"B": 8}}));
    let s5 = write_spec(t.path(), "c", &c);
    let r = ok(&["run", s5.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert_eq!(count_before(&r, " already stored"), 2, "{r}");
}

#[test]
fn negative_zero_is_zero_and_repeats_are_spec_errors() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    let a = serde_json::json!({"name": "z", "axes": {"theta0_deg": {"values": [0.0, 1.0]}}, "span": {"seconds": 0.1}});
    let b = serde_json::json!({"name": "z", "axes": {"theta0_deg": {"values": [-0.0, 1.0]}}, "span": {"seconds": 0.1}});
    ok(&["run", write_spec(t.path(), "a", &a).to_str().unwrap(), "--out", o, "--quiet"]);
    let r = ok(&["run", write_spec(t.path(), "b", &b).to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert_eq!(count_before(&r, " already stored"), 2, "{r}");
    assert_eq!(rows(&out.join("runs")).len(), 2);
    for (text, needle) in [
        (
            r#"{"axes": {"h_d": {"values": [0.004, 0.004, 0.005]}}}"#,
            "axes.h_d gives the value 0.004 twice (values 0 and 1)",
        ),
        (r#"{"axes": {"theta0_deg": {"values": [0, -0.0]}}}"#, "axes.theta0_deg gives the value 0 twice"),
        (r#"{"axes": {"h_d": {"linspace": {"start": 0.004, "stop": 0.004, "num": 3}}}}"#, "axes.h_d gives the value"),
        (
            r#"{"axes": {"h_d": {"values": [0.004]}, "h_d": {"values": [0.005]}}}"#,
            "at axes.h_d: the key `h_d` is given twice",
        ),
        (r#"{"name": "x", "name": "y"}"#, "at name: the key `name` is given twice"),
        (
            r#"{"axes": {"A": {"values": [0.3, 0.3]}, "E": {"values": [0.1, 0.1]}}, "zip": [["A", "E"]]}"#,
            "zip[0] gives the same values twice",
        ),
    ] {
        let p = t.path().join("bad.json");
        std::fs::write(&p, text).unwrap();
        let r = sweep(&["plan", p.to_str().unwrap()]);
        assert_eq!(r.status.code(), Some(2), "{text}");
        assert!(stderr(&r).contains(needle), "{text}: {}", stderr(&r));
    }
    // A zip group may repeat a value in one member, as long as the pairs differ.
    let p = t.path().join("zip.json");
    std::fs::write(&p, r#"{"axes": {"A": {"values": [0.3, 0.3]}, "E": {"values": [0.1, 0.2]}}, "zip": [["A", "E"]]}"#)
        .unwrap();
    assert!(sweep(&["plan", p.to_str().unwrap()]).status.success());
}

#[test]
fn status_counts_per_shard_and_sees_missing_failed_and_duplicated_runs() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    // 9 runs; θ0 = 25° fails (inconsistent friction) within one round trip.
    let v = serde_json::json!({"name": "st", "axes": {"theta0_deg": {"values": [0, 1, 2, 3, 4, 5, 6, 7, 25]}}, "span": {"cycles": 1}});
    let s = write_spec(t.path(), "st", &v);
    ok(&["run", s.to_str().unwrap(), "--out", o, "--shard", "1/3", "--quiet"]);
    ok(&["run", s.to_str().unwrap(), "--out", o, "--shard", "3/3", "--quiet"]);
    let (code, text) = status(&out);
    assert_eq!(code, Some(1), "{text}");
    assert!(text.contains("shard 1/3: 3 expected, 3 stored, 0 missing, 0 failed"), "{text}");
    assert!(text.contains("shard 2/3: 3 expected, 0 stored, 3 missing, 0 failed"), "{text}");
    assert!(text.contains("shard 3/3: 3 expected, 3 stored, 0 missing, 1 failed"), "{text}");
    assert!(text.contains("status: incomplete (3 run(s) missing)"), "{text}");
    ok(&["run", s.to_str().unwrap(), "--out", o, "--shard", "2/3", "--quiet"]);
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.contains("total: 9 expected, 9 stored, 0 missing, 1 failed") && text.contains("status: complete"),
        "{text}"
    );
    // A part copied under another name duplicates its runs: exit 3, and compaction repairs it.
    let dir = out.join("runs");
    let p = sweep::dataset::parts(&dir).unwrap()[0].clone();
    std::fs::copy(dir.join(&p), dir.join("part-copy-00000.parquet")).unwrap();
    let (code, text) = status(&out);
    assert_eq!(code, Some(3), "{text}");
    assert!(text.contains("DUPLICATED: 3 run(s) stored more than once (3 surplus rows)"), "{text}");
    let r = ok(&["compact", o]);
    assert!(r.contains("4 part file(s) with 12 rows → 1 part file(s) with 9 rows (3 duplicate rows dropped)"), "{r}");
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    // --json carries the same counts.
    let j: serde_json::Value = serde_json::from_slice(&sweep(&["status", o, "--json"]).stdout).unwrap();
    assert_eq!(j["total"]["stored"], 9);
    assert_eq!(j["plans"][0]["per_shard"][2]["failed"], 1);
}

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
fn shards_in_separate_directories_merge_into_the_unsharded_dataset_and_table() {
    let t = tempfile::tempdir().unwrap();
    let v = serde_json::json!({
        "name": "m",
        "axes": {"h_d": {"values": [0.004, 0.005, 0.006, 0.007]}, "theta0_deg": {"values": [4, 7, 10, 13]}},
        "span": {"cycles": 1},
        // Two blocks of two lines, each an anchor and a line continued from it; in three shards
        // one shard has nothing to search.
        "boundary": {"axis": "theta0_deg", "tol": 0.1, "scan_every": 2}
    });
    let s = write_spec(t.path(), "m", &v);
    let s = s.to_str().unwrap();
    let whole = t.path().join("whole");
    let w = whole.to_str().unwrap();
    ok(&["run", s, "--out", w, "--quiet"]);
    ok(&["boundary", s, "--out", w, "--quiet"]);
    // Boundary shards into one directory, in reverse order: the table is assembled by the last.
    let shared = t.path().join("shared");
    let sh = shared.to_str().unwrap();
    for k in [3, 1, 2] {
        let r = ok(&["boundary", s, "--out", sh, "--shard", &format!("{k}/3"), "--quiet"]);
        assert_eq!(r.contains("boundary table written"), k == 2, "shard {k}: {r}");
    }
    let table = |d: &Path| {
        let f = std::fs::File::open(d.join("boundary.parquet")).unwrap();
        let b: Vec<_> = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f)
            .unwrap()
            .build()
            .unwrap()
            .map(Result::unwrap)
            .collect();
        format!("{b:?}")
    };
    assert_eq!(table(&shared), table(&whole), "sharded boundary table vs unsharded");
    // The same runs as the unsharded search, which has the grid's besides.
    let sharded = rows(&shared.join("runs"));
    let ids: std::collections::HashSet<_> = sharded.iter().map(|r| r.run_id).collect();
    let (of_search, grid_only): (Vec<_>, Vec<_>) =
        rows(&whole.join("runs")).into_iter().partition(|r| ids.contains(&r.run_id));
    assert!(grid_only.iter().all(|r| r.index < 16), "{grid_only:?}");
    assert_same(&of_search, &sharded, "sharded boundary runs");
    // Grid and boundary shards each in a directory of their own, then merged.
    let mut srcs = Vec::new();
    for k in 1..=2 {
        let d = t.path().join(format!("shard{k}"));
        let ds = d.to_str().unwrap();
        ok(&["run", s, "--out", ds, "--shard", &format!("{k}/2"), "--quiet"]);
        ok(&["boundary", s, "--out", ds, "--shard", &format!("{k}/2"), "--quiet"]);
        srcs.push(ds.to_string());
    }
    let merged = t.path().join("merged");
    let mut args = vec!["merge", merged.to_str().unwrap()];
    args.extend(srcs.iter().map(String::as_str));
    let r = ok(&args);
    assert!(r.contains("duplicate rows dropped"), "{r}");
    // Merging again adds nothing.
    let r = ok(&args);
    assert!(r.contains("→ 0 part file(s) with 0 rows"), "{r}");
    assert_same(&rows(&whole.join("runs")), &rows(&merged.join("runs")), "merged vs whole");
    assert_eq!(table(&merged), table(&whole), "merged boundary table");
    let (code, text) = status(&merged);
    assert_eq!(code, Some(0), "{text}");
    // A source of another study is refused.
    let other = t.path().join("other");
    let v2 = serde_json::json!({"name": "m", "axes": {"theta0_deg": {"values": [4]}}, "span": {"cycles": 2}});
    ok(&["run", write_spec(t.path(), "o2", &v2).to_str().unwrap(), "--out", other.to_str().unwrap(), "--quiet"]);
    let r = sweep(&["merge", merged.to_str().unwrap(), other.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("span:"), "{}", stderr(&r));
}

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
    // A corrupt part is named, and nothing runs.
    let bad = dir.join("part-zzz-00000.parquet");
    std::fs::write(&bad, b"PAR1 garbage").unwrap();
    let r = sweep(&["run", s.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains(bad.to_str().unwrap()) && stderr(&r).contains("move it out"), "{}", stderr(&r));
    let r = sweep(&["status", o]);
    let text = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.code() == Some(2) && text.contains(&format!("NOT VERIFIED: {}", bad.display())), "{text}");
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

#[test]
fn maintenance_commands_refuse_what_they_cannot_do_safely() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "m", &short_spec("m", 6));
    let a = t.path().join("a");
    ok(&["run", s.to_str().unwrap(), "--out", a.to_str().unwrap(), "--quiet"]);
    let dir = a.join("runs");
    // A row whose run_id is not one: compaction names the part and drops nothing.
    let p = sweep::dataset::parts(&dir).unwrap()[0].clone();
    let rows = sweep::parquet_io::read_rows(&dir.join(&p), |_| true).unwrap();
    let batch = bogus_first_id(sweep::parquet_io::runs_batch(&rows).unwrap());
    let mut meta = sweep::parquet_io::metadata(&dir.join(&p)).unwrap();
    meta.retain(|kv| kv.key != sweep::dataset::verify::DIGEST_KEY);
    sweep::parquet_io::write_file(
        &dir,
        "part-bad-00000.parquet",
        &batch,
        sweep::dataset::verify::with_digest(&meta, &rows),
    )
    .unwrap();
    std::fs::remove_file(dir.join(&p)).unwrap();
    let before = snapshot(&a);
    let r = sweep(&["compact", a.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("part-bad-00000.parquet") && stderr(&r).contains("bogus"), "{}", stderr(&r));
    assert_eq!(snapshot(&a), before, "the refused compaction changed the dataset");
    // A merge from a source with a corrupt part creates nothing.
    let into = t.path().join("into");
    let r = sweep(&["merge", into.to_str().unwrap(), a.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(!into.exists(), "a failed merge left {}", into.display());
    // A merge into a runs directory given by its name works like one given by its output dir.
    let b = t.path().join("b");
    ok(&["run", s.to_str().unwrap(), "--out", b.to_str().unwrap(), "--quiet"]);
    // A source that is the destination, under any name (its runs directory, a path through `..`,
    // a link) or given twice, is refused at once, and nothing waits on its own lock.
    std::os::unix::fs::symlink(&b, t.path().join("b-link")).unwrap();
    let before_b = snapshot(&b);
    let bs = b.to_str().unwrap();
    let dotdot = format!("{}/../b", a.display());
    let link = t.path().join("b-link");
    for (src, needle) in [
        (bs.to_string(), "is the destination"),
        (format!("{bs}/runs"), "is the destination"),
        (dotdot, "is the destination"),
        (link.to_str().unwrap().to_string(), "is the destination"),
    ] {
        let started = std::time::Instant::now();
        let r = sweep(&["merge", bs, &src]);
        assert_eq!(r.status.code(), Some(2), "{src}");
        assert!(stderr(&r).contains(needle), "{src}: {}", stderr(&r));
        assert!(started.elapsed().as_secs() < 10, "{src}: the refusal took {:?}", started.elapsed());
    }
    let into2 = t.path().join("into2");
    let r = sweep(&["merge", into2.to_str().unwrap(), bs, &format!("{bs}/runs")]);
    assert!(r.status.code() == Some(2) && stderr(&r).contains("given twice"), "{}", stderr(&r));
    assert_eq!(snapshot(&b), before_b);
    let c = t.path().join("c");
    ok(&["merge", c.join("runs").to_str().unwrap(), b.to_str().unwrap()]);
    assert!(c.join("runs.state/study.json").exists() && !c.join("runs").join("runs").exists());
    // Too many shards.
    let r = sweep(&["run", s.to_str().unwrap(), "--out", b.to_str().unwrap(), "--shard", "1/4611686018427387904"]);
    assert!(r.status.code() == Some(2) && stderr(&r).contains("at most 1000000"), "{}", stderr(&r));
    // Leftovers of a killed table write are removed by the next boundary search.
    let v = serde_json::json!({"name": "m", "axes": {"theta0_deg": {"values": [0, 3]}}, "span": {"seconds": 0.3}, "boundary": {"axis": "theta0_deg", "tol": 0.5}});
    let bs = write_spec(t.path(), "mb", &v);
    let d = t.path().join("d");
    ok(&["boundary", bs.to_str().unwrap(), "--out", d.to_str().unwrap(), "--quiet"]);
    std::fs::write(d.join("boundary").join(".part-b001of001.parquet.tmp"), "half").unwrap();
    std::fs::write(d.join(".boundary.parquet.tmp"), "half").unwrap();
    ok(&["boundary", bs.to_str().unwrap(), "--out", d.to_str().unwrap(), "--quiet"]);
    assert!(
        !d.join(".boundary.parquet.tmp").exists() && !d.join("boundary").join(".part-b001of001.parquet.tmp").exists()
    );
}

#[test]
fn a_source_with_a_live_writer_is_not_merged() {
    let t = tempfile::tempdir().unwrap();
    let a = t.path().join("a");
    let s = write_spec(t.path(), "l", &grid("l", 300, serde_json::json!({"span": {"cycles": 1}})));
    let mut c = bin()
        .args(["run", s.to_str().unwrap(), "--out", a.to_str().unwrap(), "--jobs", "1", "--quiet"])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for_journalled(&a.join("runs"), 1);
    let into = t.path().join("into");
    let r = sweep(&["merge", into.to_str().unwrap(), a.to_str().unwrap()]);
    c.kill().unwrap();
    c.wait().unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("still being written"), "{}", stderr(&r));
    assert!(!into.exists());
}

/// Copies the files of directory `from` into `to` (flat).
/// Copies the runs directory `from` (and its state directory) to `to`.
fn copy_dir(from: &Path, to: &Path) {
    copy_files(from, to);
    copy_files(&sweep::dataset::names::state_dir(from), &sweep::dataset::names::state_dir(to));
}

fn copy_files(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// 1,000 random single-bit flips in a part: none passes as a complete dataset with changed
/// values. Each is named by `sweep status` (a part that cannot be read, or whose rows do not
/// match their checksum, ids or study), or leaves every row as it was (a flip in bytes that
/// carry no value).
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
        match sweep::commands::status(&copy) {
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
    eprintln!("1000 flips: {named} named, {harmless} left every value as it was");
    assert!(named > 500, "{named} named");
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
    for args in [
        vec!["compact", a.to_str().unwrap()],
        vec!["run", s.to_str().unwrap(), "--out", a.to_str().unwrap(), "--resume", "--quiet"],
    ] {
        let r = sweep(&args);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(&copied) && stderr(&r).contains("another study"), "{args:?}: {}", stderr(&r));
        assert_eq!(snapshot(&a), before, "{args:?}");
    }
    let c = t.path().join("c");
    let r = sweep(&["merge", c.to_str().unwrap(), a.to_str().unwrap()]);
    assert_ne!(r.status.code(), Some(0), "merge carried a foreign part: {}", stderr(&r));
    assert!(stderr(&r).contains(&copied), "{}", stderr(&r));
    std::fs::remove_file(a.join("runs").join(&copied)).unwrap();
    std::fs::write(a.join("runs").join("foreign.parquet"), b"not a part").unwrap();
    let r = sweep(&["status", a.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stdout).contains("foreign.parquet: not a part file"));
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

/// A dataset `dir/o` of `n` short runs, each in a part of its own (run into `dir/src`, then
/// merged with one row per part).
fn one_run_per_part(dir: &Path, n: usize) -> std::path::PathBuf {
    let src = dir.join("src");
    let spec = write_spec(dir, "r", &short_spec("r", n));
    ok(&["run", spec.to_str().unwrap(), "--out", src.to_str().unwrap(), "--quiet"]);
    let out = dir.join("o");
    ok(&["merge", out.to_str().unwrap(), src.to_str().unwrap(), "--max-rows", "1"]);
    out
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
        if let Some(us) = err.split("replaced the old in ").nth(1) {
            swaps.push(us.split(' ').next().unwrap().parse::<f64>().unwrap());
        }
        std::thread::sleep(Duration::from_millis(5));
        let (code, text) = status(&out);
        assert_eq!(code, Some(0), "after compaction {k}: {text}");
        cut_swaps += usize::from(text.contains("killed while swapping"));
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let (reads, twice, wrong) = reader.join().unwrap();
    eprintln!(
        "{reads} reads along 24 compactions ({kills} killed, {cut_swaps} in their swap): {twice} saw a run twice; swaps took {swaps:?} µs"
    );
    assert!(wrong.is_none(), "{}", wrong.unwrap());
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
    assert!(text.contains("completed 1 compaction(s) killed while swapping their parts"), "{text}");
    assert_eq!(glob_read(&dir).unwrap().len(), 12);
    assert_eq!(sweep::dataset::parts(&dir).unwrap(), new);
    assert_same(&values, &rows(&dir), "after the completed compaction");
    assert!(
        sweep::dataset::state_files(&dir).unwrap().iter().all(|n| !n.ends_with(".tmp") && !n.starts_with("compact"))
    );
    assert!(sweep::dataset::list(&dir).unwrap().iter().all(|n| sweep::dataset::names::is_part(n)));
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

/// A dataset planned before computed axis values were exact decimals (study format 1) keeps its
/// plans as they were, and refuses a spec with a computed axis, naming why; `values` lists pass.
#[test]
fn a_format_1_study_refuses_computed_axes_and_keeps_its_plans() {
    use serde_json::json;
    let t = tempfile::tempdir().unwrap();
    let listed = json!({"name": "v", "span": {"seconds": 0.02}, "axes": {"h_d": {"values": [0.004, 0.0045]}}});
    let ranged = json!({"name": "r", "span": {"seconds": 0.02}, "axes": {"h_d": {"range": {"start": 0.004, "stop": 0.0045, "step": 0.00025}}}});
    let a = t.path().join("a");
    ok(&["run", write_spec(t.path(), "v", &listed).to_str().unwrap(), "--out", a.to_str().unwrap(), "--quiet"]);
    let study = a.join("runs.state/study.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&study).unwrap()).unwrap();
    assert_eq!(v["format"], json!(2));
    v["format"] = json!(1);
    std::fs::write(&study, v.to_string()).unwrap();
    let before = snapshot(&a);
    let r =
        sweep(&["run", write_spec(t.path(), "r", &ranged).to_str().unwrap(), "--out", a.to_str().unwrap(), "--resume"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("axis values") && stderr(&r).contains("0.0045000000000000005"), "{}", stderr(&r));
    assert_eq!(snapshot(&a), before);
    let r = sweep(&["status", a.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(0), "{}", String::from_utf8_lossy(&r.stdout));
}

#[test]
fn the_runs_directory_holds_only_parts_and_a_dataset_of_the_earlier_layout_is_moved() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "r", &short_spec("r", 4));
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    ok(&["run", s.to_str().unwrap(), "--out", o, "--quiet"]);
    let (dir, state) = (out.join("runs"), out.join("runs.state"));
    assert!(sweep::dataset::list(&dir).unwrap().iter().all(|n| sweep::dataset::names::is_part(n)));
    assert!(state.join("study.json").exists() && state.join("lock").exists());
    let want = rows(&dir);
    // The earlier layout: the study and the lock inside runs/.
    std::fs::rename(state.join("study.json"), dir.join("_study.json")).unwrap();
    std::fs::remove_dir_all(&state).unwrap();
    std::fs::write(dir.join(".lock"), b"").unwrap();
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    assert!(state.join("study.json").exists() && !dir.join("_study.json").exists() && !dir.join(".lock").exists());
    assert!(sweep::dataset::list(&dir).unwrap().iter().all(|n| sweep::dataset::names::is_part(n)));
    let r = ok(&["run", s.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert_eq!(count_before(&r, " run now"), 0, "{r}");
    assert_same(&want, &rows(&dir), "moved");
    // One with a journal of an unfinished writer of the earlier layout is refused, unchanged.
    std::fs::rename(state.join("study.json"), dir.join("_study.json")).unwrap();
    std::fs::remove_dir_all(&state).unwrap();
    std::fs::write(dir.join(".journal-s001of001-deadbeef0000-00000.jsonl"), b"").unwrap();
    let before = snapshot(&out);
    let r = sweep(&["status", o]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("earlier layout") && stderr(&r).contains(".journal-s001of001"), "{}", stderr(&r));
    assert_eq!(snapshot(&out), before);
}

/// The batch with its first `run_id` replaced by "bogus" (a part no writer of ours makes).
fn bogus_first_id(batch: arrow_array::RecordBatch) -> arrow_array::RecordBatch {
    use arrow_array::{Array, StringArray, cast::AsArray};
    let i = batch.schema().index_of("run_id").unwrap();
    let old = batch.column(i).as_string::<i32>();
    let new: StringArray = (0..old.len()).map(|k| Some(if k == 0 { "bogus" } else { old.value(k) })).collect();
    let mut cols = batch.columns().to_vec();
    cols[i] = std::sync::Arc::new(new);
    arrow_array::RecordBatch::try_new(batch.schema(), cols).unwrap()
}

/// Every solver option is a column, and a dataset whose options are not the defaults verifies:
/// before results version 13, `h_max`, `max_steps` and `max_events` were not stored, so every
/// row of such a dataset failed its id check (`status` counted none, `compact` refused).
#[test]
fn a_dataset_with_every_solver_option_changed_stores_and_verifies_them() {
    let t = tempfile::tempdir().unwrap();
    let solver = serde_json::json!({"method": "dp5", "rtol": 1e-7, "atol": 2e-9, "h_max": 1e-3, "max_steps": 200000, "max_events": 5000});
    let s = write_spec(t.path(), "o", &grid("o", 4, serde_json::json!({"solver": solver})));
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    ok(&["run", s.to_str().unwrap(), "--out", o, "--quiet"]);
    let want = wiper_core::SolverOptions {
        method: wiper_core::MethodName::Dp5,
        rtol: 1e-7,
        atol: 2e-9,
        h_max: Some(1e-3),
        max_steps: 200_000,
        max_events: 5000,
    };
    let got = rows(&out.join("runs"));
    assert_eq!(got.len(), 4);
    assert!(got.iter().all(|r| r.options == want), "{:?}", got[0].options);
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("4 stored, 0 missing") && text.contains("status: complete"), "{text}");
    let again = ok(&["run", s.to_str().unwrap(), "--out", o, "--resume"]);
    assert!(again.contains("4 already stored, 0 run now"), "{again}");
    ok(&["compact", o]);
    let into = t.path().join("into");
    ok(&["merge", into.to_str().unwrap(), o]);
    assert_same(&rows(&into.join("runs")), &got, "merged");
    assert_eq!(status(&into).0, Some(0));
}

/// The dataset of `out` turned into one of results version 12 (no option columns but method,
/// rtol and atol; ids and checksums of 12), as that version wrote it.
fn as_version_12(out: &Path) {
    use parquet::file::metadata::KeyValue;
    let runs = out.join("runs");
    let study_file = runs.parent().unwrap().join("runs.state/study.json");
    let mut st: serde_json::Value = serde_json::from_slice(&std::fs::read(&study_file).unwrap()).unwrap();
    st["results_version"] = 12.into();
    std::fs::write(&study_file, serde_json::to_vec_pretty(&st).unwrap()).unwrap();
    let key = sweep::dataset::study::Study::require(&runs).unwrap().fingerprint();
    for p in sweep::dataset::parts(&runs).unwrap() {
        let mut rows = sweep::parquet_io::read_rows(&runs.join(&p), |_| true).unwrap();
        for r in &mut rows {
            let span = wiper_core::Span { t_end: r.summary.t_end, after_jump: r.after_jump };
            r.run_id = sweep::id::run_id_of(12, &r.params, &r.options, span);
        }
        let mut meta = sweep::parquet_io::metadata(&runs.join(&p)).unwrap();
        meta.retain(|kv| kv.key != sweep::dataset::verify::DIGEST_KEY);
        for kv in &mut meta {
            if kv.key == sweep::parquet_io::RESULTS_VERSION_KEY {
                *kv = KeyValue::new(kv.key.clone(), "12".to_string());
            } else if kv.key == sweep::parquet_io::STUDY_KEY {
                *kv = KeyValue::new(kv.key.clone(), key.clone());
            }
        }
        let batch = sweep::parquet_io::runs_batch_of(&rows, 12).unwrap();
        std::fs::remove_file(runs.join(&p)).unwrap();
        sweep::parquet_io::write_file(&runs, &p, &batch, sweep::dataset::verify::with_digest(&meta, &rows)).unwrap();
    }
}

/// Every part's column names, and whether all parts share one schema.
fn part_columns(runs: &Path) -> Vec<Vec<String>> {
    sweep::dataset::parts(runs)
        .unwrap()
        .iter()
        .map(|p| {
            let f = std::fs::File::open(runs.join(p)).unwrap();
            let b = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f).unwrap();
            b.schema().fields().iter().map(|f| f.name().clone()).collect()
        })
        .collect()
}

/// A dataset of results version 12 with non-default solver options (its rows lack h_max,
/// max_steps and max_events) verifies, completed from its study; compact and merge keep its
/// parts in its own schema, so directory readers still see one schema.
#[test]
fn a_dataset_of_version_12_with_changed_options_verifies_and_keeps_its_schema() {
    let t = tempfile::tempdir().unwrap();
    let solver = serde_json::json!({"h_max": 1e-3, "max_steps": 200000});
    let spec = grid("v", 4, serde_json::json!({"solver": solver}));
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    for (out, shard) in [(&a, "1/2"), (&b, "2/2")] {
        let s = write_spec(t.path(), "v", &spec);
        ok(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--shard", shard, "--quiet"]);
        as_version_12(out);
        assert!(part_columns(&out.join("runs")).iter().all(|c| !c.iter().any(|n| n == "h_max")));
        let (code, text) = status(out);
        assert!(text.contains("2 stored, 0 missing") && text.contains("status: incomplete"), "{code:?} {text}");
    }
    let into = t.path().join("m");
    ok(&["merge", into.to_str().unwrap(), a.to_str().unwrap()]);
    ok(&["merge", into.to_str().unwrap(), b.to_str().unwrap()]);
    ok(&["compact", a.to_str().unwrap()]);
    for out in [&a, &into] {
        let runs = out.join("runs");
        let cols = part_columns(&runs);
        assert!(cols.windows(2).all(|w| w[0] == w[1]), "{} has parts of two schemas: {cols:?}", out.display());
        assert!(!cols[0].iter().any(|n| n == "h_max"), "{cols:?}");
        let study = sweep::dataset::study::Study::require(&runs).unwrap();
        assert_eq!(study.results_version, 12);
        for p in sweep::dataset::parts(&runs).unwrap() {
            for r in sweep::dataset::verify::verified_rows(&runs.join(p), &study).unwrap() {
                assert_eq!((r.options.h_max, r.options.max_steps), (Some(1e-3), 200_000));
            }
        }
    }
    let (code, text) = status(&into);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("4 stored, 0 missing"), "{text}");
    // This build does not extend it.
    let s = write_spec(t.path(), "v", &spec);
    let r = sweep(&["run", s.to_str().unwrap(), "--out", into.to_str().unwrap(), "--resume", "--quiet"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("results version: the dataset holds results of version 12"), "{}", stderr(&r));
}
