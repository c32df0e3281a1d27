//! Sweep specs (JSON): name, base overrides of Table 1, axes, zipped groups, span, solver options
//! and an optional boundary search. Parsed by hand from `serde_json::Value` so that every error
//! names its JSON path (`axes.h_d.linspace.num must be ≥ 1`).
//!
//! Modules, one a section: `base` (base and profile), `contact` (and the check that what a spec
//! sets acts), `axes` (axes and zip), `span`, `solver`, `boundary`, `sample` (and `dist`, its
//! distributions, and `surrogate`, its AK-MCS keys); `read` holds what they all read.

mod axes;
mod base;
mod boundary;
mod contact;
pub(crate) mod dist;
mod read;
pub(crate) mod sample;
mod solver;
mod span;
mod surrogate;

pub use axes::{Axis, AxisValues, MAX_AXIS_VALUES, decimal};
pub use base::parse_profile;
pub use boundary::{BoundarySpec, MAX_SCAN_EVERY, SCAN_EVERY};
pub use contact::{Front, contact_inert, inert, law_names};
pub use span::{Length, MAX_CYCLES, MAX_SECONDS, SpanSpec};

use serde_json::{Map, Value};
use wiper_core::{AfterJump, Params, SolverOptions};

use crate::error::SweepError;
use read::{SpecResult, check_keys, err, object};

/// The longest `description` of a spec (bytes): it goes into every file's metadata.
pub const MAX_DESCRIPTION: usize = 4096;

/// A parsed, validated sweep spec.
#[derive(Clone, Debug)]
pub struct Spec {
    pub name: String,
    pub description: String,
    pub base: Params,
    pub axes: Vec<Axis>,
    /// Groups of axis names that vary together (equal lengths).
    pub zip: Vec<Vec<&'static str>>,
    pub span: SpanSpec,
    pub solver: SolverOptions,
    pub boundary: Option<BoundarySpec>,
    /// A sampled design at every grid point (`sample`), if any.
    pub sample: Option<crate::design::Design>,
    /// Whether computed axis values are rounded to their decimals ([`AxisValues::expand`]);
    /// false only for a plan stored by a study of format 1.
    pub exact_grid: bool,
    /// The spec as given, stored in the metadata of every output file.
    pub source: Value,
}

impl Spec {
    /// The axis of parameter `name`, if the spec sweeps it.
    pub fn axis(&self, name: &str) -> Option<&Axis> {
        self.axes.iter().find(|a| a.name == name)
    }

    /// Reads and validates a spec file.
    pub fn load(path: &std::path::Path) -> SpecResult<Spec> {
        let text =
            std::fs::read_to_string(path).map_err(|e| SweepError::Read { path: path.to_path_buf(), source: e })?;
        let v: Value = crate::json::parse(&text)
            .map_err(|e| SweepError::spec(path.display().to_string(), format!("is not valid JSON: {e}")))?;
        let mut spec = Spec::from_value(v)?;
        if spec.name.is_empty() {
            // The file's name stands in for `name`, under the same rules.
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("sweep").to_string();
            let m = Map::from_iter([("name".to_string(), Value::String(stem.clone()))]);
            spec.name = name(&m).map_err(|_| {
                SweepError::spec(
                    "name",
                    format!(
                        "is not given, and the file's name `{stem}` cannot stand in for it: a name is letters, digits, '-', '_', '.' from a letter or digit; add a `name`"
                    ),
                )
            })?;
        }
        Ok(spec)
    }

    /// Validates a spec given as JSON.
    pub fn from_value(v: Value) -> SpecResult<Spec> {
        Spec::from_value_as(v, true)
    }

    /// [`Spec::from_value`], with computed axis values rounded to decimals or not (`exact`:
    /// see [`Spec::exact_grid`]).
    pub fn from_value_as(v: Value, exact: bool) -> SpecResult<Spec> {
        let m = object(&v, "spec")?;
        check_keys(
            m,
            "spec",
            &[
                "name",
                "description",
                "base",
                "contact",
                "profile",
                "axes",
                "zip",
                "span",
                "solver",
                "boundary",
                "sample",
            ],
        )?;
        let name = name(m)?;
        let description = description(m)?;
        let mut base = base::parse_base(m.get("base"), m.get("profile"))?;
        let in_contact = match m.get("contact") {
            None => Vec::new(),
            Some(c) => contact::parse_contact(c, m.get("base"), &mut base)?,
        };
        let axes = axes::parse_axes(m.get("axes"))?;
        let zip = match m.get("zip") {
            None => Vec::new(),
            Some(z) => axes::parse_zip(z, &axes)?,
        };
        axes::check_distinct(&axes, &zip)?;
        let span = match m.get("span") {
            None => SpanSpec::DEFAULT,
            Some(s) => span::parse_span(s, "span")?,
        };
        let swept: Vec<&str> = axes.iter().map(|a| a.name).collect();
        let sample = m.get("sample").map(|d| sample::parse(d, &swept)).transpose()?;
        let continued = span.after_jump == AfterJump::Continue;
        contact::check_acting(&base, &in_contact, &axes, sample.as_ref(), continued)?;
        let solver = match m.get("solver") {
            None => SolverOptions::default(),
            Some(s) => solver::parse_solver(s, "solver")?,
        };
        let boundary =
            m.get("boundary").map(|b| boundary::parse_boundary(b, "boundary", &axes, &zip, exact)).transpose()?;
        if let Some(b) = &boundary {
            contact::check_searched(&base, b.axis, continued)?;
        }
        if boundary.is_some() && sample.is_some() {
            return err(
                "sample",
                "cannot be combined with a boundary search: search the nominal design, sample in another spec",
            );
        }
        Ok(Spec { name, description, base, axes, zip, span, solver, boundary, sample, exact_grid: exact, source: v })
    }
}

/// The spec's `name`: letters, digits, '-', '_', '.', from a letter or digit (empty if not given).
fn name(m: &Map<String, Value>) -> SpecResult<String> {
    Ok(match m.get("name") {
        None => String::new(),
        Some(Value::String(s))
            if s.starts_with(|c: char| c.is_ascii_alphanumeric())
                && s.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)) =>
        {
            s.clone()
        }
        Some(x) => {
            return err(
                "name",
                format!(
                    "must be a string of letters, digits, '-', '_', '.' that starts with a letter or digit; got {x}"
                ),
            );
        }
    })
}

/// The spec's `description` (empty if not given), at most [`MAX_DESCRIPTION`] bytes.
fn description(m: &Map<String, Value>) -> SpecResult<String> {
    Ok(match m.get("description") {
        None => String::new(),
        Some(Value::String(d)) if d.len() <= MAX_DESCRIPTION => d.clone(),
        Some(Value::String(d)) => {
            return err(
                "description",
                format!("is {} bytes long; at most {MAX_DESCRIPTION} (it is copied into every file)", d.len()),
            );
        }
        Some(x) => return err("description", format!("must be a string, got {x}")),
    })
}
