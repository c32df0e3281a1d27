//! Sweep specs (JSON): name, base overrides of Table 1, axes, zipped groups, span, solver options
//! and an optional boundary search. Parsed by hand from `serde_json::Value` so that every error
//! names its JSON path (`axes.h_d.linspace.num must be ≥ 1`).

use serde_json::{Map, Value};
use wiper_core::{AfterJump, MethodName, OPTIONS, OptionValue, Params, SolverOptions, closest_name, param_info};

use crate::error::SweepError;

/// Largest number of values one axis may have.
pub const MAX_AXIS_VALUES: usize = 100_000;

/// How the values of one axis are given.
#[derive(Clone, Debug, PartialEq)]
pub enum AxisValues {
    /// An explicit list.
    Values(Vec<f64>),
    /// `num` values from `start` to `stop` inclusive, evenly spaced.
    Linspace { start: f64, stop: f64, num: usize },
    /// `num` values from `start` to `stop` inclusive, evenly spaced on a log scale (both > 0;
    /// they are values, not exponents: numpy's `geomspace`).
    Logspace { start: f64, stop: f64, num: usize },
    /// start + i·step for i = 0, 1, … while within `stop` (inclusive, to 1e-9 of a step).
    Range { start: f64, stop: f64, step: f64 },
}

pub use wiper_core::params::decimal;

impl AxisValues {
    /// The values, each computed from its index (never accumulated) and rounded to the
    /// decimal it stands for ([`decimal`]): a `range` or `linspace` value equals the same value
    /// in a `values` list, and so has the same run id.
    pub fn expand(&self) -> Vec<f64> {
        self.expand_as(true)
    }

    /// [`AxisValues::expand`], or without the rounding to decimals (`exact = false`), as
    /// studies of format 1 expanded their axes.
    pub fn expand_as(&self, exact: bool) -> Vec<f64> {
        let raw = self.raw();
        match self {
            AxisValues::Values(_) => raw,
            _ if exact => raw.into_iter().map(decimal).collect(),
            _ => raw,
        }
    }

    fn raw(&self) -> Vec<f64> {
        match *self {
            AxisValues::Values(ref v) => v.clone(),
            AxisValues::Linspace { start, stop, num } => {
                if num == 1 {
                    return vec![start];
                }
                (0..num)
                    .map(|i| if i == num - 1 { stop } else { start + (stop - start) * i as f64 / (num - 1) as f64 })
                    .collect()
            }
            AxisValues::Logspace { start, stop, num } => {
                if num == 1 {
                    return vec![start];
                }
                let (a, b) = (start.ln(), stop.ln());
                (0..num)
                    .map(|i| if i == num - 1 { stop } else { (a + (b - a) * i as f64 / (num - 1) as f64).exp() })
                    .collect()
            }
            AxisValues::Range { start, stop, step } => {
                let n = range_len(start, stop, step);
                (0..n).map(|i| start + i as f64 * step).collect()
            }
        }
    }
}

fn range_len(start: f64, stop: f64, step: f64) -> usize {
    ((stop - start) / step + 1e-9).floor() as usize + 1
}

/// One swept parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub name: &'static str,
    pub values: AxisValues,
}

/// How long each run is.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Length {
    /// Round trips of the holder, 2π/ω each (ω may be swept).
    Cycles(f64),
    Seconds(f64),
}

/// The span of each run: its length, and what happens after a lift-off (`after_jump`:
/// `stop`, the paper's mode and the default, or `continue`). Stored in a dataset's study as
/// `{"cycles": 1}` or `{"seconds": 2.5, "after_jump": "continue"}`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpanSpec {
    #[serde(flatten)]
    pub length: Length,
    #[serde(default, skip_serializing_if = "is_stop", with = "after_jump_text")]
    pub after_jump: AfterJump,
}

fn is_stop(a: &AfterJump) -> bool {
    *a == AfterJump::Stop
}

/// `after_jump` as its name in JSON.
mod after_jump_text {
    use wiper_core::AfterJump;
    pub fn serialize<S: serde::Serializer>(a: &AfterJump, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(a.as_str())
    }
    pub fn deserialize<'de, D: serde::Deserializer<'de>>(d: D) -> Result<AfterJump, D::Error> {
        let s = <String as serde::Deserialize>::deserialize(d)?;
        AfterJump::parse(&s)
            .ok_or_else(|| serde::de::Error::custom(format!("after_jump `{s}` is not stop or continue")))
    }
}

impl std::fmt::Display for SpanSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.length {
            Length::Cycles(c) => write!(f, "{c} round trip{}", if c == 1.0 { "" } else { "s" })?,
            Length::Seconds(s) => write!(f, "{s} s")?,
        }
        if self.after_jump == AfterJump::Continue {
            write!(f, ", continued after a jump")?;
        }
        Ok(())
    }
}

impl SpanSpec {
    /// One round trip in the paper's mode.
    pub const DEFAULT: SpanSpec = SpanSpec { length: Length::Cycles(1.0), after_jump: AfterJump::Stop };

    pub fn t_end(&self, p: &Params) -> f64 {
        match self.length {
            Length::Cycles(c) => c * p.period(),
            Length::Seconds(s) => s,
        }
    }

    /// The run's span for the solver, with the parameters `p`.
    pub fn of(&self, p: &Params) -> wiper_core::Span {
        wiper_core::Span { t_end: self.t_end(p), after_jump: self.after_jump }
    }
}

/// The boundary-search section (see `boundary.rs`). When the search axis is also an axis of the
/// spec, the coarse scan is that axis's values (the runs of `sweep run` are reused) unless
/// `min`, `max` are given; otherwise it is `coarse` points from `min` to `max`.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundarySpec {
    /// The parameter searched along (default `theta0_deg`).
    pub axis: &'static str,
    /// The coarse scan.
    pub coarse: Vec<f64>,
    /// Bisection stops when a bracket is narrower than this.
    pub tol: f64,
    /// Lines along the last outer axis are searched in blocks of at most `scan_every`: the
    /// middle line of each gets the coarse scan, the others are searched by continuation from
    /// their neighbours. 1 scans every line: the default where the coarse scan is the spec's
    /// own grid, whose runs `sweep run` makes anyway (so the scan costs no run more, finds every
    /// transition the grid resolves, and every line bisects at once: the default map's boundary
    /// step takes 3.3 s instead of 4.4 s on 2 cores, with the same runs and brackets).
    pub scan_every: usize,
}

/// The default of `boundary.scan_every` where the coarse scan is not the spec's own grid, and
/// the largest value allowed.
pub const SCAN_EVERY: usize = 16;
pub const MAX_SCAN_EVERY: usize = 1_000_000;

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

/// The result of reading a spec.
type SpecResult<T> = Result<T, SweepError>;

fn err<T>(path: &str, msg: impl Into<String>) -> SpecResult<T> {
    Err(SweepError::spec(path, msg))
}

fn num(v: &Value, path: &str) -> SpecResult<f64> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => err(path, format!("must be a finite number, got {v}")),
    }
}

fn count(v: &Value, path: &str) -> SpecResult<usize> {
    let whole = v
        .as_u64()
        .or_else(|| v.as_f64().filter(|x| x.fract() == 0.0 && *x >= 0.0 && *x < 2f64.powi(53)).map(|x| x as u64));
    match whole {
        Some(n) if n >= 1 => usize::try_from(n).or_else(|_| err(path, format!("is too large, got {v}"))),
        Some(_) => err(path, format!("must be ≥ 1, got {v}")),
        None => err(path, format!("must be a whole number ≥ 1, got {v}")),
    }
}

/// `{"points": [[s, Δθ0], ...]}`: the tabulated shape of the attack angle along the stroke
/// (s = y/(2a) from 0 to 1, Δθ0 in degrees, the first point [0, 0]).
pub fn parse_profile(v: &Value, path: &str) -> SpecResult<wiper_core::Profile> {
    let m = object(v, path)?;
    check_keys(m, path, &["points"])?;
    let at = format!("{path}.points");
    let list = m.get("points").and_then(Value::as_array).ok_or_else(|| {
        SweepError::spec(&at, "must be a list of [s, delta_theta0_deg] pairs, s = y/(2a) from 0 to 1")
    })?;
    let mut points = Vec::with_capacity(list.len());
    for (i, q) in list.iter().enumerate() {
        let pair = q.as_array().filter(|a| a.len() == 2).and_then(|a| Some((a[0].as_f64()?, a[1].as_f64()?)));
        points.push(pair.ok_or_else(|| {
            SweepError::spec(format!("{at}[{i}]"), format!("must be a pair of numbers [s, delta_theta0_deg], got {q}"))
        })?);
    }
    wiper_core::Profile::new(&points).map_err(|e| SweepError::spec(&at, e.to_string()))
}

fn object<'a>(v: &'a Value, path: &str) -> SpecResult<&'a Map<String, Value>> {
    v.as_object().ok_or_else(|| SweepError::spec(path, format!("must be an object, got {v}")))
}

fn check_keys(m: &Map<String, Value>, path: &str, allowed: &[&str]) -> SpecResult<()> {
    for k in m.keys() {
        if !allowed.contains(&k.as_str()) {
            // A key that starts like an allowed one (`tolerance` for `tol`), else the nearest.
            let near = allowed
                .iter()
                .filter(|a| k.starts_with(**a) || a.starts_with(k.as_str()))
                .max_by_key(|a| a.len())
                .or_else(|| allowed.iter().min_by_key(|a| wiper_core::params::edit_distance(k, a)))
                .copied();
            return err(
                &format!("{path}.{k}"),
                format!(
                    "is not a known key (allowed: {}){}",
                    allowed.join(", "),
                    near.map(|n| format!("; did you mean `{n}`?")).unwrap_or_default()
                ),
            );
        }
    }
    Ok(())
}

fn param_name(name: &str, path: &str) -> SpecResult<&'static str> {
    match param_info(name) {
        Some(i) => Ok(i.name),
        None => err(
            path,
            format!(
                "names an unknown parameter `{name}`{}; `sweep params` lists them",
                closest_name(name).map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default()
            ),
        ),
    }
}

fn check_value(name: &'static str, v: f64, path: &str) -> SpecResult<()> {
    let info = param_info(name).expect("checked name");
    if !info.range.contains(v) {
        return err(path, format!("= {v} is outside the allowed range {} {} of {name}", info.range, info.unit));
    }
    Ok(())
}

fn parse_axis(name: &'static str, v: &Value, path: &str) -> SpecResult<AxisValues> {
    let m = object(v, path)?;
    if m.len() != 1 {
        return err(path, "must have exactly one of `values`, `linspace`, `logspace`, `range`");
    }
    let (kind, body) = m.iter().next().expect("one key");
    let p = format!("{path}.{kind}");
    let field = |o: &Map<String, Value>, key: &str| -> SpecResult<Value> {
        o.get(key).cloned().ok_or_else(|| SweepError::spec(format!("{p}.{key}"), "is required"))
    };
    let values = match kind.as_str() {
        "values" => {
            let arr = body.as_array().ok_or_else(|| SweepError::spec(&p, "must be a list of numbers"))?;
            if arr.is_empty() {
                return err(&p, "must not be empty");
            }
            let v =
                arr.iter().enumerate().map(|(i, x)| num(x, &format!("{p}[{i}]"))).collect::<SpecResult<Vec<_>>>()?;
            AxisValues::Values(v)
        }
        "linspace" | "logspace" => {
            let o = object(body, &p)?;
            check_keys(o, &p, &["start", "stop", "num"])?;
            let start = num(&field(o, "start")?, &format!("{p}.start"))?;
            let stop = num(&field(o, "stop")?, &format!("{p}.stop"))?;
            let n = count(&field(o, "num")?, &format!("{p}.num"))?;
            if n > MAX_AXIS_VALUES {
                return err(&format!("{p}.num"), format!("must be ≤ {MAX_AXIS_VALUES}, got {n}"));
            }
            if kind == "linspace" {
                AxisValues::Linspace { start, stop, num: n }
            } else {
                if start <= 0.0 || stop <= 0.0 {
                    return err(&p, "start and stop must be > 0 (they are values, not exponents)");
                }
                AxisValues::Logspace { start, stop, num: n }
            }
        }
        "range" => {
            let o = object(body, &p)?;
            check_keys(o, &p, &["start", "stop", "step"])?;
            let start = num(&field(o, "start")?, &format!("{p}.start"))?;
            let stop = num(&field(o, "stop")?, &format!("{p}.stop"))?;
            let step = num(&field(o, "step")?, &format!("{p}.step"))?;
            if step == 0.0 {
                return err(&format!("{p}.step"), "must not be 0");
            }
            if (stop - start) * step < 0.0 {
                return err(
                    &format!("{p}.step"),
                    format!("has the wrong sign: from {start} to {stop} needs a step of the other sign"),
                );
            }
            if (stop - start) / step + 1.0 > MAX_AXIS_VALUES as f64 {
                return err(&p, format!("gives more than {MAX_AXIS_VALUES} values"));
            }
            AxisValues::Range { start, stop, step }
        }
        other => {
            return err(
                &p,
                format!("names `{other}`, which is not an axis kind (allowed: values, linspace, logspace, range)"),
            );
        }
    };
    for (i, v) in values.expand().iter().enumerate() {
        check_value(name, *v, &format!("{path} (value {i})"))?;
    }
    Ok(values)
}

/// The first pair of indices (i < j) with equal tuples (−0.0 equal to 0.0), if any.
fn first_repeat(tuples: Vec<Vec<f64>>) -> Option<(usize, usize)> {
    let mut idx: Vec<usize> = (0..tuples.len()).collect();
    let key = |t: &Vec<f64>| t.iter().map(|v| if *v == 0.0 { 0u64 } else { v.to_bits() }).collect::<Vec<u64>>();
    idx.sort_by_key(|&i| (key(&tuples[i]), i));
    idx.windows(2).filter(|w| key(&tuples[w[0]]) == key(&tuples[w[1]])).map(|w| (w[0], w[1])).min_by_key(|p| p.1)
}

fn parse_solver(v: &Value, path: &str) -> SpecResult<SolverOptions> {
    let m = object(v, path)?;
    let names: Vec<&str> = OPTIONS.iter().map(|o| o.name).collect();
    check_keys(m, path, &names)?;
    let mut o = SolverOptions::default();
    for info in OPTIONS {
        let Some(x) = m.get(info.name) else { continue };
        let at = format!("{path}.{}", info.name);
        let v = match info.default_value() {
            OptionValue::Method(_) => OptionValue::Method(x.as_str().and_then(MethodName::parse).ok_or_else(|| {
                let names: Vec<&str> = MethodName::ALL.iter().map(|m| m.as_str()).collect();
                SweepError::spec(&at, format!("must be one of {}, got {x}", names.join(", ")))
            })?),
            OptionValue::Real(_) => OptionValue::Real(num(x, &at)?),
            OptionValue::MaybeReal(_) => OptionValue::MaybeReal(if x.is_null() { None } else { Some(num(x, &at)?) }),
            OptionValue::Count(_) => OptionValue::Count(count(x, &at)? as u64),
        };
        info.set(&mut o, v).expect("a value of the option's kind");
    }
    o.validate().map_err(|e| match e {
        wiper_core::ParamError::Option { name, value, range } => {
            SweepError::spec(format!("{path}.{name}"), format!("= {value} is outside the allowed range {range}"))
        }
        e => SweepError::spec(path, e.to_string()),
    })?;
    Ok(o)
}

fn parse_span(v: &Value, path: &str) -> SpecResult<SpanSpec> {
    let m = object(v, path)?;
    check_keys(m, path, &["cycles", "seconds", "after_jump"])?;
    let length = match (m.get("cycles"), m.get("seconds")) {
        (Some(c), None) => {
            let c = num(c, &format!("{path}.cycles"))?;
            if c <= 0.0 {
                return err(&format!("{path}.cycles"), format!("must be > 0, got {c}"));
            }
            Length::Cycles(c)
        }
        (None, Some(s)) => {
            let s = num(s, &format!("{path}.seconds"))?;
            if s <= 0.0 {
                return err(&format!("{path}.seconds"), format!("must be > 0, got {s}"));
            }
            Length::Seconds(s)
        }
        _ => return err(path, "must have exactly one of `cycles`, `seconds`"),
    };
    let after_jump = match m.get("after_jump") {
        None => AfterJump::Stop,
        Some(a) => a.as_str().and_then(AfterJump::parse).ok_or_else(|| {
            SweepError::spec(format!("{path}.after_jump"), format!("must be \"stop\" or \"continue\", got {a}"))
        })?,
    };
    Ok(SpanSpec { length, after_jump })
}

/// `restitution` acts only after a lift-off, so a spec that sets or sweeps it must continue
/// after the jump (in the paper's mode it would only split identical runs).
fn check_restitution(
    base: &Params,
    axes: &[Axis],
    sample: Option<&crate::design::Design>,
    span: &SpanSpec,
) -> SpecResult<()> {
    if span.after_jump == AfterJump::Continue {
        return Ok(());
    }
    let swept = axes.iter().any(|a| a.name == "restitution");
    let sampled = sample.is_some_and(|d| d.params.iter().any(|(n, _)| *n == "restitution"));
    if swept || sampled || base.restitution != 0.0 {
        let path = if swept {
            "axes.restitution"
        } else if sampled {
            "sample.params.restitution"
        } else {
            "base.restitution"
        };
        return err(path, "acts only after a lift-off: set span.after_jump to \"continue\"");
    }
    Ok(())
}

fn parse_boundary(
    v: &Value,
    path: &str,
    axes: &[Axis],
    zip: &[Vec<&'static str>],
    exact: bool,
) -> SpecResult<BoundarySpec> {
    let m = object(v, path)?;
    check_keys(m, path, &["axis", "min", "max", "coarse", "tol", "scan_every"])?;
    let axis = match m.get("axis") {
        None => "theta0_deg",
        Some(Value::String(s)) => param_name(s, &format!("{path}.axis"))?,
        Some(x) => return err(&format!("{path}.axis"), format!("must be a parameter name, got {x}")),
    };
    if zip.iter().any(|g| g.contains(&axis)) {
        return err(
            &format!("{path}.axis"),
            format!("names `{axis}`, which is zipped with other axes; search along an axis of its own"),
        );
    }
    let grid = axes.iter().find(|a| a.name == axis);
    let get = |k: &str| m.get(k).map(|x| num(x, &format!("{path}.{k}"))).transpose();
    // Whether the coarse scan is the spec's own grid along the axis (`sweep run` runs it).
    let own_grid = matches!((m.get("min"), m.get("max"), grid), (None, None, Some(_)));
    let coarse = match (get("min")?, get("max")?, grid) {
        (None, None, Some(a)) => {
            if m.contains_key("coarse") {
                return err(
                    &format!("{path}.coarse"),
                    "must not be given when the scan is the axis's own values; give min and max too",
                );
            }
            a.values.expand_as(exact)
        }
        (Some(min), Some(max), _) => {
            if min >= max {
                return err(&format!("{path}.max"), format!("must be > min = {min}, got {max}"));
            }
            check_value(axis, min, &format!("{path}.min"))?;
            check_value(axis, max, &format!("{path}.max"))?;
            let n = match m.get("coarse") {
                None => 11,
                Some(x) => count(x, &format!("{path}.coarse"))?,
            };
            if n < 2 {
                return err(&format!("{path}.coarse"), format!("must be ≥ 2, got {n}"));
            }
            AxisValues::Linspace { start: min, stop: max, num: n }.expand()
        }
        (None, None, None) => return err(path, format!("needs min and max (`{axis}` is not an axis of the spec)")),
        _ => return err(path, "needs both min and max, or neither"),
    };
    if coarse.len() < 2 {
        return err(path, "needs a coarse scan of at least two points");
    }
    let span =
        coarse.iter().copied().fold(f64::NEG_INFINITY, f64::max) - coarse.iter().copied().fold(f64::INFINITY, f64::min);
    let tol = num(
        m.get("tol").ok_or_else(|| SweepError::spec(format!("{path}.tol"), "is required"))?,
        &format!("{path}.tol"),
    )?;
    if tol <= 0.0 || tol >= span {
        return err(&format!("{path}.tol"), format!("must be in (0, {span}) (the width of the scan), got {tol}"));
    }
    let scan_every = match m.get("scan_every") {
        None if own_grid => 1,
        None => SCAN_EVERY,
        Some(x) => match count(x, path) {
            Ok(k) if k <= MAX_SCAN_EVERY => k,
            _ => {
                return err(
                    &format!("{path}.scan_every"),
                    format!("must be a whole number in [1, {MAX_SCAN_EVERY}], got {x}"),
                );
            }
        },
    };
    Ok(BoundarySpec { axis, coarse, tol, scan_every })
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
            spec.name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("sweep").to_string();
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
            &["name", "description", "base", "profile", "axes", "zip", "span", "solver", "boundary", "sample"],
        )?;
        let name = match m.get("name") {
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
        };
        let description = match m.get("description") {
            None => String::new(),
            Some(Value::String(d)) if d.len() <= MAX_DESCRIPTION => d.clone(),
            Some(Value::String(d)) => {
                return err(
                    "description",
                    format!("is {} bytes long; at most {MAX_DESCRIPTION} (it is copied into every file)", d.len()),
                );
            }
            Some(x) => return err("description", format!("must be a string, got {x}")),
        };
        let mut base = Params::table1();
        if let Some(b) = m.get("base") {
            for (k, x) in object(b, "base")? {
                let path = format!("base.{k}");
                let name = param_name(k, &path)?;
                let x = num(x, &path)?;
                check_value(name, x, &path)?;
                base.set(name, x)?;
            }
        }
        if let Some(pr) = m.get("profile") {
            base.profile = parse_profile(pr, "profile")?;
        }
        let mut axes = Vec::new();
        if let Some(a) = m.get("axes") {
            for (k, x) in object(a, "axes")? {
                let path = format!("axes.{k}");
                let name = param_name(k, &path)?;
                axes.push(Axis { name, values: parse_axis(name, x, &path)? });
            }
        }
        let mut zip = Vec::new();
        if let Some(z) = m.get("zip") {
            let groups =
                z.as_array().ok_or_else(|| SweepError::spec("zip", "must be a list of lists of axis names"))?;
            for (gi, g) in groups.iter().enumerate() {
                let path = format!("zip[{gi}]");
                let names = g.as_array().ok_or_else(|| SweepError::spec(&path, "must be a list of axis names"))?;
                if names.len() < 2 {
                    return err(&path, "must name at least two axes");
                }
                let mut group = Vec::new();
                for (ni, n) in names.iter().enumerate() {
                    let p = format!("{path}[{ni}]");
                    let s = n.as_str().ok_or_else(|| SweepError::spec(&p, "must be an axis name"))?;
                    let ax = axes.iter().find(|a| a.name == s).ok_or_else(|| {
                        SweepError::spec(&p, format!("names `{s}`, which is not an axis of this spec"))
                    })?;
                    if zip.iter().chain(std::iter::once(&group)).any(|g: &Vec<&str>| g.contains(&ax.name)) {
                        return err(&p, format!("names `{s}`, which is already in a zip group"));
                    }
                    group.push(ax.name);
                }
                let lens: Vec<usize> =
                    group.iter().map(|n| axes.iter().find(|a| a.name == *n).unwrap().values.expand().len()).collect();
                if lens.iter().any(|&l| l != lens[0]) {
                    return err(&path, format!("must zip axes of equal lengths, got lengths {lens:?}"));
                }
                let cols: Vec<Vec<f64>> =
                    group.iter().map(|n| axes.iter().find(|a| a.name == *n).unwrap().values.expand()).collect();
                let tuples: Vec<Vec<f64>> = (0..lens[0]).map(|i| cols.iter().map(|c| c[i]).collect()).collect();
                if let Some((i, j)) = first_repeat(tuples) {
                    return err(
                        &path,
                        format!(
                            "gives the same values twice (positions {i} and {j}): each run of a plan must be distinct"
                        ),
                    );
                }
                zip.push(group);
            }
        }
        for ax in axes.iter().filter(|a| !zip.iter().any(|g: &Vec<&str>| g.contains(&a.name))) {
            let v = ax.values.expand();
            if let Some((i, j)) = first_repeat(v.iter().map(|&x| vec![x]).collect()) {
                return err(
                    &format!("axes.{}", ax.name),
                    format!("gives the value {} twice (values {i} and {j}): each run of a plan must be distinct", v[i]),
                );
            }
        }
        let span = match m.get("span") {
            None => SpanSpec::DEFAULT,
            Some(s) => parse_span(s, "span")?,
        };
        let swept: Vec<&str> = axes.iter().map(|a| a.name).collect();
        let sample = m.get("sample").map(|d| crate::design::parse(d, &swept)).transpose()?;
        check_restitution(&base, &axes, sample.as_ref(), &span)?;
        let solver = match m.get("solver") {
            None => SolverOptions::default(),
            Some(s) => parse_solver(s, "solver")?,
        };
        let boundary = m.get("boundary").map(|b| parse_boundary(b, "boundary", &axes, &zip, exact)).transpose()?;
        if boundary.is_some() && sample.is_some() {
            return err(
                "sample",
                "cannot be combined with a boundary search: search the nominal design, sample in another spec",
            );
        }
        Ok(Spec { name, description, base, axes, zip, span, solver, boundary, sample, exact_grid: exact, source: v })
    }
}
