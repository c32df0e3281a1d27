//! The boundary search on the real model: its critical values lie inside the brackets of a
//! dense grid, and a second invocation reuses every run and gives the same table.

use crate::common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use arrow_array::{Array, Float64Array, StringArray};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

fn sweep(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_sweep")).args(args).output().unwrap();
    assert!(o.status.success(), "sweep {args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The numbers of "N runs used (M reused …" in a boundary report.
fn used_and_reused(report: &str) -> (usize, usize) {
    let num_before = |s: &str| s.trim_end().rsplit(' ').next().unwrap().parse::<usize>().unwrap();
    let (head, tail) = report.split_once(" runs used (").expect("a boundary report");
    (num_before(head), tail.split(' ').next().unwrap().parse().unwrap())
}

fn read(path: &Path) -> arrow_array::RecordBatch {
    let f = std::fs::File::open(path).unwrap();
    let batches: Vec<_> =
        ParquetRecordBatchReaderBuilder::try_new(f).unwrap().build().unwrap().map(Result::unwrap).collect();
    assert_eq!(batches.len(), 1, "small files are one batch");
    batches[0].clone()
}

fn f64s(b: &arrow_array::RecordBatch, name: &str) -> Vec<f64> {
    let a = b.column_by_name(name).unwrap().as_any().downcast_ref::<Float64Array>().unwrap().clone();
    (0..a.len()).map(|i| a.value(i)).collect()
}

fn strs(b: &arrow_array::RecordBatch, name: &str) -> Vec<String> {
    let a = b.column_by_name(name).unwrap().as_any().downcast_ref::<StringArray>().unwrap().clone();
    (0..a.len()).map(|i| a.value(i).to_string()).collect()
}

#[test]
fn boundary_lies_inside_the_dense_grid_bracket_and_resumes() {
    let t = tempfile::tempdir().unwrap();
    let spec = t.path().join("b.json");
    std::fs::write(
        &spec,
        serde_json::json!({
            "name": "b",
            "axes": {"h_d": {"values": [0.004, 0.005]}},
            "boundary": {"axis": "theta0_deg", "min": 6.0, "max": 10.0, "coarse": 5, "tol": 0.01}
        })
        .to_string(),
    )
    .unwrap();
    let out = t.path().join("out");
    let report = sweep(&["boundary", spec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let b = read(&out.join("boundary.parquet"));
    let (hd, crit) = (f64s(&b, "h_d"), f64s(&b, "critical"));
    assert!(strs(&b, "status").iter().all(|s| s == "resolved"), "{report}");
    // Each bracket's ends are stored runs of opposite outcome, the jumping one where the table
    // says, and the critical value lies between them.
    let stored = common::rows(&out.join("runs"));
    let (lo, hi, dir) = (f64s(&b, "lo"), f64s(&b, "hi"), strs(&b, "direction"));
    for i in 0..hd.len() {
        let jumped = |x: f64| {
            let r = stored
                .iter()
                .find(|r| r.params.h_d == hd[i] && r.params.theta0_deg == x)
                .expect("a stored bracket end");
            r.summary.jumped()
        };
        assert_eq!((jumped(lo[i]), jumped(hi[i])), (dir[i] == "offset", dir[i] == "onset"), "row {i}");
        assert!(lo[i] < crit[i] && crit[i] < hi[i] && hi[i] - lo[i] <= 0.01, "row {i}");
    }

    // Dense grid over the same range, 0.1° apart.
    let dense = t.path().join("dense.json");
    std::fs::write(
        &dense,
        serde_json::json!({
            "name": "d",
            "axes": {"h_d": {"values": [0.004, 0.005]}, "theta0_deg": {"range": {"start": 6.0, "stop": 10.0, "step": 0.1}}}
        })
        .to_string(),
    )
    .unwrap();
    let dout = t.path().join("dense");
    sweep(&["run", dense.to_str().unwrap(), "--out", dout.to_str().unwrap(), "--quiet"]);
    let mut lines: BTreeMap<u64, Vec<(f64, bool)>> = BTreeMap::new();
    for r in common::rows(&dout.join("runs")) {
        assert_ne!(r.summary.status, wiper_core::Status::Failed, "{:?}", r.summary.error);
        lines.entry(r.params.h_d.to_bits()).or_default().push((r.params.theta0_deg, r.summary.jumped()));
    }
    for (h, mut pts) in lines {
        let h = f64::from_bits(h);
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let dense_brackets: Vec<(f64, f64)> =
            pts.windows(2).filter(|w| w[0].1 != w[1].1).map(|w| (w[0].0, w[1].0)).collect();
        let found: Vec<f64> = hd.iter().zip(&crit).filter(|(x, _)| **x == h).map(|(_, c)| *c).collect();
        assert_eq!(dense_brackets.len(), found.len(), "h_d = {h}: dense {dense_brackets:?} vs boundary {found:?}");
        for ((lo, hi), c) in dense_brackets.iter().zip(&found) {
            assert!(*lo <= *c && *c <= *hi, "h_d = {h}: boundary {c} outside the dense bracket [{lo}, {hi}]");
        }
    }

    // A second invocation reuses every run and writes the same table.
    let again = sweep(&["boundary", spec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let (used, reused) = used_and_reused(&again);
    assert!(used > 0 && used == reused, "{again}");
    assert_eq!(read(&out.join("boundary.parquet")), b);
}

/// One row of a boundary table: h_d, lo, hi, direction.
type Row = (f64, f64, f64, String);

/// A boundary search with `scan_every`, run twice: its rows, their `search` column, and its runs
/// (all reused the second time).
fn search(dir: &Path, spec: &Path, scan_every: usize) -> (Vec<Row>, Vec<String>, usize) {
    let mut d: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(spec).unwrap()).unwrap();
    d["boundary"]["scan_every"] = scan_every.into();
    let path = dir.join(format!("spec{scan_every}.json"));
    std::fs::write(&path, d.to_string()).unwrap();
    let out = dir.join(format!("out{scan_every}"));
    let report = sweep(&["boundary", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let b = read(&out.join("boundary.parquet"));
    let (hd, lo, hi, dir) = (f64s(&b, "h_d"), f64s(&b, "lo"), f64s(&b, "hi"), strs(&b, "direction"));
    let rows = (0..hd.len()).map(|i| (hd[i], lo[i], hi[i], dir[i].clone())).collect();
    let again = sweep(&["boundary", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let (used, reused) = used_and_reused(&again);
    assert!(used == used_and_reused(&report).0 && used == reused, "{report}\n{again}");
    (rows, strs(&b, "search"), used)
}

#[test]
fn continuation_finds_the_scans_transitions_bit_for_bit_in_fewer_runs() {
    let t = tempfile::tempdir().unwrap();
    let spec = t.path().join("c.json");
    std::fs::write(
        &spec,
        serde_json::json!({
            "name": "c",
            "axes": {"h_d": {"values": [0.0045, 0.005, 0.0055, 0.006, 0.0065, 0.007]}},
            "boundary": {"axis": "theta0_deg", "min": 6.0, "max": 12.0, "coarse": 13, "tol": 0.01},
            // The search's logic is under test, not the solver's accuracy: rtol 1e-6 halves the time.
            "solver": {"rtol": 1e-6, "atol": 1e-7}
        })
        .to_string(),
    )
    .unwrap();
    let (scan, how_s, runs_s) = search(t.path(), &spec, 1);
    let (cont, how_c, runs_c) = search(t.path(), &spec, 16);
    assert!(scan.len() >= 6 && how_s.iter().all(|s| s == "scan"), "{scan:?} {how_s:?}");
    // One line scanned (the anchor), the others continued; the same brackets, bit for bit.
    assert_eq!(how_c.iter().filter(|s| *s == "scan").count(), 1, "{how_c:?}");
    assert_eq!(cont, scan);
    assert!(3 * runs_c < 2 * runs_s, "{runs_c} runs by continuation, {runs_s} scanning");

    // The margin of every stored run: positive without a jump (at most N_min), negative with one.
    for r in common::rows(&t.path().join("out16").join("runs")) {
        let s = &r.summary;
        match s.jump_margin {
            None => assert_eq!(s.status, wiper_core::Status::Failed, "{s:?}"),
            Some(m) if s.jumped() => assert!(m < 0.0, "{s:?}"),
            Some(m) => assert!(m > 0.0 && m <= s.n_min, "{s:?}"),
        }
    }
}

/// The scanned line of a block has no transition (the onset leaves the range there), yet its
/// neighbours have: they are found, as by the scan (an adversarial review's case).
#[test]
fn lines_beside_a_scanned_line_without_transitions_are_searched() {
    let t = tempfile::tempdir().unwrap();
    let spec = t.path().join("m.json");
    std::fs::write(
        &spec,
        serde_json::json!({
            "name": "m",
            "axes": {"h_d": {"linspace": {"start": 0.002, "stop": 0.008, "num": 13}}, "theta0_deg": {"range": {"start": 0, "stop": 8, "step": 1}}},
            "boundary": {"axis": "theta0_deg", "tol": 0.05},
            // The search's logic is under test, not the solver's accuracy: rtol 1e-6 halves the time.
            "solver": {"rtol": 1e-6, "atol": 1e-7}
        })
        .to_string(),
    )
    .unwrap();
    let (scan, _, _) = search(t.path(), &spec, 1);
    let (cont, how, _) = search(t.path(), &spec, 16);
    assert!(scan.len() >= 3, "{scan:?}");
    assert_eq!(cont, scan, "{how:?}");
}
