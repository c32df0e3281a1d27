//! The search on oracles: scans, bisection, failed runs and continuation.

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
