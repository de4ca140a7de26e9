//! Per-body senses of rotation (`[speed] senses = "physical"`, docs/model.md, "Sense of
//! rotation"): the senses from the kinematics, the refusals, and the physical train against
//! its mirror image: a body turning clockwise is the common model's body reflected across the
//! mesh's line of action, so the physical train's accelerations at a state equal the common
//! train's at the reflected state, reflected back, when the common train's output side has its
//! bearings' coefficient matrices and its eccentricities' phases reflected (`K' = R K R`, a
//! phase `p` at `p + 2 beta`, `beta` the line's angle). The closed-form Jacobians of the
//! touched elements with "physical".

use super::record::*;
use super::support_record::LinearCoefficients;
use super::test_records::{beam, harmonic_mesh, jacobian_errors, node, record, refused_field};
use super::Train;
use crate::model::Model;

fn bearing(body: usize, kx: f64, ky: f64, c: f64, coefficients: Option<LinearCoefficients>) -> Bearing {
    Bearing { body, kx, ky, cx: c, cy: c, rolling: None, coefficients: coefficients.map(Box::new) }
}

/// The cross-coupled coefficients of the output shaft's bearing: `[[kx, kxy], [kyx, ky]]` and the same for `c`.
const K_OUT: [f64; 4] = [3.0e8, 4.0e7, -6.0e7, 2.0e8];
const C_OUT: [f64; 4] = [300.0, 50.0, -20.0, 500.0];

/// `R A R` for the reflection `R = 2 n n^T - I` across the direction `n`, `A = [[a0, a1], [a2, a3]]`.
fn reflected(a: [f64; 4], n: (f64, f64)) -> [f64; 4] {
    let r = [2.0 * n.0 * n.0 - 1.0, 2.0 * n.0 * n.1, 2.0 * n.0 * n.1, 2.0 * n.1 * n.1 - 1.0];
    let m = |p: [f64; 4], q: [f64; 4]| [p[0] * q[0] + p[1] * q[2], p[0] * q[1] + p[1] * q[3], p[2] * q[0] + p[3] * q[2], p[2] * q[1] + p[3] * q[3]];
    m(m(r, a), r)
}

/// Two beam shafts (4 nodes each), a pinion (20 teeth, eccentric) at node 1 of the first, a wheel
/// (35 teeth, eccentric) at node 2 of the second, isotropic bearings on the first shaft, a
/// cross-coupled anisotropic one at node 0 of the second (`k`, `c`: its coefficient matrices), an
/// unbalance at the second's node 1; no gravity (it would break the mirror symmetry). The output
/// side's phases are shifted by `shift` (rad).
fn beams(senses: Senses, k: [f64; 4], c: [f64; 4], shift: f64) -> TrainRecord {
    let mut bodies = vec![];
    for s in ["s1", "s2"] {
        for i in 0..4 {
            bodies.push(node(&format!("{s}.node{i}"), 0.0, 0.0, None, 0.0, 0.3));
        }
    }
    bodies[1] = node("s1.node1", 1.2, 1.1e-3, Some((0.0376, 20)), 3e-5, 0.3);
    bodies[6] = node("s2.node2", 3.0, 6.0e-3, Some((0.0658, 35)), 5e-5, 1.1 + shift);
    bodies[5] = node("s2.node1", 0.8, 2.0e-3, None, 0.0, 0.0);
    let coefficients = LinearCoefficients { kxy: k[1], kyx: k[2], cxy: c[1], cyx: c[2], ..Default::default() };
    let bearings = vec![
        bearing(0, 2e8, 2e8, 300.0, None),
        bearing(3, 2e8, 2e8, 300.0, None),
        Bearing { cx: c[0], cy: c[3], ..bearing(4, k[0], k[3], 0.0, Some(coefficients)) },
        bearing(7, 3e8, 3e8, 300.0, None),
    ];
    let torques = vec![
        TorqueSpec { body: 0, mean: 100.0, amplitude: 20.0, order: 20.0, of: 0, phase: 0.0, series: None, law: Default::default() },
        TorqueSpec { body: 7, mean: -175.0, amplitude: 0.0, order: 0.0, of: 0, phase: 0.0, series: None, law: Default::default() },
    ];
    TrainRecord {
        g: 0.0,
        speed_rpm: 3000.0,
        senses,
        unbalances: vec![UnbalanceSpec { body: 1, me: 2e-4, phase: 0.5 }, UnbalanceSpec { body: 5, me: 3e-4, phase: -0.7 + shift }],
        ..record(
            bodies,
            bearings,
            vec![beam("s1", 0, [0.0, 6e-4, 0.0, 0.0], 1e-6), beam("s2", 4, [0.0, 9e-4, 3.2e-3, 0.0], 1e-6)],
            vec![harmonic_mesh(1, 6, 3e8, 200.0, 1e-5, 25.0)],
            torques,
        )
    }
}

/// A lumped pair: a lateral eccentric pinion (20 teeth) and a spatial eccentric wheel (35 teeth)
/// on bearings (the wheel's cross-coupled, `k`, `c`), unbalances on both, the wheel's phases shifted by `shift`.
fn lumped(senses: Senses, k: [f64; 4], c: [f64; 4], shift: f64) -> TrainRecord {
    let gear = |name: &str, rb: f64, z: u32, m: f64, j: f64, rho: f64, phase: f64| Body { name: name.into(), kind: BodyKind::Gear, j, lateral: true, mass: m, base_radius: rb, teeth: z, rho, rho_phase: phase, spatial: None };
    let mut wheel = gear("wheel", 0.07, 35, 3.5, 9e-3, 6e-5, 1.9 + shift);
    wheel.spatial = Some(5e-3);
    let coefficients = LinearCoefficients { kxy: k[1], kyx: k[2], cxy: c[1], cyx: c[2], krx: 2e6, kry: 2e6, kz: 1e8, ..Default::default() };
    TrainRecord {
        g: 0.0,
        speed_rpm: 3000.0,
        senses,
        unbalances: vec![UnbalanceSpec { body: 0, me: 3e-4, phase: 0.2 }, UnbalanceSpec { body: 1, me: 8e-4, phase: -1.3 + shift }],
        ..record(
            vec![gear("pinion", 0.04, 20, 1.2, 1e-3, 4e-5, 0.6), wheel],
            vec![bearing(0, 2e8, 2e8, 200.0, None), Bearing { cx: c[0], cy: c[3], ..bearing(1, k[0], k[3], 0.0, Some(coefficients)) }],
            vec![],
            vec![harmonic_mesh(0, 1, 3e8, 150.0, 1e-5, 25.0)],
            vec![TorqueSpec { body: 0, mean: 80.0, amplitude: 10.0, order: 20.0, of: 0, phase: 0.3, series: None, law: Default::default() }],
        )
    }
}

/// The reflection of a state's DOFs on the bodies `on` (by name prefix): `x, y` by `R = 2 n n^T - I`,
/// the tilts `rx, ry` (an axial vector) by `-R`; `z` and `th` kept. Positions and rates alike.
fn reflect(tr: &Train, on: &str, n: (f64, f64), x: &[f64]) -> Vec<f64> {
    let mut out = x.to_vec();
    let names = &tr.dof_names;
    let r = [2.0 * n.0 * n.0 - 1.0, 2.0 * n.0 * n.1, 2.0 * n.1 * n.1 - 1.0];
    for half in [0, tr.n] {
        for (i, name) in names.iter().enumerate() {
            let (pair, sign) = if name.starts_with(on) && name.ends_with(".x") {
                (i + 1, 1.0)
            } else if name.starts_with(on) && name.ends_with(".rx") {
                (i + 1, -1.0)
            } else {
                continue;
            };
            let (a, b) = (x[half + i], x[half + pair]);
            out[half + i] = sign * (r[0] * a + r[1] * b);
            out[half + pair] = sign * (r[1] * a + r[2] * b);
        }
    }
    out
}

/// The worst gap, over spread states and times, between the physical train's right-hand side and
/// the reflected common train's (reflected back), relative to the largest entry.
fn mirror_gap(physical: &Train, common: &Train, on: &str, n: (f64, f64)) -> f64 {
    let dim = physical.dim();
    let mut scale = vec![0.0; dim];
    physical.state_scale(&mut scale);
    let mut worst: f64 = 0.0;
    for k in 0..4 {
        // small enough that the mesh stays in contact (its mode read from the state in both)
        let x: Vec<f64> = (0..dim).map(|i| 0.3 * scale[i] * ((i * 7 + k * 3) as f64 * 0.61).sin()).collect();
        let t = 0.0123 + k as f64 * 1.7e-3;
        let (mut a, mut b) = (vec![0.0; dim], vec![0.0; dim]);
        physical.rhs_plain(t, &x, &mut a);
        common.rhs_plain(t, &reflect(common, on, n, &x), &mut b);
        let b = reflect(common, on, n, &b);
        let size = a.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        worst = worst.max(a.iter().zip(&b).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max) / size);
    }
    worst
}

fn line_of_action(tr: &Train) -> (f64, f64) {
    (tr.elements.meshes[0].nx, tr.elements.meshes[0].ny)
}

#[test]
fn the_senses_follow_the_meshes_and_common_turns_every_body_one_way() {
    // beams: s1 (+1), the mesh flips s2 (-1) along its whole shaft
    let tr = Train::new(beams(Senses::Physical, K_OUT, C_OUT, 0.0)).unwrap();
    let s: Vec<f64> = tr.elements.bodies.iter().map(|b| b.sense).collect();
    assert_eq!(s, [1.0, 1.0, 1.0, 1.0, -1.0, -1.0, -1.0, -1.0]);
    assert_eq!(tr.elements.beams[1].w, -tr.elements.bodies[4].w);
    let tr = Train::new(beams(Senses::Common, K_OUT, C_OUT, 0.0)).unwrap();
    assert!(tr.elements.bodies.iter().all(|b| b.sense == 1.0));
    // a chain pinion - idler - wheel, the wheel's shaft to a load: + - + +
    let gear = |name: &str, z: u32| Body { name: name.into(), kind: BodyKind::Gear, j: 1e-3, lateral: false, mass: 0.0, base_radius: 0.002 * z as f64, teeth: z, rho: 0.0, rho_phase: 0.0, spatial: None };
    let load = Body { name: "load".into(), kind: BodyKind::Rotor, ..gear("load", 0) };
    let shaft = Shaft { body_a: 2, body_b: Some(3), kt: 1e4, ct: 0.0, beam: None };
    let chain = |senses| TrainRecord {
        senses,
        ..record(vec![gear("a", 20), gear("b", 31), gear("c", 40), load.clone()], vec![], vec![shaft.clone()], vec![harmonic_mesh(0, 1, 3e8, 0.0, 0.0, 0.0), harmonic_mesh(1, 2, 3e8, 0.0, 0.0, 0.0)], vec![])
    };
    let tr = Train::new(chain(Senses::Physical)).unwrap();
    assert_eq!(tr.elements.bodies.iter().map(|b| b.sense).collect::<Vec<_>>(), [1.0, -1.0, 1.0, 1.0]);
    // three gears meshing in a loop (an odd number of external meshes) cannot turn: refused by name
    let mut r = chain(Senses::Physical);
    r.bodies[2].teeth = 20;
    r.meshes.push(harmonic_mesh(2, 0, 3e8, 0.0, 0.0, 0.0));
    assert_eq!(refused_field(r), "speed.senses");
}

#[test]
fn the_physical_train_is_the_common_one_mirrored_across_the_line_of_action() {
    // the output side reflected across the mesh's line of action: its bearing's matrices R K R,
    // R C R and its phases p + 2 beta
    for (name, build, on) in [("beams", beams as fn(Senses, [f64; 4], [f64; 4], f64) -> TrainRecord, "s2."), ("lumped", lumped, "wheel.")] {
        let probe = Train::new(build(Senses::Common, K_OUT, C_OUT, 0.0)).unwrap();
        let n = line_of_action(&probe);
        let beta2 = 2.0 * n.1.atan2(n.0);
        let physical = Train::new(build(Senses::Physical, K_OUT, C_OUT, 0.0)).unwrap();
        let common = Train::new(build(Senses::Common, reflected(K_OUT, n), reflected(C_OUT, n), beta2)).unwrap();
        let gap = mirror_gap(&physical, &common, on, n);
        // and without the reflection they differ (the test sees the senses)
        let plain = mirror_gap(&physical, &probe, on, (0.0, 1.0));
        eprintln!("{name}: physical vs the mirrored common train {gap:e} (unmirrored {plain:e})");
        // measured 2.3e-16 (beams) and 4.5e-16 (lumped): round-off; unmirrored 0.13 and 1.4
        assert!(gap < 5e-15, "{name}: {gap:e}");
        assert!(plain > 1e-6, "{name}: {plain:e}");
    }
}

#[test]
fn the_closed_form_jacobians_hold_with_physical_senses() {
    for (name, r) in [("beams", beams(Senses::Physical, K_OUT, C_OUT, 0.0)), ("lumped", lumped(Senses::Physical, K_OUT, C_OUT, 0.0))] {
        let tr = Train::new(r).unwrap();
        let (fd, col) = jacobian_errors(&tr);
        eprintln!("{name}, physical: jvp vs differences {fd:e}, full Jacobian vs jvp {col:e}");
        // measured 6.1e-12 / 8.3e-16 (beams) and 2.2e-11 / 3.9e-16 (lumped): central differences at
        // 1e-4 of the state scale, and round-off
        assert!(fd < 2e-10 && col < 5e-15, "{name}: {fd:e} {col:e}");
    }
}

#[test]
fn a_clockwise_bodys_rolling_elements_turn_clockwise() {
    use super::elements::rolling::tests::pair_on_balls;
    use std::f64::consts::PI;
    // the wheel (40 teeth, one mesh from the 20-tooth pinion at 3000 r/min) on 9 balls, d/D = 0.2
    let rpm = 3000.0;
    let w = 2.0 * PI * rpm / 60.0 * 20.0 / 40.0;
    let kc = 0.5 * (1.0 - 0.2);
    let (mut worst, mut turned): (f64, f64) = (0.0, 0.0);
    for (senses, s) in [(Senses::Common, 1.0), (Senses::Physical, -1.0)] {
        let tr = Train::new(TrainRecord { senses, ..pair_on_balls(1e-5, rpm) }).unwrap();
        assert_eq!(tr.elements.bodies[1].sense, s);
        let x = tr.static_equilibrium().unwrap();
        for t in [0.0, 1.3e-3, 4.1e-3] {
            let got = tr.rolling_element_forces(1, t, &x).unwrap();
            for (j, (a, _)) in got.iter().enumerate() {
                // theta_j = 2 pi j / Z + s w_c t
                let want = 2.0 * PI * j as f64 / 9.0 + s * kc * w * t;
                let d = (a - want).rem_euclid(2.0 * PI);
                worst = worst.max(d.min(2.0 * PI - d));
                let other = 2.0 * PI * j as f64 / 9.0 - s * kc * w * t;
                let d = (a - other).rem_euclid(2.0 * PI);
                turned = turned.max(d.min(2.0 * PI - d));
            }
        }
        let (fd, col) = jacobian_errors(&tr);
        eprintln!("balls, {}: jvp vs differences {fd:e}, full Jacobian vs jvp {col:e}", senses.name());
        // measured 6.9e-12 / 4.6e-15 for either sense (the worst at the pinion's bearing, which turns
        // counter-clockwise in both)
        assert!(fd < 2e-10 && col < 2e-14, "{fd:e} {col:e}");
    }
    eprintln!("rolling elements' angles against 2 pi j / Z + s w_c t: {worst:e} rad (the other way: {turned:e} rad)");
    // measured 8.9e-16 rad (round-off of the angle's sum); the other sense is 0.52 rad off
    assert!(worst < 1e-12 && turned > 0.1, "{worst:e} {turned:e}");
}

#[test]
fn in_a_run_up_the_physical_train_is_still_the_mirrored_common_one() {
    // the ramp's tangential unbalance force `me psi''` and the rates of the clock: psi'' = s a
    use crate::models::drive::{ProfileShape, SpeedProfile};
    let ramp = || SpeedProfile::new(ProfileShape::Linear, 800.0, 3000.0, 0.05).unwrap();
    for (name, build, on) in [("beams", beams as fn(Senses, [f64; 4], [f64; 4], f64) -> TrainRecord, "s2."), ("lumped", lumped, "wheel.")] {
        let probe = Train::new(build(Senses::Common, K_OUT, C_OUT, 0.0)).unwrap();
        let n = line_of_action(&probe);
        let physical = Train::new(build(Senses::Physical, K_OUT, C_OUT, 0.0)).unwrap().with_runup(ramp()).unwrap();
        let common = Train::new(build(Senses::Common, reflected(K_OUT, n), reflected(C_OUT, n), 2.0 * n.1.atan2(n.0))).unwrap().with_runup(ramp()).unwrap();
        let gap = mirror_gap(&physical, &common, on, n);
        let plain = mirror_gap(&physical, &probe.with_runup(ramp()).unwrap(), on, (0.0, 1.0));
        eprintln!("{name}, run-up: physical vs the mirrored common train {gap:e} (unmirrored {plain:e})");
        // measured 1.0e-16 (beams) and 2.0e-16 (lumped); without the sense on the tangential term 1.9e-4
        assert!(gap < 5e-15 && plain > 1e-6, "{name}: {gap:e} {plain:e}");
    }
}
