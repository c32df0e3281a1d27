//! `sweep summary --json`: the summary as a list of objects, one per grid point.

use serde_json::{Value as Json, json};

use super::point::PointSummary;
use crate::design::Method;

/// Quantiles as `{q05, q50, q95}` and their intervals as `{q05_ci: [low, high], …}`.
fn q_json(q: &[super::point::Quantile]) -> Json {
    let mut o = serde_json::Map::new();
    for (name, v) in ["q05", "q50", "q95"].iter().zip(q) {
        o.insert(name.to_string(), json!(v.value));
        o.insert(format!("{name}_ci"), json!([v.low, v.high]));
    }
    Json::Object(o)
}

fn finite(x: f64) -> Json {
    if x.is_finite() { json!(x) } else { Json::Null }
}

/// The summary as JSON: a list of objects, one per grid point.
pub fn to_json(points: &[PointSummary]) -> Json {
    Json::Array(
        points
            .iter()
            .map(|s| {
                let mut o = json!({
                    "plan": s.plan,
                    "spec_hash": s.spec_hash,
                    "grid_point": s.grid_point,
                    "point": s.point.iter().map(|(n, v)| (n.to_string(), json!(v))).collect::<serde_json::Map<_, _>>(),
                    "method": s.method.as_str(),
                    "n": s.n, "missing": s.missing, "failed": s.failed, "jumps": s.jumps,
                    "p_jump": s.p_jump, "ci_low": s.ci_low, "ci_high": s.ci_high,
                    "t_jump": q_json(&s.t_jump), "jump_margin": q_json(&s.jump_margin), "n_min": q_json(&s.n_min),
                });
                if let Some(stopped) = s.stopped {
                    o["stopped"] = json!(stopped);
                }
                if let Some(e) = &s.subset {
                    o["cov"] = finite(e.cov);
                    o["levels"] = e
                        .levels
                        .iter()
                        .map(|l| json!({"threshold": l.threshold, "p": l.p, "cov": finite(l.cov), "gamma": l.gamma, "failed": l.failed}))
                        .collect();
                    if let Some(dp) = &e.design_point {
                        let per = |f: fn(&super::point::DesignCoordinate) -> f64| {
                            s.design_point.iter().map(|c| (c.param.to_string(), json!(f(c)))).collect::<serde_json::Map<_, _>>()
                        };
                        o["design_point"] = json!({"beta": dp.beta, "runs": dp.runs,
                            "params": per(|c| c.value), "z": per(|c| c.z), "importance": per(|c| c.importance)});
                    }
                    if let Some(is) = &e.importance {
                        o["importance_sampling"] = json!({"p_jump": is.p, "ci_low": is.ci_low, "ci_high": is.ci_high,
                            "cov": finite(is.cov), "runs": is.runs, "failed": is.failed});
                    }
                }
                if let Some(k) = &s.kriging {
                    o["cov"] = finite(k.cov);
                    o["surrogate"] = json!({"population": k.population, "directions": k.directions, "batches": k.rounds,
                        "surrogate_low": k.surrogate_low, "surrogate_high": k.surrogate_high, "converged": k.converged,
                        "nominal_jumps": k.nominal_jumps, "found": k.found, "length_scales": k.length});
                    if let Some(dp) = &k.design_point {
                        let per = |f: fn(&super::point::DesignCoordinate) -> f64| {
                            s.design_point.iter().map(|c| (c.param.to_string(), json!(f(c)))).collect::<serde_json::Map<_, _>>()
                        };
                        o["design_point"] = json!({"beta": dp.beta, "runs": dp.runs,
                            "params": per(|c| c.value), "z": per(|c| c.z), "importance": per(|c| c.importance)});
                    }
                }
                if s.method == Method::Saltelli {
                    o["sobol_n"] = json!(s.sobol_n);
                    o["sobol"] = s
                        .sobol
                        .iter()
                        .map(|(out, ps)| {
                            let per = ps
                                .iter()
                                .map(|(n, i)| {
                                    (n.to_string(), json!({"S1": finite(i.first), "S1_conf": finite(i.first_conf), "ST": finite(i.total), "ST_conf": finite(i.total_conf)}))
                                })
                                .collect::<serde_json::Map<_, _>>();
                            (out.clone(), Json::Object(per))
                        })
                        .collect::<serde_json::Map<_, _>>()
                        .into();
                }
                o
            })
            .collect(),
    )
}
