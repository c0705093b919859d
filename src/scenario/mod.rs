//! Scenario files (TOML): every field with its default, unit strings at the edges, validation before work.
