//! A beam shaft (record key `[[shaft]] kind = "beam"`, docs/model.md, "Beam
//! shafts"): Timoshenko elements of [`crate::rotor`] between consecutive nodes,
//! each node a lateral body of the train with the DOFs `x, y, rx, ry, th` (the
//! axial one left out) or, on a shaft with `axial = true`, `x, y, z, rx, ry, th`
//! (the rod's `E A / L` and consistent axial mass; the axial motion of the straight
//! element is decoupled from bending and torsion, so leaving it out loses the axial
//! modes alone), contiguous over the shaft. An inertia element: the
//! shaft's consistent mass matrix with the bodies at its nodes (mass on `x, y` (and `z`),
//! polar inertia `J` on `th`, diametral inertia `Id` on `rx, ry`) is one
//! constant symmetric positive definite block `M`, factored once at assembly
//! (`M = L L^T`, its nonzeros kept: `sparse.rs`); [`Element::accelerate`] turns the forces on the
//! block into accelerations by the two triangular solves, in place.
//!
//! Its forces on the block: `-K q - (beta K + w G) q'` (bending with shear, torsion;
//! the stiffness-proportional damping `beta K`; the
//! gyroscopic term of the sections and discs at the shaft's nominal speed `w`,
//! times the excitation clock's rate in a run-up), the weight `-g M e_y` (the
//! consistent weight of the shaft and the discs' weights; `e_y` is 1 on every
//! `y`) and, for a body with an eccentricity `rho` at a node, the unbalance
//! force `m rho phi'^2 (cos phi, sin phi)` on the node's `x, y` (the
//! rotordynamic convention: not the exact coupling of a lumped body's 3x3
//! block, `body.rs`).

use super::torque::Prescribed;
use super::{Assembly, Element, Eval, FromRecord, LinearParts, StiffnessKey, Tangent, Vals, ValsMut};
use crate::error::{GearError, Result};
use crate::rotor::{BeamShaft, Disc, NODE_DOFS};
use crate::train::record::{BEAM_AXIAL_NODE_DOFS, BEAM_NODE_DOFS, MAX_DOFS};
use reduction::{cholesky, craig_bampton, Failure};

pub mod reduction;
pub mod sparse;

use sparse::{Factor, Rows};

/// The rows of a node's 6 rotor DOFs (`x, y, z, rx, ry, rz`) the train keeps, in its order:
/// without the axial `z`, or (`axial = true`) all six.
const KEPT: [usize; BEAM_NODE_DOFS] = [0, 1, 3, 4, 5];
const KEPT_AXIAL: [usize; BEAM_AXIAL_NODE_DOFS] = [0, 1, 2, 3, 4, 5];

/// An eccentric body at a node: its eccentric slot, the node's `x, y, th` and `m rho`.
#[derive(Clone, Copy, Debug)]
pub struct Unbalance {
    pub slot: usize,
    pub ix: usize,
    pub iy: usize,
    pub th: usize,
    pub m_rho: f64,
    /// The node's sense of rotation (`+1` or `-1`, `BodyEl::sense`): `d psi / d th`.
    pub sense: f64,
}

/// A beam shaft's block: its DOFs `offset .. offset + nb`, its matrices and the factor of its mass.
#[derive(Clone, Debug)]
pub struct BeamEl {
    /// Its index among the record's shafts (its name `shaft[i]`).
    pub index: usize,
    pub name: String,
    pub offset: usize,
    pub nb: usize,
    /// DOFs per node: 5 (`x, y, rx, ry, th`) or, with the axial DOF, 6 (`x, y, z, rx, ry, th`).
    pub nd: usize,
    /// The nominal speed of its nodes (rad/s) and the stiffness-proportional damping `beta` (s).
    pub w: f64,
    pub beta: f64,
    /// `nb x nb`, row-major: mass, stiffness, gyroscopic per unit speed.
    pub m: Vec<f64>,
    pub k: Vec<f64>,
    pub g: Vec<f64>,
    /// The half bandwidth of `m`, `k`, `g` and the factor of `m`.
    pub band: usize,
    /// The nonzeros of `k`, of `g` and of the factor, for the products and solves of every
    /// evaluation (`sparse.rs`: the bending planes, the torsion and the axial motion uncoupled).
    pub k_rows: Rows,
    pub g_rows: Rows,
    pub factor: Factor,
    /// The weight on the block (`-g M e_y`, N and N m).
    pub weight: Vec<f64>,
    pub unbalance: Vec<Unbalance>,
    /// The rotations' indices within the block (for the rigid rotation's inertia).
    pub th: Vec<usize>,
    /// Its nodes in the block (all the shaft's, or the kept ones of a reduction) and
    /// its modal coordinates (after the nodes' DOFs; 0 without a reduction).
    pub nodes: usize,
    /// Where each node's DOFs start in the block (`nodes + 1` entries, the last one where the
    /// modal coordinates start) and whether the node has its tilts (a reduced shaft's kept node
    /// may have them condensed: then its DOFs are `x, y, (z,) th`).
    pub starts: Vec<usize>,
    pub tilts: Vec<bool>,
    pub modes: usize,
    /// The fixed-interface modes' circular frequencies (rad/s) of a reduction.
    pub fixed_interface: Vec<f64>,
    /// A DOF of the block whose motion is prescribed (a run-up's reference or a prescribed
    /// speed's rotation at a node; None: every DOF follows its equation, `Held`).
    pub held: Option<Box<Held>>,
    /// The shaft's node count (all its nodes, the condensed ones too), the shaft's node of each
    /// node in the block (increasing) and a reduction's `T` (`nd * shaft_nodes x nb`, row-major:
    /// every node's DOFs from the block's, `reduction.rs`; empty without a reduction, the identity).
    pub shaft_nodes: usize,
    pub kept: Vec<usize>,
    pub t: Vec<f64>,
}

/// A DOF `r` of the block whose motion is prescribed (docs/model.md, "Beam shafts"): the
/// accelerations of the others solve `M_ff a_f = F_f - M_fr a_r` (`f` every DOF but `r`), the
/// reaction on `r` is whatever keeps its motion. Formed once at assembly: the factor of `M_ff`
/// (the block's `M` with row and column `r` replaced by the identity's, factored) and
/// `c = M_ff^-1 M_fr` (0 at `r`), so that `a_f = M_ff^-1 F_f - c a_r`.
#[derive(Clone, Debug)]
pub struct Held {
    /// Its index within the block.
    pub r: usize,
    /// The nonzeros of the Cholesky factor of `M` with row and column `r` the identity's.
    pub factor: Factor,
    /// `c = M_ff^-1 M_fr`, the free DOFs' accelerations per unit acceleration of `r` (0 at `r`).
    pub c: Vec<f64>,
    /// What moves it: a prescribed speed (its ripple's acceleration `a_r`, the deviation from the
    /// nominal rotation), or (None) a run-up's reference, whose deviation from the rigid rotation
    /// is held (`a_r = 0`) while the rigid acceleration `alpha` loads the block by `-M n alpha`:
    /// the free rows get `M_ff^-1 (F_f - (M n)_f alpha) = M_ff^-1 F_f - n_f alpha - c n_r alpha`
    /// (`n_r = 1`, the reference; `runup.rs` subtracts `n alpha`).
    pub drive: Option<Prescribed>,
}

impl BeamEl {
    /// The shaft's matrices over the train's DOFs of its nodes (the axial ones dropped
    /// unless `axial`): mass, stiffness, gyroscopic per unit speed (`nb x nb`).
    pub fn reduced(s: &BeamShaft, axial: bool) -> Result<(usize, Vec<f64>, Vec<f64>, Vec<f64>)> {
        let full = s.matrices()?;
        let nodes = s.nodes();
        let kept: &[usize] = if axial { &KEPT_AXIAL } else { &KEPT };
        let nd = kept.len();
        let nb = nd * nodes;
        let map: Vec<usize> = (0..nb).map(|r| NODE_DOFS * (r / nd) + kept[r % nd]).collect();
        let take = |a: &[f64]| -> Vec<f64> {
            let mut out = vec![0.0; nb * nb];
            for (r, &fr) in map.iter().enumerate() {
                for (c, &fc) in map.iter().enumerate() {
                    out[r * nb + c] = a[fr * full.n + fc];
                }
            }
            out
        };
        Ok((nb, take(&full.m), take(&full.k), take(&full.g)))
    }

    /// `M^{-1} f` in place over the block `f` (`nb` values): forward and back substitution.
    #[inline(always)]
    pub(crate) fn solve(&self, f: &mut [f64]) {
        self.factor.solve(f);
    }

    /// Prescribes the motion of the block's DOF `r` (see [`Held`]; `drive` None: a run-up's
    /// reference): factors `M_ff` and forms `c = M_ff^-1 M_fr`, once.
    pub fn hold(&mut self, r: usize, drive: Option<Prescribed>) -> Result<()> {
        let nb = self.nb;
        let mut a = self.m.clone();
        for j in 0..nb {
            a[r * nb + j] = 0.0;
            a[j * nb + r] = 0.0;
        }
        a[r * nb + r] = 1.0;
        // a principal submatrix of a positive definite M: positive definite
        let chol = cholesky(&a, nb).map_err(|i| GearError::InvalidArgument(format!("shaft[{}]: the mass matrix without its held DOF {r} is singular at the DOF {i} of the block", self.index)))?;
        let factor = Factor::new(&chol, nb);
        let mut c: Vec<f64> = (0..nb).map(|i| if i == r { 0.0 } else { self.m[i * nb + r] }).collect();
        factor.solve(&mut c);
        self.held = Some(Box::new(Held { r, factor, c, drive }));
        Ok(())
    }

    /// Subtracts `K q + (beta K + W G) v` (`W`: the spin speed) from `f`, over the block:
    /// `K (q + beta v)` and `W G v` row by row over their nonzeros (`u = q + beta v` formed
    /// once, on the stack).
    #[inline(always)]
    fn linear(&self, q: Vals, v: Vals, spin: f64, f: &mut ValsMut) {
        let (nb, o) = (self.nb, self.offset);
        let (q, v) = (&q.slice()[o..o + nb], &v.slice()[o..o + nb]);
        let mut u = [0.0; MAX_DOFS];
        for ((u, &q), &v) in u.iter_mut().zip(q).zip(v) {
            *u = q + self.beta * v;
        }
        for i in 0..nb {
            let ku = self.k_rows.dot(i, &u);
            let gv = self.g_rows.dot(i, v);
            f.sub(o + i, ku + spin * gv);
        }
    }

    /// The rigid rotation's polar inertia of the block (its nodes' rotations all 1; kg m^2).
    pub fn polar_inertia(&self) -> f64 {
        self.th.iter().map(|&a| self.th.iter().map(|&b| self.m[a * self.nb + b]).sum::<f64>()).sum()
    }
}


impl FromRecord for BeamEl {
    fn from_record(a: &mut Assembly) -> Result<Vec<Self>> {
        let mut out = Vec::new();
        for (index, s) in a.record.shafts.iter().enumerate() {
            let Some(spec) = &s.beam else { continue };
            let e = format!("shaft[{index}]");
            let nodes: Vec<usize> = (s.body_a..s.body_a + spec.node_bodies()).collect();
            // the discs: the bodies at the node bodies; a condensed node carries its Id alone
            let mut discs: Vec<Disc> = nodes
                .iter()
                .enumerate()
                .map(|(k, &b)| {
                    let body = &a.record.bodies[b];
                    Disc { node: spec.node_of(k), mass: body.mass, jp: body.j, id: spec.id[spec.node_of(k)] }
                })
                .collect();
            let kept: Vec<usize> = (0..nodes.len()).map(|k| spec.node_of(k)).collect();
            discs.extend((0..spec.nodes()).filter(|n| !kept.contains(n) && spec.id[*n] != 0.0).map(|n| Disc { node: n, mass: 0.0, jp: 0.0, id: spec.id[n] }));
            let shaft = BeamShaft { material: spec.material.clone(), elements: spec.elements.clone(), discs, bearings: vec![], options: spec.options };
            let nd = spec.node_dofs();
            let (nf, m, k, g) = Self::reduced(&shaft, spec.axial).map_err(|err| match err {
                GearError::InvalidParameter { field, value, allowed } => GearError::InvalidParameter { field: format!("{e}.{field}"), value, allowed },
                other => other,
            })?;
            let grav = a.record.g;
            // the consistent weight -g M e_y of the whole shaft
            let weight: Vec<f64> = (0..nf).map(|r| -grav * (0..spec.nodes()).map(|n| m[r * nf + nd * n + 1]).sum::<f64>()).collect();
            let (nb, m, k, g, weight, fixed_interface, t) = match &spec.reduction {
                None => (nf, m, k, g, weight, vec![], vec![]),
                Some(red) => {
                    // the kept nodes' DOFs (a node whose tilts are condensed keeps x, y, (z,) th)
                    let boundary: Vec<usize> = red.kept.iter().enumerate().flat_map(|(k, &n)| spec.body_positions(k).into_iter().map(move |d| nd * n + d)).collect();
                    let mass: f64 = (0..spec.nodes()).map(|n| m[(nd * n) * nf..(nd * n + 1) * nf].iter().step_by(nd).sum::<f64>()).sum();
                    let r = craig_bampton(nf, &m, &k, &g, &weight, &boundary, red.modes, mass).map_err(|f| match f {
                        Failure::Stiffness(i) => GearError::InvalidParameter {
                            field: format!("{e}.reduction.kept"),
                            value: format!("{:?} (the condensed nodes' stiffness singular at their DOF {i})", red.kept),
                            allowed: "kept nodes that hold the shaft (at least one)".into(),
                        },
                        Failure::Mass(i) => GearError::InvalidParameter {
                            field: format!("{e}.elements"),
                            value: format!("a mass matrix of the condensed nodes singular at their DOF {i}"),
                            allowed: "a shaft whose consistent mass is positive definite".into(),
                        },
                    })?;
                    (r.n, r.m, r.k, r.g, r.weight, r.frequencies, r.t)
                }
            };
            let offset = a.bodies[s.body_a].xy.expect("validated: beam nodes are lateral").0;
            // the nodes' DOFs are contiguous: x, y, (z,) (rx, ry,) th per node, then the modal coordinates (assembly.rs)
            let mut starts = vec![0];
            for k_ in 0..nodes.len() {
                starts.push(starts[k_] + spec.body_dofs(k_));
            }
            for (k_, &b) in nodes.iter().enumerate() {
                let el = &a.bodies[b];
                debug_assert_eq!(el.xy.map(|p| p.0), Some(offset + starts[k_]));
                debug_assert_eq!(el.th, offset + starts[k_ + 1] - 1);
            }
            let chol = cholesky(&m, nb).map_err(|i| GearError::InvalidParameter {
                field: format!("{e}.elements"),
                value: format!("a mass matrix singular at the DOF {i} of the block"),
                allowed: "a shaft whose consistent mass with the bodies at its nodes is positive definite".into(),
            })?;
            let band = (0..nb * nb)
                .filter(|&p| m[p] != 0.0 || k[p] != 0.0 || g[p] != 0.0 || chol[p] != 0.0)
                .map(|p| (p / nb).abs_diff(p % nb))
                .max()
                .unwrap_or(0);
            let unbalance = nodes
                .iter()
                .filter(|&&b| a.bodies[b].eccentric())
                .map(|&b| {
                    let el = &a.bodies[b];
                    let (ix, iy) = el.xy.expect("lateral");
                    Unbalance { slot: el.slot, ix, iy, th: el.th, m_rho: el.mass * el.rho, sense: el.sense }
                })
                .collect();
            let th = (0..nodes.len()).map(|k_| starts[k_ + 1] - 1).collect();
            let modes = nb - starts[nodes.len()];
            let tilts = (0..nodes.len()).map(|k_| spec.body_has_tilts(k_)).collect();
            let (k_rows, g_rows, factor) = (Rows::dense(&k, nb), Rows::dense(&g, nb), Factor::new(&chol, nb));
            out.push(BeamEl { index, name: spec.name.clone(), offset, nb, nd, w: a.bodies[s.body_a].sense * a.bodies[s.body_a].w, beta: spec.beta, m, k, g, band, k_rows, g_rows, factor, weight, unbalance, th, nodes: nodes.len(), starts, tilts, modes, fixed_interface, shaft_nodes: spec.nodes(), kept, t, held: None });
        }
        Ok(out)
    }
}

impl Element for BeamEl {
    fn indices_within(&self, n: usize, slots: usize, _groups: usize) -> bool {
        self.offset + self.nb <= n
            && self.m.len() == self.nb * self.nb
            && self.k.len() == self.nb * self.nb
            && self.g.len() == self.nb * self.nb
            && self.weight.len() == self.nb
            && self.unbalance.iter().all(|u| u.slot < slots && u.ix < n && u.iy < n && u.th < n)
    }

    #[inline(always)]
    fn add_forces(&self, cx: &Eval, f: &mut ValsMut) {
        self.linear(cx.q, cx.v, self.w * cx.rate, f);
        for (r, &w) in self.weight.iter().enumerate() {
            f.add(self.offset + r, w);
        }
        for u in &self.unbalance {
            let sp = cx.spin(u.slot);
            let a = u.m_rho * sp.dphi * sp.dphi;
            f.add(u.ix, a * sp.c);
            f.add(u.iy, a * sp.s);
        }
    }

    #[inline(always)]
    fn add_tangent(&self, cx: &Eval, tg: &Tangent, f: &mut ValsMut, df: &mut ValsMut) {
        self.add_forces(cx, f);
        self.linear(tg.u, tg.w, self.w * cx.rate, df);
        for u in &self.unbalance {
            let (sp, dsp) = (cx.spin(u.slot), tg.dspin(u.slot));
            let a = u.m_rho * sp.dphi * sp.dphi;
            let da = 2.0 * u.m_rho * sp.dphi * dsp.ddphi;
            df.add(u.ix, da * sp.c + a * dsp.dc);
            df.add(u.iy, da * sp.s + a * dsp.ds);
        }
    }

    fn add_force_jacobian(&self, cx: &Eval, dq: &mut [f64], dv: &mut [f64]) {
        let n = cx.q.slice().len();
        let (nb, o, spin) = (self.nb, self.offset, self.w * cx.rate);
        for i in 0..nb {
            for j in 0..nb {
                dq[(o + i) * n + o + j] -= self.k[i * nb + j];
                dv[(o + i) * n + o + j] -= spin * self.g[i * nb + j] + self.beta * self.k[i * nb + j];
            }
        }
        for u in &self.unbalance {
            let sp = cx.spin(u.slot);
            let a = u.m_rho * sp.dphi * sp.dphi;
            let (a, da) = (u.sense * a, u.sense * 2.0 * u.m_rho * sp.dphi);
            // psi = s (w t + th + phase): d(cos)/d(th) = -s sin, d(sin)/d(th) = s cos; psi' = s (w + th')
            dq[u.ix * n + u.th] -= a * sp.s;
            dq[u.iy * n + u.th] += a * sp.c;
            dv[u.ix * n + u.th] += da * sp.c;
            dv[u.iy * n + u.th] += da * sp.s;
        }
    }

    /// `M^-1 f`, or with a held DOF `r` (`Held`) `a_f = M_ff^-1 f_f - c a_r` and `a_r`.
    #[inline(always)]
    fn accelerate(&self, cx: &Eval, f: &mut ValsMut) {
        let f = &mut f.slice()[self.offset..self.offset + self.nb];
        let Some(h) = &self.held else {
            self.solve(f);
            return;
        };
        // the prescribed acceleration, or a run-up's rigid one (its inertial load, `Held`)
        let a = match &h.drive {
            Some(p) => p.acceleration(cx.t),
            None => cx.alpha,
        };
        f[h.r] = 0.0;
        h.factor.solve(f);
        if a != 0.0 {
            for (f, c) in f.iter_mut().zip(&h.c) {
                *f -= c * a;
            }
        }
        // the held DOF's own: the prescribed acceleration (a run-up's deviation: 0)
        f[h.r] = if h.drive.is_some() { a } else { 0.0 };
    }

    /// The same solves on the forces' tangent (the held DOF's acceleration depends on no state).
    #[inline(always)]
    fn accelerate_tangent(&self, _cx: &Eval, _tg: &Tangent, _f: Vals, df: &mut ValsMut) {
        let df = &mut df.slice()[self.offset..self.offset + self.nb];
        match &self.held {
            None => self.solve(df),
            Some(h) => {
                df[h.r] = 0.0;
                h.factor.solve(df);
            }
        }
    }

    fn stiffness_names(&self, out: &mut Vec<(StiffnessKey, String)>) {
        out.push(((1, self.index, 0), format!("shaft[{}]", self.index)));
    }

    /// Its mass (with the bodies at its nodes), stiffness, damping `beta K` and gyroscopic term `w G` at the nominal speed.
    fn add_linear(&self, lin: &mut LinearParts) {
        let (n, nb, o) = (lin.n, self.nb, self.offset);
        for i in 0..nb {
            for j in 0..nb {
                lin.mass[(o + i) * n + o + j] += self.m[i * nb + j];
                lin.gyroscopic[(o + i) * n + o + j] += self.w * self.g[i * nb + j];
                lin.damping[(o + i) * n + o + j] += self.beta * self.k[i * nb + j];
            }
        }
        let k = lin.stiffness_of(&format!("shaft[{}]", self.index));
        for i in 0..nb {
            for j in 0..nb {
                k[(o + i) * n + o + j] += self.k[i * nb + j];
            }
        }
    }

    fn add_mean_load(&self, f0: &mut [f64]) {
        for (r, &w) in self.weight.iter().enumerate() {
            f0[self.offset + r] += w;
        }
    }
}
