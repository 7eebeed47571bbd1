//! Python objects to JSON values and back. A scene given as a dict goes through JSON text, so
//! it is parsed and validated by exactly the code (and with exactly the messages) the CLI uses
//! on a scene file; results come back as the CLI's JSON documents, as Python objects.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Number, Value};

/// A JSON value as a Python object: `null` -> `None`, numbers -> `int` or `float` (a float
/// stays a float, bit for bit), arrays -> `list`, objects -> `dict` (key order kept).
pub fn json_to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => {
            if n.is_f64() {
                PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any()
            } else if let Some(u) = n.as_u64() {
                u.into_pyobject(py)?.into_any()
            } else {
                n.as_i64().unwrap_or_default().into_pyobject(py)?.into_any()
            }
        }
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => {
            let items = items
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, x) in map {
                dict.set_item(k, json_to_py(py, x)?)?;
            }
            dict.into_any()
        }
    })
}

/// A serialisable kernel value (a stats block, a steady state, a geometry report) as the
/// Python form of its JSON.
pub fn to_py<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(value)
        .map_err(|e| PyValueError::new_err(format!("cannot serialise a result: {e}")))?;
    json_to_py(py, &v)
}

/// Why a Python object has no JSON form: the dotted path of the offending item and the reason.
pub struct NotJson {
    /// Path in serde_path_to_error's style, e.g. `vesicle.eta_in` or `axes[0]`.
    pub path: String,
    /// What is wrong with it.
    pub message: String,
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// A Python object (dict, list, tuple, str, int, float, bool, None, numpy scalars) as a JSON
/// value. Non-finite floats have no JSON form and are refused, as the CLI's parser refuses
/// them in a file.
pub fn py_to_json(obj: &Bound<'_, PyAny>, path: &str) -> Result<Value, NotJson> {
    let fail = |message: String| NotJson {
        path: path.to_string(),
        message,
    };
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        return int_to_json(obj).ok_or_else(|| fail("integer out of the 64-bit range".into()));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return float_to_json(f.value()).map_err(fail);
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return s
            .to_cow()
            .map(|s| Value::String(s.to_string()))
            .map_err(|e| fail(e.to_string()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = Map::new();
        for (k, v) in d.iter() {
            let key = k
                .cast::<PyString>()
                .map_err(|_| fail(format!("a key of type {} is not a string", type_name(&k))))?
                .to_cow()
                .map_err(|e| fail(e.to_string()))?
                .to_string();
            let value = py_to_json(&v, &join(path, &key))?;
            map.insert(key, value);
        }
        return Ok(Value::Object(map));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in obj.try_iter().map_err(|e| fail(e.to_string()))?.enumerate() {
            let item = item.map_err(|e| fail(e.to_string()))?;
            items.push(py_to_json(&item, &format!("{path}[{i}]"))?);
        }
        return Ok(Value::Array(items));
    }
    // numpy scalars: integers have __index__, floats __float__.
    if obj.hasattr("__index__").unwrap_or(false) {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::Number(i.into()));
        }
    }
    if obj.hasattr("__float__").unwrap_or(false) {
        if let Ok(x) = obj.extract::<f64>() {
            return float_to_json(x).map_err(fail);
        }
    }
    Err(fail(format!(
        "a Python {} has no JSON form (use dict, list, str, int, float, bool or None)",
        type_name(obj)
    )))
}

fn int_to_json(obj: &Bound<'_, PyAny>) -> Option<Value> {
    if let Ok(i) = obj.extract::<i64>() {
        return Some(Value::Number(i.into()));
    }
    obj.extract::<u64>().ok().map(|u| Value::Number(u.into()))
}

fn float_to_json(x: f64) -> Result<Value, String> {
    Number::from_f64(x)
        .map(Value::Number)
        .ok_or_else(|| format!("{x} is not a JSON number (scene values must be finite)"))
}

/// The Python type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "object".into())
}
