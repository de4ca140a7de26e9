//! How far a long core call has come, for a caller on another thread (a progress
//! bar): the model time integrated so far, summed over every run of the call.
//!
//! A [`Progress`] travels with a run's [`Interrupt`](super::Interrupt)
//! ([`Interrupt::with_progress`](super::Interrupt::with_progress)): both
//! integrators add the time they advanced at each of their periodic checks
//! (every [`INTERRUPT_STRIDE`](super::INTERRUPT_STRIDE) step attempts, about
//! 1.5 ms of work for the 8-DOF gear model) and at the end of each run. A
//! transient followed by a sampled stretch counts both; a two-trajectory
//! Lyapunov run counts its reference and its perturbed trajectory. The caller
//! reads [`Progress::time`] whenever it likes and divides by the time it
//! planned.
//!
//! The counter is one `AtomicU64` (the bits of an `f64`): updating it never
//! allocates, never blocks, and reads nothing the step sequence depends on, so a
//! run's results are bit for bit the same with and without it.

use std::sync::atomic::{AtomicU64, Ordering};

/// The model time integrated so far by the runs that report to it.
#[derive(Debug, Default)]
pub struct Progress {
    /// `f64::to_bits` of the time (0 is the bit pattern of 0.0).
    time: AtomicU64,
}

impl Progress {
    /// A counter at zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `dt` (ignored unless finite and > 0). Safe from several threads at once.
    #[inline]
    pub fn advance(&self, dt: f64) {
        if !(dt > 0.0 && dt.is_finite()) {
            return;
        }
        let _ = self.time.fetch_update(Ordering::Relaxed, Ordering::Relaxed, |bits| Some((f64::from_bits(bits) + dt).to_bits()));
    }

    /// The time integrated so far.
    #[inline]
    pub fn time(&self) -> f64 {
        f64::from_bits(self.time.load(Ordering::Relaxed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn advances_add_up_and_bad_steps_are_ignored() {
        let p = Progress::new();
        assert_eq!(p.time(), 0.0);
        p.advance(0.25);
        p.advance(0.5);
        p.advance(-1.0);
        p.advance(f64::NAN);
        p.advance(f64::INFINITY);
        assert_eq!(p.time(), 0.75);
    }

    #[test]
    fn advances_from_several_threads_all_count() {
        let p = Arc::new(Progress::new());
        std::thread::scope(|s| {
            for _ in 0..4 {
                let p = p.clone();
                s.spawn(move || (0..1000).for_each(|_| p.advance(0.5)));
            }
        });
        assert_eq!(p.time(), 2000.0); // halves add exactly
    }

    /// A run with a counter ends bit for bit where one without it ends, with the
    /// same counters, and the counter holds the time integrated, summed over runs.
    #[test]
    fn runs_count_their_time_and_change_nothing() {
        use crate::analysis::steady::{self, SteadyOptions};
        use crate::integrate::{Interrupt, NoObserver};
        use crate::models::{Gear8, Gear8Params};
        use crate::solve::{propagate, Solver};
        let mut params = Gear8Params::zhou2015();
        params.er = 4.8e-5;
        let m = Gear8::new(params).unwrap();
        let x0 = m.static_equilibrium().unwrap();
        let tm = m.mesh_period();
        // 4000 mesh periods: several periodic checks of each integrator
        for plain in [Solver::dop853(&m, 1e-9), Solver::rk4(tm / 200.0)] {
            let counter = Arc::new(Progress::new());
            let counted = plain.with_interrupt(Interrupt::none().with_progress(counter.clone()));
            let (mut a, mut b) = (x0, x0);
            let sa = propagate(&m, 0.0, &mut a, 4000.0 * tm, &plain, &mut NoObserver).unwrap();
            let sb = propagate(&m, 0.0, &mut b, 4000.0 * tm, &counted, &mut NoObserver).unwrap();
            assert_eq!((a.map(f64::to_bits), sa), (b.map(f64::to_bits), sb), "{plain:?}");
            assert!(sb.steps > 3 * crate::integrate::INTERRUPT_STRIDE);
            // the advances telescope to the span: measured relative difference 0 (both methods)
            assert!((counter.time() / (4000.0 * tm) - 1.0).abs() < 1e-14, "{}", counter.time() / (4000.0 * tm));
            // a transient and a sampled stretch: both count
            let opts = SteadyOptions { transient: 100.0 * tm, period: tm, samples: 50, series_per_period: 4, channels: vec![0], range_every: 1 };
            let before = counter.time();
            let ra = steady::sample(&m, 0.0, &x0, &opts, &plain).unwrap();
            let rb = steady::sample(&m, 0.0, &x0, &opts, &counted).unwrap();
            assert_eq!(ra.poincare.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), rb.poincare.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
            assert_eq!(ra.series.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), rb.series.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
            // measured 0 (DOP853) and 1.9e-14 (RK4: rounding of the 4150-period sum, read against 150)
            assert!(((counter.time() - before) / (150.0 * tm) - 1.0).abs() < 1e-13);
        }
    }
}
