//! The assembly against the hand-written references (the seed's 8-DOF model
//! and the 2-DOF torsional model), the kinematics and the validation errors.

use super::record::*;
use super::Train;
use crate::integrate::{NoObserver, Tee};
use crate::model::{Mode, Model};
use crate::models::mesh::{signs_of_contact, ContactCounter};
use crate::models::{Gear8, Gear8Params, MeshDamping, StiffnessShape, Torsional2};
use crate::solve::{propagate, Solver};

fn gear(name: &str, j: f64, lateral: bool, mass: f64, rb: f64, z: u32, rho: f64) -> Body {
    Body { name: name.into(), kind: BodyKind::Gear, j, lateral, mass, base_radius: rb, teeth: z, rho, rho_phase: 0.0, spatial: None }
}

fn rotor(name: &str, j: f64) -> Body {
    Body { name: name.into(), kind: BodyKind::Rotor, j, lateral: false, mass: 0.0, base_radius: 0.0, teeth: 0, rho: 0.0, rho_phase: 0.0, spatial: None }
}

fn mesh_of(p: &Gear8Params, a: usize, b: usize, damping: MeshDamping) -> MeshSpec {
    MeshSpec {
        gear_a: a,
        gear_b: b,
        km: p.km,
        cm: p.cm,
        b: p.b,
        pressure_angle_deg: p.alpha_deg,
        orientation_deg: 0.0,
        stiffness: p.stiffness.clone(),
        phi_k: p.phi_k,
        em: p.em,
        er: p.er,
        phi_m: p.phi_m,
        te_cos: Vec::new(),
        te_sin: Vec::new(),
        damping,
        helix: None,
    }
}

/// The seed system as a train: driver - shaft - gear 1 - mesh - gear 2 - shaft - load.
pub(crate) fn seed_record(p: &Gear8Params) -> TrainRecord {
    TrainRecord {
        bodies: vec![
            rotor("driver", p.Jd),
            gear("gear1", p.J1, true, p.m1, p.rb1, p.z1, p.rho1),
            gear("gear2", p.J2, true, p.m2, p.rb2, p.z2, p.rho2),
            rotor("load", p.Jl),
        ],
        bearings: vec![
            Bearing { body: 1, kx: p.kx1, ky: p.ky1, cx: p.cx1, cy: p.cy1, rolling: None, coefficients: None },
            Bearing { body: 2, kx: p.kx2, ky: p.ky2, cx: p.cx2, cy: p.cy2, rolling: None, coefficients: None },
        ],
        shafts: vec![
            Shaft { body_a: 0, body_b: Some(1), kt: p.kt1, ct: p.ct1, beam: None },
            Shaft { body_a: 2, body_b: Some(3), kt: p.kt2, ct: p.ct2, beam: None },
        ],
        meshes: vec![mesh_of(p, 1, 2, p.mesh_damping)],
        torques: vec![
            TorqueSpec { body: 0, mean: p.Tdm, amplitude: p.Tdr, order: 1.0, of: 0, phase: p.phi_d, series: None, law: Default::default() },
            TorqueSpec { body: 3, mean: -p.Tlm, amplitude: -p.Tlr, order: 1.0, of: 3, phase: p.phi_l, series: None, law: Default::default() },
        ],
        reference_body: 1,
        speed_rpm: p.speed_rpm,
        g: p.g,
        poincare_period: None,
        planetaries: Vec::new(),
        unbalances: Vec::new(),
        couplings: Vec::new(),
        senses: crate::train::record::Senses::Common,
    }
}

/// The 2-DOF torsional model as a train: two gears without lateral DOFs.
fn torsional_record(p: &Gear8Params) -> TrainRecord {
    TrainRecord {
        bodies: vec![gear("a", p.J1, false, 0.0, p.rb1, p.z1, 0.0), gear("b", p.J2, false, 0.0, p.rb2, p.z2, 0.0)],
        bearings: vec![],
        shafts: vec![],
        meshes: vec![mesh_of(p, 0, 1, MeshDamping::Always)],
        torques: vec![
            TorqueSpec { body: 0, mean: p.Tdm, amplitude: p.Tdr, order: 1.0, of: 0, phase: p.phi_d, series: None, law: Default::default() },
            TorqueSpec { body: 1, mean: -p.Tlm, amplitude: -p.Tlr, order: 1.0, of: 1, phase: p.phi_l, series: None, law: Default::default() },
        ],
        reference_body: 0,
        speed_rpm: p.speed_rpm,
        g: 0.0,
        poincare_period: None,
        planetaries: Vec::new(),
        unbalances: Vec::new(),
        couplings: Vec::new(),
        senses: crate::train::record::Senses::Common,
    }
}

/// Seed variants: the seed itself, an unequal pair with phases and exaggerated eccentricity.
fn variants() -> Vec<Gear8Params> {
    let seed = Gear8Params::zhou2015();
    let mut unequal = seed.clone();
    (unequal.z2, unequal.rb2, unequal.m2, unequal.J2, unequal.Tlm, unequal.Tlr) = (40, 0.2, 200.0, 4.0, 800.0, 600.0);
    (unequal.phi_d, unequal.phi_l, unequal.phi_m, unequal.phi_k) = (0.3, -0.7, 1.1, 0.2);
    (unequal.rho1, unequal.rho2) = (2e-3, 3e-3);
    let mut harmonic = seed.clone();
    harmonic.stiffness = StiffnessShape::Harmonic { amplitude: 0.2 };
    harmonic.mesh_damping = MeshDamping::Always;
    vec![seed, unequal, harmonic]
}

/// Largest component difference relative to the largest reference component,
/// in each half of the vector (positions/velocities, velocities/accelerations
/// mix units, so each component is compared to its own block's size).
pub(super) fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() / 2;
    let mut worst: f64 = 0.0;
    for blk in [0..n, n..2 * n] {
        let size = b[blk.clone()].iter().fold(0.0f64, |s, v| s.max(v.abs()));
        for i in blk {
            worst = worst.max((a[i] - b[i]).abs() / size);
        }
    }
    worst
}

/// A deterministic pseudo-random number in [-1, 1).
pub(super) fn noise(k: usize) -> f64 {
    let x = (k as f64 * 12.9898 + 78.233).sin() * 43758.5453;
    2.0 * (x - x.floor()) - 1.0
}

#[test]
fn the_seed_as_a_train_has_the_right_hand_side_of_gear8() {
    let mut worst: f64 = 0.0;
    for p in variants() {
        let g8 = Gear8::new(p.clone()).unwrap();
        let tr = Train::new(seed_record(&p)).unwrap();
        assert_eq!((tr.dim(), tr.n_switch()), (16, 2));
        let x0 = g8.static_equilibrium().unwrap();
        let mut scale = [0.0; 16];
        g8.state_scale(&mut scale);
        let mut st = [0.0; 16];
        tr.state_scale(&mut st);
        assert_eq!(scale, st);
        for trial in 0..40 {
            let x: Vec<f64> = (0..16).map(|i| x0[i] + 3.0 * scale[i] * noise(trial * 16 + i)).collect();
            let t = (trial as f64 * 0.37 + 0.05) * g8.mesh_period();
            for c in [-1i8, 0, 1] {
                for phase in [0u32, 1] {
                    let mode = Mode { signs: signs_of_contact(0, c), phase };
                    let (mut a, mut b) = ([0.0; 16], [0.0; 16]);
                    tr.rhs(t, &x, mode, &mut a);
                    g8.rhs(t, &x, mode, &mut b);
                    worst = worst.max(rel_diff(&a, &b));
                }
            }
            assert_eq!(tr.mode_at(t, &x), g8.mode_at(t, &x));
            // the plain form (mode read within the evaluation) is the frozen form in the state's mode
            let (mut a, mut b) = ([0.0; 16], [0.0; 16]);
            tr.rhs_plain(t, &x, &mut a);
            tr.rhs(t, &x, tr.mode_at(t, &x), &mut b);
            assert_eq!(a, b);
            let (mut ga, mut gb) = ([0.0; 2], [0.0; 2]);
            tr.switching(t, &x, &mut ga);
            g8.switching(t, &x, &mut gb);
            assert!((ga[0] - gb[0]).abs() <= 1e-12 * p.b && (ga[1] - gb[1]).abs() <= 1e-12 * p.b, "{ga:?} {gb:?}");
            let (mut na, mut nb) = ([0.0; 16], [0.0; 16]);
            let (ta, tb) = (tr.switching_gradient(t, &x, 0, &mut na), g8.switching_gradient(t, &x, 0, &mut nb));
            assert!(rel_diff(&na, &nb) < 1e-13 && (ta - tb).abs() <= 1e-12 * tb.abs().max(1e-300), "{ta} {tb}");
            let (mut oa, mut ob) = ([0.0; 5], [0.0; 7]);
            tr.observe(t, &x, &mut oa);
            g8.observe(t, &x, &mut ob);
            for q in 0..5 {
                assert!((oa[q] - ob[q]).abs() <= 1e-12 * ob[q].abs().max(p.b), "observable {q}: {} {}", oa[q], ob[q]);
            }
        }
        let mut t = 0.0;
        for _ in 0..20 {
            assert_eq!(tr.next_time_break(t), g8.next_time_break(t));
            t = tr.next_time_break(t);
            assert_eq!(tr.time_phase(t), g8.time_phase(t));
        }
        // the static equilibrium (a linear solve) against gear8's closed form
        let xs = tr.static_equilibrium().unwrap();
        assert!(rel_diff(&xs, &x0) < 1e-12 || xs[8..].iter().all(|v| *v == 0.0) && rel_diff(&xs[..8], &x0[..8]) < 1e-12, "{xs:?}\n{x0:?}");
        assert_eq!(tr.excitation_period(), g8.excitation_period());
        assert_eq!(tr.mesh_period(), g8.mesh_period());
    }
    eprintln!("train vs gear8 right-hand side: worst relative difference {worst:e}");
    // measured: 4.5e-16
    assert!(worst < 3e-15, "{worst:e}");
}

/// The worst relative difference of the two models' right-hand sides at 30 states spread far
/// off `x0` (30 state scales of gear8's, speeds well off the nominal), at times over the mesh
/// periods, in every contact of the one mesh and both stiffness phases.
pub(super) fn rhs_gap(tr: &Train, g8: &Gear8, x0: &[f64]) -> f64 {
    let mut scale = [0.0; 16];
    g8.state_scale(&mut scale);
    let mut worst: f64 = 0.0;
    for trial in 0..30 {
        let x: Vec<f64> = (0..16).map(|i| x0[i] + 30.0 * scale[i] * noise(trial * 16 + i)).collect();
        let t = (trial as f64 * 0.41 + 0.07) * g8.mesh_period();
        for c in [-1i8, 0, 1] {
            let mode = Mode { signs: signs_of_contact(0, c), phase: (trial % 2) as u32 };
            let (mut a, mut b) = ([0.0; 16], [0.0; 16]);
            tr.rhs(t, &x, mode, &mut a);
            g8.rhs(t, &x, mode, &mut b);
            worst = worst.max(rel_diff(&a, &b));
        }
    }
    worst
}

/// Runs both models by DOP853 from the same state over `periods` mesh
/// periods, comparing the states at every mesh period; returns the worst
/// difference relative to the state scale and the contact losses of each.
pub(super) fn run_pair(a: &dyn Model, b: &dyn Model, x0: &[f64], tm: f64, periods: usize) -> (f64, u64, u64) {
    let n = x0.len();
    let mut scale = vec![0.0; n];
    b.state_scale(&mut scale);
    let (mut xa, mut xb) = (x0.to_vec(), x0.to_vec());
    let (mut ca, mut cb) = (ContactCounter::new(1), ContactCounter::new(1));
    let sa = Solver::dop853(a, 1e-10);
    let sb = Solver::dop853(b, 1e-10);
    let mut worst: f64 = 0.0;
    for k in 0..periods {
        let (t0, t1) = (k as f64 * tm, (k + 1) as f64 * tm);
        propagate(a, t0, &mut xa, t1, &sa, &mut Tee(&mut ca, NoObserver)).unwrap();
        propagate(b, t0, &mut xb, t1, &sb, &mut Tee(&mut cb, NoObserver)).unwrap();
        for i in 0..n {
            worst = worst.max((xa[i] - xb[i]).abs() / scale[i]);
        }
    }
    (worst, ca.total().contact_losses, cb.total().contact_losses)
}

#[test]
fn the_seed_as_a_train_runs_as_gear8_with_and_without_contact_loss() {
    let mut worst: f64 = 0.0;
    // the seed in harmonic mesh stiffness at e_r = 0 stays in contact; at
    // the seed's e_r = 3e-5 (rectangular stiffness) the start loses contact
    for (er, loses) in [(0.0, false), (3e-5, true), (1.2e-4, true)] {
        let mut p = Gear8Params::zhou2015();
        p.er = er;
        if er == 0.0 {
            p.stiffness = StiffnessShape::Harmonic { amplitude: 0.1 };
        }
        let g8 = Gear8::new(p.clone()).unwrap();
        let tr = Train::new(seed_record(&p)).unwrap();
        let x0 = g8.static_equilibrium().unwrap();
        let (w, la, lb) = run_pair(&tr, &g8, &x0, g8.mesh_period(), 5);
        eprintln!("er = {er}: worst {w:e} of the state scale, contact losses {la} / {lb}");
        assert_eq!(la, lb);
        assert_eq!(la > 0, loses, "contact losses {la}");
        worst = worst.max(w);
    }
    // measured: 5.7e-14 of the state scale (er = 1.2e-4)
    assert!(worst < 3e-13, "{worst:e}");
}

#[test]
fn the_torsional_model_as_a_train_runs_as_torsional2() {
    let mut worst: f64 = 0.0;
    for er in [3e-5, 1.2e-4] {
        let mut p = Gear8Params::zhou2015();
        p.er = er;
        let t2 = Torsional2::from_gear8(&p).unwrap();
        let tr = Train::new(torsional_record(&p)).unwrap();
        let x0 = t2.static_equilibrium().unwrap();
        let xs = tr.static_equilibrium().unwrap();
        assert!(rel_diff(&xs[..2], &x0[..2]) < 1e-12 && xs[2..] == x0[2..], "{xs:?} {x0:?}");
        for trial in 0..20 {
            let x: Vec<f64> = (0..4).map(|i| x0[i] + 1e-3 * noise(trial * 4 + i)).collect();
            let t = trial as f64 * 0.29 * t2.mesh_period();
            let mode = t2.mode_at(t, &x);
            assert_eq!(tr.mode_at(t, &x), mode);
            let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
            tr.rhs(t, &x, mode, &mut a);
            t2.rhs(t, &x, mode, &mut b);
            assert!(rel_diff(&a, &b) < 1e-14, "{a:?} {b:?}");
        }
        let (w, la, lb) = run_pair(&tr, &t2, &x0, t2.mesh_period(), 5);
        eprintln!("torsional er = {er}: worst {w:e}, contact losses {la} / {lb}");
        assert_eq!(la, lb);
        worst = worst.max(w);
    }
    // measured: 0 (the same operations in the same order)
    assert!(worst < 1e-15, "{worst:e}");
}

fn message(r: TrainRecord) -> String {
    Train::new(r).unwrap_err().to_string()
}

#[test]
fn bad_records_are_refused_naming_the_element_and_the_field() {
    let p = Gear8Params::zhou2015();
    let seed = || seed_record(&p);
    let cases: Vec<(Box<dyn Fn(&mut TrainRecord)>, &str)> = vec![
        (Box::new(|r| r.meshes[0].km = -1.0), "invalid parameter 'mesh[0].km' = -1: allowed > 0"),
        (Box::new(|r| r.meshes[0].gear_b = 3), "invalid parameter 'mesh[0].gear_b' = 3: allowed a body of kind 'gear' ('load' is a rotor)"),
        (Box::new(|r| r.meshes[0].gear_b = 7), "invalid parameter 'mesh[0].gear_b' = 7: allowed a body index 0..3 (there are 4 bodies)"),
        (Box::new(|r| r.meshes[0].gear_b = 1), "invalid parameter 'mesh[0].gear_b' = 1: allowed a gear other than gear_a"),
        (Box::new(|r| r.meshes[0].b = -1e-5), "invalid parameter 'mesh[0].b' = -0.00001: allowed >= 0"),
        (
            Box::new(|r| r.meshes[0].stiffness = StiffnessShape::Rectangular { eps: 2.5, kd_ks: 1.5 }),
            "invalid parameter 'mesh[0].eps' = 2.5: allowed a contact ratio strictly between 1 and 2",
        ),
        (Box::new(|r| r.bodies[2].j = 0.0), "invalid parameter 'body.gear2.J' = 0: allowed > 0"),
        (Box::new(|r| r.bodies[1].mass = 0.0), "invalid parameter 'body.gear1.mass' = 0: allowed > 0"),
        (Box::new(|r| r.bodies[3].name = "gear1".into()), "invalid parameter 'body.gear1.name' = 'gear1': allowed a unique name (the body 1 of the record has it too)"),
        (Box::new(|r| r.bodies[1].teeth = 0), "invalid parameter 'body.gear1.teeth' = 0: allowed >= 1 for a gear"),
        (Box::new(|r| r.bodies[0].teeth = 5), "invalid parameter 'body.driver.teeth' = 5: allowed 0 for a rotor"),
        (
            Box::new(|r| r.bodies[0].rho = 1e-3),
            "invalid parameter 'body.driver.rho' = 0.001: allowed 0 for a body without lateral DOFs (lateral = false)",
        ),
        (Box::new(|r| r.bearings[1].body = 3), "invalid parameter 'bearing[1].body' = 3: allowed a lateral body ('load' has lateral = false)"),
        (Box::new(|r| r.shafts[0].kt = f64::NAN), "invalid parameter 'shaft[0].kt' = NaN: allowed >= 0"),
        (Box::new(|r| r.shafts[1].body_b = Some(2)), "invalid parameter 'shaft[1].body_b' = 2: allowed a body other than body_a, or -1 (ground)"),
        (Box::new(|r| r.torques[1].of = 9), "invalid parameter 'torque[1].of' = 9: allowed a body index 0..3 (there are 4 bodies)"),
        (Box::new(|r| r.speed_rpm = 0.0), "invalid parameter 'speed.rpm' = 0: allowed > 0"),
        (Box::new(|r| r.reference_body = 4), "invalid parameter 'speed.body' = 4: allowed a body index 0..3 (there are 4 bodies)"),
    ];
    for (k, (edit, want)) in cases.iter().enumerate() {
        let mut r = seed();
        edit(&mut r);
        assert_eq!(message(r), *want, "case {k}");
    }
}

/// motor - pinion 1 (20) - wheel 1 (60) = pinion 2 (25) - wheel 2 (50) - load: the seed
/// record with a second stage.
fn two_stage_record() -> TrainRecord {
    let mut p = Gear8Params::zhou2015();
    p.z2 = 60;
    let mut r = seed_record(&p);
    r.bodies.push(gear("pinion2", 0.5, false, 0.0, 0.05, 25, 0.0));
    r.bodies.push(gear("wheel2", 2.0, false, 0.0, 0.1, 50, 0.0));
    r.shafts[1] = Shaft { body_a: 2, body_b: Some(4), kt: 1e7, ct: 1e2, beam: None };
    r.shafts.push(Shaft { body_a: 5, body_b: Some(3), kt: 1e7, ct: 1e2, beam: None });
    let mut m2 = r.meshes[0].clone();
    (m2.gear_a, m2.gear_b) = (4, 5);
    r.meshes.push(m2);
    r
}

#[test]
fn speeds_follow_the_tooth_counts_and_loops_must_agree() {
    // a two-stage train: motor - pinion 1 (20) - wheel 1 (60) = pinion 2 (25) - wheel 2 (50) - load
    let r = two_stage_record();
    let t = Train::new(r.clone()).unwrap();
    let w1 = 2.0 * std::f64::consts::PI * 800.0 / 60.0;
    let want = [w1, w1, w1 / 3.0, w1 / 6.0, w1 / 3.0, w1 / 6.0];
    for (b, w) in t.elements.bodies.iter().zip(want) {
        assert!((b.w - w).abs() <= 1e-15 * w, "{} {w}", b.w);
    }
    // mesh frequencies 20 w1 and 25 w1 / 3: the common period is 3 revolutions of gear 1
    // (and the load turns once in 6: its torque fluctuation makes it 6)
    assert!((t.excitation_period() - 6.0 * 2.0 * std::f64::consts::PI / w1).abs() < 1e-14);
    // a closing shaft between pinion 1 and wheel 2 is an inconsistent loop
    let mut bad = r.clone();
    bad.shafts.push(Shaft { body_a: 1, body_b: Some(5), kt: 1.0, ct: 0.0, beam: None });
    let m = message(bad);
    // (the speeds spread from the reference along every element; the first element found in conflict is named)
    assert_eq!(m, "invalid parameter 'shaft[1].body_b' = 'pinion2': allowed a consistent loop: the shaft ties 'gear2' (266.66666666666663 r/min, by mesh[0]) to 'pinion2' (1600 r/min, by mesh[1]), which turn at different speeds");
    // a mesh that closes a loop with the wrong tooth ratio
    let mut bad = r.clone();
    let mut m3 = r.meshes[0].clone();
    (m3.gear_a, m3.gear_b) = (1, 4);
    bad.meshes.push(m3);
    let m = message(bad);
    assert_eq!(m, "invalid parameter 'shaft[1].body_b' = 'pinion2': allowed a consistent loop: the shaft ties 'gear2' (266.66666666666663 r/min, by mesh[0]) to 'pinion2' (640 r/min, by mesh[2]), which turn at different speeds");
    // the mesh's own message when only a mesh is in conflict
    let mut bad = r.clone();
    bad.bodies[5].teeth = 40;
    bad.shafts.push(Shaft { body_a: 4, body_b: Some(5), kt: 1.0, ct: 0.0, beam: None });
    let m = message(bad);
    assert_eq!(m, "invalid parameter 'mesh[1].gear_b' = 'wheel2': allowed a consistent loop: 'pinion2' turns at 266.66666666666663 r/min (by shaft[1]), so 'wheel2' must turn at 166.66666666666666 r/min, but turns at 266.66666666666663 r/min (by shaft[3])");
    // a body no element reaches
    let mut bad = r.clone();
    bad.bodies.push(rotor("spare", 1.0));
    assert_eq!(
        message(bad),
        "invalid parameter 'body.spare.name' = 'spare': allowed a body that a path of meshes and shafts joins to the reference body 'gear1' (no path reaches it)"
    );
    // a shaft to ground on a turning body
    let mut bad = r.clone();
    bad.shafts.push(Shaft { body_a: 3, body_b: None, kt: 1.0, ct: 0.0, beam: None });
    let m = message(bad);
    assert!(m.starts_with("invalid parameter 'shaft[3].body_b' = 'ground': allowed a consistent loop: the shaft ties 'load' (133.33333333333331 r/min, by shaft[2]) to ground"), "{m}");
    // an order that is no ratio of small integers needs a given Poincare period
    let mut bad = r.clone();
    bad.torques[0].order = std::f64::consts::SQRT_2;
    assert!(message(bad.clone()).starts_with("invalid parameter 'poincare_period' = missing"));
    bad.poincare_period = Some(0.5);
    assert_eq!(Train::new(bad).unwrap().excitation_period(), 0.5);
}

#[test]
fn a_common_period_over_the_bound_needs_a_given_poincare_period() {
    // the seed as a train with z1 = 25, z2 = 31 and a load fluctuation: the common
    // period is 31 revolutions of gear 1 (as the pair's z2 / gcd(z1, z2))
    let mut p = Gear8Params::zhou2015();
    (p.z1, p.z2, p.rb2) = (25, 31, 0.07 * 31.0 / 25.0);
    let t = Train::new(seed_record(&p)).unwrap();
    assert!((t.excitation_period() / t.revolution_period() - 31.0).abs() < 1e-12);
    // z1 = 997, z2 = 1000 (no common factor): 1000 revolutions is still allowed ...
    (p.z1, p.z2, p.rb2) = (997, 1000, 0.07 * 1000.0 / 997.0);
    let t = Train::new(seed_record(&p)).unwrap();
    assert!((t.excitation_period() / t.revolution_period() - 1000.0).abs() < 1e-9);
    // ... an eccentric load-side gear at 997 / 1001 of the reference speed is not
    (p.z2, p.rb2) = (1001, 0.07 * 1001.0 / 997.0);
    let m = message(seed_record(&p));
    assert!(
        m.starts_with("invalid parameter 'poincare_period' = missing: allowed a period (s) given with the top-level key poincare_period (e.g. one revolution of 'gear1', ")
            && m.contains("the common period of the excitations of this train is 1001 revolutions of 'gear1'"),
        "{m}"
    );
    let mut r = seed_record(&p);
    r.poincare_period = Some(0.25);
    assert_eq!(Train::new(r).unwrap().excitation_period(), 0.25);
}

#[test]
fn unbalanced_mean_torques_have_no_static_equilibrium() {
    let mut p = Gear8Params::zhou2015();
    p.Tlm = 300.0;
    let t = Train::new(seed_record(&p)).unwrap();
    let m = t.static_equilibrium().unwrap_err().to_string();
    assert_eq!(
        m,
        "invalid parameter 'torque' = 100 N m unbalanced: allowed mean torques that balance through the meshes: their sum referred to the reference body 'gear1' (each times its speed ratio) is 100 N m, so the train would accelerate; e.g. torque[1].mean = -400 N m balances them; or start from a given state"
    );
}

#[test]
fn the_linearization_carries_the_speeds_and_mesh_orders() {
    // motor - pinion 1 (20) - wheel 1 (60) = pinion 2 (25) - wheel 2 (50) - load, as above
    let r = two_stage_record();
    let lin = Train::new(r).unwrap().linearization();
    let names: Vec<&str> = lin.speed_ratios.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["driver", "gear1", "gear2", "load", "pinion2", "wheel2"]);
    let want = [1.0, 1.0, 1.0 / 3.0, 1.0 / 6.0, 1.0 / 3.0, 1.0 / 6.0];
    for ((_, got), w) in lin.speed_ratios.iter().zip(want) {
        assert!((got - w).abs() <= 1e-16, "{got} {w}");
    }
    // 20 teeth at the reference speed; 25 teeth at a third of it
    assert_eq!(lin.mesh_orders.len(), 2);
    assert!((lin.mesh_orders[0] - 20.0).abs() <= 1e-15 && (lin.mesh_orders[1] - 25.0 / 3.0).abs() <= 1e-14);
    assert_eq!(lin.reference, "gear1");
}

/// The two-stage train of the energy test with isotropic bearings, gravity off and eccentric gears
/// (`rho_phase` each), its meshes oriented at `psi0 + psi` and `psi1 + psi` (deg), every
/// eccentricity's phase turned by `-psi`: the same train seen from axes turned by `-psi`.
fn turned_two_stage(psi0: f64, psi1: f64, psi: f64, backlash: f64) -> TrainRecord {
    let mut r = super::energy_tests::two_stage(30.0, backlash);
    r.g = 0.0;
    for b in &mut r.bearings {
        (b.ky, b.cy) = (b.kx, b.cx);
    }
    for (k, b) in r.bodies.iter_mut().enumerate() {
        if b.kind == BodyKind::Gear {
            b.rho = 1e-4 * (1.0 + 0.5 * k as f64);
            b.rho_phase = 0.4 * k as f64 - psi.to_radians();
        }
    }
    r.meshes[0].orientation_deg = psi0 + psi;
    r.meshes[1].orientation_deg = psi1 + psi;
    r
}

/// The state of `a` with every lateral body's (x, y) and (x', y') turned by `-psi`:
/// `(x cos psi + y sin psi, -x sin psi + y cos psi)`.
fn turned(tr: &Train, x: &[f64], psi: f64) -> Vec<f64> {
    let (s, c) = psi.to_radians().sin_cos();
    let mut out = x.to_vec();
    for b in &tr.elements.bodies {
        if let Some((ix, iy)) = b.xy {
            for off in [0, tr.n] {
                let (u, v) = (x[off + ix], x[off + iy]);
                out[off + ix] = c * u + s * v;
                out[off + iy] = -s * u + c * v;
            }
        }
    }
    out
}

#[test]
fn an_oriented_train_is_the_unoriented_one_in_turned_axes() {
    // rotational invariance (gravity off, isotropic bearings): turning every mesh's line of action
    // and every eccentricity by psi in the x-y plane turns the whole motion by psi: the static
    // equilibrium, the linearization (K' = R K R^T) and a run across contact events (backlash,
    // a fluctuating motor torque) of the oriented train are those of the train with the first
    // mesh at psi = 0 (the second at 70 deg), turned. No formula of the line of action is used.
    let mut worst: [f64; 3] = [0.0; 3];
    for psi in [35.0, 200.0, 290.0] {
        let a = Train::new(turned_two_stage(0.0, 70.0, 0.0, 2e-5)).unwrap();
        let b = Train::new(turned_two_stage(0.0, 70.0, psi, 2e-5)).unwrap();
        let n = a.n;
        let xa = a.static_equilibrium().unwrap();
        let xb = b.static_equilibrium().unwrap();
        let mut scale = vec![0.0; 2 * n];
        a.state_scale(&mut scale);
        let e = (0..n).map(|i| (turned(&a, &xa, psi)[i] - xb[i]).abs() / scale[i]).fold(0.0, f64::max);
        // the equilibrium is not trivially zero in x, y: the mesh forces push the bearings
        let lateral = a.elements.bodies.iter().filter_map(|bd| bd.xy).map(|(ix, iy)| xa[ix].hypot(xa[iy]) / scale[ix]).fold(0.0, f64::max);
        assert!(lateral > 1e-2, "{lateral:e}");
        worst[0] = worst[0].max(e);
        // measured 4.7e-15 state scales
        assert!(e < 5e-14, "psi {psi}: equilibrium {e:e}");
        // K' = R K R^T: column j of K' is R K R^T e_j
        let (ka, kb) = (a.linearization().stiffness, b.linearization().stiffness);
        let size = ka.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        for j in 0..n {
            let mut ej = vec![0.0; 2 * n];
            ej[j] = 1.0;
            let back = turned(&a, &ej, -psi);
            let col: Vec<f64> = (0..n).map(|i| (0..n).map(|k| ka[i * n + k] * back[k]).sum()).collect();
            let mut col2 = vec![0.0; 2 * n];
            col2[..n].copy_from_slice(&col);
            let want = turned(&a, &col2, psi);
            for i in 0..n {
                let e = (kb[i * n + j] - want[i]).abs() / size;
                worst[1] = worst[1].max(e);
                // measured 4.0e-16 of the largest entry
                assert!(e < 4e-15, "psi {psi}: K[{i},{j}] {} vs {} ({e:e})", kb[i * n + j], want[i]);
            }
        }
        // a run of 40 mesh periods from a disturbed state, with contact loss
        let mut ya: Vec<f64> = xa.iter().enumerate().map(|(i, v)| v + 2.0 * scale[i] * noise(i)).collect();
        let mut yb = turned(&a, &ya, psi);
        let t1 = 40.0 * a.mesh_period();
        let mut ca = ContactCounter::new(2);
        let mut cb = ContactCounter::new(2);
        propagate(&a, 0.0, &mut ya, t1, &Solver::dop853(&a, 1e-12), &mut ca).unwrap();
        propagate(&b, 0.0, &mut yb, t1, &Solver::dop853(&b, 1e-12), &mut cb).unwrap();
        assert!(ca.meshes.iter().all(|m| m.contact_losses > 0), "{:?}", ca.meshes);
        assert_eq!(ca, cb);
        let e = (0..2 * n).map(|i| (turned(&a, &ya, psi)[i] - yb[i]).abs() / scale[i]).fold(0.0, f64::max);
        worst[2] = worst[2].max(e);
        // measured 1.5e-11 state scales (the two runs' steps differ by round-off; rtol 1e-12)
        assert!(e < 2e-10, "psi {psi}: run {e:e}");
    }
    eprintln!("oriented vs turned train: equilibrium {:e}, stiffness {:e}, run {:e}", worst[0], worst[1], worst[2]);
}

/// The modules of the train each of its modules names (`super::m`, `crate::train::m`)
/// outside its tests and comments, read from its sources.
fn train_imports() -> Vec<(&'static str, Vec<String>)> {
    let sources: [(&str, &[&str]); 14] = [
        ("ratio", &[include_str!("ratio.rs")]),
        ("helix", &[include_str!("helix.rs")]),
        ("checks", &[include_str!("checks.rs")]),
        ("planetary", &[include_str!("planetary.rs")]),
        ("record", &[include_str!("record.rs")]),
        ("kinematics", &[include_str!("kinematics.rs")]),
        (
            "elements",
            &[
                include_str!("elements/mod.rs"),
                include_str!("elements/dofs.rs"),
                include_str!("elements/body.rs"),
                include_str!("elements/stage.rs"),
                include_str!("elements/mesh.rs"),
                include_str!("elements/stage_mesh.rs"),
                include_str!("elements/shaft.rs"),
                include_str!("elements/bearing.rs"),
                include_str!("elements/spring.rs"),
                include_str!("elements/rotation.rs"),
                include_str!("elements/torque.rs"),
            ],
        ),
        ("clock", &[include_str!("clock.rs")]),
        ("assembly", &[include_str!("assembly.rs")]),
        ("facts", &[include_str!("facts.rs")]),
        ("rhs", &[include_str!("rhs.rs")]),
        ("jacobian", &[include_str!("jacobian.rs")]),
        ("statics", &[include_str!("statics.rs")]),
        ("runup", &[include_str!("runup.rs")]),
    ];
    let names: Vec<&str> = sources.iter().map(|(n, _)| *n).collect();
    sources
        .iter()
        .map(|(name, files)| {
            let mut used: Vec<String> = Vec::new();
            for src in files.iter() {
                // the module's own code, not its tests nor its comments
                let code: String =
                    src.split("#[cfg(test)]").next().unwrap().lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n");
                for word in code.split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':')) {
                    for prefix in ["super::", "crate::train::"] {
                        if let Some(rest) = word.strip_prefix(prefix) {
                            let m = rest.split("::").next().unwrap_or("");
                            if names.contains(&m) && m != *name && !used.iter().any(|u| u == m) {
                                used.push(m.to_string());
                            }
                        }
                    }
                }
            }
            (*name, used)
        })
        .collect()
}

#[test]
fn the_modules_of_the_train_import_one_way() {
    // each module imports only modules listed before it (the order of train/mod.rs's
    // documentation): no import cycles (assembly <-> rotation, kinematics <-> planetary
    // <-> record were cycles; checks.rs and ratio.rs are their leaves now; assembly <-> runup
    // was one: the train holds its run-up, whose type is in clock.rs, which knows no train).
    let imports = train_imports();
    let order: Vec<&str> = imports.iter().map(|(n, _)| *n).collect();
    for (k, (name, used)) in imports.iter().enumerate() {
        for u in used {
            let at = order.iter().position(|o| o == u).unwrap();
            assert!(at < k, "train::{name} imports train::{u}, which comes after it");
        }
    }
    // the test can see an import: assembly reads the elements, the kinematics and the clock
    let assembly = &imports.iter().find(|(n, _)| *n == "assembly").unwrap().1;
    assert!(["elements", "kinematics", "clock"].iter().all(|m| assembly.iter().any(|u| u == m)), "{assembly:?}");
}
