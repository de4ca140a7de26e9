//! The model at rest and linearized: its static equilibrium (the documented
//! start state) and a gear train's mass, stiffness and damping matrices.

use super::PyModel;
use crate::convert::{arr2, AnyModel};
use crate::errors::{parameter_error, to_py_err};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

#[pymethods]
impl PyModel {
    /// The linearization of a gear train (model "train") at the mean mesh
    /// stiffness with every mesh in contact: a dict with `M`, `K`, `C` (n x n
    /// arrays over the position DOFs), `labels` (the DOF names, `NAME.x`,
    /// `NAME.y`, `NAME.th`) and `elements` (element name `meshes[0]`,
    /// `shafts[1]`, `bearings[0]` -> its n x n stiffness contribution; they sum
    /// to `K`), and the kinematics: `speed_ratios` ((body name, w_i / w_ref) in
    /// body order), `mesh_orders` (each mesh's w_m / w_ref), `reference` (the
    /// reference body's name) and `senses` ((body name, +1 or -1) in body order: its sense of
    /// rotation in the common lateral frame, `[speed] senses`); the carrier-rotation terms at the nominal speeds
    /// (zero without a stage with `carrier_rotation`): `gyroscopic` G (skew),
    /// `centripetal` Kc and `circulatory` N (skew) of
    /// `M q'' + (C + G) q' + (K - Kc + N) q = f`, `K` staying the elastic
    /// stiffness. Other models raise geardyn.ParameterError.
    fn linearization<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let AnyModel::Train(t) = &self.model else {
            return Err(parameter_error(format!("linearization: the model '{}' is not a gear train (model 'train')", self.name)));
        };
        // a prescribed rotation is held: the free DOFs' matrices, the held DOFs named apart
        let full = t.linearization();
        let held: Vec<String> = full.held.iter().map(|&i| full.labels[i].clone()).collect();
        let lin = full.free();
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
        // each body's sense of rotation in the common lateral frame (+1 counter-clockwise seen from +z)
        let senses: Vec<(String, f64)> = t.elements.bodies.iter().map(|b| (t.record.bodies[b.index].name.clone(), b.sense)).collect();
        d.set_item("senses", senses)?;
        d.set_item("gyroscopic", arr2(py, lin.gyroscopic, n)?)?;
        d.set_item("centripetal", arr2(py, lin.centripetal, n)?)?;
        d.set_item("circulatory", arr2(py, lin.circulatory, n)?)?;
        d.set_item("held", held)?;
        Ok(d)
    }

    /// The documented start state: static equilibrium (gear models) or rest (SDOF).
    fn static_equilibrium<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = self.model.static_equilibrium().map_err(to_py_err)?;
        Ok(PyArray1::from_vec(py, x))
    }
}
