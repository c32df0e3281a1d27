//! Numerical helpers with no physics in them: the scalar types the model is generic over (a
//! forward-mode dual number for exact time derivatives), the small linear solves, and the cubic
//! Hermite interpolant that event detection and the metrics sample. Uses nothing else of the crate.

pub mod hermite;
pub mod linalg;
pub mod real;
