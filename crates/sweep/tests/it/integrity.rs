//! Every stored byte accounted for: each part's seal verified against single-bit flips of every
//! byte, a part that fails set aside by a resumed writer, and the study file proving itself (a
//! checksum over it, a damaged one named as such, `rebuild-study` writing it anew from what the
//! parts carry).

use crate::common::*;

/// The study file of the runs directory of `out`.
fn study_file(out: &std::path::Path) -> std::path::PathBuf {
    out.join("runs.state").join("study.json")
}

/// Three studies (a grid run in two shards plus a second plan, a boundary search, a sampled
/// design, then compacted): one changed byte in a plan of the study file is named as damage
/// by `status` and refused by `run --resume`; `rebuild-study` writes the study that was there
/// (equal in every field), and `status` is complete again.
#[test]
fn a_damaged_study_is_named_and_rebuilt_from_the_parts() {
    let t = tempfile::tempdir().unwrap();
    let grid_spec = write_spec(t.path(), "g", &short_spec("g", 4));
    let more = write_spec(
        t.path(),
        "g2",
        &serde_json::json!({"name": "g2", "axes": {"theta0_deg": {"values": [0.5, 1.7, 2.9]}}, "span": {"seconds": 0.3}}),
    );
    let search = write_spec(
        t.path(),
        "b",
        &serde_json::json!({"name": "b", "axes": {"h_d": {"values": [0.005]}}, "span": {"seconds": 0.3},
            "boundary": {"axis": "theta0_deg", "min": 6.0, "max": 10.0, "coarse": 3, "tol": 0.5}}),
    );
    let sampled = write_spec(
        t.path(),
        "s",
        &serde_json::json!({"name": "s", "span": {"seconds": 0.2},
            "sample": {"n": 8, "method": "lhs", "seed": 3, "params": {"theta0_deg": {"uniform": [1, 5]}}}}),
    );
    let cases: Vec<(std::path::PathBuf, Vec<Vec<&str>>)> = vec![
        (grid_spec.clone(), vec![vec!["run", "--shard", "1/2"], vec!["run", "--shard", "2/2"]]),
        (search.clone(), vec![vec!["boundary"]]),
        (sampled.clone(), vec![vec!["run"]]),
    ];
    for (k, (spec, commands)) in cases.iter().enumerate() {
        let out = t.path().join(format!("o{k}"));
        let o = out.to_str().unwrap();
        for c in commands {
            let mut args = vec![c[0], spec.to_str().unwrap(), "--out", o, "--quiet"];
            args.extend(&c[1..]);
            ok(&args);
        }
        if k == 0 {
            ok(&["run", more.to_str().unwrap(), "--out", o, "--quiet"]);
            ok(&["compact", o]);
        }
        let runs = out.join("runs");
        let original = sweep::dataset::study::Study::require(&runs).unwrap();
        let text = std::fs::read_to_string(study_file(&out)).unwrap();
        assert!(text.contains("\"checksum\": \"xxh64:"), "{text}");
        // One changed byte in a plan: a parameter's name.
        let damaged = text.replacen("theta0_deg", "theta0_deh", 1);
        assert_ne!(damaged, text);
        std::fs::write(study_file(&out), &damaged).unwrap();
        let (code, said) = (sweep(&["status", o]).status.code(), stderr(&sweep(&["status", o])));
        assert_eq!(code, Some(2), "{said}");
        assert!(said.contains("study.json is damaged") && said.contains("sweep rebuild-study"), "{said}");
        let r = sweep(&["run", grid_spec.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
        assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
        assert!(stderr(&r).contains("damaged"), "{}", stderr(&r));
        let told = stderr(&sweep(&["rebuild-study", o]));
        assert!(told.contains("rebuilt its study"), "{told}");
        let rebuilt = sweep::dataset::study::Study::require(&runs).unwrap();
        let mut want = original.clone();
        let mut got = rebuilt.clone();
        want.plans.sort_by(|a, b| a.spec_hash.cmp(&b.spec_hash));
        got.plans.sort_by(|a, b| a.spec_hash.cmp(&b.spec_hash));
        assert_eq!(got, want, "case {k}");
        assert_eq!(std::fs::read_to_string(study_file(&out).with_extension("json.damaged")).unwrap(), damaged);
        let (code, text) = status(&out);
        assert_eq!(code, Some(0), "case {k}: {text}");
        let again = sweep(&["rebuild-study", o]);
        assert_eq!(again.status.code(), Some(2), "an intact study is left as it is");
    }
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
    let name = rewrite_a_part(&out, |rows| {
        rows.remove(1);
    });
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

/// What a SIGKILLed compaction leaves (a temporary file, its writer lock, its signature in the
/// dataset lock): `status` reports the leftovers; a later lock timeout names the signature as
/// stale (its process is dead) instead of as the holder; the next writing command removes them
/// and says so.
#[test]
fn a_killed_compactions_leftovers_are_reported_stale_and_cleaned() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "k", &short_spec("k", 3));
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    ok(&["run", s.to_str().unwrap(), "--out", o, "--quiet"]);
    let runs = out.join("runs");
    let state = sweep::dataset::names::state_dir(&runs);
    let mut gone = std::process::Command::new("true").spawn().unwrap();
    let dead_pid = gone.id();
    gone.wait().unwrap();
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    let signature = format!("`sweep compact {o}` (pid {dead_pid} on {}) since unix time 1\n", host.trim());
    std::fs::write(state.join("lock"), &signature).unwrap();
    std::fs::write(state.join(".study.json.tmp"), b"{\"half\": ").unwrap();
    std::fs::write(state.join("writer-compact-dead00000000.lock"), b"{}").unwrap();
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("1 temporary file(s) and 1 lock file(s) of dead writers"), "{text}");
    let lock = sweep::dataset::lock::DatasetLock::open(&runs).unwrap();
    let held = lock.shared().unwrap();
    let r = bin().args(["compact", o]).env("WIPER_JUMP_LOCK_TIMEOUT", "0.3").output().unwrap();
    drop(held);
    let said = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{said}");
    assert!(said.contains("held by a reader that holds it shared"), "{said}");
    assert!(said.contains(&format!("(pid {dead_pid} on")) && said.contains("is stale: that process is dead"), "{said}");
    let r = sweep(&["run", s.to_str().unwrap(), "--out", o, "--resume"]);
    let said = stderr(&r);
    assert_eq!(r.status.code(), Some(0), "{said}");
    assert!(
        said.contains("removed 1 temporary file(s)") && said.contains("removed 1 lock file(s) of dead writers"),
        "{said}"
    );
    let (code, text) = status(&out);
    assert!(code == Some(0) && !text.contains("left by killed commands"), "{text}");
}

/// The first part of the dataset `out` rewritten as pyarrow would, keeping its metadata, with
/// its rows as `edit` leaves them (a change no seal vouches for); its name.
fn rewrite_a_part(out: &std::path::Path, edit: impl FnOnce(&mut Vec<sweep::columns::RunRow>)) -> String {
    let dir = out.join("runs");
    let name = sweep::dataset::parts(&dir).unwrap()[0].clone();
    let path = dir.join(&name);
    let meta = sweep::parquet_io::metadata(&path).unwrap();
    let mut kept = sweep::parquet_io::read_rows(&path, |_| true).unwrap();
    edit(&mut kept);
    let batch = sweep::parquet_io::runs_batch(&kept).unwrap();
    let props = parquet::file::properties::WriterProperties::builder().set_key_value_metadata(Some(meta)).build();
    let f = std::fs::File::create(&path).unwrap();
    let mut w = parquet::arrow::ArrowWriter::try_new(f, batch.schema(), Some(props)).unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
    name
}

/// Commands that read stored runs without `--resume` verify them first: a boundary search that
/// would reuse the runs of a damaged part, and a merge into a dataset with one (whose runs
/// decide what is a duplicate), are refused naming the part, and write nothing.
#[test]
fn readers_of_stored_runs_refuse_a_damaged_part() {
    let t = tempfile::tempdir().unwrap();
    let v = serde_json::json!({"name": "d", "axes": {"h_d": {"values": [0.005]}, "theta0_deg": {"values": [6, 8, 10]}},
        "span": {"seconds": 0.3}, "boundary": {"axis": "theta0_deg", "min": 6.0, "max": 10.0, "coarse": 3, "tol": 0.5}});
    let s = write_spec(t.path(), "d", &v);
    let (out, src) = (t.path().join("o"), t.path().join("src"));
    ok(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    ok(&["run", s.to_str().unwrap(), "--out", src.to_str().unwrap(), "--quiet"]);
    let name = rewrite_a_part(&out, |rows| rows[0].summary.n_min += 1.0);
    let before = snapshot(&out);
    for args in [
        vec!["boundary", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"],
        vec!["merge", out.to_str().unwrap(), src.to_str().unwrap()],
    ] {
        let r = sweep(&args);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(&name) && stderr(&r).contains("--resume"), "{args:?}: {}", stderr(&r));
        assert_eq!(snapshot(&out), before, "{args:?} wrote");
    }
}

/// A study file whose checksum key itself is damaged is damage too (an unknown key), and a
/// dataset begun before seals is sealed by a compaction, even of a single part.
#[test]
fn a_damaged_checksum_key_is_damage_and_compact_seals_an_old_dataset() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "c", &short_spec("c", 2));
    let out = t.path().join("o");
    ok(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let text = std::fs::read_to_string(study_file(&out)).unwrap();
    std::fs::write(study_file(&out), text.replace("\"checksum\"", "\"checksuo\"")).unwrap();
    let r = sweep(&["status", out.to_str().unwrap()]);
    assert!(r.status.code() == Some(2) && stderr(&r).contains("is damaged"), "{}", stderr(&r));
    let old = t.path().join("v13");
    let runs = old.join("runs");
    copy_dir(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/v13/runs"), &runs);
    let part = runs.join(&sweep::dataset::parts(&runs).unwrap()[0]);
    assert_eq!(sweep::dataset::seal::check(&part).unwrap(), sweep::dataset::seal::Seal::Absent);
    let said = stderr(&sweep(&["compact", old.to_str().unwrap()]));
    assert!(said.contains("every part now carries a seal"), "{said}");
    let part = runs.join(&sweep::dataset::parts(&runs).unwrap()[0]);
    assert_eq!(sweep::dataset::seal::check(&part).unwrap(), sweep::dataset::seal::Seal::Intact);
    assert!(sweep::dataset::study::Study::require(&runs).unwrap().sealed);
    assert_eq!(status(&old).0, Some(0));
}

/// Where the runs directory cannot be exchanged (it holds a subdirectory, or is the working
/// directory of the compaction), the compaction swaps its parts one by one, and says so.
#[test]
fn a_compaction_that_cannot_exchange_swaps_one_by_one() {
    let t = tempfile::tempdir().unwrap();
    let out = one_run_per_part(t.path(), 6);
    let dir = out.join("runs");
    let values = rows(&dir);
    std::fs::create_dir(dir.join("notes")).unwrap();
    let r = sweep(&["compact", out.to_str().unwrap(), "--max-rows", "2"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert!(stderr(&r).contains("cannot exchange directories"), "{}", stderr(&r));
    assert!(dir.join("notes").is_dir());
    std::fs::remove_dir(dir.join("notes")).unwrap();
    let r = bin().args(["compact", ".", "--max-rows", "3"]).current_dir(&dir).output().unwrap();
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert!(stderr(&r).contains("cannot exchange directories"), "{}", stderr(&r));
    assert_eq!(status(&out).0, Some(0));
    assert_same(&values, &rows(&dir), "after the compactions");
}
