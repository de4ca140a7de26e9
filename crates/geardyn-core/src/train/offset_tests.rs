//! Bearings at axial offsets on a spatial body (`[[bearing]] offset`, `elements/bearing.rs`
//! [`super::elements::bearing::Offset`]): a rigid shaft on bearings at their places. The
//! linear parts against the hand-built `sum_i T_i^T K_i T_i` (`T_i` the bearing point's rows
//! `(x + a ry, y - a rx)`), the forces against the linear parts, the tangent and the
//! Jacobian against differences, a symmetric rotor's closed-form frequencies `2k/m` and
//! `(2 k L^2 + k_r) / Id`, and the tilt-held checks.

use super::elements::beam::reduction::generalized_eigen;
use super::record::*;
use super::support_record::LinearCoefficients;
use super::test_records::{jacobian_errors, record};
use super::Train;
use crate::model::{Mode, Model};

/// A rigid spatial shaft (mass `m`, diametral inertia `id`, a tiny polar inertia: no gyroscopic
/// coupling to speak of) on bearings `(kx, ky, kxy, kyx, offset, krx)` with damping `c` times the
/// stiffness, an axial spring on the first.
fn shaft(m: f64, id: f64, bearings: &[(f64, f64, f64, f64, f64, f64)], c: f64) -> TrainRecord {
    let body = Body { name: "shaft".into(), kind: BodyKind::Rotor, j: 1e-9, lateral: true, mass: m, base_radius: 0.0, teeth: 0, rho: 0.0, rho_phase: 0.0, spatial: Some(id) };
    let bs = bearings
        .iter()
        .enumerate()
        .map(|(i, &(kx, ky, kxy, kyx, offset, krx))| {
            let co = LinearCoefficients { kxy, kyx, cxy: c * kxy, cyx: c * kyx, krx, kry: 1.5 * krx, kz: if i == 0 { 1e8 } else { 0.0 }, offset, ..LinearCoefficients::default() };
            Bearing { body: 0, kx, ky, cx: c * kx, cy: c * ky, rolling: None, coefficients: Some(Box::new(co)) }
        })
        .collect();
    TrainRecord { speed_rpm: 600.0, g: 0.0, ..record(vec![body], bs, vec![], vec![], vec![]) }
}

const BEARINGS: [(f64, f64, f64, f64, f64, f64); 3] = [(4e8, 5e8, 3e7, -2e7, -0.25, 0.0), (7e8, 6e8, 0.0, 0.0, 0.216, 2e5), (3e8, 3.5e8, 0.0, 0.0, 0.288, 0.0)];

/// `sum_i T_i^T L_i T_i` over `(x, y, z, rx, ry, th)` for the laws `L_i = [[kx, kxy], [kyx, ky]] * s`.
fn by_hand(bearings: &[(f64, f64, f64, f64, f64, f64)], s: f64) -> Vec<f64> {
    let mut k = vec![0.0; 36];
    for &(kx, ky, kxy, kyx, a, _) in bearings {
        // rows of the point's displacement over (x, y, z, rx, ry, th)
        let t = [[1.0, 0.0, 0.0, 0.0, a, 0.0], [0.0, 1.0, 0.0, -a, 0.0, 0.0]];
        let l = [[kx * s, kxy * s], [kyx * s, ky * s]];
        for r in 0..6 {
            for c in 0..6 {
                k[r * 6 + c] += (0..2).map(|i| (0..2).map(|j| t[i][r] * l[i][j] * t[j][c]).sum::<f64>()).sum::<f64>();
            }
        }
    }
    k
}

#[test]
fn bearings_at_offsets_give_the_rigid_shafts_stiffness_and_damping() {
    let tr = Train::new(shaft(600.0, 30.0, &BEARINGS, 1e-4)).unwrap();
    assert_eq!(tr.dof_names, ["shaft.x", "shaft.y", "shaft.z", "shaft.rx", "shaft.ry", "shaft.th"]);
    let lin = tr.linearization();
    let (mut k, c) = (by_hand(&BEARINGS, 1.0), by_hand(&BEARINGS, 1e-4));
    // the tilting springs and the axial one at the body's own DOFs
    k[3 * 6 + 3] += 2e5;
    k[4 * 6 + 4] += 3e5;
    k[2 * 6 + 2] += 1e8;
    let mut c2 = c.clone();
    c2[2 * 6 + 2] += 0.0;
    let worst = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let (ek, ec) = (worst(&lin.stiffness, &k), worst(&lin.damping, &c2));
    eprintln!("offsets: K {ek:e}, C {ec:e}");
    // measured 0 and 0 (the same products, summed in another order would differ by round-off)
    assert!(ek < 1e-15 && ec < 1e-15, "{ek:e} {ec:e}\n{:?}\n{:?}", lin.stiffness, k);
    // the forces are the linear parts' at any state: rhs(x) - rhs(0) = -M^-1 (K q + (C + G) v)
    let n = tr.n;
    let x: Vec<f64> = (0..2 * n).map(|i| 1e-4 * ((i * 7) as f64 * 0.61).sin()).collect();
    let mode = Mode { signs: 0, phase: 0 };
    let (mut a, mut a0) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    tr.rhs(0.0, &x, mode, &mut a);
    tr.rhs(0.0, &vec![0.0; 2 * n], mode, &mut a0);
    let mut err: f64 = 0.0;
    for r in 0..n {
        let f: f64 = (0..n).map(|j| -(lin.stiffness[r * n + j] * x[j] + (lin.damping[r * n + j] + lin.gyroscopic[r * n + j]) * x[n + j])).sum();
        let want = f / lin.mass[r * n + r];
        err = err.max((a[n + r] - a0[n + r] - want).abs() / want.abs().max(1e-300).max(1.0));
    }
    eprintln!("offsets: forces against the linear parts {err:e}");
    // measured 1.5e-16 (relative to the largest acceleration, 1e3 m/s^2 and more)
    assert!(err < 1e-12, "{err:e}");
    let (fd, col) = jacobian_errors(&tr);
    eprintln!("offsets: tangent vs differences {fd:e}, Jacobian vs tangent {col:e}");
    // measured 0 and 0 (a linear field: central differences are exact to round-off)
    assert!(fd < 1e-9 && col < 1e-14, "{fd:e} {col:e}");
}

#[test]
fn a_symmetric_rigid_rotor_has_its_closed_form_frequencies() {
    // bearings k at +-L: the lateral modes 2k/m, the tilting (2 k L^2 + k_r)/Id, decoupled
    let (m, id, k, l, kr) = (400.0, 25.0, 5e8, 0.3, 1e6);
    let b = [(k, k, 0.0, 0.0, -l, kr / 2.0), (k, k, 0.0, 0.0, l, kr / 2.0)];
    let mut r = shaft(m, id, &b, 0.0);
    // krx = kr / 2 on each; kry = 1.5 krx: the other tilt (2 k L^2 + 1.5 k_r) / Id
    r.bearings[0].coefficients.as_mut().unwrap().kz = 1e8;
    let tr = Train::new(r).unwrap();
    let lin = tr.linearization();
    // leave out th (free) and z: x, y, rx, ry
    let keep = [0usize, 1, 3, 4];
    let sub = |a: &[f64]| -> Vec<f64> { keep.iter().flat_map(|&i| keep.iter().map(move |&j| a[i * 6 + j])).collect() };
    let (w2, _) = generalized_eigen(&sub(&lin.stiffness), &sub(&lin.mass), 4).unwrap();
    let mut want = [2.0 * k / m, 2.0 * k / m, (2.0 * k * l * l + kr) / id, (2.0 * k * l * l + 1.5 * kr) / id];
    want.sort_by(f64::total_cmp);
    let mut got = w2.clone();
    got.sort_by(f64::total_cmp);
    let worst = got.iter().zip(&want).map(|(a, b)| (a / b - 1.0).abs()).fold(0.0, f64::max);
    eprintln!("offsets: symmetric rotor {worst:e}");
    // measured 2.2e-16
    assert!(worst < 1e-13, "{got:?} {want:?}");
}

#[test]
fn offsets_hold_the_tilt_where_two_places_differ_and_are_refused_elsewhere() {
    // no tilting springs, two radial bearings at different places: held
    let two = [(4e8, 4e8, 0.0, 0.0, -0.2, 0.0), (4e8, 4e8, 0.0, 0.0, 0.3, 0.0)];
    assert!(Train::new(shaft(100.0, 5.0, &two, 0.0)).is_ok());
    // both at one place: the tilt is free
    let one = [(4e8, 4e8, 0.0, 0.0, 0.3, 0.0), (4e8, 4e8, 0.0, 0.0, 0.3, 0.0)];
    let e = Train::new(shaft(100.0, 5.0, &one, 0.0)).unwrap_err().to_string();
    assert!(e.contains("spatial") && e.contains("different offsets"), "{e}");
    // an offset on a planar body
    let mut r = shaft(100.0, 5.0, &two, 0.0);
    r.bodies[0].spatial = None;
    for b in &mut r.bearings {
        let c = b.coefficients.as_mut().unwrap();
        (c.kz, c.krx, c.kry) = (0.0, 0.0, 0.0);
    }
    let e = Train::new(r).unwrap_err().to_string();
    assert!(e.contains("bearing[0]") && e.contains("offset") && e.contains("spatial"), "{e}");
    // not finite
    let bad = [(4e8, 4e8, 0.0, 0.0, f64::NAN, 1e5)];
    let e = Train::new(shaft(100.0, 5.0, &bad, 0.0)).unwrap_err().to_string();
    assert!(e.contains("bearing[0]") && e.contains("offset"), "{e}");
}
