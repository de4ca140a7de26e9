//! The linear part of an assembled train: the linearization at the mean mesh
//! stiffness with every mesh in contact (mass, stiffness and damping matrices,
//! each element's stiffness contribution), the static equilibrium under the
//! mean loads and the operating point.

use super::assembly::Train;
use super::checks::invalid;
use super::elements::torque::Speed;
use super::elements::{ContactLaw, Element, LinearParts, OnElement, TorqueEl};
use crate::error::{GearError, Result};
use crate::models::drive::{periodic_rigid_velocity, OperatingPoint};
use crate::models::mesh;

/// A dense square matrix, row-major.
pub type Dense = Vec<f64>;

/// The linearized train: `M q'' + C q' + K q = f` with every mesh in contact
/// at its mean stiffness (the eccentric coupling of the mass matrix left out:
/// its mean over a revolution is zero; `J + m rho^2` on the diagonal).
#[derive(Clone, Debug)]
pub struct Linearization {
    /// Number of position DOFs; matrices are `n x n`, row-major.
    pub n: usize,
    pub mass: Dense,
    pub stiffness: Dense,
    pub damping: Dense,
    /// Labels of the DOFs (`NAME.x`, `NAME.y`, `NAME.th`).
    pub labels: Vec<String>,
    /// Each element's stiffness contribution (`bearing[i]`, `shaft[i]`,
    /// `mesh[j]`); they sum to `stiffness`.
    pub elements: Vec<(String, Dense)>,
    /// The kinematics the modes are read against (Campbell diagrams): each
    /// body's name and nominal speed as a multiple of the reference speed
    /// (`w_i / w_ref`), in body order.
    pub speed_ratios: Vec<(String, f64)>,
    /// Each mesh's frequency as a multiple of the reference speed (`w_m / w_ref`).
    pub mesh_orders: Vec<f64>,
    /// Name of the reference body.
    pub reference: String,
    /// The carrier-rotation terms at the nominal speeds (all zero without a
    /// stage with `carrier_rotation`): `M q'' + (C + G) q' + (K - Kc + N) q = f`
    /// with `gyroscopic` G (skew, `2 m Omega` blocks), `centripetal` Kc
    /// (symmetric, `m Omega^2` blocks) and `circulatory` N (skew, `c Omega`
    /// of the housing-fixed support dampings); `stiffness` stays the elastic K.
    pub gyroscopic: Dense,
    pub centripetal: Dense,
    pub circulatory: Dense,
    /// The DOFs whose motion is prescribed (a torque with `law = 'speed'`): held, not free;
    /// the modes are those of the other DOFs (their rows and columns here are the full
    /// train's: the modal analysis leaves these out).
    pub held: Vec<usize>,
}

impl Linearization {
    /// The linearization of the free DOFs: every matrix and label without the held DOFs'
    /// rows and columns (a prescribed rotation is a constraint: the modes, the damped modes and
    /// the forced responses are those of the others). Itself when nothing is held.
    pub fn free(&self) -> Linearization {
        if self.held.is_empty() {
            return self.clone();
        }
        let n = self.n;
        let keep: Vec<usize> = (0..n).filter(|i| !self.held.contains(i)).collect();
        let sub = |a: &Dense| -> Dense { keep.iter().flat_map(|&r| keep.iter().map(move |&c| a[r * n + c])).collect() };
        Linearization {
            n: keep.len(),
            mass: sub(&self.mass),
            stiffness: sub(&self.stiffness),
            damping: sub(&self.damping),
            labels: keep.iter().map(|&i| self.labels[i].clone()).collect(),
            elements: self.elements.iter().map(|(name, k)| (name.clone(), sub(k))).collect(),
            speed_ratios: self.speed_ratios.clone(),
            mesh_orders: self.mesh_orders.clone(),
            reference: self.reference.clone(),
            gyroscopic: sub(&self.gyroscopic),
            centripetal: sub(&self.centripetal),
            circulatory: sub(&self.circulatory),
            held: Vec::new(),
        }
    }
}

impl Train {
    /// The gradient row `G` of mesh `j`'s deflection without eccentricity:
    /// `delta_j = G q - e_j(t)`.
    pub fn mesh_row(&self, j: usize) -> Vec<f64> {
        let e = &self.elements;
        match e.meshes.get(j) {
            Some(m) => m.row(self.n),
            None => e.stage_meshes[j - e.meshes.len()].full_row(self.n),
        }
    }

    /// The linearization (see [`Linearization`]): one loop over the elements
    /// ([`Element::add_linear`]), the named stiffness contributions summed in
    /// the order of their slots.
    pub fn linearization(&self) -> Linearization {
        struct Linear<'a>(&'a mut LinearParts);
        impl OnElement for Linear<'_> {
            fn on<E: Element>(&mut self, e: &E) {
                e.add_linear(self.0);
            }
        }
        let n = self.n;
        let mut parts = LinearParts::new(n, self.element_names.clone());
        self.elements.each(Linear(&mut parts));
        let mut stiffness = vec![0.0; n * n];
        for k in &parts.stiffness {
            stiffness.iter_mut().zip(k).for_each(|(a, b)| *a += b);
        }
        let elements = self.element_names.iter().cloned().zip(parts.stiffness).collect();
        let mut speed_ratios: Vec<(String, f64)> =
            self.record.bodies.iter().zip(&self.elements.bodies).map(|(r, b)| (r.name.clone(), b.ratio.value())).collect();
        let mut mesh_orders: Vec<f64> = self.mesh_laws().map(|m| m.freq_ratio.value()).take(self.elements.meshes.len()).collect();
        for (p, st) in self.record.planetaries.iter().zip(&self.elements.stages) {
            for (k, m) in super::planetary::MEMBERS.iter().enumerate() {
                speed_ratios.push((format!("{}_{m}", p.name), st.ratios[k].value()));
            }
            for i in 0..p.angles.len() {
                speed_ratios.push((format!("{}_planet{i}", p.name), p.planet_speed_signed(&st.ratios).abs()));
            }
            // every sun-planet and ring-planet mesh of the stage, in element order
            let order = p.mesh_ratio(&st.ratios).map_or(0.0, |r| r.value());
            mesh_orders.extend(std::iter::repeat(order).take(2 * p.angles.len()));
        }
        let reference = self.record.rotor_name(self.record.reference_body);
        Linearization {
            n,
            mass: parts.mass,
            stiffness,
            damping: parts.damping,
            labels: self.dof_names.clone(),
            elements,
            speed_ratios,
            mesh_orders,
            reference,
            gyroscopic: parts.gyroscopic,
            centripetal: parts.centripetal,
            circulatory: parts.circulatory,
            held: self.kinematic.iter().map(|k| k.th).collect(),
        }
    }

    /// `sum_i T_i w_i / w_ref` of the mean torques: the mean torque the rigid
    /// rotation of the train receives, referred to the reference body (zero
    /// when the mean torques balance through the meshes).
    pub fn torque_imbalance(&self) -> (f64, f64) {
        let (mut sum, mut size) = (0.0, 0.0);
        for t in &self.elements.torques {
            let r = self.elements.bodies[t.body].ratio.value();
            sum += t.h.mean * r;
            size += (t.h.mean * r).abs();
        }
        (sum, size)
    }

    /// The operating point: the relative speed deviation `u` at which the mean torques
    /// balance with every body at `(1 + u)` times its nominal speed (`u = 0` for balanced
    /// means; with torque-speed laws the root of `sum_i r_i T_i(u) = 0`, `r_i` the speed
    /// ratios, by Newton's method: the linear laws' part is linear in `u`, the quadratic
    /// ones' `mean ((1 + u) |1 + u| - 1)`; NaN where the laws have no stable balance);
    /// `td`, `tl` are the mean driving and loading torques there referred to the reference
    /// body (the sums of the positive and of the negative means).
    pub fn operating_point(&self) -> Result<OperatingPoint> {
        let u = self.law_balance();
        let (mut td, mut tl) = (0.0, 0.0);
        for t in &self.elements.torques {
            let v = self.mean_torque_at(t, u) * self.elements.bodies[t.body].ratio.value();
            if v > 0.0 {
                td += v;
            } else {
                tl -= v;
            }
        }
        Ok(OperatingPoint { u, td, tl })
    }

    /// Torque `t`'s mean with every body at `(1 + u)` times its nominal speed.
    fn mean_torque_at(&self, t: &TorqueEl, u: f64) -> f64 {
        match t.speed {
            Speed::Fixed | Speed::Prescribed { .. } => t.h.mean,
            Speed::Linear { slope } => t.h.mean - slope * u * t.w_body,
            Speed::Quadratic { mean, .. } => t.h.mean + mean * ((1.0 + u) * (1.0 + u).abs() - 1.0),
        }
    }

    /// The relative speed deviation where the torque-speed laws balance the mean torques
    /// (0 without a law or with balanced means; NaN where Newton's method finds no root of
    /// a decreasing balance, i.e. no stable operating point).
    fn law_balance(&self) -> f64 {
        let torques = &self.elements.torques;
        // a prescribed speed holds the nominal speeds (its torque balances the others)
        if self.kinematic.is_some() || torques.iter().all(|t| !t.has_slope()) {
            return 0.0;
        }
        let ratio = |t: &TorqueEl| self.elements.bodies[t.body].ratio.value();
        let f = |u: f64| torques.iter().map(|t| ratio(t) * self.mean_torque_at(t, u)).sum::<f64>();
        let df = |u: f64| {
            torques
                .iter()
                .map(|t| {
                    ratio(t)
                        * match t.speed {
                            Speed::Fixed | Speed::Prescribed { .. } => 0.0,
                            Speed::Linear { slope } => -slope * t.w_body,
                            Speed::Quadratic { mean, .. } => 2.0 * mean * (1.0 + u).abs(),
                        }
                })
                .sum::<f64>()
        };
        let size: f64 = torques.iter().map(|t| (ratio(t) * t.h.mean).abs()).sum::<f64>().max(1e-300);
        let mut u = 0.0;
        for _ in 0..100 {
            let (r, d) = (f(u), df(u));
            if r.abs() <= 1e-14 * size {
                return u;
            }
            if !(d < 0.0) {
                return f64::NAN;
            }
            u -= r / d;
        }
        f64::NAN
    }

    /// Static equilibrium under the mean loads (mean torques, gravity, the
    /// centrifugal loads and softening of the stages with carrier rotation, the
    /// mean transmission errors, the mean mesh stiffness, every mesh in contact
    /// on the side its mean force loads), with the reference body's rotation
    /// pinned at 0 and the rigid rotation moving on its periodic motion (zero
    /// mean speed under the fluctuating torques). The mean torques must balance,
    /// unless a turning stage member has a torsional support (`restrained`: no
    /// rigid rotation, the supports take the torques, nothing pinned).
    pub fn static_equilibrium(&self) -> Result<Vec<f64>> {
        let (imbalance, size) = self.torque_imbalance();
        let r = &self.record;
        let refname = &r.rotor_name(r.reference_body);
        if !self.restrained && self.kinematic.is_none() && imbalance.abs() > 1e-9 * size.max(1e-300) && imbalance != 0.0 {
            // the last torque without a series (a series' mean is its samples')
            let fix = r.torques.iter().rposition(|t| t.series.is_none()).map_or(String::new(), |k| {
                let t = &r.torques[k];
                let ratio = self.elements.bodies[t.body].ratio.value();
                format!("; e.g. torque[{k}].mean = {} N m balances them", t.mean - imbalance / ratio)
            });
            // where torque-speed laws would balance them instead (the excitations keep the nominal speeds)
            let u = self.law_balance();
            let fix = if u != 0.0 && u.is_finite() {
                format!("{fix} (the torque-speed laws balance them at {} r/min of '{refname}', {:+.3} % off the nominal speed, while the excitations keep the nominal speeds: the mean torques are given at the nominal speed)", r.speed_rpm * (1.0 + u), 100.0 * u)
            } else {
                fix
            };
            return Err(invalid(
                "",
                "torque",
                format!("{imbalance} N m unbalanced"),
                &format!(
                    "allowed mean torques that balance through the meshes: their sum referred to the reference body '{refname}' (each times its speed ratio) is {imbalance} N m, so the train would accelerate{fix}; or start from a given state"
                ),
            ));
        }
        struct Loads<'a>(&'a mut [f64]);
        impl OnElement for Loads<'_> {
            fn on<E: Element>(&mut self, e: &E) {
                e.add_mean_load(self.0);
            }
        }
        struct Contacts<'a>(usize, Vec<ContactLaw<'a>>);
        impl<'a> Contacts<'a> {
            fn collect<E: Element>(&mut self, els: &'a [E]) {
                self.1.extend(els.iter().filter_map(|e| e.contact_law(self.0)));
            }
        }
        let n = self.n;
        let lin = self.linearization();
        let mut f0 = vec![0.0; n];
        self.elements.each(Loads(&mut f0));
        // a prescribed rotation: the drive's reaction balances the mean torques through it
        if let Some(k) = &self.kinematic {
            f0[k.th] -= imbalance / self.elements.bodies[k.body].ratio.value();
        }
        // with carrier rotation, K - Kc + N (not symmetric: the elimination below pivots)
        let mut a = lin.stiffness.clone();
        if !self.elements.rotation.is_empty() {
            for ((a, kc), nc) in a.iter_mut().zip(&lin.centripetal).zip(&lin.circulatory) {
                *a += nc - kc;
            }
        }
        // the elements with contact sides (the meshes, in mesh order)
        let mut c = Contacts(n, Vec::new());
        c.collect(&self.elements.meshes);
        c.collect(&self.elements.stage_meshes);
        let contacts = c.1;
        let pin = if self.restrained { usize::MAX } else { self.ref_th };
        let mut side = vec![1.0; contacts.len()];
        for _ in 0..=contacts.len() + 2 {
            // K q = f0 + sum_j km_j (em_j + side_j b_j) G_j
            let mut f = f0.clone();
            for (j, c) in contacts.iter().enumerate() {
                let m = c.law;
                let pre = m.stiffness.km * (m.ste.mean + side[j] * m.backlash);
                f.iter_mut().zip(&c.row).for_each(|(a, g)| *a += pre * g);
            }
            let q = solve_pinned(&a, n, &f, pin).map_err(|dof| {
                invalid(
                    "",
                    "bearing",
                    format!("the DOF '{}'", self.dof_names[dof]),
                    "allowed a train held by its bearings and shafts: the stiffness leaves this DOF free (a lateral body without bearing?), so there is no static equilibrium",
                )
            })?;
            // the mesh forces of this solution, and the sides they load
            let mut consistent = true;
            for (j, c) in contacts.iter().enumerate() {
                let m = c.law;
                let d: f64 = c.row.iter().zip(&q).map(|(g, v)| g * v).sum::<f64>() - m.ste.mean;
                let fm = m.stiffness.km * (d - side[j] * m.backlash);
                let s = if fm >= 0.0 { 1.0 } else { -1.0 };
                if s != side[j] {
                    side[j] = s;
                    consistent = false;
                }
            }
            if consistent {
                if self.restrained {
                    let mut x = q;
                    x.resize(2 * n, 0.0);
                    return Ok(x);
                }
                if let Some(k) = &self.kinematic {
                    // the train turns rigidly with the prescribed speed at t = 0
                    let mut x = q;
                    x.resize(2 * n, 0.0);
                    let v = k.speed(0.0);
                    if v != 0.0 {
                        let nk = self.neutral.iter().find(|&&(i, _)| i == k.th).map_or(1.0, |&(_, r)| r);
                        for &(i, r) in &self.neutral {
                            x[n + i] = v * r / nk;
                        }
                    }
                    return Ok(x);
                }
                return Ok(self.with_rigid_speed(q));
            }
        }
        Err(GearError::InvalidArgument("static equilibrium: the contact sides of the meshes do not settle".into()))
    }

    /// The state `[q, v]` with the rigid rotation's periodic speed (zero mean)
    /// under the fluctuating torques.
    fn with_rigid_speed(&self, q: Vec<f64>) -> Vec<f64> {
        let bodies = &self.elements.bodies;
        // a beam node's inertia is its shaft's block (the bodies at the nodes in it)
        let mut mass: f64 = bodies.iter().filter(|b| !b.beam).map(|b| (1.0 / b.inv_j + b.mass * b.rho * b.rho) * b.ratio.value().powi(2)).sum();
        mass += self.elements.beams.iter().map(|s| s.polar_inertia() * (s.w / self.w_ref).powi(2)).sum::<f64>();
        let nb = bodies.len();
        for &(i, r) in &self.neutral[nb..] {
            // a stage's DOF: its mass from the diagonal
            let st = self.elements.stages.iter().rev().find(|st| st.offset <= i).expect("a stage DOF");
            mass += r * r / st.inv_mass[i - st.offset];
        }
        let harm: Vec<(f64, f64, f64)> = self
            .elements
            .torques
            .iter()
            .filter(|t| t.h.amp != 0.0 && t.h.w != 0.0)
            .map(|t| (t.h.amp * bodies[t.body].ratio.value(), t.h.w, t.h.phase))
            .collect();
        // the torque-speed laws damp the rigid rotation: sum_i r_i^2 (-dT_i/dth'_i) at the nominal speed
        let damping: f64 = self
            .elements
            .torques
            .iter()
            .map(|t| bodies[t.body].ratio.value().powi(2) * t.nominal_damping())
            .sum();
        let v = periodic_rigid_velocity(mass, damping, &harm);
        let mut x = q;
        x.resize(2 * self.n, 0.0);
        if v != 0.0 {
            for b in bodies {
                x[self.n + b.th] = v * b.ratio.value();
            }
            for &(i, r) in &self.neutral[nb..] {
                x[self.n + i] = v * r;
            }
        }
        x
    }

    /// Mean force of each mesh in the static equilibrium (N).
    pub fn static_mesh_forces(&self) -> Result<Vec<f64>> {
        let x = self.static_equilibrium()?;
        Ok(self
            .mesh_laws()
            .enumerate()
            .map(|(j, m)| {
                let d: f64 = self.mesh_row(j).iter().zip(&x).map(|(g, v)| g * v).sum::<f64>() - m.ste.mean;
                let c = if d > m.backlash { 1 } else if d < -m.backlash { -1 } else { 0 };
                mesh::mesh_force(c, d, 0.0, m.stiffness.km, m.cm, m.backlash, m.damping)
            })
            .collect())
    }
}

/// Solves `K q = f` with `q[pin] = 0` (its row and column left out; none for
/// `pin >= n`) by
/// Gaussian elimination with partial pivoting; Err(dof) where a pivot vanishes.
fn solve_pinned(k: &[f64], n: usize, f: &[f64], pin: usize) -> std::result::Result<Vec<f64>, usize> {
    let idx: Vec<usize> = (0..n).filter(|&i| i != pin).collect();
    let m = idx.len();
    let mut a: Vec<f64> = Vec::with_capacity(m * (m + 1));
    for &r in &idx {
        a.extend(idx.iter().map(|&c| k[r * n + c]));
        a.push(f[r]);
    }
    let w = m + 1;
    let scale = k.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    for col in 0..m {
        let p = (col..m).max_by(|&i, &j| a[i * w + col].abs().total_cmp(&a[j * w + col].abs())).unwrap();
        if !(a[p * w + col].abs() > 1e-13 * scale) {
            return Err(idx[col]);
        }
        if p != col {
            for c in 0..w {
                a.swap(p * w + c, col * w + c);
            }
        }
        for r in col + 1..m {
            let l = a[r * w + col] / a[col * w + col];
            if l != 0.0 {
                for c in col..w {
                    a[r * w + c] -= l * a[col * w + c];
                }
            }
        }
    }
    let mut y = vec![0.0; m];
    for r in (0..m).rev() {
        let s: f64 = (r + 1..m).map(|c| a[r * w + c] * y[c]).sum();
        y[r] = (a[r * w + m] - s) / a[r * w + r];
    }
    let mut q = vec![0.0; n];
    idx.iter().zip(&y).for_each(|(&i, &v)| q[i] = v);
    Ok(q)
}
