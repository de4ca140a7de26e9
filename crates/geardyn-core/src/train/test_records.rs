//! Builders of train records and checks shared by the train's tests: a record's
//! common defaults, the stepped beam shaft, the harmonic mesh, the Jacobian
//! against differences, and the energy balance of an undamped geared train over a
//! run (its stored energy, the torques' and the mesh stiffness's powers).

use super::jacobian::tests::{difference, scaled_rel};
use super::record::*;
use super::work_tests::PlusWork;
use super::Train;
use crate::integrate::NoObserver;
use crate::model::{Mode, Model};
use crate::models::mesh::{self, signs_of_contact, MeshDamping, StiffnessShape};
use crate::rotor::{BeamOptions, Material, Section};
use crate::solve::{propagate, Solver};

/// A record of these bodies and elements at 1500 r/min from body 0, gravity 9.81 m/s^2,
/// no Poincaré period, planetaries, unbalances or couplings (change them by struct update).
pub(crate) fn record(bodies: Vec<Body>, bearings: Vec<Bearing>, shafts: Vec<Shaft>, meshes: Vec<MeshSpec>, torques: Vec<TorqueSpec>) -> TrainRecord {
    TrainRecord {
        bodies,
        bearings,
        shafts,
        meshes,
        torques,
        reference_body: 0,
        speed_rpm: 1500.0,
        g: 9.81,
        poincare_period: None,
        planetaries: Vec::new(),
        unbalances: Vec::new(),
        couplings: Vec::new(),
        senses: crate::train::record::Senses::Common,
    }
}

/// A mesh of `gear_a` with `gear_b`: stiffness `km` varying harmonically by 25 % (phase 0.4),
/// damping `cm` in contact only, backlash `b`, 20 degree pressure angle, line of action at
/// `orientation_deg`, a static transmission error of amplitude 1e-5 m.
pub(crate) fn harmonic_mesh(gear_a: usize, gear_b: usize, km: f64, cm: f64, b: f64, orientation_deg: f64) -> MeshSpec {
    MeshSpec {
        gear_a,
        gear_b,
        km,
        cm,
        b,
        pressure_angle_deg: 20.0,
        orientation_deg,
        stiffness: StiffnessShape::Harmonic { amplitude: 0.25 },
        phi_k: 0.4,
        em: 1e-5,
        er: 0.0,
        phi_m: 0.0,
        te_cos: Vec::new(),
        te_sin: Vec::new(),
        damping: MeshDamping::ContactOnly,
        helix: None,
    }
}

pub(crate) fn steel() -> Material {
    Material::new(2.1e11, None, Some(0.3), 7810.0, None).unwrap()
}

/// A lateral beam node `name` carrying mass `m` and polar inertia `j`, a gear `(base radius, teeth)`
/// or none, its eccentricity `rho` at `rho_phase`.
pub(crate) fn node(name: &str, m: f64, j: f64, gear: Option<(f64, u32)>, rho: f64, rho_phase: f64) -> Body {
    let (kind, rb, z) = match gear {
        Some((rb, z)) => (BodyKind::Gear, rb, z),
        None => (BodyKind::Rotor, 0.0, 0),
    };
    Body { name: name.into(), kind, j, lateral: true, mass: m, base_radius: rb, teeth: z, rho, rho_phase, spatial: None }
}

/// A shaft of three elements (stepped: 40, 50, 40 mm, the middle hollow) from body `first`,
/// discs of diametral inertia `id` at its four nodes, stiffness-proportional damping `beta` (s).
pub(crate) fn beam(name: &str, first: usize, id: [f64; 4], beta: f64) -> Shaft {
    let elements = vec![
        Section { length: 0.12, od: 0.04, id: 0.0 },
        Section { length: 0.10, od: 0.05, id: 0.02 },
        Section { length: 0.12, od: 0.04, id: 0.0 },
    ];
    let spec = BeamSpec { name: name.into(), material: steel(), elements, options: BeamOptions::default(), id: id.to_vec(), beta, reduction: None, axial: false };
    Shaft { body_a: first, body_b: None, kt: 0.0, ct: 0.0, beam: Some(Box::new(spec)) }
}

/// Renumbers what refers to bodies (the bearings, torques, meshes, unbalances, couplings and the
/// reference) by `new`, after bodies are removed from `r.bodies` (a reduced shaft's condensed nodes).
pub(crate) fn renumber(r: &mut TrainRecord, new: impl Fn(usize) -> usize) {
    for u in &mut r.unbalances {
        u.body = new(u.body);
    }
    for c in &mut r.couplings {
        (c.a, c.b) = (new(c.a), new(c.b));
    }
    for b in &mut r.bearings {
        b.body = new(b.body);
    }
    for t in &mut r.torques {
        (t.body, t.of) = (new(t.body), new(t.of));
    }
    for m in &mut r.meshes {
        (m.gear_a, m.gear_b) = (new(m.gear_a), new(m.gear_b));
    }
    r.reference_body = new(r.reference_body);
}

/// The field a record's [`crate::GearError::InvalidParameter`] names; panics on any other outcome.
pub(crate) fn refused_field(r: TrainRecord) -> String {
    match Train::new(r) {
        Err(crate::GearError::InvalidParameter { field, .. }) => field,
        other => panic!("expected a parameter error, got {other:?}"),
    }
}

/// The Jacobian-vector product against central differences (step 1e-4 of the state scale) and
/// the full Jacobian times the vector against the product, at three spread states and times, in
/// each contact of mesh 0: the worst scaled errors `(differences, full Jacobian)`.
pub(crate) fn jacobian_errors(m: &Train) -> (f64, f64) {
    let n = m.dim();
    let mut scale = vec![0.0; n];
    m.state_scale(&mut scale);
    let (mut worst_fd, mut worst_col): (f64, f64) = (0.0, 0.0);
    for k in 0..3 {
        let x: Vec<f64> = (0..n).map(|i| 3.0 * scale[i] * ((i * 7 + k * 3) as f64 * 0.61).sin()).collect();
        let v: Vec<f64> = (0..n).map(|i| scale[i] * ((i * 5 + k) as f64 * 0.37).cos()).collect();
        let t = 0.0123 + k as f64 * 1.7e-3;
        for c in [-1i8, 0, 1] {
            let mode = Mode { signs: signs_of_contact(0, c), phase: k as u32 % 2 };
            let mut j = vec![0.0; n];
            assert!(m.jvp(t, &x, mode, &v, &mut j));
            worst_fd = worst_fd.max(scaled_rel(&j, &difference(m, t, &x, mode, &v, 1e-4), &scale));
            let jac = m.jacobian(t, &x, mode);
            let jv: Vec<f64> = (0..n).map(|r| (0..n).map(|q| jac[r * n + q] * v[q]).sum()).collect();
            let size = j.iter().fold(0.0f64, |s, a| s.max(a.abs()));
            worst_col = worst_col.max(jv.iter().zip(&j).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / size);
        }
    }
    (worst_fd, worst_col)
}

/// Kinetic plus potential energy of the train (J), with gravity: the beams' blocks
/// `1/2 (v + w r)^T M (v + w r) + 1/2 q^T K q - f_w . q` (`r`: 1 on the nodes' rotations; a
/// reduced shaft's modal coordinates have none), the bearings' springs (their symmetric
/// cross-coupling and tilts), the couplings' springs and the meshes in contact.
pub(crate) fn energy(tr: &Train, t: f64, x: &[f64]) -> f64 {
    let n = tr.n;
    let (q, v) = (&x[..n], &x[n..2 * n]);
    let mut e = 0.0;
    for s in &tr.elements.beams {
        let o = s.offset;
        let vel: Vec<f64> = (0..s.nb).map(|i| v[o + i] + if s.th.contains(&i) { s.w.abs() } else { 0.0 }).collect();
        for i in 0..s.nb {
            for j in 0..s.nb {
                e += 0.5 * vel[i] * s.m[i * s.nb + j] * vel[j] + 0.5 * q[o + i] * s.k[i * s.nb + j] * q[o + j];
            }
            e -= s.weight[i] * q[o + i];
        }
    }
    for b in &tr.elements.bearings {
        let (x_, y_) = (q[b.ix], q[b.iy]);
        e += 0.5 * (b.kx * x_ * x_ + (b.kxy + b.kyx) * x_ * y_ + b.ky * y_ * y_);
        if let Some(t) = &b.tilt {
            e += 0.5 * (t.krx * q[t.irx] * q[t.irx] + t.kry * q[t.iry] * q[t.iry]);
        }
        if let Some((iz, kz, _)) = b.axial {
            e += 0.5 * kz * q[iz] * q[iz];
        }
    }
    for c in &tr.elements.couplings {
        for &(a, b, k, _) in &c.pairs[..c.len] {
            e += 0.5 * k * (q[a] - q[b]).powi(2);
        }
    }
    add_mesh_energy(tr, t, x, &mut e);
    e
}

/// Adds the strain energy of the meshes in contact (J) to `e`, mesh by mesh.
pub(crate) fn add_mesh_energy(tr: &Train, t: f64, x: &[f64], e: &mut f64) {
    let mode = tr.mode_at(t, x);
    for (j, m) in tr.mesh_laws().enumerate() {
        let c = mesh::contact(mode.signs, j);
        if c != 0 {
            let (d, _) = tr.mesh_delta(j, t, x);
            let ee = d - c as f64 * m.backlash;
            *e += 0.5 * m.stiffness.value(t, 0) * ee * ee;
        }
    }
}

/// The torques' power and the mesh stiffness's parametric power at a state in a mode (the
/// rates of the energy balance's two work states).
pub(crate) fn powers(tr: &Train, t: f64, x: &[f64], mode: Mode) -> [f64; 2] {
    [input_power(tr, t, x), parametric_power(tr, t, x, mode)]
}

/// The torques' power (W).
pub(crate) fn input_power(tr: &Train, t: f64, x: &[f64]) -> f64 {
    let v = &x[tr.n..2 * tr.n];
    let mut p_in = 0.0;
    for (tq, spec) in tr.elements.torques.iter().zip(&tr.record.torques) {
        let b = &tr.elements.bodies[spec.body];
        p_in += tq.h.value(t) * (b.w + v[b.th]);
    }
    p_in
}

/// The parametric power `1/2 k'(t) (delta -+ b)^2` of the meshes in contact in `mode` (W);
/// harmonic mesh stiffness only.
pub(crate) fn parametric_power(tr: &Train, t: f64, x: &[f64], mode: Mode) -> f64 {
    let mut p_k = 0.0;
    for (j, m) in tr.mesh_laws().enumerate() {
        let c = mesh::contact(mode.signs, j);
        if c != 0 {
            let (d, _) = tr.mesh_delta(j, t, x);
            let StiffnessShape::Harmonic { amplitude } = m.stiffness.shape else { panic!("harmonic stiffness only") };
            let st = &m.stiffness;
            let dk = -st.km * amplitude * st.wm * (st.wm * t + st.phi_k).sin();
            let e = d - c as f64 * m.backlash;
            p_k += 0.5 * dk * e * e;
        }
    }
    p_k
}

/// What [`energy_balance`] measured over a run.
pub(crate) struct Balance {
    /// The change of the stored energy (J).
    pub de: f64,
    /// The torques' work (J).
    pub w_in: f64,
    /// The mesh stiffness's parametric work (J).
    pub w_k: f64,
    /// `de - (w_in + w_k)` (J).
    pub residual: f64,
    /// `|w_in| + |w_k| + |de|` (J).
    pub size: f64,
    /// Contact losses of mesh 0 along the run.
    pub contact_losses: u64,
}

/// An undamped train from its static equilibrium over 15 mesh periods (DOP853, rtol 1e-11), its
/// works integrated along as two extra states: the energy balance.
pub(crate) fn energy_balance(tr: &Train) -> Balance {
    let w = PlusWork(tr, |t: f64, x: &[f64], mode: Mode| powers(tr, t, x, mode), 1e-3);
    let mut x = tr.static_equilibrium().unwrap();
    let e0 = energy(tr, 0.0, &x);
    x.extend([0.0; 2]);
    let t1 = 15.0 * tr.mesh_period();
    let mut counter = mesh::ContactCounter::new(1);
    propagate(&w, 0.0, &mut x, t1, &Solver::dop853(&w, 1e-11), &mut crate::integrate::Tee(&mut counter, NoObserver)).unwrap();
    let k = tr.dim();
    let e1 = energy(tr, t1, &x[..k]);
    let (w_in, w_k) = (x[k], x[k + 1]);
    let residual = (e1 - e0) - (w_in + w_k);
    let size = w_in.abs() + w_k.abs() + (e1 - e0).abs();
    Balance { de: e1 - e0, w_in, w_k, residual, size, contact_losses: counter.total().contact_losses }
}
