//! `vesicle_ks.Scene`: a validated scene (the JSON schema of the README), and the conversion
//! of whatever a user passes as a scene (dict, JSON text, path, `Scene`) into one.

use crate::convert::{json_to_py, py_to_json, type_name};
use crate::errors::scene_error;
use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple, PyType};
use vesicle_ks::error::SceneError;
use vesicle_ks::scene::{Scene, SceneFile};

/// A validated scene: one experiment (vesicle, flow, initial state, output times, integrator)
/// in the JSON schema of the README, checked field by field exactly as `vesicle run` checks a
/// scene file.
///
/// Scene(spec) accepts a dict, a JSON string, a path (os.PathLike) or another Scene. An
/// invalid field raises ValueError with the CLI's message, e.g.
/// "invalid scene field `vesicle.eta_in` = -1: allowed 0 < eta_in <= 1e6".
///
/// Scenes are immutable, compare equal when their canonical JSON is equal, hash, and pickle
/// (as their canonical JSON).
#[pyclass(frozen, module = "vesicle_ks", name = "Scene")]
pub struct PyScene {
    /// The validated kernel scene.
    pub inner: Scene,
}

impl PyScene {
    /// Parses and validates JSON text; `source_name` appears in schema messages.
    pub fn parse(text: &str, source_name: &str) -> PyResult<Self> {
        let spec = SceneFile::parse(text, source_name).map_err(|e| scene_error(&e))?;
        Self::validated(spec)
    }

    fn validated(spec: SceneFile) -> PyResult<Self> {
        Scene::new(spec)
            .map(|inner| Self { inner })
            .map_err(|e| scene_error(&e))
    }

    /// A scene from a dict: through its JSON text, so the CLI's parser and messages apply.
    fn from_mapping(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        let source_name = "<dict>";
        let value = py_to_json(obj, "").map_err(|e| {
            scene_error(&SceneError::Schema {
                source_name: source_name.into(),
                message: if e.path.is_empty() {
                    e.message
                } else {
                    format!("field `{}`: {}", e.path, e.message)
                },
            })
        })?;
        Self::parse(&value.to_string(), source_name)
    }

    /// Whatever a user passes as a scene, as a `Scene` object (an existing one is reused).
    pub fn coerce<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyScene>> {
        let py = obj.py();
        if let Ok(scene) = obj.cast::<PyScene>() {
            return Ok(scene.clone());
        }
        let scene = if let Ok(text) = obj.cast::<PyString>() {
            Self::parse(&text.to_cow()?, "<string>")?
        } else if obj.is_instance_of::<PyDict>() {
            Self::from_mapping(obj)?
        } else if obj.hasattr("__fspath__")? {
            let path: std::path::PathBuf = obj.extract()?;
            Self::validated(SceneFile::read(&path).map_err(|e| scene_error(&e))?)?
        } else {
            return Err(PyTypeError::new_err(format!(
                "a scene is a dict, a JSON string, a path or a vesicle_ks.Scene, not {}",
                type_name(obj)
            )));
        };
        Bound::new(py, scene)
    }

    /// The scene's fields as the Python form of its canonical JSON.
    fn spec_value(&self) -> PyResult<serde_json::Value> {
        serde_json::to_value(self.inner.spec())
            .map_err(|e| PyValueError::new_err(format!("cannot serialise the scene: {e}")))
    }
}

#[pymethods]
impl PyScene {
    #[new]
    fn py_new(spec: &Bound<'_, PyAny>) -> PyResult<Self> {
        let scene = Self::coerce(spec)?;
        Ok(Self {
            inner: scene.get().inner.clone(),
        })
    }

    /// Parse and validate a scene given as JSON text.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Self::parse(text, "<string>")
    }

    /// Read, parse and validate a scene file (messages name the file, as the CLI's do).
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        Self::validated(SceneFile::read(&path).map_err(|e| scene_error(&e))?)
    }

    /// The scene as a dict in the JSON schema (defaults filled in, absent options left out).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.spec_value()?)
    }

    /// The canonical JSON text: fields in schema order, shortest round-trip floats (what the
    /// CLI hashes for its `scene_hash`).
    fn to_json(&self) -> String {
        self.inner.spec().canonical_json()
    }

    /// Integrate the scene (see vesicle_ks.run: the same max_work bound and accuracy check);
    /// releases the GIL while it runs.
    #[pyo3(signature = (max_work = None, accuracy = true))]
    fn run(
        slf: &Bound<'_, Self>,
        max_work: Option<f64>,
        accuracy: bool,
    ) -> PyResult<crate::trajectory::PyTrajectory> {
        crate::batch::run_scene(slf, max_work, accuracy)
    }

    /// The optional short name of the scene, or None.
    #[getter]
    fn name(&self) -> Option<String> {
        self.inner.spec().name.clone()
    }

    /// The output times (0 to time.end, time.samples of them) as a read-only numpy array.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::trajectory::frozen_array(py, self.inner.times().to_vec())
    }

    /// Model facts (name, state variables, alpha_max, relaxation coefficient, ...), the
    /// `model` block of the CLI's `vesicle run` document.
    #[getter]
    fn model<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.inner.model_summary())
    }

    fn __repr__(&self) -> String {
        let s = self.inner.spec();
        let name = s
            .name
            .as_deref()
            .map(|n| format!("name='{n}', "))
            .unwrap_or_default();
        format!(
            "Scene({name}shape='{}', reduced_volume={:?}, eta_in={:?}, flow=(mean={:?}, amplitude={:?}, frequency={:?}), end={:?}, samples={}, method='{}')",
            serde_json::to_value(s.vesicle.shape)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
            s.vesicle.reduced_volume,
            s.vesicle.eta_in,
            s.flow.mean,
            s.flow.amplitude,
            s.flow.frequency,
            s.time.end,
            s.time.samples,
            s.integrator.method,
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyScene>()
            .map(|o| o.get().inner.spec() == self.inner.spec())
            .unwrap_or(false)
    }

    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.to_json().hash(&mut h);
        h.finish()
    }

    /// Pickle support: a scene is rebuilt (and revalidated) from its canonical JSON.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyType>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let args = PyTuple::new(py, [slf.get().to_json()])?;
        Ok((py.get_type::<PyScene>(), args))
    }
}
