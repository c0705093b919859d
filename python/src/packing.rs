//! Packings: the packing CSV read into arrays and written from them (the library's reader and writer).

use crate::input_error;
use glam::DVec3;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use std::path::PathBuf;
use unsatdem::geometry::{Aabb, Packing};

/// Centres (N, 3) as a numpy array.
pub(crate) fn vec3_array<'py>(py: Python<'py>, v: &[DVec3]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|c| c.to_array()).collect();
    PyArray1::from_vec(py, flat).reshape([v.len(), 3])
}

/// A C-contiguous (N, 3) float64 array as points (the Python layer makes it so).
pub(crate) fn points(a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<DVec3>> {
    let s = a.as_slice()?;
    Ok(s.chunks_exact(3).map(DVec3::from_slice).collect())
}

/// The library's packing from the arrays the Python `Packing` holds.
pub(crate) fn packing_of(
    centres: &PyReadonlyArray2<'_, f64>,
    radii: &PyReadonlyArray1<'_, f64>,
    bounds: Option<PyReadonlyArray2<'_, f64>>,
) -> PyResult<Packing> {
    let bounds = match bounds {
        Some(b) => {
            let s = b.as_slice()?;
            Some(Aabb::new(
                DVec3::from_slice(&s[..3]),
                DVec3::from_slice(&s[3..6]),
            ))
        }
        None => None,
    };
    Ok(Packing {
        centres: points(centres)?,
        radii: radii.as_slice()?.to_vec(),
        bounds,
    })
}

/// The box (2, 3) of a packing, if any.
pub(crate) fn box_array<'py>(
    py: Python<'py>,
    b: Option<Aabb>,
) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
    b.map(|b| vec3_array(py, &[b.lo, b.hi])).transpose()
}

/// Centres, radii and box of a packing array triple.
type PackingArrays<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Option<Bound<'py, PyArray2<f64>>>,
);

/// Read and validate a packing CSV: (centres (N, 3) m, radii (N,) m, box (2, 3) m or None).
#[pyfunction]
pub fn read_packing(py: Python<'_>, path: PathBuf) -> PyResult<PackingArrays<'_>> {
    let p = py
        .detach(|| unsatdem::geometry::read_packing(&path))
        .map_err(|e| {
            input_error(
                py,
                Some("packing"),
                format!("packing {}: {e}", path.display()),
            )
        })?;
    Ok((
        vec3_array(py, &p.centres)?,
        PyArray1::from_vec(py, p.radii),
        box_array(py, p.bounds)?,
    ))
}

/// Write a packing CSV atomically at full precision (the library's writer; `#` comment lines first).
#[pyfunction]
#[pyo3(signature = (centres, radii, bounds, path, comment))]
pub fn write_packing(
    py: Python<'_>,
    centres: PyReadonlyArray2<'_, f64>,
    radii: PyReadonlyArray1<'_, f64>,
    bounds: Option<PyReadonlyArray2<'_, f64>>,
    path: PathBuf,
    comment: &str,
) -> PyResult<()> {
    let p = packing_of(&centres, &radii, bounds)?;
    py.detach(|| unsatdem::geometry::write_packing(&path, &p, comment))
        .map_err(|e| {
            pyo3::exceptions::PyOSError::new_err(format!("writing {}: {e}", path.display()))
        })
}
