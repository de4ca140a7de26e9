//! Parameter sweeps: many independent operating points, in parallel on
//! threads (rayon), or in sequence with each point starting from the previous
//! point's final state (continuation-style, to expose hysteresis and jumps).
//!
//! Every point is integrated on its own from its own start state, so the
//! results are bit-identical whatever the number of threads.

use super::lyapunov::{self, LyapunovOptions};
use super::shoot::{self, Fallback, ShootOptions};
use super::reduced::Reduced;
use super::steady::{self, SteadyOptions, SteadyResult};
use crate::error::{GearError, Result};
use crate::integrate::{Interrupt, NoObserver, Stats};
use crate::models::mesh::ContactCounter;
use crate::models::GearModel;
use crate::solve::Method;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// What to compute at every point.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    /// Transient, in revolutions of the driving gear (excitation periods for the SDOF model).
    pub transient_revolutions: f64,
    /// Poincare points (= sampled section periods).
    pub samples: usize,
    /// Section at the mesh period instead of the common excitation period.
    pub mesh_section: bool,
    /// Series samples per section period for spectra (0: none).
    pub series_per_period: usize,
    /// Series channels (indices into `[state..., observables...]`).
    pub channels: Vec<usize>,
    /// The state ranges over every `range_every`-th series sample ([`SteadyOptions::range_every`]).
    pub range_every: usize,
    /// The method, resolved against each point's own model.
    pub method: Method,
    /// Largest Lyapunov exponent (tangent method, with saltation) over this many
    /// section periods after the sampled part (0: none).
    pub lyapunov_periods: usize,
    /// Relative tolerance of the transient (DOP853 only; `None`: that of `method`).
    /// The transient only has to reach the attractor.
    pub transient_rtol: Option<f64>,
    /// How each point's transient is finished.
    pub finish: Finish,
    /// Ctrl-C: checked by every integration of every point (a point that sees
    /// it fails with [`GearError::Interrupted`], and so do the points after it
    /// while it stays requested). Results do not depend on it otherwise.
    pub interrupt: Interrupt,
}

/// How a sweep point reaches its sampled part.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Finish {
    /// The full transient, integrated (the default).
    #[default]
    BruteForce,
    /// A short transient, then Newton on the section map where the point
    /// settles on a stable periodic orbit ([`shoot::attempt`]); elsewhere the
    /// full transient, with exactly the brute-force result.
    Shoot(ShootOptions),
    /// As [`Finish::Shoot`] for the points that settle on a stable periodic
    /// orbit; a point whose section points do not repeat after the short
    /// transient ([`Fallback::NoCandidate`]: chaotic or quasi-periodic, or
    /// still far from an orbit) goes on from there and is recorded at the
    /// looser tolerance [`FastOptions::record_rtol`] once its section
    /// statistics are stationary ([`stationary`]); every other fallback runs
    /// the full transient with exactly the brute-force result. Such a point is
    /// only a sample of its attractor (docs/numerics.md, "Fast sweeps"); the
    /// caller reruns by brute force any of them that is then classified periodic.
    Fast(ShootOptions, FastOptions),
}

/// Settings of the non-periodic path of [`Finish::Fast`].
#[derive(Clone, Debug, PartialEq)]
pub struct FastOptions {
    /// DOP853 tolerance of the sampled part and of the Lyapunov exponent.
    pub record_rtol: f64,
    /// The stationarity test's bound ([`stationary`]): the largest shift of the
    /// mean between the record's two halves, in their pooled standard deviation,
    /// and the largest ratio of their standard deviations. Measured on the seed's
    /// records of 100 section points (e_r from 2.2e-5 m to 5e-5 m, 28 points):
    /// after the full 200-revolution transient the shift reaches 3.38 and the
    /// ratio 1.64 (but 188 at one point by the periodic window, whose record
    /// shrinks onto an orbit); right after the 30-period short transient at most
    /// 0.76 and 4.34. So 4 (shift) and 8 (ratio): a record decaying onto the
    /// attractor or an orbit (its spread shrinking) fails it.
    pub max_shift: f64,
    pub max_ratio: f64,
}

impl Default for FastOptions {
    fn default() -> Self {
        Self { record_rtol: 1e-7, max_shift: 4.0, max_ratio: 8.0 }
    }
}

/// Whether the section points `poincare` (`samples x dim`, row-major) of a
/// record are stationary: for every reduced coordinate of `red` (rigid-body
/// motion removed) that varies over the record, the means of the record's first
/// and second halves differ by at most `max_shift` times their pooled standard
/// deviation, and the larger of their standard deviations is at most
/// `max_ratio` times the smaller (a record of fewer than 4 points is never
/// stationary). A coordinate whose pooled standard deviation is at most `noise`
/// times its magnitude is constant to the integration's noise and passes (a
/// settled orbit; `noise` e.g. 100 times the record's rtol).
pub fn stationary(red: &Reduced, poincare: &[f64], dim: usize, max_shift: f64, max_ratio: f64, noise: f64) -> bool {
    let n = if dim == 0 { 0 } else { poincare.len() / dim };
    if n < 4 {
        return false;
    }
    let ys: Vec<Vec<f64>> = poincare.chunks_exact(dim).map(|x| red.reduce(x)).collect();
    let half = n / 2;
    let mean_sd = |rows: &[Vec<f64>], i: usize| {
        let m = rows.iter().map(|y| y[i]).sum::<f64>() / rows.len() as f64;
        let v = rows.iter().map(|y| (y[i] - m).powi(2)).sum::<f64>() / rows.len() as f64;
        (m, v.sqrt())
    };
    (0..red.dim()).all(|i| {
        let (ma, sa) = mean_sd(&ys[..half], i);
        let (mb, sb) = mean_sd(&ys[n - half..], i);
        let sw = ((sa * sa + sb * sb) / 2.0).sqrt();
        if !sw.is_finite() || !(ma.is_finite() && mb.is_finite()) {
            return false;
        }
        // a coordinate constant to the integration's noise over the record says nothing
        if sw <= noise * ma.abs().max(mb.abs()) || sw == 0.0 {
            return true;
        }
        (ma - mb).abs() <= max_shift * sw && sa.max(sb) <= max_ratio * sa.min(sb)
    })
}

/// How a point was finished.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FinishUsed {
    /// The full transient (the default, or the fallback of a shooting attempt, with its reason).
    #[default]
    BruteForce,
    Fallback(Fallback),
    /// By shooting: the orbit's section points repeated.
    Shot,
    /// [`Finish::Fast`]'s non-periodic path: the transient ended once the
    /// record was stationary, the record at [`FastOptions::record_rtol`].
    Stationary,
}

/// The result of one point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointResult {
    pub steady: SteadyResult,
    /// Contact losses and impacts per mesh in the sampled part.
    pub contacts: ContactCounter,
    /// The same in the transient.
    pub transient_contacts: ContactCounter,
    /// Section period used (model time units).
    pub period: f64,
    /// Largest Lyapunov exponent (1 / time unit) and its standard error; NaN if not asked.
    pub lyapunov: f64,
    pub lyapunov_stderr: f64,
    /// Final state and time (start of the next point in a continuation sweep).
    pub final_state: Vec<f64>,
    pub final_time: f64,
    /// How the point was finished.
    pub finish_used: FinishUsed,
    /// A shot point's orbit: its period in section periods and largest
    /// multiplier modulus (0 and NaN otherwise).
    pub orbit_period: usize,
    pub max_multiplier: f64,
    /// Plain integration of a shooting attempt outside `steady`'s counters
    /// (Newton's residuals; for a fallback, the whole attempt) and its
    /// variational integrations (each evaluation: the right-hand side and one
    /// Jacobian-vector product per state).
    pub shoot_stats: Stats,
    pub tangent_stats: Stats,
    /// The failure of this point, if any (its data are then empty).
    pub error: Option<String>,
}

/// Runs one point from `(t0, x0)` (`None`: the model's static equilibrium).
pub fn run_point<M: GearModel + ?Sized>(model: &M, t0: f64, x0: Option<&[f64]>, spec: &SweepSpec) -> Result<PointResult> {
    let x0 = match x0 {
        Some(x) => x.to_vec(),
        None => model.initial_state()?,
    };
    if !(spec.transient_revolutions >= 0.0 && spec.transient_revolutions.is_finite()) {
        return Err(GearError::InvalidArgument(format!("transient_revolutions = {} must be >= 0", spec.transient_revolutions)));
    }
    let period = if spec.mesh_section { model.mesh_period() } else { model.excitation_period() };
    let solver = spec.method.resolve(model)?.with_interrupt(spec.interrupt.clone());
    let opts = SteadyOptions {
        transient: spec.transient_revolutions * model.revolution_period(),
        period,
        samples: spec.samples,
        series_per_period: spec.series_per_period,
        channels: spec.channels.clone(),
        range_every: spec.range_every,
    };
    let transient_solver = match spec.transient_rtol {
        Some(r) => spec.method.with_rtol(r).resolve(model)?.with_interrupt(spec.interrupt.clone()),
        None => solver.clone(),
    };
    let (mut transient_contacts, mut contacts) = (model.contact_counter(), model.contact_counter());
    let (mut finish_used, mut orbit_period, mut max_multiplier) = (FinishUsed::BruteForce, 0, f64::NAN);
    let (mut shoot_stats, mut tangent_stats) = (Stats::default(), Stats::default());
    let mut shot = None;
    let mut record_solver = None;
    let (sopts, fopts) = match &spec.finish {
        Finish::BruteForce => (None, None),
        Finish::Shoot(s) => (Some(s), None),
        Finish::Fast(s, f) => (Some(s), Some(f)),
    };
    if let Some(sopts) = sopts {
        if !matches!(spec.method, crate::solve::Method::Dop853 { .. }) {
            return Err(GearError::InvalidArgument(format!(
                "finish = shoot or fast needs method 'dop853', not '{}' (the monodromy matrix needs the located contact events and DOP853's variational run)",
                spec.method.name()
            )));
        }
        let jacobian_solver = spec.method.with_rtol(sopts.jacobian_rtol).resolve(model)?.with_interrupt(spec.interrupt.clone());
        let a = shoot::attempt(model, t0, &x0, &opts, &solver, &transient_solver, &jacobian_solver, sopts)?;
        (shoot_stats, tangent_stats) = (a.extra_stats, a.tangent_stats);
        match a.outcome {
            Ok(s) => {
                (finish_used, orbit_period, max_multiplier) = (FinishUsed::Shot, s.orbit_period, s.max_multiplier);
                (contacts, transient_contacts) = (s.contacts, s.transient_contacts);
                shot = Some(s.steady);
            }
            Err(why) => finish_used = FinishUsed::Fallback(why),
        }
        if let (Some(f), Some((t_c, x_c)), None) = (fopts, a.resume, &shot) {
            let rec = spec.method.with_rtol(f.record_rtol).resolve(model)?.with_interrupt(spec.interrupt.clone());
            shot = Some(record_stationary(model, t_c, x_c, t0 + opts.transient, &opts, &rec, f, &mut transient_contacts, &mut contacts)?);
            finish_used = FinishUsed::Stationary;
            record_solver = Some(rec);
        }
    }
    let st = match shot {
        Some(st) => st,
        None => steady::sample_observed(model, t0, &x0, &opts, &solver, &transient_solver, &mut transient_contacts, &mut contacts)?,
    };
    let t_end = st.t_start + spec.samples as f64 * period;
    let (mut lam, mut lam_se) = (f64::NAN, f64::NAN);
    if spec.lyapunov_periods > 0 {
        let lopts = LyapunovOptions { interval: period, n_intervals: spec.lyapunov_periods.max(2), ..Default::default() };
        let r = lyapunov::tangent(model, t_end, &st.final_state, &lopts, record_solver.as_ref().unwrap_or(&solver))?;
        lam = r.exponents[0];
        lam_se = r.stderr;
    }
    let final_state = st.final_state.clone();
    Ok(PointResult {
        steady: st,
        contacts,
        transient_contacts,
        period,
        lyapunov: lam,
        lyapunov_stderr: lam_se,
        final_state,
        final_time: t_end,
        finish_used,
        orbit_period,
        max_multiplier,
        shoot_stats,
        tangent_stats,
        error: None,
    })
}

/// [`Finish::Fast`]'s non-periodic path from the end `(t_c, x_c)` of the short
/// transient: records of `opts.samples` section periods at `rec` from there on,
/// each one that is not [`stationary`] counted as transient and followed by the
/// next, until one is, or until a record would start after the end of the full
/// transient (`t_c` + the periods left of it), which is then kept. Section times
/// stay on the brute-force grid `t0 + k T`. The result's `transient_stats` are
/// those of the discarded records.
#[allow(clippy::too_many_arguments)]
fn record_stationary<M: GearModel + ?Sized>(
    model: &M,
    t_c: f64,
    x_c: Vec<f64>,
    t_s: f64,
    opts: &SteadyOptions,
    rec: &crate::solve::Solver,
    f: &FastOptions,
    transient_contacts: &mut ContactCounter,
    contacts: &mut ContactCounter,
) -> Result<SteadyResult> {
    let red = Reduced::new(model)?;
    let n = model.dim();
    let run = SteadyOptions { transient: 0.0, ..opts.clone() };
    let span = opts.samples as f64 * opts.period;
    let (mut t, mut x) = (t_c, x_c);
    let mut discarded = Stats::default();
    loop {
        let mut here = model.contact_counter();
        let mut st = steady::sample_observed(model, t, &x, &run, rec, rec, &mut NoObserver, &mut here)?;
        // kept if stationary, or if it reaches the end of the full transient
        if t + span >= t_s * (1.0 - 1e-12) || stationary(&red, &st.poincare, n, f.max_shift, f.max_ratio, 100.0 * f.record_rtol) {
            st.transient_stats = discarded;
            *contacts = here;
            return Ok(st);
        }
        add_stats(&mut discarded, &st.stats);
        transient_contacts.add(&here);
        t = st.t_start + span;
        x = st.final_state;
    }
}

fn add_stats(a: &mut Stats, b: &Stats) {
    crate::solve::accumulate(a, b);
}

fn failed(e: GearError) -> PointResult {
    PointResult { error: Some(e.to_string()), lyapunov: f64::NAN, lyapunov_stderr: f64::NAN, max_multiplier: f64::NAN, ..Default::default() }
}

/// Runs independent points in parallel on `threads` threads (0: rayon's default).
pub fn run_parallel<M: GearModel + Sync>(models: &[M], x0: Option<&[f64]>, spec: &SweepSpec, threads: usize) -> Result<Vec<PointResult>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| GearError::InvalidArgument(format!("cannot start {threads} threads: {e}")))?;
    Ok(pool.install(|| models.par_iter().map(|m| run_point(m, 0.0, x0, spec).unwrap_or_else(failed)).collect()))
}

/// Runs independent points on `threads` threads (at least one), handing each
/// result to `sink` with its index as soon as it is finished: each thread takes
/// the next point in index order when it is free, so that points of unequal
/// cost keep every thread busy to the end and the results arrive nearly in
/// order. `sink` returning false (its consumer is gone) stops the threads after
/// their current points. Each point's result is the one [`run_parallel`] gives
/// (the same [`run_point`]), whatever the thread count.
pub fn run_each<M, S>(models: &[M], x0: Option<&[f64]>, spec: &SweepSpec, threads: usize, sink: S)
where
    M: GearModel + Sync,
    S: Fn(usize, PointResult) -> bool + Sync,
{
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    std::thread::scope(|s| {
        for _ in 0..threads.clamp(1, models.len().max(1)) {
            s.spawn(|| {
                while !stop.load(Ordering::Relaxed) {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(m) = models.get(i) else { break };
                    if !sink(i, run_point(m, 0.0, x0, spec).unwrap_or_else(failed)) {
                        stop.store(true, Ordering::Relaxed);
                    }
                }
            });
        }
    });
}

/// The start time of a point that continues from time `t` of a point whose
/// excitation period was `from`, when its own is `to`: `t * (to / from)`.
///
/// Every excitation of a model (mesh stiffness, transmission error, unbalance,
/// torque fluctuation) runs at a multiple of its speed, so all excitation
/// phases are `2 pi t / T` times fixed multiples: the rescaled time keeps each
/// of them, and a section time `k T` stays the section time `k T'`. A restart at
/// the same `t` would jump the phase by `2 pi t (1/T' - 1/T)` (hundreds of
/// radians late in a sweep). For a parameter that leaves the period alone the
/// ratio is exactly 1 and the time is unchanged, bit for bit.
pub fn continued_time(t: f64, from: f64, to: f64) -> f64 {
    if from == to {
        t
    } else {
        t * (to / from)
    }
}

/// Runs the points in order, each from the previous point's final state at
/// the same excitation phase ([`continued_time`]; the first from `(t0, x0)`,
/// where `t0` was reached at the excitation period `t0_period` (`None`: the
/// first model's own), or from its static equilibrium at 0), so that the
/// excitation phase carries over. After a failed point the next one restarts
/// from its own static equilibrium at t = 0.
pub fn run_follow<M: GearModel>(models: &[M], t0: f64, x0: Option<&[f64]>, t0_period: Option<f64>, spec: &SweepSpec) -> Vec<PointResult> {
    let mut out = Vec::with_capacity(models.len());
    let mut start: Option<Vec<f64>> = x0.map(|x| x.to_vec());
    let mut t0 = if x0.is_some() { t0 } else { 0.0 };
    let mut prev_period = if x0.is_some() { t0_period } else { None };
    for m in models {
        let period = m.excitation_period();
        let t_start = match prev_period {
            Some(from) => continued_time(t0, from, period),
            None => t0,
        };
        let r = run_point(m, t_start, start.as_deref(), spec).unwrap_or_else(failed);
        if r.error.is_none() && r.final_state.len() == m.dim() {
            start = Some(r.final_state.clone());
            t0 = r.final_time;
            prev_period = Some(period);
        } else {
            start = None;
            t0 = 0.0;
            prev_period = None;
        }
        out.push(r);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::{Sdof, SdofParams};

    fn sdof(omega: f64) -> Sdof {
        Sdof::new(SdofParams { omega, ..SdofParams::kahraman_singh1991() }).unwrap()
    }

    fn spec() -> SweepSpec {
        SweepSpec {
            transient_revolutions: 50.0,
            samples: 8,
            mesh_section: false,
            series_per_period: 16,
            channels: vec![0],
            range_every: 1,
            method: Method::dop853(1e-9),
            lyapunov_periods: 0,
            transient_rtol: None,
            finish: Finish::BruteForce,
            interrupt: Interrupt::none(),
        }
    }

    #[test]
    fn threads_do_not_change_results() {
        let models: Vec<Sdof> = (0..6).map(|i| sdof(0.4 + 0.1 * i as f64)).collect();
        let a = run_parallel(&models, None, &spec(), 1).unwrap();
        let b = run_parallel(&models, None, &spec(), 2).unwrap();
        for (x, y) in a.iter().zip(&b) {
            // bit-identical (NaN-aware for the absent exponents)
            assert!(x.steady == y.steady && x.final_state == y.final_state, "results differ between 1 and 2 threads");
            assert_eq!(x.lyapunov.to_bits(), y.lyapunov.to_bits());
        }
        assert!(a.iter().all(|r| r.error.is_none() && r.steady.poincare.len() == 16));
    }

    #[test]
    fn each_point_handed_over_as_it_finishes_is_the_parallel_result_and_a_refusing_sink_stops_the_rest() {
        let models: Vec<Sdof> = (0..6).map(|i| sdof(0.4 + 0.1 * i as f64)).collect();
        let want = run_parallel(&models, None, &spec(), 2).unwrap();
        for threads in [1, 2, 3] {
            let got = std::sync::Mutex::new(vec![None; models.len()]);
            run_each(&models, None, &spec(), threads, |i, r| {
                got.lock().unwrap()[i] = Some(r);
                true
            });
            for (g, w) in got.into_inner().unwrap().into_iter().zip(&want) {
                let g = g.expect("every point is handed over");
                assert!(g.steady == w.steady && g.final_state == w.final_state, "{threads} threads: results differ");
            }
        }
        // one thread, a sink that refuses the first result: no other point runs
        let count = AtomicUsize::new(0);
        run_each(&models, None, &spec(), 1, |_, _| {
            count.fetch_add(1, Ordering::Relaxed);
            false
        });
        assert_eq!(count.load(Ordering::Relaxed), 1);
    }

    #[test]
    fn a_requested_interrupt_fails_every_point_and_an_idle_one_changes_nothing() {
        use std::sync::atomic::AtomicBool;
        use std::sync::Arc;
        let models: Vec<Sdof> = (0..3).map(|i| sdof(0.5 + 0.1 * i as f64)).collect();
        let stop = SweepSpec { interrupt: Interrupt::from_flag(Arc::new(AtomicBool::new(true))), ..spec() };
        for r in run_parallel(&models, None, &stop, 2).unwrap().iter().chain(&run_follow(&models, 0.0, None, None, &stop)) {
            assert!(r.error.as_deref().is_some_and(|e| e.contains("interrupted")), "{:?}", r.error);
        }
        let idle = SweepSpec { interrupt: Interrupt::from_flag(Arc::new(AtomicBool::new(false))), ..spec() };
        let (a, b) = (run_parallel(&models, None, &idle, 2).unwrap(), run_parallel(&models, None, &spec(), 2).unwrap());
        assert!(a.iter().zip(&b).all(|(x, y)| x.steady == y.steady && x.final_state == y.final_state));
    }

    #[test]
    fn follow_continues_from_the_previous_point() {
        let models: Vec<Sdof> = (0..3).map(|i| sdof(0.5 + 0.05 * i as f64)).collect();
        let r = run_follow(&models, 0.0, None, None, &spec());
        assert!(r.iter().all(|p| p.error.is_none()));
        for i in 1..3 {
            // point i starts from the final state of point i - 1 at the same excitation phase (the
            // final time scaled by the ratio of the periods): the same bits as a run started there
            // explicitly, and not those of a run from the point's own equilibrium
            let prev = &r[i - 1];
            let t0 = prev.final_time * (r[i].period / prev.period);
            assert_eq!(r[i].steady.t_start, t0 + 50.0 * r[i].period);
            // the phase: the start is a whole number of the new periods, as the final time was of the old
            let (k_prev, k) = (prev.final_time / prev.period, t0 / r[i].period);
            assert!((k_prev - k_prev.round()).abs() < 1e-9 && (k - k_prev).abs() < 1e-9, "{k_prev} {k}");
            let explicit = run_point(&models[i], t0, Some(&prev.final_state), &spec()).unwrap();
            assert!(r[i].steady == explicit.steady && r[i].final_state == explicit.final_state);
            assert_eq!(r[i].final_time, explicit.final_time);
            let fresh = run_point(&models[i], 0.0, None, &spec()).unwrap();
            assert_ne!(r[i].final_state, fresh.final_state);
        }
    }

    fn chaotic_sdof() -> Sdof {
        let mut p = SdofParams { omega: 1.5, ..SdofParams::kahraman_singh1991() };
        p.ft.iter_mut().for_each(|f| *f *= 10.0);
        Sdof::new(p).unwrap()
    }

    #[test]
    fn lyapunov_in_a_sweep_is_the_tangent_exponent_from_the_final_state() {
        let mut s = spec();
        s.transient_revolutions = 400.0;
        s.lyapunov_periods = 100;
        let models = [sdof(0.5), chaotic_sdof()];
        let r = run_parallel(&models, None, &s, 2).unwrap();
        for (m, p) in models.iter().zip(&r) {
            let opts = LyapunovOptions { interval: p.period, n_intervals: 100, ..Default::default() };
            let direct = lyapunov::tangent(m, p.final_time, &p.final_state, &opts, &s.method.resolve(m).unwrap()).unwrap();
            assert_eq!((p.lyapunov, p.lyapunov_stderr), (direct.exponents[0], direct.stderr));
        }
        // the periodic orbit: a complex pair of exponents with real part -zeta (measured -0.04968)
        assert!((r[0].lyapunov + 0.05).abs() < 1e-3, "{}", r[0].lyapunov);
        // the chaotic reference point (measured 0.067 +- 0.010)
        assert!(r[1].lyapunov > 3.0 * r[1].lyapunov_stderr, "{} +- {}", r[1].lyapunov, r[1].lyapunov_stderr);
        // the same bits on one thread
        let one = run_parallel(&models, None, &s, 1).unwrap();
        assert!(one.iter().zip(&r).all(|(a, b)| a.lyapunov.to_bits() == b.lyapunov.to_bits()));
    }

    #[test]
    fn shooting_finish_agrees_with_the_brute_force_sweep_and_falls_back_on_chaos() {
        let mut brute = spec();
        brute.transient_revolutions = 200.0;
        let shoot = SweepSpec { finish: Finish::Shoot(ShootOptions::default()), ..brute.clone() };
        let models = [sdof(0.5), sdof(0.9), chaotic_sdof()];
        let a = run_parallel(&models, None, &brute, 2).unwrap();
        let b = run_parallel(&models, None, &shoot, 2).unwrap();
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!(x.error.is_none() && y.error.is_none(), "{i}: {:?} {:?}", x.error, y.error);
            eprintln!("point {i}: {:?}, period {}, |mu| {}", y.finish_used, y.orbit_period, y.max_multiplier);
        }
        for i in 0..2 {
            // the periodic points are shot: the same section points and series to the
            // accuracy of the orbit (measured 7.3e-10 and 9.5e-10, state scale 1) and contact counts
            assert_eq!(b[i].finish_used, FinishUsed::Shot, "point {i}");
            let d = a[i].steady.poincare.iter().zip(&b[i].steady.poincare).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
            let ds = a[i].steady.series.iter().zip(&b[i].steady.series).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
            eprintln!("point {i}: section points differ by {d:e}, series by {ds:e}");
            assert!(d < 5e-9 && ds < 5e-9, "point {i}: {d:e} {ds:e}");
            assert_eq!(a[i].contacts, b[i].contacts);
            assert_eq!(a[i].steady.t_start, b[i].steady.t_start);
            assert!(b[i].max_multiplier < 1.0 && b[i].tangent_stats.rhs_evals > 0);
            // far less integration than the full transient
            let work = |p: &PointResult| p.steady.stats.rhs_evals + p.steady.transient_stats.rhs_evals + p.shoot_stats.rhs_evals;
            assert!(work(&b[i]) < work(&a[i]) / 2, "{} vs {}", work(&b[i]), work(&a[i]));
        }
        // the chaotic point falls back: bit for bit the brute-force result
        assert_eq!(b[2].finish_used, FinishUsed::Fallback(Fallback::NoCandidate));
        assert!(a[2].steady == b[2].steady && a[2].final_state == b[2].final_state && a[2].contacts == b[2].contacts);
        assert!(b[2].shoot_stats.rhs_evals > 0 && b[2].max_multiplier.is_nan());
        // the same bits on one thread
        let one = run_parallel(&models, None, &shoot, 1).unwrap();
        assert!(one.iter().zip(&b).all(|(p, q)| p.steady == q.steady && p.finish_used == q.finish_used));
        // RK4 cannot shoot
        let rk = SweepSpec { method: Method::rk4(0.01), ..shoot };
        assert!(run_point(&models[0], 0.0, None, &rk).unwrap_err().to_string().contains("dop853"));
    }

    #[test]
    fn the_stationarity_test_passes_a_chaotic_record_and_flags_one_settling_onto_an_orbit() {
        let mut s = spec();
        s.transient_revolutions = 400.0;
        s.samples = 64;
        let chaos = chaotic_sdof();
        let r = run_point(&chaos, 0.0, None, &s).unwrap();
        let red = Reduced::new(&chaos).unwrap();
        let o = FastOptions::default();
        assert!(stationary(&red, &r.steady.poincare, 2, o.max_shift, o.max_ratio, 1e-7));
        // from the static equilibrium the periodic point's section points decay onto its orbit
        let per = sdof(0.5);
        let s0 = SweepSpec { transient_revolutions: 0.0, samples: 16, ..spec() };
        let r0 = run_point(&per, 0.0, None, &s0).unwrap();
        assert!(!stationary(&Reduced::new(&per).unwrap(), &r0.steady.poincare, 2, o.max_shift, o.max_ratio, 1e-7));
        // and once settled (400 periods later) its record is a fixed point to round-off: no coordinate varies
        let r1 = run_point(&per, 0.0, None, &SweepSpec { transient_revolutions: 400.0, ..s0 }).unwrap();
        assert!(stationary(&Reduced::new(&per).unwrap(), &r1.steady.poincare, 2, o.max_shift, o.max_ratio, 1e-7));
        assert!(!stationary(&red, &r.steady.poincare[..6], 2, o.max_shift, o.max_ratio, 1e-7), "3 points are too few");
    }

    #[test]
    fn the_fast_finish_shoots_periodic_points_and_records_the_chaotic_one_after_the_short_transient() {
        let mut shoot = spec();
        shoot.transient_revolutions = 200.0;
        shoot.lyapunov_periods = 100;
        shoot.finish = Finish::Shoot(ShootOptions::default());
        let fast = SweepSpec { finish: Finish::Fast(ShootOptions::default(), FastOptions::default()), ..shoot.clone() };
        let models = [sdof(0.5), chaotic_sdof()];
        let a = run_parallel(&models, None, &shoot, 2).unwrap();
        let b = run_parallel(&models, None, &fast, 2).unwrap();
        // the periodic point: bit for bit the shooting finish
        assert_eq!(b[0].finish_used, FinishUsed::Shot);
        assert!(a[0].steady == b[0].steady && a[0].lyapunov.to_bits() == b[0].lyapunov.to_bits());
        // the chaotic point: recorded from the end of the 30-period short transient, on the section grid
        assert_eq!(b[1].finish_used, FinishUsed::Stationary);
        // (t_c = t_s - 170 T, so the grid time to rounding)
        assert!((b[1].steady.t_start - 30.0 * b[1].period).abs() <= 1e-14 * b[1].steady.t_start, "{}", b[1].steady.t_start);
        assert_eq!(b[1].steady.poincare.len(), 2 * 8);
        // far less work than the full transient at rtol 1e-9
        let work = |p: &PointResult| p.steady.stats.rhs_evals + p.steady.transient_stats.rhs_evals + p.shoot_stats.rhs_evals;
        assert!(work(&b[1]) < work(&a[1]) / 2, "{} vs {}", work(&b[1]), work(&a[1]));
        // lambda_max still positive and within the combined 95 % interval of the brute-force one
        // (measured 0.0785 (stderr 0.0047) brute force, 0.0792 (stderr 0.0063) fast: 0.1 of the bound 0.015)
        eprintln!("lambda {} +- {} against {} +- {}", b[1].lyapunov, b[1].lyapunov_stderr, a[1].lyapunov, a[1].lyapunov_stderr);
        assert!(b[1].lyapunov > 3.0 * b[1].lyapunov_stderr);
        assert!((a[1].lyapunov - b[1].lyapunov).abs() <= 1.96 * a[1].lyapunov_stderr.hypot(b[1].lyapunov_stderr));
        // the same bits on one thread
        let one = run_parallel(&models, None, &fast, 1).unwrap();
        assert!(one.iter().zip(&b).all(|(p, q)| p.steady == q.steady && p.lyapunov.to_bits() == q.lyapunov.to_bits()));
    }

    #[test]
    fn a_failing_point_is_reported_not_fatal() {
        let mut s = spec();
        s.transient_revolutions = -1.0;
        let r = run_parallel(&[sdof(0.5)], None, &s, 1).unwrap();
        assert!(r[0].error.as_deref().unwrap().contains("transient_revolutions"));
    }
}
