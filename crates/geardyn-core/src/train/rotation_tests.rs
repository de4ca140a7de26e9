//! The carrier-rotation terms of a stage (`rotation.rs`) against closed forms
//! and a conserved quantity: a central member on its isotropic damped support
//! and a planet on its bearing (carrier held still), simulated in the rotating
//! frame and turned into the fixed frame, against the fixed-frame oscillators;
//! the static centrifugal deflection of a planet; the Jacobi integral of an
//! undamped stage with backlash meshes; the rigid rotation of the train free
//! of stiffness; anisotropic supports refused.

use super::planetary::{Central, PlanetarySpec, StageMesh};
use super::planetary_tests::{stage, stage_train};
use super::record::TrainRecord;
use super::Train;
use crate::integrate::NoObserver;
use crate::models::mesh::ContactCounter;
use crate::solve::{propagate, Solver};
use std::f64::consts::PI;

const ALPHA: f64 = 24.6;
/// Carrier speed of the analytic tests (rad/s): a third of the sun's support frequency.
const OMEGA: f64 = 500.0;

fn isotropic(c: &mut Central, k: f64, damping: f64) {
    (c.kx, c.ky, c.cx, c.cy) = (k, k, damping, damping);
}

/// A stage whose meshes are negligible (km = `km` N/m), turning with the carrier at `omega`.
fn rotating(angles: Vec<f64>, km: f64, omega: f64) -> TrainRecord {
    let mut p = stage(angles, StageMesh::linear(km, ALPHA));
    p.carrier_rotation = true;
    for c in [&mut p.sun, &mut p.ring, &mut p.carrier] {
        let (k, d) = (c.kx, c.cx);
        isotropic(c, k, d);
    }
    let mut r = stage_train(p, 0.0, 0.0);
    r.speed_rpm = omega * 60.0 / (2.0 * PI);
    r
}

/// `R(-a) (x, y)`: fixed-frame components in the frame turned by `a`.
fn unturn(a: f64, x: f64, y: f64) -> (f64, f64) {
    let (s, c) = a.sin_cos();
    (c * x + s * y, -s * x + c * y)
}

/// Runs `tr` from `x` and returns the states at `times`.
fn run(tr: &Train, mut x: Vec<f64>, times: &[f64], rtol: f64) -> Vec<Vec<f64>> {
    let (mut t, mut out) = (0.0, Vec::new());
    for &t1 in times {
        propagate(tr, t, &mut x, t1, &Solver::dop853(tr, rtol), &mut NoObserver).unwrap();
        t = t1;
        out.push(x.clone());
    }
    out
}

#[test]
fn a_sun_on_its_damped_support_is_the_fixed_frame_oscillator_seen_from_the_carrier() {
    let mut r = rotating(vec![0.0, 2.1, 4.2], 1e-3, OMEGA);
    let (k, c, m) = (1e6, 300.0, 0.4);
    isotropic(&mut r.planetaries[0].sun, k, c);
    let tr = Train::new(r).unwrap();
    let (n, o) = (tr.n, tr.elements.stages[0].offset);
    let (q0, v0) = ((2e-4, -1e-4), (0.3, 0.2));
    let mut x = vec![0.0; 2 * n];
    (x[o], x[o + 1], x[n + o], x[n + o + 1]) = (q0.0, q0.1, v0.0, v0.1);
    // fixed frame: X = R(Omega t) q, X' = R (q' + Omega Jm q); m X'' + c X' + k X = 0 per axis
    let (xf0, vf0) = ((q0.0, q0.1), (v0.0 - OMEGA * q0.1, v0.1 + OMEGA * q0.0));
    let (w0, zeta) = ((k / m).sqrt(), c / (2.0 * (k * m).sqrt()));
    let wd = w0 * (1.0 - zeta * zeta).sqrt();
    let closed = |t: f64, p: f64, v: f64| (-zeta * w0 * t).exp() * (p * (wd * t).cos() + (v + zeta * w0 * p) / wd * (wd * t).sin());
    let times: Vec<f64> = (1..=12).map(|i| i as f64 * 0.7e-3).collect();
    let amp = (q0.0 * q0.0 + q0.1 * q0.1).sqrt();
    let (mut worst, mut turned) = (0.0f64, 0.0f64);
    for (t, y) in times.iter().zip(run(&tr, x, &times, 1e-12)) {
        let (ex, ey) = unturn(OMEGA * t, closed(*t, xf0.0, vf0.0), closed(*t, xf0.1, vf0.1));
        worst = worst.max(((y[o] - ex).powi(2) + (y[o + 1] - ey).powi(2)).sqrt() / amp);
        // the same fixed-frame motion without the turn, to show the rotation matters
        turned = turned.max(((y[o] - closed(*t, xf0.0, vf0.0)).powi(2) + (y[o + 1] - closed(*t, xf0.1, vf0.1)).powi(2)).sqrt() / amp);
    }
    eprintln!("sun in the rotating frame vs the fixed-frame oscillator: worst {worst:e} of the amplitude (unturned {turned:e})");
    // measured 2.0e-9 (the integrator at rtol 1e-12 over 12 periods, the km = 1e-3 N/m meshes); a wrong
    // sign of the Coriolis, centripetal or circulatory term is an O(1) error (unturned: 0.71)
    assert!(worst < 1e-8, "{worst:e}");
    assert!(turned > 0.1, "{turned:e}");
}

#[test]
fn a_planet_on_its_bearing_is_the_fixed_frame_oscillator_about_its_moving_pin() {
    // the carrier held still by its inertia (1e12 kg, kg m^2) and a stiff support above its softening
    let mut r = rotating(vec![0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0], 1e-3, OMEGA);
    let (k, m) = (1e6, r.planetaries[0].planet.mass);
    {
        let p = &mut r.planetaries[0];
        (p.planet.kr, p.planet.kt, p.planet.cr, p.planet.ct) = (k, k, 0.0, 0.0);
        (p.carrier.mass, p.carrier.j) = (1e12, 1e12);
        isotropic(&mut p.carrier, 1e18, 0.0);
    }
    let rc = r.planetaries[0].carrier.radius;
    let tr = Train::new(r).unwrap();
    let (n, o) = (tr.n, tr.elements.stages[0].offset);
    let up = m * OMEGA * OMEGA * rc / (k - m * OMEGA * OMEGA);
    let mut x = vec![0.0; 2 * n];
    let q = o + 9; // planet 0 at psi = 0: its radial, tangential axes are the carrier's x, y
    for p in 1..3 {
        x[q + 3 * p] = up; // the other planets at rest on their static deflection
    }
    let (q0, v0) = ((up + 2e-3, 1e-3), (0.5, -1.0));
    (x[q], x[q + 1], x[n + q], x[n + q + 1]) = (q0.0, q0.1, v0.0, v0.1);
    // fixed frame: D = R(Omega t) q = u_p (cos, sin)(Omega t) + u_h(t), u_h free at w = sqrt(k / m)
    let w = (k / m).sqrt();
    let h0 = (q0.0 - up, q0.1);
    let hv0 = (v0.0 - OMEGA * q0.1, v0.1 + OMEGA * q0.0 - up * OMEGA);
    let times: Vec<f64> = (1..=12).map(|i| i as f64 * 0.9e-3).collect();
    let amp = (h0.0 * h0.0 + h0.1 * h0.1).sqrt();
    let mut worst = 0.0f64;
    for (t, y) in times.iter().zip(run(&tr, x, &times, 1e-12)) {
        let (s, c) = (OMEGA * t).sin_cos();
        let (s1, c1) = (w * t).sin_cos();
        let dx = up * c + h0.0 * c1 + hv0.0 / w * s1;
        let dy = up * s + h0.1 * c1 + hv0.1 / w * s1;
        let (ex, ey) = unturn(OMEGA * t, dx, dy);
        worst = worst.max(((y[q] - ex).powi(2) + (y[q + 1] - ey).powi(2)).sqrt() / amp);
    }
    eprintln!("planet about its moving pin vs the fixed-frame closed form: worst {worst:e} of the amplitude (u_p = {up:e} m)");
    // measured 6.9e-9 (the integrator over 12 periods, the negligible meshes and carrier motion)
    assert!(worst < 3e-8, "{worst:e}");

    // the static centrifugal deflection of each planet on its bearing is u_p (its radial deflection
    // from its pin); an ordinary carrier now (pinned: the reference), meshes small against the bearing
    let mut r = rotating(vec![0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0], 0.1, OMEGA);
    {
        let p = &mut r.planetaries[0];
        (p.planet.kr, p.planet.kt) = (k, k);
        for c in [&mut p.sun, &mut p.ring, &mut p.carrier] {
            isotropic(c, 1e7, 300.0);
        }
    }
    let tr = Train::new(r).unwrap();
    let x = tr.static_equilibrium().unwrap();
    let o = tr.elements.stages[0].offset;
    let mut worst = 0.0f64;
    for (i, psi) in [0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0].into_iter().enumerate() {
        let pin = psi.cos() * x[o + 6] + psi.sin() * x[o + 7];
        worst = worst.max(((x[o + 9 + 3 * i] - pin) / up - 1.0).abs());
    }
    eprintln!("static radial deflection of the planets vs u_p = {up:e} m: worst relative {worst:e}");
    // measured 2.0e-8 (the meshes' 0.1 N/m radial share against the bearing's 1e6 N/m)
    assert!(worst < 1e-7, "{worst:e}");
}

/// The Jacobi integral `T_rel + V_elastic - 1/2 Omega^2 sum m |q0 + s|^2 - torque work` of an
/// undamped train with constant torques and constant-stiffness backlash meshes, from the
/// masses, stiffnesses and positions (the rows of the elements, not the rotation terms).
fn jacobi(tr: &Train, x: &[f64], omega: f64, centripetal: bool) -> f64 {
    let (n, lin) = (tr.n, tr.linearization());
    let (q, v) = x.split_at(n);
    let mut h = 0.0;
    for r in 0..n {
        h += 0.5 * lin.mass[r * n + r] * v[r] * v[r];
    }
    for s in &tr.elements.springs {
        h += 0.5 * s.k * s.row.dot_dense(q).powi(2);
    }
    for s in &tr.elements.shafts {
        let d = q[s.ia] - s.ib.map_or(0.0, |b| q[b]);
        h += 0.5 * s.kt * d * d;
    }
    for (j, m) in tr.mesh_laws().enumerate() {
        let d: f64 = tr.mesh_row(j).iter().zip(q).map(|(g, x)| g * x).sum();
        let pen = (d.abs() - m.backlash).max(0.0);
        h += 0.5 * m.stiffness.km * pen * pen;
    }
    for t in &tr.elements.torques {
        h -= t.h.mean * q[t.th];
    }
    let p = &tr.record.planetaries[0];
    let o = tr.elements.stages[0].offset;
    if !centripetal {
        return h;
    }
    for k in 0..3 {
        h -= 0.5 * omega * omega * p.central(k).mass * (q[o + 3 * k].powi(2) + q[o + 3 * k + 1].powi(2));
    }
    let rc = p.carrier.radius;
    for i in 0..p.angles.len() {
        let b = o + 9 + 3 * i;
        // the planet's position from the carrier centre, relative to the carrier's rigid rotation
        h -= 0.5 * omega * omega * p.planet.mass * ((rc + q[b]).powi(2) + (q[b + 1] - rc * q[o + 8]).powi(2));
    }
    h
}

#[test]
fn an_undamped_rotating_stage_with_backlash_keeps_its_jacobi_integral() {
    let mut mesh = StageMesh::linear(4e8, ALPHA);
    mesh.b = 1e-5;
    let mut p: PlanetarySpec = stage(vec![0.0, 2.0, 4.2], mesh);
    p.carrier_rotation = true;
    for c in [&mut p.sun, &mut p.ring, &mut p.carrier] {
        let k = c.kx;
        isotropic(c, k, 0.0);
        c.ct = 0.0;
    }
    (p.planet.cr, p.planet.ct) = (0.0, 0.0);
    let omega = 1500.0;
    let mut r = stage_train(p, 5.0, 0.0);
    r.speed_rpm = omega * 60.0 / (2.0 * PI);
    let tr = Train::new(r).unwrap();
    let mut x = tr.static_equilibrium().unwrap();
    let mut scale = vec![0.0; 2 * tr.n];
    crate::model::Model::state_scale(&tr, &mut scale);
    for i in 0..2 * tr.n {
        x[i] += 3.0 * scale[i] * ((i * 3) as f64 * 0.77).sin();
    }
    let h0 = jacobi(&tr, &x, omega, true);
    // the size of the terms it balances: the kinetic energy
    let size: f64 = (0..tr.n).map(|i| 0.5 * tr.linearization().mass[i * tr.n + i] * x[tr.n + i].powi(2)).sum();
    let t1 = 30.0 * tr.mesh_period();
    let drift = |rtol: f64| {
        let mut y = x.clone();
        let mut counter = ContactCounter::new(6);
        propagate(&tr, 0.0, &mut y, t1, &Solver::dop853(&tr, rtol), &mut counter).unwrap();
        let without = (jacobi(&tr, &y, omega, false) - jacobi(&tr, &x, omega, false)) / size;
        (((jacobi(&tr, &y, omega, true) - h0) / size).abs(), counter, without.abs())
    };
    let ((coarse, counts, _), (fine, _, without)) = (drift(1e-10), drift(1e-12));
    eprintln!("the same integral without its centripetal part drifts by {without:e}");
    eprintln!("rotating undamped stage, 30 mesh periods: H0 = {h0:e} J, kinetic {size:e} J, drift {coarse:e} (rtol 1e-10), {fine:e} (rtol 1e-12); contacts {:?}", counts.meshes);
    // the meshes lose contact and regain it
    assert!(counts.meshes.iter().all(|m| m.contact_losses > 0 && m.impacts > 0), "{:?}", counts.meshes);
    // measured 3.5e-11 and 3.4e-14 of the kinetic energy: the integrator's, falling with its
    // tolerance; the same integral without its centripetal part drifts by 4.4e-2 (a wrong sign or
    // a missing centripetal term in the right-hand side would not keep it)
    assert!(fine < 3e-13, "{fine:e}");
    assert!(coarse > 20.0 * fine, "{coarse:e} vs {fine:e}");
}

#[test]
fn the_rigid_rotation_stays_free_of_stiffness_and_the_linear_terms_have_their_symmetries() {
    let tr = Train::new(rotating(vec![0.0, 1.9, 4.4], 4e8, OMEGA)).unwrap();
    let (n, lin) = (tr.n, tr.linearization());
    let a: Vec<f64> = (0..n * n).map(|i| lin.stiffness[i] - lin.centripetal[i] + lin.circulatory[i]).collect();
    let mut v = vec![0.0; n];
    for &(i, r) in &tr.neutral {
        v[i] = r;
    }
    let right: f64 = (0..n).map(|r| (0..n).map(|c| a[r * n + c] * v[c]).sum::<f64>().powi(2)).sum::<f64>().sqrt();
    let left: f64 = (0..n).map(|c| (0..n).map(|r| v[r] * a[r * n + c]).sum::<f64>().powi(2)).sum::<f64>().sqrt();
    let p = &tr.record.planetaries[0];
    // what the plain centripetal term m Omega^2 q would leave on the planets' tangential rows
    let plain = OMEGA * OMEGA * p.planet.mass * p.carrier.radius * tr.elements.stages[0].ratios[2].value() * (p.angles.len() as f64).sqrt();
    eprintln!("(K - Kc + N) v = {right:e}, v^T (K - Kc + N) = {left:e} (plain m Omega^2 q: {plain:e})");
    // measured 5.5e-13 and 1.1e-12 of it (round-off of K v, K ~ 5e8 N/m): the neutral strains no row
    assert!(right < 1e-11 * plain && left < 1e-11 * plain, "{right:e} {left:e}");
    for r in 0..n {
        for c in 0..n {
            assert_eq!(lin.gyroscopic[r * n + c], -lin.gyroscopic[c * n + r]);
            assert_eq!(lin.circulatory[r * n + c], -lin.circulatory[c * n + r]);
            assert_eq!(lin.centripetal[r * n + c], lin.centripetal[c * n + r]);
        }
    }
    // G: 2 m Omega between the two translations of each body; Kc: m Omega^2 on the sun's
    let o = tr.elements.stages[0].offset;
    assert_eq!(lin.gyroscopic[(o + 1) * n + o], 2.0 * p.sun.mass * OMEGA);
    assert_eq!(lin.centripetal[o * n + o], p.sun.mass * OMEGA * OMEGA);
    assert_eq!(lin.circulatory[(o + 1) * n + o], p.sun.cx * OMEGA);
    // without the key every one of them is zero
    let mut r = rotating(vec![0.0, 1.9, 4.4], 4e8, OMEGA);
    r.planetaries[0].carrier_rotation = false;
    let lin = Train::new(r).unwrap().linearization();
    assert!(lin.gyroscopic.iter().chain(&lin.centripetal).chain(&lin.circulatory).all(|&x| x == 0.0));
}

#[test]
fn anisotropic_supports_are_refused_with_carrier_rotation() {
    let mut r = rotating(vec![0.0, 2.0, 4.0], 4e8, OMEGA);
    r.planetaries[0].carrier.ky = 2e8;
    let e = Train::new(r.clone()).unwrap_err().to_string();
    assert!(e.contains("planetary[0].carrier.kx") && e.contains("ky = 200000000 differ"), "{e}");
    assert!(e.contains("isotropic"), "{e}");
    r.planetaries[0].carrier.ky = 1e8;
    r.planetaries[0].sun.cy = 1.0;
    let e = Train::new(r.clone()).unwrap_err().to_string();
    assert!(e.contains("planetary[0].sun.cx"), "{e}");
    // without the rotation they are allowed
    r.planetaries[0].carrier_rotation = false;
    Train::new(r).unwrap();
}
