//! `geardyn._core.Model`: a core model built once from (model name, parameter
//! dict) and reused by every run on it. Arrays in and out; the GIL is released
//! while the core runs and Ctrl-C stops a run (`geardyn.Interrupted`); the long
//! runs take an optional `progress` counter (`geardyn._core.Progress`).
//!
//! The methods are grouped by topic, each file with its own `#[pymethods]`
//! block (pyo3's `multiple-pymethods`): this file the model itself (building,
//! name, parameters, pickling); `facts.rs` what the model is (dimensions,
//! names, units, periods); `evaluate.rs` its functions at given points (the
//! right-hand side, observables, switching functions, time breaks, rolling
//! element forces); `linear.rs` its static equilibrium and linearization;
//! `simulate.rs` the recorded runs; `analysis.rs` the sampled steady state and
//! the Lyapunov exponents; `periodic.rs` the flow maps with their fundamental
//! matrices that the shooting for periodic orbits uses; `shafts.rs` the beam
//! shafts' expansion to every node.

mod analysis;
mod evaluate;
mod facts;
mod linear;
pub(crate) mod periodic;
mod shafts;
mod simulate;

use crate::convert::{build_model, AnyModel};
use geardyn_core::Model;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A compiled model: built once from a model name ("gear8", "torsional2",
/// "sdof", "rattle", "train": a gear train from its record, docs/systems.md; the table in
/// `convert.rs`) and a validated parameter dict, then reused by every run on it.
/// Immutable; safe to share between threads.
#[pyclass(name = "Model", module = "geardyn._core", frozen)]
pub struct PyModel {
    pub(crate) model: AnyModel,
    pub(crate) name: String,
    /// The parameter dict it was built from (for pickling).
    params: Py<PyDict>,
}

impl PyModel {
    /// Builds the named model from a parameter dict (the one conversion, in `convert.rs`).
    pub(crate) fn build(name: &str, params: &Bound<'_, PyDict>) -> PyResult<Self> {
        Ok(Self { model: build_model(name, params)?, name: name.to_string(), params: params.copy()?.unbind() })
    }
}

/// What a model pickles as: its class and the arguments that rebuild it.
type Reduced<'py> = (Bound<'py, PyAny>, (String, Py<PyDict>));

#[pymethods]
impl PyModel {
    /// Model(model, params): builds the model `model` ("gear8", "torsional2",
    /// "sdof", "rattle") from a dict of its parameters (`ParamSet.core_dict()`), once.
    /// A bad name or value raises geardyn.ParameterError.
    #[new]
    fn py_new(model: &str, params: &Bound<'_, PyDict>) -> PyResult<Self> {
        Self::build(model, params)
    }

    /// The model's name ("gear8", "torsional2", "sdof", "rattle").
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// A copy of the parameter dict the model was built from.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.params.bind(py).copy()
    }

    /// Number of state components.
    #[getter]
    fn dim(&self) -> usize {
        self.model.dim()
    }

    fn __repr__(&self) -> String {
        format!("geardyn._core.Model('{}', dim={})", self.name, self.model.dim())
    }

    /// Pickles as (name, parameter dict): the model is rebuilt on loading.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py>> {
        let m = slf.get();
        Ok((slf.get_type().into_any(), (m.name.clone(), m.params.clone_ref(slf.py()))))
    }
}
