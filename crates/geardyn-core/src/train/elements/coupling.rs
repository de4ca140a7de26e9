//! A flexible coupling (record key `[[coupling]]`, docs/model.md, "Bearings at
//! nodes and couplings"): springs and dampers between two beam nodes, or a node
//! and a lateral body, on the differences of their DOFs,
//!
//! ```text
//! f_a = -k_d (q_a,d - q_b,d) - c_d (q_a,d' - q_b,d'),   f_b = -f_a,
//! ```
//!
//! for each `d` of `x, y` (`kx, ky`, `cx, cy`), of the tilts `rx, ry` between two
//! nodes (`krx, kry`, `crx, cry`) and of the rotations `th` (`kt`, `ct`; both
//! ends turn at one nominal speed, so the difference of their rotations is the
//! twist). Linear, symmetric and conservative in its springs.

use super::{add_spring, Assembly, Element, Eval, FromRecord, LinearParts, StiffnessKey, Tangent, Vals, ValsMut};
use crate::error::Result;

/// Up to five spring-dampers between DOF pairs: `(i_a, i_b, k, c)`.
#[derive(Clone, Debug)]
pub struct CouplingEl {
    pub pairs: [(usize, usize, f64, f64); 5],
    pub len: usize,
    /// Its index among the record's couplings (its name `coupling[i]`).
    pub index: usize,
}

impl FromRecord for CouplingEl {
    fn from_record(a: &mut Assembly) -> Result<Vec<Self>> {
        Ok(a.record
            .couplings
            .iter()
            .enumerate()
            .map(|(index, c)| {
                let (ba, bb) = (&a.bodies[c.a], &a.bodies[c.b]);
                let ((xa, ya), (xb, yb)) = (ba.xy.expect("validated: lateral"), bb.xy.expect("validated: lateral"));
                let mut el = CouplingEl { pairs: [(0, 0, 0.0, 0.0); 5], len: 0, index };
                let mut push = |ia: usize, ib: usize, k: f64, c: f64| {
                    if k != 0.0 || c != 0.0 {
                        el.pairs[el.len] = (ia, ib, k, c);
                        el.len += 1;
                    }
                };
                push(xa, xb, c.kx, c.cx);
                push(ya, yb, c.ky, c.cy);
                // tilts only between two beam nodes that have them (validated): x, y, (z,) rx, ry, th contiguous
                if a.record.node_has_tilts(c.a) && a.record.node_has_tilts(c.b) {
                    let (za, zb) = (a.record.node_has_z(c.a) as usize, a.record.node_has_z(c.b) as usize);
                    push(xa + 2 + za, xb + 2 + zb, c.krx, c.crx);
                    push(xa + 3 + za, xb + 3 + zb, c.kry, c.cry);
                }
                push(ba.th, bb.th, c.kt, c.ct);
                el
            })
            .collect())
    }
}

impl CouplingEl {
    #[inline(always)]
    fn apply(&self, q: Vals, v: Vals, f: &mut ValsMut) {
        for &(a, b, k, c) in &self.pairs[..self.len.min(5)] {
            let s = k * (q.at(a) - q.at(b)) + c * (v.at(a) - v.at(b));
            f.sub(a, s);
            f.add(b, s);
        }
    }
}

impl Element for CouplingEl {
    fn indices_within(&self, n: usize, _slots: usize, _groups: usize) -> bool {
        self.len <= 5 && self.pairs[..self.len].iter().all(|&(a, b, _, _)| a < n && b < n && a != b)
    }

    #[inline(always)]
    fn add_forces(&self, cx: &Eval, f: &mut ValsMut) {
        self.apply(cx.q, cx.v, f);
    }

    #[inline(always)]
    fn add_tangent(&self, cx: &Eval, tg: &Tangent, f: &mut ValsMut, df: &mut ValsMut) {
        self.apply(cx.q, cx.v, f);
        self.apply(tg.u, tg.w, df);
    }

    fn add_force_jacobian(&self, cx: &Eval, dq: &mut [f64], dv: &mut [f64]) {
        let n = cx.q.slice().len();
        for &(a, b, k, c) in &self.pairs[..self.len] {
            for (m, x) in [(&mut *dq, k), (&mut *dv, c)] {
                m[a * n + a] -= x;
                m[a * n + b] += x;
                m[b * n + b] -= x;
                m[b * n + a] += x;
            }
        }
    }

    fn stiffness_names(&self, out: &mut Vec<(StiffnessKey, String)>) {
        out.push(((6, self.index, 0), format!("coupling[{}]", self.index)));
    }

    fn add_linear(&self, lin: &mut LinearParts) {
        let n = lin.n;
        let k = lin.stiffness_of(&format!("coupling[{}]", self.index));
        for &(a, b, kk, _) in &self.pairs[..self.len] {
            add_spring(k, n, a, Some(b), kk);
        }
        for &(a, b, _, c) in &self.pairs[..self.len] {
            add_spring(&mut lin.damping, n, a, Some(b), c);
        }
    }
}
