//! The seal of a part: the XXH64 of every byte of the file, stored in its own footer.
//!
//! A part is written with [`placeholder`] (sixteen `0`s) as the value of [`SEAL_KEY`] in its
//! key-value metadata; [`seal`] then hashes the whole file as written (the placeholder in
//! place) and writes the hash, in 16 hex digits, over the placeholder. [`check`] finds the
//! value again in the footer, puts the placeholder back in a copy and hashes that: every byte
//! of the file but the sixteen of the seal is hashed, and those sixteen are compared, so a
//! changed byte anywhere (data pages, page headers, the Thrift footer, the ARROW:schema, the
//! other metadata) is found, and a part that passes is byte for byte the one its writer wrote.
//!
//! The value is located in the footer's Thrift compact encoding of `KeyValue`: the key's bytes,
//! then the header of field 2 (a binary, `0x18`) and its length (16, `0x10`), then the value.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;

use parquet::file::metadata::KeyValue;

use crate::error::SweepError;

/// The metadata key of a part's seal.
pub const SEAL_KEY: &str = "wiper_jump.file_xxh64";

/// The value a part is written with, before [`seal`] replaces it.
const PLACEHOLDER: [u8; 16] = *b"0000000000000000";
/// The Thrift compact bytes between the key and the value: field 2, binary, length 16.
const BETWEEN: [u8; 2] = [0x18, 0x10];
/// The seed of the hash.
const SEED: u64 = 0;

/// What [`check`] found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Seal {
    /// The seal is there and every byte matches it.
    Intact,
    /// The part carries no seal (written before seals, or not by this tool).
    Absent,
}

/// The metadata entry a part is written with, replaced by its seal once it is complete.
pub fn placeholder() -> KeyValue {
    KeyValue::new(SEAL_KEY.to_string(), String::from_utf8(PLACEHOLDER.to_vec()).expect("ASCII"))
}

/// Whether `meta` asks for a seal (holds [`SEAL_KEY`]).
pub fn wanted(meta: &[KeyValue]) -> bool {
    meta.iter().any(|kv| kv.key == SEAL_KEY)
}

/// The offset of the seal's value in `data` (a whole Parquet file), if its footer holds
/// exactly one; an error message if the file's frame is broken or the key is there twice.
fn locate(data: &[u8]) -> Result<Option<usize>, String> {
    let n = data.len();
    if n < 12 || &data[..4] != b"PAR1" || &data[n - 4..] != b"PAR1" {
        return Err("not a Parquet file (its magic bytes are wrong)".into());
    }
    let footer_len = u32::from_le_bytes(data[n - 8..n - 4].try_into().expect("4 bytes")) as usize;
    if footer_len + 12 > n {
        return Err(format!("its footer length ({footer_len} bytes) exceeds the file"));
    }
    let (start, footer) = (n - 8 - footer_len, &data[n - 8 - footer_len..n - 8]);
    let mut pattern = SEAL_KEY.as_bytes().to_vec();
    pattern.extend_from_slice(&BETWEEN);
    let hits: Vec<usize> = memchr::memmem::find_iter(footer, &pattern).take(2).collect();
    match hits.as_slice() {
        [] => Ok(None),
        [i] if i + pattern.len() + 16 <= footer.len() => Ok(Some(start + i + pattern.len())),
        [_] => Err("its seal is cut off".into()),
        _ => Err("its footer holds the seal's key twice".into()),
    }
}

/// The hash of `data` with the placeholder at `at`.
fn hash_with_placeholder(data: &[u8], at: usize) -> u64 {
    let mut h = twox_hash::XxHash64::with_seed(SEED);
    std::hash::Hasher::write(&mut h, &data[..at]);
    std::hash::Hasher::write(&mut h, &PLACEHOLDER);
    std::hash::Hasher::write(&mut h, &data[at + 16..]);
    std::hash::Hasher::finish(&h)
}

/// Seals the complete Parquet file at `path`, written with [`placeholder`], and syncs it.
pub fn seal(path: &Path) -> Result<(), SweepError> {
    let io = |e| SweepError::io(path)(e);
    let mut f = File::options().read(true).write(true).open(path).map_err(&io)?;
    let mut data = Vec::new();
    f.read_to_end(&mut data).map_err(&io)?;
    let bad = |why: String| SweepError::File { path: path.to_path_buf(), msg: format!("cannot seal the part: {why}") };
    let at = locate(&data).map_err(bad)?.ok_or_else(|| bad("it was written without a placeholder".into()))?;
    if data[at..at + 16] != PLACEHOLDER {
        return Err(bad("it is sealed already".into()));
    }
    let hex = format!("{:016x}", hash_with_placeholder(&data, at));
    f.seek(SeekFrom::Start(at as u64)).map_err(&io)?;
    f.write_all(hex.as_bytes()).map_err(&io)?;
    f.sync_all().map_err(&io)
}

/// Checks the seal of the Parquet file `bytes`: [`Seal::Intact`], [`Seal::Absent`], or why it
/// does not hold.
pub fn check_bytes(data: &[u8]) -> Result<Seal, String> {
    let Some(at) = locate(data)? else { return Ok(Seal::Absent) };
    // Compared as the text written (lowercase hex), so that no flip of a letter's case passes.
    let read = format!("{:016x}", hash_with_placeholder(data, at));
    if read.as_bytes() != &data[at..at + 16] {
        let stored = String::from_utf8_lossy(&data[at..at + 16]);
        return Err(format!("its bytes do not match their seal ({stored} stored, {read} read)"));
    }
    Ok(Seal::Intact)
}

/// Checks the seal of the part at `path` ([`check_bytes`]); an error names the part.
pub fn check(path: &Path) -> Result<Seal, SweepError> {
    let data = std::fs::read(path).map_err(SweepError::io(path))?;
    check_bytes(&data).map_err(|why| SweepError::File {
        path: path.to_path_buf(),
        msg: format!(
            "{why}: this part is damaged; move it out of the dataset and run again with --resume to recompute its runs"
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small sealed part: a one-column Parquet file with the placeholder, sealed.
    fn sealed_file(dir: &Path) -> std::path::PathBuf {
        use std::sync::Arc;
        let schema = Arc::new(arrow_schema::Schema::new(vec![arrow_schema::Field::new(
            "x",
            arrow_schema::DataType::Float64,
            false,
        )]));
        let col = Arc::new(arrow_array::Float64Array::from(vec![1.0, 2.5, -3.0]));
        let batch = arrow_array::RecordBatch::try_new(schema, vec![col]).unwrap();
        let meta = vec![KeyValue::new("a".to_string(), "b".to_string()), placeholder()];
        crate::parquet_io::write_file(dir, "p.parquet", &batch, meta).unwrap()
    }

    #[test]
    fn every_single_bit_flip_breaks_the_seal() {
        let dir = tempfile::tempdir().unwrap();
        let path = sealed_file(dir.path());
        let data = std::fs::read(&path).unwrap();
        assert_eq!(check_bytes(&data), Ok(Seal::Intact));
        // No flip leaves the seal intact; those that lose the key (in it, or in the frame that
        // finds the footer) leave none, which the part's row checksum refuses (its word
        // "sealed", `verify`).
        let (mut intact, mut absent) = (0, 0);
        for bit in 0..data.len() * 8 {
            let mut d = data.clone();
            d[bit / 8] ^= 1 << (bit % 8);
            match check_bytes(&d) {
                Ok(Seal::Intact) => intact += 1,
                Ok(Seal::Absent) => absent += 1,
                Err(_) => {}
            }
        }
        assert_eq!(intact, 0);
        assert!(absent < 300, "{absent}");
        assert!(data.len() * 8 > 1000, "a real file ({} bytes)", data.len());
    }

    #[test]
    fn a_file_without_the_key_is_absent_and_cannot_be_sealed() {
        let dir = tempfile::tempdir().unwrap();
        let path = sealed_file(dir.path());
        assert_eq!(check(&path).unwrap(), Seal::Intact);
        assert!(seal(&path).unwrap_err().to_string().contains("sealed already"));
        assert!(check_bytes(b"PAR1....PAR1").is_err());
    }
}
