//! Assembly of a validated [`TrainRecord`] into its elements
//! ([`super::elements`]): the DOF map, one body element per body, the
//! bearings and shafts, one mesh element per mesh (the parallel meshes, then
//! each stage's sun-planet and ring-planet meshes), each stage's inertia,
//! supports and planet bearings and carrier-rotation terms, the torques; and
//! the registrations: each mesh's switching functions and time-phase bit, each
//! named stiffness contribution's slot, each eccentric body's slot, each
//! observable's place.

use super::elements::body::Spatial;
use super::elements::{Assembly, BodyEl, Element, Elements, MeshLaw, OnElement, Registry, StageEl, StiffnessKey};
use super::kinematics::{senses, speed_ratios};
use super::planetary::{stage_elements, stage_mass};
use super::ratio::Ratio;
use super::record::{BodyKind, TrainRecord};
use crate::error::Result;
use std::f64::consts::PI;

/// The assembled train (see [`crate::train`]).
#[derive(Clone, Debug)]
pub struct Train {
    pub record: TrainRecord,
    /// Number of position DOFs (the state has twice as many components).
    pub n: usize,
    /// The elements, one list per kind.
    pub elements: Elements,
    /// The speeds (rad/s) whose `sin_cos(w t)` an eccentric body or a torque needs, one per group.
    pub groups: Vec<f64>,
    /// Reference speed (rad/s).
    pub w_ref: f64,
    /// Labels of the position DOFs (`NAME.x`, `NAME.y`, `NAME.th`).
    pub dof_names: Vec<String>,
    /// Period of the Poincare section (s): the record's, or the common period of the excitations.
    pub(super) poincare: f64,
    /// Each mesh's label in the observable names: `j` for parallel mesh `j`,
    /// the element name for a stage's (`planetary[0].sun_planet[1]`).
    pub mesh_labels: Vec<String>,
    /// The names of the stiffness contributions of the linearization, by slot
    /// (`bearings[i]`, `shafts[i]`, `meshes[j]`, then each stage's elements).
    pub element_names: Vec<String>,
    /// The observables: names (`delta[0]`) with units, quantity by quantity over the
    /// elements that have it; and for each element (in visiting order) and each of its
    /// quantities, the place of its value.
    pub observables: Vec<(String, &'static str)>,
    pub(super) obs_places: Vec<usize>,
    /// Number of switching functions; each one's contact surface (its mesh) and side
    /// (0: `delta - b`, 1: `delta + b`).
    pub(super) n_switch: usize,
    pub(super) switch_roles: Vec<(usize, usize)>,
    /// Number of eccentric bodies, and a copy of each (their geometry is computed
    /// first in every evaluation); the capacity of an evaluation's scratch (speed
    /// groups and eccentric bodies, `rhs.rs`).
    pub(super) eccentric: usize,
    pub(super) eccentric_bodies: Vec<BodyEl>,
    pub(super) capacity: usize,
    /// The rotation index of the reference member (a body or a stage's member).
    pub ref_th: usize,
    /// The rigid rotation of the train at the nominal kinematics (the neutral
    /// direction), its nonzero position entries: `(dof, value)` with 1 at the
    /// reference's rotation.
    pub neutral: Vec<(usize, f64)>,
    /// Whether a turning member of a stage has a torsional support to ground
    /// (`kt > 0` beside the held member: a drive holding its speed): then the
    /// train has no rigid rotation, the static balance needs no torque balance
    /// and nothing is neutral.
    pub restrained: bool,
    /// A prescribed run-up of the reference speed (`runup.rs`; None: constant speed).
    pub runup: Option<super::clock::Runup>,
    /// The body whose rotation a torque with `law = 'speed'` prescribes (None: every body
    /// follows its equation of motion): its acceleration is the prescribed one, its torque
    /// the reaction, and the train has no rigid rotation.
    pub kinematic: Option<super::elements::torque::Prescribed>,
    /// Whether an element has time breaks in the run's own time (a measured torque history).
    pub(super) series: bool,
}

/// The scratch capacities an evaluation chooses from (`rhs.rs`): the smallest
/// that holds the train's speed groups and eccentric bodies.
pub(super) const CAPACITIES: [usize; 3] = [4, 16, super::record::MAX_BODIES];

impl Train {
    /// Validates the record, computes the kinematics and assembles the model.
    pub fn new(record: TrainRecord) -> Result<Self> {
        record.validate()?;
        let ratios = speed_ratios(&record)?;
        let senses = senses(&record)?;
        let w_ref = 2.0 * PI * record.speed_rpm / 60.0;
        // the speed groups: the speeds whose sin_cos(w t) an evaluation computes once
        let mut groups: Vec<f64> = Vec::new();
        let mut group_of = |w: f64| match groups.iter().position(|&g| g == w) {
            Some(k) => k,
            None => {
                groups.push(w);
                groups.len() - 1
            }
        };
        let mut bodies = Vec::with_capacity(record.bodies.len());
        let mut dof_names = Vec::new();
        let (mut n, mut eccentric) = (0, 0);
        for (index, (b, &ratio)) in record.bodies.iter().zip(&ratios).enumerate() {
            let w = if ratio == Ratio::ONE { w_ref } else { w_ref * ratio.num as f64 / ratio.den as f64 };
            let on_beam = record.beam_of(index).is_some();
            let xy = if b.lateral {
                dof_names.push(format!("{}.x", b.name));
                dof_names.push(format!("{}.y", b.name));
                n += 2;
                Some((n - 2, n - 1))
            } else {
                None
            };
            if on_beam {
                // a beam node's tilts between its lateral DOFs and its rotation (`beam.rs`),
                // after its axial displacement on a shaft with axial = true
                if record.node_has_z(index) {
                    dof_names.push(format!("{}.z", b.name));
                    n += 1;
                }
                // (a reduced shaft's kept node without them: its tilts condensed with the interior)
                if record.node_has_tilts(index) {
                    dof_names.push(format!("{}.rx", b.name));
                    dof_names.push(format!("{}.ry", b.name));
                    n += 2;
                }
            }
            // a spatial body's axial displacement and tilts between its lateral DOFs and its rotation
            let spatial = b.spatial.map(|id| {
                dof_names.extend(["z", "rx", "ry"].map(|q| format!("{}.{q}", b.name)));
                n += 3;
                Spatial { iz: n - 3, irx: n - 2, iry: n - 1, id, inv_id: 1.0 / id, spin_j: senses[index] * b.j * w }
            });
            dof_names.push(format!("{}.th", b.name));
            n += 1;
            let (group, slot) = if b.rho != 0.0 {
                eccentric += 1;
                (group_of(w), eccentric - 1)
            } else {
                (usize::MAX, usize::MAX)
            };
            bodies.push(BodyEl {
                index,
                th: n - 1,
                xy,
                w,
                ratio,
                group,
                slot,
                inv_j: 1.0 / b.j,
                inv_m: if b.lateral && !on_beam { 1.0 / b.mass } else { 0.0 },
                mass: if b.lateral { b.mass } else { 0.0 },
                rho: b.rho,
                sense: senses[index],
                rho_s: senses[index] * b.rho,
                m_rho: if b.lateral { b.mass * b.rho } else { 0.0 },
                rho_phase: b.rho_phase.sin_cos(),
                has_rho_phase: b.rho_phase != 0.0,
                weight: if b.lateral && !on_beam { b.mass * record.g } else { 0.0 },
                radius: radius(&record, index),
                beam: on_beam,
                spatial,
            });
            // a reduced beam shaft's modal coordinates follow its last kept node (`beam.rs`)
            if let Some((k, node)) = record.beam_of(index) {
                let spec = record.shafts[k].beam.as_ref().expect("a beam");
                if node + 1 == spec.node_bodies() {
                    dof_names.extend((1..=spec.modal_dofs()).map(|j| format!("{}.mode{j}", spec.name)));
                    n += spec.modal_dofs();
                }
            }
        }
        let mut stages = Vec::with_capacity(record.planetaries.len());
        let nb = record.bodies.len();
        for (s, p) in record.planetaries.iter().enumerate() {
            let o = nb + 3 * s;
            let mass = stage_mass(p);
            let inv_mass = mass.iter().map(|m| 1.0 / m).collect();
            // its elements' names in the linearization, those without stiffness or damping too
            let names = stage_elements(p, s).into_iter().enumerate().map(|(k, el)| ((3, s, k), el.name)).collect();
            stages.push(StageEl { offset: n, mass, inv_mass, ratios: [ratios[o], ratios[o + 1], ratios[o + 2]], names });
            dof_names.extend(p.labels());
            n += p.dofs();
        }
        let rotor_th = |i: usize| if i < nb { bodies[i].th } else { stages[(i - nb) / 3].offset + 3 * ((i - nb) % 3) + 2 };
        let ref_th = rotor_th(record.reference_body);
        let neutral = neutral_direction(&record, &bodies, &stages, ref_th);
        let restrained = record
            .planetaries
            .iter()
            .zip(&stages)
            .any(|(p, st)| (0..3).any(|k| p.central(k).kt > 0.0 && st.ratios[k] != Ratio::ZERO));
        // every kind builds its elements from the record (each in its own file), then
        // they register their switching functions and time-phase bits in visiting order
        let mut asm = Assembly { record: &record, ratios: &ratios, w_ref, bodies: &bodies, stages: &stages, groups };
        let mut elements = Elements::from_record(&mut asm)?;
        let groups = asm.groups;
        let mut reg = Registry::default();
        elements.register(&mut reg);
        let switch_roles = reg.roles;
        // the named stiffness contributions in the record's order (the order the
        // linearization lists and sums them)
        struct Names(Vec<(StiffnessKey, String)>);
        impl OnElement for Names {
            fn on<E: Element>(&mut self, e: &E) {
                e.stiffness_names(&mut self.0);
            }
        }
        let mut named = elements.each(Names(Vec::new())).0;
        named.sort_by(|a, b| a.0.cmp(&b.0));
        let mut element_names: Vec<String> = Vec::with_capacity(named.len());
        for (_, name) in named {
            if !element_names.contains(&name) {
                element_names.push(name);
            }
        }
        let eccentric_bodies: Vec<BodyEl> = elements.bodies.iter().filter(|b| b.eccentric()).cloned().collect();
        let kinematic = elements.torques.iter().find_map(|t| t.prescribed());
        if let Some(k) = &kinematic {
            if bodies[k.body].ratio == Ratio::ZERO || restrained {
                let i = record.torques.iter().position(|t| t.body == k.body && matches!(t.law, super::record::TorqueLaw::Speed { .. })).unwrap_or(0);
                let why = if restrained {
                    "allowed in a train with a rigid rotation (a turning stage member with a torsional support kt > 0 already holds the speed)"
                } else {
                    "allowed on a body that turns (its nominal speed is 0: nothing the prescribed speed could drive)"
                };
                return Err(super::checks::invalid(&format!("torque[{i}]"), "law", "'speed'", why));
            }
            // at a beam node: the shaft's block solves its other DOFs with this one held (`beam.rs`, `Held`)
            if let Some(b) = elements.beams.iter_mut().find(|b| (b.offset..b.offset + b.nb).contains(&k.th)) {
                b.hold(k.th - b.offset, Some(*k))?;
            }
        }
        let mesh_labels: Vec<String> =
            elements.meshes.iter().map(|m| m.law.label.clone()).chain(elements.stage_meshes.iter().map(|m| m.law.label.clone())).collect();
        let need = groups.len().max(eccentric);
        let capacity = *CAPACITIES.iter().find(|&&c| c >= need).expect("at most MAX_BODIES bodies");
        let (observables, obs_places) = observables(&elements);
        // the hot loops read the train's vectors at the elements' indices unchecked
        // (elements/dofs.rs): every index must be in range, or the train is refused
        struct Within(usize, usize, usize, bool);
        impl OnElement for Within {
            fn on<E: Element>(&mut self, e: &E) {
                self.3 &= e.indices_within(self.0, self.1, self.2);
            }
        }
        if !elements.each(Within(n, eccentric, groups.len(), true)).3 || !eccentric_bodies.iter().all(|b| b.indices_within(n, eccentric, groups.len())) {
            return Err(crate::GearError::InvalidArgument(format!("train assembly: an element refers to a DOF outside the train's {n} (an assembly error)")));
        }
        let mut train = Self {
            record,
            n,
            elements,
            groups,
            w_ref,
            dof_names,
            poincare: 0.0,
            mesh_labels,
            element_names,
            observables,
            obs_places,
            n_switch: switch_roles.len(),
            switch_roles,
            eccentric,
            eccentric_bodies,
            capacity,
            ref_th,
            neutral,
            restrained,
            runup: None,
            kinematic,
            series: false,
        };
        train.series = train.elements.torques.iter().any(|t| t.series.is_some());
        train.poincare = train.common_excitation_period()?;
        Ok(train)
    }

    /// Reference speed's revolution period (s).
    pub fn revolution_period(&self) -> f64 {
        2.0 * PI / self.w_ref
    }

    /// Period of the Poincare section (s): the common period of all
    /// excitations, or the record's `poincare_period`.
    pub fn excitation_period(&self) -> f64 {
        self.poincare
    }

    /// Number of backlash meshes (the parallel ones, then the stages').
    pub fn mesh_count(&self) -> usize {
        self.elements.meshes.len() + self.elements.stage_meshes.len()
    }

    /// The law of mesh `j` (parallel meshes first, then the stages').
    pub fn mesh_law(&self, j: usize) -> &MeshLaw {
        let e = &self.elements;
        match e.meshes.get(j) {
            Some(m) => &m.law,
            None => &e.stage_meshes[j - e.meshes.len()].law,
        }
    }

    /// The laws of every mesh, in mesh order.
    pub fn mesh_laws(&self) -> impl Iterator<Item = &MeshLaw> + '_ {
        self.elements.meshes.iter().map(|m| &m.law).chain(self.elements.stage_meshes.iter().map(|m| &m.law))
    }

    /// The switching functions of each rolling bearing's elements: `(first, count)`.
    pub fn rolling_switches(&self) -> Vec<(usize, usize)> {
        self.elements.rolling_bearings.iter().map(|b| b.switches()).collect()
    }

    /// Period of mesh 0 (s; the reference revolution period without meshes).
    pub fn mesh_period(&self) -> f64 {
        self.mesh_laws().next().map_or(self.revolution_period(), |m| m.stiffness.tm)
    }

    /// The first time break of the series torques after `t` (their sample instants
    /// with linear interpolation); `f64::INFINITY` without.
    pub(super) fn series_break(&self, t: f64) -> f64 {
        struct Next(f64, f64);
        impl OnElement for Next {
            #[inline(always)]
            fn on<E: Element>(&mut self, e: &E) {
                if E::TIME_BREAKS {
                    self.1 = self.1.min(e.next_time_break(self.0));
                }
            }
        }
        if !self.series {
            return f64::INFINITY;
        }
        self.elements.each(Next(t, f64::INFINITY)).1
    }

    /// The span every series torque covers (the intersection of their spans).
    pub fn series_span(&self) -> (f64, f64) {
        self.elements
            .torques
            .iter()
            .filter_map(|tq| tq.series.as_ref())
            .map(|s| s.span())
            .fold((f64::NEG_INFINITY, f64::INFINITY), |(a, b), (c, d)| (a.max(c), b.min(d)))
    }
}

/// The observables of the elements: every quantity (in the order they first
/// appear) over all elements that have it, named `quantity[label]`; and each
/// element's places (visiting order, its quantities in its order).
fn observables(els: &Elements) -> (Vec<(String, &'static str)>, Vec<usize>) {
    struct Collect(Vec<(&'static str, &'static str, String)>);
    impl OnElement for Collect {
        fn on<E: Element>(&mut self, e: &E) {
            for &(q, unit) in e.quantities() {
                self.0.push((q, unit, e.label().to_string()));
            }
        }
    }
    let all = els.each(Collect(Vec::new())).0;
    let mut order: Vec<&str> = Vec::new();
    for (q, ..) in &all {
        if !order.contains(q) {
            order.push(q);
        }
    }
    let mut names = Vec::with_capacity(all.len());
    let mut places = vec![0; all.len()];
    for q in order {
        for (k, (qq, unit, label)) in all.iter().enumerate().filter(|(_, (qq, ..))| *qq == q) {
            places[k] = names.len();
            names.push((format!("{qq}[{label}]"), *unit));
        }
    }
    (names, places)
}

/// The radius that converts a rotation of body `i` into a length: its base
/// radius for a gear, else the base radius of the gear its shafts lead to (a
/// stage's member: its radius; 1 m without).
fn radius(r: &TrainRecord, i: usize) -> f64 {
    let mut seen = vec![false; r.rotor_count()];
    let mut stack = vec![i];
    while let Some(k) = stack.pop() {
        if seen[k] {
            continue;
        }
        seen[k] = true;
        if k >= r.bodies.len() {
            // a stage's sun, ring or carrier: its radius
            let s = k - r.bodies.len();
            return r.planetaries[s / 3].central(s % 3).radius;
        }
        if r.bodies[k].base_radius > 0.0 && r.bodies[k].kind == BodyKind::Gear {
            return r.bodies[k].base_radius;
        }
        for (a, b, _) in r.speed_links() {
            if let Some(b) = b {
                if a == k {
                    stack.push(b);
                } else if b == k {
                    stack.push(a);
                }
            }
        }
    }
    1.0
}

/// The rigid rotation of the train (see [`Train::neutral`]): every body's
/// rotation by its speed ratio; in a stage the sun, ring and carrier by
/// theirs, each planet's rotation by its signed speed ratio and its
/// tangential coordinate by the carrier radius times the carrier's (the
/// planet centres travel with the carrier), so that no element is strained.
fn neutral_direction(r: &TrainRecord, bodies: &[BodyEl], stages: &[StageEl], ref_th: usize) -> Vec<(usize, f64)> {
    let mut out: Vec<(usize, f64)> = bodies.iter().map(|b| (b.th, b.ratio.value())).collect();
    for (p, st) in r.planetaries.iter().zip(stages) {
        let o = st.offset;
        for k in 0..3 {
            out.push((o + 3 * k + 2, st.ratios[k].value()));
        }
        let wc = st.ratios[2].value();
        for n in 0..p.angles.len() {
            let q = o + 9 + 3 * n;
            out.push((q + 1, p.carrier.radius * wc));
            out.push((q + 2, p.planet_speed_signed(&st.ratios)));
        }
    }
    // the reference's entry is 1 (its ratio), exactly
    debug_assert!(out.iter().any(|&(i, v)| i == ref_th && v == 1.0));
    out
}
