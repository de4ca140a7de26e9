//! The 8-DOF coupled lateral-torsional spur gear rotor bearing model
//! (Zhou et al. 2015, Eq. 1-7, with the corrections of docs/model.md).
//!
//! State: `[th_d, x1, y1, th1, x2, y2, th2, th_l]` then their velocities.

use crate::trig;
use super::drive::{self, DriveLaw, LawSeries, LoadLaw, OperatingPoint};
use super::mesh::{self, gcd, Harmonic, MeshDamping, MeshStiffness, StiffnessShape};
use super::torque_series::SeriesSpec;
use crate::error::{GearError, Result};
use crate::model::{Mode, Model};
use std::f64::consts::PI;

/// Physical parameters of the 8-DOF model (SI units; phases in rad). The
/// field names are the parameter names of Python's `Gear8Params` (the paper's
/// symbols: `J1`, `Tdm`, ...), one spelling per quantity in both languages.
#[allow(non_snake_case)]
#[derive(Clone, Debug, PartialEq)]
pub struct Gear8Params {
    pub z1: u32,
    pub z2: u32,
    pub rb1: f64,
    pub rb2: f64,
    pub m1: f64,
    pub m2: f64,
    pub J1: f64,
    pub J2: f64,
    pub Jd: f64,
    pub Jl: f64,
    pub alpha_deg: f64,
    pub km: f64,
    pub cm: f64,
    pub rho1: f64,
    pub rho2: f64,
    pub kt1: f64,
    pub kt2: f64,
    pub ct1: f64,
    pub ct2: f64,
    pub kx1: f64,
    pub ky1: f64,
    pub kx2: f64,
    pub ky2: f64,
    pub cx1: f64,
    pub cy1: f64,
    pub cx2: f64,
    pub cy2: f64,
    pub em: f64,
    pub er: f64,
    pub Tdm: f64,
    pub Tlm: f64,
    pub Tdr: f64,
    pub Tlr: f64,
    pub b: f64,
    pub g: f64,
    pub phi_m: f64,
    pub phi_d: f64,
    pub phi_l: f64,
    pub speed_rpm: f64,
    pub stiffness: StiffnessShape,
    pub phi_k: f64,
    pub mesh_damping: MeshDamping,
    /// Drive and load models (docs/model.md, "Drives and loads").
    pub drive: DriveLaw,
    pub load: LoadLaw,
    /// Measured driving / load torque histories in place of `Tdm + Tdr sin(w1 t + phi_d)`
    /// / `Tlm + Tlr sin(w2 t + phi_l)` (None: the harmonic torque; [`LawSeries`]).
    pub drive_series: Option<SeriesSpec>,
    pub load_series: Option<SeriesSpec>,
}

impl Gear8Params {
    /// Table 1 of the seed paper with the documented defaults (800 r/min).
    pub fn zhou2015() -> Self {
        Self {
            z1: 20,
            z2: 20,
            rb1: 0.1,
            rb2: 0.1,
            m1: 100.0,
            m2: 100.0,
            J1: 1.0,
            J2: 1.0,
            Jd: 0.3,
            Jl: 0.3,
            alpha_deg: 20.0,
            km: 5e8,
            cm: 1.2e3,
            rho1: 1.5e-5,
            rho2: 1.5e-5,
            kt1: 9e6,
            kt2: 9e6,
            ct1: 4e2,
            ct2: 4e2,
            kx1: 1e8,
            ky1: 1e8,
            kx2: 1e8,
            ky2: 1e8,
            cx1: 5e2,
            cy1: 5e2,
            cx2: 5e2,
            cy2: 5e2,
            em: 2e-5,
            er: 3e-5,
            Tdm: 400.0,
            Tlm: 400.0,
            Tdr: 300.0,
            Tlr: 300.0,
            b: 4e-5,
            g: 9.81,
            phi_m: 0.0,
            phi_d: 0.0,
            phi_l: 0.0,
            speed_rpm: 800.0,
            stiffness: StiffnessShape::Rectangular { eps: 1.557, kd_ks: 1.5 },
            phi_k: 0.0,
            mesh_damping: MeshDamping::ContactOnly,
            drive: DriveLaw::Torque,
            load: LoadLaw::Torque,
            drive_series: None,
            load_series: None,
        }
    }
}

/// Names of the 16 state components.
pub const STATE_NAMES: [&str; 16] = [
    "th_d", "x1", "y1", "th1", "x2", "y2", "th2", "th_l", "dth_d", "dx1", "dy1", "dth1", "dx2", "dy2", "dth2", "dth_l",
];

/// Names of the observables returned by [`Model::observe`].
pub use super::mesh::OBSERVABLES;

/// The 8-DOF model, parameters converted once.
#[derive(Clone, Debug)]
pub struct Gear8 {
    pub p: Gear8Params,
    /// Driving gear speed w1 (rad/s), driven w2 = w1 z1 / z2.
    pub w1: f64,
    pub w2: f64,
    pub mesh: MeshStiffness,
    pub ste: Harmonic,
    /// The harmonic parts of the drive and load torques; with a series its `mean` is
    /// the series' time average and its amplitude 0 (the series in `series`).
    pub td: Harmonic,
    pub tl: Harmonic,
    /// Measured torque histories in place of the harmonic parts.
    pub series: LawSeries,
    pub(super) sa: f64,
    pub(super) ca: f64,
    pub(super) equal_speeds: bool,
    /// 1 / [J1, J2, Jd, Jl, m1, m2]: multiplications in the RHS instead of divisions.
    pub(super) inv: [f64; 6],
    sin_phi_d: f64,
    cos_phi_d: f64,
    sin_phi_l: f64,
    cos_phi_l: f64,
    /// Driver angle of the static equilibrium (the start of a prescribed speed).
    thd0: f64,
}

impl Gear8 {
    pub fn new(p: Gear8Params) -> Result<Self> {
        if !(p.speed_rpm > 0.0 && p.speed_rpm.is_finite()) {
            return Err(GearError::InvalidParameter {
                field: "speed_rpm".into(),
                value: format!("{}", p.speed_rpm),
                allowed: "a finite input speed > 0 r/min".into(),
            });
        }
        if p.z1 == 0 || p.z2 == 0 {
            return Err(GearError::InvalidParameter {
                field: "z1/z2".into(),
                value: format!("{}/{}", p.z1, p.z2),
                allowed: "tooth counts >= 1".into(),
            });
        }
        let w1 = 2.0 * PI * p.speed_rpm / 60.0;
        let w2 = w1 * p.z1 as f64 / p.z2 as f64;
        let wm = p.z1 as f64 * w1;
        let mesh = MeshStiffness::new(p.stiffness.clone(), p.km, wm, p.phi_k)?;
        let alpha = p.alpha_deg.to_radians();
        let series = LawSeries::new(&p.drive, &p.load, p.drive_series.as_ref(), p.load_series.as_ref(), [p.Tdm, p.Tdr, p.Tlm, p.Tlr])?;
        // the mean torques: Tdm, Tlm, or the series' time averages
        let (tdm, tlm) = series.means(p.Tdm, p.Tlm);
        drive::validate(&p.drive, &p.load, tlm)?;
        // a prescribed speed carries the mean load: the shaft twist of Tlm rb1 / rb2
        let thd0 = if p.drive.is_kinematic() { tlm * p.rb1 / p.rb2 / p.kt1 } else { 0.0 };
        Ok(Self {
            thd0,
            series,
            w1,
            w2,
            mesh,
            ste: Harmonic { mean: p.em, amp: p.er, w: wm, phase: p.phi_m },
            td: Harmonic { mean: tdm, amp: p.Tdr, w: w1, phase: p.phi_d },
            tl: Harmonic { mean: tlm, amp: p.Tlr, w: w2, phase: p.phi_l },
            sa: alpha.sin(),
            ca: alpha.cos(),
            equal_speeds: p.z1 == p.z2,
            inv: [1.0 / p.J1, 1.0 / p.J2, 1.0 / p.Jd, 1.0 / p.Jl, 1.0 / p.m1, 1.0 / p.m2],
            sin_phi_d: p.phi_d.sin(),
            cos_phi_d: p.phi_d.cos(),
            sin_phi_l: p.phi_l.sin(),
            cos_phi_l: p.phi_l.cos(),
            p,
        })
    }

    /// Mesh period T_m (s).
    pub fn mesh_period(&self) -> f64 {
        self.mesh.tm
    }

    /// Common excitation period T = T1 z2 / gcd(z1, z2) (s).
    pub fn excitation_period(&self) -> f64 {
        2.0 * PI / self.w1 * (self.p.z2 / gcd(self.p.z1, self.p.z2)) as f64
    }

    /// Shaft revolution period of gear 1, T1 = 2 pi / w1 (s).
    pub fn revolution_period(&self) -> f64 {
        2.0 * PI / self.w1
    }

    /// Dynamic transmission error delta (Eq. 4) and its rate.
    #[inline]
    pub fn delta(&self, t: f64, x: &[f64]) -> (f64, f64) {
        let g = self.geometry(t, x);
        (g.delta, g.ddelta)
    }

    /// The angles and the mesh deflection of a state (Eq. 4), shared by the
    /// right-hand side, its Jacobian product and the switching functions.
    #[inline(always)]
    pub(super) fn geometry(&self, t: f64, x: &[f64]) -> Geometry {
        let p = &self.p;
        let (x1, y1, th1, x2, y2, th2) = (x[1], x[2], x[3], x[4], x[5], x[6]);
        let (vx1, vy1, v1, vx2, vy2, v2) = (x[9], x[10], x[11], x[12], x[13], x[14]);
        let (sw1, cw1) = trig::sin_cos(self.w1 * t);
        let (sw2, cw2) = if self.equal_speeds { (sw1, cw1) } else { trig::sin_cos(self.w2 * t) };
        let (s1, c1) = rotate(sw1, cw1, th1);
        let (s2, c2) = rotate(sw2, cw2, th2);
        let dphi1 = self.w1 + v1;
        let dphi2 = self.w2 + v2;
        let (ste, dste) = self.ste.value_rate(t);
        let delta = p.rb1 * th1 - p.rb2 * th2
            + (x1 + p.rho1 * c1 - x2 - p.rho2 * c2) * self.sa
            + (y1 + p.rho1 * s1 - y2 - p.rho2 * s2) * self.ca
            - ste;
        let ddelta = p.rb1 * v1 - p.rb2 * v2
            + (vx1 - p.rho1 * dphi1 * s1 - vx2 + p.rho2 * dphi2 * s2) * self.sa
            + (vy1 + p.rho1 * dphi1 * c1 - vy2 - p.rho2 * dphi2 * c2) * self.ca
            - dste;
        Geometry { sw1, cw1, sw2, cw2, s1, c1, s2, c2, dphi1, dphi2, delta, ddelta }
    }

    /// The forces on both gears under the mesh force `f` and their angular
    /// accelerations (Eq. 6), shared by the right-hand side and its Jacobian product.
    #[inline(always)]
    pub(super) fn gear_forces(&self, x: &[f64], g: &Geometry, f: f64) -> GearForces {
        let p = &self.p;
        let (thd, x1, y1, th1, x2, y2, th2, thl) = (x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]);
        let (vd, vx1, vy1, v1, vx2, vy2, v2, vl) = (x[8], x[9], x[10], x[11], x[12], x[13], x[14], x[15]);
        let (s1, c1, s2, c2, dphi1, dphi2) = (g.s1, g.c1, g.s2, g.c2, g.dphi1, g.dphi2);
        // Gear 1: the 3x3 block [m 0 -m rho s; 0 m m rho c; -m rho s, m rho c, J + m rho^2]
        // has the exact solution J th'' = F_th + rho (s F_x - c F_y).
        let fx1 = p.m1 * p.rho1 * dphi1 * dphi1 * c1 - f * self.sa - p.cx1 * vx1 - p.kx1 * x1;
        let fy1 = p.m1 * p.rho1 * dphi1 * dphi1 * s1 - f * self.ca - p.m1 * p.g - p.cy1 * vy1 - p.ky1 * y1;
        let ft1 = -p.ct1 * (v1 - vd) - p.kt1 * (th1 - thd) - f * p.rb1;
        let a1 = (ft1 + p.rho1 * (s1 * fx1 - c1 * fy1)) * self.inv[0];
        // Gear 2, mesh force with the opposite sign, shaft 2 to the load.
        let fx2 = p.m2 * p.rho2 * dphi2 * dphi2 * c2 + f * self.sa - p.cx2 * vx2 - p.kx2 * x2;
        let fy2 = p.m2 * p.rho2 * dphi2 * dphi2 * s2 + f * self.ca - p.m2 * p.g - p.cy2 * vy2 - p.ky2 * y2;
        let ft2 = -p.ct2 * (v2 - vl) - p.kt2 * (th2 - thl) + f * p.rb2;
        let a2 = (ft2 + p.rho2 * (s2 * fx2 - c2 * fy2)) * self.inv[1];
        GearForces { fx1, fy1, a1, fx2, fy2, a2 }
    }

    /// Mesh force for a frozen mode.
    #[inline]
    pub fn mesh_force(&self, t: f64, x: &[f64], mode: Mode) -> f64 {
        let (d, dd) = self.delta(t, x);
        let k = self.mesh.value(t, mode.phase);
        mesh::mesh_force(mesh::contact(mode.signs, 0), d, dd, k, self.p.cm, self.p.b, self.p.mesh_damping)
    }

    /// The operating point: the mean speed at which the drive and load laws
    /// balance (the nominal speed for balanced constant torques or a prescribed speed).
    pub fn operating_point(&self) -> Result<OperatingPoint> {
        let p = &self.p;
        self.series.operating_point(&p.drive, &p.load, p.Tdm, p.Tlm, p.rb1, p.rb2, self.w1, self.w2)
    }

    /// The harmonic part of the driving torque at `t`, `Tdm + Tdr sin(w1 t + phi_d)`, or
    /// its series' value.
    #[inline(always)]
    pub fn drive_part(&self, t: f64) -> f64 {
        self.series.drive_part(&self.td, t)
    }

    /// The harmonic part of the load torque at `t`, `Tlm + Tlr sin(w2 t + phi_l)`, or
    /// its series' value.
    #[inline(always)]
    pub fn load_part(&self, t: f64) -> f64 {
        self.series.load_part(&self.tl, t)
    }

    /// Mass of the rigid-body mode referred to the line of action,
    /// `(Jd + J1 + m1 rho1^2) / rb1^2 + (J2 + m2 rho2^2 + Jl) / rb2^2` (kg).
    pub fn rigid_mass(&self) -> f64 {
        let p = &self.p;
        (p.Jd + p.J1 + p.m1 * p.rho1 * p.rho1) / (p.rb1 * p.rb1) + (p.J2 + p.m2 * p.rho2 * p.rho2 + p.Jl) / (p.rb2 * p.rb2)
    }

    /// Line-of-action speed `v = rb1 dth1 = rb2 dth2` of the rigid-body mode
    /// at t = 0 on its periodic motion: the operating speed plus the periodic
    /// response to the harmonic torques (zero mean). Exactly 0.0 when the two
    /// fluctuating torques cancel in the rigid mode (the seed's z1 = z2).
    pub fn rigid_start_speed(&self, op: &OperatingPoint) -> f64 {
        let p = &self.p;
        if let DriveLaw::Speed { ripple } = p.drive {
            // the prescribed speed's value at t = 0 (DriveLaw::prescribed), from the same sine
            return p.rb1 * ripple * trig::sin_cos(p.phi_d).0;
        }
        let c = p.drive.damping() / (p.rb1 * p.rb1) + p.load.damping(self.tl.mean, op.u, self.w2) / (p.rb2 * p.rb2);
        // a series' fluctuation has no periodic motion to start on (Tdr, Tlr are 0 beside it)
        let harm = [(p.Tdr / p.rb1, self.w1, p.phi_d), (-p.Tlr / p.rb2, self.w2, p.phi_l)];
        let v = drive::periodic_rigid_velocity(self.rigid_mass(), c, &harm);
        if op.u == 0.0 {
            v
        } else {
            v + p.rb1 * op.u * self.w1
        }
    }

    /// Static equilibrium under the mean loads of the operating point (T_d, T_l,
    /// gravity, e_m), mean stiffness and full contact; the rigid-body mode is
    /// pinned by th1 = 0 and, when it is free, moves on its periodic motion
    /// (`rigid_start_speed`). For constant torques it requires T_lm = T_dm rb2 / rb1.
    pub fn static_equilibrium(&self) -> Result<[f64; 16]> {
        let p = &self.p;
        let op = self.operating_point()?;
        let f = op.td / p.rb1;
        let mut q = [0.0; 16];
        let th1 = 0.0;
        q[3] = th1;
        q[0] = th1 + op.td / p.kt1;
        q[1] = -f * self.sa / p.kx1;
        q[2] = (-f * self.ca - p.m1 * p.g) / p.ky1;
        q[4] = f * self.sa / p.kx2;
        q[5] = (f * self.ca - p.m2 * p.g) / p.ky2;
        let delta = mesh::static_delta(f, p.b, p.km);
        q[6] = (p.rb1 * th1 + (q[1] - q[4]) * self.sa + (q[2] - q[5]) * self.ca - p.em - delta) / p.rb2;
        q[7] = q[6] - op.tl / p.kt2;
        let v = self.rigid_start_speed(&op);
        if v != 0.0 {
            for (i, r) in [(8, p.rb1), (11, p.rb1), (14, p.rb2), (15, p.rb2)] {
                q[i] = v / r;
            }
        }
        Ok(q)
    }

    /// Driver and load torques (N m) at a state: the laws' values, and for a
    /// prescribed speed the reaction torque the motor supplies.
    pub fn torques(&self, t: f64, x: &[f64]) -> (f64, f64) {
        let p = &self.p;
        let tl = p.load.torque(self.load_part(t), self.tl.mean, x[15], self.w2);
        let shaft = p.ct1 * (x[8] - x[11]) + p.kt1 * (x[0] - x[3]);
        let td = match p.drive {
            DriveLaw::Speed { .. } => p.Jd * p.drive.prescribed(self.thd0, &self.td, t).2 + shaft,
            _ => p.drive.torque(self.drive_part(t), x[8]),
        };
        (td, tl)
    }

    /// Right-hand side in the frozen `mode`, or in the mode of the state itself.
    #[inline(always)]
    fn eval(&self, t: f64, x: &[f64], mode: Option<Mode>, dx: &mut [f64]) {
        let p = &self.p;
        let (thd, th1, th2, thl) = (x[0], x[3], x[6], x[7]);
        let (vd, v1, v2, vl) = (x[8], x[11], x[14], x[15]);
        let g = self.geometry(t, x);
        let (sw1, cw1, sw2, cw2, s1, c1, s2, c2) = (g.sw1, g.cw1, g.sw2, g.cw2, g.s1, g.c1, g.s2, g.c2);
        let delta = g.delta;
        // Frozen mode (accurate integrators) or the mode read from this state.
        let (contact, phase) = match mode {
            Some(m) => (mesh::contact(m.signs, 0), m.phase),
            None => (
                if delta > p.b {
                    1
                } else if delta < -p.b {
                    -1
                } else {
                    0
                },
                self.mesh.phase(t),
            ),
        };
        let k = self.mesh.value(t, phase);
        let f = mesh::mesh_force(contact, delta, g.ddelta, k, p.cm, p.b, p.mesh_damping);
        let GearForces { fx1, fy1, a1, fx2, fy2, a2 } = self.gear_forces(x, &g, f);

        // Torques from the same sin_cos of w1 t (and w2 t), or the series' values.
        let td = match &self.series.drive {
            None => self.td.mean + self.td.amp * (sw1 * self.cos_phi_d + cw1 * self.sin_phi_d),
            Some(s) => s.value(t),
        };
        let tl = match &self.series.load {
            None => self.tl.mean + self.tl.amp * (sw2 * self.cos_phi_l + cw2 * self.sin_phi_l),
            Some(s) => s.value(t),
        };
        let tl = p.load.torque(tl, self.tl.mean, vl, self.w2);
        dx[..8].copy_from_slice(&x[8..16]);
        dx[8] = match p.drive {
            // kinematic driver: its acceleration is prescribed
            DriveLaw::Speed { ripple } => ripple * self.w1 * (cw1 * self.cos_phi_d - sw1 * self.sin_phi_d),
            drive => (drive.torque(td, vd) - p.ct1 * (vd - v1) - p.kt1 * (thd - th1)) * self.inv[2],
        };
        dx[9] = fx1 * self.inv[4] + p.rho1 * s1 * a1;
        dx[10] = fy1 * self.inv[4] - p.rho1 * c1 * a1;
        dx[11] = a1;
        dx[12] = fx2 * self.inv[5] + p.rho2 * s2 * a2;
        dx[13] = fy2 * self.inv[5] - p.rho2 * c2 * a2;
        dx[14] = a2;
        dx[15] = (-tl - p.ct2 * (vl - v2) - p.kt2 * (thl - th2)) * self.inv[3];
    }

    fn length_scale(&self) -> f64 {
        mesh::length_scale(self.p.b, self.td.mean / self.p.rb1, self.p.km)
    }
}

/// The angles and the mesh deflection of a state ([`Gear8::geometry`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct Geometry {
    /// sin and cos of `w1 t` and `w2 t`.
    pub sw1: f64,
    pub cw1: f64,
    pub sw2: f64,
    pub cw2: f64,
    /// sin and cos of the gear angles `w1 t + th1`, `w2 t + th2`.
    pub s1: f64,
    pub c1: f64,
    pub s2: f64,
    pub c2: f64,
    /// Absolute angular speeds `w1 + th1'`, `w2 + th2'`.
    pub dphi1: f64,
    pub dphi2: f64,
    /// Mesh deflection `delta` and its rate.
    pub delta: f64,
    pub ddelta: f64,
}

/// Lateral forces on the gears and their angular accelerations ([`Gear8::gear_forces`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct GearForces {
    pub fx1: f64,
    pub fy1: f64,
    pub a1: f64,
    pub fx2: f64,
    pub fy2: f64,
    pub a2: f64,
}

/// sin and cos of a small angle: Taylor polynomials for |x| < 1/32 (errors
/// below 1e-22 relative), `sin_cos` otherwise.
#[inline(always)]
fn sin_cos_small(x: f64) -> (f64, f64) {
    if x.abs() < 0.03125 {
        let x2 = x * x;
        let s = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0))));
        let c = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0 * (1.0 - x2 / 90.0))));
        (s, c)
    } else {
        trig::sin_cos(x)
    }
}

/// sin and cos of `w t + th` from those of `w t` and of the (usually small)
/// deviation `th`: cheaper than a full `sin_cos`, and `th` is not rounded into
/// the large nominal angle.
#[inline(always)]
pub(crate) fn rotate(swt: f64, cwt: f64, th: f64) -> (f64, f64) {
    let (st, ct) = sin_cos_small(th);
    (swt * ct + cwt * st, cwt * ct - swt * st)
}


impl Model for Gear8 {
    fn dim(&self) -> usize {
        16
    }

    fn n_switch(&self) -> usize {
        2
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], mode: Mode, dx: &mut [f64]) {
        self.eval(t, x, Some(mode), dx);
    }

    #[inline]
    fn rhs_plain(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.eval(t, x, None, dx);
    }

    #[inline]
    fn jvp(&self, t: f64, x: &[f64], mode: Mode, v: &[f64], out: &mut [f64]) -> bool {
        self.tangent(t, x, mode, v, out);
        true
    }

    #[inline]
    fn switching(&self, t: f64, x: &[f64], g: &mut [f64]) {
        let (d, _) = self.delta(t, x);
        mesh::backlash_switching(0, d, self.p.b, g);
    }


    #[inline]
    fn switching_rates(&self, t: f64, x: &[f64], g: &mut [f64], gdot: &mut [f64]) -> bool {
        let (d, dd) = self.delta(t, x);
        mesh::backlash_switching_rates(0, d, dd, self.p.b, g, gdot);
        true
    }

    fn switching_gradient(&self, t: f64, x: &[f64], _i: usize, grad: &mut [f64]) -> f64 {
        // Both switching functions are delta -+ b: the gradient of delta (Eq. 4).
        let p = &self.p;
        let (s1, c1) = (self.w1 * t + x[3]).sin_cos();
        let (s2, c2) = (self.w2 * t + x[6]).sin_cos();
        let r1 = p.rho1 * (c1 * self.ca - s1 * self.sa);
        let r2 = p.rho2 * (c2 * self.ca - s2 * self.sa);
        grad.iter_mut().for_each(|g| *g = 0.0);
        grad[1] = self.sa;
        grad[2] = self.ca;
        grad[3] = p.rb1 + r1;
        grad[4] = -self.sa;
        grad[5] = -self.ca;
        grad[6] = -p.rb2 - r2;
        self.w1 * r1 - self.w2 * r2 - self.ste.rate(t)
    }

    fn remove_neutral(&self, v: &mut [f64]) {
        // A prescribed speed: no rigid-body mode; the kinematic driver's own
        // components influence nothing (its acceleration is prescribed).
        if self.p.drive.is_kinematic() {
            v[0] = 0.0;
            v[8] = 0.0;
            return;
        }
        // Rigid rotation of the train (th_d = th1 = s / rb1, th2 = th_l = s / rb2)
        // and its rate: pin th1 (and dth1) to zero along that direction. A
        // torque-speed law damps the rate: then only the rotation is neutral.
        let ratio = self.p.rb1 / self.p.rb2;
        let speed_law = self.p.drive != DriveLaw::Torque || self.p.load != LoadLaw::Torque;
        for off in if speed_law { &[0usize][..] } else { &[0usize, 8][..] } {
            let off = *off;
            let a = v[off + 3];
            v[off] -= a;
            v[off + 3] = 0.0;
            v[off + 6] -= a * ratio;
            v[off + 7] -= a * ratio;
        }
    }

    /// Both switching functions bound the backlash of the one mesh.
    fn contact_surface(&self, i: usize) -> usize {
        mesh::mesh_of_switch(i)
    }

    #[inline]
    fn time_phase(&self, t: f64) -> u32 {
        self.mesh.phase(t)
    }

    fn next_time_break(&self, t: f64) -> f64 {
        let b = self.mesh.next_break(t);
        if self.series.is_empty() {
            return b;
        }
        b.min(self.series.next_break(t))
    }

    /// A measured torque history has no value outside its samples.
    fn time_span(&self) -> (f64, f64) {
        self.series.span()
    }

    fn state_scale(&self, scale: &mut [f64]) {
        let l = self.length_scale();
        let wm = self.mesh.wm;
        let pos = [l / self.p.rb1, l, l, l / self.p.rb1, l, l, l / self.p.rb2, l / self.p.rb2];
        for i in 0..8 {
            scale[i] = pos[i];
            scale[i + 8] = pos[i] * wm;
        }
    }

    fn state_names(&self) -> Vec<String> {
        STATE_NAMES.iter().map(|s| s.to_string()).collect()
    }

    fn observable_names(&self) -> Vec<String> {
        OBSERVABLES.iter().map(|s| s.to_string()).collect()
    }

    fn observe(&self, t: f64, x: &[f64], out: &mut [f64]) {
        // the mode as `mode_at` reads it, from this one evaluation of the deflection
        let (d, dd) = self.delta(t, x);
        let mut g = [0.0; 2];
        mesh::backlash_switching(0, d, self.p.b, &mut g);
        let mode = Mode::of(&g, self.time_phase(t));
        let k = self.mesh.value(t, mode.phase);
        out[0] = d;
        out[1] = dd;
        out[2] = mesh::mesh_force(mesh::contact(mode.signs, 0), d, dd, k, self.p.cm, self.p.b, self.p.mesh_damping);
        out[3] = k;
        out[4] = self.ste.value(t);
        (out[5], out[6]) = self.torques(t, x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mean_load_model() -> Gear8 {
        let mut p = Gear8Params::zhou2015();
        p.rho1 = 0.0;
        p.rho2 = 0.0;
        p.er = 0.0;
        p.Tdr = 0.0;
        p.Tlr = 0.0;
        p.stiffness = StiffnessShape::Constant;
        Gear8::new(p).unwrap()
    }

    #[test]
    fn observables_read_the_mode_as_mode_at_does_in_and_out_of_contact() {
        // the mesh force of `observe` (its mode from its own deflection) against mode_at's
        // mode: equal bit for bit at the static equilibrium, in contact loss and on the back flank
        let m = Gear8::new(Gear8Params::zhou2015()).unwrap();
        let x0 = m.static_equilibrium().unwrap();
        let mut contacts = std::collections::BTreeSet::new();
        for (k, shift) in [0.0, -5e-5, -1.2e-4, 3e-6, -8e-5].into_iter().enumerate() {
            let mut x = x0.clone();
            x[3] += shift / m.p.rb1; // th1 moves delta by rb1 th1
            x[11] += 3.0 * shift; // and its rate
            let t = 0.37e-3 * k as f64;
            let mut out = [0.0; 7];
            m.observe(t, &x, &mut out);
            let mode = m.mode_at(t, &x);
            let (d, dd) = m.delta(t, &x);
            let k_t = m.mesh.value(t, mode.phase);
            let f = mesh::mesh_force(mesh::contact(mode.signs, 0), d, dd, k_t, m.p.cm, m.p.b, m.p.mesh_damping);
            assert_eq!((out[0], out[1], out[2], out[3]), (d, dd, f, k_t), "shift {shift}");
            contacts.insert(mesh::contact(mode.signs, 0));
        }
        assert_eq!(contacts.len(), 3, "drive flank, contact loss and back flank each tried: {contacts:?}");
    }

    #[test]
    fn static_equilibrium_is_at_rest() {
        let m = mean_load_model();
        let x = m.static_equilibrium().unwrap();
        let mut dx = [0.0; 16];
        let mode = m.mode_at(0.37, &x);
        assert_eq!(mesh::contact(mode.signs, 0), 1);
        m.rhs(0.37, &x, mode, &mut dx);
        // accelerations relative to the size of the individual force terms
        for i in 8..16 {
            assert!(dx[i].abs() < 1e-6, "acceleration {i} = {}", dx[i]);
        }
        let f = m.mesh_force(0.37, &x, mode);
        assert!((f - 400.0 / 0.1).abs() < 1e-9 * 4000.0, "mesh force {f}");
    }

    #[test]
    fn unbalanced_torque_has_no_equilibrium() {
        let mut p = Gear8Params::zhou2015();
        p.Tlm = 300.0;
        let m = Gear8::new(p).unwrap();
        assert!(m.static_equilibrium().is_err());
    }

    #[test]
    fn eccentric_block_solution_matches_dense_solve() {
        // Compare the closed-form 3x3 solution with Gaussian elimination of the
        // mass matrix written as in Eq. 6 (rows 2-4).
        let mut p = Gear8Params::zhou2015();
        p.rho1 = 0.02; // exaggerated so that the coupling matters
        p.rho2 = 0.03;
        let m = Gear8::new(p.clone()).unwrap();
        let mut x = m.static_equilibrium().unwrap();
        for (i, v) in x.iter_mut().enumerate() {
            *v += 1e-6 * ((i as f64) * 1.7).sin();
        }
        let t = 0.0123;
        let mode = m.mode_at(t, &x);
        let mut dx = [0.0; 16];
        m.rhs(t, &x, mode, &mut dx);
        let f = m.mesh_force(t, &x, mode);
        let phi1 = m.w1 * t + x[3];
        let dphi1 = m.w1 + x[11];
        let (s, c) = phi1.sin_cos();
        let (mm, r) = (p.m1, p.rho1);
        // M a = rhs, in the paper's row form
        let mat = [[mm, 0.0, -mm * r * s], [0.0, mm, mm * r * c], [-mm * r * s, mm * r * c, p.J1 + mm * r * r]];
        let rhs = [
            mm * r * dphi1 * dphi1 * c - f * m.sa - p.cx1 * x[9] - p.kx1 * x[1],
            mm * r * dphi1 * dphi1 * s - f * m.ca - mm * p.g - p.cy1 * x[10] - p.ky1 * x[2],
            -p.ct1 * (x[11] - x[8]) - p.kt1 * (x[3] - x[0]) - f * p.rb1,
        ];
        let a = [dx[9], dx[10], dx[11]];
        for i in 0..3 {
            let lhs: f64 = (0..3).map(|j| mat[i][j] * a[j]).sum();
            assert!((lhs - rhs[i]).abs() < 1e-9 * rhs[i].abs().max(1.0), "row {i}: {lhs} vs {}", rhs[i]);
        }
    }

    #[test]
    fn rigid_body_mode_is_neutral() {
        // Rotating the whole train by th_i = s / rb_i (keeping delta) changes no force
        // when eccentricity is absent.
        let m = mean_load_model();
        let x = m.static_equilibrium().unwrap();
        let mut y = x;
        let s = 1e-3;
        y[0] += s / 0.1;
        y[3] += s / 0.1;
        y[6] += s / 0.1;
        y[7] += s / 0.1;
        let (mut a, mut b) = ([0.0; 16], [0.0; 16]);
        let mode = m.mode_at(0.0, &x);
        m.rhs(0.0, &x, mode, &mut a);
        m.rhs(0.0, &y, mode, &mut b);
        for i in 8..16 {
            assert!((a[i] - b[i]).abs() < 1e-6, "{i}: {} {}", a[i], b[i]);
        }
    }
}

#[cfg(test)]
mod gradient_tests {
    use super::*;

    /// The default finite-difference gradient of the trait, for comparison.
    struct FdOnly<'a>(&'a Gear8);
    impl Model for FdOnly<'_> {
        fn dim(&self) -> usize {
            16
        }
        fn n_switch(&self) -> usize {
            2
        }
        fn rhs(&self, t: f64, x: &[f64], mode: Mode, dx: &mut [f64]) {
            self.0.rhs(t, x, mode, dx)
        }
        fn switching(&self, t: f64, x: &[f64], g: &mut [f64]) {
            self.0.switching(t, x, g)
        }
        fn state_scale(&self, s: &mut [f64]) {
            self.0.state_scale(s)
        }
    }

    #[test]
    fn analytic_switching_gradient_matches_finite_differences() {
        let mut p = Gear8Params::zhou2015();
        p.rho1 = 3e-3;
        p.rho2 = 2e-3;
        let m = Gear8::new(p).unwrap();
        let mut x = m.static_equilibrium().unwrap();
        x[3] += 0.3;
        x[6] -= 0.2;
        let t = 0.0137;
        let (mut ga, mut gf) = ([0.0; 16], [0.0; 16]);
        let dta = m.switching_gradient(t, &x, 0, &mut ga);
        let dtf = FdOnly(&m).switching_gradient(t, &x, 0, &mut gf);
        for j in 0..16 {
            assert!((ga[j] - gf[j]).abs() < 1e-6 * (ga[j].abs() + 1e-3), "d/dx{j}: {} vs {}", ga[j], gf[j]);
        }
        assert!((dta - dtf).abs() < 1e-5 * dta.abs(), "d/dt: {dta} vs {dtf}");
    }

    #[test]
    fn remove_neutral_kills_the_rigid_mode_only() {
        let m = Gear8::new(Gear8Params::zhou2015()).unwrap();
        let mut v = [0.0; 16];
        for (j, r) in [(0, 10.0), (3, 10.0), (6, 10.0), (7, 10.0)] {
            v[j] = r; // rigid rotation s = 1 with rb = 0.1
            v[j + 8] = 2.0 * r;
        }
        m.remove_neutral(&mut v);
        assert!(v.iter().all(|a| a.abs() < 1e-12), "{v:?}");
        let mut w = [0.0; 16];
        w[1] = 1.0;
        w[0] = 0.5; // shaft twist th_d - th1
        m.remove_neutral(&mut w);
        assert_eq!(w[1], 1.0);
        assert_eq!(w[0] - w[3], 0.5);
    }
}

#[cfg(test)]
mod trig_tests {
    use super::*;

    #[test]
    fn small_angle_rotation_matches_libm() {
        for k in 0..2000 {
            let th = (k as f64 - 1000.0) * 7.3e-5; // up to 0.073: both branches
            let wt = 0.37 + k as f64 * 1.9;
            let (s, c) = rotate(wt.sin(), wt.cos(), th);
            let (se, ce) = (wt + th).sin_cos();
            assert!((s - se).abs() < 4e-15 * (1.0 + wt.abs() * 1e-1) && (c - ce).abs() < 4e-15 * (1.0 + wt.abs() * 1e-1), "{k}: {s} {se}");
        }
    }
}

#[cfg(test)]
mod drive_tests {
    use super::*;
    use crate::analysis::variational::Variational;
    use crate::integrate::NoObserver;
    use crate::solve::{propagate, Solver};

    /// The seed's pair with z2 = 40 (rb2 = 0.2 m, m2 = 200 kg, J2 = 4 kg m^2,
    /// balanced mean torques, Tlr = 600 N m).
    fn unequal() -> Gear8Params {
        let mut p = Gear8Params::zhou2015();
        (p.z2, p.rb2, p.m2, p.J2, p.Tlm, p.Tlr) = (40, 0.2, 200.0, 4.0, 800.0, 600.0);
        p
    }

    #[test]
    fn seed_start_has_exactly_zero_velocities() {
        let x = Gear8::new(Gear8Params::zhou2015()).unwrap().static_equilibrium().unwrap();
        assert!(x[8..].iter().all(|v| *v == 0.0), "{:?}", &x[8..]);
    }

    #[test]
    fn unequal_start_has_the_zero_mean_rigid_speed() {
        // v(0) = -F1 / (M w1) + F2 / (M w2) for phases 0 (no damping of the rigid mode)
        let m = Gear8::new(unequal()).unwrap();
        let x = m.static_equilibrium().unwrap();
        let mm = m.rigid_mass();
        let v = -3000.0 / (mm * m.w1) + 3000.0 / (mm * m.w2);
        assert!((x[11] * 0.1 - v).abs() < 1e-14 * v.abs() && (x[14] * 0.2 - v).abs() < 1e-14 * v.abs());
        assert_eq!(x[8], x[11]);
        assert_eq!(x[15], x[14]);
    }

    #[test]
    fn operating_point_of_speed_laws_is_at_rest_in_the_moving_frame() {
        // without fluctuations, eccentricity and transmission error the start of
        // each law is an equilibrium turning at the balance speed
        let laws = [
            (DriveLaw::Torque, LoadLaw::Quadratic),
            (DriveLaw::Linear { slope: 40.0 }, LoadLaw::Linear { slope: 30.0 }),
            (DriveLaw::Linear { slope: 40.0 }, LoadLaw::Quadratic),
            (DriveLaw::Speed { ripple: 0.0 }, LoadLaw::Quadratic),
        ];
        for (drive, load) in laws {
            let mut p = unequal();
            (p.Tdm, p.Tdr, p.Tlr, p.rho1, p.rho2, p.er) = (404.0, 0.0, 0.0, 0.0, 0.0, 0.0);
            p.stiffness = StiffnessShape::Constant;
            (p.drive, p.load) = (drive, load);
            let m = Gear8::new(p).unwrap();
            let x = m.static_equilibrium().unwrap();
            let op = m.operating_point().unwrap();
            assert_eq!(op.u == 0.0, drive.is_kinematic());
            assert!((x[11] - op.u * m.w1).abs() < 1e-14 && (x[14] - op.u * m.w2).abs() < 1e-14);
            let mut dx = [0.0; 16];
            m.rhs(0.37, &x, m.mode_at(0.37, &x), &mut dx);
            for i in 8..16 {
                // force terms are ~1e4 N, ~4e3 N m: 1e-9 relative
                assert!(dx[i].abs() < 1e-6, "{drive:?} {load:?}: acceleration {i} = {}", dx[i]);
            }
            let mut obs = [0.0; 7];
            m.observe(0.37, &x, &mut obs);
            assert!((obs[5] * 0.2 / 0.1 - obs[6]).abs() < 1e-9 * obs[6], "torques {} {}", obs[5], obs[6]);
        }
    }

    #[test]
    fn prescribed_speed_keeps_the_driver_angle_to_the_bit() {
        let mut p = unequal();
        p.drive = DriveLaw::Speed { ripple: 0.0 };
        let m = Gear8::new(p).unwrap();
        let x0 = m.static_equilibrium().unwrap();
        let mut x = x0.to_vec();
        propagate(&m, 0.0, &mut x, 4.0 * m.revolution_period(), &Solver::dop853(&m, 1e-9), &mut NoObserver).unwrap();
        assert_eq!(x[0], x0[0]);
        assert_eq!(x[8], 0.0);
        assert!(x.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn tangent_vectors_of_the_speed_laws_match_the_flow_map() {
        // the variational equations (directional differences of the model's own
        // right-hand side) carry the law derivatives: compare with central
        // differences of the flow map over two mesh periods (constant stiffness,
        // in contact: no events)
        for (drive, load) in [(DriveLaw::Linear { slope: 4e3 }, LoadLaw::Quadratic), (DriveLaw::Torque, LoadLaw::Linear { slope: 3e3 })] {
            let mut p = unequal();
            (p.er, p.rho1, p.rho2) = (0.0, 0.0, 0.0);
            p.stiffness = StiffnessShape::Constant;
            (p.drive, p.load) = (drive, load);
            let m = Gear8::new(p).unwrap();
            let x = m.static_equilibrium().unwrap().to_vec();
            let (t0, t1) = (0.0, 2.0 * m.mesh_period());
            let mut scale = [0.0; 16];
            m.state_scale(&mut scale);
            // a rigid-speed direction: the laws act on it directly
            let mut v = [0.0; 16];
            for (i, r) in [(8, 0.1), (11, 0.1), (14, 0.2), (15, 0.2)] {
                v[i] = scale[11] * 0.1 / r;
            }
            v[1] = scale[1];
            let var = Variational::new(&m, 1, true);
            let mut z = x.clone();
            z.extend_from_slice(&v);
            propagate(&var, t0, &mut z, t1, &Solver::dop853(&var, 1e-12), &mut NoObserver).unwrap();
            let eps = 1e-3;
            let (mut xp, mut xm) = (x.clone(), x.clone());
            for i in 0..16 {
                xp[i] += eps * v[i];
                xm[i] -= eps * v[i];
            }
            let fine = Solver::dop853(&m, 1e-13);
            propagate(&m, t0, &mut xp, t1, &fine, &mut NoObserver).unwrap();
            propagate(&m, t0, &mut xm, t1, &fine, &mut NoObserver).unwrap();
            let fd: Vec<f64> = (0..16).map(|i| (xp[i] - xm[i]) / (2.0 * eps)).collect();
            let diff: Vec<f64> = (0..16).map(|i| z[16 + i] - fd[i]).collect();
            let err = var.norm(&diff) / var.norm(&fd);
            // the same tangent without the laws (constant torques) differs by O(1):
            // the laws' derivatives are what the comparison checks
            let mut q = m.p.clone();
            (q.drive, q.load) = (DriveLaw::Torque, LoadLaw::Torque);
            let m0 = Gear8::new(q).unwrap();
            let var0 = Variational::new(&m0, 1, true);
            let mut z0 = x.clone();
            z0.extend_from_slice(&v);
            propagate(&var0, t0, &mut z0, t1, &Solver::dop853(&var0, 1e-12), &mut NoObserver).unwrap();
            let d0: Vec<f64> = (0..16).map(|i| z0[16 + i] - fd[i]).collect();
            let without = var.norm(&d0) / var.norm(&fd);
            eprintln!("{drive:?} {load:?}: tangent vs flow map {err:e}, without the laws {without:e}");
            // measured: 4.9e-11 and 5.5e-11 (without the laws: O(1))
            assert!(err < 5e-10, "{drive:?} {load:?}: relative error {err:e}");
            assert!(without > 1e-2, "{drive:?} {load:?}: the laws do not matter here ({without:e})");
        }
    }
}

/// The SI unit of a state component or observable of the gear models (8-DOF
/// and 2-DOF): angles in rad, displacements and transmission errors in m, their
/// rates per second, the mesh force in N, the stiffness in N/m, torques in N m.
pub(super) fn gear_unit(name: &str) -> &'static str {
    match name {
        "x1" | "y1" | "x2" | "y2" | "delta" | "ste" => "m",
        "dx1" | "dy1" | "dx2" | "dy2" | "delta_dot" => "m/s",
        "th_d" | "th1" | "th2" | "th_l" | "th_a" | "th_b" => "rad",
        "dth_d" | "dth1" | "dth2" | "dth_l" | "dth_a" | "dth_b" => "rad/s",
        "mesh_force" => "N",
        "stiffness" => "N/m",
        "T_drive" | "T_load" => "N m",
        _ => "",
    }
}

impl Gear8 {
    /// The facts of this model (names, units, frequencies, periods, figure defaults).
    pub fn facts(&self) -> crate::facts::ModelFacts {
        let p = &self.p;
        let f_r = p.speed_rpm / 60.0;
        let t1 = self.revolution_period();
        crate::facts::ModelFacts {
            display_name: "8-DOF model",
            states: crate::facts::quantities(&STATE_NAMES, gear_unit),
            observables: crate::facts::quantities(&OBSERVABLES, gear_unit),
            time_unit: "s",
            rotation_frequency: Some(f_r),
            driven_frequency: (p.z1 != p.z2).then(|| f_r * p.z1 as f64 / p.z2 as f64),
            mesh_frequency: p.z1 as f64 * f_r,
            mesh_period: self.mesh_period(),
            default_coordinate: "y1".into(),
            drive_angle: Some("th1".into()),
            poincare_period: self.excitation_period(),
            // mesh stiffness and transmission error, drive torque (w1), load torque (w2)
            excitation_periods: crate::facts::distinct_periods(&[self.mesh_period(), t1, 2.0 * PI / self.w2]),
            revolution_period: t1,
            revolution_word: "revolutions",
            max_spectrum_order: 3.0 * p.z1 as f64,
        }
    }
}

impl super::gear_model::GearModel for Gear8 {
    fn facts(&self) -> crate::facts::ModelFacts {
        Gear8::facts(self)
    }
    fn initial_state(&self) -> Result<Vec<f64>> {
        self.static_equilibrium().map(|x| x.to_vec())
    }
    fn mesh_period(&self) -> f64 {
        Gear8::mesh_period(self)
    }
    fn excitation_period(&self) -> f64 {
        Gear8::excitation_period(self)
    }
    fn revolution_period(&self) -> f64 {
        Gear8::revolution_period(self)
    }
    fn operating_point(&self) -> Option<Result<super::OperatingPoint>> {
        Some(Gear8::operating_point(self))
    }
}

#[cfg(test)]
mod series_tests {
    use super::*;
    use crate::integrate::NoObserver;
    use crate::models::torque_series::Interpolation;
    use crate::solve::{propagate, Solver};

    /// The samples of `f` at `n` instants over `[0, span]`.
    fn sampled(span: f64, n: usize, interpolation: Interpolation, f: impl Fn(f64) -> f64) -> SeriesSpec {
        let time: Vec<f64> = (0..n).map(|i| span * i as f64 / (n - 1) as f64).collect();
        let value = time.iter().map(|&t| f(t)).collect();
        SeriesSpec { time, value, interpolation }
    }

    #[test]
    fn a_sampled_harmonic_torque_changes_only_the_drivers_acceleration_by_its_interpolation_error() {
        let p = Gear8Params::zhou2015();
        let harmonic = Gear8::new(p.clone()).unwrap();
        let (w1, span) = (harmonic.w1, 4.0 * harmonic.revolution_period());
        let f = |t: f64| p.Tdm + p.Tdr * (w1 * t + p.phi_d).sin();
        let n = 401; // 100 samples a revolution
        let h = span / (n - 1) as f64;
        let mut q = p.clone();
        (q.Tdm, q.Tdr) = (0.0, 0.0);
        q.drive_series = Some(sampled(span, n, Interpolation::Linear, f));
        let m = Gear8::new(q).unwrap();
        let x = harmonic.static_equilibrium().unwrap();
        let (mut a, mut b) = ([0.0; 16], [0.0; 16]);
        let mut worst: f64 = 0.0;
        for k in 0..=997 {
            let t = span * k as f64 / 997.0;
            let mode = harmonic.mode_at(t, &x);
            harmonic.rhs(t, &x, mode, &mut a);
            m.rhs(t, &x, mode, &mut b);
            for i in (0..16).filter(|&i| i != 8) {
                assert_eq!(a[i], b[i], "component {i} at t = {t}");
            }
            // the driver's acceleration differs by the torque's interpolation error over Jd
            let err = (b[8] - a[8]) * p.Jd;
            assert!((err - (m.drive_part(t) - f(t))).abs() < 1e-9, "t = {t}: {err}");
            worst = worst.max(err.abs());
        }
        // the linear bound h^2 max|T''| / 8 (reached near the extrema): measured 0.1476 N m, bound 0.1480 N m
        let bound = h * h * p.Tdr * w1 * w1 / 8.0;
        eprintln!("linear series of the harmonic torque: worst error {worst:e} N m, bound {bound:e} N m");
        assert!(worst <= bound && worst > 0.9 * bound, "{worst} vs {bound}");
        // the samples are the model's time breaks, the run is refused past the span
        assert!((m.next_time_break(0.5 * h) - h).abs() < 1e-15);
        assert!(m.next_time_break(0.5 * h) <= harmonic.next_time_break(0.5 * h));
        assert_eq!(m.time_span(), (0.0, span));
        let mut y = x.to_vec();
        match propagate(&m, 0.0, &mut y, 1.5 * span, &Solver::dop853(&m, 1e-8), &mut NoObserver) {
            Err(GearError::InvalidParameter { field, .. }) => assert_eq!(field, "t_end"),
            other => panic!("{other:?}"),
        }
        // the start state balances the series' mean (the integral of the interpolant)
        let op = m.operating_point().unwrap();
        assert!((op.td - p.Tdm).abs() < 1e-3, "{}", op.td);
    }

    #[test]
    fn constant_series_are_at_rest_in_the_static_equilibrium_their_force_the_torque_over_the_base_radius() {
        // unequal gears (ratio 2): the load series balances the drive series through the ratio
        let mut p = Gear8Params::zhou2015();
        (p.z2, p.rb2, p.m2, p.J2) = (40, 0.2, 200.0, 4.0);
        (p.rho1, p.rho2, p.er, p.stiffness) = (0.0, 0.0, 0.0, StiffnessShape::Constant);
        (p.Tdm, p.Tdr, p.Tlm, p.Tlr) = (0.0, 0.0, 0.0, 0.0);
        p.drive_series = Some(sampled(2.0, 9, Interpolation::Cubic, |_| 404.0));
        p.load_series = Some(sampled(2.5, 30, Interpolation::Linear, |_| 808.0));
        let m = Gear8::new(p).unwrap();
        let x = m.static_equilibrium().unwrap();
        for t in [0.0, 0.37, 1.99] {
            let mode = m.mode_at(t, &x);
            let mut dx = [0.0; 16];
            m.rhs(t, &x, mode, &mut dx);
            for i in 8..16 {
                // force terms ~1e4 N: measured 1.1e-12 at most (round-off)
                assert!(dx[i].abs() < 1e-10, "t = {t}: acceleration {i} = {}", dx[i]);
            }
            let f = m.mesh_force(t, &x, mode);
            assert!((f - 404.0 / 0.1).abs() < 1e-9 * 4040.0, "{f}");
            let mut obs = [0.0; 7];
            m.observe(t, &x, &mut obs);
            assert!((obs[5] - 404.0).abs() < 1e-12 && (obs[6] - 808.0).abs() < 1e-12, "{obs:?}");
        }
        assert_eq!(m.time_span(), (0.0, 2.0));
    }
}
