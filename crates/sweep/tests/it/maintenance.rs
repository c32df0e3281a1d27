//! `sweep status` per shard, `sweep merge` of shards written apart (with their boundary tables),
//! and what the maintenance commands refuse.

use std::path::Path;
use std::process::Stdio;

use crate::common::*;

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
