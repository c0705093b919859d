//! The packing CSV: header `x,y,z,radius` (metres; `r` is accepted for `radius`), `#` comment lines,
//! and an optional `# box x0,y0,z0,x1,y1,z1` comment that records the sample walls.

use super::{Aabb, Packing, pairs_within};
use crate::table::{Exp, TableError, table_string};
use glam::DVec3;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// A packing file that cannot be read or does not describe a valid packing.
#[derive(Debug, thiserror::Error)]
pub enum PackingError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file's path.
        path: String,
        /// What the system said.
        source: std::io::Error,
    },
    /// A line that is not a valid sphere row.
    #[error("line {line}: {reason}")]
    Line {
        /// Line number (from 1).
        line: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// No header line before the first row of numbers.
    #[error("no header line `x,y,z,radius` found")]
    NoHeader,
    /// The header lacks this column.
    #[error("header lacks column `{0}` (expected x,y,z,radius)")]
    MissingColumn(&'static str),
    /// A header but no sphere row.
    #[error("no spheres")]
    Empty,
    /// Two spheres one inside the other.
    #[error(
        "line {line_a} and line {line_b}: one sphere lies inside the other (centre distance {d:e} m, radii {ra:e} m and {rb:e} m)"
    )]
    Nested {
        /// Line of the first sphere.
        line_a: usize,
        /// Line of the second sphere.
        line_b: usize,
        /// Centre distance (m).
        d: f64,
        /// Radius of the first sphere (m).
        ra: f64,
        /// Radius of the second sphere (m).
        rb: f64,
    },
}

/// Read and validate a packing file.
pub fn read_packing(path: &Path) -> Result<Packing, PackingError> {
    let text = std::fs::read_to_string(path).map_err(|source| PackingError::Io {
        path: path.display().to_string(),
        source,
    })?;
    read_packing_str(&text)
}

/// Parse and validate packing text (see the module doc for the format).
pub fn read_packing_str(text: &str) -> Result<Packing, PackingError> {
    let mut cols: Option<[usize; 4]> = None;
    let mut ncols = 0;
    let mut bounds = None;
    let mut centres = Vec::new();
    let mut radii = Vec::new();
    let mut lines = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line_no = k + 1;
        let line = raw.trim();
        if line.is_empty() {
            continue;
        }
        if let Some(comment) = line.strip_prefix('#') {
            if let Some(b) = comment.trim().strip_prefix("box") {
                bounds = Some(parse_box(b, line_no)?);
            }
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let Some(c) = cols else {
            cols = Some(header_columns(&fields)?);
            ncols = fields.len();
            continue;
        };
        if fields.len() != ncols {
            return Err(PackingError::Line {
                line: line_no,
                reason: format!("{} fields, header has {ncols}", fields.len()),
            });
        }
        let v = sphere_row(&fields, &c, line_no)?;
        centres.push(DVec3::new(v[0], v[1], v[2]));
        radii.push(v[3]);
        lines.push(line_no);
    }
    if cols.is_none() {
        return Err(PackingError::NoHeader);
    }
    if radii.is_empty() {
        return Err(PackingError::Empty);
    }
    for (i, j) in pairs_within(&centres, &radii, 0.0).iter() {
        let d = (centres[j] - centres[i]).length();
        if d <= (radii[i] - radii[j]).abs() {
            return Err(PackingError::Nested {
                line_a: lines[i],
                line_b: lines[j],
                d,
                ra: radii[i],
                rb: radii[j],
            });
        }
    }
    Ok(Packing {
        centres,
        radii,
        bounds,
    })
}

/// The columns of x, y, z and the radius in a header line; an error for a line of numbers (no header).
fn header_columns(fields: &[&str]) -> Result<[usize; 4], PackingError> {
    let find = |names: &[&str]| fields.iter().position(|f| names.contains(f));
    let get = |names: &[&str], n: &'static str| find(names).ok_or(PackingError::MissingColumn(n));
    if fields.iter().all(|f| f.parse::<f64>().is_ok()) {
        return Err(PackingError::NoHeader);
    }
    Ok([
        get(&["x"], "x")?,
        get(&["y"], "y")?,
        get(&["z"], "z")?,
        get(&["radius", "r"], "radius")?,
    ])
}

/// x, y, z and the radius of one sphere line (metres), from the columns `cols`: finite, radius positive.
/// The largest coordinate or radius a packing may hold (m): far beyond any sample, and small enough that
/// differences and cell counts stay finite.
pub const MAX_LENGTH: f64 = 1e6;

fn sphere_row(
    fields: &[&str],
    cols: &[usize; 4],
    line_no: usize,
) -> Result<[f64; 4], PackingError> {
    let mut v = [0.0; 4];
    for (slot, &ci) in v.iter_mut().zip(cols) {
        *slot = fields[ci].parse::<f64>().map_err(|_| PackingError::Line {
            line: line_no,
            reason: format!("`{}` is not a number", fields[ci]),
        })?;
        if !slot.is_finite() {
            return Err(PackingError::Line {
                line: line_no,
                reason: format!("non-finite value `{}`", fields[ci]),
            });
        }
        if slot.abs() > MAX_LENGTH {
            return Err(PackingError::Line {
                line: line_no,
                reason: format!(
                    "`{}` m is beyond ±{MAX_LENGTH:e} m (the file is in metres)",
                    fields[ci]
                ),
            });
        }
    }
    if v[3] <= 0.0 {
        return Err(PackingError::Line {
            line: line_no,
            reason: format!("radius {} must be positive", v[3]),
        });
    }
    Ok(v)
}

fn parse_box(text: &str, line: usize) -> Result<Aabb, PackingError> {
    let v: Result<Vec<f64>, _> = text.split(',').map(|s| s.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == 6 && v.iter().all(|x| x.is_finite() && x.abs() <= MAX_LENGTH) => {
            let b = Aabb::new(DVec3::new(v[0], v[1], v[2]), DVec3::new(v[3], v[4], v[5]));
            if b.is_valid() {
                Ok(b)
            } else {
                Err(PackingError::Line {
                    line,
                    reason: "box has hi <= lo".into(),
                })
            }
        }
        _ => Err(PackingError::Line {
            line,
            reason: format!("`# box` needs six numbers x0,y0,z0,x1,y1,z1 within ±{MAX_LENGTH:e} m"),
        }),
    }
}

/// A sphere line of the packing CSV, at full (round-trip) precision.
#[derive(Default, Serialize)]
struct SphereRow {
    x: Exp,
    y: Exp,
    z: Exp,
    radius: Exp,
}

/// Packing CSV text with full (round-trip) precision: `# ` comment lines, the box, the spheres.
pub fn packing_csv_string(p: &Packing, comment: &str) -> Result<String, TableError> {
    let mut s = String::with_capacity(p.len() * 96 + 128);
    for c in comment.lines() {
        let _ = writeln!(s, "# {c}");
    }
    if let Some(b) = p.bounds {
        let _ = writeln!(
            s,
            "# box {:e},{:e},{:e},{:e},{:e},{:e}",
            b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z
        );
    }
    s.push_str(&table_string(p.centres.iter().zip(&p.radii).map(
        |(c, &r)| SphereRow {
            x: Exp(c.x),
            y: Exp(c.y),
            z: Exp(c.z),
            radius: Exp(r),
        },
    ))?);
    Ok(s)
}

/// Write a packing atomically.
pub fn write_packing(path: &Path, p: &Packing, comment: &str) -> std::io::Result<()> {
    crate::atomic::write_atomic(path, packing_csv_string(p, comment)?.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_bitwise() {
        let p = Packing {
            centres: vec![DVec3::new(0.1, 1.0 / 3.0, -2e-7), DVec3::new(1.0, 2.0, 3.0)],
            radii: vec![1e-5 / 3.0, 7.1e-6],
            bounds: Some(Aabb::new(DVec3::ZERO, DVec3::splat(4.0))),
        };
        let q = read_packing_str(&packing_csv_string(&p, "test").unwrap()).unwrap();
        assert_eq!(p, q);
    }

    #[test]
    fn refuses_bad_rows_with_their_line() {
        let e = read_packing_str("x,y,z,radius\n0,0,0,1\n1,1,1,-1\n").unwrap_err();
        assert!(matches!(e, PackingError::Line { line: 3, .. }), "{e}");
        let e = read_packing_str("x,y,z,radius\n# c\n0,0,NaN,1\n").unwrap_err();
        assert!(matches!(e, PackingError::Line { line: 3, .. }), "{e}");
        let e = read_packing_str("x,y,radius\n0,0,1\n").unwrap_err();
        assert!(matches!(e, PackingError::MissingColumn("z")), "{e}");
        let e = read_packing_str("x,y,z,radius\n0,0,0,3\n0.5,0,0,1\n").unwrap_err();
        assert!(
            matches!(
                e,
                PackingError::Nested {
                    line_a: 2,
                    line_b: 3,
                    ..
                }
            ),
            "{e}"
        );
        // Overlap without containment is a valid packing.
        assert!(read_packing_str("x,y,z,radius\n0,0,0,1\n1.5,0,0,1\n").is_ok());
    }

    #[test]
    fn packing_csv_bytes() {
        let p = Packing {
            centres: vec![
                DVec3::new(0.1, 1.0 / 3.0, -2e-7),
                DVec3::new(1.0, 1e20, 0.0),
            ],
            radii: vec![1e-5, 7.1e-6],
            bounds: Some(Aabb::new(DVec3::new(-1e-5, 0.0, 0.5), DVec3::splat(4.0))),
        };
        assert_eq!(
            packing_csv_string(&p, "made by a test\nsecond line").unwrap(),
            "# made by a test\n# second line\n# box -1e-5,0e0,5e-1,4e0,4e0,4e0\nx,y,z,radius\n\
             1e-1,3.333333333333333e-1,-2e-7,1e-5\n1e0,1e20,0e0,7.1e-6\n"
        );
        let bare = Packing { bounds: None, ..p };
        assert_eq!(
            packing_csv_string(&bare, "").unwrap(),
            "x,y,z,radius\n1e-1,3.333333333333333e-1,-2e-7,1e-5\n1e0,1e20,0e0,7.1e-6\n"
        );
    }
}
