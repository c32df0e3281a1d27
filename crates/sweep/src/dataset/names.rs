//! The files of a runs dataset, and the writer tag each name carries.
//!
//! The runs directory (`runs/`) holds finished parts and nothing else, so that every reader of
//! the directory (pandas, polars, DuckDB `runs/*`) reads exactly the stored runs. Everything
//! else lives in its state directory beside it ([`state_dir`]: `runs.state/`):
//!
//! | name | where | what |
//! | --- | --- | --- |
//! | `part-{tag}-{seq}.parquet` | `runs/` | a part: committed runs |
//! | `study.json` | state | the study: what every run shares, and the plans run into it |
//! | `lock` | state | the dataset lock (commits, recovery, compaction) |
//! | `writer-{tag}.lock` | state | held by a live writer for its lifetime |
//! | `journal-{tag}-{seq}.jsonl` | state | a writer's runs not yet in a part |
//! | `claims-{tag}.bin` | state | the runs a writer claimed before computing them ([`super::claims`]) |
//! | `claims.lock` | state | held while a run is claimed |
//! | `.{name}.tmp` | state | a file being written (renamed into place when complete), or a part compacted away |
//! | `compact-{tag}.json` | state | a committed compaction, completed by the next lock holder if its writer died |
//! | `next/` | state | a compaction's new runs directory, exchanged with `runs/` in one step (the old one, after) |
//! | `set-aside/part-*.parquet` | state | a part that failed verification, set aside by a resumed writer (never deleted) |

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// The study file, in the state directory.
pub const STUDY: &str = "study.json";
/// The dataset lock, in the state directory.
pub const LOCK: &str = "lock";
/// Held while a writer claims a run ([`super::claims`]), in the state directory.
pub const CLAIMS_LOCK: &str = "claims.lock";
/// The study file of the earlier layout, inside the runs directory ([`super::upgrade`]).
pub const OLD_STUDY: &str = "_study.json";
/// The dataset lock of the earlier layout, inside the runs directory.
pub const OLD_LOCK: &str = ".lock";

/// The runs directory of the output directory `out`: `out/runs/`.
pub fn runs_dir(out: &Path) -> PathBuf {
    out.join("runs")
}

/// The output directory and runs dataset directory named by `p`: either the output directory
/// (holding `runs/`) or the runs directory itself.
pub fn dataset_dirs(p: &Path) -> (PathBuf, PathBuf) {
    let has_study = state_dir(p).join(STUDY).exists() || p.join(OLD_STUDY).exists();
    if has_study || p.file_name().is_some_and(|n| n == "runs") {
        let out = p.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
        (out, p.to_path_buf())
    } else {
        (p.to_path_buf(), p.join("runs"))
    }
}

/// The state directory of the runs directory `runs`: its sibling `{name}.state`.
pub fn state_dir(runs: &Path) -> PathBuf {
    let named = match runs.file_name() {
        Some(_) => runs.to_path_buf(),
        None => std::path::absolute(runs).unwrap_or_else(|_| runs.to_path_buf()),
    };
    let name = named.file_name().map_or_else(|| "runs".into(), |n| n.to_string_lossy().into_owned());
    named.with_file_name(format!("{name}.state"))
}

/// The name of a part file.
pub fn part(tag: &str, seq: u64) -> String {
    format!("part-{tag}-{seq:05}.parquet")
}
/// The name of a journal.
pub fn journal(tag: &str, seq: u64) -> String {
    format!("journal-{tag}-{seq:05}.jsonl")
}
/// The name of a writer's lock file.
pub fn writer_lock(tag: &str) -> String {
    format!("writer-{tag}.lock")
}
/// The name of a writer's claims file.
pub fn claims(tag: &str) -> String {
    format!("claims-{tag}.bin")
}
/// The name of a compaction log.
pub fn compact_log(tag: &str) -> String {
    format!("compact-{tag}.json")
}

/// Whether `name` is a part file.
pub fn is_part(name: &str) -> bool {
    name.starts_with("part-") && name.ends_with(".parquet")
}

/// The writer tag of a journal name.
pub fn journal_tag(name: &str) -> Option<&str> {
    let body = name.strip_prefix("journal-")?.strip_suffix(".jsonl")?;
    Some(body.rsplit_once('-')?.0)
}
/// The writer tag of a writer lock name.
pub fn writer_lock_tag(name: &str) -> Option<&str> {
    name.strip_prefix("writer-")?.strip_suffix(".lock")
}
/// The writer tag of a claims file name.
pub fn claims_tag(name: &str) -> Option<&str> {
    name.strip_prefix("claims-")?.strip_suffix(".bin")
}
/// Whether `name` is a temporary file (a write that did not complete, or is in progress).
pub fn is_temp(name: &str) -> bool {
    name.starts_with('.') && name.ends_with(".tmp")
}
/// The tag of a compaction log name.
pub fn compact_log_tag(name: &str) -> Option<&str> {
    name.strip_prefix("compact-")?.strip_suffix(".json")
}

/// A unique tag for one writer process: its role (shard) and an id from host, pid and time.
pub fn new_tag(role: &str) -> String {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0);
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    let uniq = crate::id::fnv1a(format!("{host}/{}/{nanos}", std::process::id()).as_bytes());
    format!("{role}-{:012x}", uniq >> 16)
}

/// Names the files one writer creates: its tag and a sequence shared by all its parts and journals.
#[derive(Clone, Debug)]
pub struct Namer {
    pub tag: String,
    seq: Arc<AtomicU64>,
}

impl Namer {
    pub fn new(tag: String) -> Namer {
        Namer { tag, seq: Arc::new(AtomicU64::new(0)) }
    }
    /// The next sequence number.
    pub fn next(&self) -> u64 {
        self.seq.fetch_add(1, Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tags_parse_back_from_every_name() {
        let tag = new_tag("s002of008");
        assert!(tag.starts_with("s002of008-") && !tag.contains('.'), "{tag}");
        assert_eq!(journal_tag(&journal(&tag, 3)), Some(tag.as_str()));
        assert_eq!(writer_lock_tag(&writer_lock(&tag)), Some(tag.as_str()));
        assert_eq!(compact_log_tag(&compact_log(&tag)), Some(tag.as_str()));
        assert_eq!(claims_tag(&claims(&tag)), Some(tag.as_str()));
        assert_eq!(claims_tag(CLAIMS_LOCK), None);
        let n = Namer::new(tag.clone());
        assert_eq!((n.next(), n.clone().next()), (0, 1), "clones share the sequence");
        assert!(is_part(&part(&tag, 1)) && !is_part(STUDY) && is_temp(".part-x-00001.parquet.tmp"));
        assert_ne!(new_tag("a"), new_tag("a"));
        assert_eq!(state_dir(Path::new("out/runs")), Path::new("out/runs.state"));
        assert_eq!(state_dir(Path::new("out/runs/")), Path::new("out/runs.state"));
        assert!(
            state_dir(Path::new(".")).ends_with(format!(
                "{}.state",
                std::env::current_dir().unwrap().file_name().unwrap().to_string_lossy()
            ))
        );
    }
}
