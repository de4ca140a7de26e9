//! The nonzeros of a beam shaft's block, row by row, for its products and its two triangular
//! solves (`super::BeamEl`). A straight shaft's bending planes, torsion and axial motion are
//! uncoupled in its mass and stiffness (exact zeros, kept so by the reduction, `reduction.rs`),
//! so a row of the band or of a reduced block holds about a third of its entries; the products
//! skip the others. Each sum runs over the row's nonzeros with the column increasing, the
//! order of the dense loops, so the values are those of the dense products (a zero entry adds
//! nothing to a finite sum).

/// A square matrix's nonzeros row by row: row `i`'s columns `cols[start[i]..start[i + 1]]`
/// (increasing) and their values `vals` beside them.
#[derive(Clone, Debug, Default)]
pub struct Rows {
    start: Vec<u32>,
    cols: Vec<u32>,
    vals: Vec<f64>,
}

impl Rows {
    /// The nonzero entries `entry(i, j)` of an `n x n` matrix that `take(i, j)` admits.
    pub fn new(n: usize, entry: impl Fn(usize, usize) -> f64, take: impl Fn(usize, usize) -> bool) -> Self {
        let mut r = Rows { start: Vec::with_capacity(n + 1), cols: Vec::new(), vals: Vec::new() };
        r.start.push(0);
        for i in 0..n {
            for j in 0..n {
                let v = entry(i, j);
                if v != 0.0 && take(i, j) {
                    r.cols.push(j as u32);
                    r.vals.push(v);
                }
            }
            r.start.push(r.cols.len() as u32);
        }
        r
    }

    /// Of a row-major `n x n` matrix `a`, every nonzero.
    pub fn dense(a: &[f64], n: usize) -> Self {
        Self::new(n, |i, j| a[i * n + j], |_, _| true)
    }

    /// The number of nonzeros kept.
    pub fn nonzeros(&self) -> usize {
        self.vals.len()
    }

    #[inline(always)]
    fn row(&self, i: usize) -> (&[u32], &[f64]) {
        let (a, b) = (self.start[i] as usize, self.start[i + 1] as usize);
        (&self.cols[a..b], &self.vals[a..b])
    }

    /// `sum_j a_ij x_j` over row `i`'s nonzeros (as `Iterator::sum`, the column increasing).
    #[inline(always)]
    pub fn dot(&self, i: usize, x: &[f64]) -> f64 {
        let (c, v) = self.row(i);
        c.iter().zip(v).map(|(&j, &a)| a * x[j as usize]).sum()
    }

    /// `s - a_ij x_j` for each of row `i`'s nonzeros in turn, the column increasing.
    #[inline(always)]
    fn subtract(&self, i: usize, mut s: f64, x: &[f64]) -> f64 {
        let (c, v) = self.row(i);
        for (&j, &a) in c.iter().zip(v) {
            s -= a * x[j as usize];
        }
        s
    }
}

/// The two triangular solves of `A = L L^T` over the nonzeros of `L`: its rows below the
/// diagonal, its columns below the diagonal (the rows of `L^T` above it) and its diagonal.
#[derive(Clone, Debug, Default)]
pub struct Factor {
    lower: Rows,
    upper: Rows,
    diagonal: Vec<f64>,
}

impl Factor {
    /// Of the lower factor `l` (row-major, `n x n`).
    pub fn new(l: &[f64], n: usize) -> Self {
        Factor {
            lower: Rows::new(n, |i, j| l[i * n + j], |i, j| j < i),
            upper: Rows::new(n, |i, j| l[j * n + i], |i, j| j > i),
            diagonal: (0..n).map(|i| l[i * n + i]).collect(),
        }
    }

    /// `A^-1 f` in place: `L y = f`, then `L^T x = y` (the dense loops' operations, zeros skipped).
    #[inline(always)]
    pub fn solve(&self, f: &mut [f64]) {
        let n = self.diagonal.len();
        for i in 0..n {
            let s = self.lower.subtract(i, f[i], f);
            f[i] = s / self.diagonal[i];
        }
        for i in (0..n).rev() {
            let s = self.upper.subtract(i, f[i], f);
            f[i] = s / self.diagonal[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::elements::beam::reduction::cholesky;

    #[test]
    fn the_sparse_solve_and_product_are_the_dense_ones_bit_for_bit() {
        // a banded SPD matrix with two uncoupled halves interleaved (like two bending planes)
        let n = 12;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            a[i * n + i] = 4.0 + i as f64 * 0.37;
            for j in [i + 2, i + 4] {
                if j < n {
                    let v = 0.3 + 0.01 * (i * j) as f64;
                    a[i * n + j] = v;
                    a[j * n + i] = v;
                }
            }
        }
        let l = cholesky(&a, n).unwrap();
        let f: Vec<f64> = (0..n).map(|i| (i as f64 * 1.7).sin()).collect();
        // the dense substitutions
        let mut dense = f.clone();
        for i in 0..n {
            let mut s = dense[i];
            for j in 0..i {
                s -= l[i * n + j] * dense[j];
            }
            dense[i] = s / l[i * n + i];
        }
        for i in (0..n).rev() {
            let mut s = dense[i];
            for j in i + 1..n {
                s -= l[j * n + i] * dense[j];
            }
            dense[i] = s / l[i * n + i];
        }
        let fac = Factor::new(&l, n);
        let mut ours = f.clone();
        fac.solve(&mut ours);
        assert_eq!(ours, dense);
        // it solves: A x = f to round-off
        let res = (0..n).map(|i| ((0..n).map(|j| a[i * n + j] * ours[j]).sum::<f64>() - f[i]).abs()).fold(0.0, f64::max);
        assert!(res < 1e-14, "{res:e}");
        // the halves stay apart in the factor: about half the band's entries are zeros
        assert!(fac.lower.nonzeros() < n * (n - 1) / 4, "{}", fac.lower.nonzeros());
        let rows = Rows::dense(&a, n);
        for i in 0..n {
            let want: f64 = (0..n).map(|j| a[i * n + j] * f[j]).sum();
            assert_eq!(rows.dot(i, &f), want);
        }
    }
}
