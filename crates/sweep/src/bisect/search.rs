//! The search along one line: the coarse scan or the confirmation of predictions, then the
//! bisection of every bracket down to the tolerance.

use super::bracket::{BracketState, Outcome, Prediction, Transition, splittable};
use super::probe::{Probe, Probed};

#[derive(Clone, Debug)]
enum Phase {
    Scan,
    Confirm(Vec<Probe>),
    /// No transition expected: the two ends of the grid are run, and must both have this outcome.
    Ends(Outcome),
    Refine,
}

/// The search along one line (one outer point).
#[derive(Clone, Debug)]
pub struct Search {
    coarse: Vec<f64>,
    tol: f64,
    phase: Phase,
    pub transitions: Vec<Transition>,
    /// Runs this search asked for, coarse scan or confirmation included.
    pub evals: usize,
    /// Whether the line was searched by continuation (its predictions explained every run) or
    /// by the coarse scan.
    pub continued: bool,
    /// For a line without transitions, the outcome of its runs (None if it has transitions, or
    /// no run had an outcome).
    pub uniform: Option<Outcome>,
}

impl Search {
    /// A search over the coarse points `coarse` (sorted, at least two) to bracket width `tol`.
    pub fn new(mut coarse: Vec<f64>, tol: f64) -> Search {
        coarse.sort_by(f64::total_cmp);
        coarse.dedup();
        Search { coarse, tol, phase: Phase::Scan, transitions: Vec::new(), evals: 0, continued: false, uniform: None }
    }

    /// A search that first confirms `predictions` on the coarse grid: from the grid point
    /// nearest each, one cell at a time the way its outcome points, until a cell with the
    /// predicted outcomes at its ends is found, or the grid ends with no change. If every
    /// prediction is confirmed or absent, the cells are bisected as the scan bisects them (so a
    /// transition found both ways has the same bracket, bit for bit). With no predictions, the
    /// two ends of the grid are run and must both have the outcome `expect`. Anything else (a
    /// failed run, an outcome the predictions do not explain) falls back to the coarse scan of
    /// [`Search::new`].
    pub fn continued(coarse: Vec<f64>, tol: f64, predictions: &[Prediction], expect: Option<Outcome>) -> Search {
        let mut s = Search::new(coarse, tol);
        let g = &s.coarse;
        let nearest = |x: f64| {
            let i = g.partition_point(|&v| v < x).min(g.len() - 1);
            if i > 0 && (x - g[i - 1]).abs() <= (g[i] - x).abs() { i - 1 } else { i }
        };
        let mut probes: Vec<Probe> = Vec::new();
        for p in predictions {
            let i = nearest(p.x);
            let dup = probes.iter().any(|q| q.ask == Some(i) && q.p.lo_outcome == p.lo_outcome);
            if !dup {
                probes.push(Probe { p: *p, lo: None, hi: None, ask: Some(i), done: Probed::Searching });
            }
        }
        s.continued = true;
        s.phase = match (probes.is_empty(), expect) {
            (false, _) => Phase::Confirm(probes),
            (true, Some(o)) => Phase::Ends(o),
            (true, None) => {
                s.continued = false;
                Phase::Scan
            }
        };
        s
    }

    /// The points to evaluate next; empty when the search is done.
    pub fn pending(&self) -> Vec<f64> {
        match &self.phase {
            Phase::Scan => self.coarse.clone(),
            Phase::Confirm(probes) => probes
                .iter()
                .filter(|p| p.done == Probed::Searching)
                .filter_map(|p| p.ask.map(|i| self.coarse[i]))
                .collect(),
            Phase::Ends(_) => vec![self.coarse[0], self.coarse[self.coarse.len() - 1]],
            Phase::Refine => {
                self.transitions.iter().filter(|t| t.state == BracketState::Open).map(Transition::critical).collect()
            }
        }
    }

    /// Feeds the outcomes of the points [`Search::pending`] returned, in the same order.
    pub fn feed(&mut self, outcomes: &[Outcome]) {
        self.evals += outcomes.len();
        match std::mem::replace(&mut self.phase, Phase::Refine) {
            Phase::Scan => self.scan(outcomes),
            Phase::Confirm(mut probes) => {
                let mut it = outcomes.iter();
                for p in probes.iter_mut().filter(|p| p.done == Probed::Searching) {
                    if let Some(i) = p.ask {
                        p.see(i, *it.next().expect("one outcome per point"));
                    }
                    p.next(self.coarse.len());
                }
                if probes.iter().any(|p| p.done == Probed::Searching) {
                    self.phase = Phase::Confirm(probes);
                } else {
                    self.confirmed(&probes);
                }
            }
            Phase::Ends(o) => {
                if outcomes.iter().all(|&x| x == o) {
                    self.uniform = Some(o);
                } else {
                    self.fall_back();
                }
            }
            Phase::Refine => self.refine(outcomes),
        }
    }

    /// The predictions did not explain the runs: the line gets the coarse scan.
    fn fall_back(&mut self) {
        self.continued = false;
        self.phase = Phase::Scan;
    }

    /// Every prediction confirmed or absent: bisect the confirmed cells, if every prediction is
    /// explained; otherwise (a failed run) fall back to the coarse scan.
    fn confirmed(&mut self, probes: &[Probe]) {
        let mut ts: Vec<Transition> = probes
            .iter()
            .filter(|p| p.done == Probed::Confirmed)
            .map(|p| {
                // `see` keeps lo < hi, or marks the probe unexplained.
                let (lo, hi) = (self.coarse[p.lo.expect("confirmed")], self.coarse[p.hi.expect("confirmed")]);
                let (lo_outcome, hi_outcome) = (p.p.lo_outcome, p.p.hi_outcome);
                Transition { lo, hi, lo_outcome, hi_outcome, state: self.state_of(lo, hi), evals: 0 }
            })
            .collect();
        ts.sort_by(|a, b| a.lo.total_cmp(&b.lo));
        // Two predictions confirmed in one cell with one direction: one transition.
        ts.dedup_by(|a, b| (a.lo, a.hi, a.lo_outcome) == (b.lo, b.hi, b.lo_outcome));
        // Cells of one grid are disjoint or equal (then of one direction: the outcomes at their ends).
        debug_assert!(ts.windows(2).all(|w| w[0].hi <= w[1].lo), "{ts:?}");
        // Probes that found their transition absent ran every point on their side: one outcome.
        let absent: Vec<Outcome> =
            probes.iter().filter(|p| p.done == Probed::Absent).map(Probe::absent_outcome).collect();
        let consistent = ts.is_empty() && absent.windows(2).all(|w| w[0] == w[1]) || !ts.is_empty();
        if probes.iter().any(|p| p.done == Probed::Unexplained) || !consistent {
            self.fall_back();
            return;
        }
        if ts.is_empty() {
            self.uniform = absent.first().copied();
        }
        self.transitions = ts;
        self.phase = Phase::Refine;
    }

    fn state_of(&self, lo: f64, hi: f64) -> BracketState {
        if hi - lo <= self.tol {
            BracketState::Resolved
        } else if !splittable(lo, hi) {
            BracketState::FloatResolution
        } else {
            BracketState::Open
        }
    }

    /// One bisection step of every open bracket. (Root finding on the jump margin was tried
    /// and did not pay: see MODEL.md, "The jump margin".)
    fn refine(&mut self, outcomes: &[Outcome]) {
        let tol = self.tol;
        let open = self.transitions.iter_mut().filter(|t| t.state == BracketState::Open);
        for (t, &o) in open.zip(outcomes) {
            let x = t.critical();
            t.evals += 1;
            if o == t.lo_outcome {
                t.lo = x;
            } else if o == t.hi_outcome {
                t.hi = x;
            } else {
                t.state = BracketState::Stopped;
                continue;
            }
            if t.hi - t.lo <= tol {
                t.state = BracketState::Resolved;
            } else if !splittable(t.lo, t.hi) {
                t.state = BracketState::FloatResolution;
            }
        }
    }

    /// Brackets between consecutive non-failed coarse points with different outcomes. A bracket
    /// with a failed point inside cannot be bisected and stays unresolved.
    fn scan(&mut self, outcomes: &[Outcome]) {
        let mut ts = Vec::new();
        let mut prev: Option<(f64, Outcome, bool)> = None; // (x, outcome, failed point since)
        for (&x, &o) in self.coarse.iter().zip(outcomes) {
            if o == Outcome::Failed {
                if let Some(p) = prev.as_mut() {
                    p.2 = true;
                }
                continue;
            }
            if let Some((px, po, failed_between)) = prev.filter(|p| p.1 != o) {
                let state = if failed_between {
                    BracketState::Stopped
                } else if x - px <= self.tol {
                    BracketState::Resolved
                } else if !splittable(px, x) {
                    BracketState::FloatResolution
                } else {
                    BracketState::Open
                };
                ts.push(Transition { lo: px, hi: x, lo_outcome: po, hi_outcome: o, state, evals: 0 });
            }
            prev = Some((x, o, false));
        }
        if ts.is_empty() {
            self.uniform = prev.map(|p| p.1);
        }
        self.transitions = ts;
    }
}
