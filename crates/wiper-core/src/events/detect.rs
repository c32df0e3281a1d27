//! Crossing detection inside one accepted step: which guard of the current state crosses its
//! surface first, and a bracket of the crossing on the true guard. The rules:
//!
//! * Each guard is sampled at both ends of the step (value and exact time derivative) and at the
//!   step's interior stages (the Runge-Kutta stages evaluate the model there anyway, so these
//!   samples cost nothing; their states are the stages', less accurate than the interpolant).
//!   Where the cubic Hermite interpolant of the end samples peaks, and at the largest interior
//!   sample, the true guard (on the interpolant) is evaluated if that point lies above zero or
//!   within [`NEAR`] of it (relative to the guard's range over the step). Such a guard, if any
//!   of these samples comes within [`DENSE_NEAR`] of its scale of its surface, is also evaluated
//!   on the interpolant at [`DENSE_SAMPLES`] points spread over the step: over a step that leaves a fast lip
//!   oscillation unresolved, the stages and the cubic can show nothing of a crossing the
//!   interpolant has. So a crossing that goes up and back within one step is found where the
//!   samples show it or come near; the property tests scan every guard on the dense output at
//!   many other points per step, and on the re-integrated trajectory, and count what this
//!   misses.
//! * A crossing is the first sample at or above zero after a sample below it.
//! * A guard that starts the step on its surface (within [`ON_SURFACE`] of its scale, or within
//!   the rest band for the slip→stick guard of a slip from rest) counts as just below it: the
//!   switching rules leave such a guard armed only when it moves inwards or starts from rest.
//! * A guard that starts the step past its surface is a crossing at the start of the step.
//! * A guard that starts on its surface and rises through it with no sample truly below it is
//!   reported as unresolved: the step is too long to show it leave the surface (for the
//!   slip→stick guard of a slip from rest, to show the slip begin). The loop retries the step
//!   shorter, down to a floor, where the guard fires at the start (`simulate`).
//! * A NaN sample is an error (`non_finite`), never a crossing.

use crate::error::SolveError;
use crate::events::guard::{Armed, Guard};
use crate::model::mode::Mode;
use crate::numeric::hermite::{hermite, hermite_bounds, hermite_extrema};

/// A guard within this fraction of its scale of zero is on its surface.
pub const ON_SURFACE: f64 = 1e-10;
/// An interior extremum of the cubic within this fraction of the guard's range over the step of
/// zero is checked on the true guard.
pub const NEAR: f64 = 0.25;
/// A guard whose cubic comes within [`NEAR`] of zero and whose samples in a step (ends, stages,
/// the cubic's extrema) come within this fraction of its scale of its surface is also sampled
/// on the true guard at [`DENSE_SAMPLES`] evenly spaced interior points (the midpoints of 8
/// equal parts).
pub const DENSE_NEAR: f64 = 1e-2;
pub const DENSE_SAMPLES: usize = 8;

/// The value a guard on its surface at the start of a step counts as.
pub const JUST_BELOW: f64 = -f64::MIN_POSITIVE;

/// A crossing of `guard` between `t_lo` (value `g_lo` < 0) and `t_hi` (`g_hi` ≥ 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    pub guard: Guard,
    pub t_lo: f64,
    pub g_lo: f64,
    pub t_hi: f64,
    pub g_hi: f64,
    pub kind: Kind,
}

/// How a crossing was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Bracketed inside the step: to be located.
    Bracket,
    /// Past its surface at the start of the step: it fires there.
    AtStart,
    /// A guard that started the step on its surface rose through it with no sample truly below
    /// it: the step is too long to show the guard leave the surface (for the slip→stick guard
    /// of a slip from rest: to show the slip begin, or the tip does not move its way).
    Unresolved,
}

/// The guard samples of a step: values and time derivatives (1/s) at both ends, and values at
/// interior points (s in (0, 1), increasing; from the stages), per guard.
pub struct Ends<'a> {
    pub t0: f64,
    pub h: f64,
    pub g0: &'a [f64],
    pub d0: &'a [f64],
    pub g1: &'a [f64],
    pub d1: &'a [f64],
    pub interior: &'a [StageSample],
    /// A guard armed at the start of the step with a wider band (absolute) than [`ON_SURFACE`]:
    /// the slip→stick guard of a slip from rest (see `switching::armed_from_rest`).
    pub armed: Option<Armed>,
}

/// The guards sampled at one interior stage of a step.
#[derive(Clone, Copy, Debug, Default)]
pub struct StageSample {
    /// Where in the step, as a fraction in (0, 1).
    pub s: f64,
    /// Every guard's value there (those not sampled are 0).
    pub g: [f64; crate::events::guard::GUARDS],
}

/// Whether a guard's samples in a step stay below `threshold` (≤ 0), and so can neither cross
/// nor be checked on the true guard: both ends and the interior samples, and the cubic Hermite
/// interpolant everywhere on [0, 1] ([`hermite_bounds`]). This skips the extrema and the sort in
/// most steps, and decides exactly as the full test would; NaN anywhere leaves it to the full
/// test.
fn clearly_below(g0: f64, d0: f64, g1: f64, d1: f64, threshold: f64, mut interior: impl Iterator<Item = f64>) -> bool {
    hermite_bounds(g0, d0, g1, d1).1 < threshold && interior.all(|v| v < threshold)
}

/// The first `(s_lo, g_lo, s_hi, g_hi)` with g_lo < 0 ≤ g_hi among samples in time order;
/// an error on a NaN sample.
fn first_crossing_of(pts: &[(f64, f64, bool)], t: f64, mode: Mode) -> Result<Option<(f64, f64, f64, f64)>, SolveError> {
    first_of(pts.iter().map(|p| (p.0, p.1)), t, mode)
}

fn first_of(
    pts: impl Iterator<Item = (f64, f64)>,
    t: f64,
    mode: Mode,
) -> Result<Option<(f64, f64, f64, f64)>, SolveError> {
    let mut lo = None;
    for (s, v) in pts {
        if v.is_nan() {
            return Err(SolveError::NonFinite { t, mode });
        }
        if v < 0.0 {
            lo = Some((s, v));
        } else if let Some((sl, vl)) = lo {
            return Ok(Some((sl, vl, s, v)));
        }
    }
    Ok(None)
}

/// The most samples of one guard in a step: both ends, the interior stages of the largest
/// tableau, the cubic's two extrema, and the samples of a guard near its surface.
const MAX_POINTS: usize = 2 + crate::integrate::rk::MAX_STAGES + 2 + DENSE_SAMPLES;

/// A guard's samples in one step, on the stack: `(s, value, whether it is the true guard's)`.
struct Points {
    n: usize,
    p: [(f64, f64, bool); MAX_POINTS],
}

impl Default for Points {
    fn default() -> Self {
        Points { n: 0, p: [(0.0, 0.0, false); MAX_POINTS] }
    }
}

impl Points {
    /// Appends a sample later than every other (panics past [`MAX_POINTS`]: a tableau larger
    /// than `MAX_STAGES`).
    fn push(&mut self, x: (f64, f64, bool)) {
        self.p[self.n] = x;
        self.n += 1;
    }

    /// Inserts a sample in time order.
    fn insert_sorted(&mut self, x: (f64, f64, bool)) {
        let k = self.p[..self.n].partition_point(|q| q.0 <= x.0);
        self.p.copy_within(k..self.n, k + 1);
        self.p[k] = x;
        self.n += 1;
    }

    fn as_mut_slice(&mut self) -> &mut [(f64, f64, bool)] {
        &mut self.p[..self.n]
    }
}

/// The crossings of `guards` in the step described by `ends` (see the module docs), one per
/// guard at most: its first. `scale(g)` is the guard's scale; `true_guard(g, t)` evaluates it
/// on the dense output.
pub fn crossings(
    guards: &[Guard],
    ends: &Ends<'_>,
    mode: Mode,
    scale: impl Fn(Guard) -> f64,
    mut true_guard: impl FnMut(Guard, f64) -> Result<f64, SolveError>,
) -> Result<Vec<Crossing>, SolveError> {
    let (t0, h) = (ends.t0, ends.h);
    let mut found = Vec::new();
    for &guard in guards {
        let i = guard.index();
        let (g0, d0, g1, d1) = (ends.g0[i], ends.d0[i] * h, ends.g1[i], ends.d1[i] * h);
        let band = match ends.armed {
            Some(a) if a.guard == guard => a.band,
            _ => ON_SURFACE * scale(guard),
        };
        if g0.is_nan() || g1.is_nan() {
            return Err(SolveError::NonFinite { t: t0, mode });
        }
        if g0 > band {
            // Past its surface at the start: a crossing at the start of the step.
            found.push(Crossing { guard, t_lo: t0, g_lo: g0, t_hi: t0, g_hi: g0, kind: Kind::AtStart });
            continue;
        }
        // On the surface at the start counts as just below it (−0.0 would not: it is not < 0),
        // and so do later samples still within the band: the guard has not left the surface.
        let on_surface = g0 >= 0.0;
        let within = |v: f64| if on_surface && (0.0..=band).contains(&v) { JUST_BELOW } else { v };
        // A sample truly below the surface (not one on it counted as just below).
        let truly_below = |v: f64| v < 0.0 && v != JUST_BELOW;
        let g0 = within(g0);
        let g1 = within(g1);
        let range = g0.abs().max(g1.abs());
        if clearly_below(g0, d0, g1, d1, -NEAR * range, ends.interior.iter().map(|x| within(x.g[i]))) {
            continue;
        }
        // (s, value, whether the value is the true guard's), in time order.
        let mut pts = Points::default();
        pts.push((0.0, g0, true));
        for x in ends.interior {
            pts.push((x.s, within(x.g[i]), false));
        }
        let (ext, n_ext) = hermite_extrema(g0, d0, g1, d1);
        for &s in &ext[..n_ext] {
            pts.insert_sorted((s, hermite(g0, d0, g1, d1, s), false));
        }
        pts.push((1.0, g1, true));
        // Near its surface: also sampled on the true guard, evenly over the step.
        let top = pts.as_mut_slice().iter().fold(f64::NEG_INFINITY, |m, p| m.max(p.1));
        if top >= -DENSE_NEAR * scale(guard) {
            for j in 0..DENSE_SAMPLES {
                let s = (j as f64 + 0.5) / DENSE_SAMPLES as f64;
                pts.insert_sorted((s, within(true_guard(guard, t0 + s * h)?), true));
            }
        }
        let pts = pts.as_mut_slice();
        // The largest approximate sample, if near zero, is checked on the true guard.
        if let Some(k) = (1..pts.len() - 1).max_by(|&a, &b| pts[a].1.total_cmp(&pts[b].1))
            && pts[k].1 >= -NEAR * range
        {
            pts[k] = (pts[k].0, within(true_guard(guard, t0 + pts[k].0 * h)?), true);
        }
        if first_crossing_of(pts, t0, mode)?.is_none() {
            continue;
        }
        // A crossing: the bracket is decided on the true guard at every sample.
        for p in pts.iter_mut().filter(|p| !p.2) {
            *p = (p.0, within(true_guard(guard, t0 + p.0 * h)?), true);
        }
        if let Some((sl, vl, sh, vh)) = first_crossing_of(pts, t0, mode)? {
            let g = ends.g0[i];
            found.push(if on_surface && !truly_below(vl) {
                Crossing { guard, t_lo: t0, g_lo: g, t_hi: t0, g_hi: g, kind: Kind::Unresolved }
            } else {
                Crossing { guard, t_lo: t0 + sl * h, g_lo: vl, t_hi: t0 + sh * h, g_hi: vh, kind: Kind::Bracket }
            });
        }
    }
    Ok(found)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mode::{Contact, Tip};

    const MODE: Mode = Mode { tip: Tip::Slip { dir: 1 }, contact: Contact::Free };

    #[test]
    fn the_cubic_bounds_hold_and_the_clearly_below_shortcut_is_often_taken() {
        // Random end values and slopes: where the shortcut says "below", the cubic is below
        // everywhere (dense samples, both extrema); the shortcut must also be taken often.
        let mut state = 0x2545f4914f6cdd1du64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut taken = 0;
        for _ in 0..20_000 {
            let (g0, g1) = (-uniform().abs(), -uniform().abs());
            let (d0, d1) = (uniform() * 3.0, uniform() * 3.0);
            let threshold = -NEAR * g0.abs().max(g1.abs());
            // Both bounds hold everywhere on the cubic.
            let (lo, hi) = hermite_bounds(g0, d0, g1, d1);
            for k in 0..=100 {
                let v = hermite(g0, d0, g1, d1, k as f64 / 100.0);
                assert!(lo <= v && v <= hi, "{lo} ≤ {v} ≤ {hi} for {g0} {d0} {g1} {d1}");
            }
            if clearly_below(g0, d0, g1, d1, threshold, std::iter::empty()) {
                taken += 1;
                let (ext, n) = hermite_extrema(g0, d0, g1, d1);
                let dense = (0..=200).map(|k| k as f64 / 200.0);
                for s in dense.chain(ext[..n].iter().copied()) {
                    assert!(hermite(g0, d0, g1, d1, s) < threshold, "{g0} {d0} {g1} {d1} at {s}");
                }
            }
        }
        assert!(taken > 2_000, "taken {taken} of 20000");
        // An interior sample above the threshold, or a NaN slope, leaves it to the full test.
        assert!(!clearly_below(-1.0, 0.0, -1.0, 0.0, -0.25, [-0.1].into_iter()));
        assert!(!clearly_below(-1.0, f64::NAN, -1.0, 0.0, -0.25, std::iter::empty()));
        assert!(clearly_below(-1.0, 0.1, -1.0, -0.1, -0.25, [-0.9].into_iter()));
    }

    #[test]
    fn hermite_interpolates_and_finds_the_hidden_double_crossing() {
        // g(s) = −(s − 0.3)(s − 0.6): below zero at both ends, above in between.
        let g = |s: f64| -((s - 0.3) * (s - 0.6));
        let dg = |s: f64| -(2.0 * s - 0.9);
        let (g0, d0, g1, d1) = (g(0.0), dg(0.0), g(1.0), dg(1.0));
        assert!(g0 < 0.0 && g1 < 0.0);
        for s in [0.1, 0.45, 0.9] {
            assert!((hermite(g0, d0, g1, d1, s) - g(s)).abs() < 1e-14);
        }
        let (ext, n) = hermite_extrema(g0, d0, g1, d1);
        assert_eq!(n, 1);
        assert!((ext[0] - 0.45).abs() < 1e-14 && hermite(g0, d0, g1, d1, ext[0]) > 0.0);
        let gs = [g0];
        let (ds, g1s, d1s) = ([d0], [g1], [d1]);
        let ends = Ends { t0: 0.0, h: 1.0, g0: &gs, d0: &ds, g1: &g1s, d1: &d1s, interior: &[], armed: None };
        let c = crossings(&[Guard::SlipToStick], &ends, MODE, |_| 1.0, |_, t| Ok(g(t))).unwrap()[0];
        assert!(c.t_lo < 0.3 && c.t_hi > 0.3 && c.g_lo < 0.0 && c.g_hi >= 0.0, "{c:?}");
    }

    #[test]
    fn an_interior_sample_shows_a_double_crossing_the_end_cubic_hides() {
        // Up and back down within the step, with end slopes that make the cubic stay below zero.
        let g = |s: f64| -0.007 + 0.04 * (std::f64::consts::PI * s).sin() * (1.0 - 0.3 * s) - 0.004 * s;
        let dg = |s: f64| (g(s + 1e-7) - g(s - 1e-7)) / 2e-7;
        let (g0, d0, g1, d1) = (g(0.0), dg(0.0), g(1.0), dg(1.0));
        let cubic_max = (1..100).map(|k| hermite(g0, d0, g1, d1, k as f64 / 100.0)).fold(f64::NEG_INFINITY, f64::max);
        assert!(g0 < 0.0 && g1 < 0.0 && g(0.5) > 0.0, "{g0} {} {g1}", g(0.5));
        let (a, b, c, d) = ([g0], [d0], [g1], [d1]);
        let mut m = [0.0; crate::events::guard::GUARDS];
        m[0] = g(0.3) - 0.001; // a stage's approximate value
        let interior = [StageSample { s: 0.3, g: m }];
        let ends = Ends { t0: 0.0, h: 1.0, g0: &a, d0: &b, g1: &c, d1: &d, interior: &interior, armed: None };
        let x = crossings(&[Guard::SlipToStick], &ends, MODE, |_| 1.0, |_, t| Ok(g(t))).unwrap();
        assert_eq!(x.len(), 1, "cubic max {cubic_max}");
        assert!(x[0].t_lo < x[0].t_hi && g(x[0].t_lo) < 0.0 && g(x[0].t_hi) >= 0.0, "{x:?}");
    }

    #[test]
    fn a_narrow_excursion_near_the_surface_is_found_on_the_interpolant() {
        // A smooth part that comes near zero, and a narrow spike through it that neither the
        // ends nor the cubic show (a fast lip oscillation inside one step).
        let spike = |s: f64| 0.003 * (-((s - 0.3125) / 0.02).powi(2)).exp();
        let g = |s: f64| -0.003 + 0.01 * s * (1.0 - s) + spike(s);
        let (a, b, c, d) = ([g(0.0)], [0.01], [g(1.0)], [-0.01]);
        let ends = Ends { t0: 0.0, h: 1.0, g0: &a, d0: &b, g1: &c, d1: &d, interior: &[], armed: None };
        let mut evaluated = Vec::new();
        let x = crossings(
            &[Guard::SlipToStick],
            &ends,
            MODE,
            |_| 1.0,
            |_, t| {
                evaluated.push(t);
                Ok(g(t))
            },
        )
        .unwrap();
        assert_eq!(x.len(), 1, "{evaluated:?}");
        assert!(x[0].t_lo < 0.3125 && x[0].t_hi >= 0.3125 && g(x[0].t_hi) >= 0.0, "{x:?}");
        // Far from its surface (1e-2 of its scale), the same shape costs no evaluation.
        let (a, c) = ([g(0.0) - 0.02], [g(1.0) - 0.02]);
        let ends = Ends { t0: 0.0, h: 1.0, g0: &a, d0: &b, g1: &c, d1: &d, interior: &[], armed: None };
        let mut n = 0;
        let x = crossings(
            &[Guard::SlipToStick],
            &ends,
            MODE,
            |_| 1.0,
            |_, t| {
                n += 1;
                Ok(g(t) - 0.02)
            },
        )
        .unwrap();
        assert!(x.is_empty() && n == 0, "{x:?}, {n} evaluations");
    }

    #[test]
    fn a_guard_on_its_surface_is_armed_past_it_fires_and_nan_is_an_error() {
        // Starts at +1e-12 (on the surface), goes in, comes back out by the end.
        let g = |s: f64| 1e-12 - s * (1.0 - s) + 0.1 * s * s;
        let dg = |s: f64| -1.0 + 2.0 * s + 0.2 * s;
        let ends_of = |g0: f64| ([g0], [dg(0.0)], [g(1.0)], [dg(1.0)]);
        let (a, b, c, d) = ends_of(g(0.0));
        let ends = Ends { t0: 0.0, h: 1.0, g0: &a, d0: &b, g1: &c, d1: &d, interior: &[], armed: None };
        let x = crossings(&[Guard::SlipToStick], &ends, MODE, |_| 1.0, |_, t| Ok(g(t))).unwrap()[0];
        // The way out, at s = 1/1.1, bracketed (near its surface, on dense samples).
        assert!(x.t_lo > 0.0 && x.t_lo < 1.0 / 1.1 && x.t_hi > 1.0 / 1.1 && x.kind == Kind::Bracket, "{x:?}");
        // Past the surface at the start: a crossing at the start.
        let (a, b, c, d) = ends_of(1e-3);
        let ends = Ends { t0: 0.0, h: 1.0, g0: &a, d0: &b, g1: &c, d1: &d, interior: &[], armed: None };
        let x = crossings(&[Guard::SlipToStick], &ends, MODE, |_| 1.0, |_, t| Ok(g(t))).unwrap()[0];
        assert_eq!((x.t_lo, x.t_hi, x.kind), (0.0, 0.0, Kind::AtStart));
        // NaN anywhere is an error.
        let (a, b, c, d) = ([-1.0], [0.0], [f64::NAN], [0.0]);
        let ends = Ends { t0: 0.0, h: 1.0, g0: &a, d0: &b, g1: &c, d1: &d, interior: &[], armed: None };
        assert!(crossings(&[Guard::SlipToStick], &ends, MODE, |_| 1.0, |_, _| Ok(0.0)).is_err());
        assert!(first_crossing_of(&[(0.0, -1.0, true), (0.5, f64::NAN, true), (1.0, 1.0, true)], 0.0, MODE).is_err());
    }
}
