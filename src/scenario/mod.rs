//! Scenario files (TOML): every field with its default, unit strings at the edges, validation before any
//! work starts. Errors name the field, the value and the reason.

mod schema;
mod validate;

pub use schema::*;
pub use validate::{contact_law, timestep_bound_scale};

use std::path::Path;

/// Why a scenario is refused; every message names the scenario and the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The text is not TOML, or not a scenario.
    #[error("{origin}: {message}")]
    Parse {
        /// The scenario's name in messages (its file).
        origin: String,
        /// What is wrong.
        message: String,
    },
    /// A field cannot be read as its type.
    #[error("{origin}: field `{field}`: {message}")]
    Field {
        /// The scenario's name in messages (its file).
        origin: String,
        /// The field's path, e.g. `stages[0].suctions[1]`.
        field: String,
        /// Why it cannot be read.
        message: String,
    },
    /// A field's value is out of its range.
    #[error("{origin}: field `{field}` = {value}: {reason}")]
    Invalid {
        /// The scenario's name in messages (its file).
        origin: String,
        /// The field's path.
        field: String,
        /// The refused value.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// The file cannot be read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The reading error.
        message: String,
    },
}

impl Scenario {
    /// Parse and validate a scenario from TOML text; `origin` names it in messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        let de = toml::Deserializer::parse(text).map_err(|e| ScenarioError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        let scenario: Scenario = serde_path_to_error::deserialize(de)
            .map_err(|e| ScenarioError::from_serde(text, origin, e))?;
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
    /// The error of reading `text` as a scenario, with the field it concerns. An error inside a stage is read
    /// again from that stage's own table (`Stage::from_table`), whose path inside the stage the outer path
    /// cannot see.
    fn from_serde(
        text: &str,
        origin: &str,
        e: serde_path_to_error::Error<toml::de::Error>,
    ) -> Self {
        let path = e.path().to_string();
        if let Some((k, inner)) = stage_error(text, e.path()) {
            return ScenarioError::Field {
                origin: origin.to_string(),
                field: format!("stages[{k}].{}", inner.0),
                message: inner.1,
            };
        }
        let message = e.into_inner().to_string();
        if path == "." {
            return ScenarioError::Parse {
                origin: origin.to_string(),
                message,
            };
        }
        ScenarioError::Field {
            origin: origin.to_string(),
            field: path,
            message,
        }
    }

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

/// The stage and the (field, message) of an error raised at `stages[k]` by a field inside that stage.
fn stage_error(text: &str, path: &serde_path_to_error::Path) -> Option<(usize, (String, String))> {
    use serde_path_to_error::Segment;
    let segments: Vec<&Segment> = path.iter().collect();
    let k = match segments.as_slice() {
        [Segment::Map { key }, Segment::Seq { index }] if key == "stages" => *index,
        _ => return None,
    };
    let document: toml::Table = text.parse().ok()?;
    let table = document
        .get("stages")?
        .as_array()?
        .get(k)?
        .as_table()?
        .clone();
    match Stage::from_table(table) {
        Err(StageError {
            field: Some(field),
            message,
        }) => Some((k, (field, message))),
        _ => None,
    }
}
