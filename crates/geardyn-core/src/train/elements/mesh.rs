//! A backlash mesh between two gears (record key `[[mesh]]`), and the mesh
//! law both mesh kinds share ([`MeshLaw`]; the stage meshes are
//! [`super::stage_mesh`]).
//!
//! The dynamic transmission error along the line of action `n = (sin(alpha +
//! psi), cos(alpha + psi))` (docs/model.md, Eq. 4):
//!
//! ```text
//! delta = r_a th_a - r_b th_b + (p_a - p_b) . n - e(t),
//! ```
//!
//! `p` a body's mass-centre position (`x + rho cos`, `y + rho sin`; 0 for a
//! body without lateral DOFs); the force `F` of the backlash law (Eq. 3) acts
//! with `-F r_a` on `th_a`, `+F r_b` on `th_b`, `-F n` on gear a's centre and
//! `+F n` on gear b's. Two switching functions, `delta - b` and `delta + b`
//! (the contact state read from their signs, [`crate::models::mesh`]), one
//! bit of the time phase (the piece of its stiffness), its stiffness breaks as
//! time breaks; observables `delta`, `delta_dot`, `mesh_force`, `stiffness`, `ste`.
//!
//! A helical mesh ([`Helical`], docs/model.md, "Helical meshes") is the same law along the
//! normal line of action in 3-D: `delta = cos(beta_b) delta_t + n_z (u_a - u_b) - e(t)` with
//! the axial displacements `u` of the pitch point on spatial gears; its reactions come from
//! the same gradient row; one more observable, `axial_force` (on gear a along +z).

use super::body::BodyEl;
use super::{Assembly, ContactLaw, Element, Eval, FromRecord, LinearParts, Registry, StiffnessKey, Tangent, ValsMut};
use crate::error::{GearError, Result};
use crate::model::Mode;
use crate::models::mesh::{self, MeshDamping, MeshStiffness};
use crate::models::StaticTe;
use crate::train::ratio::Ratio;
use crate::train::record::BodyKind;

/// The observables of a mesh, in order (name, unit).
pub const QUANTITIES: [(&str, &str); 5] = [("delta", "m"), ("delta_dot", "m/s"), ("mesh_force", "N"), ("stiffness", "N/m"), ("ste", "m")];

/// The observables of a helical mesh: a spur mesh's (along the normal line of action)
/// and the axial force on gear a along +z.
pub const HELICAL_QUANTITIES: [(&str, &str); 6] =
    [("delta", "m"), ("delta_dot", "m/s"), ("mesh_force", "N"), ("stiffness", "N/m"), ("ste", "m"), ("axial_force", "N")];

/// The axial part of a helical mesh (docs/model.md, "Helical meshes"): the
/// deflection along the normal line of action `N = (cos(beta_b) n, n_z)`,
/// `n_z = -+sin(beta_b)` (right, left hand of gear a), is
/// `delta = cos(beta_b) delta_t + n_z (u_a - u_b) - e(t)`, `delta_t` the spur
/// deflection without its error and `u` a gear's axial displacement at the pitch
/// point, `z + R (rx e_y - ry e_x)` (`R` the pitch radius, `e` the unit vector from
/// the centre to the pitch point) for a spatial gear or a gear at a beam node (its `z` 0,
/// held, on a shaft with `axial = false`; the node's tilts the same small rotation vector
/// as a spatial body's), 0 for a planar one (held):
/// `axial` are the nonzero entries `(index, coefficient)` of the axial part's gradient.
#[derive(Clone, Copy, Debug)]
pub struct Helical {
    /// `cos(beta_b)` and the normal's axial component `n_z`.
    pub cb: f64,
    pub nz: f64,
    pub axial: [(usize, f64); 6],
    pub len: usize,
}

impl Helical {
    #[inline(always)]
    fn entries(&self) -> &[(usize, f64)] {
        &self.axial[..self.len.min(6)]
    }

    /// The axial part of the deflection at `q`.
    #[inline(always)]
    fn part(&self, q: super::Vals) -> f64 {
        let mut s = 0.0;
        for &(i, c) in self.entries() {
            s += c * q.at(i);
        }
        s
    }
}

/// What a backlash mesh is, whatever its geometry: its time-varying
/// stiffness, static transmission error, damping, half backlash, mesh
/// frequency, and where it sits in the mode (its two switching functions from
/// `switch0`, its time-phase bit `bit`).
#[derive(Clone, Debug)]
pub struct MeshLaw {
    pub stiffness: MeshStiffness,
    /// Static transmission error e(t).
    pub ste: StaticTe,
    pub cm: f64,
    pub backlash: f64,
    pub damping: MeshDamping,
    /// Mesh frequency as an exact ratio of the reference speed.
    pub freq_ratio: Ratio,
    /// Its first switching function (`delta - b`; `delta + b` follows) and its
    /// bit of the mode's time phase ([`MeshLaw::register`]).
    pub switch0: usize,
    pub bit: u32,
    /// Its label in the observable names (`0` for mesh 0, `planetary[0].sun_planet[1]` for a stage's).
    pub label: String,
    /// Its name in the linearization (`mesh[0]`, `planetary[0].sun_planet[1]`) and its key.
    pub name: String,
    pub key: StiffnessKey,
}

/// A field's name prefixed with its element's (`mesh[0].eps`) in an InvalidParameter.
pub(super) fn within(elem: &str) -> impl Fn(GearError) -> GearError + '_ {
    move |e| match e {
        GearError::InvalidParameter { field, value, allowed } => GearError::InvalidParameter { field: format!("{elem}.{field}"), value, allowed },
        other => other,
    }
}

impl MeshLaw {
    /// Its two switching functions (one contact surface) and its time-phase bit.
    pub fn register(&mut self, reg: &mut Registry) {
        self.switch0 = reg.switches(2);
        self.bit = reg.phase_bit();
    }

    /// Contact state and stiffness piece in the frozen mode, or (None) read from
    /// the deflection `d` and the time itself (as [`crate::model::Model::mode_at`]).
    #[inline(always)]
    pub fn state(&self, mode: Option<Mode>, t: f64, d: f64) -> (i8, u32) {
        match mode {
            Some(m) => (mesh::contact_of(m.signs, self.switch0), m.phase >> self.bit & 1),
            None => {
                let c = if d - self.backlash > 0.0 {
                    1
                } else if d + self.backlash > 0.0 {
                    0
                } else {
                    -1
                };
                (c, self.stiffness.phase(t))
            }
        }
    }

    /// The mesh force at deflection `d`, `dd` (t the excitation time) with its stiffness.
    #[inline(always)]
    pub fn force(&self, mode: Option<Mode>, t: f64, d: f64, dd: f64) -> (f64, f64) {
        let (contact, piece) = self.state(mode, t, d);
        let k = self.stiffness.value(t, piece);
        (mesh::mesh_force(contact, d, dd, k, self.cm, self.backlash, self.damping), k)
    }

    /// The force, and its slopes `(dF/d delta, dF/d delta')`, in the frozen `mode`.
    #[inline(always)]
    pub fn force_slopes(&self, mode: Mode, t: f64, d: f64, dd: f64) -> (f64, f64, f64) {
        let contact = mesh::contact_of(mode.signs, self.switch0);
        let k = self.stiffness.value(t, mode.phase >> self.bit & 1);
        let fm = mesh::mesh_force(contact, d, dd, k, self.cm, self.backlash, self.damping);
        let (kf, cf) = mesh::mesh_force_slopes(contact, k, self.cm, self.damping);
        (fm, kf, cf)
    }

    /// The transmission error and its rate at the excitation time (`rate`: its rate).
    /// A constant error (no harmonic, no series) is its mean and rate 0 without a
    /// `sin_cos`: the same values as `mean + 0 sin`, `0 w cos` (a zero rate's sign
    /// aside, which no sum it enters keeps).
    #[inline(always)]
    pub fn ste(&self, t: f64, rate: f64) -> (f64, f64) {
        if self.constant_ste() {
            return (self.ste.mean, 0.0);
        }
        let (e, de) = self.ste.value_rate(t);
        (e, de * rate)
    }

    /// Whether the transmission error is its mean alone (`mean + 0 sin` is the mean
    /// bit for bit unless the mean is -0).
    #[inline(always)]
    fn constant_ste(&self) -> bool {
        self.ste.amp == 0.0 && self.ste.harmonics() == 0 && (self.ste.mean != 0.0 || self.ste.mean.is_sign_positive())
    }

    /// Writes its two switching functions `delta - b`, `delta + b` (both the
    /// constant 1 without backlash: always in contact, [`mesh::backlash_switching_at`]).
    #[inline(always)]
    pub fn switching(&self, d: f64, g: &mut ValsMut) {
        let (lo, hi) = if self.backlash == 0.0 { (1.0, 1.0) } else { (d - self.backlash, d + self.backlash) };
        g.set(self.switch0, lo);
        g.set(self.switch0 + 1, hi);
    }

    /// Writes its two switching functions and their rates (`delta'`, 0 without backlash).
    #[inline(always)]
    pub fn switching_rates(&self, d: f64, dd: f64, g: &mut ValsMut, gdot: &mut ValsMut) {
        self.switching(d, g);
        let rate = if self.backlash == 0.0 { 0.0 } else { dd };
        gdot.set(self.switch0, rate);
        gdot.set(self.switch0 + 1, rate);
    }

    /// Its observables at deflection `d`, `dd`.
    pub fn observe(&self, cx: &Eval, d: f64, dd: f64, out: &mut [f64]) {
        let (fm, k) = self.force(cx.mode, cx.t, d, dd);
        out[..5].copy_from_slice(&[d, dd, fm, k, self.ste.value(cx.t)]);
    }

    /// Adds `km G G^T` (into its named contribution) and `cm G G^T` (the damping) of the gradient row `g` (dense).
    pub fn add_linear(&self, g: &[f64], lin: &mut LinearParts) {
        let n = lin.n;
        let nz: Vec<(usize, f64)> = g.iter().copied().enumerate().filter(|(_, v)| *v != 0.0).collect();
        let mut damping = std::mem::take(&mut lin.damping);
        let k = lin.stiffness_of(&self.name);
        // exactly symmetric: each product computed once for both triangles
        for (a, &(r, gr)) in nz.iter().enumerate() {
            for &(c, gc) in &nz[a..] {
                let (kv, cv) = (self.stiffness.km * gr * gc, self.cm * gr * gc);
                k[r * n + c] += kv;
                damping[r * n + c] += cv;
                if c != r {
                    k[c * n + r] += kv;
                    damping[c * n + r] += cv;
                }
            }
        }
        lin.damping = damping;
    }
}

/// One end of a mesh: a gear's rotation and base radius, its centre's DOFs
/// (a lateral gear) and its eccentric mass centre (slot, `rho`).
#[derive(Clone, Debug)]
pub struct End {
    pub th: usize,
    pub radius: f64,
    pub xy: Option<(usize, usize)>,
    pub rho: f64,
    pub slot: usize,
    /// The gear's nominal speed and the angle of its mass centre at `phi = 0` (the gradient).
    pub w: f64,
    pub rho_phase: f64,
    /// The gear's sense of rotation (`+1` or `-1`, `BodyEl::sense`): its mass centre is at
    /// `psi = sense (w t + th + rho_phase)`.
    pub sense: f64,
}

impl End {
    /// The end at gear `b` of base radius `radius`.
    pub fn new(b: &BodyEl, radius: f64) -> Self {
        Self { th: b.th, radius, xy: b.xy, rho: b.rho, slot: b.slot, w: b.w, rho_phase: b.rho_phase.0.atan2(b.rho_phase.1), sense: b.sense }
    }

    fn indices_within(&self, n: usize, slots: usize) -> bool {
        self.th < n && self.xy.map_or(true, |(ix, iy)| ix < n && iy < n) && (self.rho == 0.0 || self.slot < slots)
    }

    /// Mass-centre offset and velocity along x and y (0 without lateral DOFs).
    #[inline(always)]
    fn centre(&self, cx: &Eval) -> (f64, f64, f64, f64) {
        match self.xy {
            Some((ix, iy)) => {
                let (q, v) = (cx.q, cx.v);
                if self.rho == 0.0 {
                    return (q.at(ix), q.at(iy), v.at(ix), v.at(iy));
                }
                let sp = cx.spin(self.slot);
                let r = self.rho;
                (q.at(ix) + r * sp.c, q.at(iy) + r * sp.s, v.at(ix) - r * sp.dphi * sp.s, v.at(iy) + r * sp.dphi * sp.c)
            }
            None => (0.0, 0.0, 0.0, 0.0),
        }
    }

    /// The tangent of [`End::centre`] along `tg`.
    #[inline(always)]
    fn centre_tangent(&self, cx: &Eval, tg: &Tangent) -> (f64, f64, f64, f64) {
        match self.xy {
            Some((ix, iy)) => {
                let (u, w) = (tg.u, tg.w);
                if self.rho == 0.0 {
                    return (u.at(ix), u.at(iy), w.at(ix), w.at(iy));
                }
                let (sp, d, r) = (cx.spin(self.slot), tg.dspin(self.slot), self.rho);
                (u.at(ix) + r * d.dc, u.at(iy) + r * d.ds, w.at(ix) - r * (d.ddphi * sp.s + sp.dphi * d.ds), w.at(iy) + r * (d.ddphi * sp.c + sp.dphi * d.dc))
            }
            None => (0.0, 0.0, 0.0, 0.0),
        }
    }

    /// The gradient of the centre's offset along the unit direction `(nx, ny)` over
    /// `th` (positions) and of its velocity over `th` (positions) and `th'`:
    /// `(d/dth of n . p, d/dth of n . p', d/dth' of n . p')`.
    fn centre_gradient(&self, cx: &Eval, nx: f64, ny: f64) -> (f64, f64, f64) {
        if self.rho == 0.0 || self.xy.is_none() {
            return (0.0, 0.0, 0.0);
        }
        let (sp, r) = (cx.spin(self.slot), self.sense * self.rho);
        // p = q + rho (c, s) of psi, d psi / d th = sense: dp/dth = sense rho (-s, c); p' = v + rho psi' (-s, c):
        // d/dth = -sense rho psi' (c, s), d/dth' = sense rho (-s, c)
        let e = r * (sp.c * ny - sp.s * nx);
        (e, -r * sp.dphi * (sp.c * nx + sp.s * ny), e)
    }
}

/// A mesh between two gears: its ends, the line of action and its law.
#[derive(Clone, Debug)]
pub struct MeshEl {
    pub a: End,
    pub b: End,
    /// Line-of-action direction (sin(alpha + psi), cos(alpha + psi)).
    pub nx: f64,
    pub ny: f64,
    pub law: MeshLaw,
    /// A helical mesh's axial part (None: spur).
    pub helix: Option<Helical>,
}

impl MeshEl {
    /// Dynamic transmission error and its rate.
    #[inline(always)]
    pub fn delta(&self, cx: &Eval) -> (f64, f64) {
        let (q, v) = (cx.q, cx.v);
        let (a, b) = (&self.a, &self.b);
        let (pxa, pya, vxa, vya) = a.centre(cx);
        let (pxb, pyb, vxb, vyb) = b.centre(cx);
        let (ste, dste) = self.law.ste(cx.t, cx.rate);
        if let Some(h) = &self.helix {
            let dt = a.radius * q.at(a.th) - b.radius * q.at(b.th) + (pxa - pxb) * self.nx + (pya - pyb) * self.ny;
            let ddt = a.radius * v.at(a.th) - b.radius * v.at(b.th) + (vxa - vxb) * self.nx + (vya - vyb) * self.ny;
            return (h.cb * dt + h.part(q) - ste, h.cb * ddt + h.part(v) - dste);
        }
        let d = a.radius * q.at(a.th) - b.radius * q.at(b.th) + (pxa - pxb) * self.nx + (pya - pyb) * self.ny - ste;
        let dd = a.radius * v.at(a.th) - b.radius * v.at(b.th) + (vxa - vxb) * self.nx + (vya - vyb) * self.ny - dste;
        (d, dd)
    }

    /// Tangent of the deflection and its rate along `tg`.
    #[inline(always)]
    fn delta_tangent(&self, cx: &Eval, tg: &Tangent) -> (f64, f64) {
        let (a, b) = (&self.a, &self.b);
        let (pxa, pya, vxa, vya) = a.centre_tangent(cx, tg);
        let (pxb, pyb, vxb, vyb) = b.centre_tangent(cx, tg);
        let td = a.radius * tg.u.at(a.th) - b.radius * tg.u.at(b.th) + (pxa - pxb) * self.nx + (pya - pyb) * self.ny;
        let tdd = a.radius * tg.w.at(a.th) - b.radius * tg.w.at(b.th) + (vxa - vxb) * self.nx + (vya - vyb) * self.ny;
        if let Some(h) = &self.helix {
            return (h.cb * td + h.part(tg.u), h.cb * tdd + h.part(tg.w));
        }
        (td, tdd)
    }

    /// `f -= s G` (`G`: the gradient of the deflection over the rotations and the line of action).
    #[inline(always)]
    fn scatter(&self, s: f64, f: &mut ValsMut) {
        if let Some(h) = &self.helix {
            self.scatter_transverse(s * h.cb, f);
            for &(i, c) in h.entries() {
                f.sub(i, s * c);
            }
            return;
        }
        self.scatter_transverse(s, f);
    }

    /// `f -= s G_t` (`G_t`: the gradient of the transverse deflection).
    #[inline(always)]
    fn scatter_transverse(&self, s: f64, f: &mut ValsMut) {
        let (a, b) = (&self.a, &self.b);
        f.sub(a.th, s * a.radius);
        f.add(b.th, s * b.radius);
        if let Some((ix, iy)) = a.xy {
            f.sub(ix, s * self.nx);
            f.sub(iy, s * self.ny);
        }
        if let Some((ix, iy)) = b.xy {
            f.add(ix, s * self.nx);
            f.add(iy, s * self.ny);
        }
    }

    /// The gradient row of the deflection without eccentricity (dense over `n`): `delta = G q - e(t)`.
    pub fn row(&self, n: usize) -> Vec<f64> {
        let mut g = vec![0.0; n];
        for (end, sign) in [(&self.a, 1.0), (&self.b, -1.0)] {
            g[end.th] += sign * end.radius;
            if let Some((ix, iy)) = end.xy {
                g[ix] += sign * self.nx;
                g[iy] += sign * self.ny;
            }
        }
        if let Some(h) = &self.helix {
            g.iter_mut().for_each(|v| *v *= h.cb);
            for &(i, c) in h.entries() {
                g[i] += c;
            }
        }
        g
    }
}

/// The record's meshes between two gears (`[[mesh]]`): the mesh frequency
/// `z_a w_a`, the line of action turned by the orientation.
impl FromRecord for MeshEl {
    fn from_record(a: &mut Assembly) -> Result<Vec<Self>> {
        let record = a.record;
        let mut out = Vec::with_capacity(record.meshes.len());
        for (j, m) in record.meshes.iter().enumerate() {
            let (ga, gb) = (&record.bodies[m.gear_a], &record.bodies[m.gear_b]);
            debug_assert!(ga.kind == BodyKind::Gear && gb.kind == BodyKind::Gear);
            let wm = ga.teeth as f64 * a.bodies[m.gear_a].w;
            let stiffness = MeshStiffness::new(m.stiffness.clone(), m.km, wm, m.phi_k).map_err(within(&format!("mesh[{j}]")))?;
            let angle = (m.pressure_angle_deg + m.orientation_deg).to_radians();
            let (nx, ny) = if m.orientation_deg == 0.0 {
                let al = m.pressure_angle_deg.to_radians();
                (al.sin(), al.cos())
            } else {
                (angle.sin(), angle.cos())
            };
            let helix = m.helix.map(|h| {
                let dofs = |g: usize| axial_dofs(a, g);
                helical(&h, m.pressure_angle_deg, m.orientation_deg, [(dofs(m.gear_a), ga.base_radius), (dofs(m.gear_b), gb.base_radius)])
            });
            out.push(MeshEl {
                a: End::new(&a.bodies[m.gear_a], ga.base_radius),
                b: End::new(&a.bodies[m.gear_b], gb.base_radius),
                nx,
                ny,
                helix,
                law: MeshLaw {
                    stiffness,
                    ste: StaticTe::new(m.em, m.er, wm, m.phi_m, &m.te_cos, &m.te_sin)?,
                    cm: m.cm,
                    backlash: m.b,
                    damping: m.damping,
                    freq_ratio: a.ratios[m.gear_a].scaled(ga.teeth as u128, 1).unwrap_or(Ratio::ZERO),
                    switch0: 0,
                    bit: 0,
                    label: j.to_string(),
                    name: format!("mesh[{j}]"),
                    key: (2, j, 0),
                },
            });
        }
        Ok(out)
    }
}

/// The axial and tilting DOFs of gear `g` a helical mesh acts on: `(z, rx, ry)` of a spatial
/// body; a beam node's tilts and (on a shaft with `axial = true`) its `z`, its DOFs `x, y, rx,
/// ry, th` or `x, y, z, rx, ry, th` contiguous; None for a planar lumped gear.
fn axial_dofs(a: &Assembly, g: usize) -> Option<(Option<usize>, usize, usize)> {
    let b = &a.bodies[g];
    if let Some(p) = &b.spatial {
        return Some((Some(p.iz), p.irx, p.iry));
    }
    let ix = b.xy.filter(|_| b.beam && a.record.node_has_tilts(g))?.0;
    Some(if a.record.node_has_z(g) { (Some(ix + 2), ix + 3, ix + 4) } else { (None, ix + 2, ix + 3) })
}

/// The axial part of a helical mesh ([`Helical`]) of the helix `h` at the transverse pressure
/// angle `alpha_t_deg` and the orientation `psi_deg` between the gears `(axial DOFs, base radius)`
/// ([`axial_dofs`]): the pitch point at `R_a e` from gear a's centre and `-R_b e` from gear b's,
/// `e = (cos(psi), -sin(psi))`, `R = r_b / cos(alpha_t)`.
fn helical(h: &crate::train::record::Helix, alpha_t_deg: f64, psi_deg: f64, ends: [(Option<(Option<usize>, usize, usize)>, f64); 2]) -> Helical {
    let beta_b = h.base_angle(alpha_t_deg);
    let (sb, cb) = beta_b.sin_cos();
    let nz = if h.right { -sb } else { sb };
    let (s, c) = psi_deg.to_radians().sin_cos();
    let (ex, ey) = (c, -s);
    let cos_t = alpha_t_deg.to_radians().cos();
    let mut out = Helical { cb, nz, axial: [(0, 0.0); 6], len: 0 };
    for ((dofs, rb), sign) in ends.into_iter().zip([1.0, -1.0]) {
        if let Some((iz, irx, iry)) = dofs {
            // gear b's pitch point is at -R_b e, and its axial displacement enters with -1
            let r = rb / cos_t;
            for (i, g) in [(iz, sign * nz), (Some(irx), nz * r * ey), (Some(iry), -nz * r * ex)] {
                if let Some(i) = i {
                    out.axial[out.len] = (i, g);
                    out.len += 1;
                }
            }
        }
    }
    out
}

impl Element for MeshEl {
    fn indices_within(&self, n: usize, slots: usize, _groups: usize) -> bool {
        self.a.indices_within(n, slots) && self.b.indices_within(n, slots) && self.helix.as_ref().map_or(true, |h| h.len <= 6 && h.entries().iter().all(|&(i, _)| i < n))
    }

    #[inline(always)]
    fn add_forces(&self, cx: &Eval, f: &mut ValsMut) {
        let (d, dd) = self.delta(cx);
        let (fm, _) = self.law.force(cx.mode, cx.t, d, dd);
        // the generalized force is -F G
        self.scatter(fm, f);
    }

    #[inline(always)]
    fn add_tangent(&self, cx: &Eval, tg: &Tangent, f: &mut ValsMut, df: &mut ValsMut) {
        let (d, dd) = self.delta(cx);
        let (td, tdd) = self.delta_tangent(cx, tg);
        let mode = cx.mode.expect("the tangent is taken in a frozen mode");
        let (fm, kf, cf) = self.law.force_slopes(mode, cx.t, d, dd);
        self.scatter(fm, f);
        self.scatter(kf * td + cf * tdd, df);
    }

    fn add_force_jacobian(&self, cx: &Eval, dq: &mut [f64], dv: &mut [f64]) {
        let n = cx.q.slice().len();
        let (d, dd) = self.delta(cx);
        let mode = cx.mode.expect("the Jacobian is taken in a frozen mode");
        let (_, kf, cf) = self.law.force_slopes(mode, cx.t, d, dd);
        // dF/dq = kf d(delta)/dq + cf d(delta')/dq, dF/dv = cf d(delta')/dv
        let (mut gq, mut gv) = (vec![0.0; n], vec![0.0; n]);
        for (end, sign) in [(&self.a, 1.0), (&self.b, -1.0)] {
            let (e, de, ev) = end.centre_gradient(cx, self.nx, self.ny);
            gq[end.th] += sign * (kf * (end.radius + e) + cf * de);
            gv[end.th] += sign * cf * (end.radius + ev);
            if let Some((ix, iy)) = end.xy {
                gq[ix] += sign * kf * self.nx;
                gq[iy] += sign * kf * self.ny;
                gv[ix] += sign * cf * self.nx;
                gv[iy] += sign * cf * self.ny;
            }
        }
        if let Some(h) = &self.helix {
            gq.iter_mut().chain(gv.iter_mut()).for_each(|v| *v *= h.cb);
            for &(i, c) in h.entries() {
                gq[i] += kf * c;
                gv[i] += cf * c;
            }
        }
        // the generalized force -F G: each of its rows is -G_r times the gradient of F
        let g = self.row(n);
        for (r, &gr) in g.iter().enumerate().filter(|(_, g)| **g != 0.0) {
            for c in 0..n {
                dq[r * n + c] -= gr * gq[c];
                dv[r * n + c] -= gr * gv[c];
            }
        }
    }

    fn register(&mut self, reg: &mut Registry) {
        self.law.register(reg);
    }

    fn stiffness_names(&self, out: &mut Vec<(StiffnessKey, String)>) {
        out.push((self.law.key, self.law.name.clone()));
    }

    fn add_linear(&self, lin: &mut LinearParts) {
        self.law.add_linear(&self.row(lin.n), lin);
    }

    fn contact_law(&self, n: usize) -> Option<ContactLaw<'_>> {
        Some(ContactLaw { row: self.row(n), law: &self.law })
    }

    fn switches(&self) -> (usize, usize) {
        (self.law.switch0, 2)
    }

    #[inline(always)]
    fn switching(&self, cx: &Eval, g: &mut ValsMut) {
        let (d, _) = self.delta(cx);
        self.law.switching(d, g);
    }

    #[inline(always)]
    fn switching_rates(&self, cx: &Eval, g: &mut ValsMut, gdot: &mut ValsMut) {
        let (d, dd) = self.delta(cx);
        self.law.switching_rates(d, dd, g, gdot);
    }

    /// Both functions are `delta -+ b`: the gradient of `delta` (the excitations'
    /// rates times the excitation time's rate).
    fn switching_gradient(&self, cx: &Eval, _i: usize, grad: &mut [f64]) -> f64 {
        if let Some(h) = &self.helix {
            // cos(beta_b) times the transverse deflection's gradient, plus the axial part's
            let dt = self.transverse_switching_gradient(cx, 0.0, h.cb, grad);
            for &(i, c) in h.entries() {
                grad[i] += c;
            }
            return h.cb * dt - self.law.ste.rate(cx.t) * cx.rate;
        }
        self.transverse_switching_gradient(cx, -self.law.ste.rate(cx.t) * cx.rate, 1.0, grad)
    }

    #[inline(always)]
    fn time_phase(&self, t: f64) -> u32 {
        self.law.stiffness.phase(t) << self.law.bit
    }

    const EXCITATION_BREAKS: bool = true;

    #[inline(always)]
    fn next_excitation_break(&self, t: f64) -> f64 {
        self.law.stiffness.next_break(t)
    }

    fn quantities(&self) -> &'static [(&'static str, &'static str)] {
        if self.helix.is_some() {
            &HELICAL_QUANTITIES
        } else {
            &QUANTITIES
        }
    }

    fn label(&self) -> &str {
        &self.law.label
    }

    fn observe(&self, cx: &Eval, out: &mut [f64]) {
        let (d, dd) = self.delta(cx);
        self.law.observe(cx, d, dd, out);
        if let Some(h) = &self.helix {
            // the force on gear a is -F N: along z, -F n_z
            out[5] = -out[2] * h.nz;
        }
    }
}

impl MeshEl {
    /// Adds `scale` times the gradient of the transverse deflection (without its error) to
    /// `grad` (`scale` 1: exactly the gradient), and returns its explicit time derivative plus `dt0`.
    fn transverse_switching_gradient(&self, cx: &Eval, dt0: f64, scale: f64, grad: &mut [f64]) -> f64 {
        let mut dt = dt0;
        for (end, s0) in [(&self.a, 1.0), (&self.b, -1.0)] {
            let sign = s0 * scale;
            // d/dphi of n . rho (cos, sin)(phi + rho_phase)
            let mut e = 0.0;
            if let Some((ix, iy)) = end.xy {
                grad[ix] += sign * self.nx;
                grad[iy] += sign * self.ny;
                if end.rho != 0.0 {
                    // d/dth of n . rho (cos, sin)(psi), psi = sense phi
                    let (s, c) = (end.w * cx.t + cx.q.at(end.th) + end.rho_phase).sin_cos();
                    e = end.sense * end.rho * (c * self.ny - end.sense * s * self.nx);
                }
            }
            grad[end.th] += sign * (end.radius + e);
            dt += s0 * end.w * cx.rate * e;
        }
        dt
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::mesh::StiffnessShape;

    fn law(ste: StaticTe) -> MeshLaw {
        MeshLaw {
            stiffness: MeshStiffness::new(StiffnessShape::Constant, 2e8, 1800.0, 0.0).unwrap(),
            ste,
            cm: 1e3,
            backlash: 1e-4,
            damping: MeshDamping::ContactOnly,
            freq_ratio: Ratio::ZERO,
            switch0: 0,
            bit: 0,
            label: "0".into(),
            name: "mesh[0]".into(),
            key: (2, 0, 0),
        }
    }

    /// A constant transmission error skips its `sin_cos`: the same value bit for bit
    /// and a zero rate, at any time and rate; a harmonic one still takes the full path.
    #[test]
    fn constant_transmission_error_is_its_mean_without_a_sine() {
        for em in [0.0, 3.5e-6, -2.25e-5] {
            let l = law(StaticTe::harmonic(em, 0.0, 1800.0, 0.4));
            assert!(l.constant_ste());
            for i in 0..200 {
                let t = -0.3 + i as f64 * 1.1e-3;
                let (e, de) = l.ste.value_rate(t);
                let (e2, de2) = l.ste(t, 0.8);
                assert_eq!(e.to_bits(), e2.to_bits());
                assert_eq!((de * 0.8, de2), (0.0, 0.0));
            }
        }
        // -0.0 as a mean, a harmonic or a series: the full evaluation
        assert!(!law(StaticTe::harmonic(-0.0, 0.0, 1800.0, 0.0)).constant_ste());
        assert!(!law(StaticTe::harmonic(1e-6, 1e-7, 1800.0, 0.0)).constant_ste());
        assert!(!law(StaticTe::new(1e-6, 0.0, 1800.0, 0.0, &[1e-8], &[]).unwrap()).constant_ste());
        let h = law(StaticTe::harmonic(1e-6, 1e-7, 1800.0, 0.3));
        let (e, de) = h.ste.value_rate(0.01);
        assert_eq!(h.ste(0.01, 2.0), (e, de * 2.0));
    }
}
