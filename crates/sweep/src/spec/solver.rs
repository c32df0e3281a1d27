//! The `solver` section: any solver option by name, each checked against its range.

use serde_json::Value;
use wiper_core::{MethodName, OPTIONS, OptionValue, SolverOptions};

use super::read::{SpecResult, check_keys, count, num, object};
use crate::error::SweepError;

pub(super) fn parse_solver(v: &Value, path: &str) -> SpecResult<SolverOptions> {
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
