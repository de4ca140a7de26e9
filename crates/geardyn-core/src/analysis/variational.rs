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
        // A perturbation of 1e-4 in the scaled norm: round-off noise of the
        // difference stays ~1e-12 relative (below the step-size control), while
        // the truncation error is smooth and O(h^2).
        let h = 1e-4 / nv;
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
    fn switching_rates(&self, t: f64, z: &[f64], g: &mut [f64], gdot: &mut [f64]) -> bool {
        self.base.switching_rates(t, &z[..self.n], g, gdot)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{NoObserver, Observer};
    #[allow(unused_imports)]
    use crate::models::{Gear8, Gear8Params};
    use crate::solve::{propagate, Method};

    struct Count(u64);
    impl Observer for Count {
        fn observe(&mut self, _t: f64, _x: &[f64]) {}
        fn on_event(&mut self, _t: f64, _x: &[f64], _i: usize, _r: bool) {
            self.0 += 1;
        }
    }

    /// Propagates a tangent vector over an interval with contact events and
    /// compares it with central differences of the flow map itself.
    fn tangent_error(saltation: bool) -> (f64, u64) {
        let mut p = Gear8Params::zhou2015();
        p.er = 4.8e-5;
        p.cm = 4e4; // strong contact damping: a large force jump at contact changes
        let m = Gear8::new(p).unwrap();
        let mut x = m.static_equilibrium().unwrap().to_vec();
        let tm = m.mesh_period();
        // find an interval of two mesh periods that contains contact events
        let mut t0 = 0.0;
        let base = Method::dop853(&m, 1e-12);
        loop {
            let mut probe = x.clone();
            let mut c = Count(0);
            propagate(&m, t0, &mut probe, t0 + 2.0 * tm, &base, &mut c).unwrap();
            if c.0 >= 2 || t0 > 2000.0 * tm {
                break;
            }
            x = probe;
            t0 += 2.0 * tm;
        }
        let t1 = t0 + 2.0 * tm;
        let mut scale = [0.0; 16];
        m.state_scale(&mut scale);
        let v: Vec<f64> = (0..16).map(|i| scale[i] * ((i as f64) * 0.37).cos()).collect();
        // variational propagation
        let var = Variational::new(&m, 1, saltation);
        let mut z = x.clone();
        z.extend_from_slice(&v);
        let meth = Method::dop853(&var, 1e-12);
        let mut count = Count(0);
        propagate(&var, t0, &mut z, t1, &meth, &mut count).unwrap();
        // flow-map differences
        let eps = 1e-6;
        let (mut xp, mut xm) = (x.clone(), x.clone());
        for i in 0..16 {
            xp[i] += eps * v[i];
            xm[i] -= eps * v[i];
        }
        let fine = Method::dop853(&m, 1e-13);
        propagate(&m, t0, &mut xp, t1, &fine, &mut NoObserver).unwrap();
        propagate(&m, t0, &mut xm, t1, &fine, &mut NoObserver).unwrap();
        let fd: Vec<f64> = (0..16).map(|i| (xp[i] - xm[i]) / (2.0 * eps)).collect();
        let diff: Vec<f64> = (0..16).map(|i| z[16 + i] - fd[i]).collect();
        (var.norm(&diff) / var.norm(&fd), count.0)
    }

    #[test]
    fn saltation_makes_tangent_vectors_match_the_flow_map() {
        let (with, events) = tangent_error(true);
        let (without, _) = tangent_error(false);
        eprintln!("saltation check: with {with:e}, without {without:e}, events {events}");
        assert!(events >= 2, "the interval must contain contact events ({events})");
        assert!(with < 1e-8, "with saltation: relative error {with:e}"); // measured 1.4e-9
        assert!(without > 100.0 * with && without > 1e-3, "without saltation: {without:e} (with: {with:e})");
    }
}
