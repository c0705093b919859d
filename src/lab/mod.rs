//! Laboratory protocols (model.md §5): sample generation, isotropic compression, desaturation, triaxial tests
//! and campaigns, as small state machines over the DEM world.

pub mod coupling;
pub mod generate;
pub mod record;
pub mod run;
pub mod series;
pub mod setup;
pub mod stage;

pub use run::{NoFiles, Run, RunError, RunIo, WithProgress};
