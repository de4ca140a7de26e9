//! Long runs that sample a response: the steady state after a transient
//! (Poincare points and a uniform series) and the Lyapunov exponents.

use super::PyModel;
use crate::check;
use crate::convert::{self, point_dict, stats_dict, Rk4Arg};
use crate::errors::to_py_err;
use crate::progress::{watched, PyProgress};
use geardyn_core::analysis::lyapunov::{self, LyapunovOptions};
use geardyn_core::analysis::steady::{self, SteadyOptions};
use geardyn_core::analysis::sweep::PointResult;
use geardyn_core::{GearError, Model};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

#[pymethods]
impl PyModel {
    /// Transient from (t0, x0), then `samples` Poincare points at the given
    /// section `period` and a uniform series of the state `channels`
    /// (`series_per_period` per period); `progress`: a `Progress` counting the
    /// time integrated (transient + samples * period in all). Returns a dict.
    #[pyo3(signature = (x0, t0, transient, period, samples, series_per_period, channels, method="dop853", steps_per_mesh=200, rtol=1e-9, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn steady_state<'py>(
        &self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        t0: f64,
        transient: f64,
        period: f64,
        samples: i64,
        series_per_period: i64,
        channels: Vec<i64>,
        method: &str,
        steps_per_mesh: i64,
        rtol: f64,
        progress: Option<&Bound<'py, PyProgress>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.model;
        let x0 = check::state(x0, "x0", m.dim())?;
        let (samples, series_per_period, channels) = check::sampling(samples, series_per_period, &channels, m)?;
        let method = convert::method(method, Rk4Arg::PerMesh(steps_per_mesh), rtol, None)?;
        check::finite("t0", t0)?;
        let (solver, watch) = watched(method.resolve(m).map_err(to_py_err)?, progress);
        let opts = SteadyOptions { transient, period, samples, series_per_period, channels, range_every: 1 };
        let nch = opts.channels.len();
        let (mut transient_contacts, mut contacts) = (m.contact_counter(), m.contact_counter());
        let r = py
            .detach(|| steady::sample_observed(m, t0, &x0, &opts, &solver, &solver, &mut transient_contacts, &mut contacts))
            .map_err(|e| watch.error(e))?;
        let t_end = r.t_start + samples as f64 * period;
        let pr = PointResult {
            final_state: r.final_state.clone(),
            final_time: t_end,
            steady: r,
            contacts,
            transient_contacts,
            period,
            lyapunov: f64::NAN,
            lyapunov_stderr: f64::NAN,
            max_multiplier: f64::NAN,
            error: None,
            ..Default::default()
        };
        point_dict(py, pr, m.dim(), nch)
    }

    /// Lyapunov exponents from (t0, x0) over `n_intervals` renormalisation
    /// intervals: kind "tangent" (variational equations, saltation at impacts)
    /// or "two_trajectory"; `progress`: a `Progress` counting the time
    /// integrated (n_intervals * interval, twice that for "two_trajectory").
    /// Returns a dict.
    #[pyo3(signature = (x0, t0, interval, n_intervals, kind="tangent", n_exponents=1, saltation=true, d0=1e-7, windows=10, method="dop853", steps_per_mesh=200, rtol=1e-10, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn lyapunov_exponents<'py>(
        &self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        t0: f64,
        interval: f64,
        n_intervals: i64,
        kind: &str,
        n_exponents: i64,
        saltation: bool,
        d0: f64,
        windows: i64,
        method: &str,
        steps_per_mesh: i64,
        rtol: f64,
        progress: Option<&Bound<'py, PyProgress>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.model;
        let x0 = check::state(x0, "x0", m.dim())?;
        check::finite("t0", t0)?;
        check::positive("interval", interval)?;
        let n_intervals = check::count("n_intervals", n_intervals, 2, 100_000_000)? as usize;
        let n_exponents = check::count("n_exponents", n_exponents, 1, m.dim() as i64)? as usize;
        let windows = check::count("windows", windows, 1, 1_000_000)? as usize;
        let method = convert::method(method, Rk4Arg::PerMesh(steps_per_mesh), rtol, None)?;
        let (solver, watch) = watched(method.resolve(m).map_err(to_py_err)?, progress);
        let opts = LyapunovOptions { interval, n_intervals, n_exponents, saltation, windows, d0 };
        let mut contacts = m.contact_counter();
        let r = py
            .detach(|| match kind {
                "tangent" => lyapunov::tangent_observed(m, t0, &x0, &opts, &solver, &mut contacts),
                "two_trajectory" => lyapunov::two_trajectory_observed(m, t0, &x0, &opts, &solver, &mut contacts),
                other => Err(GearError::InvalidArgument(format!("kind = '{other}': allowed 'tangent', 'two_trajectory'"))),
            })
            .map_err(|e| watch.error(e))?;
        let d = PyDict::new(py);
        d.set_item("exponents", PyArray1::from_vec(py, r.exponents))?;
        d.set_item("running", PyArray1::from_vec(py, r.running))?;
        d.set_item("window_means", PyArray1::from_vec(py, r.window_means))?;
        d.set_item("stderr", r.stderr)?;
        d.set_item("stats", stats_dict(py, &r.stats, &contacts)?)?;
        d.set_item("final_state", PyArray1::from_vec(py, r.final_state))?;
        d.set_item("t_end", r.t_end)?;
        Ok(d)
    }
}
