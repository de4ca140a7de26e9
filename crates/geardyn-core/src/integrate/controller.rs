//! Step-size control of the adaptive integrator (Hairer, Norsett & Wanner,
//! Solving ODEs I, Sec. II.4 and `dop853.f`), as its own type.
//!
//! With the scaled error `err` of a trial step of size `h` (accept when
//! `err <= 1`) and `fac11 = err^(1/8 - 0.2 BETA)`:
//!
//! - rejected: `h_new = h / min(1 / FAC_MIN, fac11 / SAFETY)`;
//! - accepted: `h_new = h / max(1 / FAC_MAX, min(1 / FAC_MIN, fac11 / err_old^BETA / SAFETY))`
//!   with `err_old` the error of the previous accepted step (at least 1e-4):
//!   Gustafsson's PI stabilisation as in Hairer's codes, `BETA = 0.04`. Right
//!   after a rejection the new step is not larger than the accepted one; after
//!   a step shortened to land on a target it is not smaller than the step
//!   proposed before the shortening;
//! - a trial step with a non-finite error is retried with `h / 10`, at most
//!   [`MAX_NONFINITE_RETRIES`] times in a row.

/// Safety factor.
pub const SAFETY: f64 = 0.9;
/// Smallest step-size ratio h_new / h (Hairer's fac1 = 0.333).
pub const FAC_MIN: f64 = 0.333;
/// Largest step-size ratio h_new / h (Hairer's fac2 = 6).
pub const FAC_MAX: f64 = 6.0;
/// PI stabilisation exponent: h_new = h * SAFETY / (err^(1/8 - 0.2 BETA) * err_old^(-BETA)).
/// With 0.04 the gear model needs 3-5 % fewer RHS evaluations and about half
/// the rejected steps of BETA = 0 (measured at rtol 1e-4 ... 1e-9, e_r 1e-5 ... 4.8e-5).
pub const BETA: f64 = 0.04;
/// Consecutive non-finite trial steps (each with h / 10) before giving up.
pub const MAX_NONFINITE_RETRIES: u32 = 8;

/// The state of the step-size controller between steps.
#[derive(Clone, Debug)]
pub struct StepController {
    /// Exponent of the error (1/8 - 0.2 BETA, order 8 of DOP853).
    expo1: f64,
    /// PI stabilisation exponent (BETA for DOP853).
    beta: f64,
    /// The error of the last accepted step (at least 1e-4), for the PI term.
    err_old: f64,
    /// Whether the last trial step was rejected (or non-finite).
    last_rejected: bool,
    /// Non-finite trial steps in a row.
    nonfinite_tries: u32,
}

impl Default for StepController {
    fn default() -> Self {
        Self::new()
    }
}

impl StepController {
    /// The DOP853 controller (error exponent 1/8) before the first step.
    pub fn new() -> Self {
        Self::for_order(8.0, BETA)
    }

    /// The controller of a method whose error estimate is of order
    /// `order - 1` (error exponent `1 / order`), PI exponent `beta` (0: the
    /// classical controller). RODAS 4(3): `for_order(4.0, 0.0)`.
    pub fn for_order(order: f64, beta: f64) -> Self {
        Self { expo1: 1.0 / order - 0.2 * beta, beta, err_old: 1e-4, last_rejected: false, nonfinite_tries: 0 }
    }

    /// Step size after accepting a step of size `h` with error `err <= 1`.
    /// `landed_from`: `Some(h_proposed)` when the step was shortened to land on a
    /// target from the proposed size `h_proposed` (then the result is at least
    /// `h_proposed`, unless the previous step was rejected).
    #[inline]
    pub fn accept(&mut self, err: f64, h: f64, landed_from: Option<f64>) -> f64 {
        self.nonfinite_tries = 0;
        let fac11 = err.powf(self.expo1);
        let fac = (1.0 / FAC_MAX).max((1.0 / FAC_MIN).min(fac11 / self.err_old.powf(self.beta) / SAFETY));
        self.err_old = err.max(1e-4);
        let mut h_next = h / fac;
        if self.last_rejected {
            h_next = h_next.min(h);
        } else if let Some(h_proposed) = landed_from {
            // A step shortened for a landing says little about the next one.
            h_next = h_next.max(h_proposed);
        }
        self.last_rejected = false;
        h_next
    }

    /// Step size to retry with after rejecting a step of size `h` with error `err > 1`.
    #[inline]
    pub fn reject(&mut self, err: f64, h: f64) -> f64 {
        self.nonfinite_tries = 0;
        self.last_rejected = true;
        let fac11 = err.powf(self.expo1);
        h / (1.0 / FAC_MIN).min(fac11 / SAFETY)
    }

    /// Step size to retry with after a trial step of size `h` with a non-finite
    /// error, or `None` once more than [`MAX_NONFINITE_RETRIES`] came in a row.
    #[inline]
    pub fn non_finite(&mut self, h: f64) -> Option<f64> {
        self.nonfinite_tries += 1;
        if self.nonfinite_tries > MAX_NONFINITE_RETRIES {
            return None;
        }
        self.last_rejected = true;
        Some(0.1 * h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_error_of_one_keeps_the_step_up_to_the_safety_factor() {
        // err = 1, err_old = 1e-4 at the start: fac = 1e-4^(-0.04) / 0.9 = 1.4454 / 0.9
        let mut c = StepController::new();
        let h = c.accept(1.0, 1.0, None);
        let expect = 1.0 / (1.0 / (1e-4f64.powf(BETA)) / SAFETY);
        assert!((h - expect).abs() < 1e-15, "{h} vs {expect}");
        // with err_old = 1 the PI term is neutral: h * 0.9
        assert!((c.accept(1.0, 1.0, None) - SAFETY).abs() < 1e-15);
    }

    #[test]
    fn growth_and_shrink_are_limited() {
        let mut c = StepController::new();
        // a tiny error grows the step by at most FAC_MAX
        assert!((c.accept(1e-30, 2.0, None) - 2.0 * FAC_MAX).abs() < 1e-14);
        // a huge error shrinks a rejected step by at most FAC_MIN
        assert!((c.reject(1e30, 3.0) - 3.0 * FAC_MIN).abs() < 1e-14);
        // an error just above 1 shrinks by err^(1/8 - 0.008) / 0.9 (below 1: less than SAFETY)
        let h = c.reject(2.0, 1.0);
        assert!((h - SAFETY / 2f64.powf(0.125 - 0.2 * BETA)).abs() < 1e-15, "{h}");
    }

    #[test]
    fn after_a_rejection_the_step_does_not_grow() {
        let mut c = StepController::new();
        c.reject(4.0, 1.0);
        assert_eq!(c.accept(1e-12, 0.5, None), 0.5);
        // and the next accepted step may grow again
        assert!(c.accept(1e-12, 0.5, None) > 0.5);
    }

    #[test]
    fn a_landing_step_keeps_the_proposed_size() {
        let mut c = StepController::new();
        c.accept(0.5, 1.0, None);
        // a short landing step of 0.01 from a proposed 1.0: the next proposal is at least 1.0
        assert_eq!(c.accept(1e-3, 0.01, Some(1.0)), 1.0);
        // unless the landing step followed a rejection
        c.reject(3.0, 1.0);
        assert!(c.accept(1e-3, 0.01, Some(1.0)) <= 0.01);
    }

    #[test]
    fn the_pi_term_weighs_in_the_previous_error() {
        // h_new carries err_old^BETA: after a larger previous error the same
        // error gives a larger step (the PI term damps the step-size oscillation)
        let (mut a, mut b) = (StepController::new(), StepController::new());
        a.accept(1e-3, 1.0, None);
        b.accept(0.9, 1.0, None);
        let (ha, hb) = (a.accept(0.01, 1.0, None), b.accept(0.01, 1.0, None));
        // ratio (0.9 / 1e-3)^BETA = 1.3125 (no growth limit reached)
        assert!((hb / ha - (0.9f64 / 1e-3).powf(BETA)).abs() < 1e-12, "{ha} {hb}");
    }

    #[test]
    fn non_finite_steps_are_retried_smaller_a_limited_number_of_times() {
        let mut c = StepController::new();
        let mut h = 1.0;
        for _ in 0..MAX_NONFINITE_RETRIES {
            h = c.non_finite(h).unwrap();
        }
        assert!((h - 1e-8).abs() < 1e-20);
        assert_eq!(c.non_finite(h), None);
        // a finite step in between resets the count
        let mut c = StepController::new();
        for _ in 0..MAX_NONFINITE_RETRIES {
            c.non_finite(1.0).unwrap();
        }
        c.reject(2.0, 1.0);
        assert!(c.non_finite(1.0).is_some());
    }
}
