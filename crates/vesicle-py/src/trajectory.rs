//! `vesicle_ks.Trajectory`: the result of running a scene, as read-only numpy arrays.

use crate::convert::to_py;
use crate::scene::PyScene;
use numpy::{Element, PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple, PyType};
use vesicle_ks::scene::accuracy::Accuracy;

/// A read-only one-dimensional numpy array that owns `values`.
pub fn frozen_array<T: Element>(
    py: Python<'_>,
    values: Vec<T>,
) -> PyResult<Bound<'_, PyArray1<T>>> {
    let array = PyArray1::from_vec(py, values);
    array.getattr("flags")?.setattr("writeable", false)?;
    Ok(array)
}

fn frozen_copy<'py, T: Element + Clone>(
    py: Python<'py>,
    array: &PyReadonlyArray1<'py, T>,
) -> PyResult<Py<PyArray1<T>>> {
    Ok(frozen_array(py, array.as_array().to_vec())?.unbind())
}

/// The trajectory of one scene: the samples at the output times and the stroboscopic samples
/// at every whole period t = n/f in [0, end].
///
/// Attributes (read-only numpy arrays, float64 unless noted):
/// - t, alpha, theta: output times, Taylor deformation (the fixed value for rigid/jeffery)
///   and inclination angle (unwrapped, radians);
/// - strobe_n (uint64), strobe_t, strobe_alpha, strobe_theta: the stroboscopic samples
///   (empty in steady flow);
/// - stats: dict of the work statistics (steps, rejected, rhs_evals, jac_evals, wall_seconds);
/// - scene: the vesicle_ks.Scene that was run; model: its model facts (dict);
/// - accuracy: the estimate of the global error (dict: check, theta_error, alpha_error,
///   upper_bound), None when run with accuracy=False; warnings: tuple of str, the run's
///   accuracy warnings (empty when the estimate is within 1e-2 rad of theta and 1e-2 of
///   alpha's largest value).
///
/// The numbers are the ones `vesicle run SCENE` writes, to the last bit (only
/// stats['wall_seconds'] differs between runs). Trajectories pickle; the constructor exists
/// for unpickling and takes the attributes above in that order (accuracy and warnings
/// optional).
#[pyclass(frozen, module = "vesicle_ks", name = "Trajectory")]
pub struct PyTrajectory {
    /// Output times.
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    /// alpha at the output times.
    #[pyo3(get)]
    alpha: Py<PyArray1<f64>>,
    /// theta at the output times (unwrapped, radians).
    #[pyo3(get)]
    theta: Py<PyArray1<f64>>,
    /// Period index n of each stroboscopic sample.
    #[pyo3(get)]
    strobe_n: Py<PyArray1<u64>>,
    /// n / f.
    #[pyo3(get)]
    strobe_t: Py<PyArray1<f64>>,
    /// alpha at n / f.
    #[pyo3(get)]
    strobe_alpha: Py<PyArray1<f64>>,
    /// theta at n / f.
    #[pyo3(get)]
    strobe_theta: Py<PyArray1<f64>>,
    /// Work statistics (dict).
    #[pyo3(get)]
    stats: Py<PyDict>,
    /// The scene that was run.
    #[pyo3(get)]
    scene: Py<PyScene>,
    /// The error estimate (dict), or None.
    #[pyo3(get)]
    accuracy: Py<PyAny>,
    /// The accuracy warnings (tuple of str).
    #[pyo3(get)]
    warnings: Py<PyTuple>,
}

impl PyTrajectory {
    /// Moves a kernel trajectory into numpy arrays.
    pub fn from_kernel(
        py: Python<'_>,
        traj: vesicle_ks::scene::Trajectory,
        accuracy: Option<Accuracy>,
        scene: Py<PyScene>,
    ) -> PyResult<Self> {
        let stats = to_py(py, &traj.stats)?.cast_into::<PyDict>()?.unbind();
        let warnings: Vec<&String> = accuracy.iter().flat_map(|a| &a.warnings).collect();
        let warnings = PyTuple::new(py, warnings)?.unbind();
        let accuracy = match &accuracy {
            Some(a) => to_py(py, a)?.unbind(),
            None => py.None(),
        };
        let (t, alpha, theta) = traj.samples.into_parts();
        let (strobe_t, strobe_alpha, strobe_theta) = traj.strobe.samples.into_parts();
        Ok(Self {
            t: frozen_array(py, t)?.unbind(),
            alpha: frozen_array(py, alpha)?.unbind(),
            theta: frozen_array(py, theta)?.unbind(),
            strobe_n: frozen_array(py, traj.strobe.n)?.unbind(),
            strobe_t: frozen_array(py, strobe_t)?.unbind(),
            strobe_alpha: frozen_array(py, strobe_alpha)?.unbind(),
            strobe_theta: frozen_array(py, strobe_theta)?.unbind(),
            stats,
            scene,
            accuracy,
            warnings,
        })
    }
}

#[pymethods]
impl PyTrajectory {
    #[new]
    #[pyo3(signature = (t, alpha, theta, strobe_n, strobe_t, strobe_alpha, strobe_theta, stats, scene, accuracy = None, warnings = None))]
    #[allow(clippy::too_many_arguments)]
    fn py_new<'py>(
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        alpha: PyReadonlyArray1<'py, f64>,
        theta: PyReadonlyArray1<'py, f64>,
        strobe_n: PyReadonlyArray1<'py, u64>,
        strobe_t: PyReadonlyArray1<'py, f64>,
        strobe_alpha: PyReadonlyArray1<'py, f64>,
        strobe_theta: PyReadonlyArray1<'py, f64>,
        stats: Bound<'py, PyDict>,
        scene: Bound<'py, PyScene>,
        accuracy: Option<Bound<'py, PyDict>>,
        warnings: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Self> {
        let n = t.len()?;
        if alpha.len()? != n || theta.len()? != n {
            return Err(PyValueError::new_err(
                "t, alpha and theta must have the same length",
            ));
        }
        let m = strobe_n.len()?;
        if strobe_t.len()? != m || strobe_alpha.len()? != m || strobe_theta.len()? != m {
            return Err(PyValueError::new_err(
                "strobe_n, strobe_t, strobe_alpha and strobe_theta must have the same length",
            ));
        }
        Ok(Self {
            t: frozen_copy(py, &t)?,
            alpha: frozen_copy(py, &alpha)?,
            theta: frozen_copy(py, &theta)?,
            strobe_n: frozen_copy(py, &strobe_n)?,
            strobe_t: frozen_copy(py, &strobe_t)?,
            strobe_alpha: frozen_copy(py, &strobe_alpha)?,
            strobe_theta: frozen_copy(py, &strobe_theta)?,
            stats: stats.copy()?.unbind(),
            scene: scene.unbind(),
            accuracy: match accuracy {
                Some(a) => a.copy()?.into_any().unbind(),
                None => py.None(),
            },
            warnings: match warnings {
                Some(w) => PyTuple::new(
                    py,
                    w.try_iter()?
                        .map(|x| x?.extract::<String>())
                        .collect::<PyResult<Vec<_>>>()?,
                )?
                .unbind(),
                None => PyTuple::empty(py).unbind(),
            },
        })
    }

    /// Model facts of the scene (dict), as in the CLI's `vesicle run` document.
    #[getter]
    fn model<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.scene.bind(py).getattr("model")
    }

    /// The trajectory as a dict shaped like the CLI's `vesicle run` document (`t`, `alpha`,
    /// `theta`, `strobe` {`n`, `t`, `alpha`, `theta`}, `stats`, `scene`, `model`), with numpy
    /// arrays; `scene` is the scene's dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let strobe = PyDict::new(py);
        strobe.set_item("n", self.strobe_n.bind(py))?;
        strobe.set_item("t", self.strobe_t.bind(py))?;
        strobe.set_item("alpha", self.strobe_alpha.bind(py))?;
        strobe.set_item("theta", self.strobe_theta.bind(py))?;
        let doc = PyDict::new(py);
        doc.set_item("scene", self.scene.bind(py).call_method0("to_dict")?)?;
        doc.set_item("model", self.model(py)?)?;
        doc.set_item("stats", self.stats.bind(py).copy()?)?;
        doc.set_item("t", self.t.bind(py))?;
        doc.set_item("alpha", self.alpha.bind(py))?;
        doc.set_item("theta", self.theta.bind(py))?;
        doc.set_item("strobe", strobe)?;
        doc.set_item("accuracy", self.accuracy.bind(py))?;
        doc.set_item("warnings", self.warnings.bind(py))?;
        Ok(doc)
    }

    /// Number of output samples.
    fn __len__(&self, py: Python<'_>) -> PyResult<usize> {
        self.t.bind(py).len()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let t = self.t.bind(py).readonly();
        let t = t.as_slice()?;
        let theta = self.theta.bind(py).readonly();
        let alpha = self.alpha.bind(py).readonly();
        let last = |a: &[f64]| a.last().map(|x| format!("{x:?}")).unwrap_or("-".into());
        let scene = self.scene.bind(py).get();
        let steps = self
            .stats
            .bind(py)
            .get_item("steps")?
            .map(|s| s.to_string())
            .unwrap_or_default();
        Ok(format!(
            "Trajectory(samples={}, t=[{}, {}], alpha[-1]={}, theta[-1]={}, strobe_samples={}, method='{}', steps={}, warnings={})",
            t.len(),
            t.first().map(|x| format!("{x:?}")).unwrap_or("-".into()),
            last(t),
            last(alpha.as_slice()?),
            last(theta.as_slice()?),
            self.strobe_n.bind(py).len()?,
            scene.inner.spec().integrator.method,
            steps,
            self.warnings.bind(py).len(),
        ))
    }

    /// Pickle support: the class and its constructor's arguments (the arrays are copied
    /// bit for bit).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyType>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let s = slf.get();
        let args = PyTuple::new(
            py,
            [
                s.t.bind(py).as_any(),
                s.alpha.bind(py).as_any(),
                s.theta.bind(py).as_any(),
                s.strobe_n.bind(py).as_any(),
                s.strobe_t.bind(py).as_any(),
                s.strobe_alpha.bind(py).as_any(),
                s.strobe_theta.bind(py).as_any(),
                s.stats.bind(py).as_any(),
                s.scene.bind(py).as_any(),
                s.accuracy.bind(py).as_any(),
                s.warnings.bind(py).as_any(),
            ],
        )?;
        Ok((py.get_type::<PyTrajectory>(), args))
    }
}
