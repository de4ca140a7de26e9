//! The record keys of a linear bearing's further coefficients (cross-coupled
//! lateral stiffness and damping, tilting stiffness and damping at a beam node,
//! coefficients from a table over speed) and of a flexible coupling between two
//! nodes or bodies (docs/systems.md, `[[bearing]]`, `[[coupling]]`; docs/model.md,
//! "Bearings at nodes and couplings"), with their checks.

use super::checks::{finite, invalid, non_negative};
use super::record::{Bearing, TrainRecord};
use crate::error::Result;

/// The lateral coefficients a speed table may give, in the order of
/// [`LinearCoefficients::lateral`]: `kx, ky, kxy, kyx` (N/m), `cx, cy, cxy, cyx` (N s/m).
pub const TABLE_KEYS: [&str; 8] = ["kx", "ky", "kxy", "kyx", "cx", "cy", "cxy", "cyx"];

/// A linear bearing's coefficients beside `kx, ky, cx, cy` (all 0 by default):
/// the cross-coupled lateral stiffness `kxy, kyx` (N/m) and damping `cxy, cyx`
/// (N s/m), the force on the supported `(x, y)` being
/// `-[[kx, kxy], [kyx, ky]] (x, y) - [[cx, cxy], [cyx, cy]] (x', y')`; the
/// tilting stiffness `krx, kry` (N m/rad) and damping `crx, cry` (N m s/rad) on
/// a beam node's or a spatial body's `rx, ry`; the axial stiffness `kz` (N/m) and
/// damping `cz` (N s/m) on a spatial body's `z`; and a table of lateral coefficients
/// over the supported body's speed.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct LinearCoefficients {
    pub kxy: f64,
    pub kyx: f64,
    pub cxy: f64,
    pub cyx: f64,
    pub krx: f64,
    pub kry: f64,
    pub crx: f64,
    pub cry: f64,
    pub kz: f64,
    pub cz: f64,
    pub table: Option<SpeedTable>,
}

/// Lateral coefficients against the supported body's own speed (`rpm`, r/min,
/// ascending, at least 2): each column `(k, values)` gives the coefficient
/// `TABLE_KEYS[k]` at each speed (one value per speed), interpolated linearly
/// between them; a speed outside the table is an error (no extrapolation).
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedTable {
    pub rpm: Vec<f64>,
    pub columns: Vec<(usize, Vec<f64>)>,
}

impl SpeedTable {
    /// The interpolation at `rpm` (r/min) over `[lo, hi]`: the segment `i` and the weight of its right end,
    /// or None outside the table.
    #[inline(always)]
    pub fn locate(&self, rpm: f64) -> Option<(usize, f64)> {
        let s = &self.rpm;
        let (lo, hi) = (s[0], s[s.len() - 1]);
        if !(rpm >= lo && rpm <= hi) {
            return None;
        }
        // the last segment whose left end is at or below the speed (a speed at a table entry: exact)
        let mut i = 0;
        while i + 2 < s.len() && s[i + 1] <= rpm {
            i += 1;
        }
        let t = (rpm - s[i]) / (s[i + 1] - s[i]);
        Some((i, t))
    }

    /// Writes each column's value at `(i, t)` (from [`SpeedTable::locate`]) into `lateral` (by [`TABLE_KEYS`]).
    #[inline(always)]
    pub fn fill(&self, (i, t): (usize, f64), lateral: &mut [f64; 8]) {
        for (k, v) in &self.columns {
            // at a table speed (t = 0 or 1) the table's value exactly
            lateral[*k] = if t == 0.0 { v[i] } else if t == 1.0 { v[i + 1] } else { v[i] + t * (v[i + 1] - v[i]) };
        }
    }

    /// The range `lo..hi` (r/min) as words.
    pub fn range(&self) -> String {
        format!("{} to {} r/min", self.rpm[0], self.rpm[self.rpm.len() - 1])
    }
}

impl LinearCoefficients {
    /// The lateral coefficients `kx, ky, kxy, kyx, cx, cy, cxy, cyx` of bearing `s` without its table.
    pub fn lateral(&self, s: &Bearing) -> [f64; 8] {
        [s.kx, s.ky, self.kxy, self.kyx, s.cx, s.cy, self.cxy, self.cyx]
    }

    /// Whether it has tilting coefficients.
    pub fn tilts(&self) -> bool {
        [self.krx, self.kry, self.crx, self.cry].iter().any(|&v| v != 0.0)
    }

    /// Whether it has axial coefficients (a spatial body's `z`).
    pub fn axial(&self) -> bool {
        self.kz != 0.0 || self.cz != 0.0
    }
}

/// A flexible coupling between two lateral bodies `a`, `b` (beam nodes or
/// lumped bodies, turning at one nominal speed): springs and dampers on the
/// differences of their lateral displacements (`kx, ky` N/m, `cx, cy` N s/m),
/// of their tilts (`krx, kry` N m/rad, `crx, cry` N m s/rad; between two beam
/// nodes only) and of their rotations (`kt` N m/rad, `ct` N m s/rad).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct CouplingSpec {
    pub a: usize,
    pub b: usize,
    pub kx: f64,
    pub ky: f64,
    pub krx: f64,
    pub kry: f64,
    pub kt: f64,
    pub cx: f64,
    pub cy: f64,
    pub crx: f64,
    pub cry: f64,
    pub ct: f64,
}

impl CouplingSpec {
    /// Its stiffness and damping keys with their values.
    pub fn values(&self) -> [(&'static str, f64); 10] {
        [
            ("kx", self.kx),
            ("ky", self.ky),
            ("krx", self.krx),
            ("kry", self.kry),
            ("kt", self.kt),
            ("cx", self.cx),
            ("cy", self.cy),
            ("crx", self.crx),
            ("cry", self.cry),
            ("ct", self.ct),
        ]
    }
}

impl TrainRecord {
    /// The element, field and kind of the speed link `i` of [`TrainRecord::speed_links`]:
    /// a shaft (`shafts[i]`, `body_b`) or, after them, a coupling (`couplings[k]`, `b`).
    pub fn link_name(&self, i: usize) -> (String, &'static str, &'static str) {
        match i.checked_sub(self.shafts.len()) {
            None => (format!("shafts[{i}]"), "body_b", "shaft"),
            Some(k) => (format!("couplings[{k}]"), "b", "coupling"),
        }
    }

    /// Checks the further coefficients `c` of the bearing `s` named `e` (`bearings[0]`).
    pub(super) fn validate_coefficients(&self, e: &str, s: &Bearing, c: &LinearCoefficients) -> Result<()> {
        if let Some(r) = &s.rolling {
            let kind = r.kind.name();
            for (f, v) in [("kxy", c.kxy), ("kyx", c.kyx), ("cxy", c.cxy), ("cyx", c.cyx), ("krx", c.krx), ("kry", c.kry), ("crx", c.crx), ("cry", c.cry), ("kz", c.kz), ("cz", c.cz)] {
                if v != 0.0 {
                    return Err(invalid(e, f, v, &format!("allowed 0 (or left out) with kind = '{kind}': the cross-coupled and tilting coefficients are the linear bearing's")));
                }
            }
            if c.table.is_some() {
                return Err(invalid(e, "speed_table", "a table", &format!("allowed only for a linear bearing (this one is a {kind} bearing)")));
            }
        }
        for (f, v) in [("kxy", c.kxy), ("kyx", c.kyx), ("cxy", c.cxy), ("cyx", c.cyx)] {
            finite(e, f, v)?;
        }
        for (f, v) in [("krx", c.krx), ("kry", c.kry), ("crx", c.crx), ("cry", c.cry), ("kz", c.kz), ("cz", c.cz)] {
            non_negative(e, f, v)?;
        }
        let spatial = self.bodies.get(s.body).is_some_and(|b| b.spatial.is_some());
        if c.tilts() && self.beam_of(s.body).is_none() && !spatial {
            let name = self.bodies.get(s.body).map_or(String::new(), |b| b.name.clone());
            let (f, v) = [("krx", c.krx), ("kry", c.kry), ("crx", c.crx), ("cry", c.cry)].into_iter().find(|p| p.1 != 0.0).unwrap();
            return Err(invalid(e, f, v, &format!("allowed 0 for a bearing of a planar lumped body ('{name}' has no tilts; a bearing at a beam shaft's node or of a spatial body takes them)")));
        }
        if c.axial() && !spatial {
            let name = self.bodies.get(s.body).map_or(String::new(), |b| b.name.clone());
            let (f, v) = [("kz", c.kz), ("cz", c.cz)].into_iter().find(|p| p.1 != 0.0).unwrap();
            return Err(invalid(e, f, v, &format!("allowed 0 for a bearing of a body without an axial DOF ('{name}' is not spatial; a bearing of a spatial body takes kz, cz)")));
        }
        if let Some(t) = &c.table {
            let f = format!("{e}.speed_table");
            if t.rpm.len() < 2 {
                return Err(invalid(&f, "rpm", format!("{} speeds", t.rpm.len()), "allowed at least 2 speeds (r/min), ascending"));
            }
            for (k, w) in t.rpm.iter().enumerate() {
                if !(w.is_finite() && *w >= 0.0) || (k > 0 && !(*w > t.rpm[k - 1])) {
                    return Err(invalid(&f, &format!("rpm[{k}]"), w, "allowed finite speeds >= 0 (r/min) in strictly ascending order"));
                }
            }
            if t.columns.is_empty() {
                return Err(invalid(e, "speed_table", "no coefficient", &format!("allowed one or more of {}", TABLE_KEYS.join(", "))));
            }
            for (k, v) in &t.columns {
                let name = TABLE_KEYS.get(*k).copied().unwrap_or("?");
                if v.len() != t.rpm.len() {
                    return Err(invalid(&f, name, format!("{} values", v.len()), &format!("allowed one value per speed ({})", t.rpm.len())));
                }
                for (j, x) in v.iter().enumerate() {
                    let ok = if *k % 4 < 2 { x.is_finite() && *x >= 0.0 } else { x.is_finite() };
                    if !ok {
                        return Err(invalid(&f, &format!("{name}[{j}]"), x, if *k % 4 < 2 { "allowed a finite number >= 0" } else { "allowed a finite number" }));
                    }
                }
            }
        }
        Ok(())
    }

    /// Checks the coupling `couplings[i]`.
    pub(super) fn validate_coupling(&self, i: usize, c: &CouplingSpec) -> Result<()> {
        let e = format!("couplings[{i}]");
        for (f, k) in [("a", c.a), ("b", c.b)] {
            let Some(body) = self.bodies.get(k) else {
                return Err(invalid(&e, f, k, &format!("allowed a body index 0..{} (there are {} bodies)", self.bodies.len().max(1) - 1, self.bodies.len())));
            };
            if !body.lateral {
                return Err(invalid(&e, f, k, &format!("allowed a beam node or a lateral body ('{}' has lateral = false)", body.name)));
            }
        }
        if c.a == c.b {
            return Err(invalid(&e, "b", c.b, "allowed a node or body other than a"));
        }
        for (f, v) in c.values() {
            non_negative(&e, f, v)?;
        }
        if c.values()[..5].iter().all(|p| p.1 == 0.0) {
            return Err(invalid(&e, "kx", c.kx, "allowed a coupling with at least one stiffness > 0 (kx, ky, krx, kry, kt)"));
        }
        if self.beam_of(c.a).is_none() || self.beam_of(c.b).is_none() {
            for (f, v) in [("krx", c.krx), ("kry", c.kry), ("crx", c.crx), ("cry", c.cry)] {
                if v != 0.0 {
                    return Err(invalid(&e, f, v, "allowed 0 unless both ends are beam nodes (a lumped body has no tilts)"));
                }
            }
        }
        if let (Some((sa, _)), Some((sb, _))) = (self.beam_of(c.a), self.beam_of(c.b)) {
            if sa == sb {
                return Err(invalid(&e, "b", c.b, &format!("allowed a node of another shaft (both ends are nodes of shafts[{sa}])")));
            }
        }
        Ok(())
    }
}
