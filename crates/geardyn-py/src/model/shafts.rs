//! A gear train's beam shafts along their whole length: each shaft's expansion from the
//! train's DOFs of its block to every node of the shaft (a reduction's `T`, the identity
//! without one; `geardyn_core::train::elements::beam::reduction::expansion`).

use super::PyModel;
use crate::convert::{arr2, AnyModel};
use crate::errors::parameter_error;
use geardyn_core::train::elements::beam::reduction::expansion;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

#[pymethods]
impl PyModel {
    /// The beam shafts of a gear train (model "train"), in the record's order: a list of dicts
    /// with `name`, `index` (its index among the record's shafts), `nodes` (the shaft's node
    /// count), `kept` (the shaft's nodes in the block, increasing), `modes` (its modal
    /// coordinates), `labels` (every node's DOF labels `NAME.nodeK.x`, ..., `.th`), `block` (the
    /// labels of the block's DOFs: the kept nodes' then `NAME.mode1 ...`) and `T` (`len(labels)
    /// x len(block)`: the nodes' displacements from the block's). Other models raise
    /// geardyn.ParameterError.
    fn beam_expansions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let AnyModel::Train(t) = &self.model else {
            return Err(parameter_error(format!("beam_expansions: the model '{}' is not a gear train (model 'train')", self.name)));
        };
        let out = PyList::empty(py);
        for s in &t.elements.beams {
            let (labels, tm) = expansion(&s.name, s.nd, s.shaft_nodes, s.nb, &s.t);
            let d = PyDict::new(py);
            d.set_item("name", &s.name)?;
            d.set_item("index", s.index)?;
            d.set_item("nodes", s.shaft_nodes)?;
            d.set_item("kept", s.kept.clone())?;
            d.set_item("modes", s.modes)?;
            d.set_item("labels", labels)?;
            d.set_item("block", t.dof_names[s.offset..s.offset + s.nb].to_vec())?;
            d.set_item("T", arr2(py, tm, s.nb)?)?;
            out.append(d)?;
        }
        Ok(out)
    }
}
