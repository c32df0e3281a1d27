//! The real `sweep` binary on small specs: determinism across thread counts, kill and resume,
//! shard union, failed runs, bad input, simulate and plan.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use sweep::columns::Value;
use sweep::dataset::{journals, part_files, read_records};
use sweep::output::Record;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sweep"))
}

fn write_spec(dir: &Path, v: serde_json::Value) -> PathBuf {
    let p = dir.join("spec.json");
    std::fs::write(&p, v.to_string()).unwrap();
    p
}

/// A spec of `n` short runs along θ0 (0.3 s each: stick-slip, and jumps at large θ0 are absent).
fn spec(n: usize, extra_theta: &[f64]) -> serde_json::Value {
    let mut vals: Vec<f64> = (0..n).map(|i| 6.0 * i as f64 / n as f64).collect();
    vals.extend_from_slice(extra_theta);
    serde_json::json!({"name": "t", "axes": {"theta0_deg": {"values": vals}}, "span": {"seconds": 0.3}})
}

fn run_ok(args: &[&str]) -> String {
    let o = bin().args(args).output().unwrap();
    assert!(o.status.success(), "sweep {args:?} failed: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Waits (at most a minute) until the journals of `dir` hold at least `n` runs.
fn wait_for_journalled(dir: &Path, n: usize) {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(60) {
        let lines: usize = journals(dir)
            .unwrap_or_default()
            .iter()
            .map(|j| std::fs::read_to_string(j).map(|s| s.lines().count()).unwrap_or(0))
            .sum();
        if lines >= n {
            return;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Asserts two datasets are equal, naming the first differing run and column.
fn assert_same(a: &[Record], b: &[Record], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: row counts differ");
    let cols = sweep::columns::columns();
    for (ra, rb) in a.iter().zip(b) {
        for (c, (x, y)) in cols.iter().zip(ra.iter().zip(rb)) {
            assert_eq!(x, y, "{what}: run {:?}, column {}", ra[1], c.name);
        }
    }
}

fn sorted(dir: &Path) -> Vec<Record> {
    let mut r = read_records(&dir.join("runs")).unwrap();
    r.sort_by_key(|x| match x[1] {
        Value::I64(Some(i)) => i,
        _ => -1,
    });
    r
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), spec(8, &[]));
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    run_ok(&["run", s.to_str().unwrap(), "--out", a.to_str().unwrap(), "--jobs", "1", "--quiet"]);
    run_ok(&["run", s.to_str().unwrap(), "--out", b.to_str().unwrap(), "--jobs", "2", "--quiet"]);
    let (ra, rb) = (sorted(&a), sorted(&b));
    assert_eq!(ra.len(), 8);
    assert_same(&ra, &rb, "--jobs 1 vs --jobs 2");
}

#[test]
fn a_killed_sweep_resumes_to_the_same_rows_without_duplicates() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), spec(40, &[]));
    let (full, killed) = (t.path().join("full"), t.path().join("killed"));
    run_ok(&["run", s.to_str().unwrap(), "--out", full.to_str().unwrap(), "--quiet"]);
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
    assert!(!journals(&dir).unwrap().is_empty(), "the kill left no journal: test too slow to interrupt");
    // Without --resume the directory is refused.
    let o = bin().args(["run", s.to_str().unwrap(), "--out", killed.to_str().unwrap(), "--quiet"]).output().unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--resume"));
    let report = run_ok(&["run", s.to_str().unwrap(), "--out", killed.to_str().unwrap(), "--resume", "--quiet"]);
    assert!(report.contains("recovered"), "{report}");
    assert!(journals(&dir).unwrap().is_empty());
    let (a, b) = (sorted(&full), sorted(&killed));
    assert_eq!(a.len(), 40);
    assert_same(&a, &b, "resumed vs uninterrupted");
    // A second resume has nothing left to do.
    let again = run_ok(&["run", s.to_str().unwrap(), "--out", killed.to_str().unwrap(), "--resume", "--quiet"]);
    assert!(again.contains("40 already done") && again.contains("0 run now"), "{again}");
}

#[test]
fn ctrl_c_writes_the_last_part_cleanly_and_resume_finishes() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), spec(40, &[]));
    let (full, cut) = (t.path().join("full"), t.path().join("cut"));
    run_ok(&["run", s.to_str().unwrap(), "--out", full.to_str().unwrap(), "--quiet"]);
    let child = bin()
        .args(["run", s.to_str().unwrap(), "--out", cut.to_str().unwrap(), "--jobs", "1", "--quiet"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let dir = cut.join("runs");
    wait_for_journalled(&dir, 3);
    let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "an interrupted sweep exits 1: {msg}");
    assert!(msg.contains("interrupted") && msg.contains("--resume"), "{msg}");
    assert!(journals(&dir).unwrap().is_empty(), "the last part must be written, not left in a journal");
    let partial = sorted(&cut).len();
    assert!(partial > 0 && partial < 40, "{partial} runs before the interrupt");
    run_ok(&["run", s.to_str().unwrap(), "--out", cut.to_str().unwrap(), "--resume", "--quiet"]);
    assert_same(&sorted(&full), &sorted(&cut), "interrupted and resumed vs uninterrupted");
}

#[test]
fn the_union_of_shards_is_the_unsharded_result() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), spec(7, &[]));
    let (whole, sharded) = (t.path().join("whole"), t.path().join("sharded"));
    run_ok(&["run", s.to_str().unwrap(), "--out", whole.to_str().unwrap(), "--quiet"]);
    for k in 1..=3 {
        run_ok(&[
            "run",
            s.to_str().unwrap(),
            "--out",
            sharded.to_str().unwrap(),
            "--shard",
            &format!("{k}/3"),
            "--quiet",
        ]);
    }
    assert_eq!(part_files(&sharded.join("runs")).unwrap().len(), 3);
    assert_same(&sorted(&whole), &sorted(&sharded), "union of shards vs whole");
}

#[test]
fn a_run_the_solver_cannot_finish_is_a_failed_row_and_the_sweep_completes() {
    let t = tempfile::tempdir().unwrap();
    // At θ0 = 25° the friction problem has no consistent solution at t ≈ 1.414 s (see MODEL.md).
    let v = serde_json::json!({"name": "f", "axes": {"theta0_deg": {"values": [5, 25]}}, "span": {"cycles": 1}});
    let s = write_spec(t.path(), v);
    let out = t.path().join("o");
    let report = run_ok(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(report.contains("1 failed"), "{report}");
    let r = sorted(&out);
    let col = |name: &str| sweep::columns::columns().iter().position(|c| c.name == name).unwrap();
    assert_eq!(r[0][col("status")], Value::Str(Some("no_jump".into())));
    assert_eq!(r[1][col("status")], Value::Str(Some("failed".into())));
    assert_eq!(r[1][col("error_kind")], Value::Str(Some("inconsistent_friction".into())));
    assert!(matches!(&r[1][col("error")], Value::Str(Some(e)) if e.contains("no consistent friction state")));
}

#[test]
fn bad_input_exits_non_zero_and_writes_nothing() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(
        t.path(),
        serde_json::json!({"axes": {"h_d": {"linspace": {"start": 0.004, "stop": 0.005, "num": 0}}}}),
    );
    let out = t.path().join("o");
    let o = bin().args(["run", s.to_str().unwrap(), "--out", out.to_str().unwrap()]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("axes.h_d.linspace.num must be ≥ 1"));
    assert!(!out.exists(), "a bad spec must write nothing");
    for args in [
        vec!["simulate", "--set", "theta0=10"],
        vec!["simulate", "--set", "h_d=1"],
        vec!["simulate", "--set", "k0"],
        vec!["simulate", "--rtol", "0"],
    ] {
        let o = bin().args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
    let o = bin().args(["simulate", "--set", "theta0=10"]).output().unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("did you mean `theta0_deg`"));
}

#[test]
fn simulate_prints_the_summary_and_writes_the_trace() {
    let t = tempfile::tempdir().unwrap();
    let trace = t.path().join("tr.parquet");
    let o = bin().args(["simulate", "--set", "theta0_deg=10", "--trace", trace.to_str().unwrap()]).output().unwrap();
    assert!(o.status.success());
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["status"], "jumped");
    assert!((j["t_jump"].as_f64().unwrap() - 1.7078).abs() < 1e-3);
    assert!(std::fs::metadata(&trace).unwrap().len() > 10_000);
    let plan = bin().args(["plan", "../../sweeps/smoke.json"]).output().unwrap();
    assert!(String::from_utf8_lossy(&plan.stdout).contains("6 runs"));
}
