//! The `span` section: how long each run is and what happens after a lift-off.

use serde_json::Value;
use wiper_core::{AfterJump, Params};

use super::read::{SpecResult, check_keys, err, num, object};
use crate::error::SweepError;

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

/// The longest span in round trips (`cycles`, `--cycles`): a million, about 29 days of the
/// wiper at Table 1's speed; beyond it the end time loses its meaning long before it overflows.
pub const MAX_CYCLES: f64 = 1e6;
/// The longest span in seconds (`seconds`, `--t-end`).
pub const MAX_SECONDS: f64 = 1e7;

pub(super) fn parse_span(v: &Value, path: &str) -> SpecResult<SpanSpec> {
    let m = object(v, path)?;
    check_keys(m, path, &["cycles", "seconds", "after_jump"])?;
    let length = match (m.get("cycles"), m.get("seconds")) {
        (Some(c), None) => {
            let c = num(c, &format!("{path}.cycles"))?;
            if !(c > 0.0 && c <= MAX_CYCLES) {
                return err(
                    &format!("{path}.cycles"),
                    format!("must be in (0, {MAX_CYCLES:e}] round trips, got {c:?}"),
                );
            }
            Length::Cycles(c)
        }
        (None, Some(s)) => {
            let s = num(s, &format!("{path}.seconds"))?;
            if !(s > 0.0 && s <= MAX_SECONDS) {
                return err(&format!("{path}.seconds"), format!("must be in (0, {MAX_SECONDS:e}] s, got {s:?}"));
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
