//! Adaptive, event-accurate Dormand-Prince 8(5,3) (DOP853): the driver loop.
//!
//! The method of Hairer, Norsett & Wanner (Solving ODEs I, Sec. II.10; code
//! `dop853.f`), in parts: [`super::dop853_stepper`] attempts one step (12
//! stages of order 8, error by the combined 5th- and 3rd-order estimators) and
//! owns its dense output (cubic Hermite part and the 7th-order part from three
//! extra stages, each built lazily, only for steps that need it);
//! [`super::controller`] sets the step size (safety factor 0.9, growth limits
//! [1/3, 6], Gustafsson's PI stabilisation with `BETA = 0.04` where Hairer's
//! DOP853 default is 0); [`super::event_locator`] screens each accepted step
//! for crossings of the switching functions and locates them on the dense
//! output. The driver of [`super::adaptive`] chooses the targets of the steps,
//! produces the outputs and restarts the integration at events (its module
//! documentation has the contract of modes, time breaks, stops, state events and
//! outputs); the initial step is Hairer's guess.
//!


use super::adaptive;
pub use super::adaptive::{default_atol, AdaptiveOptions as Dop853Options};
use super::controller::StepController;
use super::dop853_stepper::Dop853Stepper;
use super::{Observer, Stats};
use crate::error::Result;
#[cfg(test)]
use crate::error::GearError;
#[cfg(test)]
use crate::model::{Mode, Model};

/// Integrates `model` from `(t0, x)` to `t_end` (forward, `t_end >= t0`) with
/// DOP853; writes the final state into `x` (on an error: the state reached).
/// See [`super::adaptive`] for the mode logic, events and what the observer
/// receives.
pub fn integrate<M: crate::model::Model + ?Sized, O: Observer>(
    model: &M,
    t0: f64,
    x: &mut [f64],
    t_end: f64,
    opts: &Dop853Options,
    obs: &mut O,
) -> Result<Stats> {
    adaptive::integrate(model, t0, x, t_end, opts, obs, |_, x0| Dop853Stepper::new(x0), StepController::new())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{rk4, NoObserver};
    use crate::model::MAX_SWITCH;
    use crate::models::mesh::ContactCounter;
    use crate::models::reference::{LinearOscillator, Lorenz, SignOscillator};
    use crate::models::{Gear8, Gear8Params};

    /// Records everything the integrator reports.
    #[derive(Default)]
    struct Log {
        t: Vec<f64>,
        x: Vec<Vec<f64>>,
        stops: Vec<(usize, f64, Vec<f64>)>,
        events: Vec<(f64, Vec<f64>, usize, bool)>,
    }
    impl Observer for Log {
        fn observe(&mut self, t: f64, x: &[f64]) {
            self.t.push(t);
            self.x.push(x.to_vec());
        }
        fn on_stop(&mut self, index: usize, t: f64, x: &[f64]) {
            self.stops.push((index, t, x.to_vec()));
        }
        fn on_event(&mut self, t: f64, x: &[f64], i: usize, rising: bool) {
            self.events.push((t, x.to_vec(), i, rising));
        }
    }

    const OSC: LinearOscillator = LinearOscillator { wn: 1.0, zeta: 0.1 };

    fn osc_error(rtol: f64, t_end: f64) -> (f64, Stats) {
        let mut x = [1.0, 0.0];
        let opts = Dop853Options::new(&OSC, rtol);
        let st = integrate(&OSC, 0.0, &mut x, t_end, &opts, &mut NoObserver).unwrap();
        let ex = OSC.exact(t_end, 1.0, 0.0);
        ((x[0] - ex[0]).abs().max((x[1] - ex[1]).abs()), st)
    }

    /// Options that force fixed steps of size h (the error test always passes).
    fn fixed(h: f64) -> Dop853Options {
        Dop853Options { rtol: 1.0, atol: vec![1e30; 2], h0: Some(h), h_max: h, ..Dop853Options::default() }
    }

    #[test]
    fn fixed_step_convergence_order_is_8() {
        let t_end = 8.0;
        let mut errs = Vec::new();
        for n in [8u64, 16, 32] {
            let h = t_end / n as f64;
            let mut x = [1.0, 0.0];
            let st = integrate(&OSC, 0.0, &mut x, t_end, &fixed(h), &mut NoObserver).unwrap();
            assert_eq!(st.steps, n);
            assert_eq!(st.rejected, 0);
            let ex = OSC.exact(t_end, 1.0, 0.0);
            errs.push((x[0] - ex[0]).abs().max((x[1] - ex[1]).abs()));
        }
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(order > 7.3 && order < 9.0, "observed order {order} (errors {errs:?})");
        }
    }

    #[test]
    fn error_is_proportional_to_tolerance() {
        let rtols = [1e-4, 1e-6, 1e-8, 1e-10, 1e-12];
        let errs: Vec<f64> = rtols.iter().map(|&r| osc_error(r, 20.0).0).collect();
        for (r, e) in rtols.iter().zip(&errs) {
            assert!(*e < 10.0 * r, "rtol {r}: error {e}");
        }
        for w in errs.windows(2) {
            assert!(w[1] < w[0] / 10.0, "errors do not fall with the tolerance: {errs:?}");
        }
        assert!(errs[4] < 1e-6 * errs[0], "{errs:?}");
    }

    #[test]
    fn dense_output_is_accurate_and_does_not_change_the_steps() {
        let rtol = 1e-9;
        let t_end = 20.0;
        let mut opts = Dop853Options::new(&OSC, rtol);
        let mut xa = [1.0, 0.0];
        let mut nat = Log::default();
        let sa = integrate(&OSC, 0.0, &mut xa, t_end, &opts, &mut nat).unwrap();
        // natural output: t0, then every step end, t_end once
        assert_eq!(nat.t.len() as u64, sa.steps + 1);
        assert_eq!(nat.t[0], 0.0);
        assert_eq!(*nat.t.last().unwrap(), t_end);
        assert!(nat.t.windows(2).all(|w| w[0] < w[1]));

        opts.t_eval = (0..=410).map(|i| i as f64 * 0.05 - 0.5).collect(); // includes t <= t0, and t_end
        let mut xb = [1.0, 0.0];
        let mut log = Log::default();
        let sb = integrate(&OSC, 0.0, &mut xb, t_end, &opts, &mut log).unwrap();
        assert_eq!(xa, xb, "outputs changed the final state");
        assert_eq!((sa.steps, sa.rejected), (sb.steps, sb.rejected));
        assert!(sb.rhs_evals > sa.rhs_evals, "dense stages are counted");
        // t0 once, then the points in (t0, t_end]; t_end (in t_eval) once
        let expect: Vec<f64> = std::iter::once(0.0).chain(opts.t_eval.iter().copied().filter(|&t| t > 0.0)).collect();
        assert_eq!(log.t, expect);
        let mut worst: f64 = 0.0;
        for (t, x) in log.t.iter().zip(&log.x) {
            let ex = OSC.exact(*t, 1.0, 0.0);
            worst = worst.max((x[0] - ex[0]).abs()).max((x[1] - ex[1]).abs());
        }
        assert!(worst < 20.0 * rtol, "dense output error {worst}");
        assert_eq!(log.x.last().unwrap()[..], xb[..]);

        // t_eval without t_end: t_end is still observed last, once
        opts.t_eval = vec![1.0, 2.5];
        let mut log = Log::default();
        integrate(&OSC, 0.0, &mut [1.0, 0.0], t_end, &opts, &mut log).unwrap();
        assert_eq!(log.t, vec![0.0, 1.0, 2.5, t_end]);
    }

    #[test]
    fn stops_are_landed_on_exactly() {
        let m = Lorenz::default();
        let stops: Vec<f64> = (1..=25).map(|k| 0.1 * k as f64 + 1e-3 * (k as f64).sin()).collect();
        let mut opts = Dop853Options::new(&m, 1e-10);
        opts.stops = stops.clone();
        opts.stops.push(3.0); // a stop at t_end
        opts.t_eval = vec![stops[3], stops[7], 2.0];
        let x0 = [1.0, 1.0, 20.0];
        let mut x = x0;
        let mut log = Log::default();
        let st = integrate(&m, 0.0, &mut x, 3.0, &opts, &mut log).unwrap();
        assert_eq!(log.stops.len(), 26);
        for (k, (idx, t, xs)) in log.stops.iter().enumerate() {
            assert_eq!(*idx, k);
            assert_eq!(*t, opts.stops[k], "stop {k} not landed on exactly");
            if let Some(j) = log.t.iter().position(|tt| tt == t) {
                assert_eq!(&log.x[j], xs, "t_eval at a stop must give the step-end state");
            }
        }
        assert_eq!(log.t, vec![0.0, stops[3], stops[7], 2.0, 3.0]);
        assert_eq!(log.stops.last().unwrap().2[..], x[..]);
        // natural output shows the stops as step ends
        opts.t_eval.clear();
        let mut nat = Log::default();
        let mut y = x0;
        let st2 = integrate(&m, 0.0, &mut y, 3.0, &opts, &mut nat).unwrap();
        assert_eq!(x, y);
        assert_eq!(st.steps, st2.steps);
        for s in &stops {
            assert!(nat.t.contains(s));
        }
        // without stops: same trajectory to within the tolerance
        let mut z = x0;
        integrate(&m, 0.0, &mut z, 3.0, &Dop853Options::new(&m, 1e-10), &mut NoObserver).unwrap();
        for i in 0..3 {
            assert!((z[i] - x[i]).abs() < 1e-6 * (1.0 + z[i].abs()), "{z:?} vs {x:?}");
        }
    }

    /// x' = +1 on the first 40% of each period, -1.5 on the rest: piecewise
    /// constant in time, so a step that never straddles a break is exact.
    struct Saw {
        period: f64,
    }
    impl Saw {
        fn exact(&self, t: f64) -> f64 {
            let per = 0.4 - 1.5 * 0.6;
            let k = (t / self.period).floor();
            let r = t - k * self.period;
            k * per * self.period
                + if r < 0.4 * self.period { r } else { 0.4 * self.period - 1.5 * (r - 0.4 * self.period) }
        }
    }
    impl Model for Saw {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, _x: &[f64], mode: Mode, dx: &mut [f64]) {
            dx[0] = if mode.phase == 0 { 1.0 } else { -1.5 };
        }
        fn time_phase(&self, t: f64) -> u32 {
            let r = t / self.period - (t / self.period).floor();
            u32::from(r >= 0.4)
        }
        fn next_time_break(&self, t: f64) -> f64 {
            let k = (t / self.period).floor();
            for cand in [k * self.period + 0.4 * self.period, (k + 1.0) * self.period, (k + 1.4) * self.period] {
                if cand > t * (1.0 + 1e-14) + 1e-300 {
                    return cand;
                }
            }
            unreachable!()
        }
    }

    #[test]
    fn time_breaks_are_landed_on() {
        let m = Saw { period: 0.3 };
        let mut x = [0.0];
        let opts = Dop853Options { rtol: 1e-3, atol: vec![1e-3], ..Dop853Options::default() };
        let mut log = Log::default();
        let st = integrate(&m, 0.0, &mut x, 2.0, &opts, &mut log).unwrap();
        assert!((x[0] - m.exact(2.0)).abs() < 1e-13, "{} vs {}", x[0], m.exact(2.0));
        for (t, x) in log.t.iter().zip(&log.x) {
            assert!((x[0] - m.exact(*t)).abs() < 1e-13, "t = {t}");
        }
        assert!(st.steps >= 14, "at least one step per piece");
    }

    #[test]
    fn events_of_a_piecewise_smooth_model_are_exact() {
        let m = SignOscillator;
        let mut x = [1.0, 0.0];
        let mut log = Log::default();
        let t_end = 20.0;
        let st = integrate(&m, 0.0, &mut x, t_end, &Dop853Options::new(&m, 1e-6), &mut log).unwrap();
        let s2 = 2f64.sqrt();
        let n_expect = ((t_end / s2 - 1.0) / 2.0).floor() as usize + 1;
        assert_eq!(log.events.len(), n_expect);
        assert_eq!(st.events, n_expect as u64);
        for (k, (t, xe, i, rising)) in log.events.iter().enumerate() {
            let tk = (2 * k + 1) as f64 * s2;
            assert!((t - tk).abs() < 1e-13 * tk, "event {k}: {t} vs {tk}");
            assert_eq!(*i, 0);
            assert_eq!(*rising, k % 2 == 1);
            // |g| within a couple of ulps of t times |g'| = sqrt(2)
            assert!(xe[0].abs() <= 4.0 * f64::EPSILON * t * s2, "g = {}", xe[0]);
            assert_eq!(xe[0] > 0.0, *rising, "restart state on the new side");
        }
        // final state: x on the last parabola
        let k = n_expect - 1;
        let tau = t_end - (2 * k + 1) as f64 * s2;
        let sgn = if k % 2 == 0 { -1.0 } else { 1.0 }; // velocity sign after event k
        let (xe, ve) = (sgn * s2 * tau - sgn * 0.5 * tau * tau, sgn * s2 - sgn * tau);
        assert!((x[0] - xe).abs() < 1e-12 && (x[1] - ve).abs() < 1e-12, "{x:?} vs {xe}, {ve}");
    }

    /// x' = 1; g = 0.01 - (x - 0.5)^2 is positive only on (0.4, 0.6): a double
    /// crossing inside a single step must be found by the interior samples.
    struct Window;
    impl Model for Window {
        fn dim(&self) -> usize {
            1
        }
        fn n_switch(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, _x: &[f64], _mode: Mode, dx: &mut [f64]) {
            dx[0] = 1.0;
        }
        fn switching(&self, _t: f64, x: &[f64], g: &mut [f64]) {
            g[0] = 0.01 - (x[0] - 0.5) * (x[0] - 0.5);
        }
    }

    #[test]
    fn double_crossing_inside_a_step_is_found() {
        let opts = Dop853Options { rtol: 1e-6, atol: vec![1e-6], h0: Some(1.0), ..Dop853Options::default() };
        let mut log = Log::default();
        let st = integrate(&Window, 0.0, &mut [0.0], 1.0, &opts, &mut log).unwrap();
        assert_eq!(st.events, 2);
        // (the dense output of x' = 1 is exact up to the rounding of its coefficients)
        assert!((log.events[0].0 - 0.4).abs() < 1e-14 && log.events[0].3, "{:?}", log.events);
        assert!((log.events[1].0 - 0.6).abs() < 1e-14 && !log.events[1].3, "{:?}", log.events);
        // without interior samples the single step misses them
        let opts = Dop853Options { interior_samples: 0, ..opts };
        let st = integrate(&Window, 0.0, &mut [0.0], 1.0, &opts, &mut NoObserver).unwrap();
        assert_eq!(st.events, 0);
    }

    fn gear(er: f64) -> Gear8 {
        let mut p = Gear8Params::zhou2015();
        p.er = er;
        Gear8::new(p).unwrap()
    }

    /// Max over components of |a - b| / scale.
    fn scaled_diff(m: &Gear8, a: &[f64], b: &[f64]) -> f64 {
        let mut s = [0.0; 16];
        m.state_scale(&mut s);
        (0..16).map(|i| (a[i] - b[i]).abs() / s[i]).fold(0.0, f64::max)
    }

    fn gear_run(m: &Gear8, rtol: f64, t_end: f64, events: bool) -> ([f64; 16], Stats, Log) {
        let mut x = m.static_equilibrium().unwrap();
        let opts = Dop853Options { events, ..Dop853Options::new(m, rtol) };
        let mut log = Log::default();
        let st = integrate(m, 0.0, &mut x, t_end, &opts, &mut log).unwrap();
        (x, st, log)
    }

    #[test]
    fn gear_events_are_located_to_round_off() {
        let m = gear(6e-5);
        let t_end = 10.0 * m.mesh_period();
        let b = m.p.b;
        let (_, st, log) = gear_run(&m, 1e-9, t_end, true);
        let mut c = ContactCounter::new(1);
        log.events.iter().for_each(|(t, x, i, rising)| c.on_event(*t, x, *i, *rising));
        let c = c.total();
        assert!(c.contact_losses >= 5 && c.impacts >= 5, "{c:?}");
        assert_eq!(st.events as usize, log.events.len());
        assert!(c.contact_losses.abs_diff(c.impacts) <= 1);
        let mut g = [0.0; 2];
        for (t, x, i, rising) in &log.events {
            m.switching(*t, x, &mut g);
            assert!(g[*i].abs() <= 1e-12 * b, "|g{i}| = {:e} at t = {t}", g[*i].abs());
            assert_eq!(g[*i] > 0.0, *rising, "restart state must be on the new side");
        }
        // events are alternately losses and impacts on the drive side here
        for w in log.events.windows(2) {
            assert_ne!(w[0].3, w[1].3);
        }
        // event times agree across tolerances (to far better than a step)
        let (_, _, fine) = gear_run(&m, 1e-12, t_end, true);
        assert_eq!(fine.events.len(), log.events.len());
        for (a, c) in log.events.iter().zip(&fine.events) {
            assert!((a.0 - c.0).abs() < 1e-6 * m.mesh_period(), "{} vs {}", a.0, c.0);
        }
    }

    #[test]
    fn gear_error_is_proportional_to_tolerance() {
        let m = gear(6e-5);
        let t_end = 10.0 * m.mesh_period();
        let (xref, _, _) = gear_run(&m, 1e-13, t_end, true);
        let rtols = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10];
        let errs: Vec<f64> = rtols.iter().map(|&r| scaled_diff(&m, &gear_run(&m, r, t_end, true).0, &xref)).collect();
        eprintln!("gear errors vs rtol: {errs:?}");
        for (r, e) in rtols.iter().zip(&errs) {
            assert!(*e < 100.0 * r && *e > 1e-3 * r, "rtol {r}: scaled error {e} ({errs:?})");
        }
        let slope = (errs[0] / errs[4]).log10() / 4.0;
        assert!(slope > 0.75, "error vs tolerance slope {slope} ({errs:?})");
        // without location the contact changes cost accuracy (first order)
        let e_off = scaled_diff(&m, &gear_run(&m, 1e-10, t_end, false).0, &xref);
        assert!(e_off > 100.0 * errs[4], "events off {e_off:e} vs on {:e}", errs[4]);
    }

    #[test]
    fn gear_rk4_converges_to_dop853() {
        // The fixed-step RK4 reads the mode from the state at every stage: near
        // contact changes (force jump of c_m delta') and off-grid stiffness
        // breaks it is first order, with an error constant that depends on
        // where each discontinuity falls inside its step. Averaging over a few
        // nearby step sizes removes that scatter; the mean difference to
        // DOP853 must then halve with the step.
        let m = gear(6e-5);
        let tm = m.mesh_period();
        let t_end = 5.0 * tm;
        let (xref, st, _) = gear_run(&m, 1e-12, t_end, true);
        assert!(st.events >= 10, "{st:?}");
        let means: Vec<f64> = [2000.0, 4000.0, 8000.0, 16000.0]
            .iter()
            .map(|&n0| {
                let fs = [1.0, 1.07, 1.15, 1.23, 1.32, 1.41];
                fs.iter()
                    .map(|f| {
                        let mut x = m.static_equilibrium().unwrap();
                        let o = rk4::Rk4Options::new(tm / (n0 * f));
                        rk4::integrate(&m, 0.0, &mut x, t_end, &o, &mut NoObserver).unwrap();
                        scaled_diff(&m, &x, &xref)
                    })
                    .sum::<f64>()
                    / fs.len() as f64
            })
            .collect();
        for w in means.windows(2) {
            let r = w[0] / w[1];
            assert!(r > 1.3 && r < 4.0, "halving the step: ratio {r} ({means:?})");
        }
        let r = means[0] / means[3];
        assert!(r > 4.0 && r < 20.0, "dt / 8: ratio {r}, first order expects 8 ({means:?})");
        assert!(means[3] < 3e-4, "{means:?}");
    }

    /// x' = -1 above x = 0, +1 below: sliding at x = 0 makes events chatter.
    struct Sliding;
    impl Model for Sliding {
        fn dim(&self) -> usize {
            1
        }
        fn n_switch(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, _x: &[f64], mode: Mode, dx: &mut [f64]) {
            dx[0] = if mode.above(0) { -1.0 } else { 1.0 };
        }
        fn switching(&self, _t: f64, x: &[f64], g: &mut [f64]) {
            g[0] = x[0];
        }
    }

    struct Blowup; // x' = x^2, x(0) = 1: singular at t = 1
    impl Model for Blowup {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, x: &[f64], _mode: Mode, dx: &mut [f64]) {
            dx[0] = x[0] * x[0];
        }
    }

    struct NanField;
    impl Model for NanField {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, x: &[f64], _mode: Mode, dx: &mut [f64]) {
            dx[0] = (-1.0 - x[0]).sqrt();
        }
    }

    #[test]
    fn failures_are_reported() {
        let r = integrate(&Sliding, 0.0, &mut [1.0], 3.0, &Dop853Options::new(&Sliding, 1e-8), &mut NoObserver);
        match r {
            Err(GearError::Chattering { t, events, .. }) => {
                assert!((t - 1.0).abs() < 1e-12, "t = {t}");
                assert_eq!(events, 65);
            }
            other => panic!("expected chattering, got {other:?}"),
        }
        let r = integrate(&Blowup, 0.0, &mut [1.0], 2.0, &Dop853Options::new(&Blowup, 1e-8), &mut NoObserver);
        assert!(matches!(r, Err(GearError::StepSizeUnderflow { t, .. }) if (t - 1.0).abs() < 1e-6), "{r:?}");
        let r = integrate(&NanField, 0.0, &mut [0.0], 1.0, &Dop853Options::new(&NanField, 1e-8), &mut NoObserver);
        assert!(matches!(r, Err(GearError::NonFinite { component: 0, .. })), "{r:?}");
        let m = Lorenz::default();
        let opts = Dop853Options { max_steps: 10, ..Dop853Options::new(&m, 1e-8) };
        let r = integrate(&m, 0.0, &mut [1.0, 1.0, 1.0], 10.0, &opts, &mut NoObserver);
        assert!(matches!(r, Err(GearError::TooManySteps { max_steps: 10, .. })), "{r:?}");
        let bad = [
            Dop853Options { atol: vec![1e-9; 2], ..Dop853Options::default() },
            Dop853Options { stops: vec![2.0, 1.0], ..Dop853Options::default() },
            Dop853Options { t_eval: vec![f64::NAN], ..Dop853Options::default() },
            Dop853Options { rtol: -1.0, ..Dop853Options::default() },
        ];
        for o in &bad {
            let r = integrate(&m, 0.0, &mut [1.0, 1.0, 1.0], 1.0, o, &mut NoObserver);
            assert!(matches!(r, Err(GearError::InvalidArgument(_))), "{o:?}: {r:?}");
        }
        assert!(integrate(&m, 1.0, &mut [1.0, 1.0, 1.0], 0.0, &Dop853Options::default(), &mut NoObserver).is_err());
    }

    /// x' = 1 with g0 = sin(2 pi (x - 0.1)), g1 = sin(2 pi (x - 0.35)): on
    /// [0, 1] four events, two per function, at 0.1, 0.35, 0.6, 0.85.
    struct TwoWaves {
        one_surface: bool,
    }
    impl Model for TwoWaves {
        fn dim(&self) -> usize {
            1
        }
        fn n_switch(&self) -> usize {
            2
        }
        fn rhs(&self, _t: f64, _x: &[f64], _mode: Mode, dx: &mut [f64]) {
            dx[0] = 1.0;
        }
        fn switching(&self, _t: f64, x: &[f64], g: &mut [f64]) {
            let tau = 2.0 * std::f64::consts::PI;
            g[0] = (tau * (x[0] - 0.1)).sin();
            g[1] = (tau * (x[0] - 0.35)).sin();
        }
        fn contact_surface(&self, i: usize) -> usize {
            if self.one_surface {
                0
            } else {
                i
            }
        }
    }

    #[test]
    fn chattering_is_counted_per_contact_surface() {
        // more than 3 events within 1.0 on one surface is chattering
        let opts = Dop853Options { chatter_events: 3, chatter_window: 1.0, ..Dop853Options::new(&TwoWaves { one_surface: true }, 1e-9) };
        let mut log = Log::default();
        let st = integrate(&TwoWaves { one_surface: false }, 0.0, &mut [0.0], 1.0, &opts, &mut log).unwrap();
        assert_eq!(st.events, 4);
        let order: Vec<usize> = log.events.iter().map(|e| e.2).collect();
        assert_eq!(order, vec![0, 1, 0, 1]);
        let r = integrate(&TwoWaves { one_surface: true }, 0.0, &mut [0.0], 1.0, &opts, &mut NoObserver);
        match r {
            Err(GearError::Chattering { t, events: 4, .. }) => assert!((t - 0.85).abs() < 1e-12, "t = {t}"),
            other => panic!("expected chattering at the fourth event, got {other:?}"),
        }
    }

    /// 65 switching functions: one more than a mode can hold.
    struct TooManySwitches;
    impl Model for TooManySwitches {
        fn dim(&self) -> usize {
            1
        }
        fn n_switch(&self) -> usize {
            MAX_SWITCH + 1
        }
        fn rhs(&self, _t: f64, _x: &[f64], _mode: Mode, dx: &mut [f64]) {
            dx[0] = 1.0;
        }
        fn switching(&self, _t: f64, x: &[f64], g: &mut [f64]) {
            g.iter_mut().for_each(|g| *g = x[0]);
        }
    }

    #[test]
    fn more_switching_functions_than_a_mode_holds_are_refused() {
        let r = integrate(&TooManySwitches, 0.0, &mut [1.0], 1.0, &Dop853Options::new(&TooManySwitches, 1e-8), &mut NoObserver);
        let r4 = rk4::integrate(&TooManySwitches, 0.0, &mut [1.0], 1.0, &rk4::Rk4Options::new(0.1), &mut NoObserver);
        for r in [r, r4] {
            match r {
                Err(GearError::InvalidArgument(s)) => assert!(s.contains("65 switching functions") && s.contains("64"), "{s}"),
                other => panic!("expected InvalidArgument, got {other:?}"),
            }
        }
    }

    #[test]
    fn default_atol_follows_the_state_scale() {
        let m = gear(3e-5);
        let a = default_atol(&m, 1e-8);
        let mut s = [0.0; 16];
        m.state_scale(&mut s);
        for i in 0..16 {
            assert!((a[i] - 1e-8 * s[i]).abs() <= 1e-15 * a[i]);
        }
        assert_eq!(Dop853Options::new(&m, 1e-8).atol, a);
    }
}

#[cfg(test)]
mod rate_screen_tests {
    use super::*;
    use crate::integrate::NoObserver;
    use crate::models::{Gear8, Gear8Params};

    /// The gear model without its switching rates: screened by state sampling.
    struct Sampled(Gear8);
    impl Model for Sampled {
        fn dim(&self) -> usize {
            16
        }
        fn n_switch(&self) -> usize {
            2
        }
        fn rhs(&self, t: f64, x: &[f64], mode: Mode, dx: &mut [f64]) {
            self.0.rhs(t, x, mode, dx)
        }
        fn switching(&self, t: f64, x: &[f64], g: &mut [f64]) {
            self.0.switching(t, x, g)
        }
        fn contact_surface(&self, i: usize) -> usize {
            self.0.contact_surface(i)
        }
        fn time_phase(&self, t: f64) -> u32 {
            self.0.time_phase(t)
        }
        fn next_time_break(&self, t: f64) -> f64 {
            self.0.next_time_break(t)
        }
        fn state_scale(&self, s: &mut [f64]) {
            self.0.state_scale(s)
        }
    }

    #[test]
    fn rate_screening_finds_the_events_state_sampling_finds() {
        for er in [3e-5, 4.8e-5] {
            let mut p = Gear8Params::zhou2015();
            p.er = er;
            let m = Gear8::new(p).unwrap();
            let s = Sampled(m.clone());
            let t_end = 30.0 * m.mesh_period();
            let x0 = m.static_equilibrium().unwrap();
            let mut r = x0;
            let reference = integrate(&s, 0.0, &mut r, t_end, &Dop853Options::new(&s, 1e-12), &mut NoObserver).unwrap();
            assert!(reference.events > 10);
            let mut scale = [0.0; 16];
            m.state_scale(&mut scale);
            for rtol in [1e-5, 1e-6, 1e-9] {
                let (mut a, mut b) = (x0, x0);
                let sa = integrate(&m, 0.0, &mut a, t_end, &Dop853Options::new(&m, rtol), &mut NoObserver).unwrap();
                let sb = integrate(&s, 0.0, &mut b, t_end, &Dop853Options::new(&s, rtol), &mut NoObserver).unwrap();
                // the rate screen finds every event of the tight reference, state sampling
                // at loose tolerances may miss short separations
                assert_eq!(sa.events, reference.events, "er {er}, rtol {rtol}");
                assert!(sb.events <= reference.events);
                let d = (0..16).map(|i| ((a[i] - r[i]) / scale[i]).abs()).fold(0.0, f64::max);
                assert!(d < 1e3 * rtol, "er {er}, rtol {rtol}: error {d:e}");
            }
        }
    }

}

#[cfg(test)]
mod nonfinite_tests {
    use super::*;
    use crate::integrate::controller::MAX_NONFINITE_RETRIES;
    use crate::integrate::NoObserver;

    /// x' = -x, with a field that is NaN outside |x| <= 1.5: a too-large trial step
    /// leaves the domain at its stages, a smaller one does not.
    struct Bounded;
    impl Model for Bounded {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, x: &[f64], _mode: Mode, dx: &mut [f64]) {
            dx[0] = if x[0].abs() <= 1.5 { -x[0] } else { f64::NAN };
        }
    }

    /// A field that is NaN everywhere.
    struct Nan;
    impl Model for Nan {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, _x: &[f64], _mode: Mode, dx: &mut [f64]) {
            dx[0] = f64::NAN;
        }
    }

    #[test]
    fn a_non_finite_trial_step_is_retried_smaller() {
        let opts = Dop853Options { h0: Some(50.0), ..Dop853Options::new(&Bounded, 1e-10) };
        let mut x = [1.0];
        let st = integrate(&Bounded, 0.0, &mut x, 20.0, &opts, &mut NoObserver).unwrap();
        assert!(st.rejected >= 1, "{st:?}");
        assert!((x[0] - (-20.0f64).exp()).abs() < 1e-10 * 1.0, "x = {:e}", x[0]);
    }

    #[test]
    fn repeated_non_finite_trial_steps_are_a_non_finite_error() {
        // h0 = 1 and each retry at h / 10: the ninth trial (the eighth retry) ends at 1e-8 and fails
        let opts = Dop853Options { h0: Some(1.0), ..Dop853Options::new(&Nan, 1e-8) };
        let r = integrate(&Nan, 0.0, &mut [0.0], 1.0, &opts, &mut NoObserver);
        match r {
            Err(GearError::NonFinite { t, component: 0 }) => {
                let expected = 0.1f64.powi(MAX_NONFINITE_RETRIES as i32);
                assert!((t - expected).abs() < 1e-12 * expected, "t = {t:e}, expected {expected:e}");
            }
            other => panic!("expected NonFinite, got {other:?}"),
        }
    }
}
