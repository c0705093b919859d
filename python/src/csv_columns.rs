//! The tables of a run folder (series.csv, desaturation.csv, a snapshot's contacts.csv, …) read into
//! columns: float64 (an empty cell is NaN), int64 for the index and count columns, bool, or text.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Columns that hold indices or counts (read as int64 when every cell is an integer).
fn integer_column(name: &str) -> bool {
    matches!(
        name,
        "step" | "i" | "j" | "particle" | "wall" | "liquid_voxels"
    ) || name.starts_with("n_")
}

/// One column in its type.
enum Column {
    Float(Vec<f64>),
    Int(Vec<i64>),
    Bool(Vec<bool>),
    Text(Vec<String>),
}

/// The type of a column from its cells.
fn column(name: &str, cells: Vec<String>) -> Column {
    if integer_column(name)
        && let Ok(v) = cells.iter().map(|c| c.parse::<i64>()).collect()
    {
        return Column::Int(v);
    }
    let float = |c: &String| {
        if c.is_empty() {
            Ok(f64::NAN)
        } else {
            c.parse::<f64>()
        }
    };
    if let Ok(v) = cells.iter().map(float).collect() {
        return Column::Float(v);
    }
    let boolean = |c: &String| match c.as_str() {
        "true" => Some(true),
        "false" => Some(false),
        _ => None,
    };
    if let Some(v) = cells.iter().map(boolean).collect() {
        return Column::Bool(v);
    }
    Column::Text(cells)
}

/// A CSV table (header line first) as a dict of columns in header order.
#[pyfunction]
pub fn read_table(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let parsed = py.detach(|| -> Result<Vec<(String, Column)>, String> {
        let mut r = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .from_path(&path)
            .map_err(|e| e.to_string())?;
        let names: Vec<String> = r
            .headers()
            .map_err(|e| e.to_string())?
            .iter()
            .map(str::to_string)
            .collect();
        let mut cells: Vec<Vec<String>> = vec![Vec::new(); names.len()];
        for row in r.records() {
            let row = row.map_err(|e| e.to_string())?;
            for (k, c) in row.iter().enumerate().take(names.len()) {
                cells[k].push(c.to_string());
            }
        }
        Ok(names
            .into_iter()
            .zip(cells)
            .map(|(n, c)| {
                let col = column(&n, c);
                (n, col)
            })
            .collect())
    });
    let parsed = parsed.map_err(|e| {
        pyo3::exceptions::PyOSError::new_err(format!("reading {}: {e}", path.display()))
    })?;
    let d = PyDict::new(py);
    for (name, col) in parsed {
        match col {
            Column::Float(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
            Column::Int(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
            Column::Bool(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
            Column::Text(v) => d.set_item(name, v)?,
        }
    }
    Ok(d)
}
