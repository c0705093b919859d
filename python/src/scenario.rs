//! Scenarios: TOML text checked by the library, the resolved scenario as TOML (`unsatdem check`) or JSON.

use crate::input_error;
use pyo3::prelude::*;
use unsatdem::scenario::{Scenario, ScenarioError};

/// The field an error names; of several errors, the first one's.
fn error_field(e: &ScenarioError) -> Option<String> {
    match e {
        ScenarioError::Field { field, .. } | ScenarioError::Invalid { field, .. } => {
            Some(field.clone())
        }
        ScenarioError::Several { errors } => errors.first().and_then(error_field),
        _ => None,
    }
}

/// The library's refusal as an `InputError` on the field it names (the first, when there are several;
/// the message lists them all).
pub(crate) fn scenario_error(py: Python<'_>, e: ScenarioError) -> PyErr {
    let field = error_field(&e);
    input_error(py, field.as_deref(), e.to_string())
}

/// Parse and validate scenario text; `origin` names it in messages.
pub(crate) fn parse(py: Python<'_>, text: &str, origin: &str) -> PyResult<Scenario> {
    Scenario::from_toml(text, origin).map_err(|e| scenario_error(py, e))
}

/// The resolved scenario as `unsatdem check` prints it (TOML, SI units, every default).
#[pyfunction]
pub fn scenario_check(py: Python<'_>, text: &str, origin: &str) -> PyResult<String> {
    Ok(parse(py, text, origin)?.to_toml())
}

/// The resolved scenario as JSON text (the TOML of `scenario_check`, table for table).
#[pyfunction]
pub fn scenario_json(py: Python<'_>, text: &str, origin: &str) -> PyResult<String> {
    let resolved = parse(py, text, origin)?.to_toml();
    let value: toml::Value = toml::from_str(&resolved)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    serde_json::to_string(&value)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
}

/// TOML text of a JSON object (a scenario given as a Python dict).
#[pyfunction]
pub fn toml_from_json(py: Python<'_>, json: &str) -> PyResult<String> {
    let value: toml::Value = serde_json::from_str(json)
        .map_err(|e| input_error(py, None, format!("scenario dict: {e}")))?;
    toml::to_string(&value).map_err(|e| input_error(py, None, format!("scenario dict: {e}")))
}
