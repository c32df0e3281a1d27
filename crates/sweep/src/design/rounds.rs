//! Sampling in rounds (`target_ci`): at each grid point the first `n0` samples, then twice as
//! many, and so on up to `n`, until the Wilson interval of p_jump is at most twice `target_ci`
//! wide.
//!
//! Round sizes are prefixes of the one sequence (sample j does not depend on n), so a round adds
//! runs and never changes one; whether a point needs another round depends only on its own
//! stored runs, so the rounds give the same runs whatever the sharding, order or resume.
//! The runner ([`crate::execute`]), `sweep status` and `sweep summary` all read a point's progress
//! from the same [`progress`].

use crate::stats::{Z95, interval_both_ways, rqmc_interval};

/// The rounds of a design: the first round's samples, the most samples, and the half-width of
/// p_jump's 95% interval at which a point stops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rounds {
    pub n0: usize,
    pub n: usize,
    pub target_ci: f64,
    /// Randomizations of the design (1: its interval is Wilson's; more: randomized QMC's).
    pub replicates: usize,
}

/// What a finished run tells the rounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleResult {
    pub failed: bool,
    pub jumped: bool,
}

/// Where one grid point stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PointRounds {
    /// The samples of its largest complete round (0 before the first).
    pub complete: usize,
    /// The size of the round still to run, if any (None: the point has stopped).
    pub next: Option<usize>,
}

/// The half-width of p_jump's interval over the samples `0..len`, as `sweep summary` states it:
/// Wilson's, with failed runs as no jump at its lower end and as jumps at its upper end.
pub fn half_width(d: Rounds, len: usize, seen: &impl Fn(usize) -> Option<SampleResult>) -> f64 {
    let (lo, hi) = interval(d.replicates, len, seen);
    (hi - lo) / 2.0
}

/// p_jump's 95 % interval over the samples `0..len` of a design of `replicates`
/// randomizations (sample j in replicate j mod R), as `sweep summary` states it.
pub fn interval(replicates: usize, len: usize, seen: &impl Fn(usize) -> Option<SampleResult>) -> (f64, f64) {
    let r = replicates.max(1);
    let mut per = vec![(0usize, 0usize, 0usize); r];
    for j in 0..len {
        if let Some(s) = seen(j) {
            let x = &mut per[j % r];
            x.0 += usize::from(s.jumped && !s.failed);
            x.1 += usize::from(s.failed);
            x.2 += 1;
        }
    }
    if r == 1 {
        let (jumps, failed, done) = per[0];
        return interval_both_ways(jumps, failed, done);
    }
    rqmc_interval(&per)
}

/// The progress of a grid point whose sample j has finished as `seen(j)` (None: not stored).
pub fn progress(d: Rounds, seen: impl Fn(usize) -> Option<SampleResult>) -> PointRounds {
    let (target, mut size) = (d.target_ci, d.n0);
    let mut complete = 0;
    loop {
        if (complete..size).any(|j| seen(j).is_none()) {
            return PointRounds { complete, next: Some(size) };
        }
        complete = size;
        if size == d.n || half_width(d, size, &seen) <= target {
            return PointRounds { complete, next: None };
        }
        size = (2 * size).min(d.n);
    }
}

/// The smallest power of two of samples whose interval is within `target` when they all agree
/// (p_jump 0 or 1: the half-width is z²/(2(n + z²))), so that points far from the onset stop
/// after the first round.
pub fn default_n0(target: f64) -> usize {
    let z2 = Z95 * Z95;
    let n = (z2 / (2.0 * target) - z2).max(1.0).ceil() as usize;
    n.next_power_of_two()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn design(n: usize, n0: usize, target_ci: f64) -> Rounds {
        Rounds { n0, n, target_ci, replicates: 1 }
    }

    #[test]
    fn a_point_that_never_jumps_stops_after_its_first_round() {
        assert_eq!(default_n0(0.02), 128);
        let d = design(4096, default_n0(0.02), 0.02);
        let never = |_| Some(SampleResult { failed: false, jumped: false });
        assert_eq!(progress(d, never), PointRounds { complete: 128, next: None });
        assert!(half_width(d, 128, &never) <= 0.02 && half_width(d, 64, &never) > 0.02);
    }

    #[test]
    fn an_even_point_doubles_until_its_interval_is_narrow() {
        // p = 1/2: the half-width is about z/(2√n) ≤ 0.02 from n ≈ 2401, the round of 4096.
        let d = design(8192, 128, 0.02);
        let half = |j: usize| Some(SampleResult { failed: false, jumped: j.is_multiple_of(2) });
        assert_eq!(progress(d, half), PointRounds { complete: 4096, next: None });
        // Runs stored only up to 1000: the round of 1024 is still to finish.
        let partial = |j: usize| (j < 1000).then_some(SampleResult { failed: false, jumped: j.is_multiple_of(2) });
        assert_eq!(progress(d, partial), PointRounds { complete: 512, next: Some(1024) });
        // Never beyond n.
        let d = design(1024, 128, 0.001);
        assert_eq!(progress(d, half), PointRounds { complete: 1024, next: None });
    }

    /// 256 Sobol points in 8 replicates: the randomized-QMC interval of P(u1 + u2 < 0.9) = 0.405
    /// over the unit square, and of P(u1 < 0.405) on a line (as θ0 alone against its onset),
    /// covers the truth over 200 seeds at least 90 % of the time, and is narrower than Wilson's
    /// of the same points (which assumes independent ones), about 2× (on the line every
    /// replicate's fraction is often the same k/32, and the interval is then ±1/32).
    #[test]
    fn replicated_sobol_intervals_cover_and_are_narrower() {
        let spec = |seed: u64| {
            serde_json::json!({"n": 256, "method": "sobol", "seed": seed, "replicates": 8,
                "params": {"A": {"uniform": [0.3, 0.5]}, "B": {"uniform": [3, 7]}}})
        };
        type Event = fn(f64, f64) -> bool;
        let cases: [(Event, f64, f64); 2] = [(|a, b| a + b < 0.9, 0.405, 1.5), (|a, _| a < 0.405, 0.405, 1.5)];
        for (event, truth, gain) in cases {
            let seeds = 200;
            let (mut covered, mut width, mut wilson_width) = (0, 0.0, 0.0);
            for seed in 0..seeds {
                let d = crate::spec::sample::parse(&spec(seed), &[]).unwrap();
                let hit: Vec<bool> = (0..256)
                    .map(|j| {
                        let mut p = wiper_core::Params::table1();
                        d.apply(&mut p, j);
                        event((p.get("A").unwrap() - 0.3) / 0.2, (p.get("B").unwrap() - 3.0) / 4.0)
                    })
                    .collect();
                let seen = |j: usize| Some(SampleResult { failed: false, jumped: hit[j] });
                let (lo, hi) = interval(8, 256, &seen);
                covered += usize::from(lo <= truth && truth <= hi);
                width += (hi - lo) / seeds as f64;
                let (wl, wh) = interval(1, 256, &seen);
                wilson_width += (wh - wl) / seeds as f64;
            }
            assert!(covered as f64 >= 0.9 * seeds as f64, "{covered} of {seeds}");
            assert!(width * gain < wilson_width, "{width} against Wilson's {wilson_width}");
        }
    }
}
