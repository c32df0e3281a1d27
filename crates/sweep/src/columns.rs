//! The result schema, defined once: one row per run with its id, every parameter, the solver
//! options and every summary metric. Each column reads a field of a typed [`RunRow`] and writes
//! it back, so the Parquet writer and reader, the journals, the JSON output of `simulate` and the
//! column table of docs/output.md all come from [`columns`], and no code indexes a row by position.

use std::sync::OnceLock;

use crate::id::RunId;
use wiper_core::{
    AfterJump, ErrorKind, FlightSummary, MethodName, OPTIONS, OptionInfo, OptionValue, PARAMS, ParamInfo, Params,
    SolverOptions, Status, Summary,
};

/// One finished run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRow {
    /// Stable id: a hash of the run's parameters, solver options, span and results version.
    pub run_id: RunId,
    /// Position of the run in its plan.
    pub index: u64,
    pub params: Params,
    pub options: SolverOptions,
    /// What the run did after a lift-off (part of its span).
    pub after_jump: AfterJump,
    pub summary: Summary,
}

impl RunRow {
    /// A row with defaults everywhere, to be filled column by column.
    pub fn blank() -> RunRow {
        RunRow {
            run_id: RunId::default(),
            index: 0,
            params: Params::table1(),
            options: SolverOptions::default(),
            after_jump: AfterJump::Stop,
            summary: Summary::new(0.0),
        }
    }
}

/// Physical type of a column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    F64,
    I64,
    Bool,
    Str,
    /// A string from a small fixed set (status, method, …), stored dictionary-encoded: a
    /// categorical column in pandas and polars.
    Cat,
}

/// One cell.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    F64(Option<f64>),
    I64(Option<i64>),
    Bool(Option<bool>),
    Str(Option<String>),
}

impl Value {
    pub fn f64(&self) -> Option<f64> {
        if let Value::F64(v) = self { *v } else { None }
    }
    pub fn i64(&self) -> Option<i64> {
        if let Value::I64(v) = self { *v } else { None }
    }
    pub fn bool(&self) -> Option<bool> {
        if let Value::Bool(v) = self { *v } else { None }
    }
    pub fn str(&self) -> Option<&str> {
        if let Value::Str(v) = self { v.as_deref() } else { None }
    }
}

/// A Rust field type stored in a column.
trait Cell: Sized {
    const KIND: Kind;
    const NULLABLE: bool;
    fn to_value(&self) -> Value;
    /// `None` when the value does not fit the field (wrong type, null in a non-null column).
    fn from_value(v: &Value) -> Option<Self>;
}

impl Cell for f64 {
    const KIND: Kind = Kind::F64;
    const NULLABLE: bool = false;
    fn to_value(&self) -> Value {
        Value::F64(Some(*self))
    }
    fn from_value(v: &Value) -> Option<Self> {
        v.f64()
    }
}
impl Cell for Option<f64> {
    const KIND: Kind = Kind::F64;
    const NULLABLE: bool = true;
    fn to_value(&self) -> Value {
        Value::F64(*self)
    }
    fn from_value(v: &Value) -> Option<Self> {
        matches!(v, Value::F64(_)).then(|| v.f64())
    }
}
impl Cell for u64 {
    const KIND: Kind = Kind::I64;
    const NULLABLE: bool = false;
    fn to_value(&self) -> Value {
        Value::I64(Some(*self as i64))
    }
    fn from_value(v: &Value) -> Option<Self> {
        v.i64().and_then(|x| u64::try_from(x).ok())
    }
}
impl Cell for Option<i8> {
    const KIND: Kind = Kind::I64;
    const NULLABLE: bool = true;
    fn to_value(&self) -> Value {
        Value::I64(self.map(i64::from))
    }
    fn from_value(v: &Value) -> Option<Self> {
        match v {
            Value::I64(None) => Some(None),
            Value::I64(Some(x)) => i8::try_from(*x).ok().map(Some),
            _ => None,
        }
    }
}
impl Cell for String {
    const KIND: Kind = Kind::Str;
    const NULLABLE: bool = false;
    fn to_value(&self) -> Value {
        Value::Str(Some(self.clone()))
    }
    fn from_value(v: &Value) -> Option<Self> {
        v.str().map(str::to_string)
    }
}
impl Cell for Option<String> {
    const KIND: Kind = Kind::Str;
    const NULLABLE: bool = true;
    fn to_value(&self) -> Value {
        Value::Str(self.clone())
    }
    fn from_value(v: &Value) -> Option<Self> {
        matches!(v, Value::Str(_)).then(|| v.str().map(str::to_string))
    }
}
impl Cell for RunId {
    const KIND: Kind = Kind::Str;
    const NULLABLE: bool = false;
    fn to_value(&self) -> Value {
        Value::Str(Some(self.to_string()))
    }
    fn from_value(v: &Value) -> Option<Self> {
        v.str()?.parse().ok()
    }
}
/// The attack-angle table as JSON text, `[[s, Δθ0], ...]`; null without one.
impl Cell for wiper_core::Profile {
    const KIND: Kind = Kind::Str;
    const NULLABLE: bool = true;
    fn to_value(&self) -> Value {
        Value::Str((!self.is_none()).then(|| serde_json::to_string(self.points()).expect("numbers")))
    }
    fn from_value(v: &Value) -> Option<Self> {
        match v {
            Value::Str(None) => Some(wiper_core::Profile::none()),
            Value::Str(Some(s)) => wiper_core::Profile::new(&serde_json::from_str::<Vec<(f64, f64)>>(s).ok()?).ok(),
            _ => None,
        }
    }
}
impl Cell for Status {
    const KIND: Kind = Kind::Cat;
    const NULLABLE: bool = false;
    fn to_value(&self) -> Value {
        Value::Str(Some(self.as_str().into()))
    }
    fn from_value(v: &Value) -> Option<Self> {
        Status::parse(v.str()?)
    }
}
impl Cell for AfterJump {
    const KIND: Kind = Kind::Cat;
    const NULLABLE: bool = false;
    fn to_value(&self) -> Value {
        Value::Str(Some(self.as_str().into()))
    }
    fn from_value(v: &Value) -> Option<Self> {
        AfterJump::parse(v.str()?)
    }
}
impl Cell for Option<ErrorKind> {
    const KIND: Kind = Kind::Cat;
    const NULLABLE: bool = true;
    fn to_value(&self) -> Value {
        Value::Str(self.map(|k| k.as_str().to_string()))
    }
    fn from_value(v: &Value) -> Option<Self> {
        match v {
            Value::Str(None) => Some(None),
            Value::Str(Some(s)) => ErrorKind::parse(s).map(Some),
            _ => None,
        }
    }
}

/// How a column reads and writes its row.
enum Access {
    Param(&'static ParamInfo),
    Option(&'static OptionInfo),
    Field { get: fn(&RunRow) -> Value, set: fn(&mut RunRow, &Value) -> Option<()> },
}

/// A column: name, type, unit and meaning.
pub struct Column {
    pub name: &'static str,
    pub kind: Kind,
    pub unit: &'static str,
    pub doc: &'static str,
    pub nullable: bool,
    access: Access,
}

impl Column {
    /// The cell of this column in `row`.
    pub fn value(&self, row: &RunRow) -> Value {
        match &self.access {
            Access::Param(info) => Value::F64(Some(info.get(&row.params))),
            Access::Option(info) => match info.get(&row.options) {
                OptionValue::Method(m) => Value::Str(Some(m.as_str().into())),
                OptionValue::Real(x) => Value::F64(Some(x)),
                OptionValue::MaybeReal(x) => Value::F64(x),
                OptionValue::Count(n) => Value::I64(Some(n as i64)),
            },
            Access::Field { get, .. } => get(row),
        }
    }

    /// The results version that added the column (0: it was there from the start). Files of
    /// earlier versions lack it; see [`ADDED`].
    pub fn since(&self) -> u32 {
        ADDED.iter().find(|(name, _)| *name == self.name).map_or(0, |a| a.1)
    }

    /// Whether the column is derived from others (`origin`, `stroke_jump`): recomputed from the
    /// row, and optional in the files of earlier versions.
    pub fn derived(&self) -> bool {
        matches!(self.name, "origin" | "stroke_jump")
    }

    /// Writes `v` into `row`; `None` if it does not fit the column. Derived columns
    /// (`stroke_jump`) accept any value of their type and are recomputed from the row.
    pub fn set(&self, row: &mut RunRow, v: &Value) -> Option<()> {
        match &self.access {
            Access::Param(info) => row.params.set(info.name, v.f64()?).ok(),
            Access::Option(info) => {
                let v = match (info.default_value(), v) {
                    (OptionValue::Method(_), Value::Str(Some(s))) => OptionValue::Method(MethodName::parse(s)?),
                    (OptionValue::Real(_), Value::F64(Some(x))) => OptionValue::Real(*x),
                    (OptionValue::MaybeReal(_), Value::F64(x)) => OptionValue::MaybeReal(*x),
                    (OptionValue::Count(_), Value::I64(Some(n))) => OptionValue::Count(u64::try_from(*n).ok()?),
                    _ => return None,
                };
                info.set(&mut row.options, v)
            }
            Access::Field { set, .. } => set(row, v),
        }
    }
}

/// A column stored in the field at `$($path).+` of a [`RunRow`].
macro_rules! field {
    ($name:literal, $unit:literal, $doc:literal, $($path:ident).+) => {
        Column {
            name: $name,
            unit: $unit,
            doc: $doc,
            kind: kind_of(|r: &RunRow| &r.$($path).+),
            nullable: nullable_of(|r: &RunRow| &r.$($path).+),
            access: Access::Field {
                get: |r| Cell::to_value(&r.$($path).+),
                set: |r, v| {
                    r.$($path).+ = Cell::from_value(v)?;
                    Some(())
                },
            },
        }
    };
}

fn kind_of<T: Cell>(_: fn(&RunRow) -> &T) -> Kind {
    T::KIND
}
fn nullable_of<T: Cell>(_: fn(&RunRow) -> &T) -> bool {
    T::NULLABLE
}

/// N-valued metrics are NaN in the summary when the run never got a normal force; null here.
fn nan_null(v: f64) -> Value {
    Value::F64(v.is_finite().then_some(v))
}

/// A float column that stores a summary value, NaN as null.
macro_rules! nan_field {
    ($name:literal, $unit:literal, $doc:literal, $field:ident) => {
        Column {
            name: $name,
            unit: $unit,
            doc: $doc,
            kind: Kind::F64,
            nullable: true,
            access: Access::Field {
                get: |r| nan_null(r.summary.$field),
                set: |r, v| {
                    let Value::F64(x) = v else { return None };
                    r.summary.$field = x.unwrap_or(f64::NAN);
                    Some(())
                },
            },
        }
    };
}

/// A column of the flight metrics (null with `after_jump: stop`), from a value of the
/// summary's [`FlightSummary`]: `$get` reads it (an `Option`), `$put` writes a non-null one.
macro_rules! flight {
    ($name:literal, $unit:literal, $doc:literal, $kind:expr, $get:expr, $put:expr) => {
        Column {
            name: $name,
            unit: $unit,
            doc: $doc,
            kind: $kind,
            nullable: true,
            access: Access::Field {
                get: |r| {
                    let get: fn(&FlightSummary) -> Value = $get;
                    r.summary.flight.as_ref().map_or(null_of($kind), get)
                },
                set: |r, v| {
                    if is_null(v) {
                        return Some(());
                    }
                    let put: fn(&mut FlightSummary, &Value) -> Option<()> = $put;
                    put(r.summary.flight.get_or_insert_with(FlightSummary::default), v)
                },
            },
        }
    };
}

fn null_of(kind: Kind) -> Value {
    match kind {
        Kind::F64 => Value::F64(None),
        Kind::I64 => Value::I64(None),
        Kind::Bool => Value::Bool(None),
        Kind::Str | Kind::Cat => Value::Str(None),
    }
}

fn is_null(v: &Value) -> bool {
    matches!(v, Value::F64(None) | Value::I64(None) | Value::Bool(None) | Value::Str(None))
}

/// The columns added since row checksums were introduced (results version 11), with the version
/// that added each: `origin` (derived), and the solver options that had been kept only in the
/// study (a row of version 12 is completed from its study's options). Row checksums leave
/// them out, so that the parts of every version verify; the run id covers the options.
pub const ADDED: &[(&str, u32)] = &[("origin", 12), ("h_max", 13), ("max_steps", 13), ("max_events", 13)];

/// The first `run_index` of the runs a boundary search adds beyond its plan (coarse points off
/// the grid, continuation steps, bisection): their `origin` is `search`.
pub const SEARCH_INDEX: u64 = 1 << 40;

fn build() -> Vec<Column> {
    let mut c = vec![
        field!("run_id", "", "stable hash of parameters, solver options, span and results version", run_id),
        field!(
            "run_index",
            "",
            "position of the run in its plan; the runs a boundary search adds count from 2^40",
            index
        ),
        Column {
            name: "origin",
            kind: Kind::Cat,
            unit: "",
            doc: "where the run comes from: `plan` (a point of the spec's grid or sample) or `search` (a run a boundary search added: coarse points off the grid, continuation steps, bisection)",
            nullable: false,
            // Derived from `run_index`.
            access: Access::Field {
                get: |r| Value::Str(Some(if r.index >= SEARCH_INDEX { "search" } else { "plan" }.into())),
                set: |_, v| matches!(v, Value::Str(Some(_))).then_some(()),
            },
        },
    ];
    c.extend(PARAMS.iter().map(|p| Column {
        name: p.name,
        kind: Kind::F64,
        unit: p.unit,
        doc: p.doc,
        nullable: false,
        access: Access::Param(p),
    }));
    c.extend([field!(
        "theta0_profile",
        "deg",
        "the attack angle's tabulated shape along the stroke, [[s = y/(2a), Δθ0], ...] as JSON; null without one",
        params.profile
    )]);
    c.extend(OPTIONS.iter().map(|o| Column {
        name: o.name,
        kind: match o.default_value() {
            OptionValue::Method(_) => Kind::Cat,
            OptionValue::Real(_) | OptionValue::MaybeReal(_) => Kind::F64,
            OptionValue::Count(_) => Kind::I64,
        },
        unit: o.unit,
        doc: o.doc,
        nullable: matches!(o.default_value(), OptionValue::MaybeReal(_)),
        access: Access::Option(o),
    }));
    c.extend([
        field!("t_end", "s", "end of the simulated span", summary.t_end),
        field!(
            "after_jump",
            "",
            "what the run did after the first lift-off: stop (the paper's mode) or continue (flight, landing, chatter)",
            after_jump
        ),
        field!("status", "", "no_jump, jumped or failed", summary.status),
        Column {
            name: "jumped",
            kind: Kind::Bool,
            unit: "",
            doc: "whether N reached 0 within the span",
            nullable: false,
            // Derived from `status`.
            access: Access::Field { get: |r| Value::Bool(Some(r.summary.jumped())), set: |_, v| v.bool().map(|_| ()) },
        },
        field!("error", "", "why the run failed (null unless failed)", summary.error),
        field!("error_kind", "", "kind of failure (null unless failed)", summary.error_kind),
        field!("t_reached", "s", "time reached: t_end, t_jump, or the time of failure", summary.t_reached),
        field!("t_jump", "s", "time at which N = 0 (null without a jump)", summary.t_jump),
        field!("y_jump", "m", "holder position a(1 - cos ωt) at the jump, 0..2a", summary.y_jump),
        Column {
            name: "stroke_jump",
            kind: Kind::F64,
            unit: "1",
            doc: "y_jump / (2a): where in the stroke the jump happens",
            nullable: true,
            // Derived from `y_jump` and `amplitude`.
            access: Access::Field {
                get: |r| Value::F64(r.summary.y_jump.map(|y| y / (2.0 * r.params.amplitude))),
                set: |_, v| matches!(v, Value::F64(_)).then_some(()),
            },
        },
        field!("dir_jump", "", "holder travel at the jump: +1 outbound, -1 return", summary.dir_jump),
        field!("theta_jump_deg", "deg", "θ at the jump", summary.theta_jump_deg),
        field!("phi_jump_deg", "deg", "φ at the jump", summary.phi_jump_deg),
        field!("theta0_jump_deg", "deg", "attack angle θ0 at the jump (θ0 unless theta0_swing_deg ≠ 0)", summary.theta0_jump_deg),
        nan_field!(
            "n_initial",
            "N",
            "normal force at t = 0, stuck at rest, with the holder's starting acceleration",
            n_initial
        ),
        nan_field!("n_min", "N", "smallest N over step ends and events", n_min),
        nan_field!("n_max", "N", "largest N over step ends and events", n_max),
        field!(
            "jump_margin",
            "N",
            "without a jump, the smallest N over the run (> 0); with one, the smallest N were the blade held on the glass without friction (< 0); continuous through an onset; null if the run failed",
            summary.jump_margin
        ),
        field!("max_abs_theta_deg", "deg", "largest |θ|", summary.max_abs_theta_deg),
        field!("max_abs_phi_deg", "deg", "largest |φ|", summary.max_abs_phi_deg),
        field!("slip_to_stick", "", "slip→stick transitions", summary.slip_to_stick),
        field!("stick_to_slip", "", "stick→slip transitions", summary.stick_to_slip),
        field!("slip_reversals", "", "slip reversals at v̇3 = 0 where stick cannot hold", summary.slip_reversals),
        field!("contact_on", "", "shoulder-contact onsets", summary.contact_on),
        field!("contact_off", "", "shoulder-contact releases", summary.contact_off),
        field!("stick_fraction", "1", "fraction of t_reached spent in stick", summary.stick_fraction),
        field!("max_stick_drift", "m", "largest |v3 - α| in stick (Baumgarte drift)", summary.max_stick_drift),
        field!("max_event_residual", "1", "largest |R|/scale at located events", summary.max_event_residual),
        flight!(
            "lift_offs",
            "",
            "times the tip left the glass (at N = 0, or at once after an impact); null with after_jump stop",
            Kind::I64,
            |f| Value::I64(Some(f.lift_offs as i64)),
            |f, v| {
                f.lift_offs = u64::try_from(v.i64()?).ok()?;
                Some(())
            }
        ),
        flight!(
            "bounces",
            "",
            "impacts after which the tip left the glass at once (a rebound, or a free tip accelerating away)",
            Kind::I64,
            |f| Value::I64(Some(f.bounces as i64)),
            |f, v| {
                f.bounces = u64::try_from(v.i64()?).ok()?;
                Some(())
            }
        ),
        flight!(
            "airborne_time",
            "s",
            "time spent off the glass",
            Kind::F64,
            |f| Value::F64(Some(f.airborne_time)),
            |f, v| {
                f.airborne_time = v.f64()?;
                Some(())
            }
        ),
        flight!(
            "airborne_fraction",
            "1",
            "airborne_time / t_reached",
            Kind::F64,
            |f| Value::F64(Some(f.airborne_fraction)),
            |f, v| {
                f.airborne_fraction = v.f64()?;
                Some(())
            }
        ),
        flight!(
            "max_gap",
            "m",
            "largest gap between tip and glass (0 without a flight)",
            Kind::F64,
            |f| Value::F64(Some(f.max_gap)),
            |f, v| {
                f.max_gap = v.f64()?;
                Some(())
            }
        ),
        flight!(
            "max_landing_speed",
            "m/s",
            "largest normal speed of the tip at an impact (null without one)",
            Kind::F64,
            |f| Value::F64(f.max_landing_speed),
            |f, v| {
                f.max_landing_speed = Some(v.f64()?);
                Some(())
            }
        ),
        flight!(
            "t_last_landing",
            "s",
            "when the tip last landed to stay on the glass (null if it never did)",
            Kind::F64,
            |f| Value::F64(f.t_last_landing),
            |f, v| {
                f.t_last_landing = Some(v.f64()?);
                Some(())
            }
        ),
        flight!(
            "chatter_rate",
            "1/s",
            "lift-offs per second over the episodes in which they repeat (less than period/20 apart); null without one",
            Kind::F64,
            |f| Value::F64(f.chatter_rate),
            |f, v| {
                f.chatter_rate = Some(v.f64()?);
                Some(())
            }
        ),
        flight!(
            "ends_in_contact",
            "",
            "whether the tip is on the glass at t_reached (null if the run failed)",
            Kind::Bool,
            |f| Value::Bool(f.ends_in_contact),
            |f, v| {
                f.ends_in_contact = Some(v.bool()?);
                Some(())
            }
        ),
        field!("steps_accepted", "", "accepted integrator steps", summary.steps_accepted),
        field!("steps_rejected", "", "rejected integrator steps", summary.steps_rejected),
        field!("rhs_evals", "", "right-hand-side evaluations", summary.rhs_evals),
        field!("dual_evals", "", "evaluations with a time derivative (event functions)", summary.dual_evals),
    ]);
    c
}

/// All columns, in order: identity, parameters, solver options, outcome, metrics.
pub fn columns() -> &'static [Column] {
    static COLUMNS: OnceLock<Vec<Column>> = OnceLock::new();
    COLUMNS.get_or_init(build)
}

/// The column named `name`.
pub fn column(name: &str) -> Option<&'static Column> {
    columns().iter().find(|c| c.name == name)
}

/// A checksum of the rows of a part of results version `version`: 64-bit FNV-1a over each row's
/// JSON text ([`to_json`]) and a newline, in order, of every column the part holds but the
/// derived `origin` (added after checksums, and never taken into them). Every single changed
/// byte of that text changes it (each step of FNV-1a is a bijection of the state), so a changed
/// value of any of those columns shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Digest {
    hash: u64,
    rows: u64,
    version: u32,
}

impl Digest {
    /// The digest of no rows, of a part of results version `version`.
    pub fn new(version: u32) -> Digest {
        Digest { hash: 0xcbf29ce484222325, rows: 0, version }
    }
    /// The digest of `rows`, of a part of results version `version`.
    pub fn of<'a>(rows: impl IntoIterator<Item = &'a RunRow>, version: u32) -> Digest {
        let mut d = Digest::new(version);
        for r in rows {
            d.add(r);
        }
        d
    }
    /// Adds one row.
    pub fn add(&mut self, r: &RunRow) {
        let v = self.version;
        for b in json_of(r, |c| c.name != "origin" && c.since() <= v).to_string().bytes().chain(std::iter::once(b'\n'))
        {
            self.hash = (self.hash ^ u64::from(b)).wrapping_mul(0x100000001b3);
        }
        self.rows += 1;
    }
    /// As stored in a part's metadata: `ROWS:HASH` (hash in 16 hex digits).
    pub fn text(&self) -> String {
        format!("{}:{:016x}", self.rows, self.hash)
    }
}

/// The row as a JSON object, keys in column order; non-finite floats as the strings `NaN`,
/// `inf`, `-inf` (JSON has no such numbers).
pub fn to_json(row: &RunRow) -> serde_json::Value {
    json_of(row, |_| true)
}

/// [`to_json`] of the columns `keep` selects.
fn json_of(row: &RunRow, keep: impl Fn(&Column) -> bool) -> serde_json::Value {
    use serde_json::Value as Json;
    let mut m = serde_json::Map::new();
    for c in columns().iter().filter(|c| keep(c)) {
        let j = match c.value(row) {
            Value::F64(Some(x)) if x.is_finite() => serde_json::json!(x),
            Value::F64(Some(x)) => Json::String(non_finite_name(x).into()),
            Value::I64(Some(x)) => serde_json::json!(x),
            Value::Bool(Some(x)) => Json::Bool(x),
            Value::Str(Some(x)) => Json::String(x),
            Value::F64(None) | Value::I64(None) | Value::Bool(None) | Value::Str(None) => Json::Null,
        };
        m.insert(c.name.to_string(), j);
    }
    Json::Object(m)
}

fn non_finite_name(x: f64) -> &'static str {
    if x.is_nan() {
        "NaN"
    } else if x > 0.0 {
        "inf"
    } else {
        "-inf"
    }
}

/// The row of a JSON object written by [`to_json`]; the name of the first column that is missing
/// or does not fit, if any.
/// `version` is the results version of the text (a journal's dataset's): the columns added
/// after it, and derived ones, may be absent.
pub fn from_json(j: &serde_json::Value, version: u32) -> Result<RunRow, String> {
    use serde_json::Value as Json;
    let m = j.as_object().ok_or("not a JSON object")?;
    let mut row = RunRow::blank();
    for c in columns() {
        let v = match m.get(c.name) {
            Some(v) => v,
            None if c.derived() || c.since() > version => continue,
            None => return Err(format!("column {} is missing", c.name)),
        };
        let cell = match (c.kind, v) {
            (Kind::F64, Json::Null) => Some(Value::F64(None)),
            (Kind::I64, Json::Null) => Some(Value::I64(None)),
            (Kind::Bool, Json::Null) => Some(Value::Bool(None)),
            (Kind::Str | Kind::Cat, Json::Null) => Some(Value::Str(None)),
            (Kind::F64, Json::String(s)) => match s.as_str() {
                "NaN" => Some(f64::NAN),
                "inf" => Some(f64::INFINITY),
                "-inf" => Some(f64::NEG_INFINITY),
                _ => None,
            }
            .map(|x| Value::F64(Some(x))),
            (Kind::F64, x) => x.as_f64().map(|x| Value::F64(Some(x))),
            (Kind::I64, x) => x.as_i64().map(|x| Value::I64(Some(x))),
            (Kind::Bool, x) => x.as_bool().map(|x| Value::Bool(Some(x))),
            (Kind::Str | Kind::Cat, x) => x.as_str().map(|x| Value::Str(Some(x.to_string()))),
        };
        // The setters refuse a null where the field has no null.
        if cell.and_then(|cell| c.set(&mut row, &cell)).is_none() {
            return Err(format!("column {} = {v} does not fit", c.name));
        }
    }
    Ok(row)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> RunRow {
        let mut r = RunRow::blank();
        r.run_id = RunId(0x00ff_00ff_00ff_00ff);
        r.index = 7;
        r.params.theta0_deg = 10.0;
        r.params.profile = wiper_core::Profile::new(&[(0.0, 0.0), (0.3, 0.1 + 0.2), (1.0, -2.5e-7)]).unwrap();
        r.summary.status = Status::Failed;
        r.summary.error = Some("μ".into());
        r.summary.error_kind = Some(ErrorKind::Chattering);
        r.summary.t_jump = Some(1.25);
        r.summary.y_jump = Some(0.07);
        r.summary.dir_jump = Some(-1);
        r.summary.n_min = f64::NAN;
        r.summary.max_stick_drift = f64::INFINITY;
        r.summary.rhs_evals = 12345;
        r
    }

    #[test]
    fn the_row_checksum_is_the_one_parts_of_every_version_carry() {
        // Parts store this digest; a column added to it would make every earlier part fail
        // verification (it did, until `origin` was left out).
        assert_eq!(Digest::of([&sample()], 12).text(), "1:20dd470e5071e9a4");
        // Version 13 takes in the solver options it added as columns.
        let (a, mut b) = (sample(), sample());
        b.options.max_events += 1;
        assert_ne!(Digest::of([&a], 13).text(), Digest::of([&b], 13).text());
        assert_eq!(Digest::of([&a], 12).text(), Digest::of([&b], 12).text());
    }

    #[test]
    fn origin_tells_plan_runs_from_the_runs_a_search_added() {
        let mut r = sample();
        let origin = column("origin").unwrap();
        assert_eq!(origin.value(&r).str(), Some("plan"));
        r.index = SEARCH_INDEX + 3;
        assert_eq!(origin.value(&r).str(), Some("search"));
        assert!(origin.derived() && origin.set(&mut r, &Value::Str(Some("plan".into()))).is_some());
        assert_eq!(r.index, SEARCH_INDEX + 3, "derived: setting it changes nothing");
    }

    #[test]
    fn flight_columns_round_trip_and_are_null_when_stopped() {
        let mut r = sample();
        assert!(["lift_offs", "max_gap", "ends_in_contact"].iter().all(|c| to_json(&r)[c].is_null()));
        r.after_jump = AfterJump::Continue;
        r.summary.flight = Some(FlightSummary {
            lift_offs: 3,
            bounces: 1,
            airborne_time: 0.01,
            airborne_fraction: 0.004,
            max_gap: 1e-4,
            max_landing_speed: Some(0.15),
            t_last_landing: None,
            chatter_rate: Some(58.0),
            ends_in_contact: Some(false),
        });
        let j = to_json(&r);
        assert_eq!((j["lift_offs"].as_i64(), j["after_jump"].as_str()), (Some(3), Some("continue")));
        assert!(j["t_last_landing"].is_null());
        assert_eq!(from_json(&j, wiper_core::RESULTS_VERSION).unwrap().summary.flight, r.summary.flight);
    }

    #[test]
    fn every_column_round_trips_through_json() {
        let r = sample();
        let back = from_json(&to_json(&r), wiper_core::RESULTS_VERSION).unwrap();
        // NaN != NaN in the typed row: compare the rows with their NaN fields zeroed, and the
        // JSON forms (NaN as "NaN") as they are.
        assert!(back.summary.n_min.is_nan() && back.summary.max_stick_drift == f64::INFINITY);
        assert_eq!(to_json(&back), to_json(&r));
        let zero = |mut x: RunRow| {
            for v in [&mut x.summary.n_min, &mut x.summary.n_max, &mut x.summary.n_initial] {
                if v.is_nan() {
                    *v = 0.0;
                }
            }
            x
        };
        assert_eq!(zero(back), zero(r));
    }

    #[test]
    fn a_row_that_does_not_fit_names_the_column() {
        let mut j = to_json(&sample());
        j["status"] = serde_json::json!("exploded");
        assert!(from_json(&j, wiper_core::RESULTS_VERSION).unwrap_err().contains("status"));
        let mut j = to_json(&sample());
        j.as_object_mut().unwrap().remove("k0");
        assert!(from_json(&j, wiper_core::RESULTS_VERSION).unwrap_err().contains("k0"));
        let mut j = to_json(&sample());
        j["t_end"] = serde_json::Value::Null;
        assert!(from_json(&j, wiper_core::RESULTS_VERSION).unwrap_err().contains("t_end"));
        let mut j = to_json(&sample());
        j["rhs_evals"] = serde_json::json!("many");
        assert!(from_json(&j, wiper_core::RESULTS_VERSION).unwrap_err().contains("rhs_evals"));
        // A journal of a dataset of version 12 has no h_max, max_steps, max_events.
        let mut old = to_json(&sample());
        for k in ["h_max", "max_steps", "max_events", "origin"] {
            old.as_object_mut().unwrap().remove(k);
        }
        assert_eq!(from_json(&old, 12).unwrap().options, SolverOptions::default());
        assert!(from_json(&old, 13).unwrap_err().contains("h_max is missing"));
    }

    #[test]
    fn column_names_are_unique() {
        let mut n: Vec<_> = columns().iter().map(|c| c.name).collect();
        n.sort();
        let len = n.len();
        n.dedup();
        assert_eq!(n.len(), len);
    }
}
