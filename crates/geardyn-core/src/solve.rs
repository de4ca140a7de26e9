//! One entry point for "advance this model from t0 to t1" with either
//! integrator, used by the analyses (Poincare maps, Lyapunov exponents, sweeps).

use crate::error::Result;
use crate::integrate::dop853::{self, Dop853Options};
use crate::integrate::{rk4, Interrupt, Observer, Stats};
use crate::model::Model;

/// An integration method with its settings.
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// Fixed-step RK4 with step `dt` (the force law read from the state at each
    /// stage), checking `interrupt` every [`INTERRUPT_STRIDE`](crate::integrate::INTERRUPT_STRIDE) steps.
    Rk4 { dt: f64, interrupt: Interrupt },
    /// Adaptive DOP853 with events and time stops. `atol` empty: scaled defaults.
    Dop853(Dop853Options),
}

impl Method {
    /// RK4 with step `dt`, never interrupted.
    pub fn rk4(dt: f64) -> Self {
        Method::Rk4 { dt, interrupt: Interrupt::none() }
    }

    /// DOP853 with `rtol` and the model's default absolute tolerances.
    pub fn dop853<M: Model + ?Sized>(model: &M, rtol: f64) -> Self {
        Method::Dop853(Dop853Options::new(model, rtol))
    }

    /// The same method with the given time stops (ignored by RK4, whose grid is fixed).
    pub fn with_stops(&self, stops: Vec<f64>) -> Self {
        match self {
            Method::Rk4 { .. } => self.clone(),
            Method::Dop853(o) => Method::Dop853(Dop853Options { stops, t_eval: Vec::new(), ..o.clone() }),
        }
    }

    /// The same method with uniform outputs at `t_eval` (DOP853: dense output).
    pub fn with_t_eval(&self, t_eval: Vec<f64>) -> Self {
        match self {
            Method::Rk4 { .. } => self.clone(),
            Method::Dop853(o) => Method::Dop853(Dop853Options { t_eval, ..o.clone() }),
        }
    }

    /// The same method, stopped by `interrupt` (either integrator).
    pub fn with_interrupt(&self, interrupt: Interrupt) -> Self {
        match self {
            Method::Rk4 { dt, .. } => Method::Rk4 { dt: *dt, interrupt },
            Method::Dop853(o) => Method::Dop853(Dop853Options { interrupt, ..o.clone() }),
        }
    }

    /// The method for a wrapped (augmented) model: absolute tolerances rebuilt for it.
    pub fn for_model<M: Model + ?Sized>(&self, model: &M) -> Self {
        match self {
            Method::Rk4 { .. } => self.clone(),
            Method::Dop853(o) => Method::Dop853(Dop853Options { atol: dop853::default_atol(model, o.rtol), ..o.clone() }),
        }
    }
}

/// Advances `x` from `t0` to `t1` with `method`, reporting outputs to `obs`.
/// RK4 outputs every step; DOP853 as documented in [`dop853`].
pub fn propagate<M: Model + ?Sized, O: Observer>(
    model: &M,
    t0: f64,
    x: &mut [f64],
    t1: f64,
    method: &Method,
    obs: &mut O,
) -> Result<Stats> {
    match method {
        Method::Rk4 { dt, interrupt } => {
            rk4::integrate_with(model, t0, x, t1, rk4::Rk4Options { dt: *dt, save_every: u64::MAX }, interrupt, obs)
        }
        Method::Dop853(o) => dop853::integrate(model, t0, x, t1, o, obs),
    }
}

/// Adds the counters of `b` to `a`.
pub fn accumulate(a: &mut Stats, b: &Stats) {
    a.steps += b.steps;
    a.rejected += b.rejected;
    a.rhs_evals += b.rhs_evals;
    a.events += b.events;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{NoObserver, Recorder};
    use crate::models::{Gear8, Gear8Params};

    fn gear() -> Gear8 {
        let mut p = Gear8Params::zhou2015();
        p.er = 4.8e-5;
        Gear8::new(p).unwrap()
    }

    #[test]
    fn propagate_is_the_chosen_integrator() {
        let m = gear();
        let x0 = m.static_equilibrium().unwrap();
        let t1 = 3.0 * m.mesh_period();
        // RK4: the same steps as rk4::integrate, outputs at every step
        let dt = m.mesh_period() / 100.0;
        let (mut a, mut b) = (x0, x0);
        let mut rec = Recorder::new(16);
        let sa = propagate(&m, 0.0, &mut a, t1, &Method::rk4(dt), &mut rec).unwrap();
        let sb = rk4::integrate(&m, 0.0, &mut b, t1, rk4::Rk4Options { dt, save_every: 1 }, &mut NoObserver).unwrap();
        assert_eq!((a, sa), (b, sb));
        assert_eq!(sa.steps, 300);
        assert_eq!(rec.len(), 2); // save_every = u64::MAX: the start and the end only
        // DOP853: the same as dop853::integrate with the same options
        let meth = Method::dop853(&m, 1e-9);
        let (mut a, mut b) = (x0, x0);
        let sa = propagate(&m, 0.0, &mut a, t1, &meth, &mut NoObserver).unwrap();
        let sb = dop853::integrate(&m, 0.0, &mut b, t1, &Dop853Options::new(&m, 1e-9), &mut NoObserver).unwrap();
        assert_eq!((a, sa), (b, sb));
        assert!(sa.events > 0);
    }

    #[test]
    fn method_variants_keep_the_settings() {
        let m = gear();
        let d = Method::dop853(&m, 1e-7);
        let with = d.with_t_eval(vec![0.1, 0.2]).with_stops(vec![0.3]);
        match (&d, &with) {
            (Method::Dop853(a), Method::Dop853(b)) => {
                assert_eq!((b.stops.clone(), b.t_eval.is_empty()), (vec![0.3], true)); // stops clear the outputs
                assert_eq!((b.rtol, &b.atol), (a.rtol, &a.atol));
            }
            _ => unreachable!(),
        }
        match d.with_t_eval(vec![0.1]) {
            Method::Dop853(o) => assert_eq!(o.t_eval, vec![0.1]),
            _ => unreachable!(),
        }
        // RK4 has a fixed grid: stops and outputs do not apply
        let r = Method::rk4(1e-4);
        assert_eq!(r.with_stops(vec![1.0]), r);
        assert_eq!(r.with_t_eval(vec![1.0]), r);
        assert_eq!(r.for_model(&m), r);
        // for a wrapped model of another dimension the absolute tolerances are rebuilt
        let v = crate::analysis::variational::Variational::new(&m, 2, true);
        match d.for_model(&v) {
            Method::Dop853(o) => {
                assert_eq!(o.atol.len(), 48);
                assert_eq!(o.atol, dop853::default_atol(&v, 1e-7));
                assert_eq!(o.rtol, 1e-7);
            }
            _ => unreachable!(),
        }
    }

    #[test]
    fn accumulate_adds_every_counter() {
        let a0 = Stats { steps: 1, rejected: 2, rhs_evals: 3, events: 4 };
        let b = Stats { steps: 10, rejected: 20, rhs_evals: 30, events: 40 };
        let mut a = a0;
        accumulate(&mut a, &b);
        assert_eq!(a, Stats { steps: 11, rejected: 22, rhs_evals: 33, events: 44 });
    }
}
