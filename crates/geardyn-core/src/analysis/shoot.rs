//! A sweep point finished by shooting: a short transient, a candidate period
//! from its section points, Newton on the n-fold section map, and the orbit's
//! section points and series repeated over the sampled periods.
//!
//! 1. The transient runs for [`ShootOptions::short_periods`] section periods,
//!    ending at `t_c`, a whole number of periods before the end `t_s` of the
//!    full transient (so the section phase is the brute-force run's). Its last
//!    section points give the distances `d_n` (reduced coordinates, state
//!    scales) between the point at `t_c` and the one `n` periods earlier,
//!    `n = 1..=MAX_PERIOD`; the candidate period is the smallest `n` with
//!    `d_n < detect_tol`, replaced by its smallest divisor `d` with
//!    `d_d < 10 detect_tol` (a slowly decaying transient can make a multiple of
//!    the orbit's period the first candidate). None: chaotic, quasi-periodic or
//!    still far from an orbit; the point falls back. The converged orbit's own
//!    period is the smallest divisor after which its section point repeats.
//! 2. Newton (a chord method) on `G(y) - y = 0`, `G` the reduced n-fold section
//!    map ([`super::reduced`]): the Jacobian `A = (P Phi)[free, free]` from the
//!    fundamental matrix of [`flow_map`] (variational equations with saltation
//!    at every contact event) at the start, kept while the residual at least
//!    halves per iteration and evaluated again where it does not (twice at most);
//!    each residual from a plain integration of `n` periods with the sweep's own
//!    solver, which is also the orbit's record once converged
//!    (`max |G(y) - y| < tol` in state scales).
//! 3. The orbit is used only where the brute-force sweep would have found it:
//!    its largest multiplier `rho` (the spectral radius of `A`,
//!    [`super::dense::spectral_radius`]) inside the unit circle, and the distance
//!    still to go at `t_c` shrunk by `rho^((J - S) / n)` over the `J - S`
//!    section periods left of the full transient below `agree_tol` (the
//!    brute-force transient has then settled on the same orbit). Otherwise (Newton failed, unstable or slowly attracting),
//!    the caller runs the full brute-force transient.
//!
//! The shot result's section points are the orbit's `n` points repeated from
//! the phase of `t_s` (rigid-body components advanced by the orbit's rigid drift
//! per `n` periods), its series the orbit's repeated the same way, its contact
//! counts the orbit's per-period counts summed over the sampled periods.

// Negated comparisons are deliberate: they reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::dense::{spectral_radius, Lu};
use super::periodic::flow_map;
use super::reduced::Reduced;
use super::steady::{self, SteadyOptions, SteadyResult};
use crate::error::{GearError, Result};
use crate::integrate::{NoObserver, Observer, Stats};
use crate::models::mesh::{ContactCounter, ElementContacts, MeshContacts};
use crate::models::GearModel;
use crate::solve::{propagate, Solver};

/// The longest orbit (in section periods) tried.
pub const MAX_PERIOD: usize = 8;

/// Settings of the shooting finish.
#[derive(Clone, Debug, PartialEq)]
pub struct ShootOptions {
    /// Section periods of the short transient before the candidate period is sought.
    pub short_periods: usize,
    /// Largest `d_n` (state scales) that makes `n` a candidate period.
    pub detect_tol: f64,
    /// Newton's residual tolerance (state scales).
    pub tol: f64,
    /// Newton iterations at most.
    pub max_iter: usize,
    /// DOP853 tolerance of the fundamental matrix (it only steers Newton and
    /// gives the multipliers; the residuals use the sweep's own tolerance).
    pub jacobian_rtol: f64,
    /// The distance (state scales) the brute-force transient must have left to
    /// the orbit for the shot orbit to count as the one it reaches.
    pub agree_tol: f64,
}

impl Default for ShootOptions {
    fn default() -> Self {
        Self { short_periods: 30, detect_tol: 1e-2, tol: 1e-9, max_iter: 12, jacobian_rtol: 1e-7, agree_tol: 1e-6 }
    }
}

/// Why a point fell back to the brute-force transient.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// The transient is too short for a short transient before it.
    ShortTransient,
    /// No section point repeated within `detect_tol` (chaotic, quasi-periodic, not settled).
    NoCandidate,
    /// Newton did not converge (or an integration along it failed).
    NoConvergence,
    /// A multiplier on or outside the unit circle.
    Unstable,
    /// Attracting too slowly for the brute-force transient to reach the orbit.
    SlowlyAttracting,
}

/// A point finished by shooting.
#[derive(Clone, Debug, PartialEq)]
pub struct Shot {
    /// As the brute-force sampling's: section points, series and final state
    /// repeated from the orbit, `t_start` = the end of the full transient;
    /// `stats` the orbit's one integration, `transient_stats` the short transient.
    pub steady: SteadyResult,
    /// Contact counts over the sampled periods.
    pub contacts: ContactCounter,
    /// The same in the short transient.
    pub transient_contacts: ContactCounter,
    /// The orbit's (smallest) period in section periods.
    pub orbit_period: usize,
    /// The largest Floquet multiplier modulus of one such period (neutral ones excluded).
    pub max_multiplier: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// The final residual (state scales).
    pub residual: f64,
}

/// What the shooting attempt did: the shot point or why it fell back, with
/// the cost of its plain integrations not in the shot's `steady` (the Newton
/// residuals before the last one; for a fallback, everything) and of its
/// variational ones.
#[derive(Clone, Debug, PartialEq)]
pub struct Attempt {
    pub outcome: std::result::Result<Box<Shot>, Fallback>,
    pub extra_stats: Stats,
    pub tangent_stats: Stats,
    /// Where the short transient ended, `(t_c, x(t_c))`, when no section point
    /// repeated ([`Fallback::NoCandidate`]; `None` otherwise): a caller may go on from there.
    pub resume: Option<(f64, Vec<f64>)>,
}

fn add(a: &mut Stats, b: &Stats) {
    crate::solve::accumulate(a, b);
}

/// The outputs of a run with `t_eval`: the start, the `t_eval` points in
/// order, the end (taken in order: a dense output's time may differ from the
/// requested one by a rounding of late times).
struct Outputs {
    n: usize,
    count: usize,
    states: Vec<f64>,
}

impl Observer for Outputs {
    fn observe(&mut self, _t: f64, x: &[f64]) {
        self.count += 1;
        self.states.extend_from_slice(&x[..self.n]);
    }
}

/// Contact counts with a snapshot at every stop (the section times of a run).
struct PerPeriod {
    now: ContactCounter,
    marks: Vec<ContactCounter>,
}

impl Observer for PerPeriod {
    fn observe(&mut self, _t: f64, _x: &[f64]) {}
    fn on_stop(&mut self, _k: usize, _t: f64, _x: &[f64]) {
        self.marks.push(self.now.clone());
    }
    fn on_event(&mut self, t: f64, x: &[f64], i: usize, rising: bool) {
        self.now.on_event(t, x, i, rising);
    }
}

fn minus(a: &ContactCounter, b: &ContactCounter) -> ContactCounter {
    let meshes = a
        .meshes
        .iter()
        .zip(&b.meshes)
        .map(|(x, y)| MeshContacts {
            contact_losses: x.contact_losses - y.contact_losses,
            impacts: x.impacts - y.impacts,
            back_impacts: x.back_impacts - y.back_impacts,
        })
        .collect();
    let bearings = a
        .bearings
        .iter()
        .zip(&b.bearings)
        .map(|(x, y)| ElementContacts { contact_losses: x.contact_losses - y.contact_losses, impacts: x.impacts - y.impacts, ..*x })
        .collect();
    ContactCounter { meshes, bearings }
}

/// One residual evaluation: the orbit record over `n` periods from `(t_c, x)`
/// and its contact counts period by period.
fn evaluate<M: GearModel + ?Sized>(model: &M, t_c: f64, x: &[f64], opts: &SteadyOptions, n: usize, solver: &Solver) -> Result<(SteadyResult, Vec<ContactCounter>)> {
    let run = SteadyOptions { transient: 0.0, samples: n, ..opts.clone() };
    let mut pp = PerPeriod { now: model.contact_counter(), marks: Vec::with_capacity(n) };
    let st = steady::sample_observed(model, t_c, x, &run, solver, solver, &mut NoObserver, &mut pp)?;
    if pp.marks.len() != n - 1 {
        return Err(GearError::InvalidArgument(format!("shooting: {} stops in {n} section periods (the solver has stops of its own)", pp.marks.len())));
    }
    pp.marks.push(pp.now.clone());
    let zero = model.contact_counter();
    let per = (0..n).map(|k| minus(&pp.marks[k], if k == 0 { &zero } else { &pp.marks[k - 1] })).collect();
    Ok((st, per))
}

/// Tries to finish a sweep point by shooting (module doc). `opts` is the
/// brute-force sampling (its `transient` the full one), `solver` and
/// `transient_solver` the sweep's. An integration failure of the short
/// transient is returned as an error (the brute-force run would meet it too);
/// an interrupt always is.
#[allow(clippy::too_many_arguments)]
pub fn attempt<M: GearModel + ?Sized>(
    model: &M,
    t0: f64,
    x0: &[f64],
    opts: &SteadyOptions,
    solver: &Solver,
    transient_solver: &Solver,
    jacobian_solver: &Solver,
    shoot: &ShootOptions,
) -> Result<Attempt> {
    let mut extra = Stats::default();
    let mut tangent = Stats::default();
    let fall = |why, extra, tangent| Ok(Attempt { outcome: Err(why), extra_stats: extra, tangent_stats: tangent, resume: None });
    let period = opts.period;
    let whole = (opts.transient / period * (1.0 + 1e-12)).floor();
    let s = shoot.short_periods;
    if !(whole >= (s + MAX_PERIOD + 1) as f64) {
        return fall(Fallback::ShortTransient, extra, tangent);
    }
    let j_total = whole as usize;
    let t_s = t0 + opts.transient;
    let t_c = t_s - (j_total - s) as f64 * period;
    // the short transient, with the last MAX_PERIOD + 1 section points
    let n = model.dim();
    let wanted: Vec<f64> = (1..=MAX_PERIOD).rev().map(|j| t_c - j as f64 * period).filter(|&t| t > t0).collect();
    let mut x = x0.to_vec();
    let mut at = Outputs { n, count: 0, states: Vec::with_capacity((MAX_PERIOD + 3) * n) };
    let mut transient_contacts = model.contact_counter();
    let short_stats = {
        let run = transient_solver.with_outputs(&[], wanted.clone());
        let mut tee = crate::integrate::Tee(&mut at, &mut transient_contacts);
        propagate(model, t0, &mut x, t_c, &run, &mut tee)?
    };
    let red = Reduced::new(model)?;
    let y_c = red.reduce(&x);
    // the section points t_c - j T, j = k_pts..1, follow the start in the outputs
    let k_pts = wanted.len();
    if at.count != k_pts + 2 {
        add(&mut extra, &short_stats);
        return Ok(Attempt { outcome: Err(Fallback::NoCandidate), extra_stats: extra, tangent_stats: tangent, resume: Some((t_c, x)) });
    }
    let section = |i: usize| &at.states[(1 + i) * n..(2 + i) * n];
    let dist = |p: usize| {
        let old = red.reduce(section(k_pts - p));
        let d: Vec<f64> = y_c.iter().zip(&old).map(|(a, b)| a - b).collect();
        red.norm(&d)
    };
    // the smallest repeating period, then its smallest divisor whose points are within ten
    // times the tolerance (a slowly decaying transient mode can hide the orbit's own period
    // behind a multiple of it; Newton on the shorter map costs proportionally less)
    let candidate = (1..=MAX_PERIOD.min(k_pts))
        .find(|&p| dist(p) < shoot.detect_tol)
        .map(|p| (1..=p).find(|&d| p % d == 0 && dist(d) < 10.0 * shoot.detect_tol).unwrap_or(p));
    let Some(np) = candidate else {
        add(&mut extra, &short_stats);
        return Ok(Attempt { outcome: Err(Fallback::NoCandidate), extra_stats: extra, tangent_stats: tangent, resume: Some((t_c, x)) });
    };
    // chord Newton on the np-fold map
    let k = red.dim();
    let c = red.rigid_part(&x);
    let mut y = y_c.clone();
    let mut lu: Option<Lu> = None;
    let (mut n_jac, mut rho, mut prev) = (0usize, f64::NAN, f64::INFINITY);
    let mut pending = Stats::default(); // the last evaluation's cost, until it is known not to be the orbit's record
    let failed = |why, mut extra: Stats, pending: &Stats, tangent| {
        add(&mut extra, &short_stats);
        add(&mut extra, pending);
        fall(why, extra, tangent)
    };
    for it in 0..=shoot.max_iter {
        add(&mut extra, &pending);
        pending = Stats::default();
        let xi = red.state(&y, &c);
        let (orbit, per) = match evaluate(model, t_c, &xi, opts, np, solver) {
            Ok(v) => v,
            Err(e @ GearError::Interrupted { .. }) => return Err(e),
            Err(_) => return failed(Fallback::NoConvergence, extra, &pending, tangent),
        };
        pending = orbit.stats;
        let r: Vec<f64> = red.reduce(&orbit.final_state).iter().zip(&y).map(|(a, b)| a - b).collect();
        let res = red.norm(&r);
        if !res.is_finite() || res > 10.0 * shoot.detect_tol {
            return failed(Fallback::NoConvergence, extra, &pending, tangent);
        }
        if res < shoot.tol {
            // the brute-force transient reaches this orbit: the distance left at t_c, shrunk
            // at the rate of the largest multiplier over the rest of the full transient
            // (rho is the multiplier of np periods)
            let gone: Vec<f64> = y.iter().zip(&y_c).map(|(a, b)| a - b).collect();
            let left = red.norm(&gone) * rho.powf((j_total - s) as f64 / np as f64);
            if !(left < shoot.agree_tol) {
                return failed(Fallback::SlowlyAttracting, extra, &pending, tangent);
            }
            // the orbit's own period: the smallest divisor d of np after which its section point repeats
            let p0 = red.reduce(&orbit.poincare[..n]);
            let repeats = |d: usize| {
                let pd = red.reduce(&orbit.poincare[d * n..(d + 1) * n]);
                red.norm(&pd.iter().zip(&p0).map(|(a, b)| a - b).collect::<Vec<f64>>()) < shoot.agree_tol
            };
            let own = (1..np).find(|&d| np % d == 0 && repeats(d)).unwrap_or(np);
            let mut shot = tiled(model, &red, opts, t_s, j_total - s, np, orbit, &per, transient_contacts, short_stats, rho, it, res);
            shot.orbit_period = own;
            shot.max_multiplier = rho.powf(own as f64 / np as f64);
            return Ok(Attempt { outcome: Ok(Box::new(shot)), extra_stats: extra, tangent_stats: tangent, resume: None });
        }
        if it == shoot.max_iter {
            break;
        }
        if lu.is_none() || res > 0.5 * prev {
            if n_jac == 2 {
                break;
            }
            let map = match flow_map(model, t_c, &xi, np as f64 * period, &[], jacobian_solver) {
                Ok(m) => m,
                Err(e @ GearError::Interrupted { .. }) => return Err(e),
                Err(_) => return failed(Fallback::NoConvergence, extra, &pending, tangent),
            };
            add(&mut tangent, &map.stats);
            n_jac += 1;
            let mut a = red.jacobian(&map.phi);
            rho = spectral_radius(&a, k);
            if !(rho < 1.0) {
                return failed(Fallback::Unstable, extra, &pending, tangent);
            }
            (0..k).for_each(|i| a[i * k + i] -= 1.0);
            lu = Lu::new(&a, k);
        }
        let Some(f) = lu.as_ref() else {
            return failed(Fallback::NoConvergence, extra, &pending, tangent);
        };
        let neg: Vec<f64> = r.iter().map(|v| -v).collect();
        let dy = f.solve(&neg);
        y.iter_mut().zip(&dy).for_each(|(a, b)| *a += b);
        prev = res;
    }
    failed(Fallback::NoConvergence, extra, &pending, tangent)
}

/// The shot point: the orbit's record over `np` periods from `t_c`, repeated
/// over the sampled periods from `t_s = t_c + offset T`.
#[allow(clippy::too_many_arguments)]
fn tiled<M: GearModel + ?Sized>(
    model: &M,
    red: &Reduced,
    opts: &SteadyOptions,
    t_s: f64,
    offset: usize,
    np: usize,
    orbit: SteadyResult,
    per: &[ContactCounter],
    transient_contacts: ContactCounter,
    short_stats: Stats,
    rho: f64,
    iterations: usize,
    residual: f64,
) -> Shot {
    let n = model.dim();
    let drift: Vec<f64> = red.rigid_part(&orbit.final_state).iter().zip(red.rigid_part(&orbit.poincare[..n])).map(|(a, b)| a - b).collect();
    // section point i periods after t_c (i >= 0)
    let point = |i: usize, out: &mut Vec<f64>| {
        let base = &orbit.poincare[(i % np) * n..(i % np + 1) * n];
        let turns = (i / np) as f64;
        out.extend(base.iter().zip(&drift).map(|(b, d)| b + turns * d));
    };
    let mut poincare = Vec::with_capacity(opts.samples * n);
    (0..opts.samples).for_each(|k| point(offset + k, &mut poincare));
    let mut final_state = Vec::with_capacity(n);
    point(offset + opts.samples, &mut final_state);
    let m = opts.series_per_period;
    let nch = opts.channels.len();
    let rows = orbit.series.len() / nch.max(1);
    let mut series = Vec::with_capacity(opts.samples * m * nch);
    if rows > 0 {
        let ch_drift: Vec<f64> = opts.channels.iter().map(|&ch| if ch < n { drift[ch] } else { 0.0 }).collect();
        for r in 0..opts.samples * m {
            let i = offset * m + r;
            let turns = (i / rows) as f64;
            let row = &orbit.series[(i % rows) * nch..(i % rows + 1) * nch];
            series.extend(row.iter().zip(&ch_drift).map(|(v, d)| v + turns * d));
        }
    }
    let mut contacts = model.contact_counter();
    (0..opts.samples).for_each(|k| contacts.add(&per[(offset + k) % np]));
    let steady = SteadyResult {
        t_start: t_s,
        poincare,
        series,
        stats: orbit.stats,
        transient_stats: short_stats,
        final_state,
        // the orbit's own range (neutral motion removed, so the tiles' drift leaves it unchanged)
        state_min: orbit.state_min,
        state_max: orbit.state_max,
    };
    Shot { steady, contacts, transient_contacts, orbit_period: np, max_multiplier: rho, iterations, residual }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;
    use crate::models::{Gear8, Gear8Params};

    fn seed(er: f64) -> Gear8 {
        let mut p = Gear8Params::zhou2015();
        p.er = er;
        Gear8::new(p).unwrap()
    }

    #[test]
    fn an_orbit_the_brute_force_transient_would_not_reach_falls_back_as_slowly_attracting() {
        // the seed at e_r = 1e-5 m (800 r/min) settles on a stable period-1 orbit at |mu| ~ 0.91 per
        // period: after 60 revolutions the brute-force run is still measurably away from it, after
        // 200 it has arrived. The reference is the brute-force run itself: its first sampled section
        // point against the orbit's (same section phase), in the shooting's reduced norm
        let m = seed(1e-5);
        let n = m.dim();
        let x0 = m.static_equilibrium().unwrap();
        let solver = Solver::dop853(&m, 1e-9);
        let jacobian = Solver::dop853(&m, 1e-7);
        let shoot = ShootOptions::default();
        let opts = |revolutions: f64| SteadyOptions {
            transient: revolutions * m.revolution_period(),
            period: m.excitation_period(),
            samples: 8,
            series_per_period: 0,
            channels: vec![0],
            range_every: 1,
        };
        let long = attempt(&m, 0.0, &x0, &opts(200.0), &solver, &solver, &jacobian, &shoot).unwrap();
        let shot = long.outcome.expect("200 revolutions: shot");
        assert_eq!(shot.orbit_period, 1);
        eprintln!("orbit: |mu| = {}, {} Newton iterations, residual {:e}", shot.max_multiplier, shot.iterations, shot.residual);
        assert!(shot.max_multiplier > 0.8 && shot.max_multiplier < 1.0, "{}", shot.max_multiplier);
        let red = Reduced::new(&m).unwrap();
        let orbit = red.reduce(&shot.steady.poincare[..n]);
        let away = |revolutions: f64| {
            let bf = steady::sample(&m, 0.0, &x0, &opts(revolutions), &solver).unwrap();
            let d: Vec<f64> = red.reduce(&bf.poincare[..n]).iter().zip(&orbit).map(|(a, b)| a - b).collect();
            red.norm(&d)
        };
        let (d60, d200) = (away(60.0), away(200.0));
        eprintln!("brute force from the orbit: {d60:e} after 60 revolutions, {d200:e} after 200 (agree_tol {:e})", shoot.agree_tol);
        // measured 4.9e-4 and 3.5e-7 state scales: the brute-force result at 60 revolutions is not the
        // orbit's (a shot point there would not be the brute-force result), at 200 it is, within agree_tol
        assert!(d60 > 100.0 * shoot.agree_tol && d200 < shoot.agree_tol, "{d60:e} {d200:e}");
        let short = attempt(&m, 0.0, &x0, &opts(60.0), &solver, &solver, &jacobian, &shoot).unwrap();
        let why = short.outcome.as_ref().map(|s| (s.max_multiplier, s.residual));
        assert!(matches!(why, Err(Fallback::SlowlyAttracting)), "60 revolutions: {why:?}, not the slowly attracting fallback");
        // the cost of the attempt is reported (its short transient and Newton residuals)
        assert!(short.extra_stats.rhs_evals > 0 && short.tangent_stats.rhs_evals > 0);
    }
}
