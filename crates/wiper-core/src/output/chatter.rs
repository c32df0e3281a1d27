//! The chatter rate of a run continued after its jump: how often its lift-offs repeat.

/// Lift-offs less than this many holder periods apart belong to one chatter episode.
pub const CHATTER_WINDOW: f64 = 0.05;

/// Lift-offs per second over the episodes in which they repeat: lift-offs (times, rising) less
/// than `window` apart form an episode; Σ (k − 1) / Σ (last − first) over episodes of k ≥ 2.
pub fn chatter_rate(lift_offs: &[f64], window: f64) -> Option<f64> {
    let (mut intervals, mut span) = (0u64, 0.0);
    let mut first = 0;
    for i in 1..=lift_offs.len() {
        if i == lift_offs.len() || lift_offs[i] - lift_offs[i - 1] >= window {
            if i - first >= 2 {
                intervals += (i - first - 1) as u64;
                span += lift_offs[i - 1] - lift_offs[first];
            }
            first = i;
        }
    }
    (intervals > 0 && span > 0.0).then(|| intervals as f64 / span)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chatter_rate_counts_only_repeating_episodes() {
        // One isolated lift-off, then an episode of 5 at 100 Hz, then one of 3 at 50 Hz.
        let mut t = vec![0.1];
        t.extend((0..5).map(|k| 1.0 + 0.01 * k as f64));
        t.extend((0..3).map(|k| 2.0 + 0.02 * k as f64));
        let r = chatter_rate(&t, 0.125).unwrap();
        assert!((r - 6.0 / (0.04 + 0.04)).abs() < 1e-9, "{r}");
        assert_eq!(chatter_rate(&[0.1, 0.5, 0.9], 0.125), None);
        assert_eq!(chatter_rate(&[], 0.125), None);
        assert!((chatter_rate(&[1.0, 1.05], 0.125).unwrap() - 20.0).abs() < 1e-9);
    }
}
