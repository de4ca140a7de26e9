//! A sun-planet or ring-planet mesh of a planetary stage (record keys
//! `[planetary.sun_planet]`, `[planetary.ring_planet]`): a backlash mesh
//! ([`MeshLaw`]) whose deflection is linear in the stage's DOFs, `delta = G q -
//! e(t)` over the gradient row `G` of Lin & Parker's model (`planetary.rs`); the
//! generalized force is `-F G`. The planet's pin and spacing errors are a
//! constant transmission error of its mesh (in `e`).

use super::mesh::{within, MeshLaw, HELICAL_QUANTITIES, QUANTITIES};
use super::spring::{by_len, SparseRow};
use super::{Assembly, ContactLaw, Element, Eval, FromRecord, LinearParts, Registry, StiffnessKey, Tangent, ValsMut};
use crate::error::Result;
use crate::models::mesh::MeshStiffness;
use crate::models::StaticTe;
use crate::train::planetary::{stage_elements, ElementKind};
use crate::train::ratio::Ratio;

/// A stage's mesh: its gradient row and its law.
#[derive(Clone, Debug)]
pub struct StageMeshEl {
    pub row: SparseRow,
    pub law: MeshLaw,
    /// A helical mesh's normal's axial component `n_z` (None: spur): its observable
    /// `axial_force`, `-F n_z`, the force on its member a (sun or ring) along +z.
    pub nz: Option<f64>,
    /// A spatial stage's helical mesh: the row's axial part over the members' `z` and tilts
    /// (`n_z (u_a - u_b)`; the transverse part is `row`). None: planar.
    pub axial: Option<SparseRow>,
}

impl StageMeshEl {
    /// Dynamic transmission error and its rate.
    #[inline(always)]
    pub fn delta(&self, cx: &Eval) -> (f64, f64) {
        let (ste, dste) = self.law.ste(cx.t, cx.rate);
        if let Some(ax) = &self.axial {
            return (self.row.dot(cx.q) + ax.dot(cx.q) - ste, self.row.dot(cx.v) + ax.dot(cx.v) - dste);
        }
        (self.row.dot(cx.q) - ste, self.row.dot(cx.v) - dste)
    }

    /// The whole gradient row, dense over `n`.
    pub fn full_row(&self, n: usize) -> Vec<f64> {
        let mut g = self.row.dense(n);
        if let Some(ax) = &self.axial {
            ax.scatter_dense(1.0, &mut g);
        }
        g
    }

    /// `f += a G` over the whole row.
    #[inline(always)]
    fn scatter_all(&self, a: f64, f: &mut ValsMut) {
        self.row.scatter(a, f);
        if let Some(ax) = &self.axial {
            ax.scatter(a, f);
        }
    }
}

/// Each stage's sun-planet and ring-planet meshes, planet by planet: the
/// stage's mesh frequency (Willis), each mesh's pattern delayed by its mesh
/// phase, the planet's pin and spacing errors in its transmission error.
impl FromRecord for StageMeshEl {
    fn from_record(a: &mut Assembly) -> Result<Vec<Self>> {
        let mut out = Vec::new();
        for (s, (p, st)) in a.record.planetaries.iter().zip(a.stages).enumerate() {
            // mesh frequency z_s |w_s - w_c| = z_r |w_r - w_c| (Willis): z_r w_c (ring held), z_s w_c (sun
            // held), z_s w_s (carrier held)
            let freq_ratio = p.mesh_ratio(&st.ratios).unwrap_or(Ratio::ZERO);
            let wm = a.w_ref * freq_ratio.value();
            for (k, el) in stage_elements(p, s).into_iter().enumerate() {
                let (spec, gamma, error) = match el.kind {
                    ElementKind::SunPlanet(n) => (&p.sun_planet, p.mesh_phases(n).0, p.mesh_errors(n).0),
                    ElementKind::RingPlanet(n) => (&p.ring_planet, p.mesh_phases(n).1, p.mesh_errors(n).1),
                    ElementKind::Support | ElementKind::PlanetBearing(_) => continue,
                };
                let (phi_k, phi_m) = spec.delayed_phases(gamma);
                let stiffness = MeshStiffness::new(spec.stiffness.clone(), spec.km, wm, phi_k).map_err(within(&el.name))?;
                // the planet's pin and spacing errors: a constant transmission error of its mesh
                let ste = StaticTe::new(spec.em + error, spec.er, wm, phi_m, &spec.te_cos, &spec.te_sin).map_err(within(&el.name))?;
                // a spatial stage's row: its transverse part over the planar DOFs, its axial part
                let g = &el.rows[0].2;
                let planar = p.planar_dofs();
                let part = |axial: bool| -> Vec<f64> { g.iter().enumerate().map(|(i, v)| if (i >= planar) == axial { *v } else { 0.0 }).collect() };
                let axial = (p.spatial.is_some() && g[planar..].iter().any(|v| *v != 0.0)).then(|| SparseRow::from_dense(&part(true), st.offset));
                let row = if p.spatial.is_some() { SparseRow::from_dense(&part(false), st.offset) } else { SparseRow::from_dense(g, st.offset) };
                out.push(StageMeshEl {
                    row,
                    axial,
                    nz: spec.helical().map(|(_, nz)| nz),
                    law: MeshLaw {
                        stiffness,
                        ste,
                        cm: spec.cm,
                        backlash: spec.b,
                        damping: spec.damping,
                        freq_ratio,
                        switch0: 0,
                        bit: 0,
                        label: el.name.clone(),
                        name: el.name,
                        key: (3, s, k),
                    },
                });
            }
        }
        Ok(out)
    }
}

impl Element for StageMeshEl {
    fn indices_within(&self, n: usize, _slots: usize, _groups: usize) -> bool {
        self.row.indices_within(n) && self.axial.as_ref().map_or(true, |a| a.indices_within(n))
    }

    #[inline(always)]
    fn add_forces(&self, cx: &Eval, f: &mut ValsMut) {
        if self.axial.is_some() {
            let (d, dd) = self.delta(cx);
            let (fm, _) = self.law.force(cx.mode, cx.t, d, dd);
            return self.scatter_all(-fm, f);
        }
        let r = &self.row;
        by_len!(r.len, N => {
            let (ste, dste) = self.law.ste(cx.t, cx.rate);
            let (gq, gv) = r.dot2_n::<N>(cx.q, cx.v);
            let (fm, _) = self.law.force(cx.mode, cx.t, gq - ste, gv - dste);
            r.scatter_n::<N>(-fm, f);
        })
    }

    /// Linear in the DOFs: no eccentric block takes its forces.
    #[inline(always)]
    fn add_tangent(&self, cx: &Eval, tg: &Tangent, _f: &mut ValsMut, df: &mut ValsMut) {
        let (d, dd) = self.delta(cx);
        let mode = cx.mode.expect("the tangent is taken in a frozen mode");
        let (_, kf, cf) = self.law.force_slopes(mode, cx.t, d, dd);
        if let Some(ax) = &self.axial {
            return self.scatter_all(-(kf * (self.row.dot(tg.u) + ax.dot(tg.u)) + cf * (self.row.dot(tg.w) + ax.dot(tg.w))), df);
        }
        self.row.scatter(-(kf * self.row.dot(tg.u) + cf * self.row.dot(tg.w)), df);
    }

    fn add_force_jacobian(&self, cx: &Eval, dq: &mut [f64], dv: &mut [f64]) {
        let n = cx.q.slice().len();
        let (d, dd) = self.delta(cx);
        let mode = cx.mode.expect("the Jacobian is taken in a frozen mode");
        let (_, kf, cf) = self.law.force_slopes(mode, cx.t, d, dd);
        if self.axial.is_some() {
            let g = self.full_row(n);
            for (r, &gr) in g.iter().enumerate().filter(|(_, v)| **v != 0.0) {
                for (c, &gc) in g.iter().enumerate().filter(|(_, v)| **v != 0.0) {
                    dq[r * n + c] -= kf * gr * gc;
                    dv[r * n + c] -= cf * gr * gc;
                }
            }
            return;
        }
        let mut none = vec![0.0; n * n];
        self.row.add_outer(-kf, 0.0, n, dq, &mut none);
        self.row.add_outer(-cf, 0.0, n, dv, &mut none);
    }

    fn register(&mut self, reg: &mut Registry) {
        self.law.register(reg);
    }

    fn stiffness_names(&self, out: &mut Vec<(StiffnessKey, String)>) {
        out.push((self.law.key, self.law.name.clone()));
    }

    fn add_linear(&self, lin: &mut LinearParts) {
        if self.axial.is_some() {
            return self.law.add_linear(&self.full_row(lin.n), lin);
        }
        let n = lin.n;
        let mut damping = std::mem::take(&mut lin.damping);
        self.row.add_outer(self.law.stiffness.km, self.law.cm, n, lin.stiffness_of(&self.law.name), &mut damping);
        lin.damping = damping;
    }

    fn contact_law(&self, n: usize) -> Option<ContactLaw<'_>> {
        Some(ContactLaw { row: self.full_row(n), law: &self.law })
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

    fn switching_gradient(&self, cx: &Eval, _i: usize, grad: &mut [f64]) -> f64 {
        self.row.scatter_dense(1.0, grad);
        if let Some(ax) = &self.axial {
            ax.scatter_dense(1.0, grad);
        }
        -self.law.ste.rate(cx.t) * cx.rate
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
        if self.nz.is_some() {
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
        if let Some(nz) = self.nz {
            // the force on member a is -F N: along z, -F n_z
            out[5] = -out[2] * nz;
        }
    }
}
