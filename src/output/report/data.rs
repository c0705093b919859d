//! Reading the files of a run or campaign folder (the names and columns are fixed, see docs/outputs.md).
//! Missing files are simply absent; a file that exists but cannot be parsed is an error naming it.

use super::ReportError;
use crate::analysis::{Analysis, SwccSummary};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A CSV table: header and rows of raw fields, columns looked up by name.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The file read.
    pub path: PathBuf,
    /// Column names of the header.
    pub columns: Vec<String>,
    /// Fields of each row, as written.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Read `path`; Ok(None) when it does not exist.
    pub fn read(path: &Path) -> Result<Option<Table>, ReportError> {
        if !path.is_file() {
            return Ok(None);
        }
        let parse = |reason: String| ReportError::Parse {
            file: path.to_path_buf(),
            reason,
        };
        let mut r = csv::ReaderBuilder::new()
            .flexible(false)
            .from_path(path)
            .map_err(|e| parse(e.to_string()))?;
        let columns = r
            .headers()
            .map_err(|e| parse(e.to_string()))?
            .iter()
            .map(|h| h.trim().to_string())
            .collect();
        let mut rows = Vec::new();
        for rec in r.records() {
            let rec = rec.map_err(|e| parse(e.to_string()))?;
            rows.push(rec.iter().map(|f| f.trim().to_string()).collect());
        }
        Ok(Some(Table {
            path: path.to_path_buf(),
            columns,
            rows,
        }))
    }

    /// Whether the table has column `name`.
    pub fn has(&self, name: &str) -> bool {
        self.columns.iter().any(|c| c == name)
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// Text of column `name` (empty strings where the column is missing).
    pub fn text(&self, name: &str) -> Vec<String> {
        match self.index(name) {
            Some(k) => self.rows.iter().map(|r| r[k].clone()).collect(),
            None => vec![String::new(); self.rows.len()],
        }
    }

    /// Column `name` as numbers: None for empty fields (and for every row when the column is
    /// missing); `true`/`false` read as 1/0. A field that is not a number is an error.
    pub fn num(&self, name: &str) -> Result<Vec<Option<f64>>, ReportError> {
        let Some(k) = self.index(name) else {
            return Ok(vec![None; self.rows.len()]);
        };
        self.rows
            .iter()
            .enumerate()
            .map(|(line, r)| {
                parse_number(&r[k]).map_err(|_| ReportError::Parse {
                    file: self.path.clone(),
                    reason: format!(
                        "row {}, column {name}: {:?} is not a number",
                        line + 2,
                        r[k]
                    ),
                })
            })
            .collect()
    }

    /// Pairs (x, y) of two numeric columns over the rows where both are present and `keep(row)`.
    pub fn pairs(
        &self,
        x: &str,
        y: &str,
        keep: impl Fn(usize) -> bool,
    ) -> Result<Vec<(f64, f64)>, ReportError> {
        let (xs, ys) = (self.num(x)?, self.num(y)?);
        Ok(xs
            .into_iter()
            .zip(ys)
            .enumerate()
            .filter(|(k, _)| keep(*k))
            .filter_map(|(_, p)| match p {
                (Some(a), Some(b)) if a.is_finite() && b.is_finite() => Some((a, b)),
                _ => None,
            })
            .collect())
    }
}

fn parse_number(s: &str) -> Result<Option<f64>, ()> {
    match s.to_ascii_lowercase().as_str() {
        "" | "nan" | "null" | "none" => Ok(None),
        "true" | "yes" => Ok(Some(1.0)),
        "false" | "no" => Ok(Some(0.0)),
        t => t.parse::<f64>().map(Some).map_err(|_| ()),
    }
}

/// DIR/summary.json.
#[derive(Debug, Clone, Deserialize)]
pub struct Summary {
    /// Version of the program that wrote the folder.
    #[serde(default)]
    pub version: Option<serde_json::Value>,
    /// The resolved scenario.
    #[serde(default)]
    pub scenario: Option<serde_json::Value>,
    /// Final values of the run by name (SI units).
    #[serde(default, rename = "final")]
    pub final_values: Option<serde_json::Map<String, serde_json::Value>>,
    /// Van Genuchten fit of the desaturation test.
    #[serde(default)]
    pub swcc_fit: Option<SwccFit>,
    /// Why the desaturation test has no fit (e.g. too few resolved points).
    #[serde(default)]
    pub swcc_fit_error: Option<String>,
}

/// summary.json's `swcc_fit`: the curve and the number of points it went through (absent in folders
/// written before it was recorded).
#[derive(Debug, Clone, Copy, Deserialize)]
pub struct SwccFit {
    /// The fitted curve.
    #[serde(flatten)]
    pub curve: SwccSummary,
    /// Points fitted.
    #[serde(default)]
    pub points: Option<usize>,
}

/// DIR/summary.json, or None where there is none.
pub fn read_summary(dir: &Path) -> Result<Option<Summary>, ReportError> {
    let path = dir.join("summary.json");
    if !path.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(|e| ReportError::Io {
        path: path.clone(),
        source: e,
    })?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| ReportError::Parse {
            file: path,
            reason: e.to_string(),
        })
}

/// One snapshot's analysis.json with its label (the folder name).
#[derive(Debug, Clone)]
pub struct SnapshotAnalysis {
    /// The snapshot's label (its folder's name).
    pub label: String,
    /// Its analysis.
    pub analysis: Analysis,
}

/// Every DIR/snapshots/<label>/analysis.json, ordered by step then label.
pub fn read_snapshots(dir: &Path) -> Result<Vec<SnapshotAnalysis>, ReportError> {
    let root = dir.join("snapshots");
    let Ok(entries) = std::fs::read_dir(&root) else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for e in entries.flatten() {
        let path = e.path().join("analysis.json");
        if !path.is_file() {
            continue;
        }
        let text = std::fs::read_to_string(&path).map_err(|source| ReportError::Io {
            path: path.clone(),
            source,
        })?;
        let analysis: Analysis = serde_json::from_str(&text).map_err(|err| ReportError::Parse {
            file: path.clone(),
            reason: err.to_string(),
        })?;
        out.push(SnapshotAnalysis {
            label: e.file_name().to_string_lossy().into_owned(),
            analysis,
        });
    }
    out.sort_by(|a, b| (a.analysis.step, &a.label).cmp(&(b.analysis.step, &b.label)));
    Ok(out)
}

/// A JSON file of the folder (e.g. campaign.json, plan.json); Ok(None) when it does not exist.
pub fn read_json(path: &Path) -> Result<Option<serde_json::Value>, ReportError> {
    if !path.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(path).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| ReportError::Parse {
            file: path.to_path_buf(),
            reason: e.to_string(),
        })
}
