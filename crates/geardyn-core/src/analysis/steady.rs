//! Steady-state sampling in one pass: stroboscopic Poincare points at
//! `t_s + k T` (landed on exactly, as time stops) and a uniformly sampled
//! series of chosen channels for spectra, after a transient.
//!
//! The sampling knows nothing of the model: what its state events mean (e.g.
//! contact losses and impacts per mesh) is counted by observers the caller
//! passes to [`sample_observed`].

use crate::error::{GearError, Result};
use crate::integrate::{NoObserver, Observer, Stats, Tee};
use crate::model::Model;
use crate::solve::{propagate, Solver};

/// What to sample.
#[derive(Clone, Debug, PartialEq)]
pub struct SteadyOptions {
    /// Transient integrated first, not sampled (model time units).
    pub transient: f64,
    /// Section period T (the common excitation period, or the mesh period).
    pub period: f64,
    /// Number of Poincare points (and of sampled periods).
    pub samples: usize,
    /// Uniform series samples per period (0: no series).
    pub series_per_period: usize,
    /// Channels of the series: indices into `[state..., observables...]`.
    pub channels: Vec<usize>,
    /// The state ranges ([`SteadyResult::state_min`]) are taken over every `range_every`-th
    /// series sample, the section points and the end (1: every sample). A sweep that samples
    /// its series `R` times finer for the response measures sets `R`: its ranges are then
    /// those of the series' own rate, with or without the measures.
    pub range_every: usize,
}

/// The sampled steady state.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SteadyResult {
    /// Start of the sampled part t_s (the first Poincare point).
    pub t_start: f64,
    /// Poincare points, `samples x dim`, row-major (full states).
    pub poincare: Vec<f64>,
    /// Series, `(samples * series_per_period) x channels`, row-major, at
    /// `t_s + j T / series_per_period` (no end point).
    pub series: Vec<f64>,
    /// Integrator counters of the sampled part.
    pub stats: Stats,
    /// Counters of the transient.
    pub transient_stats: Stats,
    /// State at `t_s + samples T`.
    pub final_state: Vec<f64>,
    /// Smallest and largest value of each state over the outputs of the sampled part
    /// (every [`SteadyOptions::range_every`]-th series sample, the section points and the
    /// end), with the model's neutral
    /// rigid-body motion removed ([`Model::remove_neutral`] applied to the state): the
    /// size of the attractor per state, whatever channels the series holds.
    pub state_min: Vec<f64>,
    pub state_max: Vec<f64>,
}

struct Sampler<'a, M: Model + ?Sized> {
    model: &'a M,
    dim: usize,
    t_start: f64,
    n_series: usize,
    channels: &'a [usize],
    obs_buf: Vec<f64>,
    range_buf: Vec<f64>,
    /// Outputs seen so far, and the stride of the series samples the ranges read.
    outputs: usize,
    range_every: usize,
    out: &'a mut SteadyResult,
    period: f64,
    poincare_len: usize,
}

impl<M: Model + ?Sized> Sampler<'_, M> {
    fn record_range(&mut self, x: &[f64]) {
        self.range_buf.copy_from_slice(x);
        self.model.remove_neutral(&mut self.range_buf);
        for ((lo, hi), &v) in self.out.state_min.iter_mut().zip(self.out.state_max.iter_mut()).zip(&self.range_buf) {
            *lo = lo.min(v);
            *hi = hi.max(v);
        }
    }

    fn record_series(&mut self, t: f64, x: &[f64]) {
        if self.out.series.len() >= self.n_series * self.channels.len() {
            return;
        }
        let need_obs = self.channels.iter().any(|&c| c >= self.dim);
        if need_obs {
            self.model.observe(t, x, &mut self.obs_buf);
        }
        for &c in self.channels {
            let v = if c < self.dim { x[c] } else { self.obs_buf[c - self.dim] };
            self.out.series.push(v);
        }
    }
}

impl<M: Model + ?Sized> Observer for Sampler<'_, M> {
    fn observe(&mut self, t: f64, x: &[f64]) {
        // With a series the outputs are t0, the t_eval points (the series
        // grid, in order) and t_end, whose sample is past the last one and
        // dropped: every output is the next sample (no matching of times,
        // which would need a tolerance above the round-off of late times).
        // Without a series, the natural outputs, of which only t0 is kept.
        let k = self.outputs;
        self.outputs += 1;
        self.record_series(t, x);
        if self.n_series == 0 || k % self.range_every == 0 || k >= self.n_series {
            self.record_range(x);
        }
        if t == self.t_start {
            self.push_poincare(x);
        }
    }
    fn on_stop(&mut self, _k: usize, t: f64, x: &[f64]) {
        self.record_range(x);
        // stops include the section times t_s + k T (and possibly the caller's own)
        let k = ((t - self.t_start) / self.period).round();
        if k >= 1.0 && (t - (self.t_start + k * self.period)).abs() <= 1e-9 * self.period {
            self.push_poincare(x);
        }
    }
}

impl<M: Model + ?Sized> Sampler<'_, M> {
    fn push_poincare(&mut self, x: &[f64]) {
        if self.out.poincare.len() < self.poincare_len {
            self.out.poincare.extend_from_slice(x);
        }
    }
}

/// Runs the transient and samples the steady state from `(t0, x0)`.
/// The solver is fitted to the section period first
/// ([`Solver::fitted_to_period`]: an RK4 step must divide it).
pub fn sample<M: Model + ?Sized>(model: &M, t0: f64, x0: &[f64], opts: &SteadyOptions, solver: &Solver) -> Result<SteadyResult> {
    sample_with_transient(model, t0, x0, opts, solver, solver)
}

/// As [`sample`], with a separate solver for the transient (which only has to
/// reach the attractor, e.g. a looser tolerance).
pub fn sample_with_transient<M: Model + ?Sized>(
    model: &M,
    t0: f64,
    x0: &[f64],
    opts: &SteadyOptions,
    solver: &Solver,
    transient_solver: &Solver,
) -> Result<SteadyResult> {
    sample_observed(model, t0, x0, opts, solver, transient_solver, &mut NoObserver, &mut NoObserver)
}

/// As [`sample_with_transient`], also reporting everything the integrators
/// report to two more observers: `transient_obs` during the transient, `obs`
/// during the sampled part (e.g. a model's [`crate::models::mesh::ContactCounter`]).
/// They do not change a bit of the result.
#[allow(clippy::too_many_arguments)]
pub fn sample_observed<M: Model + ?Sized, A: Observer, B: Observer>(
    model: &M,
    t0: f64,
    x0: &[f64],
    opts: &SteadyOptions,
    solver: &Solver,
    transient_solver: &Solver,
    transient_obs: &mut A,
    obs: &mut B,
) -> Result<SteadyResult> {
    let n = model.dim();
    let nobs = model.observable_names().len();
    if x0.len() != n {
        return Err(GearError::InvalidArgument(format!("x0 has {} components, the model has {n}", x0.len())));
    }
    if !(opts.period > 0.0 && opts.period.is_finite()) || !(opts.transient >= 0.0 && opts.transient.is_finite()) {
        return Err(GearError::InvalidArgument(format!("period = {} must be > 0 and transient = {} >= 0", opts.period, opts.transient)));
    }
    if opts.samples == 0 {
        return Err(GearError::InvalidArgument("samples must be >= 1".into()));
    }
    if opts.range_every == 0 {
        return Err(GearError::InvalidArgument("range_every must be >= 1".into()));
    }
    if let Some(&c) = opts.channels.iter().find(|&&c| c >= n + nobs) {
        return Err(GearError::InvalidArgument(format!("channel {c} out of range (model has {} states and {nobs} observables)", n)));
    }
    let solver = solver.fitted_to_period(opts.period)?;
    let mut x = x0.to_vec();
    let t_s = t0 + opts.transient;
    let transient_stats =
        if opts.transient > 0.0 { propagate(model, t0, &mut x, t_s, transient_solver, transient_obs)? } else { Stats::default() };
    let t_e = t_s + opts.samples as f64 * opts.period;
    let m = opts.series_per_period;
    let n_series = if opts.channels.is_empty() { 0 } else { opts.samples * m };
    let mut out = SteadyResult {
        t_start: t_s,
        transient_stats,
        state_min: vec![f64::INFINITY; n],
        state_max: vec![f64::NEG_INFINITY; n],
        ..Default::default()
    };
    // Fallible: a huge request is an error, never an abort of the process.
    let n_poincare = opts.samples.saturating_mul(n);
    let n_values = n_series.saturating_mul(opts.channels.len());
    let bytes = (n_poincare as u64).saturating_add(n_values as u64).saturating_mul(8);
    out.poincare.try_reserve_exact(n_poincare).map_err(|_| GearError::OutOfMemory { bytes })?;
    out.series.try_reserve_exact(n_values).map_err(|_| GearError::OutOfMemory { bytes })?;
    let poincare_len = opts.samples * n;
    let stats = {
        let mut sampler = Sampler {
            model,
            dim: n,
            t_start: t_s,
            n_series,
            channels: &opts.channels,
            obs_buf: vec![0.0; nobs],
            range_buf: vec![0.0; n],
            outputs: 0,
            range_every: opts.range_every,
            out: &mut out,
            period: opts.period,
            poincare_len,
        };
        // Poincare points at the stops t_s + k T, the series at the t_eval points.
        let stops: Vec<f64> = (1..opts.samples).map(|k| t_s + k as f64 * opts.period).collect();
        let t_eval: Vec<f64> = if n_series > 0 { (1..n_series).map(|j| t_s + j as f64 * opts.period / m as f64).collect() } else { Vec::new() };
        let run = solver.with_outputs(&stops, t_eval);
        propagate(model, t_s, &mut x, t_e, &run, &mut Tee(&mut sampler, &mut *obs))?
    };
    out.stats = stats;
    let mut last = x.clone();
    model.remove_neutral(&mut last);
    for ((lo, hi), &v) in out.state_min.iter_mut().zip(out.state_max.iter_mut()).zip(&last) {
        *lo = lo.min(v);
        *hi = hi.max(v);
    }
    out.final_state = x;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::reference::ForcedOscillator;

    #[test]
    fn poincare_and_series_of_a_forced_oscillator_match_the_steady_state() {
        let m = ForcedOscillator { wn: 2.0, zeta: 0.2, f: 1.0, w: 1.5 };
        let period = 2.0 * std::f64::consts::PI / m.w;
        let opts = SteadyOptions { transient: 60.0 * period + 0.3, period, samples: 5, series_per_period: 16, channels: vec![0, 1], range_every: 1 };
        for method in [Solver::dop853(&m, 1e-11), Solver::rk4(period / 800.0)] {
            let r = sample(&m, 0.0, &[0.0, 0.0], &opts, &method).unwrap();
            assert_eq!(r.poincare.len(), 5 * 2);
            assert_eq!(r.series.len(), 5 * 16 * 2);
            for k in 0..5 {
                let ex = m.steady(r.t_start + k as f64 * period);
                assert!((r.poincare[2 * k] - ex[0]).abs() < 1e-8, "{method:?} k={k}: {} vs {}", r.poincare[2 * k], ex[0]);
                assert!((r.poincare[2 * k + 1] - ex[1]).abs() < 1e-8);
            }
            for j in 0..80 {
                let ex = m.steady(r.t_start + j as f64 * period / 16.0);
                assert!((r.series[2 * j] - ex[0]).abs() < 1e-8, "{method:?} j={j}");
                assert!((r.series[2 * j + 1] - ex[1]).abs() < 1e-8);
            }
        }
    }

    #[test]
    fn state_ranges_are_those_of_the_forced_oscillators_steady_orbit() {
        // x(t) = A sin(w t - phi): the range over whole periods sampled densely is 2A
        // (the sampling misses the peak by at most 1 - cos(pi / 64) = 1.2e-3 of A)
        let m = ForcedOscillator { wn: 2.0, zeta: 0.2, f: 1.0, w: 1.5 };
        let period = 2.0 * std::f64::consts::PI / m.w;
        let opts = SteadyOptions { transient: 60.0 * period, period, samples: 3, series_per_period: 64, channels: vec![1], range_every: 1 };
        let r = sample(&m, 0.0, &[0.0, 0.0], &opts, &Solver::dop853(&m, 1e-11)).unwrap();
        let amp = m.f / ((m.wn * m.wn - m.w * m.w).powi(2) + (2.0 * m.zeta * m.wn * m.w).powi(2)).sqrt();
        for (i, a) in [amp, amp * m.w].into_iter().enumerate() {
            let range = r.state_max[i] - r.state_min[i];
            assert!((range - 2.0 * a).abs() <= 2.5e-3 * a, "state {i}: {range} vs {}", 2.0 * a);
            assert!(r.state_max[i] <= a * (1.0 + 1e-8) && r.state_min[i] >= -a * (1.0 + 1e-8));
        }
    }

    #[test]
    fn ranges_over_every_rth_sample_of_a_finer_series_are_those_of_the_coarser_series() {
        // a series 4x finer read at every 4th sample: the same times bit for bit, so the same
        // ranges bit for bit (a sweep's ranges with or without its response measures); read at
        // every sample the finer series sees more of each peak (a wider range, or the same)
        let m = ForcedOscillator { wn: 2.0, zeta: 0.2, f: 1.0, w: 1.5 };
        let period = 2.0 * std::f64::consts::PI / m.w;
        let run = |per: usize, every: usize| {
            let opts = SteadyOptions { transient: 20.0 * period, period, samples: 3, series_per_period: per, channels: vec![0], range_every: every };
            sample(&m, 0.0, &[0.0, 0.0], &opts, &Solver::dop853(&m, 1e-10)).unwrap()
        };
        let (coarse, strided, fine) = (run(8, 1), run(32, 4), run(32, 1));
        assert_eq!((&coarse.state_min, &coarse.state_max), (&strided.state_min, &strided.state_max));
        assert_eq!(coarse.poincare, strided.poincare);
        for i in 0..2 {
            assert!(fine.state_max[i] - fine.state_min[i] > coarse.state_max[i] - coarse.state_min[i], "state {i}");
        }
        let zero = SteadyOptions { transient: 0.0, period, samples: 2, series_per_period: 8, channels: vec![0], range_every: 0 };
        assert!(sample(&m, 0.0, &[0.0, 0.0], &zero, &Solver::dop853(&m, 1e-10)).is_err());
    }

    #[test]
    fn late_fine_series_keep_every_sample() {
        // At t ~ 1e6 an ulp of t (1.2e-10) exceeds 1e-9 of the series spacing
        // (5e-12): the series is taken sample by sample, never by matching times.
        let m = ForcedOscillator { wn: 2.0, zeta: 0.2, f: 1.0, w: 1.5 };
        let period = 2.0 * std::f64::consts::PI / m.w;
        let opts = SteadyOptions { transient: 0.0, period, samples: 3, series_per_period: 800, channels: vec![0], range_every: 1 };
        let x0 = m.steady(1e6);
        for solver in [Solver::dop853(&m, 1e-11), Solver::rk4(period / 800.0)] {
            let r = sample(&m, 1e6, &x0, &opts, &solver).unwrap();
            assert_eq!(r.series.len(), 3 * 800, "{solver:?}");
            // the series at each section time is the Poincare point there
            for k in 0..3 {
                let (a, b) = (r.series[800 * k], r.poincare[2 * k]);
                assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-3), "{solver:?} k={k}: {a} vs {b}");
            }
            // against the exact steady state: measured 2.4e-10 (DOP853) and 1.2e-10 (RK4),
            // the rounding of t ~ 1e6 itself (an ulp, 1.2e-10, times a rate of about 1)
            let worst = (0..2400).map(|j| (r.series[j] - m.steady(1e6 + j as f64 * period / 800.0)[0]).abs()).fold(0.0, f64::max);
            assert!(worst < 1e-9, "{solver:?}: {worst:e}");
        }
    }

    #[test]
    fn rk4_runs_stop_on_the_interrupt_of_their_method() {
        use crate::integrate::Interrupt;
        use std::sync::atomic::AtomicBool;
        use std::sync::Arc;
        let m = ForcedOscillator { wn: 2.0, zeta: 0.2, f: 1.0, w: 1.5 };
        let period = 2.0 * std::f64::consts::PI / m.w;
        let stop = Solver::rk4(period / 800.0).with_interrupt(Interrupt::from_flag(Arc::new(AtomicBool::new(true))));
        // in the transient (propagate) and in the sampled part (no transient)
        for transient in [10.0 * period, 0.0] {
            let opts = SteadyOptions { transient, period, samples: 4, series_per_period: 16, channels: vec![0], range_every: 1 };
            let r = sample(&m, 0.0, &[0.0, 0.0], &opts, &stop);
            assert!(matches!(r, Err(GearError::Interrupted { .. })), "transient {transient}: {r:?}");
            // a flag that is never set changes no bit
            let never = Solver::rk4(period / 800.0).with_interrupt(Interrupt::from_flag(Arc::new(AtomicBool::new(false))));
            let a = sample(&m, 0.0, &[0.0, 0.0], &opts, &never).unwrap();
            let b = sample(&m, 0.0, &[0.0, 0.0], &opts, &Solver::rk4(period / 800.0)).unwrap();
            assert_eq!(a, b);
        }
    }

    #[test]
    fn rk4_step_must_divide_the_period() {
        let m = ForcedOscillator { wn: 2.0, zeta: 0.2, f: 1.0, w: 1.5 };
        let opts = SteadyOptions { transient: 0.0, period: 1.0, samples: 2, series_per_period: 0, channels: vec![], range_every: 1 };
        assert!(sample(&m, 0.0, &[0.0, 0.0], &opts, &Solver::rk4(0.3)).is_err());
    }
}
