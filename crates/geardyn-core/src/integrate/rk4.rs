//! Classical fixed-step fourth-order Runge-Kutta, as in the seed paper.
//!
//! The force law is evaluated from the state at every stage (the plain
//! piecewise form of fixed-step codes): steps that straddle a contact change or
//! a stiffness switch lose accuracy there. This method is kept for
//! paper-faithful runs; `dop853` is the accurate one.

use super::{check_finite, Observer, Stats};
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
    let n = model.dim();
    if x.len() != n {
        return Err(GearError::InvalidArgument(format!("x0 has {} components, the model has {n}", x.len())));
    }
    if !(opts.dt > 0.0 && opts.dt.is_finite()) {
        return Err(GearError::InvalidArgument(format!("dt = {} must be finite and > 0", opts.dt)));
    }
    if !(t_end >= t0) {
        return Err(GearError::InvalidArgument(format!("t_end = {t_end} must be >= t0 = {t0}")));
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
