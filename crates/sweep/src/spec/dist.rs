//! A distribution of the `sample` section, `{"KIND": BODY}`, read from JSON; an error is the
//! path below the distribution and its message.

use serde_json::{Map, Value};

use crate::design::dist::{Centre, Dist};

/// A parse result, its error a message.
type Parsed<T> = Result<T, String>;

fn number(m: &Map<String, Value>, k: &str) -> Parsed<Option<f64>> {
    match m.get(k) {
        None => Ok(None),
        Some(v) => match v.as_f64() {
            Some(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(format!(".{k}: must be a finite number, got {v}")),
        },
    }
}

fn pair(v: &Value, what: &str) -> Parsed<(f64, f64)> {
    let p = v.as_array().filter(|a| a.len() == 2).and_then(|a| Some((a[0].as_f64()?, a[1].as_f64()?)));
    match p {
        Some((a, b)) if a.is_finite() && b.is_finite() && a < b => Ok((a, b)),
        Some((a, b)) if a.is_finite() && b.is_finite() => Err(format!("{what}: must have lo < hi, got [{a}, {b}]")),
        _ => Err(format!("{what}: must be a pair of finite numbers [lo, hi], got {v}")),
    }
}

fn keys(m: &Map<String, Value>, allowed: &[&str]) -> Parsed<()> {
    match m.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(k) => Err(format!(".{k}: is not a known key (allowed: {})", allowed.join(", "))),
        None => Ok(()),
    }
}

fn positive(m: &Map<String, Value>, k: &str) -> Parsed<f64> {
    match number(m, k)? {
        Some(x) if x > 0.0 => Ok(x),
        Some(x) => Err(format!(".{k}: must be > 0, got {x}")),
        None => Err(format!(".{k}: is required")),
    }
}

/// Parses `{"KIND": BODY}`; an error is the path below the distribution and its message.
pub fn parse(v: &Value) -> Parsed<Dist> {
    const KINDS: &str = "uniform, normal, truncnormal, lognormal, triangular, choice";
    let m = v
        .as_object()
        .filter(|m| m.len() == 1)
        .ok_or_else(|| format!(": must be one of {{KIND: ...}} with KIND one of {KINDS}, got {v}"))?;
    let (kind, body) = m.iter().next().expect("one key");
    let at = |e: String| format!(".{kind}{e}");
    let obj = |b: &Value| b.as_object().cloned().ok_or_else(|| format!(": must be an object, got {b}"));
    let d = match kind.as_str() {
        "uniform" | "triangular" if body.is_array() => absolute(kind, body),
        "uniform" | "triangular" => obj(body).and_then(|o| offset(kind, &o)),
        "normal" => obj(body).and_then(|o| normal(&o)),
        "truncnormal" => obj(body).and_then(|o| truncnormal(&o)),
        "lognormal" => obj(body).and_then(|o| lognormal(&o)),
        "choice" => obj(body).and_then(|o| choice(&o)),
        other => return Err(format!(".{other}: is not a distribution (allowed: {KINDS})")),
    };
    d.map_err(at)
}

/// `uniform` as `[lo, hi]` or `triangular` as `[lo, mode, hi]`: absolute.
fn absolute(kind: &str, body: &Value) -> Parsed<Dist> {
    let a = body.as_array().expect("an array");
    if kind == "uniform" {
        let (lo, hi) = pair(body, "")?;
        Ok(Dist::Uniform { centre: Centre::Given(0.0), lo, hi })
    } else {
        let t: Option<Vec<f64>> = a.iter().map(Value::as_f64).collect();
        match t.as_deref() {
            Some(&[lo, mode, hi]) if lo <= mode && mode <= hi && lo < hi => {
                Ok(Dist::Triangular { centre: Centre::Given(0.0), lo, mode, hi })
            }
            _ => Err(format!(": must be [lo, mode, hi] with lo ≤ mode ≤ hi and lo < hi, got {body}")),
        }
    }
}

/// `uniform` or `triangular` as `{"offset": [lo, hi]}` from the grid point's value.
fn offset(kind: &str, o: &Map<String, Value>) -> Parsed<Dist> {
    keys(o, &["offset"])?;
    let (lo, hi) = pair(o.get("offset").ok_or_else(|| ".offset: is required".to_string())?, ".offset")?;
    if kind == "uniform" {
        Ok(Dist::Uniform { centre: Centre::Point, lo, hi })
    } else {
        if lo > 0.0 || hi < 0.0 {
            return Err(format!(".offset: must contain 0 (the mode is the grid point's value), got [{lo}, {hi}]"));
        }
        Ok(Dist::Triangular { centre: Centre::Point, lo, mode: 0.0, hi })
    }
}

fn normal(o: &Map<String, Value>) -> Parsed<Dist> {
    keys(o, &["mean", "sd"])?;
    let sd = positive(o, "sd")?;
    let mean = number(o, "mean")?.map_or(Centre::Point, Centre::Given);
    Ok(Dist::Normal { mean, sd })
}

/// How far from its mean, in sd, a truncated normal's bounds may both lie on one side.
const MAX_TAIL_SD: f64 = 10.0;

fn truncnormal(o: &Map<String, Value>) -> Parsed<Dist> {
    keys(o, &["mean", "sd", "lo", "hi", "offset"])?;
    let sd = positive(o, "sd")?;
    let mean = number(o, "mean")?.map_or(Centre::Point, Centre::Given);
    let (lo, hi, relative) = match (o.get("offset"), number(o, "lo")?, number(o, "hi")?) {
        (Some(off), None, None) => {
            let (lo, hi) = pair(off, ".offset")?;
            (lo, hi, true)
        }
        (None, Some(lo), Some(hi)) if lo < hi => (lo, hi, false),
        (None, Some(lo), Some(hi)) => {
            return Err(format!(": must have lo < hi, got lo = {lo}, hi = {hi}"));
        }
        _ => {
            return Err(": needs its bounds as either lo and hi (values) or offset [lo, hi] (from the mean)".into());
        }
    };
    if !relative && mean == Centre::Point {
        return Err(": with absolute lo and hi, give the mean too (or the bounds as offset from the grid point)".into());
    }
    // Bounds that hold no probability of the normal to speak of (a unit off, say): refused.
    let (a, b) = match mean {
        Centre::Given(m) if !relative => ((lo - m) / sd, (hi - m) / sd),
        _ => (lo / sd, hi / sd),
    };
    if a > MAX_TAIL_SD || b < -MAX_TAIL_SD {
        return Err(format!(
            ": has its bounds {:.3e} to {:.3e} sd from the mean, where the normal holds a probability below 1e-23 (allowed are bounds that reach within {MAX_TAIL_SD} sd of the mean); is a unit off?",
            a, b
        ));
    }
    Ok(Dist::TruncNormal { mean, sd, lo, hi, relative })
}

fn lognormal(o: &Map<String, Value>) -> Parsed<Dist> {
    keys(o, &["median", "sigma"])?;
    let sigma = positive(o, "sigma")?;
    let median = match number(o, "median")? {
        Some(m) if m <= 0.0 => return Err(format!(".median: must be > 0, got {m}")),
        Some(m) => Centre::Given(m),
        None => Centre::Point,
    };
    Ok(Dist::LogNormal { median, sigma })
}

fn choice(o: &Map<String, Value>) -> Parsed<Dist> {
    keys(o, &["values", "weights"])?;
    let list = |k: &str| -> Parsed<Option<Vec<f64>>> {
        match o.get(k) {
            None => Ok(None),
            Some(Value::Array(a)) if !a.is_empty() => a
                .iter()
                .map(|x| x.as_f64().filter(|x| x.is_finite()))
                .collect::<Option<Vec<f64>>>()
                .map(Some)
                .ok_or_else(|| format!(".{k}: must be a list of finite numbers")),
            Some(x) => Err(format!(".{k}: must be a non-empty list of numbers, got {x}")),
        }
    };
    let values = list("values")?.ok_or_else(|| ".values: is required".to_string())?;
    let mut weights = list("weights")?.unwrap_or_else(|| vec![1.0; values.len()]);
    if weights.len() != values.len() {
        return Err(format!(".weights: must have one weight per value ({}), got {}", values.len(), weights.len()));
    }
    if let Some(w) = weights.iter().find(|w| **w <= 0.0) {
        return Err(format!(".weights: must all be > 0, got {w}"));
    }
    // Scaled by the largest, so that their sum cannot overflow.
    let top = weights.iter().copied().fold(0.0, f64::max);
    weights.iter_mut().for_each(|w| *w /= top);
    Ok(Dist::Choice { values, weights })
}
