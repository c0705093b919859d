//! Reliability: every case of the hostile-input review (model.md §7): output folders that are never
//! clobbered or mixed, resources refused before any allocation, no stray temporary files, inputs refused
//! before work with exit code 2 and the field named, and no non-finite value in an output. Each case checks
//! the exit code, the message and the files left behind.

#[path = "reliability/support.rs"]
mod support;

#[path = "reliability/folders.rs"]
mod folders;

#[path = "reliability/resources.rs"]
mod resources;

#[path = "reliability/refusals.rs"]
mod refusals;
