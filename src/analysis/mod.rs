//! Micro-mechanical analysis (SPEC 6). Reads a [`crate::snapshot::Snapshot`], never mutates state.
