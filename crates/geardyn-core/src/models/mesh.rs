//! Mesh excitations shared by the gear models: time-varying mesh stiffness,
//! static transmission error, fluctuating torques, the backlash force law, the
//! convention of the backlash switching functions (the contact state of every
//! mesh read from the sign pattern of a [`crate::model::Mode`]) and the
//! per-mesh counter of contact losses and impacts ([`ContactCounter`]).

use crate::trig;
use super::stiffness_table::StiffnessTable;
use crate::error::{GearError, Result};
use crate::integrate::Observer;
use std::f64::consts::PI;

/// Shape of the time-varying mesh stiffness k(t).
#[derive(Clone, Debug, PartialEq)]
pub enum StiffnessShape {
    /// Rectangular wave (Fig. 2 of the seed paper): in each mesh period the
    /// double-tooth zone (k_d) lasts (eps - 1) T_m, then the single-tooth zone
    /// (k_s) lasts (2 - eps) T_m. Mean k_m, ratio k_d / k_s.
    Rectangular { eps: f64, kd_ks: f64 },
    /// k_m (1 + a cos(w_m t + phi_k)).
    Harmonic { amplitude: f64 },
    /// k_m (1 + sum_n a_n cos(n (w_m t + phi_k)) + b_n sin(n (w_m t + phi_k))).
    Fourier { cos: Vec<f64>, sin: Vec<f64> },
    /// k_m at all times.
    Constant,
    /// Tabulated over `periods` mesh periods (one mesh period, or a revolution of a
    /// gear): piecewise linear between nodes at `pos` (fractions of the span,
    /// non-decreasing from 0 to 1; a position given twice is a jump, kept as a time
    /// break), `values` relative (scaled so that the mean of the table is 1: k_m stays
    /// the mean), interpolated linearly or (`cubic`) by a cubic spline between the
    /// jumps. See [`StiffnessTable`].
    Table { pos: Vec<f64>, values: Vec<f64>, periods: u32, cubic: bool },
}

/// Time-varying mesh stiffness with its time breaks.
#[derive(Clone, Debug)]
pub struct MeshStiffness {
    pub shape: StiffnessShape,
    pub km: f64,
    /// Mesh circular frequency w_m (rad/s).
    pub wm: f64,
    /// Mesh period T_m = 2 pi / w_m (s).
    pub tm: f64,
    /// Phase phi_k (rad), a time shift phi_k / w_m of the whole pattern.
    pub phi_k: f64,
    kd: f64,
    ks: f64,
    /// Time offset of the pattern: double contact starts at t_k + n T_m.
    tk: f64,
    /// Length of the double-tooth zone (eps - 1) T_m.
    tdouble: f64,
    /// The checked table of the `Table` shape.
    table: Option<StiffnessTable>,
    /// Period of the pattern: T_m, or the span of a table (s), and its inverse.
    span: f64,
    inv_span: f64,
}

impl MeshStiffness {
    pub fn new(shape: StiffnessShape, km: f64, wm: f64, phi_k: f64) -> Result<Self> {
        let tm = 2.0 * PI / wm;
        let (mut kd, mut ks, mut tdouble) = (km, km, 0.0);
        if let StiffnessShape::Rectangular { eps, kd_ks } = shape {
            if !(eps > 1.0 && eps < 2.0) {
                return Err(GearError::InvalidParameter {
                    field: "eps".into(),
                    value: format!("{eps}"),
                    allowed: "contact ratio strictly between 1 and 2".into(),
                });
            }
            if !(kd_ks >= 1.0) {
                return Err(GearError::InvalidParameter {
                    field: "kd_ks".into(),
                    value: format!("{kd_ks}"),
                    allowed: "ratio k_d / k_s >= 1".into(),
                });
            }
            // k_m = (eps - 1) k_d + (2 - eps) k_s with k_d = r k_s.
            ks = km / ((eps - 1.0) * kd_ks + (2.0 - eps));
            kd = kd_ks * ks;
            tdouble = (eps - 1.0) * tm;
        }
        let (table, span) = match &shape {
            StiffnessShape::Table { pos, values, periods, cubic } => {
                (Some(StiffnessTable::new(pos, values, *periods, *cubic)?), *periods as f64 * tm)
            }
            _ => (None, tm),
        };
        Ok(Self { shape, km, wm, tm, phi_k, kd, ks, tk: phi_k / wm, tdouble, table, span, inv_span: 1.0 / span })
    }

    /// Period of the stiffness pattern (s): T_m, or the span of a table.
    pub fn pattern_period(&self) -> f64 {
        self.span
    }

    /// Mesh periods in the pattern (1, or the span of a table).
    pub fn pattern_periods(&self) -> u32 {
        self.table.as_ref().map_or(1, |t| t.periods)
    }

    /// The table segment (between jumps) holding t, right-continuous: the span it starts in
    /// and its index k in that span (segment k runs from jump k to jump k + 1).
    #[inline]
    fn table_segment(&self, tab: &StiffnessTable, t: f64) -> (f64, usize) {
        let span = self.span;
        let mut n = ((t - self.tk) * self.inv_span).floor();
        // as in `phase`: landing exactly on a break from `next_break` gives the new segment
        if t >= self.tk + (n + 1.0) * span {
            n += 1.0;
        } else if t < self.tk + n * span {
            n -= 1.0;
        }
        let start = self.tk + n * span;
        match tab.jumps().partition_point(|&f| start + f * span <= t) {
            0 => (n - 1.0, tab.n_jumps() - 1), // before the first jump: the last segment of the span before
            c => (n, c - 1),
        }
    }

    /// Parity of the global index of segment (n, k): the piece of a mode.
    #[inline]
    fn segment_parity(tab: &StiffnessTable, (n, k): (f64, usize)) -> u32 {
        ((n as i64).wrapping_mul(tab.n_jumps() as i64).wrapping_add(k as i64) & 1) as u32
    }

    /// Table value at t in the segment of parity `phase` (the segment holding t, or the
    /// one ending at t when t is on its break).
    #[inline]
    fn table_value(&self, tab: &StiffnessTable, t: f64, phase: u32) -> f64 {
        let f = tab.jumps();
        let nj = f.len();
        let x = (t - self.tk) * self.inv_span;
        if nj == 0 {
            return tab.eval(x - x.floor(), false);
        }
        let (mut n, mut k) = self.table_segment(tab, t);
        if Self::segment_parity(tab, (n, k)) != phase {
            // t is on the break that ends the segment before
            if k == 0 {
                k = nj - 1;
                n -= 1.0;
            } else {
                k -= 1;
            }
        }
        let wrap = k + 1 == nj;
        let (lo, hi) = (f[k], if wrap { 1.0 + f[0] } else { f[k + 1] });
        let v = x - n;
        if let Some(k) = tab.eval_in_segment(k, v) {
            return k; // equally spaced nodes: no search (v is clamped to the segment)
        }
        if v <= lo {
            tab.eval(lo, false)
        } else if v >= hi {
            tab.eval(if !wrap { hi } else if f[0] == 0.0 { 1.0 } else { f[0] }, true)
        } else if v < 1.0 {
            tab.eval(v, false)
        } else {
            tab.eval(v - 1.0, false)
        }
    }

    /// Double- and single-tooth stiffness (k_d, k_s) of the rectangular shape.
    pub fn levels(&self) -> (f64, f64) {
        (self.kd, self.ks)
    }

    /// Whether k(t) has jumps in time.
    pub fn has_breaks(&self) -> bool {
        match &self.table {
            Some(t) => t.n_jumps() > 0,
            None => matches!(self.shape, StiffnessShape::Rectangular { .. }),
        }
    }

    /// Piece of the rectangular wave active at t (0: double, 1: single), or the parity
    /// of the table segment, right-continuous.
    ///
    /// The rectangular wave (the seed's shape, in every step of its hot loop) is
    /// inlined; the table's segment search is kept out of line so the caller stays small.
    #[inline(always)]
    pub fn phase(&self, t: f64) -> u32 {
        match (&self.shape, &self.table) {
            (StiffnessShape::Rectangular { .. }, None) => self.rectangular_phase(t),
            (_, Some(tab)) => self.table_phase(tab, t),
            _ => 0,
        }
    }

    #[inline(always)]
    fn rectangular_phase(&self, t: f64) -> u32 {
        let mut n = ((t - self.tk) / self.tm).floor();
        // Correct the rounding of the division so that landing exactly on a
        // break computed by `next_break` gives the new piece.
        if t >= self.tk + (n + 1.0) * self.tm {
            n += 1.0;
        } else if t < self.tk + n * self.tm {
            n -= 1.0;
        }
        let start = self.tk + n * self.tm;
        if t >= start + self.tdouble {
            1
        } else {
            0
        }
    }

    #[inline(never)]
    fn table_phase(&self, tab: &StiffnessTable, t: f64) -> u32 {
        if tab.n_jumps() == 0 {
            return 0;
        }
        Self::segment_parity(tab, self.table_segment(tab, t))
    }

    /// Stiffness at time t in the frozen piece `phase`.
    ///
    /// Rectangular and constant stiffness are inlined; the shapes that evaluate
    /// cosines or a table are out of line ([`Self::smooth_value`]).
    #[inline(always)]
    pub fn value(&self, t: f64, phase: u32) -> f64 {
        match &self.shape {
            StiffnessShape::Rectangular { .. } => {
                if phase == 0 {
                    self.kd
                } else {
                    self.ks
                }
            }
            StiffnessShape::Constant => self.km,
            _ => self.smooth_value(t, phase),
        }
    }

    #[inline(never)]
    fn smooth_value(&self, t: f64, phase: u32) -> f64 {
        match &self.shape {
            StiffnessShape::Harmonic { amplitude } => {
                self.km * (1.0 + amplitude * trig::sin_cos(self.wm * t + self.phi_k).1)
            }
            StiffnessShape::Fourier { cos, sin } => {
                let th = self.wm * t + self.phi_k;
                let mut k = 1.0;
                for (n, a) in cos.iter().enumerate() {
                    k += a * ((n as f64 + 1.0) * th).cos();
                }
                for (n, b) in sin.iter().enumerate() {
                    k += b * ((n as f64 + 1.0) * th).sin();
                }
                self.km * k
            }
            StiffnessShape::Table { .. } => match &self.table {
                Some(tab) => self.km * self.table_value(tab, t, phase),
                None => self.km,
            },
            StiffnessShape::Rectangular { .. } | StiffnessShape::Constant => self.value(t, phase),
        }
    }

    /// Stiffness at t, piece read from t itself.
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        self.value(t, self.phase(t))
    }

    /// First break strictly after t (by more than 1e-12 T_m).
    pub fn next_break(&self, t: f64) -> f64 {
        if !self.has_breaks() {
            return f64::INFINITY;
        }
        let tol = 1e-12 * self.tm + 4.0 * f64::EPSILON * t.abs();
        if let Some(tab) = &self.table {
            let (span, f) = (self.span, tab.jumps());
            let n = ((t - self.tk) / span).floor() - 1.0;
            for j in 0..4 {
                let start = self.tk + (n + j as f64) * span;
                let i = f.partition_point(|&x| start + x * span <= t + tol);
                if i < f.len() {
                    return start + f[i] * span;
                }
            }
            return self.tk + (n + 4.0) * span; // unreachable in exact arithmetic
        }
        let n = ((t - self.tk) / self.tm).floor() - 1.0;
        for j in 0..4 {
            let start = self.tk + (n + j as f64) * self.tm;
            for cand in [start, start + self.tdouble] {
                if cand > t + tol {
                    return cand;
                }
            }
        }
        // unreachable in exact arithmetic
        self.tk + (n + 4.0) * self.tm
    }
}

/// How the mesh damping acts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshDamping {
    /// c_m d(delta)/dt only in contact (Eq. 3): the force jumps at contact.
    ContactOnly,
    /// c_m d(delta)/dt at all times (as Eq. 8).
    Always,
}

/// The backlash force law of Eq. 3 for a frozen contact state.
#[inline]
pub fn mesh_force(contact: i8, delta: f64, ddelta: f64, k: f64, cm: f64, b: f64, damping: MeshDamping) -> f64 {
    let elastic = match contact {
        1 => k * (delta - b),
        -1 => k * (delta + b),
        _ => 0.0,
    };
    let viscous = if contact != 0 || damping == MeshDamping::Always { cm * ddelta } else { 0.0 };
    elastic + viscous
}

/// Partial derivatives `(dF/d delta, dF/d delta')` of [`mesh_force`] in a frozen
/// contact state (the law is linear there).
#[inline]
pub fn mesh_force_slopes(contact: i8, k: f64, cm: f64, damping: MeshDamping) -> (f64, f64) {
    let elastic = if contact != 0 { k } else { 0.0 };
    let viscous = if contact != 0 || damping == MeshDamping::Always { cm } else { 0.0 };
    (elastic, viscous)
}

// ---- the backlash convention of the switching functions ----
//
// A model with backlash meshes j = 0, 1, ... gives each two switching
// functions, g_{2j} = delta_j - b_j and g_{2j+1} = delta_j + b_j: mesh j is in
// drive-side contact when g_{2j} > 0, in back-side contact when g_{2j+1} <= 0,
// separated otherwise. Its contact surface (for chattering) is j.

/// Index of the switching function `delta_j - b_j` of mesh `j` (the next one,
/// `delta_j + b_j`, follows it).
#[inline]
pub const fn switch_of_mesh(j: usize) -> usize {
    2 * j
}

/// The mesh that switching function `i` belongs to.
#[inline]
pub const fn mesh_of_switch(i: usize) -> usize {
    i / 2
}

/// Writes the switching functions of mesh `j`, `g_2j = delta - b` and
/// `g_2j+1 = delta + b`, into `g` ([`backlash_switching_at`] with the first at `2j`).
#[inline]
pub fn backlash_switching(j: usize, delta: f64, b: f64, g: &mut [f64]) {
    backlash_switching_at(switch_of_mesh(j), delta, b, g);
}

/// Writes the two switching functions of a backlash mesh whose first is
/// function `i`: `g_i = delta - b` and `g_i+1 = delta + b`. A mesh without
/// backlash (`b = 0`) is always in contact: drive and back side give the same
/// linear [`mesh_force`] `k delta + c delta'`, so it has no surface to cross
/// and both functions are the constant 1 (drive-side contact, no events; a
/// surface at `delta = 0` would chatter whenever an unloaded mesh rests at
/// round-off around zero).
#[inline(always)]
pub fn backlash_switching_at(i: usize, delta: f64, b: f64, g: &mut [f64]) {
    if b == 0.0 {
        g[i] = 1.0;
        g[i + 1] = 1.0;
        return;
    }
    g[i] = delta - b;
    g[i + 1] = delta + b;
}

/// [`backlash_switching`] with the rates of both functions, `delta'` (0 without
/// backlash), into `gdot`.
#[inline]
pub fn backlash_switching_rates(j: usize, delta: f64, ddelta: f64, b: f64, g: &mut [f64], gdot: &mut [f64]) {
    backlash_switching_rates_at(switch_of_mesh(j), delta, ddelta, b, g, gdot);
}

/// [`backlash_switching_at`] with the rates of both functions into `gdot`.
#[inline(always)]
pub fn backlash_switching_rates_at(i: usize, delta: f64, ddelta: f64, b: f64, g: &mut [f64], gdot: &mut [f64]) {
    backlash_switching_at(i, delta, b, g);
    let rate = if b == 0.0 { 0.0 } else { ddelta };
    gdot[i] = rate;
    gdot[i + 1] = rate;
}

/// Contact state of mesh `j` read from the sign pattern of a mode: +1 drive-side
/// contact (`delta_j > b_j`), -1 back-side contact (`delta_j <= -b_j`), 0 separated.
#[inline]
pub fn contact(signs: u64, j: usize) -> i8 {
    contact_of(signs, switch_of_mesh(j))
}

/// Contact state of the backlash mesh whose first switching function is `i`
/// (`delta - b`; `delta + b` is `i + 1`), read from the sign pattern of a mode.
#[inline(always)]
pub fn contact_of(signs: u64, i: usize) -> i8 {
    if signs >> i & 1 == 1 {
        1
    } else if signs >> (i + 1) & 1 == 0 {
        -1
    } else {
        0
    }
}

/// The sign bits of mesh `j` in contact state `c` (+1, 0, -1), e.g. to build
/// a mode by hand: drive side both functions positive, separated only
/// `delta_j + b_j`, back side none.
#[inline]
pub fn signs_of_contact(j: usize, c: i8) -> u64 {
    let bits: u64 = match c {
        1 => 0b11,
        0 => 0b10,
        _ => 0b00,
    };
    bits << switch_of_mesh(j)
}

/// What a crossing of switching function `i` means for its mesh (`rising`:
/// from negative to positive), in the words of [`MeshContacts::count`]:
/// "impact" (delta rises above b), "contact_loss" (falls below b),
/// "back_impact" (falls below -b), "back_contact_loss" (rises above -b).
pub fn event_kind(i: usize, rising: bool) -> &'static str {
    match (i - switch_of_mesh(mesh_of_switch(i)), rising) {
        (0, true) => "impact",
        (0, false) => "contact_loss",
        (_, false) => "back_impact",
        (_, true) => "back_contact_loss",
    }
}

/// Contact events of one backlash mesh.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MeshContacts {
    /// Contact losses: |delta| falling below b (leaving drive or back contact).
    pub contact_losses: u64,
    /// Impacts: regaining contact (|delta| rising above b), on either side.
    pub impacts: u64,
    /// Impacts on the back side (delta falling below -b).
    pub back_impacts: u64,
}

impl MeshContacts {
    /// Counts one crossing of switching function `side` (0: `delta - b`,
    /// 1: `delta + b`) of this mesh; `rising`: from negative to positive.
    #[inline]
    pub fn count(&mut self, side: usize, rising: bool) {
        match (side, rising) {
            (0, true) => self.impacts += 1,         // delta rises above b: drive-side impact
            (0, false) => self.contact_losses += 1, // drive-side contact lost
            (_, false) => {
                self.impacts += 1; // delta falls below -b: back-side impact
                self.back_impacts += 1;
            }
            (_, true) => self.contact_losses += 1, // back-side contact lost
        }
    }

    /// Adds the counts of `other`.
    pub fn add(&mut self, other: &MeshContacts) {
        self.contact_losses += other.contact_losses;
        self.impacts += other.impacts;
        self.back_impacts += other.back_impacts;
    }
}

/// Contact events of the rolling elements of one rolling-element bearing
/// (its switching functions `first .. first + count`, one per element).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ElementContacts {
    pub first: usize,
    pub count: usize,
    /// An element's contact lost (its deflection falling through zero).
    pub contact_losses: u64,
    /// An element's contact regained (its deflection rising through zero).
    pub impacts: u64,
}

/// Counts contact losses and impacts per backlash mesh (and per rolling
/// bearing, its elements together) from the state events of a run (an
/// [`Observer`]: compose it with others by [`crate::integrate::Tee`]). Events
/// of other switching functions are ignored.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ContactCounter {
    /// One entry per mesh.
    pub meshes: Vec<MeshContacts>,
    /// One entry per rolling bearing (after the meshes' switching functions).
    pub bearings: Vec<ElementContacts>,
}

impl ContactCounter {
    /// A counter for `n_meshes` meshes (allocated once).
    pub fn new(n_meshes: usize) -> Self {
        Self { meshes: vec![MeshContacts::default(); n_meshes], bearings: Vec::new() }
    }

    /// A counter for `n_meshes` meshes and rolling bearings whose elements have the
    /// switching functions `first .. first + count` of each `(first, count)`.
    pub fn with_bearings(n_meshes: usize, bearings: &[(usize, usize)]) -> Self {
        let bearings = bearings.iter().map(|&(first, count)| ElementContacts { first, count, ..Default::default() }).collect();
        Self { meshes: vec![MeshContacts::default(); n_meshes], bearings }
    }

    /// Sums over the meshes.
    pub fn total(&self) -> MeshContacts {
        let mut t = MeshContacts::default();
        self.meshes.iter().for_each(|m| t.add(m));
        t
    }

    /// Adds the counts of `other` mesh by mesh and bearing by bearing (the same layout).
    pub fn add(&mut self, other: &ContactCounter) {
        debug_assert_eq!(self.meshes.len(), other.meshes.len());
        self.meshes.iter_mut().zip(&other.meshes).for_each(|(a, b)| a.add(b));
        for (a, b) in self.bearings.iter_mut().zip(&other.bearings) {
            a.contact_losses += b.contact_losses;
            a.impacts += b.impacts;
        }
    }
}

impl Observer for ContactCounter {
    #[inline]
    fn observe(&mut self, _t: f64, _x: &[f64]) {}

    #[inline]
    fn on_event(&mut self, _t: f64, _x: &[f64], i: usize, rising: bool) {
        if let Some(m) = self.meshes.get_mut(mesh_of_switch(i)) {
            m.count(i - switch_of_mesh(mesh_of_switch(i)), rising);
        } else if let Some(b) = self.bearings.iter_mut().find(|b| (b.first..b.first + b.count).contains(&i)) {
            if rising {
                b.impacts += 1;
            } else {
                b.contact_losses += 1;
            }
        }
    }
}

/// Greatest common divisor (for the common excitation period of a gear pair).
pub fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// The mean mesh force `F = Tdm / rb1` of a static equilibrium, which exists
/// only when the mean torques balance: `Tlm = Tdm rb2 / rb1`.
pub fn balanced_mesh_force(tdm: f64, tlm: f64, rb1: f64, rb2: f64) -> Result<f64> {
    let f = tdm / rb1;
    if (tlm - f * rb2).abs() > 1e-9 * (tlm.abs() + tdm.abs() + 1.0) {
        return Err(GearError::InvalidParameter {
            field: "Tlm".into(),
            value: format!("{tlm}"),
            allowed: format!(
                "a static equilibrium needs Tlm = Tdm * rb2 / rb1 = {} N m (otherwise the train accelerates); pass x0 explicitly",
                f * rb2
            ),
        });
    }
    Ok(f)
}

/// Mesh deflection in static contact under the mean force `f`.
pub fn static_delta(f: f64, b: f64, km: f64) -> f64 {
    if f > 0.0 {
        b + f / km
    } else if f < 0.0 {
        -b + f / km
    } else {
        0.0
    }
}

/// Length scale of a backlash model: the half-backlash, or the static mesh
/// deflection when there is no backlash.
pub fn length_scale(b: f64, f_mean: f64, km: f64) -> f64 {
    if b > 0.0 {
        b
    } else {
        (f_mean.abs() / km).max(1e-6)
    }
}

/// The observables of the gear models: the mesh quantities, then the driver
/// torque `T_drive` (for a prescribed speed the reaction torque the motor
/// supplies) and the load torque `T_load` (N m).
pub const OBSERVABLES: [&str; 7] = ["delta", "delta_dot", "mesh_force", "stiffness", "ste", "T_drive", "T_load"];

/// A harmonic signal `mean + amp sin(w t + phase)`.
#[derive(Clone, Copy, Debug)]
pub struct Harmonic {
    pub mean: f64,
    pub amp: f64,
    pub w: f64,
    pub phase: f64,
}

impl Harmonic {
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        self.mean + self.amp * trig::sin_cos(self.w * t + self.phase).0
    }
    /// Value and rate from one `sin_cos`.
    #[inline]
    pub fn value_rate(&self, t: f64) -> (f64, f64) {
        let (s, c) = trig::sin_cos(self.w * t + self.phase);
        (self.mean + self.amp * s, self.amp * self.w * c)
    }
    #[inline]
    pub fn rate(&self, t: f64) -> f64 {
        self.amp * self.w * trig::sin_cos(self.w * t + self.phase).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect() -> MeshStiffness {
        MeshStiffness::new(StiffnessShape::Rectangular { eps: 1.557, kd_ks: 1.5 }, 5e8, 2.0 * PI * 266.0, 0.3).unwrap()
    }

    #[test]
    fn rectangular_mean_is_km() {
        let k = rect();
        // average over one period by fine midpoint sampling
        let n = 200_000;
        let t0 = 0.123;
        let mean: f64 = (0..n).map(|i| k.at(t0 + (i as f64 + 0.5) / n as f64 * k.tm)).sum::<f64>() / n as f64;
        assert!((mean / 5e8 - 1.0).abs() < 1e-4, "mean {mean}");
        let (kd, ks) = k.levels();
        assert!((kd / ks - 1.5).abs() < 1e-12);
    }

    #[test]
    fn breaks_are_increasing_and_switch_phase() {
        let k = rect();
        let mut t = 0.0;
        let mut last_phase = k.phase(t);
        let mut count = 0;
        while t < 10.0 * k.tm {
            let nb = k.next_break(t);
            assert!(nb > t);
            let p = k.phase(nb);
            assert_ne!(p, last_phase, "phase must change at a break (t = {nb})");
            // just before the break, the old phase
            assert_eq!(k.phase(nb - 1e-9 * k.tm), last_phase);
            last_phase = p;
            t = nb;
            count += 1;
        }
        assert!(count >= 19 && count <= 21, "two breaks per mesh period, got {count}");
    }

    #[test]
    fn contact_of_each_mesh_is_read_from_its_own_bits() {
        // (g_{2j} > 0, g_{2j+1} > 0) -> contact of mesh j
        for (a0, a1, c) in [(true, true, 1), (false, true, 0), (false, false, -1)] {
            for j in 0..4 {
                let signs = (u64::from(a0) | u64::from(a1) << 1) << (2 * j);
                assert_eq!(contact(signs, j), c);
                assert_eq!(signs_of_contact(j, c), signs);
                // the other meshes see no bits: back-side contact
                assert_eq!(contact(signs, (j + 1) % 4), -1);
            }
        }
        // mesh 1 in drive contact, mesh 0 separated, mesh 2 back side
        let s = signs_of_contact(0, 0) | signs_of_contact(1, 1) | signs_of_contact(2, -1);
        assert_eq!((contact(s, 0), contact(s, 1), contact(s, 2)), (0, 1, -1));
        assert_eq!(crate::model::Mode { signs: s, phase: 0 }.above(3), true);
    }

    #[test]
    fn contact_events_are_counted_per_mesh_by_side_and_direction() {
        let count = |i: usize, rising: bool| {
            let mut c = ContactCounter::new(2);
            c.on_event(0.0, &[], i, rising);
            c
        };
        let m = |l, i, b| MeshContacts { contact_losses: l, impacts: i, back_impacts: b };
        let z = MeshContacts::default();
        assert_eq!(count(0, true).meshes, vec![m(0, 1, 0), z]); // delta rises above b: drive-side impact
        assert_eq!(count(0, false).meshes, vec![m(1, 0, 0), z]); // drive-side contact lost
        assert_eq!(count(1, false).meshes, vec![m(0, 1, 1), z]); // delta falls below -b: back-side impact
        assert_eq!(count(1, true).meshes, vec![m(1, 0, 0), z]); // back-side contact lost
        assert_eq!(count(2, true).meshes, vec![z, m(0, 1, 0)]); // the second mesh
        assert_eq!(count(3, false).meshes, vec![z, m(0, 1, 1)]);
        assert_eq!(count(4, true).meshes, vec![z, z]); // beyond the meshes: ignored
        let mut a = count(1, false);
        a.add(&count(2, false));
        assert_eq!(a.total(), m(1, 1, 1));
    }

    #[test]
    fn a_mesh_without_backlash_has_no_surface_because_both_contacts_give_one_law() {
        let (mut g, mut gdot) = ([0.0; 4], [0.0; 4]);
        for delta in [-1e-20, 0.0, 1e-20, -3e-6, 2e-6] {
            backlash_switching_rates(1, delta, 0.7, 0.0, &mut g, &mut gdot);
            assert!(g[2] > 0.0 && g[3] > 0.0 && gdot[2] == 0.0 && gdot[3] == 0.0);
            let mode = crate::model::Mode { signs: crate::model::Mode::signs_of(g.iter().map(|&v| v > 0.0)), phase: 0 };
            assert_eq!(contact(mode.signs, 1), 1);
            // what makes it exact: drive- and back-side contact are the same force
            for damping in [MeshDamping::ContactOnly, MeshDamping::Always] {
                assert_eq!(mesh_force(1, delta, 0.7, 4e8, 300.0, 0.0, damping), mesh_force(-1, delta, 0.7, 4e8, 300.0, 0.0, damping));
            }
        }
        // with backlash the surfaces are there
        backlash_switching(1, 0.0, 1e-5, &mut g);
        assert_eq!((g[2], g[3]), (-1e-5, 1e-5));
    }

    #[test]
    fn force_law() {
        let d = MeshDamping::ContactOnly;
        assert_eq!(mesh_force(0, 0.5, 3.0, 10.0, 2.0, 1.0, d), 0.0);
        assert_eq!(mesh_force(1, 1.5, 3.0, 10.0, 2.0, 1.0, d), 5.0 + 6.0);
        assert_eq!(mesh_force(-1, -1.5, 3.0, 10.0, 2.0, 1.0, d), -5.0 + 6.0);
        assert_eq!(mesh_force(0, 0.5, 3.0, 10.0, 2.0, 1.0, MeshDamping::Always), 6.0);
    }
}
