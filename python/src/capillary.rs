//! `capillary_forces`: one capillary update of a packing (model.md §3), the columns of `unsatdem capillary`'s
//! forces.csv and bridges.csv as arrays.

use crate::packing::{points, vec3_array};
use crate::{compute, input_error, refused};
use glam::DVec3;
use numpy::{PyArray1, PyFixedUnicode, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::de::DeserializeOwned;
use unsatdem::capillary::{
    BridgeModel, CapillaryError, CapillaryModel, CapillaryOptions, CapillaryResult,
};
use unsatdem::units::{Dimension, parse_quantity};

/// A quantity: a number in SI, or a string with a unit of `dim` (`"50kPa"`), as on the command line.
pub(crate) fn quantity(
    py: Python<'_>,
    field: &str,
    v: &Bound<'_, PyAny>,
    dim: Dimension,
) -> PyResult<f64> {
    if let Ok(x) = v.extract::<f64>() {
        return Ok(x);
    }
    let text: String = v.extract().map_err(|_| {
        refused(
            py,
            field,
            v,
            "expected a number (SI) or a string with a unit",
        )
    })?;
    if let Ok(x) = text.trim().parse::<f64>() {
        return Ok(x);
    }
    parse_quantity(&text, dim).map_err(|e| refused(py, field, format!("{text:?}"), e))
}

/// A keyword given by name (`"lattice"`) as the option enum that serde reads from that name.
pub(crate) fn choice<T: DeserializeOwned>(py: Python<'_>, field: &str, name: &str) -> PyResult<T> {
    serde_json::from_value(serde_json::Value::String(name.to_string()))
        .map_err(|e| refused(py, field, format!("{name:?}"), e))
}

/// The library's refusal as an `InputError`, on the option it names.
pub(crate) fn capillary_error(py: Python<'_>, e: CapillaryError) -> PyErr {
    let field = match &e {
        CapillaryError::Option { field, .. } => *field,
        CapillaryError::Suction(_) => "suction",
        _ => "packing",
    };
    input_error(py, Some(field), e.to_string())
}

/// The options named by the keywords, checked as `unsatdem capillary` checks its flags.
#[allow(clippy::too_many_arguments)]
fn options(
    py: Python<'_>,
    surface_tension: &Bound<'_, PyAny>,
    lattice: usize,
    integration: &str,
    no_toroidal_root: &str,
    line_cap: &str,
    torque: &str,
    contact_angle: &Bound<'_, PyAny>,
    pendular: &str,
) -> PyResult<CapillaryOptions> {
    Ok(CapillaryOptions {
        surface_tension: quantity(
            py,
            "surface_tension",
            surface_tension,
            Dimension::SurfaceTension,
        )?,
        lattice,
        integration: choice(py, "integration", integration)?,
        no_toroidal_root: choice(py, "no_toroidal_root", no_toroidal_root)?,
        line_cap: choice(py, "line_cap", line_cap)?,
        torque: choice(py, "torque", torque)?,
        contact_angle: quantity(py, "contact_angle", contact_angle, Dimension::Angle)?,
        pendular: choice(py, "pendular", pendular)?,
    })
}

/// Interfaces and forces of the spheres at `suction`: a dict of the forces.csv columns as arrays and
/// `bridges`, a dict of the bridges.csv columns.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (centres, radii, suction, surface_tension, lattice, integration, no_toroidal_root,
    line_cap, torque, contact_angle, pendular, threads))]
pub fn capillary_forces<'py>(
    py: Python<'py>,
    centres: PyReadonlyArray2<'py, f64>,
    radii: PyReadonlyArray1<'py, f64>,
    suction: &Bound<'py, PyAny>,
    surface_tension: &Bound<'py, PyAny>,
    lattice: usize,
    integration: &str,
    no_toroidal_root: &str,
    line_cap: &str,
    torque: &str,
    contact_angle: &Bound<'py, PyAny>,
    pendular: &str,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = quantity(py, "suction", suction, Dimension::Pressure)?;
    if !(s.is_finite() && s >= 0.0) {
        return Err(refused(py, "suction", s, "must be finite and >= 0"));
    }
    let opts = options(
        py,
        surface_tension,
        lattice,
        integration,
        no_toroidal_root,
        line_cap,
        torque,
        contact_angle,
        pendular,
    )?;
    // Timed from here: what the CLI does too (the model and its lattice, the update).
    let started = std::time::Instant::now();
    let model = CapillaryModel::new(opts).map_err(|e| capillary_error(py, e))?;
    // Refuse an option combination this build cannot integrate before any work, as the CLI does.
    model
        .compute(&[], &[], s)
        .map_err(|e| capillary_error(py, e))?;
    let centres = points(&centres)?;
    let radii = radii.as_slice()?.to_vec();
    let res = compute(py, threads, || model.compute(&centres, &radii, s))?
        .map_err(|e| capillary_error(py, e))?;
    let seconds = started.elapsed().as_secs_f64();
    let d = columns(py, &res)?;
    d.set_item("seconds", seconds)?;
    Ok(d)
}

/// Characters of the longest bridge model name (`hemisphere_fallback`, `pendular_hemisphere`).
const MODEL_NAME: usize = 19;

/// A bridge model's table name as a numpy fixed-width unicode scalar (`<U19`).
fn model_name(m: BridgeModel) -> PyFixedUnicode<MODEL_NAME> {
    let mut text = [0; MODEL_NAME];
    for (k, c) in m.name().chars().take(MODEL_NAME).enumerate() {
        text[k] = u32::from(c);
    }
    PyFixedUnicode(text)
}

/// The per-particle and per-bridge columns, one pass over each list.
fn columns<'py>(py: Python<'py>, res: &CapillaryResult) -> PyResult<Bound<'py, PyDict>> {
    let p = &res.particles;
    let vec3 = |f: fn(&unsatdem::capillary::ParticleInterface) -> DVec3| -> Vec<DVec3> {
        p.iter().map(f).collect()
    };
    let d = PyDict::new(py);
    d.set_item("force", vec3_array(py, &vec3(|q| q.force))?)?;
    d.set_item("pressure_force", vec3_array(py, &vec3(|q| q.pressure))?)?;
    d.set_item("tension_force", vec3_array(py, &vec3(|q| q.tension))?)?;
    d.set_item("torque", vec3_array(py, &vec3(|q| q.torque))?)?;
    let f64s = |f: fn(&unsatdem::capillary::ParticleInterface) -> f64| {
        PyArray1::from_vec(py, p.iter().map(f).collect())
    };
    d.set_item("area", f64s(|q| q.area))?;
    d.set_item("line_length", f64s(|q| q.line_length))?;
    let ints = |f: fn(&unsatdem::capillary::ParticleInterface) -> u32| {
        PyArray1::from_vec(py, p.iter().map(|q| i64::from(f(q))).collect())
    };
    d.set_item("n_caps", ints(|q| q.n_caps))?;
    d.set_item("n_inside", ints(|q| q.n_inside))?;
    d.set_item("n_line", ints(|q| q.n_line))?;
    d.set_item(
        "fully_wetted",
        PyArray1::from_vec(py, p.iter().map(|q| q.fully_wetted).collect()),
    )?;
    let b = &res.bridges;
    let bridges = PyDict::new(py);
    let bf = |f: fn(&unsatdem::capillary::Bridge) -> f64| {
        PyArray1::from_vec(py, b.iter().map(f).collect())
    };
    let bi = |f: fn(&unsatdem::capillary::Bridge) -> u32| {
        PyArray1::from_vec(py, b.iter().map(|x| i64::from(f(x))).collect())
    };
    bridges.set_item("i", bi(|x| x.i))?;
    bridges.set_item("j", bi(|x| x.j))?;
    bridges.set_item("gap", bf(|x| x.gap))?;
    bridges.set_item(
        "isolated",
        PyArray1::from_vec(py, b.iter().map(|x| x.isolated).collect()),
    )?;
    // One fixed-width numpy string array, not a Python object per bridge.
    let models: Vec<PyFixedUnicode<MODEL_NAME>> = b.iter().map(|x| model_name(x.model)).collect();
    bridges.set_item("model", PyArray1::from_vec(py, models))?;
    bridges.set_item("theta_i", bf(|x| x.theta_i))?;
    bridges.set_item("theta_j", bf(|x| x.theta_j))?;
    bridges.set_item("r1", bf(|x| x.r1))?;
    bridges.set_item("r2", bf(|x| x.r2))?;
    d.set_item("bridges", bridges)?;
    Ok(d)
}
