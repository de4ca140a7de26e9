//! The elements a train is made of, one file per kind, behind one interface
//! ([`Element`]): each element says which DOFs it acts on (the indices it was
//! assembled with), adds its forces to the right-hand side, its tangent (for
//! the Jacobian-vector product) and its force Jacobian (for the full
//! Jacobian), its linear matrices (mass, stiffness, damping, the gyroscopic,
//! centripetal and circulatory terms) for the modes and the statics, its mean
//! loads, its switching functions (as many as it registers), its time breaks
//! and its observables (names and units).
//!
//! The kinds, in the order every loop visits them (the `kinds!` list below):
//!
//! | kind | file | what |
//! |---|---|---|
//! | `bodies` | [`body`] | a rigid body: rotation, lateral DOFs, eccentric mass (inertia) |
//! | `spatial` | [`spatial`] | a spatial body's axial and tilting DOFs with their gyroscopic coupling (inertia) |
//! | `stages` | [`stage`] | the members of a planetary stage (their diagonal inertia) |
//! | `meshes` | [`mesh`] | a backlash mesh between two bodies, spur or helical ([`mesh::Helical`]; [`mesh::MeshLaw`]: the law both mesh kinds share) |
//! | `stage_meshes` | [`stage_mesh`] | a sun-planet or ring-planet mesh of a stage (a gradient row) |
//! | `shafts` | [`shaft`] | a torsional spring-damper between two rotations, or to ground |
//! | `beams` | [`beam`] | a finite-element beam shaft over its nodes' DOFs (inertia: its mass block, factored once) |
//! | `bearings` | [`bearing`] | a lateral support of a body or a beam node (cross-coupled, tilting, speed-dependent coefficients) |
//! | `rolling_bearings` | [`rolling`] | the rolling elements' Hertzian contacts of a ball or roller bearing (one switching function each) |
//! | `springs` | [`spring`] | a spring-damper along a gradient row (a stage's supports and planet bearings) |
//! | `couplings` | [`coupling`] | a flexible coupling between two beam nodes or a node and a lateral body |
//! | `rotation` | [`rotation`] | the carrier-rotation terms of a stage |
//! | `torques` | [`torque`] | a torque on a body's rotation (harmonic law or measured history) |
//! | `unbalances` | [`unbalance`] | an unbalance `me` turning with a lateral body: its centrifugal force on the body's `x, y` |
//!
//! The right-hand side, the tangent, the force Jacobian, the linearization,
//! the mean loads, the switching functions and the observables are each one
//! loop over the elements: [`Elements::visit`] calls a [`Visitor`] with each
//! kind's list in turn; the visitor is generic over the kind, so every call
//! is static and inlined (no virtual calls, no allocation in the hot loops).
//! The forces are visited in the order above; then the inertia elements turn
//! the forces on their DOFs into accelerations ([`Element::accelerate`]).
//!
//! Adding an element kind: docs/architecture.md, "Adding an element kind".

pub mod beam;
pub mod bearing;
pub mod body;
pub mod coupling;
pub mod dofs;
pub mod mesh;
pub mod rolling;
pub mod rolling_defect;
pub mod rotation;
pub mod shaft;
pub mod spatial;
pub mod spring;
pub mod stage;
pub mod stage_mesh;
pub mod torque;
pub mod unbalance;

pub use beam::BeamEl;
pub use bearing::BearingEl;
pub use body::BodyEl;
pub use coupling::CouplingEl;
pub use dofs::{Vals, ValsMut};
pub use mesh::{MeshEl, MeshLaw};
pub use rolling::RollingEl;
pub use rotation::RotationEl;
pub use shaft::ShaftEl;
pub use spatial::SpatialEl;
pub use spring::{SparseRow, SpringEl};
pub use stage::StageEl;
pub use stage_mesh::StageMeshEl;
pub use torque::TorqueEl;
pub use unbalance::UnbalanceEl;

use crate::error::Result;
use crate::model::Mode;
use crate::train::ratio::Ratio;
use crate::train::record::TrainRecord;

/// Rotating geometry of an eccentric body at one instant: sin and cos of its
/// mass-centre angle `phi + rho_phase` and `phi' = w + th'`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Spin {
    pub s: f64,
    pub c: f64,
    pub dphi: f64,
}

/// Tangent of a body's rotating geometry along a direction: d(sin), d(cos) of
/// its mass-centre angle and d(phi').
#[derive(Clone, Copy, Debug, Default)]
pub struct SpinTangent {
    pub ds: f64,
    pub dc: f64,
    pub ddphi: f64,
}

/// What the elements read at one evaluation of the right-hand side.
#[derive(Clone, Copy)]
pub struct Eval<'a> {
    /// The run's own time (a measured torque history runs in it).
    pub t_run: f64,
    /// The excitation time (`t_run` itself without a run-up, `runup.rs`) and its rate.
    pub t: f64,
    pub rate: f64,
    /// Whether the train runs up; the run-up's reference acceleration (rad/s^2; 0
    /// without) and its kinematic body (`usize::MAX`: none).
    pub runup: bool,
    pub alpha: f64,
    pub kinematic: usize,
    /// Positions and rates (the state is `[q, v]`).
    pub q: Vals<'a>,
    pub v: Vals<'a>,
    /// The frozen mode, or None: each element reads its own piece of the mode from the state.
    pub mode: Option<Mode>,
    /// sin and cos of `w t` of each speed group (the speeds an eccentric body or a torque needs).
    pub sg: &'a [(f64, f64)],
    /// The rotating geometry of each eccentric body, by its slot.
    pub spin: &'a [Spin],
}

impl Eval<'_> {
    /// The rotating geometry of the eccentric body in `slot`.
    #[inline(always)]
    pub fn spin(&self, slot: usize) -> Spin {
        debug_assert!(slot < self.spin.len());
        // SAFETY: slots are below the scratch's capacity (`dofs.rs`)
        unsafe { *self.spin.get_unchecked(slot) }
    }

    /// sin and cos of `w t` of speed group `g`.
    #[inline(always)]
    pub fn sg(&self, g: usize) -> (f64, f64) {
        debug_assert!(g < self.sg.len());
        // SAFETY: groups are below the scratch's capacity (`dofs.rs`)
        unsafe { *self.sg.get_unchecked(g) }
    }
}

/// A direction `(u, w)` (positions, rates) and the tangent of the eccentric
/// bodies' geometry along it, for the Jacobian-vector product.
#[derive(Clone, Copy)]
pub struct Tangent<'a> {
    pub u: Vals<'a>,
    pub w: Vals<'a>,
    pub dspin: &'a [SpinTangent],
}

impl Tangent<'_> {
    /// The tangent of the geometry of the eccentric body in `slot`.
    #[inline(always)]
    pub fn dspin(&self, slot: usize) -> SpinTangent {
        debug_assert!(slot < self.dspin.len());
        // SAFETY: slots are below the scratch's capacity (`dofs.rs`)
        unsafe { *self.dspin.get_unchecked(slot) }
    }
}

/// The linear parts every element adds its share to (dense `n x n`, row-major).
#[derive(Clone, Debug)]
pub struct LinearParts {
    pub n: usize,
    pub mass: Vec<f64>,
    pub damping: Vec<f64>,
    /// The names of the stiffness contributions (in the record's order,
    /// [`Element::stiffness_names`]) and each one's stiffness.
    pub names: Vec<String>,
    pub stiffness: Vec<Vec<f64>>,
    pub gyroscopic: Vec<f64>,
    pub centripetal: Vec<f64>,
    pub circulatory: Vec<f64>,
}

impl LinearParts {
    /// Zero matrices over `n` DOFs with the named stiffness contributions `names`.
    pub fn new(n: usize, names: Vec<String>) -> Self {
        let zero = || vec![0.0; n * n];
        let stiffness = vec![zero(); names.len()];
        Self { n, mass: zero(), damping: zero(), names, stiffness, gyroscopic: zero(), centripetal: zero(), circulatory: zero() }
    }

    /// The stiffness contribution named `name`.
    pub fn stiffness_of(&mut self, name: &str) -> &mut [f64] {
        let k = self.names.iter().position(|m| m == name).unwrap_or_else(|| panic!("the element '{name}' has a stiffness slot"));
        &mut self.stiffness[k]
    }
}

/// Where a stiffness contribution sits in the record's order (the order the
/// linearization lists and sums them): its section (0 bearings, 1 shafts, 2
/// meshes, 3 planetary stages, ...) and its place there.
pub type StiffnessKey = (u8, usize, usize);

/// What the assembly hands each kind to build its elements from the record
/// ([`FromRecord`]): the record, the kinematics, the inertia elements (the DOF
/// map) and the speed groups (the speeds whose `sin_cos(w t)` an evaluation
/// computes once).
pub struct Assembly<'a> {
    pub record: &'a TrainRecord,
    /// Each rotating member's speed ratio (the bodies, then each stage's sun, ring, carrier).
    pub ratios: &'a [Ratio],
    /// The reference speed (rad/s).
    pub w_ref: f64,
    pub bodies: &'a [BodyEl],
    pub stages: &'a [StageEl],
    pub groups: Vec<f64>,
}

impl Assembly<'_> {
    /// The rotation index of rotating member `i` (a body, or by the extended index a stage's sun, ring, carrier).
    pub fn rotor_th(&self, i: usize) -> usize {
        let nb = self.bodies.len();
        if i < nb {
            self.bodies[i].th
        } else {
            self.stages[(i - nb) / 3].offset + 3 * ((i - nb) % 3) + 2
        }
    }

    /// The speed group of the speed `w` (rad/s), a new one if no group has it.
    pub fn group_of(&mut self, w: f64) -> usize {
        match self.groups.iter().position(|&g| g == w) {
            Some(k) => k,
            None => {
                self.groups.push(w);
                self.groups.len() - 1
            }
        }
    }
}

/// A kind's elements built from the record.
pub trait FromRecord: Sized {
    fn from_record(a: &mut Assembly) -> Result<Vec<Self>>;
}

/// The registrations of the elements, made once in visiting order
/// ([`Element::register`]): switching functions, time-phase bits and contact
/// surfaces are numbered as the elements ask for them.
#[derive(Clone, Debug, Default)]
pub struct Registry {
    /// Each switching function's contact surface and its side on it.
    pub roles: Vec<(usize, usize)>,
    /// Time-phase bits handed out.
    pub bits: u32,
    /// Contact surfaces handed out.
    pub surfaces: usize,
}

impl Registry {
    /// `count` switching functions on one new contact surface: the first one's index.
    pub fn switches(&mut self, count: usize) -> usize {
        let first = self.roles.len();
        self.roles.extend((0..count).map(|side| (self.surfaces, side)));
        self.surfaces += 1;
        first
    }

    /// One bit of the mode's time phase.
    pub fn phase_bit(&mut self) -> u32 {
        self.bits += 1;
        self.bits - 1
    }
}

/// Adds `k (e_i - e_j)(e_i - e_j)^T` (j = None: ground) to `a` (`n x n`).
pub fn add_spring(a: &mut [f64], n: usize, i: usize, j: Option<usize>, k: f64) {
    a[i * n + i] += k;
    if let Some(j) = j {
        a[j * n + j] += k;
        a[i * n + j] -= k;
        a[j * n + i] -= k;
    }
}

/// The piecewise-linear static law of an element with contact sides (a mesh):
/// linear at its mean stiffness `km` along the gradient `row` of its deflection
/// `delta = row . q - e_m`, preloaded by `km (e_m + side b)` on the side its mean
/// force loads (static equilibrium, `statics.rs`).
pub struct ContactLaw<'a> {
    pub row: Vec<f64>,
    pub law: &'a MeshLaw,
}

/// What an element of a train gives. Every method has a default (the element
/// takes no part), so a kind implements only what it has.
///
/// Indices: an element holds the indices of the DOFs it acts on (assembled
/// once, `assembly.rs`); `f`, `df`, `g` are the train's whole vectors. The hot
/// methods read and write them without bounds checks ([`dofs`]): every kind
/// says whether its indices are in range ([`Element::indices_within`]; no
/// default, the assembly refuses a train whose elements fail it).
pub trait Element {
    /// Whether every DOF index it holds is below `n`, every eccentric slot
    /// below `slots` and every speed group below `groups`.
    fn indices_within(&self, n: usize, slots: usize, groups: usize) -> bool;

    /// Adds its generalized forces at `cx` to `f` (over the position DOFs).
    #[inline(always)]
    fn add_forces(&self, _cx: &Eval, _f: &mut ValsMut) {}

    /// Adds its forces to `f` and their derivative along `tg` to `df` (in the
    /// frozen mode of `cx`); the forces feed the eccentric bodies' blocks.
    #[inline(always)]
    fn add_tangent(&self, _cx: &Eval, _tg: &Tangent, _f: &mut ValsMut, _df: &mut ValsMut) {}

    /// Adds the derivatives of its generalized forces with respect to the
    /// positions and the rates to `dq` and `dv` (`n x n`, row-major: row = force,
    /// column = state), in the frozen mode of `cx`.
    fn add_force_jacobian(&self, _cx: &Eval, _dq: &mut [f64], _dv: &mut [f64]) {}

    /// An inertia element: turns the forces on its DOFs into accelerations, in place.
    #[inline(always)]
    fn accelerate(&self, _cx: &Eval, _f: &mut ValsMut) {}

    /// The tangent of [`Element::accelerate`]: `df` (the forces' tangent) into the
    /// accelerations' tangent in place, `f` the forces themselves.
    #[inline(always)]
    fn accelerate_tangent(&self, _cx: &Eval, _tg: &Tangent, _f: Vals, _df: &mut ValsMut) {}

    /// Registers its switching functions and time-phase bits (once, at assembly,
    /// in visiting order; see [`Registry`]).
    fn register(&mut self, _reg: &mut Registry) {}

    /// The names of its stiffness contributions to the linearization, with their
    /// place in the record's order (elements of one stage element share a name).
    fn stiffness_names(&self, _out: &mut Vec<(StiffnessKey, String)>) {}

    /// Adds its linear parts (nominal speeds, every contact closed, the mean
    /// stiffness): its mass, damping and carrier-rotation terms, and its
    /// stiffness into its named contribution ([`LinearParts::stiffness_of`]).
    fn add_linear(&self, _lin: &mut LinearParts) {}

    /// Adds its mean loads (torques, weight, centrifugal loads) to `f0`.
    fn add_mean_load(&self, _f0: &mut [f64]) {}

    /// Its static contact law (an element with contact sides), with the DOF count `n`.
    fn contact_law(&self, _n: usize) -> Option<ContactLaw<'_>> {
        None
    }

    /// Its first switching function and their number (registered at assembly).
    fn switches(&self) -> (usize, usize) {
        (0, 0)
    }

    /// Writes its switching functions `g[first..first + count]` at `cx`.
    #[inline(always)]
    fn switching(&self, _cx: &Eval, _g: &mut ValsMut) {}

    /// [`Element::switching`] with their time derivatives into `gdot`.
    #[inline(always)]
    fn switching_rates(&self, _cx: &Eval, _g: &mut ValsMut, _gdot: &mut ValsMut) {}

    /// Gradient of its switching function `i` (an index among its own) over
    /// the state into `grad` (zeroed by the caller) and its explicit time derivative.
    fn switching_gradient(&self, _cx: &Eval, _i: usize, _grad: &mut [f64]) -> f64 {
        0.0
    }

    /// Its bits of the mode's time phase at the excitation time `t` (the pieces
    /// of its time-varying parameters, one bit each, registered at assembly).
    #[inline(always)]
    fn time_phase(&self, _t: f64) -> u32 {
        0
    }

    /// Whether the kind has time breaks in the run's own time ([`Element::next_time_break`])
    /// and in the excitation time ([`Element::next_excitation_break`]): the loops
    /// that look for the next break visit only the kinds that have them.
    const TIME_BREAKS: bool = false;
    const EXCITATION_BREAKS: bool = false;

    /// Its first time break after `t_run` in the run's own time (a measured
    /// history's samples; `f64::INFINITY`: none).
    #[inline(always)]
    fn next_time_break(&self, _t_run: f64) -> f64 {
        f64::INFINITY
    }

    /// Its first break after the excitation time `t` (a stiffness switch; a
    /// run-up maps it to the run's time, `runup.rs`).
    #[inline(always)]
    fn next_excitation_break(&self, _t: f64) -> f64 {
        f64::INFINITY
    }

    /// Its observables: the quantities (name, unit) and the label its names carry (`delta[LABEL]`).
    fn quantities(&self) -> &'static [(&'static str, &'static str)] {
        &[]
    }
    fn label(&self) -> &str {
        ""
    }
    /// Writes the values of its quantities at `cx` into `out` (one per quantity).
    fn observe(&self, _cx: &Eval, _out: &mut [f64]) {}
}

/// Visits each kind's list of elements in turn (see [`Elements::visit`]).
pub trait Visitor {
    fn visit<E: Element>(&mut self, els: &[E]);
}

/// Lists the kinds once: the struct [`Elements`] (one list per kind) and its
/// [`Elements::visit`], which hands the lists to a visitor in this order.
macro_rules! kinds {
    ($($field:ident: $ty:ty),+ $(,)?) => {
        /// Every element of a train, one list per kind (see the module documentation).
        #[derive(Clone, Debug, Default)]
        pub struct Elements {
            $(pub $field: Vec<$ty>),+
        }

        impl Elements {
            /// Calls `v` with each kind's list, in the order of the kinds.
            #[inline(always)]
            pub fn visit<V: Visitor>(&self, v: &mut V) {
                $(v.visit(&self.$field);)+
            }

            /// Registers every element, in the order of the kinds.
            pub fn register(&mut self, reg: &mut Registry) {
                $(self.$field.iter_mut().for_each(|e| e.register(reg));)+
            }

            /// Every kind's elements from the record, in the order of the kinds.
            pub fn from_record(a: &mut Assembly) -> Result<Self> {
                Ok(Self { $($field: <$ty as FromRecord>::from_record(a)?),+ })
            }
        }
    };
}

kinds! {
    bodies: BodyEl,
    spatial: SpatialEl,
    stages: StageEl,
    meshes: MeshEl,
    stage_meshes: StageMeshEl,
    shafts: ShaftEl,
    beams: BeamEl,
    bearings: BearingEl,
    rolling_bearings: RollingEl,
    springs: SpringEl,
    couplings: CouplingEl,
    rotation: RotationEl,
    torques: TorqueEl,
    unbalances: UnbalanceEl,
}

/// A visitor from a closure-like operation on one element (the common case:
/// each element on its own).
pub struct Each<F>(pub F);

/// What [`Each`] does with one element.
pub trait OnElement {
    fn on<E: Element>(&mut self, e: &E);
}

impl<F: OnElement> Visitor for Each<F> {
    #[inline(always)]
    fn visit<E: Element>(&mut self, els: &[E]) {
        for e in els {
            self.0.on(e);
        }
    }
}

impl Elements {
    /// Calls `op` on every element, kind by kind.
    #[inline(always)]
    pub fn each<F: OnElement>(&self, op: F) -> F {
        let mut v = Each(op);
        self.visit(&mut v);
        v.0
    }
}
