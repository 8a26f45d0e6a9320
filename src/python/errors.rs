//! The exceptions of `granet._core` and the crate's errors mapped onto them.

use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::{create_exception, intern};

use crate::error::Error;

create_exception!(
    granet,
    GranetError,
    PyValueError,
    "Base class of granet's errors (a subclass of ValueError); the message is the Rust one."
);
create_exception!(
    granet,
    ParseError,
    GranetError,
    "The scene cannot be parsed: syntax, a wrong type, an unknown key."
);
create_exception!(
    granet,
    SceneError,
    GranetError,
    "A value of the scene is out of range or inconsistent; the message names the field, particle or edge."
);
create_exception!(
    granet,
    GeometryError,
    SceneError,
    "The geometry is invalid: duplicate centres, self-loops, repeated or crossing explicit edges."
);
create_exception!(
    granet,
    InterpenetrationError,
    SceneError,
    "The wall motions make boundary particles interpenetrate; the message names the edges."
);
create_exception!(
    granet,
    UnsupportedError,
    GranetError,
    "The scene asks for a feature this build of granet does not have."
);
create_exception!(
    granet,
    NumericalError,
    GranetError,
    "A computation failed (for example a singular system): not the input's fault as such."
);

/// Maps a core error to its Python exception, keeping the message. File errors are `OSError`,
/// as Python's own file functions raise. Every exception carries `bad_input`
/// ([`Error::is_bad_input`]), which picks the command line's exit status.
pub(super) fn to_py_err(error: Error) -> PyErr {
    let bad_input = error.is_bad_input();
    let err = exception_of(error);
    Python::attach(|py| {
        // Setting an attribute on a fresh exception instance cannot fail in practice; if it
        // did, the exception without it is still the right one to raise.
        let _ = err.value(py).setattr(intern!(py, "bad_input"), bad_input);
    });
    err
}

pub(super) fn exception_of(error: Error) -> PyErr {
    let message = error.to_string();
    match error {
        Error::Parse { .. } => ParseError::new_err(message),
        Error::Io { .. } => PyOSError::new_err(message),
        Error::DuplicateCentre { .. }
        | Error::SelfLoop { .. }
        | Error::RepeatedEdge { .. }
        | Error::CrossingEdges { .. } => GeometryError::new_err(message),
        Error::Interpenetration { .. } => InterpenetrationError::new_err(message),
        Error::Unsupported { .. } => UnsupportedError::new_err(message),
        e if e.is_bad_input() => SceneError::new_err(message),
        _ => NumericalError::new_err(message),
    }
}

pub(super) fn parse_error(path: &str, message: impl std::fmt::Display) -> PyErr {
    let at = if path.is_empty() { "the scene" } else { path };
    to_py_err(Error::Parse {
        format: "Python data",
        message: format!("{at}: {message}"),
    })
}
