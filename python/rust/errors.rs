//! The Python exceptions: a world file that cannot be used (with its file, line and
//! field as attributes) and everything else skyguide refuses.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use skyguide::WorldError;

pyo3::create_exception!(
    _skyguide,
    WorldFileError,
    PyValueError,
    "A world file that cannot be used: `path`, `line`, `col`, `field` say where, `msg` what was expected."
);
pyo3::create_exception!(
    _skyguide,
    SkyguideError,
    PyRuntimeError,
    "A mission, plan or sweep skyguide could not set up or run."
);

/// A world error as a `WorldFileError` carrying where it is.
pub fn world_error(e: &WorldError) -> PyErr {
    let err = WorldFileError::new_err(e.to_string());
    let (path, line, col, field, msg) = match e {
        WorldError::NotFound { name, .. } => (name.clone(), 0, 0, String::new(), e.to_string()),
        WorldError::Io { path, source } => (
            path.display().to_string(),
            0,
            0,
            String::new(),
            source.to_string(),
        ),
        WorldError::Parse {
            path,
            line,
            col,
            msg,
        } => (
            path.display().to_string(),
            *line,
            *col,
            String::new(),
            msg.clone(),
        ),
        WorldError::Invalid {
            path,
            line,
            field,
            msg,
        } => (
            path.display().to_string(),
            *line,
            0,
            field.clone(),
            msg.clone(),
        ),
    };
    Python::attach(|py| {
        let v = err.value(py);
        // Setting attributes on a fresh exception instance cannot fail in practice; if it
        // did, the message still says everything.
        let _ = v.setattr("path", path);
        let _ = v.setattr("line", line);
        let _ = v.setattr("col", col);
        let _ = v.setattr("field", field);
        let _ = v.setattr("msg", msg);
    });
    err
}

/// Anything else as a `SkyguideError` with its message.
pub fn skyguide_error(e: impl std::fmt::Display) -> PyErr {
    SkyguideError::new_err(e.to_string())
}
