//! Gear rattle: a loose (unloaded) gear in mesh with a driving gear whose
//! angle is prescribed with a speed ripple of order n (e.g. the firing order of
//! an engine). The worked example of docs/architecture.md, "Adding a model":
//! everything about the model is in this file.
//!
//! ```text
//! theta_d(t) = Omega t + phi_a sin(n Omega t)             (driving gear, prescribed)
//! delta      = rb (theta_d(t) - theta)                    (mesh deflection on the line of action)
//! J theta''  = rb F - c_d theta'                          (loose gear)
//! F          = k_m (delta - b) + c_m delta'   (delta >  b, drive-side contact)
//!              0                              (|delta| <= b, free flight)
//!              k_m (delta + b) + c_m delta'   (delta <= -b, back-side contact)
//! ```
//!
//! One backlash mesh of constant stiffness k_m (the force law and switching
//! functions `delta - b`, `delta + b` of [`super::mesh`], damping only in
//! contact) and a viscous drag torque `c_d theta'` on the loose gear. The mean
//! drag presses the loose gear against the drive side; the ripple makes it lose
//! contact and rattle once the driver's angular acceleration `phi_a (n Omega)^2`
//! exceeds roughly the drag deceleration `c_d Omega / J`.
//!
//! Omega = 2 pi speed_rpm / 60 is the driving gear's nominal speed (the
//! parameter `speed_rpm`, r/min, as for the other gear models).
//!
//! State: `[th, dth]` with `th = theta - Omega t` the loose gear's angle
//! relative to the nominal rotation (rad) and `dth = theta' - Omega` (rad/s),
//! as the other gear models count their angles; the absolute angle is never
//! stored, so `delta` keeps its digits over long runs.
//!
//! Start state ([`Rattle::start_state`]): in drive-side contact under the mean
//! drag (`delta = b + c_d Omega / (rb k_m)`, the static equilibrium without
//! ripple), moving with the driving gear (`delta' = 0`); centred in the
//! backlash (`delta = 0`) without drag.

use crate::trig;
use super::gear_model::GearModel;
use super::mesh::{self, MeshDamping};
use super::source::{FromParams, ParamSource};
use crate::error::{GearError, Result};
use crate::facts::{self, ModelFacts};
use crate::model::{Mode, Model};
use std::f64::consts::PI;

/// Names of the 2 state components.
pub const STATE_NAMES: [&str; 2] = ["th", "dth"];

/// Names of the observables returned by [`Model::observe`].
pub const OBSERVABLES: [&str; 3] = ["delta", "delta_dot", "mesh_force"];

/// Parameters of the rattle model (SI units; phases and angles in rad).
#[derive(Clone, Debug, PartialEq)]
pub struct RattleParams {
    /// Moment of inertia J of the loose gear (kg m^2, > 0).
    pub j: f64,
    /// Base radius rb of the loose gear (m, > 0).
    pub rb: f64,
    /// Mesh stiffness k_m (N/m, > 0).
    pub km: f64,
    /// Mesh damping c_m, in contact only (N s/m, >= 0).
    pub cm: f64,
    /// Half backlash b (m, >= 0).
    pub b: f64,
    /// Viscous drag coefficient c_d of the loose gear (N m s/rad, >= 0).
    pub c_d: f64,
    /// Nominal speed of the driving gear (r/min, > 0): Omega = 2 pi speed_rpm / 60.
    pub speed_rpm: f64,
    /// Amplitude phi_a of the driver's angle ripple (rad, >= 0).
    pub phi_a: f64,
    /// Order n of the ripple (>= 1).
    pub n: u32,
}

impl RattleParams {
    /// A loose gear of a manual gearbox at engine idle: J = 2e-4 kg m^2, rb = 30 mm,
    /// k_m = 1e8 N/m, c_m = 500 N s/m, b = 50 um, c_d = 1e-3 N m s/rad, 800 r/min
    /// (Omega = 83.8 rad/s), second order (four-cylinder engine), phi_a = 30 mrad
    /// (a speed ripple of +-48 r/min). It rattles: the contact is lost where the
    /// driver decelerates faster than the drag alone slows the loose gear,
    /// above phi_a = c_d Omega / (J (n Omega)^2) = 15 mrad.
    pub fn idle_rattle() -> Self {
        Self { j: 2e-4, rb: 0.03, km: 1e8, cm: 500.0, b: 5e-5, c_d: 1e-3, speed_rpm: 800.0, phi_a: 3e-2, n: 2 }
    }
}

impl FromParams for Rattle {
    /// Reads `J`, `rb`, `km`, `cm`, `b`, `c_d`, `speed_rpm`, `phi_a`, `n` (the field
    /// names of the Python record `RattleParams`) and validates them.
    fn from_params(src: &dyn ParamSource) -> Result<Self> {
        Rattle::new(RattleParams {
            j: src.real("J")?,
            rb: src.real("rb")?,
            km: src.real("km")?,
            cm: src.real("cm")?,
            b: src.real("b")?,
            c_d: src.real("c_d")?,
            speed_rpm: src.real("speed_rpm")?,
            phi_a: src.real("phi_a")?,
            n: src.count("n")?,
        })
    }
}

/// The rattle model, parameters checked once.
#[derive(Clone, Debug)]
pub struct Rattle {
    pub p: RattleParams,
    /// Nominal speed of the driving gear Omega (rad/s).
    pub omega: f64,
    /// Circular frequency of the ripple n Omega (rad/s).
    w: f64,
    /// 1 / J.
    inv_j: f64,
}

impl Rattle {
    /// Checks the parameters: an error names the field, its value and what is allowed.
    pub fn new(p: RattleParams) -> Result<Self> {
        let bad = |field: &str, value: f64, allowed: &str| {
            Err(GearError::InvalidParameter { field: field.into(), value: format!("{value}"), allowed: allowed.into() })
        };
        let positive = |v: f64| v > 0.0 && v.is_finite();
        let non_negative = |v: f64| v >= 0.0 && v.is_finite();
        if !positive(p.j) {
            return bad("J", p.j, "a finite moment of inertia > 0 kg m^2");
        }
        if !positive(p.rb) {
            return bad("rb", p.rb, "a finite base radius > 0 m");
        }
        if !positive(p.km) {
            return bad("km", p.km, "a finite mesh stiffness > 0 N/m");
        }
        if !non_negative(p.cm) {
            return bad("cm", p.cm, "a finite mesh damping >= 0 N s/m");
        }
        if !non_negative(p.b) {
            return bad("b", p.b, "a finite half backlash >= 0 m");
        }
        if !non_negative(p.c_d) {
            return bad("c_d", p.c_d, "a finite drag coefficient >= 0 N m s/rad");
        }
        if !positive(p.speed_rpm) {
            return bad("speed_rpm", p.speed_rpm, "a finite driver speed > 0 r/min");
        }
        if !non_negative(p.phi_a) {
            return bad("phi_a", p.phi_a, "a finite ripple amplitude >= 0 rad");
        }
        if p.n == 0 {
            return bad("n", 0.0, "a ripple order >= 1");
        }
        let omega = p.speed_rpm * PI / 30.0;
        Ok(Self { inv_j: 1.0 / p.j, omega, w: p.n as f64 * omega, p })
    }

    /// Angle of the driving gear relative to its nominal rotation and its rate:
    /// `(phi_a sin(n Omega t), phi_a n Omega cos(n Omega t))`.
    #[inline]
    pub fn driver(&self, t: f64) -> (f64, f64) {
        let (s, c) = trig::sin_cos(self.w * t);
        (self.p.phi_a * s, self.p.phi_a * self.w * c)
    }

    /// Mesh deflection and its rate `(delta, delta')` at a state.
    #[inline]
    pub fn delta(&self, t: f64, x: &[f64]) -> (f64, f64) {
        let (a, da) = self.driver(t);
        (self.p.rb * (a - x[0]), self.p.rb * (da - x[1]))
    }

    /// Mesh force F in a frozen contact state.
    #[inline]
    pub fn mesh_force(&self, t: f64, x: &[f64], mode: Mode) -> f64 {
        let (d, dd) = self.delta(t, x);
        mesh::mesh_force(mesh::contact(mode.signs, 0), d, dd, self.p.km, self.p.cm, self.p.b, MeshDamping::ContactOnly)
    }

    /// The static deflection under the mean drag, `b + c_d Omega / (rb k_m)`.
    pub fn static_delta(&self) -> f64 {
        mesh::static_delta(self.p.c_d * self.omega / self.p.rb, self.p.b, self.p.km)
    }

    /// The documented start state (module documentation).
    pub fn start_state(&self) -> [f64; 2] {
        let (a, da) = self.driver(0.0);
        [a - self.static_delta() / self.p.rb, da]
    }

    /// Period of the ripple 2 pi / (n Omega) (s): the Poincare period, and the
    /// period the step and sampling options count in ("mesh period").
    pub fn excitation_period(&self) -> f64 {
        2.0 * PI / self.w
    }

    /// Period of one revolution of the driving gear 2 pi / Omega (s).
    pub fn revolution_period(&self) -> f64 {
        2.0 * PI / self.omega
    }
}

impl Model for Rattle {
    fn dim(&self) -> usize {
        2
    }

    fn n_switch(&self) -> usize {
        2
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], mode: Mode, dx: &mut [f64]) {
        let f = self.mesh_force(t, x, mode);
        dx[0] = x[1];
        dx[1] = (self.p.rb * f - self.p.c_d * (self.omega + x[1])) * self.inv_j;
    }

    #[inline]
    fn jvp(&self, _t: f64, _x: &[f64], mode: Mode, v: &[f64], out: &mut [f64]) -> bool {
        // d delta = -rb d th, d delta' = -rb d dth
        let (kf, cf) = mesh::mesh_force_slopes(mesh::contact(mode.signs, 0), self.p.km, self.p.cm, MeshDamping::ContactOnly);
        let rb = self.p.rb;
        out[0] = v[1];
        out[1] = (-rb * rb * (kf * v[0] + cf * v[1]) - self.p.c_d * v[1]) * self.inv_j;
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

    fn switching_gradient(&self, t: f64, _x: &[f64], _i: usize, grad: &mut [f64]) -> f64 {
        grad[0] = -self.p.rb;
        grad[1] = 0.0;
        self.p.rb * self.driver(t).1
    }

    /// Both switching functions bound the backlash of the one mesh.
    fn contact_surface(&self, i: usize) -> usize {
        mesh::mesh_of_switch(i)
    }

    fn state_scale(&self, scale: &mut [f64]) {
        let l = mesh::length_scale(self.p.b, self.p.c_d * self.omega / self.p.rb, self.p.km);
        scale[0] = l / self.p.rb;
        scale[1] = scale[0] * self.w;
    }

    fn state_names(&self) -> Vec<String> {
        STATE_NAMES.iter().map(|s| s.to_string()).collect()
    }

    fn observable_names(&self) -> Vec<String> {
        OBSERVABLES.iter().map(|s| s.to_string()).collect()
    }

    fn observe(&self, t: f64, x: &[f64], out: &mut [f64]) {
        let mode = self.mode_at(t, x);
        (out[0], out[1]) = self.delta(t, x);
        out[2] = self.mesh_force(t, x, mode);
    }
}

impl GearModel for Rattle {
    /// The facts of this model: time in s, rotation frequency Omega / 2 pi,
    /// Poincare period 2 pi / (n Omega), default coordinate delta. The mesh
    /// stiffness is constant, so the only excitation, the ripple, stands for
    /// the mesh frequency (n Omega / 2 pi) of the step and sampling options.
    fn facts(&self) -> ModelFacts {
        let t = self.excitation_period();
        let unit = |name: &str| match name {
            "th" => "rad",
            "dth" => "rad/s",
            "delta" => "m",
            "delta_dot" => "m/s",
            "mesh_force" => "N",
            _ => "",
        };
        ModelFacts {
            display_name: "gear rattle (loose gear)",
            states: facts::quantities(&STATE_NAMES, unit),
            observables: facts::quantities(&OBSERVABLES, unit),
            time_unit: "s",
            rotation_frequency: Some(self.p.speed_rpm / 60.0),
            driven_frequency: None,
            mesh_frequency: 1.0 / t,
            mesh_period: t,
            default_coordinate: "delta".into(),
            // the driver is kinematic and the loose gear is held by the mesh: no drift to check
            drive_angle: None,
            poincare_period: t,
            excitation_periods: vec![t],
            revolution_period: self.revolution_period(),
            revolution_word: "revolutions",
            // three ripple orders, as the gear models keep three mesh orders
            max_spectrum_order: 3.0 * self.p.n as f64,
        }
    }

    fn initial_state(&self) -> Result<Vec<f64>> {
        Ok(self.start_state().to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::dop853::{self, Dop853Options};
    use crate::integrate::{Recorder, Tee};
    use crate::models::mesh::ContactCounter;
    use crate::models::AnyModel;

    /// Runs DOP853 (rtol 1e-10, events on) from `x0` at t = 0 to `t_end`,
    /// recording at `t_eval`; returns the record and the contact events.
    fn run(m: &Rattle, x0: &[f64], t_end: f64, t_eval: Vec<f64>) -> (Recorder, ContactCounter) {
        let mut x = x0.to_vec();
        let opts = Dop853Options { t_eval, ..Dop853Options::new(m, 1e-10) };
        let mut rec = Recorder::new(2);
        let mut contacts = ContactCounter::new(1);
        dop853::integrate(m, 0.0, &mut x, t_end, &opts, &mut Tee(&mut rec, &mut contacts)).unwrap();
        (rec, contacts)
    }

    #[test]
    fn permanent_contact_is_the_closed_form_harmonic_response() {
        // Strong drag, small ripple: the drive side stays in contact and the
        // motion is linear. In delta = rb (theta_d - theta) (derived here, not
        // in the model's coordinates):
        //   m_e delta'' + c_e delta' + k_m (delta - b) = c_d Omega / rb + (J / rb) a'' + (c_d / rb) a',
        //   m_e = J / rb^2, c_e = c_m + c_d / rb^2, a = phi_a sin(w t), w = n Omega,
        // whose steady state is delta = b + c_d Omega / (rb k_m) + Re(D e^{iwt}),
        //   D = phi_a (c_d w / rb + i J w^2 / rb) / (k_m - m_e w^2 + i w c_e).
        // a soft mesh excited at 0.6 of its contact frequency (w_n = 2122 rad/s), so
        // that inertia and damping shape the response, not only the static deflection
        let p = RattleParams { km: 1e6, cm: 100.0, c_d: 2e-2, speed_rpm: 1500.0, n: 8, phi_a: 1e-3, ..RattleParams::idle_rattle() };
        let m = Rattle::new(p.clone()).unwrap();
        let omega = p.speed_rpm * PI / 30.0;
        let w = p.n as f64 * omega;
        let me = p.j / (p.rb * p.rb);
        let ce = p.cm + p.c_d / (p.rb * p.rb);
        let (nr, ni) = (p.phi_a * p.c_d * w / p.rb, p.phi_a * p.j * w * w / p.rb);
        let (dr, di) = (p.km - me * w * w, w * ce);
        let den = dr * dr + di * di;
        let (ar, ai) = ((nr * dr + ni * di) / den, (ni * dr - nr * di) / den);
        let mean = p.b + p.c_d * omega / (p.rb * p.km);
        // the start transient decays as exp(-c_e t / (2 m_e)): by e^-40 in 32 periods
        let period = m.excitation_period();
        assert!(ce / (2.0 * me) * 32.0 * period > 40.0);
        let t_eval: Vec<f64> = (0..=64).map(|i| period * (32.0 + i as f64 / 64.0)).collect();
        let (rec, contacts) = run(&m, &m.start_state(), 33.0 * period, t_eval);
        assert_eq!(contacts.total(), Default::default(), "contact was lost");
        let amp = (ar * ar + ai * ai).sqrt();
        // dynamic: the static response to the inertia forcing alone would be 0.65 |D|
        assert!((nr * nr + ni * ni).sqrt() / p.km < 0.7 * amp, "|D| = {amp}");
        let mut err: f64 = 0.0;
        for (i, &t) in rec.t.iter().enumerate().skip(1) {
            let (s, c) = (w * t).sin_cos();
            let exact = mean + ar * c - ai * s;
            let (d, _) = m.delta(t, &rec.x[2 * i..2 * i + 2]);
            err = err.max((d - exact).abs());
        }
        // measured 6.5e-9 |D| at rtol 1e-10 (4.3e-11 |D| at rtol 1e-12: the integration error)
        assert!(err < 2e-8 * amp, "max error {err:e} of |D| = {amp:e}");
    }

    #[test]
    fn in_free_flight_the_loose_gear_keeps_its_speed_exactly() {
        // No drag, ripple inside the backlash (rb phi_a = b / 2), start centred
        // and slightly faster than nominal: no contact ever, theta' constant.
        let mut p = RattleParams { c_d: 0.0, ..RattleParams::idle_rattle() };
        p.phi_a = 0.5 * p.b / p.rb;
        let m = Rattle::new(p.clone()).unwrap();
        let period = m.excitation_period();
        let t_end = 20.0 * period;
        let dth0 = 0.2 * p.b / p.rb / t_end; // drifts by 0.2 b over the run
        let x0 = [0.0, dth0];
        let t_eval: Vec<f64> = (1..=200).map(|i| t_end * i as f64 / 200.0).collect();
        let (rec, contacts) = run(&m, &x0, t_end, t_eval);
        assert_eq!(contacts.total(), Default::default());
        assert_eq!(rec.len(), 201);
        let mut err: f64 = 0.0;
        for (i, &t) in rec.t.iter().enumerate() {
            assert_eq!(rec.x[2 * i + 1], dth0, "speed changed at t = {t}");
            err = err.max((rec.x[2 * i] - dth0 * t).abs());
        }
        // th = dth0 t (a straight line, exact up to round-off): measured 6.0e-19 rad,
        // 1.8e-15 of the 3.3e-4 rad it moves
        assert!(err <= 1e-17, "th off its straight line by {err:e} rad");
    }

    #[test]
    fn a_large_ripple_makes_the_loose_gear_rattle() {
        // the driver's inertia torque J phi_a w^2 = 0.17 N m exceeds the drag c_d Omega = 0.084 N m
        let m = Rattle::new(RattleParams { phi_a: 3e-2, ..RattleParams::idle_rattle() }).unwrap();
        let (_, contacts) = run(&m, &m.start_state(), 4.0 * m.excitation_period(), Vec::new());
        let c = contacts.total();
        // measured 52 losses, 52 impacts (6 on the back side) in 4 periods
        assert!(c.contact_losses >= 8 && c.impacts >= 8, "{c:?}");
        // ten times less ripple: in contact throughout
        let m = Rattle::new(RattleParams { phi_a: 3e-3, ..RattleParams::idle_rattle() }).unwrap();
        let (_, contacts) = run(&m, &m.start_state(), 4.0 * m.excitation_period(), Vec::new());
        assert_eq!(contacts.total(), Default::default());
    }

    #[test]
    fn the_start_state_is_the_static_contact_without_ripple() {
        let m = Rattle::new(RattleParams { phi_a: 0.0, ..RattleParams::idle_rattle() }).unwrap();
        let x = m.start_state();
        let mode = m.mode_at(0.3, &x);
        assert_eq!(mesh::contact(mode.signs, 0), 1);
        let mut dx = [0.0; 2];
        m.rhs(0.3, &x, mode, &mut dx);
        // J theta'' = rb F - c_d Omega balances to round-off of the drag torque (0.084 N m)
        assert!(dx[1].abs() * m.p.j < 1e-14, "{dx:?}");
        let no_drag = Rattle::new(RattleParams { c_d: 0.0, ..RattleParams::idle_rattle() }).unwrap();
        assert_eq!(no_drag.delta(0.0, &no_drag.start_state()), (0.0, 0.0));
    }

    #[test]
    fn the_tangent_product_is_the_derivative_of_the_rhs_in_every_mode() {
        let m = Rattle::new(RattleParams::idle_rattle()).unwrap();
        let t = 0.0123;
        let x = [1e-3, 0.4];
        let v = [2e-4, -0.3];
        for contact in [-1i8, 0, 1] {
            let mode = Mode { signs: mesh::signs_of_contact(0, contact), phase: 0 };
            let mut jv = [0.0; 2];
            assert!(m.jvp(t, &x, mode, &v, &mut jv));
            let (mut fp, mut fm) = ([0.0; 2], [0.0; 2]);
            let h = 1e-3;
            m.rhs(t, &[x[0] + h * v[0], x[1] + h * v[1]], mode, &mut fp);
            m.rhs(t, &[x[0] - h * v[0], x[1] - h * v[1]], mode, &mut fm);
            for i in 0..2 {
                let fd = (fp[i] - fm[i]) / (2.0 * h); // exact for a linear law, up to round-off
                assert!((jv[i] - fd).abs() <= 1e-9 * (jv[i].abs() + 1.0), "contact {contact}, {i}: {} vs {fd}", jv[i]);
            }
        }
        // the switching gradient agrees with central differences of g
        let mut grad = [0.0; 2];
        let gt = m.switching_gradient(t, &x, 0, &mut grad);
        let (mut gp, mut gm) = ([0.0; 2], [0.0; 2]);
        let h = 1e-7;
        m.switching(t + h, &x, &mut gp);
        m.switching(t - h, &x, &mut gm);
        assert!((gt - (gp[0] - gm[0]) / (2.0 * h)).abs() < 1e-6 * gt.abs());
        assert_eq!(grad, [-m.p.rb, 0.0]);
    }

    #[test]
    fn bad_parameters_are_named() {
        let base = RattleParams::idle_rattle();
        let cases = [
            (RattleParams { j: 0.0, ..base.clone() }, "'J' = 0"),
            (RattleParams { rb: -1.0, ..base.clone() }, "'rb' = -1"),
            (RattleParams { km: f64::NAN, ..base.clone() }, "'km' = NaN"),
            (RattleParams { cm: -1.0, ..base.clone() }, "'cm'"),
            (RattleParams { b: -1e-5, ..base.clone() }, "'b'"),
            (RattleParams { c_d: f64::INFINITY, ..base.clone() }, "'c_d' = inf"),
            (RattleParams { speed_rpm: 0.0, ..base.clone() }, "'speed_rpm' = 0"),
            (RattleParams { phi_a: -0.1, ..base.clone() }, "'phi_a'"),
            (RattleParams { n: 0, ..base.clone() }, "'n' = 0: a ripple order >= 1"),
        ];
        for (p, expect) in cases {
            let e = Rattle::new(p).unwrap_err().to_string();
            assert!(e.contains(expect), "{e}");
        }
        assert!(Rattle::new(base).is_ok());
    }

    #[test]
    fn facts_and_dispatch() {
        let m = Rattle::new(RattleParams::idle_rattle()).unwrap();
        let f = m.facts();
        let omega = 800.0 * PI / 30.0;
        assert_eq!((f.time_unit, f.default_coordinate.as_str(), f.drive_angle.as_deref()), ("s", "delta", None));
        assert!((f.rotation_frequency.unwrap() - 800.0 / 60.0).abs() < 1e-12);
        assert!((f.poincare_period - 2.0 * PI / (2.0 * omega)).abs() < 1e-15);
        assert!((f.revolution_period - 60.0 / 800.0).abs() < 1e-15);
        let any = AnyModel::from(m.clone());
        crate::facts::tests::check_facts(&any);
        crate::models::any::tests::check_dispatch(&any, &m);
    }
}
