//! RODAS against independent references: its orders (step and dense output)
//! on exact solutions, L-stability on a stiff problem with a known solution
//! (Prothero-Robinson), exact event times on a piecewise-quadratic motion,
//! and the gear pair with backlash against DOP853.

use super::adaptive::{AdaptiveOptions, Stepper};
use super::event_locator::DenseOutput;
use super::rodas::{self, RodasStepper};
use super::{dop853, NoObserver, Observer};
use crate::model::{Mode, Model};
use crate::models::reference::{ForcedOscillator, LinearOscillator, SignOscillator};
use crate::models::{Gear8, Gear8Params};

const OSC: LinearOscillator = LinearOscillator { wn: 1.0, zeta: 0.1 };

/// Fixed steps of size `h`: every step accepted, none grown.
fn fixed(h: f64) -> AdaptiveOptions {
    AdaptiveOptions { rtol: 1e30, atol: vec![1e30; 2], h0: Some(h), h_max: h, ..AdaptiveOptions::default() }
}

#[test]
fn one_step_is_fourth_order_and_the_dense_output_third() {
    // local errors from the exact state: the step O(h^5), the dense output
    // inside it O(h^4)
    let (mut step, mut dense) = (Vec::new(), Vec::new());
    for h in [0.05, 0.025] {
        let mut s = RodasStepper::new(&OSC, &[1.0, 0.0]);
        s.first_stage(&OSC, 0.0, Mode::default());
        let r = s.attempt(&OSC, 0.0, h, h, Mode::default(), &[1e30; 2], 1.0);
        assert!(matches!(r, super::adaptive::StepOutcome::Accepted { .. }), "{r:?}");
        let ex = OSC.exact(h, 1.0, 0.0);
        step.push((s.end_state()[0] - ex[0]).abs().max((s.end_state()[1] - ex[1]).abs()));
        let mut out = [0.0; 2];
        s.dense(&OSC).state_at(0.4 * h, &mut out);
        let ex = OSC.exact(0.4 * h, 1.0, 0.0);
        dense.push((out[0] - ex[0]).abs().max((out[1] - ex[1]).abs()));
        // f0, 5 more stages, the central difference in time (2), the difference Jacobian
        // (the oscillator has no closed-form jvp: 2)
        assert_eq!(s.rhs_evals, 6 + 2 + 2);
    }
    let (p_step, p_dense) = ((step[0] / step[1]).log2(), (dense[0] / dense[1]).log2());
    // measured 5.00 and 4.14
    assert!(p_step > 4.8 && p_step < 5.3, "local order of the step {p_step} ({step:?})");
    assert!(p_dense > 3.9 && p_dense < 4.4, "local order of the dense output {p_dense} ({dense:?})");
}

#[test]
fn fixed_steps_converge_with_order_four_on_a_forced_oscillator() {
    // non-autonomous (df/dt enters): from the steady state, the exact solution is the steady state
    let m = ForcedOscillator { wn: 1.0, zeta: 0.05, f: 1.0, w: 1.7 };
    let t_end = 10.0;
    let errs: Vec<f64> = [0.1, 0.05, 0.025]
        .iter()
        .map(|&h| {
            let mut x = m.steady(0.0);
            rodas::integrate(&m, 0.0, &mut x, t_end, &fixed(h), &mut NoObserver).unwrap();
            let ex = m.steady(t_end);
            (x[0] - ex[0]).abs().max((x[1] - ex[1]).abs())
        })
        .collect();
    let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    // measured 4.01, 4.00
    for p in &orders {
        assert!(*p > 3.85 && *p < 4.2, "global order {orders:?} ({errs:?})");
    }
}

/// Prothero-Robinson: y' = lambda (y - sin t) + cos t, solution sin t from y(0) = 0,
/// stiff for lambda = -1e6 (a closed-form jvp: lambda).
struct Prothero {
    lambda: f64,
}
impl Model for Prothero {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, t: f64, x: &[f64], _mode: Mode, dx: &mut [f64]) {
        dx[0] = self.lambda * (x[0] - t.sin()) + t.cos();
    }
    fn jvp(&self, _t: f64, _x: &[f64], _mode: Mode, v: &[f64], out: &mut [f64]) -> bool {
        out[0] = self.lambda * v[0];
        true
    }
}

#[test]
fn a_stiff_problem_takes_accuracy_sized_steps() {
    let m = Prothero { lambda: -1e6 };
    let opts = AdaptiveOptions::new(&m, 1e-6);
    let mut x = [0.0];
    let st = rodas::integrate(&m, 0.0, &mut x, 10.0, &opts, &mut NoObserver).unwrap();
    let err = (x[0] - 10f64.sin()).abs();
    // measured: 5.7e-8 in 10 steps; an explicit method needs h |lambda| below
    // its stability bound (DOP853 about 6): more than 1.6e6 steps
    assert!(err < 2e-7, "error {err:e} ({st:?})");
    assert!(st.steps + st.rejected < 30, "{st:?}");
    // L-stable: one step of h |lambda| = 1e8 from far off the solution lands on it
    let mut s = RodasStepper::new(&m, &[1.0]);
    s.first_stage(&m, 0.0, Mode::default());
    s.attempt(&m, 0.0, 100.0, 100.0, Mode::default(), &[1e30], 1.0);
    let off = s.end_state()[0] - 100f64.sin();
    // measured 1.3e-6 (without L-stability the start's distance 1 would stay, times R(-1e8))
    assert!(off.abs() < 4e-6, "{off:e}");
}

#[derive(Default)]
struct Events(Vec<f64>);
impl Observer for Events {
    fn observe(&mut self, _t: f64, _x: &[f64]) {}
    fn on_event(&mut self, t: f64, _x: &[f64], _i: usize, _rising: bool) {
        self.0.push(t);
    }
}

#[test]
fn events_are_located_to_round_off_on_a_piecewise_polynomial_motion() {
    // the method is exact on quadratic motions (nilpotent Jacobian, constant forcing):
    // the crossing times are known in closed form
    let mut x = [1.0, 0.0];
    let mut ev = Events::default();
    let st = rodas::integrate(&SignOscillator, 0.0, &mut x, 20.0, &AdaptiveOptions::new(&SignOscillator, 1e-8), &mut ev).unwrap();
    assert_eq!(st.events, 7);
    for (k, t) in ev.0.iter().enumerate() {
        let exact = (2 * k + 1) as f64 * 2f64.sqrt();
        // measured at most 3.2e-14 (the last at t = 18.4)
        assert!((t - exact).abs() < 1e-13, "event {k}: {t} vs {exact}");
    }
    // after the last crossing (13 sqrt 2, going down at -sqrt 2, x'' = +1)
    let tau = 20.0 - 13.0 * 2f64.sqrt();
    let (x_exact, v_exact) = (-(2f64.sqrt()) * tau + 0.5 * tau * tau, -(2f64.sqrt()) + tau);
    // measured 2.0e-14 and 5.3e-14
    assert!((x[0] - x_exact).abs() < 2e-13 && (x[1] - v_exact).abs() < 2e-13, "{x:?} vs {x_exact} {v_exact}");
}

#[test]
fn the_gear_pair_with_backlash_agrees_with_dop853() {
    // the seed pair with contact losses: RODAS at rtol 1e-10 against DOP853 at 1e-13
    let mut p = Gear8Params::zhou2015();
    p.er = 4.8e-5;
    let m = Gear8::new(p).unwrap();
    let t_end = 20.0 * m.mesh_period();
    let x0 = m.static_equilibrium().unwrap();
    let mut r = x0;
    let sr = dop853::integrate(&m, 0.0, &mut r, t_end, &dop853::Dop853Options::new(&m, 1e-13), &mut NoObserver).unwrap();
    let mut x = x0;
    let sx = rodas::integrate(&m, 0.0, &mut x, t_end, &AdaptiveOptions::new(&m, 1e-10), &mut NoObserver).unwrap();
    assert!(sr.events > 10 && sx.events == sr.events, "{sr:?} {sx:?}");
    let mut scale = [0.0; 16];
    m.state_scale(&mut scale);
    let d = (0..16).map(|i| ((x[i] - r[i]) / scale[i]).abs()).fold(0.0, f64::max);
    // measured 2.4e-8 (the scaled difference; DOP853 itself at 1e-10: 2.3e-8)
    assert!(d < 5e-8, "scaled difference {d:e}");
}


/// y' = T(t), T piecewise linear in time with kinks at t = 1, 2, 3 ... (a torque
/// series' samples, declared as time breaks; the slope read from t, not from the
/// mode): y is piecewise quadratic, which the method integrates exactly when
/// df/dt is taken inside each piece.
struct Ramps;
impl Ramps {
    /// T(t): a triangle wave between 0 and 1.
    fn torque(t: f64) -> f64 {
        let k = t.floor();
        if (k as i64) % 2 == 0 {
            t - k
        } else {
            1.0 - (t - k)
        }
    }
    /// y(t) = int_0^t T from y(0) = 0.
    fn exact(t: f64) -> f64 {
        let k = t.floor();
        let r = t - k;
        0.5 * k + if (k as i64) % 2 == 0 { 0.5 * r * r } else { r - 0.5 * r * r }
    }
}
impl Model for Ramps {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, t: f64, _x: &[f64], _mode: Mode, dx: &mut [f64]) {
        dx[0] = Self::torque(t);
    }
    fn next_time_break(&self, t: f64) -> f64 {
        let next = t.floor() + 1.0;
        if next - t > 1e-12 {
            next
        } else {
            next + 1.0
        }
    }
}

#[test]
fn df_dt_is_taken_inside_the_step_at_a_kink_in_time() {
    // every step after the first starts on a kink: a difference across it would mix the slopes
    let mut x = [0.0];
    let st = rodas::integrate(&Ramps, 0.0, &mut x, 6.5, &AdaptiveOptions::new(&Ramps, 1e-10), &mut NoObserver).unwrap();
    // measured 3.1e-15 in 13 steps (the same difference taken backward, across the kinks:
    // 1.2e-11 in 59 steps and 71 rejections)
    assert!((x[0] - Ramps::exact(6.5)).abs() < 1e-14, "{} vs {} ({st:?})", x[0], Ramps::exact(6.5));
    assert!(st.steps < 40, "{st:?}");
}

#[test]
fn a_run_at_a_large_absolute_time_keeps_a_nonzero_time_difference() {
    // at t = 1e9 a step of 1e-5 s is below eps^(1/3) h of t's spacing: the difference in time
    // must still be taken over distinct times (a zero spacing would give 0 / 0)
    let m = ForcedOscillator { wn: 200.0, zeta: 0.05, f: 1.0, w: 250.0 };
    let (t0, t1) = (1e9, 1e9 + 0.1);
    let mut x = m.steady(t0);
    let st = rodas::integrate(&m, t0, &mut x, t1, &AdaptiveOptions::new(&m, 1e-6), &mut NoObserver).unwrap();
    let ex = m.steady(t1);
    let amp = ex[0].hypot(ex[1] / 250.0);
    // measured: the steady state kept to 2.6e-5 of its amplitude (the time's own rounding,
    // 1.2e-7 s at 1e9 s, is 3e-5 of the forcing's phase)
    assert!((x[0] - ex[0]).abs() < 1e-4 * amp, "{x:?} vs {ex:?} ({st:?})");
}
