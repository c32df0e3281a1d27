//! Continuation of a boundary search across outer points: which lines get the coarse scan
//! (anchors), which are searched from their neighbours, and what those neighbours predict.
//!
//! The lines of a search are grouped into strands: lines that differ only in the last outer
//! axis, in its order. A strand is cut into blocks of at most `scan_every` lines, searched
//! independently. In each block the middle line is the anchor and gets the coarse scan; the
//! block's two end lines are continued from it; every other line lies between two lines already
//! searched (its parents), chosen by halving the gaps, so that it is predicted by
//! interpolation, and the lines of one level run in parallel.
//!
//! Predictions: where both parents have the same sequence of transitions (the same directions
//! in the same order), each transition is expected where the straight line through the
//! parents' critical values puts it, with a first step of a quarter of their difference (at
//! least twice the tolerance, and the parents' own bracket widths). Where the parents differ,
//! or for an end line, every transition of either is expected at its own critical value with a
//! first step of half the coarse spacing. The first run is at the prediction; its outcome says
//! on which side the transition lies, and steps that double go that way until runs of
//! opposite outcome confirm a bracket, or the
//! range ends with no change (the transition is not on this line); runs that contradict the
//! predictions (a failed run, or outcomes in the wrong order) make the line fall back to the
//! coarse scan (`bisect::Search::continued`). So a line finds every transition of its parents
//! that it has; a transition that neither parent has (a window that opens between them) is
//! found only if the confirming runs contradict the predictions.

use std::ops::Range;

use crate::bisect::{Prediction, Transition};

/// The blocks of a strand of `n` lines: `ceil(n / scan_every)` runs of consecutive lines, of
/// lengths that differ by at most one. Blocks are searched independently (and are what shards
/// of a boundary search share out), so a search's results do not depend on its shards.
pub fn blocks(n: usize, scan_every: usize) -> Vec<Range<usize>> {
    let a = n.div_ceil(scan_every.max(1));
    (0..a).map(|j| j * n / a..(j + 1) * n / a).collect()
}

/// The parents of every line of a block of `m` lines, in order: `None` for its anchor (the
/// middle line, coarse scan), `Some((a, a))` for an end line, continued from the anchor, and
/// `Some((a, b))`, a < line < b, for a line between two lines searched before it (halving).
pub fn parents(m: usize) -> Vec<Option<(usize, usize)>> {
    let mut out = vec![None; m];
    if m == 0 {
        return out;
    }
    let anchor = m / 2;
    let mut searched = vec![anchor];
    if anchor > 0 {
        out[0] = Some((anchor, anchor));
        searched.insert(0, 0);
    }
    if anchor < m - 1 {
        out[m - 1] = Some((anchor, anchor));
        searched.push(m - 1);
    }
    fn fill(out: &mut [Option<(usize, usize)>], a: usize, b: usize) {
        if b <= a + 1 {
            return;
        }
        let mid = a + (b - a) / 2;
        out[mid] = Some((a, b));
        fill(out, a, mid);
        fill(out, mid, b);
    }
    for w in searched.windows(2) {
        fill(&mut out, w[0], w[1]);
    }
    out
}

/// The transitions a line at `u` is expected to have, from its parents' transitions `ta` (at
/// `ua`) and `tb` (at `ub`), sorted by where they are expected.
pub fn predict(ta: &[Transition], ua: f64, tb: &[Transition], ub: f64, u: f64) -> Vec<Prediction> {
    let sig = |t: &[Transition]| t.iter().map(|t| (t.lo_outcome, t.hi_outcome)).collect::<Vec<_>>();
    let expect = |x: f64, t: &Transition| Prediction { x, lo_outcome: t.lo_outcome, hi_outcome: t.hi_outcome };
    // Parents that agree, at two different lines: interpolated. One parent (an end line), or
    // parents that differ: each transition where its parent has it.
    let mut preds: Vec<Prediction> = if sig(ta) == sig(tb) && ua != ub {
        let f = ((u - ua) / (ub - ua)).clamp(0.0, 1.0);
        ta.iter().zip(tb).map(|(a, b)| expect(a.critical() + f * (b.critical() - a.critical()), a)).collect()
    } else {
        let tb = if ua == ub { &[] } else { tb };
        ta.iter().chain(tb).map(|t| expect(t.critical(), t)).collect()
    };
    preds.sort_by(|a, b| a.x.total_cmp(&b.x));
    preds
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bisect::{Outcome, State};

    fn onset(lo: f64, hi: f64) -> Transition {
        Transition { lo, hi, lo_outcome: Outcome::NoJump, hi_outcome: Outcome::Jump, state: State::Resolved, evals: 0 }
    }

    fn offset(lo: f64, hi: f64) -> Transition {
        Transition { lo_outcome: Outcome::Jump, hi_outcome: Outcome::NoJump, ..onset(lo, hi) }
    }

    #[test]
    fn blocks_of_near_equal_length_each_with_its_anchor_in_the_middle() {
        assert_eq!(blocks(13, 16), vec![0..13]);
        assert_eq!(blocks(13, 6), [0..4, 4..8, 8..13]);
        assert_eq!(blocks(13, 1).len(), 13);
        assert_eq!(blocks(1, 16), vec![0..1]);
        let p = parents(13);
        assert_eq!(p.iter().position(Option::is_none), Some(6));
        assert_eq!((p[0], p[12]), (Some((6, 6)), Some((6, 6))));
        assert_eq!((p[3], p[9]), (Some((0, 6)), Some((6, 12))));
        assert_eq!((p[1], p[2]), (Some((0, 3)), Some((1, 3))));
        // In waves: each line once its parents are done, between them or at an end.
        for m in [1, 2, 3, 4, 5, 13, 16, 40] {
            let p = parents(m);
            assert_eq!(p.iter().filter(|x| x.is_none()).count(), 1, "{m}");
            let mut done: Vec<bool> = p.iter().map(Option::is_none).collect();
            for _ in 0..m {
                let ready: Vec<usize> =
                    (0..m).filter(|&i| !done[i] && p[i].is_some_and(|(a, b)| done[a] && done[b])).collect();
                for i in ready {
                    let (a, b) = p[i].unwrap();
                    assert!((a < i && i < b) || (a == b && (i == 0 || i == m - 1)), "{m}: {i} {a} {b}");
                    done[i] = true;
                }
            }
            assert!(done.iter().all(|&d| d), "{m}");
        }
        assert_eq!(parents(0), vec![]);
    }

    #[test]
    fn parents_that_agree_are_interpolated_and_parents_that_differ_are_joined() {
        let p = predict(&[onset(4.0, 4.01)], 3.0, &[onset(8.0, 8.01)], 5.0, 4.0);
        assert!(p.len() == 1 && (p[0].x - 6.005).abs() < 1e-12 && p[0].lo_outcome == Outcome::NoJump, "{p:?}");
        // One parent has an onset, the other none: the onset is expected where that parent has it.
        let p = predict(&[], 2.0, &[onset(0.6, 0.61)], 3.0, 2.5);
        assert!(p.len() == 1 && (p[0].x - 0.605).abs() < 1e-12, "{p:?}");
        // A window in one parent, an onset in the other: both parents' transitions, in order.
        let p = predict(&[onset(3.0, 3.01), offset(9.0, 9.01)], 0.0, &[onset(3.2, 3.21)], 1.0, 0.5);
        let seen: Vec<(f64, &str)> = p.iter().map(|p| ((p.x * 1000.0).round() / 1000.0, dir(p))).collect();
        assert_eq!(seen, [(3.005, "onset"), (3.205, "onset"), (9.005, "offset")]);
        // An end line, continued from one anchor: its transitions where it has them.
        let t = [onset(3.0, 3.01), offset(9.0, 9.01)];
        let p = predict(&t, 6.0, &t, 6.0, 0.0);
        assert!(p.len() == 2 && (p[0].x - 3.005).abs() < 1e-12 && (p[1].x - 9.005).abs() < 1e-12, "{p:?}");
    }

    fn dir(p: &Prediction) -> &'static str {
        if p.hi_outcome == Outcome::Jump { "onset" } else { "offset" }
    }
}
