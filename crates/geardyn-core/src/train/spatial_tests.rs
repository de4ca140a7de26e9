//! Spatial bodies and helical meshes (docs/model.md, "Spatial bodies", "Helical
//! meshes"): the whirl of a spinning disc on tilting springs against its closed form,
//! the static axial force and its bearing reaction, the linear parts of a helical pair
//! against a hand-built 12-DOF model, the planar projection as the limit of stiff axial
//! and tilting supports, beta = 0 against the spur mesh bit for bit, the Jacobian and the
//! energy balance with contact loss.

use super::elements::beam::reduction::generalized_eigen;
use super::record::*;
use super::support_record::LinearCoefficients;
use super::test_records::{harmonic_mesh, input_power, jacobian_errors, parametric_power, record};
use super::work_tests::PlusWork;
use super::Train;
use crate::integrate::NoObserver;
use crate::model::{Mode, Model};
use crate::models::mesh::{self, StiffnessShape};
use crate::solve::{propagate, Solver};

fn gear(name: &str, j: f64, m: f64, rb: f64, z: u32, id: Option<f64>) -> Body {
    Body { name: name.into(), kind: BodyKind::Gear, j, lateral: true, mass: m, base_radius: rb, teeth: z, rho: 0.0, rho_phase: 0.0, spatial: id }
}

/// A bearing on `body`: lateral `k`, tilting `kt`, axial `kz` (damping `c`, `ct`, `cz`).
fn bearing(body: usize, k: f64, kt: f64, kz: f64, c: f64, ct: f64, cz: f64) -> Bearing {
    let co = LinearCoefficients { krx: kt, kry: 1.3 * kt, crx: ct, cry: ct, kz, cz, ..LinearCoefficients::default() };
    Bearing { body, kx: k, ky: 1.2 * k, cx: c, cy: c, rolling: None, coefficients: Some(Box::new(co)) }
}

const BETA: f64 = 20.0;
const ALPHA_T: f64 = 21.0;
const PSI: f64 = 30.0;

/// A helical pair (pinion 20 teeth, wheel 50, base radii in their ratio) at 3000 r/min, spatial
/// (`spatial`) or planar, the supports' stiffness `ks` (tilting `0.05 ks` N m/rad, axial `ks`),
/// undamped but for `c`, a mean torque 300 N m on the pinion (its harmonic part `amp`), the
/// wheel's load balancing it; the mesh of `km`, half backlash `b`, harmonic stiffness.
fn pair(spatial: bool, ks: f64, c: f64, amp: f64, b: f64, helix: Option<Helix>) -> TrainRecord {
    let (ra, rb) = (0.04, 0.1);
    let id = |j: f64| spatial.then_some(0.6 * j);
    let bodies = vec![gear("pinion", 2e-3, 2.0, ra, 20, id(2e-3)), gear("wheel", 3e-2, 8.0, rb, 50, id(3e-2))];
    let bearings = if spatial {
        vec![bearing(0, 4e8, 0.05 * ks, ks, c, 1e-3 * c, c), bearing(1, 6e8, 0.05 * ks, ks, c, 1e-3 * c, c)]
    } else {
        (0..2).map(|i| Bearing { body: i, kx: if i == 0 { 4e8 } else { 6e8 }, ky: if i == 0 { 4.8e8 } else { 7.2e8 }, cx: c, cy: c, rolling: None, coefficients: None }).collect()
    };
    let mesh = MeshSpec { pressure_angle_deg: ALPHA_T, helix, em: 0.0, ..harmonic_mesh(0, 1, 3e8, c, b, PSI) };
    let torques = vec![
        TorqueSpec { body: 0, mean: 300.0, amplitude: amp, order: 3.0, of: 0, phase: 0.2, series: None, law: Default::default() },
        TorqueSpec { body: 1, mean: -300.0 * 50.0 / 20.0, amplitude: 0.0, order: 0.0, of: 1, phase: 0.0, series: None, law: Default::default() },
    ];
    TrainRecord { speed_rpm: 3000.0, g: 0.0, ..record(bodies, bearings, vec![], vec![mesh], torques) }
}

fn right(angle_deg: f64) -> Option<Helix> {
    Some(Helix { angle_deg, right: true })
}

/// A disc spinning at `w` on isotropic tilting springs `kt`: `Id w^2 -+ J W w - kt = 0`, forward
/// `w_f = (J W + sqrt((J W)^2 + 4 Id kt)) / (2 Id)` with the tilt turning from rx towards ry
/// (`rx + i ry ~ e^{i w t}`), backward `w_b = (-J W + sqrt(..)) / (2 Id)` the other way: the
/// train's Jacobian has these eigenpairs.
#[test]
fn a_spinning_disc_whirls_forward_and_backward_as_its_closed_form() {
    let (j, id, kt, rpm) = (0.02, 0.012, 5e4, 6000.0);
    let disc = Body { name: "disc".into(), kind: BodyKind::Rotor, j, lateral: true, mass: 3.0, base_radius: 0.0, teeth: 0, rho: 0.0, rho_phase: 0.0, spatial: Some(id) };
    let co = LinearCoefficients { krx: kt, kry: kt, kz: 1e6, ..LinearCoefficients::default() };
    let b = Bearing { body: 0, kx: 1e6, ky: 1e6, cx: 0.0, cy: 0.0, rolling: None, coefficients: Some(Box::new(co)) };
    let tr = Train::new(TrainRecord { speed_rpm: rpm, g: 0.0, ..record(vec![disc], vec![b], vec![], vec![], vec![]) }).unwrap();
    assert_eq!(tr.dof_names, ["disc.x", "disc.y", "disc.z", "disc.rx", "disc.ry", "disc.th"]);
    let (n, w) = (tr.n, rpm * std::f64::consts::PI / 30.0);
    let h = j * w;
    let root = (h * h + 4.0 * id * kt).sqrt();
    let jac = tr.jacobian(0.0, &vec![0.0; 2 * n], Mode { signs: 0, phase: 0 });
    let lin = tr.linearization();
    let (irx, iry) = (3, 4);
    for (om, sense) in [((h + root) / (2.0 * id), 1.0), ((-h + root) / (2.0 * id), -1.0)] {
        // v = [q, i om q], q = e_rx - i sense e_ry: (A - i om) v = 0 in real and imaginary parts
        let (mut re, mut im) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
        re[irx] = 1.0;
        im[iry] = -sense;
        im[n + irx] = om;
        re[n + iry] = sense * om;
        let mut worst: f64 = 0.0;
        for r in 0..2 * n {
            let (ar, ai): (f64, f64) = (0..2 * n).fold((0.0, 0.0), |(a, b), c| (a + jac[r * 2 * n + c] * re[c], b + jac[r * 2 * n + c] * im[c]));
            // (A v)_r - i om v_r
            worst = worst.max((ar + om * im[r]).abs()).max((ai - om * re[r]).abs());
        }
        // the linear parts: (-om^2 M + i om G + K) q = 0 on the tilts, real and imaginary rows
        let at = |a: &[f64], r: usize, c: usize| a[r * n + c];
        let d = at(&lin.stiffness, irx, irx) - om * om * at(&lin.mass, irx, irx);
        let dy = at(&lin.stiffness, iry, iry) - om * om * at(&lin.mass, iry, iry);
        let lin_err = (d + sense * om * at(&lin.gyroscopic, irx, iry)).abs().max((om * at(&lin.gyroscopic, iry, irx) - sense * dy).abs()) / kt;
        eprintln!("disc whirl {:.6} rad/s ({}): Jacobian residual {worst:.3e} (of om^2 = {:.3e}), linear parts {lin_err:.3e}", om, if sense > 0.0 { "forward" } else { "backward" }, om * om);
        // measured: 0 and 1.9e-16 of om^2; the linear parts 1.5e-16
        assert!(worst < 1e-14 * om * om, "{worst:e}");
        assert!(lin_err < 1e-14, "{lin_err:e}");
    }
}

/// The hand-built 12-DOF helical pair: `M`, `K`, `G` from the equations written out with
/// vectors (the pitch point `P`, the normal `N` in 3-D, `u_P = u + theta x r_P`, gear b's
/// rotation counted clockwise).
fn hand_built(tr: &Train, rec: &TrainRecord) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = 12;
    let (mut m, mut k, mut g) = (vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n]);
    let mesh = &rec.meshes[0];
    let h = mesh.helix.unwrap();
    let (at, psi) = (mesh.pressure_angle_deg.to_radians(), mesh.orientation_deg.to_radians());
    let beta_b = (h.angle_deg.to_radians().tan() * at.cos()).atan();
    let nt = [(at + psi).sin(), (at + psi).cos()];
    let hand = if h.right { -1.0 } else { 1.0 };
    let nn = [beta_b.cos() * nt[0], beta_b.cos() * nt[1], hand * beta_b.sin()];
    let e = [psi.cos(), -psi.sin(), 0.0];
    let cross = |a: [f64; 3], b: [f64; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let mut row = vec![0.0; n];
    for (i, sign) in [(0usize, 1.0), (1, -1.0)] {
        let b = &rec.bodies[i];
        let o = 6 * i;
        let rp = b.base_radius / at.cos();
        let r = [sign * rp * e[0], sign * rp * e[1], 0.0];
        let mom = cross(r, nn);
        // delta = N . (u_a + th_a x r_a) - N . (u_b + th_b x r_b), th_b's z = -(its rotation)
        row[o..o + 3].copy_from_slice(&[sign * nn[0], sign * nn[1], sign * nn[2]]);
        row[o + 3] = sign * mom[0];
        row[o + 4] = sign * mom[1];
        row[o + 5] = mom[2];
        let id = b.spatial.unwrap();
        for (d, v) in [b.mass, b.mass, b.mass, id, id, b.j].into_iter().enumerate() {
            m[(o + d) * n + o + d] = v;
        }
        let s = &rec.bearings[i];
        let c = s.coefficients.as_ref().unwrap();
        for (d, v) in [s.kx, s.ky, c.kz, c.krx, c.kry].into_iter().enumerate() {
            k[(o + d) * n + o + d] += v;
        }
        let spin = b.j * tr.elements.bodies[i].w;
        g[(o + 3) * n + o + 4] = spin;
        g[(o + 4) * n + o + 3] = -spin;
    }
    for a in 0..n {
        for b in 0..n {
            k[a * n + b] += mesh.km * row[a] * row[b];
        }
    }
    (m, k, g)
}

#[test]
fn a_spatial_helical_pair_has_the_linear_parts_of_the_hand_built_model() {
    for (angle, right_hand) in [(BETA, true), (12.0, false)] {
        let rec = pair(true, 2e9, 0.0, 0.0, 1e-5, Some(Helix { angle_deg: angle, right: right_hand }));
        let tr = Train::new(rec.clone()).unwrap();
        assert_eq!(tr.n, 12);
        let lin = tr.linearization();
        let (m, k, g) = hand_built(&tr, &rec);
        let rel = |a: &[f64], b: &[f64]| {
            let size = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / size
        };
        let (em, ek, eg) = (rel(&lin.mass, &m), rel(&lin.stiffness, &k), rel(&lin.gyroscopic, &g));
        let (w_train, _) = generalized_eigen(&lin.stiffness, &lin.mass, 12).unwrap();
        let (w_hand, _) = generalized_eigen(&k, &m, 12).unwrap();
        let top = w_hand[11];
        let ew = w_train.iter().zip(&w_hand).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / top;
        let f: Vec<String> = w_hand.iter().map(|v| format!("{:.1}", v.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))).collect();
        eprintln!("helical pair beta {angle} (right {right_hand}): M {em:.2e}, K {ek:.2e}, G {eg:.2e}, eigenvalues {ew:.2e} of the largest; frequencies (Hz) {f:?}");
        // measured: M 0, K 2.9e-17, G 0, eigenvalues 1.4e-18 of the largest
        assert!(em < 1e-15 && ek < 1e-15 && eg < 1e-15 && ew < 1e-14, "{em:e} {ek:e} {eg:e} {ew:e}");
    }
}

/// The static equilibrium: the normal force carries the torque, `T = F_n cos(beta_b) r_a`; the
/// axial force `F_a = F_n sin(beta_b)`, `tan(beta_b)` of the transverse `F_n cos(beta_b)`, on
/// gear a along +z (right hand); each axial bearing reaction `kz z` balances it and each tilting
/// one the moment `r_P x F_a` of the axial force at the pitch point.
#[test]
fn the_static_axial_force_and_its_bearing_reactions() {
    let rec = pair(true, 2e9, 0.0, 0.0, 1e-5, right(BETA));
    let tr = Train::new(rec.clone()).unwrap();
    let x = tr.static_equilibrium().unwrap();
    let fnormal = tr.static_mesh_forces().unwrap()[0];
    let beta_b = (BETA.to_radians().tan() * ALPHA_T.to_radians().cos()).atan();
    let want = 300.0 / (0.04 * beta_b.cos());
    let (ba, bb) = (&tr.elements.bodies[0], &tr.elements.bodies[1]);
    let (sa, sb) = (ba.spatial.unwrap(), bb.spatial.unwrap());
    let kz = 2e9;
    // the mesh's axial forces on the gears, which the bearings' reactions -kz z balance
    let (fa, fb) = (kz * x[sa.iz], kz * x[sb.iz]);
    let ft = fnormal * beta_b.cos();
    let mut obs = vec![0.0; tr.observables.len()];
    tr.observe(0.0, &x, &mut obs);
    let at = |name: &str| obs[tr.observables.iter().position(|(q, _)| q == name).unwrap()];
    // observed at t = 0 with the stiffness k(0) of its harmonic variation: its own normal force
    let (axial_obs, force_obs) = (at("axial_force[0]"), at("mesh_force[0]"));
    // the tilting moments of the axial forces at the pitch points P_a = R_a e, P_b = -R_b e
    let (psi, ct) = (PSI.to_radians(), ALPHA_T.to_radians().cos());
    let (ex, ey) = (psi.cos(), -psi.sin());
    let (kr, ra, rb) = (0.05 * kz, 0.04 / ct, 0.1 / ct);
    let moments = [(ra * ey * fa, -ra * ex * fa), (-rb * ey * fb, rb * ex * fb)];
    let tilts = [(x[sa.irx], x[sa.iry]), (x[sb.irx], x[sb.iry])];
    let mut tilt_err: f64 = 0.0;
    for ((mx, my), (rx, ry)) in moments.iter().zip(&tilts) {
        tilt_err = tilt_err.max((kr * rx - mx).abs().max((1.3 * kr * ry - my).abs()) / (ra * fa.abs()));
    }
    eprintln!(
        "static helical: F_n {fnormal:.9e} N vs {want:.9e}, axial forces {fa:.6e}, {fb:.6e} N, F_a / F_t {:.12} vs tan(beta_b) {:.12}, observed {axial_obs:.6e}, tilts {tilt_err:.2e}",
        fa / ft,
        beta_b.tan()
    );
    // measured: the printed values agree to all their digits; tilts 1.3e-15
    assert!((fnormal - want).abs() < 1e-13 * want);
    assert!((fa / ft - beta_b.tan()).abs() < 1e-13 && fa > 0.0, "right hand: gear a pushed along +z");
    assert!((fa + fb).abs() < 1e-13 * fa.abs());
    assert!((axial_obs - force_obs * beta_b.sin()).abs() < 1e-13 * axial_obs.abs());
    assert!(tilt_err < 1e-13, "{tilt_err:e}");
    // the left hand pushes gear a the other way
    let left = Train::new(pair(true, 2e9, 0.0, 0.0, 1e-5, Some(Helix { angle_deg: BETA, right: false }))).unwrap();
    let xl = left.static_equilibrium().unwrap();
    assert!((kz * xl[sa.iz] + fa).abs() < 1e-12 * fa);
}

/// A planar train's helical mesh is the transverse projection: the spatial pair's frequencies
/// tend to the planar pair's as the axial and tilting supports stiffen (as 1/k).
#[test]
fn the_planar_helical_mesh_is_the_limit_of_stiff_axial_and_tilting_supports() {
    let planar = Train::new(pair(false, 0.0, 0.0, 0.0, 1e-5, right(BETA))).unwrap();
    let lp = planar.linearization();
    let (wp, _) = generalized_eigen(&lp.stiffness, &lp.mass, planar.n).unwrap();
    let mut errs = Vec::new();
    for ks in [1e10, 1e12] {
        let sp = Train::new(pair(true, ks, 0.0, 0.0, 1e-5, right(BETA))).unwrap();
        let ls = sp.linearization();
        let (ws, _) = generalized_eigen(&ls.stiffness, &ls.mass, sp.n).unwrap();
        // the planar pair's 6 modes (one rigid rotation) against the spatial pair's lowest 6
        let err = (1..6).map(|i| (ws[i].sqrt() - wp[i].sqrt()).abs() / wp[i].sqrt()).fold(0.0, f64::max);
        errs.push(err);
    }
    // the static normal force is the same
    let (fp, fs) = (planar.static_mesh_forces().unwrap()[0], Train::new(pair(true, 1e12, 0.0, 0.0, 1e-5, right(BETA))).unwrap().static_mesh_forces().unwrap()[0]);
    eprintln!("planar limit: frequency errors {errs:?} at k = 1e10, 1e12; static F_n {fp:.9e} vs {fs:.9e}");
    // measured: 3.9e-3 at 1e10, 2.7e-5 at 1e12 (141x for 100x the stiffness: as 1/k)
    assert!(errs[1] < 1e-4 && errs[0] > 50.0 * errs[1] && errs[0] < 200.0 * errs[1], "{errs:?}");
    assert!((fp - fs).abs() < 1e-12 * fp);
}

/// End state of a 20-mesh-period run with contact loss from the static equilibrium.
fn run(rec: TrainRecord) -> Vec<f64> {
    let tr = Train::new(rec).unwrap();
    let mut x = tr.static_equilibrium().unwrap();
    let t1 = 20.0 * tr.mesh_period();
    propagate(&tr, 0.0, &mut x, t1, &Solver::dop853(&tr, 1e-9), &mut NoObserver).unwrap();
    x
}

/// beta = 0 through the helical equations is the spur mesh bit for bit: whole runs' end
/// states, planar and spatial, `==`.
#[test]
fn a_zero_helix_angle_is_the_spur_mesh_bit_for_bit() {
    for spatial in [false, true] {
        let spur = run(pair(spatial, 2e9, 50.0, 250.0, 1e-5, None));
        let zero = run(pair(spatial, 2e9, 50.0, 250.0, 1e-5, right(0.0)));
        assert!(spur.iter().all(|v| v.is_finite()) && spur.iter().any(|v| *v != 0.0));
        assert_eq!(spur, zero, "spatial {spatial}");
    }
}

#[test]
fn the_helical_jacobian_is_the_differences_and_the_product() {
    for (spatial, rho) in [(true, 0.0), (false, 0.0), (true, 2e-4)] {
        let mut r = pair(spatial, 2e9, 50.0, 0.0, 1e-5, right(BETA));
        r.bodies[0].rho = rho;
        r.meshes[0].er = 3e-6;
        let tr = Train::new(r).unwrap();
        let (fd, col) = jacobian_errors(&tr);
        eprintln!("helical pair (spatial {spatial}, rho {rho}): JVP vs differences {fd:.2e}, full Jacobian vs JVP {col:.2e}");
        // measured: spatial 7.3e-12, 3.8e-16; planar 5.5e-12, 2.0e-15; eccentric pinion 4.2e-12, 5.7e-16
        assert!(fd < 1e-10 && col < 1e-14, "{fd:e} {col:e}");
    }
}

/// Kinetic and potential energy of an undamped spatial train (J): the bodies' `1/2 J (w + th')^2`,
/// `1/2 m (x'^2 + y'^2 + z'^2)`, `1/2 Id (rx'^2 + ry'^2)` (the gyroscopic moments do no work),
/// the bearings' springs and the mesh in contact.
fn energy(tr: &Train, t: f64, x: &[f64]) -> f64 {
    let n = tr.n;
    let (q, v) = (&x[..n], &x[n..2 * n]);
    let mut e = 0.0;
    for b in &tr.elements.bodies {
        let w = b.w + v[b.th];
        e += 0.5 / b.inv_j * w * w;
        let (ix, iy) = b.xy.unwrap();
        e += 0.5 * b.mass * (v[ix] * v[ix] + v[iy] * v[iy]);
        if let Some(s) = &b.spatial {
            e += 0.5 * b.mass * v[s.iz] * v[s.iz] + 0.5 * s.id * (v[s.irx] * v[s.irx] + v[s.iry] * v[s.iry]);
        }
    }
    for b in &tr.elements.bearings {
        e += 0.5 * (b.kx * q[b.ix] * q[b.ix] + b.ky * q[b.iy] * q[b.iy]);
        if let Some(t) = &b.tilt {
            e += 0.5 * (t.krx * q[t.irx] * q[t.irx] + t.kry * q[t.iry] * q[t.iry]);
        }
        if let Some((iz, kz, _)) = b.axial {
            e += 0.5 * kz * q[iz] * q[iz];
        }
    }
    super::test_records::add_mesh_energy(tr, t, x, &mut e);
    e
}

#[test]
fn an_undamped_spatial_helical_pair_keeps_its_energy_balance_through_contact_loss() {
    let tr = Train::new(pair(true, 2e9, 0.0, 450.0, 2e-5, right(BETA))).unwrap();
    assert!(matches!(tr.record.meshes[0].stiffness, StiffnessShape::Harmonic { .. }));
    let w = PlusWork(&tr, |t: f64, x: &[f64], _mode: Mode| [input_power(&tr, t, x), parametric_power(&tr, t, x, _mode)], 1e-3);
    let mut x = tr.static_equilibrium().unwrap();
    let e0 = energy(&tr, 0.0, &x);
    x.extend([0.0; 2]);
    let t1 = 15.0 * tr.mesh_period();
    let mut counter = mesh::ContactCounter::new(1);
    propagate(&w, 0.0, &mut x, t1, &Solver::dop853(&w, 1e-11), &mut crate::integrate::Tee(&mut counter, NoObserver)).unwrap();
    let k = tr.dim();
    let de = energy(&tr, t1, &x[..k]) - e0;
    let (w_in, w_k) = (x[k], x[k + 1]);
    let residual = de - (w_in + w_k);
    let size = w_in.abs() + w_k.abs() + de.abs();
    let losses = counter.total().contact_losses;
    let moved = x[tr.elements.bodies[0].spatial.unwrap().iz].abs();
    eprintln!("spatial helical energy: dE {de:.6e} J, W_in {w_in:.6e}, W_k {w_k:.6e}, residual {:.2e} of the terms, contact losses {losses}, |z_a| {moved:.3e} m", residual.abs() / size);
    // measured: 1.8e-15 of the terms, 9 contact losses
    assert!(losses > 0);
    assert!(residual.abs() < 1e-13 * size, "{residual:e} of {size:e}");
}

#[test]
fn bad_spatial_records_are_refused_by_name() {
    use super::test_records::refused_field;
    // no axial support
    let mut r = pair(true, 2e9, 0.0, 0.0, 1e-5, right(BETA));
    for b in &mut r.bearings {
        b.coefficients.as_mut().unwrap().kz = 0.0;
    }
    assert_eq!(refused_field(r), "body.pinion.spatial");
    // one axial bearing holds both gears through the helical mesh; a spur mesh does not
    let mut r = pair(true, 2e9, 0.0, 0.0, 1e-5, right(BETA));
    r.bearings[1].coefficients.as_mut().unwrap().kz = 0.0;
    assert!(Train::new(r.clone()).is_ok());
    r.meshes[0].helix = None;
    assert_eq!(refused_field(r), "body.wheel.spatial");
    // no tilting support
    let mut r = pair(true, 2e9, 0.0, 0.0, 1e-5, right(BETA));
    r.bearings[0].coefficients.as_mut().unwrap().kry = 0.0;
    assert_eq!(refused_field(r), "body.pinion.spatial");
    // Id, kz on a planar body, the helix angle
    let mut r = pair(true, 2e9, 0.0, 0.0, 1e-5, right(BETA));
    r.bodies[0].spatial = Some(0.0);
    assert_eq!(refused_field(r), "body.pinion.Id");
    let mut r = pair(false, 2e9, 0.0, 0.0, 1e-5, right(BETA));
    r.bearings[0].coefficients = Some(Box::new(LinearCoefficients { kz: 1e8, ..LinearCoefficients::default() }));
    assert_eq!(refused_field(r), "bearing[0].kz");
    let r = pair(true, 2e9, 0.0, 0.0, 1e-5, right(75.0));
    assert_eq!(refused_field(r), "mesh[0].helix_angle_deg");
    let mut r = pair(true, 2e9, 0.0, 0.0, 1e-5, right(BETA));
    r.bodies[0].lateral = false;
    assert_eq!(refused_field(r), "body.pinion.spatial");
}

/// The helical mesh's switching functions' gradient (state and explicit time) against central
/// differences of the functions, with an eccentric pinion and a transmission error.
#[test]
fn the_helical_switching_gradient_is_the_difference_of_the_switching_functions() {
    for spatial in [true, false] {
        let mut r = pair(spatial, 2e9, 50.0, 0.0, 1e-5, right(BETA));
        r.bodies[0].rho = 2e-4;
        r.meshes[0].er = 3e-6;
        let tr = Train::new(r).unwrap();
        let (n, ns) = (tr.dim(), tr.n_switch());
        let mut x = tr.static_equilibrium().unwrap();
        x.iter_mut().enumerate().for_each(|(i, v)| *v += 1e-6 * (i as f64 * 0.7).sin());
        let t = 3.1e-4;
        let (mut gp, mut gm) = (vec![0.0; ns], vec![0.0; ns]);
        let (mut worst, mut worst_t): (f64, f64) = (0.0, 0.0);
        for i in 0..ns {
            let mut grad = vec![0.0; n];
            let dt = tr.switching_gradient(t, &x, i, &mut grad);
            let h = 1e-7;
            for c in 0..n {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[c] += h;
                xm[c] -= h;
                tr.switching(t, &xp, &mut gp);
                tr.switching(t, &xm, &mut gm);
                worst = worst.max(((gp[i] - gm[i]) / (2.0 * h) - grad[c]).abs());
            }
            let ht = 1e-9;
            tr.switching(t + ht, &x, &mut gp);
            tr.switching(t - ht, &x, &mut gm);
            worst_t = worst_t.max(((gp[i] - gm[i]) / (2.0 * ht) - dt).abs() / dt.abs());
        }
        eprintln!("helical switching gradient (spatial {spatial}): state {worst:.2e} (entries of order 1), time {worst_t:.2e} relative");
        // measured: state 1.3e-13, 8.3e-14; time 9.4e-11, 1.7e-10 (spatial, planar)
        assert!(worst < 1e-11 && worst_t < 1e-8, "{worst:e} {worst_t:e}");
    }
}
