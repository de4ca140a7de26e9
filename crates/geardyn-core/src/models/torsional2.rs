//! The 2-DOF torsional spur gear model of "Shen [36]" (Eq. 8 of the seed paper),
//! used by the seed paper (Fig. 4) as the reference the 8-DOF model is compared to.
//!
//! State: `[th_a, th_b, dth_a, dth_b]`, the angles relative to the nominal
//! rotation (phi = w t + th, as in the 8-DOF model). Equations:
//!
//! ```text
//! J_a th_a'' + R_a F = T_a(t),    J_b th_b'' - R_b F = -T_b(t),
//! F = c delta' + K(t) f(delta)    (damping always on, as Eq. 8 writes it),
//! delta = R_a th_a - R_b th_b - e(t),
//! ```
//!
//! with J_a = J1, J_b = J2, R_a = rb1, R_b = rb2, c = c_m, K(t) the mesh
//! stiffness of the 8-DOF model, f the dead zone of half-backlash b, and
//! T_a = T_d(t), T_b = T_l(t) (docs/model.md section 5), the drive and load laws of
//! the 8-DOF model, measured torque histories included ([`LawSeries`]).

use crate::trig;
use super::drive::{self, DriveLaw, LawSeries, LoadLaw, OperatingPoint};
use super::gear8::Gear8Params;
use super::mesh::{self, gcd, Harmonic, MeshDamping, MeshStiffness};
use crate::error::{GearError, Result};
use crate::model::{Mode, Model};
use std::f64::consts::PI;

/// Names of the 4 state components.
pub const STATE_NAMES: [&str; 4] = ["th_a", "th_b", "dth_a", "dth_b"];

/// Names of the observables returned by [`Model::observe`].
pub use super::mesh::OBSERVABLES;

/// The 2-DOF torsional model, parameters converted once.
#[derive(Clone, Debug)]
pub struct Torsional2 {
    /// Gear inertias J_a = J1, J_b = J2 (kg m^2).
    pub ja: f64,
    pub jb: f64,
    /// Base radii R_a = rb1, R_b = rb2 (m).
    pub ra: f64,
    pub rb: f64,
    /// Mesh damping c = c_m (N s/m).
    pub cm: f64,
    /// Half backlash b (m).
    pub b: f64,
    /// How the mesh damping acts; [`MeshDamping::Always`] by default (Eq. 8).
    pub damping: MeshDamping,
    /// Driving gear speed w1 (rad/s), driven w2 = w1 z1 / z2.
    pub w1: f64,
    pub w2: f64,
    pub mesh: MeshStiffness,
    /// Static transmission error e(t) = e_m + e_r sin(w_m t + phi_m).
    pub ste: Harmonic,
    /// Driving torque T_a = T_d(t) and load torque T_b = T_l(t): their harmonic parts
    /// (with a series its time average as the mean, amplitude 0).
    pub td: Harmonic,
    pub tl: Harmonic,
    /// Measured torque histories in place of the harmonic parts.
    pub series: LawSeries,
    /// Drive (of gear a) and load (of gear b) models; with a prescribed speed
    /// gear a is kinematic.
    pub drive: DriveLaw,
    pub load: LoadLaw,
    z1: u32,
    z2: u32,
    /// Driving gear speed (r/min), kept for the reference frequencies of [`Torsional2::facts`].
    speed_rpm: f64,
}

impl Torsional2 {
    /// Builds the model from the parameters of the 8-DOF model (J1, J2, rb1,
    /// rb2, km, cm, b, stiffness shape and phase, e_m, e_r, torques, phases,
    /// speed). The mesh damping is [`MeshDamping::Always`] whatever `p.mesh_damping`
    /// says (Eq. 8); override with [`Torsional2::with_damping`].
    pub fn from_gear8(p: &Gear8Params) -> Result<Self> {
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
        for (field, v) in [("J1", p.J1), ("J2", p.J2), ("rb1", p.rb1), ("rb2", p.rb2)] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(GearError::InvalidParameter {
                    field: field.into(),
                    value: format!("{v}"),
                    allowed: "a finite value > 0".into(),
                });
            }
        }
        if !(p.b >= 0.0 && p.b.is_finite()) {
            return Err(GearError::InvalidParameter {
                field: "b".into(),
                value: format!("{}", p.b),
                allowed: "a finite half backlash >= 0".into(),
            });
        }
        let w1 = 2.0 * PI * p.speed_rpm / 60.0;
        let w2 = w1 * p.z1 as f64 / p.z2 as f64;
        let wm = p.z1 as f64 * w1;
        let mesh = MeshStiffness::new(p.stiffness.clone(), p.km, wm, p.phi_k)?;
        let series = LawSeries::new(&p.drive, &p.load, p.drive_series.as_ref(), p.load_series.as_ref(), [p.Tdm, p.Tdr, p.Tlm, p.Tlr])?;
        let (tdm, tlm) = series.means(p.Tdm, p.Tlm);
        drive::validate(&p.drive, &p.load, tlm)?;
        Ok(Self {
            series,
            drive: p.drive,
            load: p.load,
            ja: p.J1,
            jb: p.J2,
            ra: p.rb1,
            rb: p.rb2,
            cm: p.cm,
            b: p.b,
            damping: MeshDamping::Always,
            w1,
            w2,
            mesh,
            ste: Harmonic { mean: p.em, amp: p.er, w: wm, phase: p.phi_m },
            td: Harmonic { mean: tdm, amp: p.Tdr, w: w1, phase: p.phi_d },
            tl: Harmonic { mean: tlm, amp: p.Tlr, w: w2, phase: p.phi_l },
            z1: p.z1,
            z2: p.z2,
            speed_rpm: p.speed_rpm,
        })
    }

    /// The same model with another mesh damping law.
    pub fn with_damping(mut self, damping: MeshDamping) -> Self {
        self.damping = damping;
        self
    }

    /// Mesh period T_m (s).
    pub fn mesh_period(&self) -> f64 {
        self.mesh.tm
    }

    /// Common excitation period T = T1 z2 / gcd(z1, z2) (s).
    pub fn excitation_period(&self) -> f64 {
        2.0 * PI / self.w1 * (self.z2 / gcd(self.z1, self.z2)) as f64
    }

    /// Shaft revolution period of gear a, T1 = 2 pi / w1 (s).
    pub fn revolution_period(&self) -> f64 {
        2.0 * PI / self.w1
    }

    /// Dynamic transmission error delta = R_a th_a - R_b th_b - e(t) and its rate.
    #[inline]
    pub fn delta(&self, t: f64, x: &[f64]) -> (f64, f64) {
        let d = self.ra * x[0] - self.rb * x[1] - self.ste.value(t);
        let dd = self.ra * x[2] - self.rb * x[3] - self.ste.rate(t);
        (d, dd)
    }

    /// Mesh force for a frozen mode.
    #[inline]
    pub fn mesh_force(&self, t: f64, x: &[f64], mode: Mode) -> f64 {
        let (d, dd) = self.delta(t, x);
        let k = self.mesh.value(t, mode.phase);
        mesh::mesh_force(mesh::contact(mode.signs, 0), d, dd, k, self.cm, self.b, self.damping)
    }

    /// The operating point: the mean speed at which the drive and load laws balance.
    pub fn operating_point(&self) -> Result<OperatingPoint> {
        self.series.operating_point(&self.drive, &self.load, self.td.mean, self.tl.mean, self.ra, self.rb, self.w1, self.w2)
    }

    /// The harmonic part of the driving torque at `t`, or its series' value.
    #[inline(always)]
    pub fn drive_part(&self, t: f64) -> f64 {
        self.series.drive_part(&self.td, t)
    }

    /// The harmonic part of the load torque at `t`, or its series' value.
    #[inline(always)]
    pub fn load_part(&self, t: f64) -> f64 {
        self.series.load_part(&self.tl, t)
    }

    /// Line-of-action speed `v = R_a dth_a = R_b dth_b` of the rigid-body mode
    /// at t = 0 on its periodic motion (mass `J_a / R_a^2 + J_b / R_b^2`):
    /// the operating speed plus the zero-mean periodic response to the
    /// harmonic torques; exactly 0.0 when they cancel in the rigid mode.
    pub fn rigid_start_speed(&self, op: &OperatingPoint) -> f64 {
        if let DriveLaw::Speed { ripple } = self.drive {
            // the prescribed speed's value at t = 0 (DriveLaw::prescribed), from the same sine
            return self.ra * ripple * trig::sin_cos(self.td.phase).0;
        }
        let mass = self.ja / (self.ra * self.ra) + self.jb / (self.rb * self.rb);
        let c = self.drive.damping() / (self.ra * self.ra) + self.load.damping(self.tl.mean, op.u, self.w2) / (self.rb * self.rb);
        let harm = [(self.td.amp / self.ra, self.w1, self.td.phase), (-self.tl.amp / self.rb, self.w2, self.tl.phase)];
        let v = drive::periodic_rigid_velocity(mass, c, &harm);
        if op.u == 0.0 {
            v
        } else {
            v + self.ra * op.u * self.w1
        }
    }

    /// Static equilibrium under the mean loads of the operating point, mean
    /// stiffness and full contact; the rigid-body mode is pinned by th_a = 0
    /// and moves on its periodic motion (`rigid_start_speed`). For constant
    /// torques it requires T_lm = T_dm rb2 / rb1.
    pub fn static_equilibrium(&self) -> Result<[f64; 4]> {
        let op = self.operating_point()?;
        let f = op.td / self.ra;
        let delta = mesh::static_delta(f, self.b, self.mesh.km);
        let tha = 0.0;
        let thb = (self.ra * tha - self.ste.mean - delta) / self.rb;
        let v = self.rigid_start_speed(&op);
        if v != 0.0 {
            return Ok([tha, thb, v / self.ra, v / self.rb]);
        }
        Ok([tha, thb, 0.0, 0.0])
    }

    /// Torque on gear a (for a prescribed speed the reaction the motor
    /// supplies) and load torque on gear b (N m) at a state.
    pub fn torques(&self, t: f64, x: &[f64]) -> (f64, f64) {
        let tl = self.load.torque(self.load_part(t), self.tl.mean, x[3], self.w2);
        let td = match self.drive {
            DriveLaw::Speed { .. } => {
                let f = self.mesh_force(t, x, self.mode_at(t, x));
                self.ja * self.drive.prescribed(0.0, &self.td, t).2 + self.ra * f
            }
            _ => self.drive.torque(self.drive_part(t), x[2]),
        };
        (td, tl)
    }

    fn length_scale(&self) -> f64 {
        mesh::length_scale(self.b, self.td.mean / self.ra, self.mesh.km)
    }
}


impl Model for Torsional2 {
    fn dim(&self) -> usize {
        4
    }

    fn n_switch(&self) -> usize {
        2
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], mode: Mode, dx: &mut [f64]) {
        let f = self.mesh_force(t, x, mode);
        dx[0] = x[2];
        dx[1] = x[3];
        dx[2] = match self.drive {
            // kinematic gear a: its acceleration is prescribed
            DriveLaw::Speed { .. } => self.drive.prescribed(0.0, &self.td, t).2,
            drive => (drive.torque(self.drive_part(t), x[2]) - self.ra * f) / self.ja,
        };
        dx[3] = (self.rb * f - self.load.torque(self.load_part(t), self.tl.mean, x[3], self.w2)) / self.jb;
    }

    #[inline]
    fn jvp(&self, t: f64, x: &[f64], mode: Mode, v: &[f64], out: &mut [f64]) -> bool {
        self.tangent(t, x, mode, v, out);
        true
    }

    #[inline]
    fn switching(&self, t: f64, x: &[f64], g: &mut [f64]) {
        let (d, _) = self.delta(t, x);
        mesh::backlash_switching(0, d, self.b, g);
    }

    #[inline]
    fn switching_rates(&self, t: f64, x: &[f64], g: &mut [f64], gdot: &mut [f64]) -> bool {
        let (d, dd) = self.delta(t, x);
        mesh::backlash_switching_rates(0, d, dd, self.b, g, gdot);
        true
    }

    fn switching_gradient(&self, t: f64, _x: &[f64], _i: usize, grad: &mut [f64]) -> f64 {
        grad[0] = self.ra;
        grad[1] = -self.rb;
        grad[2] = 0.0;
        grad[3] = 0.0;
        -self.ste.rate(t)
    }

    fn remove_neutral(&self, v: &mut [f64]) {
        // A prescribed speed: no rigid-body mode; gear a's own components
        // influence nothing (its acceleration is prescribed).
        if self.drive.is_kinematic() {
            v[0] = 0.0;
            v[2] = 0.0;
            return;
        }
        // rigid rotation th_a = s / R_a, th_b = s / R_b and its rate: pin th_a;
        // a torque-speed law damps the rate, then only the rotation is neutral
        let ratio = self.ra / self.rb;
        let speed_law = self.drive != DriveLaw::Torque || self.load != LoadLaw::Torque;
        for off in if speed_law { &[0usize][..] } else { &[0usize, 2][..] } {
            let off = *off;
            let a = v[off];
            v[off] = 0.0;
            v[off + 1] -= a * ratio;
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
        scale[0] = l / self.ra;
        scale[1] = l / self.rb;
        scale[2] = scale[0] * wm;
        scale[3] = scale[1] * wm;
    }

    fn state_names(&self) -> Vec<String> {
        STATE_NAMES.iter().map(|s| s.to_string()).collect()
    }

    fn observable_names(&self) -> Vec<String> {
        OBSERVABLES.iter().map(|s| s.to_string()).collect()
    }

    fn observe(&self, t: f64, x: &[f64], out: &mut [f64]) {
        let mode = self.mode_at(t, x);
        let (d, dd) = self.delta(t, x);
        let k = self.mesh.value(t, mode.phase);
        out[0] = d;
        out[1] = dd;
        out[2] = mesh::mesh_force(mesh::contact(mode.signs, 0), d, dd, k, self.cm, self.b, self.damping);
        out[3] = k;
        out[4] = self.ste.value(t);
        (out[5], out[6]) = self.torques(t, x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::mesh::StiffnessShape;

    fn mean_load_params() -> Gear8Params {
        let mut p = Gear8Params::zhou2015();
        p.er = 0.0;
        p.Tdr = 0.0;
        p.Tlr = 0.0;
        p.stiffness = StiffnessShape::Constant;
        p
    }

    /// Unequal gears, so that a swapped R or J shows up.
    fn unequal_params() -> Gear8Params {
        let mut p = mean_load_params();
        p.J1 = 0.8;
        p.J2 = 1.7;
        p.rb1 = 0.08;
        p.rb2 = 0.13;
        p.z2 = 33;
        p.Tlm = p.Tdm * p.rb2 / p.rb1;
        p
    }

    #[test]
    fn static_equilibrium_is_at_rest() {
        for p in [mean_load_params(), unequal_params()] {
            let m = Torsional2::from_gear8(&p).unwrap();
            assert_eq!(m.damping, MeshDamping::Always);
            let x = m.static_equilibrium().unwrap();
            let t = 0.37;
            let mode = m.mode_at(t, &x);
            assert_eq!(mesh::contact(mode.signs, 0), 1);
            let mut dx = [0.0; 4];
            m.rhs(t, &x, mode, &mut dx);
            for (i, v) in dx.iter().enumerate() {
                assert!(v.abs() < 1e-6, "derivative {i} = {v}");
            }
            let f = m.mesh_force(t, &x, mode);
            let f0 = p.Tdm / p.rb1;
            assert!((f - f0).abs() < 1e-9 * f0, "mesh force {f} vs {f0}");
            let (d, _) = m.delta(t, &x);
            assert!((d - (p.b + f0 / p.km)).abs() < 1e-12, "delta {d}");
        }
    }

    #[test]
    fn unbalanced_torque_has_no_equilibrium() {
        let mut p = Gear8Params::zhou2015();
        p.Tlm = 300.0;
        let m = Torsional2::from_gear8(&p).unwrap();
        assert!(m.static_equilibrium().is_err());
    }

    #[test]
    fn rigid_body_mode_is_neutral() {
        // th_a += s / R_a, th_b += s / R_b keeps delta, hence every force.
        let mut p = unequal_params();
        p.er = 3e-5; // a time-varying e(t) and k(t) do not matter for neutrality
        p.stiffness = StiffnessShape::Rectangular { eps: 1.557, kd_ks: 1.5 };
        let m = Torsional2::from_gear8(&p).unwrap();
        let mut x = m.static_equilibrium().unwrap();
        x[2] = 0.3;
        x[3] = -0.2;
        let s = 1e-3;
        let mut y = x;
        y[0] += s / p.rb1;
        y[1] += s / p.rb2;
        let t = 0.0123;
        let mode = m.mode_at(t, &x);
        assert_eq!(mode, m.mode_at(t, &y));
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        m.rhs(t, &x, mode, &mut a);
        m.rhs(t, &y, mode, &mut b);
        for i in 0..4 {
            assert!((a[i] - b[i]).abs() <= 1e-9 * a[i].abs().max(1.0), "{i}: {} {}", a[i], b[i]);
        }
    }

    #[test]
    fn linear_limit_obeys_reduced_oscillator() {
        // b = 0, constant stiffness, constant e and torques: the relative
        // coordinate obeys m_e delta'' + c delta' + k delta = m_e (R_a T_a / J_a + R_b T_b / J_b)
        // with m_e = 1 / (R_a^2 / J_a + R_b^2 / J_b).
        let mut p = unequal_params();
        p.b = 0.0;
        p.Tlm = 650.0; // unbalanced on purpose: the forcing term must be right
        let m = Torsional2::from_gear8(&p).unwrap();
        let (ja, jb, ra, rb) = (p.J1, p.J2, p.rb1, p.rb2);
        let me = 1.0 / (ra * ra / ja + rb * rb / jb);
        // deterministic pseudo-random states
        let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..8 {
            let x = [1e-3 * rnd(), 1e-3 * rnd(), 0.5 * rnd(), 0.5 * rnd()];
            let t = 0.1 * rnd().abs();
            let mode = m.mode_at(t, &x);
            let mut dx = [0.0; 4];
            m.rhs(t, &x, mode, &mut dx);
            let (d, dd) = m.delta(t, &x);
            let ddd_model = ra * dx[2] - rb * dx[3]; // e'' = 0
            let ddd_formula = (me * (ra * p.Tdm / ja + rb * p.Tlm / jb) - p.cm * dd - p.km * d) / me;
            let scale = ddd_formula.abs().max(p.km * d.abs() / me);
            assert!(
                (ddd_model - ddd_formula).abs() < 1e-9 * scale,
                "delta'' {ddd_model} vs {ddd_formula}"
            );
        }
    }

    #[test]
    fn contact_only_damping_override() {
        let p = mean_load_params();
        let m = Torsional2::from_gear8(&p).unwrap().with_damping(MeshDamping::ContactOnly);
        // inside the gap with a relative velocity: no force with contact-only damping
        let x = [0.0, -p.em / p.rb2, 0.1, 0.0];
        let mode = m.mode_at(0.0, &x);
        assert_eq!(mesh::contact(mode.signs, 0), 0);
        assert_eq!(m.mesh_force(0.0, &x, mode), 0.0);
        let m2 = Torsional2::from_gear8(&p).unwrap();
        let f = m2.mesh_force(0.0, &x, mode);
        assert!((f - p.cm * p.rb1 * 0.1).abs() < 1e-9, "always-on damping force {f}");
    }

    #[test]
    fn drive_laws_start_at_their_operating_point() {
        // unequal gears, 1 % more driver torque than the load takes at nominal speed
        let laws = [
            (DriveLaw::Torque, LoadLaw::Quadratic),
            (DriveLaw::Linear { slope: 40.0 }, LoadLaw::Linear { slope: 30.0 }),
            (DriveLaw::Speed { ripple: 0.0 }, LoadLaw::Quadratic),
        ];
        for (drive, load) in laws {
            let mut p = unequal_params();
            p.rb2 = p.rb1 * 33.0 / 20.0; // in the ratio of the teeth (w2 = w1 z1 / z2)
            p.Tlm = p.Tdm * p.rb2 / p.rb1;
            p.Tdm *= 1.01;
            (p.drive, p.load) = (drive, load);
            let m = Torsional2::from_gear8(&p).unwrap();
            let op = m.operating_point().unwrap();
            let x = m.static_equilibrium().unwrap();
            assert!((x[2] - op.u * m.w1).abs() < 1e-14 && (x[3] - op.u * m.w2).abs() < 1e-14);
            let mut dx = [0.0; 4];
            m.rhs(0.37, &x, m.mode_at(0.37, &x), &mut dx);
            assert!(dx[2].abs() < 1e-9 && dx[3].abs() < 1e-9, "{drive:?} {load:?}: {dx:?}");
            let mut obs = [0.0; 7];
            m.observe(0.37, &x, &mut obs);
            // the torques balance through the mesh force
            assert!((obs[5] - p.rb1 * obs[2]).abs() < 1e-9 * obs[5], "{drive:?}: T_drive {} F {}", obs[5], obs[2]);
            assert!((obs[6] - p.rb2 * obs[2]).abs() < 1e-9 * obs[6], "{load:?}: T_load {} F {}", obs[6], obs[2]);
        }
        // a prescribed speed: gear a is kinematic, no neutral rigid mode is removed
        let mut p = unequal_params();
        p.drive = DriveLaw::Speed { ripple: 0.0 };
        let m = Torsional2::from_gear8(&p).unwrap();
        let mut v = [1.0, 2.0, 3.0, 4.0];
        m.remove_neutral(&mut v);
        assert_eq!(v, [0.0, 2.0, 0.0, 4.0]);
    }

    #[test]
    fn periods_and_breaks() {
        let m = Torsional2::from_gear8(&Gear8Params::zhou2015()).unwrap();
        let t1 = 60.0 / 800.0;
        assert!((m.revolution_period() - t1).abs() < 1e-15);
        assert!((m.excitation_period() - t1).abs() < 1e-15);
        assert!((m.mesh_period() - t1 / 20.0).abs() < 1e-15);
        let tb = m.next_time_break(0.0);
        assert!((tb - 0.557 * m.mesh_period()).abs() < 1e-12 * t1, "first break {tb}");
        assert_eq!(m.time_phase(0.0), 0);
        assert_eq!(m.time_phase(tb), 1);
    }
}

impl Torsional2 {
    /// The facts of this model (names, units, frequencies, periods, figure defaults).
    pub fn facts(&self) -> crate::facts::ModelFacts {
        let f_r = self.speed_rpm / 60.0;
        let t1 = self.revolution_period();
        crate::facts::ModelFacts {
            display_name: "2-DOF torsional model",
            states: crate::facts::quantities(&STATE_NAMES, super::gear8::gear_unit),
            observables: crate::facts::quantities(&OBSERVABLES, super::gear8::gear_unit),
            time_unit: "s",
            rotation_frequency: Some(f_r),
            driven_frequency: (self.z1 != self.z2).then(|| f_r * self.z1 as f64 / self.z2 as f64),
            mesh_frequency: self.z1 as f64 * f_r,
            mesh_period: self.mesh_period(),
            default_coordinate: "delta".into(),
            drive_angle: Some("th_a".into()),
            poincare_period: self.excitation_period(),
            // mesh stiffness and transmission error, drive torque (w1), load torque (w2)
            excitation_periods: crate::facts::distinct_periods(&[self.mesh_period(), t1, 2.0 * PI / self.w2]),
            revolution_period: t1,
            revolution_word: "revolutions",
            max_spectrum_order: 3.0 * self.z1 as f64,
        }
    }
}

impl super::gear_model::GearModel for Torsional2 {
    fn facts(&self) -> crate::facts::ModelFacts {
        Torsional2::facts(self)
    }
    fn initial_state(&self) -> Result<Vec<f64>> {
        self.static_equilibrium().map(|x| x.to_vec())
    }
    fn mesh_period(&self) -> f64 {
        Torsional2::mesh_period(self)
    }
    fn excitation_period(&self) -> f64 {
        Torsional2::excitation_period(self)
    }
    fn revolution_period(&self) -> f64 {
        Torsional2::revolution_period(self)
    }
    fn operating_point(&self) -> Option<Result<super::OperatingPoint>> {
        Some(Torsional2::operating_point(self))
    }
}

#[cfg(test)]
mod series_tests {
    use super::*;
    use crate::models::mesh::StiffnessShape;
    use crate::models::torque_series::{Interpolation, SeriesSpec};

    #[test]
    fn a_sampled_harmonic_torque_changes_only_gear_as_acceleration_by_its_interpolation_error() {
        let mut p = Gear8Params::zhou2015();
        p.stiffness = StiffnessShape::Constant;
        let harmonic = Torsional2::from_gear8(&p).unwrap();
        let (w1, span, n) = (harmonic.w1, 2.0 * harmonic.revolution_period(), 101);
        let time: Vec<f64> = (0..n).map(|i| span * i as f64 / (n - 1) as f64).collect();
        let f = |t: f64| p.Tdm + p.Tdr * (w1 * t + p.phi_d).sin();
        let value = time.iter().map(|&t| f(t)).collect();
        let mut q = p.clone();
        (q.Tdm, q.Tdr) = (0.0, 0.0);
        q.drive_series = Some(SeriesSpec { time, value, interpolation: Interpolation::Cubic });
        let m = Torsional2::from_gear8(&q).unwrap();
        let x = harmonic.static_equilibrium().unwrap();
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        let mut worst: f64 = 0.0;
        for k in 0..=301 {
            let t = span * k as f64 / 301.0;
            let mode = harmonic.mode_at(t, &x);
            harmonic.rhs(t, &x, mode, &mut a);
            m.rhs(t, &x, mode, &mut b);
            assert_eq!((a[0], a[1], a[3]), (b[0], b[1], b[3]));
            let err = (b[2] - a[2]) * p.J1;
            worst = worst.max(err.abs());
            // the cubic spline's error, O(h^4): measured 2.7e-4 N m on 300 N m (h = 1/50 of a revolution)
            assert!((err - (m.drive_part(t) - f(t))).abs() < 1e-9 && err.abs() < 1e-3, "t = {t}: {err}");
        }
        eprintln!("cubic series of the harmonic torque: worst error {worst:e} N m");
        // a cubic series has no breaks; the span bounds the run
        assert_eq!(m.next_time_break(0.001), harmonic.next_time_break(0.001));
        assert_eq!(m.time_span(), (0.0, span));
    }
}
