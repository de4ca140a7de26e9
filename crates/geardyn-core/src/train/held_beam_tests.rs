//! A prescribed rotation at a beam node (`elements/beam.rs`, `Held`): a torque with
//! `law = 'speed'` on a node and a run-up whose reference is a node. Checked against the
//! constrained equation itself (`M_ff a_f + M_fr a_r = F_f`, the forces read off the
//! unconstrained train), against the same shaft driven through a very stiff torsional shaft
//! from a lumped kinematic body (the difference falling as `1 / kt`), and the tangent and the
//! full Jacobian against central differences of the right-hand side with the constraint active.

use super::jacobian::tests::{difference, scaled_rel};
use super::record::*;
use super::test_records::{beam, harmonic_mesh, jacobian_errors, node, record, renumber};
use super::tests::rel_diff;
use super::Train;
use crate::integrate::NoObserver;
use crate::model::Model;
use crate::models::drive::{ProfileShape, SpeedProfile};
use crate::solve::{propagate, Solver};

fn bearing(body: usize, k: f64) -> Bearing {
    Bearing { body, kx: k, ky: 1.2 * k, cx: 400.0, cy: 400.0, rolling: None, coefficients: None }
}

fn torque(body: usize, mean: f64, law: TorqueLaw) -> TorqueSpec {
    TorqueSpec { body, mean, amplitude: 0.0, order: 2.0, of: body, phase: 0.3, series: None, law }
}

/// A beam shaft of three elements (nodes 0..3: a journal at node 0, a pinion (20 teeth) with an
/// unbalance at node 2, a disc at node 3) on bearings at its ends, meshing with a lumped wheel
/// (40 teeth, body 4) on its own bearing. `drive`: None, the shaft's node 0 is the driven
/// member; `Some(kt)`, a torsional motor (body 5) drives node 0 through a torsional shaft of
/// stiffness `kt` (and a damping `1e-7 kt`, so that its own fast mode, rung by the steps of a
/// run-up's acceleration, dies out within 0.2 ms; its compliance stays `1 / kt` at the train's
/// frequencies). `prescribed`: the driven member's speed prescribed with a ripple (3 rad/s at
/// twice the shaft speed) and the loads on the wheel and the disc; else no torque (a run-up).
fn driven(drive: Option<f64>, prescribed: bool) -> TrainRecord {
    let mut bodies = vec![
        node("s.node0", 0.5, 2e-4, None, 0.0, 0.0),
        node("s.node1", 0.0, 0.0, None, 0.0, 0.0),
        node("s.node2", 1.2, 1.1e-3, Some((0.04, 20)), 2e-5, 0.4),
        node("s.node3", 4.0, 1.5e-2, None, 0.0, 0.0),
        Body { name: "wheel".into(), kind: BodyKind::Gear, j: 2e-2, lateral: true, mass: 3.0, base_radius: 0.08, teeth: 40, rho: 0.0, rho_phase: 0.0, spatial: None },
    ];
    let mut shafts = vec![beam("s", 0, [0.0, 0.0, 6e-4, 8e-3], 1e-6)];
    let driver = match drive {
        None => 0,
        Some(kt) => {
            bodies.push(Body { name: "motor".into(), kind: BodyKind::Rotor, j: 0.5, lateral: false, mass: 0.0, base_radius: 0.0, teeth: 0, rho: 0.0, rho_phase: 0.0, spatial: None });
            shafts.push(Shaft { body_a: 5, body_b: Some(0), kt, ct: 1e-7 * kt, beam: None });
            5
        }
    };
    let torques = if prescribed { vec![torque(driver, 0.0, TorqueLaw::Speed { ripple: 3.0 }), torque(4, -40.0, TorqueLaw::Harmonic), torque(3, -10.0, TorqueLaw::Harmonic)] } else { vec![] };
    let mut r = record(bodies, vec![bearing(0, 2e8), bearing(3, 2e8), bearing(4, 3e8)], shafts, vec![harmonic_mesh(2, 4, 3e8, 300.0, 0.0, 25.0)], torques);
    r.reference_body = driver;
    r
}

/// [`driven`] with its shaft reduced (Craig-Bampton, two fixed-interface modes): the bare node 1
/// condensed, nodes 0, 2, 3 kept (node 0's rotation, the held one, a kept node's), the other
/// bodies re-indexed.
fn reduced(mut r: TrainRecord) -> TrainRecord {
    let new = |i: usize| if i == 0 { 0 } else { assert!(i != 1, "node 1 is condensed"); i - 1 };
    r.bodies.remove(1);
    renumber(&mut r, new);
    for s in &mut r.shafts {
        s.body_a = new(s.body_a);
        s.body_b = s.body_b.map(new);
    }
    r.shafts[0].beam.as_mut().unwrap().reduction = Some(BeamReduction { kept: vec![0, 2, 3], modes: 2, tilts: vec![] });
    r
}

/// The full shaft's record and the reduced one's.
fn both(drive: Option<f64>, prescribed: bool) -> [TrainRecord; 2] {
    [driven(drive, prescribed), reduced(driven(drive, prescribed))]
}

/// A spread state around `x0` (a few state scales) and a direction.
fn spread(tr: &Train, x0: &[f64], k: usize) -> (Vec<f64>, Vec<f64>) {
    let n = tr.dim();
    let mut scale = vec![0.0; n];
    tr.state_scale(&mut scale);
    let x = (0..n).map(|i| x0[i] + 3.0 * scale[i] * ((i * 7 + k * 3) as f64 * 0.61).sin()).collect();
    let v = (0..n).map(|i| scale[i] * ((i * 5 + k) as f64 * 0.37).cos()).collect();
    (x, v)
}

/// `(M a)_f` over the block's rows but `r`, `M` the shaft's.
fn mass_times(tr: &Train, a: &[f64], r: usize) -> Vec<f64> {
    let s = &tr.elements.beams[0];
    (0..s.nb).filter(|&i| i != r).map(|i| (0..s.nb).map(|j| s.m[i * s.nb + j] * a[tr.n + s.offset + j]).sum()).collect()
}

fn worst_rel(a: &[f64], b: &[f64]) -> f64 {
    let size = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    a.iter().zip(b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / size
}

#[test]
fn a_prescribed_speed_at_a_node_solves_the_constrained_block() {
    let (mut worst, mut held) = (0.0f64, 0.0f64);
    for r in both(None, true) {
        let tr = Train::new(r).unwrap();
        let k = tr.kinematic.unwrap();
        assert_eq!((k.th, tr.elements.beams[0].held.as_ref().unwrap().r), (4, 4));
        // the same train with every DOF free: its accelerations are M^-1 F of the same forces
        let mut free = tr.clone();
        (free.kinematic, free.elements.beams[0].held) = (None, None);
        let x0 = tr.static_equilibrium().unwrap();
        let nb = tr.elements.beams[0].nb;
        for trial in 0..4 {
            let (x, _) = spread(&tr, &x0, trial);
            let t = 0.0021 + 1.3e-3 * trial as f64;
            let (mut a, mut u) = (vec![0.0; tr.dim()], vec![0.0; tr.dim()]);
            tr.rhs_plain(t, &x, &mut a);
            free.rhs_plain(t, &x, &mut u);
            // the held rotation has its prescribed acceleration, the free rows M_ff a_f + M_fr a_r = F_f
            held = held.max((a[tr.n + k.th] - k.acceleration(t)).abs());
            worst = worst.max(worst_rel(&mass_times(&tr, &a, 4), &mass_times(&free, &u, 4)));
            // every DOF outside the block: as without the constraint (their forces are the same)
            assert_eq!(&a[tr.n + nb..], &u[tr.n + nb..]);
            assert_eq!(&a[..tr.n], &u[..tr.n]);
        }
    }
    eprintln!("prescribed speed at a node (full and reduced shaft): constrained rows' residual {worst:.2e} of the forces, held acceleration {held:e}");
    // measured 2.1e-17 and 0 (without the coupling term `c a_r`: 4.7e-6)
    assert!(worst < 1e-15 && held == 0.0, "{worst:e} {held:e}");
}

#[test]
fn a_run_up_from_a_node_solves_the_constrained_block_with_the_rigid_acceleration() {
    let p = SpeedProfile::new(ProfileShape::Linear, 100.0, 300.0, 0.05).unwrap();
    let mut worst = 0.0f64;
    for r in both(None, false) {
        let plain = Train::new(r.clone()).unwrap();
        let run = Train::new(r).unwrap().with_runup(p).unwrap();
        // where the profile passes the nominal speed the clock's rate is 1 and the plain train's
        // forces at the excitation time are the run's: (M (a + n alpha))_f = F_f = (M a_plain)_f
        let t = (plain.w_ref - 100.0) / p.ramp_acceleration();
        let tau = p.angle_speed(t).0 / plain.w_ref;
        let alpha = p.ramp_acceleration();
        let x0 = plain.static_equilibrium().unwrap();
        for trial in 0..4 {
            let (x, _) = spread(&plain, &x0, trial);
            let (mut a, mut u) = (vec![0.0; run.dim()], vec![0.0; run.dim()]);
            run.rhs_plain(t, &x, &mut a);
            plain.rhs_plain(tau, &x, &mut u);
            assert_eq!(a[run.n + run.ref_th], 0.0);
            let mut total = a.clone();
            for &(i, r) in &run.neutral {
                total[run.n + i] += r * alpha;
            }
            worst = worst.max(worst_rel(&mass_times(&run, &total, 4), &mass_times(&plain, &u, 4)));
        }
    }
    eprintln!("run-up from a node (full and reduced shaft): constrained rows' residual {worst:.2e} of the forces");
    // measured 1.7e-17 (without the coupling term `c alpha`: 6.2e-5)
    assert!(worst < 1e-15, "{worst:e}");
}

#[test]
fn the_tangent_and_the_jacobian_hold_the_node() {
    let (mut fd, mut col): (f64, f64) = (0.0, 0.0);
    for r in both(None, true) {
        let (a, b) = jacobian_errors(&Train::new(r).unwrap());
        (fd, col) = (fd.max(a), col.max(b));
    }
    eprintln!("prescribed speed at a node (full and reduced shaft): tangent vs differences {fd:.2e}, Jacobian vs tangent {col:.2e}");
    // measured 7.3e-12 (the differences' own error) and 8.7e-16
    assert!(fd < 1e-10 && col < 1e-14, "{fd:e} {col:e}");
    // a run-up (no closed-form product in the integrators, `Model::jvp`): the tangent and the
    // Jacobian, with the reference's row zero, against differences of its right-hand side
    let p = SpeedProfile::new(ProfileShape::Linear, 100.0, 300.0, 0.05).unwrap();
    let run = Train::new(driven(None, false)).unwrap().with_runup(p).unwrap();
    let x0 = run.static_equilibrium().unwrap();
    let n = run.dim();
    let mut scale = vec![0.0; n];
    run.state_scale(&mut scale);
    let (mut fd, mut col): (f64, f64) = (0.0, 0.0);
    for trial in 0..3 {
        let (x, v) = spread(&run, &x0, trial);
        let t = 0.01 + 0.013 * trial as f64;
        let mode = run.mode_at(t, &x);
        let mut j = vec![0.0; n];
        run.tangent(t, &x, mode, &v, &mut j);
        fd = fd.max(scaled_rel(&j, &difference(&run, t, &x, mode, &v, 1e-4), &scale));
        let jac = run.jacobian(t, &x, mode);
        assert!(jac[(n / 2 + run.ref_th) * n..(n / 2 + run.ref_th + 1) * n].iter().all(|&v| v == 0.0));
        let jv: Vec<f64> = (0..n).map(|r| (0..n).map(|q| jac[r * n + q] * v[q]).sum()).collect();
        col = col.max(worst_rel(&jv, &j));
    }
    eprintln!("run-up from a node: tangent vs differences {fd:.2e}, Jacobian vs tangent {col:.2e}");
    // measured 4.5e-12 and 6.6e-16
    assert!(fd < 1e-10 && col < 1e-14, "{fd:e} {col:e}");
}

/// The state after `duration` from `x` (DOP853, rtol 1e-11).
fn run_for(tr: &Train, mut x: Vec<f64>, duration: f64) -> Vec<f64> {
    let solver = Solver::dop853(tr, 1e-11);
    propagate(tr, 0.0, &mut x, duration, &solver, &mut NoObserver).unwrap();
    x
}

/// The largest difference of the shaft's and the wheel's DOFs (the first 23) and of their rates
/// between the direct train `a` and the stiffly driven `b`, each of the largest of `a`'s.
fn gap(a: &Train, xa: &[f64], b: &Train, xb: &[f64]) -> f64 {
    let pick = |x: &[f64], n: usize| -> Vec<f64> { x[..a.n].iter().chain(&x[n..n + a.n]).copied().collect() };
    rel_diff(&pick(xb, b.n), &pick(xa, a.n))
}

#[test]
fn a_node_at_a_prescribed_speed_is_the_limit_of_a_stiff_drive_shaft() {
    // 10 ms: 3 periods of the ripple, 50 mesh periods, through the start transient
    // (the full shaft, then the reduced one)
    for (which, direct) in both(None, true).into_iter().enumerate() {
        let direct = Train::new(direct).unwrap();
        let xa = run_for(&direct, direct.static_equilibrium().unwrap(), 0.01);
        let mut gaps = vec![];
        for kt in [1e8, 1e9] {
            let stiff = Train::new(both(Some(kt), true)[which].clone()).unwrap();
            assert_eq!(stiff.n, direct.n + 1);
            let xb = run_for(&stiff, stiff.static_equilibrium().unwrap(), 0.01);
            gaps.push(gap(&direct, &xa, &stiff, &xb));
        }
        eprintln!("prescribed speed ({}): node vs drive shaft kt 1e8, 1e9: {:.3e}, {:.3e} of the response (ratio {:.2})", ["full", "reduced"][which], gaps[0], gaps[1], gaps[0] / gaps[1]);
        // measured 1.08e-3 and 1.07e-4 (ratio 10.04: as 1 / kt; without the coupling term: 3.9),
        // reduced 3.18e-3 and 3.17e-4 (ratio 10.03)
        assert!((9.0..11.0).contains(&(gaps[0] / gaps[1])) && gaps[1] < [2e-4, 5e-4][which], "{gaps:?}");
    }
}

#[test]
fn a_run_up_from_a_node_is_the_limit_of_a_stiff_drive_shaft() {
    // 150 -> 250 rad/s in 10 ms: the inertial load of 1e4 rad/s^2 winds up the disc and the wheel
    let p = SpeedProfile::new(ProfileShape::Linear, 150.0, 250.0, 0.01).unwrap();
    let direct = Train::new(driven(None, false)).unwrap().with_runup(p).unwrap();
    let xa = run_for(&direct, direct.runup_start(&direct.static_equilibrium().unwrap()), 0.012);
    let mut gaps = vec![];
    for kt in [1e8, 1e9] {
        let stiff = Train::new(driven(Some(kt), false)).unwrap().with_runup(p).unwrap();
        let xb = run_for(&stiff, stiff.runup_start(&stiff.static_equilibrium().unwrap()), 0.012);
        gaps.push(gap(&direct, &xa, &stiff, &xb));
    }
    eprintln!("run-up: node vs drive shaft kt 1e8, 1e9: {:.3e}, {:.3e} of the response (ratio {:.2})", gaps[0], gaps[1], gaps[0] / gaps[1]);
    // measured 1.26e-2 and 1.26e-3 (ratio 9.99: as 1 / kt; without the coupling term: 1.9)
    assert!((9.0..11.0).contains(&(gaps[0] / gaps[1])) && gaps[1] < 2.5e-3, "{gaps:?}");
}
