//! Laboratory protocols (model.md §5): sample generation, and the stages of a run (preparation,
//! consolidation, desaturation, triaxial tests) as protocol types over the DEM world.

pub mod coupling;
pub mod generate;
pub mod memory;
pub mod protocol;
pub mod record;
pub mod run;
pub mod series;
pub mod setup;
pub mod summary;

pub use protocol::{ActiveStage, Flow};
pub use run::{Control, NoFiles, Run, RunError, RunIo, StopAt, WithProgress};
pub use summary::StageSummary;
