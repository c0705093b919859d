//! Scenario files (TOML): every field with its default, unit strings at the edges, validation before any
//! work starts. Errors name the field, the value and the reason.

mod schema;
mod validate;

pub use schema::*;
pub use validate::{
    MIN_PARTICLES, MIN_VOXELS_PER_DIAMETER, check_voxel, contact_law, timestep_bound_scale,
};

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
    #[error("{}field `{field}` = {value}: {reason}", in_origin(origin))]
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
    /// Several errors, one per line, in the order of the file.
    #[error("{}", errors.iter().map(ToString::to_string).collect::<Vec<_>>().join("\n"))]
    Several {
        /// Every error found (none of them `Several`).
        errors: Vec<ScenarioError>,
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

/// `origin: `, or nothing for an error not yet placed in a file.
fn in_origin(origin: &str) -> String {
    if origin.is_empty() {
        String::new()
    } else {
        format!("{origin}: ")
    }
}

impl Scenario {
    /// Parse and validate a scenario a user wrote, from TOML text; `origin` names it in messages. Every
    /// error is reported (`ScenarioError::Several`), keys that override each other included; a file that is
    /// not TOML, or a field that cannot be read as its type, is one error.
    pub fn from_toml(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        Self::parse(text, origin, true)
    }

    /// Parse and validate a resolved scenario this program wrote (a run folder's `scenario.toml`, a
    /// checkpoint's), in which every key is written out: keys that override each other (`timestep` and
    /// `timestep_factor`, …) are no conflict there.
    pub fn from_resolved(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        Self::parse(text, origin, false)
    }

    fn parse(text: &str, origin: &str, as_written: bool) -> Result<Scenario, ScenarioError> {
        let (scenario, errors) = Self::parse_all(text, origin, as_written)?;
        ScenarioError::from_list(errors)?;
        Ok(scenario)
    }

    /// A scenario a user wrote and every error its values have (each with `origin`), so that a caller
    /// can add the errors of what the scenario names (its packing, its `sample.from`) and report them all
    /// at once. Only a text that is not TOML, or a field that cannot be read as its type, is an `Err`.
    pub fn with_errors(
        text: &str,
        origin: &str,
    ) -> Result<(Scenario, Vec<ScenarioError>), ScenarioError> {
        Self::parse_all(text, origin, true)
    }

    fn parse_all(
        text: &str,
        origin: &str,
        as_written: bool,
    ) -> Result<(Scenario, Vec<ScenarioError>), ScenarioError> {
        let parse_error = |e: toml::de::Error| ScenarioError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        };
        let de = toml::Deserializer::parse(text).map_err(parse_error)?;
        let scenario: Scenario = serde_path_to_error::deserialize(de)
            .map_err(|e| ScenarioError::from_serde(text, origin, e))?;
        let mut found = validate::Found::default();
        if as_written {
            let doc: toml::Table = text.parse().map_err(parse_error)?;
            validate::conflicts(&doc, &mut found);
        }
        scenario.collect_errors(&mut found);
        let errors = found.0.into_iter().map(|e| e.with_origin(origin)).collect();
        Ok((scenario, errors))
    }

    /// Read a scenario file; see `with_errors`.
    pub fn load_with_errors(path: &Path) -> Result<(Scenario, Vec<ScenarioError>), ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::with_errors(&text, &path.display().to_string())
    }

    /// Read, parse and validate a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// The fully resolved scenario as TOML (SI units, every default written out), except a key that another
    /// key written overrides (model.md §5.5: `timestep_factor` beside `timestep`, …), so that the text reads
    /// back as a user's scenario too.
    pub fn to_toml(&self) -> String {
        let text = toml::to_string(self).expect("a scenario always serialises");
        let overrides = self.dem.timestep.is_some()
            || self.sample.packing.is_some()
            || self.stages.iter().any(|st| match st {
                Stage::Triaxial(t) => t.strain_rate.is_some(),
                Stage::Prepare(p) => p.target_void_ratio.is_some(),
                _ => false,
            });
        if overrides {
            without_overridden(&text)
        } else {
            text
        }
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

    /// `Ok` for no error, the error itself for one, `Several` for more.
    pub fn from_list(mut errors: Vec<ScenarioError>) -> Result<(), ScenarioError> {
        match errors.len() {
            0 => Ok(()),
            1 => Err(errors.remove(0)),
            _ => Err(ScenarioError::Several { errors }),
        }
    }

    /// The scenario's name in messages, on this error and on every error it holds.
    pub fn with_origin(self, origin: &str) -> Self {
        match self {
            ScenarioError::Several { errors } => ScenarioError::Several {
                errors: errors.into_iter().map(|e| e.with_origin(origin)).collect(),
            },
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

/// `text` (a serialised scenario: one `[section]` or `[[stages]]` header per table, one `key = value` per
/// line) without the lines of the keys that a key of the same table overrides (`validate::CONFLICTS`).
fn without_overridden(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut block: Vec<&str> = Vec::new();
    let flush = |block: &mut Vec<&str>, out: &mut String| {
        let header = block.first().copied().unwrap_or_default();
        let section = header.trim_matches(|c| c == '[' || c == ']');
        let has = |key: &str| block.iter().any(|l| l.starts_with(&format!("{key} = ")));
        let dropped: Vec<&str> = validate::CONFLICTS
            .iter()
            .filter(|(sec, wins, _)| *sec == section && has(wins))
            .map(|(_, _, loses)| *loses)
            .collect();
        for line in block.drain(..) {
            if !dropped.iter().any(|k| line.starts_with(&format!("{k} = "))) {
                out.push_str(line);
                out.push('\n');
            }
        }
    };
    for line in text.lines() {
        if line.starts_with('[') {
            flush(&mut block, &mut out);
        }
        block.push(line);
    }
    flush(&mut block, &mut out);
    out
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

/// The fields a resumed run may take from an edited `scenario.toml` (`unsatdem resume --accept-edit`):
/// those that choose which files are written and when, never what is computed, so that the results stay
/// bitwise those of an uninterrupted run. `output.series_every` is not among them: it sets the rows of
/// `series.csv`.
pub const SAFE_TO_EDIT: [&str; 4] = [
    "output.vtk",
    "output.vtk_caps",
    "output.vtk_every",
    "output.checkpoint_every",
];

/// A field whose value differs between two scenarios.
#[derive(Debug, Clone, PartialEq)]
pub struct Difference {
    /// Its path, as `check` and error messages write it (`stages[0].sigma3`).
    pub field: String,
    /// Its value in the first scenario (`absent` when it has none).
    pub before: String,
    /// Its value in the second.
    pub after: String,
}

impl Difference {
    /// Whether `resume --accept-edit` may take the edited value (`SAFE_TO_EDIT`).
    pub fn is_safe(&self) -> bool {
        SAFE_TO_EDIT.contains(&self.field.as_str())
    }
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}`: {} → {}", self.field, self.before, self.after)
    }
}

impl Scenario {
    /// Every field whose resolved value differs from `other`'s, in the order of the resolved file.
    pub fn differences(&self, other: &Scenario) -> Vec<Difference> {
        let as_value = |s: &Scenario| toml::Value::try_from(s).ok();
        let mut out = Vec::new();
        if let (Some(a), Some(b)) = (as_value(self), as_value(other)) {
            differ("", Some(&a), Some(&b), &mut out);
        }
        out
    }
}

/// Push the paths under `path` at which `a` and `b` differ.
fn differ(path: &str, a: Option<&toml::Value>, b: Option<&toml::Value>, out: &mut Vec<Difference>) {
    use toml::Value;
    let join = |key: &str| {
        if path.is_empty() {
            key.to_string()
        } else {
            format!("{path}.{key}")
        }
    };
    match (a, b) {
        (Some(Value::Table(x)), Some(Value::Table(y))) => {
            for (k, v) in x {
                differ(&join(k), Some(v), y.get(k), out);
            }
            for (k, v) in y.iter().filter(|(k, _)| !x.contains_key(*k)) {
                differ(&join(k), None, Some(v), out);
            }
        }
        (Some(Value::Array(x)), Some(Value::Array(y)))
            if x.len() == y.len() && x.iter().all(Value::is_table) =>
        {
            for (k, (v, w)) in x.iter().zip(y).enumerate() {
                differ(&format!("{path}[{k}]"), Some(v), Some(w), out);
            }
        }
        _ if a == b => {}
        _ => {
            let show = |v: Option<&Value>| v.map_or_else(|| "absent".to_string(), Value::to_string);
            out.push(Difference {
                field: path.to_string(),
                before: show(a),
                after: show(b),
            });
        }
    }
}
