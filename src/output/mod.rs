//! Everything the program writes: atomic files, tables, summaries, checkpoints, VTK, plots and reports.

mod atomic;
pub mod checkpoint;
pub mod run_dir;

pub use atomic::{AtomicFile, write_atomic};
