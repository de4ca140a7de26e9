//! The classic dimensionless single-DOF spur gear pair with backlash
//! (Kahraman & Singh, JSV 146(1), 1991), as transcribed in public code
//! (docs/model.md section 5):
//!
//! ```text
//! x'' + 2 zeta x' + k(tau) f(x) = F_m + sum_i F_ti (i Omega)^2 cos(i Omega tau),
//! k(tau) = 1 + sum_j a_j cos(j Omega tau),
//! f(x) = x - b (x > b), 0 (|x| <= b), x + b (x < -b),
//! ```
//!
//! with x the dimensionless dynamic transmission error and tau the
//! dimensionless time (the `t` of [`Model`]). The viscous term 2 zeta x' acts at
//! all times (it is viscous on the relative coordinate in the original). The
//! fluctuating forcing is -e''(tau) of the dimensionless static transmission
//! error e(tau) = sum_i F_ti cos(i Omega tau), reported as the `ste` observable.
//!
//! State: `[x, dx]`. The documented start state is at rest at 0
//! ([`Sdof::start_state`]): inside the backlash gap for b > 0.

use super::mesh::{self, MeshDamping};
use crate::error::{GearError, Result};
use crate::model::{Mode, Model};
use std::f64::consts::PI;

/// Names of the 2 state components.
pub const STATE_NAMES: [&str; 2] = ["x", "dx"];

/// Names of the observables returned by [`Model::observe`].
pub const OBSERVABLES: [&str; 5] = ["delta", "delta_dot", "mesh_force", "stiffness", "ste"];

/// Dimensionless parameters of the single-DOF gear pair.
#[derive(Clone, Debug, PartialEq)]
pub struct SdofParams {
    /// Damping ratio zeta (>= 0).
    pub zeta: f64,
    /// Mean load F_m.
    pub fm: f64,
    /// Dimensionless mesh frequency Omega (> 0).
    pub omega: f64,
    /// Dimensionless half backlash b (>= 0).
    pub b: f64,
    /// Stiffness harmonics a_j: k = 1 + sum_j a_j cos(j Omega tau), j = 1, 2, ...
    pub k_cos: Vec<f64>,
    /// Transmission error harmonics F_ti: forcing sum_i F_ti (i Omega)^2 cos(i Omega tau).
    pub ft: Vec<f64>,
}

impl SdofParams {
    /// The values of Kahraman & Singh (1991) as in docs/model.md: zeta = 0.05,
    /// F_m = 0.1, Omega = 0.5, b = 1, a = (-0.2, -0.1, -0.05), F_t = (0.01, 0.004, 0.002).
    pub fn kahraman_singh1991() -> Self {
        Self {
            zeta: 0.05,
            fm: 0.1,
            omega: 0.5,
            b: 1.0,
            k_cos: vec![-0.2, -0.1, -0.05],
            ft: vec![0.01, 0.004, 0.002],
        }
    }
}

impl Default for SdofParams {
    fn default() -> Self {
        Self::kahraman_singh1991()
    }
}

/// The single-DOF model.
#[derive(Clone, Debug)]
pub struct Sdof {
    pub p: SdofParams,
}

impl Sdof {
    pub fn new(p: SdofParams) -> Result<Self> {
        let bad = |field: &str, value: f64, allowed: &str| GearError::InvalidParameter {
            field: field.into(),
            value: format!("{value}"),
            allowed: allowed.into(),
        };
        if !(p.zeta >= 0.0 && p.zeta.is_finite()) {
            return Err(bad("zeta", p.zeta, "a finite damping ratio >= 0"));
        }
        if !(p.omega > 0.0 && p.omega.is_finite()) {
            return Err(bad("omega", p.omega, "a finite frequency > 0"));
        }
        if !(p.b >= 0.0 && p.b.is_finite()) {
            return Err(bad("b", p.b, "a finite half backlash >= 0"));
        }
        if !p.fm.is_finite() {
            return Err(bad("fm", p.fm, "a finite mean load"));
        }
        if let Some(v) = p.k_cos.iter().find(|v| !v.is_finite()) {
            return Err(bad("k_cos", *v, "finite stiffness harmonics"));
        }
        if let Some(v) = p.ft.iter().find(|v| !v.is_finite()) {
            return Err(bad("ft", *v, "finite transmission error harmonics"));
        }
        Ok(Self { p })
    }

    /// The documented start state: at rest at x = 0.
    pub fn start_state(&self) -> [f64; 2] {
        [0.0, 0.0]
    }

    /// Period of the excitation 2 pi / Omega (dimensionless time).
    pub fn excitation_period(&self) -> f64 {
        2.0 * PI / self.p.omega
    }

    /// Mesh period: the same as the excitation period, 2 pi / Omega.
    pub fn mesh_period(&self) -> f64 {
        self.excitation_period()
    }

    /// Mesh stiffness k(tau) = 1 + sum_j a_j cos(j Omega tau).
    #[inline]
    pub fn stiffness(&self, tau: f64) -> f64 {
        let th = self.p.omega * tau;
        let mut k = 1.0;
        for (j, a) in self.p.k_cos.iter().enumerate() {
            k += a * ((j as f64 + 1.0) * th).cos();
        }
        k
    }

    /// Right-hand side forcing F_m + sum_i F_ti (i Omega)^2 cos(i Omega tau).
    #[inline]
    pub fn forcing(&self, tau: f64) -> f64 {
        let mut f = self.p.fm;
        for (i, a) in self.p.ft.iter().enumerate() {
            let w = (i as f64 + 1.0) * self.p.omega;
            f += a * w * w * (w * tau).cos();
        }
        f
    }

    /// Static transmission error e(tau) = sum_i F_ti cos(i Omega tau), whose
    /// -e'' is the fluctuating part of [`Sdof::forcing`].
    #[inline]
    pub fn ste(&self, tau: f64) -> f64 {
        let mut e = 0.0;
        for (i, a) in self.p.ft.iter().enumerate() {
            e += a * ((i as f64 + 1.0) * self.p.omega * tau).cos();
        }
        e
    }

    /// Relative displacement and rate: (x, x').
    #[inline]
    pub fn delta(&self, _t: f64, x: &[f64]) -> (f64, f64) {
        (x[0], x[1])
    }

    /// Restoring force k(tau) f(x) for a frozen contact state (no damping).
    #[inline]
    pub fn mesh_force(&self, t: f64, x: &[f64], mode: Mode) -> f64 {
        mesh::mesh_force(mesh::contact(mode.signs, 0), x[0], 0.0, self.stiffness(t), 0.0, self.p.b, MeshDamping::ContactOnly)
    }

    fn length_scale(&self) -> f64 {
        if self.p.b > 0.0 {
            self.p.b
        } else {
            1.0
        }
    }
}

impl Model for Sdof {
    fn dim(&self) -> usize {
        2
    }

    fn n_switch(&self) -> usize {
        2
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], mode: Mode, dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = self.forcing(t) - 2.0 * self.p.zeta * x[1] - self.mesh_force(t, x, mode);
    }

    #[inline]
    fn switching(&self, _t: f64, x: &[f64], g: &mut [f64]) {
        g[0] = x[0] - self.p.b;
        g[1] = x[0] + self.p.b;
    }

    #[inline]
    fn switching_rates(&self, _t: f64, x: &[f64], g: &mut [f64], gdot: &mut [f64]) -> bool {
        g[0] = x[0] - self.p.b;
        g[1] = x[0] + self.p.b;
        gdot[0] = x[1];
        gdot[1] = x[1];
        true
    }

    fn switching_gradient(&self, _t: f64, _x: &[f64], _i: usize, grad: &mut [f64]) -> f64 {
        grad[0] = 1.0;
        grad[1] = 0.0;
        0.0
    }

    /// Both switching functions bound the backlash of the one mesh.
    fn contact_surface(&self, i: usize) -> usize {
        mesh::mesh_of_switch(i)
    }

    fn state_scale(&self, scale: &mut [f64]) {
        let l = self.length_scale();
        scale[0] = l;
        scale[1] = l * self.p.omega;
    }

    fn state_names(&self) -> Vec<String> {
        STATE_NAMES.iter().map(|s| s.to_string()).collect()
    }

    fn observable_names(&self) -> Vec<String> {
        OBSERVABLES.iter().map(|s| s.to_string()).collect()
    }

    fn observe(&self, t: f64, x: &[f64], out: &mut [f64]) {
        let mode = self.mode_at(t, x);
        out[0] = x[0];
        out[1] = x[1];
        out[2] = self.mesh_force(t, x, mode);
        out[3] = self.stiffness(t);
        out[4] = self.ste(t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::rk4::{integrate, Rk4Options};
    use crate::integrate::Recorder;

    #[test]
    fn linear_limit_matches_exact_step_response() {
        // b = 0, k = 1, no forcing fluctuation: x'' + 2 zeta x' + x = F_m from rest at 0,
        // x = F_m (1 - e^{-zeta t} (cos wd t + zeta / wd sin wd t)).
        let p = SdofParams { b: 0.0, k_cos: vec![], ft: vec![], ..SdofParams::kahraman_singh1991() };
        let (z, fm) = (p.zeta, p.fm);
        let m = Sdof::new(p).unwrap();
        let mut x = m.start_state();
        let mut rec = Recorder::new(2);
        integrate(&m, 0.0, &mut x, 30.0, &Rk4Options { save_every: 10, ..Rk4Options::new(0.01) }, &mut rec).unwrap();
        assert!(rec.len() > 100);
        let wd = (1.0 - z * z).sqrt();
        let mut max_err: f64 = 0.0;
        for (i, &t) in rec.t.iter().enumerate() {
            let e = (-z * t).exp();
            let (s, c) = (wd * t).sin_cos();
            let xe = fm * (1.0 - e * (c + z / wd * s));
            let ve = fm * e * s / wd;
            max_err = max_err.max((rec.x[2 * i] - xe).abs()).max((rec.x[2 * i + 1] - ve).abs());
        }
        assert!(max_err < 1e-9 * fm, "max error {max_err}");
    }

    #[test]
    fn forcing_and_stiffness_at_a_given_tau() {
        let m = Sdof::new(SdofParams::kahraman_singh1991()).unwrap();
        let tau: f64 = 1.234;
        let w = 0.5 * tau;
        let k = 1.0 - 0.2 * w.cos() - 0.1 * (2.0 * w).cos() - 0.05 * (3.0 * w).cos();
        let f = 0.1 + 0.01 * 0.25 * w.cos() + 0.004 * 1.0 * (2.0 * w).cos() + 0.002 * 2.25 * (3.0 * w).cos();
        assert!((m.stiffness(tau) - k).abs() < 1e-15, "k {} vs {k}", m.stiffness(tau));
        assert!((m.forcing(tau) - f).abs() < 1e-15, "F {} vs {f}", m.forcing(tau));
        // drive-side and back-side contact, through rhs
        for (xv, fx) in [(2.5, 1.5), (-3.0, -2.0)] {
            let x = [xv, 0.7];
            let mode = m.mode_at(tau, &x);
            assert_eq!(mesh::contact(mode.signs, 0), if xv > 0.0 { 1 } else { -1 });
            let mut dx = [0.0; 2];
            m.rhs(tau, &x, mode, &mut dx);
            assert_eq!(dx[0], 0.7);
            let expect = f - 2.0 * 0.05 * 0.7 - k * fx;
            assert!((dx[1] - expect).abs() < 1e-14, "x'' {} vs {expect}", dx[1]);
        }
    }

    #[test]
    fn dead_zone_force_is_zero_inside_gap() {
        let m = Sdof::new(SdofParams::kahraman_singh1991()).unwrap();
        let tau = 2.0;
        for xv in [-0.999, -0.3, 0.0, 0.5, 0.999] {
            let x = [xv, -0.4];
            let mode = m.mode_at(tau, &x);
            assert_eq!(mesh::contact(mode.signs, 0), 0);
            assert_eq!(m.mesh_force(tau, &x, mode), 0.0);
            let mut dx = [0.0; 2];
            m.rhs(tau, &x, mode, &mut dx);
            // only forcing and damping remain
            assert!((dx[1] - (m.forcing(tau) + 2.0 * 0.05 * 0.4)).abs() < 1e-15);
            let mut obs = [0.0; 5];
            m.observe(tau, &x, &mut obs);
            assert_eq!(obs[2], 0.0);
        }
    }

    #[test]
    fn invalid_parameters_are_rejected() {
        let base = SdofParams::kahraman_singh1991();
        assert!(Sdof::new(SdofParams { omega: 0.0, ..base.clone() }).is_err());
        assert!(Sdof::new(SdofParams { zeta: -0.1, ..base.clone() }).is_err());
        assert!(Sdof::new(SdofParams { b: -1.0, ..base.clone() }).is_err());
        assert!(Sdof::new(SdofParams { ft: vec![f64::NAN], ..base.clone() }).is_err());
        assert!(Sdof::new(base).is_ok());
    }
}

impl Sdof {
    /// The facts of this model: dimensionless, no rotation; one excitation
    /// period 2 pi / Omega stands for a "revolution" (called a period).
    pub fn facts(&self) -> crate::facts::ModelFacts {
        use crate::facts::DIMENSIONLESS;
        let t = self.excitation_period();
        crate::facts::ModelFacts {
            display_name: "SDOF gear pair (dimensionless)",
            states: crate::facts::quantities(&STATE_NAMES, |_| DIMENSIONLESS),
            observables: crate::facts::quantities(&OBSERVABLES, |_| DIMENSIONLESS),
            time_unit: DIMENSIONLESS,
            rotation_frequency: None,
            driven_frequency: None,
            mesh_frequency: self.p.omega / (2.0 * PI),
            mesh_period: self.mesh_period(),
            default_coordinate: "x".into(),
            drive_angle: None,
            poincare_period: t,
            excitation_periods: vec![t],
            revolution_period: t,
            revolution_word: "periods",
            max_spectrum_order: 4.0,
        }
    }
}

impl super::gear_model::GearModel for Sdof {
    fn facts(&self) -> crate::facts::ModelFacts {
        Sdof::facts(self)
    }
    fn initial_state(&self) -> Result<Vec<f64>> {
        Ok(self.start_state().to_vec())
    }
    fn mesh_period(&self) -> f64 {
        Sdof::mesh_period(self)
    }
    fn excitation_period(&self) -> f64 {
        Sdof::excitation_period(self)
    }
    fn revolution_period(&self) -> f64 {
        Sdof::excitation_period(self)
    }
}
