//! A bearing (record key `[[bearing]]`): the lateral support of a lateral
//! body or of a beam shaft's node, springs and dampers to ground (docs/model.md,
//! "Bearings at nodes and couplings"):
//!
//! ```text
//! (f_x, f_y) = -[[kx, kxy], [kyx, ky]] (x, y) - [[cx, cxy], [cyx, cy]] (x', y')
//! (m_rx, m_ry) = -(krx rx + crx rx', kry ry + cry ry')     (a beam node's or a spatial body's tilts)
//! f_z = -kz z - cz z'                                       (a spatial body's or an axial beam node's z)
//! ```
//!
//! On a spatial body a bearing may sit at an axial `offset` `a` from the body's reference
//! point: its lateral springs and dampers then act at that point's displacement
//! `(x + a ry, y - a rx)`, and their force `(f_x, f_y)` there gives the body the moments
//! `(-a f_y, a f_x)` on `(rx, ry)` (a rigid shaft on bearings at their places).
//!
//! (`kxy` is the x force per unit y displacement, the convention of
//! `crate::rotor::Bearing`). A cross-coupled stiffness with `kxy != kyx` is
//! not conservative (a circulatory force). With a speed table the lateral
//! coefficients are interpolated at the supported body's nominal speed (the
//! assembly, once), and in a run-up at its instantaneous nominal speed, the
//! nominal one times the excitation clock's rate (`Eval::rate`).

use super::{Assembly, Element, Eval, FromRecord, LinearParts, StiffnessKey, Tangent, Vals, ValsMut};
use crate::error::Result;
use crate::train::checks::invalid;
use crate::train::support_record::{SpeedTable, TABLE_KEYS};

/// The tilting springs and dampers of a bearing at a beam node: the indices of `rx, ry` and the coefficients.
#[derive(Clone, Copy, Debug)]
pub struct Tilt {
    pub irx: usize,
    pub iry: usize,
    pub krx: f64,
    pub kry: f64,
    pub crx: f64,
    pub cry: f64,
}

/// A bearing of a spatial body at the axial offset `a` (m) from its reference point: the body's tilts.
#[derive(Clone, Copy, Debug)]
pub struct Offset {
    pub a: f64,
    pub irx: usize,
    pub iry: usize,
}

impl Offset {
    /// The rows of the bearing point's lateral displacement over `(x, y, rx, ry)`.
    fn rows(&self) -> [[f64; 4]; 2] {
        [[1.0, 0.0, 0.0, self.a], [0.0, 1.0, -self.a, 0.0]]
    }
}

/// A bearing: indices of x, y and its coefficients.
#[derive(Clone, Debug)]
pub struct BearingEl {
    pub ix: usize,
    pub iy: usize,
    pub kx: f64,
    pub ky: f64,
    pub cx: f64,
    pub cy: f64,
    /// The cross-coupled coefficients (N/m, N s/m; all 0 without).
    pub kxy: f64,
    pub kyx: f64,
    pub cxy: f64,
    pub cyx: f64,
    /// Whether any cross-coupled coefficient is nonzero or a table gives them (else the plain diagonal law).
    pub coupled: bool,
    pub tilt: Option<Tilt>,
    /// The axial spring and damper of a spatial body or of a node of a beam shaft with
    /// `axial = true`: the index of `z`, `kz` (N/m), `cz` (N s/m).
    pub axial: Option<(usize, f64, f64)>,
    /// Its axial position on a spatial body (None: at the body's reference point).
    pub offset: Option<Offset>,
    /// The table over the body's speed (r/min) and the body's nominal speed |w| (r/min), for a run-up.
    pub table: Option<Box<SpeedTable>>,
    pub rpm: f64,
    /// Its index among the record's bearings (its name `bearing[i]`).
    pub index: usize,
}

impl FromRecord for BearingEl {
    fn from_record(a: &mut Assembly) -> Result<Vec<Self>> {
        let mut out = Vec::with_capacity(a.record.bearings.len());
        for (index, s) in a.record.bearings.iter().enumerate() {
            let (ix, iy) = a.bodies[s.body].xy.expect("validated: bearings support lateral bodies");
            // the body's own speed (r/min) from its exact ratio (a speed at a table entry stays exact)
            let rpm = (a.ratios[s.body].value() * a.record.speed_rpm).abs();
            let mut el = BearingEl {
                ix,
                iy,
                kx: s.kx,
                ky: s.ky,
                cx: s.cx,
                cy: s.cy,
                kxy: 0.0,
                kyx: 0.0,
                cxy: 0.0,
                cyx: 0.0,
                coupled: false,
                tilt: None,
                axial: None,
                offset: None,
                table: None,
                rpm,
                index,
            };
            if let Some(c) = &s.coefficients {
                let mut lat = c.lateral(s);
                if let Some(t) = &c.table {
                    let at = t.locate(rpm).ok_or_else(|| {
                        invalid(
                            &format!("bearing[{index}]"),
                            "speed_table.rpm",
                            format!("{} r/min (the speed of '{}')", rpm, a.record.bodies[s.body].name),
                            &format!("allowed a table over the body's speed that holds it: {} (no extrapolation)", t.range()),
                        )
                    })?;
                    t.fill(at, &mut lat);
                    el.table = Some(Box::new(t.clone()));
                }
                el.set_lateral(&lat);
                el.coupled = el.table.is_some() || [el.kxy, el.kyx, el.cxy, el.cyx].iter().any(|&v| v != 0.0);
                let spatial = a.bodies[s.body].spatial;
                // a beam node's DOFs are x, y, rx, ry, th or (axial) x, y, z, rx, ry, th, contiguous
                let z = a.record.node_has_z(s.body) as usize;
                if c.tilts() {
                    // a spatial body's tilts from its DOF map (validated: tilts only at nodes and spatial bodies)
                    let (irx, iry) = spatial.map_or((ix + 2 + z, ix + 3 + z), |p| (p.irx, p.iry));
                    el.tilt = Some(Tilt { irx, iry, krx: c.krx, kry: c.kry, crx: c.crx, cry: c.cry });
                }
                if let (Some(p), true) = (spatial, c.offset != 0.0) {
                    // validated: an offset only on a spatial body
                    el.offset = Some(Offset { a: c.offset, irx: p.irx, iry: p.iry });
                    el.coupled = true;
                }
                if c.axial() {
                    // validated: kz, cz only where the body has z
                    let iz = spatial.map_or(ix + 2, |p| p.iz);
                    el.axial = Some((iz, c.kz, c.cz));
                }
            }
            out.push(el);
        }
        Ok(out)
    }
}

impl BearingEl {
    fn set_lateral(&mut self, l: &[f64; 8]) {
        [self.kx, self.ky, self.kxy, self.kyx, self.cx, self.cy, self.cxy, self.cyx] = *l;
    }

    /// Its lateral coefficients `kx, ky, kxy, kyx, cx, cy, cxy, cyx` at `cx` (by [`TABLE_KEYS`]):
    /// the assembled ones, or in a run-up with a table those at the instantaneous speed.
    #[inline(always)]
    pub fn lateral(&self, cx: &Eval) -> [f64; 8] {
        let mut l = [self.kx, self.ky, self.kxy, self.kyx, self.cx, self.cy, self.cxy, self.cyx];
        if cx.runup {
            if let Some(t) = &self.table {
                // the run-up's speeds are checked against the table (`Train::with_runup`); at its ends, round-off
                let s = &t.rpm;
                let w = (self.rpm * cx.rate).clamp(s[0], s[s.len() - 1]);
                if let Some(at) = t.locate(w) {
                    t.fill(at, &mut l);
                }
            }
        }
        l
    }

    /// Checks that its table holds the supported body's speeds (r/min) over a run-up of the
    /// reference speed from `w_lo` to `w_hi` (rad/s; `w_ref` the nominal reference speed).
    pub fn check_runup(&self, w_lo: f64, w_hi: f64, w_ref: f64) -> Result<()> {
        let Some(t) = &self.table else { return Ok(()) };
        let (a, b) = (self.rpm * w_lo / w_ref, self.rpm * w_hi / w_ref);
        let (lo, hi) = (a.min(b), a.max(b));
        let s = &t.rpm;
        if lo < s[0] * (1.0 - 1e-12) || hi > s[s.len() - 1] * (1.0 + 1e-12) {
            return Err(invalid(
                &format!("bearing[{}]", self.index),
                "speed_table.rpm",
                format!("a run-up over {lo} to {hi} r/min of the supported body"),
                &format!("allowed a run-up whose speeds the table holds: {} (no extrapolation)", t.range()),
            ));
        }
        Ok(())
    }

    /// The forces of the lateral coefficients `l` (a cross-coupled or tabled bearing).
    #[inline(always)]
    fn apply_coupled(&self, l: &[f64; 8], q: Vals, v: Vals, f: &mut ValsMut) {
        let (x, y, vx, vy) = (q.at(self.ix), q.at(self.iy), v.at(self.ix), v.at(self.iy));
        f.sub(self.ix, l[4] * vx + l[0] * x + (l[6] * vy + l[2] * y));
        f.sub(self.iy, l[5] * vy + l[1] * y + (l[7] * vx + l[3] * x));
    }

    /// The forces of the lateral coefficients `l` acting at the offset point `o`, and their moments.
    #[inline(always)]
    fn apply_offset(&self, o: &Offset, l: &[f64; 8], q: Vals, v: Vals, f: &mut ValsMut) {
        let a = o.a;
        let (x, y) = (q.at(self.ix) + a * q.at(o.iry), q.at(self.iy) - a * q.at(o.irx));
        let (vx, vy) = (v.at(self.ix) + a * v.at(o.iry), v.at(self.iy) - a * v.at(o.irx));
        let fx = -(l[4] * vx + l[0] * x + (l[6] * vy + l[2] * y));
        let fy = -(l[5] * vy + l[1] * y + (l[7] * vx + l[3] * x));
        f.add(self.ix, fx);
        f.add(self.iy, fy);
        f.add(o.irx, -a * fy);
        f.add(o.iry, a * fx);
    }

    /// `sign T^T L T` of the lateral law `L` (`[[l_xx, l_xy], [l_yx, l_yy]]`) at the offset `o`
    /// into `m` (`n x n`, row-major; `T` the point's rows over `(x, y, rx, ry)`).
    fn add_offset_block(&self, o: &Offset, [lxx, lxy, lyx, lyy]: [f64; 4], m: &mut [f64], n: usize, sign: f64) {
        let t = o.rows();
        let idx = [self.ix, self.iy, o.irx, o.iry];
        let l = [[lxx, lxy], [lyx, lyy]];
        for r in 0..4 {
            for c in 0..4 {
                let v: f64 = (0..2).flat_map(|i| (0..2).map(move |j| (i, j))).map(|(i, j)| t[i][r] * l[i][j] * t[j][c]).sum();
                if v != 0.0 {
                    m[idx[r] * n + idx[c]] += sign * v;
                }
            }
        }
    }

    /// `sign` times one of its laws into `m` (`n x n`, row-major): the lateral `[[xx, xy], [yx, yy]]`
    /// (at its offset: `T^T L T`), the tilting `(rx, ry)` and the axial coefficients (the stiffness,
    /// the damping, or at a state the force Jacobian's).
    fn add_law(&self, m: &mut [f64], n: usize, [xx, xy, yx, yy]: [f64; 4], tilt: Option<(f64, f64)>, axial: Option<f64>, sign: f64) {
        if let Some(o) = &self.offset {
            self.add_offset_block(o, [xx, xy, yx, yy], m, n, sign);
        } else {
            let (ix, iy) = (self.ix, self.iy);
            m[ix * n + ix] += sign * xx;
            m[iy * n + iy] += sign * yy;
            m[ix * n + iy] += sign * xy;
            m[iy * n + ix] += sign * yx;
        }
        if let (Some(t), Some((rx, ry))) = (&self.tilt, tilt) {
            m[t.irx * n + t.irx] += sign * rx;
            m[t.iry * n + t.iry] += sign * ry;
        }
        if let (Some((iz, ..)), Some(z)) = (self.axial, axial) {
            m[iz * n + iz] += sign * z;
        }
    }

    /// Its forces at `(q, v)`: the plain diagonal law (the operations of a bearing without the
    /// further coefficients, unchanged), or the cross-coupled one (at its offset); the tilts.
    #[inline(always)]
    fn apply(&self, cx: &Eval, q: Vals, v: Vals, f: &mut ValsMut) {
        if let Some(o) = &self.offset {
            let l = self.lateral(cx);
            self.apply_offset(o, &l, q, v, f);
        } else if self.coupled {
            let l = self.lateral(cx);
            self.apply_coupled(&l, q, v, f);
        } else {
            f.sub(self.ix, self.cx * v.at(self.ix) + self.kx * q.at(self.ix));
            f.sub(self.iy, self.cy * v.at(self.iy) + self.ky * q.at(self.iy));
        }
        if let Some(t) = &self.tilt {
            f.sub(t.irx, t.crx * v.at(t.irx) + t.krx * q.at(t.irx));
            f.sub(t.iry, t.cry * v.at(t.iry) + t.kry * q.at(t.iry));
        }
        if let Some((iz, kz, cz)) = self.axial {
            f.sub(iz, cz * v.at(iz) + kz * q.at(iz));
        }
    }
}

impl Element for BearingEl {
    fn indices_within(&self, n: usize, _slots: usize, _groups: usize) -> bool {
        self.ix < n && self.iy < n && self.tilt.map_or(true, |t| t.irx < n && t.iry < n) && self.offset.map_or(true, |o| o.irx < n && o.iry < n) && self.axial.map_or(true, |(iz, ..)| iz < n) && self.table.as_ref().map_or(true, |t| t.rpm.len() >= 2 && t.columns.iter().all(|(k, v)| *k < TABLE_KEYS.len() && v.len() == t.rpm.len()))
    }

    #[inline(always)]
    fn add_forces(&self, cx: &Eval, f: &mut ValsMut) {
        self.apply(cx, cx.q, cx.v, f);
    }

    #[inline(always)]
    fn add_tangent(&self, cx: &Eval, tg: &Tangent, f: &mut ValsMut, df: &mut ValsMut) {
        self.apply(cx, cx.q, cx.v, f);
        self.apply(cx, tg.u, tg.w, df);
    }

    fn add_force_jacobian(&self, cx: &Eval, dq: &mut [f64], dv: &mut [f64]) {
        let n = cx.q.slice().len();
        let l = self.lateral(cx);
        self.add_law(dq, n, [l[0], l[2], l[3], l[1]], self.tilt.map(|t| (t.krx, t.kry)), self.axial.map(|a| a.1), -1.0);
        self.add_law(dv, n, [l[4], l[6], l[7], l[5]], self.tilt.map(|t| (t.crx, t.cry)), self.axial.map(|a| a.2), -1.0);
    }

    fn stiffness_names(&self, out: &mut Vec<(StiffnessKey, String)>) {
        out.push(((0, self.index, 0), format!("bearing[{}]", self.index)));
    }

    /// Its stiffness (not symmetric where `kxy != kyx`) and damping at the nominal speed.
    fn add_linear(&self, lin: &mut LinearParts) {
        let n = lin.n;
        let k = lin.stiffness_of(&format!("bearing[{}]", self.index));
        self.add_law(k, n, [self.kx, self.kxy, self.kyx, self.ky], self.tilt.map(|t| (t.krx, t.kry)), self.axial.map(|a| a.1), 1.0);
        let c = &mut lin.damping;
        self.add_law(c, n, [self.cx, self.cxy, self.cyx, self.cy], self.tilt.map(|t| (t.crx, t.cry)), self.axial.map(|a| a.2), 1.0);
    }
}
