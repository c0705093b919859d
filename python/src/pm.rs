//! `pm_curve`: the pore-morphology drainage curve of a packing (model.md §4), the columns of `unsatdem pm`'s
//! table and its JSON summary (the van Genuchten fit) as arrays and a dict.

use crate::capillary::quantity;
use crate::packing::packing_of;
use crate::{compute, input_error, refused};
use glam::DVec3;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use unsatdem::capillary::MAX_CONTACT_ANGLE;
use unsatdem::geometry::Aabb;
use unsatdem::pore::{
    Access, FACES, FaceBoundary, Opening, PmCurve, PmError, PmOptions, drainage_curve,
};
use unsatdem::units::Dimension;

/// `access`: None or `"none"`, `"faces=x-,z+"`, or a list of face names.
fn access(py: Python<'_>, v: &Bound<'_, PyAny>) -> PyResult<Access> {
    let faces: Vec<String> = if v.is_none() {
        return Ok(Access::None);
    } else if let Ok(text) = v.extract::<String>() {
        if text == "none" {
            return Ok(Access::None);
        }
        let Some(list) = text.strip_prefix("faces=") else {
            return Err(refused(
                py,
                "access",
                format!("{text:?}"),
                "expected None, `none`, `faces=x-,x+,...` or a list of faces",
            ));
        };
        list.split(',').map(|f| f.trim().to_string()).collect()
    } else {
        v.extract().map_err(|_| {
            refused(
                py,
                "access",
                v,
                "expected None, a string or a list of faces",
            )
        })?
    };
    let mut set = [false; 6];
    for f in &faces {
        let Some(i) = FACES.iter().position(|n| n == f) else {
            return Err(refused(
                py,
                "access",
                format!("{faces:?}"),
                format!("unknown face `{f}` (faces: {})", FACES.join(", ")),
            ));
        };
        set[i] = true;
    }
    Ok(Access::Faces(set))
}

/// The box (2, 3) given, or the packing's own.
fn sample_box(
    py: Python<'_>,
    given: Option<PyReadonlyArray2<'_, f64>>,
    own: Option<Aabb>,
) -> PyResult<Aabb> {
    match given {
        Some(b) => {
            let s = b.as_slice()?;
            let bx = Aabb::new(DVec3::from_slice(&s[..3]), DVec3::from_slice(&s[3..6]));
            if !(bx.lo.is_finite() && bx.hi.is_finite() && bx.is_valid()) {
                return Err(refused(
                    py,
                    "box",
                    format!("{s:?}"),
                    "needs x0 < x1, y0 < y1, z0 < z1",
                ));
            }
            Ok(bx)
        }
        None => own.ok_or_else(|| {
            refused(
                py,
                "box",
                "None",
                "the packing has no box; give box=[[x0, y0, z0], [x1, y1, z1]]",
            )
        }),
    }
}

/// MemAvailable of /proc/meminfo, the CLI's default memory limit.
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The options named by the keywords, checked as `unsatdem pm` checks its flags.
#[allow(clippy::too_many_arguments)]
fn pm_options(
    py: Python<'_>,
    voxel: f64,
    access_v: &Bound<'_, PyAny>,
    walls: &str,
    opening: &str,
    sample_spacing: f64,
    max_memory: Option<u64>,
) -> PyResult<PmOptions> {
    let walls = match walls {
        "solid" => FaceBoundary::Solid,
        "open" => FaceBoundary::Open,
        w => {
            return Err(refused(
                py,
                "walls",
                format!("{w:?}"),
                "expected `solid` or `open`",
            ));
        }
    };
    let opening = match opening {
        "balls" => Opening::Balls,
        "thickness" => Opening::Thickness,
        o => {
            return Err(refused(
                py,
                "opening",
                format!("{o:?}"),
                "expected `balls` or `thickness`",
            ));
        }
    };
    let access = access(py, access_v)?;
    if !(sample_spacing.is_finite() && sample_spacing > 0.0) {
        return Err(refused(
            py,
            "sample_spacing",
            sample_spacing,
            "must be positive",
        ));
    }
    Ok(PmOptions {
        voxel,
        walls,
        access,
        opening,
        sample_spacing,
        memory_limit: max_memory.or_else(available_memory),
        images: Vec::new(),
        contact_angle: 0.0,
    })
}

/// The drainage curve of the spheres in `bounds` at `suctions`: a dict of the swcc.csv columns as arrays,
/// `particle_area` (steps, N) and `summary` (the JSON summary's numbers and the fit, as JSON text).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (centres, radii, packing_box, bounds, voxel, suctions, access, walls, opening,
    surface_tension, sample_spacing, max_memory, threads, contact_angle))]
pub fn pm_curve<'py>(
    py: Python<'py>,
    centres: PyReadonlyArray2<'py, f64>,
    radii: PyReadonlyArray1<'py, f64>,
    packing_box: Option<PyReadonlyArray2<'py, f64>>,
    bounds: Option<PyReadonlyArray2<'py, f64>>,
    voxel: Option<&Bound<'py, PyAny>>,
    suctions: Vec<Bound<'py, PyAny>>,
    access: &Bound<'py, PyAny>,
    walls: &str,
    opening: &str,
    surface_tension: &Bound<'py, PyAny>,
    sample_spacing: f64,
    max_memory: Option<u64>,
    threads: Option<usize>,
    contact_angle: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let packing = packing_of(&centres, &radii, packing_box)?;
    let bounds = sample_box(py, bounds, packing.bounds)?;
    let voxel = match voxel {
        Some(v) => {
            let h = quantity(py, "voxel", v, Dimension::Length)?;
            if !(h.is_finite() && h > 0.0) {
                return Err(refused(py, "voxel", h, "must be a positive length"));
            }
            h
        }
        None => PmOptions::default_voxel(&packing),
    };
    let suctions = suctions
        .iter()
        .map(|s| quantity(py, "suctions", s, Dimension::Pressure))
        .collect::<PyResult<Vec<f64>>>()?;
    if let Some(s) = suctions.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
        return Err(refused(
            py,
            "suctions",
            format!("{suctions:?}"),
            format!("{s} Pa: suctions must be ≥ 0"),
        ));
    }
    let gamma = quantity(
        py,
        "surface_tension",
        surface_tension,
        Dimension::SurfaceTension,
    )?;
    if !(gamma.is_finite() && gamma > 0.0) {
        return Err(refused(py, "surface_tension", gamma, "must be positive"));
    }
    // model.md §4: a drying interface has the radius 2γ·cos θ/s; θ is checked as `pm --contact-angle`.
    let theta = quantity(py, "contact_angle", contact_angle, Dimension::Angle)?;
    if !(theta.is_finite() && (0.0..=MAX_CONTACT_ANGLE).contains(&theta)) {
        return Err(refused(
            py,
            "contact_angle",
            theta,
            "must be finite, between 0 and 80deg",
        ));
    }
    let mut opts = pm_options(
        py,
        voxel,
        access,
        walls,
        opening,
        sample_spacing,
        max_memory,
    )?;
    opts.contact_angle = theta;
    let curve = compute(py, threads, || {
        drainage_curve(&packing, &bounds, &suctions, gamma, &opts)
    })?
    .map_err(|e| match e {
        PmError::Invalid { field, .. } => input_error(py, Some(field), e.to_string()),
        PmError::TooLarge { .. } => input_error(py, Some("voxel"), e.to_string()),
        e => pyo3::exceptions::PyOSError::new_err(e.to_string()),
    })?;
    curve_dict(py, &curve, &bounds, gamma, &opts)
}

/// The table's columns, the per-sphere wetted areas and the summary of `unsatdem pm`'s JSON.
fn curve_dict<'py>(
    py: Python<'py>,
    c: &PmCurve,
    bounds: &Aabb,
    gamma: f64,
    opts: &PmOptions,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: fn(&unsatdem::pore::PmStep) -> f64| {
        PyArray1::from_vec(py, c.steps.iter().map(f).collect())
    };
    d.set_item("suction_Pa", col(|s| s.suction))?;
    d.set_item("Sr", col(|s| s.sr))?;
    d.set_item("interface_area_m2", col(|s| s.interface_area))?;
    d.set_item("interface_area_faces_m2", col(|s| s.interface_area_faces))?;
    d.set_item("seconds", col(|s| s.seconds))?;
    d.set_item(
        "extrapolated",
        PyArray1::from_vec(py, c.steps.iter().map(|s| s.extrapolated).collect()),
    )?;
    d.set_item("radius_m", col(|s| s.radius))?;
    d.set_item("Sr_voxel", col(|s| s.sr_voxel))?;
    d.set_item(
        "liquid_voxels",
        PyArray1::from_vec(py, c.steps.iter().map(|s| s.liquid_voxels as i64).collect()),
    )?;
    let n = c.steps.first().map_or(0, |s| s.particle_area.len());
    let flat: Vec<f64> = c
        .steps
        .iter()
        .flat_map(|s| s.particle_area.iter().copied())
        .collect();
    d.set_item(
        "particle_area",
        PyArray1::from_vec(py, flat).reshape([c.steps.len(), n])?,
    )?;
    let summary = serde_json::json!({
        "spheres": n,
        "box_m": [bounds.lo.to_array(), bounds.hi.to_array()],
        "voxel_m": c.voxel,
        "grid": c.dims,
        "grid_origin_m": c.origin,
        "walls": opts.walls,
        "access": opts.access,
        "opening": opts.opening,
        "gamma_N_per_m": gamma,
        "sample_spacing_voxels": opts.sample_spacing,
        "pore_voxels": c.pore_voxels,
        "porosity_voxel": c.porosity,
        "max_pore_radius_m": c.max_pore_radius,
        "solid_area_m2": c.solid_area,
        "solid_area_faces_m2": c.solid_area_faces,
        "surface_samples": c.surface_samples,
        "memory_estimate_bytes": c.memory.bytes,
        "setup_seconds": c.setup_seconds,
        "seconds": c.seconds,
        "fit": c.fit,
        "fit_error": c.fit_error,
        "fit_points": c.fit_points,
    });
    d.set_item("summary", summary.to_string())?;
    Ok(d)
}
