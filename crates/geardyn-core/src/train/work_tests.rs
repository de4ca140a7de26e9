//! The energy-balance tests' wrapper: a train with `K` extra states that integrate
//! the powers a test computes on its own (a torque's work, a time-dependent
//! potential's explicit power, dissipation), so that the energy change over a run
//! can be compared with the work done.

use super::Train;
use crate::model::{Mode, Model};

/// `train` with `K` extra states of rates `power(t, x, mode)` (`x` the train's own state),
/// each of the error-control scale `scale`.
pub(crate) struct PlusWork<'a, P, const K: usize>(pub &'a Train, pub P, pub f64);

impl<P: Fn(f64, &[f64], Mode) -> [f64; K] + Send + Sync, const K: usize> Model for PlusWork<'_, P, K> {
    fn dim(&self) -> usize {
        self.0.dim() + K
    }
    fn n_switch(&self) -> usize {
        self.0.n_switch()
    }
    fn rhs(&self, t: f64, x: &[f64], mode: Mode, dx: &mut [f64]) {
        let k = self.0.dim();
        self.0.rhs(t, &x[..k], mode, &mut dx[..k]);
        dx[k..].copy_from_slice(&(self.1)(t, &x[..k], mode));
    }
    fn switching(&self, t: f64, x: &[f64], g: &mut [f64]) {
        self.0.switching(t, &x[..self.0.dim()], g)
    }
    fn switching_rates(&self, t: f64, x: &[f64], g: &mut [f64], gdot: &mut [f64]) -> bool {
        self.0.switching_rates(t, &x[..self.0.dim()], g, gdot)
    }
    fn contact_surface(&self, i: usize) -> usize {
        self.0.contact_surface(i)
    }
    fn time_phase(&self, t: f64) -> u32 {
        self.0.time_phase(t)
    }
    fn next_time_break(&self, t: f64) -> f64 {
        self.0.next_time_break(t)
    }
    fn state_scale(&self, s: &mut [f64]) {
        let k = self.0.dim();
        self.0.state_scale(&mut s[..k]);
        s[k..].iter_mut().for_each(|v| *v = self.2);
    }
}
