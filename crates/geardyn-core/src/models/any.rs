//! A model chosen at run time, dispatched statically (one `match` per call,
//! inlined; no virtual calls in the hot loops).

use super::{Gear8, Sdof, Torsional2};
use crate::error::Result;
use crate::model::{Mode, Model};

/// One of the gear models of geardyn.
#[derive(Clone, Debug)]
pub enum AnyModel {
    Gear8(Gear8),
    Torsional2(Torsional2),
    Sdof(Sdof),
}

macro_rules! delegate {
    ($self:ident, $m:ident => $e:expr) => {
        match $self {
            AnyModel::Gear8($m) => $e,
            AnyModel::Torsional2($m) => $e,
            AnyModel::Sdof($m) => $e,
        }
    };
}

impl AnyModel {
    /// Mesh period (s; dimensionless for the SDOF model).
    pub fn mesh_period(&self) -> f64 {
        delegate!(self, m => m.mesh_period())
    }
    /// Common period of all excitations (the stroboscopic Poincare period).
    pub fn excitation_period(&self) -> f64 {
        delegate!(self, m => m.excitation_period())
    }
    /// Revolution period of the driving gear (the excitation period for the SDOF model).
    pub fn revolution_period(&self) -> f64 {
        match self {
            AnyModel::Gear8(m) => m.revolution_period(),
            AnyModel::Torsional2(m) => m.revolution_period(),
            AnyModel::Sdof(m) => m.excitation_period(),
        }
    }
    /// The documented start state: static equilibrium (gear models) or rest at 0 (SDOF).
    pub fn static_equilibrium(&self) -> Result<Vec<f64>> {
        match self {
            AnyModel::Gear8(m) => m.static_equilibrium().map(|x| x.to_vec()),
            AnyModel::Torsional2(m) => m.static_equilibrium().map(|x| x.to_vec()),
            AnyModel::Sdof(m) => Ok(m.start_state().to_vec()),
        }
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
    fn switching(&self, t: f64, x: &[f64], g: &mut [f64]) {
        delegate!(self, m => m.switching(t, x, g))
    }
    #[inline]
    fn switching_rates(&self, t: f64, x: &[f64], g: &mut [f64], gdot: &mut [f64]) -> bool {
        delegate!(self, m => m.switching_rates(t, x, g, gdot))
    }
    #[inline]
    fn contact_from_signs(&self, above: &[bool]) -> i8 {
        delegate!(self, m => m.contact_from_signs(above))
    }
    #[inline]
    fn time_phase(&self, t: f64) -> u32 {
        delegate!(self, m => m.time_phase(t))
    }
    fn next_time_break(&self, t: f64) -> f64 {
        delegate!(self, m => m.next_time_break(t))
    }
    fn state_scale(&self, scale: &mut [f64]) {
        delegate!(self, m => m.state_scale(scale))
    }
    fn state_names(&self) -> Vec<String> {
        delegate!(self, m => m.state_names())
    }
    fn observable_names(&self) -> Vec<&'static str> {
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
