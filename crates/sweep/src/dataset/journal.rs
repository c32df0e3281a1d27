//! Journals: each finished run is appended at once, as one JSON line with its checksum, to its
//! writer's journal, so that a killed writer loses only the runs in flight.
//!
//! The checksum is a tab, then the 64-bit FNV-1a hash of the JSON text in 16 hex digits; a line
//! whose text does not match its checksum (a changed digit that is still JSON, say) is skipped
//! like a torn one, and its run is computed again. A part commit removes the journal.
//! Lines are not synced one by one: a crash of the whole machine can lose the last seconds.
//! Reading skips, and reports, every line that is torn or corrupt (anywhere in the file, also
//! inside a multi-byte character); it never fails on content.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::columns::{RunRow, from_json, to_json};
use crate::error::SweepError;

/// A journal being appended to.
pub struct Journal {
    pub path: PathBuf,
    file: File,
}

impl Journal {
    /// Creates the journal (it must not exist).
    pub fn create(path: PathBuf) -> Result<Journal, SweepError> {
        let file = OpenOptions::new().write(true).create_new(true).open(&path).map_err(SweepError::io(&path))?;
        Ok(Journal { path, file })
    }
    /// Appends one run, in one write.
    pub fn append(&mut self, r: &RunRow) -> Result<(), SweepError> {
        let line = line(r);
        self.file.write_all(line.as_bytes()).map_err(SweepError::io(&self.path))
    }
    /// Removes the journal (its runs are in a part).
    pub fn remove(self) -> Result<(), SweepError> {
        drop(self.file);
        std::fs::remove_file(&self.path).map_err(SweepError::io(&self.path))
    }
}

/// The readable runs of a journal, and a note for each line skipped.
#[derive(Debug, Default)]
pub struct Read {
    pub rows: Vec<RunRow>,
    pub skipped: Vec<String>,
}

/// Reads a journal; see the module docs.
pub fn read(path: &Path, version: u32) -> Result<Read, SweepError> {
    let bytes = std::fs::read(path).map_err(SweepError::io(path))?;
    Ok(parse(&bytes, path, version))
}

/// Parses journal bytes (see [`read`]); `path` only names the file in the notes.
/// `version` is the dataset's results version (the columns added after it are absent).
pub fn parse(bytes: &[u8], path: &Path, version: u32) -> Read {
    let mut out = Read::default();
    let mut lines = bytes.split(|&b| b == b'\n').enumerate().peekable();
    while let Some((i, line)) = lines.next() {
        let last = lines.peek().is_none();
        if line.is_empty() {
            continue;
        }
        let why = if last {
            Err("torn: it ends without a newline".to_string())
        } else {
            std::str::from_utf8(line)
                .map_err(|e| format!("torn: not UTF-8 ({e})"))
                .and_then(checked)
                .and_then(|s| serde_json::from_str(s).map_err(|e| format!("not a JSON object: {e}")))
                .and_then(|j| from_json(&j, version))
        };
        match why {
            Ok(r) => out.rows.push(r),
            Err(why) => out.skipped.push(format!("{} line {}: skipped, {why}", path.display(), i + 1)),
        }
    }
    out
}

/// The journal line of one run: its JSON, a tab, the checksum, a newline.
pub fn line(r: &RunRow) -> String {
    let json = to_json(r).to_string();
    format!("{json}\t{:016x}\n", crate::id::fnv1a(json.as_bytes()))
}

/// The JSON text of a journal line whose checksum matches it.
fn checked(line: &str) -> Result<&str, String> {
    let (json, sum) = line.rsplit_once('\t').ok_or("no checksum")?;
    let want = format!("{:016x}", crate::id::fnv1a(json.as_bytes()));
    if sum != want {
        return Err(format!("its checksum {sum} does not match its text ({want}): a changed byte"));
    }
    Ok(json)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(i: u64, err: &str) -> RunRow {
        let mut r = RunRow::blank();
        r.run_id = crate::id::RunId(i);
        r.index = i;
        r.summary.error = Some(err.into());
        r
    }

    #[test]
    fn torn_lines_anywhere_are_skipped_and_reported() {
        let mut text = Vec::new();
        for i in 0..4 {
            text.extend(line(&row(i, "no consistent friction: μ_max N")).as_bytes());
        }
        let lines: Vec<usize> = text.iter().enumerate().filter(|(_, b)| **b == b'\n').map(|(i, _)| i).collect();
        // Tear line 2 inside the two-byte "μ": keep its first byte, drop the rest of the line.
        let mu = text[lines[0]..lines[1]].windows(2).position(|w| w == "μ".as_bytes()).unwrap() + lines[0];
        let mut torn = text[..=mu].to_vec();
        torn.push(b'\n');
        torn.extend(&text[lines[1] + 1..]);
        // And the last line torn halfway, without its newline.
        torn.truncate(torn.len() - 40);
        let r = parse(&torn, Path::new("j"), wiper_core::RESULTS_VERSION);
        assert_eq!(r.rows.iter().map(|r| r.index).collect::<Vec<_>>(), vec![0, 2]);
        assert_eq!(r.skipped.len(), 2, "{:?}", r.skipped);
        assert!(r.skipped[0].contains("line 2") && r.skipped[0].contains("UTF-8"), "{:?}", r.skipped);
        assert!(r.skipped[1].contains("line 4") && r.skipped[1].contains("newline"), "{:?}", r.skipped);
        // Garbage that is valid UTF-8 but not a row is skipped too.
        let r = parse(b"{\"run_id\": 1}\n\xff\xfe\n", Path::new("j"), wiper_core::RESULTS_VERSION);
        assert!(r.rows.is_empty() && r.skipped.len() == 2);
    }

    /// 1,000 random single-bit flips in a journal: every flipped line is skipped and named (its
    /// run is computed again), also a changed digit that is still valid JSON; the other lines
    /// are read as written.
    #[test]
    fn no_flipped_bit_is_recovered_as_a_run() {
        let rows: Vec<RunRow> = (0..8).map(|i| row(i, "x")).collect();
        let text: Vec<u8> = rows.iter().flat_map(|r| line(r).into_bytes()).collect();
        let line_of = |k: usize| text[..k].iter().filter(|&&b| b == b'\n').count();
        let mut state = 0x9e3779b97f4a7c15u64;
        let (mut json_still, mut caught) = (0, 0);
        for _ in 0..1000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let k = (state >> 11) as usize % text.len();
            let mut flipped = text.clone();
            flipped[k] ^= 1 << (state % 8);
            let r = parse(&flipped, Path::new("j"), wiper_core::RESULTS_VERSION);
            let hit = line_of(k);
            // (Rows compared by their JSON: NaN fields are not equal to themselves.)
            let known: Vec<String> = rows.iter().map(|x| to_json(x).to_string()).collect();
            assert!(
                r.rows.iter().all(|x| known.contains(&to_json(x).to_string())),
                "a flipped bit at byte {k} was read as a run"
            );
            assert!(!r.rows.iter().any(|x| x.index == hit as u64) || text[k] == b'\n', "line {hit} kept");
            caught += usize::from(!r.skipped.is_empty());
            let still = flipped.split(|&b| b == b'\n').nth(hit).and_then(|l| std::str::from_utf8(l).ok());
            json_still += usize::from(still.is_some_and(|l| {
                l.rsplit_once('\t').is_some_and(|(j, _)| serde_json::from_str::<serde_json::Value>(j).is_ok())
            }));
        }
        assert!(caught >= 990, "{caught} of 1000 flips named");
        assert!(json_still > 100, "only {json_still} flips left valid JSON: the checksum is what catches those");
    }
}
