//! `NAME=VALUE` parameter overrides from the command line.

use wiper_core::{Params, closest_name, param_info};

use crate::error::SweepError;

/// Applies `NAME=VALUE` overrides to `p` (not yet validated).
pub fn apply(p: &mut Params, sets: &[String]) -> Result<(), SweepError> {
    let mut seen = Vec::new();
    for s in sets {
        let (name, value) =
            s.split_once('=').ok_or_else(|| SweepError::Usage(format!("--set expects NAME=VALUE, got `{s}`")))?;
        let (name, value) = (name.trim(), value.trim());
        if param_info(name).is_none() {
            return Err(wiper_core::ParamError::Unknown {
                name: name.into(),
                suggestion: closest_name(name).map(str::to_string),
            }
            .into());
        }
        if seen.contains(&name) {
            return Err(SweepError::Usage(format!("--set {name} is given twice: give each parameter once")));
        }
        seen.push(name);
        let v: f64 =
            value.parse().map_err(|_| SweepError::Usage(format!("--set {name}: `{value}` is not a number")))?;
        p.set(name, v)?;
    }
    Ok(())
}
