//! Events: the event functions ("guards") of each discrete state and their names, what a smooth
//! regime must offer to have its events found (`regime`), detection of a crossing inside a step,
//! and its location to round-off (Illinois on the dense output, then the slack-variable method of
//! Section 4.1). Uses `model`, `integrate` and `numeric`; knows nothing of the run that steps.

pub mod detect;
pub mod functions;
pub mod guard;
pub mod locate;
pub mod regime;
