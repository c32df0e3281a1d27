//! Verifying what a dataset stores: each part's row checksum, each row's run id, and that each
//! row belongs to the dataset's study.
//!
//! Every part carries a seal of its bytes ([`super::seal`]: every byte but the seal's own is
//! hashed, so a part that passes is the file its writer wrote; parts of datasets begun before
//! seals may lack it) and a checksum of its rows in its metadata ([`DIGEST_KEY`]); every row's `run_id` is the hash of its own inputs (parameters, contact, solver
//! options, span, results version); and every row belongs to the dataset's study (its
//! fingerprint, [`STUDY_KEY`], and its span, solver options, contact, fixed parameters and
//! attack-angle table). A part that fails any of these is named, with the run where it is one,
//! and no command carries its rows on.

use std::path::Path;

use parquet::file::metadata::KeyValue;

use super::seal::Seal;
use super::study::{SolverRecord, Study};
use crate::columns::{ADDED, Digest, RunRow};
use crate::error::SweepError;
use crate::parquet_io::{STUDY_KEY, foreign, metadata_value, read_bytes};

/// The key of a part's row checksum in its metadata: `ROWS:HASH` ([`Digest::text`]).
pub const DIGEST_KEY: &str = "wiper_jump.rows_digest";

/// The metadata entry of the checksum `d` of a sealed part's rows.
pub fn digest_entry(d: &Digest) -> KeyValue {
    KeyValue::new(DIGEST_KEY.to_string(), d.text() + SEALED)
}

/// `meta` (a part's, naming its results version) with the checksum of `rows` and the seal's
/// placeholder in place of any it had ([`super::seal`]).
pub fn with_digest(meta: &[KeyValue], rows: &[RunRow]) -> Vec<KeyValue> {
    let mut m = meta.to_vec();
    m.retain(|kv| kv.key != DIGEST_KEY && kv.key != super::seal::SEAL_KEY);
    m.push(digest_entry(&Digest::of(rows, crate::parquet_io::version_in(meta))));
    m.push(super::seal::placeholder());
    m
}

fn refused(path: &Path, why: impl std::fmt::Display) -> SweepError {
    SweepError::File {
        path: path.to_path_buf(),
        msg: format!(
            "{why}: this part cannot be verified; move it out of the dataset and run again with --resume to recompute its runs"
        ),
    }
}

/// The marker that a part's row checksum carries when the part is sealed: a part whose seal
/// is gone (its key damaged) is refused by its checksum's word, even in an older dataset.
const SEALED: &str = " sealed";

/// Every row of part `path` of a dataset with `study`, each verified (see the module docs);
/// an error naming the part, and the run where one is wrong, otherwise.
pub fn verified_rows(path: &Path, study: &Study) -> Result<Vec<RunRow>, SweepError> {
    let data = std::fs::read(path).map_err(SweepError::io(path))?;
    verified_bytes(path, data.into(), study)
}

/// [`verified_rows`] of the part at `path` whose bytes are `data`.
pub fn verified_bytes(path: &Path, data: bytes::Bytes, study: &Study) -> Result<Vec<RunRow>, SweepError> {
    let seal = super::seal::check_bytes(&data).map_err(|why| refused(path, format!("{why} (a damaged file)")))?;
    let (meta, mut rows) = read_bytes(path, data)?;
    of_study(path, &meta, study)?;
    let stored = metadata_value(&meta, DIGEST_KEY)
        .ok_or_else(|| refused(path, "it has no checksum of its rows (not a part of this wiper-jump)"))?;
    let (digest, marked) = match stored.strip_suffix(SEALED) {
        Some(d) => (d, true),
        None => (stored.as_str(), false),
    };
    match seal {
        Seal::Intact if marked => {}
        Seal::Absent if !marked && !study.sealed => {}
        _ => return Err(refused(path, "its seal is missing or damaged (a damaged file)")),
    }
    let read = Digest::of(&rows, crate::parquet_io::version_in(&meta));
    if read.text() != digest {
        return Err(refused(
            path,
            format!("its rows do not match their checksum ({digest} stored, {} read)", read.text()),
        ));
    }
    for r in &mut rows {
        complete(r, study);
        check_row(r, study).map_err(|why| refused(path, format!("run {}: {why}", r.run_id)))?;
    }
    Ok(rows)
}

/// Fills in the solver options that rows of the study's results version do not store (before
/// version 13, `h_max`, `max_steps` and `max_events` were kept only in the study).
fn complete(r: &mut RunRow, study: &Study) {
    let Some(stored) = study.solver.options() else { return };
    for (name, _) in ADDED.iter().filter(|(_, since)| *since > study.results_version) {
        if let Some(info) = wiper_core::option_info(name) {
            info.set(&mut r.options, info.get(&stored)).expect("the option's own kind");
        }
    }
}

/// Whether row `r` is what its id says, of the study `study`.
pub fn check_row(r: &RunRow, study: &Study) -> Result<(), String> {
    let span = wiper_core::Span { t_end: r.summary.t_end, after_jump: r.after_jump };
    let id = crate::id::run_id_of(study.results_version, &r.params, &r.options, span);
    if id != r.run_id {
        return Err(format!(
            "its id is not the hash of its inputs, {id} (a changed input, or results of another version)"
        ));
    }
    if r.after_jump != study.span.after_jump || r.summary.t_end.to_bits() != study.span.t_end(&r.params).to_bits() {
        return Err(format!(
            "it spans {} s ({}), not the study's {}",
            r.summary.t_end,
            r.after_jump.as_str(),
            study.span
        ));
    }
    if SolverRecord::from(&r.options) != study.solver {
        return Err("its solver options are not the study's".into());
    }
    let contact = r.params.acting_contact(r.after_jump == wiper_core::AfterJump::Continue);
    if contact != study.contact {
        return Err(format!("its contact {} is not the study's {}", contact.as_str(), study.contact.as_str()));
    }
    for (name, v) in &study.fixed {
        let x = r.params.get(name).unwrap_or(f64::NAN);
        if x.to_bits() != v.to_bits() {
            return Err(format!("its {name} = {x} is not the study's {v}"));
        }
    }
    let bits = |p: &[(f64, f64)]| p.iter().map(|(a, b)| (a.to_bits(), b.to_bits())).collect::<Vec<_>>();
    if bits(r.params.profile.points()) != bits(&study.profile) {
        return Err("its attack-angle table is not the study's".into());
    }
    Ok(())
}

/// The directory, in the state directory of `dir`, where parts that fail verification are set
/// aside.
pub fn set_aside_dir(dir: &Path) -> std::path::PathBuf {
    super::names::state_dir(dir).join("set-aside")
}

/// That a part at `path` whose key-value metadata is `meta` carries the fingerprint of `study`;
/// else its refusal as a part of another study.
fn of_study(path: &Path, meta: &[KeyValue], study: &Study) -> Result<(), SweepError> {
    let (found, want) = (metadata_value(meta, STUDY_KEY), study.fingerprint());
    if found.as_deref() != Some(want.as_str()) {
        return Err(foreign(path, found.as_deref(), &want));
    }
    Ok(())
}

/// Why the part at `path` may not be trusted ([`trusted`]), without the advice its error ends
/// with; `None` where it may. Errors other than the part's own (a directory that cannot be
/// read, say) are returned as they are.
fn distrust(path: &Path, study: &Study) -> Result<Option<String>, SweepError> {
    match trusted(path, study) {
        Ok(()) => Ok(None),
        Err(SweepError::File { msg, .. }) => {
            let cut = [": this part", ": move it out"].iter().filter_map(|a| msg.find(a)).min();
            Ok(Some(msg[..cut.unwrap_or(msg.len())].to_string()))
        }
        Err(e) => Err(e),
    }
}

/// Whether the part at `path` may be trusted by a writer of `study`: a sealed part whose seal
/// holds (every byte as its writer wrote it) and that carries the study's fingerprint; an
/// unsealed one (of a dataset begun before seals) only once [`verified_rows`] passes.
pub fn trusted(path: &Path, study: &Study) -> Result<(), SweepError> {
    let data: bytes::Bytes = std::fs::read(path).map_err(SweepError::io(path))?.into();
    match super::seal::check_bytes(&data) {
        Ok(Seal::Intact) => of_study(path, &crate::parquet_io::metadata_of_bytes(path, data)?, study),
        Ok(Seal::Absent) => verified_bytes(path, data, study).map(|_| ()),
        Err(why) => Err(refused(path, format!("{why} (a damaged file)"))),
    }
}

/// Checks every part of `dir` ([`trusted`]) and moves each that fails to [`set_aside_dir`],
/// returning its name and why; call it holding the dataset lock. The runs of a part set aside
/// are no longer stored, so the resumed writer computes them again.
pub fn set_aside_unverified(dir: &Path, study: &Study) -> Result<Vec<(String, String)>, SweepError> {
    let mut out = Vec::new();
    for name in super::files::parts(dir)? {
        let path = dir.join(&name);
        let Some(why) = distrust(&path, study)? else { continue };
        let aside = set_aside_dir(dir);
        std::fs::create_dir_all(&aside).map_err(SweepError::io(&aside))?;
        std::fs::rename(&path, aside.join(&name)).map_err(SweepError::io(&path))?;
        crate::parquet_io::sync_dir(dir)?;
        crate::parquet_io::sync_dir(&aside)?;
        out.push((name, why));
    }
    Ok(out)
}

/// Every part of `dir` trusted ([`trusted`]), or an error naming the first that is not, with the
/// way out: a resumed writer sets it aside. For commands that read stored runs without `--resume`.
pub fn require_trusted(dir: &Path, study: &Study) -> Result<(), SweepError> {
    for name in super::files::parts(dir)? {
        let path = dir.join(&name);
        if let Some(why) = distrust(&path, study)? {
            return Err(SweepError::File {
                path,
                msg: format!(
                    "{why}: this request would read the dataset's runs, so it is refused and nothing was written; run it again with --resume to set the part aside and compute its runs again"
                ),
            });
        }
    }
    Ok(())
}
