//! The text of `sweep status`.

use std::fmt::Write as _;

use crate::dataset::status::{Counts, DatasetStatus, PlanStatus};

/// The report of `sweep status`.
pub fn status(s: &DatasetStatus) -> String {
    let mut o = String::new();
    state(&mut o, s);
    for p in &s.plans {
        plan(&mut o, p);
    }
    if s.plans.len() > 1 {
        let _ = writeln!(o, "all plans: {}", counts(&s.total));
    }
    others(&mut o, s);
    let _ = writeln!(o, "status: {}", verdict(s));
    o
}

/// The dataset's parts and rows, and anything about them that is not as it should be.
fn state(o: &mut String, s: &DatasetStatus) {
    let _ = writeln!(o, "{}: {} part file(s), {} rows", s.dir.display(), s.parts, s.rows);
    for u in &s.unverified {
        let _ = writeln!(o, "NOT VERIFIED: {u}");
    }
    if s.temp_files + s.dead_locks + s.dead_claims > 0 {
        let files = match s.dead_claims {
            0 => format!("{} temporary file(s) and {} lock file(s)", s.temp_files, s.dead_locks),
            c => format!("{} temporary file(s), {} lock file(s) and {c} claims file(s)", s.temp_files, s.dead_locks),
        };
        let _ = writeln!(
            o,
            "left by killed commands in runs.state/: {files} of dead writers (the next `sweep` command that writes the dataset removes them)"
        );
    }
    if !s.set_aside.is_empty() {
        let _ = writeln!(
            o,
            "{} part(s) set aside by a resumed writer (they failed verification; not read, their runs computed again): {} in runs.state/set-aside/",
            s.set_aside.len(),
            s.set_aside.join(", ")
        );
    }
    if s.compactions_completed > 0 {
        let _ = writeln!(o, "completed {} compaction(s) killed after their commit", s.compactions_completed);
    }
    for c in &s.compactions_pending {
        let _ = writeln!(
            o,
            "INTERRUPTED COMPACTION, not completed: {c}; any sweep command with write access to the dataset completes it"
        );
    }
}

/// A plan's counts, per shard (of a few shards every one, of many those with runs missing) and
/// in total.
fn plan(o: &mut String, p: &PlanStatus) {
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

/// The runs of no plan, the boundary tables, duplicated runs, live writers and journals left.
fn others(o: &mut String, s: &DatasetStatus) {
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
}

/// `complete`, or `incomplete` and why.
fn verdict(s: &DatasetStatus) -> String {
    if !s.unverified.is_empty() {
        format!(
            "not verified: {} file(s) fail verification (their runs do not count; `--resume` of the plan's command sets a failing part aside and computes its runs again; a file that is no part: move it out)",
            s.unverified.len()
        )
    } else if s.complete() {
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
    }
}

fn counts(c: &Counts) -> String {
    format!("{} expected, {} stored, {} missing, {} failed", c.expected, c.stored, c.missing, c.failed)
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}
