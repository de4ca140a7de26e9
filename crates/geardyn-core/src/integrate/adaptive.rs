//! The adaptive, event-accurate driver shared by DOP853 ([`super::dop853`])
//! and RODAS ([`super::rodas`]): the targets of the steps, their control, the
//! state events, the outputs and the restarts at events, around a [`Stepper`]
//! that attempts one step at a time and owns its dense output.
//!
//! # Modes, time breaks and stops
//! The [`Mode`] is frozen over each step: its sign pattern is the *tracked*
//! signs of the switching functions (a `u64` bitset, never re-read from a state
//! that lies on a switching surface; at most [`crate::model::MAX_SWITCH`] functions), and the
//! time phase is
//! `model.time_phase(t + h / 2)`, which is right because no step crosses a
//! time break: steps are shortened to land exactly on the next of
//! `model.next_time_break(t)`, the next entry of [`AdaptiveOptions::stops`] and
//! `t_end` (when `t + 1.01 h` reaches it). Output times
//! ([`AdaptiveOptions::t_eval`]) never cut steps: they are produced from the
//! dense output, so the step sequence (and the final state, bit for bit) does
//! not depend on them.
//!
//! # State events
//! With [`AdaptiveOptions::events`] and `model.n_switch() > 0`, after each accepted
//! step the switching functions are evaluated at the step end and, to catch a
//! double crossing inside the step, screened with the Hermite model of each
//! `g` from its rates (models with [`Model::switching_rates`]) or at
//! `interior_samples` interior points of the stepper's cheap estimate (DOP853: the cubic
//! Hermite interpolant, no extra stage). Only a suspect step gets the accurate
//! dense output (DOP853: its 7th-order polynomial): the
//! sign change is bracketed again on it and the first crossing located with an
//! Illinois root finder to a bracket of 1-2 ulps in time. The state is set to
//! the dense output at the event time t* taken on the *new* side of the surface
//! (so `g_i(t*, x*)` is at round-off and its classification agrees with the
//! flipped sign), the tracked sign is flipped (as is that of any other switching
//! function found on its new side at t*), the event is counted and reported
//! to [`Observer::on_event`] (after [`Model::apply_event`]), the stepper's stage at
//! the step start is discarded (DOP853's first-same-as-last stage) and the integration restarts at t* with the new mode and
//! the step size of the step just accepted.
//!
//! A step that starts at an event of `g_i` and is shorter than 16 ulps of `t`
//! (a landing on a stop right after an event) cannot move the state off the
//! surface; a sign change of `g_i` at its end is a round-off artifact and is
//! ignored. Every other located crossing is processed, including an immediate
//! re-crossing (grazing); runaway sequences are reported as
//! [`GearError::Chattering`] when more than `chatter_events` events on one
//! contact surface ([`Model::contact_surface`], one monitor per surface) fall
//! within `chatter_window`.
//!
//! Without `events`, the signs are re-read at every step end (the mode changes
//! at step ends, without location: first order at contact changes); such
//! changes are still counted and reported to [`Observer::on_event`] with the
//! step-end state.
//!
//! # Output
//! The observer receives `(t0, x0)` first. Then, if `t_eval` is empty, the state
//! at every accepted step end (including steps ending at events and stops);
//! otherwise the dense-output state at each `t_eval` point in `(t0, t_end]`.
//! At every stop `stops[k]` in `(t0, t_end]` it also receives
//! [`Observer::on_stop`]`(k, t, x)` with the exact state of the landing step, and
//! at every state event [`Observer::on_event`]. `t_end` is always observed last,
//! exactly once.

// Negated comparisons are deliberate: they reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::controller::StepController;
use super::event_locator::{DenseOutput, EventLocator};
use super::events::ChatterMonitor;
use super::{check_finite, check_stop, check_switch_limit, Interrupt, Observer, Stats, INTERRUPT_STRIDE};
use crate::error::{GearError, Result};
use crate::model::{Mode, Model};

/// Options of an adaptive run (DOP853 or RODAS).
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptiveOptions {
    /// Relative tolerance (scalar).
    pub rtol: f64,
    /// Absolute tolerance per component (`len == dim`, each > 0). Empty:
    /// [`default_atol`]`(model, rtol)`.
    pub atol: Vec<f64>,
    /// Initial step; `None`: Hairer's initial step guess.
    pub h0: Option<f64>,
    /// Largest step.
    pub h_max: f64,
    /// Largest number of step attempts (accepted + rejected) before
    /// [`GearError::TooManySteps`].
    pub max_steps: u64,
    /// Sorted output times, produced from the dense output (they never cut
    /// steps). Points outside `(t0, t_end]` are ignored. Empty: natural output.
    pub t_eval: Vec<f64>,
    /// Sorted times the integrator lands on exactly (steps are cut there);
    /// [`Observer::on_stop`] is called at each of them in `(t0, t_end]`.
    pub stops: Vec<f64>,
    /// Locate the sign changes of the switching functions (state events).
    pub events: bool,
    /// Chattering: more than this many events on one contact surface within
    /// `chatter_window` is an error (0 disables the check).
    pub chatter_events: u64,
    /// Time window of the chattering check (model time units).
    pub chatter_window: f64,
    /// Interior points per step at which the switching functions are checked
    /// (on the stepper's cheap estimate: DOP853's cubic Hermite interpolant,
    /// RODAS's dense output) to catch double crossings.
    pub interior_samples: u32,
    /// Checked before the first step and every [`INTERRUPT_STRIDE`] step
    /// attempts: a request stops the run with [`GearError::Interrupted`].
    pub interrupt: Interrupt,
}

impl Default for AdaptiveOptions {
    /// rtol 1e-9, atol from the model scales, Hairer's initial step, no step
    /// limit, 10^7 steps, natural output, events on, chattering = more than 64
    /// events within 1e-9 time units, 3 interior event samples.
    fn default() -> Self {
        Self {
            rtol: 1e-9,
            atol: Vec::new(),
            h0: None,
            h_max: f64::INFINITY,
            max_steps: 10_000_000,
            t_eval: Vec::new(),
            stops: Vec::new(),
            events: true,
            chatter_events: 64,
            chatter_window: 1e-9,
            interior_samples: 3,
            interrupt: Interrupt::none(),
        }
    }
}

impl AdaptiveOptions {
    /// Defaults with `rtol` and `atol = default_atol(model, rtol)`.
    pub fn new<M: Model + ?Sized>(model: &M, rtol: f64) -> Self {
        Self { rtol, atol: default_atol(model, rtol), ..Self::default() }
    }
}

/// Default absolute tolerances: `atol[i] = rtol * scale[i]` with `scale` from
/// [`Model::state_scale`].
///
/// With the mixed error weight `atol_i + rtol |y_i|`, this asks for a relative
/// accuracy `rtol` with respect to `max(|y_i|, scale_i)`: components that pass
/// through zero (velocities, oscillating displacements) are measured against
/// their natural size instead of an arbitrary absolute number.
pub fn default_atol<M: Model + ?Sized>(model: &M, rtol: f64) -> Vec<f64> {
    let mut scale = vec![1.0; model.dim()];
    model.state_scale(&mut scale);
    scale.iter().map(|s| (rtol * s.abs()).max(f64::MIN_POSITIVE)).collect()
}


/// One step at a time of an adaptive method, with the dense output of the
/// step just accepted: what the driver needs of DOP853 or RODAS.
pub trait Stepper {
    /// The dense output of the accepted step (may evaluate the model).
    type Dense<'a, M: Model + ?Sized + 'a>: DenseOutput
    where
        Self: 'a;
    /// The state at the start of the next step.
    fn state(&self) -> &[f64];
    /// The state at the start of the next step, to change at an event (jump maps).
    fn state_mut(&mut self) -> &mut [f64];
    /// The end state of the last trial step.
    fn end_state(&self) -> &[f64];
    /// Makes the stepper's stage at the step start hold `f(t, y)` in `mode`.
    fn first_stage<M: Model + ?Sized>(&mut self, model: &M, t: f64, mode: Mode);
    /// An initial step from `(t, y)` in `mode`, after [`Stepper::first_stage`].
    fn initial_step<M: Model + ?Sized>(&mut self, model: &M, t: f64, mode: Mode, h_max: f64, rtol: f64, atol: &[f64]) -> f64;
    /// Attempts the step from `(t, y)` of size `h` ending at `t_new` in `mode`.
    #[allow(clippy::too_many_arguments)]
    fn attempt<M: Model + ?Sized>(&mut self, model: &M, t: f64, h: f64, t_new: f64, mode: Mode, atol: &[f64], rtol: f64) -> StepOutcome;
    /// Index of the first non-finite component of the last trial's end state (0 if none).
    fn first_non_finite(&self) -> usize;
    /// Moves to the end of the accepted step.
    fn advance(&mut self);
    /// Restarts from the accurate dense-output state at `tau` of the accepted
    /// step (an event): the stage at the step start is discarded.
    fn restart_at<M: Model + ?Sized>(&mut self, model: &M, tau: f64);
    /// The dense output of the accepted step.
    fn dense<'a, M: Model + ?Sized>(&'a mut self, model: &'a M) -> Self::Dense<'a, M>;
    /// Right-hand-side evaluations so far.
    fn rhs_evals(&self) -> u64;
    /// Accepted steps of an implicit method so far (RODAS; 0 for DOP853).
    fn implicit_steps(&self) -> u64 {
        0
    }
    /// Changes of method so far (a switching stepper; 0 otherwise).
    fn switches(&self) -> u64 {
        0
    }
    /// Called after each accepted step, once the next step's start `t`, its
    /// tracked switching signs `signs` and its proposed size `h` are set: a
    /// stepper that changes its method here (and may change `h`) returns the
    /// step controller of the new method.
    fn reconsider<M: Model + ?Sized>(&mut self, _model: &M, _t: f64, _signs: u64, _h: &mut f64) -> Option<StepController> {
        None
    }
}

/// Hairer's initial step guess (`hinit` of his codes, RMS norms) for a method
/// of order `order` from `(t, x)` in `mode` with `f0 = f(t, x)`: one
/// evaluation, into the scratch `y1`, `f1` (each `n` long).
#[allow(clippy::too_many_arguments)]
pub fn initial_step<M: Model + ?Sized>(
    model: &M,
    t: f64,
    mode: Mode,
    h_max: f64,
    rtol: f64,
    atol: &[f64],
    order: f64,
    x: &[f64],
    f0: &[f64],
    y1: &mut [f64],
    f1: &mut [f64],
) -> f64 {
    let n = x.len();
    let nf = n as f64;
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..n {
        let sk = atol[i] + rtol * x[i].abs();
        dnf += (f0[i] / sk).powi(2);
        dny += (x[i] / sk).powi(2);
    }
    dnf /= nf;
    dny /= nf;
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 { 1e-6 } else { (dny / dnf).sqrt() * 0.01 };
    h = h.min(h_max);
    for i in 0..n {
        y1[i] = x[i] + h * f0[i];
    }
    model.rhs(t + h, y1, mode, f1);
    let mut der2 = 0.0;
    for i in 0..n {
        let sk = atol[i] + rtol * x[i].abs();
        der2 += ((f1[i] - f0[i]) / sk).powi(2);
    }
    let der2 = (der2 / nf).sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 { (h * 1e-3).max(1e-6) } else { (0.01 / der12).powf(1.0 / order) };
    let h = (100.0 * h).min(h1).min(h_max);
    if h.is_finite() && h > 0.0 {
        h
    } else {
        1e-6f64.min(h_max)
    }
}

/// What became of one trial step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepOutcome {
    /// The scaled error is at most 1: the end state is ready, and so is the
    /// dense output.
    Accepted { err: f64 },
    /// The scaled error exceeds 1.
    Rejected { err: f64 },
    /// The error estimate is not finite (the field left its domain in a stage).
    NonFinite,
}

/// Integrates `model` from `(t0, x)` to `t_end` (forward, `t_end >= t0`) with
/// the stepper that `new_stepper` builds from the model and the initial state,
/// its steps sized by `ctl`; writes the final state into `x` (on an error: the
/// state reached). See the module documentation for the mode logic, events and
/// what the observer receives.
pub fn integrate<M: Model + ?Sized, O: Observer, S: Stepper>(
    model: &M,
    t0: f64,
    x: &mut [f64],
    t_end: f64,
    opts: &AdaptiveOptions,
    obs: &mut O,
    new_stepper: impl FnOnce(&M, &[f64]) -> S,
    mut ctl: StepController,
) -> Result<Stats> {
    validate(model, t0, x, t_end, opts)?;
    check_finite(t0, x)?;
    obs.observe(t0, x);
    if t_end == t0 {
        return Ok(Stats::default());
    }
    let atol_owned;
    let atol: &[f64] = if opts.atol.is_empty() {
        atol_owned = default_atol(model, opts.rtol);
        &atol_owned
    } else {
        &opts.atol
    };
    // ---- the parts (their workspace allocated once) ----
    let mut stepper = new_stepper(model, x);
    let mut events = EventLocator::new(model, t0, x, opts.interior_samples as usize);
    let mut stats = Stats::default();
    let result = drive(model, t0, t_end, opts, atol, &mut stepper, &mut events, &mut ctl, &mut stats, obs);
    x.copy_from_slice(stepper.state());
    stats.rhs_evals += stepper.rhs_evals();
    stats.implicit_steps += stepper.implicit_steps();
    stats.switches += stepper.switches();
    result.map(|()| stats)
}

/// The loop: targets (time breaks, stops, t_end), a step attempt, its
/// control, events, outputs, and the restart at an event.
#[allow(clippy::too_many_arguments)]
fn drive<M: Model + ?Sized, O: Observer, S: Stepper>(
    model: &M,
    t0: f64,
    t_end: f64,
    opts: &AdaptiveOptions,
    atol: &[f64],
    stepper: &mut S,
    events: &mut EventLocator,
    ctl: &mut StepController,
    stats: &mut Stats,
    obs: &mut O,
) -> Result<()> {
    let ns = model.n_switch();
    let locate = opts.events && ns > 0;
    // One chatter monitor per contact surface.
    let surface: Vec<usize> = (0..ns).map(|i| model.contact_surface(i)).collect();
    let n_surfaces = surface.iter().map(|&c| c + 1).max().unwrap_or(0);
    let mut chatter = vec![ChatterMonitor::new(opts.chatter_events, opts.chatter_window); n_surfaces];
    let mut x_out = vec![0.0; model.dim()];
    let mut ie = opts.t_eval.partition_point(|&te| te <= t0);
    let mut is = opts.stops.partition_point(|&ts| ts <= t0);
    let mut last_obs = t0;
    let mut t = t0;
    let mut reported = t0; // the time last added to the interrupt's progress counter

    // ---- initial step ----
    let mode0 = Mode { signs: events.signs(), phase: model.time_phase(t0) };
    stepper.first_stage(model, t0, mode0);
    let mut h = match opts.h0 {
        Some(h0) => h0,
        None => stepper.initial_step(model, t0, mode0, opts.h_max, opts.rtol, atol),
    };
    h = h.min(opts.h_max).min(t_end - t0);
    let mut attempts: u64 = 0;

    while t < t_end {
        if attempts % INTERRUPT_STRIDE == 0 {
            check_stop(&opts.interrupt, obs, &mut reported, t)?;
        }
        if attempts >= opts.max_steps {
            return Err(GearError::TooManySteps { t, max_steps: opts.max_steps });
        }
        if !(h > 16.0 * f64::EPSILON * t.abs()) || h < 1e-300 {
            return Err(GearError::StepSizeUnderflow { t, h });
        }
        // ---- target: the step lands on the next break, stop or t_end ----
        let mut target = t_end;
        let next_break = model.next_time_break(t);
        if next_break > t {
            target = target.min(next_break);
        }
        if is < opts.stops.len() {
            target = target.min(opts.stops[is]);
        }
        let (h_step, t_new, clamped) =
            if t + 1.01 * h >= target { (target - t, target, true) } else { (h, t + h, false) };
        let mode = Mode { signs: events.signs(), phase: model.time_phase(t + 0.5 * h_step) };
        attempts += 1;
        let err = match stepper.attempt(model, t, h_step, t_new, mode, atol, opts.rtol) {
            StepOutcome::Accepted { err } => err,
            StepOutcome::Rejected { err } => {
                stats.rejected += 1;
                h = ctl.reject(err, h_step);
                continue;
            }
            StepOutcome::NonFinite => match ctl.non_finite(h_step) {
                Some(h_retry) => {
                    stats.rejected += 1;
                    h = h_retry;
                    continue;
                }
                None => return Err(GearError::NonFinite { t: t_new, component: stepper.first_non_finite() }),
            },
        };
        // ---- accepted ----
        let h_next = ctl.accept(err, h_step, clamped.then_some(h));
        stats.steps += 1;
        check_finite(t_new, stepper.end_state())?;
        events.at_step_end(model, t_new, stepper.end_state());
        let event = if locate { events.find(model, &mut stepper.dense(model)) } else { None };
        let t_eff = event.unwrap_or(t_new);

        // ---- dense outputs in (t, t_eff] ----
        while ie < opts.t_eval.len() && opts.t_eval[ie] <= t_eff {
            let te = opts.t_eval[ie];
            stepper.dense(model).state_at(te, &mut x_out);
            obs.observe(te, &x_out);
            last_obs = te;
            ie += 1;
        }

        if let Some(ts) = event {
            // ---- restart at the event, with every sign that changed there flipped ----
            stepper.restart_at(model, ts);
            events.restart_values(model, ts, stepper.state());
            let mut first = None;
            let mut before = mode;
            for j in 0..ns {
                if let Some(new_above) = events.flip_if_changed(j) {
                    // Jump map of wrapped models (saltation of tangent vectors).
                    let after = before.flipped(j);
                    model.apply_event(ts, stepper.state_mut(), j, before, after);
                    before = after;
                    stats.events += 1;
                    obs.on_event(ts, stepper.state(), j, new_above);
                    first.get_or_insert(j);
                    if let Some(count) = chatter[surface[j]].push(ts) {
                        return Err(GearError::Chattering { t: ts, events: count, window: opts.chatter_window });
                    }
                }
            }
            events.restarted_by(first);
            h = if clamped { h_step.max(h) } else { h_step };
            t = ts;
        } else {
            // ---- normal step end ----
            stepper.advance();
            events.step_done();
            if !locate {
                // Without location the mode follows the signs at step ends.
                for j in 0..ns {
                    if let Some(new_above) = events.flip_if_changed(j) {
                        stats.events += 1;
                        obs.on_event(t_new, stepper.state(), j, new_above);
                    }
                }
            }
            h = h_next;
            t = t_new;
        }
        if t < t_end {
            if let Some(c) = stepper.reconsider(model, t, events.signs(), &mut h) {
                *ctl = c;
            }
        }
        h = h.min(opts.h_max);

        if opts.t_eval.is_empty() && t > last_obs {
            obs.observe(t, stepper.state());
            last_obs = t;
        }
        while is < opts.stops.len() && opts.stops[is] <= t {
            if opts.stops[is] == t {
                obs.on_stop(is, t, stepper.state());
            }
            is += 1;
        }
    }
    if last_obs < t_end {
        obs.observe(t_end, stepper.state());
    }
    opts.interrupt.advance(&mut reported, t_end);
    Ok(())
}

fn validate<M: Model + ?Sized>(model: &M, t0: f64, x: &[f64], t_end: f64, opts: &AdaptiveOptions) -> Result<()> {
    let n = model.dim();
    let bad = |s: String| Err(GearError::InvalidArgument(s));
    if x.len() != n {
        return bad(format!("x0 has {} components, the model has {n}", x.len()));
    }
    if !(t0.is_finite() && t_end.is_finite() && t_end >= t0) {
        return bad(format!("need finite t_end = {t_end} >= t0 = {t0}"));
    }
    super::check_time_span(model, t0, t_end)?;
    if !(opts.rtol >= 0.0 && opts.rtol.is_finite()) {
        return bad(format!("rtol = {} must be finite and >= 0", opts.rtol));
    }
    if !opts.atol.is_empty() {
        if opts.atol.len() != n {
            return bad(format!("atol has {} components, the model has {n}", opts.atol.len()));
        }
        if let Some(i) = opts.atol.iter().position(|a| !(*a > 0.0 && a.is_finite())) {
            return bad(format!("atol[{i}] = {} must be finite and > 0", opts.atol[i]));
        }
    } else if !(opts.rtol > 0.0) {
        return bad("rtol = 0 needs explicit atol > 0".into());
    }
    if let Some(h0) = opts.h0 {
        if !(h0 > 0.0 && h0.is_finite()) {
            return bad(format!("h0 = {h0} must be finite and > 0"));
        }
    }
    if !(opts.h_max > 0.0) {
        return bad(format!("h_max = {} must be > 0", opts.h_max));
    }
    let sorted = |v: &[f64]| v.iter().all(|x| !x.is_nan()) && v.windows(2).all(|w| w[0] <= w[1]);
    if !sorted(&opts.t_eval) {
        return bad("t_eval must be sorted (non-decreasing) and free of NaN".into());
    }
    if !sorted(&opts.stops) {
        return bad("stops must be sorted (non-decreasing) and free of NaN".into());
    }
    check_switch_limit(model)?;
    if opts.chatter_events > 0 && !(opts.chatter_window >= 0.0) {
        return bad(format!("chatter_window = {} must be >= 0", opts.chatter_window));
    }
    Ok(())
}
