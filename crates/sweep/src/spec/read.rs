//! What every section of a spec reads: numbers, counts, objects with known keys, parameter names
//! and values in their ranges; each error names its JSON path.

use serde_json::{Map, Value};
use wiper_core::{closest_name, param_info};

use crate::error::SweepError;

/// The result of reading a spec.
pub(super) type SpecResult<T> = Result<T, SweepError>;

pub(super) fn err<T>(path: &str, msg: impl Into<String>) -> SpecResult<T> {
    Err(SweepError::spec(path, msg))
}

pub(super) fn num(v: &Value, path: &str) -> SpecResult<f64> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => err(path, format!("must be a finite number, got {v}")),
    }
}

pub(super) fn count(v: &Value, path: &str) -> SpecResult<usize> {
    let whole = v
        .as_u64()
        .or_else(|| v.as_f64().filter(|x| x.fract() == 0.0 && *x >= 0.0 && *x < 2f64.powi(53)).map(|x| x as u64));
    match whole {
        Some(n) if n >= 1 => usize::try_from(n).or_else(|_| err(path, format!("is too large, got {v}"))),
        Some(_) => err(path, format!("must be ≥ 1, got {v}")),
        None => err(path, format!("must be a whole number ≥ 1, got {v}")),
    }
}

pub(super) fn object<'a>(v: &'a Value, path: &str) -> SpecResult<&'a Map<String, Value>> {
    v.as_object().ok_or_else(|| SweepError::spec(path, format!("must be an object, got {v}")))
}

pub(super) fn check_keys(m: &Map<String, Value>, path: &str, allowed: &[&str]) -> SpecResult<()> {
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

pub(super) fn param_name(name: &str, path: &str) -> SpecResult<&'static str> {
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

pub(super) fn check_value(name: &'static str, v: f64, path: &str) -> SpecResult<()> {
    let info = param_info(name).expect("checked name");
    if !info.range.contains(v) {
        return err(path, format!("= {v} is outside the allowed range {} {} of {name}", info.range, info.unit));
    }
    Ok(())
}
