//! Beam shafts in a train (`elements/beam.rs`): the weight against the total
//! mass, the mass solve against the mass matrix, the linear parts against the
//! rotor's own assembly, the Jacobian against differences, and the energy
//! balance of an undamped geared beam rotor with backlash and contact loss.

use super::record::*;
use super::test_records::{beam, Balance, energy_balance, harmonic_mesh, jacobian_errors, node, record, refused_field, renumber, steel};
use super::Train;
use crate::model::Model;
use crate::rotor::{BeamShaft, Disc, Section};

fn bearing(body: usize, k: f64, c: f64) -> Bearing {
    Bearing { body, kx: k, ky: 1.3 * k, cx: c, cy: c, rolling: None, coefficients: None }
}

/// Two beam shafts (4 nodes each), a pinion (20 teeth) at node 1 of the first
/// and a wheel (35 teeth) at node 2 of the second, bearings at both ends, a
/// motor torque at the first shaft's node 0 and the load at the second's node 3.
fn geared(backlash: f64, td_amp: f64, c_bearing: f64, cm: f64, rho: f64) -> TrainRecord {
    geared_with(backlash, td_amp, c_bearing, cm, rho, 0.0)
}

/// [`geared`] with the shafts' stiffness-proportional damping `beta` (s).
fn geared_with(backlash: f64, td_amp: f64, c_bearing: f64, cm: f64, rho: f64, beta: f64) -> TrainRecord {
    let mut bodies = vec![];
    for s in ["s1", "s2"] {
        for k in 0..4 {
            bodies.push(node(&format!("{s}.node{k}"), 0.0, 0.0, None, 0.0, 0.3));
        }
    }
    bodies[1] = node("s1.node1", 1.2, 1.1e-3, Some((0.0376, 20)), rho, 0.3);
    bodies[6] = node("s2.node2", 3.0, 6.0e-3, Some((0.0658, 35)), 0.0, 0.3);
    record(
        bodies,
        vec![bearing(0, 2e8, c_bearing), bearing(3, 2e8, c_bearing), bearing(4, 3e8, c_bearing), bearing(7, 3e8, c_bearing)],
        vec![beam("s1", 0, [0.0, 6e-4, 0.0, 0.0], beta), beam("s2", 4, [0.0, 0.0, 3.2e-3, 0.0], beta)],
        vec![harmonic_mesh(1, 6, 3e8, cm, backlash, 25.0)],
        vec![
            TorqueSpec { body: 0, mean: 100.0, amplitude: td_amp, order: 20.0, of: 0, phase: 0.0, series: None, law: Default::default() },
            TorqueSpec { body: 7, mean: -175.0, amplitude: 0.0, order: 0.0, of: 0, phase: 0.0, series: None, law: Default::default() },
        ],
    )
}

#[test]
fn a_beam_node_has_five_contiguous_dofs_and_the_nodes_share_the_speed() {
    let tr = Train::new(geared(1e-5, 0.0, 300.0, 200.0, 0.0)).unwrap();
    assert_eq!(tr.n, 40);
    assert_eq!(&tr.dof_names[..6], &["s1.node0.x", "s1.node0.y", "s1.node0.rx", "s1.node0.ry", "s1.node0.th", "s1.node1.x"]);
    let b = &tr.elements.bodies;
    assert!(b[..4].iter().all(|n| n.ratio == b[0].ratio));
    // 20 / 35 teeth
    assert_eq!((b[5].ratio.num, b[5].ratio.den), (4, 7));
    assert_eq!(tr.elements.beams.len(), 2);
    assert_eq!(tr.elements.beams[1].offset, 20);
}

#[test]
fn the_weight_is_the_total_mass_and_the_mass_solve_inverts_the_mass() {
    let tr = Train::new(geared(1e-5, 0.0, 300.0, 200.0, 0.0)).unwrap();
    for (s, extra) in tr.elements.beams.iter().zip([1.2, 3.0]) {
        // the shaft's mass from its sections (independent of the matrices)
        let spec = tr.record.shafts[s.index].beam.as_ref().unwrap();
        let shaft_mass: f64 = spec.elements.iter().map(|e| 7810.0 * e.area() * e.length).sum();
        let fy: f64 = (0..4).map(|k| s.weight[5 * k + 1]).sum();
        let fx: f64 = (0..4).map(|k| s.weight[5 * k]).sum();
        let rel = (fy + 9.81 * (shaft_mass + extra)).abs() / (9.81 * (shaft_mass + extra));
        eprintln!("weight {fy} N vs {} N: {rel:e}", -9.81 * (shaft_mass + extra));
        // measured 1.3e-16
        assert!(rel < 1e-14 && fx == 0.0);
        // M (M^-1 f) = f on a spread of forces
        let f: Vec<f64> = (0..s.nb).map(|i| ((i * 7 + 1) as f64 * 0.43).sin()).collect();
        let mut a = f.clone();
        s.solve(&mut a);
        let back: Vec<f64> = (0..s.nb).map(|i| (0..s.nb).map(|j| s.m[i * s.nb + j] * a[j]).sum()).collect();
        let err = back.iter().zip(&f).map(|(b, f)| (b - f).abs()).fold(0.0, f64::max);
        eprintln!("mass solve residual {err:e} (band {})", s.band);
        // measured 2.2e-14 (forces of order 1 N, masses of order 1 kg)
        assert!(err < 1e-13);
        // two nodes of five DOFs: x of one node and ry of the next are 8 apart
        assert_eq!(s.band, 8);
    }
}

#[test]
fn the_linear_parts_are_the_rotors_matrices_without_the_axial_dofs() {
    // the rotor's assembly (rotor/shaft.rs) with the same discs and bearings, its axial
    // rows and columns dropped, against the train's linearization of the first shaft
    let beta = 2e-6;
    let mut r = geared_with(1e-5, 0.0, 300.0, 200.0, 0.0, beta);
    r.meshes.clear();
    r.torques.clear();
    r.shafts.truncate(1);
    r.bodies.truncate(4);
    r.bearings.truncate(2);
    let tr = Train::new(r.clone()).unwrap();
    let lin = tr.linearization();
    let spec = r.shafts[0].beam.as_ref().unwrap();
    let discs = vec![Disc { node: 1, mass: 1.2, jp: 1.1e-3, id: 6e-4 }];
    let brg = |node: usize| crate::rotor::Bearing { node, kxx: 2e8, kyy: 2.6e8, cxx: 300.0, cyy: 300.0, ..Default::default() };
    let rotor = BeamShaft { material: steel(), elements: spec.elements.clone(), discs, bearings: vec![brg(0), brg(3)], options: spec.options };
    let full = rotor.matrices().unwrap();
    let keep = |r: usize| 6 * (r / 5) + [0, 1, 3, 4, 5][r % 5];
    // the shafts' damping beta K of the elements (the bare shaft's K) beside the bearings'
    let bare = BeamShaft { discs: vec![], bearings: vec![], ..rotor.clone() }.matrices().unwrap();
    let c_full: Vec<f64> = full.c.iter().zip(&bare.k).map(|(c, k)| c + beta * k).collect();
    let n = tr.n;
    let w = tr.elements.bodies[0].w;

    let mut worst: f64 = 0.0;
    for (name, ours, theirs, scale) in [
        ("M", &lin.mass, &full.m, 1.0),
        ("K", &lin.stiffness, &full.k, 1.0),
        ("C", &lin.damping, &c_full, 1.0),
        ("G", &lin.gyroscopic, &full.g, w),
    ] {
        let big = theirs.iter().fold(0.0f64, |s, v| s.max(v.abs())) * scale;
        for i in 0..n {
            for j in 0..n {
                let e = (ours[i * n + j] - scale * theirs[keep(i) * full.n + keep(j)]).abs() / big.max(1e-300);
                worst = worst.max(e);
                assert!(e < 1e-15, "{name}[{i}, {j}]: {} vs {}", ours[i * n + j], scale * theirs[keep(i) * full.n + keep(j)]);
            }
        }
    }
    eprintln!("linear parts vs the rotor's: worst {worst:e}");
}

#[test]
fn the_product_and_the_full_jacobian_match_differences_with_unbalance() {
    let m = Train::new(geared_with(2e-5, 30.0, 300.0, 200.0, 1e-3, 3e-6)).unwrap();
    let (worst_fd, worst_col) = jacobian_errors(&m);
    eprintln!("beam train: jvp vs differences {worst_fd:e}, full Jacobian x v vs jvp {worst_col:e}");
    // measured 7.7e-12 (the differences' own error) and 6.2e-16 (the same derivatives summed in another order)
    assert!(worst_fd < 1e-10 && worst_col < 1e-14, "{worst_fd:e} {worst_col:e}");
}

#[test]
fn an_undamped_geared_beam_rotor_keeps_its_energy_balance_through_contact_loss() {
    // no bearing or mesh damping: the energy changes by the torques' work plus the
    // mesh stiffness's parametric work only (the gyroscopic forces do none)
    let tr = Train::new(geared(3e-5, 150.0, 0.0, 0.0, 0.0)).unwrap();
    let Balance { de, w_in, w_k, residual, size, contact_losses } = energy_balance(&tr);
    eprintln!(
        "geared beam rotor: dE = {de:e} J, W_in = {w_in:e}, W_k = {w_k:e}, residual {residual:e} ({:e} of the terms), contact losses {contact_losses}",
        residual.abs() / size
    );
    assert!(contact_losses > 0);
    assert!(w_k.abs() > 1e3 * residual.abs());
    // measured 5.9e-14 of the terms (rtol 1e-11), 4 contact losses
    assert!(residual.abs() < 5e-13 * size, "residual {residual:e} of {size:e}");
}

#[test]
fn bad_beam_records_are_refused_by_name() {
    let field = refused_field;
    let mut r = geared(1e-5, 0.0, 300.0, 200.0, 0.0);
    r.shafts[0].beam.as_mut().unwrap().elements[1].id = 0.06;
    assert_eq!(field(r), "shaft[0].elements[1].id");
    // a fifth node on the first shaft would be the second shaft's node 0: the second is refused
    let mut r = geared(1e-5, 0.0, 300.0, 200.0, 0.0);
    let b = r.shafts[0].beam.as_mut().unwrap();
    b.elements.push(Section { length: 0.1, od: 0.04, id: 0.0 });
    b.id.push(0.0);
    assert_eq!(field(r), "shaft[1].body_a");
    let mut r = geared(1e-5, 0.0, 300.0, 200.0, 0.0);
    r.shafts[0].beam.as_mut().unwrap().id.pop();
    assert_eq!(field(r), "shaft[0].id");
    let mut r = geared(1e-5, 0.0, 300.0, 200.0, 0.0);
    r.bodies[2].lateral = false;
    assert_eq!(field(r), "shaft[0].node2.lateral");
    let mut r = geared(1e-5, 0.0, 300.0, 200.0, 0.0);
    r.shafts[0].kt = 1e4;
    assert_eq!(field(r), "shaft[0].kt");
    let mut r = geared(1e-5, 0.0, 300.0, 200.0, 0.0);
    r.bodies[1].mass = -1.0;
    assert_eq!(field(r), "shaft[0].node1.mass");
}

/// [`geared_with`] with both shafts reduced (Craig-Bampton, `modes` fixed-interface modes each):
/// the bare nodes nothing is at (s1.node2, s2.node1) condensed, the other bodies re-indexed.
fn reduced(r: TrainRecord, modes: usize) -> TrainRecord {
    reduced_tilts(r, modes, true)
}

/// [`reduced`] with the kept nodes' tilts physical (`tilts`) or condensed with the interior.
fn reduced_tilts(mut r: TrainRecord, modes: usize, tilts: bool) -> TrainRecord {
    let new = |i: usize| [Some(0), Some(1), None, Some(2), Some(3), None, Some(4), Some(5)][i].expect("a kept node");
    r.bodies = r.bodies.iter().enumerate().filter(|(i, _)| *i != 2 && *i != 5).map(|(_, b)| b.clone()).collect();
    renumber(&mut r, new);
    for (s, (first, kept)) in r.shafts.iter_mut().zip([(0, vec![0, 1, 3]), (3, vec![0, 2, 3])]) {
        s.body_a = first;
        let flags = if tilts { vec![] } else { vec![false; kept.len()] };
        s.beam.as_mut().unwrap().reduction = Some(BeamReduction { kept, modes, tilts: flags });
    }
    r
}

/// The undamped natural frequencies (rad/s, increasing; the rigid rotation's 0 first) of a train's linearization.
fn natural_frequencies(tr: &Train) -> Vec<f64> {
    let lin = tr.linearization();
    let (vals, _) = super::elements::beam::reduction::generalized_eigen(&lin.stiffness, &lin.mass, lin.n).unwrap();
    vals.iter().map(|l| l.max(0.0).sqrt()).collect()
}

#[test]
fn a_reduced_train_with_all_interior_modes_is_the_full_train() {
    let full = Train::new(geared(1e-5, 0.0, 300.0, 200.0, 0.0)).unwrap();
    let ours = Train::new(reduced(geared(1e-5, 0.0, 300.0, 200.0, 0.0), 5)).unwrap();
    assert_eq!((full.n, ours.n), (40, 40));
    assert_eq!(&ours.dof_names[10..20], &["s1.node3.x", "s1.node3.y", "s1.node3.rx", "s1.node3.ry", "s1.node3.th", "s1.mode1", "s1.mode2", "s1.mode3", "s1.mode4", "s1.mode5"]);
    assert_eq!((ours.elements.beams[1].offset, ours.elements.beams[1].nodes, ours.elements.beams[1].modes), (20, 3, 5));
    let (a, b) = (natural_frequencies(&full), natural_frequencies(&ours));
    // the rigid rotation: 0 in both (round-off of a singular K)
    assert!(a[0] < 1e-6 * a[1] && b[0] < 1e-6 * b[1], "{} {}", a[0], b[0]);
    let rel = a[1..].iter().zip(&b[1..]).map(|(x, y)| ((x - y) / x).abs()).fold(0.0, f64::max);
    eprintln!("reduced (all interior modes) vs full train: frequencies {rel:e}, lowest {:.1} rad/s", a[1]);
    // measured 1.8e-14 (the same space in two bases); a wrong T or DOF map moves them by far more
    assert!(rel < 1e-12, "{rel:e}");
    // fewer modes: upper bounds, the error falling with their number
    let mut last = f64::INFINITY;
    for modes in [1, 2, 4] {
        let c = natural_frequencies(&Train::new(reduced(geared(1e-5, 0.0, 300.0, 200.0, 0.0), modes)).unwrap());
        let err = (1..8).map(|i| (c[i] - a[i]) / a[i]).fold(0.0, f64::max);
        assert!((1..8).all(|i| c[i] >= a[i] * (1.0 - 1e-12)) && err < last, "{modes}: {err:e}");
        last = err;
    }
}

#[test]
fn the_product_and_the_full_jacobian_of_a_reduced_train_match_differences() {
    let m = Train::new(reduced(geared_with(2e-5, 30.0, 300.0, 200.0, 1e-3, 3e-6), 2)).unwrap();
    let mut scale = vec![0.0; m.dim()];
    m.state_scale(&mut scale);
    assert!(scale.iter().all(|&s| s > 0.0));
    let (worst_fd, worst_col) = jacobian_errors(&m);
    eprintln!("reduced beam train: jvp vs differences {worst_fd:e}, full Jacobian x v vs jvp {worst_col:e}");
    // measured 6.2e-12 (the differences' own error) and 3.9e-16
    assert!(worst_fd < 1e-10 && worst_col < 1e-14, "{worst_fd:e} {worst_col:e}");
}

#[test]
fn an_undamped_reduced_geared_beam_rotor_keeps_its_energy_balance_through_contact_loss() {
    let tr = Train::new(reduced(geared(3e-5, 150.0, 0.0, 0.0, 0.0), 2)).unwrap();
    let Balance { residual, size, contact_losses, .. } = energy_balance(&tr);
    eprintln!("reduced geared beam rotor: residual {:e} of the terms, contact losses {contact_losses}", residual.abs() / size);
    assert!(contact_losses > 0);
    // measured 4.6e-14 of the terms (rtol 1e-11), 5 contact losses
    assert!(residual.abs() < 5e-13 * size, "residual {residual:e} of {size:e}");
}

#[test]
fn a_reduced_train_with_its_kept_nodes_tilts_condensed_is_the_full_train_with_every_interior_mode() {
    // the interior of each shaft: its condensed node's 5 DOFs and the 3 kept nodes' tilts
    let full = Train::new(geared(1e-5, 0.0, 300.0, 200.0, 0.0)).unwrap();
    let ours = Train::new(reduced_tilts(geared(1e-5, 0.0, 300.0, 200.0, 0.0), 11, false)).unwrap();
    assert_eq!((full.n, ours.n), (40, 40));
    assert_eq!(&ours.dof_names[6..12], &["s1.node3.x", "s1.node3.y", "s1.node3.th", "s1.mode1", "s1.mode2", "s1.mode3"]);
    let b = &ours.elements.beams[1];
    assert_eq!((b.offset, b.nodes, b.modes, b.starts.clone(), b.th.clone()), (20, 3, 11, vec![0, 3, 6, 9], vec![2, 5, 8]));
    let (a, c) = (natural_frequencies(&full), natural_frequencies(&ours));
    let rel = a[1..].iter().zip(&c[1..]).map(|(x, y)| ((x - y) / x).abs()).fold(0.0, f64::max);
    eprintln!("reduced, tilts condensed (all interior modes) vs full train: frequencies {rel:e}");
    // measured 1.4e-14 (the same space in another basis)
    assert!(rel < 1e-12, "{rel:e}");
    // fewer modes: upper bounds, falling with their number
    let mut last = f64::INFINITY;
    for modes in [1, 2, 4, 8] {
        let c = natural_frequencies(&Train::new(reduced_tilts(geared(1e-5, 0.0, 300.0, 200.0, 0.0), modes, false)).unwrap());
        let err = (1..8).map(|i| (c[i] - a[i]) / a[i]).fold(0.0, f64::max);
        assert!((1..8).all(|i| c[i] >= a[i] * (1.0 - 1e-12)) && err < last, "{modes}: {err:e}");
        last = err;
    }
    // the tangent, the full Jacobian, the state scale and the energy balance on the smaller boundary
    let m = Train::new(reduced_tilts(geared_with(2e-5, 30.0, 300.0, 200.0, 1e-3, 3e-6), 2, false)).unwrap();
    let mut scale = vec![0.0; m.dim()];
    m.state_scale(&mut scale);
    assert!(scale.iter().all(|&s| s > 0.0));
    let (worst_fd, worst_col) = jacobian_errors(&m);
    // measured 1.4e-11 (the differences' own error) and 6.4e-16
    assert!(worst_fd < 1e-10 && worst_col < 1e-14, "{worst_fd:e} {worst_col:e}");
    let tr = Train::new(reduced_tilts(geared(3e-5, 150.0, 0.0, 0.0, 0.0), 2, false)).unwrap();
    let Balance { residual, size, contact_losses, .. } = energy_balance(&tr);
    eprintln!("reduced, tilts condensed: jvp {worst_fd:e}, Jacobian {worst_col:e}, energy residual {:e} of the terms, {contact_losses} contact losses", residual.abs() / size);
    // measured 2.0e-13 of the terms (rtol 1e-11), 6 contact losses
    assert!(contact_losses > 0 && residual.abs() < 1e-12 * size, "residual {residual:e} of {size:e}");
}

#[test]
fn what_acts_on_a_kept_nodes_tilts_needs_them_physical() {
    let mut r = reduced_tilts(geared(1e-5, 0.0, 300.0, 200.0, 0.0), 2, false);
    r.bearings[0].coefficients = Some(Box::new(LinearCoefficients { krx: 1e6, ..Default::default() }));
    let err = Train::new(r).unwrap_err().to_string();
    assert!(err.contains("bearing[0].krx") && err.contains("tilts the reduction condenses") && err.contains("reduction.tilts[0] = false"), "{err}");
    let mut r = reduced_tilts(geared(1e-5, 0.0, 300.0, 200.0, 0.0), 2, false);
    r.shafts[0].beam.as_mut().unwrap().reduction.as_mut().unwrap().tilts = vec![false];
    let err = Train::new(r).unwrap_err().to_string();
    assert!(err.contains("tilts") && err.contains("one flag per kept node (3)"), "{err}");
    // a single kept node holds the shaft's rigid tilts by its own tilts
    let mut shaft = beam("s", 0, [0.0; 4], 0.0);
    shaft.beam.as_mut().unwrap().reduction = Some(BeamReduction { kept: vec![0], modes: 1, tilts: vec![false] });
    let r = record(vec![node("s.node0", 2.0, 0.01, None, 0.0, 0.0)], vec![bearing(0, 1e8, 100.0)], vec![shaft], vec![], vec![]);
    let err = Train::new(r).unwrap_err().to_string();
    assert!(err.contains("tilts[0]") && err.contains("a single kept node"), "{err}");
}
