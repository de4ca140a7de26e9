//! The record a gear train is assembled from (docs/systems.md, "The assembled
//! record"): bodies, bearings, shafts, meshes, torques and the reference
//! speed, all SI, elements referring to bodies by index; and its validation.

use super::checks::{check_stiffness_shape, finite, invalid, non_negative, positive};
use super::planetary::PlanetarySpec;
pub use super::support_record::{CouplingSpec, LinearCoefficients, SpeedTable, TABLE_KEYS};
use crate::error::Result;
use std::f64::consts::PI;
use crate::models::{MeshDamping, SeriesSpec, StiffnessShape};

/// What a body is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyKind {
    /// A toothed wheel: meshes with other gears.
    Gear,
    /// A plain inertia (motor, load).
    Rotor,
}

/// A rigid body: its rotation, and its centre's displacement when lateral.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    pub name: String,
    pub kind: BodyKind,
    /// Polar moment of inertia about the mass centre (kg m^2).
    pub j: f64,
    pub lateral: bool,
    /// Mass (kg), used when lateral.
    pub mass: f64,
    /// Base circle radius (m), gears only.
    pub base_radius: f64,
    /// Tooth count (0 for a rotor).
    pub teeth: u32,
    /// Mass eccentricity (m) and the angle of the mass centre at phi = 0 (rad).
    pub rho: f64,
    pub rho_phase: f64,
    /// A spatial lumped body (`spatial = true`, docs/model.md, "Spatial bodies"): its
    /// diametral moment of inertia `Id` (kg m^2) on the tilts `rx, ry`, with the axial
    /// `z` beside them; None: planar (no axial or tilting DOFs).
    pub spatial: Option<f64>,
}

/// A lateral support of a lateral body: linear springs `kx`, `ky` and viscous
/// dampers `cx`, `cy` to ground, or (`rolling`) a rolling-element bearing
/// with the dampers `cx`, `cy` (then `kx = ky = 0`).
#[derive(Clone, Debug, PartialEq)]
pub struct Bearing {
    pub body: usize,
    pub kx: f64,
    pub ky: f64,
    pub cx: f64,
    pub cy: f64,
    /// A rolling-element bearing (`kind = "ball"` or `"roller"`); None: the linear bearing.
    pub rolling: Option<Rolling>,
    /// A linear bearing's cross-coupled, tilting and speed-dependent coefficients
    /// (`support_record.rs`); None: all zero, `kx, ky, cx, cy` constant.
    pub coefficients: Option<Box<LinearCoefficients>>,
}

/// The rolling elements' contact law: Hertzian point contact (balls, exponent
/// 3/2) or line contact (rollers, exponent 10/9).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RollingKind {
    Ball,
    Roller,
}

impl RollingKind {
    /// The load-deflection exponent `n` of one contact (`F = K delta^n`).
    pub fn exponent(self) -> f64 {
        match self {
            RollingKind::Ball => 1.5,
            RollingKind::Roller => 10.0 / 9.0,
        }
    }

    /// The kind's name in a description (`kind = "ball"`).
    pub fn name(self) -> &'static str {
        match self {
            RollingKind::Ball => "ball",
            RollingKind::Roller => "roller",
        }
    }
}

/// A rolling-element bearing (`crate::train::elements::rolling`, docs/model.md,
/// "Rolling-element bearings"): `elements` rolling elements of diameter
/// `element_diameter` on the pitch diameter `pitch_diameter` (m) at the contact
/// angle `contact_angle_deg`, the diametral clearance `clearance` (m: the
/// inner ring's whole radial free play, `clearance / 2` to each element with
/// the rings concentric) and the contact stiffness `contact_stiffness` of one
/// element (N/m^1.5 balls, N/m^(10/9) rollers); the outer ring fixed, the
/// inner ring turning with the body.
#[derive(Clone, Debug, PartialEq)]
pub struct Rolling {
    pub kind: RollingKind,
    pub elements: u32,
    pub pitch_diameter: f64,
    pub element_diameter: f64,
    pub contact_angle_deg: f64,
    pub clearance: f64,
    pub contact_stiffness: f64,
    /// Where the linear parts (the statics, the modes) are taken: the body
    /// centre `(x, y)` (m) and a stiffness added to both directions there (N/m,
    /// the static iteration's floor). None (a record as given): at the static
    /// equilibrium, which the assembly finds (`rolling::static_points`).
    pub linearized_at: Option<(f64, f64, f64)>,
    /// A localised defect on a race or a rolling element (none: a healthy bearing).
    pub defect: Option<RollingDefect>,
    /// Which ring turns with the body (the other is fixed).
    pub rotating: RotatingRing,
}

/// The ring of a rolling bearing that turns with its body: the inner ring (a
/// shaft in the bearing, the housing fixed) or the outer ring (a gear or a
/// wheel on a bearing on a fixed axle or pin).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RotatingRing {
    #[default]
    Inner,
    Outer,
}

impl Rolling {
    /// `g = d/D cos(alpha)`.
    pub fn g(&self) -> f64 {
        self.element_diameter / self.pitch_diameter * self.contact_angle_deg.to_radians().cos()
    }

    /// The inner and the outer ring's speeds when the body turns at `w` (rad/s).
    pub fn ring_speeds(&self, w: f64) -> (f64, f64) {
        match self.rotating {
            RotatingRing::Inner => (w, 0.0),
            RotatingRing::Outer => (0.0, w),
        }
    }

    /// The cage's speed over the body's, from the rings' speeds (epicyclic kinematics, the
    /// elements rolling without slip): `w_c = w_i (1 - g) / 2 + w_o (1 + g) / 2`.
    pub fn cage_factor(&self) -> f64 {
        let g = self.g();
        let (wi, wo) = self.ring_speeds(1.0);
        0.5 * (wi * (1.0 - g) + wo * (1.0 + g))
    }
}

/// Where a bearing's localised defect is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DefectRace {
    /// On the fixed outer race.
    Outer,
    /// On the inner race, turning with the body.
    Inner,
    /// On one rolling element, spinning with it.
    Ball,
}

impl DefectRace {
    /// The race's name in a description (`race = "outer"`).
    pub fn name(self) -> &'static str {
        match self {
            DefectRace::Outer => "outer",
            DefectRace::Inner => "inner",
            DefectRace::Ball => "ball",
        }
    }
}

/// A localised defect (a spall) of a rolling-element bearing
/// (`crate::train::elements::rolling_defect`, docs/model.md, "Bearing
/// defects"): on the race `race`, its centre at the angle `angle_deg` (outer:
/// from the x axis towards y; inner: on the inner ring at time 0; ball: on the
/// element `element` at time 0, from the direction facing the outer race), its
/// length `width` (m) in the rolling direction and its depth `depth` (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollingDefect {
    pub race: DefectRace,
    pub angle_deg: f64,
    pub width: f64,
    pub depth: f64,
    pub element: u32,
}

/// The most rolling elements of one bearing.
pub const MAX_ROLLING_ELEMENTS: u32 = 60;

/// A torsional spring-damper between two bodies (`body_b = None`: ground),
/// or (`beam`) a finite-element beam shaft whose nodes are the bodies
/// `body_a ..= body_a + N` (then `body_b = None`, `kt = ct = 0`).
#[derive(Clone, Debug, PartialEq)]
pub struct Shaft {
    pub body_a: usize,
    pub body_b: Option<usize>,
    pub kt: f64,
    pub ct: f64,
    /// A beam shaft (`kind = "beam"`, `crate::train::elements::beam`); None: the torsional spring.
    pub beam: Option<Box<BeamSpec>>,
}

/// A finite-element beam shaft (`[[shaft]] kind = "beam"`, docs/model.md,
/// "Beam shafts"): Timoshenko elements of [`crate::rotor`] (`elements`, in
/// order from node 0), one material and the options; its `N + 1` nodes are
/// consecutive lateral bodies of the record (`NAME.node0 ...`), each carrying
/// the mass, polar inertia and eccentricity of the body at it (zero for a bare
/// node) and, here, its diametral inertia `id[node]` (kg m^2); its damping is
/// stiffness-proportional, `C = beta K`.
#[derive(Clone, Debug, PartialEq)]
pub struct BeamSpec {
    pub name: String,
    pub material: crate::rotor::Material,
    pub elements: Vec<crate::rotor::Section>,
    pub options: crate::rotor::BeamOptions,
    pub id: Vec<f64>,
    /// Stiffness-proportional damping `C = beta K` of its elements (s; 0: none).
    pub beta: f64,
    /// A Craig-Bampton reduction of the shaft (`[[shaft]] modes = N`); None: the full shaft.
    pub reduction: Option<BeamReduction>,
    /// Whether its nodes keep the axial displacement `z` (`[[shaft]] axial`): then each node
    /// has `x, y, z, rx, ry, th` (the rod's stiffness `E A / L` and consistent axial mass),
    /// else `x, y, rx, ry, th` (the axial motion, exactly decoupled from bending and torsion
    /// in a straight shaft, left out).
    pub axial: bool,
}

/// The Craig-Bampton reduction of a beam shaft (docs/model.md, "Reduction of beam
/// shafts"): the nodes `kept` (indices on the shaft, increasing) stay physical and
/// are the shaft's bodies of the record, in order; the other nodes are condensed
/// into the constraint modes and the `modes` lowest fixed-interface modes, whose
/// coordinates follow the kept nodes' DOFs. A kept node's tilts `rx, ry` stay physical
/// where `tilts` says so (one flag per kept node; empty: every kept node's): where nothing
/// acts on them from outside the shaft they are condensed with the interior, and the node
/// keeps `x, y, (z,) th`.
#[derive(Clone, Debug, PartialEq)]
pub struct BeamReduction {
    pub kept: Vec<usize>,
    pub modes: usize,
    pub tilts: Vec<bool>,
}

impl BeamReduction {
    /// Whether the `k`-th kept node keeps its tilts physical.
    pub fn keeps_tilts(&self, k: usize) -> bool {
        self.tilts.get(k).copied().unwrap_or(true)
    }
}

impl BeamSpec {
    /// Number of nodes, `N + 1`.
    pub fn nodes(&self) -> usize {
        self.elements.len() + 1
    }

    /// Number of its nodes that are bodies of the record (all, or the kept ones of a reduction).
    pub fn node_bodies(&self) -> usize {
        self.reduction.as_ref().map_or(self.nodes(), |r| r.kept.len())
    }

    /// Number of its modal coordinates (0 without a reduction).
    pub fn modal_dofs(&self) -> usize {
        self.reduction.as_ref().map_or(0, |r| r.modes)
    }

    /// The shaft's node index of its `k`-th node body.
    pub fn node_of(&self, k: usize) -> usize {
        self.reduction.as_ref().map_or(k, |r| r.kept[k])
    }

    /// Whether its `k`-th node body has the tilts `rx, ry` (every node of a full shaft; a
    /// kept node of a reduction where its `tilts` flag says so).
    pub fn body_has_tilts(&self, k: usize) -> bool {
        self.reduction.as_ref().map_or(true, |r| r.keeps_tilts(k))
    }

    /// DOFs of its `k`-th node body: [`Self::node_dofs`], less the two tilts where they are condensed.
    pub fn body_dofs(&self, k: usize) -> usize {
        self.node_dofs() - if self.body_has_tilts(k) { 0 } else { 2 }
    }

    /// The positions in a node's [`Self::node_dofs`] DOFs (`x, y, (z,) rx, ry, th`) that its `k`-th
    /// node body keeps, in order.
    pub fn body_positions(&self, k: usize) -> Vec<usize> {
        let nd = self.node_dofs();
        (0..nd).filter(|&d| self.body_has_tilts(k) || !(d == nd - 3 || d == nd - 2)).collect()
    }

    /// DOFs of each of its nodes: [`BEAM_AXIAL_NODE_DOFS`] with `axial`, else [`BEAM_NODE_DOFS`].
    pub fn node_dofs(&self) -> usize {
        if self.axial {
            BEAM_AXIAL_NODE_DOFS
        } else {
            BEAM_NODE_DOFS
        }
    }
}

/// DOFs of a node of a beam shaft in a train: `x, y, rx, ry, th` (the axial one left out).
pub const BEAM_NODE_DOFS: usize = 5;

/// DOFs of a node of a beam shaft with `axial = true`: `x, y, z, rx, ry, th`.
pub const BEAM_AXIAL_NODE_DOFS: usize = 6;

/// DOFs of a spatial lumped body: `x, y, z, rx, ry, th`.
pub const SPATIAL_DOFS: usize = 6;

/// A backlash mesh between two gears.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshSpec {
    pub gear_a: usize,
    pub gear_b: usize,
    pub km: f64,
    pub cm: f64,
    /// Half backlash (m).
    pub b: f64,
    pub pressure_angle_deg: f64,
    pub orientation_deg: f64,
    pub stiffness: StiffnessShape,
    pub phi_k: f64,
    /// Static transmission error e(t) = em + er sin(theta) + sum_n (te_cos[n-1] cos(n theta)
    /// + te_sin[n-1] sin(n theta)), theta = w_m t + phi_m ([`crate::models::StaticTe`]).
    pub em: f64,
    pub er: f64,
    pub phi_m: f64,
    pub te_cos: Vec<f64>,
    pub te_sin: Vec<f64>,
    pub damping: MeshDamping,
    /// A helical mesh (docs/model.md, "Helical meshes"); None: spur.
    pub helix: Option<Helix>,
}

pub use super::helix::Helix;

/// A torque `mean + amplitude sin(order w_of t + phase)` on a body, or (`series`)
/// a time series of the whole torque ([`crate::models::torque_series`]; then
/// `mean` and `amplitude` are 0), and how it follows the body's speed (`law`).
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueSpec {
    pub body: usize,
    pub mean: f64,
    pub amplitude: f64,
    pub order: f64,
    pub of: usize,
    pub phase: f64,
    pub series: Option<SeriesSpec>,
    pub law: TorqueLaw,
}

/// How a torque follows the speed `w` of its body (nominal `w_b`; `elements/torque.rs`):
/// the harmonic law or series `h(t)` alone (`Harmonic`, the default), a linear
/// characteristic `h(t) - slope (w - w_b)` (a motor or a generator: `slope` > 0 N m s/rad),
/// or a quadratic one `h(t) + mean ((w / w_b) |w / w_b| - 1)` (a fan, pump or propeller:
/// `mean` the torque at the nominal speed, a load's negative); or (`Speed`) a prescribed
/// speed `w = w_b + ripple sin(order w_of t + phase)` (a speed-controlled drive: the body is
/// kinematic, the torque whatever holds it there; `mean` and `amplitude` are 0).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum TorqueLaw {
    #[default]
    Harmonic,
    Linear { slope: f64 },
    Quadratic,
    Speed { ripple: f64 },
}

/// An unbalance on a lateral body (`[[unbalance]]`, `elements/unbalance.rs`): `me = m e`
/// (kg m, a point mass `m` at the radius `e`) at the angle `phase` (rad) from `x` towards `y`
/// at `phi = 0`; several on one body add up.
#[derive(Clone, Debug, PartialEq)]
pub struct UnbalanceSpec {
    pub body: usize,
    pub me: f64,
    pub phase: f64,
}

/// The whole record.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainRecord {
    pub bodies: Vec<Body>,
    pub bearings: Vec<Bearing>,
    pub shafts: Vec<Shaft>,
    pub meshes: Vec<MeshSpec>,
    pub torques: Vec<TorqueSpec>,
    /// Reference body and its nominal speed (r/min).
    pub reference_body: usize,
    pub speed_rpm: f64,
    /// Gravity along -y (m/s^2).
    pub g: f64,
    /// Period of the Poincare section (s), if the user gives one.
    pub poincare_period: Option<f64>,
    /// Planetary stages (see [`super::planetary`]). Shafts and
    /// the reference may name a stage's sun, ring and carrier by the extended body
    /// index `bodies.len() + 3 s + k` (`k`: 0 sun, 1 ring, 2 carrier).
    pub planetaries: Vec<PlanetarySpec>,
    /// Unbalances on lateral bodies and beam nodes ([`UnbalanceSpec`]).
    pub unbalances: Vec<UnbalanceSpec>,
    /// Flexible couplings between two nodes or lateral bodies (`support_record.rs`).
    pub couplings: Vec<CouplingSpec>,
    /// Which way the bodies turn in the common lateral frame (`[speed] senses`, [`Senses`]).
    pub senses: Senses,
}

/// The senses of rotation of the bodies (`[speed] senses`, docs/model.md, "Sense of rotation"):
/// `Common` (the default) turns every body counter-clockwise seen from +z (each body's mirror
/// image across its meshes' lines of action); `Physical` turns each body its own way, the sense
/// `s = +1` (counter-clockwise) or `-1` from the kinematics ([`super::kinematics::senses`]: the
/// reference +1, an external mesh flips it, a shaft or a coupling keeps it), and every
/// spin-dependent term (gyroscopic, unbalance, eccentric mass centre, rolling elements' cage)
/// turns with `s w`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Senses {
    #[default]
    Common,
    Physical,
}

impl Senses {
    /// The name in a description (`senses = "physical"`).
    pub fn name(self) -> &'static str {
        match self {
            Senses::Common => "common",
            Senses::Physical => "physical",
        }
    }
}

/// Most meshes of a train: two switching functions each in a 64-bit sign
/// pattern, one time-phase bit each.
pub const MAX_MESHES: usize = 32;

/// Most bodies of a train (the right-hand side keeps per-body values on the stack).
pub const MAX_BODIES: usize = 64;

/// Most position DOFs of a train (the Jacobian-vector product keeps per-DOF values on the stack).
pub const MAX_DOFS: usize = 256;

impl TrainRecord {
    /// Number of meshes with those of the planetary stages (2 per planet).
    pub fn mesh_count(&self) -> usize {
        self.meshes.len() + self.planetaries.iter().map(|p| 2 * p.angles.len()).sum::<usize>()
    }

    /// Number of position DOFs.
    pub fn dof_count(&self) -> usize {
        (0..self.bodies.len())
            .map(|i| if let Some((k, node)) = self.beam_of(i) { self.shafts[k].beam.as_ref().map_or(BEAM_NODE_DOFS, |b| b.body_dofs(node)) } else if self.bodies[i].spatial.is_some() { SPATIAL_DOFS } else if self.bodies[i].lateral { 3 } else { 1 })
            .sum::<usize>()
            + self.planetaries.iter().map(|p| p.dofs()).sum::<usize>()
            + self.shafts.iter().filter_map(|s| s.beam.as_ref()).map(|b| b.modal_dofs()).sum::<usize>()
    }

    /// The beam shaft body `i` is a node of, and the node's index on it (None: a lumped body).
    pub fn beam_of(&self, i: usize) -> Option<(usize, usize)> {
        self.shafts.iter().enumerate().find_map(|(k, s)| {
            let b = s.beam.as_ref()?;
            (i >= s.body_a && i < s.body_a + b.node_bodies()).then(|| (k, i - s.body_a))
        })
    }

    /// Whether body `i` is a node of a beam shaft with `axial = true` (its DOFs `x, y, z, rx, ry, th`).
    pub fn node_has_z(&self, i: usize) -> bool {
        self.beam_of(i).is_some_and(|(k, _)| self.shafts[k].beam.as_ref().is_some_and(|b| b.axial))
    }

    /// Whether body `i` is a node of a beam shaft with its tilts `rx, ry` as DOFs (every node of a
    /// full shaft; a kept node of a reduction unless they are condensed).
    pub fn node_has_tilts(&self, i: usize) -> bool {
        self.beam_of(i).is_some_and(|(k, node)| self.shafts[k].beam.as_ref().is_some_and(|b| b.body_has_tilts(node)))
    }

    /// The error for element `e`'s field `f = v` that needs the tilts of beam node body `i`, which
    /// its reduced shaft condenses (`reduction.tilts` false there).
    fn condensed_tilts(&self, e: &str, f: &str, v: f64, i: usize, why: &str) -> crate::error::GearError {
        let (k, node) = self.beam_of(i).expect("a beam node");
        invalid(e, f, v, &format!("allowed 0 here: {why}, and '{}' is a kept node of shaft[{k}] whose tilts the reduction condenses (shaft[{k}].beam.reduction.tilts[{node}] = false)", self.bodies[i].name))
    }

    /// The pairs of rotating members that turn at one speed, with the element that ties them:
    /// each torsional shaft's two bodies (`None`: ground) and each beam shaft's neighbouring nodes.
    pub fn speed_links(&self) -> Vec<(usize, Option<usize>, usize)> {
        let mut out = Vec::new();
        for (i, s) in self.shafts.iter().enumerate() {
            match &s.beam {
                None => out.push((s.body_a, s.body_b, i)),
                Some(b) => out.extend((0..b.node_bodies().saturating_sub(1)).map(|e| (s.body_a + e, Some(s.body_a + e + 1), i))),
            }
        }
        // a coupling ties its two ends' speeds too (its link index after the shafts', `link_name`)
        out.extend(self.couplings.iter().enumerate().map(|(k, c)| (c.a, Some(c.b), self.shafts.len() + k)));
        out
    }

    /// Number of rotating members a shaft or the reference may name: the
    /// bodies, then the sun, ring and carrier of each planetary stage.
    pub fn rotor_count(&self) -> usize {
        self.bodies.len() + 3 * self.planetaries.len()
    }

    /// Name of a rotating member by its extended index (see `planetaries`).
    pub fn rotor_name(&self, i: usize) -> String {
        match self.bodies.get(i) {
            Some(b) => b.name.clone(),
            None => {
                let k = i - self.bodies.len();
                format!("{}_{}", self.planetaries[k / 3].name, super::planetary::MEMBERS[k % 3])
            }
        }
    }

    /// The key path naming the rotating member `i` (an extended index, see `planetaries`) in
    /// messages, as the description names it: a lumped body by its name, `body.NAME` (the
    /// record's index of a lumped body is not its index among the description's `[[body]]`
    /// tables when a body at a beam node comes before it); a beam shaft's node `shaft[k].nodeN`
    /// (a body at the node is named by it); a planetary stage's member `planetary[s].sun`.
    pub fn body_key(&self, i: usize) -> String {
        if let Some((k, n)) = self.beam_of(i) {
            let node = self.shafts[k].beam.as_ref().map_or(n, |b| b.node_of(n));
            return format!("shaft[{k}].node{node}");
        }
        match self.bodies.get(i) {
            // a nameless body (a record built by hand; a description refuses it): its record index
            Some(b) if b.name.is_empty() => format!("body[{i}]"),
            Some(b) => format!("body.{}", b.name),
            None => {
                let k = i - self.bodies.len();
                format!("planetary[{}].{}", k / 3, super::planetary::MEMBERS[k % 3])
            }
        }
    }

    fn rotor_index(&self, elem: &str, field: &str, i: usize) -> Result<()> {
        if i < self.rotor_count() {
            return Ok(());
        }
        if self.planetaries.is_empty() {
            return self.body_index(elem, field, i).map(|_| ());
        }
        Err(invalid(elem, field, i, &format!("allowed a body index 0..{} ({} bodies, {} planetary members)", self.rotor_count().max(1) - 1, self.bodies.len(), 3 * self.planetaries.len())))
    }

    /// A prescribed speed (`law = 'speed'`, torque `i`): on a torsional lumped body or a beam
    /// shaft's node (its rotation alone is held; the shaft's block solves the others with it
    /// held, `beam.rs`; a lateral or spatial lumped body would need its coupled equations
    /// rewritten), one per train, with no torque of its own (`mean`, `amplitude` 0,
    /// no series), a finite ripple.
    fn check_prescribed_speed(&self, i: usize, t: &TorqueSpec, ripple: f64) -> Result<()> {
        let e = format!("torque[{i}]");
        finite(&e, "ripple", ripple)?;
        let b = &self.bodies[t.body];
        if b.lateral && self.beam_of(t.body).is_none() {
            return Err(invalid(&e, "body", &b.name, "allowed a torsional body (lateral = false) or a beam shaft's node with law = 'speed' (a speed-controlled drive holds a rotation alone; a lateral lumped body's rotation is coupled to its x, y through its eccentricity: put the motor on its own body, joined by a shaft)"));
        }
        for (f, v) in [("mean", t.mean), ("amplitude", t.amplitude)] {
            if v != 0.0 {
                return Err(invalid(&e, f, v, "allowed 0 with law = 'speed' (the prescribed speed's torque is the reaction that holds it; the ripple is `ripple` in rad/s)"));
            }
        }
        if t.series.is_some() {
            return Err(invalid(&e, "series", "a series", "allowed none with law = 'speed' (the speed is prescribed, not the torque)"));
        }
        if let Some(k) = self.torques[..i].iter().position(|o| matches!(o.law, TorqueLaw::Speed { .. })) {
            return Err(invalid(&e, "law", "'speed'", &format!("allowed once per train (torque[{k}] already prescribes a speed: a second would overconstrain the rigid rotation)")));
        }
        Ok(())
    }

    fn body_index(&self, elem: &str, field: &str, i: usize) -> Result<&Body> {
        self.bodies.get(i).ok_or_else(|| {
            invalid(elem, field, i, &format!("allowed a body index 0..{} (there are {} bodies)", self.bodies.len().max(1) - 1, self.bodies.len()))
        })
    }

    /// Checks every element and field; the error names the element and field,
    /// the value and what is allowed.
    pub fn validate(&self) -> Result<()> {
        if self.bodies.is_empty() && self.planetaries.is_empty() {
            return Err(invalid("", "body", "[]", "allowed at least one body or planetary stage"));
        }
        if self.bodies.len() > MAX_BODIES {
            return Err(invalid("", "body", self.bodies.len(), &format!("allowed at most {MAX_BODIES} bodies")));
        }
        for (i, b) in self.bodies.iter().enumerate() {
            let e = self.body_key(i);
            if b.name.is_empty() {
                return Err(invalid(&e, "name", "''", "allowed a non-empty name"));
            }
            if let Some(k) = self.bodies[..i].iter().position(|o| o.name == b.name) {
                return Err(invalid(&e, "name", format!("'{}'", b.name), &format!("allowed a unique name (the body {k} of the record has it too)")));
            }
            if let (Some((k, _)), false) = (self.beam_of(i), b.lateral) {
                return Err(invalid(&e, "lateral", "false", &format!("allowed true for a node of the beam shaft shaft[{k}]")));
            }
            if self.beam_of(i).is_some() {
                // a node of a beam shaft: the beam's own mass carries it (a bare node has none)
                non_negative(&e, "J", b.j)?;
                non_negative(&e, "mass", b.mass)?;
            } else {
                positive(&e, "J", b.j)?;
                if b.lateral {
                    positive(&e, "mass", b.mass)?;
                }
            }
            if let Some(id) = b.spatial {
                if !b.lateral {
                    return Err(invalid(&e, "spatial", "true", "allowed only with lateral = true (a spatial body has x, y, z, rx, ry, th)"));
                }
                if let Some((k, _)) = self.beam_of(i) {
                    return Err(invalid(&e, "spatial", "true", &format!("allowed only for a lumped body (this one is a node of the beam shaft shaft[{k}], whose tilts are the beam's)")));
                }
                positive(&e, "Id", id)?;
            }
            non_negative(&e, "rho", b.rho)?;
            if b.rho != 0.0 && !b.lateral {
                return Err(invalid(&e, "rho", b.rho, "allowed 0 for a body without lateral DOFs (lateral = false)"));
            }
            finite(&e, "rho_phase", b.rho_phase)?;
            match b.kind {
                BodyKind::Gear => {
                    positive(&e, "base_radius", b.base_radius)?;
                    if b.teeth == 0 {
                        return Err(invalid(&e, "teeth", 0, "allowed >= 1 for a gear"));
                    }
                }
                BodyKind::Rotor => {
                    if b.teeth != 0 {
                        return Err(invalid(&e, "teeth", b.teeth, "allowed 0 for a rotor"));
                    }
                }
            }
        }
        for (i, s) in self.bearings.iter().enumerate() {
            let e = format!("bearing[{i}]");
            let b = self.body_index(&e, "body", s.body)?;
            if !b.lateral {
                return Err(invalid(&e, "body", s.body, &format!("allowed a lateral body ('{}' has lateral = false)", b.name)));
            }
            for (f, v) in [("kx", s.kx), ("ky", s.ky), ("cx", s.cx), ("cy", s.cy)] {
                non_negative(&e, f, v)?;
            }
            if let Some(r) = &s.rolling {
                r.validate(&e, s)?;
            }
            if let Some(c) = &s.coefficients {
                self.validate_coefficients(&e, s, c)?;
            }
        }
        for (i, c) in self.couplings.iter().enumerate() {
            self.validate_coupling(i, c)?;
        }
        self.validate_spatial_supports()?;
        let rolling: usize = self.bearings.iter().filter_map(|s| s.rolling.as_ref()).map(|r| r.elements as usize).sum();
        if rolling > 0 && 2 * self.mesh_count() + rolling > crate::model::MAX_SWITCH {
            return Err(invalid(
                "",
                "bearing",
                format!("{rolling} rolling elements"),
                &format!(
                    "allowed at most {} rolling elements in all beside the {} meshes (one switching function per rolling element, two per mesh, at most {} in a train)",
                    crate::model::MAX_SWITCH.saturating_sub(2 * self.mesh_count()),
                    self.mesh_count(),
                    crate::model::MAX_SWITCH
                ),
            ));
        }
        for (i, s) in self.shafts.iter().enumerate() {
            let e = format!("shaft[{i}]");
            if let Some(b) = &s.beam {
                self.validate_beam(&e, i, s, b)?;
                continue;
            }
            self.rotor_index(&e, "body_a", s.body_a)?;
            if let Some(b) = s.body_b {
                self.rotor_index(&e, "body_b", b)?;
                if b == s.body_a {
                    return Err(invalid(&e, "body_b", b, "allowed a body other than body_a, or -1 (ground)"));
                }
            }
            non_negative(&e, "kt", s.kt)?;
            non_negative(&e, "ct", s.ct)?;
        }
        if self.mesh_count() > MAX_MESHES {
            return Err(invalid(
                "",
                "mesh",
                self.mesh_count(),
                &format!("allowed at most {MAX_MESHES} meshes (those of the planetary stages included, two per planet)"),
            ));
        }
        if self.dof_count() > MAX_DOFS {
            return Err(invalid("", "body", format!("{} DOFs", self.dof_count()), &format!("allowed at most {MAX_DOFS} position DOFs")));
        }
        for (i, m) in self.meshes.iter().enumerate() {
            let e = format!("mesh[{i}]");
            for (f, g) in [("gear_a", m.gear_a), ("gear_b", m.gear_b)] {
                let b = self.body_index(&e, f, g)?;
                if b.kind != BodyKind::Gear {
                    return Err(invalid(&e, f, g, &format!("allowed a body of kind 'gear' ('{}' is a rotor)", b.name)));
                }
            }
            if m.gear_a == m.gear_b {
                return Err(invalid(&e, "gear_b", m.gear_b, "allowed a gear other than gear_a"));
            }
            positive(&e, "km", m.km)?;
            non_negative(&e, "cm", m.cm)?;
            non_negative(&e, "b", m.b)?;
            for (f, v) in [
                ("pressure_angle_deg", m.pressure_angle_deg),
                ("orientation_deg", m.orientation_deg),
                ("phi_k", m.phi_k),
                ("em", m.em),
                ("er", m.er),
                ("phi_m", m.phi_m),
            ] {
                finite(&e, f, v)?;
            }
            for (f, c) in [("te_cos", &m.te_cos), ("te_sin", &m.te_sin)] {
                if c.len() > crate::models::transmission_error::MAX_HARMONICS {
                    return Err(invalid(&e, f, format!("{} coefficients", c.len()), "allowed at most 10000 harmonics"));
                }
                if let Some(i) = c.iter().position(|v| !v.is_finite()) {
                    return Err(invalid(&e, &format!("{f}[{i}]"), c[i], "allowed a finite number (m)"));
                }
            }
            if !(m.pressure_angle_deg > 0.0 && m.pressure_angle_deg < 90.0) {
                return Err(invalid(&e, "pressure_angle_deg", m.pressure_angle_deg, "allowed between 0 and 90"));
            }
            check_stiffness_shape(&e, &m.stiffness)?;
            if let Some(h) = &m.helix {
                if !(h.angle_deg >= 0.0 && h.angle_deg < Helix::MAX_DEG) {
                    return Err(invalid(&e, "helix_angle_deg", h.angle_deg, &format!("allowed from 0 to below {} degrees", Helix::MAX_DEG)));
                }
                if h.angle_deg > 0.0 {
                    for g in [m.gear_a, m.gear_b] {
                        if self.beam_of(g).is_some() && !self.node_has_tilts(g) {
                            return Err(self.condensed_tilts(&e, "helix_angle_deg", h.angle_deg, g, "a helical mesh acts on its gears' tilts"));
                        }
                    }
                }
            }
        }
        for (i, t) in self.torques.iter().enumerate() {
            let e = format!("torque[{i}]");
            self.body_index(&e, "body", t.body)?;
            self.body_index(&e, "of", t.of)?;
            for (f, v) in [("mean", t.mean), ("amplitude", t.amplitude), ("phase", t.phase)] {
                finite(&e, f, v)?;
            }
            non_negative(&e, "order", t.order)?;
            match t.law {
                TorqueLaw::Linear { slope } if !(slope > 0.0 && slope.is_finite()) => {
                    return Err(invalid(&e, "slope", slope, "allowed a finite slope > 0 N m s/rad with law = 'linear' (the torque falls by slope per rad/s above the nominal speed)"));
                }
                TorqueLaw::Quadratic if t.series.is_none() && t.mean == 0.0 => {
                    return Err(invalid(&e, "mean", t.mean, "allowed a nonzero mean with law = 'quadratic' (the torque at the nominal speed, negative for a load)"));
                }
                TorqueLaw::Speed { ripple } => self.check_prescribed_speed(i, t, ripple)?,
                _ => {}
            }
            if t.series.is_some() {
                for (f, v) in [("mean", t.mean), ("amplitude", t.amplitude)] {
                    if v != 0.0 {
                        return Err(invalid(&e, f, v, "allowed 0 with a series (the series gives the whole torque)"));
                    }
                }
            }
        }
        for (i, u) in self.unbalances.iter().enumerate() {
            let e = format!("unbalance[{i}]");
            let b = self.body_index(&e, "body", u.body)?;
            if !b.lateral {
                return Err(invalid(&e, "body", u.body, &format!("allowed a lateral body or a beam node ('{}' has lateral = false)", b.name)));
            }
            positive(&e, "me", u.me)?;
            finite(&e, "phase", u.phase)?;
        }
        self.rotor_index("speed", "body", self.reference_body)?;
        for (i, p) in self.planetaries.iter().enumerate() {
            p.validate(i)?;
        }
        positive("speed", "rpm", self.speed_rpm)?;
        non_negative("", "g", self.g)?;
        if let Some(p) = self.poincare_period {
            positive("", "poincare_period", p)?;
        }
        Ok(())
    }
}

impl TrainRecord {
    /// Checks that every spatial body is held in tilt (its bearings' `krx`, `kry` > 0) and
    /// axially (a bearing's `kz > 0` on it, or on a spatial body it reaches through helical
    /// meshes): else its `rx`, `ry` or `z` would be free; and that every beam shaft with
    /// `axial = true` is held axially by a bearing's `kz > 0` at one of its nodes.
    fn validate_spatial_supports(&self) -> Result<()> {
        let sum = |i: usize, f: fn(&LinearCoefficients) -> f64| -> f64 {
            self.bearings.iter().filter(|s| s.body == i).filter_map(|s| s.coefficients.as_ref()).map(|c| f(c)).sum()
        };
        let n = self.bodies.len();
        // the spatial bodies joined by helical meshes (both ends spatial), held together axially
        let mut group: Vec<usize> = (0..n).collect();
        let root = |g: &Vec<usize>, mut i: usize| {
            while g[i] != i {
                i = g[i];
            }
            i
        };
        for m in self.meshes.iter().filter(|m| m.helix.is_some()) {
            if self.bodies[m.gear_a].spatial.is_some() && self.bodies[m.gear_b].spatial.is_some() {
                let (a, b) = (root(&group, m.gear_a), root(&group, m.gear_b));
                group[a.max(b)] = a.min(b);
            }
        }
        let held: Vec<bool> = (0..n).map(|i| self.bodies[i].spatial.is_some() && sum(i, |c| c.kz) > 0.0).collect();
        for (i, b) in self.bodies.iter().enumerate().filter(|(_, b)| b.spatial.is_some()) {
            let e = self.body_key(i);
            for (f, v, plane) in [("krx", sum(i, |c| c.krx), 1), ("kry", sum(i, |c| c.kry), 0)] {
                if !(v > 0.0) && !self.offsets_hold_tilt(i, plane) {
                    return Err(invalid(&e, "spatial", "true", &format!("allowed for a body a bearing holds in tilt: '{}' has no bearing with {f} > 0 and no two of its bearings at different offsets (its tilt would be free)", b.name)));
                }
            }
            let r = root(&group, i);
            if !(0..n).any(|k| held[k] && root(&group, k) == r) {
                return Err(invalid(
                    &e,
                    "spatial",
                    "true",
                    &format!("allowed for a body held axially: no bearing with kz > 0 holds '{}' or a spatial gear its helical meshes reach (its z would be free)", b.name),
                ));
            }
        }
        // an axial shaft needs a thrust bearing of its own: a helical mesh to a held gear does not
        // hold it (the shaft can screw along the mate's helix, turning as it slides: a second free
        // motion beside the train's rigid rotation); its nodes out of range are refused by validate_beam
        for (k, s) in self.shafts.iter().enumerate() {
            let Some(b) = s.beam.as_ref().filter(|b| b.axial) else { continue };
            if !(s.body_a..(s.body_a + b.node_bodies()).min(n)).any(|i| sum(i, |c| c.kz) > 0.0) {
                return Err(invalid(
                    &format!("shaft[{k}]"),
                    "axial",
                    "true",
                    &format!("allowed for a shaft held axially: no bearing with kz > 0 at a node of '{}' (its z would be free: a rigid axial motion, or with a helical mesh a screw motion along the mate's helix); false leaves the axial DOFs out", b.name),
                ));
            }
        }
        Ok(())
    }

    /// Checks the beam shaft `shaft[i]` (named `e`).
    fn validate_beam(&self, e: &str, i: usize, s: &Shaft, b: &BeamSpec) -> Result<()> {
        if b.name.is_empty() {
            return Err(invalid(e, "name", "''", "allowed a non-empty name"));
        }
        if b.elements.is_empty() {
            return Err(invalid(e, "elements", "[]", "allowed at least one element {L, od, id}"));
        }
        for (k, sec) in b.elements.iter().enumerate() {
            sec.validate(k).map_err(|err| prefixed(e, err))?;
        }
        positive(e, "E", b.material.e)?;
        positive(e, "G", b.material.g)?;
        positive(e, "rho", b.material.rho)?;
        if let Some(k) = b.material.shear_coefficient {
            positive(e, "shear_coefficient", k)?;
        }
        if let Some(r) = &b.reduction {
            if r.kept.is_empty() {
                return Err(invalid(e, "kept", "[]", "allowed at least one kept node (the fixed-interface modes need the shaft held)"));
            }
            if let Some(k) = (0..r.kept.len()).find(|&k| r.kept[k] >= b.nodes() || (k > 0 && r.kept[k] <= r.kept[k - 1])) {
                return Err(invalid(e, &format!("kept[{k}]"), r.kept[k], &format!("allowed increasing node indices 0..{} of the shaft", b.nodes() - 1)));
            }
            if !r.tilts.is_empty() && r.tilts.len() != r.kept.len() {
                return Err(invalid(e, "tilts", format!("{} flags", r.tilts.len()), &format!("allowed one flag per kept node ({}) or none", r.kept.len())));
            }
            if r.kept.len() == 1 && !r.keeps_tilts(0) {
                return Err(invalid(e, "tilts[0]", "false", "allowed true for a single kept node (its tilts hold the shaft's rigid tilts; two or more kept nodes hold them by their lateral DOFs)"));
            }
            let condensed_tilts = 2 * (0..r.kept.len()).filter(|&k| !r.keeps_tilts(k)).count();
            let interior = b.node_dofs() * (b.nodes() - r.kept.len()) + condensed_tilts;
            if r.modes > interior {
                return Err(invalid(e, "modes", r.modes, &format!("allowed at most the {interior} condensed DOFs of the shaft (its {} condensed nodes' and {condensed_tilts} condensed tilts of kept nodes)", b.nodes() - r.kept.len())));
            }
        }
        let last = s.body_a + b.node_bodies();
        if last > self.bodies.len() {
            return Err(invalid(e, "body_a", s.body_a, &format!("allowed the index of node 0 with its {} nodes among the {} bodies", b.node_bodies(), self.bodies.len())));
        }
        if s.body_b.is_some() || s.kt != 0.0 || s.ct != 0.0 {
            return Err(invalid(e, "kt", s.kt, "allowed 0 with body_b = None and ct = 0 for a beam shaft (its elements give the stiffness)"));
        }
        non_negative(e, "beta", b.beta)?;
        if b.id.len() != b.nodes() {
            return Err(invalid(e, "id", format!("{} values", b.id.len()), &format!("allowed one diametral inertia per node ({})", b.nodes())));
        }
        for (k, &v) in b.id.iter().enumerate() {
            non_negative(e, &format!("id[{k}]"), v)?;
        }
        for n in s.body_a..last {
            let body = &self.bodies[n];
            if !body.lateral {
                return Err(invalid(&self.body_key(n), "lateral", "false", &format!("allowed true for a node of the beam shaft '{}'", b.name)));
            }
            if let Some((k, _)) = self.beam_of(n).filter(|&(k, _)| k != i) {
                return Err(invalid(e, "body_a", s.body_a, &format!("allowed nodes of no other shaft ('{}' is a node of shaft[{k}])", body.name)));
            }
        }
        Ok(())
    }
}

/// An error of a beam's section (`elements[2].od`) named under its shaft (`shaft[0].elements[2].od`).
fn prefixed(e: &str, err: crate::error::GearError) -> crate::error::GearError {
    match err {
        crate::error::GearError::InvalidParameter { field, value, allowed } => {
            crate::error::GearError::InvalidParameter { field: format!("{e}.{field}"), value, allowed }
        }
        other => other,
    }
}

impl RollingDefect {
    /// Checks the defect named `e` (`bearing[0].defect`) of the bearing `r`.
    fn validate(&self, e: &str, r: &Rolling) -> Result<()> {
        finite(e, "angle_deg", self.angle_deg)?;
        let (d, dm) = (r.element_diameter, r.pitch_diameter);
        let rim = match self.race {
            DefectRace::Outer => 0.5 * (dm + d),
            DefectRace::Inner => 0.5 * (dm - d),
            DefectRace::Ball => 0.5 * d,
        };
        // a defect longer than a quarter of its race's circumference (or of the element's) is no
        // localised defect (and two elements could be in it at once on a race of 4 elements)
        let most = 0.5 * PI * rim;
        if !(self.width > 0.0 && self.width <= most) {
            return Err(invalid(e, "width", self.width, &format!("allowed > 0 and at most a quarter of the {} circumference, {most:.6e} m (m, the length in the rolling direction)", if self.race == DefectRace::Ball { "element's" } else { "race's" })));
        }
        if !(self.depth > 0.0 && self.depth <= 0.5 * d) {
            return Err(invalid(e, "depth", self.depth, &format!("allowed > 0 and at most half the element diameter, {:.6e} m", 0.5 * d)));
        }
        if self.race == DefectRace::Ball && self.element >= r.elements {
            return Err(invalid(e, "element", self.element, &format!("allowed the index of a rolling element, 0 to {}", r.elements - 1)));
        }
        Ok(())
    }
}

impl Rolling {
    /// Checks the bearing `s` named `e` (`bearing[0]`) with this rolling law.
    fn validate(&self, e: &str, s: &Bearing) -> Result<()> {
        let kind = self.kind.name();
        for (f, v) in [("kx", s.kx), ("ky", s.ky)] {
            if v != 0.0 {
                return Err(invalid(e, f, v, &format!("allowed 0 (or left out) with kind = '{kind}': its rolling elements' contacts give the stiffness")));
            }
        }
        if !(3..=MAX_ROLLING_ELEMENTS).contains(&self.elements) {
            return Err(invalid(e, "elements", self.elements, &format!("allowed a number of rolling elements from 3 to {MAX_ROLLING_ELEMENTS}")));
        }
        positive(e, "pitch_diameter", self.pitch_diameter)?;
        positive(e, "element_diameter", self.element_diameter)?;
        if self.element_diameter >= self.pitch_diameter {
            return Err(invalid(
                e,
                "element_diameter",
                self.element_diameter,
                &format!("allowed less than the pitch_diameter ({} m)", self.pitch_diameter),
            ));
        }
        if !(self.contact_angle_deg >= 0.0 && self.contact_angle_deg < 90.0) {
            return Err(invalid(e, "contact_angle_deg", self.contact_angle_deg, "allowed from 0 (inclusive) to 90 degrees"));
        }
        non_negative(e, "clearance", self.clearance)?;
        let unit = if self.kind == RollingKind::Ball { "N/m^1.5" } else { "N/m^(10/9)" };
        if !(self.contact_stiffness > 0.0 && self.contact_stiffness.is_finite()) {
            return Err(invalid(e, "contact_stiffness", self.contact_stiffness, &format!("allowed > 0 ({unit})")));
        }
        if let Some(d) = &self.defect {
            d.validate(&format!("{e}.defect"), self)?;
        }
        if let Some((x, y, k)) = self.linearized_at {
            for (f, v) in [("linearized_at.x", x), ("linearized_at.y", y), ("linearized_at.k", k)] {
                finite(e, f, v)?;
            }
        }
        Ok(())
    }
}

impl TrainRecord {
    /// Whether the lateral springs of body `i`'s linear bearings at their axial offsets hold its tilt
    /// in one plane (`plane` 0: `x` with `ry`, the springs `kx`; 1: `y` with `rx`, `ky`): the tilt's
    /// stiffness with the lateral motion free, `sum k a^2 - (sum k a)^2 / sum k`, is positive.
    fn offsets_hold_tilt(&self, i: usize, plane: usize) -> bool {
        let (mut k0, mut k1, mut k2) = (0.0, 0.0, 0.0);
        for s in self.bearings.iter().filter(|s| s.body == i && s.rolling.is_none()) {
            let a = s.coefficients.as_ref().map_or(0.0, |c| c.offset);
            let k = if plane == 0 { s.kx } else { s.ky };
            (k0, k1, k2) = (k0 + k, k1 + k * a, k2 + k * a * a);
        }
        k0 > 0.0 && k2 - k1 * k1 / k0 > 1e-12 * k2
    }
}

impl LinearCoefficients {
    /// The lateral coefficients `kx, ky, kxy, kyx, cx, cy, cxy, cyx` of bearing `s` without its table.
    pub fn lateral(&self, s: &Bearing) -> [f64; 8] {
        [s.kx, s.ky, self.kxy, self.kyx, s.cx, s.cy, self.cxy, self.cyx]
    }
}

/// The checks of the bearings' further coefficients and of the couplings (`support_record.rs`).
impl TrainRecord {
    /// The element, field and kind of the speed link `i` of [`TrainRecord::speed_links`]:
    /// a shaft (`shaft[i]`, `body_b`) or, after them, a coupling (`coupling[k]`, `b`).
    pub fn link_name(&self, i: usize) -> (String, &'static str, &'static str) {
        match i.checked_sub(self.shafts.len()) {
            None => (format!("shaft[{i}]"), "body_b", "shaft"),
            Some(k) => (format!("coupling[{k}]"), "b", "coupling"),
        }
    }

    /// Checks the further coefficients `c` of the bearing `s` named `e` (`bearing[0]`).
    pub(super) fn validate_coefficients(&self, e: &str, s: &Bearing, c: &LinearCoefficients) -> Result<()> {
        if let Some(r) = &s.rolling {
            let kind = r.kind.name();
            for (f, v) in [("kxy", c.kxy), ("kyx", c.kyx), ("cxy", c.cxy), ("cyx", c.cyx), ("krx", c.krx), ("kry", c.kry), ("crx", c.crx), ("cry", c.cry), ("kz", c.kz), ("cz", c.cz)] {
                if v != 0.0 {
                    return Err(invalid(e, f, v, &format!("allowed 0 (or left out) with kind = '{kind}': the cross-coupled and tilting coefficients are the linear bearing's")));
                }
            }
            if c.table.is_some() {
                return Err(invalid(e, "speed_table", "a table", &format!("allowed only for a linear bearing (this one is a {kind} bearing)")));
            }
        }
        for (f, v) in [("kxy", c.kxy), ("kyx", c.kyx), ("cxy", c.cxy), ("cyx", c.cyx)] {
            finite(e, f, v)?;
        }
        for (f, v) in [("krx", c.krx), ("kry", c.kry), ("crx", c.crx), ("cry", c.cry), ("kz", c.kz), ("cz", c.cz)] {
            non_negative(e, f, v)?;
        }
        let spatial = self.bodies.get(s.body).is_some_and(|b| b.spatial.is_some());
        if !(c.offset.is_finite() && c.offset.abs() <= 100.0) {
            return Err(invalid(e, "offset", c.offset, "allowed a finite axial position from -100 to 100 m"));
        }
        if c.offset != 0.0 && (!spatial || s.rolling.is_some()) {
            let name = self.bodies.get(s.body).map_or(String::new(), |b| b.name.clone());
            let why = if s.rolling.is_some() {
                "a linear bearing's".to_string()
            } else if let Some((k, _)) = self.beam_of(s.body) {
                format!("a spatial body's ('{name}' is a node of shaft[{k}]: the node is the bearing's place)")
            } else {
                format!("a spatial body's ('{name}' has no tilts: spatial = false)")
            };
            return Err(invalid(e, "offset", c.offset, &format!("allowed 0 here: the axial position is {why}")));
        }
        if c.tilts() && self.beam_of(s.body).is_some() && !self.node_has_tilts(s.body) {
            let (f, v) = [("krx", c.krx), ("kry", c.kry), ("crx", c.crx), ("cry", c.cry)].into_iter().find(|p| p.1 != 0.0).unwrap();
            return Err(self.condensed_tilts(e, f, v, s.body, "the bearing's tilting coefficients act on the node's tilts"));
        }
        if c.tilts() && self.beam_of(s.body).is_none() && !spatial {
            let name = self.bodies.get(s.body).map_or(String::new(), |b| b.name.clone());
            let (f, v) = [("krx", c.krx), ("kry", c.kry), ("crx", c.crx), ("cry", c.cry)].into_iter().find(|p| p.1 != 0.0).unwrap();
            return Err(invalid(e, f, v, &format!("allowed 0 for a bearing of a planar lumped body ('{name}' has no tilts; a bearing at a beam shaft's node or of a spatial body takes them)")));
        }
        if c.axial() && !spatial && !self.node_has_z(s.body) {
            let name = self.bodies.get(s.body).map_or(String::new(), |b| b.name.clone());
            let (f, v) = [("kz", c.kz), ("cz", c.cz)].into_iter().find(|p| p.1 != 0.0).unwrap();
            let what = match self.beam_of(s.body) {
                Some((k, _)) => format!("'{name}' is a node of shaft[{k}], whose axial = false"),
                None => format!("'{name}' is not spatial"),
            };
            return Err(invalid(e, f, v, &format!("allowed 0 for a bearing of a body without an axial DOF ({what}; a bearing of a spatial body or at a node of a shaft with axial = true takes kz, cz)")));
        }
        if let Some(t) = &c.table {
            let f = format!("{e}.speed_table");
            if t.rpm.len() < 2 {
                return Err(invalid(&f, "rpm", format!("{} speeds", t.rpm.len()), "allowed at least 2 speeds (r/min), ascending"));
            }
            for (k, w) in t.rpm.iter().enumerate() {
                if !(w.is_finite() && *w >= 0.0) || (k > 0 && !(*w > t.rpm[k - 1])) {
                    return Err(invalid(&f, &format!("rpm[{k}]"), w, "allowed finite speeds >= 0 (r/min) in strictly ascending order"));
                }
            }
            if t.columns.is_empty() {
                return Err(invalid(e, "speed_table", "no coefficient", &format!("allowed one or more of {}", TABLE_KEYS.join(", "))));
            }
            for (k, v) in &t.columns {
                let name = TABLE_KEYS.get(*k).copied().unwrap_or("?");
                if v.len() != t.rpm.len() {
                    return Err(invalid(&f, name, format!("{} values", v.len()), &format!("allowed one value per speed ({})", t.rpm.len())));
                }
                for (j, x) in v.iter().enumerate() {
                    let ok = if *k % 4 < 2 { x.is_finite() && *x >= 0.0 } else { x.is_finite() };
                    if !ok {
                        return Err(invalid(&f, &format!("{name}[{j}]"), x, if *k % 4 < 2 { "allowed a finite number >= 0" } else { "allowed a finite number" }));
                    }
                }
            }
        }
        Ok(())
    }

    /// Checks the coupling `coupling[i]`.
    pub(super) fn validate_coupling(&self, i: usize, c: &CouplingSpec) -> Result<()> {
        let e = format!("coupling[{i}]");
        for (f, k) in [("a", c.a), ("b", c.b)] {
            let Some(body) = self.bodies.get(k) else {
                return Err(invalid(&e, f, k, &format!("allowed a body index 0..{} (there are {} bodies)", self.bodies.len().max(1) - 1, self.bodies.len())));
            };
            if !body.lateral {
                return Err(invalid(&e, f, k, &format!("allowed a beam node or a lateral body ('{}' has lateral = false)", body.name)));
            }
        }
        if c.a == c.b {
            return Err(invalid(&e, "b", c.b, "allowed a node or body other than a"));
        }
        for (f, v) in c.values() {
            non_negative(&e, f, v)?;
        }
        if c.values()[..5].iter().all(|p| p.1 == 0.0) {
            return Err(invalid(&e, "kx", c.kx, "allowed a coupling with at least one stiffness > 0 (kx, ky, krx, kry, kt)"));
        }
        if self.beam_of(c.a).is_none() || self.beam_of(c.b).is_none() {
            for (f, v) in [("krx", c.krx), ("kry", c.kry), ("crx", c.crx), ("cry", c.cry)] {
                if v != 0.0 {
                    return Err(invalid(&e, f, v, "allowed 0 unless both ends are beam nodes (a lumped body has no tilts)"));
                }
            }
        }
        for k in [c.a, c.b] {
            if self.beam_of(k).is_some() && !self.node_has_tilts(k) {
                if let Some((f, v)) = [("krx", c.krx), ("kry", c.kry), ("crx", c.crx), ("cry", c.cry)].into_iter().find(|p| p.1 != 0.0) {
                    return Err(self.condensed_tilts(&e, f, v, k, "the coupling's tilting terms act on the node's tilts"));
                }
            }
        }
        if let (Some((sa, _)), Some((sb, _))) = (self.beam_of(c.a), self.beam_of(c.b)) {
            if sa == sb {
                return Err(invalid(&e, "b", c.b, &format!("allowed a node of another shaft (both ends are nodes of shaft[{sa}])")));
            }
        }
        Ok(())
    }
}
