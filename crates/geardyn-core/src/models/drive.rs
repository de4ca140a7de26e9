//! Drive and load models of the gear models: how the driver torque `T_d` and
//! the load torque `T_l` depend on time and speed, and the operating point
//! (the mean speed at which they balance) with the start on the periodic
//! rigid-body motion.
//!
//! Speeds are deviations from the nominal rotation, as the states: the driver
//! turns at `w1 + dth_d`, the load at `w2 + dth_l`. The harmonic parts
//! `Tdm + Tdr sin(w1 t + phi_d)` and `Tlm + Tlr sin(w2 t + phi_l)` enter every law
//! except the prescribed speed (docs/model.md, "Drives and loads").
//!
//! A measured torque history may take the place of a harmonic part
//! ([`LawSeries`]: the parameter sets' `drive_series`, `load_series`): the law
//! then reads the series' value `D(t)` (`L(t)`) where it read `Tdm + Tdr sin(...)`
//! (`Tlm + Tlr sin(...)`), and the series' time average wherever it needs a mean
//! torque (the operating point, the static equilibrium, the quadratic load's
//! `k = mean / w2^2`).

use crate::trig;
use super::mesh::Harmonic;
use super::torque_series::{SeriesSpec, TorqueSeries};
use crate::error::{GearError, Result};

/// How the driver is driven.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DriveLaw {
    /// `T_d = Tdm + Tdr sin(w1 t + phi_d)` (the seed paper's).
    Torque,
    /// Prescribed speed: `dth_d = ripple sin(w1 t + phi_d)` (rad/s), the driver
    /// angle `th_d0 + ripple / w1 (cos phi_d - cos(w1 t + phi_d))`. The driver
    /// DOF is kinematic; its torque is the reaction the motor must supply.
    Speed { ripple: f64 },
    /// Linear motor characteristic `T_d = Tdm - slope dth_d + Tdr sin(w1 t + phi_d)`
    /// (N m s/rad; `Tdm` is the torque at the nominal speed).
    Linear { slope: f64 },
}

/// How the load resists.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LoadLaw {
    /// `T_l = Tlm + Tlr sin(w2 t + phi_l)` (the seed paper's).
    Torque,
    /// Linear generator characteristic `T_l = Tlm + slope dth_l + Tlr sin(w2 t + phi_l)`.
    Linear { slope: f64 },
    /// Fan / propeller / rotor load `T_l = Tlm s |s| + Tlr sin(w2 t + phi_l)`,
    /// `s = (w2 + dth_l) / w2`: `k w^2` with `k = Tlm / w2^2`.
    Quadratic,
}

impl DriveLaw {
    /// Whether the driver DOF is kinematic (prescribed speed).
    #[inline]
    pub fn is_kinematic(&self) -> bool {
        matches!(self, DriveLaw::Speed { .. })
    }

    /// Driver torque from its harmonic part `harm` (mean + fluctuation) and
    /// the driver speed deviation `v`. Not meaningful for a prescribed speed.
    #[inline(always)]
    pub fn torque(&self, harm: f64, v: f64) -> f64 {
        match *self {
            DriveLaw::Linear { slope } => harm - slope * v,
            _ => harm,
        }
    }

    /// Prescribed driver angle offset, speed and acceleration at `t`, from the
    /// start angle `th0` (`w1`, `phi_d` from the drive's harmonic).
    #[inline(always)]
    pub fn prescribed(&self, th0: f64, h: &Harmonic, t: f64) -> (f64, f64, f64) {
        match *self {
            DriveLaw::Speed { ripple } if ripple != 0.0 => {
                let (s, c) = trig::sin_cos(h.w * t + h.phase);
                (th0 + ripple / h.w * (trig::sin_cos(h.phase).1 - c), ripple * s, ripple * h.w * c)
            }
            _ => (th0, 0.0, 0.0),
        }
    }

    /// `-d T_d / d(speed deviation)` (the same at every speed), in N m s/rad.
    pub fn damping(&self) -> f64 {
        match *self {
            DriveLaw::Linear { slope } => slope,
            _ => 0.0,
        }
    }
}

impl LoadLaw {
    /// Load torque from its harmonic part and the load speed deviation `v`
    /// (`w2`: nominal load speed).
    #[inline(always)]
    pub fn torque(&self, harm: f64, mean: f64, v: f64, w2: f64) -> f64 {
        match *self {
            LoadLaw::Torque => harm,
            LoadLaw::Linear { slope } => harm + slope * v,
            LoadLaw::Quadratic => {
                let s = 1.0 + v / w2;
                harm + mean * (s * s.abs() - 1.0)
            }
        }
    }

    /// d T_l / d(speed deviation) at the relative speed deviation `u` (N m s/rad).
    pub fn damping(&self, mean: f64, u: f64, w2: f64) -> f64 {
        match *self {
            LoadLaw::Torque => 0.0,
            LoadLaw::Linear { slope } => slope,
            LoadLaw::Quadratic => 2.0 * mean * (1.0 + u).abs() / w2,
        }
    }
}

fn invalid(field: &str, value: String, allowed: String) -> GearError {
    GearError::InvalidParameter { field: field.into(), value, allowed }
}

/// Checks the coefficients of the laws.
pub fn validate(drive: &DriveLaw, load: &LoadLaw, tlm: f64) -> Result<()> {
    match *drive {
        DriveLaw::Linear { slope } if !(slope > 0.0 && slope.is_finite()) => {
            return Err(invalid("drive_slope", format!("{slope}"), "a finite slope > 0 N m s/rad with drive = 'linear'".into()))
        }
        DriveLaw::Speed { ripple } if !(ripple >= 0.0 && ripple.is_finite()) => {
            return Err(invalid("speed_ripple", format!("{ripple}"), "a finite amplitude >= 0 rad/s".into()))
        }
        _ => {}
    }
    match *load {
        LoadLaw::Linear { slope } if !(slope > 0.0 && slope.is_finite()) => {
            Err(invalid("load_slope", format!("{slope}"), "a finite slope > 0 N m s/rad with load = 'linear'".into()))
        }
        LoadLaw::Quadratic if !(tlm > 0.0 && tlm.is_finite()) => Err(invalid(
            "Tlm",
            format!("{tlm}"),
            "a load torque > 0 N m at the nominal speed with load = 'quadratic' (T_l = Tlm (w / w2)^2)".into(),
        )),
        _ => Ok(()),
    }
}

/// The measured torque histories of a gear pair's drive and load, each in place
/// of its law's harmonic part (see the module documentation), checked against
/// the laws by [`LawSeries::new`].
#[derive(Clone, Debug, Default)]
pub struct LawSeries {
    pub drive: Option<TorqueSeries>,
    pub load: Option<TorqueSeries>,
}

impl LawSeries {
    /// The drive law's harmonic part `td` at `t`, or the drive series' value in its place.
    #[inline(always)]
    pub fn drive_part(&self, td: &Harmonic, t: f64) -> f64 {
        match &self.drive {
            None => td.value(t),
            Some(s) => s.value(t),
        }
    }

    /// The load law's harmonic part `tl` at `t`, or the load series' value in its place.
    #[inline(always)]
    pub fn load_part(&self, tl: &Harmonic, t: f64) -> f64 {
        match &self.load {
            None => tl.value(t),
            Some(s) => s.value(t),
        }
    }

    /// The series of `drive_series` and `load_series` (None: the harmonic part), checked:
    /// no drive series with a prescribed speed (it has no driving torque), the
    /// harmonic part's own mean and fluctuation 0 beside a series (`torques` =
    /// `[Tdm, Tdr, Tlm, Tlr]`: the series gives the whole part), and a quadratic
    /// load's series with a mean > 0 (its `k = mean / w2^2`).
    pub fn new(drive: &DriveLaw, load: &LoadLaw, drive_series: Option<&SeriesSpec>, load_series: Option<&SeriesSpec>, torques: [f64; 4]) -> Result<Self> {
        let [tdm, tdr, tlm, tlr] = torques;
        if drive_series.is_some() && drive.is_kinematic() {
            return Err(invalid(
                "drive_series",
                "a series with drive = 'speed'".into(),
                "allowed none with a prescribed speed (it has no driving torque: the motor supplies what the speed needs); a series with drive = 'torque' or 'linear'".into(),
            ));
        }
        let mut out = Self::default();
        for (name, spec, mean, amp, slot) in [
            ("drive_series", drive_series, ("Tdm", tdm), ("Tdr", tdr), &mut out.drive),
            ("load_series", load_series, ("Tlm", tlm), ("Tlr", tlr), &mut out.load),
        ] {
            let Some(spec) = spec else { continue };
            for (field, v) in [mean, amp] {
                if v != 0.0 {
                    return Err(invalid(
                        field,
                        format!("{v} N m"),
                        format!("allowed 0 with {name} (the series gives the whole torque in place of the mean and the fluctuation)"),
                    ));
                }
            }
            *slot = Some(TorqueSeries::new(name, spec)?);
        }
        if let (LoadLaw::Quadratic, Some(s)) = (load, &out.load) {
            if !(s.mean() > 0.0) {
                return Err(invalid(
                    "load_series",
                    format!("a series of mean {} N m", s.mean()),
                    "allowed a series of mean > 0 N m with load = 'quadratic' (the load torque at the nominal speed, T_l = L(t) + mean ((w / w2)^2 - 1))".into(),
                ));
            }
        }
        Ok(out)
    }

    /// Whether neither torque is a series.
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.drive.is_none() && self.load.is_none()
    }

    /// The first sample instant after `t` where a linear series' derivative jumps
    /// (the models' time breaks); infinity if none.
    pub fn next_break(&self, t: f64) -> f64 {
        let d = self.drive.as_ref().map_or(f64::INFINITY, |s| s.next_break(t));
        let l = self.load.as_ref().map_or(f64::INFINITY, |s| s.next_break(t));
        d.min(l)
    }

    /// The span of time both series cover (all time without a series).
    pub fn span(&self) -> (f64, f64) {
        let (mut a, mut b) = (f64::NEG_INFINITY, f64::INFINITY);
        for s in [&self.drive, &self.load].into_iter().flatten() {
            let (sa, sb) = s.span();
            (a, b) = (a.max(sa), b.min(sb));
        }
        (a, b)
    }

    /// The mean torques the laws balance: each series' time average in place of
    /// `tdm` (`tlm`).
    pub fn means(&self, tdm: f64, tlm: f64) -> (f64, f64) {
        (self.drive.as_ref().map_or(tdm, |s| s.mean()), self.load.as_ref().map_or(tlm, |s| s.mean()))
    }

    /// The operating point as [`operating_point`] finds it, the means from
    /// [`LawSeries::means`]; balanced constant torques with a series must balance the
    /// series' mean (the error names the torque or series to change).
    #[allow(clippy::too_many_arguments)]
    pub fn operating_point(&self, drive: &DriveLaw, load: &LoadLaw, tdm: f64, tlm: f64, rb1: f64, rb2: f64, w1: f64, w2: f64) -> Result<OperatingPoint> {
        let (td, tl) = self.means(tdm, tlm);
        if !self.is_empty() && matches!((drive, load), (DriveLaw::Torque, LoadLaw::Torque)) {
            let want = td * rb2 / rb1;
            if (tl - want).abs() > 1e-9 * (tl.abs() + td.abs() + 1.0) {
                let (field, value, allowed) = match (&self.drive, &self.load) {
                    (Some(_), None) => ("Tlm", format!("{tl} N m"), format!("allowed Tlm = (mean of drive_series) rb2 / rb1 = {want} N m (the load balances the history's mean {td} N m; otherwise the train accelerates)")),
                    (None, Some(_)) => ("Tdm", format!("{td} N m"), format!("allowed Tdm = (mean of load_series) rb1 / rb2 = {} N m (the drive balances the history's mean {tl} N m; otherwise the train accelerates)", tl * rb1 / rb2)),
                    _ => ("load_series", format!("a series of mean {tl} N m"), format!("allowed a mean of (mean of drive_series) rb2 / rb1 = {want} N m (load_scale scales it; otherwise the train accelerates)")),
                };
                return Err(invalid(field, value, allowed));
            }
            return Ok(OperatingPoint { u: 0.0, td, tl });
        }
        operating_point(drive, load, td, tl, rb1, rb2, w1, w2)
    }
}

/// The operating point of a gear pair: the mean speed at which the mean
/// driver and load torques balance through the mesh, `T_d rb2 / rb1 = T_l`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OperatingPoint {
    /// Relative speed deviation `u` from the nominal speed: every angle turns at
    /// `(1 + u)` times its nominal speed, `dth_i = u w_i`.
    pub u: f64,
    /// Mean driver torque (N m) and mean load torque (N m) there.
    pub td: f64,
    pub tl: f64,
}

/// Solves the balance `T_d(u) rb2 / rb1 = T_l(u)` of the mean torques in
/// closed form (`w1`, `w2` nominal speeds; `tdm`, `tlm` the torques at the
/// nominal speed). The torque/torque case needs `Tlm = Tdm rb2 / rb1` (the
/// train has no speed of its own) and returns `td = tdm`, `tl = tlm` exactly.
pub fn operating_point(drive: &DriveLaw, load: &LoadLaw, tdm: f64, tlm: f64, rb1: f64, rb2: f64, w1: f64, w2: f64) -> Result<OperatingPoint> {
    let r = rb2 / rb1;
    validate(drive, load, tlm)?;
    let (u, td) = match (*drive, *load) {
        (DriveLaw::Speed { .. }, _) => (0.0, tlm / r),
        (DriveLaw::Torque, LoadLaw::Torque) => {
            super::mesh::balanced_mesh_force(tdm, tlm, rb1, rb2)?;
            (0.0, tdm)
        }
        (DriveLaw::Torque, LoadLaw::Linear { slope }) => ((tdm * r - tlm) / (slope * w2), tdm),
        (DriveLaw::Linear { slope }, LoadLaw::Torque) => {
            let u = (tdm * r - tlm) / (slope * w1 * r);
            (u, tdm - slope * u * w1)
        }
        (DriveLaw::Linear { slope: cd }, LoadLaw::Linear { slope: cl }) => {
            let u = (tdm * r - tlm) / (cd * w1 * r + cl * w2);
            (u, tdm - cd * u * w1)
        }
        (drive, LoadLaw::Quadratic) => {
            // tlm (1 + u)^2 = r (tdm - cd w1 u): a u^2 + b u + c = 0 with a = tlm,
            // b = 2 tlm + r cd w1, c = tlm - r tdm; the root with 1 + u > 0 in the
            // cancellation-free form 2 (-c) / (b + sqrt(b^2 - 4 a c)).
            let cd = drive.damping();
            let b = 2.0 * tlm + r * cd * w1;
            let c = tlm - r * tdm;
            let disc = b * b - 4.0 * tlm * c;
            let u = -2.0 * c / (b + disc.max(0.0).sqrt());
            if !(disc >= 0.0) || !(1.0 + u > 0.0) || !u.is_finite() {
                return Err(invalid(
                    "Tdm",
                    format!("{tdm}"),
                    format!("a driver torque that can turn the quadratic load forward (Tdm > 0 with Tlm = {tlm} N m)"),
                ));
            }
            (u, tdm - cd * u * w1)
        }
    };
    let tl = match *load {
        LoadLaw::Torque => tlm,
        LoadLaw::Linear { slope } => tlm + slope * u * w2,
        LoadLaw::Quadratic => tlm * (1.0 + u) * (1.0 + u),
    };
    if !(u.is_finite() && 1.0 + u > 0.0) {
        return Err(invalid(
            "Tdm",
            format!("{tdm}"),
            format!("torques whose balance keeps the train turning forward (the balance speed is {:.4} times nominal)", 1.0 + u),
        ));
    }
    Ok(OperatingPoint { u, td, tl })
}

/// Velocity at `t = 0` of the periodic forced motion of a rigid-body mode
/// `M v' + C v = sum_k F_k sin(w_k t + phi_k)` (the harmonic torques referred to
/// the mode): `v(0) = sum_k F_k (C sin phi_k - M w_k cos phi_k) / (C^2 + M^2 w_k^2)`.
/// Its mean is zero, so started there the mode does not drift. For `C = 0` and
/// two equal harmonics of opposite sign the terms cancel exactly (0.0).
pub fn periodic_rigid_velocity(mass: f64, damping: f64, harmonics: &[(f64, f64, f64)]) -> f64 {
    let mut v = 0.0;
    for &(f, w, phi) in harmonics {
        if f != 0.0 {
            let (s, c) = phi.sin_cos();
            v += f * (damping * s - mass * w * c) / (damping * damping + mass * mass * w * w);
        }
    }
    v
}

/// The shape of a prescribed speed profile (a run-up or run-down).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProfileShape {
    /// Constant acceleration from the start to the end speed.
    Linear,
}

/// A prescribed reference speed `w(t)` (rad/s) for a run-up or run-down: `w0`
/// before `t = 0`, the profile's shape from `w0` to `w1` over `0 <= t < duration`,
/// `w1` after. The angle `theta(t) = int_0^t w` (0 at `t = 0`) is what the
/// excitations follow (docs/analysis.md, "Run-up and run-down"); the
/// acceleration jumps at `t = 0` and `t = duration` (the profile's two time breaks).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedProfile {
    pub shape: ProfileShape,
    /// Start and end speed (rad/s), both >= 0 and different.
    pub w0: f64,
    pub w1: f64,
    /// Length of the ramp (s), > 0.
    pub duration: f64,
    /// `(w1 - w0) / duration` (rad/s^2).
    accel: f64,
    /// `theta(duration)` (rad).
    theta_end: f64,
}

impl SpeedProfile {
    /// A checked profile: speeds finite and >= 0, different; duration finite and > 0.
    pub fn new(shape: ProfileShape, w0: f64, w1: f64, duration: f64) -> Result<Self> {
        for (field, w) in [("start speed", w0), ("end speed", w1)] {
            if !(w >= 0.0 && w.is_finite()) {
                return Err(invalid(field, format!("{w} rad/s"), "a finite speed >= 0".into()));
            }
        }
        if w0 == w1 {
            return Err(invalid(
                "end speed",
                format!("{w1} rad/s"),
                "a speed other than the start speed (a run-up or run-down changes the speed)".into(),
            ));
        }
        if !(duration > 0.0 && duration.is_finite()) {
            return Err(invalid("duration", format!("{duration} s"), "a finite duration > 0 s".into()));
        }
        let accel = (w1 - w0) / duration;
        Ok(Self { shape, w0, w1, duration, accel, theta_end: 0.5 * (w0 + w1) * duration })
    }

    /// Whether `t` lies on the ramp, `0 <= t < duration` (right-continuous: the
    /// piece of the acceleration).
    #[inline(always)]
    pub fn on_ramp(&self, t: f64) -> bool {
        t >= 0.0 && t < self.duration
    }

    /// The acceleration on the ramp (rad/s^2).
    #[inline(always)]
    pub fn ramp_acceleration(&self) -> f64 {
        self.accel
    }

    /// Angle `theta(t)` (rad) and speed `w(t)` (rad/s).
    #[inline(always)]
    pub fn angle_speed(&self, t: f64) -> (f64, f64) {
        if t <= 0.0 {
            (self.w0 * t, self.w0)
        } else if t < self.duration {
            (t * (self.w0 + 0.5 * self.accel * t), self.w0 + self.accel * t)
        } else {
            (self.theta_end + self.w1 * (t - self.duration), self.w1)
        }
    }

    /// The time at which the angle reaches `theta` (the inverse of [`Self::angle_speed`]),
    /// `f64::INFINITY` if it never does (a run-down to rest stops at `theta(duration)`).
    /// On the ramp in the cancellation-free form `2 theta / (w0 + sqrt(w0^2 + 2 a theta))`.
    pub fn time_at_angle(&self, theta: f64) -> f64 {
        if theta <= 0.0 {
            return if self.w0 > 0.0 { theta / self.w0 } else { 0.0 };
        }
        if theta <= self.theta_end {
            let disc = (self.w0 * self.w0 + 2.0 * self.accel * theta).max(0.0);
            let t = 2.0 * theta / (self.w0 + disc.sqrt());
            return t.min(self.duration);
        }
        if self.w1 > 0.0 {
            self.duration + (theta - self.theta_end) / self.w1
        } else {
            f64::INFINITY
        }
    }

    /// The profile's own time breaks (the acceleration jumps): the first of
    /// `0`, `duration` strictly after `t + tol`, else infinity.
    pub fn next_break(&self, t: f64, tol: f64) -> f64 {
        if 0.0 > t + tol {
            0.0
        } else if self.duration > t + tol {
            self.duration
        } else {
            f64::INFINITY
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn balance_points_solve_the_torque_balance() {
        let (rb1, rb2, w1) = (0.1, 0.2, 83.0);
        let w2 = w1 * rb1 / rb2;
        let laws = [
            (DriveLaw::Torque, LoadLaw::Linear { slope: 3.0 }),
            (DriveLaw::Linear { slope: 2.0 }, LoadLaw::Torque),
            (DriveLaw::Linear { slope: 2.0 }, LoadLaw::Linear { slope: 5.0 }),
            (DriveLaw::Torque, LoadLaw::Quadratic),
            (DriveLaw::Linear { slope: 4.0 }, LoadLaw::Quadratic),
        ];
        for (d, l) in laws {
            let op = operating_point(&d, &l, 420.0, 800.0, rb1, rb2, w1, w2).unwrap();
            // the laws themselves, evaluated at the balance speed
            let td = d.torque(420.0, op.u * w1);
            let tl = l.torque(800.0, 800.0, op.u * w2, w2);
            assert!((td * rb2 / rb1 - tl).abs() < 1e-10 * tl, "{d:?} {l:?}: {td} {tl}");
            assert!((op.td - td).abs() < 1e-10 * td && (op.tl - tl).abs() < 1e-10 * tl);
            assert!(op.u > 0.0 && op.u < 1.0, "{d:?} {l:?}: u = {}", op.u);
        }
        // balanced torques: the nominal speed, exactly
        let op = operating_point(&DriveLaw::Torque, &LoadLaw::Torque, 400.0, 800.0, rb1, rb2, w1, w2).unwrap();
        assert_eq!((op.u, op.td, op.tl), (0.0, 400.0, 800.0));
        assert!(operating_point(&DriveLaw::Torque, &LoadLaw::Torque, 400.0, 700.0, rb1, rb2, w1, w2).is_err());
        assert!(operating_point(&DriveLaw::Torque, &LoadLaw::Quadratic, -1.0, 800.0, rb1, rb2, w1, w2).is_err());
        assert!(operating_point(&DriveLaw::Linear { slope: 0.0 }, &LoadLaw::Torque, 400.0, 800.0, rb1, rb2, w1, w2).is_err());
    }

    #[test]
    fn periodic_rigid_velocity_has_zero_mean_speed() {
        // integrate M v' + C v = F(t) over many periods from v(0): the mean of v is zero
        let (m, c) = (237.5, 3.0);
        let h = [(3000.0, 83.0, 0.3), (-3000.0, 41.5, -0.2)];
        for damping in [0.0, c] {
            let mut v = periodic_rigid_velocity(m, damping, &h);
            let (n, tend) = (400_000, 2.0 * std::f64::consts::PI / 41.5 * 4.0);
            let dt = tend / n as f64;
            let f = |t: f64, v: f64| (h.iter().map(|&(a, w, p)| a * (w * t + p).sin()).sum::<f64>() - damping * v) / m;
            let mut sum = 0.0;
            for i in 0..n {
                let t = i as f64 * dt;
                let k1 = f(t, v);
                let k2 = f(t + dt / 2.0, v + dt / 2.0 * k1);
                let k3 = f(t + dt / 2.0, v + dt / 2.0 * k2);
                let k4 = f(t + dt, v + dt * k3);
                let vn = v + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                sum += 0.5 * (v + vn) * dt;
                v = vn;
            }
            let amp = 3000.0 / (m * 41.5);
            // measured: 2e-9 of the amplitude (trapezoid over 4 periods)
            assert!((sum / tend).abs() < 1e-7 * amp, "mean {} vs amplitude {amp}", sum / tend);
        }
        // equal and opposite harmonics cancel to an exact zero
        assert_eq!(periodic_rigid_velocity(260.0, 0.0, &[(3000.0, 83.7, 0.0), (-3000.0, 83.7, 0.0)]), 0.0);
    }
}

#[cfg(test)]
mod profile_tests {
    use super::*;

    #[test]
    fn the_angle_is_the_integral_of_the_speed_and_its_inverse_returns_the_time() {
        for (w0, w1) in [(10.0, 250.0), (250.0, 10.0), (0.0, 100.0), (100.0, 0.0)] {
            let p = SpeedProfile::new(ProfileShape::Linear, w0, w1, 3.0).unwrap();
            // the angle against a composite Simpson rule of the speed (exact for the piecewise-linear speed)
            let n = 3000;
            let tend = 4.5;
            let h = tend / n as f64;
            let (mut theta, mut worst, mut worst_t) = (0.0, 0.0f64, 0.0f64);
            for i in 0..n {
                let (a, b) = (i as f64 * h, (i + 1) as f64 * h);
                // pieces split at the ramp's end: whole steps only (3.0 is a multiple of h)
                theta += h / 6.0 * (p.angle_speed(a).1 + 4.0 * p.angle_speed(0.5 * (a + b)).1 + p.angle_speed(b).1);
                let exact = p.angle_speed(b).0;
                worst = worst.max((theta - exact).abs() / exact.abs().max(1.0));
                // measured: 3.2e-14 of the angle at most (250 -> 10 r/min)
                assert!((theta - exact).abs() <= 2e-13 * exact.abs().max(1.0), "{w0} -> {w1}: t = {b}: {theta} vs {exact}");
            }
            for &t in &[1e-9, 0.1, 1.0, 2.999, 3.0, 3.5, 4.4] {
                let (th, w) = p.angle_speed(t);
                let back = p.time_at_angle(th);
                if w1 == 0.0 && t > 3.0 {
                    assert_eq!(back, 3.0); // at rest after the run-down: the angle stays theta(T)
                    continue;
                }
                // the inverse is as good as the angle's rounding allows: |dt| = ulp(theta) / w
                // (measured: 0.44 eps (t + theta / w) at most)
                let cond = t + th / w;
                worst_t = worst_t.max((back - t).abs() / (f64::EPSILON * cond));
                assert!((back - t).abs() <= 2.0 * f64::EPSILON * cond, "{w0} -> {w1}: {t} -> {th} -> {back}");
            }
            eprintln!("{w0} -> {w1}: angle against Simpson {worst:.2e}, inverse {worst_t:.2} ulp of t + theta / w");
            // the speed is continuous at both breaks
            for tb in [0.0, 3.0] {
                let (lo, hi) = (p.angle_speed(tb - 1e-12).1, p.angle_speed(tb + 1e-12).1);
                assert!((lo - hi).abs() <= 1e-10 * w0.max(w1));
            }
        }
        let p = SpeedProfile::new(ProfileShape::Linear, 100.0, 0.0, 2.0).unwrap();
        assert_eq!(p.time_at_angle(p.angle_speed(2.0).0 * 1.5), f64::INFINITY);
        assert_eq!((p.next_break(-1.0, 0.0), p.next_break(0.0, 1e-9), p.next_break(2.0, 1e-9)), (0.0, 2.0, f64::INFINITY));
    }

    #[test]
    fn bad_profiles_are_refused_naming_the_field() {
        for (w0, w1, d, field) in [
            (10.0, 10.0, 1.0, "end speed"),
            (-1.0, 10.0, 1.0, "start speed"),
            (1.0, f64::NAN, 1.0, "end speed"),
            (1.0, 10.0, -2.0, "duration"),
            (1.0, 10.0, 0.0, "duration"),
            (1.0, 10.0, f64::INFINITY, "duration"),
        ] {
            match SpeedProfile::new(ProfileShape::Linear, w0, w1, d) {
                Err(GearError::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{w0} {w1} {d}: {other:?}"),
            }
        }
    }
}

#[cfg(test)]
mod series_tests {
    use super::*;
    use crate::models::torque_series::Interpolation;

    fn spec(t0: f64, t1: f64, n: usize, v: impl Fn(f64) -> f64) -> SeriesSpec {
        let time: Vec<f64> = (0..n).map(|i| t0 + (t1 - t0) * i as f64 / (n - 1) as f64).collect();
        let value = time.iter().map(|&t| v(t)).collect();
        SeriesSpec { time, value, interpolation: Interpolation::Linear }
    }

    fn field(r: Result<LawSeries>) -> String {
        match r {
            Err(GearError::InvalidParameter { field, value, allowed }) => format!("{field} = {value}: {allowed}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_series_replaces_the_mean_and_the_fluctuation_and_is_refused_where_it_makes_no_sense() {
        let d = spec(0.0, 2.0, 21, |t| 400.0 + 10.0 * t);
        let (tq, ld) = (DriveLaw::Torque, LoadLaw::Torque);
        // a prescribed speed has no driving torque
        let m = field(LawSeries::new(&DriveLaw::Speed { ripple: 0.0 }, &ld, Some(&d), None, [0.0; 4]));
        assert!(m.starts_with("drive_series = a series with drive = 'speed'") && m.contains("prescribed speed"), "{m}");
        // the harmonic part's own mean or fluctuation beside a series
        for (k, field_name) in [(0, "Tdm"), (1, "Tdr")] {
            let mut torques = [0.0; 4];
            torques[k] = 5.0;
            let m = field(LawSeries::new(&tq, &ld, Some(&d), None, torques));
            assert!(m.starts_with(&format!("{field_name} = 5 N m: allowed 0 with drive_series")), "{m}");
        }
        let m = field(LawSeries::new(&tq, &ld, None, Some(&d), [0.0, 0.0, 0.0, 3.0]));
        assert!(m.starts_with("Tlr = 3 N m: allowed 0 with load_series"), "{m}");
        // beside no series the harmonic part is the law's: any mean and fluctuation
        assert!(LawSeries::new(&tq, &ld, None, Some(&d), [400.0, 300.0, 0.0, 0.0]).is_ok());
        // a quadratic load needs a series of mean > 0
        let neg = spec(0.0, 2.0, 21, |t| -1.0 - t);
        let m = field(LawSeries::new(&tq, &LoadLaw::Quadratic, None, Some(&neg), [400.0, 0.0, 0.0, 0.0]));
        assert!(m.starts_with("load_series = a series of mean -2 N m") && m.contains("mean > 0"), "{m}");
        // a bad sample is named by the series' field
        let mut bad = d.clone();
        bad.value[3] = f64::NAN;
        let m = field(LawSeries::new(&tq, &ld, Some(&bad), None, [0.0; 4]));
        assert!(m.starts_with("drive_series.series.value[3] = NaN"), "{m}");
    }

    #[test]
    fn the_span_is_what_both_series_cover_and_the_breaks_are_both_series_samples() {
        let d = spec(0.0, 2.0, 5, |_| 400.0); // samples 0, 0.5, ..., 2
        let l = spec(0.25, 3.0, 4, |_| 800.0); // 0.25, 1.1667, 2.0833, 3
        let s = LawSeries::new(&DriveLaw::Torque, &LoadLaw::Torque, Some(&d), Some(&l), [0.0; 4]).unwrap();
        assert_eq!(s.span(), (0.25, 2.0));
        assert_eq!(s.next_break(0.3), 0.5);
        assert_eq!(s.next_break(1.0), l.time[1]);
        assert_eq!(s.next_break(l.time[1]), 1.5);
        assert_eq!(LawSeries::default().span(), (f64::NEG_INFINITY, f64::INFINITY));
        assert_eq!(LawSeries::default().next_break(0.0), f64::INFINITY);
        // the mean torques: the series' time averages (constant: their value)
        assert_eq!(s.means(1.0, 2.0), (400.0, 800.0));
        assert_eq!(LawSeries::default().means(1.0, 2.0), (1.0, 2.0));
    }

    #[test]
    fn balanced_torques_with_a_series_balance_its_mean_and_the_error_names_the_torque_to_change() {
        let (rb1, rb2, w1) = (0.1, 0.2, 83.0);
        let w2 = w1 * rb1 / rb2;
        // a ramp 300 -> 500 N m: mean 400 N m (the linear interpolant of a line is the line)
        let d = spec(0.0, 2.0, 11, |t| 300.0 + 100.0 * t);
        let (tq, ld) = (DriveLaw::Torque, LoadLaw::Torque);
        let s = LawSeries::new(&tq, &ld, Some(&d), None, [0.0; 4]).unwrap();
        let op = s.operating_point(&tq, &ld, 0.0, 800.0, rb1, rb2, w1, w2).unwrap();
        assert_eq!(op.u, 0.0);
        assert!((op.td - 400.0).abs() < 1e-12 && op.tl == 800.0, "{op:?}");
        match s.operating_point(&tq, &ld, 0.0, 700.0, rb1, rb2, w1, w2) {
            Err(GearError::InvalidParameter { field, allowed, .. }) => {
                assert_eq!(field, "Tlm");
                assert!(allowed.contains("(mean of drive_series) rb2 / rb1 = 800"), "{allowed}");
            }
            other => panic!("{other:?}"),
        }
        // a load series: the drive balances its mean; both: the load series' mean is named
        let l = spec(0.0, 2.0, 11, |_| 700.0);
        let s = LawSeries::new(&tq, &ld, None, Some(&l), [0.0; 4]).unwrap();
        match s.operating_point(&tq, &ld, 400.0, 0.0, rb1, rb2, w1, w2) {
            Err(GearError::InvalidParameter { field, allowed, .. }) => assert!(field == "Tdm" && allowed.contains("= 350 N m"), "{allowed}"),
            other => panic!("{other:?}"),
        }
        let s = LawSeries::new(&tq, &ld, Some(&d), Some(&l), [0.0; 4]).unwrap();
        match s.operating_point(&tq, &ld, 0.0, 0.0, rb1, rb2, w1, w2) {
            Err(GearError::InvalidParameter { field, .. }) => assert_eq!(field, "load_series"),
            other => panic!("{other:?}"),
        }
        // a speed law balances the series' mean as it balances Tdm: the same point
        let lin = LoadLaw::Linear { slope: 3.0 };
        let s = LawSeries::new(&tq, &lin, Some(&d), None, [0.0; 4]).unwrap();
        let a = s.operating_point(&tq, &lin, 0.0, 780.0, rb1, rb2, w1, w2).unwrap();
        let b = operating_point(&tq, &lin, s.means(0.0, 0.0).0, 780.0, rb1, rb2, w1, w2).unwrap();
        assert_eq!(a, b);
        assert!(a.u > 0.0);
    }
}
