//! The `sample` section: a sampled design at every grid point, its method, size and seed, the
//! uncertain parameters with their distributions ([`super::dist`]), and sampling in rounds.

use serde_json::{Map, Value};
use wiper_core::param_info;

use super::dist;
use crate::design::{Design, Dist, MAX_SAMPLES, Method, SubsetLevels, points, rounds};
use crate::error::SweepError;

fn spec_err<T>(path: &str, msg: impl Into<String>) -> Result<T, SweepError> {
    Err(SweepError::spec(path, msg))
}

/// The section's path in the spec.
const PATH: &str = "sample";

/// The section's keys.
const KEYS: [&str; 13] = [
    "n",
    "method",
    "seed",
    "params",
    "target_ci",
    "n0",
    "p0",
    "levels",
    "correlation",
    "replicates",
    "population",
    "batch",
    "max_runs",
];

/// Parses the `sample` section; `swept` names the spec's axes, on which only distributions
/// centred on the grid point are allowed.
pub fn parse(v: &Value, swept: &[&str]) -> Result<Design, SweepError> {
    let path = PATH;
    let m = v.as_object().ok_or_else(|| SweepError::spec(path, format!("must be an object, got {v}")))?;
    for k in m.keys() {
        if !KEYS.contains(&k.as_str()) {
            return spec_err(&format!("{path}.{k}"), format!("is not a known key (allowed: {})", KEYS.join(", ")));
        }
    }
    let method = match m.get("method") {
        None => Method::Sobol,
        Some(x) => x.as_str().and_then(Method::parse).ok_or_else(|| {
            let names: Vec<&str> = Method::ALL.iter().map(|m| m.as_str()).collect();
            SweepError::spec(format!("{path}.method"), format!("must be one of {}, got {x}", names.join(", ")))
        })?,
    };
    let n = samples(m, method)?;
    let seed = match m.get("seed") {
        None => 0,
        Some(x) => x.as_u64().filter(|s| *s <= u32::MAX as u64).ok_or_else(|| {
            SweepError::spec(format!("{path}.seed"), format!("must be a whole number in [0, {}], got {x}", u32::MAX))
        })?,
    };
    let params = uncertain(m, swept, method)?;
    let (target_ci, n0) = in_rounds(m, n, method)?;
    let replicates = replicates(m, n, n0, method)?;
    let subset = levels(m, n, method, &params)?;
    let kriging = super::surrogate::parse(m, n, method, &params)?;
    let correlation = match m.get("correlation") {
        None => None,
        Some(c) => Some(correlation(c, &params, method)?),
    };
    Ok(Design { n, method, seed, params, target_ci, n0, subset, kriging, correlation, replicates })
}

/// `n`, the samples per grid point, within what `method` can draw.
fn samples(m: &Map<String, Value>, method: Method) -> Result<usize, SweepError> {
    let path = PATH;
    let n = m.get("n").ok_or_else(|| SweepError::spec(format!("{path}.n"), "is required (samples per grid point)"))?;
    let n = n
        .as_u64()
        .filter(|n| *n >= 1)
        .ok_or_else(|| SweepError::spec(format!("{path}.n"), format!("must be a whole number ≥ 1, got {n}")))?
        as usize;
    let (cap, why) = match method {
        Method::Sobol | Method::Saltelli => (points::MAX_SOBOL, "the length of the scrambled Sobol sequence"),
        _ => (MAX_SAMPLES, "the samples per grid point allowed"),
    };
    if n > cap {
        return spec_err(&format!("{path}.n"), format!("must be ≤ {cap} ({why}), got {n}"));
    }
    if matches!(method, Method::Sobol | Method::Saltelli) && !n.is_power_of_two() {
        return spec_err(
            &format!("{path}.n"),
            format!(
                "must be a power of two for {} (its points are balanced only then), got {n}; use {}",
                method.as_str(),
                n.next_power_of_two()
            ),
        );
    }
    Ok(n)
}

/// `params`: the uncertain parameters with their distributions, in the spec's order.
fn uncertain(m: &Map<String, Value>, swept: &[&str], method: Method) -> Result<Vec<(&'static str, Dist)>, SweepError> {
    let path = PATH;
    let ps =
        m.get("params").and_then(Value::as_object).filter(|p| !p.is_empty()).ok_or_else(|| {
            SweepError::spec(format!("{path}.params"), "must be an object naming at least one parameter")
        })?;
    let mut params = Vec::new();
    for (k, d) in ps {
        let at = format!("{path}.params.{k}");
        let name = param_info(k).map(|i| i.name).ok_or_else(|| {
            SweepError::spec(&at, format!("names an unknown parameter `{k}`; `sweep params` lists them"))
        })?;
        let dist = dist::parse(d).map_err(|e| {
            let (below, msg) = e.split_once(": ").unwrap_or(("", &e));
            SweepError::spec(format!("{at}{below}"), msg)
        })?;
        if swept.contains(&name) && dist.absolute() {
            return spec_err(
                &at,
                format!(
                    "`{name}` is an axis: give its distribution relative to the grid point (normal without mean, uniform or triangular as offset, truncnormal with offset), or drop the axis"
                ),
            );
        }
        params.push((name, dist));
    }
    let dims = params.len();
    let need = if method == Method::Saltelli { 2 * dims } else { dims };
    if matches!(method, Method::Sobol | Method::Saltelli) && need > points::MAX_SOBOL_DIMS {
        return spec_err(
            &format!("{path}.params"),
            format!("need {need} Sobol dimensions, at most {}", points::MAX_SOBOL_DIMS),
        );
    }
    if params.iter().all(|(_, d)| matches!(d, Dist::Choice { .. })) {
        return spec_err(
            &format!("{path}.params"),
            "are all discrete choices, whose samples repeat the same runs: make them an axis instead",
        );
    }
    Ok(params)
}

/// `target_ci` and `n0`: sampling in rounds until p_jump's interval is narrow enough, and the
/// first round's samples (`n` without rounds).
fn in_rounds(m: &Map<String, Value>, n: usize, method: Method) -> Result<(Option<f64>, usize), SweepError> {
    let path = PATH;
    let target_ci = match m.get("target_ci") {
        None => None,
        Some(x) => match x.as_f64() {
            Some(t) if t > 0.0 && t < 0.5 => Some(t),
            _ => return spec_err(&format!("{path}.target_ci"), format!("must be a number in (0, 0.5), got {x}")),
        },
    };
    let n0 = match (target_ci, m.get("n0")) {
        (None, None) => n,
        (None, Some(_)) => {
            return spec_err(&format!("{path}.n0"), "is the first round of target_ci: give target_ci too");
        }
        (Some(t), None) => rounds::default_n0(t).min(n),
        (Some(_), Some(x)) => match x.as_u64() {
            Some(k) if k >= 1 && k as usize <= n && (method != Method::Sobol || k.is_power_of_two()) => k as usize,
            _ => {
                return spec_err(
                    &format!("{path}.n0"),
                    format!("must be a whole number in [1, n = {n}] (a power of two for sobol), got {x}"),
                );
            }
        },
    };
    if target_ci.is_some() && matches!(method, Method::Lhs | Method::Saltelli) {
        return spec_err(
            &format!("{path}.target_ci"),
            format!(
                "needs samples whose every prefix is a sample (random or sobol); {} is balanced only as a whole",
                method.as_str()
            ),
        );
    }
    Ok((target_ci, n0))
}

/// `p0` and `levels`: a subset simulation's conditional probability per level and its most
/// levels (only with `"method": "subset"`).
fn levels(
    m: &Map<String, Value>,
    n: usize,
    method: Method,
    params: &[(&'static str, Dist)],
) -> Result<Option<SubsetLevels>, SweepError> {
    let path = PATH;
    if method != Method::Subset {
        for k in ["p0", "levels"] {
            if m.contains_key(k) {
                return spec_err(
                    &format!("{path}.{k}"),
                    "belongs to subset simulation: give \"method\": \"subset\" too",
                );
            }
        }
        return Ok(None);
    }
    if m.contains_key("target_ci") {
        return spec_err(
            &format!("{path}.target_ci"),
            "is for random and sobol designs; subset simulation states its own interval",
        );
    }
    if let Some((name, _)) = params.iter().find(|(_, d)| matches!(d, Dist::Choice { .. })) {
        return spec_err(
            &format!("{path}.params.{name}"),
            "is a discrete choice; subset simulation moves every parameter continuously: make it an axis",
        );
    }
    let p0 = match m.get("p0") {
        None => SubsetLevels::DEFAULT_P0,
        Some(x) => match x.as_f64() {
            Some(p) if p > 0.0 && p <= 0.5 && ((1.0 / p).round() - 1.0 / p).abs() < 1e-9 && 1.0 / p <= 1000.5 => p,
            _ => {
                return spec_err(
                    &format!("{path}.p0"),
                    format!("must be 1/m for a whole m in [2, 1000] (e.g. 0.1, 0.2, 0.5), got {x}"),
                );
            }
        },
    };
    let per_chain = (1.0 / p0).round() as usize;
    if !n.is_multiple_of(per_chain) || n < 2 * per_chain || n / per_chain >= 1 << 16 {
        return spec_err(
            &format!("{path}.n"),
            format!(
                "must be a multiple of 1/p0 = {per_chain} from {} (at least two chains) to {} for subset simulation, got {n}",
                2 * per_chain,
                ((1 << 16) - 1) * per_chain
            ),
        );
    }
    let levels = match m.get("levels") {
        None => SubsetLevels::DEFAULT_LEVELS,
        Some(x) => match x.as_u64() {
            Some(l) if (1..=40).contains(&l) => l as usize,
            _ => return spec_err(&format!("{path}.levels"), format!("must be a whole number in [1, 40], got {x}")),
        },
    };
    Ok(Some(SubsetLevels { p0, levels }))
}

/// `correlation`: `[[NAME, NAME, ρ], ...]` over the sampled parameters (the other pairs
/// uncorrelated), a positive definite matrix ([`crate::design::copula`]).
fn correlation(
    v: &Value,
    params: &[(&'static str, Dist)],
    method: Method,
) -> Result<crate::design::copula::Copula, SweepError> {
    let path = format!("{PATH}.correlation");
    if method == Method::Saltelli {
        return spec_err(
            &path,
            "cannot be given for saltelli: Sobol indices as estimated here need independent inputs",
        );
    }
    let list = v.as_array().ok_or_else(|| {
        SweepError::spec(&path, format!("must be a list of [name, name, correlation] triples, got {v}"))
    })?;
    let names: Vec<&str> = params.iter().map(|p| p.0).collect();
    let mut pairs: Vec<(usize, usize, f64)> = Vec::new();
    for (i, e) in list.iter().enumerate() {
        let at = format!("{path}[{i}]");
        let t = e
            .as_array()
            .filter(|t| t.len() == 3)
            .ok_or_else(|| SweepError::spec(&at, format!("must be a triple [name, name, correlation], got {e}")))?;
        let dim = |x: &Value| {
            let s = x.as_str().and_then(param_info).map(|p| p.name);
            s.and_then(|s| names.iter().position(|n| *n == s)).ok_or_else(|| {
                SweepError::spec(&at, format!("names {x}, which is not a sampled parameter ({})", names.join(", ")))
            })
        };
        let (a, b) = (dim(&t[0])?, dim(&t[1])?);
        if a == b {
            return spec_err(&at, format!("correlates `{}` with itself", names[a]));
        }
        let rho = t[2]
            .as_f64()
            .filter(|r| r.abs() < 1.0)
            .ok_or_else(|| SweepError::spec(&at, format!("must give a correlation in (-1, 1), got {}", t[2])))?;
        let (a, b) = (a.max(b), a.min(b));
        if pairs.iter().any(|p| (p.0, p.1) == (a, b)) {
            return spec_err(&at, format!("gives the pair `{}`, `{}` a second time", names[b], names[a]));
        }
        pairs.push((a, b, rho));
    }
    crate::design::copula::Copula::new(names.len(), pairs).map_err(|min| {
        SweepError::spec(
            &path,
            format!(
                "is not a correlation matrix: not positive definite (its smallest eigenvalue is {min:.3e}, and it must be > 0); the correlations contradict each other"
            ),
        )
    })
}

/// `replicates`: independent randomizations of a `sobol` or `lhs` design (randomized QMC), each
/// of n/R points (and of n0/R in a first round), a power of two for `sobol`.
fn replicates(m: &Map<String, Value>, n: usize, n0: usize, method: Method) -> Result<usize, SweepError> {
    let path = format!("{PATH}.replicates");
    let Some(x) = m.get("replicates") else { return Ok(1) };
    if !matches!(method, Method::Sobol | Method::Lhs) {
        return spec_err(
            &path,
            format!("randomizes a quasi-random design (sobol or lhs); {} samples need none", method.as_str()),
        );
    }
    let r = x
        .as_u64()
        .filter(|r| (1..=1024).contains(r))
        .ok_or_else(|| SweepError::spec(&path, format!("must be a whole number in [1, 1024], got {x}")))?
        as usize;
    let sobol = method == Method::Sobol;
    if sobol && !r.is_power_of_two() {
        return spec_err(
            &path,
            format!("must be a power of two for sobol (each replicate a power of two of points), got {r}"),
        );
    }
    for (key, k) in [("n", n), ("n0", n0)] {
        if r > 1 && (!k.is_multiple_of(r) || k / r < 2) {
            return spec_err(
                &format!("{PATH}.{key}"),
                format!("must be a multiple of replicates = {r} with at least 2 points in each, got {k}"),
            );
        }
    }
    Ok(r)
}
