//! The axial and tilting DOFs of a spatial lumped body (`[[body]] spatial = true`,
//! docs/model.md, "Spatial bodies"): an inertia element over the body's `z, rx, ry`
//! (its `x, y, th` stay the body element's, [`super::body`]) with the gyroscopic
//! coupling of the spinning body,
//!
//! ```text
//! m z'' = f_z,   Id rx'' = M_x - J w r ry',   Id ry'' = M_y + J w r rx'
//! ```
//!
//! (`r` the excitation clock's rate; the beam nodes' convention; `w` is `s w`, the nominal speed
//! with the body's sense `s = -1` where it turns clockwise, `[speed] senses`). A kind of its own,
//! so that a planar train visits an empty list and pays nothing for it.

use super::body::Spatial;
use super::{Assembly, Element, Eval, FromRecord, LinearParts, Tangent, Vals, ValsMut};
use crate::error::Result;

/// A spatial body's axial and tilting DOFs, its mass and its inverse.
#[derive(Clone, Debug)]
pub struct SpatialEl {
    pub dofs: Spatial,
    pub mass: f64,
    pub inv_m: f64,
}

impl FromRecord for SpatialEl {
    fn from_record(a: &mut Assembly) -> Result<Vec<Self>> {
        Ok(a.bodies.iter().filter_map(|b| b.spatial.map(|dofs| SpatialEl { dofs, mass: b.mass, inv_m: b.inv_m })).collect())
    }
}

impl Element for SpatialEl {
    fn indices_within(&self, n: usize, _slots: usize, _groups: usize) -> bool {
        let s = &self.dofs;
        s.iz < n && s.irx < n && s.iry < n
    }

    /// The gyroscopic moments `(-J w r ry', J w r rx')` on the tilts.
    #[inline(always)]
    fn add_forces(&self, cx: &Eval, f: &mut ValsMut) {
        let s = &self.dofs;
        let h = s.spin_j * cx.rate;
        f.sub(s.irx, h * cx.v.at(s.iry));
        f.add(s.iry, h * cx.v.at(s.irx));
    }

    #[inline(always)]
    fn add_tangent(&self, cx: &Eval, tg: &Tangent, f: &mut ValsMut, df: &mut ValsMut) {
        self.add_forces(cx, f);
        let s = &self.dofs;
        let h = s.spin_j * cx.rate;
        df.sub(s.irx, h * tg.w.at(s.iry));
        df.add(s.iry, h * tg.w.at(s.irx));
    }

    fn add_force_jacobian(&self, cx: &Eval, _dq: &mut [f64], dv: &mut [f64]) {
        let s = &self.dofs;
        let (n, h) = (cx.q.slice().len(), s.spin_j * cx.rate);
        dv[s.irx * n + s.iry] -= h;
        dv[s.iry * n + s.irx] += h;
    }

    #[inline(always)]
    fn accelerate(&self, _cx: &Eval, f: &mut ValsMut) {
        let s = &self.dofs;
        f.scale(s.iz, self.inv_m);
        f.scale(s.irx, s.inv_id);
        f.scale(s.iry, s.inv_id);
    }

    #[inline(always)]
    fn accelerate_tangent(&self, _cx: &Eval, _tg: &Tangent, _f: Vals, df: &mut ValsMut) {
        let s = &self.dofs;
        df.scale(s.iz, self.inv_m);
        df.scale(s.irx, s.inv_id);
        df.scale(s.iry, s.inv_id);
    }

    /// `m` on `z`, `Id` on the tilts, the gyroscopic `G[rx, ry] = J w = -G[ry, rx]`.
    fn add_linear(&self, lin: &mut LinearParts) {
        let (n, s) = (lin.n, &self.dofs);
        lin.mass[s.iz * n + s.iz] = self.mass;
        lin.mass[s.irx * n + s.irx] = s.id;
        lin.mass[s.iry * n + s.iry] = s.id;
        lin.gyroscopic[s.irx * n + s.iry] += s.spin_j;
        lin.gyroscopic[s.iry * n + s.irx] -= s.spin_j;
    }
}
