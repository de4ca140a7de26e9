//! The flow map over a time interval and its full fundamental matrix (the
//! monodromy matrix when the interval is a period of the excitation): the
//! building block of shooting for periodic orbits and of their Floquet
//! multipliers.
//!
//! The state is integrated with `n` tangent vectors, one per state component
//! ([`Variational`]: the piecewise Jacobian of the frozen mode, and the
//! saltation matrix at every crossing of a switching surface, as in the
//! tangent Lyapunov method, but never re-orthonormalised). Tangent vector `j`
//! starts as `scale_j e_j` (one state scale along component `j`), so that every
//! column is of order one in the scaled norm the step-size control uses; the
//! fundamental matrix is `Phi[:, j] = v_j(t1) / scale_j`.
//!
//! Only an integrator that locates the state events can apply the saltation
//! matrices: the map is refused with a fixed-step RK4 solver.

// Negated comparisons are deliberate: they reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::variational::{Variational, MAX_DIM};
use crate::error::{GearError, Result};
use crate::integrate::{Observer, Stats};
use crate::model::Model;
use crate::solve::{propagate, Solver};

/// A state event along the map: switching function `switch` changed sign at
/// `t` (`rising`: from negative to positive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapEvent {
    pub t: f64,
    pub switch: usize,
    pub rising: bool,
}

/// The flow map from `(t0, x0)` over `duration`, with its derivative.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FlowMap {
    /// The state at `t0 + duration`.
    pub x: Vec<f64>,
    /// The fundamental matrix `d x(t0 + duration) / d x0`, `n x n` row-major
    /// (`phi[i * n + j] = d x_i / d x0_j`); with tangent columns chosen
    /// ([`flow_map_columns`]) only those, `n x k` (`phi[i * k + j] = d x_i / d x0_{c_j}`).
    pub phi: Vec<f64>,
    /// The state events along the way, in time order.
    pub events: Vec<MapEvent>,
    /// The requested output times that were reached (those in `[t0, t0 + duration]`).
    pub t: Vec<f64>,
    /// The states at `t`, row-major (`t.len() x n`).
    pub states: Vec<f64>,
    /// Integration counters (of the augmented system).
    pub stats: Stats,
}

/// Collects the events and the states (first `n` components) at the requested times.
struct MapObserver<'a> {
    n: usize,
    wanted: &'a [f64],
    next: usize,
    t: Vec<f64>,
    states: Vec<f64>,
    events: Vec<MapEvent>,
}

impl Observer for MapObserver<'_> {
    fn observe(&mut self, t: f64, z: &[f64]) {
        // outputs arrive in time order: (t0, x0) first, then the t_eval points, then t_end
        while self.next < self.wanted.len() && self.wanted[self.next] < t {
            self.next += 1;
        }
        if self.next < self.wanted.len() && self.wanted[self.next] == t {
            self.t.push(t);
            self.states.extend_from_slice(&z[..self.n]);
            self.next += 1;
        }
    }
    fn on_event(&mut self, t: f64, _z: &[f64], i: usize, rising: bool) {
        self.events.push(MapEvent { t, switch: i, rising });
    }
}

/// The flow map of `model` from `(t0, x0)` over `duration` (> 0) with its
/// fundamental matrix, the state events and the states at the sorted times
/// `t_eval` (those outside `[t0, t0 + duration]` are skipped). `solver` must
/// be DOP853 (it locates the events where the saltation matrices apply); its
/// relative tolerance applies to the state and the tangent vectors alike.
pub fn flow_map<M: Model + ?Sized>(model: &M, t0: f64, x0: &[f64], duration: f64, t_eval: &[f64], solver: &Solver) -> Result<FlowMap> {
    flow_map_columns(model, t0, x0, duration, t_eval, solver, None, None)
}

/// [`flow_map`] with the tangent vectors of the state components `columns`
/// only (None: all of them, in order), so that `phi` holds those columns of
/// the fundamental matrix (`n x k`), and the tangent vectors propagated by the
/// model's closed-form product above `exact_above` state scales (None: the
/// default [`super::variational::EXACT_ABOVE_SCALES`]; 0: always where the
/// model has one). `flow_map` is this with `None, None`, bit for bit.
#[allow(clippy::too_many_arguments)]
pub fn flow_map_columns<M: Model + ?Sized>(model: &M, t0: f64, x0: &[f64], duration: f64, t_eval: &[f64], solver: &Solver,
                                           columns: Option<&[usize]>, exact_above: Option<f64>) -> Result<FlowMap> {
    let n = model.dim();
    if x0.len() != n {
        return Err(GearError::InvalidArgument(format!("x0 has {} components, the model has {n}", x0.len())));
    }
    if n > MAX_DIM {
        return Err(GearError::InvalidArgument(format!("the flow map supports models up to {MAX_DIM} states, this one has {n}")));
    }
    if !(duration > 0.0 && duration.is_finite()) {
        return Err(GearError::InvalidArgument(format!("duration = {duration}: allowed a finite value > 0")));
    }
    match solver {
        Solver::Dop853(_) => {}
        Solver::Rk4(_) => return Err(GearError::InvalidArgument("method = rk4: the flow map needs 'dop853' (it locates the contact events)".into())),
        Solver::Rodas(_) | Solver::Auto(_) => {
            return Err(GearError::InvalidArgument(format!("method = {}: the flow map needs 'dop853' (RODAS would form the Jacobian of the n (n + 1) variational equations at every step)", solver.name())));
        }
    }
    if t_eval.windows(2).any(|w| !(w[0] < w[1])) || t_eval.iter().any(|v| !v.is_finite()) {
        return Err(GearError::InvalidArgument("t_eval: allowed finite times in increasing order".into()));
    }
    let all: Vec<usize> = (0..n).collect();
    let cols = columns.unwrap_or(&all);
    if let Some(&c) = cols.iter().find(|&&c| c >= n) {
        return Err(GearError::InvalidArgument(format!("columns: state component {c} does not exist, allowed 0 .. {}", n - 1)));
    }
    let k = cols.len();
    let t1 = t0 + duration;
    let mut var = Variational::new(model, k, true);
    if let Some(e) = exact_above {
        var.exact_above = e;
    }
    let mut scale = vec![1.0; n];
    model.state_scale(&mut scale);
    let mut z = vec![0.0; n * (1 + k)];
    z[..n].copy_from_slice(x0);
    for (j, &c) in cols.iter().enumerate() {
        z[n * (1 + j) + c] = scale[c];
    }
    let wanted: Vec<f64> = t_eval.iter().copied().filter(|&t| t >= t0 && t <= t1).collect();
    let inside: Vec<f64> = wanted.iter().copied().filter(|&t| t > t0 && t < t1).collect();
    let solver = solver.for_model(&var).with_t_eval(if inside.is_empty() { vec![t1] } else { inside });
    let mut obs = MapObserver { n, wanted: &wanted, next: 0, t: Vec::new(), states: Vec::new(), events: Vec::new() };
    let stats = propagate(&var, t0, &mut z, t1, &solver, &mut obs)?;
    let mut phi = vec![0.0; n * k];
    for (j, &c) in cols.iter().enumerate() {
        for i in 0..n {
            phi[i * k + j] = z[n * (1 + j) + i] / scale[c];
        }
    }
    if let Some(k) = phi.iter().position(|v| !v.is_finite()) {
        return Err(GearError::NonFinite { t: t1, component: n + k });
    }
    let MapObserver { t, states, events, .. } = obs;
    Ok(FlowMap { x: z[..n].to_vec(), phi, events, t, states, stats })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::NoObserver;
    use crate::models::reference::{BacklashOscillator, TwoMeshes};
    use crate::models::{Gear8, Gear8Params};

    /// Central differences of the flow map, one column per state (step `eps`
    /// state scales), and the scaled error of `phi` against them: the largest
    /// column error over the largest column norm.
    fn error_against_differences<M: Model>(m: &M, t0: f64, x0: &[f64], duration: f64, phi: &[f64], eps: f64) -> f64 {
        let n = m.dim();
        let mut scale = vec![1.0; n];
        m.state_scale(&mut scale);
        let fine = Solver::dop853(m, 1e-13);
        let (mut worst, mut largest) = (0.0f64, 0.0f64);
        for j in 0..n {
            let (mut xp, mut xm) = (x0.to_vec(), x0.to_vec());
            xp[j] += eps * scale[j];
            xm[j] -= eps * scale[j];
            let h = xp[j] - xm[j]; // the step the rounded states really differ by
            propagate(m, t0, &mut xp, t0 + duration, &fine, &mut NoObserver).unwrap();
            propagate(m, t0, &mut xm, t0 + duration, &fine, &mut NoObserver).unwrap();
            let (mut e2, mut c2) = (0.0, 0.0);
            for i in 0..n {
                let fd = (xp[i] - xm[i]) / h * scale[j] / scale[i];
                let mine = phi[i * n + j] * scale[j] / scale[i];
                e2 += (fd - mine) * (fd - mine);
                c2 += fd * fd;
            }
            worst = worst.max(e2.sqrt());
            largest = largest.max(c2.sqrt());
        }
        worst / largest
    }

    #[test]
    fn fundamental_matrix_of_two_meshes_matches_the_flow_map_across_impacts() {
        let m = TwoMeshes([
            BacklashOscillator { k: 1.0, c: 0.2, b: 1.0, fm: 0.6, fa: 0.5, w: 0.5 },
            BacklashOscillator { k: 2.0, c: 0.3, b: 0.3, fm: 0.0, fa: 1.0, w: 1.3 },
        ]);
        let x0 = [1.6, 0.0, 0.1, 0.0];
        let map = flow_map(&m, 0.0, &x0, 12.0, &[0.0, 6.0, 12.0, 20.0], &Solver::dop853(&m, 1e-12)).unwrap();
        assert!(map.events.iter().any(|e| e.switch < 2) && map.events.iter().any(|e| e.switch >= 2), "{:?}", map.events);
        let err = error_against_differences(&m, 0.0, &x0, 12.0, &map.phi, 1e-6);
        eprintln!("two meshes: Phi vs flow-map differences {err:e}, {} events", map.events.len());
        assert!(err < 2e-8, "{err:e}"); // measured 4.0e-9 (the noise of the differences: 1e-13 / 1e-6)
        // the state is the plain integration's, the outputs those asked for in the interval
        let mut x = x0;
        propagate(&m, 0.0, &mut x, 12.0, &Solver::dop853(&m, 1e-12), &mut NoObserver).unwrap();
        assert!((0..4).all(|i| (x[i] - map.x[i]).abs() < 1e-9), "{x:?} vs {:?}", map.x);
        assert_eq!(map.t, vec![0.0, 6.0, 12.0]);
        assert_eq!(&map.states[..4], &x0);
        assert_eq!(&map.states[8..], &map.x[..]);
        // without contact changes, one linear oscillator: Phi is its exact transition matrix
        let lin = crate::models::reference::LinearOscillator { wn: 1.3, zeta: 0.05 };
        let map = flow_map(&lin, 0.0, &[1.0, 0.0], 2.0, &[], &Solver::dop853(&lin, 1e-12)).unwrap();
        let (c0, c1) = (lin.exact(2.0, 1.0, 0.0), lin.exact(2.0, 0.0, 1.0));
        let exact = [c0[0], c1[0], c0[1], c1[1]];
        let e = (0..4).map(|k| (map.phi[k] - exact[k]).abs()).fold(0.0, f64::max);
        eprintln!("linear oscillator: Phi vs the exact transition matrix {e:e}");
        assert!(e < 1e-11, "linear oscillator: {e:e}"); // measured 1.8e-12
        assert!(map.t.is_empty() && map.events.is_empty());
    }

    #[test]
    fn fundamental_matrix_of_the_seed_matches_the_flow_map_across_impacts() {
        // the seed at e_r = 4.8e-5 (impacts) with strong contact damping (a
        // large force jump at contact changes), over two mesh periods with events
        let mut p = Gear8Params::zhou2015();
        (p.er, p.cm) = (4.8e-5, 4e4);
        let m = Gear8::new(p).unwrap();
        let tm = m.mesh_period();
        let mut x = m.static_equilibrium().unwrap().to_vec();
        let base = Solver::dop853(&m, 1e-12);
        let mut t0 = 0.0;
        let map = loop {
            let map = flow_map(&m, t0, &x, 2.0 * tm, &[], &base).unwrap();
            if map.events.len() >= 2 {
                break map;
            }
            assert!(t0 < 2000.0 * tm, "no contact events found");
            x = map.x;
            t0 += 2.0 * tm;
        };
        let err = error_against_differences(&m, t0, &x, 2.0 * tm, &map.phi, 1e-6);
        eprintln!("seed: Phi vs flow-map differences {err:e}, {} events", map.events.len());
        assert!(err < 1e-8, "{err:e}"); // measured 1.1e-9
        // the events are those of the plain run
        struct Ev(Vec<f64>);
        impl Observer for Ev {
            fn observe(&mut self, _t: f64, _x: &[f64]) {}
            fn on_event(&mut self, t: f64, _x: &[f64], _i: usize, _r: bool) {
                self.0.push(t);
            }
        }
        let mut ev = Ev(Vec::new());
        let mut y = x.clone();
        propagate(&m, t0, &mut y, t0 + 2.0 * tm, &base, &mut ev).unwrap();
        assert_eq!(ev.0.len(), map.events.len());
        let dt = ev.0.iter().zip(&map.events).map(|(a, b)| (a - b.t).abs()).fold(0.0, f64::max);
        assert!(dt < 1e-9 * tm, "event times differ by {dt:e} s");
    }

    #[test]
    fn bad_arguments_are_named() {
        let m = BacklashOscillator { k: 1.0, c: 0.2, b: 1.0, fm: 0.6, fa: 0.5, w: 0.5 };
        let d = Solver::dop853(&m, 1e-9);
        for (dur, solver, t_eval, says) in [
            (0.0, d.clone(), vec![], "duration = 0"),
            (1.0, Solver::rk4(0.01), vec![], "needs 'dop853'"),
            (1.0, d.clone(), vec![0.5, 0.2], "t_eval"),
        ] {
            match flow_map(&m, 0.0, &[0.0, 0.0], dur, &t_eval, &solver) {
                Err(GearError::InvalidArgument(msg)) => assert!(msg.contains(says), "{msg}"),
                other => panic!("{other:?}"),
            }
        }
        assert!(flow_map(&m, 0.0, &[0.0], 1.0, &[], &d).is_err());
    }
}
