//! State-event machinery shared by the adaptive integrators: a bracketing root
//! finder that locates the *transition* of a sign classification to adjacent
//! floating-point numbers, and a chatter monitor.
//!
//! Switching functions are classified as `above = g > 0` (as in
//! the sign pattern of a [`crate::model::Mode`]); `g == 0` counts as "not above".
//! The root finder therefore works on the classification, not on `g == 0`: it
//! returns the left-most point it found on the *new* side, so that the state an
//! integrator restarts from is always consistent with the flipped sign.

/// Locates the transition of the classification `f(t) > 0` inside `[a, b]`.
///
/// Preconditions: `a < b`, `(fa > 0) != new_above` (old side at `a`) and
/// `(fb > 0) == new_above` (new side at `b`), with `fa = f(a)`, `fb = f(b)`.
/// Uses the Illinois variant of regula falsi with a bisection safeguard
/// (bisects whenever an interpolation step fails to halve the bracket twice in
/// a row), and stops when the bracket is at most 1-2 ulps wide (or its ends
/// are adjacent floats). Returns `(t, f(t))` with `t` on the new side: the right
/// end of the final bracket. At most `max_iter` evaluations of `f`.
pub fn locate_transition<F: FnMut(f64) -> f64>(
    mut f: F,
    mut a: f64,
    fa: f64,
    mut b: f64,
    fb: f64,
    new_above: bool,
    max_iter: usize,
) -> (f64, f64) {
    debug_assert!(a < b);
    // Interpolation values (the Illinois rule scales the retained one) and the
    // true value at b.
    let (mut ya, mut yb) = (fa, fb);
    let mut fb_true = fb;
    // Which end was replaced last: -1 a, +1 b, 0 none.
    let mut last = 0i8;
    let mut slow = 0u32;
    for _ in 0..max_iter {
        let width = b - a;
        let tol = f64::EPSILON * a.abs().max(b.abs());
        if width <= tol {
            break;
        }
        let mid = a + 0.5 * width;
        if mid <= a || mid >= b {
            break; // adjacent floats
        }
        let mut m = if slow >= 2 || ya == yb {
            mid
        } else {
            // secant through (a, ya), (b, yb)
            b - yb * (width / (yb - ya))
        };
        if !(m > a && m < b) {
            m = mid;
        }
        let fm = f(m);
        if (fm > 0.0) == new_above {
            b = m;
            yb = fm;
            fb_true = fm;
            if last == 1 {
                ya *= 0.5;
            }
            last = 1;
        } else {
            a = m;
            ya = fm;
            if last == -1 {
                yb *= 0.5;
            }
            last = -1;
        }
        if b - a > 0.5 * width {
            slow += 1;
        } else {
            slow = 0;
        }
    }
    (b, fb_true)
}

/// Detects chattering: more than `max_events` events within `window`.
/// Allocates its ring buffer once.
#[derive(Clone, Debug)]
pub struct ChatterMonitor {
    ring: Vec<f64>,
    pos: usize,
    filled: usize,
    window: f64,
}

impl ChatterMonitor {
    /// `max_events == 0` disables the monitor.
    pub fn new(max_events: u64, window: f64) -> Self {
        let cap = if max_events == 0 { 0 } else { max_events as usize + 1 };
        Self { ring: vec![0.0; cap], pos: 0, filled: 0, window }
    }

    /// Records an event at `t` (non-decreasing). Returns `Some(count)` when
    /// `count > max_events` events fall within the window ending at `t`.
    pub fn push(&mut self, t: f64) -> Option<u64> {
        let cap = self.ring.len();
        if cap == 0 {
            return None;
        }
        self.ring[self.pos] = t;
        self.pos = (self.pos + 1) % cap;
        self.filled = (self.filled + 1).min(cap);
        if self.filled == cap {
            let oldest = self.ring[self.pos];
            if t - oldest <= self.window {
                return Some(cap as u64);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transition_of_a_smooth_function_to_round_off() {
        // g = cos(t) - 0.3 has a root at acos(0.3); falling through zero.
        let root = 0.3f64.acos();
        let f = |t: f64| t.cos() - 0.3;
        let mut evals = 0;
        let (t, ft) = locate_transition(
            |t| {
                evals += 1;
                f(t)
            },
            0.0,
            f(0.0),
            2.0,
            f(2.0),
            false,
            200,
        );
        assert!(ft <= 0.0, "must be on the new side");
        assert!((t - root).abs() <= 8.0 * f64::EPSILON, "t = {t}, root = {root}");
        assert!(evals < 40, "{evals} evaluations");
    }

    #[test]
    fn transition_with_a_flat_side_and_rising() {
        // f is 0 on [0, 1] (classified as below) and rises after 1: the
        // transition is at 1 from the right.
        let f = |t: f64| if t <= 1.0 { 0.0 } else { (t - 1.0).powi(3) };
        let (t, ft) = locate_transition(f, 0.0, 0.0, 3.0, 8.0, true, 400);
        assert!(ft > 0.0);
        assert!(t > 1.0 && t - 1.0 < 8.0 * f64::EPSILON, "t = {t}");
    }

    #[test]
    fn transition_of_a_step_function_bisects() {
        let f = |t: f64| if t < 0.123456 { -1.0 } else { 1.0 };
        let (t, _) = locate_transition(f, 0.0, -1.0, 1.0, 1.0, true, 400);
        assert!(t >= 0.123456 && t - 0.123456 < 8.0 * f64::EPSILON * 0.2, "t = {t}");
    }

    #[test]
    fn chatter_monitor_counts_within_window() {
        let mut m = ChatterMonitor::new(3, 1.0);
        assert_eq!(m.push(0.0), None);
        assert_eq!(m.push(0.5), None);
        assert_eq!(m.push(2.0), None);
        assert_eq!(m.push(2.1), None); // 0.0..2.1: 4 events over 2.1 > window
        assert_eq!(m.push(2.2), None); // 0.5..2.2: span 1.7
        assert_eq!(m.push(2.3), Some(4)); // 2.0..2.3: 4 events within 0.3
        let mut off = ChatterMonitor::new(0, 1.0);
        for i in 0..100 {
            assert_eq!(off.push(i as f64 * 1e-12), None);
        }
    }
}
