//! A damaged study file rebuilt from what the parts carry: each part's metadata names the
//! results version, the spec (or, for a part a compaction or merge wrote, the study's specs),
//! the command and the shard it was written by, so the study of its runs follows from them.

use std::path::Path;

use super::lock::WriterCommand;
use super::names;
use super::seal::{self, Seal};
use super::study::{PlanRecord, Study, refusal};
use crate::error::SweepError;
use crate::parquet_io::{metadata_of_bytes, metadata_value, version_in};
use crate::shard::Shard;
use crate::spec::Spec;

/// One plan as the parts name it: its command, spec and largest shard count seen.
struct Found {
    command: WriterCommand,
    spec: serde_json::Value,
    shards: usize,
}

/// The study of the runs dataset `dir` rebuilt from its parts ([`rebuild`]) and the number of
/// parts read; the parts must be intact (sealed, or of a dataset begun before seals) and agree.
pub fn rebuilt(dir: &Path) -> Result<(Study, usize), SweepError> {
    let parts = super::files::parts(dir)?;
    let (mut found, mut version, mut sealed) = (Vec::<Found>::new(), None, true);
    for name in &parts {
        let path = dir.join(name);
        let data = std::fs::read(&path).map_err(SweepError::io(&path))?;
        let bad = |why: String| SweepError::File {
            path: path.clone(),
            msg: format!("{why}: it cannot vouch for the study; move it out of the dataset and rebuild again"),
        };
        sealed &= seal::check_bytes(&data).map_err(bad)? == Seal::Intact;
        let meta = metadata_of_bytes(&path, data.into())?;
        let v = version_in(&meta);
        if *version.get_or_insert(v) != v {
            return Err(bad(format!(
                "it holds results of version {v}, other parts of version {}",
                version.unwrap_or(v)
            )));
        }
        let get = |key: &str| metadata_value(&meta, key).ok_or_else(|| bad(format!("its metadata has no {key}")));
        let spec: serde_json::Value =
            serde_json::from_str(&get("wiper_jump.spec")?).map_err(|e| bad(format!("its spec is not JSON: {e}")))?;
        let shards = match get("wiper_jump.shard")?.as_str() {
            "all" => 1,
            s => Shard::parse(s).map_err(|e| bad(e.to_string()))?.count,
        };
        // A writer's part names its plan; a maintenance command's part carries the study's plans.
        let plans: Vec<Found> = match get("wiper_jump.command")?.as_str() {
            "run" => vec![Found { command: WriterCommand::Run, spec, shards }],
            "boundary" => vec![Found { command: WriterCommand::Boundary, spec, shards }],
            _ => match metadata_value(&meta, super::meta::PLANS_KEY) {
                Some(text) => {
                    let plans: Vec<PlanRecord> = serde_json::from_str(&text)
                        .map_err(|e| bad(format!("its plans are not a list of plans: {e}")))?;
                    plans.into_iter().map(|p| Found { command: p.command, spec: p.spec, shards: p.shards }).collect()
                }
                // Written before the plans were carried: the specs (one, or a list), a plan with
                // a boundary section a search, of one shard.
                None => {
                    let specs = if let serde_json::Value::Array(list) = spec { list } else { vec![spec] };
                    let command = |s: &serde_json::Value| {
                        if s.get("boundary").is_some() { WriterCommand::Boundary } else { WriterCommand::Run }
                    };
                    specs.into_iter().map(|spec| Found { command: command(&spec), spec, shards: 1 }).collect()
                }
            },
        };
        for p in plans {
            match found.iter_mut().find(|f| f.command == p.command && f.spec == p.spec) {
                Some(f) => f.shards = f.shards.max(p.shards),
                None => found.push(p),
            }
        }
    }
    let mut study: Option<Study> = None;
    for f in &found {
        let spec = Spec::from_value(f.spec.clone())?;
        let searched = spec.boundary.as_ref().map(|b| b.axis).filter(|_| f.command == WriterCommand::Boundary);
        let mut new = Study::of(&spec, f.command, f.shards, searched);
        new.results_version = version.unwrap_or(new.results_version);
        match &mut study {
            None => study = Some(new),
            Some(s) => {
                let diffs = s.differences(&new);
                if !diffs.is_empty() {
                    return Err(refusal(dir, &diffs));
                }
                s.extend(&new);
            }
        }
    }
    let mut study = study.ok_or_else(|| SweepError::dataset(dir, "has no parts to rebuild its study from"))?;
    study.sealed = sealed;
    // Before results version 14 the contact's parameters were no parameters of a run.
    if study.results_version < 14 {
        for name in crate::id::CONTACT_PARAMS {
            study.fixed.remove(name);
        }
    }
    Ok((study, parts.len()))
}

/// Rebuilds the study file of `dir` from its parts ([`rebuilt`]), keeping the damaged one as
/// `study.json.damaged` beside it; returns the rebuilt study, the number of parts read and
/// whether there was a damaged file to keep.
pub fn rebuild(dir: &Path) -> Result<(Study, usize, bool), SweepError> {
    let (study, n) = rebuilt(dir)?;
    let lock = super::lock::DatasetLock::open(dir)?;
    let _held = lock.exclusive()?;
    let state = names::state_dir(dir);
    let old = state.join(names::STUDY);
    let kept = old.exists();
    if kept {
        std::fs::rename(&old, state.join(format!("{}.damaged", names::STUDY))).map_err(SweepError::io(&old))?;
    }
    study.save(dir)?;
    Ok((study, n, kept))
}
