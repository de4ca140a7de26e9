//! Binding of sweeps: many compiled models run to steady state in the core.

use crate::convert::{self, Rk4Arg};
use crate::errors::run_interruptible;
use crate::check;
use crate::convert::point_dict;
use crate::convert::AnyModel;
use crate::model::PyModel;
use crate::to_py_err;
use geardyn_core::analysis::shoot::ShootOptions;
use geardyn_core::analysis::sweep::{self, FastOptions, Finish, SweepSpec};
use geardyn_core::integrate::Interrupt;
use geardyn_core::Model;
use pyo3::prelude::*;
use pyo3::types::PyList;

/// The models, the core's sweep settings and the start state of a sweep call,
/// every argument checked (shared by [`sweep_points`] and [`crate::sweep_stream`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweep_spec<'py>(
    models: &Bound<'py, PyList>,
    transient_revolutions: f64,
    samples: i64,
    series_per_period: i64,
    channels: Vec<i64>,
    method: &str,
    steps_per_mesh: i64,
    rtol: f64,
    mesh_section: bool,
    lyapunov_periods: i64,
    x0: Option<&Bound<'py, PyAny>>,
    t0: f64,
    transient_rtol: Option<f64>,
    finish: &str,
    fast_rtol: f64,
    range_every: i64,
) -> PyResult<(Vec<AnyModel>, SweepSpec, Option<Vec<f64>>)> {
    let mut list = Vec::with_capacity(models.len());
    for item in models.iter() {
        let m = item.cast_into::<PyModel>().map_err(|_| crate::parameter_error("models must hold geardyn._core.Model objects".to_string()))?;
        list.push(m.get().model.clone());
    }
    let models = list;
    let Some(first) = models.first() else {
        return Err(crate::parameter_error("invalid argument 'models': allowed at least one model".to_string()));
    };
    if !(transient_revolutions.is_finite() && transient_revolutions >= 0.0) {
        return Err(crate::parameter_error(format!("invalid argument 'transient_revolutions' = {transient_revolutions}: allowed a finite number >= 0")));
    }
    let (samples, series_per_period, channels) = check::sampling(samples, series_per_period, &channels, first)?;
    let method = convert::method(method, Rk4Arg::PerMesh(steps_per_mesh), rtol, None)?;
    let lyapunov_periods = check::count("lyapunov_periods", lyapunov_periods, 0, 100_000_000)? as usize;
    check::finite("t0", t0)?;
    if let Some(r) = transient_rtol {
        check::rtol("transient_rtol", r)?;
    }
    let range_every = check::count("range_every", range_every, 1, 1_000_000)? as usize;
    let spec = SweepSpec {
        transient_revolutions,
        samples,
        mesh_section,
        series_per_period,
        channels,
        range_every,
        method,
        lyapunov_periods,
        transient_rtol,
        finish: match finish {
            "brute_force" => Finish::BruteForce,
            "shoot" => Finish::Shoot(ShootOptions::default()),
            "fast" => Finish::Fast(ShootOptions::default(), FastOptions { record_rtol: check::rtol("fast_rtol", fast_rtol)?, ..FastOptions::default() }),
            other => return Err(crate::parameter_error(format!("invalid argument 'finish' = '{other}': allowed 'brute_force', 'shoot' or 'fast'"))),
        },
        interrupt: Interrupt::none(),
    };
    let x0v = match x0 {
        Some(a) => Some(check::state(a, "x0", first.dim())?),
        None => None,
    };
    Ok((models, spec, x0v))
}

/// A sweep over compiled models (`Model`, one per point, all of one kind): each
/// point run to steady state (in parallel on `threads`, or in sequence from the
/// previous point's final state with `follow`; `t0` was reached at the excitation
/// period `t0_period`, None: the first model's own). `finish`: "brute_force"
/// (the full transient), "shoot" (Newton on the section map where a point
/// settles on a stable periodic orbit) or "fast" (as "shoot", and a point whose
/// section points do not repeat after the short transient recorded at `fast_rtol`
/// once its section statistics are stationary). Returns a list of point dicts.
#[pyfunction]
#[pyo3(signature = (models, transient_revolutions, samples, series_per_period, channels, method="dop853", steps_per_mesh=200, rtol=1e-9, mesh_section=false, lyapunov_periods=0, threads=0, follow=false, x0=None, t0=0.0, transient_rtol=None, t0_period=None, finish="brute_force", fast_rtol=1e-7, range_every=1))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_points<'py>(
    py: Python<'py>,
    models: &Bound<'py, PyList>,
    transient_revolutions: f64,
    samples: i64,
    series_per_period: i64,
    channels: Vec<i64>,
    method: &str,
    steps_per_mesh: i64,
    rtol: f64,
    mesh_section: bool,
    lyapunov_periods: i64,
    threads: i64,
    follow: bool,
    x0: Option<Bound<'py, PyAny>>,
    t0: f64,
    transient_rtol: Option<f64>,
    t0_period: Option<f64>,
    finish: &str,
    fast_rtol: f64,
    range_every: i64,
) -> PyResult<Bound<'py, PyList>> {
    let threads = check::threads(threads)?;
    let (models, spec, x0v) = sweep_spec(models, transient_revolutions, samples, series_per_period, channels, method, steps_per_mesh, rtol,
        mesh_section, lyapunov_periods, x0.as_ref(), t0, transient_rtol, finish, fast_rtol, range_every)?;
    // Ctrl-C: the points run on a pool of their own; this thread watches for signals and
    // raises an interruption before any result is converted (see run_interruptible)
    let results = run_interruptible(py, "sweep interrupted", |interrupt| {
        let spec = SweepSpec { interrupt, ..spec.clone() };
        if follow {
            Ok(sweep::run_follow(&models, t0, x0v.as_deref(), t0_period, &spec))
        } else {
            sweep::run_parallel(&models, x0v.as_deref(), &spec, threads)
        }
    })?
    .map_err(to_py_err)?;
    let dim = models.first().map(|m| m.dim()).unwrap_or(0);
    let nch = spec.channels.len();
    let out = PyList::empty(py);
    for r in results {
        out.append(point_dict(py, r, dim, nch)?)?;
    }
    Ok(out)
}
