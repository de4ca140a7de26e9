//! The cost of the seed system as a gear train against the hand-written gear8,
//! for instruction counts under callgrind (`benchmarks/callgrind.py` does the
//! same through Python): `train_cost MODEL METHOD MESH_PERIODS` runs one model
//! (`gear8` or `train`) with one method (`rk4`: 200 steps per mesh period,
//! e_r = 1e-5 as the seed; `dop853`: rtol 1e-9, e_r = 3e-5, contact loss) from
//! the static equilibrium at 800 r/min and prints `STEPS n` (step attempts).
//! The difference of two lengths' counts over the difference of their steps is
//! the cost per step, free of the start-up.

use geardyn_core::integrate::NoObserver;
use geardyn_core::model::Model;
use geardyn_core::models::{AnyModel, Gear8, Gear8Params};
use geardyn_core::solve::{propagate, Solver};
use geardyn_core::train::{Bearing, Body, BodyKind, MeshSpec, Shaft, TorqueSpec, Train, TrainRecord};

fn seed_record(p: &Gear8Params) -> TrainRecord {
    let gear = |name: &str, j: f64, m: f64, rb: f64, z: u32, rho: f64| Body {
        name: name.into(),
        kind: BodyKind::Gear,
        j,
        lateral: true,
        mass: m,
        base_radius: rb,
        teeth: z,
        rho,
        rho_phase: 0.0,
        spatial: None,
    };
    let rotor = |name: &str, j: f64| Body {
        name: name.into(),
        kind: BodyKind::Rotor,
        j,
        lateral: false,
        mass: 0.0,
        base_radius: 0.0,
        teeth: 0,
        rho: 0.0,
        rho_phase: 0.0,
        spatial: None,
    };
    TrainRecord {
        bodies: vec![
            rotor("driver", p.Jd),
            gear("gear1", p.J1, p.m1, p.rb1, p.z1, p.rho1),
            gear("gear2", p.J2, p.m2, p.rb2, p.z2, p.rho2),
            rotor("load", p.Jl),
        ],
        bearings: vec![
            Bearing { body: 1, kx: p.kx1, ky: p.ky1, cx: p.cx1, cy: p.cy1, rolling: None, coefficients: None },
            Bearing { body: 2, kx: p.kx2, ky: p.ky2, cx: p.cx2, cy: p.cy2, rolling: None, coefficients: None },
        ],
        shafts: vec![Shaft { body_a: 0, body_b: Some(1), kt: p.kt1, ct: p.ct1, beam: None }, Shaft { body_a: 2, body_b: Some(3), kt: p.kt2, ct: p.ct2, beam: None }],
        meshes: vec![MeshSpec {
            gear_a: 1,
            gear_b: 2,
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
            damping: p.mesh_damping,
            helix: None,
        }],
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
        senses: geardyn_core::train::record::Senses::Common,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: train_cost gear8|train rk4|dop853 MESH_PERIODS";
    let (model, method, periods) = match args.as_slice() {
        [_, m, k, n] => (m.as_str(), k.as_str(), n.parse::<f64>().expect(usage)),
        _ => panic!("{usage}"),
    };
    let mut p = Gear8Params::zhou2015();
    p.speed_rpm = 800.0;
    if method == "dop853" {
        p.er = 3e-5;
    }
    let m: AnyModel = match model {
        "gear8" => Gear8::new(p.clone()).unwrap().into(),
        "train" => Train::new(seed_record(&p)).unwrap().into(),
        _ => panic!("{usage}"),
    };
    let mut x = m.static_equilibrium().unwrap();
    let tm = m.mesh_period();
    let solver = match method {
        "rk4" => Solver::rk4(tm / 200.0).with_save_every(u64::MAX),
        "dop853" => Solver::dop853(&m, 1e-9).with_t_eval(vec![periods * tm]),
        _ => panic!("{usage}"),
    };
    let st = propagate(&m, 0.0, &mut x, periods * tm, &solver, &mut NoObserver).unwrap();
    println!("STEPS {}", st.steps + st.rejected);
    println!("RHS {}", st.rhs_evals);
    println!("X {:?}", &x[..m.dim().min(4)]);
}
