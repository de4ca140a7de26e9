//! Bearings at beam nodes with cross-coupled, tilting and speed-dependent
//! coefficients, and couplings between shafts (`elements/bearing.rs`,
//! `elements/coupling.rs`, `support_record.rs`): the linear parts against the
//! rotor's own assembly, the Jacobian against differences, the speed table
//! against the scalar bearing and in a run-up, the record's errors.

use super::record::*;
use super::test_records::{beam, energy_balance, harmonic_mesh, jacobian_errors, node, record, steel, Balance};
use super::Train;
use crate::model::Model;
use crate::models::drive::{ProfileShape, SpeedProfile};
use crate::rotor::{BeamShaft, Disc};

/// A cross-coupled bearing with tilts at `body`.
fn coupled(body: usize, k: f64, c: f64) -> Bearing {
    let co = LinearCoefficients { kxy: 0.3 * k, kyx: -0.4 * k, cxy: 0.1 * c, cyx: -0.2 * c, krx: 2e4, kry: 2e4, crx: 3.0, cry: 3.0, kz: 0.0, cz: 0.0, offset: 0.0, table: None };
    Bearing { body, kx: k, ky: 1.3 * k, cx: c, cy: c, rolling: None, coefficients: Some(Box::new(co)) }
}

/// One beam shaft (4 nodes) with a disc at node 1 and cross-coupled bearings at nodes 0 and 3, turning at `rpm`.
fn one_shaft(rpm: f64) -> TrainRecord {
    let mut bodies: Vec<Body> = (0..4).map(|k| node(&format!("s1.node{k}"), 0.0, 0.0, None, 0.0, 0.0)).collect();
    bodies[1] = node("s1.node1", 1.2, 1.1e-3, None, 0.0, 0.0);
    TrainRecord {
        speed_rpm: rpm,
        ..record(bodies, vec![coupled(0, 2e8, 300.0), coupled(3, 2e8, 300.0)], vec![beam("s1", 0, [0.0, 6e-4, 0.0, 0.0], 0.0)], vec![], vec![])
    }
}

/// Two beam shafts (4 nodes each) geared by a pinion at s1.node1 and a wheel at s2.node2,
/// cross-coupled bearings at s1's ends and s2.node3, a third shaft s3 (4 nodes) coupled to
/// s2.node0 from its node 3 (`coupling`), a bearing at s3.node0.
fn geared(coupling: CouplingSpec) -> TrainRecord {
    let mut bodies = vec![];
    for s in ["s1", "s2", "s3"] {
        for k in 0..4 {
            bodies.push(node(&format!("{s}.node{k}"), 0.0, 0.0, None, 0.0, 0.0));
        }
    }
    bodies[1] = node("s1.node1", 1.2, 1.1e-3, Some((0.0376, 20)), 0.0, 0.0);
    bodies[6] = node("s2.node2", 3.0, 6.0e-3, Some((0.0658, 35)), 0.0, 0.0);
    TrainRecord {
        couplings: vec![coupling],
        senses: crate::train::record::Senses::Common,
        ..record(
            bodies,
            vec![coupled(0, 2e8, 300.0), coupled(3, 2e8, 300.0), coupled(7, 3e8, 300.0), coupled(8, 3e8, 300.0)],
            vec![beam("s1", 0, [0.0, 6e-4, 0.0, 0.0], 0.0), beam("s2", 4, [0.0, 0.0, 3.2e-3, 0.0], 0.0), beam("s3", 8, [0.0; 4], 0.0)],
            vec![harmonic_mesh(1, 6, 3e8, 200.0, 2e-5, 25.0)],
            vec![
                TorqueSpec { body: 0, mean: 100.0, amplitude: 30.0, order: 20.0, of: 0, phase: 0.0, series: None, law: Default::default() },
                TorqueSpec { body: 8, mean: -175.0, amplitude: 0.0, order: 0.0, of: 0, phase: 0.0, series: None, law: Default::default() },
            ],
        )
    }
}

fn flexible(a: usize, b: usize) -> CouplingSpec {
    CouplingSpec { a, b, kx: 5e7, ky: 6e7, krx: 1e5, kry: 1.2e5, kt: 2e4, cx: 100.0, cy: 120.0, crx: 2.0, cry: 2.5, ct: 1.0 }
}

#[test]
fn cross_coupled_and_tilting_bearings_at_nodes_are_the_rotors_bearings() {
    let r = one_shaft(3000.0);
    let tr = Train::new(r.clone()).unwrap();
    let lin = tr.linearization();
    let spec = r.shafts[0].beam.as_ref().unwrap();
    let discs = vec![Disc { node: 1, mass: 1.2, jp: 1.1e-3, id: 6e-4 }];
    let brg = |node: usize| crate::rotor::Bearing {
        node,
        kxx: 2e8,
        kyy: 2.6e8,
        kxy: 0.6e8,
        kyx: -0.8e8,
        cxx: 300.0,
        cyy: 300.0,
        cxy: 30.0,
        cyx: -60.0,
        k_tilt: 2e4,
        c_tilt: 3.0,
        ..Default::default()
    };
    let rotor = BeamShaft { material: steel(), elements: spec.elements.clone(), discs, bearings: vec![brg(0), brg(3)], options: spec.options };
    let full = rotor.matrices().unwrap();
    let keep = |r: usize| 6 * (r / 5) + [0, 1, 3, 4, 5][r % 5];
    let n = tr.n;
    let w = tr.elements.bodies[0].w;
    let mut worst: f64 = 0.0;
    for (name, ours, theirs, scale) in [("M", &lin.mass, &full.m, 1.0), ("K", &lin.stiffness, &full.k, 1.0), ("C", &lin.damping, &full.c, 1.0), ("G", &lin.gyroscopic, &full.g, w)] {
        let big = theirs.iter().fold(0.0f64, |s, v| s.max(v.abs())) * scale;
        for i in 0..n {
            for j in 0..n {
                let e = (ours[i * n + j] - scale * theirs[keep(i) * full.n + keep(j)]).abs() / big.max(1e-300);
                worst = worst.max(e);
                // the same sums in the same order: exact
                assert!(e == 0.0, "{name}[{i}, {j}]: {} vs {}", ours[i * n + j], scale * theirs[keep(i) * full.n + keep(j)]);
            }
        }
    }
    // the bearing's own contribution is not symmetric: K[x, y] = kxy, K[y, x] = kyx
    let kb = &lin.elements[0].1;
    assert_eq!((kb[1], kb[n]), (0.6e8, -0.8e8));
    eprintln!("cross-coupled bearings at nodes vs the rotor's: worst {worst:e}");
}

#[test]
fn the_product_and_the_full_jacobian_match_differences_with_couplings_and_cross_coupled_bearings() {
    let m = Train::new(geared(flexible(11, 4))).unwrap();
    assert_eq!(m.elements.couplings.len(), 1);
    let (worst_fd, worst_col) = jacobian_errors(&m);
    eprintln!("couplings, cross-coupled bearings: jvp vs differences {worst_fd:e}, full Jacobian x v vs jvp {worst_col:e}");
    // measured 1.2e-11 (the differences' own error) and 6.8e-16
    assert!(worst_fd < 1e-10 && worst_col < 1e-14, "{worst_fd:e} {worst_col:e}");
}

#[test]
fn a_coupling_adds_its_springs_between_the_ends_and_ties_their_speeds() {
    let with = Train::new(geared(flexible(11, 4))).unwrap();
    let lin = with.linearization();
    let n = with.n;
    let kc = &lin.elements.iter().find(|(name, _)| name == "coupling[0]").unwrap().1;
    // ends s3.node3 (x at 55) and s2.node0 (x at 20): x, y, rx, ry, th
    let (a, b) = (55, 20);
    for (d, k) in [(0, 5e7), (1, 6e7), (2, 1e5), (3, 1.2e5), (4, 2e4)] {
        assert_eq!((kc[(a + d) * n + a + d], kc[(b + d) * n + b + d], kc[(a + d) * n + b + d], kc[(b + d) * n + a + d]), (k, k, -k, -k));
    }
    assert_eq!(kc.iter().filter(|&&v| v != 0.0).count(), 20);
    // s3 turns with s2 through the coupling alone
    let bodies = &with.elements.bodies;
    assert!(bodies[8..12].iter().all(|b| b.ratio == bodies[4].ratio));
    // without it, s3 has no speed
    let mut r = geared(flexible(11, 4));
    r.couplings.clear();
    let err = Train::new(r).unwrap_err().to_string();
    assert!(err.contains("no path reaches it"), "{err}");
}

#[test]
fn a_speed_table_at_a_table_speed_is_the_scalar_bearing_and_between_them_the_interpolation() {
    let table = |rpm: Vec<f64>| SpeedTable { rpm, columns: vec![(0, vec![1e8, 2e8, 4e8]), (2, vec![0.0, 1e7, 3e7]), (7, vec![-5.0, 5.0, 25.0])] };
    // driven from a lumped motor (a run-up's reference)
    let driven = |rpm: f64| {
        let mut r = one_shaft(rpm);
        r.bodies.push(Body { name: "motor".into(), kind: BodyKind::Rotor, j: 1e-2, lateral: false, mass: 0.0, base_radius: 0.0, teeth: 0, rho: 0.0, rho_phase: 0.0, spatial: None });
        r.shafts.push(Shaft { body_a: 4, body_b: Some(0), kt: 1e4, ct: 0.0, beam: None });
        r.reference_body = 4;
        r
    };
    let with_table = |rpm: f64| {
        let mut r = driven(rpm);
        let c = r.bearings[0].coefficients.as_mut().unwrap();
        c.table = Some(table(vec![1000.0, 2000.0, 4000.0]));
        r
    };
    let scalar = |rpm: f64, kx: f64, kxy: f64, cyx: f64| {
        let mut r = driven(rpm);
        r.bearings[0].kx = kx;
        let c = r.bearings[0].coefficients.as_mut().unwrap();
        (c.kxy, c.cyx) = (kxy, cyx);
        r
    };
    for (rpm, kx, kxy, cyx) in [(1000.0, 1e8, 0.0, -5.0), (2000.0, 2e8, 1e7, 5.0), (4000.0, 4e8, 3e7, 25.0), (3000.0, 3e8, 2e7, 15.0), (1500.0, 1.5e8, 0.5e7, 0.0)] {
        let a = Train::new(with_table(rpm)).unwrap().linearization();
        let b = Train::new(scalar(rpm, kx, kxy, cyx)).unwrap().linearization();
        // at table speeds and at these midpoints the interpolation is exact in floating point
        assert_eq!(a.stiffness, b.stiffness, "{rpm} r/min");
        assert_eq!(a.damping, b.damping, "{rpm} r/min");
    }
    // outside the table: an error naming the bearing, the speed and the range
    let err = Train::new(with_table(5000.0)).unwrap_err().to_string();
    assert!(err.contains("bearing[0].speed_table.rpm") && err.contains("5000 r/min") && err.contains("1000 to 4000 r/min"), "{err}");
    // in a run-up: the coefficients at the instantaneous speed, those of the train assembled at that speed
    let tr = Train::new(with_table(2000.0)).unwrap();
    let w = |rpm: f64| rpm * std::f64::consts::PI / 30.0;
    let up = tr.clone().with_runup(SpeedProfile::new(ProfileShape::Linear, w(1000.0), w(4000.0), 1.0).unwrap()).unwrap();
    let n = up.n;
    let (ix, iy) = up.elements.bodies[0].xy.unwrap();
    let x: Vec<f64> = (0..2 * n).map(|i| 1e-6 * ((i * 3) as f64 * 0.7).sin()).collect();
    let mut worst: f64 = 0.0;
    for t in [0.0, 0.25, 0.5, 0.8, 1.0] {
        let rpm = 1000.0 + 3000.0 * t;
        let at = Train::new(with_table(rpm)).unwrap();
        let mode = up.mode_at(t, &x);
        let (ja, jb) = (up.jacobian(t, &x, mode), at.jacobian(t, &x, at.mode_at(t, &x)));
        // the bearing's rows of the force Jacobian (x, y of node 0): the same coefficients
        for r in [n + ix, n + iy] {
            for c in [ix, iy, n + ix, n + iy] {
                let e = (ja[r * 2 * n + c] - jb[r * 2 * n + c]).abs() / jb[r * 2 * n + c].abs().max(1.0);
                worst = worst.max(e);
            }
        }
    }
    eprintln!("run-up bearing coefficients vs the train at that speed: worst {worst:e}");
    // measured 3.5e-14 (the same interpolation at the speed the clock's rate gives, rounded)
    assert!(worst < 1e-12, "{worst:e}");
    // a run-up beyond the table is refused
    let err = tr.with_runup(SpeedProfile::new(ProfileShape::Linear, w(1000.0), w(5000.0), 1.0).unwrap()).unwrap_err().to_string();
    assert!(err.contains("bearing[0].speed_table.rpm") && err.contains("5000 r/min"), "{err}");
}

#[test]
fn bad_records_are_refused_by_name() {
    let cases: Vec<(Box<dyn Fn(&mut TrainRecord)>, &str)> = vec![
        (Box::new(|r| r.bearings[0].coefficients.as_mut().unwrap().krx = -1.0), "bearing[0].krx"),
        (Box::new(|r| r.bearings[0].coefficients.as_mut().unwrap().kxy = f64::NAN), "bearing[0].kxy"),
        (Box::new(|r| r.bearings[0].coefficients.as_mut().unwrap().table = Some(SpeedTable { rpm: vec![1000.0], columns: vec![(0, vec![1.0])] })), "bearing[0].speed_table.rpm"),
        (Box::new(|r| r.bearings[0].coefficients.as_mut().unwrap().table = Some(SpeedTable { rpm: vec![1000.0, 900.0], columns: vec![(0, vec![1.0, 2.0])] })), "bearing[0].speed_table.rpm[1]"),
        (Box::new(|r| r.bearings[0].coefficients.as_mut().unwrap().table = Some(SpeedTable { rpm: vec![1000.0, 2000.0], columns: vec![(1, vec![1.0])] })), "bearing[0].speed_table.ky"),
        (Box::new(|r| r.bearings[0].coefficients.as_mut().unwrap().table = Some(SpeedTable { rpm: vec![1000.0, 2000.0], columns: vec![(0, vec![1.0, -2.0])] })), "bearing[0].speed_table.kx[1]"),
        (Box::new(|r| r.couplings = vec![CouplingSpec { a: 0, b: 2, kx: 1.0, ..Default::default() }]), "coupling[0].b"),
        (Box::new(|r| r.couplings = vec![CouplingSpec { a: 0, b: 0, kx: 1.0, ..Default::default() }]), "coupling[0].b"),
        (Box::new(|r| r.couplings = vec![CouplingSpec { a: 0, b: 9, kx: 1.0, ..Default::default() }]), "coupling[0].b"),
        (Box::new(|r| r.couplings = vec![CouplingSpec { a: 0, b: 1, ..Default::default() }]), "coupling[0].kx"),
    ];
    for (change, field) in cases {
        let mut r = one_shaft(3000.0);
        change(&mut r);
        let err = Train::new(r).unwrap_err().to_string();
        assert!(err.contains(field), "{field}: {err}");
    }
    // tilts on a lumped body
    let mut r = one_shaft(3000.0);
    r.bodies.push(Body { name: "hub".into(), kind: BodyKind::Rotor, j: 1e-3, lateral: true, mass: 1.0, base_radius: 0.0, teeth: 0, rho: 0.0, rho_phase: 0.0, spatial: None });
    r.shafts.push(Shaft { body_a: 4, body_b: Some(0), kt: 1e4, ct: 0.0, beam: None });
    r.bearings.push(coupled(4, 1e7, 0.0));
    let err = Train::new(r.clone()).unwrap_err().to_string();
    assert!(err.contains("bearing[2].krx") && err.contains("'hub' has no tilts"), "{err}");
    // a coupling's tilt to a lumped body
    r.bearings[2].coefficients = None;
    r.couplings = vec![CouplingSpec { a: 4, b: 3, kx: 1e6, krx: 1.0, ..Default::default() }];
    let err = Train::new(r.clone()).unwrap_err().to_string();
    assert!(err.contains("coupling[0].krx"), "{err}");
    // ends at different speeds: the coupling's loop
    let mut g = geared(flexible(11, 4));
    g.couplings.push(CouplingSpec { a: 9, b: 0, kx: 1e6, ..Default::default() });
    let err = Train::new(g).unwrap_err().to_string();
    // s3 turns only through couplings, here two from shafts of different speeds: the loop they close
    // fails at s3's own elements, the message names the coupling the speed came by (a coupling
    // between two shafts whose speeds the meshes fix is named itself: tests/test_node_bearings.py)
    assert!(err.contains("by coupling[") && err.contains("which turn at different speeds"), "{err}");
    // a coupling between two shafts whose speeds the mesh fixes (1500 and 857 r/min): named itself
    let mut g = geared(flexible(11, 4));
    g.couplings.push(CouplingSpec { a: 0, b: 5, kx: 1e6, ..Default::default() });
    let err = Train::new(g).unwrap_err().to_string();
    assert!(err.contains("coupling[1].b") && err.contains("the coupling ties 's1.node0' (1500 r/min"), "{err}");
    // cross-coupled keys on a rolling bearing
    let mut r = one_shaft(3000.0);
    r.bearings[0].kx = 0.0;
    r.bearings[0].ky = 0.0;
    r.bearings[0].rolling = Some(Rolling {
        kind: RollingKind::Ball,
        elements: 8,
        pitch_diameter: 0.05,
        element_diameter: 0.01,
        contact_angle_deg: 0.0,
        clearance: 0.0,
        contact_stiffness: 1e10,
        linearized_at: None,
        defect: None,
        rotating: RotatingRing::Inner,
    });
    let err = Train::new(r).unwrap_err().to_string();
    assert!(err.contains("bearing[0].kxy") && err.contains("kind = 'ball'"), "{err}");
}

#[test]
fn an_undamped_train_with_a_coupling_and_symmetric_cross_coupled_bearings_keeps_its_energy_balance() {
    // no damping anywhere; the bearings' cross-coupling symmetric (kxy = kyx: conservative)
    let mut r = geared(CouplingSpec { cx: 0.0, cy: 0.0, crx: 0.0, cry: 0.0, ct: 0.0, ..flexible(11, 4) });
    r.meshes[0].cm = 0.0;
    for b in &mut r.bearings {
        (b.cx, b.cy) = (0.0, 0.0);
        let c = b.coefficients.as_mut().unwrap();
        (c.kyx, c.cxy, c.cyx, c.crx, c.cry) = (c.kxy, 0.0, 0.0, 0.0, 0.0);
    }
    r.torques[0].amplitude = 150.0;
    let tr = Train::new(r).unwrap();
    let Balance { de, w_in, w_k, residual, size, contact_losses } = energy_balance(&tr);
    eprintln!(
        "coupled train: dE = {de:e} J, W_in = {w_in:e}, W_k = {w_k:e}, residual {residual:e} ({:e} of the terms), contact losses {contact_losses}",
        residual.abs() / size
    );
    assert!(contact_losses > 0 && w_k.abs() > 1e3 * residual.abs());
    // measured 4.2e-14 of the terms (rtol 1e-11), 46 contact losses
    assert!(residual.abs() < 5e-13 * size, "residual {residual:e} of {size:e}");
}
