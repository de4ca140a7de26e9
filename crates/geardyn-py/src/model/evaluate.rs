//! The model's functions at given points, no integration: the right-hand
//! side, the observables, the switching functions, the known time breaks and
//! a rolling bearing's element forces.

use super::PyModel;
use crate::check;
use crate::errors::parameter_error;
use geardyn_core::Model;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

/// Two arrays of one shape (the rolling elements' angles and forces).
type ArrayPair<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

#[pymethods]
impl PyModel {
    /// Right-hand side dx/dt at (t, x), the mode read from the state itself.
    fn rhs<'py>(&self, py: Python<'py>, t: f64, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = &self.model;
        let x = check::state(x, "x", m.dim())?;
        let x = x.as_slice();
        let mut dx = vec![0.0; m.dim()];
        m.rhs(t, x, m.mode_at(t, x), &mut dx);
        Ok(PyArray1::from_vec(py, dx))
    }

    /// Observables (delta, mesh force, ...) at each row of `x` (times `t`).
    fn observe<'py>(&self, py: Python<'py>, t: PyReadonlyArray1<'py, f64>, x: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = &self.model;
        let (t, xs, n, d) = check::rows(m, &t, &x)?;
        let nobs = m.observable_names().len();
        let out = py.detach(|| {
            let mut out = vec![0.0; n * nobs];
            for i in 0..n {
                m.observe(t[i], &xs[i * d..(i + 1) * d], &mut out[i * nobs..(i + 1) * nobs]);
            }
            out
        });
        PyArray1::from_vec(py, out).reshape([n, nobs])
    }

    /// The switching functions (e.g. delta - b, delta + b per mesh) at each row
    /// of `x` (times `t`): an array rows x n_switch.
    fn switching<'py>(&self, py: Python<'py>, t: PyReadonlyArray1<'py, f64>, x: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = &self.model;
        let (t, xs, rows, d) = check::rows(m, &t, &x)?;
        let ns = m.n_switch();
        let mut g = vec![0.0; rows * ns];
        for i in 0..rows {
            m.switching(t[i], &xs[i * d..(i + 1) * d], &mut g[i * ns..(i + 1) * ns]);
        }
        PyArray1::from_vec(py, g).reshape([rows, ns])
    }

    /// The model's known time discontinuities (e.g. the switches of a rectangular mesh
    /// stiffness) in `[t0, t1]`, in order, at most `max_count` of them.
    #[pyo3(signature = (t0, t1, max_count=100_000))]
    fn time_breaks<'py>(&self, py: Python<'py>, t0: f64, t1: f64, max_count: i64) -> PyResult<Bound<'py, PyArray1<f64>>> {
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

    /// The rolling elements' angles (rad) and contact forces (N) of the rolling bearing
    /// `bearing` (its index among the record's bearings) at each row of `x` (times `t`):
    /// two arrays (rows, Z). An error for a model that is no train or a bearing that is no
    /// rolling bearing.
    fn rolling_element_forces<'py>(
        &self,
        py: Python<'py>,
        bearing: usize,
        t: PyReadonlyArray1<'py, f64>,
        x: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<ArrayPair<'py>> {
        let geardyn_core::models::AnyModel::Train(tr) = &self.model else {
            return Err(parameter_error(format!("the model '{}' has no rolling bearings (a gear train's [[bearing]] with kind = 'ball' or 'roller' has)", self.name)));
        };
        let (t, xs, n, d) = check::rows(&self.model, &t, &x)?;
        let rows = py.detach(|| (0..n).map(|i| tr.rolling_element_forces(bearing, t[i], &xs[i * d..(i + 1) * d])).collect::<Option<Vec<_>>>());
        let rows = rows.ok_or_else(|| parameter_error(format!("invalid argument 'bearing' = {bearing}: allowed the index of a rolling bearing (kind = 'ball' or 'roller') among the train's [[bearing]] tables")))?;
        let z = rows.first().map_or(0, Vec::len);
        let angles: Vec<f64> = rows.iter().flat_map(|r| r.iter().map(|p| p.0)).collect();
        let forces: Vec<f64> = rows.iter().flat_map(|r| r.iter().map(|p| p.1)).collect();
        Ok((PyArray1::from_vec(py, angles).reshape([n, z])?, PyArray1::from_vec(py, forces).reshape([n, z])?))
    }
}
