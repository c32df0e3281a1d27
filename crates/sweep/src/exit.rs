//! The exit statuses of the `sweep` binary: one table, which docs/cli.md lists (tested).

/// Done: the shard or the command completed (failed runs are rows, counted in the report).
pub const SUCCESS: u8 = 0;
/// Interrupted by one signal, the finished runs stored; from `status` and `summary`: the dataset
/// is incomplete.
pub const INTERRUPTED: u8 = 1;
/// From `status` and `summary`: the dataset is incomplete (the same code as [`INTERRUPTED`]).
pub const INCOMPLETE: u8 = 1;
/// An error (bad input, a refused request, a file that cannot be read or written; nothing
/// half-done is left); from `status`: a part that cannot be verified.
pub const ERROR: u8 = 2;
/// From `status`: a run is stored twice.
pub const DUPLICATED: u8 = 3;
/// A second signal, or a run still going a second after the first, cut the runs in flight;
/// the journals keep the finished ones for `--resume`.
pub const CUT: u8 = 130;

/// Every exit status, in increasing order.
pub const ALL: [u8; 5] = [SUCCESS, INTERRUPTED, ERROR, DUPLICATED, CUT];
