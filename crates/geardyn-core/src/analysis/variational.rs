//! Variational equations: a model integrated together with `k` tangent
//! vectors, `v' = J(t, x; mode) v`, with the saltation matrix applied at every
//! crossing of a switching surface.
//!
//! The Jacobian is the one of the frozen mode (the piecewise Jacobian), applied
//! to each tangent vector by a central directional difference of the model's
//! own right-hand side (two evaluations per vector and stage, no Jacobian
//! code per model). At a state event on `g_i = 0` with vector fields `f-`
//! (before) and `f+` (after), tangent vectors jump by the saltation matrix
//!
//! `S = I + (f+ - f-) n^T / (n . f- + dg_i/dt)`,  `n = grad_x g_i`,
//!
//! (Aizerman & Gantmakher 1958; Muller 1995; Leine & Nijmeijer 2004). Time
//! breaks of the excitation need none: their surface `t = const` has no state
//! gradient.

use crate::model::{Mode, Model};

/// Largest state dimension of a wrapped model.
pub const MAX_DIM: usize = 32;

/// A model with `k` tangent vectors appended to its state.
pub struct Variational<'a, M: Model + ?Sized> {
    pub base: &'a M,
    pub k: usize,
    /// Apply the saltation matrix at state events (turn off only to show why it is needed).
    pub saltation: bool,
    n: usize,
    scale: [f64; MAX_DIM],
}

impl<'a, M: Model + ?Sized> Variational<'a, M> {
    pub fn new(base: &'a M, k: usize, saltation: bool) -> Self {
        let n = base.dim();
        assert!(n <= MAX_DIM, "variational equations support models up to {MAX_DIM} states");
        let mut scale = [1.0; MAX_DIM];
        base.state_scale(&mut scale[..n]);
        Self { base, k, saltation, n, scale }
    }

    /// Scaled Euclidean norm of a tangent vector.
    #[inline]
    pub fn norm(&self, v: &[f64]) -> f64 {
        v.iter().zip(&self.scale[..self.n]).map(|(a, s)| (a / s) * (a / s)).sum::<f64>().sqrt()
    }

    /// Scaled inner product.
    #[inline]
    pub fn dot(&self, a: &[f64], b: &[f64]) -> f64 {
        (0..self.n).map(|i| a[i] * b[i] / (self.scale[i] * self.scale[i])).sum()
    }

    fn directional(&self, t: f64, x: &[f64], mode: Mode, v: &[f64], out: &mut [f64]) {
        let n = self.n;
        let nv = self.norm(v);
        if nv == 0.0 || !nv.is_finite() {
            out[..n].iter_mut().for_each(|o| *o = 0.0);
            return;
        }
        let h = 1e-7 / nv;
        let (mut xp, mut xm) = ([0.0; MAX_DIM], [0.0; MAX_DIM]);
        let (mut fp, mut fm) = ([0.0; MAX_DIM], [0.0; MAX_DIM]);
        for i in 0..n {
            xp[i] = x[i] + h * v[i];
            xm[i] = x[i] - h * v[i];
        }
        self.base.rhs(t, &xp[..n], mode, &mut fp[..n]);
        self.base.rhs(t, &xm[..n], mode, &mut fm[..n]);
        for i in 0..n {
            out[i] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
}

impl<M: Model + ?Sized> Model for Variational<'_, M> {
    fn dim(&self) -> usize {
        self.n * (1 + self.k)
    }
    fn n_switch(&self) -> usize {
        self.base.n_switch()
    }
    fn rhs(&self, t: f64, z: &[f64], mode: Mode, dz: &mut [f64]) {
        let n = self.n;
        let (x, vs) = z.split_at(n);
        let (dx, dvs) = dz.split_at_mut(n);
        self.base.rhs(t, x, mode, dx);
        for j in 0..self.k {
            self.directional(t, x, mode, &vs[j * n..(j + 1) * n], &mut dvs[j * n..(j + 1) * n]);
        }
    }
    fn rhs_plain(&self, t: f64, z: &[f64], dz: &mut [f64]) {
        let mode = self.base.mode_at(t, &z[..self.n]);
        self.rhs(t, z, mode, dz);
    }
    fn switching(&self, t: f64, z: &[f64], g: &mut [f64]) {
        self.base.switching(t, &z[..self.n], g)
    }
    fn contact_from_signs(&self, above: &[bool]) -> i8 {
        self.base.contact_from_signs(above)
    }
    fn time_phase(&self, t: f64) -> u32 {
        self.base.time_phase(t)
    }
    fn next_time_break(&self, t: f64) -> f64 {
        self.base.next_time_break(t)
    }
    fn state_scale(&self, scale: &mut [f64]) {
        for j in 0..=self.k {
            scale[j * self.n..(j + 1) * self.n].copy_from_slice(&self.scale[..self.n]);
        }
    }
    fn mode_at(&self, t: f64, z: &[f64]) -> Mode {
        self.base.mode_at(t, &z[..self.n])
    }
    fn apply_event(&self, t: f64, z: &mut [f64], i: usize, before: Mode, after: Mode) {
        let n = self.n;
        let (x, vs) = z.split_at_mut(n);
        self.base.apply_event(t, x, i, before, after);
        if !self.saltation {
            return;
        }
        let (mut fm, mut fp, mut grad) = ([0.0; MAX_DIM], [0.0; MAX_DIM], [0.0; MAX_DIM]);
        self.base.rhs(t, x, before, &mut fm[..n]);
        self.base.rhs(t, x, after, &mut fp[..n]);
        let gt = self.base.switching_gradient(t, x, i, &mut grad[..n]);
        let denom: f64 = (0..n).map(|l| grad[l] * fm[l]).sum::<f64>() + gt;
        if denom == 0.0 || !denom.is_finite() {
            return; // grazing: the saltation matrix is unbounded; leave the vectors
        }
        for j in 0..self.k {
            let v = &mut vs[j * n..(j + 1) * n];
            let a = (0..n).map(|l| grad[l] * v[l]).sum::<f64>() / denom;
            for l in 0..n {
                v[l] += a * (fp[l] - fm[l]);
            }
        }
    }
}
