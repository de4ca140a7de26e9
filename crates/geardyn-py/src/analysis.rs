//! Bindings of the analyses: DOP853 runs, steady-state sampling, Lyapunov
//! exponents, sweeps. Arrays in and out; the GIL is released while the core runs.

use crate::convert::{build_model, AnyModel};
use crate::{check_dim, finish, stats_dict, to_py_err, Out, SignalWatch};
use geardyn_core::analysis::lyapunov::{self, LyapunovOptions};
use geardyn_core::analysis::steady::{self, SteadyOptions};
use geardyn_core::analysis::sweep::{self, MethodSpec, PointResult, SweepSpec};
use geardyn_core::integrate::dop853::{self, Dop853Options};
use geardyn_core::integrate::{Observer, Recorder};
use geardyn_core::solve::Method;
use geardyn_core::Model;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

fn method_spec(method: &str, steps_per_mesh: u32, rtol: f64) -> PyResult<MethodSpec> {
    match method {
        "rk4" => Ok(MethodSpec::Rk4 { steps_per_mesh }),
        "dop853" => Ok(MethodSpec::Dop853 { rtol }),
        other => Err(crate::parameter_error(format!("invalid argument 'method' = '{other}': allowed 'dop853', 'rk4'"))),
    }
}

fn atol_vec(m: &AnyModel, rtol: f64, atol: Option<PyReadonlyArray1<'_, f64>>) -> PyResult<Vec<f64>> {
    match atol {
        None => Ok(dop853::default_atol(m, rtol)),
        Some(a) => {
            let v = a.as_slice()?.to_vec();
            if v.len() != m.dim() {
                return Err(crate::parameter_error(format!("atol has {} values, the model has {} states", v.len(), m.dim())));
            }
            Ok(v)
        }
    }
}

/// DOP853 with events from (t0, x0) to t_end; outputs at `t_eval` (dense output)
/// or at every step, at most `max_outputs` of them. Ctrl-C stops it
/// (geardyn.Interrupted). Returns (t, x, stats).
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
    let m = build_model(model, params)?;
    let mut x = x0.as_slice()?.to_vec();
    check_dim(&m, x.len())?;
    let watch = SignalWatch::new();
    let t_eval = match t_eval {
        Some(a) => {
            let a = a.as_slice()?;
            let mut v = Vec::new();
            v.try_reserve_exact(a.len()).map_err(|_| to_py_err(geardyn_core::GearError::OutOfMemory { bytes: 8 * a.len() as u64 }))?;
            v.extend_from_slice(a);
            v
        }
        None => Vec::new(),
    };
    let opts = Dop853Options {
        rtol,
        atol: atol_vec(&m, rtol, atol)?,
        t_eval,
        max_steps,
        events,
        interrupt: watch.interrupt.clone(),
        ..Dop853Options::default()
    };
    let dim = m.dim();
    let max_len = max_outputs.unwrap_or(u64::MAX);
    let cap = if opts.t_eval.is_empty() { 1024 } else { opts.t_eval.len() + 2 };
    let (rec, stats) = py
        .detach(|| {
            let mut rec = Recorder::try_with_capacity(dim, cap, max_len)?;
            let s = dop853::integrate(&m, t0, &mut x, t_end, &opts, &mut rec)?;
            match rec.is_full() {
                Some(limit) => Err(geardyn_core::GearError::OutputLimit { limit }),
                None => Ok((rec, s)),
            }
        })
        .map_err(|e| watch.error(e))?;
    finish(py, rec, &stats)
}

fn arr2<'py>(py: Python<'py>, v: Vec<f64>, cols: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = if cols == 0 { 0 } else { v.len() / cols };
    Ok(PyArray1::from_vec(py, v).reshape([rows, cols])?)
}

fn point_dict<'py>(py: Python<'py>, r: PointResult, dim: usize, nch: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t_start", r.steady.t_start)?;
    d.set_item("period", r.period)?;
    d.set_item("poincare", arr2(py, r.steady.poincare, dim)?)?;
    d.set_item("series", arr2(py, r.steady.series, nch)?)?;
    d.set_item("stats", stats_dict(py, &r.steady.stats)?)?;
    d.set_item("transient_stats", stats_dict(py, &r.steady.transient_stats)?)?;
    d.set_item("lyapunov", r.lyapunov)?;
    d.set_item("lyapunov_stderr", r.lyapunov_stderr)?;
    d.set_item("final_state", PyArray1::from_vec(py, r.final_state))?;
    d.set_item("final_time", r.final_time)?;
    d.set_item("error", r.error)?;
    Ok(d)
}

/// Transient, then Poincare points and a uniform series of `channels`.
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
    let m = build_model(model, params)?;
    let x0 = x0.as_slice()?.to_vec();
    check_dim(&m, x0.len())?;
    let watch = SignalWatch::new();
    let meth = method_spec(method, steps_per_mesh, rtol)?.build(&m).with_interrupt(watch.interrupt.clone());
    let opts = SteadyOptions { transient, period, samples, series_per_period, channels };
    let nch = opts.channels.len();
    let r = py.detach(|| steady::sample(&m, t0, &x0, &opts, &meth)).map_err(|e| watch.error(e))?;
    let t_end = r.t_start + samples as f64 * period;
    let pr = PointResult { final_state: r.final_state.clone(), final_time: t_end, steady: r, period, lyapunov: f64::NAN, lyapunov_stderr: f64::NAN, error: None };
    point_dict(py, pr, m.dim(), nch)
}

/// Lyapunov exponents from (t0, x0): kind "tangent" or "two_trajectory".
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
    let m = build_model(model, params)?;
    let x0 = x0.as_slice()?.to_vec();
    check_dim(&m, x0.len())?;
    let watch = SignalWatch::new();
    let meth: Method = method_spec(method, steps_per_mesh, rtol)?.build(&m).with_interrupt(watch.interrupt.clone());
    let opts = LyapunovOptions { interval, n_intervals, n_exponents, saltation, windows, d0 };
    let r = py
        .detach(|| match kind {
            "tangent" => lyapunov::tangent(&m, t0, &x0, &opts, &meth),
            "two_trajectory" => lyapunov::two_trajectory(&m, t0, &x0, &opts, &meth),
            other => Err(geardyn_core::GearError::InvalidArgument(format!("kind = '{other}': allowed 'tangent', 'two_trajectory'"))),
        })
        .map_err(|e| watch.error(e))?;
    let d = PyDict::new(py);
    d.set_item("exponents", PyArray1::from_vec(py, r.exponents))?;
    d.set_item("running", PyArray1::from_vec(py, r.running))?;
    d.set_item("window_means", PyArray1::from_vec(py, r.window_means))?;
    d.set_item("stderr", r.stderr)?;
    d.set_item("stats", stats_dict(py, &r.stats)?)?;
    d.set_item("final_state", PyArray1::from_vec(py, r.final_state))?;
    d.set_item("t_end", r.t_end)?;
    Ok(d)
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
        method: method_spec(method, steps_per_mesh, rtol)?,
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
