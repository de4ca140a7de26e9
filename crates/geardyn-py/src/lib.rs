//! Thin PyO3 bindings of geardyn-core: numpy arrays in and out, the GIL
//! released during integration. No physics here.

mod analysis;
mod convert;
mod errors;

use convert::{build_model, AnyModel};
use geardyn_core::integrate::{rk4, Observer, Recorder, Stats};
use geardyn_core::Model;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

pub(crate) use errors::{parameter_error, to_py_err, SignalWatch};

pub(crate) fn stats_dict<'py>(py: Python<'py>, s: &Stats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("steps", s.steps)?;
    d.set_item("rejected", s.rejected)?;
    d.set_item("rhs_evals", s.rhs_evals)?;
    d.set_item("events", s.events)?;
    d.set_item("contact_losses", s.contact_losses)?;
    d.set_item("impacts", s.impacts)?;
    d.set_item("back_impacts", s.back_impacts)?;
    Ok(d)
}

/// Model facts: dimension, state and observable names, periods.
#[pyfunction]
fn model_info<'py>(py: Python<'py>, model: &str, params: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
    let m = build_model(model, params)?;
    let d = PyDict::new(py);
    d.set_item("dim", m.dim())?;
    d.set_item("state_names", m.state_names())?;
    d.set_item("observable_names", m.observable_names())?;
    d.set_item("mesh_period", m.mesh_period())?;
    d.set_item("excitation_period", m.excitation_period())?;
    d.set_item("revolution_period", m.revolution_period())?;
    // mean speed of the drive and load laws' balance over the nominal speed (NaN: none)
    d.set_item("operating_speed_ratio", m.operating_point().map_or(f64::NAN, |r| r.map_or(f64::NAN, |o| 1.0 + o.u)))?;
    let mut scale = vec![0.0; m.dim()];
    m.state_scale(&mut scale);
    d.set_item("state_scale", scale)?;
    Ok(d)
}

/// Static equilibrium (start state) of a model.
#[pyfunction]
fn static_equilibrium<'py>(py: Python<'py>, model: &str, params: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let m = build_model(model, params)?;
    let x = m.static_equilibrium().map_err(to_py_err)?;
    Ok(PyArray1::from_vec(py, x))
}

/// Right-hand side at one state, the mode read from the state itself.
#[pyfunction]
fn rhs<'py>(py: Python<'py>, model: &str, params: &Bound<'py, PyDict>, t: f64, x: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let m = build_model(model, params)?;
    let x = x.as_slice()?;
    check_dim(&m, x.len())?;
    let mut dx = vec![0.0; m.dim()];
    m.rhs(t, x, m.mode_at(t, x), &mut dx);
    Ok(PyArray1::from_vec(py, dx))
}

/// Observables (delta, mesh force, ...) at each row of `x`.
#[pyfunction]
fn observe<'py>(
    py: Python<'py>,
    model: &str,
    params: &Bound<'py, PyDict>,
    t: PyReadonlyArray1<'py, f64>,
    x: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let m = build_model(model, params)?;
    let t = t.as_slice()?;
    let xa = x.as_array();
    let (n, d) = (xa.nrows(), xa.ncols());
    check_dim(&m, d)?;
    if t.len() != n {
        return Err(crate::parameter_error(format!("t has {} rows, x has {n}", t.len())));
    }
    let nobs = m.observable_names().len();
    let xs: Vec<f64> = xa.iter().copied().collect();
    let out = py.detach(|| {
        let mut out = vec![0.0; n * nobs];
        for i in 0..n {
            m.observe(t[i], &xs[i * d..(i + 1) * d], &mut out[i * nobs..(i + 1) * nobs]);
        }
        out
    });
    Ok(PyArray1::from_vec(py, out).reshape([n, nobs])?)
}

pub(crate) fn check_dim(m: &AnyModel, d: usize) -> PyResult<()> {
    if d != m.dim() {
        return Err(crate::parameter_error(format!("state has {d} components, the model has {}", m.dim())));
    }
    Ok(())
}

/// Fixed-step RK4 from (t0, x0) to t_end with step dt, output every `save_every` steps,
/// at most `max_outputs` outputs. Ctrl-C stops it (geardyn.Interrupted).
/// Returns (t, x, stats).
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
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyDict>)> {
    let m = build_model(model, params)?;
    let mut x = x0.as_slice()?.to_vec();
    check_dim(&m, x.len())?;
    let dim = m.dim();
    let max_len = max_outputs.unwrap_or(u64::MAX);
    let nsteps = ((t_end - t0) / dt).ceil().max(0.0);
    let cap = (nsteps / save_every.max(1) as f64 + 2.0).min(1e7) as usize;
    let watch = SignalWatch::new();
    let (rec, stats) = py
        .detach(|| {
            let mut rec = Recorder::try_with_capacity(dim, cap, max_len)?;
            let opts = rk4::Rk4Options { dt, save_every };
            let s = rk4::integrate_with(&m, t0, &mut x, t_end, opts, &watch.interrupt, &mut rec)?;
            match rec.is_full() {
                Some(limit) => Err(geardyn_core::GearError::OutputLimit { limit }),
                None => Ok((rec, s)),
            }
        })
        .map_err(|e| watch.error(e))?;
    finish(py, rec, &stats)
}

pub(crate) type Out<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyDict>);

pub(crate) fn finish<'py>(py: Python<'py>, rec: Recorder, stats: &Stats) -> PyResult<Out<'py>> {
    let n = rec.len();
    let dim = rec.dim;
    let t = PyArray1::from_vec(py, rec.t);
    let x = PyArray1::from_vec(py, rec.x).reshape([n, dim])?;
    Ok((t, x, stats_dict(py, stats)?))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(model_info, m)?)?;
    m.add_function(wrap_pyfunction!(static_equilibrium, m)?)?;
    m.add_function(wrap_pyfunction!(rhs, m)?)?;
    m.add_function(wrap_pyfunction!(observe, m)?)?;
    m.add_function(wrap_pyfunction!(integrate_rk4, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::integrate_dop853, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::steady_state, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::lyapunov_exponents, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::sweep_points, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
