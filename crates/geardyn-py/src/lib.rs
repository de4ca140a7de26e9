//! Thin PyO3 bindings of geardyn-core: a compiled model object
//! (`geardyn._core.Model`, in `model.rs`), numpy arrays in and out, the GIL
//! released during integration. No physics here.

mod analysis;
mod convert;
mod errors;
mod model;

use model::{Out, PyModel};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

pub(crate) use errors::{parameter_error, to_py_err};

/// Model facts: dimension, state and observable names, periods (see `Model.info`).
#[pyfunction]
fn model_info<'py>(py: Python<'py>, model: &str, params: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
    PyModel::build(model, params)?.info(py)
}

/// Static equilibrium (start state) of a model (see `Model.static_equilibrium`).
#[pyfunction]
fn static_equilibrium<'py>(py: Python<'py>, model: &str, params: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    PyModel::build(model, params)?.static_equilibrium(py)
}

/// Right-hand side at one state (see `Model.rhs`).
#[pyfunction]
fn rhs<'py>(py: Python<'py>, model: &str, params: &Bound<'py, PyDict>, t: f64, x: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    PyModel::build(model, params)?.rhs(py, t, x)
}

/// Observables at each row of `x` (see `Model.observe`).
#[pyfunction]
fn observe<'py>(
    py: Python<'py>,
    model: &str,
    params: &Bound<'py, PyDict>,
    t: PyReadonlyArray1<'py, f64>,
    x: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyModel::build(model, params)?.observe(py, t, x)
}

/// Fixed-step RK4 (see `Model.integrate_rk4`).
#[pyfunction]
#[pyo3(signature = (model, params, x0, t0, t_end, dt, save_every=1, max_outputs=None))]
#[allow(clippy::too_many_arguments)]
fn integrate_rk4<'py>(
    py: Python<'py>,
    model: &str,
    params: &Bound<'py, PyDict>,
    x0: PyReadonlyArray1<'py, f64>,
    t0: f64,
    t_end: f64,
    dt: f64,
    save_every: u64,
    max_outputs: Option<u64>,
) -> PyResult<Out<'py>> {
    PyModel::build(model, params)?.integrate_rk4(py, x0, t0, t_end, dt, save_every, max_outputs)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_function(wrap_pyfunction!(model_info, m)?)?;
    m.add_function(wrap_pyfunction!(static_equilibrium, m)?)?;
    m.add_function(wrap_pyfunction!(rhs, m)?)?;
    m.add_function(wrap_pyfunction!(observe, m)?)?;
    m.add_function(wrap_pyfunction!(integrate_rk4, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::integrate_dop853, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::steady_state, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::lyapunov_exponents, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::sweep_points, m)?)?;
    m.add_function(wrap_pyfunction!(errors::mapped_error, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
