//! Small dense matrices of the shooting: an LU factorisation with partial
//! pivoting (Newton's linear systems) and the spectral radius (the largest
//! Floquet multiplier modulus), row-major `k x k`.

/// An LU factorisation `P A = L U` with partial pivoting.
#[derive(Clone, Debug)]
pub struct Lu {
    k: usize,
    lu: Vec<f64>,
    piv: Vec<usize>,
}

impl Lu {
    /// Factorises `a` (`k x k`); `None` if a pivot is exactly zero or not finite.
    pub fn new(a: &[f64], k: usize) -> Option<Self> {
        let mut lu = Self::with_size(k);
        lu.factor(a).then_some(lu)
    }

    /// The workspace of a `k x k` factorisation (not yet factorised: factorise
    /// with [`Lu::factor`] before solving).
    pub fn with_size(k: usize) -> Self {
        Self { k, lu: vec![0.0; k * k], piv: (0..k).collect() }
    }

    /// Factorises `a` (`k x k`, row-major) in this workspace without
    /// allocating; false if a pivot is exactly zero or not finite (the
    /// factorisation is then unusable).
    pub fn factor(&mut self, a: &[f64]) -> bool {
        let k = self.k;
        let lu = &mut self.lu;
        lu.copy_from_slice(&a[..k * k]);
        for (i, p) in self.piv.iter_mut().enumerate() {
            *p = i;
        }
        for c in 0..k {
            let mut p = c;
            let mut best = lu[c * k + c].abs();
            for i in c + 1..k {
                let v = lu[i * k + c].abs();
                // the last of equal maxima, as `Iterator::max_by` picks
                if v.total_cmp(&best).is_ge() {
                    (p, best) = (i, v);
                }
            }
            let pivot = lu[p * k + c];
            if pivot == 0.0 || !pivot.is_finite() {
                return false;
            }
            if p != c {
                for j in 0..k {
                    lu.swap(p * k + j, c * k + j);
                }
                self.piv.swap(p, c);
            }
            let (top, below) = lu.split_at_mut((c + 1) * k);
            let row_c = &top[c * k..];
            for row in below.chunks_exact_mut(k) {
                let f = row[c] / pivot;
                row[c] = f;
                for j in c + 1..k {
                    row[j] -= f * row_c[j];
                }
            }
        }
        true
    }

    /// The solution `x` of `A x = b`.
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; self.k];
        self.solve_into(b, &mut x);
        x
    }

    /// The solution of `A x = b` written into `x` (`b` and `x` distinct,
    /// `k` long each), without allocating.
    pub fn solve_into(&self, b: &[f64], x: &mut [f64]) {
        let k = self.k;
        for (xi, &p) in x.iter_mut().zip(&self.piv) {
            *xi = b[p];
        }
        for i in 0..k {
            for j in 0..i {
                x[i] -= self.lu[i * k + j] * x[j];
            }
        }
        for i in (0..k).rev() {
            for j in i + 1..k {
                x[i] -= self.lu[i * k + j] * x[j];
            }
            x[i] /= self.lu[i * k + i];
        }
    }
}

/// Squarings of [`spectral_radius`]: `||A^(2^s)||^(2^-s)` approaches the
/// spectral radius from above with a relative error of about
/// `ln(C (2^s)^d) / 2^s` (`C` the condition of the eigenvector basis, `d`
/// the largest Jordan block less one): below 1e-7 for `C` up to 1e100.
pub const SQUARINGS: u32 = 40;

/// The spectral radius of `a` (`k x k`) by Gelfand's formula,
/// `rho = lim ||A^m||^(1/m)`, with `m = 2^SQUARINGS` reached by repeated
/// squaring, normalised after each product (no overflow, no underflow).
/// Complex pairs and repeated eigenvalues need no special treatment. NaN if
/// `a` has a non-finite entry.
pub fn spectral_radius(a: &[f64], k: usize) -> f64 {
    if k == 0 {
        return 0.0;
    }
    if a.iter().any(|v| !v.is_finite()) {
        return f64::NAN;
    }
    let mut b = a.to_vec();
    let mut tmp = vec![0.0; k * k];
    // b = A^(2^s) / exp(log_scale)
    let mut log_scale = 0.0;
    let mut m = 1.0f64;
    for _ in 0..=SQUARINGS {
        let s = b.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
        if s == 0.0 {
            return 0.0; // nilpotent
        }
        b.iter_mut().for_each(|v| *v /= s);
        log_scale += s.ln();
        if m >= (2.0f64).powi(SQUARINGS as i32) {
            break;
        }
        for i in 0..k {
            for j in 0..k {
                tmp[i * k + j] = (0..k).map(|l| b[i * k + l] * b[l * k + j]).sum();
            }
        }
        std::mem::swap(&mut b, &mut tmp);
        log_scale *= 2.0;
        m *= 2.0;
    }
    // ||b|| = 1 in the max norm: ||A^m|| = exp(log_scale)
    (log_scale / m).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_a_pivoting_system() {
        // a zero leading pivot needs the row exchange
        let a = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = [1.0, -2.0, 0.5];
        let b: Vec<f64> = (0..3).map(|i| (0..3).map(|j| a[i * 3 + j] * x[j]).sum()).collect();
        let got = Lu::new(&a, 3).unwrap().solve(&b);
        assert!(got.iter().zip(&x).all(|(g, e)| (g - e).abs() < 1e-14), "{got:?}");
        assert!(Lu::new(&[1.0, 2.0, 2.0, 4.0], 2).is_none(), "a singular matrix is refused");
    }

    #[test]
    fn spectral_radius_of_known_spectra() {
        // diagonal; a rotation-scaling (complex pair 0.9 e^{+-i 0.7}); a Jordan block; nilpotent
        let diag = [0.3, 0.0, 0.0, 0.0, -0.8, 0.0, 0.0, 0.0, 0.5];
        let (r, th) = (0.9f64, 0.7f64);
        let rot = [r * th.cos(), -r * th.sin(), r * th.sin(), r * th.cos()];
        let jordan = [0.95, 1e3, 0.0, 0.95];
        let cases: [(&[f64], usize, f64); 4] = [(&diag, 3, 0.8), (&rot, 2, 0.9), (&jordan, 2, 0.95), (&[0.0, 1.0, 0.0, 0.0], 2, 0.0)];
        for (a, k, rho) in cases {
            let got = spectral_radius(a, k);
            // measured at most 1e-11 relative (the Jordan block's 1e3 coupling)
            assert!((got - rho).abs() <= 1e-9 * rho.max(1e-300), "{a:?}: {got} vs {rho}");
        }
        // a similarity transform changes no eigenvalue: T diag(1.02, 0.5) T^-1 with T badly conditioned
        let t = [1.0, 1.0, 0.0, 1e-6];
        let tinv = [1.0, -1e6, 0.0, 1e6];
        let d = [1.02, 0.0, 0.0, 0.5];
        let mul = |x: &[f64], y: &[f64]| -> Vec<f64> { (0..4).map(|e| (0..2).map(|l| x[(e / 2) * 2 + l] * y[l * 2 + e % 2]).sum()).collect() };
        let a = mul(&mul(&t, &d), &tinv);
        let got = spectral_radius(&a, 2);
        assert!((got - 1.02).abs() < 1e-9, "{got}");
        assert!(spectral_radius(&[f64::NAN], 1).is_nan());
    }
}
