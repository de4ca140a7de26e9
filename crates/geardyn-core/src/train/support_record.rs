//! The record keys of a linear bearing's further coefficients (cross-coupled
//! lateral stiffness and damping, tilting stiffness and damping at a beam node,
//! coefficients from a table over speed) and of a flexible coupling between two
//! nodes or bodies (docs/systems.md, `[[bearing]]`, `[[coupling]]`; docs/model.md,
//! "Bearings at nodes and couplings"). Their checks are the record's
//! (`record.rs`, `TrainRecord::validate`), which holds them: this file names no other.

/// The lateral coefficients a speed table may give, in the order of
/// [`LinearCoefficients::lateral`]: `kx, ky, kxy, kyx` (N/m), `cx, cy, cxy, cyx` (N s/m).
pub const TABLE_KEYS: [&str; 8] = ["kx", "ky", "kxy", "kyx", "cx", "cy", "cxy", "cyx"];

/// A linear bearing's coefficients beside `kx, ky, cx, cy` (all 0 by default):
/// the cross-coupled lateral stiffness `kxy, kyx` (N/m) and damping `cxy, cyx`
/// (N s/m), the force on the supported `(x, y)` being
/// `-[[kx, kxy], [kyx, ky]] (x, y) - [[cx, cxy], [cyx, cy]] (x', y')`; the
/// tilting stiffness `krx, kry` (N m/rad) and damping `crx, cry` (N m s/rad) on
/// a beam node's or a spatial body's `rx, ry`; the axial stiffness `kz` (N/m) and
/// damping `cz` (N s/m) on a spatial body's `z`; the bearing's axial position `offset` (m)
/// on a spatial body, from the body's reference point (its gear's face centre) along +z, so
/// that its lateral springs and dampers act at the displacement `(x + offset ry, y - offset
/// rx)` of that point (a rigid shaft carried by bearings at their places); and a table of
/// lateral coefficients over the supported body's speed.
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
    pub offset: f64,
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
