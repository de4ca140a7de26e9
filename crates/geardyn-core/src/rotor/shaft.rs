//! A stepped shaft of Timoshenko elements ([`super::beam`]) with rigid discs and
//! linear bearings at its nodes, assembled into dense global matrices
//! (docs/rotors.md, "The assembled shaft").
//!
//! Node `i` (0..=N for N elements) sits at `z_i`, the sum of the lengths of the
//! elements before it; its DOFs are `6 i .. 6 i + 6` in the order of
//! [`super::beam::DOF_NAMES`]. The matrices are `n x n`, `n = 6 (N + 1)`,
//! row-major, and give the equations of motion at spin speed `Omega` (rad/s)
//! about `+z`:
//!
//! `M q'' + (C + Omega G) q' + K q = f`.

use super::beam::{element_matrices, invalid, BeamOptions, Material, Section, ELEMENT_DOFS, NODE_DOFS};
use crate::error::{GearError, Result};

/// A rigid disc at a node.
#[derive(Clone, Debug, PartialEq)]
pub struct Disc {
    /// The node index (0..=N).
    pub node: usize,
    /// Mass m (kg), on x, y and z.
    pub mass: f64,
    /// Polar moment of inertia J_p (kg m^2), on the torsion and in the gyroscopic matrix.
    pub jp: f64,
    /// Diametral moment of inertia I_d (kg m^2), on both tilts.
    pub id: f64,
}

/// A linear bearing between a node and the ground: force `-K_b q - C_b q'` on
/// the node's DOFs.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Bearing {
    /// The node index (0..=N).
    pub node: usize,
    /// Lateral stiffness (N/m): `[kxx kxy; kyx kyy]` on (x, y).
    pub kxx: f64,
    pub kyy: f64,
    pub kxy: f64,
    pub kyx: f64,
    /// Lateral damping (N s/m): `[cxx cxy; cyx cyy]` on (x, y).
    pub cxx: f64,
    pub cyy: f64,
    pub cxy: f64,
    pub cyx: f64,
    /// Axial stiffness (N/m) and damping (N s/m) on z.
    pub kzz: f64,
    pub czz: f64,
    /// Tilting stiffness (N m/rad) and damping (N m s/rad), the same on rx and ry.
    pub k_tilt: f64,
    pub c_tilt: f64,
    /// Torsional stiffness (N m/rad) and damping (N m s/rad) on rz.
    pub k_torsion: f64,
    pub c_torsion: f64,
}

/// A shaft: its elements, one material, discs and bearings at nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct BeamShaft {
    pub material: Material,
    pub elements: Vec<Section>,
    pub discs: Vec<Disc>,
    pub bearings: Vec<Bearing>,
    pub options: BeamOptions,
}

/// The assembled matrices, each `n x n` row-major.
#[derive(Clone, Debug)]
pub struct ShaftMatrices {
    /// Number of DOFs, `6 (N + 1)`.
    pub n: usize,
    /// Mass.
    pub m: Vec<f64>,
    /// Stiffness.
    pub k: Vec<f64>,
    /// Damping (the bearings').
    pub c: Vec<f64>,
    /// Gyroscopic matrix per unit spin speed (skew-symmetric).
    pub g: Vec<f64>,
}

fn non_negative(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(invalid(field, v, "a finite number >= 0")) }
}

fn finite(field: &str, v: f64) -> Result<()> {
    if v.is_finite() { Ok(()) } else { Err(invalid(field, v, "a finite number")) }
}

impl BeamShaft {
    /// Number of nodes, N + 1.
    pub fn nodes(&self) -> usize {
        self.elements.len() + 1
    }

    /// Axial positions of the nodes, `z_0 = 0` (m).
    pub fn node_positions(&self) -> Vec<f64> {
        let mut z = Vec::with_capacity(self.nodes());
        z.push(0.0);
        for e in &self.elements {
            z.push(z.last().copied().unwrap_or(0.0) + e.length);
        }
        z
    }

    /// Checks every element, disc and bearing; the error names the field
    /// (`elements[2].id`, `discs[0].node`, `bearings[1].kxx`).
    pub fn validate(&self) -> Result<()> {
        if self.elements.is_empty() {
            return Err(invalid("elements", "[]", "at least one element {L, od, id}"));
        }
        for (i, e) in self.elements.iter().enumerate() {
            e.validate(i)?;
        }
        let last = self.elements.len();
        let node = |field: String, n: usize| -> Result<()> {
            if n <= last { Ok(()) } else { Err(invalid(&field, n, &format!("a node index 0..={last}"))) }
        };
        for (i, d) in self.discs.iter().enumerate() {
            node(format!("discs[{i}].node"), d.node)?;
            non_negative(&format!("discs[{i}].mass"), d.mass)?;
            non_negative(&format!("discs[{i}].jp"), d.jp)?;
            non_negative(&format!("discs[{i}].id"), d.id)?;
        }
        for (i, b) in self.bearings.iter().enumerate() {
            node(format!("bearings[{i}].node"), b.node)?;
            for (name, v) in [("kxx", b.kxx), ("kyy", b.kyy), ("cxx", b.cxx), ("cyy", b.cyy), ("kzz", b.kzz), ("czz", b.czz),
                              ("k_tilt", b.k_tilt), ("c_tilt", b.c_tilt), ("k_torsion", b.k_torsion), ("c_torsion", b.c_torsion)] {
                non_negative(&format!("bearings[{i}].{name}"), v)?;
            }
            for (name, v) in [("kxy", b.kxy), ("kyx", b.kyx), ("cxy", b.cxy), ("cyx", b.cyx)] {
                finite(&format!("bearings[{i}].{name}"), v)?;
            }
        }
        Ok(())
    }

    /// The assembled mass, stiffness, damping and gyroscopic matrices (the
    /// module's documentation), after [`BeamShaft::validate`].
    pub fn matrices(&self) -> Result<ShaftMatrices> {
        self.validate()?;
        let n = NODE_DOFS * self.nodes();
        let (mut m, mut k, mut c, mut g) = (vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n]);
        for (e, sec) in self.elements.iter().enumerate() {
            let em = element_matrices(sec, &self.material, &self.options);
            let off = NODE_DOFS * e;
            for r in 0..ELEMENT_DOFS {
                let row = (off + r) * n + off;
                for col in 0..ELEMENT_DOFS {
                    m[row + col] += em.m[r][col];
                    k[row + col] += em.k[r][col];
                    g[row + col] += em.g[r][col];
                }
            }
        }
        let at = |node: usize, a: usize, b: usize| (NODE_DOFS * node + a) * n + NODE_DOFS * node + b;
        for d in &self.discs {
            for a in 0..3 {
                m[at(d.node, a, a)] += d.mass;
            }
            m[at(d.node, 3, 3)] += d.id;
            m[at(d.node, 4, 4)] += d.id;
            m[at(d.node, 5, 5)] += d.jp;
            // Id rx'' + Jp Omega ry' = Mx, Id ry'' - Jp Omega rx' = My (angular momentum of the spinning disc).
            g[at(d.node, 3, 4)] += d.jp;
            g[at(d.node, 4, 3)] -= d.jp;
        }
        for b in &self.bearings {
            let j = b.node;
            for (mat, vals) in [(&mut k, [b.kxx, b.kxy, b.kyx, b.kyy, b.kzz, b.k_tilt, b.k_torsion]),
                                (&mut c, [b.cxx, b.cxy, b.cyx, b.cyy, b.czz, b.c_tilt, b.c_torsion])] {
                mat[at(j, 0, 0)] += vals[0];
                mat[at(j, 0, 1)] += vals[1];
                mat[at(j, 1, 0)] += vals[2];
                mat[at(j, 1, 1)] += vals[3];
                mat[at(j, 2, 2)] += vals[4];
                mat[at(j, 3, 3)] += vals[5];
                mat[at(j, 4, 4)] += vals[5];
                mat[at(j, 5, 5)] += vals[6];
            }
        }
        for (name, a) in [("M", &m), ("K", &k), ("C", &c), ("G", &g)] {
            if let Some(i) = a.iter().position(|v| !v.is_finite()) {
                return Err(GearError::InvalidArgument(format!(
                    "the shaft's {name} matrix overflows at entry ({}, {}): the material, section, disc or bearing values are too large for double precision",
                    i / n, i % n)));
            }
        }
        Ok(ShaftMatrices { n, m, k, c, g })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn steel() -> Material {
        Material::new(2.1e11, None, Some(0.3), 7810.0, None).unwrap()
    }

    fn shaft(elements: Vec<Section>, options: BeamOptions) -> BeamShaft {
        BeamShaft { material: steel(), elements, discs: vec![], bearings: vec![], options }
    }

    fn stepped() -> BeamShaft {
        let els = vec![
            Section { length: 0.2, od: 0.05, id: 0.0 },
            Section { length: 0.15, od: 0.08, id: 0.03 },
            Section { length: 0.3, od: 0.06, id: 0.02 },
            Section { length: 0.1, od: 0.04, id: 0.0 },
        ];
        let mut s = shaft(els, BeamOptions::default());
        s.discs.push(Disc { node: 2, mass: 12.0, jp: 0.09, id: 0.05 });
        s
    }

    fn mul(a: &[f64], n: usize, v: &[f64]) -> Vec<f64> {
        (0..n).map(|i| (0..n).map(|j| a[i * n + j] * v[j]).sum()).collect()
    }

    fn dot(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }

    /// Solves `A x = b` by Gaussian elimination with partial pivoting.
    fn solve(mut a: Vec<f64>, n: usize, mut b: Vec<f64>) -> Vec<f64> {
        for col in 0..n {
            let p = (col..n).max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs())).unwrap();
            for j in 0..n {
                a.swap(col * n + j, p * n + j);
            }
            b.swap(col, p);
            for r in col + 1..n {
                let f = a[r * n + col] / a[col * n + col];
                for j in col..n {
                    a[r * n + j] -= f * a[col * n + j];
                }
                b[r] -= f * b[col];
            }
        }
        let mut x = vec![0.0; n];
        for r in (0..n).rev() {
            let s: f64 = (r + 1..n).map(|j| a[r * n + j] * x[j]).sum();
            x[r] = (b[r] - s) / a[r * n + r];
        }
        x
    }

    /// The static deflection `K_ff u_f = f_f` with the DOFs in `fixed` held at zero.
    fn statics(mats: &ShaftMatrices, fixed: &[usize], load: &[(usize, f64)]) -> Vec<f64> {
        let n = mats.n;
        let free: Vec<usize> = (0..n).filter(|i| !fixed.contains(i)).collect();
        let nf = free.len();
        let mut a = vec![0.0; nf * nf];
        for (r, &i) in free.iter().enumerate() {
            for (c, &j) in free.iter().enumerate() {
                a[r * nf + c] = mats.k[i * n + j];
            }
        }
        let mut b = vec![0.0; nf];
        for &(dof, f) in load {
            b[free.iter().position(|&i| i == dof).unwrap()] += f;
        }
        let x = solve(a, nf, b);
        let mut u = vec![0.0; n];
        for (r, &i) in free.iter().enumerate() {
            u[i] = x[r];
        }
        u
    }

    /// The six rigid motions of the shaft at node positions z: x, y, z, tilt about x, tilt about y, torsion.
    fn rigid(z: &[f64]) -> Vec<Vec<f64>> {
        let n = 6 * z.len();
        let mut out = vec![vec![0.0; n]; 6];
        for (i, &zi) in z.iter().enumerate() {
            out[0][6 * i] = 1.0;
            out[1][6 * i + 1] = 1.0;
            out[2][6 * i + 2] = 1.0;
            out[3][6 * i + 1] = -zi; // rotation about x: y = -rx z
            out[3][6 * i + 3] = 1.0;
            out[4][6 * i] = zi; // rotation about y: x = ry z
            out[4][6 * i + 4] = 1.0;
            out[5][6 * i + 5] = 1.0;
        }
        out
    }

    #[test]
    fn mass_and_stiffness_are_symmetric_gyroscopic_skew() {
        let s = stepped();
        let mats = s.matrices().unwrap();
        let n = mats.n;
        assert_eq!(n, 30);
        for i in 0..n {
            for j in 0..n {
                let (a, b) = (i * n + j, j * n + i);
                assert!((mats.m[a] - mats.m[b]).abs() <= 1e-12 * mats.m[a].abs().max(1.0), "M[{i}][{j}]");
                assert!((mats.k[a] - mats.k[b]).abs() <= 1e-12 * mats.k[a].abs().max(1.0), "K[{i}][{j}]");
                assert!((mats.g[a] + mats.g[b]).abs() <= 1e-15, "G[{i}][{j}]");
            }
        }
    }

    #[test]
    fn free_free_shaft_has_six_rigid_body_modes() {
        for options in [BeamOptions::default(), BeamOptions { shear: false, rotary_inertia: false, gyroscopic: false }] {
            let s = BeamShaft { options, ..stepped() };
            let mats = s.matrices().unwrap();
            let kmax = mats.k.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            for (r, v) in rigid(&s.node_positions()).iter().enumerate() {
                let kv = mul(&mats.k, mats.n, v);
                let res = kv.iter().fold(0.0f64, |a, x| a.max(x.abs()));
                // measured: K v below 3e-16 of the largest stiffness entry for every rigid motion
                assert!(res < 1e-13 * kmax, "rigid motion {r}: |K v| = {res:e}, max K = {kmax:e}");
            }
        }
    }

    #[test]
    fn rigid_motions_carry_the_total_mass_and_inertia() {
        let s = stepped();
        let mats = s.matrices().unwrap();
        let rho = s.material.rho;
        let disc = &s.discs[0];
        let mass: f64 = s.elements.iter().map(|e| rho * e.area() * e.length).sum::<f64>() + disc.mass;
        let polar: f64 = s.elements.iter().map(|e| rho * e.polar_moment() * e.length).sum::<f64>() + disc.jp;
        let r = rigid(&s.node_positions());
        let z = s.node_positions();
        for (motion, want) in [(0, mass), (1, mass), (2, mass), (5, polar)] {
            let got = dot(&r[motion], &mul(&mats.m, mats.n, &r[motion]));
            assert!((got - want).abs() < 1e-13 * want, "rigid motion {motion}: {got} vs {want}");
        }
        // a rigid tilt about the origin: the integral of rho (A z^2 + I) plus the disc's I_d + m z^2
        let mut tilt = disc.id + disc.mass * z[disc.node].powi(2);
        for (e, sec) in s.elements.iter().enumerate() {
            let (a, b) = (z[e], z[e + 1]);
            tilt += rho * sec.area() * (b.powi(3) - a.powi(3)) / 3.0 + rho * sec.second_moment() * sec.length;
        }
        for motion in [3, 4] {
            let got = dot(&r[motion], &mul(&mats.m, mats.n, &r[motion]));
            assert!((got - tilt).abs() < 1e-12 * tilt, "rigid tilt {motion}: {got} vs {tilt}");
        }
        // the gyroscopic matrix of a rigid rotor: J_p [[0, 1], [-1, 0]] on (rx, ry)
        let jg = dot(&r[3], &mul(&mats.g, mats.n, &r[4]));
        assert!((jg - polar).abs() < 1e-13 * polar, "rx' G ry = {jg} vs the total polar inertia {polar}");
    }

    #[test]
    fn cantilever_tip_deflection_is_timoshenko_closed_form() {
        let (l, p) = (0.8, 1000.0);
        for (shear, nel) in [(true, 1usize), (true, 5), (false, 3)] {
            let els = vec![Section { length: l / nel as f64, od: 0.1, id: 0.06 }; nel];
            let s = shaft(els, BeamOptions { shear, ..BeamOptions::default() });
            let mats = s.matrices().unwrap();
            let sec = &s.elements[0];
            let (e, g, ii, a) = (s.material.e, s.material.g, sec.second_moment(), sec.area());
            let k = sec.cowper_shear_coefficient(s.material.nu());
            let want = p * l.powi(3) / (3.0 * e * ii) + if shear { p * l / (k * g * a) } else { 0.0 };
            let slope = p * l * l / (2.0 * e * ii);
            let tip = 6 * nel;
            for (dir, rot, sign) in [(0usize, 4usize, 1.0), (1, 3, -1.0)] {
                let u = statics(&mats, &[0, 1, 2, 3, 4, 5], &[(tip + dir, p)]);
                // measured: up to 1.4e-14 relative (the interdependent element is exact for end loads)
                assert!((u[tip + dir] - want).abs() < 1e-12 * want, "shear {shear}, {nel} elements, dir {dir}: {} vs {want}", u[tip + dir]);
                assert!((sign * u[tip + rot] - slope).abs() < 1e-12 * slope, "tip slope: {} vs {slope}", u[tip + rot]);
            }
        }
    }

    #[test]
    fn simply_supported_midspan_deflection_is_timoshenko_closed_form() {
        let (l, p) = (1.2, 500.0);
        for shear in [true, false] {
            let els = vec![Section { length: l / 4.0, od: 0.15, id: 0.0 }; 4];
            let s = shaft(els, BeamOptions { shear, ..BeamOptions::default() });
            let mats = s.matrices().unwrap();
            let sec = &s.elements[0];
            let (e, g, ii, a) = (s.material.e, s.material.g, sec.second_moment(), sec.area());
            let k = sec.cowper_shear_coefficient(s.material.nu());
            let want = p * l.powi(3) / (48.0 * e * ii) + if shear { p * l / (4.0 * k * g * a) } else { 0.0 };
            // pins: x, y at both ends; axial and torsion held at node 0
            let fixed = [0, 1, 2, 5, 24, 25];
            let u = statics(&mats, &fixed, &[(12, p)]);
            // measured: below 1e-14 relative (exact at the nodes)
            assert!((u[12] - want).abs() < 1e-12 * want, "shear {shear}: {} vs {want}", u[12]);
            if shear {
                let eb = p * l.powi(3) / (48.0 * e * ii);
                assert!(u[12] / eb > 1.01, "shear deflection adds {:.3}% here", 100.0 * (u[12] / eb - 1.0));
            }
        }
    }

    #[test]
    fn axial_and_torsional_stiffness() {
        let (l, f) = (0.9, 1e4);
        let s = shaft(vec![Section { length: l / 3.0, od: 0.05, id: 0.02 }; 3], BeamOptions::default());
        let mats = s.matrices().unwrap();
        let sec = &s.elements[0];
        let all0 = [0, 1, 2, 3, 4, 5];
        let u = statics(&mats, &all0, &[(18 + 2, f)]);
        let want = f * l / (s.material.e * sec.area());
        assert!((u[20] - want).abs() < 1e-12 * want);
        let u = statics(&mats, &all0, &[(18 + 5, f)]);
        let want = f * l / (s.material.g * sec.polar_moment());
        assert!((u[23] - want).abs() < 1e-12 * want);
    }

    #[test]
    fn discs_and_bearings_add_at_their_node() {
        let mut s = stepped();
        s.bearings.push(Bearing { node: 4, kxx: 1e7, kyy: 2e7, kxy: 3e5, kyx: -4e5, cxx: 10.0, cyy: 20.0, cxy: 1.0, cyx: -2.0,
                                  kzz: 5e6, czz: 3.0, k_tilt: 7e3, c_tilt: 0.5, k_torsion: 1e2, c_torsion: 0.1 });
        let bare = BeamShaft { discs: vec![], bearings: vec![], ..s.clone() }.matrices().unwrap();
        let full = s.matrices().unwrap();
        let n = full.n;
        let d = |a: &[f64], b: &[f64], i: usize, j: usize| a[i * n + j] - b[i * n + j];
        let b0 = 24;
        assert_eq!(d(&full.k, &bare.k, b0, b0 + 1), 3e5);
        assert_eq!(d(&full.k, &bare.k, b0 + 1, b0), -4e5);
        assert_eq!(d(&full.c, &bare.c, b0 + 1, b0 + 1), 20.0);
        assert_eq!(d(&full.c, &bare.c, b0 + 3, b0 + 3), 0.5);
        assert_eq!(d(&full.k, &bare.k, b0 + 4, b0 + 4), 7e3);
        assert_eq!(d(&full.k, &bare.k, b0 + 2, b0 + 2), 5e6);
        let d0 = 12;
        assert!((d(&full.m, &bare.m, d0, d0) - 12.0).abs() < 1e-12);
        assert!((d(&full.m, &bare.m, d0 + 3, d0 + 3) - 0.05).abs() < 1e-15);
        assert!((d(&full.m, &bare.m, d0 + 5, d0 + 5) - 0.09).abs() < 1e-15);
        assert!((d(&full.g, &bare.g, d0 + 3, d0 + 4) - 0.09).abs() < 1e-15);
        assert!((d(&full.g, &bare.g, d0 + 4, d0 + 3) + 0.09).abs() < 1e-15);
        let changed_c = (0..n * n).filter(|&i| full.c[i] != bare.c[i]).count();
        assert_eq!(changed_c, 8, "the bearing's damping entries only");
    }

    #[test]
    fn overflowing_matrices_are_an_error_not_infinities() {
        let mut s = stepped();
        s.material.e = 1e307; // E A / L and the shear parameter overflow
        match s.matrices() {
            Err(GearError::InvalidArgument(msg)) => assert!(msg.contains("matrix overflows at entry"), "{msg}"),
            other => panic!("expected an error, got {:?}", other.map(|m| m.n)),
        }
    }

    #[test]
    fn bad_discs_and_bearings_name_the_field() {
        let field = |s: &BeamShaft| match s.matrices() {
            Err(GearError::InvalidParameter { field, .. }) => field,
            other => panic!("expected an error, got {other:?}"),
        };
        let mut s = stepped();
        s.discs.push(Disc { node: 5, mass: 1.0, jp: 0.0, id: 0.0 });
        assert_eq!(field(&s), "discs[1].node");
        let mut s = stepped();
        s.discs[0].jp = -1.0;
        assert_eq!(field(&s), "discs[0].jp");
        let mut s = stepped();
        s.bearings.push(Bearing { node: 0, kxx: f64::NAN, ..Bearing::default() });
        assert_eq!(field(&s), "bearings[0].kxx");
        let mut s = stepped();
        s.bearings.push(Bearing { node: 0, kxy: f64::INFINITY, ..Bearing::default() });
        assert_eq!(field(&s), "bearings[0].kxy");
        let mut s = stepped();
        s.elements[2].od = -0.1;
        assert_eq!(field(&s), "elements[2].od");
        assert_eq!(field(&BeamShaft { elements: vec![], ..stepped() }), "elements");
    }
}
