//! `geardyn._core.Model`: a core model built once from (model name, parameter
//! dict) and reused by every run on it. Arrays in and out; the GIL is released
//! while the core runs and Ctrl-C stops a run (`geardyn.Interrupted`); the long
//! runs take an optional `progress` counter (`geardyn._core.Progress`).

use crate::convert::{self, build_model, stats_dict, AnyModel};
use crate::check;
use crate::errors::{parameter_error, to_py_err, SignalWatch};
use crate::progress::{counted, PyProgress};
use geardyn_core::analysis::lyapunov::{self, LyapunovOptions};
use geardyn_core::analysis::steady::{self, SteadyOptions};
use geardyn_core::analysis::shoot::Fallback;
use geardyn_core::analysis::sweep::{FinishUsed, PointResult};
use geardyn_core::integrate::{Observer, Recorder, Stats, Tee};
use geardyn_core::models::mesh::ContactCounter;
use geardyn_core::solve::{record_after_transient, Method, Solver};
use geardyn_core::{GearError, Model, ModelFacts, Quantity};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// A compiled model: built once from a model name ("gear8", "torsional2",
/// "sdof", "rattle", "train": a gear train from its record, docs/systems.md; the table in
/// `convert.rs`) and a validated parameter dict, then reused by every run on it.
/// Immutable; safe to share between threads.
#[pyclass(name = "Model", module = "geardyn._core", frozen)]
pub struct PyModel {
    pub(crate) model: AnyModel,
    name: String,
    /// The parameter dict it was built from (for pickling).
    params: Py<PyDict>,
}

/// (t, x, stats) of a run.
pub(crate) type Out<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyDict>);

fn finish<'py>(py: Python<'py>, rec: Recorder, stats: &Stats, contacts: &ContactCounter) -> PyResult<Out<'py>> {
    let n = rec.len();
    let dim = rec.dim;
    let t = PyArray1::from_vec(py, rec.t);
    let x = PyArray1::from_vec(py, rec.x).reshape([n, dim])?;
    Ok((t, x, stats_dict(py, stats, contacts)?))
}

pub(crate) fn arr2<'py>(py: Python<'py>, v: Vec<f64>, cols: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = if cols == 0 { 0 } else { v.len() / cols };
    Ok(PyArray1::from_vec(py, v).reshape([rows, cols])?)
}

/// One sampled steady state (of `steady_state` or of a sweep point) as a dict.
pub(crate) fn point_dict<'py>(py: Python<'py>, r: PointResult, dim: usize, nch: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t_start", r.steady.t_start)?;
    d.set_item("period", r.period)?;
    d.set_item("poincare", arr2(py, r.steady.poincare, dim)?)?;
    let range: Vec<f64> = r.steady.state_max.iter().zip(&r.steady.state_min).map(|(hi, lo)| hi - lo).collect();
    d.set_item("state_range", PyArray1::from_vec(py, range))?;
    d.set_item("series", arr2(py, r.steady.series, nch)?)?;
    d.set_item("stats", stats_dict(py, &r.steady.stats, &r.contacts)?)?;
    d.set_item("transient_stats", stats_dict(py, &r.steady.transient_stats, &r.transient_contacts)?)?;
    d.set_item("lyapunov", r.lyapunov)?;
    d.set_item("lyapunov_stderr", r.lyapunov_stderr)?;
    d.set_item("final_state", PyArray1::from_vec(py, r.final_state))?;
    d.set_item("final_time", r.final_time)?;
    d.set_item("finish_used", finish_name(r.finish_used))?;
    d.set_item("orbit_period", r.orbit_period)?;
    d.set_item("max_multiplier", r.max_multiplier)?;
    d.set_item("shoot_stats", stats_dict(py, &r.shoot_stats, &ContactCounter::new(0))?)?;
    d.set_item("tangent_stats", stats_dict(py, &r.tangent_stats, &ContactCounter::new(0))?)?;
    d.set_item("error", r.error)?;
    Ok(d)
}

/// How a sweep point was finished, in words: "brute_force", "shoot",
/// "stationary" (the fast finish's non-periodic path), or "fallback: REASON"
/// after a shooting attempt.
fn finish_name(f: FinishUsed) -> &'static str {
    match f {
        FinishUsed::BruteForce => "brute_force",
        FinishUsed::Shot => "shoot",
        FinishUsed::Stationary => "stationary",
        FinishUsed::Fallback(Fallback::ShortTransient) => "fallback: transient too short",
        FinishUsed::Fallback(Fallback::NoCandidate) => "fallback: no repeating section point",
        FinishUsed::Fallback(Fallback::NoConvergence) => "fallback: Newton did not converge",
        FinishUsed::Fallback(Fallback::Unstable) => "fallback: unstable orbit",
        FinishUsed::Fallback(Fallback::SlowlyAttracting) => "fallback: orbit attracts too slowly",
    }
}

fn quantities<'py>(py: Python<'py>, qs: &[Quantity]) -> PyResult<Bound<'py, PyTuple>> {
    let items: Vec<(&str, &str)> = qs.iter().map(|q| (q.name, q.unit)).collect();
    PyTuple::new(py, items)
}

fn facts_dict<'py>(py: Python<'py>, f: &ModelFacts) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("display_name", f.display_name)?;
    d.set_item("states", quantities(py, &f.states)?)?;
    d.set_item("observables", quantities(py, &f.observables)?)?;
    d.set_item("time_unit", f.time_unit)?;
    d.set_item("rotation_frequency", f.rotation_frequency)?;
    d.set_item("driven_frequency", f.driven_frequency)?;
    d.set_item("mesh_frequency", f.mesh_frequency)?;
    d.set_item("reference_frequency", f.reference_frequency())?;
    d.set_item("mesh_period", f.mesh_period)?;
    d.set_item("default_coordinate", f.default_coordinate)?;
    d.set_item("drive_angle", f.drive_angle)?;
    d.set_item("poincare_period", f.poincare_period)?;
    d.set_item("excitation_periods", f.excitation_periods.clone())?;
    d.set_item("revolution_period", f.revolution_period)?;
    d.set_item("revolution_word", f.revolution_word)?;
    d.set_item("max_spectrum_order", f.max_spectrum_order)?;
    Ok(d)
}

impl PyModel {
    /// Builds the named model from a parameter dict (the one conversion, in `convert.rs`).
    pub(crate) fn build(name: &str, params: &Bound<'_, PyDict>) -> PyResult<Self> {
        Ok(Self { model: build_model(name, params)?, name: name.to_string(), params: params.copy()?.unbind() })
    }

    fn check_dim(&self, d: usize) -> PyResult<()> {
        check_dim(&self.model, d)
    }

    /// The times and the states (row-major) of an observation request, checked: one time per
    /// row of `x`, each row a state of the model; with the row count and the state size.
    fn rows(&self, t: &PyReadonlyArray1<'_, f64>, x: &PyReadonlyArray2<'_, f64>) -> PyResult<(Vec<f64>, Vec<f64>, usize, usize)> {
        let t = t.as_slice()?;
        let xa = x.as_array();
        let (n, d) = (xa.nrows(), xa.ncols());
        self.check_dim(d)?;
        if t.len() != n {
            return Err(parameter_error(format!("t has {} rows, x has {n}", t.len())));
        }
        Ok((t.to_vec(), xa.iter().copied().collect(), n, d))
    }
}

pub(crate) fn check_dim(m: &AnyModel, d: usize) -> PyResult<()> {
    if d != m.dim() {
        return Err(parameter_error(format!("state has {d} components, the model has {}", m.dim())));
    }
    Ok(())
}

/// The settings of one recorded run (converted from the Python arguments).
pub(crate) struct RunSpec {
    /// The method, resolved against the model with the outputs and limits of the recorded part.
    solver: Solver,
    /// Capacity reserved for the outputs, and their limit.
    capacity: usize,
    max_outputs: u64,
}

impl RunSpec {
    fn rk4(m: &AnyModel, dt: f64, save_every: i64, max_outputs: Option<i64>, t_rec: f64, t_end: f64) -> PyResult<Self> {
        check::positive("dt", dt)?;
        let save_every = check::count("save_every", save_every, 1, i64::MAX)?;
        let max_outputs = Some(check::max_outputs(max_outputs, m.dim())?);
        let solver = Method::rk4(dt).resolve(m).map_err(to_py_err)?.with_save_every(save_every);
        let nsteps = ((t_end - t_rec) / dt).ceil().max(0.0);
        let capacity = (nsteps / save_every.max(1) as f64 + 2.0).min(1e7) as usize;
        Ok(Self { solver, capacity, max_outputs: max_outputs.unwrap_or(u64::MAX) })
    }

    fn dop853(
        m: &AnyModel,
        rtol: f64,
        atol: Option<PyReadonlyArray1<'_, f64>>,
        t_eval: Option<PyReadonlyArray1<'_, f64>>,
        max_steps: i64,
        events: bool,
        max_outputs: Option<i64>,
    ) -> PyResult<Self> {
        let rtol = check::rtol("rtol", rtol)?;
        let max_steps = check::count("max_steps", max_steps, 1, check::MAX_STEPS)?;
        let max_outputs = Some(check::max_outputs(max_outputs, m.dim())?);
        let t_eval = match t_eval {
            Some(a) => {
                let a = a.as_slice()?;
                let mut v = Vec::new();
                v.try_reserve_exact(a.len()).map_err(|_| to_py_err(GearError::OutOfMemory { bytes: 8 * a.len() as u64 }))?;
                v.extend_from_slice(a);
                v
            }
            None => Vec::new(),
        };
        let atol = match atol {
            Some(a) => Some(a.as_slice()?.to_vec()),
            None => None,
        };
        let capacity = if t_eval.is_empty() { 1024 } else { t_eval.len() + 2 };
        let solver = Method::Dop853 { rtol, atol }.resolve(m).map_err(to_py_err)?;
        let solver = solver.with_t_eval(t_eval).with_max_steps(max_steps).with_events(events);
        Ok(Self { solver, capacity, max_outputs: max_outputs.unwrap_or(u64::MAX) })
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
        let watch = SignalWatch::new();
        let solver = run.solver.with_interrupt(counted(watch.interrupt.clone(), progress));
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
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String, Py<PyDict>))> {
        let m = slf.get();
        Ok((slf.get_type().into_any(), (m.name.clone(), m.params.clone_ref(slf.py()))))
    }

    /// Dimension, state and observable names, mesh / excitation / revolution
    /// periods, the mean speed ratio of the operating point (NaN: none) and the
    /// natural scale of each state.
    pub(crate) fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.model;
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

    /// The model's facts: display name, states and observables as (name, unit)
    /// pairs, time unit ("s" or "1"), reference frequencies (rotation, driven
    /// gear or None, mesh; per time unit), default coordinate, drive angle (or
    /// None), Poincare section period, excitation periods, revolution period
    /// and word, default highest spectrum order.
    pub(crate) fn facts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        facts_dict(py, &self.model.facts())
    }

    /// The linearization of a gear train (model "train") at the mean mesh
    /// stiffness with every mesh in contact: a dict with `M`, `K`, `C` (n x n
    /// arrays over the position DOFs), `labels` (the DOF names, `NAME.x`,
    /// `NAME.y`, `NAME.th`) and `elements` (element name `meshes[0]`,
    /// `shafts[1]`, `bearings[0]` -> its n x n stiffness contribution; they sum
    /// to `K`), and the kinematics: `speed_ratios` ((body name, w_i / w_ref) in
    /// body order), `mesh_orders` (each mesh's w_m / w_ref) and `reference` (the
    /// reference body's name); the carrier-rotation terms at the nominal speeds
    /// (zero without a stage with `carrier_rotation`): `gyroscopic` G (skew),
    /// `centripetal` Kc and `circulatory` N (skew) of
    /// `M q'' + (C + G) q' + (K - Kc + N) q = f`, `K` staying the elastic
    /// stiffness. Other models raise geardyn.ParameterError.
    pub(crate) fn linearization<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let AnyModel::Train(t) = &self.model else {
            return Err(parameter_error(format!("linearization: the model '{}' is not a gear train (model 'train')", self.name)));
        };
        let lin = t.linearization();
        let n = lin.n;
        let d = PyDict::new(py);
        d.set_item("M", arr2(py, lin.mass, n)?)?;
        d.set_item("K", arr2(py, lin.stiffness, n)?)?;
        d.set_item("C", arr2(py, lin.damping, n)?)?;
        d.set_item("labels", lin.labels)?;
        let el = PyDict::new(py);
        for (name, k) in lin.elements {
            el.set_item(name, arr2(py, k, n)?)?;
        }
        d.set_item("elements", el)?;
        d.set_item("speed_ratios", lin.speed_ratios)?;
        d.set_item("mesh_orders", lin.mesh_orders)?;
        d.set_item("reference", lin.reference)?;
        d.set_item("gyroscopic", arr2(py, lin.gyroscopic, n)?)?;
        d.set_item("centripetal", arr2(py, lin.centripetal, n)?)?;
        d.set_item("circulatory", arr2(py, lin.circulatory, n)?)?;
        Ok(d)
    }

    /// The documented start state: static equilibrium (gear models) or rest (SDOF).
    pub(crate) fn static_equilibrium<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = self.model.static_equilibrium().map_err(to_py_err)?;
        Ok(PyArray1::from_vec(py, x))
    }

    /// Right-hand side dx/dt at (t, x), the mode read from the state itself.
    pub(crate) fn rhs<'py>(&self, py: Python<'py>, t: f64, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = &self.model;
        let x = check::state(x, "x", m.dim())?;
        let x = x.as_slice();
        let mut dx = vec![0.0; m.dim()];
        m.rhs(t, x, m.mode_at(t, x), &mut dx);
        Ok(PyArray1::from_vec(py, dx))
    }

    /// Observables (delta, mesh force, ...) at each row of `x` (times `t`).
    pub(crate) fn observe<'py>(&self, py: Python<'py>, t: PyReadonlyArray1<'py, f64>, x: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = &self.model;
        let (t, xs, n, d) = self.rows(&t, &x)?;
        let nobs = m.observable_names().len();
        let out = py.detach(|| {
            let mut out = vec![0.0; n * nobs];
            for i in 0..n {
                m.observe(t[i], &xs[i * d..(i + 1) * d], &mut out[i * nobs..(i + 1) * nobs]);
            }
            out
        });
        Ok(PyArray1::from_vec(py, out).reshape([n, nobs])?)
    }

    /// The rolling elements' angles (rad) and contact forces (N) of the rolling bearing
    /// `bearing` (its index among the record's bearings) at each row of `x` (times `t`):
    /// two arrays (rows, Z). An error for a model that is no train or a bearing that is no
    /// rolling bearing.
    pub(crate) fn rolling_element_forces<'py>(
        &self,
        py: Python<'py>,
        bearing: usize,
        t: PyReadonlyArray1<'py, f64>,
        x: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        let geardyn_core::models::AnyModel::Train(tr) = &self.model else {
            return Err(parameter_error(format!("the model '{}' has no rolling bearings (a gear train's [[bearing]] with kind = 'ball' or 'roller' has)", self.name)));
        };
        let (t, xs, n, d) = self.rows(&t, &x)?;
        let rows = py.detach(|| (0..n).map(|i| tr.rolling_element_forces(bearing, t[i], &xs[i * d..(i + 1) * d])).collect::<Option<Vec<_>>>());
        let rows = rows.ok_or_else(|| parameter_error(format!("invalid argument 'bearing' = {bearing}: allowed the index of a rolling bearing (kind = 'ball' or 'roller') among the train's [[bearing]] tables")))?;
        let z = rows.first().map_or(0, Vec::len);
        let angles: Vec<f64> = rows.iter().flat_map(|r| r.iter().map(|p| p.0)).collect();
        let forces: Vec<f64> = rows.iter().flat_map(|r| r.iter().map(|p| p.1)).collect();
        Ok((PyArray1::from_vec(py, angles).reshape([n, z])?, PyArray1::from_vec(py, forces).reshape([n, z])?))
    }

    /// Fixed-step RK4 from (t0, x0) to t_end with step dt, an output every
    /// `save_every` steps, at most `max_outputs` outputs; `progress`: a
    /// `Progress` counting the time integrated. Returns (t, x, stats).
    #[pyo3(signature = (x0, t0, t_end, dt, save_every=1, max_outputs=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn integrate_rk4<'py>(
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
        let run = RunSpec::rk4(&self.model, dt, save_every, max_outputs, t0, t_end)?;
        self.record(py, x0, t0, t0, t_end, run, progress)
    }

    /// DOP853 with events from (t0, x0) to t_end; outputs at `t_eval` (dense
    /// output) or at every step, at most `max_outputs` of them; `progress`: a
    /// `Progress` counting the time integrated. Returns (t, x, stats).
    #[pyo3(signature = (x0, t0, t_end, rtol=1e-9, atol=None, t_eval=None, max_steps=50_000_000, events=true, max_outputs=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn integrate_dop853<'py>(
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
        let run = RunSpec::dop853(&self.model, rtol, atol, t_eval, max_steps, events, max_outputs)?;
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
    pub(crate) fn record_after_transient<'py>(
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
        let run = match method {
            "rk4" => match dt {
                Some(dt) => RunSpec::rk4(&self.model, dt, save_every, max_outputs, t_rec, t_end)?,
                None => return Err(parameter_error("invalid argument 'dt': RK4 needs a step dt".to_string())),
            },
            "dop853" => RunSpec::dop853(&self.model, rtol, atol, t_eval, max_steps, events, max_outputs)?,
            other => return Err(parameter_error(format!("invalid argument 'method' = '{other}': allowed 'dop853', 'rk4'"))),
        };
        self.record(py, x0, t0, t_rec, t_end, run, progress)
    }

    /// Transient from (t0, x0), then `samples` Poincare points at the given
    /// section `period` and a uniform series of the state `channels`
    /// (`series_per_period` per period); `progress`: a `Progress` counting the
    /// time integrated (transient + samples * period in all). Returns a dict.
    #[pyo3(signature = (x0, t0, transient, period, samples, series_per_period, channels, method="dop853", steps_per_mesh=200, rtol=1e-9, progress=None))]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn steady_state<'py>(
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
        let samples = check::count("samples", samples, 1, 100_000_000)? as usize;
        let series_per_period = check::count("series_per_period", series_per_period, 0, 1_000_000)? as usize;
        let channels = check::channels(&channels, m)?;
        let steps_per_mesh = check::count("steps_per_mesh", steps_per_mesh, 1, 1_000_000)? as u32;
        let rtol = if method == "dop853" { check::rtol("rtol", rtol)? } else { rtol };
        check::finite("t0", t0)?;
        let watch = SignalWatch::new();
        let interrupt = counted(watch.interrupt.clone(), progress);
        let solver = convert::method(method, steps_per_mesh, None, rtol, None)?.resolve(m).map_err(to_py_err)?.with_interrupt(interrupt);
        let opts = SteadyOptions { transient, period, samples, series_per_period, channels };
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

    /// The flow map from (t0, x0) over `duration` with its fundamental matrix
    /// (variational equations, saltation at every contact event), DOP853 at
    /// `rtol`; the states at `t_eval` inside the interval. Returns a dict
    /// (`x`, `phi`, `event_t`, `event_switch`, `event_mesh`, `event_kind`, `t`,
    /// `states`, `stats`).
    #[pyo3(signature = (x0, t0, duration, t_eval=None, rtol=1e-10, progress=None))]
    pub(crate) fn flow_map<'py>(
        &self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        t0: f64,
        duration: f64,
        t_eval: Option<PyReadonlyArray1<'py, f64>>,
        rtol: f64,
        progress: Option<&Bound<'py, PyProgress>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::periodic::flow_map(self, py, x0, t0, duration, t_eval, rtol, progress)
    }

    /// The n x n projection that removes the neutral (rigid-body) directions:
    /// column j is the model's `remove_neutral` applied to the unit vector e_j.
    pub(crate) fn neutral_projection<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::periodic::neutral_projection(self, py)
    }

    /// The model's known time discontinuities (e.g. the switches of a rectangular mesh
    /// stiffness) in `[t0, t1]`, in order, at most `max_count` of them.
    #[pyo3(signature = (t0, t1, max_count=100_000))]
    pub(crate) fn time_breaks<'py>(&self, py: Python<'py>, t0: f64, t1: f64, max_count: i64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let max_count = check::count("max_count", max_count, 0, 100_000_000)? as usize;
        if !(t0.is_finite() && t1.is_finite()) {
            return Err(pyo3::exceptions::PyValueError::new_err(format!("invalid interval [{t0}, {t1}]: allowed finite times")));
        }
        let mut out = Vec::new();
        // next_time_break(t) is the first break strictly after t: start just below t0
        let mut t = t0 - (t0.abs() * f64::EPSILON).max(f64::MIN_POSITIVE);
        while out.len() < max_count {
            let b = self.model.next_time_break(t);
            if !(b.is_finite() && b <= t1) || b <= t {
                break;
            }
            out.push(b);
            t = b;
        }
        Ok(PyArray1::from_vec(py, out))
    }

    /// The switching functions (e.g. delta - b, delta + b per mesh) at each row
    /// of `x` (times `t`): an array rows x n_switch.
    pub(crate) fn switching<'py>(&self, py: Python<'py>, t: PyReadonlyArray1<'py, f64>, x: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::periodic::switching(self, py, t, x)
    }

    /// Lyapunov exponents from (t0, x0) over `n_intervals` renormalisation
    /// intervals: kind "tangent" (variational equations, saltation at impacts)
    /// or "two_trajectory"; `progress`: a `Progress` counting the time
    /// integrated (n_intervals * interval, twice that for "two_trajectory").
    /// Returns a dict.
    #[pyo3(signature = (x0, t0, interval, n_intervals, kind="tangent", n_exponents=1, saltation=true, d0=1e-7, windows=10, method="dop853", steps_per_mesh=200, rtol=1e-10, progress=None))]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn lyapunov_exponents<'py>(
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
        let steps_per_mesh = check::count("steps_per_mesh", steps_per_mesh, 1, 1_000_000)? as u32;
        let rtol = if method == "dop853" { check::rtol("rtol", rtol)? } else { rtol };
        let watch = SignalWatch::new();
        let interrupt = counted(watch.interrupt.clone(), progress);
        let solver = convert::method(method, steps_per_mesh, None, rtol, None)?.resolve(m).map_err(to_py_err)?.with_interrupt(interrupt);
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
