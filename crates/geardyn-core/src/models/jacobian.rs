//! Closed-form Jacobian-vector products `J(t, x; mode) v` of the gear models
//! (`Model::jvp`), for the variational equations.
//!
//! Within a frozen mode the right-hand sides are linear in most states; what
//! is not: the eccentric terms (`sin`/`cos` of `w t + th` and the centripetal
//! `rho (w + dth)^2`), the torque-speed laws, and the mesh force law, which is
//! linear in `delta` and `delta'` with the time-varying stiffness `k(t)` of
//! the frozen phase as slope. The product is exact: it has no rounding that
//! grows with the absolute angles, unlike a directional difference of `rhs`
//! (whose perturbation of an angle of 0.1 rad keeps only ~7 of its digits).

use super::drive::DriveLaw;
use super::gear8::{Gear8, GearForces};
use super::mesh;
use super::torsional2::Torsional2;
use crate::model::Mode;

impl Gear8 {
    /// `out = J v` of the 8-DOF right-hand side in `mode` (the derivative of
    /// `Gear8::eval` term by term; tangent components `u_i` named as the states).
    #[inline]
    pub(super) fn tangent(&self, t: f64, x: &[f64], mode: Mode, u: &[f64], out: &mut [f64]) {
        let p = &self.p;
        let vl = x[15];
        let (ud, ux1, uy1, u1, ux2, uy2, u2, ul) = (u[0], u[1], u[2], u[3], u[4], u[5], u[6], u[7]);
        let (wd, wx1, wy1, w1, wx2, wy2, w2, wl) = (u[8], u[9], u[10], u[11], u[12], u[13], u[14], u[15]);
        // the values of the right-hand side itself, from the same code
        let g = self.geometry(t, x);
        let (s1, c1, s2, c2, dphi1, dphi2) = (g.s1, g.c1, g.s2, g.c2, g.dphi1, g.dphi2);
        let (ds1, dc1, ds2, dc2) = (c1 * u1, -s1 * u1, c2 * u2, -s2 * u2);
        let t_delta = p.rb1 * u1 - p.rb2 * u2
            + (ux1 + p.rho1 * dc1 - ux2 - p.rho2 * dc2) * self.sa
            + (uy1 + p.rho1 * ds1 - uy2 - p.rho2 * ds2) * self.ca;
        let t_ddelta = p.rb1 * w1 - p.rb2 * w2
            + (wx1 - p.rho1 * (w1 * s1 + dphi1 * ds1) - wx2 + p.rho2 * (w2 * s2 + dphi2 * ds2)) * self.sa
            + (wy1 + p.rho1 * (w1 * c1 + dphi1 * dc1) - wy2 - p.rho2 * (w2 * c2 + dphi2 * dc2)) * self.ca;
        let k = self.mesh.value(t, mode.phase);
        let f = mesh::mesh_force(mesh::contact(mode.signs, 0), g.delta, g.ddelta, k, p.cm, p.b, p.mesh_damping);
        let (kf, cf) = mesh::mesh_force_slopes(mesh::contact(mode.signs, 0), k, p.cm, p.mesh_damping);
        let df = kf * t_delta + cf * t_ddelta;

        let GearForces { fx1, fy1, a1, fx2, fy2, a2 } = self.gear_forces(x, &g, f);

        // Gear 1: derivatives of the forces of the 3x3 block.
        let dfx1 = p.m1 * p.rho1 * dphi1 * (2.0 * w1 * c1 + dphi1 * dc1) - df * self.sa - p.cx1 * wx1 - p.kx1 * ux1;
        let dfy1 = p.m1 * p.rho1 * dphi1 * (2.0 * w1 * s1 + dphi1 * ds1) - df * self.ca - p.cy1 * wy1 - p.ky1 * uy1;
        let dft1 = -p.ct1 * (w1 - wd) - p.kt1 * (u1 - ud) - df * p.rb1;
        let da1 = (dft1 + p.rho1 * (ds1 * fx1 + s1 * dfx1 - dc1 * fy1 - c1 * dfy1)) * self.inv[0];
        // Gear 2: the mesh force with the opposite sign.
        let dfx2 = p.m2 * p.rho2 * dphi2 * (2.0 * w2 * c2 + dphi2 * dc2) + df * self.sa - p.cx2 * wx2 - p.kx2 * ux2;
        let dfy2 = p.m2 * p.rho2 * dphi2 * (2.0 * w2 * s2 + dphi2 * ds2) + df * self.ca - p.cy2 * wy2 - p.ky2 * uy2;
        let dft2 = -p.ct2 * (w2 - wl) - p.kt2 * (u2 - ul) + df * p.rb2;
        let da2 = (dft2 + p.rho2 * (ds2 * fx2 + s2 * dfx2 - dc2 * fy2 - c2 * dfy2)) * self.inv[1];

        out[..8].copy_from_slice(&u[8..16]);
        out[8] = match p.drive {
            // kinematic driver: its acceleration depends on time only
            DriveLaw::Speed { .. } => 0.0,
            drive => (-drive.damping() * wd - p.ct1 * (wd - w1) - p.kt1 * (ud - u1)) * self.inv[2],
        };
        out[9] = dfx1 * self.inv[4] + p.rho1 * (ds1 * a1 + s1 * da1);
        out[10] = dfy1 * self.inv[4] - p.rho1 * (dc1 * a1 + c1 * da1);
        out[11] = da1;
        out[12] = dfx2 * self.inv[5] + p.rho2 * (ds2 * a2 + s2 * da2);
        out[13] = dfy2 * self.inv[5] - p.rho2 * (dc2 * a2 + c2 * da2);
        out[14] = da2;
        let dtl = p.load.damping(self.tl.mean, vl / self.w2, self.w2) * wl;
        out[15] = (-dtl - p.ct2 * (wl - w2) - p.kt2 * (ul - u2)) * self.inv[3];
    }
}

impl Torsional2 {
    /// `out = J v` of the 2-DOF right-hand side in `mode`.
    #[inline]
    pub(super) fn tangent(&self, t: f64, x: &[f64], mode: Mode, u: &[f64], out: &mut [f64]) {
        let k = self.mesh.value(t, mode.phase);
        let (kf, cf) = mesh::mesh_force_slopes(mesh::contact(mode.signs, 0), k, self.cm, self.damping);
        let df = kf * (self.ra * u[0] - self.rb * u[1]) + cf * (self.ra * u[2] - self.rb * u[3]);
        out[0] = u[2];
        out[1] = u[3];
        out[2] = match self.drive {
            DriveLaw::Speed { .. } => 0.0,
            drive => (-drive.damping() * u[2] - self.ra * df) / self.ja,
        };
        let dtl = self.load.damping(self.tl.mean, x[3] / self.w2, self.w2) * u[3];
        out[3] = (self.rb * df - dtl) / self.jb;
    }
}

#[cfg(test)]
mod tests {
    use super::super::{DriveLaw, Gear8Params, LoadLaw, MeshDamping, StiffnessShape};
    use super::*;
    use crate::model::Model;

    /// Relative difference of the closed-form product from a central
    /// directional difference of `rhs` (step `h` in the scaled norm, at a state
    /// with small angles where the difference is accurate).
    fn jvp_vs_difference<M: Model>(m: &M, t: f64, x: &[f64], mode: Mode, v: &[f64], h: f64) -> f64 {
        let n = m.dim();
        let (mut xp, mut xm, mut fp, mut fm, mut j) = (x.to_vec(), x.to_vec(), vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            xp[i] += h * v[i];
            xm[i] -= h * v[i];
        }
        m.rhs(t, &xp, mode, &mut fp);
        m.rhs(t, &xm, mode, &mut fm);
        assert!(m.jvp(t, x, mode, v, &mut j));
        let mut scale = vec![0.0; n];
        m.state_scale(&mut scale);
        // compare the rates in the scaled norm of the rates (position scale x w_m)
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..n {
            let d = (fp[i] - fm[i]) / (2.0 * h);
            num += ((j[i] - d) / scale[i]).powi(2);
            den += (d / scale[i]).powi(2);
        }
        (num / den).sqrt()
    }

    fn laws() -> [(DriveLaw, LoadLaw); 4] {
        [
            (DriveLaw::Torque, LoadLaw::Torque),
            (DriveLaw::Linear { slope: 4e3 }, LoadLaw::Quadratic),
            (DriveLaw::Torque, LoadLaw::Linear { slope: 3e3 }),
            (DriveLaw::Speed { ripple: 0.5 }, LoadLaw::Quadratic),
        ]
    }

    #[test]
    fn gear8_product_matches_directional_differences_in_every_mode() {
        let mut worst: f64 = 0.0;
        for (drive, load) in laws() {
            for damping in [MeshDamping::ContactOnly, MeshDamping::Always] {
                let mut p = Gear8Params::zhou2015();
                (p.z2, p.rb2, p.m2, p.J2, p.Tlm, p.Tlr) = (40, 0.2, 200.0, 4.0, 800.0, 600.0);
                (p.rho1, p.rho2) = (2e-3, 3e-3); // exaggerated: the eccentric terms matter
                (p.drive, p.load, p.mesh_damping) = (drive, load, damping);
                p.stiffness = StiffnessShape::Harmonic { amplitude: 0.2 };
                let m = Gear8::new(p).unwrap();
                let mut scale = [0.0; 16];
                m.state_scale(&mut scale);
                let x0 = m.static_equilibrium().unwrap();
                for k in 0..6 {
                    let x: Vec<f64> = (0..16).map(|i| x0[i] + 3.0 * scale[i] * ((i * 7 + k * 3) as f64 * 0.61).sin()).collect();
                    let v: Vec<f64> = (0..16).map(|i| scale[i] * ((i * 5 + k) as f64 * 0.37).cos()).collect();
                    let t = 0.0123 + k as f64 * 1.7e-3;
                    for contact in [-1i8, 0, 1] {
                        let e = jvp_vs_difference(&m, t, &x, Mode { signs: mesh::signs_of_contact(0, contact), phase: 0 }, &v, 1e-4);
                        worst = worst.max(e);
                        // measured worst 5.4e-11 (round-off and O(h^2) of the difference)
                        assert!(e < 5e-10, "{drive:?} {load:?} {damping:?} contact {contact}: {e:e}");
                    }
                }
            }
        }
        eprintln!("gear8 jvp vs differences: worst {worst:e}");
    }

    #[test]
    fn torsional2_product_matches_directional_differences_in_every_mode() {
        let mut worst: f64 = 0.0;
        for (drive, load) in laws() {
            let mut p = Gear8Params::zhou2015();
            (p.z2, p.rb2, p.J2, p.Tlm, p.Tlr) = (40, 0.2, 4.0, 800.0, 600.0);
            (p.drive, p.load) = (drive, load);
            for damping in [MeshDamping::ContactOnly, MeshDamping::Always] {
                let m = Torsional2::from_gear8(&p).unwrap().with_damping(damping);
                let mut scale = [0.0; 4];
                m.state_scale(&mut scale);
                let x0 = m.static_equilibrium().unwrap();
                let x: Vec<f64> = (0..4).map(|i| x0[i] + 2.0 * scale[i] * (i as f64 * 1.3).sin()).collect();
                let v: Vec<f64> = (0..4).map(|i| scale[i] * (i as f64 * 0.9 + 0.2).cos()).collect();
                for contact in [-1i8, 0, 1] {
                    let e = jvp_vs_difference(&m, 0.0137, &x, Mode { signs: mesh::signs_of_contact(0, contact), phase: 0 }, &v, 1e-4);
                    worst = worst.max(e);
                    // measured worst 1.6e-12
                    assert!(e < 1e-11, "{drive:?} {load:?} {damping:?} contact {contact}: {e:e}");
                }
            }
        }
        eprintln!("torsional2 jvp vs differences: worst {worst:e}");
    }
}
