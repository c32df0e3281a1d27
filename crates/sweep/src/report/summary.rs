//! The text of `sweep summary`.

use std::fmt::Write as _;

use crate::summary::PointSummary;

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("-".into(), fmt_p)
}

/// Four decimals, or three digits in scientific notation below 1e-3 (a rare event's estimate).
fn fmt_p(v: f64) -> String {
    if v != 0.0 && v.abs() < 1e-3 { format!("{v:.2e}") } else { format!("{v:.4}") }
}

/// The summary as text: one line per grid point, then the indices of Saltelli designs.
pub fn summary(points: &[PointSummary]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<16} {:<28} {:>6} {:>6} {:>6} {:>8}  {:<19} {:>10}  {:<19}",
        "plan", "grid point", "n", "jumps", "failed", "p_jump", "95% interval", "t_jump q50", "its 95% interval"
    );
    // Plans of one name (a spec changed and run again) are told apart by their spec's hash.
    let label = |p: &PointSummary| {
        let shared = points.iter().any(|q| q.plan == p.plan && q.spec_hash != p.spec_hash);
        if shared { format!("{}@{}", p.plan, p.spec_hash) } else { p.plan.clone() }
    };
    for p in points {
        let at = if p.point.is_empty() {
            "base".to_string()
        } else {
            p.point.iter().map(|(n, v)| format!("{n}={v}")).collect::<Vec<_>>().join(" ")
        };
        let _ = writeln!(
            s,
            "{:<16} {:<28} {:>6} {:>6} {:>6} {:>8}  {:<19} {:>10}  {:<19}{}",
            label(p),
            at,
            p.n,
            p.jumps,
            p.failed,
            fmt_opt(p.p_jump),
            format!("[{}, {}]", fmt_p(p.ci_low), fmt_p(p.ci_high)),
            fmt_opt(p.t_jump[1].value),
            match (p.t_jump[1].value, p.t_jump[1].low, p.t_jump[1].high) {
                (None, ..) => String::new(),
                (_, lo, hi) => format!("[{}, {}]", fmt_opt(lo), fmt_opt(hi)),
            },
            if p.missing > 0 { format!("  ({} not run yet)", p.missing) } else { String::new() }
        );
    }
    if points.iter().any(|p| p.failed > 0 && p.subset.is_none() && p.kriging.is_none()) {
        let _ = writeln!(
            s,
            "(failed runs are not in p_jump; its interval counts them as no jump at its lower end and as jumps at its upper end)"
        );
    }
    for p in points {
        subset_lines(&mut s, p, &label(p));
        kriging_lines(&mut s, p, &label(p));
    }
    for p in points.iter().filter(|p| !p.sobol.is_empty()) {
        let _ = writeln!(
            s,
            "\nSobol indices, {} grid point {} ({} base points, ± 95% bootstrap):",
            label(p),
            p.grid_point,
            p.sobol_n
        );
        for (out, ps) in &p.sobol {
            let _ = writeln!(s, "  {out}:");
            for (n, i) in ps {
                if i.first.is_nan() {
                    let _ = writeln!(s, "    {n:<14} (the output does not vary: no indices)");
                    continue;
                }
                let _ = writeln!(
                    s,
                    "    {n:<14} S1 {:>7.4} ± {:.4}   ST {:>7.4} ± {:.4}",
                    i.first, i.first_conf, i.total, i.total_conf
                );
            }
        }
    }
    s
}

/// A surrogate's estimate (directional simulation).
fn kriging_lines(s: &mut String, p: &PointSummary, label: &str) {
    let Some(k) = &p.kriging else { return };
    if k.nominal_jumps {
        let _ = writeln!(s, "\nSurrogate, {label} grid point {}: the nominal itself jumps (p_jump 1)", p.grid_point);
        return;
    }
    let _ = writeln!(
        s,
        "\nSurrogate (directional simulation), {label} grid point {}: p_jump {} in [{}, {}] (cov {} over {} directions), {} runs along {} directions in {} batch(es) after the first{}",
        p.grid_point,
        fmt_p(k.p),
        fmt_p(k.ci_low),
        fmt_p(k.ci_high),
        if k.cov.is_finite() { format!("{:.2}", k.cov) } else { "-".into() },
        k.population,
        k.runs,
        k.directions,
        k.rounds,
        if k.failed > 0 { format!(", {} failed (counted both ways)", k.failed) } else { String::new() }
    );
    if !k.found {
        let _ = writeln!(
            s,
            "  no direction found a jump within 8 sd: the upper end bounds the share of directions that could"
        );
    }
    if let Some(dp) = &k.design_point {
        let _ = writeln!(
            s,
            "  the most likely way to jump among the directions run: β ≤ {:.3} (Φ(−β) = {}), no runs of its own:",
            dp.beta,
            fmt_p(crate::design::subset::unit(-dp.beta))
        );
        for c in &p.design_point {
            let _ = writeln!(s, "    {:<14} {:>12.6}   z {:>+7.3}   α² {:.3}", c.param, c.value, c.z, c.importance);
        }
    }
    let lengths: Vec<String> = k.length.iter().map(|l| format!("{l:.3}")).collect();
    let _ = writeln!(
        s,
        "  the surrogate's bounds [{}, {}]{}; length scales {}",
        fmt_p(k.surrogate_low),
        fmt_p(k.surrogate_high),
        if k.converged {
            format!(" (within {} of the estimate)", crate::design::kriging::SURE)
        } else {
            " (not sure: stopped at max_runs)".to_string()
        },
        if lengths.is_empty() { "-".into() } else { lengths.join(", ") }
    );
}

/// A subset simulation's estimate, design point and importance-sampling estimate.
fn subset_lines(s: &mut String, p: &PointSummary, label: &str) {
    let Some(e) = &p.subset else { return };
    let _ = writeln!(
        s,
        "\nSubset simulation, {label} grid point {}: p_jump {} in [{}, {}] (cov {}), {} level(s), {} runs",
        p.grid_point,
        fmt_p(e.p),
        fmt_p(e.ci_low),
        fmt_p(e.ci_high),
        if e.cov.is_finite() { format!("{:.2}", e.cov) } else { "-: no jump in the last level".into() },
        e.levels.len(),
        p.n
    );
    if let Some(dp) = e.design_point.as_ref().filter(|dp| dp.beta == 0.0) {
        let _ = writeln!(s, "  the nominal itself jumps (β = 0, {} run to see it)", dp.runs);
    } else if let Some(dp) = &e.design_point {
        let _ = writeln!(
            s,
            "  the most likely way to jump: β = {:.3} (Φ(−β) = {}), {} runs to find it:",
            dp.beta,
            fmt_p(crate::design::subset::unit(-dp.beta)),
            dp.runs
        );
        for c in &p.design_point {
            let _ = writeln!(s, "    {:<14} {:>12.6}   z {:>+7.3}   α² {:.3}", c.param, c.value, c.z, c.importance);
        }
    }
    if let Some(is) = &e.importance {
        let _ = writeln!(
            s,
            "  importance sampling about it: p_jump {} in [{}, {}] (cov {:.2}, {} runs)",
            fmt_p(is.p),
            fmt_p(is.ci_low),
            fmt_p(is.ci_high),
            is.cov,
            is.runs
        );
    }
}
