//! `geardyn._core.Progress`: the counter a long core call advances with the
//! model time it integrated (`geardyn_core::integrate::Progress`), read by a
//! Python thread that draws a progress bar while the call runs with the GIL
//! released (`geardyn.progress`).

use crate::errors::SignalWatch;
use geardyn_core::integrate::{Interrupt, Progress};
use geardyn_core::solve::Solver;
use pyo3::prelude::*;
use std::sync::Arc;

/// Progress(): a counter at zero. Passed as `progress=` to a core call, it holds
/// the model time that call has integrated so far (summed over its runs: a
/// transient and the sampled part, both trajectories of a two-trajectory
/// Lyapunov run), read with `value()` from any thread while the call runs. It
/// changes no result.
#[pyclass(name = "Progress", module = "geardyn._core", frozen)]
pub struct PyProgress {
    inner: Arc<Progress>,
}

#[pymethods]
impl PyProgress {
    #[new]
    fn py_new() -> Self {
        Self { inner: Arc::new(Progress::new()) }
    }

    /// The model time integrated so far (s, or time units of a dimensionless model).
    fn value(&self) -> f64 {
        self.inner.time()
    }

    fn __repr__(&self) -> String {
        format!("geardyn._core.Progress(value={})", self.inner.time())
    }
}

/// `interrupt`, advancing `progress` too where one is given.
fn counted(interrupt: Interrupt, progress: Option<&Bound<'_, PyProgress>>) -> Interrupt {
    match progress {
        Some(p) => interrupt.with_progress(p.get().inner.clone()),
        None => interrupt,
    }
}

/// `solver` ready for one core call made with the GIL released: a Ctrl-C
/// watch ([`SignalWatch`], whose `error` gives the call's Python error) as its
/// interrupt, advancing `progress` too where one is given.
pub(crate) fn watched(solver: Solver, progress: Option<&Bound<'_, PyProgress>>) -> (Solver, SignalWatch) {
    let watch = SignalWatch::new();
    let solver = solver.with_interrupt(counted(watch.interrupt.clone(), progress));
    (solver, watch)
}
