//! Torque-speed laws on trains (`[[torque]] law`, `elements/torque.rs`) against the
//! hand-written gear8's drive and load laws (`models/drive.rs`: the linear motor
//! characteristic, the linear generator and the quadratic load), which are written out
//! from their own equations: the right-hand side, the static start on the periodic rigid
//! motion, whole runs; the tangent and the full Jacobian against central differences;
//! the operating point of unbalanced means against its closed form.

use super::jacobian::tests::{difference, scaled_rel};
use super::record::TorqueLaw;
use super::tests::{noise, rel_diff, rhs_gap, run_pair, seed_record};
use super::Train;
use crate::model::{Mode, Model};
use crate::models::mesh::signs_of_contact;
use crate::models::{DriveLaw, Gear8, Gear8Params, LoadLaw};

/// The seed pair with a drive and a load law, and its train (the same laws on the driver's and
/// the load's torques).
fn pair(drive: DriveLaw, load: LoadLaw) -> (Gear8, Train) {
    let mut p = Gear8Params::zhou2015();
    p.drive = drive;
    p.load = load;
    let mut r = seed_record(&p);
    r.torques[0].law = match drive {
        DriveLaw::Linear { slope } => TorqueLaw::Linear { slope },
        _ => TorqueLaw::Harmonic,
    };
    r.torques[1].law = match load {
        LoadLaw::Linear { slope } => TorqueLaw::Linear { slope },
        LoadLaw::Quadratic => TorqueLaw::Quadratic,
        LoadLaw::Torque => TorqueLaw::Harmonic,
    };
    (Gear8::new(p).unwrap(), Train::new(r).unwrap())
}

fn laws() -> Vec<(DriveLaw, LoadLaw)> {
    vec![
        (DriveLaw::Linear { slope: 30.0 }, LoadLaw::Torque),
        (DriveLaw::Torque, LoadLaw::Linear { slope: 45.0 }),
        (DriveLaw::Torque, LoadLaw::Quadratic),
        (DriveLaw::Linear { slope: 12.0 }, LoadLaw::Quadratic),
    ]
}

#[test]
fn the_laws_on_a_train_are_gear8s_drive_and_load_laws() {
    let mut worst: f64 = 0.0;
    for (drive, load) in laws() {
        let (g8, tr) = pair(drive, load);
        let x0 = g8.static_equilibrium().unwrap();
        // the start on the periodic rigid motion, damped by the laws
        let xs = tr.static_equilibrium().unwrap();
        assert!(rel_diff(&xs, &x0) < 1e-12, "{drive:?} {load:?}\n{xs:?}\n{x0:?}");
        worst = worst.max(rhs_gap(&tr, &g8, &x0));
    }
    eprintln!("laws: train vs gear8 right-hand side {worst:e}");
    // measured 2.6e-16
    assert!(worst < 3e-15, "{worst:e}");
}

#[test]
fn a_train_with_laws_runs_as_gear8() {
    let mut worst: f64 = 0.0;
    for (drive, load) in laws() {
        let (g8, tr) = pair(drive, load);
        let x0 = g8.static_equilibrium().unwrap();
        let (w, la, lb) = run_pair(&tr, &g8, &x0, g8.mesh_period(), 5);
        assert_eq!(la, lb);
        worst = worst.max(w);
    }
    eprintln!("laws: runs {worst:e} of the state scale");
    // measured 2.0e-14 (5 mesh periods at rtol 1e-10, contact losses counted alike)
    assert!(worst < 2e-13, "{worst:e}");
}

#[test]
fn the_tangent_and_the_jacobian_of_the_laws_are_their_derivatives() {
    let (mut worst_fd, mut worst_col): (f64, f64) = (0.0, 0.0);
    for (drive, load) in laws() {
        let (g8, tr) = pair(drive, load);
        let n = tr.dim();
        let mut scale = vec![0.0; n];
        tr.state_scale(&mut scale);
        let x0 = g8.static_equilibrium().unwrap();
        for k in 0..4 {
            let x: Vec<f64> = (0..n).map(|i| x0[i] + 20.0 * scale[i] * noise(k * 31 + i)).collect();
            let v: Vec<f64> = (0..n).map(|i| scale[i] * noise(k * 17 + i + 500)).collect();
            let t = 0.0031 + k as f64 * 1.3e-3;
            let mode = Mode { signs: signs_of_contact(0, 1), phase: 0 };
            let mut j = vec![0.0; n];
            assert!(tr.jvp(t, &x, mode, &v, &mut j));
            worst_fd = worst_fd.max(scaled_rel(&j, &difference(&tr, t, &x, mode, &v, 1e-4), &scale));
            let jac = tr.jacobian(t, &x, mode);
            let jv: Vec<f64> = (0..n).map(|r| (0..n).map(|c| jac[r * n + c] * v[c]).sum()).collect();
            let size = j.iter().fold(0.0f64, |s, a| s.max(a.abs()));
            worst_col = worst_col.max(jv.iter().zip(&j).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / size);
        }
    }
    eprintln!("laws: tangent vs differences {worst_fd:e}, Jacobian vs tangent {worst_col:e}");
    // measured 6.1e-11 (the differences' own error) and 3.4e-16
    assert!(worst_fd < 1e-9 && worst_col < 1e-14, "{worst_fd:e} {worst_col:e}");
}

#[test]
fn unbalanced_means_with_laws_balance_at_the_laws_speed() {
    // a linear drive and a linear load with means off by 40 N m on one ratio: the balance
    // T_d - c_d u w1 = T_l + c_l u w2 (rb1 = rb2, w1 = w2) gives u = 40 / ((c_d + c_l) w1)
    let mut r = seed_record(&Gear8Params::zhou2015());
    r.torques[0].mean += 40.0;
    r.torques[0].law = TorqueLaw::Linear { slope: 30.0 };
    r.torques[1].law = TorqueLaw::Linear { slope: 45.0 };
    let tr = Train::new(r.clone()).unwrap();
    let w1 = 2.0 * std::f64::consts::PI * 800.0 / 60.0;
    let op = tr.operating_point().unwrap();
    // measured 0 (one Newton step of a linear balance)
    assert!((op.u - 40.0 / (75.0 * w1)).abs() <= 1e-15, "{}", op.u);
    // the static start refuses them, naming the balancing torque and the laws' speed
    let e = tr.static_equilibrium().unwrap_err().to_string();
    assert!(e.contains("torque[1].mean") && e.contains("torque-speed laws balance them at"), "{e}");
    // a quadratic load: (T_d - 400) = 400 ((1 + u)^2 - 1) in closed form
    r.torques[1].law = TorqueLaw::Quadratic;
    r.torques[0].law = TorqueLaw::Harmonic;
    let u = Train::new(r).unwrap().operating_point().unwrap().u;
    let exact = (440.0f64 / 400.0).sqrt() - 1.0;
    // measured 1.4e-17
    assert!((u - exact).abs() < 1e-14, "{u} {exact}");
}

#[test]
fn bad_laws_are_refused_naming_the_field() {
    let mut r = seed_record(&Gear8Params::zhou2015());
    r.torques[0].law = TorqueLaw::Linear { slope: -1.0 };
    let e = Train::new(r.clone()).unwrap_err().to_string();
    assert!(e.contains("torque[0]") && e.contains("slope") && e.contains("> 0"), "{e}");
    r.torques[0].law = TorqueLaw::Quadratic;
    r.torques[0].mean = 0.0;
    let e = Train::new(r).unwrap_err().to_string();
    assert!(e.contains("torque[0]") && e.contains("mean") && e.contains("quadratic"), "{e}");
}
