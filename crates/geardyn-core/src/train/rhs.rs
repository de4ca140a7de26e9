//! The right-hand side of an assembled train and the rest of the [`Model`]
//! trait, each one loop over the elements ([`super::elements`]): the forces,
//! then the inertia elements' accelerations; the switching functions the
//! elements registered, their time phases and breaks, state scales and
//! observables.
//!
//! Allocation-free: an evaluation's scratch (each speed group's `sin_cos` of
//! `w t`, each eccentric body's rotating geometry) lives on the stack, sized
//! at assembly to the train (4 entries for the seed, at most `MAX_BODIES`).

use crate::trig;
use super::assembly::Train;
use super::elements::{Element, Eval, OnElement, Spin, Vals, ValsMut};
use crate::model::{Mode, Model, MAX_SWITCH};
use crate::models::mesh;

/// The forces of every element into `f`.
struct Forces<'a, 'b, 'c> {
    cx: &'a Eval<'b>,
    f: &'a mut ValsMut<'c>,
}

impl OnElement for Forces<'_, '_, '_> {
    #[inline(always)]
    fn on<E: Element>(&mut self, e: &E) {
        e.add_forces(self.cx, self.f);
    }
}

/// The inertia elements' accelerations from the forces, in place.
struct Accelerate<'a, 'b, 'c> {
    cx: &'a Eval<'b>,
    f: &'a mut ValsMut<'c>,
}

impl OnElement for Accelerate<'_, '_, '_> {
    #[inline(always)]
    fn on<E: Element>(&mut self, e: &E) {
        e.accelerate(self.cx, self.f);
    }
}

/// An operation on one evaluation of the train (the right-hand side, its
/// tangent, the switching functions), run by [`Train::evaluate`] with the
/// evaluation's scratch on the stack; `run` is inlined into each capacity's
/// evaluation, so the evaluation's values stay in registers.
pub(super) trait Operation {
    type Out;
    fn run(self, tr: &Train, cx: &Eval) -> Self::Out;
}

/// The right-hand side into `dx`.
struct Rhs<'a>(&'a mut [f64]);

impl Operation for Rhs<'_> {
    type Out = ();
    #[inline(always)]
    fn run(self, tr: &Train, cx: &Eval) {
        let n = tr.n;
        let (dq, f) = self.0[..2 * n].split_at_mut(n);
        dq.copy_from_slice(cx.v.slice());
        // generalized forces, then accelerations, in place
        f.iter_mut().for_each(|a| *a = 0.0);
        let mut f = ValsMut::new(f, n);
        tr.elements.each(Forces { cx, f: &mut f });
        tr.elements.each(Accelerate { cx, f: &mut f });
        if let Some(k) = &tr.kinematic {
            f.set(k.th, k.acceleration(cx.t));
        }
        if cx.runup {
            tr.runup_accelerations(cx.alpha, f.slice());
        }
    }
}

impl Train {
    /// Runs `op` on the evaluation at `t_run`, `x` in `mode` (None: read from
    /// the state): the excitation clock, the speed groups' `sin_cos` and the
    /// eccentric bodies' geometry in a scratch of the train's capacity.
    #[inline(always)]
    pub(super) fn evaluate<O: Operation>(&self, t_run: f64, x: &[f64], mode: Option<Mode>, op: O) -> O::Out {
        const MAX: usize = super::record::MAX_BODIES;
        match (self.capacity, self.runup.is_some()) {
            (4, false) => self.evaluate_in::<4, false, O>(t_run, x, mode, op),
            (16, false) => self.evaluate_in::<16, false, O>(t_run, x, mode, op),
            (_, false) => self.evaluate_in::<MAX, false, O>(t_run, x, mode, op),
            (4, true) => self.evaluate_in::<4, true, O>(t_run, x, mode, op),
            (16, true) => self.evaluate_in::<16, true, O>(t_run, x, mode, op),
            (_, true) => self.evaluate_in::<MAX, true, O>(t_run, x, mode, op),
        }
    }

    /// The evaluation in a scratch of capacity `C`, with (`RUNUP`) or without a
    /// run-up (then the excitation time is `t_run` itself at rate 1, as constants).
    #[inline(always)]
    fn evaluate_in<const C: usize, const RUNUP: bool, O: Operation>(&self, t_run: f64, x: &[f64], mode: Option<Mode>, op: O) -> O::Out {
        let n = self.n;
        let (q, v) = (Vals::new(&x[..n], n), Vals::new(&x[n..2 * n], n));
        // the excitations at the excitation time (t itself without a run-up, `runup.rs`)
        let (tau, rate, alpha, kinematic) = if RUNUP {
            let clock = self.clock(t_run, mode);
            (clock.tau, clock.rate, clock.alpha, self.kinematic_body())
        } else {
            (t_run, 1.0, 0.0, usize::MAX)
        };
        let mut sg = [(0.0f64, 1.0f64); C];
        for (slot, &w) in sg.iter_mut().zip(&self.groups) {
            *slot = trig::sin_cos(w * tau);
        }
        let mut spin = [Spin::default(); C];
        for b in &self.eccentric_bodies {
            debug_assert!(b.slot < C && b.group < C);
            // SAFETY: an eccentric body's slot and group are below their counts, checked
            // at assembly (`indices_within`), and the capacity C is at least both
            unsafe { *spin.get_unchecked_mut(b.slot) = b.spin(*sg.get_unchecked(b.group), rate, q, v) };
        }
        let cx = Eval { t_run, t: tau, rate, alpha, runup: RUNUP, kinematic, q, v, mode, sg: &sg, spin: &spin };
        op.run(self, &cx)
    }

    /// Right-hand side in a frozen mode, or (None) in the mode of the state itself.
    #[inline(always)]
    fn eval(&self, t_run: f64, x: &[f64], mode: Option<Mode>, dx: &mut [f64]) {
        self.evaluate(t_run, x, mode, Rhs(dx));
    }

    /// Dynamic transmission error of mesh `j` and its rate at `t_run`, `x`.
    pub fn mesh_delta(&self, j: usize, t_run: f64, x: &[f64]) -> (f64, f64) {
        struct Delta(usize);
        impl Operation for Delta {
            type Out = (f64, f64);
            fn run(self, tr: &Train, cx: &Eval) -> (f64, f64) {
                match tr.elements.meshes.get(self.0) {
                    Some(m) => m.delta(cx),
                    None => tr.elements.stage_meshes[self.0 - tr.elements.meshes.len()].delta(cx),
                }
            }
        }
        self.evaluate(t_run, x, None, Delta(j))
    }

    /// The first stiffness switch of any element after the excitation time `t`.
    pub(super) fn next_excitation_break(&self, t: f64) -> f64 {
        struct Next(f64, f64);
        impl OnElement for Next {
            #[inline(always)]
            fn on<E: Element>(&mut self, e: &E) {
                if E::EXCITATION_BREAKS {
                    self.1 = self.1.min(e.next_excitation_break(self.0));
                }
            }
        }
        self.elements.each(Next(t, f64::INFINITY)).1
    }

    /// Length scale of the displacements: the smallest half-backlash, or a
    /// static mesh deflection without backlash.
    fn length_scale(&self) -> f64 {
        let r = &self.record;
        let mut l = f64::INFINITY;
        let first = self.elements.torques.first().map_or(0.0, |t| t.h.mean.abs());
        for m in &r.meshes {
            // the mean mesh force if the first torque drove the mesh alone
            // (a series torque's mean: the time average of its series)
            let f = first / r.bodies[m.gear_a].base_radius;
            l = l.min(mesh::length_scale(m.b, f, m.km));
        }
        for p in &r.planetaries {
            // the mean sun-planet force if the first torque drove the sun alone, shared by the planets
            let f = first / (p.sun.radius * p.angles.len() as f64);
            for m in [&p.sun_planet, &p.ring_planet] {
                l = l.min(mesh::length_scale(m.b, f, m.km));
            }
        }
        if l.is_finite() {
            l
        } else {
            1e-6
        }
    }
}

/// Each element's switching functions.
struct SwitchingFunctions<'a, 'b, 'c>(&'a Eval<'b>, &'a mut ValsMut<'c>);

impl OnElement for SwitchingFunctions<'_, '_, '_> {
    #[inline(always)]
    fn on<E: Element>(&mut self, e: &E) {
        e.switching(self.0, self.1);
    }
}

/// Each element's observables, placed where their names are.
struct Observe<'a, 'b>(&'a Eval<'b>, &'a [usize], usize, &'a mut [f64]);

impl OnElement for Observe<'_, '_> {
    fn on<E: Element>(&mut self, e: &E) {
        let k = e.quantities().len();
        if k == 0 {
            return;
        }
        let mut vals = [0.0; 8];
        e.observe(self.0, &mut vals[..k]);
        for (&place, v) in self.1[self.2..self.2 + k].iter().zip(&vals) {
            self.3[place] = *v;
        }
        self.2 += k;
    }
}

#[cfg(test)]
impl Train {
    /// The observables in the given `mode`, from an evaluation of their own (what `observe` did
    /// with `mode_at`'s mode before it read the mode from its own evaluation).
    pub(super) fn observe_in(&self, t_run: f64, x: &[f64], mode: Mode, out: &mut [f64]) {
        struct Op<'a>(&'a mut [f64]);
        impl Operation for Op<'_> {
            type Out = ();
            fn run(self, tr: &Train, cx: &Eval) {
                tr.elements.each(Observe(cx, &tr.obs_places, 0, self.0));
            }
        }
        self.evaluate(t_run, x, Some(mode), Op(out));
    }
}

impl Model for Train {
    fn dim(&self) -> usize {
        2 * self.n
    }

    fn n_switch(&self) -> usize {
        self.n_switch
    }

    fn rhs(&self, t: f64, x: &[f64], mode: Mode, dx: &mut [f64]) {
        self.eval(t, x, Some(mode), dx);
    }

    /// The mode read from the state within the same evaluation (one pass over the elements).
    fn rhs_plain(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.eval(t, x, None, dx);
    }

    /// In closed form (`jacobian.rs`); a run-up train has none (directional differences).
    fn jvp(&self, t: f64, x: &[f64], mode: Mode, v: &[f64], out: &mut [f64]) -> bool {
        if self.runup.is_some() {
            return false;
        }
        self.tangent(t, x, mode, v, out);
        true
    }

    /// A train with beam shafts: their stiff elements cancel (a shaft turning nearly
    /// rigidly), and the directional difference of the forces loses digits at any
    /// state size (the tangent Lyapunov exponent's step size then collapses:
    /// 251371 steps over two periods of examples/geared_beam_rotor.toml at rtol
    /// 1e-10, 8159 with the closed form, the exponent equal to 8 digits); the closed
    /// form is exact. Lumped trains keep the difference below the state-size
    /// threshold (their results unchanged).
    fn jvp_everywhere(&self) -> bool {
        !self.elements.beams.is_empty()
    }

    fn switching(&self, t: f64, x: &[f64], g: &mut [f64]) {
        struct Switching<'a>(&'a mut [f64]);
        impl Operation for Switching<'_> {
            type Out = ();
            #[inline(always)]
            fn run(self, tr: &Train, cx: &Eval) {
                let mut g = ValsMut::new(&mut self.0[..tr.n_switch], tr.n_switch);
                tr.elements.each(SwitchingFunctions(cx, &mut g));
            }
        }
        self.evaluate(t, x, None, Switching(g));
    }

    fn switching_rates(&self, t: f64, x: &[f64], g: &mut [f64], gdot: &mut [f64]) -> bool {
        struct Each<'a, 'b, 'c>(&'a Eval<'b>, &'a mut ValsMut<'c>, &'a mut ValsMut<'c>);
        impl OnElement for Each<'_, '_, '_> {
            #[inline(always)]
            fn on<E: Element>(&mut self, e: &E) {
                e.switching_rates(self.0, self.1, self.2);
            }
        }
        struct Rates<'a>(&'a mut [f64], &'a mut [f64]);
        impl Operation for Rates<'_> {
            type Out = ();
            #[inline(always)]
            fn run(self, tr: &Train, cx: &Eval) {
                let ns = tr.n_switch;
                let (mut g, mut gdot) = (ValsMut::new(&mut self.0[..ns], ns), ValsMut::new(&mut self.1[..ns], ns));
                tr.elements.each(Each(cx, &mut g, &mut gdot));
            }
        }
        self.evaluate(t, x, None, Rates(g, gdot));
        true
    }

    fn switching_gradient(&self, t_run: f64, x: &[f64], i: usize, grad: &mut [f64]) -> f64 {
        // the element that registered function i gives it (the excitations at the
        // excitation time, their rates times its rate)
        struct Gradient<'a, 'b>(&'a Eval<'b>, usize, &'a mut [f64], f64);
        impl OnElement for Gradient<'_, '_> {
            fn on<E: Element>(&mut self, e: &E) {
                let (first, count) = e.switches();
                if (first..first + count).contains(&self.1) {
                    self.3 = e.switching_gradient(self.0, self.1 - first, self.2);
                }
            }
        }
        struct Op<'a>(usize, &'a mut [f64]);
        impl Operation for Op<'_> {
            type Out = f64;
            fn run(self, tr: &Train, cx: &Eval) -> f64 {
                tr.elements.each(Gradient(cx, self.0, self.1, 0.0)).3
            }
        }
        grad.iter_mut().for_each(|g| *g = 0.0);
        self.evaluate(t_run, x, None, Op(i, grad))
    }

    fn contact_surface(&self, i: usize) -> usize {
        self.switch_roles[i].0
    }

    fn time_phase(&self, t_run: f64) -> u32 {
        struct Phase(f64, u32);
        impl OnElement for Phase {
            #[inline(always)]
            fn on<E: Element>(&mut self, e: &E) {
                self.1 |= e.time_phase(self.0);
            }
        }
        let t = self.clock(t_run, None).tau;
        self.elements.each(Phase(t, self.runup_phase(t_run))).1
    }

    fn next_time_break(&self, t: f64) -> f64 {
        if let Some(r) = &self.runup {
            return self.runup_next_break(r, t).min(self.series_break(t));
        }
        self.next_excitation_break(t).min(self.series_break(t))
    }

    fn time_span(&self) -> (f64, f64) {
        self.series_span()
    }

    fn state_scale(&self, scale: &mut [f64]) {
        let l = self.length_scale();
        let wm = self.mesh_laws().map(|m| m.stiffness.wm).fold(0.0, f64::max);
        let wm = if wm > 0.0 { wm } else { self.w_ref };
        let n = self.n;
        for b in &self.elements.bodies {
            if let Some((ix, iy)) = b.xy {
                scale[ix] = l;
                scale[iy] = l;
            }
            scale[b.th] = l / b.radius;
            if let Some(s) = &b.spatial {
                // the axial displacement a length, the tilts a length over the radius
                scale[s.iz] = l;
                scale[s.irx] = l / b.radius;
                scale[s.iry] = l / b.radius;
            }
        }
        for s in &self.elements.beams {
            // a beam node's tilts: a length over the shaft's length
            let len: f64 = self.record.shafts[s.index].beam.as_ref().map_or(1.0, |b| b.elements.iter().map(|e| e.length).sum());
            // (after an axial node's z, a length: x, y, z, rx, ry, th)
            let z = s.nd - super::record::BEAM_NODE_DOFS;
            for node in 0..s.nodes {
                let o = s.offset + s.starts[node];
                if z == 1 {
                    scale[o + 2] = l;
                }
                if s.tilts[node] {
                    scale[o + 2 + z] = l / len;
                    scale[o + 3 + z] = l / len;
                }
            }
            // a reduced shaft's modal coordinates: lengths (modes normalized to the shaft's mass, `beam/reduction.rs`)
            for j in 0..s.modes {
                scale[s.offset + s.starts[s.nodes] + j] = l;
            }
        }
        for (p, st) in self.record.planetaries.iter().zip(&self.elements.stages) {
            for (k, slot) in scale[st.offset..st.offset + p.dofs()].chunks_mut(3).enumerate() {
                let r = if k < 3 { p.central(k).radius } else { p.planet.base_radius };
                slot.copy_from_slice(&[l, l, l / r]);
            }
        }
        for i in 0..n {
            scale[n + i] = scale[i] * wm;
        }
    }

    fn remove_neutral(&self, v: &mut [f64]) {
        // the rigid rotation of the train, th_i = ratio_i s, and its rate:
        // pin the reference body's rotation along that direction (none when a
        // turning stage member is held by a torsional support: no rigid rotation)
        if self.restrained {
            return;
        }
        // a prescribed rotation: no rigid rotation; the kinematic body's own components
        // influence nothing (its motion is given)
        if let Some(k) = &self.kinematic {
            v[k.th] = 0.0;
            v[self.n + k.th] = 0.0;
            return;
        }
        for off in [0, self.n] {
            let a = v[off + self.ref_th];
            for &(i, r) in &self.neutral {
                v[off + i] -= a * r;
            }
        }
    }

    fn state_names(&self) -> Vec<String> {
        let mut names = self.dof_names.clone();
        for d in &self.dof_names {
            let (body, q) = d.rsplit_once('.').expect("DOF names are NAME.q");
            names.push(format!("{body}.d{q}"));
        }
        names
    }

    fn observable_names(&self) -> Vec<String> {
        self.observables.iter().map(|(name, _)| name.clone()).collect()
    }

    fn observe(&self, t_run: f64, x: &[f64], out: &mut [f64]) {
        struct Op<'a>(&'a mut [f64]);
        impl Operation for Op<'_> {
            type Out = ();
            fn run(self, tr: &Train, cx: &Eval) {
                // the mode as `mode_at` reads it (the signs of the switching functions, the time
                // phase), from this same evaluation: the excitation clock and the speed groups'
                // sin_cos once (a run-up's ramp bit is the clock's own, so the evaluation is the same)
                let ns = tr.n_switch;
                assert!(ns <= MAX_SWITCH, "a model has at most {MAX_SWITCH} switching functions, this one {ns}");
                let mut g = [0.0f64; MAX_SWITCH];
                tr.elements.each(SwitchingFunctions(cx, &mut ValsMut::new(&mut g[..ns], ns)));
                let mode = Mode::of(&g[..ns], tr.time_phase(cx.t_run));
                let cx = Eval { mode: Some(mode), ..*cx };
                tr.elements.each(Observe(&cx, &tr.obs_places, 0, self.0));
            }
        }
        self.evaluate(t_run, x, None, Op(out));
    }
}
