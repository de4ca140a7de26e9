//! The static transmission error e(t) of a mesh: a mean, one harmonic (the keys
//! `em`, `er`, `phi_m`) and optionally a Fourier series in the harmonics of the mesh
//! frequency (`te_cos`, `te_sin`), all in the phase `theta = w_m t + phi_m`:
//!
//! ```text
//! e(t) = em + er sin(theta) + sum_{n >= 1} (c_n cos(n theta) + s_n sin(n theta)),
//! de/dt = w_m (er cos(theta) + sum_n n (s_n cos(n theta) - c_n sin(n theta))).
//! ```
//!
//! The series is any periodic e(t) over a mesh period, e.g. the loaded TE of a gear
//! pair from its geometry. The rate is the exact derivative (the mesh damping acts on
//! de/dt). One `sin_cos` per evaluation; the higher harmonics follow by the angle-sum
//! recurrence; nothing is allocated. Without a series the value and the rate are the
//! single-harmonic expressions, bit for bit.

use crate::trig;
use crate::error::{GearError, Result};

/// Most harmonics of a series.
pub const MAX_HARMONICS: usize = 10_000;

/// The static transmission error e(t) of one mesh (m).
#[derive(Clone, Debug, PartialEq)]
pub struct StaticTe {
    /// Mean e_m (m).
    pub mean: f64,
    /// Amplitude e_r of the first harmonic `er sin(theta)` (m).
    pub amp: f64,
    /// Mesh circular frequency w_m (rad/s).
    pub w: f64,
    /// Phase phi_m (rad): theta = w_m t + phi_m.
    pub phase: f64,
    /// Cosine and sine coefficients c_n, s_n of harmonics n = 1, 2, ... (m), as long as
    /// each other (the shorter one padded with zeros); empty: no series.
    cos: Box<[f64]>,
    sin: Box<[f64]>,
}

fn invalid(field: &str, value: impl std::fmt::Display, allowed: &str) -> GearError {
    GearError::InvalidParameter { field: field.into(), value: value.to_string(), allowed: allowed.into() }
}

impl StaticTe {
    /// `mean + amp sin(w t + phase)`, the single harmonic.
    pub fn harmonic(mean: f64, amp: f64, w: f64, phase: f64) -> Self {
        Self { mean, amp, w, phase, cos: Box::new([]), sin: Box::new([]) }
    }

    /// The single harmonic plus the series `sum_n cos[n-1] cos(n theta) + sin[n-1] sin(n theta)`
    /// (finite coefficients in m, at most [`MAX_HARMONICS`] of each).
    pub fn new(mean: f64, amp: f64, w: f64, phase: f64, cos: &[f64], sin: &[f64]) -> Result<Self> {
        for (field, c) in [("te_cos", cos), ("te_sin", sin)] {
            if c.len() > MAX_HARMONICS {
                return Err(invalid(field, format!("{} coefficients", c.len()), "allowed at most 10000 harmonics"));
            }
            if let Some(i) = c.iter().position(|v| !v.is_finite()) {
                return Err(invalid(&format!("{field}[{i}]"), c[i], "allowed a finite number (m)"));
            }
        }
        let n = cos.len().max(sin.len());
        let pad = |c: &[f64]| -> Box<[f64]> { (0..n).map(|i| c.get(i).copied().unwrap_or(0.0)).collect() };
        Ok(Self { mean, amp, w, phase, cos: pad(cos), sin: pad(sin) })
    }

    /// Number of harmonics of the series (0: the single harmonic only).
    pub fn harmonics(&self) -> usize {
        self.cos.len()
    }

    /// The series part and its rate at the phase whose sine and cosine are (s, c).
    #[inline]
    fn series(&self, s: f64, c: f64) -> (f64, f64) {
        let (mut e, mut de) = (0.0, 0.0);
        let (mut sn, mut cn) = (s, c);
        for (n, (a, b)) in self.cos.iter().zip(self.sin.iter()).enumerate() {
            let nw = (n + 1) as f64 * self.w;
            e += a * cn + b * sn;
            de += b * nw * cn - a * nw * sn;
            // sin((n + 1) theta + theta), cos((n + 1) theta + theta)
            (sn, cn) = (sn * c + cn * s, cn * c - sn * s);
        }
        (e, de)
    }

    /// e(t) (m).
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        if self.cos.is_empty() {
            return self.mean + self.amp * trig::sin_cos(self.w * t + self.phase).0;
        }
        self.value_rate(t).0
    }

    /// e(t) and de/dt from one `sin_cos`.
    #[inline]
    pub fn value_rate(&self, t: f64) -> (f64, f64) {
        let (s, c) = trig::sin_cos(self.w * t + self.phase);
        let (e, de) = (self.mean + self.amp * s, self.amp * self.w * c);
        if self.cos.is_empty() {
            return (e, de);
        }
        let (es, des) = self.series(s, c);
        (e + es, de + des)
    }

    /// de/dt (m/s).
    #[inline]
    pub fn rate(&self, t: f64) -> f64 {
        if self.cos.is_empty() {
            return self.amp * self.w * trig::sin_cos(self.w * t + self.phase).1;
        }
        self.value_rate(t).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::mesh::Harmonic;
    use std::f64::consts::PI;

    const WM: f64 = 2.0 * PI * 266.0;

    #[test]
    fn one_harmonic_as_a_series_is_the_single_harmonic_bit_for_bit() {
        let (em, er, phi) = (1.5e-6, 3.2e-5, 0.7);
        let single = StaticTe::harmonic(em, er, WM, phi);
        let series = StaticTe::new(em, 0.0, WM, phi, &[], &[er]).unwrap();
        let old = Harmonic { mean: em, amp: er, w: WM, phase: phi };
        let mut worst: f64 = 0.0;
        for i in 0..10_000 {
            let t = -0.01 + i as f64 * 1.37e-6;
            // the shape of the models before the series: the same bits
            assert_eq!(single.value_rate(t), old.value_rate(t));
            assert_eq!(single.value(t), old.value(t));
            assert_eq!(single.rate(t), old.rate(t));
            let (a, b) = (single.value_rate(t), series.value_rate(t));
            worst = worst.max((a.0 - b.0).abs()).max((a.1 - b.1).abs() / WM);
        }
        // measured: 0 (em + 0 s + er s rounds as em + er s; (er w) c the same product)
        assert_eq!(worst, 0.0);
    }

    #[test]
    fn the_series_is_the_sum_of_its_harmonics_and_its_rate_the_derivative() {
        let (c, s) = ([2e-6, -1e-6, 0.0, 4e-7], [5e-6, 3e-7, -2e-7]);
        let te = StaticTe::new(1e-6, 2e-6, WM, 0.3, &c, &s).unwrap();
        assert_eq!(te.harmonics(), 4);
        let direct = |t: f64| {
            let th = WM * t + 0.3;
            let mut e = 1e-6 + 2e-6 * th.sin();
            for n in 0..4 {
                let k = (n + 1) as f64;
                e += c[n] * (k * th).cos() + s.get(n).copied().unwrap_or(0.0) * (k * th).sin();
            }
            e
        };
        let (mut worst_v, mut worst_d): (f64, f64) = (0.0, 0.0);
        let h = 1e-5 / WM; // central differences: truncation h^2 e''' / 6 ~ 1e-12 m/s, rounding ~ 1e-13 m/s
        for i in 0..2000 {
            let t = i as f64 * 7.3e-6;
            let (e, de) = te.value_rate(t);
            assert_eq!(e, te.value(t));
            assert_eq!(de, te.rate(t));
            worst_v = worst_v.max((e - direct(t)).abs());
            let fd = (direct(t + h) - direct(t - h)) / (2.0 * h);
            worst_d = worst_d.max((de - fd).abs());
        }
        // the recurrence against cos/sin of n theta: measured 3.4e-21 m (of 1e-5 m)
        assert!(worst_v < 3e-20, "measured {worst_v}");
        // the rate against central differences: measured 4.5e-12 m/s of a rate ~ 3e-2 m/s
        // (the truncation error h^2 e'''/6 and the rounding of the differences)
        assert!(worst_d < 3e-11, "measured {worst_d}");
    }

    #[test]
    fn bad_coefficients_are_refused_by_field() {
        let e = StaticTe::new(0.0, 0.0, WM, 0.0, &[1e-6, f64::NAN], &[]).unwrap_err();
        assert!(matches!(e, GearError::InvalidParameter { ref field, .. } if field == "te_cos[1]"), "{e:?}");
        let e = StaticTe::new(0.0, 0.0, WM, 0.0, &[], &vec![0.0; MAX_HARMONICS + 1]).unwrap_err();
        assert!(matches!(e, GearError::InvalidParameter { ref field, .. } if field == "te_sin"), "{e:?}");
    }
}
