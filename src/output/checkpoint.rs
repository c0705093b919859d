//! Binary checkpoints: a header (magic with the format version, program version, the byte length of every
//! append-only table the checkpoint covers, payload length, FNV-1a checksum) and the postcard encoding of the
//! complete state. f64 values are stored as their bits, so a restart is exact; the tables are truncated back
//! to their recorded lengths on resume, so they too continue bitwise.

use serde::{Serialize, de::DeserializeOwned};
use std::path::Path;

/// Format 2 added the table of covered file lengths after the program version.
pub(crate) const MAGIC: &[u8; 8] = b"UNSATCK2";

/// Longest file name in the table of covered lengths (a bound for the reader, not a limit anyone meets).
const MAX_NAME: usize = 255;
/// Most entries in the table of covered lengths.
const MAX_FILES: usize = 64;

/// The byte length of one file that a checkpoint covers: the file as it was when the checkpoint was written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Covered {
    /// The file's name inside the run folder.
    pub name: String,
    /// Its length in bytes.
    pub len: u64,
}

/// A checkpoint that could not be written or read back.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file could not be written or read.
    #[error("{path}: {source}")]
    Io {
        /// The file's path.
        path: String,
        /// What the system said.
        source: std::io::Error,
    },
    /// The file does not start with a checkpoint header.
    #[error("{path}: not a checkpoint of this program (bad header)")]
    BadHeader {
        /// The file's path.
        path: String,
    },
    /// The checkpoint was written by another build.
    #[error(
        "{path}: written by unsatdem {found}, this is {expected}: resume with the build that wrote it"
    )]
    Version {
        /// The file's path.
        path: String,
        /// The build that wrote it.
        found: String,
        /// This build.
        expected: String,
    },
    /// The payload's length or checksum does not match the header.
    #[error("{path}: damaged (length or checksum mismatch)")]
    Damaged {
        /// The file's path.
        path: String,
    },
    /// The payload does not decode as the state.
    #[error("{path}: cannot decode: {message}")]
    Decode {
        /// The file's path.
        path: String,
        /// What the decoder said.
        message: String,
    },
}

/// The build a checkpoint belongs to: the program version and commit. The binary layout follows the code,
/// so a checkpoint is read only by the build that wrote it.
pub fn build_id() -> String {
    format!("{} ({})", crate::VERSION, crate::COMMIT)
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Encode `state` with the header, covering no file.
pub fn encode<T: Serialize>(state: &T) -> Vec<u8> {
    encode_covering(state, &[])
}

/// Encode `state` with the header and the lengths of the files it covers. The checksum covers the table of
/// lengths and the payload.
pub fn encode_covering<T: Serialize>(state: &T, files: &[Covered]) -> Vec<u8> {
    frame_covering(
        &postcard::to_stdvec(state).expect("state serialises"),
        files,
    )
}

/// The checkpoint file of an encoded payload that covers no file: this build's header (magic, build,
/// lengths, checksum) and the payload. The fuzz targets frame arbitrary payloads with it, so that they reach
/// the decoder itself.
pub fn frame(payload: &[u8]) -> Vec<u8> {
    frame_covering(payload, &[])
}

/// The checkpoint file of an encoded payload and the lengths of the files it covers.
fn frame_covering(payload: &[u8], files: &[Covered]) -> Vec<u8> {
    let build = build_id();
    let version = build.as_bytes();
    let mut table = Vec::with_capacity(4 + files.len() * 32);
    table.extend_from_slice(&(files.len() as u32).to_le_bytes());
    for f in files {
        table.extend_from_slice(&(f.name.len() as u32).to_le_bytes());
        table.extend_from_slice(f.name.as_bytes());
        table.extend_from_slice(&f.len.to_le_bytes());
    }
    let mut out = Vec::with_capacity(payload.len() + table.len() + 64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(version.len() as u32).to_le_bytes());
    out.extend_from_slice(version);
    out.extend_from_slice(&table);
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a_pair(&table, payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// FNV-1a of `a` followed by `b`.
fn fnv1a_pair(a: &[u8], b: &[u8]) -> u64 {
    let mut h = fnv1a(a);
    for &x in b {
        h ^= x as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Write a checkpoint atomically.
pub fn write_checkpoint<T: Serialize>(path: &Path, state: &T) -> Result<(), CheckpointError> {
    write_checkpoint_covering(path, state, &[])
}

/// Write a checkpoint atomically, with the lengths of the files it covers.
pub fn write_checkpoint_covering<T: Serialize>(
    path: &Path,
    state: &T,
    files: &[Covered],
) -> Result<(), CheckpointError> {
    crate::atomic::write_atomic(path, &encode_covering(state, files)).map_err(|source| {
        CheckpointError::Io {
            path: path.display().to_string(),
            source,
        }
    })
}

/// Read and verify a checkpoint.
pub fn read_checkpoint<T: DeserializeOwned>(path: &Path) -> Result<T, CheckpointError> {
    read_checkpoint_covering(path).map(|(state, _)| state)
}

/// Read and verify a checkpoint, with the lengths of the files it covers.
pub fn read_checkpoint_covering<T: DeserializeOwned>(
    path: &Path,
) -> Result<(T, Vec<Covered>), CheckpointError> {
    let p = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
        path: p.clone(),
        source,
    })?;
    decode_checkpoint(&bytes, &p)
}

/// Verify and decode the bytes of a checkpoint file; `origin` names it in errors. Damaged or hostile bytes
/// give an error, never a panic (the fuzz targets in `fuzz/` check it).
pub fn decode_checkpoint<T: DeserializeOwned>(
    bytes: &[u8],
    origin: &str,
) -> Result<(T, Vec<Covered>), CheckpointError> {
    let p = origin.to_string();
    decode(bytes).map_err(|e| match e {
        DecodeFail::Header => CheckpointError::BadHeader { path: p },
        DecodeFail::Version(found) => CheckpointError::Version {
            path: p,
            found,
            expected: build_id(),
        },
        DecodeFail::Damaged => CheckpointError::Damaged { path: p },
        DecodeFail::Decode(message) => CheckpointError::Decode { path: p, message },
    })
}

enum DecodeFail {
    Header,
    Version(String),
    Damaged,
    Decode(String),
}

fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<(T, Vec<Covered>), DecodeFail> {
    let take = |b: &[u8], at: usize, n: usize| {
        b.get(at..at + n)
            .ok_or(DecodeFail::Damaged)
            .map(|s| s.to_vec())
    };
    // Every format so far starts with the magic, the length of the program version and the version.
    if bytes.len() < 12 || bytes[..7] != MAGIC[..7] {
        return Err(DecodeFail::Header);
    }
    let vlen = u32::from_le_bytes(take(bytes, 8, 4)?.try_into().unwrap()) as usize;
    let version = String::from_utf8_lossy(&take(bytes, 12, vlen)?).into_owned();
    if version != build_id() || bytes[7] != MAGIC[7] {
        return Err(DecodeFail::Version(version));
    }
    let table_at = 12 + vlen;
    let (files, at) = covered_table(bytes, table_at)?;
    let len = u64::from_le_bytes(take(bytes, at, 8)?.try_into().unwrap()) as usize;
    let sum = u64::from_le_bytes(take(bytes, at + 8, 8)?.try_into().unwrap());
    let payload = bytes.get(at + 16..).ok_or(DecodeFail::Damaged)?;
    if payload.len() != len || fnv1a_pair(&bytes[table_at..at], payload) != sum {
        return Err(DecodeFail::Damaged);
    }
    let state = postcard::from_bytes(payload).map_err(|e| DecodeFail::Decode(e.to_string()))?;
    Ok((state, files))
}

/// The table of covered lengths that starts at `at`, and where it ends. Counts and name lengths are bounded
/// before anything is allocated for them, so a damaged header cannot ask for gigabytes.
fn covered_table(bytes: &[u8], mut at: usize) -> Result<(Vec<Covered>, usize), DecodeFail> {
    let u32_at = |at: usize| -> Result<usize, DecodeFail> {
        let b = bytes.get(at..at + 4).ok_or(DecodeFail::Damaged)?;
        Ok(u32::from_le_bytes(b.try_into().expect("4 bytes")) as usize)
    };
    let n = u32_at(at)?;
    if n > MAX_FILES {
        return Err(DecodeFail::Damaged);
    }
    at += 4;
    let mut files = Vec::with_capacity(n);
    for _ in 0..n {
        let name_len = u32_at(at)?;
        if name_len > MAX_NAME {
            return Err(DecodeFail::Damaged);
        }
        let name = bytes
            .get(at + 4..at + 4 + name_len)
            .ok_or(DecodeFail::Damaged)?;
        let name = String::from_utf8(name.to_vec()).map_err(|_| DecodeFail::Damaged)?;
        at += 4 + name_len;
        let len = bytes.get(at..at + 8).ok_or(DecodeFail::Damaged)?;
        files.push(Covered {
            name,
            len: u64::from_le_bytes(len.try_into().expect("8 bytes")),
        });
        at += 8;
    }
    Ok((files, at))
}
