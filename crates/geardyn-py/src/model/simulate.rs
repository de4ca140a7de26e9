//! Recorded runs: fixed-step RK4 and DOP853 from a start state, and a
//! transient followed by a recorded part in one call; (t, x, stats) out.

use super::PyModel;
use crate::check;
use crate::convert::{self, stats_dict, AnyModel, Rk4Arg};
use crate::errors::to_py_err;
use crate::progress::{watched, PyProgress};
use geardyn_core::integrate::{Observer, Recorder, Stats, Tee};
use geardyn_core::models::mesh::ContactCounter;
use geardyn_core::solve::{record_after_transient, Method, Rk4Step, Solver};
use geardyn_core::{GearError, Model};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// (t, x, stats) of a run.
type Out<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyDict>);

fn finish<'py>(py: Python<'py>, rec: Recorder, stats: &Stats, contacts: &ContactCounter) -> PyResult<Out<'py>> {
    let n = rec.len();
    let dim = rec.dim;
    let t = PyArray1::from_vec(py, rec.t);
    let x = PyArray1::from_vec(py, rec.x).reshape([n, dim])?;
    Ok((t, x, stats_dict(py, stats, contacts)?))
}

/// The outputs and limits of a recorded run as a call's arguments give them:
/// RK4 reads `save_every`, DOP853 `t_eval`, `max_steps` and `events`; both
/// `max_outputs`.
struct Outputs<'a, 'py> {
    save_every: i64,
    t_eval: Option<&'a PyReadonlyArray1<'py, f64>>,
    max_steps: i64,
    events: bool,
    max_outputs: Option<i64>,
}

/// The settings of one recorded run (converted from the Python arguments).
struct RunSpec {
    /// The method, resolved against the model with the outputs and limits of the recorded part.
    solver: Solver,
    /// Capacity reserved for the outputs, and their limit.
    capacity: usize,
    max_outputs: u64,
}

impl RunSpec {
    /// `method` (parsed by `convert`) with the outputs `out` of a record from `t_rec` to `t_end`.
    fn new(m: &AnyModel, method: Method, out: Outputs<'_, '_>, t_rec: f64, t_end: f64) -> PyResult<Self> {
        match &method {
            Method::Rk4 { step } => {
                let save_every = check::count("save_every", out.save_every, 1, i64::MAX)?;
                let max_outputs = check::max_outputs(out.max_outputs, m.dim())?;
                let dt = match *step {
                    Rk4Step::Dt(dt) => dt,
                    Rk4Step::PerMeshPeriod(n) => m.mesh_period() / n as f64,
                };
                let solver = method.resolve(m).map_err(to_py_err)?.with_save_every(save_every);
                let nsteps = ((t_end - t_rec) / dt).ceil().max(0.0);
                let capacity = (nsteps / save_every.max(1) as f64 + 2.0).min(1e7) as usize;
                Ok(Self { solver, capacity, max_outputs })
            }
            Method::Dop853 { .. } | Method::Rodas { .. } | Method::Auto { .. } => {
                let max_steps = check::count("max_steps", out.max_steps, 1, check::MAX_STEPS)?;
                let max_outputs = check::max_outputs(out.max_outputs, m.dim())?;
                let t_eval = convert::times(out.t_eval)?;
                let capacity = if t_eval.is_empty() { 1024 } else { t_eval.len() + 2 };
                let solver = method.resolve(m).map_err(to_py_err)?;
                let solver = solver.with_t_eval(t_eval).with_max_steps(max_steps).with_events(out.events);
                Ok(Self { solver, capacity, max_outputs })
            }
        }
    }
}

impl PyModel {
    /// A transient from (t0, x0) to t_rec, then the recorded run to t_end, with
    /// the GIL released; Ctrl-C stops it; `progress` (if given) counts the time
    /// integrated. (t, x, stats) of the recorded part.
    #[allow(clippy::too_many_arguments)]
    fn record<'py>(
        &self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        t0: f64,
        t_rec: f64,
        t_end: f64,
        run: RunSpec,
        progress: Option<&Bound<'py, PyProgress>>,
    ) -> PyResult<Out<'py>> {
        let m = &self.model;
        let mut x = check::state(x0, "x0", m.dim())?; // the times are checked by the core ("finite t_end")
        let dim = m.dim();
        let (solver, watch) = watched(run.solver, progress);
        let (rec, stats, contacts) = py
            .detach(|| {
                let mut rec = Recorder::try_with_capacity(dim, run.capacity, run.max_outputs)?;
                // RK4 locates no events: its counter stays at zero
                let mut contacts = m.contact_counter();
                let (_, s) = record_after_transient(m, t0, &mut x, t_rec, t_end, &solver, &mut Tee(&mut rec, &mut contacts))?;
                match rec.is_full() {
                    Some(limit) => Err(GearError::OutputLimit { limit }),
                    None => Ok((rec, s, contacts)),
                }
            })
            .map_err(|e| watch.error(e))?;
        finish(py, rec, &stats, &contacts)
    }
}

#[pymethods]
impl PyModel {
    /// Fixed-step RK4 from (t0, x0) to t_end with step dt, an output every
    /// `save_every` steps, at most `max_outputs` outputs; `progress`: a
    /// `Progress` counting the time integrated. Returns (t, x, stats).
    #[pyo3(signature = (x0, t0, t_end, dt, save_every=1, max_outputs=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn integrate_rk4<'py>(
        &self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        t0: f64,
        t_end: f64,
        dt: f64,
        save_every: i64,
        max_outputs: Option<i64>,
        progress: Option<&Bound<'py, PyProgress>>,
    ) -> PyResult<Out<'py>> {
        let out = Outputs { save_every, t_eval: None, max_steps: check::MAX_STEPS, events: false, max_outputs };
        let run = RunSpec::new(&self.model, convert::rk4_dt(dt)?, out, t0, t_end)?;
        self.record(py, x0, t0, t0, t_end, run, progress)
    }

    /// DOP853 with events from (t0, x0) to t_end; outputs at `t_eval` (dense
    /// output) or at every step, at most `max_outputs` of them; `progress`: a
    /// `Progress` counting the time integrated. Returns (t, x, stats).
    #[pyo3(signature = (x0, t0, t_end, rtol=1e-9, atol=None, t_eval=None, max_steps=50_000_000, events=true, max_outputs=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn integrate_dop853<'py>(
        &self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        t0: f64,
        t_end: f64,
        rtol: f64,
        atol: Option<PyReadonlyArray1<'py, f64>>,
        t_eval: Option<PyReadonlyArray1<'py, f64>>,
        max_steps: i64,
        events: bool,
        max_outputs: Option<i64>,
        progress: Option<&Bound<'py, PyProgress>>,
    ) -> PyResult<Out<'py>> {
        let method = convert::dop853(rtol, convert::opt_values(atol.as_ref())?)?;
        let out = Outputs { save_every: 1, t_eval: t_eval.as_ref(), max_steps, events, max_outputs };
        let run = RunSpec::new(&self.model, method, out, t0, t_end)?;
        self.record(py, x0, t0, t0, t_end, run, progress)
    }

    /// A transient from (t0, x0) to t_rec (integrated, not recorded), then a
    /// recorded run from a fresh start at t_rec to t_end, in one call: method
    /// "dop853" (rtol, atol, outputs at `t_eval` or every step, `max_steps`,
    /// `events`) or "rk4" (step `dt`, an output every `save_every` steps); at
    /// most `max_outputs` outputs. The same results as the two calls
    /// integrate_*(t0 -> t_rec) and integrate_*(t_rec -> t_end); `progress`: a
    /// `Progress` counting the time integrated (t_end - t0 in all). Returns
    /// (t, x, stats) of the recorded part.
    #[pyo3(signature = (x0, t0, t_rec, t_end, method="dop853", dt=None, save_every=1, rtol=1e-9, atol=None, t_eval=None, max_steps=50_000_000, events=true, max_outputs=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn record_after_transient<'py>(
        &self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        t0: f64,
        t_rec: f64,
        t_end: f64,
        method: &str,
        dt: Option<f64>,
        save_every: i64,
        rtol: f64,
        atol: Option<PyReadonlyArray1<'py, f64>>,
        t_eval: Option<PyReadonlyArray1<'py, f64>>,
        max_steps: i64,
        events: bool,
        max_outputs: Option<i64>,
        progress: Option<&Bound<'py, PyProgress>>,
    ) -> PyResult<Out<'py>> {
        let method = convert::method(method, Rk4Arg::Dt(dt), rtol, convert::opt_values(atol.as_ref())?)?;
        let out = Outputs { save_every, t_eval: t_eval.as_ref(), max_steps, events, max_outputs };
        let run = RunSpec::new(&self.model, method, out, t_rec, t_end)?;
        self.record(py, x0, t0, t_rec, t_end, run, progress)
    }
}
