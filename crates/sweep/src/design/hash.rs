//! Counter-based random numbers: each a hash of (seed, stream, index, dimension), so that any
//! sample is the same whatever the thread, shard, order or resume that draws it.

/// SplitMix64's finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
pub fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A hash of (seed, stream, index, dimension): counter-based random bits.
pub fn bits(seed: u64, stream: u64, i: u64, d: u64) -> u64 {
    mix(mix(mix(mix(seed ^ 0x243f_6a88_85a3_08d3) ^ stream) ^ i) ^ d)
}

/// 53 random bits as a double strictly inside (0, 1).
pub fn open_unit(b: u64) -> f64 {
    ((b >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}
