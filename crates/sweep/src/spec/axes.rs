//! The `axes` and `zip` sections: how each swept parameter's values are given, the groups of
//! axes that vary together, and the check that every run of a plan is distinct.

use serde_json::{Map, Value};

use super::read::{SpecResult, check_keys, check_value, count, err, num, object, param_name};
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

pub(super) fn parse_axis(name: &'static str, v: &Value, path: &str) -> SpecResult<AxisValues> {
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
pub(super) fn first_repeat(tuples: Vec<Vec<f64>>) -> Option<(usize, usize)> {
    let mut idx: Vec<usize> = (0..tuples.len()).collect();
    let key = |t: &Vec<f64>| t.iter().map(|v| if *v == 0.0 { 0u64 } else { v.to_bits() }).collect::<Vec<u64>>();
    idx.sort_by_key(|&i| (key(&tuples[i]), i));
    idx.windows(2).filter(|w| key(&tuples[w[0]]) == key(&tuples[w[1]])).map(|w| (w[0], w[1])).min_by_key(|p| p.1)
}

/// The `axes` section: one axis per key, in the spec's order.
pub(super) fn parse_axes(v: Option<&Value>) -> SpecResult<Vec<Axis>> {
    let mut axes = Vec::new();
    if let Some(a) = v {
        for (k, x) in object(a, "axes")? {
            let path = format!("axes.{k}");
            let name = param_name(k, &path)?;
            axes.push(Axis { name, values: parse_axis(name, x, &path)? });
        }
    }
    Ok(axes)
}

/// The `zip` section: groups of at least two axes of equal lengths, each axis in one group at
/// most, whose tuples of values are distinct.
pub(super) fn parse_zip(z: &Value, axes: &[Axis]) -> SpecResult<Vec<Vec<&'static str>>> {
    let mut zip = Vec::new();
    let groups = z.as_array().ok_or_else(|| SweepError::spec("zip", "must be a list of lists of axis names"))?;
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
            let ax = axes
                .iter()
                .find(|a| a.name == s)
                .ok_or_else(|| SweepError::spec(&p, format!("names `{s}`, which is not an axis of this spec")))?;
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
                format!("gives the same values twice (positions {i} and {j}): each run of a plan must be distinct"),
            );
        }
        zip.push(group);
    }
    Ok(zip)
}

/// Every axis of its own (not zipped) gives each value once.
pub(super) fn check_distinct(axes: &[Axis], zip: &[Vec<&'static str>]) -> SpecResult<()> {
    for ax in axes.iter().filter(|a| !zip.iter().any(|g: &Vec<&str>| g.contains(&a.name))) {
        let v = ax.values.expand();
        if let Some((i, j)) = first_repeat(v.iter().map(|&x| vec![x]).collect()) {
            return err(
                &format!("axes.{}", ax.name),
                format!("gives the value {} twice (values {i} and {j}): each run of a plan must be distinct", v[i]),
            );
        }
    }
    Ok(())
}
