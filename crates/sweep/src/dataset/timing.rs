//! When each run of a part finished and how long it took to compute: the part's
//! `wiper_jump.timing` metadata, read by `sweep report`. Wall times differ from machine to
//! machine, so they live in the metadata and never in a column. A compaction or merge carries
//! each entry over to one of its new parts; the runs recovered from a dead writer's journal have
//! none.

use parquet::file::metadata::KeyValue;
use serde::{Deserialize, Serialize};

use crate::columns::RunRow;

/// The metadata key.
pub const KEY: &str = "wiper_jump.timing";

/// The runs one writer committed in one part: for each, when it finished (Unix time, s) and
/// its wall time (s).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    pub writer: String,
    pub finished: Vec<f64>,
    pub seconds: Vec<f64>,
}

impl Timing {
    /// The timing of `rows` committed by writer `tag`, each finished at `finished(row)`; none
    /// if no row was computed here.
    pub fn of(tag: &str, rows: &[RunRow], finished: impl Fn(&RunRow) -> Option<f64>) -> Option<Timing> {
        let mut t = Timing { writer: tag.to_string(), ..Timing::default() };
        for r in rows {
            if let (Some(s), Some(f)) = (r.seconds, finished(r)) {
                t.finished.push((f * 1e3).round() / 1e3);
                t.seconds.push((s * 1e5).round() / 1e5);
            }
        }
        (!t.finished.is_empty()).then_some(t)
    }
}

/// The metadata entry of `timings`.
pub fn entry(timings: &[Timing]) -> KeyValue {
    KeyValue::new(KEY.to_string(), serde_json::to_string(timings).expect("plain values"))
}

/// The timings a part's metadata holds (none if it has no entry or an unreadable one).
pub fn read(meta: &[KeyValue]) -> Vec<Timing> {
    crate::parquet_io::metadata_value(meta, KEY).and_then(|v| serde_json::from_str(&v).ok()).unwrap_or_default()
}

/// The Unix time now, s.
pub fn now() -> f64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64())
}
