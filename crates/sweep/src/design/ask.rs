//! What a replayed simulation asks for ([`super::subset`], [`super::design_point`]): the runs of
//! its next round, by the points of standard normal space they are at.

/// What one run gave: its g (the jump margin), or None where it failed.
pub type G = Option<f64>;

/// The runs of the next round that are not stored yet: at `level` (a level of the simulation,
/// or one of the design point's), its `step`, each with its place in the round (the sample, or
/// the chain or ray).
#[derive(Clone, Debug, PartialEq)]
pub struct Ask {
    pub level: usize,
    pub step: usize,
    pub z: Vec<(usize, Vec<f64>)>,
}
