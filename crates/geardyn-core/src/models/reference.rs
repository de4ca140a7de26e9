//! Smooth reference systems with known solutions (for tests of integrators
//! and Lyapunov exponents).

use crate::model::{Mode, Model};

/// Damped linear oscillator x'' + 2 zeta wn x' + wn^2 x = 0.
#[derive(Clone, Copy, Debug)]
pub struct LinearOscillator {
    pub wn: f64,
    pub zeta: f64,
}

impl LinearOscillator {
    /// Exact solution from x(0) = x0, x'(0) = v0 (underdamped).
    pub fn exact(&self, t: f64, x0: f64, v0: f64) -> [f64; 2] {
        let (wn, z) = (self.wn, self.zeta);
        let wd = wn * (1.0 - z * z).sqrt();
        let a = x0;
        let b = (v0 + z * wn * x0) / wd;
        let e = (-z * wn * t).exp();
        let (s, c) = (wd * t).sin_cos();
        let x = e * (a * c + b * s);
        let v = -z * wn * x + e * (-a * wd * s + b * wd * c);
        [x, v]
    }
}

impl Model for LinearOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], _mode: Mode, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -2.0 * self.zeta * self.wn * x[1] - self.wn * self.wn * x[0];
    }
}

/// The Lorenz system.
#[derive(Clone, Copy, Debug)]
pub struct Lorenz {
    pub sigma: f64,
    pub rho: f64,
    pub beta: f64,
}

impl Default for Lorenz {
    fn default() -> Self {
        Self { sigma: 10.0, rho: 28.0, beta: 8.0 / 3.0 }
    }
}

impl Model for Lorenz {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, _t: f64, x: &[f64], _mode: Mode, dx: &mut [f64]) {
        dx[0] = self.sigma * (x[1] - x[0]);
        dx[1] = x[0] * (self.rho - x[2]) - x[1];
        dx[2] = x[0] * x[1] - self.beta * x[2];
    }
}

/// Harmonically forced damped oscillator x'' + 2 zeta wn x' + wn^2 x = f cos(w t).
#[derive(Clone, Copy, Debug)]
pub struct ForcedOscillator {
    pub wn: f64,
    pub zeta: f64,
    pub f: f64,
    pub w: f64,
}

impl ForcedOscillator {
    /// The periodic steady state (x, x') at time t.
    pub fn steady(&self, t: f64) -> [f64; 2] {
        let (wn, z, w) = (self.wn, self.zeta, self.w);
        let re = wn * wn - w * w;
        let im = 2.0 * z * wn * w;
        let den = re * re + im * im;
        // x = Re{ f / (re + i im) e^{i w t} }
        let (a, b) = (self.f * re / den, -self.f * im / den);
        let (s, c) = (w * t).sin_cos();
        [a * c - b * s, -w * (a * s + b * c)]
    }
}

impl Model for ForcedOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, x: &[f64], _mode: Mode, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -2.0 * self.zeta * self.wn * x[1] - self.wn * self.wn * x[0] + self.f * (self.w * t).cos();
    }
}
