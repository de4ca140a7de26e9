//! Classical fixed-step fourth-order Runge-Kutta, as in the seed paper.
//!
//! The force law is evaluated from the state at every stage (the plain
//! piecewise form of fixed-step codes): steps that straddle a contact change or
//! a stiffness switch lose accuracy there. This method is kept for
//! paper-faithful runs; `dop853` is the accurate one.

use super::{check_finite, check_stop, Interrupt, Observer, Stats, INTERRUPT_STRIDE};
use crate::error::{GearError, Result};
use crate::model::Model;

/// Options of a fixed-step run.
#[derive(Clone, Copy, Debug)]
pub struct Rk4Options {
    /// Step size (s).
    pub dt: f64,
    /// Output every `save_every` steps (the first and the last state are always output).
    pub save_every: u64,
}

/// Integrates `model` from `(t0, x0)` to `t_end` with steps of `dt` (the last one
/// shortened to land on `t_end`). Writes the final state into `x0`.
pub fn integrate<M: Model + ?Sized, O: Observer>(
    model: &M,
    t0: f64,
    x: &mut [f64],
    t_end: f64,
    opts: Rk4Options,
    obs: &mut O,
) -> Result<Stats> {
    integrate_with(model, t0, x, t_end, opts, &Interrupt::none(), obs)
}

/// As [`integrate`], checking `interrupt` (and a full observer) before the
/// first step and every [`INTERRUPT_STRIDE`] steps.
pub fn integrate_with<M: Model + ?Sized, O: Observer>(
    model: &M,
    t0: f64,
    x: &mut [f64],
    t_end: f64,
    opts: Rk4Options,
    interrupt: &Interrupt,
    obs: &mut O,
) -> Result<Stats> {
    let n = model.dim();
    if x.len() != n {
        return Err(GearError::InvalidArgument(format!("x0 has {} components, the model has {n}", x.len())));
    }
    if !(opts.dt > 0.0 && opts.dt.is_finite()) {
        return Err(GearError::InvalidArgument(format!("dt = {} must be finite and > 0", opts.dt)));
    }
    if !(t0.is_finite() && t_end.is_finite() && t_end >= t0) {
        return Err(GearError::InvalidArgument(format!("need finite t_end = {t_end} >= t0 = {t0}")));
    }
    let save_every = opts.save_every.max(1);
    check_finite(t0, x)?;
    let mut ws = vec![0.0; 5 * n];
    let (k1, rest) = ws.split_at_mut(n);
    let (k2, rest) = rest.split_at_mut(n);
    let (k3, rest) = rest.split_at_mut(n);
    let (k4, xs) = rest.split_at_mut(n);
    let mut stats = Stats::default();
    obs.observe(t0, x);
    // Number of steps: full steps of dt, then a shortened last one if needed.
    let span = t_end - t0;
    let mut nsteps = (span / opts.dt).floor() as u64;
    if t0 + nsteps as f64 * opts.dt < t_end * (1.0 - 1e-15) - 1e-300 && span - nsteps as f64 * opts.dt > 1e-9 * opts.dt {
        nsteps += 1;
    }
    let mut t = t0;
    for i in 1..=nsteps {
        if (i - 1) % INTERRUPT_STRIDE == 0 {
            check_stop(interrupt, obs, t)?;
        }
        let t_next = if i == nsteps { t_end } else { t0 + i as f64 * opts.dt };
        let h = t_next - t;
        let f = |tt: f64, xx: &[f64], out: &mut [f64]| model.rhs_plain(tt, xx, out);
        f(t, x, k1);
        for j in 0..n {
            xs[j] = x[j] + 0.5 * h * k1[j];
        }
        f(t + 0.5 * h, xs, k2);
        for j in 0..n {
            xs[j] = x[j] + 0.5 * h * k2[j];
        }
        f(t + 0.5 * h, xs, k3);
        for j in 0..n {
            xs[j] = x[j] + h * k3[j];
        }
        f(t_next, xs, k4);
        for j in 0..n {
            x[j] += h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
        }
        t = t_next;
        stats.steps += 1;
        stats.rhs_evals += 4;
        check_finite(t, x)?;
        if i % save_every == 0 || i == nsteps {
            obs.observe(t, x);
        }
    }
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{NoObserver, Recorder};
    use crate::model::Mode;

    /// x'' = -x: a smooth field with the exact solution (cos t, -sin t).
    struct Oscillator;
    impl Model for Oscillator {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, _t: f64, x: &[f64], _mode: Mode, dx: &mut [f64]) {
            dx[0] = x[1];
            dx[1] = -x[0];
        }
    }

    fn error(dt: f64, t_end: f64) -> f64 {
        let mut x = [1.0, 0.0];
        integrate(&Oscillator, 0.0, &mut x, t_end, Rk4Options { dt, save_every: 1 }, &mut NoObserver).unwrap();
        (x[0] - t_end.cos()).abs().max((x[1] + t_end.sin()).abs())
    }

    #[test]
    fn fourth_order_on_a_smooth_field() {
        let errs: Vec<f64> = [0.1, 0.05, 0.025].iter().map(|&dt| error(dt, 10.0)).collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            // measured 4.00 and 4.00
            assert!((order - 4.0).abs() < 0.05, "observed order {order} ({errs:?})");
        }
    }

    #[test]
    fn the_last_step_is_shortened_to_land_on_t_end() {
        let mut rec = Recorder::new(2);
        let mut x = [1.0, 0.0];
        // 1.05 / 0.1: ten full steps and a last one of 0.05
        let st = integrate(&Oscillator, 0.0, &mut x, 1.05, Rk4Options { dt: 0.1, save_every: 4 }, &mut rec).unwrap();
        assert_eq!(st.steps, 11);
        assert_eq!(st.rhs_evals, 44);
        assert_eq!(*rec.t.last().unwrap(), 1.05); // exactly t_end
        // outputs: t0, every 4th step, and the last state once
        assert_eq!(rec.t.len(), 4);
        assert!((rec.t[1] - 0.4).abs() < 1e-15 && (rec.t[2] - 0.8).abs() < 1e-15);
        assert_eq!(rec.last().unwrap(), &x[..]);
        // a span that is a whole number of steps up to round-off gets no extra sliver step
        let mut y = [1.0, 0.0];
        let st = integrate(&Oscillator, 0.0, &mut y, 0.3, Rk4Options { dt: 0.1, save_every: 1 }, &mut NoObserver).unwrap();
        assert_eq!(st.steps, 3); // 0.3 / 0.1 = 2.9999999999999996 in floating point
        // the shortened step is a true RK4 step: its error is that of the run
        assert!(error(0.1, 1.05) < 1e-5);
        // t_end = t0: nothing integrated, the start observed once
        let mut rec = Recorder::new(2);
        let st = integrate(&Oscillator, 2.0, &mut [1.0, 0.0], 2.0, Rk4Options { dt: 0.1, save_every: 1 }, &mut rec).unwrap();
        assert_eq!((st.steps, rec.t.clone()), (0, vec![2.0]));
    }

    struct Blowup; // x' = x^2 from 1: infinite at t = 1
    impl Model for Blowup {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, x: &[f64], _mode: Mode, dx: &mut [f64]) {
            dx[0] = x[0] * x[0];
        }
    }

    #[test]
    fn failures_and_bad_arguments() {
        let r = integrate(&Blowup, 0.0, &mut [1.0], 2.0, Rk4Options { dt: 0.01, save_every: 1 }, &mut NoObserver);
        match r {
            Err(GearError::NonFinite { t, component: 0 }) => assert!(t > 0.99 && t < 2.0, "t = {t}"),
            other => panic!("expected NonFinite, got {other:?}"),
        }
        let o = Rk4Options { dt: 0.1, save_every: 1 };
        let bad = [
            integrate(&Oscillator, 0.0, &mut [1.0], 1.0, o, &mut NoObserver),
            integrate(&Oscillator, 0.0, &mut [1.0, 0.0], 1.0, Rk4Options { dt: 0.0, save_every: 1 }, &mut NoObserver),
            integrate(&Oscillator, 0.0, &mut [1.0, 0.0], 1.0, Rk4Options { dt: f64::NAN, save_every: 1 }, &mut NoObserver),
            integrate(&Oscillator, 1.0, &mut [1.0, 0.0], 0.0, o, &mut NoObserver),
        ];
        for r in bad {
            assert!(matches!(r, Err(GearError::InvalidArgument(_))), "{r:?}");
        }
        let r = integrate(&Oscillator, 0.0, &mut [f64::NAN, 0.0], 1.0, o, &mut NoObserver);
        assert!(matches!(r, Err(GearError::NonFinite { t, component: 0 }) if t == 0.0), "{r:?}");
    }
}
