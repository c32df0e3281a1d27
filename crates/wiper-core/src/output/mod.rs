//! What a run produces: its summary metrics, its located events and trace, and the recorder that
//! gathers them as the run goes (with what an observer of each step sees). Uses `model`, the
//! guards' names of `events` and `numeric`; never the loop that calls it.

pub mod chatter;
pub mod record;
pub mod recorder;
pub mod summary;
