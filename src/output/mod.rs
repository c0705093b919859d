//! Everything the program writes: tables, summaries, checkpoints, VTK, plots and reports.

pub mod checkpoint;
pub mod lock;
pub mod plots;
pub mod report;
pub mod run_dir;
pub mod snapshot_files;
pub mod tables;
pub mod vtk;
