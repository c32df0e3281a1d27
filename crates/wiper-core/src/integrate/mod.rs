//! Time integration: the Dormand-Prince 5(4) pair with dense output, its step-size controller,
//! and the slack-variable step that lands a trajectory on an event surface.

pub mod controller;
pub mod dopri5;
pub mod slack;
