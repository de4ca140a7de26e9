//! Run-up and run-down of a train: the reference body's speed prescribed by a
//! [`SpeedProfile`] (a speed-controlled drive), docs/analysis.md, "Run-up and
//! run-down".
//!
//! The reference body becomes kinematic: its angle is `theta(t) + th_ref(0)`,
//! `theta` the integral of the profile's speed, and its own equation is
//! replaced by that motion (the torque the drive supplies is whatever keeps
//! it). Every other body's rotation is measured, as without a run-up, from its
//! nominal rotation, now `ratio_i theta(t)` instead of `w_i t`: the state stays
//! the deviation from the rigid rotation of the train, which picks up the
//! inertial load `-M n alpha(t)` of the rigid acceleration (`n` the rigid
//! rotation, `Train::neutral`; `alpha` the profile's acceleration).
//!
//! The excitations follow the angle, not the time: every mesh stiffness,
//! transmission error, eccentric mass and fluctuating torque is evaluated at
//! the excitation time `tau(t) = theta(t) / w_ref` (so that `w_m tau = z ratio
//! theta(t)`, the mesh phase of the actual rotation) and its rates are scaled
//! by `tau' = w(t) / w_ref`. The stiffness switches, uniform in `tau`, are
//! mapped back to the time axis by the profile's inverse
//! ([`SpeedProfile::time_at_angle`]) and handed to the integrator as its time
//! breaks, with the profile's own two breaks (its acceleration jumps at the
//! start and the end of the ramp, the piece held in bit [`RUNUP_BIT`] of the
//! mode's time phase): the events stay exact.
//!
//! A train without a run-up evaluates every term exactly as before (`tau = t`,
//! `tau' = 1`, no inertial load: the same floating-point operations).

use super::assembly::Train;
use super::clock::Clock;
pub use super::clock::{Runup, RUNUP_BIT};
use super::record::MAX_MESHES;
use crate::error::{GearError, Result};
use crate::model::Mode;
use crate::models::drive::SpeedProfile;

impl Train {
    /// This train with its reference speed following `profile` (see the module
    /// documentation). Refused for a train whose excitations cannot follow a
    /// varying speed: carrier-rotation terms (written at the nominal carrier
    /// speed) or 32 meshes (no bit left for the profile's piece).
    pub fn with_runup(mut self, profile: SpeedProfile) -> Result<Self> {
        if let Some(p) = self.record.planetaries.iter().find(|p| p.carrier_rotation) {
            return Err(GearError::InvalidParameter {
                field: format!("planetary '{}'.carrier_rotation", p.name),
                value: "true".into(),
                allowed: "false for a run-up (the carrier-rotation terms are written at the constant nominal carrier speed)".into(),
            });
        }
        if let Some(k) = &self.kinematic {
            let i = self.elements.torques.iter().position(|t| t.th == k.th && t.prescribed().is_some()).unwrap_or(0);
            return Err(GearError::InvalidParameter {
                field: format!("torque[{i}].law"),
                value: "'speed'".into(),
                allowed: "a torque law other than 'speed' for a run-up (the run-up's profile prescribes the reference speed; a second prescribed speed would overconstrain the rigid rotation)".into(),
            });
        }
        if self.mesh_count() >= MAX_MESHES {
            return Err(GearError::InvalidParameter {
                field: "mesh".into(),
                value: format!("{} meshes", self.mesh_count()),
                allowed: format!("at most {} meshes for a run-up (one bit of the time phase holds the profile's piece)", MAX_MESHES - 1),
            });
        }
        // a bearing's speed table must hold the supported body's speeds over the whole run-up
        for b in &self.elements.bearings {
            b.check_runup(profile.w0, profile.w1, self.w_ref)?;
        }
        // a reference at a beam node: its shaft's block solves the other DOFs with its rotation held
        // (the rigid acceleration's load through the held DOF's coupling, `beam.rs`, `Held`)
        if self.record.beam_of(self.record.reference_body).is_some() {
            let th = self.ref_th;
            let b = self.elements.beams.iter_mut().find(|b| (b.offset..b.offset + b.nb).contains(&th)).expect("a beam node's rotation is in its shaft's block");
            b.hold(th - b.offset, None)?;
        }
        let body = (self.record.reference_body < self.elements.bodies.len()).then_some(self.record.reference_body);
        self.runup = Some(Runup { profile, inv_w: 1.0 / self.w_ref, body });
        Ok(self)
    }

    /// The run-up of this train, if it has one.
    pub fn runup(&self) -> Option<&Runup> {
        self.runup.as_ref()
    }

    /// The excitation clock at `t` in `mode` (its profile piece), or in the piece of `t`
    /// itself (None). Without a run-up `(t, 1, 0)` exactly.
    #[inline(always)]
    pub(super) fn clock(&self, t: f64, mode: Option<Mode>) -> Clock {
        match &self.runup {
            None => Clock { tau: t, rate: 1.0, alpha: 0.0 },
            Some(r) => {
                let (theta, w) = r.profile.angle_speed(t);
                let ramp = match mode {
                    Some(m) => m.phase & RUNUP_BIT != 0,
                    None => r.profile.on_ramp(t),
                };
                let alpha = if ramp { r.profile.ramp_acceleration() } else { 0.0 };
                Clock { tau: theta * r.inv_w, rate: w * r.inv_w, alpha }
            }
        }
    }

    /// The body whose rotation is kinematic (the run-up's reference body; `usize::MAX`: none).
    #[inline(always)]
    pub(super) fn kinematic_body(&self) -> usize {
        self.runup.as_ref().and_then(|r| r.body).unwrap_or(usize::MAX)
    }

    /// The run-up's piece of the time phase at `t` (0 without a run-up).
    #[inline(always)]
    pub(super) fn runup_phase(&self, t: f64) -> u32 {
        match &self.runup {
            Some(r) if r.profile.on_ramp(t) => RUNUP_BIT,
            _ => 0,
        }
    }

    /// The first time break after `t` of a run-up train: the stiffness switches,
    /// uniform in the excitation time, mapped to `t` through the profile's inverse,
    /// and the profile's own breaks.
    pub(super) fn runup_next_break(&self, r: &Runup, t: f64) -> f64 {
        let tau = r.profile.angle_speed(t).0 * r.inv_w;
        let tau_b = self.next_excitation_break(tau);
        let tb = if tau_b.is_finite() { r.profile.time_at_angle(tau_b * self.w_ref) } else { f64::INFINITY };
        let tol = 1e-12 * self.mesh_period() + 4.0 * f64::EPSILON * t.abs();
        tb.min(r.profile.next_break(t, tol))
    }

    /// The inertial load of the rigid acceleration and the kinematic reference:
    /// `acc -= n alpha` along the rigid rotation, the reference's own acceleration 0.
    #[inline(always)]
    pub(super) fn runup_accelerations(&self, alpha: f64, acc: &mut [f64]) {
        if alpha != 0.0 {
            for &(i, r) in &self.neutral {
                acc[i] -= r * alpha;
            }
        }
        acc[self.ref_th] = 0.0;
    }

    /// The start state of a run-up from the state `x` (the static equilibrium):
    /// every rate of deviation 0 (the train turns rigidly at the start speed),
    /// the reference's angle as given.
    pub fn runup_start(&self, x: &[f64]) -> Vec<f64> {
        let mut out = x.to_vec();
        out[self.n..].iter_mut().for_each(|v| *v = 0.0);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::record::*;
    use super::super::tests::seed_record;
    use super::*;
    use crate::integrate::NoObserver;
    use crate::model::Model;
    use crate::models::drive::ProfileShape;
    use crate::models::{Gear8Params, MeshDamping, StiffnessShape};
    use crate::solve::{propagate, Solver};
    use std::f64::consts::PI;

    const Z1: u32 = 20;
    const Z2: u32 = 40;
    const RB1: f64 = 0.05;
    const RB2: f64 = 0.1;
    const J2: f64 = 0.1;
    const KM: f64 = 2e8;
    const CM: f64 = 600.0;
    const ER: f64 = 2e-6;
    const T1: f64 = 50.0; // N m on the pinion; the load balances it

    /// A torsional pair (pinion 20 teeth, the reference; wheel 40) without backlash,
    /// a harmonic transmission error, the stiffness `shape`.
    fn pair(shape: StiffnessShape) -> TrainRecord {
        let mut r = seed_record(&Gear8Params::zhou2015());
        let mut a = r.bodies[1].clone();
        (a.name, a.lateral, a.j, a.base_radius, a.teeth, a.rho) = ("pinion".into(), false, 0.01, RB1, Z1, 0.0);
        let mut b = r.bodies[2].clone();
        (b.name, b.lateral, b.j, b.base_radius, b.teeth, b.rho) = ("wheel".into(), false, J2, RB2, Z2, 0.0);
        let mut m = r.meshes[0].clone();
        (m.gear_a, m.gear_b, m.km, m.cm, m.b, m.stiffness) = (0, 1, KM, CM, 0.0, shape);
        (m.em, m.er, m.phi_m, m.phi_k, m.damping) = (0.0, ER, 0.0, 0.0, MeshDamping::Always);
        let (mut ta, mut tb) = (r.torques[0].clone(), r.torques[1].clone());
        (ta.body, ta.of, ta.mean, ta.amplitude) = (0, 0, T1, 0.0);
        (tb.body, tb.of, tb.mean, tb.amplitude) = (1, 1, -T1 * RB2 / RB1, 0.0);
        r.bodies = vec![a, b];
        r.bearings.clear();
        r.shafts.clear();
        r.meshes = vec![m];
        r.torques = vec![ta, tb];
        (r.reference_body, r.speed_rpm, r.g) = (0, 3000.0, 0.0);
        r
    }

    /// The stiffness of the rectangular wave at the mesh angle `z1 theta` (its double zone first).
    fn rect(phase: f64, eps: f64, kd_ks: f64) -> f64 {
        let ks = KM / ((eps - 1.0) * kd_ks + (2.0 - eps));
        if (phase / (2.0 * PI)).rem_euclid(1.0) < eps - 1.0 { kd_ks * ks } else { ks }
    }

    /// The dynamic transmission error y = delta of the pair with the pinion's speed prescribed,
    /// from its own equation (independent of the assembly): with m2 = J2 / rb2^2,
    /// `m2 y'' + cm y' + k(t) y = T1 / rb1 + m2 rb1 alpha - m2 e''(t)`,
    /// `e = er sin(z1 theta(t))`, by RK4 on a grid that lands on every stiffness switch
    /// (found by bisection on the angle). Returns y at each time of `at`.
    fn reference(p: &SpeedProfile, k: &dyn Fn(f64) -> f64, switches: Option<f64>, at: &[f64]) -> Vec<f64> {
        let m2 = J2 / (RB2 * RB2);
        let z = Z1 as f64;
        let (th0, w0) = p.angle_speed(0.0);
        let _ = th0;
        let alpha = |t: f64| if p.on_ramp(t) { p.ramp_acceleration() } else { 0.0 };
        let edd = |t: f64| {
            let (th, w) = p.angle_speed(t);
            let (s, c) = (z * th).sin_cos();
            -ER * s * z * z * w * w + ER * c * z * alpha(t)
        };
        let ed = |t: f64| {
            let (th, w) = p.angle_speed(t);
            ER * (z * th).cos() * z * w
        };
        // the stiffness of the piece of the step's midpoint (the step never crosses a switch)
        let f = |t: f64, tm: f64, y: f64, v: f64| (T1 / RB1 + m2 * RB1 * alpha(tm) - m2 * edd(t) - CM * v - k(p.angle_speed(tm).0 * z) * y) / m2;
        // the grid: the switches where the mesh angle z1 theta crosses a multiple of 2 pi or (eps - 1) 2 pi
        let tend = *at.last().unwrap();
        let mut marks = vec![p.duration.min(tend)];
        if let Some(e1) = switches {
            let top = p.angle_speed(tend).0 * z / (2.0 * PI);
            let mut n = 0.0;
            while n <= top + 1.0 {
                for frac in [0.0, e1] {
                    let target = (n + frac) * 2.0 * PI / z;
                    let (mut lo, mut hi) = (0.0, tend);
                    if p.angle_speed(hi).0 < target || target <= 0.0 {
                        continue;
                    }
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if p.angle_speed(mid).0 < target { lo = mid } else { hi = mid }
                    }
                    marks.push(hi);
                }
                n += 1.0;
            }
        }
        marks.extend_from_slice(at);
        marks.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let (mut t, mut y, mut v) = (0.0, T1 / (RB1 * KM), -ed(0.0));
        let _ = w0;
        let mut out = Vec::new();
        let h: f64 = 2e-7;
        let mut ia = 0;
        for &mk in &marks {
            while t < mk {
                let dt = h.min(mk - t);
                let tm = t + 0.5 * dt;
                let (k1y, k1v) = (v, f(t, tm, y, v));
                let (k2y, k2v) = (v + 0.5 * dt * k1v, f(tm, tm, y + 0.5 * dt * k1y, v + 0.5 * dt * k1v));
                let (k3y, k3v) = (v + 0.5 * dt * k2v, f(tm, tm, y + 0.5 * dt * k2y, v + 0.5 * dt * k2v));
                let (k4y, k4v) = (v + dt * k3v, f(t + dt, tm, y + dt * k3y, v + dt * k3v));
                y += dt / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
                v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
                t = if mk - t <= h { mk } else { t + dt };
            }
            while ia < at.len() && at[ia] <= t {
                out.push(y);
                ia += 1;
            }
        }
        out
    }

    /// delta of mesh 0 from the assembled train's run-up at the times `at`.
    fn run(train: &Train, at: &[f64]) -> Vec<f64> {
        let mut x = train.runup_start(&train.static_equilibrium().unwrap());
        let solver = Solver::dop853(train, 1e-11);
        let mut t = 0.0;
        let mut obs = vec![0.0; train.observable_names().len()];
        at.iter()
            .map(|&te| {
                propagate(train, t, &mut x, te, &solver, &mut NoObserver).unwrap();
                t = te;
                train.observe(t, &x, &mut obs);
                obs[0]
            })
            .collect()
    }

    #[test]
    fn a_run_up_pair_follows_its_own_equation_through_resonance() {
        // the wheel on the mesh spring: 712 Hz; the mesh frequency sweeps 318 -> 955 Hz in 0.3 s, then holds
        let p = SpeedProfile::new(ProfileShape::Linear, 100.0, 300.0, 0.3).unwrap();
        let at: Vec<f64> = (1..=14).map(|i| 0.025 * i as f64).collect();
        for (shape, switches) in [
            (StiffnessShape::Constant, None),
            (StiffnessShape::Rectangular { eps: 1.6, kd_ks: 1.4 }, Some(0.6)),
        ] {
            let k: Box<dyn Fn(f64) -> f64> = match shape {
                StiffnessShape::Constant => Box::new(|_| KM),
                _ => Box::new(|ph| rect(ph, 1.6, 1.4)),
            };
            let train = Train::new(pair(shape.clone())).unwrap().with_runup(p).unwrap();
            let got = run(&train, &at);
            let want = reference(&p, &*k, switches, &at);
            let scale = want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let err = got.iter().zip(&want).fold(0.0f64, |a, (g, w)| a.max((g - w).abs()));
            eprintln!("{shape:?}: largest difference {:.2e} of the largest deflection {scale:.3e} m", err / scale);
            // measured: 2.1e-9 (constant), 1.4e-9 (rectangular) of the largest deflection
            assert!(err < 1e-8 * scale, "{shape:?}: largest difference {err:.3e} of {scale:.3e}: {got:?} vs {want:?}");
            // the resonance was crossed: the deflection swings well beyond the static one
            assert!(scale > 1.5 * T1 / (RB1 * KM), "{scale}");
        }
    }

    #[test]
    fn the_stiffness_switches_follow_the_prescribed_angle() {
        let p = SpeedProfile::new(ProfileShape::Linear, 300.0, 40.0, 0.2).unwrap();
        let train = Train::new(pair(StiffnessShape::Rectangular { eps: 1.6, kd_ks: 1.4 })).unwrap().with_runup(p).unwrap();
        let (mut t, mut count, mut ramp_breaks, mut worst) = (-1e-3, 0usize, 0, 0.0f64);
        let tend = 0.3;
        loop {
            let tb = train.next_time_break(t);
            if tb > tend {
                break;
            }
            assert!(tb > t, "{tb} after {t}");
            if tb == 0.0 || tb == 0.2 {
                ramp_breaks += 1;
            } else {
                // the mesh angle z1 theta(tb) is on a switch: a whole mesh period or (eps - 1) of one
                let frac = (p.angle_speed(tb).0 * Z1 as f64 / (2.0 * PI)).rem_euclid(1.0);
                let off = [0.0, 0.6, 1.0].iter().fold(1.0f64, |a, s| a.min((frac - s).abs()));
                worst = worst.max(off);
                // measured: 2.8e-14 of a mesh period at most
                assert!(off < 2e-13, "break {count} at {tb}: mesh phase {frac}");
                count += 1;
                // the piece read just after the break is the one that starts there
                let piece = train.time_phase(tb + 1e-9) & 1;
                assert_eq!(piece, u32::from((frac - 0.6).abs() < 1e-6), "break {count} at {tb}");
            }
            assert_eq!(train.time_phase(tb + 1e-9) & RUNUP_BIT != 0, p.on_ramp(tb + 1e-9));
            t = tb;
        }
        eprintln!("{count} switches, mesh phase off a switch by at most {worst:.2e} mesh periods");
        // every switch counted once: two per mesh period of the angle turned
        let periods = (p.angle_speed(tend).0 - p.angle_speed(-1e-3).0) * Z1 as f64 / (2.0 * PI);
        assert!((count as f64 - 2.0 * periods).abs() <= 2.0, "{count} switches over {periods} mesh periods");
        assert_eq!(ramp_breaks, 2);
    }

    #[test]
    fn the_run_up_right_hand_side_is_the_plain_one_at_the_excitation_time_with_the_inertial_load() {
        let shape = StiffnessShape::Harmonic { amplitude: 0.3 };
        let plain = Train::new(pair(shape.clone())).unwrap();
        let p = SpeedProfile::new(ProfileShape::Linear, 200.0, 400.0, 1.0).unwrap();
        let run = Train::new(pair(shape)).unwrap().with_runup(p).unwrap();
        // where the profile passes the nominal speed the excitation time runs at rate 1
        let t = (plain.w_ref - 200.0) / p.ramp_acceleration();
        let tau = p.angle_speed(t).0 / plain.w_ref;
        let x = [1e-4, -2e-5, 0.0, 0.3];
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        run.rhs_plain(t, &x, &mut a);
        plain.rhs_plain(tau, &x, &mut b);
        assert_eq!(&a[..2], &b[..2]);
        // the kinematic pinion: no acceleration of its deviation; the wheel carries the
        // inertial load of the rigid acceleration, ratio z1/z2 times alpha
        assert_eq!(a[2], 0.0);
        assert!(b[2] != 0.0);
        let want = b[3] - Z1 as f64 / Z2 as f64 * p.ramp_acceleration();
        eprintln!("wheel acceleration against the plain one with the inertial load: {:.2e}", (a[3] - want).abs() / want.abs());
        // measured: 0 (the rate is 1 to round-off there)
        assert!((a[3] - want).abs() < 1e-14 * want.abs(), "{} vs {want}", a[3]);
        let mut j = [0.0; 4];
        assert!(!run.jvp(t, &x, run.mode_at(t, &x), &x, &mut j));
        assert!(plain.runup().is_none());
    }
}
