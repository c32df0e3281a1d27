//! The reports of the commands that write a dataset: `sweep run`, `sweep boundary`, `sweep
//! compact` and `sweep merge`, each with what recovering interrupted writers did.

use crate::boundary::BoundaryReport;
use crate::dataset::compact::CompactReport;
use crate::dataset::recover::Recovery;
use crate::execute::RunReport;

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
    for (name, why) in &r.set_aside {
        s += &format!(
            "\nset aside {name} ({why}) in runs.state/set-aside/: its runs are no longer stored, and the plans that hold them compute them again when they run (this one now)"
        );
    }
    if r.temps_removed > 0 {
        s += &format!("\nremoved {} temporary file(s) left by interrupted writers", r.temps_removed);
    }
    if r.compactions_completed > 0 {
        s += &format!("\ncompleted {} compaction(s) of an interrupted `sweep compact`", r.compactions_completed);
    }
    if r.locks_removed > 0 {
        s += &format!("\nremoved {} lock file(s) of dead writers", r.locks_removed);
    }
    if r.claims_removed > 0 {
        s += &format!("\nremoved {} claims file(s) of dead writers", r.claims_removed);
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
        Some(s) if s.exchanged => format!(
            "\nthe new parts replaced the old in one exchange of directories ({:.0} µs; no reader could see a run twice)",
            s.took.as_secs_f64() * 1e6
        ),
        Some(s) => format!(
            "\nthe new parts replaced the old in {:.0} µs, one by one (the runs directory cannot exchange directories here: a link, a directory in it, in use, or a filesystem without the call; readers listing it then could see runs twice)",
            s.took.as_secs_f64() * 1e6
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
    let sealed = if r.sealed_now {
        "\nevery part now carries a seal of its bytes: the dataset, begun before seals, refuses an unsealed part from now on"
    } else {
        ""
    };
    s + &swap + sealed + &recovery(&r.recovery) + stop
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
