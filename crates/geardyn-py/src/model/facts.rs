//! What a model is: its dimension, state and observable names with their
//! units, reference frequencies and periods (`Model.info`, `Model.facts`).

use super::PyModel;
use geardyn_core::{Model, ModelFacts, Quantity};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// A name or unit of the facts as text (a static string or an owned one).
fn text<S: AsRef<str> + ?Sized>(s: &S) -> &str {
    s.as_ref()
}

fn quantities<'py>(py: Python<'py>, qs: &[Quantity]) -> PyResult<Bound<'py, PyTuple>> {
    let items: Vec<(&str, &str)> = qs.iter().map(|q| (text(&q.name), text(&q.unit))).collect();
    PyTuple::new(py, items)
}

fn facts_dict<'py>(py: Python<'py>, f: &ModelFacts) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("display_name", text(&f.display_name))?;
    d.set_item("states", quantities(py, &f.states)?)?;
    d.set_item("observables", quantities(py, &f.observables)?)?;
    d.set_item("time_unit", text(&f.time_unit))?;
    d.set_item("rotation_frequency", f.rotation_frequency)?;
    d.set_item("driven_frequency", f.driven_frequency)?;
    d.set_item("mesh_frequency", f.mesh_frequency)?;
    d.set_item("reference_frequency", f.reference_frequency())?;
    d.set_item("mesh_period", f.mesh_period)?;
    d.set_item("default_coordinate", text(&f.default_coordinate))?;
    d.set_item("drive_angle", f.drive_angle.as_ref().map(text))?;
    d.set_item("poincare_period", f.poincare_period)?;
    d.set_item("excitation_periods", f.excitation_periods.as_slice())?;
    d.set_item("revolution_period", f.revolution_period)?;
    d.set_item("revolution_word", text(&f.revolution_word))?;
    d.set_item("max_spectrum_order", f.max_spectrum_order)?;
    Ok(d)
}

#[pymethods]
impl PyModel {
    /// Dimension, state and observable names, mesh / excitation / revolution
    /// periods, the mean speed ratio of the operating point (NaN: none) and the
    /// natural scale of each state.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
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
    fn facts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        facts_dict(py, &self.model.facts())
    }
}
