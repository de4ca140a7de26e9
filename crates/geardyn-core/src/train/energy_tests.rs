//! A two-stage parallel train against its energy balance and its static
//! torque balance: over a run, the work of the torques equals the energy
//! dissipated plus the change of the stored energy minus the parametric work
//! of the time-varying mesh stiffness (`1/2 k'(t) (delta -+ b)^2` in contact),
//! with the works integrated along the run as extra states.

use super::record::*;
use super::test_records::{add_mesh_energy, harmonic_mesh, input_power, parametric_power, record};
use super::work_tests::PlusWork;
use super::Train;
use crate::integrate::NoObserver;
use crate::model::{Mode, Model};
use crate::models::mesh::{self, MeshDamping};
use crate::solve::{propagate, Solver};

fn gear(name: &str, j: f64, m: f64, rb: f64, z: u32) -> Body {
    Body { name: name.into(), kind: BodyKind::Gear, j, lateral: true, mass: m, base_radius: rb, teeth: z, rho: 0.0, rho_phase: 0.0, spatial: None }
}

fn rotor(name: &str, j: f64) -> Body {
    Body { name: name.into(), kind: BodyKind::Rotor, j, lateral: false, mass: 0.0, base_radius: 0.0, teeth: 0, rho: 0.0, rho_phase: 0.0, spatial: None }
}

/// motor - pinion 1 (20) / wheel 1 (50) = pinion 2 (25) / wheel 2 (60) - load,
/// the second mesh turned by 70 degrees; load torque balancing the motor's mean.
pub(crate) fn two_stage(td_amp: f64, backlash: f64) -> TrainRecord {
    let ratio = 50.0 / 20.0 * 60.0 / 25.0; // 6
    record(
        vec![
            rotor("motor", 0.2),
            gear("pinion1", 0.05, 20.0, 0.05, 20),
            gear("wheel1", 0.8, 60.0, 0.125, 50),
            gear("pinion2", 0.1, 30.0, 0.0625, 25),
            gear("wheel2", 1.5, 90.0, 0.15, 60),
            rotor("load", 3.0),
        ],
        (1..5).map(|i| Bearing { body: i, kx: 2e8, ky: 3e8, cx: 400.0, cy: 600.0, rolling: None, coefficients: None }).collect(),
        vec![
            Shaft { body_a: 0, body_b: Some(1), kt: 5e5, ct: 20.0, beam: None },
            Shaft { body_a: 2, body_b: Some(3), kt: 2e6, ct: 50.0, beam: None },
            Shaft { body_a: 4, body_b: Some(5), kt: 8e6, ct: 200.0, beam: None },
        ],
        vec![harmonic_mesh(1, 2, 4e8, 1e3, backlash, 0.0), harmonic_mesh(3, 4, 4e8, 1e3, backlash, 70.0)],
        vec![
            TorqueSpec { body: 0, mean: 200.0, amplitude: td_amp, order: 2.0, of: 0, phase: 0.3, series: None, law: Default::default() },
            TorqueSpec { body: 5, mean: -200.0 * ratio, amplitude: 0.0, order: 0.0, of: 5, phase: 0.0, series: None, law: Default::default() },
        ],
    )
}

/// The train with three more states: the work of the torques, the energy
/// dissipated and the parametric work of k'(t), integrated along the run.
struct WithWork<'a>(&'a Train);

impl WithWork<'_> {
    /// Rates (input power, dissipated power, parametric power) at a state in a mode.
    fn powers(&self, t: f64, x: &[f64], mode: Mode) -> (f64, f64, f64) {
        let tr = self.0;
        let n = tr.n;
        let v = &x[n..2 * n];
        let mut p_d = 0.0;
        for b in &tr.elements.bearings {
            p_d += b.cx * v[b.ix] * v[b.ix] + b.cy * v[b.iy] * v[b.iy];
        }
        for s in &tr.elements.shafts {
            let dv = v[s.ia] - s.ib.map_or(0.0, |i| v[i]);
            p_d += s.ct * dv * dv;
        }
        for (j, m) in tr.mesh_laws().enumerate() {
            let (_, dd) = tr.mesh_delta(j, t, x);
            if mesh::contact(mode.signs, j) != 0 || m.damping == MeshDamping::Always {
                p_d += m.cm * dd * dd;
            }
        }
        (input_power(tr, t, x), p_d, parametric_power(tr, t, x, mode))
    }

    /// Kinetic plus potential energy (J), with the gravity potential.
    fn energy(&self, t: f64, x: &[f64]) -> f64 {
        let tr = self.0;
        let n = tr.n;
        let (q, v) = (&x[..n], &x[n..2 * n]);
        let mut e = 0.0;
        for b in &tr.elements.bodies {
            let w = b.w + v[b.th];
            e += 0.5 / b.inv_j * w * w;
            if let Some((ix, iy)) = b.xy {
                e += 0.5 * b.mass * (v[ix] * v[ix] + v[iy] * v[iy]) + b.weight * q[iy];
            }
        }
        for b in &tr.elements.bearings {
            e += 0.5 * (b.kx * q[b.ix] * q[b.ix] + b.ky * q[b.iy] * q[b.iy]);
        }
        for s in &tr.elements.shafts {
            let dq = q[s.ia] - s.ib.map_or(0.0, |i| q[i]);
            e += 0.5 * s.kt * dq * dq;
        }
        add_mesh_energy(tr, t, x, &mut e);
        e
    }
}

#[test]
fn a_two_stage_train_keeps_its_energy_balance() {
    for (amp, backlash, loses) in [(20.0, 1e-5, false), (400.0, 3e-5, true)] {
        let tr = Train::new(two_stage(amp, backlash)).unwrap();
        let w = WithWork(&tr);
        let m = PlusWork(&tr, |t: f64, x: &[f64], mode: Mode| <[f64; 3]>::from(w.powers(t, x, mode)), 1e-3);
        let mut x = tr.static_equilibrium().unwrap();
        let e0 = w.energy(0.0, &x);
        x.extend([0.0; 3]);
        let t1 = 20.0 * tr.mesh_period();
        let mut counter = mesh::ContactCounter::new(2);
        propagate(&m, 0.0, &mut x, t1, &Solver::dop853(&m, 1e-11), &mut crate::integrate::Tee(&mut counter, NoObserver)).unwrap();
        let k = tr.dim();
        let e1 = w.energy(t1, &x[..k]);
        let (w_in, w_d, w_k) = (x[k], x[k + 1], x[k + 2]);
        let residual = (e1 - e0) - (w_in - w_d + w_k);
        let size = w_d.abs() + w_k.abs() + (e1 - e0).abs();
        eprintln!(
            "two-stage, Td amplitude {amp} N m, b = {backlash}: dE = {:e} J, W_in = {w_in:e}, W_diss = {w_d:e}, W_k = {w_k:e}, residual {residual:e} ({:e} of the terms), contact losses {}",
            e1 - e0,
            residual.abs() / size,
            counter.total().contact_losses
        );
        assert_eq!(counter.total().contact_losses > 0, loses);
        // the parametric work matters: without it the balance fails by far
        assert!(w_k.abs() > 1e3 * residual.abs());
        // measured: 9.4e-12 and 1.6e-11 of the terms (rtol 1e-11)
        assert!(residual.abs() < 1e-10 * size, "residual {residual:e} of {size:e}");
    }
}

#[test]
fn mean_mesh_forces_equal_the_static_torque_balance() {
    let tr = Train::new(two_stage(0.0, 1e-5)).unwrap();
    let f = tr.static_mesh_forces().unwrap();
    // stage 1: T_d / rb_p1; stage 2: the wheel-1 torque T_d z_w1 / z_p1 over rb_p2
    let (f1, f2) = (200.0 / 0.05, 200.0 * 50.0 / 20.0 / 0.0625);
    eprintln!("static mesh forces {f:?} vs {f1}, {f2}");
    assert!((f[0] - f1).abs() < 1e-9 * f1 && (f[1] - f2).abs() < 1e-9 * f2, "{f:?}");
    // the dynamic run's mean mesh forces over whole mesh periods of both meshes
    // (constant torques: only k(t) excites), by the trapezoid rule on a fine grid
    let x0 = tr.static_equilibrium().unwrap();
    let period = tr.excitation_period();
    let (nsteps, mut x) = (4000usize, x0.clone());
    let solver = Solver::dop853(&tr, 1e-11);
    let (mut sum, mut obs) = ([0.0; 2], vec![0.0; 10]);
    let h = period / nsteps as f64;
    for i in 0..=nsteps {
        let t = i as f64 * h;
        if i > 0 {
            propagate(&tr, t - h, &mut x, t, &solver, &mut NoObserver).unwrap();
        }
        tr.observe(t, &x, &mut obs);
        let wgt = if i == 0 || i == nsteps { 0.5 } else { 1.0 };
        sum[0] += wgt * obs[4] / nsteps as f64;
        sum[1] += wgt * obs[5] / nsteps as f64;
    }
    // the angular momentum of motor + pinion 1 changes by the torque impulse
    // minus rb_p1 times the mesh force impulse (the shaft is internal): the
    // mean mesh force of the run from the momentum balance, independently
    let n = tr.n;
    let momentum = |x: &[f64]| 0.2 * x[n + tr.elements.bodies[0].th] + 0.05 * x[n + tr.elements.bodies[1].th];
    let from_momentum = (200.0 * period - (momentum(&x) - momentum(&x0))) / (0.05 * period);
    eprintln!("mean dynamic mesh forces {sum:?}, stage 1 from the momentum balance {from_momentum}");
    // measured: 1.8e-8 relative (the trapezoid rule on 4000 points)
    assert!((sum[0] - from_momentum).abs() < 1e-7 * f1, "{} vs {from_momentum}", sum[0]);
    // the start's transient is not periodic: the means approach the static
    // forces only as it decays (measured: 3.1e-3 and 4.1e-3 relative here)
    assert!((sum[0] - f1).abs() < 1e-2 * f1 && (sum[1] - f2).abs() < 1e-2 * f2, "{sum:?}");
}
