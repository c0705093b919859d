//! The native part of the Python package `unsatdem` (`unsatdem._unsatdem`): thin wrappers that turn numpy
//! arrays into the library's inputs, run the library with the GIL released, and hand back numpy arrays. The
//! Python layer (`unsatdem/__init__.py`) checks shapes and dtypes and documents every function.

mod campaign;
mod capillary;
mod csv_columns;
mod packing;
mod pm;
mod run;
mod scenario;

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    unsatdem,
    InputError,
    PyValueError,
    "A refused input: the message names the field, the value and the reason (as the command line does); \
     `.field` holds the field's name where one is known."
);

/// `InputError(message)` with `.field` set (None where the library names no single field).
pub(crate) fn input_error(py: Python<'_>, field: Option<&str>, message: String) -> PyErr {
    let err = InputError::new_err(message);
    let _ = err.value(py).setattr("field", field);
    err
}

/// The CLI's refusal text `FIELD VALUE: REASON` as an `InputError` on `field`.
pub(crate) fn refused(
    py: Python<'_>,
    field: &str,
    value: impl std::fmt::Display,
    reason: impl std::fmt::Display,
) -> PyErr {
    input_error(py, Some(field), format!("{field} {value}: {reason}"))
}

/// Run `f` with the GIL released, on a pool of `threads` threads when given (results do not depend on the
/// thread count, model.md §2.6), else on rayon's global pool.
pub(crate) fn compute<T: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    match threads {
        None => Ok(py.detach(f)),
        Some(0) => Err(refused(py, "threads", 0, "must be at least 1")),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
            Ok(py.detach(|| pool.install(f)))
        }
    }
}

/// The native module.
#[pymodule]
fn _unsatdem(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("VERSION", unsatdem::VERSION)?;
    m.add("COMMIT", unsatdem::COMMIT)?;
    m.add_function(wrap_pyfunction!(packing::read_packing, m)?)?;
    m.add_function(wrap_pyfunction!(packing::write_packing, m)?)?;
    m.add_function(wrap_pyfunction!(capillary::capillary_forces, m)?)?;
    m.add_function(wrap_pyfunction!(pm::pm_curve, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::scenario_check, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::scenario_json, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::toml_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::resume, m)?)?;
    m.add_function(wrap_pyfunction!(run::write_report, m)?)?;
    m.add_function(wrap_pyfunction!(csv_columns::read_table, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::campaign, m)?)?;
    Ok(())
}
