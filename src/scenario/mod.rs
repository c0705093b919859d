//! Scenario files (TOML): every field with its default, unit strings at the edges, validation before any
//! work starts. Errors name the field, the value and the reason.

mod schema;
mod validate;

pub use schema::*;
pub use validate::{contact_law, timestep_bound_scale};

use std::path::Path;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    #[error("{origin}: {message}")]
    Parse { origin: String, message: String },
    #[error("{origin}: field `{field}` = {value}: {reason}")]
    Invalid {
        origin: String,
        field: String,
        value: String,
        reason: String,
    },
    #[error("{path}: {message}")]
    Io { path: String, message: String },
}

impl Scenario {
    /// Parse and validate a scenario from TOML text; `origin` names it in messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        let de = toml::Deserializer::parse(text).map_err(|e| ScenarioError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        let scenario: Scenario = serde_path_to_error::deserialize(de).map_err(|e| {
            let mut path = e.path().to_string();
            let mut inner = e.into_inner().to_string();
            // An error inside a stage carries its own path (see `Stage`'s deserializer): join the two.
            if let Some(at) = inner.find(schema::INNER_PATH) {
                let rest = &inner[at + schema::INNER_PATH.len()..];
                if let Some((sub, msg)) = rest.split_once('\u{1}') {
                    path = format!("{path}.{sub}");
                    inner = msg.to_string();
                }
            }
            ScenarioError::Parse {
                origin: origin.to_string(),
                message: if path == "." {
                    inner
                } else {
                    format!("field `{path}`: {inner}")
                },
            }
        })?;
        scenario.validate().map_err(|e| e.with_origin(origin))?;
        Ok(scenario)
    }

    /// Read, parse and validate a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// The fully resolved scenario as TOML (SI units, every default written out).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario always serialises")
    }
}

impl ScenarioError {
    pub(crate) fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        ScenarioError::Invalid {
            origin: String::new(),
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    fn with_origin(self, origin: &str) -> Self {
        match self {
            ScenarioError::Invalid {
                field,
                value,
                reason,
                ..
            } => ScenarioError::Invalid {
                origin: origin.to_string(),
                field,
                value,
                reason,
            },
            other => other,
        }
    }
}
