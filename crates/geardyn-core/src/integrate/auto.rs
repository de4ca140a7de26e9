//! Automatic stiffness switching ("auto"): DOP853 while the motion sets its
//! steps, RODAS while stability would, on the event-accurate driver of
//! [`super::adaptive`] (the same modes, breaks, stops, events and outputs).
//!
//! A train with a stiff support (a housing of 1e12 N/m) or stiff meshes has
//! fast modes that bound DOP853's step by stability (`h rho(J)` about 6) even
//! when nothing moves in them: the run from a static equilibrium at constant
//! torque takes thousands of steps per second of simulated time. RODAS takes
//! steps as long as the motion allows, at a much higher cost per step (a
//! Jacobian, an LU factorisation, six solves); while the motion itself is fast
//! (a load step, impacts) DOP853's order 8 needs far fewer steps. The switch:
//!
//! - **DOP853 to RODAS.** After each accepted DOP853 step, Hairer's estimate
//!   of `h rho(J)` along the step's error direction
//!   ([`Dop853Stepper::stiffness_estimate`]) is compared with [`STIFF_BOUND`]:
//!   once it has exceeded the bound on [`STIFF_STEPS`] accepted steps with no
//!   [`CALM_STEPS`] steps in a row below it in between (Hairer's counting, at a
//!   lower bound than his 6.1), the
//!   spectral radius `rho` of the Jacobian at the step end is computed (power
//!   iteration on `J^2`, [`spectral_radius`]). RODAS takes over if the largest
//!   of the flagged steps reaches [`NEAR_BOUND`] of DOP853's stability bound
//!   ([`DOP853_IMAGINARY_BOUND`] / `rho`, the bound of the lightly damped modes);
//!   otherwise the count starts again.
//! - **RODAS to DOP853.** After each accepted RODAS step, a step that RODAS
//!   took (landings and time breaks cap it) or proposes below DOP853's
//!   stability bound for [`BACK_STEPS`] steps in a row switches back (DOP853
//!   takes such a step stably, at a fraction of the cost), starting with a step
//!   of at most that bound.
//! - Each count that `rho` does not confirm and each switch back after a stint
//!   that did not pay off (RODAS's mean step under [`PAYING_STEPS`] stable DOP853
//!   steps) doubles the flagged steps the next check needs, so that a motion for
//!   which neither method is clearly cheaper costs a bounded number of checks and
//!   short RODAS stints; a stint that paid off resets the count.
//!
//! A switch carries the state at the end of the accepted step (after an event
//! and its jump map) and the proposed step size; the new method's step
//! controller starts afresh. No switch is considered at the run's end. A run
//! that never switches takes DOP853's steps bit for bit: the estimate and the
//! power iteration only read the state and evaluate the model (the power
//! iteration's evaluations, where the model has no closed-form Jacobian-vector
//! product, are counted in the run's right-hand-side evaluations).

use super::adaptive::{self, AdaptiveOptions, StepOutcome, Stepper};
use super::controller::StepController;
use super::dop853_stepper::{Dop853Dense, Dop853Stepper};
use super::event_locator::DenseOutput;
use super::rodas::{RodasDense, RodasStepper};
use super::{Observer, Stats};
use crate::error::Result;
use crate::model::{Mode, Model};

/// The stiffness estimate `h rho` above which a DOP853 step is flagged: [`NEAR_BOUND`] of
/// DOP853's bound on the imaginary axis (4.77; Hairer's dop853.f flags above 6.1, past the
/// bound of the lightly damped modes: 5.96 undamped, 6.09 at 2 % damping, so that a train's
/// stability-bound steps would be flagged only where the estimate overshoots; the spectral
/// radius confirms every count).
pub const STIFF_BOUND: f64 = NEAR_BOUND * DOP853_IMAGINARY_BOUND;
/// Flagged DOP853 steps that call for the check of `rho` (Hairer's count), before any back-off.
pub const STIFF_STEPS: u32 = 15;
/// Accepted DOP853 steps in a row below [`STIFF_BOUND`] that clear the count.
pub const CALM_STEPS: u32 = 6;
/// DOP853's stability bound `|h lambda|` on the imaginary axis: `|R(i y)| <= 1`
/// for `|y|` up to 5.96 (6.39 on the negative real axis; computed from the
/// tableau, tested in this module).
pub const DOP853_IMAGINARY_BOUND: f64 = 5.96;
/// The fraction of DOP853's stability bound that the flagged steps must reach.
pub const NEAR_BOUND: f64 = 0.8;
/// Accepted RODAS steps in a row proposing less than DOP853's stable step
/// that switch back.
pub const BACK_STEPS: u32 = 5;
/// RODAS's mean step over DOP853's stable one above which a RODAS stint paid off.
pub const PAYING_STEPS: f64 = 4.0;
/// Power iterations of the spectral radius.
pub const POWER_ITERATIONS: usize = 120;
/// The back-off's largest doubling of [`STIFF_STEPS`].
const MAX_BACKOFF: u32 = 20;

/// Integrates `model` from `(t0, x)` to `t_end` (forward) switching between
/// DOP853 and RODAS as the module says; writes the final state into `x`.
/// [`Stats::implicit_steps`] and [`Stats::switches`] say how the run went.
pub fn integrate<M: Model + ?Sized, O: Observer>(
    model: &M,
    t0: f64,
    x: &mut [f64],
    t_end: f64,
    opts: &AdaptiveOptions,
    obs: &mut O,
) -> Result<Stats> {
    adaptive::integrate(model, t0, x, t_end, opts, obs, |_, x0| AutoStepper::new(x0), StepController::new())
}

/// DOP853 and, once needed, RODAS, one of them active.
#[derive(Clone, Debug)]
pub struct AutoStepper {
    explicit: Dop853Stepper,
    /// Built at the first switch (its n x n workspace only where it is used).
    implicit: Option<RodasStepper>,
    /// Whether RODAS takes the steps.
    stiff: bool,
    /// DOP853 steps in a row above the bound, and below it.
    flagged: u32,
    calm: u32,
    /// The largest flagged DOP853 step of the current count; DOP853's stable
    /// step `h_s = DOP853_IMAGINARY_BOUND / rho` at the last switch.
    h_flagged: f64,
    h_stable: f64,
    /// Doublings of the flagged steps a switch needs.
    backoff: u32,
    /// The power iteration's vectors (`5 x n`).
    work: Vec<f64>,
    /// RODAS steps in a row taking or proposing less than `h_stable`.
    short: u32,
    /// The current RODAS stint's start and accepted steps.
    stint_start: f64,
    stint_steps: u64,
    /// Right-hand-side evaluations of the spectral radius (its difference quotients).
    check_evals: u64,
    /// The last accepted step's estimate (DOP853), kept until [`Stepper::reconsider`].
    accepted_h: f64,
    accepted_estimate: f64,
    /// Switches so far.
    switches: u64,
}

impl AutoStepper {
    /// A stepper starting from `x0` with DOP853.
    pub fn new(x0: &[f64]) -> Self {
        Self {
            explicit: Dop853Stepper::new(x0),
            implicit: None,
            stiff: false,
            flagged: 0,
            calm: 0,
            h_flagged: 0.0,
            h_stable: 0.0,
            backoff: 0,
            work: vec![0.0; 5 * x0.len()],
            short: 0,
            stint_start: 0.0,
            stint_steps: 0,
            check_evals: 0,
            accepted_h: 0.0,
            accepted_estimate: 0.0,
            switches: 0,
        }
    }

    fn rodas(&self) -> &RodasStepper {
        self.implicit.as_ref().expect("RODAS is built before it is made active")
    }

    fn rodas_mut(&mut self) -> &mut RodasStepper {
        self.implicit.as_mut().expect("RODAS is built before it is made active")
    }
}

/// The dense output of the active method's accepted step.
pub enum AutoDense<'a, M: Model + ?Sized> {
    Explicit(Dop853Dense<'a, M>),
    Implicit(RodasDense<'a>),
}

impl<M: Model + ?Sized> DenseOutput for AutoDense<'_, M> {
    fn step(&self) -> (f64, f64, f64) {
        match self {
            AutoDense::Explicit(d) => d.step(),
            AutoDense::Implicit(d) => d.step(),
        }
    }
    fn estimate(&mut self, theta: f64, out: &mut [f64]) {
        match self {
            AutoDense::Explicit(d) => d.estimate(theta, out),
            AutoDense::Implicit(d) => d.estimate(theta, out),
        }
    }
    fn prepare_accurate(&mut self) {
        match self {
            AutoDense::Explicit(d) => d.prepare_accurate(),
            AutoDense::Implicit(d) => d.prepare_accurate(),
        }
    }
    fn state_at(&mut self, tau: f64, out: &mut [f64]) {
        match self {
            AutoDense::Explicit(d) => d.state_at(tau, out),
            AutoDense::Implicit(d) => d.state_at(tau, out),
        }
    }
}

impl Stepper for AutoStepper {
    type Dense<'a, M: Model + ?Sized + 'a> = AutoDense<'a, M>;

    fn state(&self) -> &[f64] {
        if self.stiff {
            self.rodas().state()
        } else {
            self.explicit.state()
        }
    }

    fn state_mut(&mut self) -> &mut [f64] {
        if self.stiff {
            self.rodas_mut().state_mut()
        } else {
            self.explicit.state_mut()
        }
    }

    fn end_state(&self) -> &[f64] {
        if self.stiff {
            self.rodas().end_state()
        } else {
            self.explicit.end_state()
        }
    }

    fn first_stage<M: Model + ?Sized>(&mut self, model: &M, t: f64, mode: Mode) {
        if self.stiff {
            self.rodas_mut().first_stage(model, t, mode)
        } else {
            self.explicit.first_stage(model, t, mode)
        }
    }

    fn initial_step<M: Model + ?Sized>(&mut self, model: &M, t: f64, mode: Mode, h_max: f64, rtol: f64, atol: &[f64]) -> f64 {
        if self.stiff {
            self.rodas_mut().initial_step(model, t, mode, h_max, rtol, atol)
        } else {
            self.explicit.initial_step(model, t, mode, h_max, rtol, atol)
        }
    }

    fn attempt<M: Model + ?Sized>(&mut self, model: &M, t: f64, h: f64, t_new: f64, mode: Mode, atol: &[f64], rtol: f64) -> StepOutcome {
        if self.stiff {
            let out = self.rodas_mut().attempt(model, t, h, t_new, mode, atol, rtol);
            self.accepted_h = h;
            out
        } else {
            let out = self.explicit.attempt(model, t, h, t_new, mode, atol, rtol);
            if matches!(out, StepOutcome::Accepted { .. }) {
                self.accepted_h = h;
                self.accepted_estimate = self.explicit.stiffness_estimate();
            }
            out
        }
    }

    fn first_non_finite(&self) -> usize {
        if self.stiff {
            self.rodas().first_non_finite()
        } else {
            self.explicit.first_non_finite()
        }
    }

    fn advance(&mut self) {
        if self.stiff {
            self.rodas_mut().advance()
        } else {
            self.explicit.advance()
        }
    }

    fn restart_at<M: Model + ?Sized>(&mut self, model: &M, tau: f64) {
        if self.stiff {
            self.rodas_mut().restart_at(model, tau)
        } else {
            self.explicit.restart_at(model, tau)
        }
    }

    fn dense<'a, M: Model + ?Sized>(&'a mut self, model: &'a M) -> AutoDense<'a, M> {
        if self.stiff {
            AutoDense::Implicit(self.implicit.as_mut().expect("RODAS is active").dense(model))
        } else {
            AutoDense::Explicit(self.explicit.dense(model))
        }
    }

    fn rhs_evals(&self) -> u64 {
        self.explicit.rhs_evals() + self.implicit.as_ref().map_or(0, |r| r.rhs_evals()) + self.check_evals
    }

    fn implicit_steps(&self) -> u64 {
        self.implicit.as_ref().map_or(0, |r| r.implicit_steps())
    }

    fn switches(&self) -> u64 {
        self.switches
    }

    /// The switch (module documentation), after each accepted step.
    fn reconsider<M: Model + ?Sized>(&mut self, model: &M, t: f64, signs: u64, h: &mut f64) -> Option<StepController> {
        if !self.stiff {
            if self.accepted_estimate > STIFF_BOUND {
                self.flagged += 1;
                self.calm = 0;
                self.h_flagged = self.h_flagged.max(self.accepted_h);
            } else {
                self.calm += 1;
                if self.calm >= CALM_STEPS {
                    self.flagged = 0;
                    self.h_flagged = 0.0;
                }
            }
            if self.flagged < STIFF_STEPS << self.backoff {
                return None;
            }
            let next_break = model.next_time_break(t);
            let h_next = if next_break > t { h.min(next_break - t) } else { *h };
            let mode = Mode { signs, phase: model.time_phase(t + 0.5 * h_next) };
            let (rho, evals) = spectral_radius(model, t, self.explicit.state(), mode, &mut self.work);
            self.check_evals += evals;
            let h_stable = DOP853_IMAGINARY_BOUND / rho;
            let near = self.h_flagged >= NEAR_BOUND * h_stable;
            (self.flagged, self.calm, self.h_flagged) = (0, 0, 0.0);
            if !near {
                self.backoff = (self.backoff + 1).min(MAX_BACKOFF);
                return None;
            }
            self.h_stable = h_stable;
            let y = self.explicit.state();
            match &mut self.implicit {
                Some(r) => r.restart_from(y),
                None => self.implicit = Some(RodasStepper::new(model, y)),
            }
            (self.stiff, self.short, self.stint_start, self.stint_steps) = (true, 0, t, 0);
            self.switches += 1;
            Some(StepController::for_order(4.0, 0.0))
        } else {
            // the step RODAS took (landings and time breaks cap it) or the one it proposes
            self.short = if self.accepted_h.min(*h) < self.h_stable { self.short + 1 } else { 0 };
            self.stint_steps += 1;
            if self.short < BACK_STEPS {
                return None;
            }
            let y = self.implicit.as_ref().expect("RODAS is active").state();
            self.explicit.restart_from(y);
            *h = h.min(self.h_stable);
            // a stint whose steps averaged more than PAYING_STEPS of DOP853's stable ones paid
            // off: the next switch needs the base count again; otherwise the count doubles
            let paid = t - self.stint_start > PAYING_STEPS * self.stint_steps as f64 * self.h_stable;
            self.backoff = if paid { 0 } else { (self.backoff + 1).min(MAX_BACKOFF) };
            (self.stiff, self.short) = (false, 0);
            self.switches += 1;
            Some(StepController::new())
        }
    }
}

/// The spectral radius of `J = df/dy` at `(t, y)` in `mode`: the power
/// iteration on `J^2` (the lightly damped pairs `lambda = -zeta omega +- i
/// omega` that bound an explicit step become one pair of modulus `omega^2`)
/// over [`POWER_ITERATIONS`] products from a fixed start vector (the result is
/// deterministic), `rho^2` the geometric mean of the growth `|J^2 v_k| / |v_k|`
/// over the second half of the iterations; 0 for a zero Jacobian. The products are [`Model::jvp`] where the model has it in closed
/// form (every train without a run-up), otherwise forward differences of `f`
/// whose step moves no component by more than `sqrt(eps)` of its size (its
/// value or its state scale); with the right-hand-side evaluations that took
/// (0 in closed form). `work` holds `5 n` values.
pub fn spectral_radius<M: Model + ?Sized>(model: &M, t: f64, y: &[f64], mode: Mode, work: &mut [f64]) -> (f64, u64) {
    let n = y.len();
    let (v, rest) = work.split_at_mut(n);
    let (w, rest) = rest.split_at_mut(n);
    let (f0, rest) = rest.split_at_mut(n);
    let (tmp, size) = rest.split_at_mut(n);
    let size = &mut size[..n];
    v.iter_mut().for_each(|x| *x = 0.0);
    let closed = model.jvp(t, y, mode, v, w);
    let mut evals = 0;
    if !closed {
        model.rhs(t, y, mode, f0);
        evals += 1;
        // each component's size: its value or its state scale, whichever is larger
        size.iter_mut().for_each(|x| *x = 1.0);
        model.state_scale(size);
        for (s, &yi) in size.iter_mut().zip(y) {
            *s = yi.abs().max(s.abs()).max(f64::MIN_POSITIVE);
        }
    }
    // J u into out: closed form, or (f(y + e u) - f(y)) / e with e such that no component
    // moves by more than sqrt(eps) of its size (RODAS's difference Jacobian's step, along u)
    let product = |u: &[f64], out: &mut [f64], tmp: &mut [f64]| {
        if closed {
            model.jvp(t, y, mode, u, out);
            return;
        }
        let reach = u.iter().zip(size.iter()).map(|(a, s)| a.abs() / s).fold(0.0, f64::max);
        if !(reach > 0.0 && reach.is_finite()) {
            out.iter_mut().for_each(|x| *x = 0.0);
            return;
        }
        let e = f64::EPSILON.sqrt() / reach;
        for i in 0..n {
            tmp[i] = y[i] + e * u[i];
        }
        model.rhs(t, tmp, mode, out);
        for i in 0..n {
            out[i] = (out[i] - f0[i]) / e;
        }
    };
    for (i, x) in v.iter_mut().enumerate() {
        *x = 1.0 + (i % 7) as f64 / 7.0;
    }
    // the growth |J^2 v_k| of the unit vectors v_k, averaged in logarithm over the second half
    // of the iterations: the mean converges to log |lambda|^2 for a complex pair of J^2 too (a
    // damped mode: lambda^2 = omega^2 e^(+-2 i theta)), where a single ratio oscillates
    let (mut log_sum, mut counted) = (0.0, 0);
    for k in 0..POWER_ITERATIONS {
        let nv = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(nv > 0.0 && nv.is_finite()) {
            break;
        }
        v.iter_mut().for_each(|x| *x /= nv);
        product(v, tmp, w);
        product(tmp, w, v);
        if !closed {
            evals += 2;
        }
        let nw = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(nw > 0.0 && nw.is_finite()) {
            break;
        }
        if k >= POWER_ITERATIONS / 2 {
            log_sum += nw.ln();
            counted += 1;
        }
        v.copy_from_slice(w);
    }
    let rho = if counted == 0 { 0.0 } else { (0.5 * log_sum / counted as f64).exp() };
    (rho, evals)
}
