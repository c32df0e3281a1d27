//! AK-MCS against limit states whose probability is known: the population's own fraction (g
//! evaluated at every member, what the surrogate stands in for) and the exact probability; and
//! against subset simulation on the same functions.

use std::collections::HashMap;

use statrs::distribution::{ContinuousCDF, Normal};

use super::*;
use crate::design::ask::G;
use crate::design::subset::{Replay, Subset};

/// The estimate of `k` on `g`, replayed as the sweep does, each round's asks evaluated `take`
/// at a time (fewer than asked: a round left partial, as a killed writer leaves it); the run
/// indices' picks kept as the dataset keeps them. Also returns the points run, in order.
fn run(k: &Kriging, g: impl Fn(&[f64]) -> G, take: usize) -> (KrigingEstimate, Vec<Vec<u64>>) {
    let bits = |z: &[f64]| z.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    let mut stored: HashMap<Vec<u64>, G> = HashMap::new();
    let mut picks: Vec<Pick> = Vec::new();
    let mut order = Vec::new();
    loop {
        match k.replay(&mut |z: &[f64]| stored.get(&bits(z)).copied(), &picks) {
            KrigingReplay::Done(e) => return (*e, order),
            KrigingReplay::Ask(z) => {
                for (pick, zj) in z.iter().take(take) {
                    if stored.insert(bits(zj), g(zj)).is_none() {
                        order.push(bits(zj));
                    }
                    picks.push(*pick);
                }
            }
        }
    }
}

fn plane(beta: f64) -> impl Fn(&[f64]) -> G + Copy {
    move |z: &[f64]| Some(beta - z.iter().sum::<f64>() / (z.len() as f64).sqrt())
}

/// A parabola: jump where z₁ ≥ b − κ z₂², the other coordinates idle.
fn parabola(b: f64, kappa: f64) -> impl Fn(&[f64]) -> G + Copy {
    move |z: &[f64]| Some(b - kappa * z[1] * z[1] - z[0])
}

/// A wavy boundary: jump where z₁ ≥ b + a sin(3 z₂).
fn wave(b: f64, a: f64) -> impl Fn(&[f64]) -> G + Copy {
    move |z: &[f64]| Some(b + a * (3.0 * z[1]).sin() - z[0])
}

/// The parabola's exact probability: ∫ Φ(κ u² − b) φ(u) du (Simpson's rule on [−10, 10]).
fn parabola_exact(b: f64, kappa: f64) -> f64 {
    use statrs::distribution::Continuous;
    let n = Normal::standard();
    let (m, h) = (20_000, 20.0 / 20_000.0);
    let f = |u: f64| n.cdf(kappa * u * u - b) * n.pdf(u);
    let sum: f64 = (0..=m)
        .map(|i| f(-10.0 + i as f64 * h) * if i == 0 || i == m { 1.0 } else { 2.0 + 2.0 * (i % 2) as f64 })
        .sum();
    sum * h / 3.0
}

/// The four-branch system of `subset_tests` (exact P = 2.2228e-3).
fn four_branch(z: &[f64]) -> G {
    let (x1, x2) = (z[0], z[1]);
    let s = std::f64::consts::SQRT_2;
    let a = 3.0 + 0.1 * (x1 - x2).powi(2);
    Some((a - (x1 + x2) / s).min(a + (x1 + x2) / s).min((x1 - x2) + 7.0 / s).min((x2 - x1) + 7.0 / s))
}

fn settings(dims: usize, seed: u64) -> Kriging {
    Kriging { n: 2 * dims + 2, population: 10_000, batch: 4, max_runs: 1000, seed, dims }
}

/// Checks one case: stopped with the surrogate sure in at most 1,000 runs, the interval
/// covering `exact` and the estimate within 20 % of it.
fn check(k: &Kriging, g: impl Fn(&[f64]) -> G + Copy, exact: f64, name: &str) -> KrigingEstimate {
    let (e, order) = run(k, g, usize::MAX);
    eprintln!(
        "{name}: exact {exact:.4e}, estimate {:.4e} [{:.4e}, {:.4e}] (surrogate [{:.4e}, {:.4e}]), {} runs, {} directions, {} batches, ℓ {:?}",
        e.p, e.ci_low, e.ci_high, e.surrogate_low, e.surrogate_high, e.runs, e.directions, e.rounds, e.length
    );
    assert!(e.converged, "stopped with the surrogate sure: {e:?}");
    assert!(e.runs <= 1000 && e.runs == order.len(), "{} runs, {} distinct", e.runs, order.len());
    assert!(e.ci_low <= exact && exact <= e.ci_high, "{e:?} covers {exact}");
    assert!((e.p - exact).abs() <= 0.2 * exact, "{} within 20 % of {exact}", e.p);
    e
}

#[test]
fn p_at_1e_4_to_20_percent_in_under_1000_runs() {
    let beta = -Normal::standard().inverse_cdf(1e-4);
    for (dims, seed) in [(1, 1), (2, 2), (3, 3)] {
        let e = check(&settings(dims, seed), plane(beta), 1e-4, &format!("plane, {dims} dimension(s)"));
        // The design point: the nearest known jump among the directions run, on the jumping side
        // (β at least the plane's, less the bisection's 1e-3 sd) and near the plane's foot.
        let dp = e.design_point.expect("a design point");
        let cos = dp.z.iter().sum::<f64>() / (dims as f64).sqrt() / dp.beta;
        eprintln!("  design point: β {:.4} (the plane's {beta:.4}), cos to the normal {cos:.4}", dp.beta);
        assert!(dp.beta >= beta - 1e-3 && dp.beta <= 1.03 * beta && cos >= 0.97, "{dp:?}");
        assert!(plane(beta)(&dp.z).unwrap() <= 0.0, "the design point jumps");
    }
    let (b, kappa) = (4.0, 0.15);
    let exact = parabola_exact(b, kappa);
    assert!((5e-5..2e-4).contains(&exact), "{exact}");
    check(&settings(2, 4), parabola(b, kappa), exact, "parabola, 2 dimensions");
    // 1e-6 too.
    let beta = -Normal::standard().inverse_cdf(1e-6);
    check(&settings(2, 5), plane(beta), 1e-6, "plane at 1e-6, 2 dimensions");
}

/// The four-branch system, whose failure domain is four lobes (two at distance 3, two at 4.95):
/// the surrogate's interval covers the exact probability unless no direction found a lobe, as
/// in 2 of these 9 runs (7 of 9 cover, measured; its blind spot, which subset simulation,
/// covering here, does not have).
#[test]
fn the_four_branch_system_against_subset_simulation() {
    let exact = 0.002_222_795_066_194_44;
    let mut covered = 0;
    for n in [6, 12, 20] {
        for seed in [7, 8, 9] {
            let k = Kriging { n, ..settings(2, seed) };
            let (e, _) = run(&k, four_branch, usize::MAX);
            let ok = e.ci_low <= exact && exact <= e.ci_high;
            covered += usize::from(ok);
            eprintln!(
                "four-branch, n {n}, seed {seed}: p {:.3e} [{:.3e}, {:.3e}], {} runs, sure {}, covers {ok}",
                e.p, e.ci_low, e.ci_high, e.runs, e.converged
            );
            // A batch started below max_runs is finished.
            assert!(e.runs <= k.max_runs + k.batch * (STEPS + 1), "{} runs", e.runs);
        }
    }
    assert!(covered >= 6, "{covered} of 9 intervals cover {exact}");
    // Subset simulation on the same function covers it.
    let s = Subset { n: 2000, p0: 0.1, levels: 12, seed: 7, dims: 2 };
    let mut stored: HashMap<Vec<u64>, G> = HashMap::new();
    let bits = |z: &[f64]| z.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    let sub = loop {
        match s.replay(&mut |z: &[f64]| stored.get(&bits(z)).copied()) {
            Replay::Done(e) => break *e,
            Replay::Ask(a) => {
                for (_, z) in a.z {
                    stored.insert(bits(&z), four_branch(&z));
                }
            }
        }
    };
    eprintln!("subset: p {} [{}, {}]", sub.p, sub.ci_low, sub.ci_high);
    assert!(sub.ci_low <= exact && exact <= sub.ci_high, "{sub:?}");
}

#[test]
fn a_batch_left_partial_is_finished_as_asked() {
    let k = Kriging { batch: 5, ..settings(2, 3) };
    let (whole, order_whole) = run(&k, wave(3.0, 0.5), usize::MAX);
    let (partial, order_partial) = run(&k, wave(3.0, 0.5), 2);
    assert!(whole.rounds >= 2, "{whole:?}");
    assert_eq!(whole, partial);
    let mut a = order_whole.clone();
    let mut b = order_partial.clone();
    a.sort();
    b.sort();
    assert_eq!(a, b, "the same runs");
}

#[test]
fn failed_runs_count_both_ways_and_the_nominal_jumping_is_said() {
    // Fails on a band of directions across the boundary.
    let g = move |z: &[f64]| {
        let v = wave(3.0, 0.5)(z)?;
        (z[1].abs() > 0.3 * z[0].abs()).then_some(v)
    };
    let k = Kriging { max_runs: 200, ..settings(2, 5) };
    let (e, _) = run(&k, g, usize::MAX);
    assert!(e.failed > 0, "{e:?}");
    assert!(e.ci_low <= e.p && e.p <= e.ci_high && e.surrogate_high > e.p, "{e:?}");
    let (e, order) = run(&k, |z: &[f64]| Some(-1.0 - z[0]), usize::MAX);
    assert!(e.nominal_jumps && e.p == 1.0 && e.runs == order.len(), "{e:?}");
    // No jump anywhere: it explores a direction a run until max_runs, says it found nothing
    // and bounds the share of directions that could jump (1 − 0.025^(1/k) for k run).
    let k = Kriging { max_runs: 60, ..settings(2, 6) };
    let (e, order) = run(&k, |_: &[f64]| Some(1.0), usize::MAX);
    assert!(!e.found && !e.converged && e.p == 0.0 && e.runs == order.len(), "{e:?}");
    assert!(e.runs >= 60 && e.runs <= 60 + k.batch, "{e:?}");
    let random = (e.directions - 4) as f64;
    assert!((e.ci_high - (1.0 - 0.025f64.powf(1.0 / random))).abs() < 1e-3, "{e:?}");
}
