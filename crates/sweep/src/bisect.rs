//! The search for jump / no-jump transitions along one parameter: a coarse scan (or, by
//! continuation, predicted brackets confirmed by runs), then bisection of every bracket where the
//! outcome changes, down to a tolerance. Pure: the caller evaluates the points each round asks
//! for (in parallel, for many searches at once) and feeds them back.

/// The outcome of one run, as the search sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Jump,
    NoJump,
    /// The run failed: no outcome. A bracket that needs it stays unresolved.
    Failed,
}

/// Where a bracket stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BracketState {
    /// Wider than the tolerance: being bisected.
    Open,
    /// Narrower than the tolerance.
    Resolved,
    /// A failed run inside it: cannot be narrowed further.
    Stopped,
    /// One float wide: no number lies between its ends, so it cannot be narrowed further.
    FloatResolution,
}

impl BracketState {
    /// Every state, in the order of the manual.
    pub const ALL: [BracketState; 4] =
        [BracketState::Resolved, BracketState::Stopped, BracketState::FloatResolution, BracketState::Open];

    /// Its name in the boundary table's `status` column.
    pub fn as_str(self) -> &'static str {
        match self {
            BracketState::Resolved => "resolved",
            BracketState::Stopped => "stopped_by_failed_run",
            BracketState::FloatResolution => "float_resolution",
            BracketState::Open => "open",
        }
    }
}

/// One transition between two outcomes along the search axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    /// Bracket [lo, hi], lo < hi, with different outcomes at its ends.
    pub lo: f64,
    pub hi: f64,
    pub lo_outcome: Outcome,
    pub hi_outcome: Outcome,
    pub state: BracketState,
    /// Bisection runs spent on this bracket.
    pub evals: usize,
}

impl Transition {
    /// The estimate of the critical value: the middle of the bracket.
    pub fn critical(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }
    /// `onset` when the jump starts as the axis value grows, `offset` when it stops.
    pub fn direction(&self) -> &'static str {
        if self.hi_outcome == Outcome::Jump { "onset" } else { "offset" }
    }
}

/// Whether a number lies strictly between `lo` and `hi` (their midpoint is neither).
fn splittable(lo: f64, hi: f64) -> bool {
    let mid = 0.5 * (lo + hi);
    mid > lo && mid < hi
}

/// A transition expected on a line, predicted from neighbouring lines (continuation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prediction {
    /// Where the transition is expected.
    pub x: f64,
    /// The outcomes below and above it.
    pub lo_outcome: Outcome,
    pub hi_outcome: Outcome,
}

/// A prediction being confirmed on the coarse grid: indices of the nearest points seen below
/// and above the transition, and the next point to ask for.
#[derive(Clone, Copy, Debug)]
struct Probe {
    p: Prediction,
    lo: Option<usize>,
    hi: Option<usize>,
    ask: Option<usize>,
    done: Probed,
}

impl Probe {
    /// Notes the outcome at grid point `i`: below the transition, above it, or unexplained.
    fn see(&mut self, i: usize, o: Outcome) {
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
    fn next(&mut self, m: usize) {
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
    fn absent_outcome(&self) -> Outcome {
        if self.lo.is_some() { self.p.lo_outcome } else { self.p.hi_outcome }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Probed {
    Searching,
    /// Bracketed by two neighbouring grid points of opposite outcome.
    Confirmed,
    /// Not on this line: the grid ends with no change of outcome.
    Absent,
    /// Something else: a failed run, or outcomes the prediction does not explain.
    Unexplained,
}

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

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs a search on an oracle, counting evaluations.
    fn drive(coarse: Vec<f64>, tol: f64, oracle: impl Fn(f64) -> Outcome) -> Search {
        run(Search::new(coarse, tol), oracle)
    }

    fn run(mut s: Search, oracle: impl Fn(f64) -> Outcome) -> Search {
        loop {
            let p = s.pending();
            if p.is_empty() {
                return s;
            }
            let o: Vec<Outcome> = p.iter().map(|&x| oracle(x)).collect();
            s.feed(&o);
        }
    }

    fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect()
    }

    #[test]
    fn one_transition_meets_the_tolerance_with_the_expected_evaluations() {
        let x0 = 8.637;
        let s = drive(linspace(0.0, 20.0, 11), 0.01, |x| if x >= x0 { Outcome::Jump } else { Outcome::NoJump });
        let t = &s.transitions;
        assert_eq!(t.len(), 1);
        assert!(
            t[0].state == BracketState::Resolved && t[0].lo < x0 && x0 <= t[0].hi && t[0].hi - t[0].lo <= 0.01,
            "{t:?}"
        );
        assert_eq!(t[0].direction(), "onset");
        // Coarse spacing 2 halved to ≤ 0.01: ceil(log2(200)) = 8 bisections.
        assert_eq!(t[0].evals, 8);
        assert_eq!(s.evals, 11 + 8);
    }

    #[test]
    fn two_transitions_are_both_reported() {
        let (a, b) = (3.3, 12.71);
        let s = drive(linspace(0.0, 20.0, 11), 0.01, |x| if x >= a && x < b { Outcome::Jump } else { Outcome::NoJump });
        let t = &s.transitions;
        assert_eq!(t.len(), 2, "{t:?}");
        assert!(t[0].lo < a && a <= t[0].hi && t[0].direction() == "onset");
        assert!(t[1].lo < b && b <= t[1].hi && t[1].direction() == "offset");
        assert!(t.iter().all(|t| t.state == BracketState::Resolved && t.evals == 8));
    }

    #[test]
    fn bisection_stops_at_float_resolution() {
        // A tolerance below the spacing of floats near 8.6: the bracket shrinks to one float
        // width and stops there, in a bounded number of rounds.
        let x0 = 8.637;
        let s = drive(linspace(0.0, 20.0, 11), 1e-20, |x| if x >= x0 { Outcome::Jump } else { Outcome::NoJump });
        let t = &s.transitions[0];
        assert_eq!(t.state, BracketState::FloatResolution, "{t:?}");
        assert_eq!(t.hi, t.lo.next_up(), "{t:?}");
        assert!(t.lo < x0 && x0 <= t.hi && t.evals < 80, "{t:?}");
    }

    #[test]
    fn a_failed_run_leaves_its_bracket_unresolved() {
        let s = drive(linspace(0.0, 10.0, 6), 0.01, |x| {
            if (x - 6.0).abs() < 1e-9 {
                Outcome::Failed
            } else if x > 5.0 {
                Outcome::Jump
            } else {
                Outcome::NoJump
            }
        });
        let t = &s.transitions;
        assert_eq!(t.len(), 1);
        assert!(t[0].state == BracketState::Stopped && t[0].lo == 4.0 && t[0].hi == 8.0 && t[0].evals == 0, "{t:?}");
        // A failure met during bisection stops that bracket too.
        let s = drive(linspace(0.0, 10.0, 3), 0.01, |x| {
            if x > 2.0 && x < 3.0 {
                Outcome::Failed
            } else if x >= 2.0 {
                Outcome::Jump
            } else {
                Outcome::NoJump
            }
        });
        let t = &s.transitions;
        assert!(t[0].state == BracketState::Stopped && t[0].evals >= 1, "{t:?}");
    }

    fn onset_at(x0: f64) -> impl Fn(f64) -> Outcome + Copy {
        move |x| if x >= x0 { Outcome::Jump } else { Outcome::NoJump }
    }

    fn onset(x: f64) -> Prediction {
        Prediction { x, lo_outcome: Outcome::NoJump, hi_outcome: Outcome::Jump }
    }

    fn offset(x: f64) -> Prediction {
        Prediction { x, lo_outcome: Outcome::Jump, hi_outcome: Outcome::NoJump }
    }

    /// The search continued from `preds` on the grid of 41 points over [0, 20], and the scan.
    fn both(preds: &[Prediction], oracle: impl Fn(f64) -> Outcome + Copy) -> (Search, Search) {
        let g = linspace(0.0, 20.0, 41);
        (run(Search::continued(g.clone(), 0.001, preds, None), oracle), drive(g, 0.001, oracle))
    }

    #[test]
    fn a_good_prediction_is_confirmed_in_one_cell_and_bisected_as_the_scan_bisects_it() {
        let (c, s) = both(&[onset(8.63)], onset_at(8.637));
        assert!(c.continued && c.transitions.len() == 1 && c.transitions[0].state == BracketState::Resolved, "{c:?}");
        // Bit for bit the scan's bracket: 2 runs (8.5 and 9.0) find the cell, then the same
        // ceil(log2(500)) = 9 bisections.
        assert_eq!(c.transitions, s.transitions);
        assert_eq!((c.evals, c.transitions[0].evals), (2 + 9, 9));
    }

    #[test]
    fn a_poor_prediction_steps_until_the_outcome_changes() {
        for (guess, x0) in [(5.0, 8.637), (12.0, 8.637), (19.9, 0.3), (-3.0, 19.99), (0.26, 0.3)] {
            let (c, s) = both(&[onset(guess)], onset_at(x0));
            assert!(c.continued && c.transitions == s.transitions, "{guess}: {c:?}");
            // One run per grid point from the prediction to the cell, then the bisection.
            let cells = ((guess.clamp(0.0, 20.0) - x0).abs() / 0.5).ceil() as usize;
            assert!(c.evals <= cells + 2 + 9, "{guess}: {} runs", c.evals);
        }
    }

    #[test]
    fn a_transition_gone_from_the_line_is_absent_without_a_scan() {
        // Every point jumps: the predicted onset runs off the start of the grid, every point
        // from 6.0 (point 12) down run.
        let g = linspace(0.0, 20.0, 41);
        let c = run(Search::continued(g.clone(), 0.001, &[onset(6.0)], None), |_| Outcome::Jump);
        assert!(c.continued && c.transitions.is_empty() && c.evals == 13, "{c:?}");
        assert_eq!(c.uniform, Some(Outcome::Jump));
        // A pair of transitions between the points a sparse probe would run (the onset moved
        // to 3.1 and a window without jumps opened at 4.2 to 5.6): the onset is found.
        let moved = |x: f64| if (3.1..4.2).contains(&x) || x >= 5.6 { Outcome::Jump } else { Outcome::NoJump };
        let (c, s) = both(&[onset(0.2)], moved);
        assert!(c.continued && c.transitions.len() == 1 && c.transitions[0] == s.transitions[0], "{c:?}");
        // No transition expected, and none there: the two ends of the grid, 2 runs.
        let c = run(Search::continued(g.clone(), 0.001, &[], Some(Outcome::Jump)), |_| Outcome::Jump);
        assert!(c.continued && c.transitions.is_empty() && c.evals == 2, "{c:?}");
        // None expected, but the ends differ (an onset came into the range): the line is scanned.
        let c = run(Search::continued(g.clone(), 0.001, &[], Some(Outcome::NoJump)), onset_at(8.637));
        assert!(!c.continued && c.transitions.len() == 1 && c.evals == 2 + 41 + 9, "{c:?}");
        // Ends alike but not with the outcome expected: scanned too.
        let c = run(Search::continued(g.clone(), 0.001, &[], Some(Outcome::NoJump)), |_| Outcome::Jump);
        assert!(!c.continued && c.transitions.is_empty() && c.uniform == Some(Outcome::Jump), "{c:?}");
        // Nothing predicted and nothing expected: scanned at once.
        let c = run(Search::continued(g, 0.001, &[], None), onset_at(8.637));
        assert!(!c.continued && c.evals == 41 + 9, "{c:?}");
    }

    #[test]
    fn predicted_windows_are_found_and_what_predictions_cannot_explain_falls_back_to_the_scan() {
        let (a, b) = (3.3, 12.71);
        let window = |x: f64| if (a..b).contains(&x) { Outcome::Jump } else { Outcome::NoJump };
        let (c, s) = both(&[onset(3.4), offset(12.6)], window);
        assert!(c.continued && c.transitions.len() == 2 && c.transitions == s.transitions, "{c:?}");
        // Each predicted far off, beyond the other: each steps across to its own transition.
        let (c, _) = both(&[offset(3.4), onset(12.6)], window);
        assert!(c.continued && c.transitions == s.transitions, "{c:?}");
        // Two onsets predicted where the line has one: both find its cell, one transition.
        let (c, s1) = both(&[onset(8.0), onset(9.0)], onset_at(8.637));
        assert!(c.continued && c.transitions == s1.transitions, "{c:?}");
        // What the runs do not contradict is not searched for: an onset predicted below the
        // window steps up into it, and the offset (never predicted) is not found. This is the
        // policy of `sweep boundary`: transitions that no scanned line has are not sought.
        let (c, _) = both(&[onset(1.0)], window);
        assert!(c.continued && c.transitions.len() == 1 && c.transitions[0] == s.transitions[0], "{c:?}");
        // A failed run while confirming: the line is scanned, and the scan sees the failure.
        let failing = |x: f64| if x > 8.7 && x < 8.8 { Outcome::Failed } else { onset_at(8.637)(x) };
        let g = linspace(0.0, 20.0, 81);
        let c = run(Search::continued(g.clone(), 0.001, &[onset(8.7)], None), failing);
        let s = drive(g, 0.001, failing);
        assert!(!c.continued && c.transitions == s.transitions && c.evals == 1 + s.evals, "{c:?}");
    }
}
