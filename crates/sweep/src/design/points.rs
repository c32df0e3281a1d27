//! The points of a sampled design in the unit cube, each coordinate a function of the seed, the
//! sample's index and the dimension alone (counter-based): sample i is the same whatever the
//! thread, shard, order or resume that computes it.
//!
//! * `random`: independent uniforms from a hash of (seed, index, dimension) (SplitMix64's mixer).
//! * `lhs`: Latin hypercube: in each dimension the n samples fall one in each of n equal strata,
//!   the stratum of sample i a keyed permutation of i (Kensler's `permute`, "Correlated
//!   Multi-Jittered Sampling", Pixar 2013), jittered uniformly inside it.
//! * `sobol`: the Sobol sequence (Joe–Kuo direction numbers) with Owen scrambling and index
//!   shuffling by hash (Burley, "Practical Hash-based Owen Scrambling", JCGT 9(4) 2020; the
//!   `sobol_burley` crate), 32 bits deep, below which a uniform jitter fills the double.
//! * `saltelli`: Saltelli's design for first-order and total Sobol indices (Saltelli et al.,
//!   Comput. Phys. Commun. 181 (2010) 259): for each of n base points of a 2d-dimensional
//!   scrambled Sobol sequence, matrices A (its first d coordinates) and B (its last d), the d+2
//!   rows A, AB₁, …, AB_d, B, where AB_j is A with column j from B: SALib's order
//!   (`saltelli.sample(..., calc_second_order=False)`).
//! * `subset`: subset simulation ([`super::subset`]); its first level is independent standard
//!   normal points, their coordinates Φ(z).
//! * `kriging`: directional simulation with a surrogate ([`super::kriging`]); its rows are the
//!   nominal and its initial directions' ends, at [`super::kriging::R_MAX`].

pub use super::hash::{bits, mix, open_unit};

/// How the unit-cube points are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Random,
    Lhs,
    Sobol,
    Saltelli,
    Subset,
    Kriging,
}

impl Method {
    pub const ALL: [Method; 6] =
        [Method::Random, Method::Lhs, Method::Sobol, Method::Saltelli, Method::Subset, Method::Kriging];

    pub fn as_str(self) -> &'static str {
        match self {
            Method::Random => "random",
            Method::Lhs => "lhs",
            Method::Sobol => "sobol",
            Method::Saltelli => "saltelli",
            Method::Subset => "subset",
            Method::Kriging => "kriging",
        }
    }

    pub fn parse(s: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.as_str() == s)
    }
}

/// The longest Sobol sequence (`sobol_burley`'s index shuffle is 16 bits wide).
pub const MAX_SOBOL: usize = 1 << 16;
/// The most dimensions of a Sobol sequence (Joe–Kuo's table as `sobol_burley` ships it).
pub const MAX_SOBOL_DIMS: usize = sobol_burley::NUM_DIMENSIONS as usize;

// Streams of the hash, one per use, so that no two uses share bits.
const RANDOM: u64 = 1;
const LHS_KEY: u64 = 2;
const LHS_JITTER: u64 = 3;
const SOBOL_JITTER: u64 = 4;

/// Kensler's keyed permutation of `0..n`: `i ↦ permute(i, n, key)` is a bijection for each key
/// (a hash bijective on the next power of two, cycle-walked back into `0..n`).
pub fn permute(mut i: u32, n: u32, p: u32) -> u32 {
    let mut w = n - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170_893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | p >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < n {
            break;
        }
    }
    ((i as u64 + p as u64) % n as u64) as u32
}

/// Coordinate `d` of point `i` of the Owen-scrambled Sobol sequence with `seed`, as 32 bits
/// (what `sobol_burley::sample` computes before it rounds to an `f32`).
pub fn sobol_bits(i: u32, d: u32, seed: u32) -> u32 {
    use sobol_burley::parts::{hash, owen_scramble_rev, sobol_rev};
    let shuffled = owen_scramble_rev(i.reverse_bits(), hash(seed ^ 0x79c6_8e4a));
    let sobol = sobol_rev(shuffled, d);
    let scramble = {
        let s = seed.wrapping_mul(0x9c8f_2d3b);
        (d >> 2) ^ s ^ [0x912f_69ba, 0x174f_18ab, 0x691e_72ca, 0xb40c_c1b8][d as usize & 0b11]
    };
    owen_scramble_rev(sobol, hash(scramble)).reverse_bits()
}

/// Coordinate `d` (of `dims`) of point `i` of `n`, drawn by `method` with `seed`, in (0, 1).
pub fn coordinate(method: Method, seed: u64, n: usize, dims: usize, i: usize, d: usize) -> f64 {
    let (i64_, d64) = (i as u64, d as u64);
    match method {
        Method::Random => open_unit(bits(seed, RANDOM, i64_, d64)),
        Method::Lhs => {
            let key = bits(seed, LHS_KEY, 0, d64) as u32;
            let stratum = permute(i as u32, n as u32, key);
            (stratum as f64 + open_unit(bits(seed, LHS_JITTER, i64_, d64))) / n as f64
        }
        Method::Sobol => sobol(seed, i, d),
        Method::Saltelli => {
            // Row i of the design: base point k, row c of its d+2 (A, AB_1..AB_dims, B).
            let (k, c) = (i / (dims + 2), i % (dims + 2));
            let from_b = c == dims + 1 || c == d + 1;
            sobol(seed, k, if from_b { dims + d } else { d })
        }
        // A kriging design's rows are placed by `Design::apply`; its population's points are these.
        Method::Subset | Method::Kriging => super::subset::unit(super::subset::start(seed, i, d)),
    }
}

fn sobol(seed: u64, i: usize, d: usize) -> f64 {
    let b = sobol_bits(i as u32, d as u32, seed as u32);
    (b as f64 + open_unit(bits(seed, SOBOL_JITTER, i as u64, d as u64))) / 4_294_967_296.0
}

/// The number of design rows for `n` samples of `dims` parameters.
pub fn rows(method: Method, n: usize, dims: usize) -> usize {
    match method {
        Method::Saltelli => n * (dims + 2),
        Method::Kriging => n + 1,
        _ => n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_is_a_bijection_for_any_length() {
        for n in [1u32, 2, 3, 7, 64, 100, 1000, 4097] {
            for key in [0u32, 1, 0xdead_beef] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let j = permute(i, n, key) as usize;
                    assert!(!seen[j], "n {n} key {key}: {j} twice");
                    seen[j] = true;
                }
            }
        }
    }

    #[test]
    fn sobol_bits_are_what_the_crate_samples() {
        for (i, d, s) in [(0u32, 0u32, 0u32), (5, 3, 1), (1000, 17, 99), (65535, 63, 7)] {
            let f = (sobol_bits(i, d, s) >> 9) as f32 / 8_388_608.0;
            assert_eq!(f, sobol_burley::sample(i, d, s), "({i}, {d}, {s})");
        }
    }

    /// Latin hypercube: each dimension has exactly one point in each of n strata.
    #[test]
    fn lhs_fills_every_stratum_once() {
        let n = 997;
        for d in 0..5 {
            let mut hit = vec![0; n];
            for i in 0..n {
                hit[(coordinate(Method::Lhs, 42, n, 5, i, d) * n as f64) as usize] += 1;
            }
            assert!(hit.iter().all(|&h| h == 1), "dimension {d}");
        }
    }

    /// The published property of a (scrambled) Sobol sequence: its first 2^m points are a
    /// (t, m, s)-net in base 2, so every one-dimensional projection has one point in each of the
    /// 2^m intervals [k/2^m, (k+1)/2^m), and dimensions 0 and 1 (t = 0) have one point in each
    /// elementary box of area 2^-m (every shape 2^-a × 2^-(m-a)); Owen scrambling and the index
    /// shuffle keep this. Random points do not.
    #[test]
    fn scrambled_sobol_points_are_a_net() {
        let m = 10;
        let n = 1usize << m;
        for seed in [0u64, 1, 12345] {
            let x = |i: usize, d: usize| coordinate(Method::Sobol, seed, n, 8, i, d);
            for d in 0..8 {
                let mut hit = vec![0; n];
                for i in 0..n {
                    hit[(x(i, d) * n as f64) as usize] += 1;
                }
                assert!(hit.iter().all(|&h| h == 1), "seed {seed} dimension {d}");
            }
            for a in 0..=m {
                let (ka, kb) = (1usize << a, 1usize << (m - a));
                let mut hit = vec![0; n];
                for i in 0..n {
                    let (u, v) = ((x(i, 0) * ka as f64) as usize, (x(i, 1) * kb as f64) as usize);
                    hit[u * kb + v] += 1;
                }
                assert!(hit.iter().all(|&h| h == 1), "seed {seed} boxes 2^-{a} x 2^-{}", m - a);
            }
        }
        let mut hit = vec![0; n];
        for i in 0..n {
            hit[(coordinate(Method::Random, 0, n, 1, i, 0) * n as f64) as usize] += 1;
        }
        assert!(hit.iter().any(|&h| h != 1));
    }

    /// Integration error of a smooth function falls faster than Monte Carlo's n^-1/2: the mean
    /// of Π (1 + (x_d − ½)) over [0,1]^4 is 1; at n = 4096 the scrambled net is within 1e-2·n^-1/2
    /// over 8 seeds (measured 3e-3·n^-1/2; random points 1.0·n^-1/2).
    #[test]
    fn sobol_integrates_better_than_random() {
        let n = 4096;
        let f = |m: Method, seed: u64| {
            (0..n).map(|i| (0..4).map(|d| 0.5 + coordinate(m, seed, n, 4, i, d)).product::<f64>()).sum::<f64>()
                / n as f64
        };
        let sobol_err = (1..=8).map(|s| (f(Method::Sobol, s) - 1.0).abs()).fold(0.0, f64::max);
        let random_err = (1..=8).map(|s| (f(Method::Random, s) - 1.0).abs()).fold(0.0, f64::max);
        eprintln!("sobol {sobol_err:e}, random {random_err:e}");
        assert!(sobol_err < 1e-2 / (n as f64).sqrt(), "sobol {sobol_err:e}");
        assert!(random_err > 10.0 * sobol_err, "random {random_err:e}, sobol {sobol_err:e}");
    }

    #[test]
    fn saltelli_rows_take_columns_from_a_and_b_as_salib_does() {
        let (n, d) = (8, 3);
        let a = |k: usize, j: usize| coordinate(Method::Sobol, 5, n, 2 * d, k, j);
        let b = |k: usize, j: usize| coordinate(Method::Sobol, 5, n, 2 * d, k, d + j);
        assert_eq!(rows(Method::Saltelli, n, d), n * (d + 2));
        for k in 0..n {
            for j in 0..d {
                let row = |c: usize| coordinate(Method::Saltelli, 5, n, d, k * (d + 2) + c, j);
                assert_eq!(row(0), a(k, j));
                assert_eq!(row(d + 1), b(k, j));
                for c in 1..=d {
                    assert_eq!(row(c), if c == j + 1 { b(k, j) } else { a(k, j) }, "k {k} row {c} column {j}");
                }
            }
        }
    }
}
