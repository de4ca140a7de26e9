//! A prescribed speed on a train (`[[torque]] law = 'speed'`, `elements/torque.rs`
//! [`super::elements::torque::Prescribed`]) against the hand-written gear8's kinematic driver
//! (`DriveLaw::Speed`, `models/gear8.rs`), written out from its own equations: the right-hand
//! side, the static start (the driver's reaction carrying the load), whole runs through
//! contact loss, the tangent and the Jacobian against central differences; the held DOF
//! against the closed form of a clamped torsional oscillator; and the refusals.

use super::test_records::jacobian_errors;
use super::record::{Body, BodyKind, Shaft, TorqueLaw, TorqueSpec, TrainRecord};
use super::tests::{rel_diff, rhs_gap, run_pair, seed_record};
use super::Train;
use crate::model::{Mode, Model};
use crate::models::mesh::signs_of_contact;
use crate::models::{DriveLaw, Gear8, Gear8Params};

/// The seed pair driven at a prescribed speed with a ripple, and its train.
fn pair(ripple: f64, phi_d: f64, er: f64) -> (Gear8, Train) {
    let mut p = Gear8Params::zhou2015();
    p.drive = DriveLaw::Speed { ripple };
    p.phi_d = phi_d;
    p.er = er;
    let mut r = seed_record(&p);
    // the driver's torque becomes its prescribed speed (no torque of its own)
    let t = &mut r.torques[0];
    t.law = TorqueLaw::Speed { ripple };
    t.mean = 0.0;
    t.amplitude = 0.0;
    (Gear8::new(p).unwrap(), Train::new(r).unwrap())
}

fn cases() -> Vec<(f64, f64, f64)> {
    vec![(0.0, 0.0, 1.5e-5), (3.0, 0.4, 1.5e-5), (20.0, -1.1, 6e-5)]
}

#[test]
fn a_prescribed_speed_on_a_train_is_gear8s_kinematic_driver() {
    let mut worst: f64 = 0.0;
    let mut start: f64 = 0.0;
    for (ripple, phi, er) in cases() {
        let (g8, tr) = pair(ripple, phi, er);
        let x0 = g8.static_equilibrium().unwrap();
        // the start: the driver's reaction carries the load; the train turns with the driver
        let xs = tr.static_equilibrium().unwrap();
        start = start.max(rel_diff(&xs, &x0));
        worst = worst.max(rhs_gap(&tr, &g8, &x0));
    }
    eprintln!("prescribed speed: start {start:e}, right-hand side {worst:e}");
    // measured 4.3e-16 and 2.6e-16
    assert!(start < 2e-15 && worst < 2e-15, "{start:e} {worst:e}");
}

#[test]
fn a_train_with_a_prescribed_speed_runs_as_gear8() {
    let mut worst: f64 = 0.0;
    for (ripple, phi, er) in cases() {
        let (g8, tr) = pair(ripple, phi, er);
        let x0 = g8.static_equilibrium().unwrap();
        let (w, la, lb) = run_pair(&tr, &g8, &x0, g8.mesh_period(), 5);
        assert_eq!(la, lb);
        eprintln!("prescribed speed: ripple {ripple}, er {er}: {w:e}");
        worst = worst.max(w);
    }
    eprintln!("prescribed speed: runs {worst:e} of the state scale");
    // measured 1.5e-14 without ripple, 2.7e-13 and 5.9e-13 with (5 mesh periods at rtol 1e-10;
    // er 6e-5 loses contact): the ripple's acceleration is rounded differently (gear8 reads it
    // off its shared sin_cos of w1 t, the train takes cos(w t + phase))
    assert!(worst < 2e-12, "{worst:e}");
}

#[test]
fn the_tangent_and_the_jacobian_hold_the_prescribed_rotation() {
    let (_, tr) = pair(3.0, 0.4, 1.5e-5);
    let (n, th) = (tr.dim(), tr.kinematic.unwrap().th);
    // the prescribed acceleration depends on no state: its row of the Jacobian is zero
    let x = tr.static_equilibrium().unwrap();
    let jac = tr.jacobian(0.003, &x, Mode { signs: signs_of_contact(0, 1), phase: 0 });
    assert!(jac[(n / 2 + th) * n..(n / 2 + th + 1) * n].iter().all(|&v| v == 0.0));
    let (fd, col) = jacobian_errors(&tr);
    eprintln!("prescribed speed: tangent vs differences {fd:e}, Jacobian vs tangent {col:e}");
    // measured 1.7e-11 (the differences' own error) and 4.5e-16
    assert!(fd < 1e-9 && col < 1e-14, "{fd:e} {col:e}");
}

/// A motor at a prescribed speed, a torsional shaft `kt`, a rotor `J` loaded by `load`.
fn chain(kt: f64, j: f64, ripple: f64, load: f64) -> TrainRecord {
    let rotor = |name: &str, j: f64| Body { name: name.into(), kind: BodyKind::Rotor, j, lateral: false, mass: 0.0, base_radius: 0.0, teeth: 0, rho: 0.0, rho_phase: 0.0, spatial: None };
    let torque = |body: usize, mean: f64, law: TorqueLaw| TorqueSpec { body, mean, amplitude: 0.0, order: 1.0, of: body, phase: 0.3, series: None, law };
    TrainRecord {
        bodies: vec![rotor("motor", 0.5), rotor("rotor", j)],
        bearings: Vec::new(),
        shafts: vec![Shaft { body_a: 0, body_b: Some(1), kt, ct: 0.0, beam: None }],
        meshes: Vec::new(),
        torques: vec![torque(0, 0.0, TorqueLaw::Speed { ripple }), torque(1, load, TorqueLaw::Harmonic)],
        reference_body: 0,
        speed_rpm: 1500.0,
        g: 0.0,
        poincare_period: None,
        planetaries: Vec::new(),
        unbalances: Vec::new(),
        couplings: Vec::new(),
        senses: crate::train::record::Senses::Common,
    }
}

#[test]
fn the_held_rotation_leaves_the_clamped_oscillator_and_the_reaction_carries_the_load() {
    let (kt, j, load) = (8.0e4, 2.0, -100.0);
    let tr = Train::new(chain(kt, j, 0.7, load)).unwrap();
    // the linearization of the free DOFs: the rotor on a shaft clamped at the motor, w^2 = kt / J
    let lin = tr.linearization();
    assert_eq!(lin.held, vec![0]);
    let free = lin.free();
    assert_eq!((free.n, free.labels.clone()), (1, vec!["rotor.th".to_string()]));
    assert_eq!((free.stiffness[0], free.mass[0]), (kt, j));
    // the static twist: the motor's reaction holds the load, th_rotor - th_motor = load / kt
    // (no imbalance refused: the drive supplies the torque)
    let x = tr.static_equilibrium().unwrap();
    assert!(((x[1] - x[0]) - load / kt).abs() <= 1e-15 * (load / kt).abs(), "{x:?}");
    // the train turns with the motor at its prescribed speed at t = 0: 0.7 sin(0.3), both bodies
    let v0 = 0.7 * 0.3f64.sin();
    assert!((x[2] - v0).abs() <= 1e-15 && (x[3] - v0).abs() <= 1e-15, "{x:?}");
    // the neutral projection zeroes the held components and nothing else
    let mut v = vec![1.0; 4];
    tr.remove_neutral(&mut v);
    assert_eq!(v, vec![0.0, 1.0, 0.0, 1.0]);
}

#[test]
fn a_prescribed_speed_is_refused_where_it_cannot_hold() {
    // on a lateral gear (the seed's gear 1)
    let mut r = seed_record(&Gear8Params::zhou2015());
    r.torques[1].law = TorqueLaw::Speed { ripple: 0.0 };
    r.torques[1].body = 2;
    r.torques[1].of = 2;
    r.torques[1].mean = 0.0;
    let e = Train::new(r).unwrap_err().to_string();
    assert!(e.contains("torque[1]") && e.contains("torsional body"), "{e}");
    // with a torque of its own
    let mut r = chain(8e4, 2.0, 0.0, -100.0);
    r.torques[0].mean = 5.0;
    let e = Train::new(r).unwrap_err().to_string();
    assert!(e.contains("torque[0]") && e.contains("mean") && e.contains("reaction"), "{e}");
    // twice
    let mut r = chain(8e4, 2.0, 0.0, -100.0);
    r.torques[1] = TorqueSpec { law: TorqueLaw::Speed { ripple: 0.0 }, mean: 0.0, ..r.torques[1].clone() };
    let e = Train::new(r).unwrap_err().to_string();
    assert!(e.contains("torque[1]") && e.contains("once per train"), "{e}");
    // a non-finite ripple
    let e = Train::new(chain(8e4, 2.0, f64::NAN, -100.0)).unwrap_err().to_string();
    assert!(e.contains("torque[0]") && e.contains("ripple"), "{e}");
}
