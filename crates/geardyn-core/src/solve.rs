//! The integration method, one type from the bindings down to the analyses,
//! and one entry point for "advance this model from t0 to t1" with it.
//!
//! A [`Method`] says how to integrate, independently of any model (RK4 with a
//! step given per mesh period or in time units; DOP853 with a relative and,
//! optionally, absolute tolerances). When a run starts it is resolved against
//! its model into a [`Solver`]: the integrator's options for that run, to which
//! the analyses add their stops, outputs and interrupt. Both integrators honour
//! the same stops / outputs contract ([`crate::integrate::Observer`]), so no
//! analysis branches on the method.

use crate::error::{GearError, Result};
use crate::integrate::dop853::{self, Dop853Options};
use crate::integrate::rk4::{self, Rk4Options};
use crate::integrate::{auto, rodas};
use crate::integrate::{Interrupt, NoObserver, Observer, Stats};
use crate::model::Model;
use crate::models::GearModel;

/// The step of an RK4 run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rk4Step {
    /// This many steps per mesh period of the model (dt = T_m / n).
    PerMeshPeriod(u32),
    /// A step of this size (model time units).
    Dt(f64),
}

/// How to integrate (the one description of a method, resolved against a
/// model when a run starts).
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// Fixed-step RK4 (the force law read from the state at each stage).
    Rk4 { step: Rk4Step },
    /// Adaptive DOP853 with located state events and landed time breaks.
    /// `atol`: one absolute tolerance per state; `None`: `rtol` times the
    /// model's state scale ([`dop853::default_atol`]).
    Dop853 { rtol: f64, atol: Option<Vec<f64>> },
    /// Adaptive RODAS (linearly implicit, L-stable: for stiff trains) with
    /// DOP853's events, breaks and tolerances (`atol` as there).
    Rodas { rtol: f64, atol: Option<Vec<f64>> },
    /// DOP853, switching to RODAS while the steps are bounded by stability and
    /// back ([`crate::integrate::auto`]), with DOP853's events, breaks and
    /// tolerances (`atol` as there).
    Auto { rtol: f64, atol: Option<Vec<f64>> },
}

impl Method {
    /// RK4 with a step of `dt`.
    pub fn rk4(dt: f64) -> Self {
        Method::Rk4 { step: Rk4Step::Dt(dt) }
    }

    /// RK4 with `n` steps per mesh period.
    pub fn rk4_per_mesh(n: u32) -> Self {
        Method::Rk4 { step: Rk4Step::PerMeshPeriod(n) }
    }

    /// DOP853 at relative tolerance `rtol`, absolute tolerances from the model's state scale.
    pub fn dop853(rtol: f64) -> Self {
        Method::Dop853 { rtol, atol: None }
    }

    /// RODAS at relative tolerance `rtol`, absolute tolerances from the model's state scale.
    pub fn rodas(rtol: f64) -> Self {
        Method::Rodas { rtol, atol: None }
    }

    /// The method with another relative tolerance (DOP853, RODAS; RK4 unchanged).
    pub fn with_rtol(&self, rtol: f64) -> Self {
        match self {
            Method::Rk4 { .. } => self.clone(),
            Method::Dop853 { atol, .. } => Method::Dop853 { rtol, atol: atol.clone() },
            Method::Rodas { atol, .. } => Method::Rodas { rtol, atol: atol.clone() },
            Method::Auto { atol, .. } => Method::Auto { rtol, atol: atol.clone() },
        }
    }

    /// The method's name as the bindings take it ("rk4", "dop853", "rodas", "auto").
    pub fn name(&self) -> &'static str {
        match self {
            Method::Rk4 { .. } => "rk4",
            Method::Dop853 { .. } => "dop853",
            Method::Rodas { .. } => "rodas",
            Method::Auto { .. } => "auto",
        }
    }

    /// Resolved against `model` (its mesh period sets an RK4 step given per mesh period).
    pub fn resolve<M: GearModel + ?Sized>(&self, model: &M) -> Result<Solver> {
        self.resolve_with_period(model, model.mesh_period())
    }

    /// Resolved against `model`, whose mesh period is `mesh_period` (used only
    /// by [`Rk4Step::PerMeshPeriod`]). The settings are checked here, each error
    /// naming the setting, its value and what is allowed.
    pub fn resolve_with_period<M: Model + ?Sized>(&self, model: &M, mesh_period: f64) -> Result<Solver> {
        let bad = |s: String| Err(GearError::InvalidArgument(s));
        match self {
            Method::Rk4 { step } => {
                let dt = match *step {
                    Rk4Step::PerMeshPeriod(n) => {
                        if n == 0 {
                            return bad("steps_per_mesh = 0: allowed an integer >= 1".into());
                        }
                        mesh_period / n as f64
                    }
                    Rk4Step::Dt(dt) => dt,
                };
                if !(dt > 0.0 && dt.is_finite()) {
                    return bad(format!("RK4 step dt = {dt}: allowed a finite value > 0"));
                }
                Ok(Solver::Rk4(Rk4Options::new(dt)))
            }
            Method::Dop853 { rtol, atol } | Method::Rodas { rtol, atol } | Method::Auto { rtol, atol } => {
                if !(*rtol >= 0.0 && rtol.is_finite()) {
                    return bad(format!("rtol = {rtol}: allowed a finite value >= 0"));
                }
                let atol = match atol {
                    None => dop853::default_atol(model, *rtol),
                    Some(a) => {
                        if a.len() != model.dim() {
                            return bad(format!("atol has {} values: allowed one per state ({})", a.len(), model.dim()));
                        }
                        if let Some(i) = a.iter().position(|v| !(*v > 0.0 && v.is_finite())) {
                            return bad(format!("atol[{i}] = {}: allowed a finite value > 0", a[i]));
                        }
                        a.clone()
                    }
                };
                let opts = Dop853Options { rtol: *rtol, atol, ..Dop853Options::default() };
                Ok(match self {
                    Method::Rodas { .. } => Solver::Rodas(opts),
                    Method::Auto { .. } => Solver::Auto(opts),
                    _ => Solver::Dop853(opts),
                })
            }
        }
    }
}

/// A [`Method`] resolved for one model: the options of its integrator, with
/// the stops, outputs and interrupt of a run.
#[derive(Clone, Debug, PartialEq)]
pub enum Solver {
    Rk4(Rk4Options),
    Dop853(Dop853Options),
    /// RODAS with the adaptive driver's options (the same as DOP853's).
    Rodas(Dop853Options),
    /// DOP853 switching to RODAS and back, with the same options.
    Auto(Dop853Options),
}

impl Solver {
    /// RK4 with step `dt`, never interrupted.
    pub fn rk4(dt: f64) -> Self {
        Solver::Rk4(Rk4Options::new(dt))
    }

    /// DOP853 with `rtol` and the model's default absolute tolerances.
    pub fn dop853<M: Model + ?Sized>(model: &M, rtol: f64) -> Self {
        Solver::Dop853(Dop853Options::new(model, rtol))
    }

    /// The same solver with the given stops (and no outputs but the natural ones).
    pub fn with_stops(&self, stops: Vec<f64>) -> Self {
        match self {
            Solver::Rk4(o) => Solver::Rk4(Rk4Options { stops, t_eval: Vec::new(), ..o.clone() }),
            Solver::Dop853(o) => Solver::Dop853(Dop853Options { stops, t_eval: Vec::new(), ..o.clone() }),
            Solver::Rodas(o) => Solver::Rodas(Dop853Options { stops, t_eval: Vec::new(), ..o.clone() }),
            Solver::Auto(o) => Solver::Auto(Dop853Options { stops, t_eval: Vec::new(), ..o.clone() }),
        }
    }

    /// The same solver with outputs at `t_eval` (DOP853: dense output; RK4: points on its grid).
    pub fn with_t_eval(&self, t_eval: Vec<f64>) -> Self {
        match self {
            Solver::Rk4(o) => Solver::Rk4(Rk4Options { t_eval, ..o.clone() }),
            Solver::Dop853(o) => Solver::Dop853(Dop853Options { t_eval, ..o.clone() }),
            Solver::Rodas(o) => Solver::Rodas(Dop853Options { t_eval, ..o.clone() }),
            Solver::Auto(o) => Solver::Auto(Dop853Options { t_eval, ..o.clone() }),
        }
    }

    /// The same solver with the stops merged with `extra` (sorted, duplicates
    /// removed) and outputs at `t_eval`.
    pub fn with_outputs(&self, extra_stops: &[f64], t_eval: Vec<f64>) -> Self {
        let mut stops = self.stops().to_vec();
        stops.extend_from_slice(extra_stops);
        stops.sort_by(|a, b| a.partial_cmp(b).unwrap());
        stops.dedup();
        self.with_stops(stops).with_t_eval(t_eval)
    }

    /// The same solver with at most `max_steps` step attempts (DOP853; RK4's
    /// step count is fixed by its grid).
    pub fn with_max_steps(&self, max_steps: u64) -> Self {
        match self {
            Solver::Rk4(_) => self.clone(),
            Solver::Dop853(o) => Solver::Dop853(Dop853Options { max_steps, ..o.clone() }),
            Solver::Rodas(o) => Solver::Rodas(Dop853Options { max_steps, ..o.clone() }),
            Solver::Auto(o) => Solver::Auto(Dop853Options { max_steps, ..o.clone() }),
        }
    }

    /// The same solver with an output every `save_every` steps (RK4 without
    /// `t_eval`; DOP853, which outputs every step or at `t_eval`, unchanged).
    pub fn with_save_every(&self, save_every: u64) -> Self {
        match self {
            Solver::Rk4(o) => Solver::Rk4(Rk4Options { save_every, ..o.clone() }),
            Solver::Dop853(_) | Solver::Rodas(_) | Solver::Auto(_) => self.clone(),
        }
    }

    /// The same solver with state events located or not (DOP853; RK4 locates none).
    pub fn with_events(&self, events: bool) -> Self {
        match self {
            Solver::Rk4(_) => self.clone(),
            Solver::Dop853(o) => Solver::Dop853(Dop853Options { events, ..o.clone() }),
            Solver::Rodas(o) => Solver::Rodas(Dop853Options { events, ..o.clone() }),
            Solver::Auto(o) => Solver::Auto(Dop853Options { events, ..o.clone() }),
        }
    }

    /// The method's name as the bindings take it ("rk4", "dop853", "rodas", "auto").
    pub fn name(&self) -> &'static str {
        match self {
            Solver::Rk4(_) => "rk4",
            Solver::Dop853(_) => "dop853",
            Solver::Rodas(_) => "rodas",
            Solver::Auto(_) => "auto",
        }
    }

    /// The stops of this solver.
    pub fn stops(&self) -> &[f64] {
        match self {
            Solver::Rk4(o) => &o.stops,
            Solver::Dop853(o) | Solver::Rodas(o) | Solver::Auto(o) => &o.stops,
        }
    }

    /// The same solver, stopped by `interrupt`.
    pub fn with_interrupt(&self, interrupt: Interrupt) -> Self {
        match self {
            Solver::Rk4(o) => Solver::Rk4(Rk4Options { interrupt, ..o.clone() }),
            Solver::Dop853(o) => Solver::Dop853(Dop853Options { interrupt, ..o.clone() }),
            Solver::Rodas(o) => Solver::Rodas(Dop853Options { interrupt, ..o.clone() }),
            Solver::Auto(o) => Solver::Auto(Dop853Options { interrupt, ..o.clone() }),
        }
    }

    /// The solver for a wrapped (augmented) model: absolute tolerances rebuilt for it.
    pub fn for_model<M: Model + ?Sized>(&self, model: &M) -> Self {
        match self {
            Solver::Rk4(_) => self.clone(),
            Solver::Dop853(o) => Solver::Dop853(Dop853Options { atol: dop853::default_atol(model, o.rtol), ..o.clone() }),
            Solver::Rodas(o) => Solver::Rodas(Dop853Options { atol: dop853::default_atol(model, o.rtol), ..o.clone() }),
            Solver::Auto(o) => Solver::Auto(Dop853Options { atol: dop853::default_atol(model, o.rtol), ..o.clone() }),
        }
    }

    /// The solver fitted to runs sampled every `period`: an RK4 step that
    /// divides the period (to 1e-9 relative) is set to exactly `period / steps`,
    /// another one is an error; DOP853 (which lands on stops) is unchanged.
    pub fn fitted_to_period(&self, period: f64) -> Result<Self> {
        match self {
            Solver::Dop853(_) | Solver::Rodas(_) | Solver::Auto(_) => Ok(self.clone()),
            Solver::Rk4(o) => {
                let per = period / o.dt;
                let steps = per.round();
                if (per - steps).abs() > 1e-9 * per || steps < 1.0 {
                    return Err(GearError::InvalidArgument(format!("RK4 step {} must divide the section period {period}", o.dt)));
                }
                Ok(Solver::Rk4(Rk4Options { dt: period / steps, ..o.clone() }))
            }
        }
    }
}

/// Advances `x` from `t0` to `t1` with `solver`, reporting outputs, stops and
/// events to `obs` as documented in [`dop853`] and [`rk4`].
pub fn propagate<M: Model + ?Sized, O: Observer>(model: &M, t0: f64, x: &mut [f64], t1: f64, solver: &Solver, obs: &mut O) -> Result<Stats> {
    match solver {
        Solver::Rk4(o) => rk4::integrate(model, t0, x, t1, o, obs),
        Solver::Dop853(o) => dop853::integrate(model, t0, x, t1, o, obs),
        Solver::Rodas(o) => rodas::integrate(model, t0, x, t1, o, obs),
        Solver::Auto(o) => auto::integrate(model, t0, x, t1, o, obs),
    }
}

/// A transient from `(t0, x)` to `t_rec` (not observed), then a recorded run
/// from a fresh start at `(t_rec, x(t_rec))` to `t_end`: what two calls of
/// [`propagate`] do (the recording starts anew: its own initial step, its own
/// RK4 grid from `t_rec`), in one. The transient runs with the same solver
/// without its outputs and stops (which change no step). Writes the final
/// state into `x`; returns the counters of the transient and of the recording.
#[allow(clippy::neg_cmp_op_on_partial_ord)] // rejects NaN
pub fn record_after_transient<M: Model + ?Sized, O: Observer>(
    model: &M,
    t0: f64,
    x: &mut [f64],
    t_rec: f64,
    t_end: f64,
    solver: &Solver,
    obs: &mut O,
) -> Result<(Stats, Stats)> {
    if !(t_rec >= t0) {
        return Err(GearError::InvalidArgument(format!("need t_rec = {t_rec} >= t0 = {t0}")));
    }
    let transient = if t_rec > t0 { propagate(model, t0, x, t_rec, &solver.with_stops(Vec::new()), &mut NoObserver)? } else { Stats::default() };
    let recorded = propagate(model, t_rec, x, t_end, solver, obs)?;
    Ok((transient, recorded))
}

/// Adds the counters of `b` to `a`.
pub fn accumulate(a: &mut Stats, b: &Stats) {
    a.steps += b.steps;
    a.rejected += b.rejected;
    a.rhs_evals += b.rhs_evals;
    a.events += b.events;
    a.implicit_steps += b.implicit_steps;
    a.switches += b.switches;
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
        let sa = propagate(&m, 0.0, &mut a, t1, &Solver::rk4(dt), &mut rec).unwrap();
        let sb = rk4::integrate(&m, 0.0, &mut b, t1, &rk4::Rk4Options { save_every: 1, ..rk4::Rk4Options::new(dt) }, &mut NoObserver).unwrap();
        assert_eq!((a, sa), (b, sb));
        assert_eq!(sa.steps, 300);
        assert_eq!(rec.len(), 2); // save_every = u64::MAX: the start and the end only
        // DOP853: the same as dop853::integrate with the same options
        let meth = Solver::dop853(&m, 1e-9);
        let (mut a, mut b) = (x0, x0);
        let sa = propagate(&m, 0.0, &mut a, t1, &meth, &mut NoObserver).unwrap();
        let sb = dop853::integrate(&m, 0.0, &mut b, t1, &Dop853Options::new(&m, 1e-9), &mut NoObserver).unwrap();
        assert_eq!((a, sa), (b, sb));
        assert!(sa.events > 0);
    }

    #[test]
    fn solver_variants_keep_the_settings() {
        let m = gear();
        let d = Solver::dop853(&m, 1e-7);
        let with = d.with_t_eval(vec![0.1, 0.2]).with_stops(vec![0.3]);
        match (&d, &with) {
            (Solver::Dop853(a), Solver::Dop853(b)) => {
                assert_eq!((b.stops.clone(), b.t_eval.is_empty()), (vec![0.3], true)); // stops clear the outputs
                assert_eq!((b.rtol, &b.atol), (a.rtol, &a.atol));
            }
            _ => unreachable!(),
        }
        match d.with_t_eval(vec![0.1]) {
            Solver::Dop853(o) => assert_eq!(o.t_eval, vec![0.1]),
            _ => unreachable!(),
        }
        // RK4 takes stops and outputs too (on its grid); its step is kept
        let r = Solver::rk4(1e-4);
        match r.with_t_eval(vec![2.0]).with_stops(vec![1.0]) {
            Solver::Rk4(o) => assert_eq!((o.dt, o.stops, o.t_eval.len()), (1e-4, vec![1.0], 0)),
            _ => unreachable!(),
        }
        assert_eq!(r.for_model(&m), r);
        // merged stops are sorted and unique, the outputs replaced
        match Solver::rk4(0.5).with_stops(vec![2.0, 3.0]).with_outputs(&[1.0, 2.0], vec![1.5]) {
            Solver::Rk4(o) => assert_eq!((o.stops, o.t_eval), (vec![1.0, 2.0, 3.0], vec![1.5])),
            _ => unreachable!(),
        }
    }

    #[test]
    fn a_method_resolves_against_its_model() {
        let m = gear();
        let tm = m.mesh_period();
        assert_eq!(Method::rk4_per_mesh(200).resolve(&m).unwrap(), Solver::rk4(tm / 200.0));
        assert_eq!(Method::rk4(1e-6).resolve(&m).unwrap(), Solver::rk4(1e-6));
        assert_eq!(Method::dop853(1e-8).resolve(&m).unwrap(), Solver::dop853(&m, 1e-8));
        let atol = vec![1e-9; 16];
        match (Method::Dop853 { rtol: 1e-6, atol: Some(atol.clone()) }).resolve(&m).unwrap() {
            Solver::Dop853(o) => assert_eq!((o.rtol, o.atol), (1e-6, atol)),
            _ => unreachable!(),
        }
        assert_eq!(Method::dop853(1e-8).with_rtol(1e-5), Method::dop853(1e-5));
        // bad settings are named with their value
        let bad = [
            (Method::rk4_per_mesh(0), "steps_per_mesh = 0"),
            (Method::rk4(-1.0), "dt = -1"),
            (Method::rk4(f64::NAN), "dt = NaN"),
            (Method::dop853(f64::INFINITY), "rtol = inf"),
            (Method::Dop853 { rtol: 1e-6, atol: Some(vec![1e-9; 3]) }, "atol has 3 values"),
            (Method::Dop853 { rtol: 1e-6, atol: Some(vec![0.0; 16]) }, "atol[0] = 0"),
        ];
        for (meth, says) in bad {
            match meth.resolve(&m) {
                Err(GearError::InvalidArgument(msg)) => assert!(msg.contains(says), "{msg}"),
                other => panic!("{meth:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn an_rk4_step_is_fitted_to_the_period_it_divides() {
        match Solver::rk4(0.1).fitted_to_period(1.0).unwrap() {
            Solver::Rk4(o) => assert_eq!(o.dt, 1.0 / 10.0),
            _ => unreachable!(),
        }
        assert!(Solver::rk4(0.3).fitted_to_period(1.0).is_err());
        let d = Solver::dop853(&gear(), 1e-6);
        assert_eq!(d.fitted_to_period(0.37).unwrap(), d);
    }

    #[test]
    fn record_after_transient_is_the_two_runs() {
        let m = gear();
        let x0 = m.static_equilibrium().unwrap();
        let tm = m.mesh_period();
        let (t0, t_rec, t_end) = (0.25 * tm, 20.3 * tm, 23.0 * tm);
        for solver in [Solver::rk4(tm / 150.0), Solver::dop853(&m, 1e-8).with_t_eval(vec![21.0 * tm, 22.5 * tm])] {
            // the two calls of today: a transient without outputs, then a fresh recording run
            let mut a = x0;
            let sa1 = propagate(&m, t0, &mut a, t_rec, &solver.with_t_eval(vec![t_rec]), &mut NoObserver).unwrap();
            let mut ra = Recorder::new(16);
            let sa2 = propagate(&m, t_rec, &mut a, t_end, &solver, &mut ra).unwrap();
            let mut b = x0;
            let mut rb = Recorder::new(16);
            let (sb1, sb2) = record_after_transient(&m, t0, &mut b, t_rec, t_end, &solver, &mut rb).unwrap();
            assert_eq!((a, sa1, sa2), (b, sb1, sb2), "{solver:?}");
            assert_eq!(rb.t[0], t_rec);
            assert_eq!((ra.t, ra.x), (rb.t, rb.x), "bit for bit");
            assert!(sb1.steps > 0 && sb2.steps > 0);
        }
        // no transient: the recording alone
        let mut c = x0;
        let (s1, _) = record_after_transient(&m, t0, &mut c, t0, t_end, &Solver::rk4(tm / 150.0), &mut NoObserver).unwrap();
        assert_eq!(s1, Stats::default());
        assert!(record_after_transient(&m, t0, &mut c, t0 - 1.0, t_end, &Solver::rk4(tm / 150.0), &mut NoObserver).is_err());
    }

    #[test]
    fn accumulate_adds_every_counter() {
        let a0 = Stats { steps: 1, rejected: 2, rhs_evals: 3, events: 4, implicit_steps: 5, switches: 6 };
        let b = Stats { steps: 10, rejected: 20, rhs_evals: 30, events: 40, implicit_steps: 50, switches: 60 };
        let mut a = a0;
        accumulate(&mut a, &b);
        assert_eq!(a, Stats { steps: 11, rejected: 22, rhs_evals: 33, events: 44, implicit_steps: 55, switches: 66 });
    }
}
