//! unsatdem: a discrete element model of unsaturated granular soil.
//!
//! Data flows one way: scenario → sample → protocol stages that drive the DEM world → analysis → output,
//! with campaigns above runs. The modules form layers, and a module imports only from the layers below it
//! (`tests/layering.rs` checks every `crate::` path against this order):
//!
//! | layer | modules |
//! |---|---|
//! | ground | [`units`], [`atomic`], [`table`], [`geometry`] |
//! | models | [`capillary`], [`pore`] (pure: spheres, a suction and options in; forces, saturation out) |
//! | snapshot | [`snapshot`] (a read-only picture of the state at one step) |
//! | dem | [`dem`] (the particle state; capillary forces are external loads) |
//! | analysis | [`analysis`] (reads state, never mutates it) |
//! | lab | [`scenario`], [`lab`] (the protocols and runs) |
//! | output | [`output`] (tables, checkpoints, VTK, plots, reports) |
//! | campaign | [`campaign`] (test matrices over runs) |
//!
//! The command-line interface sits above all of them in the binary. ARCHITECTURE.md says where things go.

pub mod analysis;
pub mod atomic;
pub mod campaign;
pub mod capillary;
pub mod dem;
pub mod geometry;
pub mod lab;
pub mod output;
pub mod pore;
pub mod scenario;
pub mod snapshot;
pub mod table;
pub mod units;

/// Program version, for summaries and job identities.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Commit the program was built from ("unknown" outside a git checkout).
pub const COMMIT: &str = env!("UNSATDEM_COMMIT");

/// Cargo build profile ("release", "debug").
pub const PROFILE: &str = env!("UNSATDEM_PROFILE");
