//! The Timoshenko shaft element: 2 nodes, 6 degrees of freedom per node, hollow
//! circular section, its 12 x 12 mass, stiffness and gyroscopic matrices
//! (docs/rotors.md, "The element").
//!
//! The shaft axis is `z`. The DOFs of a node, in this order ([`DOF_NAMES`]):
//!
//! | index | name | meaning | unit |
//! |---|---|---|---|
//! | 0 | `x` | lateral displacement | m |
//! | 1 | `y` | lateral displacement | m |
//! | 2 | `z` | axial displacement | m |
//! | 3 | `rx` | tilt (rotation) about x | rad |
//! | 4 | `ry` | tilt (rotation) about y | rad |
//! | 5 | `rz` | torsion (rotation about the axis) | rad |
//!
//! Rotations follow the right-hand rule, so that a rigid tilt of the axis gives
//! `ry = dx/dz` and `rx = -dy/dz` (Euler-Bernoulli; Timoshenko adds the shear
//! angle). An element's DOFs are node a's six, then node b's six.
//!
//! Bending uses the interdependent (Timoshenko) interpolation: cubic
//! displacement and quadratic cross-section rotation that solve the static
//! Timoshenko equations exactly, with `phi = 12 E I / (k G A L^2)`
//! (Przemieniecki 1968; Nelson 1980, J. Mech. Des. 102, 793-803; Friswell,
//! Penny, Garvey and Lees, Dynamics of Rotating Machines, 2010, sec. 5.4). The
//! bending matrices of one plane in the DOFs `(w_a, psi_a, w_b, psi_b)`, `psi`
//! the cross-section rotation in the sense of `dw/dz`, are [`plane_stiffness`],
//! [`plane_translational_mass`] and [`plane_rotary_mass`]; the x-z plane is
//! `(x, ry)`, the y-z plane `(y, -rx)`. The gyroscopic matrix (per unit spin
//! speed, rad/s) comes from the polar inertia `rho J = 2 rho I` of the same
//! rotation field: `G = 2 (Txz' Mr Tyz - Tyz' Mr Txz)`, skew-symmetric, so that
//! the equations of motion of a shaft spinning at `Omega` about `+z` read
//! `M q'' + (C + Omega G) q' + K q = f`. Torsion and the axial motion are linear
//! two-node rods (`G J / L`, `E A / L`, consistent masses `rho J L / 6 [2 1; 1 2]`
//! and `rho A L / 6 [2 1; 1 2]`).

use crate::error::{GearError, Result};

/// Degrees of freedom per node.
pub const NODE_DOFS: usize = 6;
/// Degrees of freedom of one element (two nodes).
pub const ELEMENT_DOFS: usize = 2 * NODE_DOFS;
/// The names of a node's DOFs, in their order (the module's table).
pub const DOF_NAMES: [&str; NODE_DOFS] = ["x", "y", "z", "rx", "ry", "rz"];

/// A 12 x 12 element matrix.
pub type ElementMatrix = [[f64; ELEMENT_DOFS]; ELEMENT_DOFS];
/// A 4 x 4 matrix of one bending plane, DOFs `(w_a, psi_a, w_b, psi_b)`.
pub type PlaneMatrix = [[f64; 4]; 4];

pub(crate) fn invalid(field: &str, value: impl std::fmt::Display, allowed: &str) -> GearError {
    GearError::InvalidParameter { field: field.to_string(), value: value.to_string(), allowed: allowed.to_string() }
}

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { Err(invalid(field, v, "a finite number > 0")) }
}

/// An isotropic, linear elastic material.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Young's modulus E (Pa).
    pub e: f64,
    /// Shear modulus G (Pa).
    pub g: f64,
    /// Density rho (kg/m^3).
    pub rho: f64,
    /// The shear coefficient k of every element; `None`: Cowper's for each
    /// element's section ([`Section::cowper_shear_coefficient`]).
    pub shear_coefficient: Option<f64>,
}

impl Material {
    /// A material from E, exactly one of G or Poisson's ratio nu, rho and an
    /// optional shear coefficient; each value is checked (a `material.FIELD`
    /// error names the one that is not allowed).
    pub fn new(e: f64, g: Option<f64>, nu: Option<f64>, rho: f64, shear_coefficient: Option<f64>) -> Result<Self> {
        positive("material.E", e)?;
        positive("material.rho", rho)?;
        let g = match (g, nu) {
            (Some(_), Some(nu)) => return Err(invalid("material.nu", nu, "give either G or nu, not both")),
            (None, None) => return Err(invalid("material.G", "missing", "give the shear modulus G (Pa) or Poisson's ratio nu")),
            (Some(g), None) => {
                positive("material.G", g)?;
                let nu = e / (2.0 * g) - 1.0;
                if !(nu > -1.0 && nu <= 0.5) {
                    return Err(invalid("material.G", g, &format!("a G giving -1 < nu = E/(2G) - 1 <= 0.5 (gives nu = {nu})")));
                }
                g
            }
            (None, Some(nu)) => {
                if !(nu.is_finite() && nu > -1.0 && nu <= 0.5) {
                    return Err(invalid("material.nu", nu, "-1 < nu <= 0.5"));
                }
                e / (2.0 * (1.0 + nu))
            }
        };
        if let Some(k) = shear_coefficient {
            if !(k.is_finite() && k > 0.0 && k <= 1.0) {
                return Err(invalid("material.shear_coefficient", k, "0 < k <= 1 (leave it out for Cowper's value of each section)"));
            }
        }
        Ok(Self { e, g, rho, shear_coefficient })
    }

    /// Poisson's ratio, `E / (2 G) - 1`.
    pub fn nu(&self) -> f64 {
        self.e / (2.0 * self.g) - 1.0
    }
}

/// One element: a hollow circular cylinder.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    /// Length L (m).
    pub length: f64,
    /// Outer diameter (m).
    pub od: f64,
    /// Inner diameter (m), 0 for a solid shaft.
    pub id: f64,
}

impl Section {
    /// Checks the element `elements[index]`: L > 0, od > 0, 0 <= id < od.
    pub fn validate(&self, index: usize) -> Result<()> {
        positive(&format!("elements[{index}].L"), self.length)?;
        positive(&format!("elements[{index}].od"), self.od)?;
        if !(self.id.is_finite() && self.id >= 0.0 && self.id < self.od) {
            return Err(invalid(&format!("elements[{index}].id"), self.id, &format!("0 <= id < od = {}", self.od)));
        }
        Ok(())
    }

    /// Cross-section area A = pi (od^2 - id^2) / 4 (m^2).
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * (self.od * self.od - self.id * self.id) / 4.0
    }

    /// Diametral second moment of area I = pi (od^4 - id^4) / 64 (m^4).
    pub fn second_moment(&self) -> f64 {
        std::f64::consts::PI * (self.od.powi(4) - self.id.powi(4)) / 64.0
    }

    /// Polar second moment of area J = 2 I (m^4).
    pub fn polar_moment(&self) -> f64 {
        2.0 * self.second_moment()
    }

    /// Cowper's shear coefficient of a hollow circle (G. R. Cowper, "The shear
    /// coefficient in Timoshenko's beam theory", J. Appl. Mech. 33 (1966)
    /// 335-340, table 1): with m = id / od,
    /// `k = 6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu) (1 + m^2)^2 + (20 + 12 nu) m^2)`;
    /// `6 (1 + nu) / (7 + 6 nu)` for a solid circle.
    pub fn cowper_shear_coefficient(&self, nu: f64) -> f64 {
        let m = self.id / self.od;
        let a = (1.0 + m * m).powi(2);
        6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m * m)
    }
}

/// Which effects the bending matrices keep (all by default: Timoshenko).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamOptions {
    /// Shear deformation (false: phi = 0, Euler-Bernoulli stiffness).
    pub shear: bool,
    /// Rotary inertia rho I of the cross-sections in bending.
    pub rotary_inertia: bool,
    /// The shaft's own gyroscopic matrix (polar inertia rho J of the sections).
    pub gyroscopic: bool,
}

impl Default for BeamOptions {
    fn default() -> Self {
        Self { shear: true, rotary_inertia: true, gyroscopic: true }
    }
}

/// The matrices of one element (node a's DOFs 0..6, node b's 6..12).
#[derive(Clone, Debug)]
pub struct ElementMatrices {
    /// Mass (kg, kg m, kg m^2).
    pub m: ElementMatrix,
    /// Stiffness (N/m, N, N m).
    pub k: ElementMatrix,
    /// Gyroscopic matrix per unit spin speed (kg, kg m, kg m^2 like the mass: `Omega G q'` is a force).
    pub g: ElementMatrix,
}

/// Bending stiffness of one plane, `E I / ((1 + phi) L^3)` times
/// `[12, 6L, -12, 6L; 6L, (4+phi)L^2, -6L, (2-phi)L^2; -12, -6L, 12, -6L; 6L, (2-phi)L^2, -6L, (4+phi)L^2]`.
pub fn plane_stiffness(ei: f64, l: f64, phi: f64) -> PlaneMatrix {
    let c = ei / ((1.0 + phi) * l * l * l);
    let (a, b, d) = ((4.0 + phi) * l * l, (2.0 - phi) * l * l, 6.0 * l);
    scaled(c, [[12.0, d, -12.0, d], [d, a, -d, b], [-12.0, -d, 12.0, -d], [d, b, -d, a]])
}

/// Consistent translational mass of one plane, `rho A L / (840 (1 + phi)^2)` times
/// `[m1, m2, m3, m4; m2, m5, -m4, m6; m3, -m4, m1, -m2; m4, m6, -m2, m5]` with
/// `m1 = 312 + 588 phi + 280 phi^2`, `m2 = (44 + 77 phi + 35 phi^2) L`,
/// `m3 = 108 + 252 phi + 140 phi^2`, `m4 = -(26 + 63 phi + 35 phi^2) L`,
/// `m5 = (8 + 14 phi + 7 phi^2) L^2`, `m6 = -(6 + 14 phi + 7 phi^2) L^2`.
pub fn plane_translational_mass(rho_a: f64, l: f64, phi: f64) -> PlaneMatrix {
    let c = rho_a * l / (840.0 * (1.0 + phi).powi(2));
    let p2 = phi * phi;
    let m1 = 312.0 + 588.0 * phi + 280.0 * p2;
    let m2 = (44.0 + 77.0 * phi + 35.0 * p2) * l;
    let m3 = 108.0 + 252.0 * phi + 140.0 * p2;
    let m4 = -(26.0 + 63.0 * phi + 35.0 * p2) * l;
    let m5 = (8.0 + 14.0 * phi + 7.0 * p2) * l * l;
    let m6 = -(6.0 + 14.0 * phi + 7.0 * p2) * l * l;
    scaled(c, [[m1, m2, m3, m4], [m2, m5, -m4, m6], [m3, -m4, m1, -m2], [m4, m6, -m2, m5]])
}

/// Rotary inertia of one plane, `rho I / (30 (1 + phi)^2 L)` times
/// `[36, m8, -36, m8; m8, m9, -m8, m10; -36, -m8, 36, -m8; m8, m10, -m8, m9]` with
/// `m8 = (3 - 15 phi) L`, `m9 = (4 + 5 phi + 10 phi^2) L^2`, `m10 = (-1 - 5 phi + 5 phi^2) L^2`.
pub fn plane_rotary_mass(rho_i: f64, l: f64, phi: f64) -> PlaneMatrix {
    let c = rho_i / (30.0 * (1.0 + phi).powi(2) * l);
    let m8 = (3.0 - 15.0 * phi) * l;
    let m9 = (4.0 + 5.0 * phi + 10.0 * phi * phi) * l * l;
    let m10 = (-1.0 - 5.0 * phi + 5.0 * phi * phi) * l * l;
    scaled(c, [[36.0, m8, -36.0, m8], [m8, m9, -m8, m10], [-36.0, -m8, 36.0, -m8], [m8, m10, -m8, m9]])
}

fn scaled(c: f64, mut a: PlaneMatrix) -> PlaneMatrix {
    for row in a.iter_mut() {
        for v in row.iter_mut() {
            *v *= c;
        }
    }
    a
}

/// The x-z plane `(x_a, ry_a, x_b, ry_b)`: element DOF indices and signs.
const XZ: ([usize; 4], [f64; 4]) = ([0, 4, 6, 10], [1.0, 1.0, 1.0, 1.0]);
/// The y-z plane `(y_a, -rx_a, y_b, -rx_b)`.
const YZ: ([usize; 4], [f64; 4]) = ([1, 3, 7, 9], [1.0, -1.0, 1.0, -1.0]);

/// Adds `c T1' A T2` to `out`, `T1`, `T2` the maps of two planes.
fn add_plane(out: &mut ElementMatrix, a: &PlaneMatrix, c: f64, p1: ([usize; 4], [f64; 4]), p2: ([usize; 4], [f64; 4])) {
    for i in 0..4 {
        for j in 0..4 {
            out[p1.0[i]][p2.0[j]] += c * p1.1[i] * p2.1[j] * a[i][j];
        }
    }
}

/// Adds a two-node rod `c [1 -1; -1 1]` (or `c [2 1; 1 2]` when `mass`) on local DOF `dof` of both nodes.
fn add_rod(out: &mut ElementMatrix, dof: usize, c: f64, mass: bool) {
    let (d, o) = if mass { (2.0 * c, c) } else { (c, -c) };
    let (a, b) = (dof, dof + NODE_DOFS);
    out[a][a] += d;
    out[b][b] += d;
    out[a][b] += o;
    out[b][a] += o;
}

/// The shear parameter `phi = 12 E I / (k G A L^2)` of an element (0 without shear).
pub fn shear_parameter(sec: &Section, mat: &Material, opt: &BeamOptions) -> f64 {
    if !opt.shear {
        return 0.0;
    }
    let k = mat.shear_coefficient.unwrap_or_else(|| sec.cowper_shear_coefficient(mat.nu()));
    12.0 * mat.e * sec.second_moment() / (k * mat.g * sec.area() * sec.length * sec.length)
}

/// The element's mass, stiffness and gyroscopic matrices (the module's
/// documentation gives the formulation). The section and material are assumed
/// valid ([`Section::validate`], [`Material::new`]).
pub fn element_matrices(sec: &Section, mat: &Material, opt: &BeamOptions) -> ElementMatrices {
    let l = sec.length;
    let (a, i, j) = (sec.area(), sec.second_moment(), sec.polar_moment());
    let phi = shear_parameter(sec, mat, opt);
    let mut m = [[0.0; ELEMENT_DOFS]; ELEMENT_DOFS];
    let mut k = [[0.0; ELEMENT_DOFS]; ELEMENT_DOFS];
    let mut g = [[0.0; ELEMENT_DOFS]; ELEMENT_DOFS];
    let kb = plane_stiffness(mat.e * i, l, phi);
    let mt = plane_translational_mass(mat.rho * a, l, phi);
    let mr = plane_rotary_mass(mat.rho * i, l, phi);
    for plane in [XZ, YZ] {
        add_plane(&mut k, &kb, 1.0, plane, plane);
        add_plane(&mut m, &mt, 1.0, plane, plane);
        if opt.rotary_inertia {
            add_plane(&mut m, &mr, 1.0, plane, plane);
        }
    }
    if opt.gyroscopic {
        // rho J = 2 rho I: the polar inertia of the sections, G = 2 (Txz' Mr Tyz - Tyz' Mr Txz).
        add_plane(&mut g, &mr, 2.0, XZ, YZ);
        add_plane(&mut g, &mr, -2.0, YZ, XZ);
    }
    add_rod(&mut k, 2, mat.e * a / l, false);
    add_rod(&mut m, 2, mat.rho * a * l / 6.0, true);
    add_rod(&mut k, 5, mat.g * j / l, false);
    add_rod(&mut m, 5, mat.rho * j * l / 6.0, true);
    ElementMatrices { m, k, g }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The interdependent Timoshenko shape functions at xi = z / L: displacement
    /// N (w = N . q) and cross-section rotation P (psi = P . q), q = (w_a, psi_a, w_b, psi_b).
    fn shapes(xi: f64, l: f64, phi: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
        let c = 1.0 / (1.0 + phi);
        let (x2, x3) = (xi * xi, xi * xi * xi);
        let n = [
            c * (1.0 - 3.0 * x2 + 2.0 * x3 + phi * (1.0 - xi)),
            c * l * (xi - 2.0 * x2 + x3 + 0.5 * phi * (xi - x2)),
            c * (3.0 * x2 - 2.0 * x3 + phi * xi),
            c * l * (-x2 + x3 - 0.5 * phi * (xi - x2)),
        ];
        let p = [
            c * 6.0 / l * (x2 - xi),
            c * (1.0 - 4.0 * xi + 3.0 * x2 + phi * (1.0 - xi)),
            c * 6.0 / l * (xi - x2),
            c * (-2.0 * xi + 3.0 * x2 + phi * xi),
        ];
        // dpsi/dz
        let dp = [c * 6.0 / (l * l) * (2.0 * xi - 1.0), c / l * (-4.0 + 6.0 * xi - phi), c * 6.0 / (l * l) * (1.0 - 2.0 * xi), c / l * (-2.0 + 6.0 * xi + phi)];
        (n, p, dp)
    }

    /// The plane matrices by 5-point Gauss quadrature of the shape functions
    /// (exact for these polynomial integrands of degree <= 6): an independent
    /// check of the closed forms' transcription.
    fn quadrature(l: f64, phi: f64, ei: f64, kga: f64, rho_a: f64, rho_i: f64) -> (PlaneMatrix, PlaneMatrix, PlaneMatrix) {
        let s = (10.0f64 / 7.0).sqrt();
        let pts = [0.0, -(5.0 - 2.0 * s).sqrt() / 3.0, (5.0 - 2.0 * s).sqrt() / 3.0, -(5.0 + 2.0 * s).sqrt() / 3.0, (5.0 + 2.0 * s).sqrt() / 3.0];
        let q = 13.0 * 70f64.sqrt();
        let wts = [128.0 / 225.0, (322.0 + q) / 900.0, (322.0 + q) / 900.0, (322.0 - q) / 900.0, (322.0 - q) / 900.0];
        let (mut k, mut mt, mut mr) = ([[0.0; 4]; 4], [[0.0; 4]; 4], [[0.0; 4]; 4]);
        for (x, w) in pts.iter().zip(wts) {
            let xi = 0.5 * (x + 1.0);
            let dz = 0.5 * l * w;
            let (n, p, dp) = shapes(xi, l, phi);
            // dN/dz by a central difference is avoided: the shear strain w' - psi is
            // constant, -phi/((1+phi) L) times (1, L/2, -1, L/2) (interdependent interpolation).
            let c = phi / ((1.0 + phi) * l);
            let gam = [-c, -c * l / 2.0, c, -c * l / 2.0];
            for a in 0..4 {
                for b in 0..4 {
                    k[a][b] += dz * (ei * dp[a] * dp[b] + kga * gam[a] * gam[b]);
                    mt[a][b] += dz * rho_a * n[a] * n[b];
                    mr[a][b] += dz * rho_i * p[a] * p[b];
                }
            }
        }
        (k, mt, mr)
    }

    #[test]
    fn shear_strain_of_the_shape_functions_is_constant() {
        // w' - psi by central differences of N against the constant used in `quadrature`.
        let (l, phi) = (0.7, 0.37);
        let c = phi / ((1.0 + phi) * l);
        let gam = [-c, -c * l / 2.0, c, -c * l / 2.0];
        for xi in [0.1, 0.45, 0.8] {
            let h = 1e-6;
            let (np, _, _) = shapes(xi + h, l, phi);
            let (nm, _, _) = shapes(xi - h, l, phi);
            let (_, p, _) = shapes(xi, l, phi);
            for a in 0..4 {
                let dn = (np[a] - nm[a]) / (2.0 * h * l);
                assert!((dn - p[a] - gam[a]).abs() < 1e-8, "dof {a} at xi {xi}: {} vs {}", dn - p[a], gam[a]);
            }
        }
    }

    #[test]
    fn closed_forms_equal_the_quadrature_of_the_shape_functions() {
        let (l, e, g, kk) = (0.3, 2.1e11, 8.1e10, 0.8);
        let sec = Section { length: l, od: 0.12, id: 0.04 };
        let (a, i) = (sec.area(), sec.second_moment());
        let phi = 12.0 * e * i / (kk * g * a * l * l);
        assert!(phi > 0.1, "a section where shear matters: phi = {phi}");
        let (kq, mtq, mrq) = quadrature(l, phi, e * i, kk * g * a, 7800.0 * a, 7800.0 * i);
        let pairs = [(plane_stiffness(e * i, l, phi), kq), (plane_translational_mass(7800.0 * a, l, phi), mtq), (plane_rotary_mass(7800.0 * i, l, phi), mrq)];
        for (which, (closed, quad)) in pairs.iter().enumerate() {
            let scale = quad.iter().flatten().fold(0.0f64, |s, v| s.max(v.abs()));
            for r in 0..4 {
                for c in 0..4 {
                    // measured: below 2e-15 relative to the largest entry
                    assert!((closed[r][c] - quad[r][c]).abs() < 1e-13 * scale, "matrix {which} [{r}][{c}]: {} vs {}", closed[r][c], quad[r][c]);
                }
            }
        }
    }

    #[test]
    fn cowper_coefficient_of_solid_and_thin_circles() {
        let nu = 0.3;
        let solid = Section { length: 1.0, od: 0.1, id: 0.0 };
        assert!((solid.cowper_shear_coefficient(nu) - 6.0 * 1.3 / 8.8).abs() < 1e-15);
        // thin-walled tube, m -> 1: 2 (1 + nu) / (4 + 3 nu) (Cowper 1966, table 1)
        let thin = Section { length: 1.0, od: 0.1, id: 0.1 * (1.0 - 1e-7) };
        assert!((thin.cowper_shear_coefficient(nu) - 2.6 / 4.9).abs() < 1e-6);
    }

    #[test]
    fn materials_and_sections_are_checked_by_field() {
        let err = |r: Result<Material>| match r {
            Err(GearError::InvalidParameter { field, .. }) => field,
            other => panic!("expected an error, got {other:?}"),
        };
        assert_eq!(err(Material::new(-1.0, None, Some(0.3), 7800.0, None)), "material.E");
        assert_eq!(err(Material::new(2e11, None, Some(0.6), 7800.0, None)), "material.nu");
        assert_eq!(err(Material::new(2e11, Some(8e10), Some(0.3), 7800.0, None)), "material.nu");
        assert_eq!(err(Material::new(2e11, None, None, 7800.0, None)), "material.G");
        assert_eq!(err(Material::new(2e11, Some(5e10), None, 7800.0, None)), "material.G");
        assert_eq!(err(Material::new(2e11, None, Some(0.3), 0.0, None)), "material.rho");
        assert_eq!(err(Material::new(2e11, None, Some(0.3), 7800.0, Some(1.5))), "material.shear_coefficient");
        let m = Material::new(2e11, None, Some(0.3), 7800.0, None).unwrap();
        assert!((m.nu() - 0.3).abs() < 1e-15);
        let bad = Section { length: 0.1, od: 0.05, id: 0.05 };
        match bad.validate(3) {
            Err(GearError::InvalidParameter { field, .. }) => assert_eq!(field, "elements[3].id"),
            other => panic!("{other:?}"),
        }
        match (Section { length: 0.0, od: 0.05, id: 0.0 }).validate(0) {
            Err(GearError::InvalidParameter { field, .. }) => assert_eq!(field, "elements[0].L"),
            other => panic!("{other:?}"),
        }
    }
}
