//! What the commands tell people: the text of every report, in one place (`main.rs` prints it,
//! the Python package returns it). The JSON outputs are data, and live with their types.

use std::fmt::Write as _;

use wiper_core::PARAMS;

use crate::boundary::BoundaryReport;
use crate::dataset::compact::CompactReport;
use crate::dataset::recover::Recovery;
use crate::dataset::status::{Counts, DatasetStatus};
use crate::execute::RunReport;
use crate::plan::{Plan, describe};
use crate::summary::PointSummary;

/// `sweep params`: every parameter with unit, default and range, in aligned columns.
pub fn params() -> String {
    let rows: Vec<[String; 5]> = PARAMS
        .iter()
        .map(|p| {
            let doc = p.doc.split(" (").next().unwrap_or(p.doc);
            [
                p.name.to_string(),
                p.unit.to_string(),
                wiper_core::params::shown(p.default),
                p.range.to_string(),
                doc.to_string(),
            ]
        })
        .collect();
    let head = ["name", "unit", "default", "range", "meaning"].map(String::from);
    let w: Vec<usize> = (0..4)
        .map(|c| rows.iter().chain(std::iter::once(&head)).map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    let mut s = String::new();
    for r in std::iter::once(&head).chain(&rows) {
        let _ = writeln!(
            s,
            "{:<a$}  {:<b$}  {:>c$}  {:<d$}  {}",
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            a = w[0],
            b = w[1],
            c = w[2],
            d = w[3]
        );
    }
    s
}

/// A duration for people: seconds, minutes, hours or days.
fn duration(secs: f64) -> String {
    match secs {
        s if s < 120.0 => format!("{s:.1} s"),
        s if s < 7200.0 => format!("{:.1} min", s / 60.0),
        s if s < 172_800.0 => format!("{:.1} h", s / 3600.0),
        s => format!("{:.1} days", s / 86_400.0),
    }
}

/// The report of a boundary search.
pub fn boundary(r: &BoundaryReport) -> String {
    let shard = if r.shard.is_split() && r.outer_points == 0 {
        format!(
            " (shard {}: none of the {} outer points; the search has {} block(s) of lines for {} shards: lower boundary.scan_every to share it among more)",
            r.shard, r.outer_total, r.blocks, r.shard.count
        )
    } else if r.shard.is_split() {
        format!(" (shard {}: {} of {} outer points)", r.shard, r.outer_points, r.outer_total)
    } else {
        String::new()
    };
    let mut s = format!(
        "{}: {} transition(s) over {} outer point(s){shard}, {} unresolved; {} runs used ({} reused from {}); a dense grid at the same resolution needs {} runs ({:.1}x more)",
        r.boundary_file.display(),
        r.transitions,
        r.outer_points,
        r.unresolved,
        r.runs_used,
        r.runs_reused,
        r.dataset.display(),
        r.dense_equivalent,
        r.dense_equivalent as f64 / r.runs_used.max(1) as f64
    );
    s += &recovery(&r.recovery);
    if !r.interrupted {
        if r.assembled {
            s += &format!("\nboundary table written: {}", r.boundary_file.display());
        } else {
            // At most ten named: with thousands of shards the list would be the whole output.
            const NAMED: usize = 10;
            let mut w: Vec<String> =
                r.waiting_for.iter().take(NAMED).map(|k| format!("{k}/{}", r.shard.count)).collect();
            if r.waiting_for.len() > NAMED {
                w.push(format!("and {} more", r.waiting_for.len() - NAMED));
            }
            s += &format!(
                "\nthis shard's table part is written; {} is assembled when shard(s) {} finish",
                r.boundary_file.display(),
                w.join(", ")
            );
        }
    }
    s + interrupted_hint(r.interrupted)
}

/// The one-paragraph report of a sweep.
pub fn run(r: &RunReport) -> String {
    let mut s = format!(
        "{}: {} runs in this shard; {} already stored, {} run now ({} jumped, {} failed); {} part file(s) written",
        r.dataset.display(),
        r.planned,
        r.already_done,
        r.ran,
        r.jumped,
        r.failed,
        r.parts
    );
    if r.rounds > 0 {
        s += &format!("; in {} round(s) of sampling", r.rounds);
    }
    if r.stored_elsewhere + r.duplicates_dropped > 0 {
        s += &format!(
            "; other writers stored {} of them meanwhile ({} not started, {} computed twice and dropped)",
            r.stored_elsewhere + r.duplicates_dropped,
            r.stored_elsewhere,
            r.duplicates_dropped
        );
    }
    s += &recovery(&r.recovery);
    s + interrupted_hint(r.interrupted)
}

/// What a recovery did, if anything, as lines of a report.
pub fn recovery(r: &Recovery) -> String {
    let mut s = String::new();
    if r.journals > 0 {
        s += &format!(
            "\nrecovered {} run(s) from {} journal(s) of {} interrupted writer(s) ({} were stored already)",
            r.rows, r.journals, r.writers, r.duplicates
        );
    }
    for note in &r.skipped {
        s += &format!("\nwarning: {note}");
    }
    if r.temps_removed > 0 {
        s += &format!("\nremoved {} temporary file(s) left by interrupted writers", r.temps_removed);
    }
    if r.compactions_completed > 0 {
        s += &format!("\ncompleted {} compaction(s) of an interrupted `sweep compact`", r.compactions_completed);
    }
    s
}

/// The report of `sweep compact` or `sweep merge`.
pub fn compaction(what: &str, r: &CompactReport) -> String {
    let s = format!(
        "{what}: {} part file(s) with {} rows → {} part file(s) with {} rows ({} duplicate rows dropped)",
        r.parts_before, r.rows_before, r.parts_after, r.rows_after, r.duplicates
    );
    let swap = match r.swap {
        Some(d) => format!(
            "\nthe new parts replaced the old in {:.0} µs (readers listing the directory then could see runs twice)",
            d.as_secs_f64() * 1e6
        ),
        None => String::new(),
    };
    let stop = if r.interrupted {
        if what_changes_nothing(r) {
            "\ninterrupted: nothing was changed; run the same command again"
        } else {
            "\ninterrupted: the part files written so far are complete and kept; run the same command again to finish"
        }
    } else {
        ""
    };
    s + &swap + &recovery(&r.recovery) + stop
}

/// Whether an interrupted compaction or merge left the dataset as it was.
fn what_changes_nothing(r: &CompactReport) -> bool {
    r.parts_after == 0 || r.rows_after == 0
}

/// The line that tells an interrupted user how to finish.
fn interrupted_hint(interrupted: bool) -> &'static str {
    if interrupted {
        "\ninterrupted: the runs so far are stored; run the same command with --resume to finish"
    } else {
        ""
    }
}

/// The report of `sweep status`.
pub fn status(s: &DatasetStatus) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{}: {} part file(s), {} rows", s.dir.display(), s.parts, s.rows);
    for u in &s.unverified {
        let _ = writeln!(o, "NOT VERIFIED: {u}");
    }
    if s.compactions_completed > 0 {
        let _ = writeln!(
            o,
            "completed {} compaction(s) killed while swapping their parts (until now readers could see runs twice)",
            s.compactions_completed
        );
    }
    for c in &s.compactions_pending {
        let _ = writeln!(
            o,
            "INTERRUPTED COMPACTION, not completed: {c}; any sweep command with write access to the dataset completes it"
        );
    }
    for p in &s.plans {
        let _ = writeln!(
            o,
            "plan `{}` (spec {}, {} runs, {} shard{}):",
            p.name,
            p.spec_hash,
            p.total.expected,
            p.shards,
            plural(p.shards)
        );
        if p.shards > 1 {
            // Every shard of a few; of many, those with runs missing.
            let few = p.shards <= 32;
            let mut quiet = 0;
            for (k, c) in p.per_shard.iter().enumerate() {
                if few || c.missing > 0 {
                    let _ = writeln!(o, "  shard {}/{}: {}", k + 1, p.shards, counts(c));
                } else {
                    quiet += 1;
                }
            }
            if quiet > 0 {
                let _ = writeln!(o, "  ({quiet} other shards complete)");
            }
        }
        let _ = writeln!(o, "  total: {}", counts(&p.total));
    }
    if s.plans.len() > 1 {
        let _ = writeln!(o, "all plans: {}", counts(&s.total));
    }
    if s.other_runs > 0 {
        let _ =
            writeln!(o, "boundary-search runs (in no grid plan): {} stored, {} failed", s.other_runs, s.other_failed);
    }
    for b in &s.boundaries {
        let _ = writeln!(
            o,
            "boundary `{}`: {} of {} shard table(s) written{}",
            b.name,
            b.shards_done.len(),
            b.shards,
            if b.assembled { "; boundary.parquet assembled" } else { "; boundary.parquet not assembled yet" }
        );
    }
    if s.duplicated_runs > 0 {
        let _ = writeln!(
            o,
            "DUPLICATED: {} run(s) stored more than once ({} surplus rows); `sweep compact` removes them",
            s.duplicated_runs, s.duplicate_rows
        );
    }
    for w in &s.live {
        let _ = writeln!(
            o,
            "live writer: sweep {} `{}` shard {} (pid {} on {}), {} run(s) journalled",
            w.info.command, w.info.spec, w.info.shard, w.info.pid, w.info.host, w.journal_rows
        );
    }
    if s.dead_journals > 0 {
        let _ = writeln!(
            o,
            "{} journal(s) of interrupted writers hold {} run(s): run the sweep again with --resume to recover them",
            s.dead_journals, s.dead_journal_rows
        );
    }
    let verdict = if s.complete() {
        "complete".to_string()
    } else {
        let mut why = Vec::new();
        if s.total.missing > 0 {
            why.push(format!("{} run(s) missing", s.total.missing));
        }
        if s.duplicated_runs > 0 {
            why.push(format!("{} run(s) duplicated", s.duplicated_runs));
        }
        if !s.compactions_pending.is_empty() {
            why.push("an interrupted compaction".into());
        }
        if !s.live.is_empty() {
            why.push(format!("{} writer(s) still running", s.live.len()));
        }
        if s.dead_journals > 0 {
            why.push("journals to recover".into());
        }
        if s.boundaries.iter().any(|b| !b.assembled) {
            why.push("a boundary table not assembled".into());
        }
        format!("incomplete ({})", why.join(", "))
    };
    let _ = writeln!(o, "status: {verdict}");
    o
}

fn counts(c: &Counts) -> String {
    format!("{} expected, {} stored, {} missing, {} failed", c.expected, c.stored, c.missing, c.failed)
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.4}"))
}

/// The summary as text: one line per grid point, then the indices of Saltelli designs.
pub fn summary(points: &[PointSummary]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<16} {:<28} {:>6} {:>6} {:>6} {:>7}  {:<17} {:>10}",
        "plan", "grid point", "n", "jumps", "failed", "p_jump", "95% interval", "t_jump q50"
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
            "{:<16} {:<28} {:>6} {:>6} {:>6} {:>7}  [{:.4}, {:.4}]  {:>10}{}",
            label(p),
            at,
            p.n,
            p.jumps,
            p.failed,
            fmt_opt(p.p_jump),
            p.ci_low,
            p.ci_high,
            fmt_opt(p.t_jump[1]),
            if p.missing > 0 { format!("  ({} not run yet)", p.missing) } else { String::new() }
        );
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

/// A plan's time estimate: seconds per run, timed on `samples` runs, on `threads` threads.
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
        let per = if d.method == crate::design::Method::Saltelli {
            format!("{} base points × {} rows (A, AB_1..AB_{}, B)", d.n, d.params.len() + 2, d.params.len())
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
        if let Some(t) = d.target_ci {
            let _ = writeln!(
                s,
                "  in rounds: {} samples per grid point, doubled while p_jump's 95% interval is wider than ±{t} (the {} runs above are the most)",
                d.n0, plan.len
            );
        }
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
