//! A `sample` section's surrogate keys (`"method": "kriging"`): `population`, `batch` and
//! `max_runs` ([`crate::design::kriging`]).

use serde_json::{Map, Value};

use crate::design::{Dist, KrigingSettings, Method};
use crate::error::SweepError;

const PATH: &str = "sample";
const KEYS: [&str; 3] = ["population", "batch", "max_runs"];

fn spec_err<T>(key: &str, msg: impl Into<String>) -> Result<T, SweepError> {
    Err(SweepError::spec(format!("{PATH}.{key}"), msg))
}

/// A whole number of `key` in `[lo, hi]`, or `default`.
fn whole(m: &Map<String, Value>, key: &str, (lo, hi): (usize, usize), default: usize) -> Result<usize, SweepError> {
    match m.get(key) {
        None => Ok(default),
        Some(x) => match x.as_u64() {
            Some(v) if (lo as u64..=hi as u64).contains(&v) => Ok(v as usize),
            _ => spec_err(key, format!("must be a whole number in [{lo}, {hi}], got {x}")),
        },
    }
}

/// The AK-MCS settings of a `kriging` design (`n` its initial design), None for another method
/// (which must not give the keys).
pub fn parse(
    m: &Map<String, Value>,
    n: usize,
    method: Method,
    params: &[(&'static str, Dist)],
) -> Result<Option<KrigingSettings>, SweepError> {
    if method != Method::Kriging {
        if let Some(k) = KEYS.iter().find(|k| m.contains_key(**k)) {
            return spec_err(k, "belongs to the surrogate: give \"method\": \"kriging\" too");
        }
        return Ok(None);
    }
    for (key, why) in [("target_ci", "the surrogate states its own interval"), ("n0", "n is its initial design")] {
        if m.contains_key(key) {
            return spec_err(key, format!("is not for kriging: {why}"));
        }
    }
    if let Some((name, _)) = params.iter().find(|(_, d)| matches!(d, Dist::Choice { .. })) {
        return spec_err(
            &format!("params.{name}"),
            "is a discrete choice; the surrogate models the margin over continuous parameters: make it an axis",
        );
    }
    let d = params.len();
    if d > crate::design::kriging::MAX_DIMS {
        return spec_err(
            "params",
            format!(
                "are {d} for the surrogate, at most {} (beyond 8 sd along a ray, which it does not look at, lies more than 1e-9 of the probability)",
                crate::design::kriging::MAX_DIMS
            ),
        );
    }
    let population =
        whole(m, "population", (1000, KrigingSettings::MAX_POPULATION), KrigingSettings::DEFAULT_POPULATION)?;
    // The 2d axes, and in 2 dimensions d + 2 = 4 directions for a process.
    let least = (2 * d).max(if d == 1 { 2 } else { d + 2 });
    if n < least || n > KrigingSettings::MAX_BATCH || n >= population {
        return spec_err(
            "n",
            format!(
                "is the surrogate's initial directions: must be from {least} (in {d} dimension(s)) to {}, got {n}",
                KrigingSettings::MAX_BATCH.min(population - 1)
            ),
        );
    }
    let batch = whole(m, "batch", (1, KrigingSettings::MAX_BATCH), KrigingSettings::DEFAULT_BATCH)?;
    let max_runs = whole(m, "max_runs", (n + 1, 100_000), KrigingSettings::DEFAULT_MAX_RUNS.max(n + 1))?;
    Ok(Some(KrigingSettings { population, batch, max_runs }))
}
