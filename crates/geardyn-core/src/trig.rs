//! sin and cos of an excitation phase, evaluated in every right-hand side.
//!
//! The models evaluate sin and cos of phases `w t` (the gears' nominal angles,
//! the mesh and transmission-error harmonics) several times per right-hand-side
//! evaluation. The C library's `sincos` took 17 % of a Fig. 5 sweep's samples
//! (perf, 8 points of the seed), more than the model's own arithmetic. [`sin_cos`]
//! does the same in about half the time for the arguments the models meet
//! (`|x| < 8e5` rad: a phase of 1000 rad/s for 800 s), and passes every other
//! argument to the C library:
//!
//! * the argument reduced by `pi/2` (Cody and Waite): `r = x - k pi/2` with
//!   `pi/2` split into a 33-bit head, exact when multiplied by `|k| < 2^20`, and
//!   a tail, so that `r` carries an absolute error near `1e-16 |r|` + 1e-20;
//! * sin and cos of `|r| <= pi/4` from their Taylor polynomials (to `r^17` and
//!   `r^18`: truncation below `1e-19`), in Horner form;
//! * the quadrant `k mod 4` from the low bits of the rounded `k`.
//!
//! Each value is within 2 ulp of 1 of the C library's (tested over 10^6
//! arguments; measured 1.0 ulp), which is itself within an ulp of the exact value.

use std::f64::consts::FRAC_2_PI;

/// `pi/2` rounded to 33 significant bits: `k * PIO2_HI` is exact for `|k| < 2^20`.
const PIO2_HI: f64 = 1.570_796_326_734_125_614_17;
/// `pi/2 - PIO2_HI`, rounded.
const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11;
/// `1.5 * 2^52`: adding it rounds a number below `2^51` to an integer, held in the low mantissa bits.
const ROUND: f64 = 6_755_399_441_055_744.0;
/// Beyond this argument the C library's `sin_cos` (whose reduction keeps every bit of pi).
const LIMIT: f64 = 8.0e5;

/// `(sin x, cos x)`, within 2 ulp of 1 of `x.sin_cos()` (module documentation).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if !(x.abs() < LIMIT) {
        return x.sin_cos();
    }
    let kf = x * FRAC_2_PI + ROUND;
    let quadrant = kf.to_bits() & 3;
    let k = kf - ROUND;
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let r2 = r * r;
    let s = r + r * r2
        * (-1.0 / 6.0
            + r2 * (1.0 / 120.0
                + r2 * (-1.0 / 5_040.0
                    + r2 * (1.0 / 362_880.0
                        + r2 * (-1.0 / 39_916_800.0
                            + r2 * (1.0 / 6_227_020_800.0 + r2 * (-1.0 / 1_307_674_368_000.0 + r2 * (1.0 / 355_687_428_096_000.0))))))));
    let c = 1.0 - 0.5 * r2
        + r2 * r2
            * (1.0 / 24.0
                + r2 * (-1.0 / 720.0
                    + r2 * (1.0 / 40_320.0
                        + r2 * (-1.0 / 3_628_800.0
                            + r2 * (1.0 / 479_001_600.0
                                + r2 * (-1.0 / 87_178_291_200.0 + r2 * (1.0 / 20_922_789_888_000.0 + r2 * (-1.0 / 6_402_373_705_728_000.0))))))));
    match quadrant {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest difference from the C library's values over `xs`, in units of f64::EPSILON.
    fn worst(xs: impl Iterator<Item = f64>) -> f64 {
        xs.map(|x| {
            let ((s, c), (s0, c0)) = (sin_cos(x), x.sin_cos());
            ((s - s0).abs().max((c - c0).abs())) / f64::EPSILON
        })
        .fold(0.0, f64::max)
    }

    #[test]
    fn within_two_ulp_of_one_of_the_c_library_over_the_models_arguments() {
        // phases of a sweep: w t for w ~ 84 rad/s (800 r/min) and 1e3 rad/s over 1000 s, both signs
        let a = worst((0..500_000).map(|i| i as f64 * 0.1681 * 1.000_000_1));
        let b = worst((0..500_000).map(|i| -(i as f64) * 1.599_3));
        // near the quadrant boundaries, where r is small or near pi/4
        let c = worst((1..20_000).flat_map(|k| {
            let x = k as f64 * std::f64::consts::FRAC_PI_2;
            [x, x + 1e-9, x - 1e-9, x + 0.785, x - 0.785]
        }));
        // measured: 1.0, 1.0, 1.0
        eprintln!("worst differences (eps): {a} {b} {c}");
        assert!(a <= 2.0 && b <= 2.0 && c <= 2.0, "{a} {b} {c}");
    }

    #[test]
    fn exact_where_the_c_library_is_exact_and_passes_other_arguments_to_it() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        for x in [8.0e5, -1e7, 1e300, f64::MAX] {
            assert_eq!(sin_cos(x), x.sin_cos());
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }
}
