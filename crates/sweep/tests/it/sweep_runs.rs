//! The real `sweep` binary on small specs, one process at a time: determinism across thread
//! counts, kill and resume, Ctrl-C, shard union, failed runs, bad input, simulate and plan.

use std::process::Stdio;

use crate::common::*;
use wiper_core::{ErrorKind, Status};

#[test]
fn results_do_not_depend_on_thread_count() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "t", &short_spec("t", 8));
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    ok(&["run", s.to_str().unwrap(), "--out", a.to_str().unwrap(), "--jobs", "1", "--quiet"]);
    ok(&["run", s.to_str().unwrap(), "--out", b.to_str().unwrap(), "--jobs", "2", "--quiet"]);
    let (ra, rb) = (rows(&a.join("runs")), rows(&b.join("runs")));
    assert_eq!(ra.len(), 8);
    assert_same(&ra, &rb, "--jobs 1 vs --jobs 2");
}

#[test]
fn a_killed_sweep_resumes_to_the_same_rows_without_duplicates() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "t", &short_spec("t", 40));
    let (full, killed) = (t.path().join("full"), t.path().join("killed"));
    ok(&["run", s.to_str().unwrap(), "--out", full.to_str().unwrap(), "--quiet"]);
    let mut child = bin()
        .args(["run", s.to_str().unwrap(), "--out", killed.to_str().unwrap(), "--jobs", "1", "--quiet"])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait until some runs are journalled, then SIGKILL.
    let dir = killed.join("runs");
    wait_for_journalled(&dir, 5);
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!journals(&dir).is_empty(), "the kill left no journal: test too slow to interrupt");
    // Without --resume the directory is refused.
    let o = sweep(&["run", s.to_str().unwrap(), "--out", killed.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    let report = ok(&["run", s.to_str().unwrap(), "--out", killed.to_str().unwrap(), "--resume", "--quiet"]);
    let recovered = count_before(&report, " run(s) from ");
    assert!(recovered >= 5, "{report}");
    assert_eq!(count_before(&report, " already stored"), recovered, "{report}");
    assert_eq!(count_before(&report, " run now"), 40 - recovered, "{report}");
    assert!(journals(&dir).is_empty());
    let (a, b) = (rows(&full.join("runs")), rows(&dir));
    assert_eq!(a.len(), 40);
    assert_same(&a, &b, "resumed vs uninterrupted");
    // A second resume has nothing left to do.
    let again = ok(&["run", s.to_str().unwrap(), "--out", killed.to_str().unwrap(), "--resume", "--quiet"]);
    assert_eq!(count_before(&again, " already stored"), 40, "{again}");
    assert_eq!(count_before(&again, " run now"), 0, "{again}");
    assert!(!again.contains("recovered"), "{again}");
}

#[test]
fn ctrl_c_writes_the_last_part_cleanly_and_resume_finishes() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "t", &short_spec("t", 40));
    let (full, cut) = (t.path().join("full"), t.path().join("cut"));
    ok(&["run", s.to_str().unwrap(), "--out", full.to_str().unwrap(), "--quiet"]);
    let child = bin()
        .args(["run", s.to_str().unwrap(), "--out", cut.to_str().unwrap(), "--jobs", "1", "--quiet"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let dir = cut.join("runs");
    wait_for_journalled(&dir, 3);
    let kill = std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "an interrupted sweep exits 1: {msg}");
    assert!(msg.contains("interrupted") && msg.contains("--resume"), "{msg}");
    assert!(journals(&dir).is_empty(), "the last part must be written, not left in a journal");
    let partial = rows(&dir).len();
    assert!(partial > 0 && partial < 40, "{partial} runs before the interrupt");
    ok(&["run", s.to_str().unwrap(), "--out", cut.to_str().unwrap(), "--resume", "--quiet"]);
    assert_same(&rows(&full.join("runs")), &rows(&dir), "interrupted and resumed vs uninterrupted");
}

#[test]
fn the_union_of_shards_is_the_unsharded_result() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "t", &short_spec("t", 7));
    let (whole, sharded) = (t.path().join("whole"), t.path().join("sharded"));
    ok(&["run", s.to_str().unwrap(), "--out", whole.to_str().unwrap(), "--quiet"]);
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let r = ok(&["run", s.to_str().unwrap(), "--out", sharded.to_str().unwrap(), "--shard", &shard, "--quiet"]);
        // Shard k of 3 over 7 runs holds runs k-1, k+2, k+5 (0-based), those below 7.
        assert_eq!(count_before(&r, " runs in this shard"), (k - 1..7).step_by(3).count(), "{r}");
    }
    assert_eq!(sweep::dataset::parts(&sharded.join("runs")).unwrap().len(), 3);
    assert_same(&rows(&whole.join("runs")), &rows(&sharded.join("runs")), "union of shards vs whole");
}

#[test]
fn a_run_the_solver_cannot_finish_is_a_failed_row_and_the_sweep_completes() {
    let t = tempfile::tempdir().unwrap();
    // At θ0 = 25° the friction problem has no consistent solution at t ≈ 1.414 s (see MODEL.md).
    let v = serde_json::json!({"name": "f", "axes": {"theta0_deg": {"values": [5, 25]}}, "span": {"cycles": 1}});
    let s = write_spec(t.path(), "f", &v);
    let out = t.path().join("o");
    let report = ok(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(count_before(&report, " failed)"), 1, "{report}");
    assert_eq!(count_before(&report, " jumped"), 0, "{report}");
    let mut r = rows(&out.join("runs"));
    r.sort_by_key(|r| r.index);
    assert_eq!(r[0].summary.status, Status::NoJump);
    assert_eq!(r[1].summary.status, Status::Failed);
    assert_eq!(r[1].summary.error_kind, Some(ErrorKind::InconsistentFriction));
    assert!(r[1].summary.error.as_deref().is_some_and(|e| e.contains("no consistent friction state")));
}

#[test]
fn bad_input_exits_non_zero_and_writes_nothing() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(
        t.path(),
        "bad",
        &serde_json::json!({"axes": {"h_d": {"linspace": {"start": 0.004, "stop": 0.005, "num": 0}}}}),
    );
    let out = t.path().join("o");
    let o = sweep(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("axes.h_d.linspace.num must be ≥ 1"), "{}", stderr(&o));
    assert!(!out.exists(), "a bad spec must write nothing");
    for (args, needle) in [
        (vec!["simulate", "--set", "theta0=10"], "did you mean `theta0_deg`"),
        (vec!["simulate", "--set", "h_d=1"], "h_d"),
        (vec!["simulate", "--set", "h_d=5"], "[1e-5, 0.5] m (lengths are in metres: 5 mm is 5e-3 m)"),
        (vec!["run", "sweeps/default.json", "--after-jump", "continue"], "the spec's `span.after_jump`"),
        (vec!["boundary", "sweeps/default.json", "--rtol", "1e-9"], "the spec's `solver.rtol`"),
        (vec!["simulate", "--set", "k0"], "NAME=VALUE"),
        (vec!["simulate", "--rtol", "0"], "rtol"),
        (
            vec!["simulate", "--solver", "h_max=-1"],
            "solver option `h_max` = -1 is outside its allowed range (0, inf) s",
        ),
        (vec!["simulate", "--solver", "hmax=1"], "no solver option `hmax` (one of method, rtol, atol, h_max"),
        (vec!["simulate", "--solver", "max_steps=1.5"], "--solver max_steps=1.5: must be a whole number"),
        (vec!["simulate", "--solver", "rtol"], "NAME=VALUE"),
        (
            vec!["simulate", "--set", "restitution=0.3"],
            "--set restitution acts only on rigid glass (contact rigid) after a lift-off (after_jump continue); this run has contact rigid and after_jump stop: add --after-jump continue",
        ),
        (vec!["simulate", "--after-jump", "fly"], "one of stop, continue"),
        (vec!["simulate", "--set", "h_d=0.004", "--set", "h_d=0.005"], "--set h_d is given twice"),
        (vec!["compact", ".", "--max-rows", "0"], "0 is not in 1.."),
        (vec!["simulate", "--after-jump", "continue", "--set", "restitution=2"], "restitution"),
    ] {
        let o = sweep(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn simulate_prints_the_summary_and_writes_the_trace() {
    let t = tempfile::tempdir().unwrap();
    let trace = t.path().join("tr.parquet");
    let o = sweep(&["simulate", "--set", "theta0_deg=10", "--trace", trace.to_str().unwrap()]);
    assert!(o.status.success());
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["status"], "jumped");
    assert!((j["t_jump"].as_f64().unwrap() - 1.7078).abs() < 1e-3);
    assert!(std::fs::metadata(&trace).unwrap().len() > 10_000);
    // Any solver option: a binding h_max takes more steps to the same jump, and is in the row.
    let o = sweep(&["simulate", "--set", "theta0_deg=10", "--solver", "h_max=2e-5", "--solver", "max_events=100000"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let h: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((h["h_max"].as_f64(), h["max_events"].as_i64(), j["h_max"].as_f64()), (Some(2e-5), Some(100_000), None));
    assert!(h["steps_accepted"].as_i64() > j["steps_accepted"].as_i64(), "{h}");
    assert!((h["t_jump"].as_f64().unwrap() - j["t_jump"].as_f64().unwrap()).abs() < 1e-6);
    assert_ne!(h["run_id"], j["run_id"]);
    let plan = sweep(&["plan", "../../sweeps/smoke.json"]);
    assert!(String::from_utf8_lossy(&plan.stdout).contains("sweep `smoke`: 6 runs\n"));
    // Continued after the jump: the same first lift-off, then the flight columns, in the summary
    // and in the trace.
    let flown = t.path().join("fl.parquet");
    let o =
        sweep(&["simulate", "--set", "theta0_deg=10", "--after-jump", "continue", "--trace", flown.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((c["t_jump"].as_f64(), c["after_jump"].as_str()), (j["t_jump"].as_f64(), Some("continue")));
    assert_ne!(c["run_id"], j["run_id"]);
    assert!(c["lift_offs"].as_i64().unwrap() > 1 && c["airborne_time"].as_f64().unwrap() > 0.0, "{c}");
    assert!(j["lift_offs"].is_null() && j["ends_in_contact"].is_null());
    let rows = parquet::file::reader::SerializedFileReader::new(std::fs::File::open(&flown).unwrap()).unwrap();
    let schema = parquet::file::reader::FileReader::metadata(&rows).file_metadata().schema_descr_ptr();
    let names: Vec<_> = schema.columns().iter().map(|c| c.name().to_string()).collect();
    assert!(["gap", "head_r", "head_r_dot", "state"].iter().all(|n| names.iter().any(|c| c == n)), "{names:?}");
    // An --out through a dangling link names the link and its missing target.
    let dangling = t.path().join("dangling");
    std::os::unix::fs::symlink(t.path().join("nowhere"), &dangling).unwrap();
    let o = sweep(&["run", "../../sweeps/smoke.json", "--out", dangling.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("is a symbolic link to") && stderr(&o).contains("does not exist"), "{}", stderr(&o));
    // A trace too long for the size limit is refused before the run, with its estimate, and
    // leaves no file.
    let huge = t.path().join("huge.parquet");
    let o = sweep(&["simulate", "--trace", huge.to_str().unwrap(), "--dt", "1e-9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("2.50e9 points") && stderr(&o).contains("the limit is 5e7 points"), "{}", stderr(&o));
    assert!(std::fs::read_dir(t.path()).unwrap().all(|e| !e.unwrap().file_name().to_string_lossy().contains("huge")));
}

#[test]
fn the_trace_never_replaces_a_device_a_directory_or_a_link_target() {
    let t = tempfile::tempdir().unwrap();
    let target = t.path().join("precious.txt");
    std::fs::write(&target, "keep me").unwrap();
    let link = t.path().join("link.parquet");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    for (path, why) in [
        (link.to_str().unwrap(), "symbolic link"),
        ("/dev/null", "not a regular file"),
        (t.path().to_str().unwrap(), "not a regular file"),
    ] {
        let o = sweep(&["simulate", "--t-end", "0.01", "--trace", path]);
        assert_eq!(o.status.code(), Some(2), "{path}");
        assert!(stderr(&o).contains(why), "{path}: {}", stderr(&o));
    }
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device_like());
    // A regular file is replaced.
    let f = t.path().join("old.parquet");
    std::fs::write(&f, "old").unwrap();
    ok(&["simulate", "--t-end", "0.01", "--trace", f.to_str().unwrap()]);
    assert!(std::fs::metadata(&f).unwrap().len() > 1000);
}

trait CharDevice {
    fn is_char_device_like(&self) -> bool;
}
impl CharDevice for std::fs::FileType {
    fn is_char_device_like(&self) -> bool {
        use std::os::unix::fs::FileTypeExt;
        self.is_char_device()
    }
}
