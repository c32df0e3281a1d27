//! One finished run as a typed row: what every column reads and writes.

use wiper_core::{AfterJump, Params, SolverOptions, Summary};

use crate::id::RunId;

/// One finished run. Two rows are equal when their stored columns are ([`RunRow::seconds`] is
/// not one).
#[derive(Clone, Debug)]
pub struct RunRow {
    /// Stable id: a hash of the run's parameters, solver options, span and results version.
    pub run_id: RunId,
    /// Position of the run in its plan.
    pub index: u64,
    pub params: Params,
    pub options: SolverOptions,
    /// What the run did after a lift-off (part of its span).
    pub after_jump: AfterJump,
    pub summary: Summary,
    /// Wall time of the computation, s, where this process computed the run: kept in the part's
    /// timing metadata (`sweep report`), never in a column, so that the results stay the same
    /// whatever the machine.
    pub seconds: Option<f64>,
}

impl PartialEq for RunRow {
    fn eq(&self, o: &RunRow) -> bool {
        (self.run_id, self.index, &self.params, &self.options, self.after_jump, &self.summary)
            == (o.run_id, o.index, &o.params, &o.options, o.after_jump, &o.summary)
    }
}

impl RunRow {
    /// A row with defaults everywhere, to be filled column by column.
    pub fn blank() -> RunRow {
        RunRow {
            run_id: RunId::default(),
            index: 0,
            params: Params::table1(),
            options: SolverOptions::default(),
            after_jump: AfterJump::Stop,
            summary: Summary::new(0.0),
            seconds: None,
        }
    }
}
