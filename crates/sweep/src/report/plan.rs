//! The text of `sweep plan`: run count, axes, first runs and the time estimate.

use std::fmt::Write as _;

use crate::plan::{Plan, describe};

/// A duration for people: seconds, minutes, hours or days.
fn duration(secs: f64) -> String {
    match secs {
        s if s < 120.0 => format!("{s:.1} s"),
        s if s < 7200.0 => format!("{:.1} min", s / 60.0),
        s if s < 172_800.0 => format!("{:.1} h", s / 3600.0),
        s => format!("{:.1} days", s / 86_400.0),
    }
}

/// A plan's time estimate: seconds per run on one of `threads` threads running beside each
/// other, timed on `samples` runs.
pub struct Estimate {
    pub per_run: f64,
    pub threads: usize,
    pub samples: usize,
}

/// The report of `sweep plan`: run count, axes, first runs and the time estimate.
pub fn plan(plan: &Plan, e: &Estimate) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "sweep `{}`: {} run{}", plan.spec.name, plan.len, if plan.len == 1 { "" } else { "s" });
    if plan.spec.sample.is_some() && plan.distinct() < plan.len {
        let _ =
            writeln!(s, "  {} distinct: the samples draw some runs more than once (each runs once)", plan.distinct());
    }
    if !plan.spec.description.is_empty() {
        let _ = writeln!(s, "  {}", plan.spec.description);
    }
    // Off rigid glass, the contact and the values of the lip's parameters that act and no
    // axis or sample varies.
    let (base, continued) = (&plan.spec.base, plan.spec.span.after_jump == wiper_core::AfterJump::Continue);
    let varied = |n: &str| {
        plan.dims.iter().any(|d| d.names.contains(&n))
            || plan.spec.sample.as_ref().is_some_and(|d| d.params.iter().any(|(p, _)| *p == n))
    };
    if base.contact != wiper_core::ContactLaw::Rigid {
        let lip: Vec<String> = crate::id::CONTACT_PARAMS
            .iter()
            .filter(|n| base.acts(n, continued) && !varied(n))
            .map(|n| format!("{n} = {}", base.get(n).expect("a parameter")))
            .collect();
        let lip = if lip.is_empty() { String::new() } else { format!(" ({})", lip.join(", ")) };
        let _ = writeln!(s, "  contact {}{lip}", base.contact.as_str());
    }
    for d in &plan.dims {
        for (n, v) in d.names.iter().zip(&d.values) {
            let shown: Vec<String> = v.iter().take(8).map(|x| format!("{x}")).collect();
            let more = if v.len() > 8 { format!(", … ({} values)", v.len()) } else { String::new() };
            let zipped =
                if d.names.len() > 1 { format!(" (zipped with {})", d.names.join(", ")) } else { String::new() };
            let _ = writeln!(s, "  axis {n}: [{}{more}]{zipped}", shown.join(", "));
        }
    }
    if let Some(d) = &plan.spec.sample {
        sample_lines(&mut s, plan, d);
    }
    for r in (0..plan.len.min(5)).map(|i| plan.run(i)) {
        let what = match &plan.spec.sample {
            None => describe(&r.params, &plan.dims),
            Some(d) => {
                let vals: Vec<String> =
                    d.params.iter().map(|(n, _)| format!("{n}={:.6}", r.params.get(n).expect("a parameter"))).collect();
                format!(
                    "grid point {} sample {}: {}",
                    r.index as usize / plan.per_point,
                    r.index as usize % plan.per_point,
                    vals.join(", ")
                )
            }
        };
        let _ = writeln!(s, "  run {:>5} {}  t_end = {:.4} s  id {}", r.index, what, r.span.t_end, r.run_id);
    }
    if plan.len > 5 {
        let _ = writeln!(s, "  …");
    }
    let (per_run, threads, n) = (e.per_run, e.threads, plan.len);
    let _ = writeln!(
        s,
        "estimate: {} on {threads} thread(s) ({:.1} ms per run, timed on {} sample run(s))",
        duration(per_run * n as f64 / threads as f64),
        per_run * 1e3,
        e.samples
    );
    s
}

/// The lines of `sweep plan` that describe a sampled design `d`.
fn sample_lines(s: &mut String, plan: &Plan, d: &crate::design::Design) {
    let per = if d.method == crate::design::Method::Saltelli {
        format!("{} base points × {} rows (A, AB_1..AB_{}, B)", d.n, d.params.len() + 2, d.params.len())
    } else if d.subset.is_some() {
        format!("{} samples per level", d.n)
    } else if d.kriging.is_some() {
        format!("the nominal and {} directions' ends", d.n)
    } else {
        format!("{} points", d.n)
    };
    let names: Vec<&str> = d.params.iter().map(|p| p.0).collect();
    let _ = writeln!(
        s,
        "  sample: {per} of `{}` (seed {}) at each of {} grid point(s), over {}",
        d.method.as_str(),
        d.seed,
        plan.len / plan.per_point,
        names.join(", ")
    );
    if d.replicates > 1 {
        let _ = writeln!(
            s,
            "  in {} independent randomizations of {} points each: p_jump's interval from their spread (randomized QMC)",
            d.replicates,
            d.n / d.replicates
        );
    }
    if let Some(c) = &d.correlation {
        let pairs: Vec<String> =
            c.pairs.iter().map(|&(a, b, r)| format!("{}–{} {r}", d.params[b].0, d.params[a].0)).collect();
        let _ = writeln!(s, "  correlated (a Gaussian copula on the normal scores): {}", pairs.join(", "));
    }
    if let Some(sub) = d.subset() {
        let more = sub.n - sub.chains();
        let k = sub.levels.min(4);
        let rays = (sub.dims + 1).min(crate::design::design_point::MAX_RAYS);
        let _ = writeln!(
            s,
            "  subset simulation: conditional probability {} per level, up to {} levels: {} runs per grid point where p_jump ≥ {}, about {} more per level below (p_jump ≈ {:.0e} takes {}), at most {} for the levels; then, where a level holds a jump, the design point (about {} runs) and importance sampling about it ({} runs). Each level's runs follow from the stored runs of the last: the runs below, and the estimate, are level 0's",
            sub.p0,
            sub.levels,
            sub.n,
            sub.p0,
            more,
            sub.p0.powi(k as i32),
            sub.n + (k - 1) * more,
            sub.n + (sub.levels - 1) * more,
            2 + (rays + 1) * 13,
            sub.n
        );
    }
    if let Some(k) = d.kriging() {
        let _ = writeln!(
            s,
            "  surrogate (directional simulation): the nominal and {} directions, each bisected for the jump along its ray to {} sd ({} runs where it jumps within {} sd, 1 where not); then batches of {} directions where a Gaussian process of the boundary's distance over {} directions is least sure, until its bounds are within {} of the estimate or {} runs per grid point. Each batch follows from the stored runs: the runs below, and the estimate, are the first round's",
            k.n,
            1e-3,
            crate::design::kriging::STEPS + 1,
            crate::design::kriging::R_MAX,
            k.batch,
            k.population,
            crate::design::kriging::SURE,
            k.max_runs
        );
    }
    if let Some(t) = d.target_ci {
        let _ = writeln!(
            s,
            "  in rounds: {} samples per grid point, doubled while p_jump's 95% interval is wider than ±{t} (the {} runs above are the most)",
            d.n0, plan.len
        );
    }
}
