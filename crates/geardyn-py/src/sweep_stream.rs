//! Binding of a streamed sweep: the points run on threads of their own while
//! Python takes each finished one (`for i, point in stream`) and reduces it, so
//! that the reduction of one point overlaps the integration of the next.

use crate::check;
use crate::convert::{point_dict, AnyModel};
use crate::sweep::sweep_spec;
use geardyn_core::analysis::sweep::{self, PointResult};
use geardyn_core::integrate::Interrupt;
use geardyn_core::Model;
use pyo3::exceptions::{PyRuntimeError, PyStopIteration};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use crate::errors::SIGNAL_CHECK_INTERVAL;

/// A running sweep (`sweep_stream(...)`): iterating it gives `(index, point)`
/// for each point as it finishes, `point` the dict of `sweep_points`, nearly in
/// index order (each of the `threads` threads takes the next point when it is
/// free). At most `2 * threads` finished points wait to be taken; the threads
/// pause meanwhile. Each result is the one `sweep_points` gives for the point,
/// whatever the thread count. Ctrl-C during a wait (on the main thread), or
/// `close()`, stops every point within milliseconds; the wait raises
/// geardyn's `Interrupted`.
#[pyclass(name = "SweepStream", module = "geardyn._core")]
pub struct SweepStream {
    rx: Option<Mutex<Receiver<(usize, PointResult)>>>,
    worker: Option<JoinHandle<()>>,
    stop: Arc<AtomicBool>,
    dim: usize,
    nch: usize,
}

/// Starts a streamed sweep of independent points (the arguments of
/// `sweep_points`, without continuation).
#[pyfunction]
#[pyo3(signature = (models, transient_revolutions, samples, series_per_period, channels, method="dop853", steps_per_mesh=200, rtol=1e-9, mesh_section=false, lyapunov_periods=0, threads=0, x0=None, transient_rtol=None, finish="brute_force", fast_rtol=1e-7, range_every=1))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_stream<'py>(
    models: &Bound<'py, PyList>,
    transient_revolutions: f64,
    samples: i64,
    series_per_period: i64,
    channels: Vec<i64>,
    method: &str,
    steps_per_mesh: i64,
    rtol: f64,
    mesh_section: bool,
    lyapunov_periods: i64,
    threads: i64,
    x0: Option<Bound<'py, PyAny>>,
    transient_rtol: Option<f64>,
    finish: &str,
    fast_rtol: f64,
    range_every: i64,
) -> PyResult<SweepStream> {
    let threads = check::threads(threads)?;
    let threads = if threads == 0 { std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1) } else { threads };
    let (models, spec, x0v) = sweep_spec(models, transient_revolutions, samples, series_per_period, channels, method, steps_per_mesh,
        rtol, mesh_section, lyapunov_periods, x0.as_ref(), 0.0, transient_rtol, finish, fast_rtol, range_every)?;
    let dim = models.first().map(|m| m.dim()).unwrap_or(0);
    let nch = spec.channels.len();
    let stop = Arc::new(AtomicBool::new(false));
    let spec = sweep::SweepSpec { interrupt: Interrupt::from_flag(stop.clone()), ..spec };
    let (tx, rx) = mpsc::sync_channel::<(usize, PointResult)>(2 * threads);
    let models: Arc<Vec<AnyModel>> = Arc::new(models);
    let worker = std::thread::Builder::new()
        .name("geardyn-sweep".into())
        .spawn(move || {
            let tx = Mutex::new(tx);
            sweep::run_each(&models, x0v.as_deref(), &spec, threads, |i, r| tx.lock().map(|t| t.send((i, r)).is_ok()).unwrap_or(false));
        })
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start the sweep's thread: {e}")))?;
    Ok(SweepStream { rx: Some(Mutex::new(rx)), worker: Some(worker), stop, dim, nch })
}

impl SweepStream {
    /// Asks the points still running to stop and lets go of the queue (a thread waiting to
    /// hand over a point sees the consumer gone); the threads' handle, to be joined.
    fn stopping(&mut self) -> Option<JoinHandle<()>> {
        self.stop.store(true, Ordering::Relaxed);
        self.rx = None;
        self.worker.take()
    }

    /// Stops the points still running and waits for the threads (the GIL released).
    fn shut(&mut self, py: Python<'_>) -> PyResult<()> {
        match self.stopping().map(|w| py.detach(move || w.join())) {
            Some(Err(_)) => Err(PyRuntimeError::new_err("a sweep thread panicked")),
            _ => Ok(()),
        }
    }
}

#[pymethods]
impl SweepStream {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        loop {
            let Some(rx) = self.rx.as_ref() else {
                return Err(PyStopIteration::new_err(()));
            };
            let got = py.detach(|| match rx.lock() {
                Ok(r) => r.recv_timeout(SIGNAL_CHECK_INTERVAL),
                Err(_) => Err(RecvTimeoutError::Disconnected),
            });
            match got {
                Ok((i, r)) => {
                    let d = point_dict(py, r, self.dim, self.nch)?;
                    return PyTuple::new(py, [i.into_pyobject(py)?.into_any(), d.into_any()]);
                }
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(e) = py.check_signals() {
                        self.shut(py)?;
                        return Err(if e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) {
                            crate::errors::interrupted("sweep interrupted".to_string())
                        } else {
                            e
                        });
                    }
                }
                Err(RecvTimeoutError::Disconnected) => {
                    self.shut(py)?;
                    return Err(PyStopIteration::new_err(()));
                }
            }
        }
    }

    /// Stops the points still running (their results are dropped) and waits for
    /// the threads; the iteration then ends. Idempotent.
    fn close(&mut self, py: Python<'_>) -> PyResult<()> {
        self.shut(py)
    }
}

impl Drop for SweepStream {
    fn drop(&mut self) {
        if let Some(w) = self.stopping() {
            let _ = w.join();
        }
    }
}
