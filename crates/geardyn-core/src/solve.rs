//! One entry point for "advance this model from t0 to t1" with either
//! integrator, used by the analyses (Poincare maps, Lyapunov exponents, sweeps).

use crate::error::Result;
use crate::integrate::dop853::{self, Dop853Options};
use crate::integrate::{rk4, Observer, Stats};
use crate::model::Model;

/// An integration method with its settings.
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// Fixed-step RK4 with step `dt` (the force law read from the state at each stage).
    Rk4 { dt: f64 },
    /// Adaptive DOP853 with events and time stops. `atol` empty: scaled defaults.
    Dop853(Dop853Options),
}

impl Method {
    /// DOP853 with `rtol` and the model's default absolute tolerances.
    pub fn dop853<M: Model + ?Sized>(model: &M, rtol: f64) -> Self {
        Method::Dop853(Dop853Options::new(model, rtol))
    }

    /// The same method with the given time stops (ignored by RK4, whose grid is fixed).
    pub fn with_stops(&self, stops: Vec<f64>) -> Self {
        match self {
            Method::Rk4 { dt } => Method::Rk4 { dt: *dt },
            Method::Dop853(o) => Method::Dop853(Dop853Options { stops, t_eval: Vec::new(), ..o.clone() }),
        }
    }

    /// The same method with uniform outputs at `t_eval` (DOP853: dense output).
    pub fn with_t_eval(&self, t_eval: Vec<f64>) -> Self {
        match self {
            Method::Rk4 { dt } => Method::Rk4 { dt: *dt },
            Method::Dop853(o) => Method::Dop853(Dop853Options { t_eval, ..o.clone() }),
        }
    }

    /// The method for a wrapped (augmented) model: absolute tolerances rebuilt for it.
    pub fn for_model<M: Model + ?Sized>(&self, model: &M) -> Self {
        match self {
            Method::Rk4 { dt } => Method::Rk4 { dt: *dt },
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
        Method::Rk4 { dt } => rk4::integrate(model, t0, x, t1, rk4::Rk4Options { dt: *dt, save_every: u64::MAX }, obs),
        Method::Dop853(o) => dop853::integrate(model, t0, x, t1, o, obs),
    }
}

/// Adds the counters of `b` to `a`.
pub fn accumulate(a: &mut Stats, b: &Stats) {
    a.steps += b.steps;
    a.rejected += b.rejected;
    a.rhs_evals += b.rhs_evals;
    a.events += b.events;
    a.contact_losses += b.contact_losses;
    a.impacts += b.impacts;
    a.back_impacts += b.back_impacts;
}
