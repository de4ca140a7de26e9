//! Closed-form Jacobian-vector product `J(t, x; mode) u` of an assembled
//! train ([`Model::jvp`](crate::model::Model::jvp)), for the variational
//! equations (Lyapunov exponents, flow maps with their fundamental matrix),
//! and the full Jacobian ([`Train::jacobian`]), each one loop over the
//! elements ([`super::elements`]).
//!
//! Within a frozen mode the right-hand side (`rhs.rs`) is linear in every
//! state except the eccentric terms of a lateral body (the `sin`/`cos` of its
//! angle `w t + th` and the centripetal `m rho (w + th')^2`); each mesh force
//! is linear in its `delta_j` and `delta_j'` with the frozen stiffness `k_j(t)`
//! as slope. The product is the derivative of the right-hand side term by
//! term (each element's [`Element::add_tangent`], then the inertia elements'
//! [`Element::accelerate_tangent`]): it has no rounding that grows with the
//! absolute angles, unlike a directional difference of `rhs` (the reason the
//! gear models have one too, `models/jacobian.rs`). Allocation-free: the
//! forces and their tangent are accumulated in the output itself.

use super::assembly::Train;
use super::elements::{Element, Eval, OnElement, SpinTangent, Tangent, Vals, ValsMut};
use super::rhs::Operation;
use crate::model::Mode;

/// The forces and their tangent of every element.
struct Tangents<'a, 'b, 'c> {
    cx: &'a Eval<'b>,
    tg: &'a Tangent<'b>,
    f: &'a mut ValsMut<'c>,
    df: &'a mut ValsMut<'c>,
}

impl OnElement for Tangents<'_, '_, '_> {
    #[inline(always)]
    fn on<E: Element>(&mut self, e: &E) {
        e.add_tangent(self.cx, self.tg, self.f, self.df);
    }
}

/// The inertia elements' tangent, in place.
struct AccelerateTangent<'a, 'b, 'c, 'd> {
    cx: &'a Eval<'b>,
    tg: &'a Tangent<'b>,
    f: Vals<'d>,
    df: &'a mut ValsMut<'c>,
}

impl OnElement for AccelerateTangent<'_, '_, '_, '_> {
    #[inline(always)]
    fn on<E: Element>(&mut self, e: &E) {
        e.accelerate_tangent(self.cx, self.tg, self.f, self.df);
    }
}

/// The force Jacobian of every element.
struct ForceJacobian<'a, 'b> {
    cx: &'a Eval<'b>,
    dq: &'a mut [f64],
    dv: &'a mut [f64],
}

impl OnElement for ForceJacobian<'_, '_> {
    fn on<E: Element>(&mut self, e: &E) {
        e.add_force_jacobian(self.cx, self.dq, self.dv);
    }
}

/// The Jacobian-vector product into `out` along `u`.
struct Jvp<'a>(&'a [f64], &'a mut [f64]);

impl Operation for Jvp<'_> {
    type Out = ();
    #[inline(always)]
    fn run(self, tr: &Train, cx: &Eval) {
        match tr.capacity {
            4 => tangent_in::<4>(tr, cx, self.0, self.1),
            16 => tangent_in::<16>(tr, cx, self.0, self.1),
            _ => tangent_in::<{ super::record::MAX_BODIES }>(tr, cx, self.0, self.1),
        }
    }
}

#[inline(always)]
fn tangent_in<const C: usize>(tr: &Train, cx: &Eval, u: &[f64], out: &mut [f64]) {
    let n = tr.n;
    let (up, w) = (Vals::new(&u[..n], n), Vals::new(&u[n..2 * n], n));
    let mut dspin = [SpinTangent::default(); C];
    for b in tr.elements.bodies.iter().filter(|b| b.eccentric()) {
        dspin[b.slot.min(C - 1)] = b.spin_tangent(&cx.spin(b.slot), up, w);
    }
    let tg = Tangent { u: up, w, dspin: &dspin };
    // the generalized forces f (for the eccentric blocks) in out[..n] and their
    // tangent df in out[n..], then the accelerations' tangent in place of df
    let (f, df) = out[..2 * n].split_at_mut(n);
    f.iter_mut().for_each(|a| *a = 0.0);
    df.iter_mut().for_each(|a| *a = 0.0);
    let (mut f, mut df) = (ValsMut::new(f, n), ValsMut::new(df, n));
    tr.elements.each(Tangents { cx, tg: &tg, f: &mut f, df: &mut df });
    tr.elements.each(AccelerateTangent { cx, tg: &tg, f: f.vals(), df: &mut df });
    if let Some(k) = &tr.kinematic {
        df.set(k.th, 0.0);
    }
    // a run-up's reference: its deviation's acceleration is 0 (`runup_accelerations`)
    if cx.runup {
        df.set(tr.ref_th, 0.0);
    }
    f.slice().copy_from_slice(w.slice());
}

impl Train {
    /// `out = J(t, x; mode) u` of the right-hand side in `mode` (u: positions then rates).
    pub(super) fn tangent(&self, t: f64, x: &[f64], mode: Mode, u: &[f64], out: &mut [f64]) {
        self.evaluate(t, x, Some(mode), Jvp(u, out));
    }

    /// The full Jacobian `d(rhs)/dx` (`2n x 2n`, row-major) in `mode`: every
    /// element's force Jacobian ([`Element::add_force_jacobian`]), each column
    /// through the inertia elements' tangent (a column is the tangent along a
    /// unit direction, whose only geometry is that of the body it turns).
    pub fn jacobian(&self, t: f64, x: &[f64], mode: Mode) -> Vec<f64> {
        struct Full;
        impl Operation for Full {
            type Out = Vec<f64>;
            fn run(self, tr: &Train, cx: &Eval) -> Vec<f64> {
                let n = tr.n;
                let (mut dq, mut dv) = (vec![0.0; n * n], vec![0.0; n * n]);
                tr.elements.each(ForceJacobian { cx, dq: &mut dq, dv: &mut dv });
                // the forces themselves (the eccentric blocks need them): the tangent's along 0
                let zero = vec![0.0; n];
                let mut dspin = vec![SpinTangent::default(); tr.eccentric];
                let (mut f, mut none) = (vec![0.0; n], vec![0.0; n]);
                {
                    let tg = Tangent { u: Vals::new(&zero, n), w: Vals::new(&zero, n), dspin: &dspin };
                    let (mut fv, mut nv) = (ValsMut::new(&mut f, n), ValsMut::new(&mut none, n));
                    tr.elements.each(Tangents { cx, tg: &tg, f: &mut fv, df: &mut nv });
                }
                let mut jac = vec![0.0; 4 * n * n];
                let mut e = vec![0.0; 2 * n];
                for col in 0..2 * n {
                    e.iter_mut().for_each(|v| *v = 0.0);
                    e[col] = 1.0;
                    let (up, w) = (Vals::new(&e[..n], n), Vals::new(&e[n..], n));
                    for b in tr.elements.bodies.iter().filter(|b| b.eccentric()) {
                        dspin[b.slot] = b.spin_tangent(&cx.spin(b.slot), up, w);
                    }
                    let tg = Tangent { u: up, w, dspin: &dspin };
                    let src = if col < n { &dq } else { &dv };
                    let c = col % n;
                    let mut df: Vec<f64> = (0..n).map(|r| src[r * n + c]).collect();
                    let mut dfv = ValsMut::new(&mut df, n);
                    tr.elements.each(AccelerateTangent { cx, tg: &tg, f: Vals::new(&f, n), df: &mut dfv });
                    // a prescribed rotation's acceleration depends on no state
                    if let Some(k) = &tr.kinematic {
                        dfv.set(k.th, 0.0);
                    }
                    if cx.runup {
                        dfv.set(tr.ref_th, 0.0);
                    }
                    // d(q')/dx = d(v)/dx: the identity on the rates
                    if col >= n {
                        jac[(col - n) * 2 * n + col] = 1.0;
                    }
                    for r in 0..n {
                        jac[(n + r) * 2 * n + col] = df[r];
                    }
                }
                jac
            }
        }
        self.evaluate(t, x, Some(mode), Full)
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::super::record::*;
    use super::super::Train;
    use crate::model::{Mode, Model};
    use crate::models::mesh::signs_of_contact;
    use crate::models::{Gear8, Gear8Params, MeshDamping};

    fn body(name: &str, kind: BodyKind, j: f64, lateral: bool, rb: f64, z: u32, rho: f64, rho_phase: f64) -> Body {
        let mass = if lateral { 3.0 } else { 0.0 };
        Body { name: name.into(), kind, j, lateral, mass, base_radius: rb, teeth: z, rho, rho_phase, spatial: None }
    }

    /// A gear driving two others on different sides (an idler-like layout): three
    /// lateral eccentric gears, two meshes, loads on shafts; exaggerated eccentricity.
    fn two_mesh_record(damping: MeshDamping) -> TrainRecord {
        let p = Gear8Params::zhou2015();
        let mesh = |a: usize, b: usize, psi: f64| MeshSpec {
            gear_a: a,
            gear_b: b,
            km: p.km,
            cm: p.cm,
            b: p.b,
            pressure_angle_deg: 20.0,
            orientation_deg: psi,
            stiffness: p.stiffness.clone(),
            phi_k: 0.3,
            em: 1e-5,
            er: 2e-5,
            phi_m: 0.4,
            te_cos: Vec::new(),
            te_sin: Vec::new(),
            damping,
            helix: None,
        };
        TrainRecord {
            bodies: vec![
                body("driver", BodyKind::Rotor, 0.5, false, 0.0, 0, 0.0, 0.0),
                body("g1", BodyKind::Gear, 0.05, true, 0.05, 20, 2e-3, 0.0),
                body("g2", BodyKind::Gear, 0.2, true, 0.1, 40, 3e-3, 0.7),
                body("g3", BodyKind::Gear, 0.1, true, 0.075, 30, 1e-3, -1.1),
                body("load2", BodyKind::Rotor, 1.0, false, 0.0, 0, 0.0, 0.0),
                body("load3", BodyKind::Rotor, 0.8, false, 0.0, 0, 0.0, 0.0),
            ],
            bearings: (1..4).map(|i| Bearing { body: i, kx: 6e8, ky: 6e8, cx: 1e3, cy: 1e3, rolling: None, coefficients: None }).collect(),
            shafts: vec![
                Shaft { body_a: 0, body_b: Some(1), kt: 1e5, ct: 20.0, beam: None },
                Shaft { body_a: 2, body_b: Some(4), kt: 2e5, ct: 30.0, beam: None },
                Shaft { body_a: 3, body_b: Some(5), kt: 1.5e5, ct: 25.0, beam: None },
            ],
            meshes: vec![mesh(1, 2, 0.0), mesh(1, 3, 120.0)],
            torques: vec![
                TorqueSpec { body: 0, mean: 300.0, amplitude: 100.0, order: 1.0, of: 0, phase: 0.2, series: None, law: Default::default() },
                TorqueSpec { body: 4, mean: -300.0, amplitude: 0.0, order: 1.0, of: 4, phase: 0.0, series: None, law: Default::default() },
                TorqueSpec { body: 5, mean: -225.0, amplitude: 50.0, order: 2.0, of: 5, phase: 0.0, series: None, law: Default::default() },
            ],
            reference_body: 1,
            speed_rpm: 1000.0,
            g: 9.81,
            poincare_period: None,
            planetaries: Vec::new(),
            unbalances: Vec::new(),
            couplings: Vec::new(),
            senses: crate::train::record::Senses::Common,
        }
    }

    /// Central directional difference of `rhs` in `mode` (step `h` in the scaled norm of `v`);
    /// also used by the stage tests (`planetary_tests.rs`).
    pub(in crate::train) fn difference(m: &Train, t: f64, x: &[f64], mode: Mode, v: &[f64], h: f64) -> Vec<f64> {
        let n = m.dim();
        let (mut xp, mut xm, mut fp, mut fm) = (x.to_vec(), x.to_vec(), vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            xp[i] += h * v[i];
            xm[i] -= h * v[i];
        }
        m.rhs(t, &xp, mode, &mut fp);
        m.rhs(t, &xm, mode, &mut fm);
        (0..n).map(|i| (fp[i] - fm[i]) / (2.0 * h)).collect()
    }

    /// Relative difference of two rates in the scaled norm of the rates (position scale x w_m).
    pub(in crate::train) fn scaled_rel(a: &[f64], b: &[f64], scale: &[f64]) -> f64 {
        let num: f64 = a.iter().zip(b).zip(scale).map(|((a, b), s)| ((a - b) / s).powi(2)).sum();
        let den: f64 = b.iter().zip(scale).map(|(b, s)| (b / s).powi(2)).sum();
        (num / den).sqrt()
    }

    #[test]
    fn train_product_matches_directional_differences_in_every_mode() {
        let mut worst: f64 = 0.0;
        for damping in [MeshDamping::ContactOnly, MeshDamping::Always] {
            let m = Train::new(two_mesh_record(damping)).unwrap();
            let n = m.dim();
            let mut scale = vec![0.0; n];
            m.state_scale(&mut scale);
            for k in 0..4 {
                // small angles, where the difference is accurate to ~1e-11
                let x: Vec<f64> = (0..n).map(|i| 3.0 * scale[i] * ((i * 7 + k * 3) as f64 * 0.61).sin()).collect();
                let v: Vec<f64> = (0..n).map(|i| scale[i] * ((i * 5 + k) as f64 * 0.37).cos()).collect();
                let t = 0.0123 + k as f64 * 1.7e-3;
                for c0 in [-1i8, 0, 1] {
                    for c1 in [-1i8, 0, 1] {
                        for phase in 0..4u32 {
                            let mode = Mode { signs: signs_of_contact(0, c0) | signs_of_contact(1, c1), phase };
                            let mut j = vec![0.0; n];
                            assert!(m.jvp(t, &x, mode, &v, &mut j));
                            let e = scaled_rel(&j, &difference(&m, t, &x, mode, &v, 1e-4), &scale);
                            worst = worst.max(e);
                            // measured worst 9.4e-11 (round-off and O(h^2) of the difference)
                            assert!(e < 1e-9, "{damping:?} contacts {c0} {c1} phase {phase}: {e:e}");
                        }
                    }
                }
            }
        }
        eprintln!("train jvp vs differences: worst {worst:e}");
    }

    #[test]
    fn the_full_jacobian_is_the_product_along_each_unit_direction_and_the_differences() {
        // the full Jacobian is assembled from the elements' force Jacobians (another code
        // than the product's tangents): its columns against the product on the unit
        // directions, and its product with a direction against central differences
        let (mut worst_col, mut worst_fd): (f64, f64) = (0.0, 0.0);
        for damping in [MeshDamping::ContactOnly, MeshDamping::Always] {
            let m = Train::new(two_mesh_record(damping)).unwrap();
            let n = m.dim();
            let mut scale = vec![0.0; n];
            m.state_scale(&mut scale);
            let x: Vec<f64> = (0..n).map(|i| 3.0 * scale[i] * ((i * 7 + 3) as f64 * 0.61).sin()).collect();
            let t = 0.0157;
            for (c0, c1) in [(1i8, 1i8), (0, 1), (-1, 0)] {
                let mode = Mode { signs: signs_of_contact(0, c0) | signs_of_contact(1, c1), phase: 1 };
                let jac = m.jacobian(t, &x, mode);
                for k in 0..n {
                    let mut e = vec![0.0; n];
                    e[k] = 1.0;
                    let mut col = vec![0.0; n];
                    assert!(m.jvp(t, &x, mode, &e, &mut col));
                    let size = col.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1e-300);
                    for r in 0..n {
                        worst_col = worst_col.max((jac[r * n + k] - col[r]).abs() / size);
                    }
                }
                let v: Vec<f64> = (0..n).map(|i| scale[i] * ((i * 5 + 1) as f64 * 0.37).cos()).collect();
                let jv: Vec<f64> = (0..n).map(|r| (0..n).map(|k| jac[r * n + k] * v[k]).sum()).collect();
                let e = scaled_rel(&jv, &difference(&m, t, &x, mode, &v, 1e-4), &scale);
                worst_fd = worst_fd.max(e);
            }
        }
        eprintln!("full Jacobian: columns vs the product {worst_col:e}, J v vs differences {worst_fd:e}");
        // measured 2.4e-16 (the same derivatives summed in another order) and 6.8e-11 (the
        // differences' own error, as the product's)
        assert!(worst_col < 1e-14 && worst_fd < 1e-9, "{worst_col:e} {worst_fd:e}");
    }

    #[test]
    fn the_seed_as_a_train_has_the_closed_form_product_of_gear8_at_any_angle() {
        // gear8's product (models/jacobian.rs) is an independent code of the same derivative;
        // at large angles (a drifting train) the directional difference would lose digits
        let mut p = Gear8Params::zhou2015();
        (p.z2, p.rb2, p.m2, p.J2, p.Tlm, p.Tlr) = (40, 0.2, 200.0, 4.0, 800.0, 600.0);
        (p.rho1, p.rho2) = (2e-3, 3e-3);
        let g = Gear8::new(p.clone()).unwrap();
        let t = Train::new(super::super::tests::seed_record(&p)).unwrap();
        let mut scale = [0.0; 16];
        g.state_scale(&mut scale);
        let mut worst: f64 = 0.0;
        for (k, big) in [0.0, 30.0, -2.0e3].into_iter().enumerate() {
            let mut x: Vec<f64> = (0..16).map(|i| 2.0 * scale[i] * ((i * 3 + k) as f64 * 0.71).sin()).collect();
            for th in [0, 3, 6, 7] {
                x[th] += big; // the same rigid rotation of every angle
            }
            let v: Vec<f64> = (0..16).map(|i| scale[i] * ((i * 5 + k) as f64 * 0.29).cos()).collect();
            for c in [-1i8, 0, 1] {
                for phase in 0..2u32 {
                    let mode = Mode { signs: signs_of_contact(0, c), phase };
                    let (mut a, mut b) = ([0.0; 16], [0.0; 16]);
                    assert!(g.jvp(0.0371, &x, mode, &v, &mut a));
                    assert!(t.jvp(0.0371, &x, mode, &v, &mut b));
                    let e = scaled_rel(&b, &a, &scale);
                    worst = worst.max(e);
                    // measured worst 1.5e-16 (the same expressions in another order)
                    assert!(e < 1e-15, "angle offset {big}, contact {c}, phase {phase}: {e:e}");
                }
            }
        }
        eprintln!("train jvp vs gear8 jvp: worst {worst:e}");
    }
}
