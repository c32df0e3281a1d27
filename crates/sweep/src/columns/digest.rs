//! The checksum of a part's rows that every part carries in its metadata.

use super::json::json_of;
use super::row::RunRow;

/// A checksum of the rows of a part of results version `version`: 64-bit FNV-1a over each row's
/// JSON text ([`to_json`](super::to_json)) and a newline, in order, of every column the part holds but the
/// derived `origin` (added after checksums, and never taken into them). Every single changed
/// byte of that text changes it (each step of FNV-1a is a bijection of the state), so a changed
/// value of any of those columns shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Digest {
    hash: u64,
    rows: u64,
    version: u32,
}

impl Digest {
    /// The digest of no rows, of a part of results version `version`.
    pub fn new(version: u32) -> Digest {
        Digest { hash: 0xcbf29ce484222325, rows: 0, version }
    }
    /// The digest of `rows`, of a part of results version `version`.
    pub fn of<'a>(rows: impl IntoIterator<Item = &'a RunRow>, version: u32) -> Digest {
        let mut d = Digest::new(version);
        for r in rows {
            d.add(r);
        }
        d
    }
    /// Adds one row.
    pub fn add(&mut self, r: &RunRow) {
        let v = self.version;
        for b in json_of(r, |c| c.name != "origin" && c.since() <= v).to_string().bytes().chain(std::iter::once(b'\n'))
        {
            self.hash = (self.hash ^ u64::from(b)).wrapping_mul(0x100000001b3);
        }
        self.rows += 1;
    }
    /// As stored in a part's metadata: `ROWS:HASH` (hash in 16 hex digits).
    pub fn text(&self) -> String {
        format!("{}:{:016x}", self.rows, self.hash)
    }
}
