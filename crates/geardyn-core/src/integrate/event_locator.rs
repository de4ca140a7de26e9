//! State events on any dense output: the tracked signs of the switching
//! functions, the screening of a step for crossings, their bracketing and
//! location (the scipy `ivp.py` way of keeping events apart from the method).
//!
//! After each accepted step [`EventLocator::find`]:
//! 1. compares the signs at the step end with the tracked ones; unless one
//!    differs, screens the step for a double crossing inside it: with the cubic
//!    Hermite model of each `g` from its values and rates at both ends
//!    (models that give [`Model::switching_rates`]: no state evaluation), or at
//!    `interior_samples` interior points of the dense output's cheap estimate;
//! 2. only for a suspect step, prepares the accurate dense output, brackets the
//!    first sign change again on it at the same sample points and locates each
//!    function that changed in that subinterval with [`locate_transition`]; the
//!    earliest root wins.
//!
//! A step that starts at an event of `g_i` and is shorter than 16 ulps of `t`
//! cannot move the state off that surface: a sign change of `g_i` at its end
//! is a round-off artifact and is ignored.

use super::events::locate_transition;
use crate::model::{Mode, Model};

/// The dense output of the step just accepted, `[t, t_new]` with size `h`.
pub trait DenseOutput {
    /// `(t, h, t_new)`: the start, the size and the end (as landed on) of the step.
    fn step(&self) -> (f64, f64, f64);
    /// A cheap estimate of the state at `t + theta h`, for screening only.
    fn estimate(&mut self, theta: f64, out: &mut [f64]);
    /// Makes the accurate interpolant ready (a suspect step is bracketed on it).
    fn prepare_accurate(&mut self);
    /// The accurate state at `tau` in `[t, t_new]`; the step-end state at `t_new`.
    fn state_at(&mut self, tau: f64, out: &mut [f64]);
}

/// Tracked signs and switching-function values between steps, with the
/// workspace of the screening (allocated once).
#[derive(Clone, Debug)]
pub struct EventLocator {
    ns: usize,
    interior: usize,
    rates: bool,
    /// `g` (and rates) at the step start and end.
    g_start: Vec<f64>,
    gd_start: Vec<f64>,
    g_end: Vec<f64>,
    gd_end: Vec<f64>,
    g_prev: Vec<f64>,
    g_cur: Vec<f64>,
    g_tmp: Vec<f64>,
    x_tmp: Vec<f64>,
    /// Tracked signs: bit i set when `g_i > 0` on the current side.
    signs: u64,
    /// Switching function whose event started the current step, if any.
    restart_fn: Option<usize>,
}

impl EventLocator {
    /// Evaluates the switching functions at `(t0, x0)` and takes their signs
    /// as the tracked ones. `interior_samples`: points per step of the
    /// state-sampling screen (models without rates).
    pub fn new<M: Model + ?Sized>(model: &M, t0: f64, x0: &[f64], interior_samples: usize) -> Self {
        let ns = model.n_switch();
        let mut s = Self {
            ns,
            interior: interior_samples,
            rates: false,
            g_start: vec![0.0; ns],
            gd_start: vec![0.0; ns],
            g_end: vec![0.0; ns],
            gd_end: vec![0.0; ns],
            g_prev: vec![0.0; ns],
            g_cur: vec![0.0; ns],
            g_tmp: vec![0.0; ns],
            x_tmp: vec![0.0; x0.len()],
            signs: 0,
            restart_fn: None,
        };
        s.rates = ns > 0 && model.switching_rates(t0, x0, &mut s.g_start, &mut s.gd_start);
        if ns > 0 {
            model.switching(t0, x0, &mut s.g_start);
            s.signs = Mode::signs_of(s.g_start.iter().map(|&g| g > 0.0));
        }
        s
    }

    /// The tracked signs: bit i set when `g_i > 0`.
    pub fn signs(&self) -> u64 {
        self.signs
    }

    /// Whether the model gives the rates of its switching functions (screened by the Hermite model of `g`).
    pub fn has_rates(&self) -> bool {
        self.rates
    }

    /// Evaluates the switching functions (and rates) at the end `(t_new, x_new)` of an accepted step.
    #[inline]
    pub fn at_step_end<M: Model + ?Sized>(&mut self, model: &M, t_new: f64, x_new: &[f64]) {
        if self.rates {
            model.switching_rates(t_new, x_new, &mut self.g_end, &mut self.gd_end);
        } else if self.ns > 0 {
            model.switching(t_new, x_new, &mut self.g_end);
        }
    }

    /// The first crossing of a tracked sign inside the accepted step of
    /// `dense` (after [`Self::at_step_end`]), if any: a time on the new side.
    pub fn find<M: Model + ?Sized, D: DenseOutput>(&mut self, model: &M, dense: &mut D) -> Option<f64> {
        let (t, h, t_new) = dense.step();
        let (ns, m_int, signs) = (self.ns, self.interior, self.signs);
        let above = |i: usize| signs >> i & 1 == 1;
        let restart_fn = self.restart_fn;
        let tiny_step = h <= 16.0 * f64::EPSILON * t.abs();
        let ignored = |i: usize| tiny_step && restart_fn == Some(i);
        let (g_start, gd_start, g_end, gd_end) = (&self.g_start, &self.gd_start, &self.g_end, &self.gd_end);
        let mut suspect = (0..ns).any(|i| !ignored(i) && (g_end[i] > 0.0) != above(i));
        if !suspect && self.rates && m_int > 0 {
            suspect = (0..ns).any(|i| !ignored(i) && hermite_may_cross(g_start[i], gd_start[i], g_end[i], gd_end[i], h, above(i)));
        } else if !suspect && m_int > 0 {
            for q in 1..=m_int {
                let theta = q as f64 / (m_int + 1) as f64;
                dense.estimate(theta, &mut self.x_tmp);
                model.switching(t + theta * h, &self.x_tmp, &mut self.g_cur);
                if (0..ns).any(|i| !ignored(i) && (self.g_cur[i] > 0.0) != above(i)) {
                    suspect = true;
                    break;
                }
            }
        }
        if !suspect {
            return None;
        }
        dense.prepare_accurate();
        // Bracket the first sign change on the accurate dense output.
        let (g_prev, g_cur, g_tmp, x_tmp) = (&mut self.g_prev, &mut self.g_cur, &mut self.g_tmp, &mut self.x_tmp);
        g_prev.copy_from_slice(g_start);
        let mut t_prev = t;
        let mut best: Option<f64> = None;
        for q in 1..=m_int + 1 {
            let tq = if q == m_int + 1 {
                g_cur.copy_from_slice(g_end);
                t_new
            } else {
                let tq = t + (q as f64 / (m_int + 1) as f64) * h;
                dense.state_at(tq, x_tmp);
                model.switching(tq, x_tmp, g_cur);
                tq
            };
            let mut found = false;
            for i in 0..ns {
                if ignored(i) || (g_cur[i] > 0.0) == above(i) {
                    continue;
                }
                found = true;
                let root = if (g_prev[i] > 0.0) != above(i) {
                    // Left end already on the new side (after an ignored
                    // round-off artifact): the crossing is at the start.
                    t_prev
                } else {
                    let mut gi = |tau: f64| {
                        dense.state_at(tau, x_tmp);
                        model.switching(tau, x_tmp, g_tmp);
                        g_tmp[i]
                    };
                    locate_transition(&mut gi, t_prev, g_prev[i], tq, g_cur[i], !above(i), 200).0
                };
                if best.map_or(true, |b| root < b) {
                    best = Some(root);
                }
            }
            if found {
                break;
            }
            std::mem::swap(g_prev, g_cur);
            t_prev = tq;
        }
        best
    }

    /// The step ended normally: its end values become the start values.
    #[inline]
    pub fn step_done(&mut self) {
        std::mem::swap(&mut self.g_start, &mut self.g_end);
        std::mem::swap(&mut self.gd_start, &mut self.gd_end);
        self.restart_fn = None;
    }

    /// The integration restarts at an event at `(t, x)`: evaluates the
    /// switching functions there (then flip the tracked signs with
    /// [`Self::flip_if_changed`] and name the function that started the step
    /// with [`Self::restarted_by`]).
    pub fn restart_values<M: Model + ?Sized>(&mut self, model: &M, t: f64, x: &[f64]) {
        if self.rates {
            model.switching_rates(t, x, &mut self.g_start, &mut self.gd_start);
        } else {
            model.switching(t, x, &mut self.g_start);
        }
    }

    /// Flips the tracked sign of `g_j` if its start value (after
    /// [`Self::step_done`] or [`Self::restart_values`]) lies on the other side;
    /// returns the new sign (`g_j > 0`) if it did.
    #[inline]
    pub fn flip_if_changed(&mut self, j: usize) -> Option<bool> {
        let new_above = self.g_start[j] > 0.0;
        if new_above != (self.signs >> j & 1 == 1) {
            self.signs ^= 1 << j;
            Some(new_above)
        } else {
            None
        }
    }

    /// Names the switching function whose event starts the next step (for the round-off rule).
    pub fn restarted_by(&mut self, i: Option<usize>) {
        self.restart_fn = i;
    }
}

/// Screens one step for a crossing of a switching function from its values
/// and rates at both ends: the cubic Hermite model `p` of `g` on the step is
/// "suspect" if it reaches the other side of zero, or comes within a margin of
/// it (5 % of its own variation over the step, covering the model's error),
/// anywhere in the step, including between the ends (double crossings).
pub(crate) fn hermite_may_cross(g0: f64, d0: f64, g1: f64, d1: f64, h: f64, above: bool) -> bool {
    // orient so that the tracked side is positive
    let s = if above { 1.0 } else { -1.0 };
    let (a0, a1, m0, m1) = (s * g0, s * g1, s * d0 * h, s * d1 * h);
    // p(u) = a0 h00 + m0 h10 + a1 h01 + m1 h11, u in [0, 1]
    let c3 = 2.0 * a0 + m0 - 2.0 * a1 + m1;
    let c2 = -3.0 * a0 - 2.0 * m0 + 3.0 * a1 - m1;
    let c1 = m0;
    let c0 = a0;
    let p = |u: f64| ((c3 * u + c2) * u + c1) * u + c0;
    let variation = (a1 - a0).abs() + 0.25 * (m0.abs() + m1.abs());
    let margin = 0.05 * variation;
    let mut lowest = a0.min(a1);
    // extrema: p'(u) = 3 c3 u^2 + 2 c2 u + c1 = 0
    let (qa, qb, qc) = (3.0 * c3, 2.0 * c2, c1);
    if qa.abs() > 1e-300 {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let r = disc.sqrt();
            for u in [(-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa)] {
                if u > 0.0 && u < 1.0 {
                    lowest = lowest.min(p(u));
                }
            }
        }
    } else if qb.abs() > 1e-300 {
        let u = -qc / qb;
        if u > 0.0 && u < 1.0 {
            lowest = lowest.min(p(u));
        }
    }
    lowest <= margin
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact flow of x' = 1 from x(t) = t as a dense output, with a cheap
    /// estimate that is off by `estimate_error`, counting its evaluations.
    struct Line {
        t: f64,
        h: f64,
        estimate_error: f64,
        accurate: bool,
        evals: usize,
    }
    impl DenseOutput for Line {
        fn step(&self) -> (f64, f64, f64) {
            (self.t, self.h, self.t + self.h)
        }
        fn estimate(&mut self, theta: f64, out: &mut [f64]) {
            out[0] = self.t + theta * self.h + self.estimate_error;
        }
        fn prepare_accurate(&mut self) {
            self.accurate = true;
        }
        fn state_at(&mut self, tau: f64, out: &mut [f64]) {
            assert!(self.accurate, "bracketing before prepare_accurate");
            self.evals += 1;
            out[0] = tau;
        }
    }

    /// g = 0.01 - (x - c)^2: positive only on (c - 0.1, c + 0.1); with rates if `rates`.
    struct Window {
        c: f64,
        rates: bool,
    }
    impl Model for Window {
        fn dim(&self) -> usize {
            1
        }
        fn n_switch(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, _x: &[f64], _mode: Mode, dx: &mut [f64]) {
            dx[0] = 1.0;
        }
        fn switching(&self, _t: f64, x: &[f64], g: &mut [f64]) {
            g[0] = 0.01 - (x[0] - self.c) * (x[0] - self.c);
        }
        fn switching_rates(&self, t: f64, x: &[f64], g: &mut [f64], gd: &mut [f64]) -> bool {
            if self.rates {
                self.switching(t, x, g);
                gd[0] = -2.0 * (x[0] - self.c);
            }
            self.rates
        }
    }

    fn line(t: f64, h: f64) -> Line {
        Line { t, h, estimate_error: 0.0, accurate: false, evals: 0 }
    }

    fn run(model: &Window, dense: &mut Line, interior: usize) -> Option<f64> {
        let (t, _, t_new) = dense.step();
        let mut loc = EventLocator::new(model, t, &[t], interior);
        loc.at_step_end(model, t_new, &[t_new]);
        loc.find(model, dense)
    }

    #[test]
    fn a_crossing_at_the_step_end_is_located_on_the_new_side() {
        // g rises through 0 at x = 0.4 inside [0, 0.5]
        let m = Window { c: 0.5, rates: false };
        let mut d = line(0.0, 0.5);
        let root = run(&m, &mut d, 3).unwrap();
        let mut g = [0.0];
        m.switching(root, &[root], &mut g);
        assert!(g[0] > 0.0, "on the new side");
        assert!((root - 0.4).abs() < 4.0 * f64::EPSILON, "{root}");
        // the bracket was narrowed on the accurate output, to ulps in few evaluations (measured 8)
        assert!(d.evals > 3 && d.evals < 60, "{} evaluations", d.evals);
    }

    #[test]
    fn a_double_crossing_inside_a_step_is_found_by_the_screen() {
        // g positive only on (0.4, 0.6), both ends of [0, 1] negative
        for rates in [false, true] {
            let m = Window { c: 0.5, rates };
            let mut d = line(0.0, 1.0);
            let root = run(&m, &mut d, 3).unwrap();
            assert!((root - 0.4).abs() < 4.0 * f64::EPSILON, "rates {rates}: {root}");
            // without interior samples the step looks clear
            let mut d = line(0.0, 1.0);
            assert_eq!(run(&m, &mut d, 0), None, "rates {rates}");
            assert!(!d.accurate, "a clear step does not build the accurate output");
        }
    }

    #[test]
    fn the_cheap_estimate_only_screens() {
        // an estimate that wrongly shows the window: suspect, but the accurate output has no crossing
        let m = Window { c: 5.0, rates: false };
        let mut d = Line { estimate_error: 4.5, ..line(0.0, 1.0) };
        assert_eq!(run(&m, &mut d, 3), None);
        assert!(d.accurate, "a suspect step is bracketed on the accurate output");
        // a clear step is never evaluated accurately
        let mut d = line(0.0, 1.0);
        assert_eq!(run(&m, &mut d, 3), None);
        assert!(!d.accurate && d.evals == 0);
    }

    #[test]
    fn signs_flip_at_restarts_and_a_tiny_step_after_an_event_is_not_one() {
        let m = Window { c: 0.5, rates: false };
        let mut loc = EventLocator::new(&m, 0.0, &[0.0], 3);
        assert_eq!(loc.signs(), 0);
        loc.restart_values(&m, 0.45, &[0.45]);
        assert_eq!(loc.flip_if_changed(0), Some(true));
        assert_eq!((loc.signs(), loc.flip_if_changed(0)), (1, None));
        loc.restarted_by(Some(0));
        // a step of a few ulps from the event whose end reads the old side: ignored
        let t = 0.45;
        let h = 4.0 * f64::EPSILON * t;
        let mut d = line(t, h);
        loc.at_step_end(&m, t + h, &[0.0]); // as if round-off put the end on the old side
        assert_eq!(loc.find(&m, &mut d), None);
        // the same after a normal step is a crossing at the step start's side
        loc.restarted_by(None);
        let mut d = line(t, h);
        assert!(loc.find(&m, &mut d).is_some());
    }

    #[test]
    fn hermite_screen_sees_double_crossings_and_clear_steps() {
        // g from +1 down to about -0.2 and back to +1 within the step (double crossing)
        assert!(hermite_may_cross(1.0, -4.8, 1.0, 4.8, 1.0, true));
        // far from zero, monotone: clear
        assert!(!hermite_may_cross(1.0, -0.1, 0.9, -0.1, 1.0, true));
        // sign change at the end
        assert!(hermite_may_cross(0.1, -1.0, -0.1, -1.0, 0.2, true));
        // the tracked side is negative
        assert!(!hermite_may_cross(-1.0, 0.1, -0.9, 0.1, 1.0, false));
    }
}
