//! Bindings of the analyses by model name (shims over `Model`'s methods, kept
//! while callers move to the model object) and of sweeps over many models.

use crate::convert::{self, build_model};
use crate::model::{check_dim, point_dict, Out, PyModel};
use crate::to_py_err;
use geardyn_core::analysis::sweep::{self, SweepSpec};
use geardyn_core::Model;
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// DOP853 with events (see `Model.integrate_dop853`).
#[pyfunction]
#[pyo3(signature = (model, params, x0, t0, t_end, rtol=1e-9, atol=None, t_eval=None, max_steps=50_000_000, events=true, max_outputs=None))]
#[allow(clippy::too_many_arguments)]
pub fn integrate_dop853<'py>(
    py: Python<'py>,
    model: &str,
    params: &Bound<'py, PyDict>,
    x0: PyReadonlyArray1<'py, f64>,
    t0: f64,
    t_end: f64,
    rtol: f64,
    atol: Option<PyReadonlyArray1<'py, f64>>,
    t_eval: Option<PyReadonlyArray1<'py, f64>>,
    max_steps: u64,
    events: bool,
    max_outputs: Option<u64>,
) -> PyResult<Out<'py>> {
    PyModel::build(model, params)?.integrate_dop853(py, x0, t0, t_end, rtol, atol, t_eval, max_steps, events, max_outputs)
}

/// Transient, then Poincare points and a uniform series (see `Model.steady_state`).
#[pyfunction]
#[pyo3(signature = (model, params, x0, t0, transient, period, samples, series_per_period, channels, method="dop853", steps_per_mesh=200, rtol=1e-9))]
#[allow(clippy::too_many_arguments)]
pub fn steady_state<'py>(
    py: Python<'py>,
    model: &str,
    params: &Bound<'py, PyDict>,
    x0: PyReadonlyArray1<'py, f64>,
    t0: f64,
    transient: f64,
    period: f64,
    samples: usize,
    series_per_period: usize,
    channels: Vec<usize>,
    method: &str,
    steps_per_mesh: u32,
    rtol: f64,
) -> PyResult<Bound<'py, PyDict>> {
    PyModel::build(model, params)?.steady_state(py, x0, t0, transient, period, samples, series_per_period, channels, method, steps_per_mesh, rtol)
}

/// Lyapunov exponents (see `Model.lyapunov_exponents`).
#[pyfunction]
#[pyo3(signature = (model, params, x0, t0, interval, n_intervals, kind="tangent", n_exponents=1, saltation=true, d0=1e-7, windows=10, method="dop853", steps_per_mesh=200, rtol=1e-10))]
#[allow(clippy::too_many_arguments)]
pub fn lyapunov_exponents<'py>(
    py: Python<'py>,
    model: &str,
    params: &Bound<'py, PyDict>,
    x0: PyReadonlyArray1<'py, f64>,
    t0: f64,
    interval: f64,
    n_intervals: usize,
    kind: &str,
    n_exponents: usize,
    saltation: bool,
    d0: f64,
    windows: usize,
    method: &str,
    steps_per_mesh: u32,
    rtol: f64,
) -> PyResult<Bound<'py, PyDict>> {
    PyModel::build(model, params)?
        .lyapunov_exponents(py, x0, t0, interval, n_intervals, kind, n_exponents, saltation, d0, windows, method, steps_per_mesh, rtol)
}

/// A sweep over parameter dicts (one per point). Returns a list of point dicts.
#[pyfunction]
#[pyo3(signature = (model, params_list, transient_revolutions, samples, series_per_period, channels, method="dop853", steps_per_mesh=200, rtol=1e-9, mesh_section=false, lyapunov_periods=0, threads=0, follow=false, x0=None, t0=0.0, transient_rtol=None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_points<'py>(
    py: Python<'py>,
    model: &str,
    params_list: &Bound<'py, PyList>,
    transient_revolutions: f64,
    samples: usize,
    series_per_period: usize,
    channels: Vec<usize>,
    method: &str,
    steps_per_mesh: u32,
    rtol: f64,
    mesh_section: bool,
    lyapunov_periods: usize,
    threads: usize,
    follow: bool,
    x0: Option<PyReadonlyArray1<'py, f64>>,
    t0: f64,
    transient_rtol: Option<f64>,
) -> PyResult<Bound<'py, PyList>> {
    let mut models = Vec::with_capacity(params_list.len());
    for item in params_list.iter() {
        let d = item.cast_into::<PyDict>().map_err(|_| crate::parameter_error("params_list must hold dicts".to_string()))?;
        models.push(build_model(model, &d)?);
    }
    let spec = SweepSpec {
        transient_revolutions,
        samples,
        mesh_section,
        series_per_period,
        channels,
        method: convert::method(method, steps_per_mesh, None, rtol, None)?,
        lyapunov_periods,
        transient_rtol,
    };
    let x0v = match x0 {
        Some(a) => Some(a.as_slice()?.to_vec()),
        None => None,
    };
    if let (Some(x), Some(m)) = (&x0v, models.first()) {
        check_dim(m, x.len())?;
    }
    let results = py
        .detach(|| {
            if follow {
                Ok(sweep::run_follow(&models, t0, x0v.as_deref(), &spec))
            } else {
                sweep::run_parallel(&models, x0v.as_deref(), &spec, threads)
            }
        })
        .map_err(to_py_err)?;
    let dim = models.first().map(|m| m.dim()).unwrap_or(0);
    let nch = spec.channels.len();
    let out = PyList::empty(py);
    for r in results {
        out.append(point_dict(py, r, dim, nch)?)?;
    }
    Ok(out)
}
