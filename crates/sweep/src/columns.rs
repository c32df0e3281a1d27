//! The result schema, defined once: one row per run with its id, every parameter, the solver
//! options and every summary metric. The Parquet writer, the JSON output of `simulate` and the
//! README's column table all come from [`columns`].

use wiper_core::{PARAMS, ParamInfo, Params, SolverOptions, Summary};

/// One finished run.
#[derive(Clone, Debug)]
pub struct RunRow {
    /// Stable id: a hash of the run's parameters, solver options and span.
    pub run_id: String,
    /// Position of the run in its plan.
    pub index: u64,
    pub params: Params,
    pub options: SolverOptions,
    pub summary: Summary,
}

/// Physical type of a column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    F64,
    I64,
    Bool,
    Str,
}

/// One cell.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    F64(Option<f64>),
    I64(Option<i64>),
    Bool(Option<bool>),
    Str(Option<String>),
}

enum Getter {
    Param(&'static ParamInfo),
    Row(fn(&RunRow) -> Value),
}

/// A column: name, type, unit and meaning.
pub struct Column {
    pub name: &'static str,
    pub kind: Kind,
    pub unit: &'static str,
    pub doc: &'static str,
    pub nullable: bool,
    get: Getter,
}

impl Column {
    pub fn value(&self, row: &RunRow) -> Value {
        match &self.get {
            Getter::Param(info) => Value::F64(Some(info.get(&row.params))),
            Getter::Row(f) => f(row),
        }
    }
}

fn f(v: f64) -> Value {
    Value::F64(Some(v))
}
fn i(v: u64) -> Value {
    Value::I64(Some(v as i64))
}

macro_rules! col {
    ($name:literal, $kind:ident, $unit:literal, $null:literal, $doc:literal, $get:expr) => {
        Column { name: $name, kind: Kind::$kind, unit: $unit, doc: $doc, nullable: $null, get: Getter::Row($get) }
    };
}

/// All columns, in order: identity, parameters, solver options, outcome, metrics.
pub fn columns() -> Vec<Column> {
    let mut c = vec![
        col!("run_id", Str, "", false, "stable hash of parameters, solver options and span", |r| Value::Str(Some(
            r.run_id.clone()
        ))),
        col!(
            "run_index",
            I64,
            "",
            false,
            "position of the run in its plan; bisection runs of sweep boundary count from 2^40",
            |r| i(r.index)
        ),
    ];
    c.extend(PARAMS.iter().map(|p| Column {
        name: p.name,
        kind: Kind::F64,
        unit: p.unit,
        doc: p.doc,
        nullable: false,
        get: Getter::Param(p),
    }));
    c.extend([
        col!("rtol", F64, "1", false, "relative tolerance of the integrator", |r| f(r.options.rtol)),
        col!("atol", F64, "rad", false, "absolute tolerance on the angles", |r| f(r.options.atol)),
        col!("t_end", F64, "s", false, "end of the simulated span", |r| f(r.summary.t_end)),
        col!("status", Str, "", false, "no_jump, jumped or failed", |r| Value::Str(Some(
            r.summary.status.as_str().into()
        ))),
        col!("jumped", Bool, "", false, "whether N reached 0 within the span", |r| Value::Bool(Some(
            r.summary.jumped()
        ))),
        col!("error", Str, "", true, "why the run failed (null unless failed)", |r| Value::Str(
            r.summary.error.clone()
        )),
        col!("error_kind", Str, "", true, "kind of failure (null unless failed)", |r| Value::Str(
            r.summary.error_kind.map(str::to_string)
        )),
        col!("t_reached", F64, "s", false, "time reached: t_end, t_jump, or the time of failure", |r| f(r
            .summary
            .t_reached)),
        col!("t_jump", F64, "s", true, "time at which N = 0 (null without a jump)", |r| Value::F64(r.summary.t_jump)),
        col!("y_jump", F64, "m", true, "holder position a(1 - cos ωt) at the jump, 0..2a", |r| Value::F64(
            r.summary.y_jump
        )),
        col!("stroke_jump", F64, "1", true, "y_jump / (2a): where in the stroke the jump happens", |r| Value::F64(
            r.summary.y_jump.map(|y| y / (2.0 * r.params.amplitude))
        )),
        col!("dir_jump", I64, "", true, "holder travel at the jump: +1 outbound, -1 return", |r| Value::I64(
            r.summary.dir_jump.map(i64::from)
        )),
        col!("theta_jump_deg", F64, "deg", true, "θ at the jump", |r| Value::F64(r.summary.theta_jump_deg)),
        col!("phi_jump_deg", F64, "deg", true, "φ at the jump", |r| Value::F64(r.summary.phi_jump_deg)),
        col!(
            "n_initial",
            F64,
            "N",
            true,
            "normal force at t = 0, stuck at rest, with the holder's starting acceleration",
            |r| nan_null(r.summary.n_initial)
        ),
        col!("n_min", F64, "N", true, "smallest N over step ends and events", |r| nan_null(r.summary.n_min)),
        col!("n_max", F64, "N", true, "largest N over step ends and events", |r| nan_null(r.summary.n_max)),
        col!("max_abs_theta_deg", F64, "deg", false, "largest |θ|", |r| f(r.summary.max_abs_theta_deg)),
        col!("max_abs_phi_deg", F64, "deg", false, "largest |φ|", |r| f(r.summary.max_abs_phi_deg)),
        col!("slip_to_stick", I64, "", false, "slip→stick transitions", |r| i(r.summary.slip_to_stick)),
        col!("stick_to_slip", I64, "", false, "stick→slip transitions", |r| i(r.summary.stick_to_slip)),
        col!("slip_reversals", I64, "", false, "slip reversals at v̇3 = 0 where stick cannot hold", |r| i(r
            .summary
            .slip_reversals)),
        col!("contact_on", I64, "", false, "shoulder-contact onsets", |r| i(r.summary.contact_on)),
        col!("contact_off", I64, "", false, "shoulder-contact releases", |r| i(r.summary.contact_off)),
        col!("stick_fraction", F64, "1", false, "fraction of t_reached spent in stick", |r| f(r
            .summary
            .stick_fraction)),
        col!("max_stick_drift", F64, "m", false, "largest |v3 - α| in stick (Baumgarte drift)", |r| f(r
            .summary
            .max_stick_drift)),
        col!("max_event_residual", F64, "1", false, "largest |R|/scale at located events", |r| f(r
            .summary
            .max_event_residual)),
        col!("steps_accepted", I64, "", false, "accepted integrator steps", |r| i(r.summary.steps_accepted)),
        col!("steps_rejected", I64, "", false, "rejected integrator steps", |r| i(r.summary.steps_rejected)),
        col!("rhs_evals", I64, "", false, "right-hand-side evaluations", |r| i(r.summary.rhs_evals)),
        col!("dual_evals", I64, "", false, "evaluations with a time derivative (event functions)", |r| i(r
            .summary
            .dual_evals)),
    ]);
    c
}

fn nan_null(v: f64) -> Value {
    Value::F64(v.is_finite().then_some(v))
}

/// The row as a JSON object, keys in column order.
pub fn to_json(row: &RunRow) -> serde_json::Value {
    crate::output::record_to_json(&crate::output::record(row))
}
