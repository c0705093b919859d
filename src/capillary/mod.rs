//! The capillary model (SPEC 3): liquid–solid interfaces (caps) from the hemisphere approximation, isolated
//! caps recomputed with the toroidal approximation, and the capillary force on every particle from a
//! Fibonacci lattice (SPEC 3.4–3.6) or by exact integration over the union of caps (SPEC 3.6b).
//!
//! Pure: it takes sphere centres, radii, a suction and options, and never imports the DEM.

mod cap;
pub mod exact;
mod options;
mod result;

pub use cap::Cap;
pub use options::{CapillaryOptions, Integration, LineCap, NoToroidalRoot, TorqueMode};
pub use result::{Bridge, BridgeModel, CapillaryResult, ParticleInterface};
