//! An unbalance (record key `[[unbalance]]`, docs/model.md, "Unbalance"): a
//! point mass `m` at the radius `e` of a lateral body (a lumped body or a beam
//! node), given as `me = m e` (kg m) and the angle `phase` of the mass at
//! `phi = 0`. It turns with its body: `phi = w tau + th + phase`, `phi' = w tau' +
//! th'` (`tau` the excitation time, so that in a run-up it follows the clock as
//! the body's own eccentricity, `runup.rs`). Its force on the body's centre
//! (the rotordynamic convention: the mass is carried by the centre, its
//! motion about it is prescribed):
//!
//! ```text
//! f_x = me (phi'^2 cos(phi) + a sin(phi)),   f_y = me (phi'^2 sin(phi) - a cos(phi))
//! ```
//!
//! the centrifugal force along the eccentricity and the tangential one of the
//! nominal angular acceleration `a = (w / w_ref) alpha` of a run-up (0 at a
//! steady speed). Nothing acts on `th`: the centrifugal force passes through
//! the centre (no moment), and the moment of the tangential force, `m e^2 a`,
//! is the point mass's own polar inertia, second order in `e` and not
//! formed from `me` alone (the drive of a run-up supplies it). The part
//! `me th''` of the tangential force (the coupling of the exact eccentric body,
//! `body.rs`) is left out: the force does not depend on accelerations.
//!
//! With a kinematic body (a run-up's reference, `th'' = 0`) the force is exactly
//! the exact eccentric body's (`rho = e`, `m rho = me`) on its centre; at a
//! steady speed it is its leading term. Its mean over a revolution is zero (no
//! mean load), it has no linear part (the modes and statics do not see it)
//! and no time breaks; several unbalances on one body add up.
//!
//! On a body turning clockwise (`sense = -1`, `[speed] senses = "physical"`) the mass is at
//! `psi = -phi` in the common frame: the same force with `psi` for `phi` (`psi' = -phi'`,
//! the tangential term `me psi''` with `psi'' = -a`), `d psi / d th = -1`.

use super::{Assembly, Element, Eval, FromRecord, Tangent, ValsMut};
use crate::error::Result;
use crate::models::gear8::rotate;
use crate::train::ratio::Ratio;

/// An unbalance on a lateral body.
#[derive(Clone, Debug)]
pub struct UnbalanceEl {
    /// Its index among the record's unbalances and the body it is on.
    pub index: usize,
    pub body: usize,
    /// The body's `x`, `y` and rotation `th`.
    pub ix: usize,
    pub iy: usize,
    pub th: usize,
    /// The speed group of the body's nominal speed `w` (rad/s), its exact ratio to the
    /// reference speed and that ratio as a number (the run-up's acceleration factor).
    pub group: usize,
    pub w: f64,
    pub ratio: Ratio,
    pub order: f64,
    /// `m e` (kg m) and (sin, cos) of its phase.
    pub me: f64,
    /// The body's sense of rotation (`+1` or `-1`, `BodyEl::sense`).
    pub sense: f64,
    pub phase: (f64, f64),
    /// The label of its observables (`unbalance_fx[0]`): its index.
    pub label: String,
}

/// The rotating geometry of an unbalance: sin, cos of `phi` and `phi'`.
#[derive(Clone, Copy, Debug)]
struct Angle {
    s: f64,
    c: f64,
    dphi: f64,
}

impl UnbalanceEl {
    #[inline(always)]
    fn angle(&self, cx: &Eval) -> Angle {
        let (sw, cw) = cx.sg(self.group);
        let (s, c) = rotate(sw, cw, cx.q.at(self.th));
        let (sp, cp) = self.phase;
        // psi = sense phi: sin psi = sense sin phi, psi' = sense phi'
        Angle { s: self.sense * (s * cp + c * sp), c: c * cp - s * sp, dphi: self.sense * (self.w * cx.rate + cx.v.at(self.th)) }
    }

    /// `m e psi'^2` and the tangential `m e psi''` (`psi'' = sense a`).
    #[inline(always)]
    fn magnitudes(&self, cx: &Eval, g: &Angle) -> (f64, f64) {
        (self.me * g.dphi * g.dphi, self.sense * self.me * self.order * cx.alpha)
    }

    /// Its force `(f_x, f_y)` at `cx` (N).
    #[inline(always)]
    pub fn force(&self, cx: &Eval) -> (f64, f64) {
        let g = self.angle(cx);
        let (a, t) = self.magnitudes(cx, &g);
        (a * g.c + t * g.s, a * g.s - t * g.c)
    }
}

impl FromRecord for UnbalanceEl {
    fn from_record(a: &mut Assembly) -> Result<Vec<Self>> {
        let mut out = Vec::with_capacity(a.record.unbalances.len());
        for (index, u) in a.record.unbalances.iter().enumerate() {
            let b = &a.bodies[u.body];
            let (ix, iy) = b.xy.expect("validated: an unbalance is on a lateral body");
            let (th, w, ratio) = (b.th, b.w, b.ratio);
            let group = a.group_of(w);
            out.push(UnbalanceEl { index, body: u.body, ix, iy, th, group, w, ratio, order: w / a.w_ref, me: u.me, sense: b.sense, phase: u.phase.sin_cos(), label: index.to_string() });
        }
        Ok(out)
    }
}

impl Element for UnbalanceEl {
    fn indices_within(&self, n: usize, _slots: usize, groups: usize) -> bool {
        self.ix < n && self.iy < n && self.th < n && self.group < groups
    }

    #[inline(always)]
    fn add_forces(&self, cx: &Eval, f: &mut ValsMut) {
        let (fx, fy) = self.force(cx);
        f.add(self.ix, fx);
        f.add(self.iy, fy);
    }

    /// Along `(u, w)`: `d(sin phi) = cos(phi) u_th`, `d(cos phi) = -sin(phi) u_th`, `d(phi') = w_th`.
    #[inline(always)]
    fn add_tangent(&self, cx: &Eval, tg: &Tangent, f: &mut ValsMut, df: &mut ValsMut) {
        let g = self.angle(cx);
        let (a, t) = self.magnitudes(cx, &g);
        f.add(self.ix, a * g.c + t * g.s);
        f.add(self.iy, a * g.s - t * g.c);
        let (du, dw) = (self.sense * tg.u.at(self.th), self.sense * tg.w.at(self.th));
        let (ds, dc, da) = (g.c * du, -g.s * du, 2.0 * self.me * g.dphi * dw);
        df.add(self.ix, da * g.c + a * dc + t * ds);
        df.add(self.iy, da * g.s + a * ds - t * dc);
    }

    fn add_force_jacobian(&self, cx: &Eval, dq: &mut [f64], dv: &mut [f64]) {
        let n = cx.q.slice().len();
        let g = self.angle(cx);
        let (a, t) = self.magnitudes(cx, &g);
        // d psi / d th = d psi' / d th' = sense
        let (sn, da) = (self.sense, self.sense * 2.0 * self.me * g.dphi);
        dq[self.ix * n + self.th] += sn * (-a * g.s + t * g.c);
        dq[self.iy * n + self.th] += sn * (a * g.c + t * g.s);
        dv[self.ix * n + self.th] += da * g.c;
        dv[self.iy * n + self.th] += da * g.s;
    }

    fn quantities(&self) -> &'static [(&'static str, &'static str)] {
        &[("unbalance_fx", "N"), ("unbalance_fy", "N")]
    }

    fn label(&self) -> &str {
        &self.label
    }

    fn observe(&self, cx: &Eval, out: &mut [f64]) {
        let (fx, fy) = self.force(cx);
        out[0] = fx;
        out[1] = fy;
    }
}

#[cfg(test)]
mod tests {
    use crate::integrate::NoObserver;
    use crate::model::{Mode, Model};
    use crate::models::drive::{ProfileShape, SpeedProfile};
    use crate::models::mesh::{self, StiffnessShape};
    use crate::solve::{propagate, Solver};
    use crate::train::record::*;
    use crate::train::test_records::{harmonic_mesh, record, refused_field};
    use crate::train::work_tests::PlusWork;
    use crate::train::Train;
    use std::f64::consts::PI;

    const M: f64 = 12.0;
    const K: f64 = 4e6;

    fn disc(name: &str, kind: BodyKind, rb: f64, z: u32, m: f64, j: f64, rho: f64) -> Body {
        Body { name: name.into(), kind, j, lateral: true, mass: m, base_radius: rb, teeth: z, rho, rho_phase: 0.7, spatial: None }
    }

    fn bearing(body: usize, kx: f64, ky: f64, c: f64) -> Bearing {
        Bearing { body, kx, ky, cx: c, cy: c, rolling: None, coefficients: None }
    }

    /// A Jeffcott rotor as a train: one lateral disc on a bearing (`kx = K`, `ky = 1.5 K`), damping `c`.
    fn jeffcott(rho: f64, c: f64, unbalances: Vec<UnbalanceSpec>) -> TrainRecord {
        let bodies = vec![disc("disc", BodyKind::Rotor, 0.0, 0, M, 0.3, rho)];
        TrainRecord { speed_rpm: 3000.0, g: 0.0, unbalances, ..record(bodies, vec![bearing(0, K, 1.5 * K, c)], vec![], vec![], vec![]) }
    }

    fn state(n: usize, k: usize) -> Vec<f64> {
        (0..2 * n).map(|i| 1e-4 * ((i * 7 + k * 3) as f64 * 0.61).sin()).collect()
    }

    #[test]
    fn the_force_is_me_phi_dot_squared_along_the_unbalance_and_two_add_up() {
        let us = vec![UnbalanceSpec { body: 0, me: 2e-3, phase: 0.4 }, UnbalanceSpec { body: 0, me: 5e-4, phase: -2.1 }];
        let with = Train::new(jeffcott(0.0, 30.0, us.clone())).unwrap();
        let without = Train::new(jeffcott(0.0, 30.0, vec![])).unwrap();
        let n = with.n;
        let w = 2.0 * PI * 3000.0 / 60.0;
        let mut worst: f64 = 0.0;
        for k in 0..4 {
            let x = state(n, k);
            let t = 0.0137 + 3.1e-3 * k as f64;
            let (mut a, mut b) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
            with.rhs_plain(t, &x, &mut a);
            without.rhs_plain(t, &x, &mut b);
            // by hand: phi = w t + th + phase, phi' = w + th'
            let (th, dth) = (x[2], x[n + 2]);
            let (mut fx, mut fy) = (0.0, 0.0);
            for u in &us {
                let phi = w * t + th + u.phase;
                fx += u.me * (w + dth).powi(2) * phi.cos();
                fy += u.me * (w + dth).powi(2) * phi.sin();
            }
            let size = fx.hypot(fy) / M;
            worst = worst.max(((a[n] - b[n]) - fx / M).abs() / size).max(((a[n + 1] - b[n + 1]) - fy / M).abs() / size);
            // nothing on the rotation
            assert_eq!(a[n + 2], b[n + 2]);
            let mut obs = vec![0.0; with.observable_names().len()];
            with.observe(t, &x, &mut obs);
            assert_eq!(with.observable_names(), ["unbalance_fx[0]", "unbalance_fx[1]", "unbalance_fy[0]", "unbalance_fy[1]"]);
            worst = worst.max(((obs[0] + obs[1]) - fx).abs() / (M * size)).max(((obs[2] + obs[3]) - fy).abs() / (M * size));
        }
        eprintln!("unbalance force against the hand evaluation: {worst:e}");
        // measured 7.3e-16 (the angle w t + th + phase rotated in steps instead of one sin_cos)
        assert!(worst < 1e-14, "{worst:e}");
        // the excitation period is the disc's revolution
        assert!((with.excitation_period() - 0.02).abs() < 1e-15);
    }

    #[test]
    fn the_product_and_the_full_jacobian_match_differences() {
        let us = vec![UnbalanceSpec { body: 0, me: 2e-3, phase: 0.4 }, UnbalanceSpec { body: 0, me: 5e-4, phase: -2.1 }];
        let m = Train::new(jeffcott(0.0, 30.0, us)).unwrap();
        let n = m.dim();
        let (mut worst_fd, mut worst_col): (f64, f64) = (0.0, 0.0);
        for k in 0..3 {
            let x = state(m.n, k);
            let v: Vec<f64> = (0..n).map(|i| ((i * 5 + k) as f64 * 0.37).cos()).collect();
            let t = 0.0123 + k as f64 * 1.7e-3;
            let mode = m.mode_at(t, &x);
            let mut j = vec![0.0; n];
            assert!(m.jvp(t, &x, mode, &v, &mut j));
            // central differences along v
            let h = 1e-6;
            let (xp, xm): (Vec<f64>, Vec<f64>) = (x.iter().zip(&v).map(|(a, b)| a + h * b).collect(), x.iter().zip(&v).map(|(a, b)| a - h * b).collect());
            let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
            m.rhs(t, &xp, mode, &mut fp);
            m.rhs(t, &xm, mode, &mut fm);
            let size = j.iter().fold(0.0f64, |s, a| s.max(a.abs()));
            worst_fd = worst_fd.max(j.iter().zip(fp.iter().zip(&fm)).map(|(a, (p, q))| (a - (p - q) / (2.0 * h)).abs()).fold(0.0, f64::max) / size);
            let jac = m.jacobian(t, &x, mode);
            let jv: Vec<f64> = (0..n).map(|r| (0..n).map(|q| jac[r * n + q] * v[q]).sum()).collect();
            worst_col = worst_col.max(jv.iter().zip(&j).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / size);
        }
        eprintln!("unbalance: jvp vs differences {worst_fd:e}, full Jacobian x v vs jvp {worst_col:e}");
        // measured 9.2e-15 (central differences, h = 1e-6 along v on a state of 1e-4) and 1.9e-16
        assert!(worst_fd < 1e-13 && worst_col < 1e-15, "{worst_fd:e} {worst_col:e}");
    }

    #[test]
    fn in_a_run_up_it_is_the_kinematic_reference_bodys_own_eccentricity() {
        // the disc is the run-up's reference: its rotation is prescribed (th'' = 0), so the exact
        // eccentric body (rho) and the rho-free disc with the unbalance me = m rho (centrifugal plus
        // the ramp's tangential term) have the same equations of x, y
        let rho = 4e-5;
        let p = SpeedProfile::new(ProfileShape::Linear, 150.0, 420.0, 0.25).unwrap();
        let exact = Train::new(jeffcott(rho, 40.0, vec![])).unwrap().with_runup(p.clone()).unwrap();
        let unb = Train::new(jeffcott(0.0, 40.0, vec![UnbalanceSpec { body: 0, me: M * rho, phase: 0.7 }])).unwrap().with_runup(p).unwrap();
        let solver = |m: &Train| Solver::dop853(m, 1e-10);
        let (mut xa, mut xb) = (vec![0.0; exact.dim()], vec![0.0; unb.dim()]);
        let (mut t, mut worst, mut size): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for k in 1..=6 {
            let te = 0.05 * k as f64;
            propagate(&exact, t, &mut xa, te, &solver(&exact), &mut NoObserver).unwrap();
            propagate(&unb, t, &mut xb, te, &solver(&unb), &mut NoObserver).unwrap();
            t = te;
            for i in [0, 1] {
                worst = worst.max((xa[i] - xb[i]).abs());
                size = size.max(xa[i].abs());
            }
        }
        eprintln!("run-up: exact eccentric reference vs unbalance, x, y differ by {worst:e} m of {size:e} m");
        // measured 1.0e-17 m of 4.3e-5 m (round-off); with the ramp's tangential term left out of
        // the force the difference is 2.3e-7 m (checked once by hand)
        assert!(size > 1e-6 && worst < 1e-12 * size, "{worst:e} of {size:e}");
    }

    /// A lumped gear pair (20 / 35 teeth) on bearings, a constant mesh stiffness without backlash
    /// and without damping, no torque: unbalances on both gears.
    fn pair() -> TrainRecord {
        let mesh = MeshSpec { stiffness: StiffnessShape::Constant, phi_k: 0.0, em: 0.0, ..harmonic_mesh(0, 1, 3e8, 0.0, 0.0, 25.0) };
        TrainRecord {
            speed_rpm: 3000.0,
            g: 0.0,
            unbalances: vec![UnbalanceSpec { body: 0, me: 3e-4, phase: 0.2 }, UnbalanceSpec { body: 1, me: 8e-4, phase: 1.9 }],
            ..record(
                vec![disc("pinion", BodyKind::Gear, 0.04, 20, 1.2, 1e-3, 0.0), disc("wheel", BodyKind::Gear, 0.07, 35, 3.5, 9e-3, 0.0)],
                vec![bearing(0, 2e8, 2e8, 0.0), bearing(1, 3e8, 2.5e8, 0.0)],
                vec![],
                vec![mesh],
                vec![],
            )
        }
    }

    fn energy(tr: &Train, t: f64, x: &[f64]) -> f64 {
        let (q, v) = (&x[..tr.n], &x[tr.n..]);
        let mut e = 0.0;
        for (b, r) in tr.elements.bodies.iter().zip(&tr.record.bodies) {
            let (ix, iy) = b.xy.unwrap();
            // the rotation's kinetic energy less its nominal 1/2 J w^2 (a constant, large beside the rest)
            e += 0.5 * r.mass * (v[ix] * v[ix] + v[iy] * v[iy]) + r.j * v[b.th] * (b.w + 0.5 * v[b.th]);
        }
        for b in &tr.elements.bearings {
            e += 0.5 * (b.kx * q[b.ix] * q[b.ix] + b.ky * q[b.iy] * q[b.iy]);
        }
        let (d, _) = tr.mesh_delta(0, t, x);
        e + 0.5 * tr.record.meshes[0].km * d * d
    }

    #[test]
    fn the_energy_changes_by_the_unbalances_work() {
        let tr = Train::new(pair()).unwrap();
        let power = |t: f64, x: &[f64], _mode: Mode| {
            let mut obs = vec![0.0; tr.observable_names().len()];
            tr.observe(t, x, &mut obs);
            let names = tr.observable_names();
            let v = &x[tr.n..];
            let mut p = 0.0;
            for u in &tr.elements.unbalances {
                let fx = obs[names.iter().position(|s| *s == format!("unbalance_fx[{}]", u.index)).unwrap()];
                let fy = obs[names.iter().position(|s| *s == format!("unbalance_fy[{}]", u.index)).unwrap()];
                p += fx * v[u.ix] + fy * v[u.iy];
            }
            [p]
        };
        let w = PlusWork(&tr, power, 1e-7);
        let mut x = vec![0.0; tr.dim() + 1];
        let e0 = energy(&tr, 0.0, &x[..tr.dim()]);
        let t1 = 10.0 * tr.revolution_period();
        let mut counter = mesh::ContactCounter::new(1);
        propagate(&w, 0.0, &mut x, t1, &Solver::dop853(&w, 1e-12), &mut crate::integrate::Tee(&mut counter, NoObserver)).unwrap();
        let k = tr.dim();
        let e1 = energy(&tr, t1, &x[..k]);
        let work = x[k];
        let residual = (e1 - e0) - work;
        let size = work.abs() + (e1 - e0 - 0.0).abs();
        eprintln!("unbalanced pair: dE = {:e} J, W_u = {work:e} J, residual {residual:e} ({:e} of the terms)", e1 - e0, residual.abs() / size);
        // the unbalances do work (the undamped pair is driven through its states)
        assert!(work.abs() > 1e-6);
        // measured 4.1e-11 of the terms at rtol 1e-12 (2.4e-13 at rtol 1e-13 over 40 revolutions:
        // the integration's error, converging)
        assert!(residual.abs() < 2e-10 * size, "residual {residual:e} of {size:e}");
    }

    #[test]
    fn bad_unbalances_are_refused_by_name() {
        let field = refused_field;
        let mut r = jeffcott(0.0, 0.0, vec![UnbalanceSpec { body: 3, me: 1e-3, phase: 0.0 }]);
        assert_eq!(field(r.clone()), "unbalance[0].body");
        r.unbalances[0] = UnbalanceSpec { body: 0, me: 0.0, phase: 0.0 };
        assert_eq!(field(r.clone()), "unbalance[0].me");
        r.unbalances[0] = UnbalanceSpec { body: 0, me: 1e-3, phase: f64::NAN };
        assert_eq!(field(r.clone()), "unbalance[0].phase");
        r.unbalances[0].phase = 0.0;
        r.bodies[0].lateral = false;
        r.bearings.clear();
        assert_eq!(field(r), "unbalance[0].body");
    }
}
