//! `sweep compact` and `sweep merge`: a dataset's parts rewritten into a few large ones, and
//! datasets written apart merged into one, each checked before anything is written.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use super::output::Told;
use crate::dataset::compact::{self, CompactReport};
use crate::dataset::lock::{WriterCommand, WriterInfo};
use crate::dataset::names::dataset_dirs;
use crate::dataset::study::Study;
use crate::dataset::{Dataset, Open};
use crate::error::SweepError;
use crate::shard::Shard;

/// Opens the existing dataset `dir` for a maintenance command, recovering dead writers. Its
/// parts carry the study's specs (one, or a list), solver options and the command.
fn open_existing(dir: &Path, command: WriterCommand, study: &Study) -> Result<crate::dataset::Opened, SweepError> {
    let meta = crate::dataset::meta::of_study(study, command);
    Dataset::open(
        dir,
        Open {
            study,
            info: WriterInfo::new(command, "", "", Shard::ALL),
            resume: true,
            meta,
            wanted: &Default::default(),
        },
    )
}

/// `sweep compact`: its report (exit status 1 if interrupted).
pub fn compact(p: &Path, max_rows: usize, stop: &AtomicBool) -> Result<Told, SweepError> {
    let r = compact_dataset(p, max_rows, stop)?;
    Ok(Told::report(crate::report::compaction(&p.display().to_string(), &r), r.interrupted))
}

fn compact_dataset(p: &Path, max_rows: usize, stop: &AtomicBool) -> Result<CompactReport, SweepError> {
    let (_, dir) = dataset_dirs(p);
    let study = Study::require(&dir)?;
    let opened = open_existing(&dir, WriterCommand::Compact, &study)?;
    let _held = opened.ds.lock.exclusive()?;
    let mut r = compact::compact(&dir, &study, &opened.ds.namer, &opened.ds.meta, max_rows, stop)?;
    r.recovery = opened.recovery;
    // Every part is now this compaction's, sealed: a dataset begun before seals refuses an
    // unsealed part from now on.
    if !r.interrupted && !study.sealed {
        let mut s = Study::require(&dir)?;
        s.sealed = true;
        s.save(&dir)?;
        r.sealed_now = true;
    }
    Ok(r)
}

/// `sweep merge`: the datasets `sources` into `into`; its report (exit status 1 if interrupted).
pub fn merge(into: &Path, sources: &[PathBuf], max_rows: usize, stop: &AtomicBool) -> Result<Told, SweepError> {
    let r = merge_datasets(into, sources, max_rows, stop)?;
    Ok(Told::report(crate::report::compaction(&into.display().to_string(), &r), r.interrupted))
}

fn merge_datasets(
    into: &Path,
    sources: &[PathBuf],
    max_rows: usize,
    stop: &AtomicBool,
) -> Result<CompactReport, SweepError> {
    let (out, dir) = dataset_dirs(into);
    refuse_overlaps(into, &dir, sources)?;
    let (study, srcs) = merged_study(&dir, sources)?;
    let created = !dir.exists();
    let merged = (|| {
        let opened = open_existing(&dir, WriterCommand::Merge, &study)?;
        let _held = opened.ds.lock.exclusive()?;
        // The destination's runs decide what is a duplicate: its parts are verified first.
        crate::dataset::verify::require_trusted(&dir, &study)?;
        let src_dirs: Vec<compact::MergeSource<'_>> =
            srcs.iter().map(|s| compact::MergeSource { runs: &s.runs, study: &s.study }).collect();
        let r = compact::merge(&dir, &src_dirs, &opened.ds.namer, &opened.ds.meta, max_rows, stop)?;
        Ok::<_, SweepError>((r, opened.recovery))
    })();
    let r = match merged {
        Ok((mut r, recovery)) => {
            r.recovery = recovery;
            r
        }
        Err(e) => {
            // A dataset this merge created and could not complete is removed again.
            if created {
                let _ = std::fs::remove_dir_all(&dir);
                let _ = std::fs::remove_dir_all(crate::dataset::names::state_dir(&dir));
            }
            return Err(e);
        }
    };
    // Boundary table parts travel too; the table is assembled once all are there.
    let lock = crate::dataset::lock::DatasetLock::open(&dir)?;
    let _held = lock.exclusive()?;
    let src_outs: Vec<&Path> = srcs.iter().map(|s| s.out.as_path()).collect();
    crate::boundary::merge_tables(&out, &src_outs, &study)?;
    Ok(r)
}

/// A source that is the destination `dir`, or holds it, or lies in it, would wait on its own
/// lock or copy into itself: refused at once, paths and links resolved; so is a source given twice.
fn refuse_overlaps(into: &Path, dir: &Path, sources: &[PathBuf]) -> Result<(), SweepError> {
    let (dst_real, mut seen) = (resolved(dir), Vec::new());
    for s in sources {
        let src_real = resolved(&dataset_dirs(s).1);
        let (a, b) = (&src_real, &dst_real);
        if a == b || a.starts_with(b) || b.starts_with(a) {
            return Err(SweepError::Usage(format!(
                "cannot merge {} into {}: the source {} the destination ({} and {}, links resolved)",
                s.display(),
                into.display(),
                if a == b { "is" } else { "overlaps" },
                a.display(),
                b.display()
            )));
        }
        if seen.contains(&src_real) {
            return Err(SweepError::Usage(format!("the source {} is given twice", s.display())));
        }
        seen.push(src_real);
    }
    Ok(())
}

/// One source of a merge.
struct Source {
    /// Its output directory (holding `boundary/`).
    out: PathBuf,
    /// Its runs dataset.
    runs: PathBuf,
    study: Study,
}

/// The study of the merged dataset (the destination's, if any, extended by every source's) and
/// the sources, each checked before anything is written: finished (no journals to recover, no
/// live writer), every part and run id readable, and of the same study.
fn merged_study(dir: &Path, sources: &[PathBuf]) -> Result<(Study, Vec<Source>), SweepError> {
    let mut study = Study::load(dir)?;
    let mut srcs = Vec::new();
    for s in sources {
        let (src_out, src) = dataset_dirs(s);
        let st = Study::require(&src)?;
        let dead = crate::dataset::recover::dead_journals(&src, "")?;
        if !dead.is_empty() {
            return Err(SweepError::dataset(
                &src,
                format!("holds {} journal(s) of an interrupted writer: finish it with --resume first", dead.len()),
            ));
        }
        for tag in crate::dataset::lock::writer_tags(&src)? {
            if let crate::dataset::lock::Liveness::Alive(w) = crate::dataset::lock::probe(&src, &tag)? {
                return Err(SweepError::dataset(
                    &src,
                    format!(
                        "is still being written by `sweep {}` (pid {} on {}): merge it when that has finished",
                        w.command, w.pid, w.host
                    ),
                ));
            }
        }
        for p in crate::dataset::parts(&src)? {
            crate::parquet_io::read_ids(&src.join(p), &st.fingerprint())?;
        }
        match &mut study {
            Some(s) => {
                let diffs = s.differences_from(&st, "the source");
                if !diffs.is_empty() {
                    return Err(crate::dataset::study::refusal(&src, &diffs));
                }
                s.extend(&st);
            }
            None => study = Some(st.clone()),
        }
        srcs.push(Source { out: src_out, runs: src, study: st });
    }
    let study = study.ok_or_else(|| SweepError::Usage("sweep merge needs at least one source".into()))?;
    Ok((study, srcs))
}

/// `p` with links and `.`/`..` resolved: the deepest existing ancestor made canonical, the rest
/// appended (a destination may not exist yet).
fn resolved(p: &Path) -> PathBuf {
    let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let mut head = abs.as_path();
    let mut tail = Vec::new();
    loop {
        if let Ok(c) = std::fs::canonicalize(head) {
            return tail.iter().rev().fold(c, |acc: PathBuf, n| acc.join(n));
        }
        match (head.parent(), head.file_name()) {
            (Some(parent), Some(name)) => {
                tail.push(name.to_os_string());
                head = parent;
            }
            _ => return abs,
        }
    }
}

/// `sweep rebuild-study`: writes the study file of a dataset whose study file is damaged (or
/// missing) anew from its parts' metadata, keeping the damaged one beside it.
pub fn rebuild_study(p: &Path) -> Result<Told, SweepError> {
    let (_, dir) = dataset_dirs(p);
    if let Ok(Some(_)) = Study::load(&dir) {
        return Err(SweepError::dataset(
            &dir,
            "has an intact study file (its checksum holds): nothing to rebuild, and it is left as it is",
        ));
    }
    let (study, parts, kept) = crate::dataset::rebuild::rebuild(&dir)?;
    let plans: Vec<String> =
        study.plans.iter().map(|p| format!("{} `{}` ({} shard(s))", p.command, p.name, p.shards)).collect();
    let kept = if kept {
        format!("; the damaged file is kept as {}.damaged", crate::dataset::names::STUDY)
    } else {
        String::new()
    };
    let text = format!(
        "{}: rebuilt its study from {parts} part(s): results version {}, plans {}{kept}; `sweep status` checks the runs against it (a plan that stored no part of its own is not in it: run it again with --resume)",
        dir.display(),
        study.results_version,
        plans.join(", "),
    );
    Ok(Told::report(text, false))
}
