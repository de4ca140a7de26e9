//! The catalogue of geardyn's models: [`AnyModel`], a model chosen at run
//! time, dispatched statically (one `match` per call, inlined; no virtual calls
//! in the hot loops). It is the top of the core: it names every model (the gear
//! train included) and no other file of the core uses it outside tests (the
//! bindings do; the analyses take [`Model`] or [`GearModel`], `models/gear_model.rs`).
//!
//! Adding a model: implement [`Model`] and [`GearModel`] in its own file and
//! list it once in `catalogue!` below (docs/architecture.md, "Adding a model").

use super::drive::OperatingPoint;
use super::gear_model::GearModel;
use super::mesh::ContactCounter;
use super::{Gear8, Rattle, Sdof, Torsional2};
use crate::error::Result;
use crate::facts::ModelFacts;
use crate::model::{Mode, Model};
use crate::train::Train;

/// Lists the models once: the enum [`AnyModel`], its `From` conversions and
/// the `delegate!` dispatch macro are generated from the list. (`$d` is a
/// literal `$` for the inner macro.)
macro_rules! catalogue {
    ($d:tt $($variant:ident($ty:ident)),+ $(,)?) => {
        /// One of the models of geardyn.
        #[derive(Clone, Debug)]
        pub enum AnyModel {
            $($variant($ty)),+
        }

        $(impl From<$ty> for AnyModel {
            fn from(m: $ty) -> Self {
                AnyModel::$variant(m)
            }
        })+

        macro_rules! delegate {
            ($d self_:ident, $d m:ident => $d e:expr) => {
                match $d self_ {
                    $(AnyModel::$variant($d m) => $d e),+
                }
            };
        }
    };
}

catalogue! { $
    Gear8(Gear8),
    Torsional2(Torsional2),
    Sdof(Sdof),
    Rattle(Rattle),
    Train(Train),
}

impl AnyModel {
    /// Number of backlash meshes.
    pub fn meshes(&self) -> usize {
        delegate!(self, m => m.meshes())
    }
    /// A counter of contact losses and impacts per mesh (and per rolling bearing), to observe a run with.
    pub fn contact_counter(&self) -> ContactCounter {
        delegate!(self, m => GearModel::contact_counter(m))
    }
    /// Mesh period (s; dimensionless for the SDOF model).
    pub fn mesh_period(&self) -> f64 {
        delegate!(self, m => GearModel::mesh_period(m))
    }
    /// Common period of all excitations (the stroboscopic Poincare period).
    pub fn excitation_period(&self) -> f64 {
        delegate!(self, m => GearModel::excitation_period(m))
    }
    /// Revolution period of the driving gear (the excitation period for the SDOF model).
    pub fn revolution_period(&self) -> f64 {
        delegate!(self, m => GearModel::revolution_period(m))
    }
    /// The operating point of the drive and load laws (None for a model without
    /// them, e.g. the SDOF model, whose dimensionless time has no speed).
    pub fn operating_point(&self) -> Option<Result<OperatingPoint>> {
        delegate!(self, m => GearModel::operating_point(m))
    }
    /// The documented start state: static equilibrium (gear models) or rest at 0 (SDOF).
    pub fn static_equilibrium(&self) -> Result<Vec<f64>> {
        delegate!(self, m => m.initial_state())
    }
    /// The facts of the wrapped model (see [`crate::facts`]).
    pub fn facts(&self) -> ModelFacts {
        delegate!(self, m => GearModel::facts(m))
    }
}

impl GearModel for AnyModel {
    fn facts(&self) -> ModelFacts {
        delegate!(self, m => GearModel::facts(m))
    }
    fn initial_state(&self) -> Result<Vec<f64>> {
        delegate!(self, m => m.initial_state())
    }
    fn mesh_period(&self) -> f64 {
        delegate!(self, m => GearModel::mesh_period(m))
    }
    fn excitation_period(&self) -> f64 {
        delegate!(self, m => GearModel::excitation_period(m))
    }
    fn revolution_period(&self) -> f64 {
        delegate!(self, m => GearModel::revolution_period(m))
    }
    fn operating_point(&self) -> Option<Result<OperatingPoint>> {
        delegate!(self, m => GearModel::operating_point(m))
    }
    fn meshes(&self) -> usize {
        delegate!(self, m => GearModel::meshes(m))
    }
    fn contact_counter(&self) -> ContactCounter {
        delegate!(self, m => GearModel::contact_counter(m))
    }
}

impl Model for AnyModel {
    #[inline]
    fn dim(&self) -> usize {
        delegate!(self, m => m.dim())
    }
    #[inline]
    fn n_switch(&self) -> usize {
        delegate!(self, m => m.n_switch())
    }
    #[inline]
    fn rhs(&self, t: f64, x: &[f64], mode: Mode, dx: &mut [f64]) {
        delegate!(self, m => m.rhs(t, x, mode, dx))
    }
    #[inline]
    fn jvp(&self, t: f64, x: &[f64], mode: Mode, v: &[f64], out: &mut [f64]) -> bool {
        delegate!(self, m => m.jvp(t, x, mode, v, out))
    }
    #[inline]
    fn jvp_everywhere(&self) -> bool {
        delegate!(self, m => m.jvp_everywhere())
    }
    #[inline]
    fn switching(&self, t: f64, x: &[f64], g: &mut [f64]) {
        delegate!(self, m => m.switching(t, x, g))
    }
    #[inline]
    fn switching_rates(&self, t: f64, x: &[f64], g: &mut [f64], gdot: &mut [f64]) -> bool {
        delegate!(self, m => m.switching_rates(t, x, g, gdot))
    }
    #[inline]
    fn contact_surface(&self, i: usize) -> usize {
        delegate!(self, m => m.contact_surface(i))
    }
    #[inline]
    fn time_phase(&self, t: f64) -> u32 {
        delegate!(self, m => m.time_phase(t))
    }
    fn next_time_break(&self, t: f64) -> f64 {
        delegate!(self, m => m.next_time_break(t))
    }
    fn time_span(&self) -> (f64, f64) {
        delegate!(self, m => m.time_span())
    }
    fn state_scale(&self, scale: &mut [f64]) {
        delegate!(self, m => m.state_scale(scale))
    }
    fn state_names(&self) -> Vec<String> {
        delegate!(self, m => m.state_names())
    }
    fn observable_names(&self) -> Vec<String> {
        delegate!(self, m => m.observable_names())
    }
    fn observe(&self, t: f64, x: &[f64], out: &mut [f64]) {
        delegate!(self, m => m.observe(t, x, out))
    }
    fn apply_event(&self, t: f64, x: &mut [f64], i: usize, before: Mode, after: Mode) {
        delegate!(self, m => m.apply_event(t, x, i, before, after))
    }
    fn remove_neutral(&self, v: &mut [f64]) {
        delegate!(self, m => m.remove_neutral(v))
    }
    fn switching_gradient(&self, t: f64, x: &[f64], i: usize, grad: &mut [f64]) -> f64 {
        delegate!(self, m => m.switching_gradient(t, x, i, grad))
    }
    #[inline]
    fn rhs_plain(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        delegate!(self, m => m.rhs_plain(t, x, dx))
    }
    #[inline]
    fn mode_at(&self, t: f64, x: &[f64]) -> Mode {
        delegate!(self, m => m.mode_at(t, x))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::models::{Gear8Params, SdofParams};

    fn models() -> (Vec<AnyModel>, Vec<Box<dyn Model>>) {
        let mut p = Gear8Params::zhou2015();
        p.er = 4.8e-5;
        let g = Gear8::new(p.clone()).unwrap();
        let t = Torsional2::from_gear8(&p).unwrap();
        let s = Sdof::new(SdofParams::kahraman_singh1991()).unwrap();
        (
            vec![AnyModel::Gear8(g.clone()), AnyModel::Torsional2(t.clone()), AnyModel::Sdof(s.clone())],
            vec![Box::new(g), Box::new(t), Box::new(s)],
        )
    }

    #[test]
    fn every_call_reaches_the_wrapped_model() {
        let (any, inner) = models();
        for (a, m) in any.iter().zip(&inner) {
            check_dispatch(a, m.as_ref());
        }
    }

    /// Every call on `a` gives what the wrapped model `m` gives (each model's
    /// own tests call it on itself).
    pub(crate) fn check_dispatch(a: &AnyModel, m: &dyn Model) {
        {
            let n = m.dim();
            assert_eq!((a.dim(), a.n_switch()), (n, m.n_switch()));
            assert_eq!(a.state_names(), m.state_names());
            assert_eq!(a.observable_names(), m.observable_names());
            let x: Vec<f64> = a.static_equilibrium().unwrap().iter().enumerate().map(|(i, v)| v + 1e-6 * (i as f64).sin()).collect();
            let t = 0.0123 * a.mesh_period();
            for contact in [-1i8, 0, 1] {
                let mode = Mode { signs: crate::models::mesh::signs_of_contact(0, contact), phase: a.time_phase(t) };
                let (mut da, mut dm) = (vec![0.0; n], vec![0.0; n]);
                a.rhs(t, &x, mode, &mut da);
                m.rhs(t, &x, mode, &mut dm);
                assert_eq!(da, dm);
                let v: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.7).cos()).collect();
                let (mut ja, mut jm) = (vec![0.0; n], vec![0.0; n]);
                assert_eq!(a.jvp(t, &x, mode, &v, &mut ja), m.jvp(t, &x, mode, &v, &mut jm));
                assert_eq!(ja, jm);
            }
            let (mut da, mut dm) = (vec![0.0; n], vec![0.0; n]);
            a.rhs_plain(t, &x, &mut da);
            m.rhs_plain(t, &x, &mut dm);
            assert_eq!(da, dm);
            assert_eq!(a.mode_at(t, &x), m.mode_at(t, &x));
            let k = a.n_switch();
            let (mut ga, mut gm) = (vec![0.0; k], vec![0.0; k]);
            a.switching(t, &x, &mut ga);
            m.switching(t, &x, &mut gm);
            assert_eq!(ga, gm);
            let (mut sa, mut sm) = (vec![0.0; n], vec![0.0; n]);
            a.state_scale(&mut sa);
            m.state_scale(&mut sm);
            assert_eq!(sa, sm);
            let no = a.observable_names().len();
            let (mut oa, mut om) = (vec![0.0; no], vec![0.0; no]);
            a.observe(t, &x, &mut oa);
            m.observe(t, &x, &mut om);
            assert_eq!(oa, om);
            assert_eq!(a.next_time_break(t), m.next_time_break(t));
            if k > 0 {
                let (mut na, mut nm) = (vec![0.0; n], vec![0.0; n]);
                assert_eq!(a.switching_gradient(t, &x, 0, &mut na), m.switching_gradient(t, &x, 0, &mut nm));
                assert_eq!(na, nm);
            }
        }
    }

    #[test]
    fn periods_and_start_states() {
        let (any, _) = models();
        let (g, t, s) = (&any[0], &any[1], &any[2]);
        let tm = 60.0 / 800.0 / 20.0;
        for m in [g, t] {
            assert!((m.mesh_period() - tm).abs() < 1e-15 && (m.revolution_period() - 20.0 * tm).abs() < 1e-15);
            assert!((m.excitation_period() - 20.0 * tm).abs() < 1e-15); // z1 = z2: one revolution
            assert_eq!(m.static_equilibrium().unwrap().len(), m.dim());
        }
        // the SDOF model: time in excitation periods, at rest at x = 0
        assert_eq!(s.revolution_period(), s.excitation_period());
        assert!((s.excitation_period() - 2.0 * std::f64::consts::PI / 0.5).abs() < 1e-14);
        assert_eq!(s.static_equilibrium().unwrap(), vec![0.0, 0.0]);
    }
}
