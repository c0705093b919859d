//! Binary checkpoints: a header (magic, format version, program version, payload length, FNV-1a checksum)
//! and the postcard encoding of the complete state. f64 values are stored as their bits, so a restart is exact.

use serde::{Serialize, de::DeserializeOwned};
use std::path::Path;

/// The first bytes of every checkpoint.
pub(crate) const MAGIC: &[u8; 8] = b"UNSATCK1";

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

/// Encode `state` with the header.
pub fn encode<T: Serialize>(state: &T) -> Vec<u8> {
    frame(&postcard::to_stdvec(state).expect("state serialises"))
}

/// The checkpoint file of an encoded payload: this build's header (magic, build, length, checksum) and the
/// payload. The fuzz targets frame arbitrary payloads with it, so that they reach the decoder itself.
pub fn frame(payload: &[u8]) -> Vec<u8> {
    let build = build_id();
    let version = build.as_bytes();
    let mut out = Vec::with_capacity(payload.len() + 64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(version.len() as u32).to_le_bytes());
    out.extend_from_slice(version);
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// Write a checkpoint atomically.
pub fn write_checkpoint<T: Serialize>(path: &Path, state: &T) -> Result<(), CheckpointError> {
    crate::atomic::write_atomic(path, &encode(state)).map_err(|source| CheckpointError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Read and verify a checkpoint.
pub fn read_checkpoint<T: DeserializeOwned>(path: &Path) -> Result<T, CheckpointError> {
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
) -> Result<T, CheckpointError> {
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

fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, DecodeFail> {
    let take = |b: &[u8], at: usize, n: usize| {
        b.get(at..at + n)
            .ok_or(DecodeFail::Damaged)
            .map(|s| s.to_vec())
    };
    if bytes.len() < 12 || &bytes[..8] != MAGIC {
        return Err(DecodeFail::Header);
    }
    let vlen = u32::from_le_bytes(take(bytes, 8, 4)?.try_into().unwrap()) as usize;
    let version = String::from_utf8_lossy(&take(bytes, 12, vlen)?).into_owned();
    if version != build_id() {
        return Err(DecodeFail::Version(version));
    }
    let at = 12 + vlen;
    let len = u64::from_le_bytes(take(bytes, at, 8)?.try_into().unwrap()) as usize;
    let sum = u64::from_le_bytes(take(bytes, at + 8, 8)?.try_into().unwrap());
    let payload = bytes.get(at + 16..).ok_or(DecodeFail::Damaged)?;
    if payload.len() != len || fnv1a(payload) != sum {
        return Err(DecodeFail::Damaged);
    }
    postcard::from_bytes(payload).map_err(|e| DecodeFail::Decode(e.to_string()))
}
