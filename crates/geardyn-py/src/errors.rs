//! Core errors as geardyn's Python exceptions, and Ctrl-C during a core run.
//!
//! Every core error kind maps to one class of `geardyn.errors` (Python), here
//! and nowhere else ([`to_py_err`], one arm per `GearError` variant, so a new
//! variant must be given its class). The classes are looked up once; their
//! bases keep `except ValueError` / `MemoryError` / `RuntimeError` /
//! `KeyboardInterrupt` callers working:
//!
//! | core error | Python class | base |
//! |---|---|---|
//! | `InvalidParameter`, `InvalidArgument` | `ParameterError` | `ValueError` |
//! | `OutputLimit`, `OutOfMemory` | `OutputTooLarge` | `MemoryError` |
//! | `NonFinite` | `BlowUpError` | `IntegrationError` (`RuntimeError`) |
//! | `StepSizeUnderflow` | `StepSizeError` | `IntegrationError` |
//! | `TooManySteps` | `TooManyStepsError` | `IntegrationError` |
//! | `Chattering` | `ChatteringError` | `IntegrationError` |
//! | `Interrupted` | `Interrupted` | `KeyboardInterrupt` |

use geardyn_core::integrate::Interrupt;
use geardyn_core::GearError;
use pyo3::exceptions::{PyKeyboardInterrupt, PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyType;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A class of `geardyn.errors`, looked up once, and the built-in base raised
/// if that module cannot be imported.
struct PyClass {
    name: &'static str,
    cell: PyOnceLock<Py<PyType>>,
    fallback: fn(String) -> PyErr,
}

impl PyClass {
    const fn new(name: &'static str, fallback: fn(String) -> PyErr) -> Self {
        Self { name, cell: PyOnceLock::new(), fallback }
    }

    fn err(&'static self, py: Python<'_>, msg: String) -> PyErr {
        match self.cell.import(py, "geardyn.errors", self.name) {
            Ok(cls) => PyErr::from_type(cls.clone(), msg),
            Err(_) => (self.fallback)(msg),
        }
    }
}

static PARAMETER_ERROR: PyClass = PyClass::new("ParameterError", PyValueError::new_err);
static OUTPUT_TOO_LARGE: PyClass = PyClass::new("OutputTooLarge", PyMemoryError::new_err);
static BLOW_UP: PyClass = PyClass::new("BlowUpError", PyRuntimeError::new_err);
static STEP_SIZE: PyClass = PyClass::new("StepSizeError", PyRuntimeError::new_err);
static TOO_MANY_STEPS: PyClass = PyClass::new("TooManyStepsError", PyRuntimeError::new_err);
static CHATTERING: PyClass = PyClass::new("ChatteringError", PyRuntimeError::new_err);
static INTERRUPTED: PyClass = PyClass::new("Interrupted", PyKeyboardInterrupt::new_err);

/// geardyn's `Interrupted` (a `KeyboardInterrupt`) with `msg`.
pub(crate) fn interrupted(msg: String) -> PyErr {
    Python::attach(|py| INTERRUPTED.err(py, msg))
}

/// A geardyn `ParameterError` with `msg`.
pub(crate) fn parameter_error(msg: String) -> PyErr {
    Python::attach(|py| PARAMETER_ERROR.err(py, msg))
}

/// The Python exception of a core error (the table of the module documentation).
pub(crate) fn to_py_err(e: GearError) -> PyErr {
    let class = match e {
        GearError::InvalidParameter { .. } | GearError::InvalidArgument(_) => &PARAMETER_ERROR,
        GearError::OutputLimit { .. } | GearError::OutOfMemory { .. } => &OUTPUT_TOO_LARGE,
        GearError::NonFinite { .. } => &BLOW_UP,
        GearError::StepSizeUnderflow { .. } => &STEP_SIZE,
        GearError::TooManySteps { .. } => &TOO_MANY_STEPS,
        GearError::Chattering { .. } => &CHATTERING,
        GearError::Interrupted { .. } => &INTERRUPTED,
    };
    let msg = e.to_string();
    Python::attach(|py| class.err(py, msg))
}

/// The exception the bindings raise for the core error of kind `kind` (the
/// name of a core error variant, with sample values), for the tests of the
/// mapping. Not part of geardyn's API.
#[pyfunction(name = "_mapped_error")]
pub(crate) fn mapped_error(kind: &str) -> PyResult<PyErr> {
    let e = match kind {
        "InvalidParameter" => GearError::InvalidParameter { field: "km".into(), value: "-1".into(), allowed: "a value > 0".into() },
        "InvalidArgument" => GearError::InvalidArgument("rtol = 0: allowed > 0".into()),
        "NonFinite" => GearError::NonFinite { t: 0.5, component: 3 },
        "StepSizeUnderflow" => GearError::StepSizeUnderflow { t: 0.5, h: 1e-20 },
        "TooManySteps" => GearError::TooManySteps { t: 0.5, max_steps: 10 },
        "Chattering" => GearError::Chattering { t: 0.5, events: 1000, window: 1e-9 },
        "Interrupted" => GearError::Interrupted { t: 0.5 },
        "OutputLimit" => GearError::OutputLimit { limit: 4 },
        "OutOfMemory" => GearError::OutOfMemory { bytes: 1 << 40 },
        other => return Err(parameter_error(format!("unknown core error kind '{other}'"))),
    };
    Ok(to_py_err(e))
}

/// How often a running core call runs Python's signal handlers.
pub(crate) const SIGNAL_CHECK_INTERVAL: Duration = Duration::from_millis(100);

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

/// Runs `work` (given the [`Interrupt`] it must pass to the core) on a thread
/// of its own with the GIL released, while this thread (Python's main thread
/// for a command: only there do signal handlers run) checks for signals every
/// 100 ms. A handler's exception sets the interrupt, and is raised once `work`
/// has returned (Ctrl-C as geardyn's `Interrupted` with `msg`); so is a signal
/// still pending then, before any result is converted to Python objects.
///
/// For core calls whose work runs on other threads (a sweep's points on a
/// thread pool), where [`SignalWatch`]'s check would never see the signal.
pub(crate) fn run_interruptible<T: Send>(py: Python<'_>, msg: &str, work: impl FnOnce(Interrupt) -> T + Send) -> PyResult<T> {
    let flag = Arc::new(AtomicBool::new(false));
    let interrupt = Interrupt::from_flag(flag.clone());
    let (tx, rx) = mpsc::channel();
    let (out, raised) = py.detach(move || {
        std::thread::scope(|s| {
            s.spawn(move || {
                let _ = tx.send(work(interrupt));
            });
            let mut raised: Option<PyErr> = None;
            loop {
                match rx.recv_timeout(SIGNAL_CHECK_INTERVAL) {
                    Ok(out) => break (Some(out), raised),
                    Err(RecvTimeoutError::Timeout) => {
                        if raised.is_none() {
                            if let Err(e) = Python::attach(|py| py.check_signals()) {
                                flag.store(true, Ordering::Relaxed);
                                raised = Some(e);
                            }
                        }
                    }
                    // the work panicked: the scope re-raises its panic on return
                    Err(RecvTimeoutError::Disconnected) => break (None, raised),
                }
            }
        })
    });
    let raised = raised.or_else(|| py.check_signals().err());
    match (raised, out) {
        (Some(err), _) if err.is_instance_of::<PyKeyboardInterrupt>(py) => Err(INTERRUPTED.err(py, msg.to_string())),
        (Some(err), _) => Err(err),
        (None, Some(out)) => Ok(out),
        (None, None) => Err(PyRuntimeError::new_err(format!("{msg}: the core's thread ended without a result"))),
    }
}
