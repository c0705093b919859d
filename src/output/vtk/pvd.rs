//! ParaView data collections (.pvd): a list of (timestep, file) that ParaView opens as one time series.
//! Appending rewrites the whole collection atomically.

use super::xml::escape;
use crate::atomic::write_atomic;
use std::io;
use std::path::Path;

/// One dataset of a collection: `file` is relative to the .pvd's folder.
#[derive(Debug, Clone, PartialEq)]
pub struct PvdEntry {
    /// Simulated time of the dataset (s).
    pub timestep: f64,
    /// The dataset's file, relative to the .pvd's folder.
    pub file: String,
}

/// Entries of an existing collection written by [`write_pvd`] (empty when the file does not exist).
pub fn read_pvd(path: &Path) -> io::Result<Vec<PvdEntry>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e),
    };
    let bad = |what: &str| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: {what}", path.display()),
        )
    };
    let mut out = Vec::new();
    for tag in text.split("<DataSet").skip(1) {
        let tag = tag.split("/>").next().unwrap_or("");
        let ts = attribute(tag, "timestep").ok_or_else(|| bad("DataSet without timestep"))?;
        let file = attribute(tag, "file").ok_or_else(|| bad("DataSet without file"))?;
        out.push(PvdEntry {
            timestep: ts.parse().map_err(|_| bad("timestep is not a number"))?,
            file: unescape(&file),
        });
    }
    Ok(out)
}

fn attribute(tag: &str, name: &str) -> Option<String> {
    let key = format!("{name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(tag[start..start + len].to_string())
}

fn unescape(s: &str) -> String {
    s.replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

/// The XML text of a collection of `entries`.
pub fn pvd_xml(entries: &[PvdEntry]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for e in entries {
        s.push_str(&format!(
            "<DataSet timestep=\"{:e}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
            e.timestep,
            escape(&e.file)
        ));
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

/// Writes the collection of `entries` to `path`, atomically.
pub fn write_pvd(path: &Path, entries: &[PvdEntry]) -> io::Result<()> {
    write_atomic(path, pvd_xml(entries).as_bytes())
}

/// Add `file` at `timestep` to the collection at `path` (created if absent). An entry for the same file
/// is replaced, so rewriting a snapshot after a restart does not duplicate it, and the entries stay in
/// time order (stable: equal times keep the order they came in), so that a resumed run, which rewrites the
/// frames after its checkpoint, leaves the collection of an uninterrupted one.
pub fn append_pvd(path: &Path, timestep: f64, file: &str) -> io::Result<()> {
    let mut entries = read_pvd(path)?;
    entries.retain(|e| e.file != file);
    entries.push(PvdEntry {
        timestep,
        file: file.to_string(),
    });
    entries.sort_by(|a, b| a.timestep.total_cmp(&b.timestep));
    write_pvd(path, &entries)
}
