//! Integrators: fixed-step RK4 (paper-faithful), adaptive event-accurate DOP853,
//! and RODAS (linearly implicit, L-stable) for stiff trains, the two adaptive
//! ones on one driver ([`adaptive`]).
//!
//! Both drive an [`Observer`] with the states at output instants, so analyses
//! (trajectory recording, Poincare sampling, spectra) need no stored trajectory.
//! The integrators know nothing of gears: their [`Stats`] are generic counters,
//! and what a state event means (a contact loss, an impact) is counted by the
//! model's own observer, composed with the others by [`Tee`].

pub mod adaptive;
pub mod auto;
#[cfg(test)]
mod auto_tests;
pub mod controller;
pub mod dop853;
pub mod dop853_stepper;
pub mod dop853_tableau;
pub mod event_locator;
pub mod events;
pub mod progress;
pub mod rk4;
pub mod rodas;
pub mod rodas_tableau;
#[cfg(test)]
mod rodas_tests;

use crate::error::{GearError, Result};
use crate::model::{Model, MAX_SWITCH};
pub use progress::Progress;
use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Refuses a run `[t0, t_end]` that leaves the model's time span
/// ([`Model::time_span`]: the samples of a torque series), naming the bound.
pub fn check_time_span<M: Model + ?Sized>(model: &M, t0: f64, t_end: f64) -> Result<()> {
    let (a, b) = model.time_span();
    let (field, value) = if t_end > b {
        ("t_end", t_end)
    } else if t0 < a {
        ("t0", t0)
    } else {
        return Ok(());
    };
    Err(GearError::InvalidParameter {
        field: field.into(),
        value: format!("{value} s"),
        allowed: format!(
            "allowed a run inside [{a}, {b}] s, the span of the model's time series (a torque series has no samples outside it: a longer series or a shorter run)"
        ),
    })
}

/// Step attempts between two checks of the [`Interrupt`] and of
/// [`Observer::is_full`] (also checked before the first step of every run),
/// where the run's [`Progress`] is advanced too. About 1.5 ms of work for the
/// 8-DOF gear model.
pub const INTERRUPT_STRIDE: u64 = 1024;

/// A request to stop a run early (Ctrl-C), checked by the integrators every
/// [`INTERRUPT_STRIDE`] steps: a shared flag that another thread or a signal
/// handler sets, and/or a callback that is asked at each check (the Python
/// bindings use it to run Python's signal check). A run that sees the request
/// returns [`GearError::Interrupted`]; the step sequence does not depend on it.
///
/// It also carries the run's optional [`Progress`] counter
/// ([`Interrupt::with_progress`]), advanced at the same checks and at the end
/// of every run: what travels with a run to its caller.
#[derive(Clone, Default)]
pub struct Interrupt {
    flag: Option<Arc<AtomicBool>>,
    poll: Option<Arc<dyn Fn() -> bool + Send + Sync>>,
    progress: Option<Arc<Progress>>,
}

impl Interrupt {
    /// Never interrupts.
    pub fn none() -> Self {
        Self::default()
    }
    /// Interrupts once `flag` is set (e.g. by `flag.store(true, Relaxed)` in another thread).
    pub fn from_flag(flag: Arc<AtomicBool>) -> Self {
        Self { flag: Some(flag), ..Self::default() }
    }
    /// Asks `poll` at every check; `true` interrupts. It must be cheap or throttle itself.
    pub fn from_poll(poll: impl Fn() -> bool + Send + Sync + 'static) -> Self {
        Self { poll: Some(Arc::new(poll)), ..Self::default() }
    }
    /// The same request, with the runs advancing `progress` by the time they integrate.
    pub fn with_progress(self, progress: Arc<Progress>) -> Self {
        Self { progress: Some(progress), ..self }
    }
    /// The progress counter the runs advance, if any.
    pub fn progress(&self) -> Option<&Progress> {
        self.progress.as_deref()
    }
    /// Advances the progress counter (if any) by `t - *from` and sets `*from = t`:
    /// a run keeps in `from` the time it reported last.
    #[inline]
    pub(crate) fn advance(&self, from: &mut f64, t: f64) {
        if let Some(p) = &self.progress {
            p.advance(t - *from);
            *from = t;
        }
    }
    /// Whether the run should stop now.
    #[inline]
    pub fn requested(&self) -> bool {
        if let Some(f) = &self.flag {
            if f.load(Ordering::Relaxed) {
                return true;
            }
        }
        match &self.poll {
            Some(p) => p(),
            None => false,
        }
    }
    /// Whether this never interrupts (a progress counter does not interrupt).
    pub fn is_none(&self) -> bool {
        self.flag.is_none() && self.poll.is_none()
    }
}

impl PartialEq for Interrupt {
    /// Equal when they share the same flag, callback and progress counter (or both have none).
    fn eq(&self, other: &Self) -> bool {
        let same_flag = match (&self.flag, &other.flag) {
            (None, None) => true,
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            _ => false,
        };
        let same_poll = match (&self.poll, &other.poll) {
            (None, None) => true,
            (Some(a), Some(b)) => std::ptr::addr_eq(Arc::as_ptr(a), Arc::as_ptr(b)),
            _ => false,
        };
        let same_progress = match (&self.progress, &other.progress) {
            (None, None) => true,
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            _ => false,
        };
        same_flag && same_poll && same_progress
    }
}

impl fmt::Debug for Interrupt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Interrupt")
            .field("flag", &self.flag.is_some())
            .field("poll", &self.poll.is_some())
            .field("progress", &self.progress.as_ref().map(|p| p.time()))
            .finish()
    }
}

/// The periodic check of the integrators, at time `t`: the progress advanced
/// (from the time `reported` last), then an interrupt request or a full observer.
#[inline]
pub(crate) fn check_stop<O: Observer + ?Sized>(interrupt: &Interrupt, obs: &O, reported: &mut f64, t: f64) -> Result<()> {
    interrupt.advance(reported, t);
    if interrupt.requested() {
        return Err(GearError::Interrupted { t });
    }
    if let Some(limit) = obs.is_full() {
        return Err(GearError::OutputLimit { limit });
    }
    Ok(())
}

/// Counters of one integration run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (adaptive methods).
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// State events: sign changes of the switching functions (all of them;
    /// what they mean, e.g. contact losses and impacts, the model's own
    /// observer counts, see [`crate::models::mesh::ContactCounter`]).
    pub events: u64,
    /// Accepted steps of an implicit method (RODAS, alone or within "auto").
    pub implicit_steps: u64,
    /// Changes of method ("auto": DOP853 to RODAS and back).
    pub switches: u64,
}

/// Receives the state at output instants.
pub trait Observer {
    /// Called with `t` and the state at each output instant, in increasing time order.
    fn observe(&mut self, t: f64, x: &[f64]);

    /// Called at each requested stop `stops[index]` = `t`: DOP853 lands on it
    /// exactly, RK4 requires it on its step grid; `x` is the state there (the
    /// end of a step, not an interpolant). Use it for stroboscopic (Poincare)
    /// sampling.
    fn on_stop(&mut self, _index: usize, _t: f64, _x: &[f64]) {}

    /// Called at each state event: switching function `i` changed sign at `t`
    /// (`rising`: from negative to positive); `x` is the state the integration
    /// restarts from. Use it for impact maps / event statistics.
    fn on_event(&mut self, _t: f64, _x: &[f64], _i: usize, _rising: bool) {}

    /// `Some(limit)` once the observer can take no more outputs (its budget
    /// of `limit` outputs is spent or an allocation failed): the integrators
    /// then stop with [`GearError::OutputLimit`] at their next check.
    fn is_full(&self) -> Option<u64> {
        None
    }
}

/// Records every output (t, x) in flat row-major storage, at most `max_len`
/// outputs; growth is fallible (`try_reserve`), so a huge run never aborts the
/// process: past the limit or on a failed allocation the recorder stops taking
/// outputs and reports itself full ([`Observer::is_full`]).
#[derive(Clone, Debug, Default)]
pub struct Recorder {
    pub dim: usize,
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    /// Most outputs recorded (`u64::MAX`: no limit but the memory).
    pub max_len: u64,
    /// Set when an output was dropped (limit reached or allocation failed).
    pub overflow: bool,
}

impl Recorder {
    pub fn new(dim: usize) -> Self {
        Self { dim, t: Vec::new(), x: Vec::new(), max_len: u64::MAX, overflow: false }
    }
    /// Room for `n` outputs up front (infallible: use [`Recorder::try_with_capacity`] for large `n`).
    pub fn with_capacity(dim: usize, n: usize) -> Self {
        Self { dim, t: Vec::with_capacity(n), x: Vec::with_capacity(n * dim), max_len: u64::MAX, overflow: false }
    }
    /// Room for `n` outputs (fails with [`GearError::OutOfMemory`] instead of
    /// aborting), and at most `max_len` outputs in all.
    pub fn try_with_capacity(dim: usize, n: usize, max_len: u64) -> Result<Self> {
        let n = n.min(usize::try_from(max_len).unwrap_or(usize::MAX));
        let mut r = Self { dim, t: Vec::new(), x: Vec::new(), max_len, overflow: false };
        let bytes = (n as u64).saturating_mul(dim as u64 + 1).saturating_mul(8);
        let nx = n.checked_mul(dim).ok_or(GearError::OutOfMemory { bytes })?;
        r.t.try_reserve_exact(n).map_err(|_| GearError::OutOfMemory { bytes })?;
        r.x.try_reserve_exact(nx).map_err(|_| GearError::OutOfMemory { bytes })?;
        Ok(r)
    }
    pub fn len(&self) -> usize {
        self.t.len()
    }
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    pub fn last(&self) -> Option<&[f64]> {
        if self.t.is_empty() {
            None
        } else {
            Some(&self.x[self.x.len() - self.dim..])
        }
    }
}

impl Observer for Recorder {
    #[inline]
    fn observe(&mut self, t: f64, x: &[f64]) {
        if self.overflow || self.t.len() as u64 >= self.max_len || self.t.try_reserve(1).is_err() || self.x.try_reserve(x.len()).is_err() {
            self.overflow = true;
            return;
        }
        self.t.push(t);
        self.x.extend_from_slice(x);
    }

    fn is_full(&self) -> Option<u64> {
        self.overflow.then_some(self.max_len)
    }
}

/// An observer that ignores everything (only the final state is wanted).
pub struct NoObserver;
impl Observer for NoObserver {
    fn observe(&mut self, _t: f64, _x: &[f64]) {}
}

/// Fails when the model has more switching functions than the sign pattern of
/// a [`Mode`](crate::model::Mode) holds ([`MAX_SWITCH`]); both integrators
/// check it before the first step.
pub(crate) fn check_switch_limit<M: Model + ?Sized>(model: &M) -> Result<()> {
    let ns = model.n_switch();
    if ns > MAX_SWITCH {
        return Err(GearError::InvalidArgument(format!("the model has {ns} switching functions, at most {MAX_SWITCH} are supported")));
    }
    Ok(())
}

/// Fails with the index of the first non-finite component, if any.
#[inline]
pub(crate) fn check_finite(t: f64, x: &[f64]) -> Result<()> {
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(GearError::NonFinite { t, component: i });
    }
    Ok(())
}

/// Two observers fed with everything, in order (`.0` first): e.g. a
/// [`Recorder`] and a model's event counter. Full when either is full.
pub struct Tee<A, B>(pub A, pub B);

impl<A: Observer, B: Observer> Observer for Tee<A, B> {
    #[inline]
    fn observe(&mut self, t: f64, x: &[f64]) {
        self.0.observe(t, x);
        self.1.observe(t, x);
    }
    #[inline]
    fn on_stop(&mut self, index: usize, t: f64, x: &[f64]) {
        self.0.on_stop(index, t, x);
        self.1.on_stop(index, t, x);
    }
    #[inline]
    fn on_event(&mut self, t: f64, x: &[f64], i: usize, rising: bool) {
        self.0.on_event(t, x, i, rising);
        self.1.on_event(t, x, i, rising);
    }
    fn is_full(&self) -> Option<u64> {
        self.0.is_full().or_else(|| self.1.is_full())
    }
}

impl<O: Observer + ?Sized> Observer for &mut O {
    #[inline]
    fn observe(&mut self, t: f64, x: &[f64]) {
        (**self).observe(t, x)
    }
    #[inline]
    fn on_stop(&mut self, index: usize, t: f64, x: &[f64]) {
        (**self).on_stop(index, t, x)
    }
    #[inline]
    fn on_event(&mut self, t: f64, x: &[f64], i: usize, rising: bool) {
        (**self).on_event(t, x, i, rising)
    }
    fn is_full(&self) -> Option<u64> {
        (**self).is_full()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_finite_names_the_first_bad_component() {
        assert!(check_finite(0.0, &[1.0, -2.0, 0.0]).is_ok());
        assert_eq!(check_finite(3.5, &[1.0, f64::INFINITY, f64::NAN]), Err(GearError::NonFinite { t: 3.5, component: 1 }));
        assert_eq!(check_finite(0.0, &[f64::NAN]), Err(GearError::NonFinite { t: 0.0, component: 0 }));
    }

    #[test]
    fn tee_feeds_both_observers_and_is_full_when_either_is() {
        #[derive(Default)]
        struct Log(Vec<String>);
        impl Observer for Log {
            fn observe(&mut self, t: f64, _x: &[f64]) {
                self.0.push(format!("o{t}"));
            }
            fn on_stop(&mut self, k: usize, _t: f64, _x: &[f64]) {
                self.0.push(format!("s{k}"));
            }
            fn on_event(&mut self, _t: f64, _x: &[f64], i: usize, rising: bool) {
                self.0.push(format!("e{i}{rising}"));
            }
        }
        let (mut a, mut b) = (Log::default(), Log::default());
        let mut tee = Tee(&mut a, &mut b);
        tee.observe(1.0, &[]);
        tee.on_stop(2, 1.0, &[]);
        tee.on_event(1.0, &[], 3, true);
        assert_eq!(tee.is_full(), None);
        assert_eq!(a.0, vec!["o1", "s2", "e3true"]);
        assert_eq!(a.0, b.0);
        let mut r = Recorder::new(1);
        r.max_len = 0;
        r.observe(0.0, &[1.0]);
        assert_eq!(Tee(NoObserver, r.clone()).is_full(), Some(0));
        assert_eq!(Tee(r, NoObserver).is_full(), Some(0));
    }

    #[test]
    fn recorder_keeps_every_output_in_order() {
        let mut r = Recorder::with_capacity(2, 4);
        assert!(r.is_empty() && r.last().is_none());
        r.observe(0.0, &[1.0, 2.0]);
        r.observe(0.5, &[3.0, 4.0]);
        assert_eq!((r.len(), r.t.clone(), r.x.clone()), (2, vec![0.0, 0.5], vec![1.0, 2.0, 3.0, 4.0]));
        assert_eq!(r.last(), Some(&[3.0, 4.0][..]));
    }
}
