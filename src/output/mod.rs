//! Everything the program writes: atomic files, tables, summaries, checkpoints, VTK, plots and reports.

mod atomic;

pub use atomic::{AtomicFile, write_atomic};
