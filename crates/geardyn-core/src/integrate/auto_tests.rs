//! The automatic switch between DOP853 and RODAS against independent
//! references: the stability bound it assumes (from DOP853's tableau), the
//! spectral radius (closed-form eigenvalues), a stiff forced system against its
//! exact steady state, the switch back when the fast mode is driven (against a
//! tight DOP853 run), and DOP853's run bit for bit where nothing is stiff.

use super::adaptive::AdaptiveOptions;
use super::auto::{self, spectral_radius, DOP853_IMAGINARY_BOUND};
use super::dop853_tableau::{A, B, N_STAGES};
use super::{dop853, NoObserver, Recorder};
use crate::model::{Mode, Model};
use crate::models::reference::LinearOscillator;
use crate::models::{Gear8, Gear8Params};

/// |R(z)| of DOP853's stability function R(z) = 1 + z b^T (I - z A)^-1 1 at z = x + i y
/// (A strictly lower triangular: forward substitution in complex arithmetic).
fn stability(x: f64, y: f64) -> f64 {
    let mut k = [(0.0, 0.0); N_STAGES];
    for i in 0..N_STAGES {
        // k_i = 1 + z sum_j a_ij k_j
        let (mut sr, mut si) = (0.0, 0.0);
        for j in 0..i {
            sr += A[i][j] * k[j].0;
            si += A[i][j] * k[j].1;
        }
        k[i] = (1.0 + x * sr - y * si, x * si + y * sr);
    }
    let (mut sr, mut si) = (0.0, 0.0);
    for j in 0..N_STAGES {
        sr += B[j] * k[j].0;
        si += B[j] * k[j].1;
    }
    let (r, i) = (1.0 + x * sr - y * si, x * si + y * sr);
    (r * r + i * i).sqrt()
}

#[test]
fn the_assumed_bound_is_dop853s_on_the_imaginary_axis() {
    // |R(i y)| <= 1 up to the bound and above 1 just past it (the boundary at 5.9613)
    for k in 1..=596 {
        let y = k as f64 * 0.01;
        assert!(stability(0.0, y) <= 1.0 + 1e-12, "|R({y} i)| = {}", stability(0.0, y));
    }
    assert!(stability(0.0, 5.97) > 1.0);
    // the lightly damped modes lie left of the axis, where the region is wider: 0.05 damping
    let (zeta, r) = (0.05f64, DOP853_IMAGINARY_BOUND);
    assert!(stability(-zeta * r, r * (1.0 - zeta * zeta).sqrt()) <= 1.0);
}

#[test]
fn the_spectral_radius_is_the_largest_eigenvalue_modulus() {
    // a damped oscillator: |lambda| = wn for zeta < 1 (no closed-form jvp: differences)
    let m = LinearOscillator { wn: 3.0e3, zeta: 0.02 };
    let mut work = vec![0.0; 10];
    let (rho, evals) = spectral_radius(&m, 0.0, &[1e-3, 0.5], Mode::default(), &mut work);
    assert_eq!(evals, 1 + 2 * auto::POWER_ITERATIONS as u64);
    // measured relative error 3.2e-3: the damped pair's J^2 is far from normal in the state's
    // mixed units, and the mean growth over 60 iterations keeps a trace of its oscillation
    assert!((rho / 3.0e3 - 1.0).abs() < 1e-2, "rho {rho}");
    // two masses with closed-form jvp: the largest of the pair's moduli
    let m = StiffPair::default();
    let mut work = vec![0.0; 20];
    let (rho, evals) = spectral_radius(&m, 0.0, &[0.0; 4], Mode::default(), &mut work);
    assert_eq!(evals, 0, "closed-form products");
    // J is block triangular (x2 does not act on x1): the fast block's |lambda| = w2 exactly
    let exact = m.w2;
    // measured relative error 5.5e-3 (as above: the fast pair's J^2 in mixed units)
    assert!((rho / exact - 1.0).abs() < 1.5e-2, "rho {rho} vs {exact}");
}

/// A slow forced oscillator (x1, wn 1) carrying a stiff follower (x2, natural
/// frequency `w2`) through a spring: x1'' = -x1 - 2 z1 v1 + cos(w t),
/// x2'' = -w2^2 (x2 - x1) - 2 z2 w2 v2, plus `f2 sin(w2 (t - t_on))` on x2 from
/// `t_on` (a time break). Linear: closed-form jvp, exact steady state.
#[derive(Clone, Copy)]
struct StiffPair {
    z1: f64,
    w: f64,
    w2: f64,
    z2: f64,
    f2: f64,
    t_on: f64,
}

impl Default for StiffPair {
    fn default() -> Self {
        Self { z1: 0.05, w: 1.7, w2: 1.0e4, z2: 0.05, f2: 0.0, t_on: f64::INFINITY }
    }
}

impl StiffPair {
    /// The steady state at `t` of the forcing cos(w t) (before `t_on`).
    fn steady(&self, t: f64) -> [f64; 4] {
        // X1 = 1 / (1 - w^2 + 2 i z1 w), X2 = w2^2 X1 / (w2^2 - w^2 + 2 i z2 w2 w)
        let (w, w2) = (self.w, self.w2);
        let div = |a: (f64, f64), b: (f64, f64)| {
            let d = b.0 * b.0 + b.1 * b.1;
            ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
        };
        let x1 = div((1.0, 0.0), (1.0 - w * w, 2.0 * self.z1 * w));
        let x2 = div((w2 * w2 * x1.0, w2 * w2 * x1.1), (w2 * w2 - w * w, 2.0 * self.z2 * w2 * w));
        // x = Re(X e^{i w t}), v = Re(i w X e^{i w t})
        let (c, s) = ((w * t).cos(), (w * t).sin());
        let re = |z: (f64, f64)| z.0 * c - z.1 * s;
        let rev = |z: (f64, f64)| -w * (z.0 * s + z.1 * c);
        [re(x1), rev(x1), re(x2), rev(x2)]
    }
}

impl Model for StiffPair {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&self, t: f64, x: &[f64], _mode: Mode, dx: &mut [f64]) {
        let drive = if t >= self.t_on { self.f2 * (self.w2 * (t - self.t_on)).sin() } else { 0.0 };
        dx[0] = x[1];
        dx[1] = -x[0] - 2.0 * self.z1 * x[1] + (self.w * t).cos();
        dx[2] = x[3];
        dx[3] = -self.w2 * self.w2 * (x[2] - x[0]) - 2.0 * self.z2 * self.w2 * x[3] + drive;
    }
    fn next_time_break(&self, t: f64) -> f64 {
        if t < self.t_on {
            self.t_on
        } else {
            f64::INFINITY
        }
    }
    fn jvp(&self, _t: f64, _x: &[f64], _mode: Mode, v: &[f64], out: &mut [f64]) -> bool {
        out[0] = v[1];
        out[1] = -v[0] - 2.0 * self.z1 * v[1];
        out[2] = v[3];
        out[3] = -self.w2 * self.w2 * (v[2] - v[0]) - 2.0 * self.z2 * self.w2 * v[3];
        true
    }
}

#[test]
fn a_stiff_quiet_motion_switches_to_rodas_and_stays_on_the_exact_solution() {
    quiet_stiff_run(StiffPair::default());
}

#[test]
fn a_lightly_damped_or_undamped_fast_mode_switches_too() {
    // below 2 % damping DOP853's bound (5.96 undamped) lies under Hairer's 6.1: the flag's bound
    // is 0.8 of it, so that the stability-bound steps are flagged by the estimate itself
    for z2 in [0.005, 0.0] {
        quiet_stiff_run(StiffPair { z2, ..StiffPair::default() });
    }
}

fn quiet_stiff_run(m: StiffPair) {
    let opts = AdaptiveOptions::new(&m, 1e-9);
    let t_end = 30.0;
    let mut x = m.steady(0.0);
    let st = auto::integrate(&m, 0.0, &mut x, t_end, &opts, &mut NoObserver).unwrap();
    let ex = m.steady(t_end);
    let err = (0..2).map(|i| (x[i] - ex[i]).abs()).fold(0.0, f64::max);
    let mut xd = m.steady(0.0);
    let sd = dop853::integrate(&m, 0.0, &mut xd, t_end, &opts, &mut NoObserver).unwrap();
    let err_d = (0..2).map(|i| (xd[i] - ex[i]).abs()).fold(0.0, f64::max);
    // measured: one switch after 30 DOP853 steps, then 2195 RODAS steps; error 1.9e-10 (DOP853
    // 9.7e-14 in 53,842 steps, 24x as many): RODAS's step follows the slow motion, DOP853's the
    // fast mode's stability
    assert_eq!(st.switches, 1, "{st:?}");
    // DOP853's steps before the switch: measured 29 (5 % damping), 24 (0.5 %), 231 (undamped,
    // where the estimate hovers about the flag's bound); DOP853 alone 53,842 to 57,439
    assert!(50 * (st.steps - st.implicit_steps) < sd.steps, "{st:?} {sd:?}");
    assert!(sd.steps > 10 * st.steps, "{sd:?} vs {st:?}");
    assert!(err < 1e-9, "auto {err:e}, dop853 {err_d:e} (z2 = {})", m.z2);
}

#[test]
fn driving_the_fast_mode_switches_back_to_dop853() {
    // quiet until t_on = 5 (RODAS), then the fast mode driven at resonance: RODAS's accuracy
    // step falls below DOP853's stability bound and DOP853 takes over again
    let m = StiffPair { f2: 1e3, t_on: 5.0, ..StiffPair::default() };
    let t_end = 5.05;
    let mut x = m.steady(0.0);
    let mut rec = Recorder::new(4);
    let st = auto::integrate(&m, 0.0, &mut x, t_end, &AdaptiveOptions::new(&m, 1e-9), &mut rec).unwrap();
    let mut xr = m.steady(0.0);
    dop853::integrate(&m, 0.0, &mut xr, t_end, &AdaptiveOptions::new(&m, 1e-13), &mut NoObserver).unwrap();
    let mut scale = [1.0; 4];
    m.state_scale(&mut scale);
    let apart = (0..4).map(|i| (x[i] - xr[i]).abs() / (xr[i].abs().max(scale[i]))).fold(0.0, f64::max);
    // measured: 2 switches (to RODAS, then back after t_on; 377 RODAS steps of 1441), end state
    // 5.3e-9 apart (relative to the state scale) from DOP853 at rtol 1e-13
    assert_eq!(st.switches, 2, "{st:?}");
    assert!(apart < 2e-8, "{apart:e} ({st:?})");
}

#[test]
fn where_nothing_is_stiff_the_run_is_dop853s_bit_for_bit() {
    // the seed pair with contact loss (e_r = 3e-5): events, modes, the dense output
    let mut p = Gear8Params::zhou2015();
    p.er = 3e-5;
    let m = Gear8::new(p).unwrap();
    let t_end = 40.0 * m.mesh_period();
    let opts = AdaptiveOptions { t_eval: (1..400).map(|k| k as f64 * t_end / 400.0).collect(), ..AdaptiveOptions::new(&m, 1e-9) };
    let x0 = m.static_equilibrium().unwrap();
    let (mut xa, mut xd) = (x0, x0);
    let (mut ra, mut rd) = (Recorder::new(16), Recorder::new(16));
    let sa = auto::integrate(&m, 0.0, &mut xa, t_end, &opts, &mut ra).unwrap();
    let sd = dop853::integrate(&m, 0.0, &mut xd, t_end, &opts, &mut rd).unwrap();
    assert!(sd.events > 0, "{sd:?}");
    assert_eq!(sa, sd);
    assert_eq!(xa, xd);
    assert_eq!(ra.x, rd.x);
}
