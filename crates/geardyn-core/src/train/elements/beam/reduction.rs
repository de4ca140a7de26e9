//! The Craig-Bampton reduction of a beam shaft's block (docs/model.md,
//! "Reduction of beam shafts"). The block's DOFs split into the boundary `b`
//! (the kept nodes' `x, y, rx, ry, th`) and the interior `i` (the condensed
//! nodes'). The interior follows the boundary statically through the
//! constraint modes `Psi = -K_ii^-1 K_ib` and adds the `N` lowest
//! fixed-interface modes `Phi` of `K_ii phi = w^2 M_ii phi` (the boundary
//! held): `q = T [q_b; eta]` with `T = [[I, 0], [Psi, Phi]]`, and the block's
//! matrices become `T^T M T`, `T^T K T`, `T^T G T`, its weight `T^T f`.
//! `Psi` carries every rigid motion of the boundary into the interior exactly
//! (`K r = 0` for a rigid `r`), so the rigid rotation and the rigid lateral
//! motions are those of the full shaft.
//!
//! Each fixed-interface mode is normalized to the shaft's mass (`phi^T M_ii
//! phi = m`, kg), so that its coordinate `eta` is a length (m) of the order of
//! the interior's displacement; its sign makes its largest entry positive.
//!
//! The element keeps `T` (`BeamEl::t`; [`expansion`]): every node's displacement of the
//! shaft from the block's, for the figures and results along the whole shaft.

use crate::train::record::BEAM_AXIAL_NODE_DOFS;

/// The expansion of a beam shaft's block (`nb` DOFs, `nd` per node) to every one of its
/// `shaft_nodes` nodes: the labels of the shaft's DOFs (`NAME.nodeK.x`, `.y`, (`.z`,) `.rx`,
/// `.ry`, `.th` for each node `K`, in order) and the matrix (`nd * shaft_nodes x nb`,
/// row-major) that gives them from the block's DOFs (the kept nodes' then the modal
/// coordinates): a reduction's `t`, or (`t` empty: no reduction) the identity.
pub fn expansion(name: &str, nd: usize, shaft_nodes: usize, nb: usize, t: &[f64]) -> (Vec<String>, Vec<f64>) {
    let q: &[&str] = if nd == BEAM_AXIAL_NODE_DOFS { &["x", "y", "z", "rx", "ry", "th"] } else { &["x", "y", "rx", "ry", "th"] };
    let labels = (0..shaft_nodes).flat_map(|k| q.iter().map(move |q| format!("{name}.node{k}.{q}"))).collect();
    let t = if t.is_empty() { (0..nb * nb).map(|p| if p / nb == p % nb { 1.0 } else { 0.0 }).collect() } else { t.to_vec() };
    (labels, t)
}

/// The reduced block: its size, `M`, `K`, `G` (per unit speed) and the weight,
/// row-major over the kept DOFs then the modal coordinates; the transformation
/// `T` (`nf x n`, row-major) and the fixed-interface modes' circular frequencies (rad/s).
#[derive(Clone, Debug)]
pub struct Reduced {
    pub n: usize,
    pub m: Vec<f64>,
    pub k: Vec<f64>,
    pub g: Vec<f64>,
    pub weight: Vec<f64>,
    pub t: Vec<f64>,
    pub frequencies: Vec<f64>,
}

/// The lower Cholesky factor of the SPD `a` (`n x n`), or the pivot that is not positive.
pub fn cholesky(a: &[f64], n: usize) -> Result<Vec<f64>, usize> {
    let mut l = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let s = a[i * n + j] - (0..j).map(|k| l[i * n + k] * l[j * n + k]).sum::<f64>();
            if i == j {
                if !(s > 0.0) {
                    return Err(i);
                }
                l[i * n + i] = s.sqrt();
            } else {
                l[i * n + j] = s / l[j * n + j];
            }
        }
    }
    Ok(l)
}

/// Solves `L y = x` in place (`L` lower, `n x n`).
fn forward(l: &[f64], n: usize, x: &mut [f64]) {
    for i in 0..n {
        let s = x[i] - (0..i).map(|j| l[i * n + j] * x[j]).sum::<f64>();
        x[i] = s / l[i * n + i];
    }
}

/// Solves `L^T y = x` in place.
fn backward(l: &[f64], n: usize, x: &mut [f64]) {
    for i in (0..n).rev() {
        let s = x[i] - (i + 1..n).map(|j| l[j * n + i] * x[j]).sum::<f64>();
        x[i] = s / l[i * n + i];
    }
}

/// The eigenvalues (increasing) and eigenvectors (the columns of the second,
/// `n x n` row-major) of the symmetric `a` by cyclic Jacobi rotations, to round-off.
pub fn symmetric_eigen(mut a: Vec<f64>, n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    let norm: f64 = a.iter().map(|x| x * x).sum::<f64>();
    for _sweep in 0..100 {
        let off: f64 = (0..n).flat_map(|p| (0..n).filter(move |&q| q != p).map(move |q| (p, q))).map(|(p, q)| a[p * n + q] * a[p * n + q]).sum();
        if !(off > 1e-30 * norm) {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k * n + p], a[k * n + q]);
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p * n + k], a[q * n + k]);
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[k * n + p], v[k * n + q]);
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&x, &y| a[x * n + x].total_cmp(&a[y * n + y]));
    let values = order.iter().map(|&i| a[i * n + i]).collect();
    let mut vectors = vec![0.0; n * n];
    for (c, &i) in order.iter().enumerate() {
        for r in 0..n {
            vectors[r * n + c] = v[r * n + i];
        }
    }
    (values, vectors)
}

/// The eigenvalues `w^2` (increasing) and the `M`-orthonormal eigenvectors
/// (columns, `n x n`) of `K phi = w^2 M phi` (`K` symmetric, `M` SPD; `Err`: the
/// pivot of `M` that is not positive).
pub fn generalized_eigen(k: &[f64], m: &[f64], n: usize) -> Result<(Vec<f64>, Vec<f64>), usize> {
    let l = cholesky(m, n)?;
    // A = L^-1 K L^-T, column by column of K then row by row
    let mut a = k.to_vec();
    let mut col = vec![0.0; n];
    for c in 0..n {
        (0..n).for_each(|r| col[r] = a[r * n + c]);
        forward(&l, n, &mut col);
        (0..n).for_each(|r| a[r * n + c] = col[r]);
    }
    for r in 0..n {
        forward(&l, n, &mut a[r * n..(r + 1) * n]);
    }
    // symmetric up to round-off: take its symmetric part
    for r in 0..n {
        for c in r + 1..n {
            let s = 0.5 * (a[r * n + c] + a[c * n + r]);
            a[r * n + c] = s;
            a[c * n + r] = s;
        }
    }
    let (values, y) = symmetric_eigen(a, n);
    let mut phi = vec![0.0; n * n];
    for c in 0..n {
        (0..n).for_each(|r| col[r] = y[r * n + c]);
        backward(&l, n, &mut col);
        (0..n).for_each(|r| phi[r * n + c] = col[r]);
    }
    Ok((values, phi))
}

/// `T^T A T` (`A`: `nf x nf`, `T`: `nf x n`).
fn project(a: &[f64], t: &[f64], nf: usize, n: usize) -> Vec<f64> {
    let at = product(nf, nf, n, |r, k| a[r * nf + k], t);
    product(n, nf, n, |r, k| t[k * n + r], &at)
}

/// `L B` (`rows x n`) for `L` (`rows x inner`, its entries `l(r, k)`) and `B` (`inner x n`),
/// the zeros of `L` skipped; each entry summed over `k` increasing.
fn product(rows: usize, inner: usize, n: usize, l: impl Fn(usize, usize) -> f64, b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; rows * n];
    for r in 0..rows {
        for k in 0..inner {
            let x = l(r, k);
            if x != 0.0 {
                for c in 0..n {
                    out[r * n + c] += x * b[k * n + c];
                }
            }
        }
    }
    out
}

/// Why a reduction cannot be made.
#[derive(Clone, Debug, PartialEq)]
pub enum Failure {
    /// `K_ii` is not positive definite at this pivot (the kept nodes do not hold the shaft).
    Stiffness(usize),
    /// `M_ii` is not positive definite at this pivot.
    Mass(usize),
}

/// The Craig-Bampton reduction of the block `m`, `k`, `g`, `weight` (`nf` DOFs)
/// with the boundary DOFs `boundary` (increasing; they come first in the reduced
/// block, in that order), the `modes` lowest fixed-interface modes, each
/// normalized to `mass` (kg).
pub fn craig_bampton(nf: usize, m: &[f64], k: &[f64], g: &[f64], weight: &[f64], boundary: &[usize], modes: usize, mass: f64) -> Result<Reduced, Failure> {
    let interior: Vec<usize> = (0..nf).filter(|r| !boundary.contains(r)).collect();
    let (nb, ni) = (boundary.len(), interior.len());
    let modes = modes.min(ni);
    let n = nb + modes;
    let sub = |a: &[f64], rows: &[usize], cols: &[usize]| -> Vec<f64> { rows.iter().flat_map(|&r| cols.iter().map(move |&c| a[r * nf + c])).collect() };
    let (kii, kib, mii) = (sub(k, &interior, &interior), sub(k, &interior, boundary), sub(m, &interior, &interior));
    // the constraint modes, column by column: K_ii psi = -K_ib e_c
    let lk = cholesky(&kii, ni).map_err(Failure::Stiffness)?;
    let mut psi = vec![0.0; ni * nb];
    let mut col = vec![0.0; ni];
    for c in 0..nb {
        (0..ni).for_each(|r| col[r] = -kib[r * nb + c]);
        forward(&lk, ni, &mut col);
        backward(&lk, ni, &mut col);
        (0..ni).for_each(|r| psi[r * nb + c] = col[r]);
    }
    // (Jacobi's rotations skip the exact zeros between the bending planes, the torsion and the axial
    // motion: each mode stays within one, and the reduced matrices keep their decoupling exactly)
    let (values, phi) = if modes > 0 { generalized_eigen(&kii, &mii, ni).map_err(Failure::Mass)? } else { (vec![], vec![]) };
    let mut t = vec![0.0; nf * n];
    for (c, &r) in boundary.iter().enumerate() {
        t[r * n + c] = 1.0;
    }
    let scale = mass.max(f64::MIN_POSITIVE).sqrt();
    for (p, &r) in interior.iter().enumerate() {
        for c in 0..nb {
            t[r * n + c] = psi[p * nb + c];
        }
    }
    for j in 0..modes {
        // the sign: the largest entry positive (deterministic)
        let big = (0..ni).max_by(|&a, &b| phi[a * ni + j].abs().total_cmp(&phi[b * ni + j].abs())).unwrap_or(0);
        let s = if phi[big * ni + j] < 0.0 { -scale } else { scale };
        for (p, &r) in interior.iter().enumerate() {
            t[r * n + nb + j] = s * phi[p * ni + j];
        }
    }
    let weight = (0..n).map(|c| (0..nf).map(|r| t[r * n + c] * weight[r]).sum()).collect();
    Ok(Reduced {
        n,
        m: project(m, &t, nf, n),
        k: project(k, &t, nf, n),
        g: project(g, &t, nf, n),
        weight,
        t,
        frequencies: values[..modes].iter().map(|&l: &f64| l.max(0.0).sqrt()).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotor::{BeamOptions, BeamShaft, Disc, Material, Section};
    use crate::train::elements::BeamEl;

    const D: usize = 5;

    /// A stepped shaft of `ne` elements with a disc at node 2, its 5-DOF matrices and weight.
    fn shaft(ne: usize) -> (usize, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, f64) {
        let material = Material::new(2.1e11, None, Some(0.3), 7810.0, None).unwrap();
        let elements = (0..ne).map(|e| Section { length: 0.3 / ne as f64, od: if e % 3 == 1 { 0.05 } else { 0.04 }, id: 0.0 }).collect();
        let s = BeamShaft { material, elements, discs: vec![Disc { node: 2, mass: 3.0, jp: 0.01, id: 0.006 }], bearings: vec![], options: BeamOptions::default() };
        let (n, m, k, g) = BeamEl::reduced(&s, false).unwrap();
        let weight: Vec<f64> = (0..n).map(|r| -9.81 * (0..n / D).map(|j| m[r * n + D * j + 1]).sum::<f64>()).collect();
        let mass = (0..n / D).map(|a| (0..n / D).map(|b| m[D * a * n + D * b]).sum::<f64>()).sum();
        (n, m, k, g, weight, mass)
    }

    fn boundary(kept: &[usize]) -> Vec<usize> {
        kept.iter().flat_map(|&j| (0..D).map(move |d| D * j + d)).collect()
    }

    /// Bearings (x, y) at the nodes `at` and a torsional spring at the first, on `k` whose
    /// first DOFs are the kept nodes' in the order of `at`'s positions `pos` among them.
    fn supported(k: &[f64], n: usize, rows: &[usize]) -> Vec<f64> {
        let mut k = k.to_vec();
        for (i, &r) in rows.iter().enumerate() {
            let kb = if i % D == 4 { if i == 4 { 1e4 } else { 0.0 } } else if i % D < 2 { 1e8 } else { 0.0 };
            k[r * n + r] += kb;
        }
        k
    }

    fn freqs(k: &[f64], m: &[f64], n: usize) -> Vec<f64> {
        generalized_eigen(k, m, n).unwrap().0.iter().map(|l| l.sqrt()).collect()
    }

    #[test]
    fn all_interior_modes_reproduce_the_full_shafts_frequencies() {
        let (nf, m, k, g, w, mass) = shaft(6);
        let kept = [0, 3, 6];
        let b = boundary(&kept);
        let r = craig_bampton(nf, &m, &k, &g, &w, &b, nf - b.len(), mass).unwrap();
        assert_eq!(r.n, nf);
        // the same supports on the boundary's DOFs of both (the first end's and the last's bearings)
        let ends: Vec<usize> = (0..D).chain(2 * D..3 * D).collect();
        let full_rows: Vec<usize> = ends.iter().map(|&i| b[i]).collect();
        let ours = freqs(&supported(&r.k, r.n, &ends), &r.m, r.n);
        let theirs = freqs(&supported(&k, nf, &full_rows), &m, nf);
        let rel = ours.iter().zip(&theirs).map(|(a, b)| ((a - b) / b).abs()).fold(0.0, f64::max);
        // measured 9.0e-14 (two bases of the same space, round-off)
        assert!(rel < 1e-12, "{rel:e}");
        // and fewer modes give upper bounds (Rayleigh-Ritz) whose error falls with their number:
        // the largest over the lowest six measured 0.109, 0.0267, 0.00143 for 2, 4, 8 modes
        let mut last = f64::INFINITY;
        for modes in [2, 4, 8] {
            let r = craig_bampton(nf, &m, &k, &g, &w, &b, modes, mass).unwrap();
            let f = freqs(&supported(&r.k, r.n, &ends), &r.m, r.n);
            let err = (0..6).map(|i| (f[i] - theirs[i]) / theirs[i]).fold(0.0, f64::max);
            assert!((0..6).all(|i| f[i] >= theirs[i] * (1.0 - 1e-12)), "{modes}: {f:?}");
            assert!(err < last, "{modes}: {err:e} after {last:e}");
            last = err;
        }
    }

    #[test]
    fn the_constraint_modes_carry_the_rigid_motions_and_the_static_boundary_response_exactly() {
        let (nf, m, k, g, w, mass) = shaft(8);
        let kept = [1, 5];
        let b = boundary(&kept);
        let r = craig_bampton(nf, &m, &k, &g, &w, &b, 3, mass).unwrap();
        let z = |j: usize| 0.3 / 8.0 * j as f64;
        // the rigid motions of the free shaft, x = a + ry z, y = b - rx z (the rotor's sign convention:
        // the tilts are rotations about x and y), th: each at the kept nodes with eta = 0
        let rx_sign = {
            // the sign of a tilt in a rigid motion: the one that K leaves unstrained
            let mut q = vec![0.0; nf];
            for j in 0..nf / D {
                q[D * j + 1] = z(j);
                q[D * j + 2] = 1.0;
            }
            let s: f64 = (0..nf).map(|i| (0..nf).map(|c| k[i * nf + c] * q[c]).sum::<f64>().abs()).sum();
            if s < 1e-6 { 1.0 } else { -1.0 }
        };
        let rigid = |kind: usize, j: usize| -> [f64; D] {
            match kind {
                0 => [1.0, 0.0, 0.0, 0.0, 0.0],
                1 => [0.0, 1.0, 0.0, 0.0, 0.0],
                2 => [0.0, rx_sign * z(j), 1.0, 0.0, 0.0],
                3 => [-rx_sign * z(j), 0.0, 0.0, 1.0, 0.0],
                _ => [0.0, 0.0, 0.0, 0.0, 1.0],
            }
        };
        for kind in 0..D {
            let full: Vec<f64> = (0..nf).map(|i| rigid(kind, i / D)[i % D]).collect();
            let kq: f64 = (0..nf).map(|i| (0..nf).map(|c| k[i * nf + c] * full[c]).sum::<f64>().abs()).sum();
            assert!(kq < 1e-6 * k.iter().map(|x| x.abs()).fold(0.0, f64::max), "rigid motion {kind} strains the shaft");
            let reduced: Vec<f64> = (0..r.n).map(|c| if c < b.len() { full[b[c]] } else { 0.0 }).collect();
            let back: Vec<f64> = (0..nf).map(|i| (0..r.n).map(|c| r.t[i * r.n + c] * reduced[c]).sum()).collect();
            let err = back.iter().zip(&full).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            // measured 2.2e-16 to 7.7e-14
            assert!(err < 1e-12, "rigid motion {kind}: {err:e}");
        }
        // the reduced stiffness is block diagonal (constraint modes K-orthogonal to the fixed-interface
        // modes), the modal block m w^2 on the diagonal, the modal mass m I
        let nb = b.len();
        let kmax = r.k.iter().map(|x| x.abs()).fold(0.0, f64::max);
        for a in 0..r.n {
            for c in nb..r.n {
                if a != c {
                    assert!(r.k[a * r.n + c].abs() < 1e-11 * kmax, "K[{a},{c}] = {:e}", r.k[a * r.n + c]);
                }
            }
        }
        for j in 0..3 {
            let (kk, mm) = (r.k[(nb + j) * r.n + nb + j], r.m[(nb + j) * r.n + nb + j]);
            assert!((mm - mass).abs() < 1e-12 * mass && (kk / mass - r.frequencies[j].powi(2)).abs() < 1e-10 * kk / mass);
            for i in 0..3 {
                if i != j {
                    assert!(r.m[(nb + i) * r.n + nb + j].abs() < 1e-12 * mass);
                }
            }
        }
        // a static load on the boundary (the bearings' and the mesh's forces): its boundary deflection
        // exact with the constraint modes; the supported shaft (bearings at both kept nodes)
        let ends: Vec<usize> = (0..nb).collect();
        let kf = supported(&k, nf, &b);
        let kr = supported(&r.k, r.n, &ends);
        let mut f = vec![0.0; nf];
        f[b[1]] = 1e3; // y of node 1
        f[b[D]] = -4e2; // x of node 5
        f[b[D + 4]] = 30.0; // th of node 5
        let solve = |a: &[f64], n: usize, rhs: &[f64]| {
            let l = cholesky(a, n).unwrap();
            let mut x = rhs.to_vec();
            forward(&l, n, &mut x);
            backward(&l, n, &mut x);
            x
        };
        let qf = solve(&kf, nf, &f);
        let fr: Vec<f64> = (0..r.n).map(|c| if c < nb { f[b[c]] } else { 0.0 }).collect();
        let qr = solve(&kr, r.n, &fr);
        let err = (0..nb).map(|c| (qr[c] - qf[b[c]]).abs()).fold(0.0, f64::max) / qf.iter().map(|x| x.abs()).fold(0.0, f64::max);
        // measured 1.9e-14
        assert!(err < 1e-12, "{err:e}");
        // the weight: T^T of the full one, its boundary sum the total weight
        let total: f64 = (0..r.n).filter(|c| *c < nb && c % D == 1).map(|c| r.weight[c]).sum();
        let fall: f64 = (0..nf).map(|i| w[i] * if i % D == 1 { 1.0 } else { 0.0 }).sum();
        assert!((total - fall).abs() < 1e-12 * fall.abs(), "{total} {fall}");
    }

    #[test]
    fn one_kept_node_holds_the_shaft_an_overhung_shaft_reduces() {
        // a cantilever: node 0 kept (its five DOFs fix the five rigid motions, K_ii positive
        // definite), held there by stiff springs on all five; the rest condensed
        let (nf, m, k, g, w, mass) = shaft(6);
        let b = boundary(&[0]);
        let hold = |k: &[f64], n: usize| {
            let mut k = k.to_vec();
            for d in 0..D {
                k[d * n + d] += [1e9, 1e9, 1e6, 1e6, 1e5][d];
            }
            k
        };
        let theirs = freqs(&hold(&k, nf), &m, nf);
        let all = craig_bampton(nf, &m, &k, &g, &w, &b, nf - D, mass).unwrap();
        let ours = freqs(&hold(&all.k, all.n), &all.m, all.n);
        let rel = ours.iter().zip(&theirs).map(|(a, b)| ((a - b) / b).abs()).fold(0.0, f64::max);
        // measured 7.9e-13 (the stiff holding springs: K of condition ~1e12)
        assert!(rel < 1e-11, "{rel:e}");
        // and the fixed-interface modes are the clamped shaft's: the lowest, a cantilever's first bending pair
        let r = craig_bampton(nf, &m, &k, &g, &w, &b, 2, mass).unwrap();
        assert!((r.frequencies[0] - r.frequencies[1]).abs() < 1e-9 * r.frequencies[0], "{:?}", r.frequencies);
        // no kept node: the interior stiffness is singular (the rigid motions), refused
        assert!(matches!(craig_bampton(nf, &m, &k, &g, &w, &[], 2, mass), Err(Failure::Stiffness(_))));
    }

    #[test]
    fn the_expansion_names_every_node_and_is_t_or_the_identity() {
        let (labels, t) = expansion("s", 5, 3, 15, &[]);
        assert_eq!(labels.len(), 15);
        assert_eq!((&labels[..5], labels[14].as_str()), (&["s.node0.x", "s.node0.y", "s.node0.rx", "s.node0.ry", "s.node0.th"].map(String::from)[..], "s.node2.th"));
        assert!((0..225).all(|p| t[p] == if p / 15 == p % 15 { 1.0 } else { 0.0 }));
        let (labels, _) = expansion("a", BEAM_AXIAL_NODE_DOFS, 2, 12, &[]);
        assert_eq!(labels[2], "a.node0.z");
        // a reduction's T as it is: the kept nodes' rows the identity's, 2 modes after 2 kept nodes
        let (nf, m, k, g, w, mass) = shaft(6);
        let b = boundary(&[0, 6]);
        let r = craig_bampton(nf, &m, &k, &g, &w, &b, 2, mass).unwrap();
        let (labels, t) = expansion("s", D, 7, r.n, &r.t);
        assert_eq!((labels.len(), t.len()), (nf, nf * r.n));
        assert_eq!(t, r.t);
        for (c, &row) in b.iter().enumerate() {
            assert!((0..r.n).all(|j| t[row * r.n + j] == if j == c { 1.0 } else { 0.0 }), "{}", labels[row]);
        }
    }

    #[test]
    fn the_jacobi_eigensolver_diagonalizes_a_symmetric_matrix() {
        let n = 7;
        let a: Vec<f64> = (0..n * n).map(|p| { let (i, j) = (p / n, p % n); 1.0 / (1.0 + i as f64 + j as f64) + if i == j { i as f64 } else { 0.0 } }).collect();
        let (vals, v) = symmetric_eigen(a.clone(), n);
        for c in 0..n {
            for r in 0..n {
                let av: f64 = (0..n).map(|k| a[r * n + k] * v[k * n + c]).sum();
                assert!((av - vals[c] * v[r * n + c]).abs() < 1e-13, "{c} {r}");
            }
            if c > 0 {
                assert!(vals[c] >= vals[c - 1]);
            }
        }
        // the trace
        let tr: f64 = (0..n).map(|i| a[i * n + i]).sum();
        assert!((vals.iter().sum::<f64>() - tr).abs() < 1e-13 * tr);
    }

    #[test]
    fn the_fixed_interface_modes_stay_within_a_plane_and_the_reduced_matrices_keep_the_decoupling() {
        // the bending planes (x with ry, y with rx) and the torsion are uncoupled in M and K: Jacobi's
        // rotations never mix them (their couplings are exact zeros), even where two planes' frequencies
        // coincide, which the beam element's sparse products rely on for their speed
        let (nf, m, k, g, w, mass) = shaft(6);
        let b = boundary(&[0, 3, 6]);
        let interior: Vec<usize> = (0..nf).filter(|r| !b.contains(r)).collect();
        let ni = interior.len();
        let sub = |a: &[f64]| -> Vec<f64> { interior.iter().flat_map(|&r| interior.iter().map(move |&c| a[r * nf + c])).collect() };
        let (kii, mii) = (sub(&k), sub(&m));
        let (values, phi) = generalized_eigen(&kii, &mii, ni).unwrap();
        // the two planes' frequencies coincide (a round shaft): the case where a mix could hide
        assert!(values.windows(2).any(|p| (p[1] - p[0]).abs() < 1e-9 * p[1]));
        let plane = |r: usize| match interior[r] % D { 0 | 3 => 0, 1 | 2 => 1, _ => 2 };
        for c in 0..ni {
            let used: Vec<usize> = (0..ni).filter(|&r| phi[r * ni + c] != 0.0).map(plane).collect();
            assert!(used.windows(2).all(|p| p[0] == p[1]), "mode {c} mixes planes");
        }
        // the reduced matrices: an x DOF and a y DOF of the boundary or two modes of the two planes are
        // exactly uncoupled in M and K (G couples them)
        let r = craig_bampton(nf, &m, &k, &g, &w, &b, 8, mass).unwrap();
        let kind = |c: usize| if c < b.len() { Some(match b[c] % D { 0 | 3 => 0, 1 | 2 => 1, _ => 2 }) } else {
            let col: Vec<usize> = (0..nf).filter(|&row| r.t[row * r.n + c] != 0.0 && !b.contains(&row)).map(|row| match row % D { 0 | 3 => 0, 1 | 2 => 1, _ => 2 }).collect();
            col.first().copied()
        };
        let mut zeros = 0;
        for i in 0..r.n {
            for j in 0..r.n {
                if let (Some(a), Some(c)) = (kind(i), kind(j)) {
                    if a != c {
                        assert!(r.m[i * r.n + j] == 0.0 && r.k[i * r.n + j] == 0.0, "{i} {j}");
                        zeros += 1;
                    }
                }
            }
        }
        assert!(zeros > r.n * r.n / 3, "{zeros}");
        assert!((0..r.n * r.n).any(|p| r.g[p] != 0.0));
    }
}
