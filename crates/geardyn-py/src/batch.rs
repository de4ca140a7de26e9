//! The right-hand side and its Jacobian at many (t, x) points in one call
//! (`geardyn._core.rhs_batch`, `geardyn._core.jacobian_batch`): what harmonic
//! balance evaluates at the time samples of its alternating frequency-time
//! scheme, without a Python loop per sample.
//!
//! Each point's mode (contact state per mesh, time phase) is read from the
//! state itself (`Model::mode_at`), as in fixed-step codes: the right-hand side
//! is the plain piecewise field. The Jacobian is that of the frozen mode: the
//! model's closed-form `Model::jvp` on the unit vectors where it has one,
//! else a central difference of `rhs` in the frozen mode with the step
//! `JAC_STEP` state scales (exact up to round-off where the field is linear in
//! the state within a mode, as the single-DOF pair is).

use crate::errors::parameter_error;
use crate::check;
use crate::model::PyModel;
use geardyn_core::Model;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

/// Step of the central difference of the Jacobian, in state scales.
const JAC_STEP: f64 = 1e-6;

/// The points (t, x) of a batch as flat vectors, checked: `t` of `rows`
/// values, `x` rows x dim, all finite.
fn points(m: &PyModel, t: &PyReadonlyArray1<'_, f64>, x: &PyReadonlyArray2<'_, f64>) -> PyResult<(Vec<f64>, Vec<f64>, usize)> {
    let xa = x.as_array();
    let (rows, d) = (xa.nrows(), xa.ncols());
    check::dim(&m.model, d)?;
    let t: Vec<f64> = t.as_array().iter().copied().collect();
    if t.len() != rows {
        return Err(parameter_error(format!("invalid argument 't': {} times for {rows} states (allowed one time per row of x)", t.len())));
    }
    if let Some(i) = t.iter().position(|v| !v.is_finite()) {
        return Err(parameter_error(format!("invalid argument 't': value {i} is {}, allowed finite times", t[i])));
    }
    let xs: Vec<f64> = xa.iter().copied().collect();
    if let Some(i) = xs.iter().position(|v| !v.is_finite()) {
        return Err(parameter_error(format!("invalid argument 'x': row {} component {} is {}, allowed finite states", i / d, i % d, xs[i])));
    }
    Ok((t, xs, rows))
}

/// dx/dt at each row of `x` (times `t`), the mode of each read from its state:
/// an array rows x dim.
#[pyfunction]
pub(crate) fn rhs_batch<'py>(py: Python<'py>, model: &PyModel, t: PyReadonlyArray1<'py, f64>, x: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let (t, xs, rows) = points(model, &t, &x)?;
    let m = &model.model;
    let n = m.dim();
    let out = py.detach(|| {
        let mut out = vec![0.0; rows * n];
        for i in 0..rows {
            let xi = &xs[i * n..(i + 1) * n];
            m.rhs(t[i], xi, m.mode_at(t[i], xi), &mut out[i * n..(i + 1) * n]);
        }
        out
    });
    PyArray1::from_vec(py, out).reshape([rows, n])
}

/// The Jacobian d f / d x of the frozen mode at each row of `x` (times `t`):
/// an array rows x dim x dim, `J[i, r, c] = d f_r / d x_c` at point `i`.
#[pyfunction]
pub(crate) fn jacobian_batch<'py>(py: Python<'py>, model: &PyModel, t: PyReadonlyArray1<'py, f64>, x: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, numpy::PyArray3<f64>>> {
    let (t, xs, rows) = points(model, &t, &x)?;
    let m = &model.model;
    let n = m.dim();
    let out = py.detach(|| {
        let mut scale = vec![1.0; n];
        m.state_scale(&mut scale);
        let mut out = vec![0.0; rows * n * n];
        let (mut e, mut col, mut xp, mut fp, mut fm) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..rows {
            let xi = &xs[i * n..(i + 1) * n];
            let mode = m.mode_at(t[i], xi);
            let ji = &mut out[i * n * n..(i + 1) * n * n];
            for c in 0..n {
                e[c] = 1.0;
                if !m.jvp(t[i], xi, mode, &e, &mut col) {
                    let h = JAC_STEP * scale[c].max(f64::MIN_POSITIVE);
                    xp.copy_from_slice(xi);
                    xp[c] = xi[c] + h;
                    m.rhs(t[i], &xp, mode, &mut fp);
                    xp[c] = xi[c] - h;
                    m.rhs(t[i], &xp, mode, &mut fm);
                    for r in 0..n {
                        col[r] = (fp[r] - fm[r]) / (2.0 * h);
                    }
                }
                e[c] = 0.0;
                for r in 0..n {
                    ji[r * n + c] = col[r];
                }
            }
        }
        out
    });
    PyArray1::from_vec(py, out).reshape([rows, n, n])
}
