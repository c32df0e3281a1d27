//! One line of a boundary search: its place in the outer grid, its search, and the rows it
//! gives the boundary table.

use wiper_core::{Params, Status};

use crate::bisect::{Outcome, Search, Transition};
use crate::columns::RunRow;

/// What a search needs to know of a run.
#[derive(Clone, Copy, Debug)]
pub(super) struct SearchRun {
    pub(super) outcome: Outcome,
    pub(super) t_jump: Option<f64>,
    pub(super) y_jump: Option<f64>,
    pub(super) dir_jump: Option<i8>,
    pub(super) amplitude: f64,
}

impl SearchRun {
    pub(super) fn of(r: &RunRow) -> SearchRun {
        let outcome = match r.summary.status {
            Status::Jumped => Outcome::Jump,
            Status::NoJump => Outcome::NoJump,
            Status::Failed => Outcome::Failed,
        };
        SearchRun {
            outcome,
            t_jump: r.summary.t_jump,
            y_jump: r.summary.y_jump,
            dir_jump: r.summary.dir_jump,
            amplitude: r.params.amplitude,
        }
    }
}

/// One line of the search: a point of the outer axes, along which the boundary axis is searched.
pub(super) struct Line {
    /// Index of the outer point among all outer points.
    pub(super) o: usize,
    /// Index of each outer dimension.
    pub(super) outer_idx: Vec<usize>,
    pub(super) base: Params,
    /// The search, once it has started: anchors at once, other lines once their parents are done.
    pub(super) search: Option<Search>,
    /// The lines (indices into this shard's lines) it is continued from; `None` for an anchor.
    pub(super) parents: Option<(usize, usize)>,
    /// Its value of the last outer axis, along which lines are continued.
    pub(super) u: f64,
    /// Runs asked for so far that are not grid points.
    pub(super) extra: u64,
}

impl Line {
    pub(super) fn done(&self) -> bool {
        self.search.as_ref().is_some_and(|s| s.pending().is_empty())
    }
}

/// One row of the boundary table: a transition of a line's search, and the run at the
/// bracket's jumping end.
pub(super) struct TableRow {
    /// The line (index into this shard's lines).
    pub(super) line: usize,
    /// The transition's place among the line's.
    pub(super) index: usize,
    pub(super) transition: Transition,
    pub(super) jump: Option<SearchRun>,
}
