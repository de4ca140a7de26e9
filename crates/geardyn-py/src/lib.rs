//! Thin PyO3 bindings of geardyn-core: a compiled model object
//! (`geardyn._core.Model`, in `model.rs`), numpy arrays in and out, the GIL
//! released during integration. No physics here.

mod batch;
mod check;
mod convert;
mod errors;
mod model;
mod progress;
mod rotor;
mod sweep;
mod sweep_stream;
mod train_record;

use model::PyModel;
use pyo3::prelude::*;

pub(crate) use errors::{parameter_error, to_py_err};

/// Loads numpy's C API, its slice container type and its borrow checker now,
/// at import: loaded lazily, they run Python code on the first array a call
/// builds, where a pending Ctrl-C would turn into a panic in the numpy crate.
fn load_numpy(py: Python<'_>) -> PyResult<()> {
    use numpy::{PyArray1, PyArrayMethods};
    let a = PyArray1::from_vec(py, vec![0.0f64, 0.0]).reshape([1, 2])?;
    let _ = a.readonly();
    let _ = PyArray1::from_vec(py, vec![0i64]);
    Ok(())
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    load_numpy(m.py())?;
    m.add_class::<PyModel>()?;
    m.add_class::<progress::PyProgress>()?;
    m.add_function(wrap_pyfunction!(sweep::sweep_points, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_stream::sweep_stream, m)?)?;
    m.add_class::<sweep_stream::SweepStream>()?;
    m.add_function(wrap_pyfunction!(batch::rhs_batch, m)?)?;
    m.add_function(wrap_pyfunction!(batch::jacobian_batch, m)?)?;
    m.add_function(wrap_pyfunction!(model::periodic::flow_maps, m)?)?;
    m.add_function(wrap_pyfunction!(errors::mapped_error, m)?)?;
    m.add_function(wrap_pyfunction!(rotor::rotor_matrices, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
