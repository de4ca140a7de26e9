//! RODAS: an adaptive, linearly implicit (Rosenbrock) method of order 4(3),
//! stiffly accurate and L-stable, with a dense output of order 3 (Hairer &
//! Wanner, Solving ODEs II, Sec. VI.4; coefficients in
//! [`super::rodas_tableau`]), on the event-accurate driver of
//! [`super::adaptive`] (the same modes, time breaks, stops, state events and
//! outputs as DOP853).
//!
//! For stiff trains: a housing or a bearing of 1e12 N/m, a stiff mesh, a
//! rigid-body-like support, whose fast modes bound an explicit method's step
//! by stability (h |lambda| below about 6 for DOP853) however smooth the motion
//! is. RODAS's step follows the accuracy of the motion alone.
//!
//! Each step from `(t, y)` in the frozen mode: the Jacobian `J = df/dy` (by
//! [`Model::jvp`] column by column where the model has it in closed form,
//! otherwise by forward differences of `f`) and `df/dt` (a one-sided
//! second-order difference over `t, t + d, t + 2 d`, `d = eps^(1/3) h`, within
//! the mode and inside the step), both kept for a retried step from the same
//! state; the LU factorisation of `I / (h gamma) - J` (partial pivoting);
//! six stages, each one right-hand side and one solve; the error estimate is
//! the last stage (RMS norm of `u_6 / (atol + rtol max(|y|, |y_new|))`).
//! Step control: the classical controller with exponent 1/4 (Hairer's safety
//! and growth limits). Cost per step: one Jacobian (n closed-form products, or
//! n evaluations by differences), two evaluations for `df/dt`, one `n^3 / 3`
//! factorisation, six stage evaluations (the first `f(t, y)`) and six solves; no
//! allocation.

use super::adaptive::{self, AdaptiveOptions, StepOutcome, Stepper};
use super::controller::StepController;
use super::event_locator::DenseOutput;
use super::rodas_tableau::{A, C, CC, D, GAMMA, H, STAGES};
use super::{Observer, Stats};
use crate::analysis::dense::Lu;
use crate::error::Result;
use crate::model::{Mode, Model};

/// Integrates `model` from `(t0, x)` to `t_end` (forward) with RODAS; writes
/// the final state into `x` (on an error: the state reached). The options are
/// DOP853's ([`AdaptiveOptions`]: tolerances, stops, outputs, events, limits);
/// see [`super::adaptive`] for what the observer receives.
pub fn integrate<M: Model + ?Sized, O: Observer>(
    model: &M,
    t0: f64,
    x: &mut [f64],
    t_end: f64,
    opts: &AdaptiveOptions,
    obs: &mut O,
) -> Result<Stats> {
    adaptive::integrate(model, t0, x, t_end, opts, obs, RodasStepper::new, StepController::for_order(4.0, 0.0))
}

/// The RODAS stepper: the current state, the Jacobian and the stages of the
/// last trial step, and its dense output (workspace allocated once).
#[derive(Clone, Debug)]
pub struct RodasStepper {
    n: usize,
    /// State at the start of the step.
    y: Vec<f64>,
    /// State at the end of the last trial step.
    y_new: Vec<f64>,
    /// `f(t, y)` in `f0_mode`, if that is set.
    f0: Vec<f64>,
    f0_mode: Option<Mode>,
    /// Stages `u_i`, `STAGES x n`.
    u: Vec<f64>,
    /// Stage argument and right-hand side.
    arg: Vec<f64>,
    rhs: Vec<f64>,
    /// `df/dt` at `(t, y)`.
    ft: Vec<f64>,
    /// `J = df/dy` at `(t, y)`, row-major, for `jac_mode` (None: not computed).
    jac: Vec<f64>,
    jac_mode: Option<Mode>,
    /// `I / (h gamma) - J` and its factorisation.
    e: Vec<f64>,
    lu: Lu,
    /// The dense output's combinations `q1`, `q2`, `2 x n`.
    cont: Vec<f64>,
    /// The model's state scale (difference steps of the Jacobian).
    scale: Vec<f64>,
    /// The last trial step: start, size, end (as landed on).
    t: f64,
    h: f64,
    t_new: f64,
    /// Right-hand-side evaluations so far (the difference Jacobians' included).
    pub rhs_evals: u64,
    /// Jacobians formed so far.
    pub jacobians: u64,
    /// Accepted steps so far.
    pub accepted: u64,
}

impl RodasStepper {
    /// A stepper for `model` starting from `x0` (allocates the workspace once).
    pub fn new<M: Model + ?Sized>(model: &M, x0: &[f64]) -> Self {
        let n = x0.len();
        let mut scale = vec![1.0; n];
        model.state_scale(&mut scale);
        Self {
            n,
            y: x0.to_vec(),
            y_new: vec![0.0; n],
            f0: vec![0.0; n],
            f0_mode: None,
            u: vec![0.0; STAGES * n],
            arg: vec![0.0; n],
            rhs: vec![0.0; n],
            ft: vec![0.0; n],
            jac: vec![0.0; n * n],
            jac_mode: None,
            e: vec![0.0; n * n],
            lu: Lu::with_size(n),
            cont: vec![0.0; 2 * n],
            scale,
            t: 0.0,
            h: 0.0,
            t_new: 0.0,
            rhs_evals: 0,
            jacobians: 0,
            accepted: 0,
        }
    }

    /// Starts the next step from `y` (another method's state): nothing computed before is kept.
    pub fn restart_from(&mut self, y: &[f64]) {
        self.y.copy_from_slice(y);
        self.f0_mode = None;
        self.jac_mode = None;
    }

    /// `J` and `df/dt` at `(t, y)` in `mode` (with `f0` current).
    fn jacobian<M: Model + ?Sized>(&mut self, model: &M, t: f64, h: f64, mode: Mode) {
        let n = self.n;
        self.jacobians += 1;
        let (y, f0) = (&self.y, &self.f0);
        let (jac, v, col) = (&mut self.jac, &mut self.arg, &mut self.rhs);
        v.iter_mut().for_each(|x| *x = 0.0);
        let mut closed = true;
        for j in 0..n {
            v[j] = 1.0;
            closed = model.jvp(t, y, mode, v, col);
            v[j] = 0.0;
            if !closed {
                break;
            }
            for i in 0..n {
                jac[i * n + j] = col[i];
            }
        }
        if !closed {
            // forward differences on the state scale
            v.copy_from_slice(y);
            for j in 0..n {
                let d = f64::EPSILON.sqrt() * y[j].abs().max(self.scale[j].abs()).max(1e-300);
                v[j] = y[j] + d;
                let dj = v[j] - y[j];
                model.rhs(t, v, mode, col);
                v[j] = y[j];
                for i in 0..n {
                    jac[i * n + j] = (col[i] - f0[i]) / dj;
                }
            }
            self.rhs_evals += n as u64;
        }
        // df/dt by a one-sided second-order difference over (t, t + 2d) inside the step (never
        // across the break a step may start on: a torque series' sample, a ramp's end), backward
        // at the end of the model's span; d at least 64 ulps of t (never a zero spacing)
        let d = (f64::EPSILON.cbrt() * h.abs()).max(64.0 * f64::EPSILON * t.abs()).max(1e-300);
        let d = if t + 2.0 * d > model.time_span().1 { -d } else { d };
        let (a, b) = ((t + d) - t, (t + 2.0 * d) - t);
        let (fa, fb) = (&mut self.arg, &mut self.rhs);
        model.rhs(t + a, y, mode, fa);
        model.rhs(t + b, y, mode, fb);
        self.rhs_evals += 2;
        // the derivative at t of the parabola through (0, f0), (a, fa), (b, fb), on the
        // differences (exactly 0 where f does not depend on t)
        let (wa, wb) = (b / (a * (b - a)), -a / (b * (b - a)));
        for i in 0..n {
            self.ft[i] = wa * (fa[i] - f0[i]) + wb * (fb[i] - f0[i]);
        }
        self.jac_mode = Some(mode);
    }

    /// Stages and `y_new` of the step of size `h`; the scaled error, or NaN
    /// when `I / (h gamma) - J` is singular.
    fn trial<M: Model + ?Sized>(&mut self, model: &M, t: f64, h: f64, mode: Mode, atol: &[f64], rtol: f64) -> f64 {
        let n = self.n;
        let diag = 1.0 / (h * GAMMA);
        for (e, &j) in self.e.iter_mut().zip(&self.jac) {
            *e = -j;
        }
        for i in 0..n {
            self.e[i * n + i] += diag;
        }
        if !self.lu.factor(&self.e) {
            return f64::NAN;
        }
        let inv_h = 1.0 / h;
        for s in 0..STAGES {
            let (done, rest) = self.u.split_at_mut(s * n);
            if s == 0 {
                self.rhs.copy_from_slice(&self.f0);
            } else {
                // stages 4 and 5 share their first terms (A[5] = A[4] + e_4)
                if s == 5 {
                    for (a, &u4) in self.arg.iter_mut().zip(&done[4 * n..5 * n]) {
                        *a += u4;
                    }
                } else {
                    self.arg.copy_from_slice(&self.y);
                    for (j, uj) in done.chunks_exact(n).enumerate() {
                        let a = A[s][j];
                        for (x, &u) in self.arg.iter_mut().zip(uj) {
                            *x += a * u;
                        }
                    }
                }
                model.rhs(t + C[s] * h, &self.arg, mode, &mut self.rhs);
                self.rhs_evals += 1;
                for (j, uj) in done.chunks_exact(n).enumerate() {
                    let c = CC[s][j] * inv_h;
                    for (r, &u) in self.rhs.iter_mut().zip(uj) {
                        *r += c * u;
                    }
                }
            }
            if D[s] != 0.0 {
                let d = D[s] * h;
                for (r, &f) in self.rhs.iter_mut().zip(&self.ft) {
                    *r += d * f;
                }
            }
            self.lu.solve_into(&self.rhs, &mut rest[..n]);
        }
        let u5 = &self.u[5 * n..6 * n];
        let mut err = 0.0;
        for i in 0..n {
            self.y_new[i] = self.arg[i] + u5[i];
            let sk = atol[i] + rtol * self.y[i].abs().max(self.y_new[i].abs());
            err += (u5[i] / sk).powi(2);
        }
        (err / n as f64).sqrt()
    }

    /// The dense output's combinations of the accepted step.
    fn dense_coefficients(&mut self) {
        let n = self.n;
        let (q1, q2) = self.cont.split_at_mut(n);
        q1.iter_mut().for_each(|x| *x = 0.0);
        q2.iter_mut().for_each(|x| *x = 0.0);
        for (s, us) in self.u.chunks_exact(n).enumerate() {
            let (h1, h2) = (H[0][s], H[1][s]);
            if h1 == 0.0 && h2 == 0.0 {
                continue;
            }
            for i in 0..n {
                q1[i] += h1 * us[i];
                q2[i] += h2 * us[i];
            }
        }
    }

    /// The dense output at `theta` of the accepted step.
    fn dense_eval(&self, theta: f64, out: &mut [f64]) {
        let n = self.n;
        let th1 = 1.0 - theta;
        let (q1, q2) = self.cont.split_at(n);
        for ((((o, &y), &yn), &a), &b) in out[..n].iter_mut().zip(&self.y[..n]).zip(&self.y_new[..n]).zip(q1).zip(&q2[..n]) {
            *o = th1 * y + theta * (yn + th1 * (a + theta * b));
        }
    }
}

impl Stepper for RodasStepper {
    type Dense<'a, M: Model + ?Sized + 'a> = RodasDense<'a>;

    fn state(&self) -> &[f64] {
        &self.y
    }

    fn state_mut(&mut self) -> &mut [f64] {
        // the state may change (a jump map): nothing computed at it stays
        self.f0_mode = None;
        self.jac_mode = None;
        &mut self.y
    }

    fn end_state(&self) -> &[f64] {
        &self.y_new
    }

    fn first_stage<M: Model + ?Sized>(&mut self, model: &M, t: f64, mode: Mode) {
        if self.f0_mode != Some(mode) {
            model.rhs(t, &self.y, mode, &mut self.f0);
            self.rhs_evals += 1;
            self.f0_mode = Some(mode);
            self.jac_mode = None;
        }
    }

    /// Hairer's initial step guess for order 4 (`hinit`, RMS norms), one
    /// evaluation.
    fn initial_step<M: Model + ?Sized>(&mut self, model: &M, t: f64, mode: Mode, h_max: f64, rtol: f64, atol: &[f64]) -> f64 {
        self.rhs_evals += 1;
        adaptive::initial_step(model, t, mode, h_max, rtol, atol, 4.0, &self.y, &self.f0, &mut self.arg, &mut self.rhs)
    }

    fn attempt<M: Model + ?Sized>(&mut self, model: &M, t: f64, h: f64, t_new: f64, mode: Mode, atol: &[f64], rtol: f64) -> StepOutcome {
        self.first_stage(model, t, mode);
        if self.jac_mode != Some(mode) || self.t != t {
            self.t = t;
            self.jacobian(model, t, h, mode);
        }
        (self.h, self.t_new) = (h, t_new);
        let err = self.trial(model, t, h, mode, atol, rtol);
        if !err.is_finite() {
            return StepOutcome::NonFinite;
        }
        if err > 1.0 {
            return StepOutcome::Rejected { err };
        }
        self.dense_coefficients();
        self.accepted += 1;
        StepOutcome::Accepted { err }
    }

    fn first_non_finite(&self) -> usize {
        self.y_new.iter().position(|v| !v.is_finite()).unwrap_or(0)
    }

    fn advance(&mut self) {
        std::mem::swap(&mut self.y, &mut self.y_new);
        self.f0_mode = None;
        self.jac_mode = None;
    }

    fn restart_at<M: Model + ?Sized>(&mut self, _model: &M, tau: f64) {
        if tau == self.t_new {
            self.y.copy_from_slice(&self.y_new);
        } else {
            let mut out = std::mem::take(&mut self.arg);
            self.dense_eval((tau - self.t) / self.h, &mut out);
            self.y.copy_from_slice(&out);
            self.arg = out;
        }
        self.f0_mode = None;
        self.jac_mode = None;
    }

    fn dense<'a, M: Model + ?Sized>(&'a mut self, _model: &'a M) -> RodasDense<'a> {
        RodasDense { s: self }
    }

    fn rhs_evals(&self) -> u64 {
        self.rhs_evals
    }

    fn implicit_steps(&self) -> u64 {
        self.accepted
    }
}

/// The dense output of the stepper's accepted step (order 3, no evaluation).
pub struct RodasDense<'a> {
    s: &'a mut RodasStepper,
}

impl DenseOutput for RodasDense<'_> {
    fn step(&self) -> (f64, f64, f64) {
        (self.s.t, self.s.h, self.s.t_new)
    }

    /// The dense output itself (it costs no evaluation).
    fn estimate(&mut self, theta: f64, out: &mut [f64]) {
        self.s.dense_eval(theta, out);
    }

    fn prepare_accurate(&mut self) {}

    /// The dense output at `tau`; the step-end state itself at `t_new`.
    fn state_at(&mut self, tau: f64, out: &mut [f64]) {
        if tau == self.s.t_new {
            out.copy_from_slice(&self.s.y_new);
        } else {
            self.s.dense_eval((tau - self.s.t) / self.s.h, out);
        }
    }
}
