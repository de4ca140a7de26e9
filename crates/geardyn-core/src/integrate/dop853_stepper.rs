//! One DOP853 step at a time: the stages, the error estimate, and the dense
//! output of the step just taken (Hairer, Norsett & Wanner, Solving ODEs I,
//! Sec. II.10, code `dop853.f`; tableau in [`super::dop853_tableau`]).
//!
//! Stages 0..11 form the step, stage 12 is `f(t_new, y_new)` (first same as
//! last: it becomes stage 0 of the next step unless the mode changes), stages
//! 13..15 serve the 7th-order dense output. The dense output has two parts,
//! both built lazily for the accepted step: the cubic Hermite part (from `y`,
//! `y_new`, `f(t)`, `f(t_new)`: no extra stage) on first use, and the full
//! 7th-order polynomial (3 extra stages) only when an accurate state inside the
//! step is asked for. The stepper owns its workspace (allocated once) and
//! counts its right-hand-side evaluations.

use super::dop853_tableau::{A, B, BHH, C, D, E5, N_STAGES, N_STAGES_EXTENDED};
pub use super::adaptive::StepOutcome;
use super::adaptive::Stepper;
use super::event_locator::DenseOutput;
use crate::model::{Mode, Model};

/// The DOP853 stepper: the current state, the stages of the last trial step
/// and its dense output.
#[derive(Clone, Debug)]
pub struct Dop853Stepper {
    n: usize,
    /// Stages, `N_STAGES_EXTENDED x n`.
    k: Vec<f64>,
    /// State at the start of the step.
    y: Vec<f64>,
    /// State at the end of the last trial step.
    y_new: Vec<f64>,
    /// Stage state.
    ys: Vec<f64>,
    /// The two error estimators.
    scratch: Vec<f64>,
    /// Dense-output coefficients, `8 x n` (Hermite part 0..4, 7th-order part 4..8).
    cont: Vec<f64>,
    /// The mode in which stage 0 holds `f(t, y)`, if it does.
    k1_mode: Option<Mode>,
    /// The last trial step: start, size, end (as landed on), mode.
    t: f64,
    h: f64,
    t_new: f64,
    mode: Mode,
    hermite_ready: bool,
    full_ready: bool,
    /// Right-hand-side evaluations so far.
    pub rhs_evals: u64,
}

impl Dop853Stepper {
    /// A stepper starting from `x0` (allocates the workspace once).
    pub fn new(x0: &[f64]) -> Self {
        let n = x0.len();
        Self {
            n,
            k: vec![0.0; N_STAGES_EXTENDED * n],
            y: x0.to_vec(),
            y_new: vec![0.0; n],
            ys: vec![0.0; n],
            scratch: vec![0.0; 2 * n],
            cont: vec![0.0; 8 * n],
            k1_mode: None,
            t: 0.0,
            h: 0.0,
            t_new: 0.0,
            mode: Mode::default(),
            hermite_ready: false,
            full_ready: false,
            rhs_evals: 0,
        }
    }

    /// The step size times the stiffness along the step's last two stage
    /// points, `h |f(t_new, y_new) - f(t_new, y_11)| / |y_new - y_11|` (Euclidean
    /// norms; stage 11 lies at `t_new` too): an estimate of `h rho(J)` along the
    /// direction the step's error takes, which is the stiff one once stability
    /// bounds the step (Hairer & Wanner, Solving ODEs II, Sec. IV.2, "stiffness
    /// detection"). Valid right after an accepted [`Stepper::attempt`], before
    /// the dense output's extra stages reuse the stage state; 0 when the two
    /// points coincide.
    pub fn stiffness_estimate(&self) -> f64 {
        const _: () = assert!(C[11] == 1.0 && C[12] == 1.0);
        let n = self.n;
        let (f11, f12) = (&self.k[11 * n..12 * n], &self.k[12 * n..13 * n]);
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..n {
            num += (f12[i] - f11[i]) * (f12[i] - f11[i]);
            den += (self.y_new[i] - self.ys[i]) * (self.y_new[i] - self.ys[i]);
        }
        if den > 0.0 {
            self.h.abs() * (num / den).sqrt()
        } else {
            0.0
        }
    }

    /// Starts the next step from `y` (another method's state): the first stage is discarded.
    pub fn restart_from(&mut self, y: &[f64]) {
        self.y.copy_from_slice(y);
        self.k1_mode = None;
    }

    /// Stages 1..=11, `y_new`, and the scaled error (<= 1: accept).
    #[inline]
    fn trial<M: Model + ?Sized>(&mut self, model: &M, atol: &[f64], rtol: f64) -> f64 {
        let n = self.n;
        dop853_step(
            model,
            self.t,
            self.h,
            self.mode,
            &self.y[..n],
            &mut self.k[..N_STAGES_EXTENDED * n],
            &mut self.ys[..n],
            &mut self.y_new[..n],
            &mut self.scratch[..2 * n],
            atol,
            rtol,
        )
    }

    /// Cubic Hermite part of the dense output (cont[0..4]), once per step.
    fn hermite(&mut self) {
        if self.hermite_ready {
            return;
        }
        let (n, h) = (self.n, self.h);
        let (x, ynew, k, cont) = (&self.y[..n], &self.y_new[..n], &self.k[..N_STAGES_EXTENDED * n], &mut self.cont[..8 * n]);
        for i in 0..n {
            let ydiff = ynew[i] - x[i];
            let bspl = h * k[i] - ydiff;
            cont[i] = x[i];
            cont[n + i] = ydiff;
            cont[2 * n + i] = bspl;
            cont[3 * n + i] = ydiff - h * k[12 * n + i] - bspl;
        }
        self.hermite_ready = true;
    }

    /// The three extra stages and the 7th-order terms cont[4..8], once per step.
    fn full<M: Model + ?Sized>(&mut self, model: &M) {
        if self.full_ready {
            return;
        }
        self.hermite();
        let (n, t, h, mode) = (self.n, self.t, self.h, self.mode);
        let (x, k, ys) = (&self.y[..n], &mut self.k[..N_STAGES_EXTENDED * n], &mut self.ys[..n]);
        stage::<13, M>(model, t, h, mode, x, k, ys);
        stage::<14, M>(model, t, h, mode, x, k, ys);
        stage::<15, M>(model, t, h, mode, x, k, ys);
        const _: () = assert!(N_STAGES_EXTENDED == 16);
        self.rhs_evals += 3;
        let (k, cont) = (&*k, &mut self.cont[..8 * n]);
        let rows: [&[f64]; N_STAGES_EXTENDED] = std::array::from_fn(|j| &k[j * n..][..n]);
        let (c4, rest) = cont[4 * n..].split_at_mut(n);
        let (c5, rest) = rest.split_at_mut(n);
        let (c6, c7) = rest.split_at_mut(n);
        dense_row::<0>(&rows, c4, h);
        dense_row::<1>(&rows, c5, h);
        dense_row::<2>(&rows, c6, h);
        dense_row::<3>(&rows, &mut c7[..n], h);
        const _: () = assert!(D.len() == 4);
        self.full_ready = true;
    }
}

/// One trial step from (t, x) with k[0] = f(t, x) already set: fills
/// stages 1..=11, `ynew`, and returns the scaled error (<= 1: accept).
#[allow(clippy::too_many_arguments)]
#[inline]
fn dop853_step<M: Model + ?Sized>(
    model: &M,
    t: f64,
    h: f64,
    mode: Mode,
    x: &[f64],
    k: &mut [f64],
    ys: &mut [f64],
    ynew: &mut [f64],
    scratch: &mut [f64],
    atol: &[f64],
    rtol: f64,
) -> f64 {
    let n = x.len();
    // One call per stage with its index a constant: the loops over the
    // tableau row unroll and skip its zero entries at compile time.
    stage::<1, M>(model, t, h, mode, x, k, ys);
    stage::<2, M>(model, t, h, mode, x, k, ys);
    stage::<3, M>(model, t, h, mode, x, k, ys);
    stage::<4, M>(model, t, h, mode, x, k, ys);
    stage::<5, M>(model, t, h, mode, x, k, ys);
    stage::<6, M>(model, t, h, mode, x, k, ys);
    stage::<7, M>(model, t, h, mode, x, k, ys);
    stage::<8, M>(model, t, h, mode, x, k, ys);
    stage::<9, M>(model, t, h, mode, x, k, ys);
    stage::<10, M>(model, t, h, mode, x, k, ys);
    stage::<11, M>(model, t, h, mode, x, k, ys);
    const _: () = assert!(N_STAGES == 12);
    // Weighted sums of the stages, component by component: each sum adds the
    // stages in increasing j from 0.0, as stage-by-stage passes would, but in
    // registers (no load and store of the sums per stage).
    let (e5, e3) = scratch.split_at_mut(n);
    let (x, ynew, e5, e3) = (&x[..n], &mut ynew[..n], &mut e5[..n], &mut e3[..n]);
    let rows: [&[f64]; N_STAGES] = std::array::from_fn(|j| &k[j * n..][..n]);
    let mut err5 = 0.0;
    let mut err3 = 0.0;
    for i in 0..n {
        let (mut sb, mut se, mut sc) = (0.0, 0.0, 0.0);
        for (j, row) in rows.iter().enumerate() {
            let kv = row[i];
            sb += B[j] * kv;
            se += E5[j] * kv;
            sc += (B[j] - BHH[j]) * kv;
        }
        (e5[i], e3[i]) = (se, sc);
        let yn = x[i] + h * sb;
        ynew[i] = yn;
        let sk = atol[i] + rtol * x[i].abs().max(yn.abs());
        err5 += (e5[i] / sk) * (e5[i] / sk);
        err3 += (e3[i] / sk) * (e3[i] / sk);
    }
    let mut deno = err5 + 0.01 * err3;
    if deno <= 0.0 {
        deno = 1.0;
    }
    h.abs() * err5 * (1.0 / (n as f64 * deno)).sqrt()
}

/// Stage `S`: k[S] = f(t + c_S h, x + h sum_{j<S} a_Sj k_j) (the terms in
/// increasing j, zero coefficients skipped).
#[inline(always)]
fn stage<const S: usize, M: Model + ?Sized>(model: &M, t: f64, h: f64, mode: Mode, x: &[f64], k: &mut [f64], ys: &mut [f64]) {
    let n = x.len();
    let (done, rest) = k.split_at_mut(S * n);
    let (x, ys) = (&x[..n], &mut ys[..n]);
    // component by component, the sum in registers: 0.0 plus the terms in
    // increasing j, as passes over the stages would add them
    let rows: [&[f64]; S] = std::array::from_fn(|j| &done[j * n..][..n]);
    for i in 0..n {
        let mut acc = 0.0;
        for (j, row) in rows.iter().enumerate() {
            let a = A[S][j];
            if a != 0.0 {
                acc += a * row[i];
            }
        }
        ys[i] = x[i] + h * acc;
    }
    model.rhs(t + C[S] * h, ys, mode, &mut rest[..n]);
}

/// Row `R` of the 7th-order dense-output terms: `c = h sum_j D[R][j] k_j`,
/// component by component (0.0 plus the nonzero terms in increasing j, then
/// times h: the operations of passes over the stages, in registers).
#[inline(always)]
fn dense_row<const R: usize>(rows: &[&[f64]; N_STAGES_EXTENDED], c: &mut [f64], h: f64) {
    for (i, ci) in c.iter_mut().enumerate() {
        let mut acc = 0.0;
        for (j, row) in rows.iter().enumerate() {
            let dj = D[R][j];
            if dj != 0.0 {
                acc += dj * row[i];
            }
        }
        *ci = acc * h;
    }
}

/// Dense output at theta in [0, 1] (cubic Hermite only unless `full`).
#[inline]
fn dense_eval(cont: &[f64], n: usize, theta: f64, full: bool, out: &mut [f64]) {
    let (cont, out) = (&cont[..8 * n], &mut out[..n]);
    let s = theta;
    let s1 = 1.0 - theta;
    for i in 0..n {
        let conpar = if full {
            cont[4 * n + i] + s * (cont[5 * n + i] + s1 * (cont[6 * n + i] + s * cont[7 * n + i]))
        } else {
            0.0
        };
        out[i] = cont[i] + s * (cont[n + i] + s1 * (cont[2 * n + i] + s * (cont[3 * n + i] + s1 * conpar)));
    }
}

impl Stepper for Dop853Stepper {
    type Dense<'a, M: Model + ?Sized + 'a> = Dop853Dense<'a, M>;

    /// The state at the start of the next step.
    fn state(&self) -> &[f64] {
        &self.y
    }

    /// The state at the start of the next step, to change at an event (jump maps).
    fn state_mut(&mut self) -> &mut [f64] {
        &mut self.y
    }

    /// The end state of the last trial step.
    fn end_state(&self) -> &[f64] {
        &self.y_new
    }

    /// Makes stage 0 hold `f(t, y)` in `mode` (one evaluation unless it
    /// already does: first same as last).
    #[inline]
    fn first_stage<M: Model + ?Sized>(&mut self, model: &M, t: f64, mode: Mode) {
        if self.k1_mode != Some(mode) {
            model.rhs(t, &self.y, mode, &mut self.k[..self.n]);
            self.rhs_evals += 1;
            self.k1_mode = Some(mode);
        }
    }

    /// Hairer's initial step guess (`hinit` of dop853.f, order 8, RMS norms)
    /// from `(t, y)` in `mode`, with stage 0 set by [`Self::first_stage`].
    /// One right-hand-side evaluation.
    fn initial_step<M: Model + ?Sized>(&mut self, model: &M, t: f64, mode: Mode, h_max: f64, rtol: f64, atol: &[f64]) -> f64 {
        self.rhs_evals += 1;
        let n = self.n;
        super::adaptive::initial_step(model, t, mode, h_max, rtol, atol, 8.0, &self.y, &self.k[..n], &mut self.ys, &mut self.y_new)
    }

    /// Attempts the step from `(t, y)` of size `h` ending at `t_new` (`t + h`,
    /// or the target landed on exactly) in `mode`. Accepted: the end state
    /// and the FSAL stage `f(t_new, y_new)` are computed.
    #[inline]
    fn attempt<M: Model + ?Sized>(&mut self, model: &M, t: f64, h: f64, t_new: f64, mode: Mode, atol: &[f64], rtol: f64) -> StepOutcome {
        self.first_stage(model, t, mode);
        (self.t, self.h, self.t_new, self.mode) = (t, h, t_new, mode);
        self.hermite_ready = false;
        self.full_ready = false;
        let err = self.trial(model, atol, rtol);
        self.rhs_evals += (N_STAGES - 1) as u64;
        if !err.is_finite() {
            return StepOutcome::NonFinite;
        }
        if err > 1.0 {
            return StepOutcome::Rejected { err };
        }
        let n = self.n;
        model.rhs(t_new, &self.y_new, mode, &mut self.k[12 * n..13 * n]);
        self.rhs_evals += 1;
        StepOutcome::Accepted { err }
    }

    /// Index of the first non-finite component of the last trial's end state (0 if none).
    fn first_non_finite(&self) -> usize {
        self.y_new.iter().position(|v| !v.is_finite()).unwrap_or(0)
    }

    /// Moves to the end of the accepted step: the end state becomes the start
    /// state, the FSAL stage the first stage.
    #[inline]
    fn advance(&mut self) {
        std::mem::swap(&mut self.y, &mut self.y_new);
        let n = self.n;
        let (k1, rest) = self.k.split_at_mut(n);
        k1.copy_from_slice(&rest[11 * n..12 * n]);
    }

    /// Restarts from the accurate dense-output state at `tau` of the accepted
    /// step (an event): the first stage is discarded (the mode changes).
    fn restart_at<M: Model + ?Sized>(&mut self, model: &M, tau: f64) {
        if tau == self.t_new {
            self.y.copy_from_slice(&self.y_new);
        } else {
            self.full(model);
            dense_eval(&self.cont, self.n, (tau - self.t) / self.h, true, &mut self.y);
        }
        self.k1_mode = None;
    }

    /// The dense output of the accepted step.
    fn dense<'a, M: Model + ?Sized>(&'a mut self, model: &'a M) -> Dop853Dense<'a, M> {
        Dop853Dense { model, s: self }
    }

    fn rhs_evals(&self) -> u64 {
        self.rhs_evals
    }
}

/// The dense output of the stepper's accepted step (needs the model for the
/// extra stages of the 7th-order part).
pub struct Dop853Dense<'a, M: Model + ?Sized> {
    model: &'a M,
    s: &'a mut Dop853Stepper,
}

impl<M: Model + ?Sized> DenseOutput for Dop853Dense<'_, M> {
    fn step(&self) -> (f64, f64, f64) {
        (self.s.t, self.s.h, self.s.t_new)
    }

    /// The cubic Hermite interpolant (no extra stage).
    fn estimate(&mut self, theta: f64, out: &mut [f64]) {
        self.s.hermite();
        dense_eval(&self.s.cont, self.s.n, theta, false, out);
    }

    /// Builds the 7th-order part (3 extra stages) unless done for this step.
    fn prepare_accurate(&mut self) {
        self.s.full(self.model);
    }

    /// The 7th-order dense output at `tau`; the step-end state itself at `t_new`.
    fn state_at(&mut self, tau: f64, out: &mut [f64]) {
        if tau == self.s.t_new {
            out.copy_from_slice(&self.s.y_new);
        } else {
            self.s.full(self.model);
            dense_eval(&self.s.cont, self.s.n, (tau - self.s.t) / self.s.h, true, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::reference::LinearOscillator;

    const OSC: LinearOscillator = LinearOscillator { wn: 1.0, zeta: 0.1 };

    fn accepted(s: &mut Dop853Stepper, t: f64, h: f64) -> f64 {
        match s.attempt(&OSC, t, h, t + h, Mode::default(), &[1e30; 2], 1.0) {
            StepOutcome::Accepted { err } => err,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn one_step_is_eighth_order_and_counts_its_stages() {
        // local error of one step from the exact state: O(h^9), halving h divides it by ~512
        let errs: Vec<f64> = [0.8, 0.4]
            .iter()
            .map(|&h| {
                let mut s = Dop853Stepper::new(&[1.0, 0.0]);
                accepted(&mut s, 0.0, h);
                assert_eq!(s.rhs_evals, 13, "first stage, 11 stages, FSAL");
                s.advance();
                let ex = OSC.exact(h, 1.0, 0.0);
                (s.state()[0] - ex[0]).abs().max((s.state()[1] - ex[1]).abs())
            })
            .collect();
        let order = (errs[0] / errs[1]).log2();
        // measured 9.15
        assert!(order > 8.7 && order < 9.6, "local order {order} ({errs:?})");
    }

    #[test]
    fn fsal_saves_the_first_stage_of_the_next_step_in_the_same_mode() {
        let mut s = Dop853Stepper::new(&[1.0, 0.0]);
        accepted(&mut s, 0.0, 0.1);
        s.advance();
        accepted(&mut s, 0.1, 0.1);
        assert_eq!(s.rhs_evals, 13 + 12);
        // another mode: the first stage is evaluated again
        s.advance();
        s.attempt(&OSC, 0.2, 0.1, 0.3, Mode { signs: 1, phase: 0 }, &[1e30; 2], 1.0);
        assert_eq!(s.rhs_evals, 13 + 12 + 13);
    }

    #[test]
    fn dense_output_is_lazy_accurate_and_exact_at_the_step_end() {
        let mut s = Dop853Stepper::new(&[1.0, 0.0]);
        let h = 0.5;
        accepted(&mut s, 0.0, h);
        let mut out = [0.0; 2];
        // the Hermite estimate costs no evaluation
        s.dense(&OSC).estimate(0.5, &mut out);
        assert_eq!(s.rhs_evals, 13);
        let ex = OSC.exact(0.25, 1.0, 0.0);
        let hermite_err = (out[0] - ex[0]).abs();
        // the full polynomial: 3 extra stages, once
        s.dense(&OSC).state_at(0.25, &mut out);
        s.dense(&OSC).state_at(0.4, &mut out);
        assert_eq!(s.rhs_evals, 16);
        let ex = OSC.exact(0.4, 1.0, 0.0);
        let full_err = (out[0] - ex[0]).abs().max((out[1] - ex[1]).abs());
        // measured: Hermite 1.4e-4 (at 0.25), 7th order 3.8e-9 (at 0.4) for h = 0.5
        assert!(full_err < 2e-8 && hermite_err > 1e4 * full_err, "{hermite_err:e} {full_err:e}");
        // at the step end: the end state, bit for bit
        s.dense(&OSC).state_at(h, &mut out);
        assert_eq!(&out[..], s.end_state());
    }

    #[test]
    fn outcomes_of_bad_steps() {
        let mut s = Dop853Stepper::new(&[1.0, 0.0]);
        // a step far too large for the tolerance is rejected
        let r = s.attempt(&OSC, 0.0, 5.0, 5.0, Mode::default(), &[1e-12; 2], 1e-12);
        assert!(matches!(r, StepOutcome::Rejected { err } if err > 1.0), "{r:?}");
        assert_eq!(s.rhs_evals, 12, "no FSAL stage for a rejected step");
        let mut s = Dop853Stepper::new(&[f64::NAN, 0.0]);
        assert_eq!(s.attempt(&OSC, 0.0, 0.1, 0.1, Mode::default(), &[1e-6; 2], 1e-6), StepOutcome::NonFinite);
        assert_eq!(s.first_non_finite(), 0);
    }
}
