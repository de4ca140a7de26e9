//! A rigid body (record key `[[body]]`): its rotation `th` (the deviation
//! from its nominal rotation `w t`) and, when lateral, its centre's
//! displacement `x, y` with an eccentric mass centre at `rho` (angle
//! `w t + th + rho_phase`). An inertia element: the body's 3x3 block
//! `[m 0 -m rho s; 0 m m rho c; -m rho s, m rho c, J + m rho^2]` has the exact
//! solution
//!
//! ```text
//! J th'' = f_th + rho (s f_x - c f_y),  x'' = f_x / m + rho s th'',  y'' = f_y / m - rho c th''
//! ```
//!
//! with the weight `m g` along `-y` and the centrifugal force `m rho phi'^2 (c, s)`
//! in `f_x, f_y` (docs/model.md, Eq. 6). Its mean load is its weight.
//!
//! A body turning clockwise (`sense = -1`, `[speed] senses = "physical"`) has its mass centre
//! at `psi = -(w t + th + rho_phase)`: [`Spin`] holds `sin psi, cos psi` and `psi'`, and the
//! coupling terms take `sense rho` (`d psi / d th = sense`); the centrifugal force is
//! `m rho psi'^2 (cos psi, sin psi)`.
//!
//! A spatial body (`spatial = true`) has the axial `z` and the tilts `rx, ry` besides (DOF
//! order `x, y, z, rx, ry, th`; [`Spatial`], the DOF map): their inertia and gyroscopic
//! coupling are the element [`super::spatial`]'s, so that a planar train pays nothing for them.

use super::{Assembly, Element, Eval, FromRecord, LinearParts, Spin, SpinTangent, Tangent, Vals, ValsMut};
use crate::error::Result;
use crate::models::gear8::rotate;
use crate::train::ratio::Ratio;

/// A body's DOFs and inertia data.
#[derive(Clone, Debug)]
pub struct BodyEl {
    /// Its index among the record's bodies.
    pub index: usize,
    /// Index of the rotation `th` in the position vector.
    pub th: usize,
    /// Indices of `x`, `y` (lateral bodies).
    pub xy: Option<(usize, usize)>,
    /// Nominal speed (rad/s) and its exact ratio to the reference speed.
    pub w: f64,
    pub ratio: Ratio,
    /// Its speed group (the `sin_cos` of `w t` it shares) and its slot among the
    /// eccentric bodies (`rho != 0`; both `usize::MAX` where unused).
    pub group: usize,
    pub slot: usize,
    pub inv_j: f64,
    pub inv_m: f64,
    pub mass: f64,
    pub rho: f64,
    /// Its sense of rotation in the common frame (`+1` counter-clockwise seen from +z, `-1`
    /// clockwise; `kinematics::senses`) and `sense rho` (the eccentric coupling's).
    pub sense: f64,
    pub rho_s: f64,
    /// `m rho` (its centrifugal force is `m rho phi'^2`).
    pub m_rho: f64,
    /// (sin, cos) of `rho_phase`, and whether it is nonzero.
    pub rho_phase: (f64, f64),
    pub has_rho_phase: bool,
    /// Weight `m g` of a lateral body (N).
    pub weight: f64,
    /// The radius that turns its rotation into a length (state scales): its base
    /// radius, or that of the gear its shafts lead to.
    pub radius: f64,
    /// Whether the body is a node of a beam shaft (`beam.rs`): then the beam
    /// element owns its inertia, weight and unbalance, and this one does nothing.
    pub beam: bool,
    /// A spatial body's axial and tilting DOFs (None: planar).
    pub spatial: Option<Spatial>,
}

/// The axial displacement `z` and the tilts `rx, ry` of a spatial body: their
/// indices, the diametral inertia `Id` (and its inverse) and the spin momentum
/// `J w` (the polar inertia times the nominal speed) of its gyroscopic coupling
/// `Id rx'' + J w r ry' = M_x`, `Id ry'' - J w r rx' = M_y` (`r` the excitation
/// clock's rate; the beam nodes' convention, docs/model.md, "Spatial bodies").
#[derive(Clone, Copy, Debug)]
pub struct Spatial {
    pub iz: usize,
    pub irx: usize,
    pub iry: usize,
    pub id: f64,
    pub inv_id: f64,
    pub spin_j: f64,
}

impl BodyEl {
    /// Whether the body has an eccentric mass centre (a slot in [`Eval::spin`]).
    #[inline(always)]
    pub fn eccentric(&self) -> bool {
        self.rho != 0.0
    }

    /// Its rotating geometry at the excitation time (`sg`: its group's sin and cos of `w t`).
    #[inline(always)]
    pub fn spin(&self, sg: (f64, f64), rate: f64, q: Vals, v: Vals) -> Spin {
        let (mut s, mut c) = rotate(sg.0, sg.1, q.at(self.th));
        if self.has_rho_phase {
            let (sp, cp) = self.rho_phase;
            (s, c) = (s * cp + c * sp, c * cp - s * sp);
        }
        // (a clockwise body: psi = -phi, sin psi = -sin phi, psi' = -phi')
        Spin { s: self.sense * s, c, dphi: self.sense * (self.w * rate + v.at(self.th)) }
    }

    /// The tangent of its geometry along `(u, w)` (`d psi = sense u_th`, `d psi' = sense w_th`).
    #[inline(always)]
    pub fn spin_tangent(&self, sp: &Spin, u: Vals, w: Vals) -> SpinTangent {
        let (du, dw) = (self.sense * u.at(self.th), self.sense * w.at(self.th));
        SpinTangent { ds: sp.c * du, dc: -sp.s * du, ddphi: dw }
    }
}

/// The bodies are the DOF map itself: the assembly numbers their DOFs first.
impl FromRecord for BodyEl {
    fn from_record(a: &mut Assembly) -> Result<Vec<Self>> {
        Ok(a.bodies.to_vec())
    }
}

impl Element for BodyEl {
    fn indices_within(&self, n: usize, slots: usize, groups: usize) -> bool {
        self.th < n && self.xy.map_or(true, |(ix, iy)| ix < n && iy < n) && (!self.eccentric() || (self.slot < slots && self.group < groups))
    }

    #[inline(always)]
    fn accelerate(&self, cx: &Eval, f: &mut ValsMut) {
        if self.beam {
            return;
        }
        match self.xy {
            Some((ix, iy)) => {
                let mut fx = f.at(ix);
                let mut fy = f.at(iy) - self.weight;
                // no eccentric slot: rho = 0 (assembly.rs gives a slot to rho != 0 alone)
                if self.slot == usize::MAX {
                    f.set(ix, fx * self.inv_m);
                    f.set(iy, fy * self.inv_m);
                    if cx.runup && self.index == cx.kinematic {
                        f.set(self.th, cx.alpha);
                    } else {
                        f.scale(self.th, self.inv_j);
                    }
                    return;
                }
                let sp = cx.spin(self.slot);
                let u = self.m_rho * sp.dphi * sp.dphi;
                fx += u * sp.c;
                fy += u * sp.s;
                let a = if cx.runup && self.index == cx.kinematic { cx.alpha } else { (f.at(self.th) + self.rho_s * (sp.s * fx - sp.c * fy)) * self.inv_j };
                f.set(self.th, a);
                f.set(ix, fx * self.inv_m + self.rho_s * sp.s * a);
                f.set(iy, fy * self.inv_m - self.rho_s * sp.c * a);
            }
            None => f.scale(self.th, self.inv_j),
        }
    }

    #[inline(always)]
    fn accelerate_tangent(&self, cx: &Eval, tg: &Tangent, f: Vals, df: &mut ValsMut) {
        if self.beam {
            return;
        }
        match self.xy {
            Some((ix, iy)) => {
                if self.rho == 0.0 {
                    df.scale(ix, self.inv_m);
                    df.scale(iy, self.inv_m);
                    df.scale(self.th, self.inv_j);
                    return;
                }
                let (sp, dsp) = (cx.spin(self.slot), tg.dspin(self.slot));
                let (mut fx, mut fy) = (f.at(ix), f.at(iy) - self.weight);
                let (mut dfx, mut dfy) = (df.at(ix), df.at(iy));
                let q = self.m_rho * sp.dphi * sp.dphi;
                let dq = 2.0 * self.mass * self.rho * sp.dphi * dsp.ddphi;
                fx += q * sp.c;
                fy += q * sp.s;
                dfx += dq * sp.c + q * dsp.dc;
                dfy += dq * sp.s + q * dsp.ds;
                let a = (f.at(self.th) + self.rho_s * (sp.s * fx - sp.c * fy)) * self.inv_j;
                let da = (df.at(self.th) + self.rho_s * (dsp.ds * fx + sp.s * dfx - dsp.dc * fy - sp.c * dfy)) * self.inv_j;
                df.set(self.th, da);
                df.set(ix, dfx * self.inv_m + self.rho_s * (dsp.ds * a + sp.s * da));
                df.set(iy, dfy * self.inv_m - self.rho_s * (dsp.dc * a + sp.c * da));
            }
            None => df.scale(self.th, self.inv_j),
        }
    }

    /// `J + m rho^2` on the rotation (the eccentric coupling left out: its mean
    /// over a revolution is zero), `m` on `x` and `y`.
    fn add_linear(&self, lin: &mut LinearParts) {
        if self.beam {
            return;
        }
        let n = lin.n;
        lin.mass[self.th * n + self.th] = 1.0 / self.inv_j + self.mass * self.rho * self.rho;
        if let Some((ix, iy)) = self.xy {
            lin.mass[ix * n + ix] = self.mass;
            lin.mass[iy * n + iy] = self.mass;
        }
    }

    fn add_mean_load(&self, f0: &mut [f64]) {
        if self.beam {
            return;
        }
        if let Some((_, iy)) = self.xy {
            f0[iy] -= self.weight;
        }
    }
}

