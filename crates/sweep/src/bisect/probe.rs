//! A prediction being confirmed on the coarse grid by a search by continuation.

use super::bracket::{Outcome, Prediction};

/// A prediction being confirmed on the coarse grid: indices of the nearest points seen below
/// and above the transition, and the next point to ask for.
#[derive(Clone, Copy, Debug)]
pub(super) struct Probe {
    pub(super) p: Prediction,
    pub(super) lo: Option<usize>,
    pub(super) hi: Option<usize>,
    pub(super) ask: Option<usize>,
    pub(super) done: Probed,
}

impl Probe {
    /// Notes the outcome at grid point `i`: below the transition, above it, or unexplained.
    pub(super) fn see(&mut self, i: usize, o: Outcome) {
        let p = self.p;
        if o == Outcome::Failed {
            self.done = Probed::Unexplained;
        } else if o == p.lo_outcome {
            if self.hi.is_some_and(|h| h <= i) {
                self.done = Probed::Unexplained;
            }
            self.lo = Some(self.lo.map_or(i, |l| l.max(i)));
        } else {
            if self.lo.is_some_and(|l| l >= i) {
                self.done = Probed::Unexplained;
            }
            self.hi = Some(self.hi.map_or(i, |h| h.min(i)));
        }
    }

    /// The next grid point: one cell at a time the way the outcomes point, until the outcome
    /// changes (a cell) or the grid ends with no change (the transition is absent from this
    /// line). Every grid point between the prediction and where the probe stops is run, so no
    /// change of outcome on the grid is stepped over. `m` grid points.
    pub(super) fn next(&mut self, m: usize) {
        if self.done != Probed::Searching {
            return;
        }
        self.ask = None;
        match (self.lo, self.hi) {
            (Some(lo), Some(hi)) if hi == lo + 1 => self.done = Probed::Confirmed,
            (Some(_), Some(_)) | (None, None) => self.done = Probed::Unexplained,
            (Some(lo), None) if lo + 1 >= m => self.done = Probed::Absent,
            (None, Some(0)) => self.done = Probed::Absent,
            (Some(lo), None) => self.ask = Some(lo + 1),
            (None, Some(hi)) => self.ask = Some(hi - 1),
        }
    }

    /// The outcome of every point it ran, for a probe that found its transition absent.
    pub(super) fn absent_outcome(&self) -> Outcome {
        if self.lo.is_some() { self.p.lo_outcome } else { self.p.hi_outcome }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Probed {
    Searching,
    /// Bracketed by two neighbouring grid points of opposite outcome.
    Confirmed,
    /// Not on this line: the grid ends with no change of outcome.
    Absent,
    /// Something else: a failed run, or outcomes the prediction does not explain.
    Unexplained,
}
