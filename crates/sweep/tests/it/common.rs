//! Helpers for the tests that drive the real `sweep` binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use sweep::columns::RunRow;
use sweep::dataset::{names, parts};
use sweep::parquet_io::read_rows;

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sweep"))
}

pub fn write_spec(dir: &Path, name: &str, v: &serde_json::Value) -> PathBuf {
    let p = dir.join(format!("{name}.json"));
    std::fs::write(&p, v.to_string()).unwrap();
    p
}

pub fn sweep(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

/// Runs `sweep args`, asserting success; returns stderr.
pub fn ok(args: &[&str]) -> String {
    let o = sweep(args);
    assert!(o.status.success(), "sweep {args:?} failed ({:?}): {}", o.status, String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The number just before `what` in `text` (e.g. `count_before(r, " run now")`), or panics.
pub fn count_before(text: &str, what: &str) -> usize {
    let i = text.find(what).unwrap_or_else(|| panic!("`{what}` not in: {text}"));
    let head = text[..i].trim_end();
    let num: String = head.chars().rev().take_while(|c| c.is_ascii_digit()).collect();
    assert!(!num.is_empty(), "no number before `{what}` in: {text}");
    num.chars().rev().collect::<String>().parse().unwrap()
}

/// Every row of the runs dataset `dir`, sorted by run id.
pub fn rows(dir: &Path) -> Vec<RunRow> {
    let mut v = Vec::new();
    for p in parts(dir).unwrap() {
        v.extend(read_rows(&dir.join(p), |_| true).unwrap());
    }
    v.sort_by_key(|r| r.run_id);
    v
}

/// The journals of a dataset directory.
pub fn journals(dir: &Path) -> Vec<String> {
    sweep::dataset::state_files(dir).unwrap().into_iter().filter(|n| names::journal_tag(n).is_some()).collect()
}

/// Waits (at most a minute) until the journals of `dir` hold at least `n` lines.
pub fn wait_for_journalled(dir: &Path, n: usize) {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(60) {
        let state = sweep::dataset::names::state_dir(dir);
        let lines: usize = journals(dir)
            .iter()
            .map(|j| std::fs::read(state.join(j)).map(|s| s.iter().filter(|b| **b == b'\n').count()).unwrap_or(0))
            .sum();
        if lines >= n {
            return;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Asserts two datasets hold the same runs with the same values, naming the first difference.
pub fn assert_same(a: &[RunRow], b: &[RunRow], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: row counts differ");
    for (ra, rb) in a.iter().zip(b) {
        for c in sweep::columns::columns() {
            let (x, y) = (c.value(ra), c.value(rb));
            // NaN-valued cells are equal when both are NaN.
            let same = x == y || matches!((x.f64(), y.f64()), (Some(p), Some(q)) if p.is_nan() && q.is_nan());
            assert!(same, "{what}: run {} (index {}), column {}: {x:?} vs {y:?}", ra.run_id, ra.index, c.name);
        }
    }
}

/// A spec of `n` short runs along θ0 (0.3 s each).
pub fn short_spec(name: &str, n: usize) -> serde_json::Value {
    let vals: Vec<f64> = (0..n).map(|i| 6.0 * i as f64 / n as f64).collect();
    serde_json::json!({"name": name, "axes": {"theta0_deg": {"values": vals}}, "span": {"seconds": 0.3}})
}

/// Every file name in a directory tree with its content, for "nothing was written" checks.
pub fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(snapshot(&p));
            } else {
                out.push((p.clone(), std::fs::read(&p).unwrap_or_default()));
            }
        }
    }
    out.sort();
    out
}

/// A short spec of `n` runs along θ0 ([`short_spec`]) with the keys of `extra` set.
pub fn grid(name: &str, n: usize, extra: serde_json::Value) -> serde_json::Value {
    let mut v = short_spec(name, n);
    for (k, x) in extra.as_object().unwrap() {
        v[k] = x.clone();
    }
    v
}

/// `sweep status OUT`: its exit code and stdout.
pub fn status(out: &Path) -> (Option<i32>, String) {
    let o = sweep(&["status", out.to_str().unwrap()]);
    (o.status.code(), String::from_utf8_lossy(&o.stdout).into_owned())
}

/// Copies the runs directory `from` (and its state directory) to `to`.
pub fn copy_dir(from: &Path, to: &Path) {
    copy_files(from, to);
    copy_files(&sweep::dataset::names::state_dir(from), &sweep::dataset::names::state_dir(to));
}

/// Copies the files of directory `from` into `to` (flat).
pub fn copy_files(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// A dataset `dir/o` of `n` short runs, each in a part of its own (run into `dir/src`, then
/// merged with one row per part).
pub fn one_run_per_part(dir: &Path, n: usize) -> std::path::PathBuf {
    let src = dir.join("src");
    let spec = write_spec(dir, "r", &short_spec("r", n));
    ok(&["run", spec.to_str().unwrap(), "--out", src.to_str().unwrap(), "--quiet"]);
    let out = dir.join("o");
    ok(&["merge", out.to_str().unwrap(), src.to_str().unwrap(), "--max-rows", "1"]);
    out
}

/// `sweep summary DIR --json`, which must succeed, as its list of grid points.
pub fn summary(dir: &Path) -> Vec<serde_json::Value> {
    let o = sweep(&["summary", dir.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap().as_array().unwrap().clone()
}
