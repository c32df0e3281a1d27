//! Sampled designs: the `sample` section of a spec. At every point of the outer grid (the spec's
//! axes, or its base alone) the design draws `n` samples of the uncertain parameters, each from
//! its distribution ([`dist`]) at a point of the unit cube ([`points`]). Sample j at grid point g
//! is run `g · rows + j` of the plan; its values depend on (seed, j, dimension) and the grid
//! point only, so the plan is as deterministic and shardable as a grid.

pub mod dist;
pub mod points;
pub mod rounds;

use serde_json::Value;
use wiper_core::{Params, param_info};

pub use dist::Dist;
pub use points::Method;

use crate::error::SweepError;

/// The most samples per grid point for `random` and `lhs`.
pub const MAX_SAMPLES: usize = 1 << 24;

/// A parsed `sample` section.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    /// Samples per grid point (for `saltelli`, base points: n·(d+2) runs).
    pub n: usize,
    pub method: Method,
    pub seed: u64,
    /// The uncertain parameters in the spec's order (dimension k is the k-th).
    pub params: Vec<(&'static str, Dist)>,
    /// Sample in rounds until p_jump's interval is at most this half-width ([`rounds`]).
    pub target_ci: Option<f64>,
    /// The first round's samples (with `target_ci`; otherwise `n`).
    pub n0: usize,
}

impl Design {
    /// Runs per grid point.
    pub fn rows(&self) -> usize {
        points::rows(self.method, self.n, self.params.len())
    }

    /// Its rounds, when it samples in rounds (`target_ci`).
    pub fn rounds(&self) -> Option<rounds::Rounds> {
        self.target_ci.map(|target_ci| rounds::Rounds { n0: self.n0, n: self.n, target_ci })
    }

    /// Sets the uncertain parameters of `p` (a grid point) to those of design row `j`.
    pub fn apply(&self, p: &mut Params, j: usize) {
        let dims = self.params.len();
        for (d, (name, dist)) in self.params.iter().enumerate() {
            let info = param_info(name).expect("checked name");
            let u = points::coordinate(self.method, self.seed, self.n, dims, j, d);
            let x = dist.quantile(u, info.get(p), &info.range);
            p.set(name, x).expect("checked name");
        }
    }

    /// Whether every distribution fits its parameter's range at grid point `p`; the error names
    /// the path and the grid point (`at`).
    pub fn check_at(&self, p: &Params, at: &str) -> Result<(), SweepError> {
        for (name, dist) in &self.params {
            let info = param_info(name).expect("checked name");
            if let Some(why) = dist.misfit(info.get(p), &info.range) {
                return Err(SweepError::spec(format!("sample.params.{name}"), format!("{why} (at {at})")));
            }
        }
        Ok(())
    }
}

fn spec_err<T>(path: &str, msg: impl Into<String>) -> Result<T, SweepError> {
    Err(SweepError::spec(path, msg))
}

/// Parses the `sample` section; `swept` names the spec's axes, on which only distributions
/// centred on the grid point are allowed.
pub fn parse(v: &Value, swept: &[&str]) -> Result<Design, SweepError> {
    let path = "sample";
    let m = v.as_object().ok_or_else(|| SweepError::spec(path, format!("must be an object, got {v}")))?;
    for k in m.keys() {
        if !["n", "method", "seed", "params", "target_ci", "n0"].contains(&k.as_str()) {
            return spec_err(
                &format!("{path}.{k}"),
                "is not a known key (allowed: n, method, seed, params, target_ci, n0)",
            );
        }
    }
    let method = match m.get("method") {
        None => Method::Sobol,
        Some(x) => x.as_str().and_then(Method::parse).ok_or_else(|| {
            let names: Vec<&str> = Method::ALL.iter().map(|m| m.as_str()).collect();
            SweepError::spec(format!("{path}.method"), format!("must be one of {}, got {x}", names.join(", ")))
        })?,
    };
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
    let seed = match m.get("seed") {
        None => 0,
        Some(x) => x.as_u64().filter(|s| *s <= u32::MAX as u64).ok_or_else(|| {
            SweepError::spec(format!("{path}.seed"), format!("must be a whole number in [0, {}], got {x}", u32::MAX))
        })?,
    };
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
    Ok(Design { n, method, seed, params, target_ci, n0 })
}
