//! unsatdem: a discrete element model of unsaturated granular soil.
//!
//! Data flows one way: scenario → sample → protocol stages that drive the DEM world → analysis → output.
//! [`capillary`] and [`pore`] are pure models over spheres; [`dem`] owns the particle state and takes
//! capillary forces as external loads; [`lab`] holds the protocols; [`analysis`] reads state; [`output`]
//! writes files.

pub mod analysis;
pub mod capillary;
pub mod dem;
pub mod geometry;
pub mod lab;
pub mod output;
pub mod pore;
pub mod scenario;
pub mod snapshot;
pub mod units;

/// Program version, for summaries and job identities.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Commit the program was built from ("unknown" outside a git checkout).
pub const COMMIT: &str = env!("UNSATDEM_COMMIT");

/// Cargo build profile ("release", "debug").
pub const PROFILE: &str = env!("UNSATDEM_PROFILE");
