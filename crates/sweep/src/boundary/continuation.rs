//! Continuation of a boundary search across outer points: which lines get the coarse scan
//! (anchors), which are searched from their neighbours, and what those neighbours predict.
//!
//! The lines of a search are grouped into strands: lines that differ only in the last outer
//! axis, in its order. A strand is cut into blocks of at most `scan_every` lines, searched
//! independently (so a search's results do not depend on how its blocks are sharded). In each
//! block the middle line is the anchor and gets the coarse scan. Then the middle line of each
//! side is searched from the anchor, each end line from the two lines searched nearest it
//! (extrapolated), and every other line from the two lines either side of it, halving the gaps
//! (interpolated); the lines of one level run in parallel.
//!
//! Predictions: where both parents have the same sequence of transitions (the same directions
//! in the same order), each transition is expected on the straight line through the parents'
//! critical values; where they differ, or for a line continued from the anchor alone, each
//! transition of either parent is expected where that parent has it. From the grid point
//! nearest a prediction, the search runs one grid point at a time the way the outcomes point,
//! until the outcome changes (a cell, then bisected exactly as the scan bisects it) or the grid
//! ends with no change (the transition has left the line); every grid point in between is run,
//! so no change on the grid is stepped over there. A line whose parents have no transitions
//! runs the two ends of the grid, which must have the parents' outcome. A failed run, or
//! outcomes the predictions do not explain, make the line fall back to the coarse scan
//! (`bisect::Search::continued`). What is not sought: a pair of transitions (a window) that
//! neither parent has, away from the points a line runs.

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
/// middle line, coarse scan); `Some((a, a))` for the middle line of each side, continued from
/// the anchor alone; `Some((a, b))` with the line outside [a, b] for an end line, extrapolated
/// from the two lines searched nearest it; and `Some((a, b))`, a < line < b, for every other
/// line, between two lines searched before it (halving the gaps).
pub fn parents(m: usize) -> Vec<Option<(usize, usize)>> {
    let mut out = vec![None; m];
    if m == 0 {
        return out;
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
    let c = m / 2;
    // Below the anchor: the middle of [0, c) from the anchor, the end from both, then the gaps.
    if c > 0 {
        let mid = c / 2;
        out[mid] = Some((c, c));
        if mid > 0 {
            out[0] = Some((mid, c));
            fill(&mut out, 0, mid);
        }
        fill(&mut out, mid, c);
    }
    // Above it, in mirror.
    if c + 1 < m {
        let mid = (c + m) / 2;
        out[mid] = Some((c, c));
        if mid < m - 1 {
            out[m - 1] = Some((c, mid));
            fill(&mut out, mid, m - 1);
        }
        fill(&mut out, c, mid);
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
        // Interpolated between the parents, or extrapolated beyond them for an end line.
        let f = (u - ua) / (ub - ua);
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
    use crate::bisect::{BracketState, Outcome};

    fn onset(lo: f64, hi: f64) -> Transition {
        Transition {
            lo,
            hi,
            lo_outcome: Outcome::NoJump,
            hi_outcome: Outcome::Jump,
            state: BracketState::Resolved,
            evals: 0,
        }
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
        assert_eq!((p[3], p[9]), (Some((6, 6)), Some((6, 6))));
        assert_eq!((p[0], p[12]), (Some((3, 6)), Some((6, 9))));
        assert_eq!((p[1], p[2], p[4], p[5]), (Some((0, 3)), Some((1, 3)), Some((3, 6)), Some((4, 6))));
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
                    let between = a < i && i < b;
                    let end = (i == 0 && i < a && a < b) || (i == m - 1 && a < b && b < i);
                    assert!(between || end || (a == b && a == m / 2), "{m}: {i} {a} {b}");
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
