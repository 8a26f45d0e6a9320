//! Python values (dicts, lists, numbers, numpy arrays) as the scene file's TOML, and the
//! core's pairs as numpy arrays.

use numpy::ndarray::Array2;
use numpy::{Element, IntoPyArray, PyArray2};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use super::errors::parse_error;

pub(super) fn child(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// Converts plain Python data (dicts, lists, tuples, numbers, strings, numpy arrays and scalars)
/// to a TOML value, so that the scene schema is deserialized by the same serde code as a file.
/// TOML has floats for NaN and infinities, so `validate` reports them by field. `None` means
/// "absent": a key whose value is `None` is left out.
pub(super) fn toml_value(value: &Bound<'_, PyAny>, path: &str) -> PyResult<Option<toml::Value>> {
    if value.is_none() {
        return Ok(None);
    }
    let is_builtin = value.is_instance_of::<PyBool>()
        || value.is_instance_of::<PyInt>()
        || value.is_instance_of::<PyFloat>()
        || value.is_instance_of::<PyString>()
        || value.is_instance_of::<PyDict>()
        || value.is_instance_of::<PyList>()
        || value.is_instance_of::<PyTuple>();
    if !is_builtin && value.hasattr(intern!(value.py(), "tolist"))? {
        // numpy arrays and scalars
        let plain = value.call_method0(intern!(value.py(), "tolist"))?;
        return toml_value(&plain, path);
    }
    let converted = if value.is_instance_of::<PyBool>() {
        toml::Value::Boolean(value.extract::<bool>()?)
    } else if value.is_instance_of::<PyInt>() {
        let i = value
            .extract::<i64>()
            .map_err(|_| parse_error(path, format!("integer {value} is out of range")))?;
        toml::Value::Integer(i)
    } else if value.is_instance_of::<PyFloat>() {
        toml::Value::Float(value.extract::<f64>()?)
    } else if value.is_instance_of::<PyString>() {
        toml::Value::String(value.extract::<String>()?)
    } else if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in dict.iter() {
            let key: String = k
                .extract()
                .map_err(|_| parse_error(path, format!("key {k} is not a string")))?;
            if let Some(v) = toml_value(&v, &child(path, &key))? {
                table.insert(key, v);
            }
        }
        toml::Value::Table(table)
    } else if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (k, item) in value.try_iter()?.enumerate() {
            let at = format!("{path}[{k}]");
            match toml_value(&item?, &at)? {
                Some(v) => items.push(v),
                None => return Err(parse_error(&at, "None in a list")),
            }
        }
        toml::Value::Array(items)
    } else {
        let kind = value.get_type().name()?;
        return Err(parse_error(
            path,
            format!("a value of type {kind} is not scene data"),
        ));
    };
    Ok(Some(converted))
}

pub(super) fn pairs<'py, T: Element + Copy>(
    py: Python<'py>,
    rows: &[[T; 2]],
) -> Bound<'py, PyArray2<T>> {
    let flat: Vec<T> = rows.iter().flatten().copied().collect();
    Array2::from_shape_vec((rows.len(), 2), flat)
        .expect("rows of two fill an (n, 2) array")
        .into_pyarray(py)
}
