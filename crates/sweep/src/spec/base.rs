//! The `base` and `profile` sections: the overrides of Table 1 every run starts from, and the
//! tabulated shape of the attack angle along the stroke.

use serde_json::Value;
use wiper_core::Params;

use super::read::{SpecResult, check_keys, check_value, num, object, param_name};
use crate::error::SweepError;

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

/// The parameters every run starts from: Table 1 with the `base` overrides, each checked against
/// its range, and the `profile`.
pub(super) fn parse_base(base: Option<&Value>, profile: Option<&Value>) -> SpecResult<Params> {
    let mut p = Params::table1();
    if let Some(b) = base {
        for (k, x) in object(b, "base")? {
            let path = format!("base.{k}");
            let name = param_name(k, &path)?;
            let x = num(x, &path)?;
            check_value(name, x, &path)?;
            p.set(name, x)?;
        }
    }
    if let Some(pr) = profile {
        p.profile = parse_profile(pr, "profile")?;
    }
    Ok(p)
}
