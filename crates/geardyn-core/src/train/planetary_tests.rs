//! The dynamic planetary stage against independent references: the
//! closed-form Jacobian-vector product against directional differences of the
//! right-hand side in every contact mode; the energy of an undamped stage with
//! constant mesh stiffness conserved along a run; the static operating point
//! against the linear solve `K x = F` and the load sharing among the planets.

use super::elements::beam::reduction::generalized_eigen;
use super::jacobian::tests::{difference, scaled_rel};
use super::planetary::{AxialSupport, Central, PlanetAxial, PlanetSpec, PlanetarySpec, StageHelix, StageMesh, StageSpatial};
use super::record::*;
use super::Train;
use crate::integrate::NoObserver;
use crate::model::{Mode, Model};
use crate::models::mesh::signs_of_contact;
use crate::models::{MeshDamping, StiffnessShape};
use crate::solve::{propagate, Solver};

const ZS: u32 = 21;
const ZP: u32 = 30;
const ZR: u32 = 81;
const ALPHA: f64 = 24.6;
const RP: f64 = 0.036;

/// A stage with 3 planets (ring held) at `angles` (rad), meshes `mesh`.
pub(crate) fn stage(angles: Vec<f64>, mesh: StageMesh) -> PlanetarySpec {
    let rs = RP * ZS as f64 / ZP as f64;
    let rr = RP * ZR as f64 / ZP as f64;
    let c = |mass: f64, j: f64, radius: f64, teeth: u32, kt: f64| Central {
        mass,
        j,
        radius,
        teeth,
        kx: 1e8,
        ky: 1.2e8,
        kt,
        cx: 300.0,
        cy: 300.0,
        ct: if kt > 0.0 { 50.0 } else { 0.0 },
    };
    let mut ring_mesh = mesh.clone();
    ring_mesh.km *= 1.2;
    PlanetarySpec {
        name: "st".into(),
        sun: c(0.4, 2.25e-4, rs, ZS, 0.0),
        ring: c(2.35, 2.765e-2, rr, ZR, 9.2e6),
        carrier: c(5.43, 2.739e-2, (rs + RP) / ALPHA.to_radians().cos(), 0, 0.0),
        planet: PlanetSpec { mass: 0.66, j: 7.9e-4, base_radius: RP, teeth: ZP, kr: 1e8, kt: 1.3e8, cr: 200.0, ct: 250.0 },
        angles,
        sun_planet: mesh,
        ring_planet: ring_mesh,
        gamma_rs: 0.3,
        carrier_rotation: false,
        held: None,
        pin_errors: Vec::new(),
        spacing_errors: Vec::new(),
        spatial: None,
    }
}

fn rotor(name: &str, j: f64) -> Body {
    Body { name: name.into(), kind: BodyKind::Rotor, j, lateral: false, mass: 0.0, base_radius: 0.0, teeth: 0, rho: 0.0, rho_phase: 0.0, spatial: None }
}

/// input rotor -shaft- carrier, stage, sun -shaft- output rotor; torque `tq`
/// on the input, its balance on the output (w_s / w_c = (z_s + z_r) / z_s).
pub(crate) fn stage_train(p: PlanetarySpec, tq: f64, shaft_c: f64) -> TrainRecord {
    let ratio = (ZS + ZR) as f64 / ZS as f64;
    TrainRecord {
        bodies: vec![rotor("input", 0.3), rotor("output", 0.02)],
        bearings: vec![],
        shafts: vec![
            // body indices: 0 input, 1 output, then sun 2, ring 3, carrier 4
            Shaft { body_a: 0, body_b: Some(4), kt: 2e5, ct: shaft_c, beam: None },
            Shaft { body_a: 2, body_b: Some(1), kt: 3e4, ct: shaft_c, beam: None },
        ],
        meshes: vec![],
        torques: vec![
            TorqueSpec { body: 0, mean: tq, amplitude: 0.0, order: 0.0, of: 0, phase: 0.0, series: None, law: Default::default() },
            TorqueSpec { body: 1, mean: -tq / ratio, amplitude: 0.0, order: 0.0, of: 1, phase: 0.0, series: None, law: Default::default() },
        ],
        reference_body: 4,
        speed_rpm: 300.0,
        g: 0.0,
        poincare_period: None,
        planetaries: vec![p],
        unbalances: Vec::new(),
        couplings: Vec::new(),
        senses: crate::train::record::Senses::Common,
    }
}

fn dynamic_mesh(damping: MeshDamping) -> StageMesh {
    StageMesh {
        km: 4e8,
        cm: 800.0,
        pressure_angle_deg: ALPHA,
        b: 2e-5,
        stiffness: StiffnessShape::Harmonic { amplitude: 0.3 },
        phi_k: 0.2,
        em: 1e-6,
        er: 5e-6,
        phi_m: 0.7,
        te_cos: vec![1e-6],
        te_sin: vec![0.0, -2e-6],
        damping,
        helix: None,
    }
}

#[test]
fn a_stage_full_jacobian_is_its_product_along_each_unit_direction() {
    // the stage meshes', supports', planet bearings' and carrier-rotation terms' force
    // Jacobians (element by element) against the product on every unit direction
    let mut worst: f64 = 0.0;
    for rotation in [false, true] {
        let mut p = stage(vec![0.1, 2.2, 4.3], dynamic_mesh(MeshDamping::Always));
        if rotation {
            p.carrier_rotation = true;
            for c in [&mut p.sun, &mut p.ring, &mut p.carrier] {
                c.ky = c.kx;
            }
        }
        let m = Train::new(stage_train(p, 200.0, 5.0)).unwrap();
        let n = m.dim();
        let mut scale = vec![0.0; n];
        m.state_scale(&mut scale);
        let x: Vec<f64> = (0..n).map(|i| 3.0 * scale[i] * ((i * 7 + 1) as f64 * 0.61).sin()).collect();
        let signs = (0..6).fold(0, |s, j| s | signs_of_contact(j, (j as i8 % 3) - 1));
        let mode = Mode { signs, phase: 0 };
        let jac = m.jacobian(0.0123, &x, mode);
        for k in 0..n {
            let mut e = vec![0.0; n];
            e[k] = 1.0;
            let mut col = vec![0.0; n];
            assert!(m.jvp(0.0123, &x, mode, &e, &mut col));
            let size = col.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1e-300);
            for r in 0..n {
                worst = worst.max((jac[r * n + k] - col[r]).abs() / size);
            }
        }
    }
    eprintln!("stage full Jacobian vs the product: worst {worst:e}");
    // measured 3.1e-16 (the same products of a linear field, summed in another order)
    assert!(worst < 1e-14, "{worst:e}");
}

#[test]
fn stage_product_matches_directional_differences_in_every_mode() {
    let mut worst: f64 = 0.0;
    for (damping, rotation) in [(MeshDamping::ContactOnly, false), (MeshDamping::Always, false), (MeshDamping::Always, true)] {
        let mut p = stage(vec![0.1, 2.2, 4.3], dynamic_mesh(damping));
        if rotation {
            // the carrier-rotation terms (isotropic supports), at a speed where they are large
            p.carrier_rotation = true;
            for c in [&mut p.sun, &mut p.ring, &mut p.carrier] {
                c.ky = c.kx;
            }
        }
        let mut r = stage_train(p, 200.0, 5.0);
        if rotation {
            r.speed_rpm = 5000.0;
        }
        let m = Train::new(r).unwrap();
        assert_eq!(m.mesh_count(), 6);
        let n = m.dim();
        assert_eq!(n, 2 * (2 + 18));
        let mut scale = vec![0.0; n];
        m.state_scale(&mut scale);
        for k in 0..3 {
            let x: Vec<f64> = (0..n).map(|i| 3.0 * scale[i] * ((i * 7 + k * 3) as f64 * 0.61).sin()).collect();
            let v: Vec<f64> = (0..n).map(|i| scale[i] * ((i * 5 + k) as f64 * 0.37).cos()).collect();
            let t = 0.0123 + k as f64 * 1.7e-3;
            // every mesh in each contact state, and mixed patterns
            let mut modes: Vec<u64> = [-1i8, 0, 1].iter().map(|&c| (0..6).fold(0, |s, j| s | signs_of_contact(j, c))).collect();
            modes.extend((0..8u64).map(|p| (0..6).fold(0, |s, j| s | signs_of_contact(j, ((p + j as u64 * 5) % 3) as i8 - 1))));
            for signs in modes {
                let mode = Mode { signs, phase: 0 };
                let mut j = vec![0.0; n];
                assert!(m.jvp(t, &x, mode, &v, &mut j));
                let e = scaled_rel(&j, &difference(&m, t, &x, mode, &v, 1e-4), &scale);
                worst = worst.max(e);
                // measured worst 1.0e-11 (round-off and O(h^2) of the difference)
                assert!(e < 1e-10, "{damping:?} rotation {rotation} signs {signs:b}: {e:e}");
            }
        }
    }
    eprintln!("stage jvp vs differences: worst {worst:e}");
}

/// `1/2 v' M v + 1/2 d' K d` of the deviation `d` from the static equilibrium
/// of an undamped train whose meshes have constant stiffness and no backlash
/// (the mesh force `k delta` in every mode, so the equations are linear and
/// the constant loads balance at the equilibrium).
fn energy(m: &Train, lin: &super::Linearization, x: &[f64], x0: &[f64]) -> f64 {
    let n = m.n;
    let d: Vec<f64> = (0..n).map(|i| x[i] - x0[i]).collect();
    let v = &x[n..];
    let mut e = 0.0;
    for r in 0..n {
        for c in 0..n {
            e += 0.5 * (lin.mass[r * n + c] * v[r] * v[c] + lin.stiffness[r * n + c] * d[r] * d[c]);
        }
    }
    e
}

#[test]
fn an_undamped_stage_with_constant_mesh_stiffness_keeps_its_energy() {
    let mut mesh = StageMesh::linear(4e8, ALPHA);
    mesh.em = 2e-6; // a constant transmission error shifts the equilibrium only
    let mut p = stage(vec![0.0, 2.0, 4.2], mesh);
    for c in [&mut p.sun, &mut p.ring, &mut p.carrier] {
        (c.cx, c.cy, c.ct) = (0.0, 0.0, 0.0);
    }
    (p.planet.cr, p.planet.ct) = (0.0, 0.0);
    let tr = Train::new(stage_train(p, 150.0, 0.0)).unwrap();
    let lin = tr.linearization();
    let x0 = tr.static_equilibrium().unwrap();
    let n = tr.n;
    let mut scale = vec![0.0; 2 * n];
    tr.state_scale(&mut scale);
    let mut x = x0.clone();
    for i in 0..2 * n {
        x[i] += 0.5 * scale[i] * ((i * 3) as f64 * 0.77).sin();
    }
    let e0 = energy(&tr, &lin, &x, &x0);
    let t1 = 30.0 * tr.mesh_period();
    let drift = |rtol: f64| {
        let mut y = x.clone();
        propagate(&tr, 0.0, &mut y, t1, &Solver::dop853(&tr, rtol), &mut NoObserver).unwrap();
        ((energy(&tr, &lin, &y, &x0) - e0) / e0).abs()
    };
    let (coarse, fine) = (drift(1e-10), drift(1e-12));
    eprintln!("undamped stage over 30 mesh periods: E0 = {e0:e} J, relative drift {coarse:e} (rtol 1e-10), {fine:e} (rtol 1e-12)");
    // measured 6.5e-8 and 5.3e-10: the drift is the integrator's, falling with its tolerance
    // (a force that is not the gradient of the potential would drift at any tolerance)
    assert!(fine < 3e-9, "{fine:e}");
    assert!(coarse > 30.0 * fine, "{coarse:e} vs {fine:e}");
}

#[test]
fn the_static_operating_point_is_the_linear_solve_and_shares_the_load() {
    let ratio = (ZS + ZR) as f64 / ZS as f64;
    let tq = 200.0;
    let rs = RP * ZS as f64 / ZP as f64;
    for (angles, equal) in [(vec![0.0, 120.0, 240.0], true), (vec![0.0, 110.0, 250.0], false)] {
        let angles: Vec<f64> = angles.iter().map(|a: &f64| a.to_radians()).collect();
        let mut mesh = StageMesh::linear(4e8, ALPHA);
        mesh.b = 1e-5;
        let tr = Train::new(stage_train(stage(angles, mesh), tq, 0.0)).unwrap();
        let x = tr.static_equilibrium().unwrap();
        let f = tr.static_mesh_forces().unwrap();
        // independent: K q = F + sum km b G with the reference (carrier) pinned, solved here by
        // the normal equations of the full K with the pin as an extra row
        let lin = tr.linearization();
        let n = tr.n;
        let mut rhs = vec![0.0; n];
        for t in &tr.elements.torques {
            rhs[t.th] += t.h.mean;
        }
        for j in 0..tr.mesh_count() {
            // the contact side each mesh's static force loads
            let (g, side) = (tr.mesh_row(j), f[j].signum());
            for i in 0..n {
                rhs[i] += tr.mesh_law(j).stiffness.km * side * tr.mesh_law(j).backlash * g[i];
            }
        }
        let res: f64 = (0..n).map(|r| ((0..n).map(|c| lin.stiffness[r * n + c] * x[c]).sum::<f64>() - rhs[r]).powi(2)).sum::<f64>().sqrt();
        let size: f64 = rhs.iter().map(|v| v * v).sum::<f64>().sqrt();
        eprintln!("planets {:?}: |K q - F| / |F| = {:e}, mesh forces {f:?}", tr.record.planetaries[0].angles, res / size);
        // measured 3.0e-16 and 2.6e-16
        assert!(res < 1e-13 * size, "{res:e}");
        assert_eq!(x[tr.ref_th], 0.0);
        // the sun's load torque tq / ratio carried by the sun-planet meshes (indices 0, 2, 4);
        // the sun is driven (it lags), so its meshes are loaded at delta < 0
        assert!(f.iter().all(|&v| v < 0.0), "{f:?}");
        let sun: Vec<f64> = (0..3).map(|k| -f[2 * k]).collect();
        let total = tq / ratio / rs;
        assert!((sun.iter().sum::<f64>() - total).abs() < 1e-9 * total, "{sun:?} vs {total}");
        let spread = sun.iter().map(|s| (s - total / 3.0).abs()).fold(0.0, f64::max) / (total / 3.0);
        if equal {
            // measured 1.4e-14
            assert!(spread < 1e-13, "{spread:e}");
        } else {
            // measured 0.12: the planets at 110 and 250 degrees carry more
            assert!(spread > 0.05, "{spread:e}");
        }
    }
}

/// Records every state event: time, switching function, its value at the restart state.
struct Events<'a>(&'a Train, Vec<(f64, usize, f64)>);

impl crate::integrate::Observer for Events<'_> {
    fn observe(&mut self, _t: f64, _x: &[f64]) {}
    fn on_event(&mut self, t: f64, x: &[f64], i: usize, _rising: bool) {
        let mut g = vec![0.0; self.0.n_switch()];
        self.0.switching(t, x, &mut g);
        self.1.push((t, i, g[i]));
    }
}

#[test]
fn a_lightly_loaded_stage_under_large_transmission_error_loses_contact_at_located_events() {
    let mut mesh = dynamic_mesh(MeshDamping::ContactOnly);
    (mesh.er, mesh.b, mesh.stiffness) = (3e-5, 1e-5, StiffnessShape::Constant);
    let tr = Train::new(stage_train(stage(vec![0.0, 2.1, 4.2], mesh), 5.0, 5.0)).unwrap();
    let mut x = tr.static_equilibrium().unwrap();
    let mut counter = crate::models::mesh::ContactCounter::new(6);
    let mut events = Events(&tr, Vec::new());
    let t1 = 40.0 * tr.mesh_period();
    propagate(&tr, 0.0, &mut x, t1, &Solver::dop853(&tr, 1e-9), &mut crate::integrate::Tee(&mut counter, &mut events)).unwrap();
    let worst = events.1.iter().map(|e| e.2.abs()).fold(0.0, f64::max);
    eprintln!("{} events, worst |g| at an event {worst:e} m, per mesh {:?}", events.1.len(), counter.meshes);
    // every mesh loses contact and regains it (the counters per mesh)
    for (j, m) in counter.meshes.iter().enumerate() {
        assert!(m.contact_losses > 5 && m.impacts > 5, "mesh {j}: {m:?}");
        assert!(m.contact_losses.abs_diff(m.impacts) <= 2, "mesh {j}: {m:?}");
    }
    // each event is located on its switching surface (measured worst 1.4e-18 m, b = 1e-5 m)
    assert!(worst < 1e-17, "{worst:e}");
    // and counted on its own mesh
    let total: u64 = counter.meshes.iter().map(|m| m.contact_losses + m.impacts).sum();
    assert_eq!(total as usize, events.1.len());
}

/// A deterministic pseudo-random number in [-1, 1).
fn noise(k: usize) -> f64 {
    let x = (k as f64 * 12.9898 + 78.233).sin() * 43758.5453;
    2.0 * (x - x.floor()) - 1.0
}

#[test]
fn the_fundamental_matrix_of_a_stage_with_transmission_error_matches_the_flow_across_contact_events() {
    // the lightly loaded stage under a large, time-varying transmission error (e_r = 3e-5 m against
    // b = 1e-5 m, plus the te_cos / te_sin harmonics): its meshes lose and regain contact, and at each
    // event the switching function delta - e(t) -+ b moves with e'(t) as well as with the state, so the
    // saltation's denominator n . f + dg/dt needs the -e' term. Reference: central differences of the flow.
    let mut mesh = dynamic_mesh(MeshDamping::ContactOnly);
    (mesh.er, mesh.b) = (3e-5, 1e-5);
    let tr = Train::new(stage_train(stage(vec![0.0, 2.1, 4.2], mesh), 5.0, 5.0)).unwrap();
    let n = tr.dim();
    let tm = tr.mesh_period();
    let mut x0 = tr.static_equilibrium().unwrap();
    let t0 = 20.0 * tm;
    propagate(&tr, 0.0, &mut x0, t0, &Solver::dop853(&tr, 1e-12), &mut NoObserver).unwrap();
    // one mesh period: the impacts make the flow strongly curved in the state (the differences' error
    // falls as h^2: 4.6e-3 state scales at h = 1e-4, 4.6e-5 at 1e-5), and over three periods (167
    // events) a step of 1e-4 already changes the sequence of events
    let dur = tm;
    let map = crate::analysis::periodic::flow_map(&tr, t0, &x0, dur, &[], &Solver::dop853(&tr, 1e-12)).unwrap();
    // contact is lost and regained on every mesh within the window
    let meshes: std::collections::BTreeSet<usize> = map.events.iter().map(|e| e.switch / 2).collect();
    let rising = map.events.iter().filter(|e| e.rising).count();
    eprintln!("{} events on meshes {meshes:?} ({rising} rising)", map.events.len());
    assert!(map.events.len() >= 30 && meshes.len() == 6 && rising > 0 && rising < map.events.len(), "{:?}", map.events.len());
    let mut scale = vec![0.0; n];
    tr.state_scale(&mut scale);
    let h = 1e-5;
    let (mut worst, mut size): (f64, f64) = (0.0, 0.0);
    for trial in 0..3 {
        let v: Vec<f64> = (0..n).map(|i| scale[i] * noise(trial * n + i)).collect();
        let run = |sign: f64| {
            let mut x: Vec<f64> = (0..n).map(|i| x0[i] + sign * h * v[i]).collect();
            propagate(&tr, t0, &mut x, t0 + dur, &Solver::dop853(&tr, 1e-12), &mut NoObserver).unwrap();
            x
        };
        let (xp, xm) = (run(1.0), run(-1.0));
        for i in 0..n {
            let fd = (xp[i] - xm[i]) / (2.0 * h);
            let tangent: f64 = (0..n).map(|j| map.phi[i * n + j] * v[j]).sum();
            worst = worst.max((tangent - fd).abs() / scale[i]);
            size = size.max(fd.abs() / scale[i]);
        }
    }
    eprintln!("stage fundamental matrix vs central differences: worst {worst:e} state scales, tangent vectors up to {size:e}");
    // measured 9.5e-5 state scales (the differences' O(h^2)), tangent vectors of up to 58 state scales;
    // without the -e' term of the switching function's rate the same comparison is off by 1.2e2
    assert!(worst < 3e-4, "{worst:e}");
}

/// The stage train with `held` at rest: input rotor -shaft- the driving member, the driven member
/// -shaft- output rotor (ring held: carrier in, sun out; sun held: carrier in, ring out; carrier
/// held, a star: sun in, ring out); the reference is the driving member.
fn held_train(mut p: PlanetarySpec, held: usize) -> TrainRecord {
    p.held = Some(held);
    for (k, c) in [&mut p.sun, &mut p.ring, &mut p.carrier].into_iter().enumerate() {
        c.kt = if k == held { 9.2e6 } else { 0.0 };
        c.ct = if k == held { 50.0 } else { 0.0 };
    }
    // body indices: 0 input, 1 output, then sun 2, ring 3, carrier 4
    let (drive, driven) = match held {
        1 => (4, 2),
        0 => (4, 3),
        _ => (2, 3),
    };
    let mut r = stage_train(p, 0.0, 5.0);
    r.shafts = vec![Shaft { body_a: 0, body_b: Some(drive), kt: 2e5, ct: 5.0, beam: None }, Shaft { body_a: driven, body_b: Some(1), kt: 3e4, ct: 5.0, beam: None }];
    r.reference_body = drive;
    r
}

#[test]
fn each_planets_mesh_phases_follow_from_the_tooth_passing_kinematics() {
    // first principles, not Parker & Lin's formula: in the carrier's frame a member (sun or ring)
    // turns at w_rel = w_member - w_carrier, and the mesh at planet n (at angle psi_n on the
    // carrier) sees the member's teeth pass exactly as the mesh at planet 0 does, psi_n / w_rel
    // later: k_n(t) = k_0(t - psi_n / w_rel), the same for the transmission error. The signed
    // speeds by Willis' relation, written out here per held member; the ring-planet meshes of
    // planet 0 are delayed by gamma_rs mesh periods against those of a stage with gamma_rs = 0.
    let (zs, zr) = (ZS as f64, ZR as f64);
    let angles = vec![0.0, 2.0, 4.4];
    let mut worst: f64 = 0.0;
    for held in [1usize, 0, 2] {
        let mut mesh = dynamic_mesh(MeshDamping::ContactOnly);
        mesh.stiffness = StiffnessShape::Harmonic { amplitude: 0.3 };
        let tr = Train::new(held_train(stage(angles.clone(), mesh.clone()), held)).unwrap();
        let mut p0 = stage(angles.clone(), mesh);
        p0.gamma_rs = 0.0;
        let tr0 = Train::new(held_train(p0, held)).unwrap();
        let w = tr.w_ref;
        // (w_sun, w_ring, w_carrier) in the stage's sense
        let (ws, wr, wc) = match held {
            1 => (w * (zs + zr) / zs, 0.0, w),
            0 => (0.0, w * (zs + zr) / zr, w),
            _ => (w, -w * zs / zr, 0.0),
        };
        let tm = tr.mesh_law(0).stiffness.tm;
        // the mesh frequency z_s |w_s - w_c| = z_r |w_r - w_c|
        assert!((tm * zs * (ws - wc).abs() / (2.0 * std::f64::consts::PI) - 1.0).abs() < 1e-14, "held {held}: {tm}");
        fn find<'a>(tr: &'a Train, kind: &str, n: usize) -> &'a super::elements::MeshLaw {
            let name = format!("planetary[0].{kind}[{n}]");
            tr.mesh_law(tr.mesh_labels.iter().position(|l| *l == name).unwrap())
        }
        for (kind, w_rel) in [("sun_planet", ws - wc), ("ring_planet", wr - wc)] {
            for n in 0..3 {
                let delay = (angles[n] - angles[0]) / w_rel;
                let (mn, m0) = (find(&tr, kind, n), find(&tr, kind, 0));
                for k in 0..7 {
                    let t = 0.013 + 0.37 * k as f64 * tm;
                    let ek = (mn.stiffness.value(t, 0) - m0.stiffness.value(t - delay, 0)).abs() / m0.stiffness.km;
                    let ee = (mn.ste.value(t) - m0.ste.value(t - delay)).abs() / 1e-5;
                    worst = worst.max(ek).max(ee);
                    // measured 8.1e-14 at most (round-off of the phases w_m t)
                    assert!(ek < 1e-11 && ee < 1e-11, "held {held} {kind}[{n}] t = {t}: {ek:e} {ee:e}");
                }
            }
        }
        // gamma_rs: planet 0's ring-planet mesh against the same stage without it
        let (r, r0) = (find(&tr, "ring_planet", 0), find(&tr0, "ring_planet", 0));
        let delay = 0.3 * tm;
        for k in 0..7 {
            let t = 0.013 + 0.37 * k as f64 * tm;
            let ek = (r.stiffness.value(t, 0) - r0.stiffness.value(t - delay, 0)).abs() / r0.stiffness.km;
            let ee = (r.ste.value(t) - r0.ste.value(t - delay)).abs() / 1e-5;
            assert!(ek < 1e-11 && ee < 1e-11, "held {held} gamma_rs t = {t}: {ek:e} {ee:e}");
        }
        // the planets' meshes are out of phase (the reference cannot pass by every mesh being alike)
        let (a, b) = (find(&tr, "ring_planet", 1), find(&tr, "ring_planet", 0));
        assert!((a.stiffness.value(0.013, 0) - b.stiffness.value(0.013, 0)).abs() > 1e-3 * b.stiffness.km);
    }
    eprintln!("mesh phases against the tooth-passing delays: worst {worst:e}");
}

#[test]
fn the_static_sun_rotation_of_a_stiffly_supported_stage_is_the_series_spring_of_its_meshes() {
    // physics, not the shared rows: with every support and planet bearing (nearly) rigid the carrier
    // (the reference, pinned) and the planet pins stay put, each planet only turns, and the sun's load
    // torque T_s = tq / ratio goes through N planets, each a sun-planet and a ring-planet mesh in
    // series (the planet's torque balance makes their forces equal, F = T_s / (N r_s)): the sun turns
    // by r_s th_s = F (1 / k_sp + 1 / k_rp) + 2 b (each mesh also closes its backlash) relative to the
    // carrier, whatever the pressure angle.
    let ratio = (ZS + ZR) as f64 / ZS as f64;
    let tq = 200.0;
    let rs = RP * ZS as f64 / ZP as f64;
    let rigid = 1e15;
    for (b, angles) in [(0.0, vec![0.0, 2.0944, 4.1888]), (1e-5, vec![0.1, 2.2, 4.3])] {
        let mut mesh = StageMesh::linear(4e8, ALPHA);
        mesh.b = b;
        let mut p = stage(angles, mesh);
        for c in [&mut p.sun, &mut p.ring, &mut p.carrier] {
            (c.kx, c.ky) = (rigid, rigid);
        }
        p.ring.kt = rigid * p.ring.radius * p.ring.radius;
        (p.planet.kr, p.planet.kt) = (rigid, rigid);
        let (ksp, krp) = (p.sun_planet.km, p.ring_planet.km);
        let tr = Train::new(stage_train(p, tq, 0.0)).unwrap();
        let x = tr.static_equilibrium().unwrap();
        let sun = tr.dof_names.iter().position(|d| d == "st_sun.th").unwrap();
        let carrier = tr.dof_names.iter().position(|d| d == "st_carrier.th").unwrap();
        let f = tq / ratio / (3.0 * rs);
        let want = (f * (1.0 / ksp + 1.0 / krp) + 2.0 * b) / rs;
        // the sun, driven, lags the carrier
        let got = -(x[sun] - x[carrier]);
        let e = (got / want - 1.0).abs();
        eprintln!("b = {b:e}: sun rotation {got:e} rad against {want:e} (series springs), relative {e:e}");
        // measured 1.4e-6 and 1.5e-7: the supports' compliance (k_mesh / k_support ~ 4e-7 each; both
        // fall tenfold with supports ten times stiffer)
        assert!(e < 5e-6, "{got:e} vs {want:e}");
    }
}

/// The stage of `stage()` with helical meshes of helix angle `beta` (deg, at both pitch
/// cylinders: the pressure angles are equal, so the base helix is one), the sun's hand `right`.
fn helical_stage(angles: Vec<f64>, mesh: StageMesh, beta: f64, right: bool) -> PlanetarySpec {
    let mut p = stage(angles, mesh);
    p.sun_planet.helix = Some(StageHelix { angle_deg: beta, right });
    p.ring_planet.helix = Some(StageHelix { angle_deg: beta, right: !right });
    p
}

/// `cos(beta_b)`, `sin(beta_b)` of the helix angle `beta` (deg) at the stage's pressure angle,
/// written out here: `tan(beta_b) = tan(beta) cos(alpha_t)`.
fn base_helix(beta: f64) -> (f64, f64) {
    let bb = (beta.to_radians().tan() * ALPHA.to_radians().cos()).atan();
    (bb.cos(), bb.sin())
}

/// A planar helical stage is its transverse projection: the spur stage whose meshes have the
/// projected stiffness and damping `km cos^2(beta_b)`, `cm cos^2(beta_b)` has the same linear
/// parts and frequencies (to round-off), and the same static operating point.
#[test]
fn a_planar_helical_stage_is_the_spur_stage_of_its_projected_stiffness() {
    let beta = 25.0;
    let (cb, _) = base_helix(beta);
    let angles = vec![0.2, 2.3, 4.4];
    let mut mesh = StageMesh::linear(4e8, ALPHA);
    mesh.cm = 700.0;
    let helical = Train::new(stage_train(helical_stage(angles.clone(), mesh.clone(), beta, true), 200.0, 5.0)).unwrap();
    let mut spur = stage(angles, mesh);
    for m in [&mut spur.sun_planet, &mut spur.ring_planet] {
        m.km *= cb * cb;
        m.cm *= cb * cb;
    }
    let spur = Train::new(stage_train(spur, 200.0, 5.0)).unwrap();
    let (lh, ls) = (helical.linearization(), spur.linearization());
    let n = helical.n;
    let rel = |a: &[f64], b: &[f64]| {
        let size = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        a.iter().zip(b).fold(0.0f64, |s, (x, y)| s.max((x - y).abs())) / size
    };
    let (dk, dc) = (rel(&lh.stiffness, &ls.stiffness), rel(&lh.damping, &ls.damping));
    let (wh, _) = generalized_eigen(&lh.stiffness, &lh.mass, n).unwrap();
    let (ws, _) = generalized_eigen(&ls.stiffness, &ls.mass, n).unwrap();
    // the rigid rotation (0) aside: relative to the highest, and each to its own
    let top = ws[n - 1].sqrt();
    let df = (1..n).map(|i| (wh[i].sqrt() - ws[i].sqrt()).abs() / ws[i].sqrt()).fold(0.0, f64::max);
    let (xh, xs) = (helical.static_equilibrium().unwrap(), spur.static_equilibrium().unwrap());
    let dx = rel(&xh, &xs);
    eprintln!("planar helical stage vs spur of km cos^2: K {dk:e}, C {dc:e}, frequencies {df:e} (highest {:.6} Hz), statics {dx:e}", top / (2.0 * std::f64::consts::PI));
    // measured: K 1.6e-16, C 1.8e-16, frequencies 2.8e-15, statics 4.1e-15
    assert!(dk < 1e-15 && dc < 1e-15, "{dk:e} {dc:e}");
    assert!(df < 2e-14, "{df:e}");
    assert!(dx < 3e-14, "{dx:e}");
    // the spur stage at the unprojected km is not it (the test can fail)
    assert!(rel(&lh.stiffness, &Train::new(stage_train(stage(vec![0.2, 2.3, 4.4], StageMesh::linear(4e8, ALPHA)), 200.0, 5.0)).unwrap().linearization().stiffness) > 1e-2);
}

/// The static axial forces of a planar helical stage: each mesh's axial force (observable
/// `axial_force`, on its sun or ring along +z) is `tan(beta_b)` of its transverse force, the
/// sun's summed over the planets `(T_s / r_s) tan(beta_b)` of the sun's torque, the ring's
/// `(T_r / r_r) tan(beta_b)` the other way, and on each planet the two cancel (a couple).
#[test]
fn a_planar_helical_stage_reports_its_static_axial_forces() {
    let beta = 18.0;
    let (cb, sb) = base_helix(beta);
    let (tq, ratio) = (200.0, (ZS + ZR) as f64 / ZS as f64);
    let (rs, rr) = (RP * ZS as f64 / ZP as f64, RP * ZR as f64 / ZP as f64);
    for right in [true, false] {
        let tr = Train::new(stage_train(helical_stage(vec![0.0, 2.1, 4.0], StageMesh::linear(4e8, ALPHA), beta, right), tq, 0.0)).unwrap();
        let x = tr.static_equilibrium().unwrap();
        let f = tr.static_mesh_forces().unwrap();
        let mut obs = vec![0.0; tr.observables.len()];
        tr.observe(0.0, &[x.clone(), vec![0.0; tr.n]].concat(), &mut obs);
        let at = |name: &str| obs[tr.observables.iter().position(|(q, _)| q == name).unwrap_or_else(|| panic!("no {name}"))];
        let (mut sun, mut ring, mut planet) = (0.0, 0.0, 0.0f64);
        for k in 0..3 {
            let (a_s, a_r) = (at(&format!("axial_force[planetary[0].sun_planet[{k}]]")), at(&format!("axial_force[planetary[0].ring_planet[{k}]]")));
            // the observed normal force is the static one (constant stiffness)
            assert!((at(&format!("mesh_force[planetary[0].sun_planet[{k}]]")) - f[2 * k]).abs() < 1e-12 * f[2 * k].abs());
            // each: tan(beta_b) of the transverse force F cos(beta_b)
            assert!((a_s.abs() - f[2 * k].abs() * cb * sb / cb).abs() < 1e-13 * a_s.abs());
            sun += a_s;
            ring += a_r;
            planet = planet.max((a_s + a_r).abs() / a_s.abs());
        }
        // the sun carries tq / ratio, the ring tq (1 - 1 / ratio) (both held against the carrier's tq)
        let (want_s, want_r) = (tq / ratio / rs * sb / cb, tq * (1.0 - 1.0 / ratio) / rr * sb / cb);
        let (es, er) = ((sun.abs() - want_s).abs() / want_s, (ring.abs() - want_r).abs() / want_r);
        eprintln!("right {right}: axial sun {sun:.12e} N vs {want_s:.12e} ({es:e}), ring {ring:.12e} vs {want_r:.12e} ({er:e}), planets' balance {planet:e}");
        // measured: sun, ring and the planets' balance within 1.5e-15
        assert!(es < 1e-14 && er < 1e-14, "{sun} vs {want_s}, {ring} vs {want_r}");
        assert!(sun * ring < 0.0, "the ring's axial force opposes the sun's");
        assert!(planet < 1e-14, "{planet:e}");
        // the hand turns the sense: a right-hand sun, driven (its meshes loaded at delta < 0), is
        // pushed along -z, as a right-hand gear a of a [[mesh]] at a negative mesh force
        assert_eq!(sun < 0.0, right, "{sun}");
    }
}

/// beta = 0 through the helical equations is the spur stage bit for bit: a whole run with
/// contact loss and time-varying stiffness, end states `==`.
#[test]
fn a_stage_of_zero_helix_angle_is_the_spur_stage_bit_for_bit() {
    let end = |helix: bool| {
        let mut mesh = dynamic_mesh(MeshDamping::ContactOnly);
        mesh.er = 2e-5;
        let p = if helix { helical_stage(vec![0.1, 2.2, 4.3], mesh, 0.0, true) } else { stage(vec![0.1, 2.2, 4.3], mesh) };
        let mut p = p;
        p.pin_errors = vec![[1e-6, -2e-6], [0.0; 2], [3e-6, 0.0]];
        let tr = Train::new(stage_train(p, 20.0, 5.0)).unwrap();
        let mut x = tr.static_equilibrium().unwrap();
        let t1 = 10.0 * tr.mesh_period();
        propagate(&tr, 0.0, &mut x, t1, &Solver::dop853(&tr, 1e-8), &mut NoObserver).unwrap();
        x
    };
    let (a, b) = (end(true), end(false));
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert!(a.iter().any(|v| *v != 0.0));
}

/// The helical stage of `helical_stage()` made spatial: each central member on axial
/// `kz = 2e8` N/m and tilting `krx = 3e5`, `kry = 3.6e5` N m/rad supports (damped), the planets
/// on their pins axially `1.5e8` N/m and in tilt `2e5` N m/rad.
fn spatial_stage(angles: Vec<f64>, mesh: StageMesh, beta: f64, right: bool) -> PlanetarySpec {
    let mut p = helical_stage(angles, mesh, beta, right);
    let a = |id: f64| AxialSupport { kz: 2e8, krx: 3e5, kry: 3.6e5, cz: 200.0, crx: 5.0, cry: 6.0, id };
    p.spatial = Some(StageSpatial { sun: a(1.2e-4), ring: a(1.4e-2), carrier: a(1.5e-2), planet: PlanetAxial { kz: 1.5e8, ktilt: 2e5, cz: 150.0, ctilt: 4.0, id: 4.2e-4 } });
    p
}

/// Each element's deflections of a spatial stage written with vectors, independently of the
/// stage's rows: a member's displacement at the point `r` from its centre is `u + theta x r`
/// (`u` its translation, `theta` its rotation vector: a central member's `(rx, ry, th)`, a
/// planet's `tilt_r e_r + tilt_t e_t + th e_z`); a mesh's deflection is `N . (U_a(P) - U_b(P))`
/// at the pitch point `P` with `N = (cos(beta_b) d, n_z)`, `n_z = -s sin(beta_b)` for member a
/// of hand `s` (+1 right) pushing along `+d`; a planet bearing's the pin's `U_c(r_c e_r) - u_n`
/// along `e_r`, `e_t`, `e_z` and `(theta_c - theta_n)` along `e_r`, `e_t`.
fn vector_deflections(p: &PlanetarySpec, q: &[f64]) -> Vec<(String, Vec<f64>)> {
    type V = [f64; 3];
    let cross = |a: V, b: V| -> V { [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]] };
    let dot = |a: V, b: V| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let add = |a: V, b: V| -> V { [a[0] + b[0], a[1] + b[1], a[2] + b[2]] };
    let sub = |a: V, b: V| -> V { [a[0] - b[0], a[1] - b[1], a[2] - b[2]] };
    let scale = |a: V, s: f64| -> V { [a[0] * s, a[1] * s, a[2] * s] };
    let nb = p.angles.len();
    let base = 3 * (3 + nb);
    // central member k: translation, rotation
    let central = |k: usize| -> (V, V) { ([q[3 * k], q[3 * k + 1], q[base + 3 * k]], [q[base + 3 * k + 1], q[base + 3 * k + 2], p.sense(k) * q[3 * k + 2]]) };
    let planet = |n: usize| -> (V, V) {
        let (s, c) = p.angles[n].sin_cos();
        let (er, et) = ([c, s, 0.0], [-s, c, 0.0]);
        let (o, z) = (9 + 3 * n, base + 9 + 3 * n);
        (add(add(scale(er, q[o]), scale(et, q[o + 1])), [0.0, 0.0, q[z]]), add(add(scale(er, q[z + 1]), scale(et, q[z + 2])), [0.0, 0.0, q[o + 2]]))
    };
    let at = |(u, th): (V, V), r: V| add(u, cross(th, r));
    let mut out = Vec::new();
    for k in 0..3 {
        let (u, th) = central(k);
        out.push((format!("planetary[0].{}_support", super::planetary::MEMBERS[k]), vec![u[0], u[1], th[2] * p.sense(k), u[2], th[0], th[1]]));
    }
    let rc = p.carrier.radius;
    for n in 0..nb {
        let (s, c) = p.angles[n].sin_cos();
        let (er, et, ez) = ([c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]);
        for (k, mesh, name) in [(0usize, &p.sun_planet, "sun_planet"), (1, &p.ring_planet, "ring_planet")] {
            let al = mesh.pressure_angle_deg.to_radians();
            let ph = if k == 0 { p.angles[n] - al } else { p.angles[n] + al };
            let d = [-ph.sin(), ph.cos(), 0.0];
            let h = mesh.helix.unwrap();
            let bb = (h.angle_deg.to_radians().tan() * al.cos()).atan();
            let hand = if h.right { 1.0 } else { -1.0 };
            let nn = add(scale(d, bb.cos()), scale(ez, -hand * bb.sin()));
            let pitch = scale(er, p.central(k).radius / al.cos());
            let delta = dot(nn, sub(at(central(k), pitch), at(planet(n), sub(pitch, scale(er, rc)))));
            out.push((format!("planetary[0].{name}[{n}]"), vec![delta]));
        }
        let (uc, thc) = central(2);
        let pin = at((uc, thc), scale(er, rc));
        let (un, thn) = planet(n);
        let (du, dth) = (sub(pin, un), sub(thc, thn));
        out.push((format!("planetary[0].planet_bearing[{n}]"), vec![dot(du, er), dot(du, et), dot(du, ez), dot(dth, er), dot(dth, et)]));
    }
    out
}

/// A spatial stage's rows are the vector model's: every element's deflections at a random
/// state (its gradient rows in every direction at once), both hands and a star stage.
#[test]
fn a_spatial_stages_rows_are_its_vector_model() {
    let mut worst: f64 = 0.0;
    for (right, star) in [(true, false), (false, false), (true, true)] {
        let mut p = spatial_stage(vec![0.3, 2.1, 4.4], StageMesh::linear(4e8, ALPHA), 22.0, right);
        if star {
            p.ring.kt = 0.0;
            p.carrier.kt = 1e6;
        }
        p.validate(0).unwrap();
        assert_eq!(p.dofs(), 36);
        let q: Vec<f64> = (0..p.dofs()).map(|i| ((i * 13 + 5) as f64 * 0.71).sin() * if i % 3 == 2 { 1e-3 } else { 1e-5 }).collect();
        let want = vector_deflections(&p, &q);
        let size = want.iter().flat_map(|(_, v)| v.iter()).fold(0.0f64, |s, v| s.max(v.abs()));
        for el in super::planetary::stage_elements(&p, 0) {
            let got: Vec<f64> = el.rows.iter().map(|(_, _, g)| g.iter().zip(&q).map(|(a, b)| a * b).sum()).collect();
            let w = &want.iter().find(|(name, _)| *name == el.name).unwrap_or_else(|| panic!("{}", el.name)).1;
            assert_eq!(got.len(), w.len(), "{}", el.name);
            for (a, b) in got.iter().zip(w) {
                worst = worst.max((a - b).abs() / size);
            }
        }
    }
    eprintln!("spatial stage rows vs the vector model: worst {worst:e} of the largest deflection");
    // measured 2.4e-16
    assert!(worst < 1e-15, "{worst:e}");
}

/// The spatial stage's linear parts against the vector model's `M`, `K` built here (`K = sum k
/// G G^T` over the rows read off `vector_deflections` by unit states): the same matrices and
/// frequencies; the planar stage's frequencies at beta = 0 among the spatial stage's (its axial
/// and tilting DOFs decoupled).
#[test]
fn a_spatial_stages_modes_are_the_vector_models() {
    let p = spatial_stage(vec![0.0, 2.1, 4.2], StageMesh::linear(4e8, ALPHA), 20.0, true);
    let tr = Train::new(stage_train(p.clone(), 200.0, 0.0)).unwrap();
    let lin = tr.linearization();
    let n = tr.n;
    // the stage's DOFs follow the two rotors'; K by hand: shafts, then the vector model's rows
    let o = 2;
    let mut k = vec![0.0; n * n];
    let mut add = |g: &[f64], kv: f64| {
        for r in 0..n {
            for c in 0..n {
                k[r * n + c] += kv * g[r] * g[c];
            }
        }
    };
    // the shafts: input (0) - carrier th, sun th - output (1)
    for (a, b, kt) in [(0usize, o + 8, 2e5), (o + 2, 1, 3e4)] {
        let mut g = vec![0.0; n];
        (g[a], g[b]) = (1.0, -1.0);
        add(&g, kt);
    }
    let dim = p.dofs();
    let stiff = |name: &str, i: usize| -> f64 {
        let sp = p.spatial.as_ref().unwrap();
        if name.ends_with("_support") {
            let k = ["sun", "ring", "carrier"].iter().position(|m| name.contains(&format!(".{m}_"))).unwrap();
            let (c, a) = (p.central(k), sp.central(k));
            [c.kx, c.ky, c.kt, a.kz, a.krx, a.kry][i]
        } else if name.contains("planet_bearing") {
            [p.planet.kr, p.planet.kt, sp.planet.kz, sp.planet.ktilt, sp.planet.ktilt][i]
        } else if name.contains("sun_planet") {
            p.sun_planet.km
        } else {
            p.ring_planet.km
        }
    };
    let names: Vec<(String, usize)> = vector_deflections(&p, &vec![0.0; dim]).into_iter().map(|(nm, v)| (nm, v.len())).collect();
    for (name, len) in &names {
        for i in 0..*len {
            let mut g = vec![0.0; n];
            for j in 0..dim {
                let mut e = vec![0.0; dim];
                e[j] = 1.0;
                g[o + j] = vector_deflections(&p, &e).into_iter().find(|(nm, _)| nm == name).unwrap().1[i];
            }
            add(&g, stiff(name, i));
        }
    }
    let size = k.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let dk = k.iter().zip(&lin.stiffness).fold(0.0f64, |s, (a, b)| s.max((a - b).abs())) / size;
    let mut mass = vec![0.0; n * n];
    let diag: Vec<f64> = [vec![0.3, 0.02], super::planetary::stage_mass(&p)].concat();
    for i in 0..n {
        mass[i * n + i] = diag[i];
    }
    assert_eq!(mass, lin.mass);
    let (w1, _) = generalized_eigen(&k, &mass, n).unwrap();
    let (w2, _) = generalized_eigen(&lin.stiffness, &lin.mass, n).unwrap();
    let df = (1..n).map(|i| (w1[i].sqrt() - w2[i].sqrt()).abs() / w2[i].sqrt()).fold(0.0, f64::max);
    // beta = 0: the planar stage's frequencies are among the spatial one's
    let mut flat = spatial_stage(vec![0.0, 2.1, 4.2], StageMesh::linear(4e8, ALPHA), 0.0, true);
    let lf = Train::new(stage_train(flat.clone(), 200.0, 0.0)).unwrap().linearization();
    flat.spatial = None;
    let tp = Train::new(stage_train(flat, 200.0, 0.0)).unwrap();
    let lp = tp.linearization();
    let (wf, _) = generalized_eigen(&lf.stiffness, &lf.mass, n).unwrap();
    let (wp, _) = generalized_eigen(&lp.stiffness, &lp.mass, tp.n).unwrap();
    let dp = (1..tp.n).map(|i| wf.iter().map(|w| (w.max(0.0).sqrt() - wp[i].sqrt()).abs() / wp[i].sqrt()).fold(f64::MAX, f64::min)).fold(0.0, f64::max);
    // and the helix couples them: the helical stage's frequencies are not the planar ones
    let moved = (1..tp.n).map(|i| w2.iter().map(|w| (w.max(0.0).sqrt() - wp[i].sqrt()).abs() / wp[i].sqrt()).fold(f64::MAX, f64::min)).fold(0.0, f64::max);
    eprintln!("spatial stage vs the vector model: K {dk:e}, frequencies {df:e}; beta = 0 planar frequencies among the spatial {dp:e}; beta = 20 deg moves them by up to {moved:e}");
    // measured: K 7.6e-17, frequencies 2.0e-15, planar among spatial 0 (the same blocks), the
    // helix moving them by up to 0.13
    assert!(dk < 1e-15, "{dk:e}");
    assert!(df < 2e-14, "{df:e}");
    assert!(dp < 1e-14, "{dp:e}");
    assert!(moved > 1e-2, "{moved:e}");
}

/// A spatial helical stage with backlash, time-varying stiffness and transmission error: the
/// Jacobian-vector product against directional differences of the right-hand side in every
/// contact mode, and the full Jacobian against the product on each unit direction.
#[test]
fn a_spatial_stages_product_and_jacobian_match_differences() {
    let p = spatial_stage(vec![0.1, 2.2, 4.3], dynamic_mesh(MeshDamping::Always), 20.0, false);
    let m = Train::new(stage_train(p, 200.0, 5.0)).unwrap();
    let n = m.dim();
    assert_eq!(n, 2 * (2 + 36));
    let mut scale = vec![0.0; n];
    m.state_scale(&mut scale);
    let (mut worst, mut worst_jac): (f64, f64) = (0.0, 0.0);
    for k in 0..2 {
        let x: Vec<f64> = (0..n).map(|i| 3.0 * scale[i] * ((i * 7 + k * 3) as f64 * 0.61).sin()).collect();
        let v: Vec<f64> = (0..n).map(|i| scale[i] * ((i * 5 + k) as f64 * 0.37).cos()).collect();
        let t = 0.0123 + k as f64 * 1.7e-3;
        let mut modes: Vec<u64> = [-1i8, 0, 1].iter().map(|&c| (0..6).fold(0, |s, j| s | signs_of_contact(j, c))).collect();
        modes.extend((0..3u64).map(|p| (0..6).fold(0, |s, j| s | signs_of_contact(j, ((p + j as u64 * 5) % 3) as i8 - 1))));
        for signs in modes {
            let mode = Mode { signs, phase: 0 };
            let mut j = vec![0.0; n];
            assert!(m.jvp(t, &x, mode, &v, &mut j));
            worst = worst.max(scaled_rel(&j, &difference(&m, t, &x, mode, &v, 1e-4), &scale));
        }
        let mode = Mode { signs: (0..6).fold(0, |s, j| s | signs_of_contact(j, (j as i8 % 3) - 1)), phase: 0 };
        let jac = m.jacobian(t, &x, mode);
        for c in 0..n {
            let mut e = vec![0.0; n];
            e[c] = 1.0;
            let mut col = vec![0.0; n];
            assert!(m.jvp(t, &x, mode, &e, &mut col));
            let size = col.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1e-300);
            for r in 0..n {
                worst_jac = worst_jac.max((jac[r * n + c] - col[r]).abs() / size);
            }
        }
    }
    eprintln!("spatial stage: jvp vs differences {worst:e}, Jacobian vs jvp {worst_jac:e}");
    // measured: 4.2e-12 (round-off and O(h^2) of the difference), 3.4e-16
    assert!(worst < 3e-11, "{worst:e}");
    assert!(worst_jac < 1e-14, "{worst_jac:e}");
}

/// The static point of a spatial helical stage: each central member's axial support reaction
/// `kz z` balances its meshes' axial forces, the sun's `(T_s / r_s) tan(beta_b)`, the ring's
/// opposite, the carrier's none (each planet's two axial forces cancel); each planet's tilting
/// bearing carries the couple of its two axial forces, `(R_ps + R_pr) F_a` about `e_t`, and its
/// axial bearing nothing; forces and moments written with vectors from the static mesh forces.
#[test]
fn a_spatial_stages_static_axial_forces_balance_its_supports() {
    let beta = 20.0;
    let (cb, sb) = base_helix(beta);
    let (tq, ratio) = (200.0, (ZS + ZR) as f64 / ZS as f64);
    let rs = RP * ZS as f64 / ZP as f64;
    let p = spatial_stage(vec![0.0, 2.1, 4.0], StageMesh::linear(4e8, ALPHA), beta, true);
    let tr = Train::new(stage_train(p.clone(), tq, 0.0)).unwrap();
    let x = tr.static_equilibrium().unwrap();
    let f = tr.static_mesh_forces().unwrap();
    let sp = p.spatial.as_ref().unwrap();
    let base = 2 + p.planar_dofs();
    let z = |m: usize| x[base + 3 * m];
    // the axial forces on the sun and the ring from the normal forces: -F n_z, n_z = -+sin(beta_b)
    let (mut sun, mut ring) = (0.0, 0.0);
    let (mut couple, mut pin): (f64, f64) = (0.0, 0.0);
    let cos_a = ALPHA.to_radians().cos();
    let (rps, rpr) = (RP / cos_a, RP / cos_a);
    for n in 0..3 {
        let (fs, fr) = (f[2 * n], f[2 * n + 1]);
        sun += fs * sb;
        ring -= fr * sb;
        // on the planet: +F n_z from each mesh, at -R_ps e_r (sun) and +R_pr e_r (ring); its moment
        // about e_t: (r x F_z e_z) . e_t = -r_x-component... r = s e_r: (s e_r x f e_z) . e_t = -s f
        let (on_s, on_r) = (-fs * sb, fr * sb);
        let moment_t = -(-rps) * on_s - rpr * on_r;
        // the bearing's reaction: ktilt (theta_c . e_t - tilt_t) on the planet balances it
        let psi = p.angles[n];
        let thc_t = -x[base + 7] * psi.sin() + x[base + 8] * psi.cos();
        let reaction = sp.planet.ktilt * (thc_t - x[base + 9 + 3 * n + 2]);
        couple = couple.max((reaction + moment_t).abs() / moment_t.abs());
        // the axial bearing: the planet's two axial forces cancel, so its pin carries none
        let uc = x[base + 6] + p.carrier.radius * (x[base + 7] * psi.sin() - x[base + 8] * psi.cos());
        pin = pin.max((sp.planet.kz * (uc - z(3 + n))).abs() / on_s.abs());
        assert!(moment_t.abs() > 1.0, "{moment_t}");
    }
    let want = tq / ratio / rs * sb / cb;
    let (es, er) = ((sp.sun.kz * z(0) - sun).abs() / want, (sp.ring.kz * z(1) - ring).abs() / want);
    let (ec, total) = ((sp.carrier.kz * z(2)).abs() / want, (sun.abs() - want).abs() / want);
    eprintln!("spatial statics: sun kz z {:.9e} N vs {sun:.9e} ({es:e}), ring ({er:e}), carrier {ec:e}, sun total vs (T_s / r_s) tan {total:e}, planets' couples {couple:e}, pins {pin:e}", sp.sun.kz * z(0));
    // measured: 8.3e-17 .. 5.9e-15
    for e in [es, er, ec, total, couple, pin] {
        assert!(e < 2e-14, "{e:e}");
    }
    // a right-hand driven sun (its meshes at F < 0) is pushed along -z, its support reacting
    assert!(sun < 0.0 && z(0) < 0.0 && z(1) > 0.0);
}

/// A spatial stage's refusals name the field: a central member or a planet free axially or in
/// tilt, carrier rotation.
#[test]
fn a_spatial_stages_supports_are_checked() {
    let good = spatial_stage(vec![0.0, 2.1, 4.2], StageMesh::linear(4e8, ALPHA), 20.0, true);
    good.validate(0).unwrap();
    let refused = |edit: &dyn Fn(&mut PlanetarySpec)| {
        let mut p = good.clone();
        edit(&mut p);
        p.validate(0).unwrap_err().to_string()
    };
    let e = refused(&|p| p.spatial.as_mut().unwrap().ring.kry = 0.0);
    assert!(e.contains("planetary[0].ring.kry") && e.contains("allowed > 0 in a spatial stage"), "{e}");
    let e = refused(&|p| p.spatial.as_mut().unwrap().planet.kz = 0.0);
    assert!(e.contains("planetary[0].planet.kz"), "{e}");
    let e = refused(&|p| p.spatial.as_mut().unwrap().sun.id = 0.0);
    assert!(e.contains("planetary[0].sun.Id"), "{e}");
    let e = refused(&|p| {
        p.carrier_rotation = true;
        for c in [&mut p.sun, &mut p.ring, &mut p.carrier] {
            c.ky = c.kx;
        }
    });
    assert!(e.contains("planetary[0].carrier_rotation"), "{e}");
}

/// The energy balance of an undamped spatial helical stage with backlash and harmonic mesh
/// stiffness, started off its static point so that its meshes lose contact: the change of
/// `1/2 v' M v` plus the springs' and the meshes' in contact `1/2 k (delta -+ b)^2` equals the
/// torques' work on the rotations and the stiffness's parametric work `1/2 k'(t) (delta -+ b)^2`,
/// both integrated along as extra states, to the integrator's tolerance.
#[test]
fn an_undamped_spatial_helical_stage_keeps_its_energy_balance_through_contact_loss() {
    use super::test_records::{add_mesh_energy, parametric_power};
    use super::work_tests::PlusWork;
    let mut mesh = dynamic_mesh(MeshDamping::ContactOnly);
    (mesh.cm, mesh.er, mesh.te_cos, mesh.te_sin) = (0.0, 0.0, Vec::new(), Vec::new());
    let mut p = spatial_stage(vec![0.1, 2.2, 4.3], mesh, 20.0, true);
    for c in [&mut p.sun, &mut p.ring, &mut p.carrier] {
        (c.cx, c.cy, c.ct) = (0.0, 0.0, 0.0);
    }
    (p.planet.cr, p.planet.ct) = (0.0, 0.0);
    let sp = p.spatial.as_mut().unwrap();
    for a in [&mut sp.sun, &mut sp.ring, &mut sp.carrier] {
        (a.cz, a.crx, a.cry) = (0.0, 0.0, 0.0);
    }
    (sp.planet.cz, sp.planet.ctilt) = (0.0, 0.0);
    let tr = Train::new(stage_train(p, 20.0, 0.0)).unwrap();
    let n = tr.n;
    let lin = tr.linearization();
    let energy = |t: f64, x: &[f64]| {
        let (q, v) = (&x[..n], &x[n..2 * n]);
        let mut e: f64 = (0..n).map(|i| 0.5 * lin.mass[i * n + i] * v[i] * v[i]).sum();
        for s in &tr.elements.springs {
            let d = s.row.dot(crate::train::elements::Vals::new(q, n));
            e += 0.5 * s.k * d * d;
        }
        for s in &tr.elements.shafts {
            let d = q[s.ia] - s.ib.map_or(0.0, |b| q[b]);
            e += 0.5 * s.kt * d * d;
        }
        add_mesh_energy(&tr, t, x, &mut e);
        e
    };
    let torque_power = |t: f64, x: &[f64]| -> f64 {
        tr.elements.torques.iter().zip(&tr.record.torques).map(|(tq, spec)| tq.h.value(t) * x[n + tr.elements.bodies[spec.body].th]).sum()
    };
    let w = PlusWork(&tr, |t: f64, x: &[f64], mode: Mode| [torque_power(t, x), parametric_power(&tr, t, x, mode)], 1e-3);
    let mut x0 = tr.static_equilibrium().unwrap();
    let mut scale = vec![0.0; 2 * n];
    tr.state_scale(&mut scale);
    for i in 0..2 * n {
        x0[i] += 0.3 * scale[i] * ((i * 3) as f64 * 0.77).sin();
    }
    let e0 = energy(0.0, &x0);
    let t1 = 15.0 * tr.mesh_period();
    let run = |rtol: f64| {
        let mut x = x0.clone();
        x.extend([0.0; 2]);
        let mut counter = crate::models::mesh::ContactCounter::new(6);
        propagate(&w, 0.0, &mut x, t1, &Solver::dop853(&w, rtol), &mut crate::integrate::Tee(&mut counter, NoObserver)).unwrap();
        let de = energy(t1, &x[..2 * n]) - e0;
        let (w_in, w_k) = (x[2 * n], x[2 * n + 1]);
        let size = w_in.abs() + w_k.abs() + de.abs();
        eprintln!("spatial helical stage energy (rtol {rtol:e}): dE {de:.6e} J, W_in {w_in:.6e}, W_k {w_k:.6e}, residual {:.2e} of the terms, contact losses {}", (de - w_in - w_k).abs() / size, counter.total().contact_losses);
        ((de - w_in - w_k).abs() / size, counter.total().contact_losses)
    };
    let ((coarse, _), (fine, losses)) = (run(1e-9), run(1e-12));
    // measured: 1.6e-7 at rtol 1e-9, 2.4e-10 at 1e-12 (690x), 449 contact losses: the residual is
    // the integrator's, falling with its tolerance (forces not the gradient of the stored energy
    // would leave a residual at any tolerance)
    assert!(losses > 0, "no contact loss");
    assert!(fine < 1e-9 && coarse > 100.0 * fine, "{coarse:e} {fine:e}");
}

#[test]
fn observables_read_the_mode_as_mode_at_does_from_their_one_evaluation() {
    // `observe` takes the mode from the same evaluation as its values; against mode_at's mode
    // and an evaluation of its own (the definition before), bit for bit, along a run that loses
    // and regains contact: the seed as a train and a stage with backlash
    let mut p = crate::models::Gear8Params::zhou2015();
    p.er = 1.2e-4;
    let mut mesh = dynamic_mesh(MeshDamping::ContactOnly);
    (mesh.er, mesh.b, mesh.stiffness) = (3e-5, 1e-5, StiffnessShape::Constant);
    let trains = [Train::new(super::tests::seed_record(&p)).unwrap(), Train::new(stage_train(stage(vec![0.0, 2.1, 4.2], mesh), 5.0, 5.0)).unwrap()];
    for tr in &trains {
        let (n, k) = (tr.dim(), tr.observable_names().len());
        let mut x = tr.static_equilibrium().unwrap();
        let (mut modes, mut t) = (std::collections::BTreeSet::new(), 0.0);
        for _ in 0..60 {
            let t1 = t + 0.37 * tr.mesh_period();
            propagate(tr, t, &mut x, t1, &Solver::dop853(tr, 1e-9), &mut crate::integrate::NoObserver).unwrap();
            t = t1;
            let mut got = vec![0.0; k];
            tr.observe(t, &x, &mut got);
            let mode = tr.mode_at(t, &x);
            modes.insert(mode.signs);
            let mut want = vec![0.0; k];
            tr.observe_in(t, &x, mode, &mut want);
            assert_eq!(got, want, "t = {t}");
        }
        assert!(modes.len() > 1, "{n} states: the run changes contact: {modes:?}");
    }
}
