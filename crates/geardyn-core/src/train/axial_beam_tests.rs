//! Beam shafts with their axial DOFs (`axial = true`, docs/model.md, "Beam shafts"): the
//! axial modes of a rod fixed at one end against the closed form with the consistent
//! element's order 2, the support's 1/k; the exact decoupling of `z` from bending and
//! torsion; a helical pair at the nodes of two short shafts against the lumped spatial
//! pair as the shafts stiffen; the static axial force through the rod to the axial
//! bearing; the Jacobian; the energy balance; the refusals.

use super::elements::beam::reduction::generalized_eigen;
use super::record::*;
use super::support_record::LinearCoefficients;
use super::test_records::{energy_balance, harmonic_mesh, jacobian_errors, node, record, refused_field};
use super::Train;
use crate::model::Model;
use crate::rotor::{BeamOptions, Material, Section};
use std::f64::consts::PI;

const E: f64 = 2.1e11;
const RHO: f64 = 7810.0;

fn material(e: f64, rho: f64) -> Material {
    Material::new(e, None, Some(0.3), rho, None).unwrap()
}

/// A beam shaft from body `first` of `elements` equal elements of length `len / elements`.
fn shaft(name: &str, first: usize, elements: usize, len: f64, od: f64, mat: Material, id: Vec<f64>) -> Shaft {
    let sections = vec![Section { length: len / elements as f64, od, id: 0.0 }; elements];
    let spec = BeamSpec { name: name.into(), material: mat, elements: sections, options: BeamOptions::default(), id, beta: 0.0, reduction: None, axial: true };
    Shaft { body_a: first, body_b: None, kt: 0.0, ct: 0.0, beam: Some(Box::new(spec)) }
}

/// A linear bearing on `body`: lateral `k` (`1.2 k` on y), tilting `kt` (`1.3 kt` on ry), axial `kz`.
fn bearing(body: usize, k: f64, kt: f64, kz: f64) -> Bearing {
    let co = LinearCoefficients { krx: kt, kry: 1.3 * kt, kz, ..LinearCoefficients::default() };
    Bearing { body, kx: k, ky: 1.2 * k, cx: 0.0, cy: 0.0, rolling: None, coefficients: Some(Box::new(co)) }
}

/// A uniform steel rod of `elements` elements (0.6 m, 40 mm), laterally held at both ends,
/// axially by `kz` at node 0 alone (fixed-free).
fn rod(elements: usize, kz: f64) -> TrainRecord {
    let bodies = (0..=elements).map(|k| node(&format!("r.node{k}"), 0.0, 0.0, None, 0.0, 0.0)).collect();
    let mut end = bearing(elements, 1e8, 0.0, 0.0);
    end.coefficients = None;
    let bearings = vec![bearing(0, 1e8, 1e4, kz), end];
    TrainRecord { g: 0.0, ..record(bodies, bearings, vec![shaft("r", 0, elements, 0.6, 0.04, material(E, RHO), vec![0.0; elements + 1])], vec![], vec![]) }
}

/// The `z` rows and columns of the train's `M` and `K`, and the largest entry coupling a `z` to
/// any other DOF in `M`, `K`, `G` (exactly 0 in a straight shaft).
fn axial_block(tr: &Train) -> (Vec<f64>, Vec<f64>, usize, f64) {
    let lin = tr.linearization();
    let n = tr.n;
    let z: Vec<usize> = (0..n).filter(|&i| tr.dof_names[i].ends_with(".z")).collect();
    let nz = z.len();
    let (mut m, mut k) = (vec![0.0; nz * nz], vec![0.0; nz * nz]);
    for (a, &i) in z.iter().enumerate() {
        for (b, &j) in z.iter().enumerate() {
            m[a * nz + b] = lin.mass[i * n + j];
            k[a * nz + b] = lin.stiffness[i * n + j];
        }
    }
    let mut coupling: f64 = 0.0;
    for &i in &z {
        for j in (0..n).filter(|j| !z.contains(j)) {
            for a in [&lin.mass, &lin.stiffness, &lin.gyroscopic, &lin.damping] {
                coupling = coupling.max(a[i * n + j].abs()).max(a[j * n + i].abs());
            }
        }
    }
    (m, k, nz, coupling)
}

/// The lowest axial frequencies (Hz) of the rod record.
fn axial_frequencies(r: TrainRecord) -> Vec<f64> {
    let tr = Train::new(r).unwrap();
    let (m, k, nz, coupling) = axial_block(&tr);
    assert_eq!(coupling, 0.0, "z is exactly decoupled from bending and torsion");
    let (w2, _) = generalized_eigen(&k, &m, nz).unwrap();
    w2.iter().map(|w| w.sqrt() / (2.0 * PI)).collect()
}

/// Fixed-free rod: `f_n = (2n - 1) / (4 L) sqrt(E / rho)`; the consistent element's error falls
/// as h^2 (4x per halving), and a finite axial support `kz` lowers them by O(1/kz).
#[test]
fn a_fixed_free_rod_has_the_closed_form_axial_modes_to_order_two() {
    let exact = |n: usize| (2 * n - 1) as f64 / (4.0 * 0.6) * (E / RHO).sqrt();
    let mut errs: Vec<[f64; 3]> = Vec::new();
    for ne in [4, 8, 16] {
        let f = axial_frequencies(rod(ne, 1e16));
        assert_eq!(f.len(), ne + 1);
        errs.push([0, 1, 2].map(|i| (f[i] - exact(i + 1)) / exact(i + 1)));
    }
    eprintln!("fixed-free rod, relative errors of f1..f3 at 4, 8, 16 elements: {errs:?}");
    for i in 0..3 {
        // the consistent mass over-estimates (positive errors); measured ratios 4.006, 4.002 (f1),
        // 4.018, 4.011 (f2), 3.79, 4.02 (f3: 4 elements are coarse for it)
        let (r1, r2) = (errs[0][i] / errs[1][i], errs[1][i] / errs[2][i]);
        eprintln!("mode {}: ratios {r1:.4}, {r2:.4}", i + 1);
        assert!(errs[2][i] > 0.0 && r1 > 3.7 && r1 < 4.1 && r2 > 3.95 && r2 < 4.05, "{r1} {r2}");
    }
    // the leading error of the consistent linear rod element, (k h)^2 / 24 (k = pi / (2 L), h = L / 16)
    let lead = (PI / 32.0).powi(2) / 24.0;
    eprintln!("f1 at 16 elements: error {:.6e} vs (k h)^2 / 24 = {lead:.6e} ({:.2e})", errs[2][0], errs[2][0] / lead - 1.0);
    // measured: 4.015994e-4 against 4.015952e-4 (1.05e-5 apart, the next order)
    assert!((errs[2][0] / lead - 1.0).abs() < 5e-5, "{:e}", errs[2][0]);
    // the support's compliance: f(kz) below f(1e16) by an amount proportional to 1 / kz
    let stiff = axial_frequencies(rod(8, 1e16))[0];
    let drop: Vec<f64> = [1e11, 1e12].iter().map(|&kz| stiff - axial_frequencies(rod(8, kz))[0]).collect();
    eprintln!("support kz 1e11, 1e12 N/m: f1 lower by {:.6e}, {:.6e} Hz (ratio {:.4})", drop[0], drop[1], drop[0] / drop[1]);
    // measured ratio 9.961 (first order in 1/kz)
    assert!(drop[1] > 0.0 && (drop[0] / drop[1] - 10.0).abs() < 0.2, "{drop:?}");
}

#[test]
fn an_axial_node_has_six_contiguous_dofs() {
    let tr = Train::new(rod(2, 1e9)).unwrap();
    assert_eq!(tr.n, 18);
    assert_eq!(&tr.dof_names[..7], &["r.node0.x", "r.node0.y", "r.node0.z", "r.node0.rx", "r.node0.ry", "r.node0.th", "r.node1.x"]);
    let s = &tr.elements.beams[0];
    assert_eq!((s.nd, s.nb), (6, 18));
    // the bearing's tilts and axial spring at the node's rx, ry and z
    let b = &tr.elements.bearings[0];
    assert_eq!((b.axial.unwrap().0, b.tilt.unwrap().irx, b.tilt.unwrap().iry), (2, 3, 4));
    // the axial = false shaft keeps its five DOFs
    let mut r = rod(2, 0.0);
    r.shafts[0].beam.as_mut().unwrap().axial = false;
    let tr = Train::new(r).unwrap();
    assert_eq!((tr.n, tr.elements.beams[0].nd), (15, 5));
    assert_eq!(&tr.dof_names[..6], &["r.node0.x", "r.node0.y", "r.node0.rx", "r.node0.ry", "r.node0.th", "r.node1.x"]);
}

const BETA: f64 = 20.0;
const ALPHA_T: f64 = 21.0;
const PSI: f64 = 30.0;

/// Gears: (mass, J, Id, base radius, teeth) of the pinion and the wheel.
const GEARS: [(f64, f64, f64, f64, u32); 2] = [(2.0, 2e-3, 1.2e-3, 0.04, 20), (8.0, 3e-2, 1.8e-2, 0.1, 50)];

/// Bearings (lateral, tilting, axial) of the pinion and the wheel.
const SUPPORTS: [(f64, f64, f64); 2] = [(4e8, 1e6, 2e8), (6e8, 4e6, 3e8)];

fn helical_mesh(a: usize, b: usize) -> MeshSpec {
    MeshSpec { pressure_angle_deg: ALPHA_T, helix: Some(Helix { angle_deg: BETA, right: true }), em: 0.0, ..harmonic_mesh(a, b, 3e8, 0.0, 1e-5, PSI) }
}

fn torques(a: usize, b: usize) -> Vec<TorqueSpec> {
    vec![
        TorqueSpec { body: a, mean: 300.0, amplitude: 0.0, order: 0.0, of: a, phase: 0.0, series: None, law: Default::default() },
        TorqueSpec { body: b, mean: -750.0, amplitude: 0.0, order: 0.0, of: a, phase: 0.0, series: None, law: Default::default() },
    ]
}

/// Each gear at the middle node of a short shaft (2 elements, 2 x 15 mm, 30 mm, Young's modulus
/// `e`, density `rho`) with its bearing there; the lumped equivalent ([`lumped`]) adds the rigid
/// shaft's mass and inertias to the gear's.
fn on_shafts(e: f64, rho: f64) -> TrainRecord {
    let mut bodies = Vec::new();
    let mut shafts = Vec::new();
    for (s, &(m, j, id, rb, z)) in ["s1", "s2"].iter().zip(&GEARS) {
        let first = bodies.len();
        for k in 0..3 {
            bodies.push(node(&format!("{s}.node{k}"), 0.0, 0.0, None, 0.0, 0.0));
        }
        bodies[first + 1] = node(&format!("{s}.node1"), m, j, Some((rb, z)), 0.0, 0.0);
        shafts.push(shaft(s, first, 2, 0.03, 0.03, material(e, rho), vec![0.0, id, 0.0]));
    }
    let bearings = SUPPORTS.iter().zip([1, 4]).map(|(&(k, kt, kz), b)| bearing(b, k, kt, kz)).collect();
    TrainRecord { speed_rpm: 3000.0, reference_body: 1, g: 0.0, ..record(bodies, bearings, shafts, vec![helical_mesh(1, 4)], torques(1, 4)) }
}

/// The lumped spatial pair of [`on_shafts`] with rigid shafts: mass `m + rho A L`, polar inertia
/// `J + 2 rho I L`, diametral `Id + rho A L^3 / 12 + rho I L` (the shaft about its middle).
fn lumped(rho: f64) -> TrainRecord {
    let sec = Section { length: 0.03, od: 0.03, id: 0.0 };
    let (a, i, l) = (sec.area(), sec.second_moment(), 0.03);
    let bodies = ["pinion", "wheel"]
        .iter()
        .zip(&GEARS)
        .map(|(name, &(m, j, id, rb, z))| Body {
            name: (*name).into(),
            kind: BodyKind::Gear,
            j: j + 2.0 * rho * i * l,
            lateral: true,
            mass: m + rho * a * l,
            base_radius: rb,
            teeth: z,
            rho: 0.0,
            rho_phase: 0.0,
            spatial: Some(id + rho * a * l.powi(3) / 12.0 + rho * i * l),
        })
        .collect();
    let bearings = SUPPORTS.iter().enumerate().map(|(b, &(k, kt, kz))| bearing(b, k, kt, kz)).collect();
    TrainRecord { speed_rpm: 3000.0, g: 0.0, ..record(bodies, bearings, vec![], vec![helical_mesh(0, 1)], torques(0, 1)) }
}

/// The lowest `count` circular frequencies (rad/s) of `K q = w^2 M q`.
fn frequencies(tr: &Train, count: usize) -> Vec<f64> {
    let lin = tr.linearization();
    let (w2, _) = generalized_eigen(&lin.stiffness, &lin.mass, tr.n).unwrap();
    w2[..count].iter().map(|w| w.max(0.0).sqrt()).collect()
}

/// The helical pair at beam nodes with z is the lumped spatial pair as the shafts stiffen:
/// its 12 lowest frequencies (one the rigid rotation) and its static axial force, to a level
/// falling as 1/E.
#[test]
fn a_helical_pair_at_axial_nodes_is_the_lumped_spatial_pair_as_the_shafts_stiffen() {
    let lump = Train::new(lumped(RHO)).unwrap();
    let wl = frequencies(&lump, 12);
    let fl = lump.static_mesh_forces().unwrap()[0];
    let xl = lump.static_equilibrium().unwrap();
    let za = xl[lump.elements.bodies[0].spatial.unwrap().iz];
    let mut errs = Vec::new();
    for e in [2.1e13, 2.1e15] {
        let tr = Train::new(on_shafts(e, RHO)).unwrap();
        let w = frequencies(&tr, 12);
        let err = (1..12).map(|i| (w[i] - wl[i]).abs() / wl[i]).fold(0.0, f64::max);
        let x = tr.static_equilibrium().unwrap();
        let iz = tr.dof_names.iter().position(|d| d == "s1.node1.z").unwrap();
        let fz = (x[iz] - za).abs() / za.abs();
        let fm = (tr.static_mesh_forces().unwrap()[0] - fl).abs() / fl;
        eprintln!("E = {e:e} Pa: 11 frequencies within {err:.3e}, pinion z {:.6e} vs lumped {za:.6e} m ({fz:.2e}), F_n {fm:.2e}", x[iz]);
        errs.push(err);
        // the axial bearing is at the gear's node: the static axial state is the lumped one up to
        // round-off, which grows with the shaft's stiffness (measured: z 7.6e-13, 1.4e-11; F_n
        // 1.6e-14, 1.8e-12 at E = 2.1e13, 2.1e15 Pa)
        assert!(fz < 1e-10 && fm < 1e-11, "{fz:e} {fm:e}");
    }
    // measured: 9.9e-7 at E = 2.1e13 Pa, 9.9e-9 at 2.1e15 (100x the stiffness: as 1/E)
    assert!(errs[1] < 3e-8 && errs[0] > 50.0 * errs[1] && errs[0] < 200.0 * errs[1], "{errs:?}");
}

/// Steel shafts with the axial bearing at node 0, the gear at node 1: the static axial mesh force
/// `F_t tan(beta_b)` (`F_t = T / r_b`) equals the axial bearing's reaction `kz z_0` and the
/// observable `axial_force`, and it compresses the rod by `F L / (E A)` between them.
#[test]
fn the_static_axial_mesh_force_passes_through_the_rod_to_the_axial_bearing() {
    let mut r = on_shafts(E, RHO);
    let kz = SUPPORTS[0].2;
    for b in &mut r.bearings {
        b.coefficients.as_mut().unwrap().kz = 0.0;
    }
    // each shaft held axially at its node 0
    for (b, body) in [(0usize, 0usize), (1, 3)] {
        let mut extra = bearing(body, 0.0, 0.0, SUPPORTS[b].2);
        extra.kx = 0.0;
        extra.ky = 0.0;
        r.bearings.push(extra);
    }
    let tr = Train::new(r).unwrap();
    let x = tr.static_equilibrium().unwrap();
    let at = |d: &str| x[tr.dof_names.iter().position(|n| n == d).unwrap()];
    let beta_b = (BETA.to_radians().tan() * ALPHA_T.to_radians().cos()).atan();
    let ft = 300.0 / GEARS[0].3;
    let want = ft * beta_b.tan();
    let reaction = kz * at("s1.node0.z");
    let mut obs = vec![0.0; tr.observables.len()];
    tr.observe(0.0, &x, &mut obs);
    let seen = |q: &str| obs[tr.observables.iter().position(|(n, _)| n == q).unwrap()];
    // observed at t = 0 with the stiffness k(0) of its harmonic variation: its own normal force
    let (axial, normal) = (seen("axial_force[0]"), seen("mesh_force[0]"));
    let ea = E * Section { length: 0.015, od: 0.03, id: 0.0 }.area();
    let squeeze = at("s1.node1.z") - at("s1.node0.z");
    let wheel = SUPPORTS[1].2 * at("s2.node0.z");
    eprintln!("axial: want {want:.12e} N, bearing {reaction:.12e}, observed {axial:.12e}, wheel's bearing {wheel:.12e}; rod {squeeze:.9e} m vs F L / EA {:.9e} ({:.2e})", want * 0.015 / ea, squeeze / (want * 0.015 / ea) - 1.0);
    // measured 1e-15 relative (the printed digits agree); right hand: the pinion pushed along +z
    assert!(reaction > 0.0 && (reaction - want).abs() < 1e-12 * want, "{reaction} {want}");
    assert!((axial - normal * beta_b.sin()).abs() < 1e-12 * axial && (tr.static_mesh_forces().unwrap()[0] * beta_b.sin() - want).abs() < 1e-12 * want);
    assert!((wheel + want).abs() < 1e-12 * want);
    // measured 6.7e-16
    assert!((squeeze - want * 0.015 / ea).abs() < 1e-13 * squeeze.abs(), "{squeeze:e}");
}

/// A Craig-Bampton reduction keeps the kept nodes' z: with every fixed-interface mode it is an
/// exact change of coordinates (the full rod's frequencies), with fewer an upper bound.
#[test]
fn a_reduced_axial_shaft_keeps_z_at_its_kept_nodes() {
    let full = Train::new(rod(8, 1e12)).unwrap();
    let wf = frequencies(&full, full.n);
    let reduced = |modes: usize| {
        let mut r = rod(8, 1e12);
        r.bodies = vec![r.bodies[0].clone(), r.bodies[8].clone()];
        r.bearings[1].body = 1;
        r.shafts[0].beam.as_mut().unwrap().reduction = Some(BeamReduction { kept: vec![0, 8], modes, tilts: vec![] });
        Train::new(r).unwrap()
    };
    let all = reduced(42);
    assert_eq!(all.n, full.n);
    assert_eq!(&all.dof_names[..7], &["r.node0.x", "r.node0.y", "r.node0.z", "r.node0.rx", "r.node0.ry", "r.node0.th", "r.node8.x"]);
    let wa = frequencies(&all, all.n);
    let exact = (1..full.n).map(|i| (wa[i] - wf[i]).abs() / wf[i]).fold(0.0, f64::max);
    let few = reduced(10);
    let w10 = frequencies(&few, few.n);
    let above = (1..few.n).all(|i| w10[i] >= wf[i] * (1.0 - 1e-12));
    eprintln!("reduced rod: all 42 modes within {exact:.2e} of the full rod's {} frequencies; 10 modes above them: {above}", full.n - 1);
    // measured 1.3e-13
    assert!(exact < 1e-11, "{exact:e}");
    assert!(above);
}

#[test]
fn the_jacobian_of_a_helical_mesh_at_axial_nodes_is_the_differences_and_the_product() {
    let tr = Train::new(on_shafts(E, RHO)).unwrap();
    let (fd, col) = jacobian_errors(&tr);
    eprintln!("helical pair at axial nodes: JVP vs differences {fd:.2e}, full Jacobian vs JVP {col:.2e}");
    // measured: 3.2e-12, 5.6e-16
    assert!(fd < 1e-10 && col < 1e-14, "{fd:e} {col:e}");
}

#[test]
fn an_undamped_helical_pair_at_axial_nodes_keeps_its_energy_balance() {
    let mut r = on_shafts(E, RHO);
    r.torques[0].amplitude = 450.0;
    r.torques[0].order = 3.0;
    r.meshes[0].b = 2e-5;
    let tr = Train::new(r).unwrap();
    let b = energy_balance(&tr);
    eprintln!("axial beam helical energy: dE {:.6e} J, W_in {:.6e}, W_k {:.6e}, residual {:.2e} of the terms, contact losses {}", b.de, b.w_in, b.w_k, b.residual.abs() / b.size, b.contact_losses);
    // measured: 5.3e-16 of the terms, 8 contact losses
    assert!(b.contact_losses > 0);
    assert!(b.residual.abs() < 1e-14 * b.size, "{:e} of {:e}", b.residual, b.size);
}

#[test]
fn axial_shafts_without_axial_support_and_kz_without_z_are_refused_by_name() {
    // nothing holds the rod axially: its z would be free
    assert_eq!(refused_field(rod(3, 0.0)), "shaft[0].axial");
    // each axial shaft needs its own thrust bearing: through the helical mesh the other shaft could
    // screw along the mate's helix (turning as it slides), a second free motion beside the rigid rotation
    let mut r = on_shafts(E, RHO);
    r.bearings[1].coefficients.as_mut().unwrap().kz = 0.0;
    assert_eq!(refused_field(r.clone()), "shaft[1].axial");
    r.shafts[1].beam.as_mut().unwrap().axial = false;
    let tr = Train::new(r).unwrap();
    assert!(tr.static_equilibrium().is_ok());
    // kz at a node of a shaft with axial = false
    let mut r = rod(3, 1e9);
    r.shafts[0].beam.as_mut().unwrap().axial = false;
    assert_eq!(refused_field(r), "bearing[0].kz");
}

/// The train's linear parts of an axial shaft are geardyn.rotor's full 6-DOF matrices with the
/// same discs and bearings (axial ones included), entry by entry.
#[test]
fn the_linear_parts_of_an_axial_shaft_are_the_rotors_full_matrices() {
    use crate::rotor::{BeamShaft, Disc};
    let mut r = rod(3, 2e8);
    r.bodies[1] = node("r.node1", 1.5, 2e-3, None, 0.0, 0.0);
    r.shafts[0].beam.as_mut().unwrap().id[1] = 1.1e-3;
    let tr = Train::new(r.clone()).unwrap();
    let lin = tr.linearization();
    let spec = r.shafts[0].beam.as_ref().unwrap();
    let discs = vec![Disc { node: 1, mass: 1.5, jp: 2e-3, id: 1.1e-3 }];
    let brg = |node: usize, kzz: f64, k_tilt: f64| crate::rotor::Bearing { node, kxx: 1e8, kyy: 1.2e8, kzz, k_tilt, ..Default::default() };
    let rotor = BeamShaft { material: spec.material.clone(), elements: spec.elements.clone(), discs, bearings: vec![brg(0, 2e8, 0.0), brg(3, 0.0, 0.0)], options: spec.options };
    let full = rotor.matrices().unwrap();
    // the train's bearing tilts (krx 1e4, kry 1.3e4 at node 0) added to the rotor's, which has one k_tilt
    let mut k = full.k.clone();
    k[3 * full.n + 3] += 1e4;
    k[4 * full.n + 4] += 1.3e4;
    assert_eq!(tr.n, full.n);
    let w = tr.elements.bodies[0].w;
    let mut worst: f64 = 0.0;
    for (ours, theirs, scale) in [(&lin.mass, &full.m, 1.0), (&lin.stiffness, &k, 1.0), (&lin.gyroscopic, &full.g, w)] {
        let big = theirs.iter().fold(0.0f64, |s, v| s.max(v.abs())) * scale;
        for i in 0..full.n * full.n {
            worst = worst.max((ours[i] - scale * theirs[i]).abs() / big);
        }
    }
    eprintln!("axial shaft against geardyn.rotor's 6-DOF matrices: {worst:.2e} of the largest entry");
    // measured 0: the same element matrices, the same order x, y, z, rx, ry, th
    assert!(worst < 1e-15, "{worst:e}");
}
