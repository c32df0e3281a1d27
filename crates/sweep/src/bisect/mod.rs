//! The search for jump / no-jump transitions along one parameter: a coarse scan (or predicted
//! brackets confirmed by runs), then bisection of every bracket, down to a tolerance.
//!
//! By continuation, the brackets are predicted from neighbouring lines and confirmed by runs;
//! bisection narrows every bracket where the outcome changes. Pure: the caller evaluates the
//! points each round asks for (in parallel, for many searches at once) and feeds them back.
//!
//! Modules: `bracket` (outcomes, brackets, transitions, predictions), `search` (the search of
//! one line) and `probe` (a prediction being confirmed).

mod bracket;
mod probe;
mod search;

pub use bracket::{BracketState, Outcome, Prediction, Transition};
pub use search::Search;

#[cfg(test)]
mod tests;
