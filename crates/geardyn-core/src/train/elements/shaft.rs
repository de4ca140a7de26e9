//! A shaft (record key `[[shaft]]`): a torsional spring-damper between two
//! rotations, or from one to ground; the torque `kt (th_a - th_b) + ct (th_a' -
//! th_b')` acts with `-` on `th_a` and `+` on `th_b`.

use super::{add_spring, Assembly, Element, Eval, FromRecord, LinearParts, StiffnessKey, Tangent, Vals, ValsMut};
use crate::error::Result;

/// A shaft: the rotation indices of its bodies (`ib = None`: ground).
#[derive(Clone, Debug)]
pub struct ShaftEl {
    pub ia: usize,
    pub ib: Option<usize>,
    pub kt: f64,
    pub ct: f64,
    /// Its index among the record's shafts (its name `shaft[i]`).
    pub index: usize,
}

impl FromRecord for ShaftEl {
    fn from_record(a: &mut Assembly) -> Result<Vec<Self>> {
        Ok(a.record
            .shafts
            .iter()
            .enumerate()
            .filter(|(_, s)| s.beam.is_none())
            .map(|(index, s)| ShaftEl { ia: a.rotor_th(s.body_a), ib: s.body_b.map(|b| a.rotor_th(b)), kt: s.kt, ct: s.ct, index })
            .collect())
    }
}

impl ShaftEl {
    /// The torque at positions `q` and rates `v`.
    #[inline(always)]
    fn torque(&self, q: Vals, v: Vals) -> f64 {
        match self.ib {
            Some(ib) => self.ct * (v.at(self.ia) - v.at(ib)) + self.kt * (q.at(self.ia) - q.at(ib)),
            None => self.ct * v.at(self.ia) + self.kt * q.at(self.ia),
        }
    }

    #[inline(always)]
    fn apply(&self, tq: f64, f: &mut ValsMut) {
        f.sub(self.ia, tq);
        if let Some(ib) = self.ib {
            f.add(ib, tq);
        }
    }
}

impl Element for ShaftEl {
    fn indices_within(&self, n: usize, _slots: usize, _groups: usize) -> bool {
        self.ia < n && self.ib.map_or(true, |b| b < n)
    }

    #[inline(always)]
    fn add_forces(&self, cx: &Eval, f: &mut ValsMut) {
        self.apply(self.torque(cx.q, cx.v), f);
    }

    #[inline(always)]
    fn add_tangent(&self, cx: &Eval, tg: &Tangent, f: &mut ValsMut, df: &mut ValsMut) {
        self.apply(self.torque(cx.q, cx.v), f);
        self.apply(self.torque(tg.u, tg.w), df);
    }

    fn add_force_jacobian(&self, cx: &Eval, dq: &mut [f64], dv: &mut [f64]) {
        let n = cx.q.slice().len();
        add_spring(dq, n, self.ia, self.ib, -self.kt);
        add_spring(dv, n, self.ia, self.ib, -self.ct);
    }

    fn stiffness_names(&self, out: &mut Vec<(StiffnessKey, String)>) {
        out.push(((1, self.index, 0), format!("shaft[{}]", self.index)));
    }

    fn add_linear(&self, lin: &mut LinearParts) {
        let n = lin.n;
        add_spring(lin.stiffness_of(&format!("shaft[{}]", self.index)), n, self.ia, self.ib, self.kt);
        add_spring(&mut lin.damping, n, self.ia, self.ib, self.ct);
    }
}
