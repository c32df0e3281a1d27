//! What `sweep run` did: its report.

use std::path::PathBuf;

use crate::dataset::recover::Recovery;

/// What a sweep did.
#[derive(Clone, Debug, Default)]
pub struct RunReport {
    pub dataset: PathBuf,
    /// Runs of this shard in the plan.
    pub planned: usize,
    /// Of those, already stored when this invocation started (recovered ones included).
    pub already_done: usize,
    /// What recovering the journals of dead writers gave.
    pub recovery: Recovery,
    pub ran: usize,
    /// Runs not started because another writer stored them meanwhile.
    pub stored_elsewhere: usize,
    /// Runs computed here but committed first by another writer (dropped).
    pub duplicates_dropped: usize,
    pub jumped: usize,
    pub failed: usize,
    pub parts: usize,
    pub interrupted: bool,
    /// Rounds run (a sampled plan with `target_ci`; 0 otherwise).
    pub rounds: usize,
}

impl RunReport {
    /// Adds what a further round of the same shard did.
    pub(super) fn absorb(&mut self, r: RunReport, first: bool) {
        if first {
            self.recovery = r.recovery;
        }
        self.planned += r.planned;
        self.already_done += r.already_done;
        self.ran += r.ran;
        self.stored_elsewhere += r.stored_elsewhere;
        self.duplicates_dropped += r.duplicates_dropped;
        self.jumped += r.jumped;
        self.failed += r.failed;
        self.parts += r.parts;
        self.interrupted |= r.interrupted;
        self.rounds += 1;
    }
}
