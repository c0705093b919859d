//! Everything the program writes: atomic files, tables, summaries, checkpoints, VTK, plots and reports.

mod atomic;
pub mod checkpoint;
pub mod plots;
pub mod report;
pub mod run_dir;
pub mod snapshot_files;
pub mod tables;
pub mod vtk;

pub use atomic::{AtomicFile, write_atomic};
