//! The flow map with its fundamental matrix (shooting for periodic orbits):
//! one from a start state (`Model.flow_map`), many segments in one call
//! (`geardyn._core.flow_maps`, multiple shooting), and the projection that
//! removes the neutral rigid-body directions.

use super::PyModel;
use crate::check;
use crate::convert::{self, arr2, stats_dict};
use crate::errors::{parameter_error, to_py_err};
use crate::progress::{watched, PyProgress};
use geardyn_core::analysis::{multiple_shooting, periodic};
use geardyn_core::models::mesh;
use geardyn_core::Model;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The dict of one flow map (`phi` n x k for k tangent columns).
fn map_dict<'py>(m: &PyModel, py: Python<'py>, r: periodic::FlowMap, k: usize) -> PyResult<Bound<'py, PyDict>> {
    let model = &m.model;
    let d = PyDict::new(py);
    d.set_item("x", PyArray1::from_vec(py, r.x))?;
    d.set_item("phi", arr2(py, r.phi, k)?)?;
    d.set_item("event_t", PyArray1::from_vec(py, r.events.iter().map(|e| e.t).collect()))?;
    d.set_item("event_switch", PyArray1::from_vec(py, r.events.iter().map(|e| e.switch as i64).collect()))?;
    d.set_item("event_mesh", PyArray1::from_vec(py, r.events.iter().map(|e| model.contact_surface(e.switch) as i64).collect()))?;
    d.set_item("event_kind", r.events.iter().map(|e| mesh::event_kind(e.switch, e.rising)).collect::<Vec<_>>())?;
    d.set_item("t", PyArray1::from_vec(py, r.t))?;
    d.set_item("states", arr2(py, r.states, model.dim())?)?;
    d.set_item("stats", stats_dict(py, &r.stats, &model.contact_counter())?)?;
    Ok(d)
}

#[pymethods]
impl PyModel {
    /// The flow map from (t0, x0) over `duration` with its fundamental matrix
    /// (variational equations, saltation at every contact event), DOP853 at
    /// `rtol`; the states at `t_eval` inside the interval. Returns a dict
    /// (`x`, `phi` (n x n, d x(t0 + duration) / d x0), `event_t`,
    /// `event_switch`, `event_mesh`, `event_kind`, `t`, `states`, `stats`);
    /// `progress` (if given) counts the time integrated.
    #[pyo3(signature = (x0, t0, duration, t_eval=None, rtol=1e-10, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn flow_map<'py>(
        &self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        t0: f64,
        duration: f64,
        t_eval: Option<PyReadonlyArray1<'py, f64>>,
        rtol: f64,
        progress: Option<&Bound<'py, PyProgress>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let model = &self.model;
        let x0 = check::state(x0, "x0", model.dim())?;
        check::finite("t0", t0)?;
        check::positive("duration", duration)?;
        let method = convert::dop853(rtol, None)?;
        let t_eval = convert::times(t_eval.as_ref())?;
        let (solver, watch) = watched(method.resolve(model).map_err(to_py_err)?, progress);
        let r = py.detach(|| periodic::flow_map(model, t0, &x0, duration, &t_eval, &solver)).map_err(|e| watch.error(e))?;
        map_dict(self, py, r, model.dim())
    }

    /// The n x n projection that removes the neutral (rigid-body) directions
    /// (the free rotation of a gear train and its rate): column j is the
    /// model's `remove_neutral` applied to the unit vector e_j.
    fn neutral_projection<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.model.dim();
        let p = geardyn_core::analysis::reduced::neutral_projection(&self.model);
        arr2(py, p, n)
    }
}

/// The flow maps of multiple shooting's segments (`geardyn.periodic.shooting.evaluate`):
/// segment `k` from `(t0[k], x0[k])` (x0: segments x dim) over `duration`, its
/// states at the times of row `k` of `t_eval` (segments x samples) inside it, with
/// the tangent vectors of the state components `columns` (None: all; `phi` is then
/// dim x len(columns)), the closed-form tangent product above `exact_above` state
/// scales (None: the core's default), on `threads` threads (0: one per core, 1: in
/// sequence; the maps are bit for bit the same on any number). A list of
/// `flow_map` dicts in segment order; `progress` counts the time integrated.
#[pyfunction]
#[pyo3(signature = (model, x0, t0, duration, t_eval=None, rtol=1e-10, columns=None, exact_above=None, threads=1, progress=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn flow_maps<'py>(
    py: Python<'py>,
    model: &PyModel,
    x0: PyReadonlyArray2<'py, f64>,
    t0: PyReadonlyArray1<'py, f64>,
    duration: f64,
    t_eval: Option<PyReadonlyArray2<'py, f64>>,
    rtol: f64,
    columns: Option<Vec<i64>>,
    exact_above: Option<f64>,
    threads: i64,
    progress: Option<&Bound<'py, PyProgress>>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let m = &model.model;
    let n = m.dim();
    let xa = x0.as_array();
    let (count, d) = (xa.nrows(), xa.ncols());
    check::dim(m, d)?;
    let t0 = t0.as_slice()?;
    if t0.len() != count {
        return Err(parameter_error(format!("invalid argument 't0': {} start times for {count} segments (allowed one per row of x0)", t0.len())));
    }
    if count == 0 {
        return Err(parameter_error("invalid argument 'x0': no segments (allowed at least one row)".to_string()));
    }
    check::positive("duration", duration)?;
    let method = convert::dop853(rtol, None)?;
    if !(0..=1024).contains(&threads) {
        return Err(parameter_error(format!("invalid argument 'threads' = {threads}: allowed 0 (one per core) .. 1024")));
    }
    if let Some(e) = exact_above {
        if e.is_nan() || e < 0.0 {
            return Err(parameter_error(format!("invalid argument 'exact_above' = {e}: allowed a number >= 0 (state scales)")));
        }
    }
    let cols: Option<Vec<usize>> = match columns {
        None => None,
        Some(c) => {
            if let Some(&bad) = c.iter().find(|&&j| j < 0 || j as usize >= n) {
                return Err(parameter_error(format!("invalid argument 'columns': component {bad}, allowed 0 .. {}", n - 1)));
            }
            Some(c.iter().map(|&j| j as usize).collect())
        }
    };
    let rows: Vec<Vec<f64>> = match &t_eval {
        None => vec![Vec::new(); count],
        Some(a) => {
            let a = a.as_array();
            if a.nrows() != count {
                return Err(parameter_error(format!("invalid argument 't_eval': {} rows for {count} segments (allowed one per segment)", a.nrows())));
            }
            a.rows().into_iter().map(|r| r.iter().copied().collect()).collect()
        }
    };
    let mut segments = Vec::with_capacity(count);
    for (k, (row, times)) in xa.rows().into_iter().zip(rows).enumerate() {
        let x: Vec<f64> = row.iter().copied().collect();
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(parameter_error(format!("invalid argument 'x0': segment {k} component {i} is {}, allowed finite states", x[i])));
        }
        check::finite("t0", t0[k])?;
        segments.push(multiple_shooting::Segment { t0: t0[k], x0: x, t_eval: times });
    }
    let (solver, watch) = watched(method.resolve(m).map_err(to_py_err)?, progress);
    let maps = py
        .detach(|| multiple_shooting::flow_maps(m, &segments, duration, &solver, cols.as_deref(), exact_above, threads as usize))
        .map_err(|e| watch.error(e))?;
    let k = cols.as_ref().map_or(n, |c| c.len());
    maps.into_iter().map(|r| map_dict(model, py, r, k)).collect()
}
