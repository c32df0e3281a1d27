//! Datasets of earlier results versions: one of version 12 (before the solver options were
//! columns) and one of 13 (before the contact) verify with their own ids and checksums, read as
//! they were written (13: as runs on rigid glass) and keep their schema through compact and merge.

use std::path::Path;

use crate::common::*;

/// The dataset of `out` turned into one of results version `version` (12 or 13), as that
/// version wrote it: a study without the contact and the lip's parameters, parts without the
/// columns added since (at 12 also the solver options but method, rtol and atol), ids and
/// checksums of the version.
fn as_version(out: &Path, version: u32) {
    use parquet::file::metadata::KeyValue;
    let runs = out.join("runs");
    let study_file = runs.parent().unwrap().join("runs.state/study.json");
    let mut st: serde_json::Value = serde_json::from_slice(&std::fs::read(&study_file).unwrap()).unwrap();
    st["results_version"] = version.into();
    // As a build of that version wrote it: no contact, no checksum, no seals.
    for key in ["contact", "checksum", "sealed"] {
        st.as_object_mut().unwrap().remove(key);
    }
    for name in sweep::id::CONTACT_PARAMS {
        st["fixed"].as_object_mut().unwrap().remove(name);
    }
    std::fs::write(&study_file, serde_json::to_vec_pretty(&st).unwrap()).unwrap();
    let key = sweep::dataset::study::Study::require(&runs).unwrap().fingerprint();
    for p in sweep::dataset::parts(&runs).unwrap() {
        let mut rows = sweep::parquet_io::read_rows(&runs.join(&p), |_| true).unwrap();
        for r in &mut rows {
            let span = wiper_core::Span { t_end: r.summary.t_end, after_jump: r.after_jump };
            r.run_id = sweep::id::run_id_of(version, &r.params, &r.options, span);
        }
        let mut meta = sweep::parquet_io::metadata(&runs.join(&p)).unwrap();
        meta.retain(|kv| kv.key != sweep::dataset::verify::DIGEST_KEY && kv.key != sweep::dataset::meta::CONTACT_KEY);
        for kv in &mut meta {
            if kv.key == sweep::parquet_io::RESULTS_VERSION_KEY {
                *kv = KeyValue::new(kv.key.clone(), version.to_string());
            } else if kv.key == sweep::parquet_io::STUDY_KEY {
                *kv = KeyValue::new(kv.key.clone(), key.clone());
            }
        }
        let batch = sweep::parquet_io::runs_batch_of(&rows, version).unwrap();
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
        as_version(out, 12);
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

/// A dataset of results version 13 (before the contact: its parts lack `contact`, the lip's
/// parameters, `max_penetration` and the decision counts) verifies, reads as runs on rigid
/// glass, keeps its schema through compact and merge, and is not extended by this build.
#[test]
fn a_dataset_of_version_13_verifies_reads_as_rigid_glass_and_keeps_its_schema() {
    let t = tempfile::tempdir().unwrap();
    let spec = grid("w", 3, serde_json::json!({"span": {"seconds": 0.3, "after_jump": "continue"}}));
    let out = t.path().join("w");
    let s = write_spec(t.path(), "w", &spec);
    ok(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let mut fresh = rows(&out.join("runs"));
    fresh.sort_by_key(|r| r.index);
    as_version(&out, 13);
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("3 stored, 0 missing"), "{text}");
    let into = t.path().join("m");
    ok(&["merge", into.to_str().unwrap(), out.to_str().unwrap()]);
    ok(&["compact", out.to_str().unwrap()]);
    for dir in [&out, &into] {
        let runs = dir.join("runs");
        let cols = part_columns(&runs);
        assert!(cols.windows(2).all(|w| w[0] == w[1]), "{cols:?}");
        for name in ["contact", "contact_stiffness", "max_penetration", "indeterminate"] {
            assert!(!cols[0].iter().any(|n| n == name), "{name} in a part of 13: {cols:?}");
        }
        assert!(cols[0].iter().any(|n| n == "h_max"));
        let study = sweep::dataset::study::Study::require(&runs).unwrap();
        assert_eq!(study.results_version, 13);
        let mut got = Vec::new();
        for p in sweep::dataset::parts(&runs).unwrap() {
            got.extend(sweep::dataset::verify::verified_rows(&runs.join(p), &study).unwrap());
        }
        got.sort_by_key(|r| r.index);
        assert_eq!(got.len(), 3);
        for (r, f) in got.iter().zip(&fresh) {
            assert_eq!(r.params.contact, wiper_core::ContactLaw::Rigid);
            // The values of 13 are those of 14 on rigid glass, bit for bit.
            assert_eq!(
                (r.summary.t_reached.to_bits(), r.summary.n_min.to_bits()),
                (f.summary.t_reached.to_bits(), f.summary.n_min.to_bits())
            );
        }
    }
    assert_eq!(status(&into).0, Some(0));
    let r = sweep(&["run", s.to_str().unwrap(), "--out", into.to_str().unwrap(), "--resume", "--quiet"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("results version: the dataset holds results of version 13"), "{}", stderr(&r));
}

/// A dataset that the build before the contact wrote (results version 13, commit 6bfe234:
/// `tests/fixtures/v13`, from its `spec.json`) verifies with its own ids and checksums, and its
/// values are those this build computes on rigid glass, bit for bit, column by column.
#[test]
fn the_dataset_a_build_of_version_13_wrote_verifies_and_holds_this_builds_values() {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/v13");
    let t = tempfile::tempdir().unwrap();
    let old = t.path().join("old");
    copy_dir(&fixture.join("runs"), &old.join("runs"));
    let (code, text) = status(&old);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("4 stored, 0 missing"), "{text}");
    let runs = old.join("runs");
    let study = sweep::dataset::study::Study::require(&runs).unwrap();
    let mut stored = Vec::new();
    for p in sweep::dataset::parts(&runs).unwrap() {
        stored.extend(sweep::dataset::verify::verified_rows(&runs.join(p), &study).unwrap());
    }
    stored.sort_by_key(|r| r.index);
    // The same spec run now, into a dataset of this build's version.
    let new = t.path().join("new");
    let spec = fixture.join("spec.json");
    ok(&["run", spec.to_str().unwrap(), "--out", new.to_str().unwrap(), "--quiet"]);
    let mut fresh = rows(&new.join("runs"));
    fresh.sort_by_key(|r| r.index);
    assert_eq!((stored.len(), fresh.len()), (4, 4));
    for (a, b) in stored.iter().zip(&fresh) {
        assert_eq!(a.params.contact, wiper_core::ContactLaw::Rigid);
        assert!(a.summary.flight.is_some(), "a run continued after the jump");
        for c in sweep::columns::columns().iter().filter(|c| c.since() <= 13 && c.name != "run_id") {
            let (x, y) = (c.value(a), c.value(b));
            let same = x == y || matches!((x.f64(), y.f64()), (Some(p), Some(q)) if p.to_bits() == q.to_bits());
            assert!(same, "run {}, column {}: {x:?} stored at 13, {y:?} now", a.index, c.name);
        }
    }
    // This build does not add runs to it.
    let r = sweep(&["run", spec.to_str().unwrap(), "--out", old.to_str().unwrap(), "--resume", "--quiet"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("results version: the dataset holds results of version 13"), "{}", stderr(&r));
}
