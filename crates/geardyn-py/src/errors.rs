//! Core errors as geardyn's Python exceptions, and Ctrl-C during a core run.
//!
//! The exception classes live in `geardyn.errors` (Python); they are looked up
//! once. Bad inputs become `ParameterError` (a `ValueError`), output limits
//! `OutputTooLarge` (a `MemoryError`), an interrupt `Interrupted` (a
//! `KeyboardInterrupt`), every other failure `IntegrationError` (a `RuntimeError`).

use geardyn_core::integrate::Interrupt;
use geardyn_core::GearError;
use pyo3::exceptions::{PyKeyboardInterrupt, PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyType;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

static PARAMETER_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static OUTPUT_TOO_LARGE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static INTEGRATION_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static INTERRUPTED: PyOnceLock<Py<PyType>> = PyOnceLock::new();

fn raise(py: Python<'_>, cell: &'static PyOnceLock<Py<PyType>>, name: &str, msg: String, fallback: fn(String) -> PyErr) -> PyErr {
    match cell.import(py, "geardyn.errors", name) {
        Ok(cls) => PyErr::from_type(cls.clone(), msg),
        Err(_) => fallback(msg),
    }
}

/// A geardyn `ParameterError` with `msg`.
pub(crate) fn parameter_error(msg: String) -> PyErr {
    Python::attach(|py| raise(py, &PARAMETER_ERROR, "ParameterError", msg, PyValueError::new_err))
}

/// The Python exception of a core error.
pub(crate) fn to_py_err(e: GearError) -> PyErr {
    let msg = e.to_string();
    Python::attach(|py| match e {
        GearError::InvalidParameter { .. } | GearError::InvalidArgument(_) => {
            raise(py, &PARAMETER_ERROR, "ParameterError", msg, PyValueError::new_err)
        }
        GearError::OutputLimit { .. } | GearError::OutOfMemory { .. } => {
            raise(py, &OUTPUT_TOO_LARGE, "OutputTooLarge", msg, PyMemoryError::new_err)
        }
        GearError::Interrupted { .. } => raise(py, &INTERRUPTED, "Interrupted", msg, PyKeyboardInterrupt::new_err),
        _ => raise(py, &INTEGRATION_ERROR, "IntegrationError", msg, PyRuntimeError::new_err),
    })
}

/// How often a running core call runs Python's signal handlers.
const SIGNAL_CHECK_INTERVAL: Duration = Duration::from_millis(100);

/// Ctrl-C for one core call made with the GIL released: the [`Interrupt`] the
/// core polls runs Python's signal check (taking the GIL briefly, at most every
/// 100 ms), and keeps the exception a handler raised.
pub(crate) struct SignalWatch {
    pub interrupt: Interrupt,
    raised: Arc<Mutex<Option<PyErr>>>,
}

impl SignalWatch {
    pub fn new() -> Self {
        let raised: Arc<Mutex<Option<PyErr>>> = Arc::new(Mutex::new(None));
        let keep = raised.clone();
        let last = Mutex::new(Instant::now());
        let interrupt = Interrupt::from_poll(move || {
            if keep.lock().map(|g| g.is_some()).unwrap_or(true) {
                return true;
            }
            {
                let mut l = match last.lock() {
                    Ok(l) => l,
                    Err(_) => return false,
                };
                if l.elapsed() < SIGNAL_CHECK_INTERVAL {
                    return false;
                }
                *l = Instant::now();
            }
            match Python::attach(|py| py.check_signals()) {
                Ok(()) => false,
                Err(err) => {
                    if let Ok(mut g) = keep.lock() {
                        *g = Some(err);
                    }
                    true
                }
            }
        });
        Self { interrupt, raised }
    }

    /// The Python error of a failed core call: the exception a signal handler
    /// raised (a `KeyboardInterrupt` becomes geardyn's `Interrupted`, with the
    /// time), else the mapped core error.
    pub fn error(&self, e: GearError) -> PyErr {
        let raised = self.raised.lock().ok().and_then(|mut g| g.take());
        match (raised, &e) {
            (Some(err), GearError::Interrupted { .. }) => {
                let is_kbd = Python::attach(|py| err.is_instance_of::<PyKeyboardInterrupt>(py));
                if is_kbd {
                    to_py_err(e)
                } else {
                    err
                }
            }
            _ => to_py_err(e),
        }
    }
}
