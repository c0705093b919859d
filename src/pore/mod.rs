//! The pore-morphology method (model.md §4): voxelised pore space, exact Euclidean distance transform,
//! morphological drainage per suction, the wetting (imbibition) branch with trapped air, drying–wetting
//! loops and scanning paths ([`PmHistory`]), degree of saturation, interface area and the van Genuchten
//! fit.
//!
//! Pure: it takes spheres, a box, a voxel size and suctions, and never imports the DEM.
//!
//! ```no_run
//! use unsatdem::pore::{drainage_curve, PmOptions};
//! # let packing = unsatdem::geometry::Packing::default();
//! # let bounds = packing.bounds_or_extent();
//! let opts = PmOptions::new(1e-6); // 1 µm voxels, solid walls, no access limitation
//! let curve = drainage_curve(&packing, &bounds, &[10e3, 20e3, 50e3], 0.0728, &opts)?;
//! for s in &curve.steps {
//!     println!("{} Pa: Sr = {} (extrapolated: {})", s.suction, s.sr, s.extrapolated);
//! }
//! # Ok::<(), unsatdem::pore::PmError>(())
//! ```
//!
//! The method and every formula are described in `docs/pore.md`.

mod area;
mod bits;
mod drainage;
mod edt;
mod envelope;
mod grid;
mod imbibition;
mod memory;
mod opening;
mod paint;
mod scanning;
mod stats;
mod thickness;
mod van_genuchten;
mod voxel;
mod vti;

pub use area::{fibonacci_point, lattice_size};
pub use drainage::drainage_curve;
pub use edt::MAX_DIM;
pub use grid::Grid;
pub use imbibition::{PmLoop, PmPath, loop_curves, wetting_curve};
pub use memory::{MemoryEstimate, estimate as memory_estimate_for};
pub use scanning::{Direction, PmHistory, Start, Trapping, air_outlets};
pub use van_genuchten::{FitError, VgFit, fit_van_genuchten, vg_saturation};
pub use vti::{PHASE_GAS, PHASE_LIQUID, PHASE_SOLID};

/// Low-level pieces, public for tests and benchmarks.
pub mod raw {
    pub use super::bits::BitGrid;
    pub use super::edt::{dilate_sq, edt_sq, power_cover};
    pub use super::envelope::INF;
    pub use super::paint::{BallRows, dilate_bits};
    pub use super::voxel::{LIQUID, SOLID, voxelize};
}

use crate::geometry::{Aabb, Packing};
use serde::Serialize;
use std::path::PathBuf;

/// Box faces in the order used by every `[bool; 6]` of this module.
pub const FACES: [&str; 6] = ["x-", "x+", "y-", "y+", "z-", "z+"];

/// What lies outside the box faces for the distance transform: closed walls (a layer of solid) or open
/// faces (nothing), which decides whether pores along a face are bounded by it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FaceBoundary {
    /// A layer of solid voxels outside every face (a DEM sample between walls).
    #[default]
    Solid,
    /// Voxels outside the box do not exist (periodic samples, the PoreSpy reference).
    Open,
}

/// Where gas may enter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Access {
    /// No access limitation: larger pores drain first (the paper's choice).
    #[default]
    None,
    /// Keep only seed clusters 6-connected to pore voxels on these faces [x−, x+, y−, y+, z−, z+].
    /// Inlet faces are open for the distance transform whatever [`FaceBoundary`] says (gas enters there).
    Faces([bool; 6]),
}

/// How the gas of a suction step is built without access limitation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Opening {
    /// model.md §4's definition, each suction on its own: the union of the balls of radius r centred on the
    /// pore voxels with D ≥ r (the textbook Hilpert–Miller opening).
    #[default]
    Balls,
    /// The whole curve from one local-thickness map of maximal inscribed balls B(v, D(v)): monotone in s
    /// voxel by voxel and closer to the continuum on coarse grids, but it drains 1–2 % more of the pore
    /// than `Balls` at 1 µm on the reference packings. Not combinable with access limitation.
    Thickness,
}

/// A phase image to write at one of the curve's suctions.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseImage {
    /// Suction (Pa); must be one of the curve's suctions.
    pub suction: f64,
    /// Where to write the image (.vti).
    pub path: PathBuf,
}

/// Options of [`drainage_curve`].
#[derive(Debug, Clone, PartialEq)]
pub struct PmOptions {
    /// Voxel size h (m).
    pub voxel: f64,
    /// What lies outside the box faces (closed walls or open).
    pub walls: FaceBoundary,
    /// Where gas may enter.
    pub access: Access,
    /// How the gas of a step is built.
    pub opening: Opening,
    /// Spacing of the surface samples as a fraction of h (default 1).
    pub sample_spacing: f64,
    /// Refuse a grid whose [`memory_estimate`] exceeds this many bytes (default: no limit).
    pub memory_limit: Option<u64>,
    /// Phase images (.vti) to write.
    pub images: Vec<PhaseImage>,
    /// Contact angle θ of the liquid on the grains (rad, 0 ≤ θ < π/2): a drying interface at suction s has
    /// radius r = 2γ·cos θ/s (model.md §4). Default 0.
    pub contact_angle: f64,
}

impl PmOptions {
    /// Defaults with voxel size `voxel` (m): solid walls, no access limitation, the ball opening.
    pub fn new(voxel: f64) -> Self {
        Self {
            voxel,
            walls: FaceBoundary::Solid,
            access: Access::None,
            opening: Opening::Balls,
            sample_spacing: 1.0,
            memory_limit: None,
            images: Vec::new(),
            contact_angle: 0.0,
        }
    }

    /// The default voxel size for a packing: R_min/6 (model.md §4).
    pub fn default_voxel(packing: &Packing) -> f64 {
        packing.radii.iter().copied().fold(f64::INFINITY, f64::min) / 6.0
    }
}

/// One suction step of a curve. SI units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PmStep {
    /// Suction s (Pa).
    pub suction: f64,
    /// Meniscus radius r = 2γ/s (m); infinite at s = 0.
    pub radius: f64,
    /// Degree of saturation: the voxel count where resolved, the van Genuchten value where extrapolated
    /// (NaN if no fit could be made).
    pub sr: f64,
    /// Liquid voxels / pore voxels, also where not resolved.
    pub sr_voxel: f64,
    /// r < 2h: the grid does not resolve this suction (model.md §4).
    pub extrapolated: bool,
    /// Pore voxels holding liquid.
    pub liquid_voxels: u64,
    /// Liquid–solid interface area on the spheres by surface sampling (m²).
    pub interface_area: f64,
    /// Liquid–solid voxel faces × h² (m²), about 1.4–1.5 × the true area.
    pub interface_area_faces: f64,
    /// Wetted area of each sphere by surface sampling (m²), in packing order.
    pub particle_area: Vec<f64>,
    /// Wall time of this step's own work (s); the shared set-up is in [`PmCurve::setup_seconds`].
    pub seconds: f64,
}

/// A drainage curve and what it was computed on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PmCurve {
    /// One per requested suction, in the order given.
    pub steps: Vec<PmStep>,
    /// Voxels along x, y and z.
    pub dims: [usize; 3],
    /// Corner of voxel (0, 0, 0) (m).
    pub origin: [f64; 3],
    /// Voxel size h (m).
    pub voxel: f64,
    /// Voxels outside every sphere.
    pub pore_voxels: u64,
    /// Pore voxels / voxels.
    pub porosity: f64,
    /// Largest distance from a pore voxel centre to the solid, D_max·h (m).
    pub max_pore_radius: f64,
    /// Sphere surface area inside the box outside other spheres, by the surface samples (the interface
    /// area at Sr = 1) (m²).
    pub solid_area: f64,
    /// Solid–pore voxel faces × h² (m²).
    pub solid_area_faces: f64,
    /// Surface samples that count (in the box, outside other spheres).
    pub surface_samples: u64,
    /// Van Genuchten fit of the resolved points (requested and support), if one could be made.
    pub fit: Option<VgFit>,
    /// Why no van Genuchten fit could be made, if none was.
    pub fit_error: Option<String>,
    /// The (suction, Sr) points fitted; 8 support points (radii from the largest pore to 2h) are added
    /// when a requested suction is extrapolated and fewer than 6 requested suctions are resolved.
    pub fit_points: Vec<(f64, f64)>,
    /// Voxelisation, distance transform and surface sampling (s).
    pub setup_seconds: f64,
    /// Whole curve (s).
    pub seconds: f64,
    /// The memory the computation was estimated to need.
    pub memory: MemoryEstimate,
}

/// Why a drainage curve was not computed.
#[derive(Debug, thiserror::Error)]
pub enum PmError {
    /// An input out of its range, found before any work.
    #[error("{field} = {value}: {reason}")]
    Invalid {
        /// The input's name.
        field: &'static str,
        /// Its value as given.
        value: String,
        /// What it must be.
        reason: String,
    },
    /// The grid would need more memory than [`PmOptions::memory_limit`].
    #[error(
        "the grid {dims:?} ({voxels} voxels) needs about {:.2} GB, more than the limit of {:.2} GB; try a voxel size of {suggested_voxel:e} m or more",
        *bytes as f64 / 1e9,
        *limit as f64 / 1e9
    )]
    TooLarge {
        /// Voxels along x, y and z.
        dims: [usize; 3],
        /// Number of voxels.
        voxels: u64,
        /// Estimated memory (bytes).
        bytes: u64,
        /// The limit (bytes).
        limit: u64,
        /// A voxel size that fits the limit (m).
        suggested_voxel: f64,
    },
    /// A phase image could not be written.
    #[error("writing {path}: {source}")]
    Io {
        /// The image's path.
        path: String,
        /// What the system said.
        source: std::io::Error,
    },
}

/// Memory a [`drainage_curve`] call would need.
pub fn memory_estimate(
    packing: &Packing,
    bounds: &Aabb,
    steps: usize,
    opts: &PmOptions,
) -> MemoryEstimate {
    memory::estimate(
        bounds,
        &packing.radii,
        opts.voxel,
        opts.sample_spacing * opts.voxel,
        steps,
    )
}
