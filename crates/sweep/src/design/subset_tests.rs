//! Subset simulation against limit states whose probability is known exactly: a plane (in 2 and
//! 10 dimensions, Au & Beck's own example) and the four-branch series system (Waarts 2000, as
//! OpenTURNS' `otbenchmark` tabulates it), run through [`Subset::replay`] as the sweep runs it.

use std::collections::HashMap;

use statrs::distribution::{Continuous, ContinuousCDF, Normal};

use super::*;

/// The estimate of `s` on `g`, replayed as the sweep does: each round's asks evaluated (at most
/// `batch` of them per round: a partial round, as a killed writer leaves it), until done. Also
/// returns the rounds of the levels it took (the design point's and importance sampling's
/// apart) and every z evaluated.
fn run(s: &Subset, g: impl Fn(&[f64]) -> G, batch: usize) -> (Estimate, usize, Vec<Vec<u64>>) {
    let bits = |z: &[f64]| z.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    let mut stored: HashMap<Vec<u64>, G> = HashMap::new();
    let mut order = Vec::new();
    let mut rounds = 0;
    loop {
        match s.replay(&mut |z: &[f64]| stored.get(&bits(z)).copied()) {
            Replay::Done(e) => return (*e, rounds, order),
            Replay::Ask(Ask { z, level, .. }) => {
                rounds += usize::from(level < crate::design::design_point::RAYS);
                for (_, zj) in z.iter().take(batch) {
                    stored.insert(bits(zj), g(zj));
                    order.push(bits(zj));
                }
            }
        }
    }
}

fn plane(beta: f64) -> impl Fn(&[f64]) -> G + Copy {
    move |z: &[f64]| Some(beta - z.iter().sum::<f64>() / (z.len() as f64).sqrt())
}

fn four_branch(z: &[f64]) -> G {
    let (x1, x2) = (z[0], z[1]);
    let k = 7.0;
    let s = std::f64::consts::SQRT_2;
    let a = 3.0 + 0.1 * (x1 - x2).powi(2);
    Some((a - (x1 + x2) / s).min(a + (x1 + x2) / s).min((x1 - x2) + k / s).min((x2 - x1) + k / s))
}

/// The four-branch system's exact probability: with u = (x1 − x2)/√2 the safe set is
/// |u| < 7/2, |(x1 + x2)/√2| < 3 + 0.2u², so P = 1 − 4∫₀^{7/2} (Φ(3 + 0.2u²) − ½) φ(u) du
/// (Simpson's rule, 20,000 intervals).
fn four_branch_exact() -> f64 {
    let n = Normal::standard();
    let f = |u: f64| (n.cdf(3.0 + 0.2 * u * u) - 0.5) * n.pdf(u);
    let (m, h) = (20_000, 3.5 / 20_000.0);
    let sum: f64 =
        (0..=m).map(|i| f(i as f64 * h) * if i == 0 || i == m { 1.0 } else { 2.0 + 2.0 * (i % 2) as f64 }).sum();
    1.0 - 4.0 * sum * h / 3.0
}

fn design(n: usize, dims: usize, seed: u64) -> Subset {
    Subset { n, p0: 0.1, levels: 12, seed, dims }
}

#[test]
fn the_four_branch_exact_value_is_otbenchmarks() {
    // otbenchmark's FourBranchSerialSystemReliability: 0.0022227950661944398.
    assert!((four_branch_exact() - 0.002_222_795_066_194_44).abs() < 1e-12, "{}", four_branch_exact());
}

/// Over many seeds: the mean estimate within three standard errors of the truth, the 95 %
/// interval covering it at least 90 % of the time, and the stated coefficient of variation
/// about the spread of the estimates or above it, at most twice it.
fn check(truth: f64, dims: usize, g: impl Fn(&[f64]) -> G + Copy, seeds: u64) -> (f64, f64, f64, usize) {
    let mut est = Vec::new();
    let (mut covered, mut cov, mut runs) = (0, 0.0, 0);
    for seed in 0..seeds {
        let (e, _, _) = run(&design(1000, dims, seed), g, usize::MAX);
        covered += usize::from(e.ci_low <= truth && truth <= e.ci_high);
        cov += e.cov / seeds as f64;
        runs += e.runs;
        est.push(e.p);
    }
    let mean = est.iter().sum::<f64>() / est.len() as f64;
    let sd = (est.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / (est.len() - 1) as f64).sqrt();
    let coverage = covered as f64 / seeds as f64;
    let actual = sd / truth;
    // Within three standard errors of the mean.
    let se = actual / (seeds as f64).sqrt();
    assert!((mean / truth - 1.0).abs() < 3.0 * se, "mean {mean:e} against {truth:e} (se {se})");
    assert!(coverage >= 0.9, "coverage {coverage}");
    // The stated cov is the bound for fully correlated levels: about the spread or above it
    // (1.2× on the plane in 2 dimensions, 1.7× in 10), at most twice it. Over 100 seeds the
    // spread of an estimate this skewed is itself uncertain by some 25 % (in one dimension it
    // was 1.44 over 100 seeds, 1.13 over 200, against a stated 1.07): hence the 0.7.
    assert!(cov > 0.7 * actual && cov < 2.0 * actual, "stated cov {cov}, actual {actual}");
    (mean, coverage, actual, runs / seeds as usize)
}

#[test]
fn a_plane_at_one_in_a_million_in_two_and_ten_dimensions() {
    let beta = 4.753_424_308_822_899; // Φ(−β) = 1e-6
    let (_, _, _, runs) = check(1e-6, 2, plane(beta), 100);
    assert!(runs < 6500, "{runs} runs");
    check(1e-6, 10, plane(beta), 100);
}

/// One parameter whose jump is a value beyond its onset: the wiper's one-at-a-time cases (a
/// monotone g orders the samples as this plane does).
#[test]
fn a_threshold_in_one_dimension_at_one_in_a_million() {
    check(1e-6, 1, plane(4.753_424_308_822_899), 100);
}

#[test]
fn a_plane_at_one_in_ten_thousand() {
    check(1e-4, 2, plane(3.719_016_485_455_709), 100);
}

#[test]
fn the_four_branch_system() {
    check(four_branch_exact(), 2, four_branch, 100);
}

#[test]
fn partial_rounds_give_the_same_runs_and_estimate() {
    // A writer that stores only some of each round's runs (killed, or sharing the round) leaves
    // the algorithm exactly where it was: the same runs, in any batching, and the same estimate.
    let s = design(200, 3, 7);
    let (a, rounds, runs_a) = run(&s, four_branch_3d, usize::MAX);
    let (b, _, runs_b) = run(&s, four_branch_3d, 7);
    assert_eq!(a, b);
    let sorted = |mut v: Vec<Vec<u64>>| {
        v.sort();
        v
    };
    assert_eq!(sorted(runs_a.clone()), sorted(runs_b));
    let extra =
        |e: &Estimate| e.design_point.as_ref().map_or(0, |d| d.runs) + e.importance.as_ref().map_or(0, |i| i.runs);
    assert_eq!(runs_a.len(), a.runs + extra(&a));
    // Level 0 is one round, then one per step of each further level's chains.
    assert_eq!(rounds, 1 + (a.levels.len() - 1) * (s.steps() - 1));
}

fn four_branch_3d(z: &[f64]) -> G {
    four_branch(&z[..2]).map(|g| g + 0.1 * z[2])
}

#[test]
fn failed_runs_are_counted_and_bound_the_interval_from_above() {
    // Runs fail in a band across the way to the failure region: the estimate counts them as
    // safe (a chain rejects them), the upper end of the interval as failures.
    let beta = 3.719_016_485_455_709;
    let g = |z: &[f64]| if (z[0] - 2.0).abs() < 0.1 { None } else { plane(beta)(z) };
    let (e, _, _) = run(&design(1000, 2, 1), g, usize::MAX);
    let (clean, _, _) = run(&design(1000, 2, 1), plane(beta), usize::MAX);
    assert!(e.levels[0].failed > 0 && e.levels[1..].iter().any(|l| l.failed > 0), "{:?}", e.levels);
    assert_eq!(e.failed, e.levels.iter().map(|l| l.failed).sum::<usize>());
    assert!(e.ci_high > 1.5 * clean.ci_high, "{} vs {}", e.ci_high, clean.ci_high);
    assert!(e.ci_low <= e.p && e.p <= e.ci_high);
}

#[test]
fn a_probability_above_p0_is_plain_monte_carlo() {
    // P = Φ(−0.5) ≈ 0.31: the first threshold is already below 0, the estimate is level 0's
    // fraction, and its interval that of independent samples.
    let (e, rounds, _) = run(&design(1000, 2, 3), plane(0.5), usize::MAX);
    assert_eq!((e.levels.len(), rounds, e.runs), (1, 1, 1000));
    // Its design point is the plane's nearest point, (0.5, 0.5)/√2.
    let dp = e.design_point.unwrap();
    assert!((dp.beta - 0.5).abs() < 2e-3 && (dp.importance()[0] - 0.5).abs() < 0.01, "{dp:?}");
    assert!((e.p - 0.3085).abs() < 0.05);
    assert_eq!(e.levels[0].gamma, 0.0);
}

/// The table of docs/tolerances.md ("Rare events"): 200 seeds of each case.
#[test]
#[ignore = "prints a table: cargo test --release -p sweep --lib print_table -- --ignored --nocapture"]
fn print_table() {
    type Case = (&'static str, f64, usize, Box<dyn Fn(&[f64]) -> G>);
    let cases: Vec<Case> = vec![
        ("plane 1-d", 1e-6, 1, Box::new(plane(4.753_424_308_822_899))),
        ("plane 2-d", 1e-6, 2, Box::new(plane(4.753_424_308_822_899))),
        ("plane 10-d", 1e-6, 10, Box::new(plane(4.753_424_308_822_899))),
        ("plane 2-d 1e-4", 1e-4, 2, Box::new(plane(3.719_016_485_455_709))),
        ("four-branch", four_branch_exact(), 2, Box::new(four_branch)),
    ];
    for (name, truth, dims, g) in cases {
        let seeds = 200;
        let mut est = Vec::new();
        let (mut covered, mut cov, mut runs) = (0, 0.0, 0);
        for seed in 0..seeds {
            let (e, _, _) = run(&design(1000, dims, seed), &g, usize::MAX);
            covered += usize::from(e.ci_low <= truth && truth <= e.ci_high);
            cov += e.cov / seeds as f64;
            runs += e.runs;
            est.push(e.p);
        }
        let mean = est.iter().sum::<f64>() / est.len() as f64;
        let sd = (est.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / (est.len() - 1) as f64).sqrt();
        eprintln!(
            "| {name} | {truth:.4e} | {:.3} | {:.2} | {:.2} | {:.3} | {} |",
            mean / truth,
            sd / truth,
            cov,
            covered as f64 / seeds as f64,
            runs / seeds as usize
        );
    }
}

/// The design point of a plane is its nearest point, β the plane's distance, each coordinate's
/// importance 1/d; importance sampling about it gives the probability to a few per cent.
#[test]
fn the_design_point_of_a_plane_and_importance_sampling_about_it() {
    let beta = 4.753_424_308_822_899;
    for dims in [1usize, 2, 10] {
        let (e, _, _) = run(&design(1000, dims, 1), plane(beta), usize::MAX);
        let dp = e.design_point.clone().unwrap();
        assert!((dp.beta - beta).abs() < 2e-3, "{dims}: β {}", dp.beta);
        for a in dp.importance() {
            assert!((a - 1.0 / dims as f64).abs() < 0.02, "{dims}: α² {:?}", dp.importance());
        }
        let is = e.importance.clone().unwrap();
        assert!(is.ci_low <= 1e-6 && 1e-6 <= is.ci_high && is.cov < 0.1, "{dims}: {is:?}");
        assert!(dp.runs < 200, "{dims}: {} runs", dp.runs);
    }
}

/// The four-branch system's nearest branches are the two curved ones at distance 3: the design
/// point finds one of them (β = 3); importance sampling about it sees that branch alone, about
/// half of P (where it applies: one design point).
#[test]
fn the_four_branch_design_point_is_at_distance_three() {
    let (e, _, _) = run(&design(1000, 2, 2), four_branch, usize::MAX);
    let dp = e.design_point.clone().unwrap();
    assert!((dp.beta - 3.0).abs() < 2e-3, "β {}", dp.beta);
    let is = e.importance.unwrap();
    let truth = four_branch_exact();
    assert!(is.p > 0.3 * truth && is.p < 0.7 * truth, "{is:?} against {truth:e}");
}
