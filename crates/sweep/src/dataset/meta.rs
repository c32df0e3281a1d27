//! The metadata every part a writer writes carries: the tool and results version, the spec (or
//! the specs of a study), the solver options, the contact (from results version 14), the command
//! and the shard.

use parquet::file::metadata::KeyValue;

use super::lock::WriterCommand;
use super::study::{SolverRecord, Study};
use crate::parquet_io::{base_metadata, base_metadata_of};
use crate::shard::Shard;
use crate::spec::Spec;

/// The metadata of the parts that `command` writes for shard `shard` of `spec`.
pub fn of_spec(spec: &Spec, command: WriterCommand, shard: Shard) -> Vec<KeyValue> {
    let solver = serde_json::to_string(&SolverRecord::from(&spec.solver)).expect("plain values");
    let contact = spec.base.acting_contact(spec.span.after_jump == wiper_core::AfterJump::Continue);
    let mut m = with(base_metadata(), spec.source.to_string(), solver, command, shard.to_string());
    m.push(KeyValue::new(CONTACT_KEY.to_string(), contact.as_str().to_string()));
    m
}

/// The key of the plans (command, name, spec hash, shard count, spec) of the study whose runs a
/// maintenance command's part holds.
pub const PLANS_KEY: &str = "wiper_jump.plans";

/// The key of the contact of a part's runs (`rigid`, `kelvin_voigt`, …), from results version 14.
pub const CONTACT_KEY: &str = "wiper_jump.contact";

/// The metadata of the parts that a maintenance `command` writes into a dataset of `study`:
/// parts of the dataset's own results version (values, ids and schema), carrying its specs (one,
/// or a list) and solver options, of every shard.
pub fn of_study(study: &Study, command: WriterCommand) -> Vec<KeyValue> {
    let specs: Vec<&serde_json::Value> = study.plans.iter().map(|p| &p.spec).collect();
    let spec = if specs.len() == 1 { specs[0].to_string() } else { serde_json::json!(specs).to_string() };
    let solver = serde_json::to_string(&study.solver).expect("plain values");
    let mut m = with(base_metadata_of(study.results_version), spec, solver, command, "all".to_string());
    // The plans with their commands and shard counts, from which a damaged study is rebuilt.
    m.push(KeyValue::new(PLANS_KEY.to_string(), serde_json::to_string(&study.plans).expect("plain values")));
    if study.results_version >= 14 {
        m.push(KeyValue::new(CONTACT_KEY.to_string(), study.contact.as_str().to_string()));
    }
    m
}

fn with(mut m: Vec<KeyValue>, spec: String, solver: String, command: WriterCommand, shard: String) -> Vec<KeyValue> {
    m.push(KeyValue::new("wiper_jump.spec".to_string(), spec));
    m.push(KeyValue::new("wiper_jump.solver".to_string(), solver));
    m.push(KeyValue::new("wiper_jump.command".to_string(), command.to_string()));
    m.push(KeyValue::new("wiper_jump.shard".to_string(), shard));
    m
}
