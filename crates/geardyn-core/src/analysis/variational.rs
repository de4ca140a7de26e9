//! Variational equations: a model integrated together with `k` tangent
//! vectors, `v' = J(t, x; mode) v`, with the saltation matrix applied at every
//! crossing of a switching surface.
//!
//! The Jacobian is the one of the frozen mode (the piecewise Jacobian). It is
//! applied to each tangent vector by a central directional difference of the
//! model's own right-hand side (two evaluations per vector and stage, no
//! Jacobian code per model), or, where the difference loses digits, by the
//! model's closed-form product [`Model::jvp`] (the gear models have one).
//!
//! The difference perturbs the state by `1e-4` in the scaled norm. Its
//! round-off is that of the perturbed state, about `2^-53 |x_i| / 1e-4` of the
//! derivative for a component at `|x_i|` state scales: ~1e-11 for the seed's
//! vibration (up to ~6 scales), but the free rotation of a gear train carries
//! its angles far from 0 (the rigid oscillation of an unequal pair is 0.09 rad
//! = 225 scales, a drifting train any angle). That noise, a few times `rtol`,
//! is not smooth in time and makes the step size collapse. So the product is
//! taken in closed form as soon as any component exceeds
//! [`EXACT_ABOVE_SCALES`] scales; below, the difference (bit for bit the
//! results of earlier versions).
//!
//! At a state event on `g_i = 0` with vector fields `f-`
//! (before) and `f+` (after), tangent vectors jump by the saltation matrix
//!
//! `S = I + (f+ - f-) n^T / (n . f- + dg_i/dt)`,  `n = grad_x g_i`,
//!
//! (Aizerman & Gantmakher 1958; Muller 1995; Leine & Nijmeijer 2004). Time
//! breaks of the excitation need none: their surface `t = const` has no state
//! gradient.

use crate::model::{Mode, Model};

/// Largest state dimension of a wrapped model (a gear train with planetary
/// stages: 6 states per body; the work arrays of this size live on the stack).
pub const MAX_DIM: usize = 128;

/// Size of the state (largest `|x_i| / scale_i`) above which the tangent
/// vectors are propagated with the model's closed-form [`Model::jvp`] instead
/// of the directional difference (whose round-off there reaches ~4e-11).
pub const EXACT_ABOVE_SCALES: f64 = 16.0;

/// A model with `k` tangent vectors appended to its state.
pub struct Variational<'a, M: Model + ?Sized> {
    pub base: &'a M,
    pub k: usize,
    /// Apply the saltation matrix at state events (turn off only to show why it is needed).
    pub saltation: bool,
    /// State size (largest `|x_i| / scale_i`) above which [`Model::jvp`] is used
    /// where the model has it; [`EXACT_ABOVE_SCALES`] by default (0: always,
    /// infinity: never).
    pub exact_above: f64,
    n: usize,
    scale: [f64; MAX_DIM],
}

impl<'a, M: Model + ?Sized> Variational<'a, M> {
    pub fn new(base: &'a M, k: usize, saltation: bool) -> Self {
        let n = base.dim();
        assert!(n <= MAX_DIM, "variational equations support models up to {MAX_DIM} states");
        let mut scale = [1.0; MAX_DIM];
        base.state_scale(&mut scale[..n]);
        let exact_above = if base.jvp_everywhere() { 0.0 } else { EXACT_ABOVE_SCALES };
        Self { base, k, saltation, exact_above, n, scale }
    }

    /// Whether the state is larger than `exact_above` state scales in some component.
    #[inline]
    fn is_large(&self, x: &[f64]) -> bool {
        x.iter().zip(&self.scale[..self.n]).any(|(a, s)| a.abs() >= self.exact_above * s)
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
        let exact = self.is_large(x);
        for j in 0..self.k {
            let (v, dv) = (&vs[j * n..(j + 1) * n], &mut dvs[j * n..(j + 1) * n]);
            if !(exact && self.base.jvp(t, x, mode, v, dv)) {
                self.directional(t, x, mode, v, dv);
            }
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
    fn contact_surface(&self, i: usize) -> usize {
        self.base.contact_surface(i)
    }
    fn time_span(&self) -> (f64, f64) {
        self.base.time_span()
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
pub(crate) mod tests {
    use super::*;
    use crate::integrate::{NoObserver, Observer};
    #[allow(unused_imports)]
    use crate::models::{Gear8, Gear8Params};
    use crate::solve::{propagate, Solver};

    struct Count(u64);
    impl Observer for Count {
        fn observe(&mut self, _t: f64, _x: &[f64]) {}
        fn on_event(&mut self, _t: f64, _x: &[f64], _i: usize, _r: bool) {
            self.0 += 1;
        }
    }

    /// A state and time from which the next two mesh periods contain contact events.
    fn event_interval(m: &Gear8) -> (f64, Vec<f64>) {
        let mut x = m.static_equilibrium().unwrap().to_vec();
        let tm = m.mesh_period();
        let mut t0 = 0.0;
        let base = Solver::dop853(m, 1e-12);
        loop {
            let mut probe = x.clone();
            let mut c = Count(0);
            propagate(m, t0, &mut probe, t0 + 2.0 * tm, &base, &mut c).unwrap();
            if c.0 >= 2 || t0 > 2000.0 * tm {
                return (t0, x);
            }
            x = probe;
            t0 += 2.0 * tm;
        }
    }

    /// The tangent vector `v` at `(t0, x)` propagated over two mesh periods, and the events.
    fn propagate_tangent(m: &Gear8, t0: f64, x: &[f64], v: &[f64], saltation: bool) -> (Vec<f64>, u64) {
        let var = Variational::new(m, 1, saltation);
        let mut z = x.to_vec();
        z.extend_from_slice(v);
        let mut count = Count(0);
        propagate(&var, t0, &mut z, t0 + 2.0 * m.mesh_period(), &Solver::dop853(&var, 1e-12), &mut count).unwrap();
        (z[16..].to_vec(), count.0)
    }

    fn test_direction(m: &Gear8) -> Vec<f64> {
        let mut scale = [0.0; 16];
        m.state_scale(&mut scale);
        (0..16).map(|i| scale[i] * ((i as f64) * 0.37).cos()).collect()
    }

    /// Propagates a tangent vector over an interval with contact events and
    /// compares it with central differences (step `eps` in the scaled norm) of
    /// the flow map itself, from the state found turned by `offset` rad.
    fn tangent_error(mut p: Gear8Params, offset: f64, saltation: bool, eps: f64) -> (f64, u64) {
        p.cm = 4e4; // strong contact damping: a large force jump at contact changes
        let m = Gear8::new(p).unwrap();
        let (t0, mut x) = event_interval(&m);
        turn(&m, &mut x, offset);
        let v = test_direction(&m);
        let (mut xp, mut xm) = (x.clone(), x.clone());
        for i in 0..16 {
            xp[i] += eps * v[i];
            xm[i] -= eps * v[i];
        }
        // the direction the rounded perturbed states really differ by
        let v: Vec<f64> = (0..16).map(|i| (xp[i] - xm[i]) / (2.0 * eps)).collect();
        let (tangent, events) = propagate_tangent(&m, t0, &x, &v, saltation);
        // flow-map differences
        let fine = Solver::dop853(&m, 1e-13);
        let t1 = t0 + 2.0 * m.mesh_period();
        propagate(&m, t0, &mut xp, t1, &fine, &mut NoObserver).unwrap();
        propagate(&m, t0, &mut xm, t1, &fine, &mut NoObserver).unwrap();
        let fd: Vec<f64> = (0..16).map(|i| (xp[i] - xm[i]) / (2.0 * eps)).collect();
        let diff: Vec<f64> = (0..16).map(|i| tangent[i] - fd[i]).collect();
        let var = Variational::new(&m, 1, saltation);
        (var.norm(&diff) / var.norm(&fd), events)
    }

    fn chaotic_seed() -> Gear8Params {
        let mut p = Gear8Params::zhou2015();
        p.er = 4.8e-5;
        p
    }

    /// The seed's pair with z2 = 40 (rb2 = 0.2 m, m2 = 200 kg, J2 = 4 kg m^2,
    /// balanced mean torques, Tlr = 600 N m): a rigid oscillation of 0.09 rad.
    pub(crate) fn unequal() -> Gear8Params {
        let mut p = Gear8Params::zhou2015();
        (p.z2, p.rb2, p.m2, p.J2, p.Tlm, p.Tlr) = (40, 0.2, 200.0, 4.0, 800.0, 600.0);
        p
    }

    /// Turns the whole train by `a` rad of gear 1 (the rigid-body direction).
    pub(crate) fn turn(m: &Gear8, x: &mut [f64], a: f64) {
        let r = m.p.rb1 / m.p.rb2;
        for (i, f) in [(0, 1.0), (3, 1.0), (6, r), (7, r)] {
            x[i] += a * f;
        }
    }

    #[test]
    fn directional_difference_loses_digits_at_large_angles_the_product_does_not() {
        // the reason for the closed-form product: at a state turned by 1 rad the
        // difference of rhs is off by ~1e-8 relative; at the seed's angles by ~1e-11
        let m = Gear8::new(unequal()).unwrap();
        let mut scale = [0.0; 16];
        m.state_scale(&mut scale);
        let x0 = m.static_equilibrium().unwrap();
        let v: Vec<f64> = (0..16).map(|i| scale[i] * ((i as f64) * 0.37).cos()).collect();
        let mut fd_err = [0.0; 2];
        for (j, a) in [0.0, 1.0].into_iter().enumerate() {
            let mut x = x0;
            turn(&m, &mut x, a);
            let (t, mode) = (0.0123, Mode { signs: crate::models::mesh::signs_of_contact(0, 1), phase: 0 });
            let var = Variational::new(&m, 1, true);
            let (mut exact, mut diff) = ([0.0; 16], [0.0; 16]);
            assert!(m.jvp(t, &x, mode, &v, &mut exact));
            var.directional(t, &x, mode, &v, &mut diff);
            let e: Vec<f64> = (0..16).map(|i| (exact[i] - diff[i]) / scale[i]).collect();
            let r: Vec<f64> = (0..16).map(|i| exact[i] / scale[i]).collect();
            fd_err[j] = e.iter().map(|a| a * a).sum::<f64>().sqrt() / r.iter().map(|a| a * a).sum::<f64>().sqrt();
        }
        eprintln!("directional difference vs closed form: {:e} at 0 rad, {:e} at 1 rad", fd_err[0], fd_err[1]);
        // measured: 4.0e-12 at 0 rad, 5.8e-9 at 1 rad
        assert!(fd_err[0] < 3e-11 && fd_err[1] > 100.0 * fd_err[0], "{fd_err:?}");
    }

    #[test]
    fn a_solver_for_the_tangent_system_rebuilds_its_absolute_tolerances() {
        // for a wrapped model of another dimension (the state and 2 tangent vectors)
        let mut p = Gear8Params::zhou2015();
        p.er = 4.8e-5;
        let m = Gear8::new(p).unwrap();
        let d = Solver::dop853(&m, 1e-7);
        let v = Variational::new(&m, 2, true);
        match d.for_model(&v) {
            Solver::Dop853(o) => {
                assert_eq!(o.atol.len(), 48);
                assert_eq!(o.atol, crate::integrate::dop853::default_atol(&v, 1e-7));
                assert_eq!(o.rtol, 1e-7);
            }
            _ => unreachable!(),
        }
    }

    #[test]
    fn saltation_makes_tangent_vectors_match_the_flow_map() {
        let (with, events) = tangent_error(chaotic_seed(), 0.0, true, 1e-6);
        let (without, _) = tangent_error(chaotic_seed(), 0.0, false, 1e-6);
        eprintln!("saltation check: with {with:e}, without {without:e}, events {events}");
        assert!(events >= 2, "the interval must contain contact events ({events})");
        assert!(with < 1e-8, "with saltation: relative error {with:e}"); // measured 1.4e-9
        assert!(without > 100.0 * with && without > 1e-3, "without saltation: {without:e} (with: {with:e})");
    }

    #[test]
    fn tangent_vectors_match_the_flow_map_far_from_zero_angle() {
        // the unequal pair (eccentric gears, impacts at e_r = 4.8e-5) turned by 0,
        // 1 and 10 rad. The flow-map differences themselves lose digits there (the
        // rounding of rb1 th1 - rb2 th2 in both trajectories, ~1e-16 rad): the
        // step balances it against their truncation (measured at 1 rad: 1.1e-6 at
        // eps 1e-6, 6.8e-8 at 1e-5, 6.3e-8 at 1e-4, 6.0e-6 at 1e-3)
        let mut p = unequal();
        p.er = 4.8e-5;
        for (offset, eps, measured) in [(0.0, 1e-6, 5.4e-9), (1.0, 1e-5, 6.8e-8), (10.0, 1e-4, 5.8e-8)] {
            let (err, events) = tangent_error(p.clone(), offset, true, eps);
            eprintln!("unequal pair turned by {offset} rad: tangent vs flow map {err:e} (measured {measured:e}), events {events}");
            assert!(events >= 2, "the interval must contain contact events ({events})");
            assert!(err < 5.0 * measured, "offset {offset} rad: relative error {err:e}");
        }
    }

    #[test]
    fn tangent_vectors_of_a_turned_train_are_those_of_the_unturned_one() {
        // without eccentricity a turn is an exact symmetry: the tangent vector after
        // two mesh periods with impacts is the same at 0, 1 and 10 rad to the
        // integration accuracy, a check free of the flow-map differences' noise
        let mut p = unequal();
        (p.er, p.rho1, p.rho2, p.cm) = (4.8e-5, 0.0, 0.0, 4e4);
        let m = Gear8::new(p).unwrap();
        let (t0, x) = event_interval(&m);
        let v = test_direction(&m);
        let (v0, _) = propagate_tangent(&m, t0, &x, &v, true);
        let var = Variational::new(&m, 1, true);
        for offset in [1.0, 10.0] {
            let mut y = x.clone();
            turn(&m, &mut y, offset);
            let (w, events) = propagate_tangent(&m, t0, &y, &v, true);
            let d: Vec<f64> = (0..16).map(|i| w[i] - v0[i]).collect();
            let rel = var.norm(&d) / var.norm(&v0);
            eprintln!("turned by {offset} rad: tangent differs by {rel:e}, events {events}");
            // measured: 9.4e-12 at 1 rad, 1.2e-11 at 10 rad (with the directional
            // difference instead: 6.4e-10 and 9.6e-9, and 100x the run time)
            assert!(events >= 2 && rel < 1e-10, "offset {offset} rad: {rel:e}");
        }
    }
}
