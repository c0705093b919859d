//! The capillary model (model.md §3): liquid–solid interfaces (caps) from the hemisphere approximation, isolated
//! caps recomputed with the toroidal approximation, and the capillary force on every particle from a
//! Fibonacci lattice (model.md §3.4–3.6) or by exact integration over the union of caps (model.md §3.8).
//!
//! Pure: it takes sphere centres, radii, a suction and options, and never imports the DEM. The stages are
//! public functions, so that the DEM coupling and the analysis can reuse them:
//! `hemisphere_caps` → `interfaces` (bridges, isolation, `toroidal_bridge`, per-particle caps) →
//! `lattice_interface` per particle; `CapillaryModel` runs them all.

mod cap;
mod error;
pub mod exact;
mod hemisphere;
mod integrate;
mod interfaces;
mod kernels;
mod lattice;
mod model;
mod options;
mod result;
mod toroidal;
mod triangle;

pub use cap::Cap;
pub use error::CapillaryError;
pub use hemisphere::{
    BridgeGeometry, has_bridge, hemisphere_caps, hemisphere_caps_angle, meniscus_radius,
};
pub use integrate::{
    LatticeScratch, MAX_CAPS, half_spacing_angle, lattice_interface, lattice_interface_angle,
    lattice_interface_in, lattice_interface_with,
};
pub use interfaces::{
    Interfaces, capillary_candidates, caps_disjoint, interfaces, interfaces_from_candidates,
    interfaces_with_angle,
};
pub use kernels::InstructionSet;
pub use lattice::{Lattice, fibonacci_lattice};
pub use model::{CapillaryModel, MAX_LATTICE, MIN_LATTICE, validate_options};
pub use options::{
    CapillaryOptions, Integration, LineCap, MAX_CONTACT_ANGLE, NoToroidalRoot, Pendular, TorqueMode,
};
pub use result::{Bridge, BridgeModel, CapillaryResult, ParticleInterface};
pub use toroidal::{
    ToroidalRoots, toroidal_bridge, toroidal_bridge_angle, toroidal_curvature,
    toroidal_curvature_angle, toroidal_roots, toroidal_roots_angle, toroidal_volume,
};
pub use triangle::{
    Wetting, centre_distance, contact_height, contact_triangle, kahan_area, meniscus_height,
    triangle_angles,
};
