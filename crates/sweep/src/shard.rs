//! A shard of a plan: every `count`-th run from the `index`-th. 0-based in code, written `K/N`
//! with K = index + 1 on the command line, in files and in messages.

use crate::error::SweepError;

/// The most shards a plan may be split into.
pub const MAX_SHARDS: usize = 1_000_000;

/// One shard of a plan (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Shard {
    /// Which shard, from 0.
    pub index: usize,
    /// How many shards the plan is split into.
    pub count: usize,
}

impl Shard {
    /// The whole plan.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `K/N` (1 ≤ K ≤ N ≤ [`MAX_SHARDS`]).
    pub fn parse(s: &str) -> Result<Shard, SweepError> {
        let bad = || SweepError::Usage(format!("--shard expects K/N with 1 ≤ K ≤ N (e.g. 2/8), got `{s}`"));
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if n == 0 || k == 0 || k > n {
            return Err(bad());
        }
        if n > MAX_SHARDS {
            return Err(SweepError::Usage(format!("--shard: N must be at most {MAX_SHARDS}, got {n}")));
        }
        Ok(Shard { index: k - 1, count: n })
    }

    /// Whether the plan is split at all.
    pub fn is_split(self) -> bool {
        self.count > 1
    }

    /// Whether this shard and `other` share a run (every n-th from the k-th).
    pub fn overlaps(self, other: Shard) -> bool {
        let g = gcd(self.count, other.count);
        self.index % g == other.index % g
    }
}

impl Default for Shard {
    /// The whole plan.
    fn default() -> Shard {
        Shard::ALL
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index + 1, self.count)
    }
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(index: usize, count: usize) -> Shard {
        Shard { index, count }
    }

    #[test]
    fn overlap_is_exact() {
        for (a, b) in [(s(0, 1), s(3, 4)), (s(1, 4), s(1, 2)), (s(0, 2), s(2, 4)), (s(1, 3), s(1, 3))] {
            assert!(a.overlaps(b), "{a} {b}");
            assert!((0..24).any(|i| i % a.count == a.index && i % b.count == b.index));
        }
        for (a, b) in [(s(0, 2), s(1, 2)), (s(0, 4), s(1, 2)), (s(2, 4), s(1, 2))] {
            assert!(!a.overlaps(b), "{a} {b}");
            assert!(!(0..24).any(|i| i % a.count == a.index && i % b.count == b.index));
        }
    }

    #[test]
    fn parses_what_it_prints_and_refuses_the_rest() {
        assert_eq!(Shard::parse("2/8").unwrap(), s(1, 8));
        assert_eq!(Shard::parse(&s(1, 8).to_string()).unwrap(), s(1, 8));
        for bad in ["0/8", "9/8", "1/0", "8", "a/b", "1/4611686018427387904"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
