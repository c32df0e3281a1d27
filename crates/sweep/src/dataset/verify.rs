//! Verifying what a dataset stores: each part's row checksum, each row's run id, and that each
//! row belongs to the dataset's study.
//!
//! Every part carries a checksum of its rows in its metadata ([`DIGEST_KEY`], written with the
//! part); every row's `run_id` is the hash of its own inputs (parameters, contact, solver
//! options, span, results version); and every row belongs to the dataset's study (its
//! fingerprint, [`STUDY_KEY`], and its span, solver options, contact, fixed parameters and
//! attack-angle table). A part that fails any of these is named, with the run where it is one,
//! and no command carries its rows on.

use std::path::Path;

use parquet::file::metadata::KeyValue;

use super::study::{SolverRecord, Study};
use crate::columns::{ADDED, Digest, RunRow};
use crate::error::SweepError;
use crate::parquet_io::{STUDY_KEY, foreign, metadata, metadata_value, read_rows};

/// The key of a part's row checksum in its metadata: `ROWS:HASH` ([`Digest::text`]).
pub const DIGEST_KEY: &str = "wiper_jump.rows_digest";

/// The metadata entry of the checksum of `rows`.
pub fn digest_entry(d: &Digest) -> KeyValue {
    KeyValue::new(DIGEST_KEY.to_string(), d.text())
}

/// `meta` (a part's, naming its results version) with the checksum of `rows` added.
pub fn with_digest(meta: &[KeyValue], rows: &[RunRow]) -> Vec<KeyValue> {
    let mut m = meta.to_vec();
    m.push(digest_entry(&Digest::of(rows, crate::parquet_io::version_in(meta))));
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

/// Every row of part `path` of a dataset with `study`, each verified (see the module docs);
/// an error naming the part, and the run where one is wrong, otherwise.
pub fn verified_rows(path: &Path, study: &Study) -> Result<Vec<RunRow>, SweepError> {
    let meta = metadata(path)?;
    let (found, want) = (metadata_value(&meta, STUDY_KEY), study.fingerprint());
    if found.as_deref() != Some(want.as_str()) {
        return Err(foreign(path, found.as_deref(), &want));
    }
    let stored = metadata_value(&meta, DIGEST_KEY)
        .ok_or_else(|| refused(path, "it has no checksum of its rows (not a part of this wiper-jump)"))?;
    let mut rows = read_rows(path, |_| true)?;
    let read = Digest::of(&rows, crate::parquet_io::version_in(&meta));
    if read.text() != stored {
        return Err(refused(
            path,
            format!("its rows do not match their checksum ({} stored, {} read)", stored, read.text()),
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
