"""The keys of a gear-train description: one record per key (unit, rule, meaning,
default), the one source of the validation messages, `geardyn system --describe`
and the key tables of docs/systems.md.

A description has the element lists `body`, `bearing`, `shaft`, `mesh`, `torque`
(`[[body]]` ... in TOML), the operating point `speed` (a table) and the flag
`gravity`. Units are SI; angles named `*_deg` are in degrees, phases in rad.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from .. import _rules as R
from ..geometry.keys import GeometryRule
from ..params import COEFFS, DAMPING, LENGTH, MASS, PHASE, STIFFNESS, TORQUE_AMP
from .element import check_element
from .node_rule import NodeRule
from .series import INTERPOLATIONS, SeriesRule, TextRule
from .supports import check_speed_table

#: Marks a key without a default (it must be given).
REQUIRED = object()

#: Name of the fixed frame in a shaft's `body_b`.
GROUND = "ground"

_NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class NameRule:
    """A body name: letters, digits and `_`, not starting with a digit (so that a key path
    such as `body.gear1.J` names it), at most 64 characters."""

    kind: str = "name"
    ground: bool = False

    @property
    def allowed(self) -> str:
        s = "a body name (letters, digits, _; not starting with a digit)"
        return s + f" or '{GROUND}'" if self.ground else s

    def check(self, name: str, v: Any, unit: str | None = None, what: str = "key") -> str:
        if isinstance(v, str) and len(v) <= 64 and _NAME_RE.match(v):
            return v
        raise R.ParameterError(f"invalid {what} '{name}' = {R.show(v)}: allowed {self.allowed}")


@dataclass(frozen=True)
class Key:
    """One key of an element: unit ('' for dimensionless or text), rule, meaning, default."""

    name: str
    unit: str
    rule: Any
    doc: str
    default: Any = REQUIRED

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    @property
    def numeric(self) -> bool:
        return self.rule.kind in ("real", "int", "seq")


def _k(name: str, unit: str, rule: Any, doc: str, default: Any = REQUIRED) -> Key:
    return Key(name, unit, rule, doc, default)





BODY_NAME = NameRule()
#: The most helix angle of a helical mesh (deg, as the core's `Helix::MAX_DEG`).
MAX_HELIX_DEG = 60.0
BODY_OR_GROUND = NameRule(ground=True)
SIGNED_TORQUE = R.within(1e7)
SPEED = R.interval(0.1, 1e5, False, False)
BASE_RADIUS = R.interval(1e-4, 10.0, False, False)
#: The coefficients of a transmission error series (m): at most 1 cm each, 10000 harmonics (as the core).
TE_COEFFS = R.seq(1e-2, 10_000)
#: A body's polar inertia: up to 1e9 kg m^2 (a multi-megawatt wind-turbine rotor, 5.7e7 for 5 MW).
BODY_INERTIA = R.interval(1e-6, 1e9, False, False)

BODY = (
    _k("name", "", BODY_NAME, "name of the body, used by the other elements and in key paths (body.NAME.J)"),
    _k("kind", "", R.choice("gear", "rotor"), "gear (meshes with other gears) or rotor (a plain inertia: motor, load, disc)"),
    _k("J", "kg m^2", BODY_INERTIA, "polar moment of inertia"),
    _k("mass", "kg", R.Rule("real", lo=0.0, hi=1e6, lo_open=False, hi_open=False), "mass (> 0 with lateral = true)", 0.0),
    _k("base_radius", "m", R.Rule("real", lo=0.0, hi=10.0, lo_open=False, hi_open=True), "base-circle radius (gears)", 0.0),
    _k("teeth", "", R.integer(0, 1000), "number of teeth (gears: >= 1; 0 for rotors)", 0),
    _k("lateral", "", R.Rule("bool"), "x, y displacements as DOFs besides the rotation (needs a bearing)", False),
    _k("rho", "m", LENGTH, "mass eccentricity", 0.0),
    _k("rho_phase", "rad", PHASE, "angle of the eccentricity at t = 0 (x-y plane)", 0.0),
    _k("at", "", NodeRule(), "the node of a beam shaft the body sits on (SHAFT.nodeK): its DOFs are the node's "
       "(x, y, rx, ry, th; x, y, z, rx, ry, th on a shaft with axial = true), its rho an unbalance force there; "
       "none: a lumped body", None),
    _k("Id", "kg m^2", R.Rule("real", lo=0.0, hi=1e9, lo_open=False, hi_open=False), "diametral moment of inertia "
       "on the tilts: of a body at a beam node (with at) or a spatial body (spatial = true; > 0); default J / 2, a "
       "thin disc", None),
    _k("spatial", "", R.Rule("bool"), "a lumped lateral body with the axial z (m) and the tilts rx, ry (rad) as "
       "DOFs besides x, y, th (DOF order x, y, z, rx, ry, th; needs lateral = true, a bearing with krx, kry > 0 and "
       "an axial support kz > 0 on it or on a spatial gear its helical meshes reach)", False),
)

#: The kinds of bearing: the linear spring-damper and the rolling-element bearings (docs/model.md,
#: "Rolling-element bearings").
BEARING_KINDS = ("linear", "ball", "roller")
#: The keys of a rolling-element bearing (kind = "ball" or "roller"): those without a default must be
#: given with such a kind, and none of them with kind = "linear".
ROLLING_KEYS = ("elements", "pitch_diameter", "element_diameter", "contact_angle_deg", "clearance",
                "contact_stiffness", "inner_conformity", "outer_conformity", "roller_length", "youngs_modulus",
                "poisson", "rotating", "defect")
#: The keys that give the contact stiffness from the geometry (without contact_stiffness).
CONTACT_GEOMETRY_KEYS = ("inner_conformity", "outer_conformity", "roller_length", "youngs_modulus", "poisson")
#: The race conformity (groove radius over ball diameter) where a ball bearing gives none.
DEFAULT_CONFORMITY = 0.52
#: Which ring of a rolling bearing turns with its body.
ROTATING_RINGS = ("inner", "outer")
#: Most rolling elements of one bearing (as the core).
MAX_ROLLING_ELEMENTS = 60

#: Where a bearing defect may be (docs/model.md, "Bearing defects").
DEFECT_RACES = ("outer", "inner", "ball")

#: The keys of a rolling bearing's `[bearing.defect]` table.
DEFECT = (
    _k("race", "", R.choice(*DEFECT_RACES), "where the defect is: 'outer' or 'inner' (the race of that ring: "
       "fixed, or turning with the body where it is the bearing's rotating ring) or 'ball' (one rolling element, "
       "spinning with it)"),
    _k("angle_deg", "deg", R.within(1e4), "the defect's centre at time 0: on a race, its angle from the x axis "
       "towards y (a race turning with the body carries it round); on a ball, its angle from the ball's point "
       "facing the outer race", 0.0),
    _k("width", "m", R.interval(0.0, 1.0, True, False), "the defect's length in the rolling direction (at most a "
       "quarter of its race's or element's circumference)"),
    _k("depth", "m", R.interval(0.0, 0.5, True, False), "the defect's depth (an element drops by at most what its "
       "curvature lets it into a defect shorter than its diameter)"),
    _k("element", "", R.integer(0, MAX_ROLLING_ELEMENTS - 1), "the defective rolling element's index, 0 to Z - 1 "
       "(race = 'ball' only; default 0, the element that starts at angle 0, along x)", None),
)


class DefectRule:
    """The rule of a rolling bearing's `defect` key: a table of the `DEFECT` keys."""

    kind = "defect"
    allowed = "a table {race, angle_deg, width, depth, element} (docs/model.md, 'Bearing defects')"

    def check(self, name: str, v: Any, unit: str | None = None, what: str = "key") -> dict[str, Any]:
        return check_element(name, v, DEFECT)


class SpeedTableRule:
    """The rule of a linear bearing's `speed_table` key: a table of `rpm` and the coefficients
    over it (`supports.check_speed_table`)."""

    kind = "speed_table"
    allowed = ("a table {rpm = [...], kx = [...], ...}: at least 2 strictly ascending speeds >= 0 (r/min) and one "
               "value per speed for each of kx, ky, kxy, kyx, cx, cy, cxy, cyx it gives")

    def check(self, name: str, v: Any, unit: str | None = None, what: str = "key") -> dict[str, tuple[float, ...]]:

        return check_speed_table(name, v, self.allowed)


class NodeOrBodyRule:
    """A coupling's end: a beam shaft's node `SHAFT.nodeK` or a lateral body's name."""

    kind = "node_or_body"
    allowed = "a beam shaft's node SHAFT.nodeK or a lateral body's name"

    def check(self, name: str, v: Any, unit: str | None = None, what: str = "key") -> str:
        if isinstance(v, str) and len(v) <= 80 and (NodeRule.pattern.match(v) or _NAME_RE.match(v)):
            return v
        raise R.ParameterError(f"invalid {what} '{name}' = {R.show(v)}: allowed {self.allowed}")


#: The keys of a linear bearing beside kx, ky, cx, cy (docs/model.md, "Bearings at nodes and couplings"):
#: cross-coupled, tilting, over speed; none of them on a ball or roller bearing.
LINEAR_BEARING_KEYS = ("kxy", "kyx", "cxy", "cyx", "krx", "kry", "crx", "cry", "kz", "cz", "offset", "speed_table")
#: The coefficients a bearing's speed table may give (as the core's TABLE_KEYS).
SPEED_TABLE_KEYS = ("kx", "ky", "kxy", "kyx", "cx", "cy", "cxy", "cyx")
_TILT_STIFFNESS = R.Rule("real", lo=0.0, hi=1e11, lo_open=False, hi_open=False)
_TILT_DAMPING = R.Rule("real", lo=0.0, hi=1e7, lo_open=False, hi_open=False)

BEARING = (
    _k("body", "", BODY_NAME, "the supported body (lateral = true, or a body at a beam node); exactly one of body, at",
       None),
    _k("at", "", NodeRule(), "the beam shaft's node the bearing supports directly (SHAFT.nodeK; no body needed there); "
       "exactly one of body, at", None),
    _k("kind", "", R.choice(*BEARING_KINDS), "linear (springs kx, ky and dampers cx, cy) or a rolling-element "
       "bearing: ball or roller (Hertzian contacts of its rolling elements with clearance, the dampers cx, cy)",
       "linear"),
    _k("kx", "N/m", STIFFNESS, "stiffness in x (required with kind = 'linear'; not with ball, roller)", None),
    _k("ky", "N/m", STIFFNESS, "stiffness in y (required with kind = 'linear'; not with ball, roller)", None),
    _k("cx", "N s/m", DAMPING, "damping in x", 0.0),
    _k("cy", "N s/m", DAMPING, "damping in y", 0.0),
    _k("kxy", "N/m", R.within(1e11), "cross-coupled stiffness: the x force per unit y displacement, f = -[[kx, kxy], "
       "[kyx, ky]] (x, y) (linear; default 0)", None),
    _k("kyx", "N/m", R.within(1e11), "cross-coupled stiffness: the y force per unit x displacement (linear; default 0; "
       "kxy != kyx is a circulatory, non-conservative force)", None),
    _k("cxy", "N s/m", R.within(1e7), "cross-coupled damping: the x force per unit y velocity (linear; default 0)", None),
    _k("cyx", "N s/m", R.within(1e7), "cross-coupled damping: the y force per unit x velocity (linear; default 0)", None),
    _k("krx", "N m/rad", _TILT_STIFFNESS, "tilting stiffness on rx (linear, at a beam node or of a spatial body; "
       "default 0)", None),
    _k("kry", "N m/rad", _TILT_STIFFNESS, "tilting stiffness on ry (linear, at a beam node or of a spatial body; "
       "default 0)", None),
    _k("crx", "N m s/rad", _TILT_DAMPING, "tilting damping on rx (linear, at a beam node or of a spatial body; "
       "default 0)", None),
    _k("cry", "N m s/rad", _TILT_DAMPING, "tilting damping on ry (linear, at a beam node or of a spatial body; "
       "default 0)", None),
    _k("kz", "N/m", _TILT_STIFFNESS, "axial stiffness on z (linear, of a spatial body or at a node of a beam "
       "shaft with axial = true; default 0)", None),
    _k("cz", "N s/m", DAMPING, "axial damping on z (linear, of a spatial body or at a node of a beam "
       "shaft with axial = true; default 0)", None),
    _k("offset", "m", R.within(100.0), "axial position of the bearing on a spatial body, from the body's reference point "
       "(its gear's face centre) along +z: its kx, ky, kxy, kyx, cx, cy, cxy, cyx act at (x + offset ry, y - offset "
       "rx), a rigid shaft on bearings at their places (linear; default 0)", None),
    _k("speed_table", "", SpeedTableRule(), "coefficients over the supported body's own speed ([bearing.speed_table]: "
       "rpm = [...] ascending, and arrays of kx, ky, kxy, kyx, cx, cy, cxy, cyx, one value per speed; linear "
       "interpolation, a speed outside the table an error; a key in the table is not given as a scalar; linear)", None),
    _k("elements", "", R.integer(3, MAX_ROLLING_ELEMENTS), "number Z of rolling elements (ball, roller: required)",
       None),
    _k("pitch_diameter", "m", R.interval(0.0, 10.0, True, False), "pitch diameter D of the rolling elements' "
       "centres (ball, roller: required)", None),
    _k("element_diameter", "m", R.interval(0.0, 1.0, True, False), "diameter d of a rolling element, < "
       "pitch_diameter (ball, roller: required)", None),
    _k("contact_angle_deg", "deg", R.Rule("real", lo=0.0, hi=90.0, lo_open=False, hi_open=True), "contact angle "
       "alpha (ball, roller; default 0): the cage speed (g = d/D cos(alpha), see rotating), the fault frequencies "
       "and, from the geometry, the radial contact stiffness", None),
    _k("clearance", "m", LENGTH, "diametral (radial internal) clearance: the inner ring's whole radial free play, "
       "clearance / 2 to each rolling element with the rings concentric (ball, roller; default 0)", None),
    _k("contact_stiffness", "N/m^1.5 (ball), N/m^(10/9) (roller)", R.upto(1e14), "Hertzian stiffness K of one "
       "rolling element's contacts with both races: force K delta^(3/2) (ball) or K delta^(10/9) (roller) at "
       "deflection delta (ball, roller; default: from the geometry and material, Hertz's point contacts for balls, "
       "Palmgren's line contacts for steel rollers, docs/model.md)", None),
    _k("inner_conformity", "", R.interval(0.5, 1.0, True, True), "inner race groove radius over the ball "
       "diameter, f_i (ball, for the contact stiffness from the geometry; default 0.52)", None),
    _k("outer_conformity", "", R.interval(0.5, 1.0, True, True), "outer race groove radius over the ball "
       "diameter, f_o (ball, for the contact stiffness from the geometry; default 0.52)", None),
    _k("roller_length", "m", R.interval(0.0, 1.0, True, False), "effective length l of a roller's contact (roller: "
       "required for the contact stiffness from the geometry)", None),
    _k("youngs_modulus", "Pa", R.interval(1e9, 1.2e12, False, False), "Young's modulus E of the rings and elements "
       "(ball, for the contact stiffness from the geometry; default 2.06e11, steel)", None),
    _k("poisson", "", R.interval(0.0, 0.5, False, True), "Poisson's ratio nu of the rings and elements (ball, for "
       "the contact stiffness from the geometry; default 0.3)", None),
    _k("rotating", "", R.choice(*ROTATING_RINGS), "the ring that turns with the body, the other fixed: 'inner' (a "
       "shaft in the bearing; default) or 'outer' (a gear or wheel on a bearing on a fixed axle); the cage turns at "
       "w_i (1 - g) / 2 + w_o (1 + g) / 2, g = d/D cos(alpha) (ball, roller)", None),
    _k("defect", "", DefectRule(), "a localised defect on a race or a rolling element ([bearing.defect]: race, "
       "angle_deg, width, depth, element; ball, roller)", None),
)

#: The kinds of shaft: a torsional spring-damper between two bodies, or a finite-element beam shaft
#: (docs/model.md, "Beam shafts").
SHAFT_KINDS = ("torsional", "beam")
#: What a reduced beam shaft keeps physical at its kept nodes (`[[shaft]] boundary`, docs/model.md,
#: "Reduction of beam shafts"): the DOFs something acts on (the default), or every DOF of the node.
BOUNDARIES = ("attached", "nodes")
#: The keys only a beam shaft takes (and those it needs: name, E, rho, elements, G or nu).
BEAM_KEYS = ("name", "E", "G", "nu", "rho", "shear_coefficient", "elements", "shear", "rotary_inertia", "gyroscopic",
             "beta", "modes", "axial", "boundary")
#: The keys of one element of a beam shaft (`elements = [{L, od, id}, ...]`).
BEAM_SECTION = (
    _k("L", "m", R.interval(0.0, 100.0, True, False), "length of the element"),
    _k("od", "m", R.interval(0.0, 10.0, True, False), "outer diameter"),
    _k("id", "m", R.Rule("real", lo=0.0, hi=10.0, lo_open=False, hi_open=True), "inner diameter (< od; 0: solid)", 0.0),
)
#: Most elements of one beam shaft (its nodes count in the train's 256 DOFs, 5 each).
MAX_BEAM_ELEMENTS = 50
_OPTIONAL_BOOL = R.Rule("bool")


class SectionsRule:
    """The elements of a beam shaft: a list of tables {L, od, id}, from node 0 on."""

    kind = "sections"
    allowed = f"a list of 1 to {MAX_BEAM_ELEMENTS} tables {{L, od, id}} (m)"

    def check(self, name: str, v: Any, unit: str | None = None, what: str = "key") -> tuple[dict[str, Any], ...]:
        if isinstance(v, (str, bytes, dict)) or not hasattr(v, "__len__") or not 1 <= len(v) <= MAX_BEAM_ELEMENTS:
            raise R.ParameterError(f"invalid {what} '{name}' = {R.show(v)}: allowed {self.allowed}")
        out = tuple(check_element(f"{name}[{i}]", e, BEAM_SECTION) for i, e in enumerate(v))
        for i, e in enumerate(out):
            if not e["id"] < e["od"]:
                raise R.ParameterError(f"invalid {what} '{name}[{i}].id' = {e['id']!r} (m): allowed less than "
                                       f"od = {e['od']!r} m")
        return out


SHAFT = (
    _k("kind", "", R.choice(*SHAFT_KINDS), "torsional (a spring-damper kt, ct between body_a and body_b) or beam (a "
       "finite-element Timoshenko shaft: nodes NAME.node0 ... NAME.nodeN with x, y, rx, ry, th, and z with axial)",
       "torsional"),
    _k("body_a", "", BODY_NAME, "first body (torsional: required)", None),
    _k("body_b", "", BODY_OR_GROUND, f"second body, or '{GROUND}' (the fixed frame; torsional)", GROUND),
    _k("kt", "N m/rad", STIFFNESS, "torsional stiffness (torsional: required)", None),
    _k("ct", "N m s/rad", DAMPING, "torsional damping (torsional)", 0.0),
    _k("name", "", BODY_NAME, "name of a beam shaft: its nodes are NAME.node0 ... NAME.nodeN (beam: required)", None),
    _k("E", "Pa", R.interval(0.0, 1e15, True, False), "Young's modulus (beam: required)", None),
    _k("G", "Pa", R.interval(0.0, 1e15, True, False), "shear modulus (beam: G or nu)", None),
    _k("nu", "", R.interval(-1.0, 0.5, True, True), "Poisson's ratio, G = E / (2 (1 + nu)) (beam: G or nu)", None),
    _k("rho", "kg/m^3", R.interval(0.0, 1e5, True, False), "density (beam: required)", None),
    _k("shear_coefficient", "", R.interval(0.0, 10.0, True, False), "Timoshenko shear coefficient k of every element "
       "(beam; default Cowper's for each hollow circular section, as geardyn.rotor)", None),
    _k("elements", "", SectionsRule(), "the shaft's elements from node 0, [{L, od, id}, ...] in m (beam: required)",
       None),
    _k("shear", "", _OPTIONAL_BOOL, "shear deformation in bending (beam; false: Euler-Bernoulli stiffness)", True),
    _k("rotary_inertia", "", _OPTIONAL_BOOL, "rotary inertia of the sections (beam)", True),
    _k("gyroscopic", "", _OPTIONAL_BOOL, "the sections' gyroscopic term (beam; the discs' is always kept)", True),
    _k("beta", "s", R.Rule("real", lo=0.0, hi=1.0, lo_open=False, hi_open=False), "stiffness-proportional damping "
       "C = beta K of the elements (beam; damping ratio beta w / 2 of a shaft mode at w rad/s)", 0.0),
    _k("modes", "", R.integer(0, 5 * MAX_BEAM_ELEMENTS), "Craig-Bampton reduction (beam): the nodes something is "
       "at (bodies, bearings, unbalances, couplings) stay physical, the others are condensed into their static "
       "response and this many lowest fixed-interface modes (DOFs NAME.mode1 ...; 0: static condensation); "
       "none: the full shaft", None),
    _k("boundary", "", R.choice(*BOUNDARIES), "what a reduced shaft keeps physical at its kept nodes (beam, with "
       "modes): 'attached' (default) the DOFs something outside the shaft acts on: x, y, (z,) th of every kept node "
       "and its tilts rx, ry only where a bearing's tilting coefficients (krx, kry, crx, cry), a coupling's tilting "
       "terms or a helical mesh act on them, the other tilts condensed with the interior (their stiff constraint "
       "modes gone); 'nodes' every DOF of the kept nodes", None),
    _k("axial", "", _OPTIONAL_BOOL, "the nodes' axial displacement z (beam): true gives each node x, y, z, rx, ry, "
       "th (the rod's stiffness E A / L and axial mass: the axial modes, the helical meshes' axial loads), false x, "
       "y, rx, ry, th (z held; in a straight shaft it is decoupled from bending and torsion); default true where a "
       "helical [[mesh]] has a gear at one of its nodes or a [[bearing]] with kz > 0 sits at one, else false; true "
       "needs a thrust bearing of its own, a bearing with kz > 0 at one of its nodes (a helical mesh to a held gear "
       "does not hold it: the shaft could screw along the mate's helix)", None),
)

#: A coupling's stiffness: up to 1e14 (N/m, N m/rad), stiff enough to join two shafts as one.
_COUPLING_STIFFNESS = R.upto(1e14, lo_open=False)

COUPLING = (
    _k("a", "", NodeOrBodyRule(), "one end: a beam node SHAFT.nodeK or a lateral body"),
    _k("b", "", NodeOrBodyRule(), "the other end, on another shaft, turning at the same nominal speed"),
    _k("kx", "N/m", _COUPLING_STIFFNESS, "lateral stiffness on the difference of the ends' x", 0.0),
    _k("ky", "N/m", _COUPLING_STIFFNESS, "lateral stiffness on the difference of the ends' y", 0.0),
    _k("krx", "N m/rad", _COUPLING_STIFFNESS, "tilting stiffness on the difference of rx (two nodes only)",
       0.0),
    _k("kry", "N m/rad", _COUPLING_STIFFNESS, "tilting stiffness on the difference of ry (two nodes only)",
       0.0),
    _k("kt", "N m/rad", _COUPLING_STIFFNESS, "torsional stiffness on the difference of the rotations", 0.0),
    _k("cx", "N s/m", DAMPING, "lateral damping on x", 0.0),
    _k("cy", "N s/m", DAMPING, "lateral damping on y", 0.0),
    _k("crx", "N m s/rad", DAMPING, "tilting damping on rx (two nodes only)", 0.0),
    _k("cry", "N m s/rad", DAMPING, "tilting damping on ry (two nodes only)", 0.0),
    _k("ct", "N m s/rad", DAMPING, "torsional damping", 0.0),
)

MESH = (
    _k("gear_a", "", BODY_NAME, "driving-side gear (delta > 0 when it leads)"),
    _k("gear_b", "", BODY_NAME, "driven-side gear"),
    _k("km", "N/m", STIFFNESS, "mean mesh stiffness, along the normal line of action of a helical mesh (required; "
       "with a [mesh.geometry] the default is the geometry's mean)", None),
    _k("cm", "N s/m", DAMPING, "mesh damping", 0.0),
    _k("b", "m", LENGTH, "half of the backlash: contact is lost while |delta| < b", 0.0),
    _k("pressure_angle_deg", "deg", R.interval(0.0, 90.0), "pressure angle (the transverse one, alpha_t, of a "
       "helical mesh)", 20.0),
    _k("helix_angle_deg", "deg", R.Rule("real", lo=0.0, hi=MAX_HELIX_DEG, lo_open=False, hi_open=True), "helix "
       "angle beta at the pitch cylinder (0: spur): the line of action in 3-D at the base helix angle beta_b, "
       "tan(beta_b) = tan(beta) cos(alpha_t); km, cm, b and the transmission error act along it (docs/model.md, "
       "'Helical meshes'); between planar gears its transverse projection", 0.0),
    _k("hand", "", R.choice("left", "right"), "hand of gear_a's helix (gear_b has the other; required with "
       "helix_angle_deg > 0): right pushes gear_a along +z at a positive mesh force", None),
    _k("orientation_deg", "deg", R.within(360.0), "orientation of the mesh in the x-y plane (which side of "
       "gear_a the line of action lies on)", 0.0),
    _k("stiffness", "", R.choice("rectangular", "harmonic", "fourier", "constant", "table"),
       "shape of the mesh stiffness k(t) ('table': from the mesh's geometry)", "constant"),
    _k("geometry", "", GeometryRule(), "gear geometry of the pair ([mesh.geometry]: module, face_width, ...; "
       "docs/geometry.md), used with stiffness = 'table' and by te = 'loaded' (the loaded TE as e(t))", None),
    _k("eps", "", R.interval(1.0, 2.0), "contact ratio (rectangular stiffness)", 1.557),
    _k("kd_ks", "", R.interval(1.0, 10.0, False, False), "double- to single-tooth stiffness ratio (rectangular)", 1.5),
    _k("k_amp", "", R.interval(-1.0, 1.0), "relative amplitude a of the harmonic stiffness km (1 + a cos(w_m t + phi_k))",
       0.2),
    _k("k_cos", "", COEFFS, "relative cosine coefficients of the Fourier stiffness", ()),
    _k("k_sin", "", COEFFS, "relative sine coefficients of the Fourier stiffness", ()),
    _k("phi_k", "rad", PHASE, "phase of the mesh stiffness (time shift phi_k / w_m)", 0.0),
    _k("em", "m", R.within(1e-2), "mean static transmission error", 0.0),
    _k("er", "m", LENGTH, "amplitude of the static transmission error fluctuation er sin(w_m t + phi_m)", 0.0),
    _k("phi_m", "rad", PHASE, "phase of the static transmission error: e(t) is a function of theta = w_m t + phi_m",
       0.0),
    _k("te_cos", "m", TE_COEFFS, "cosine coefficients of the static transmission error series "
       "sum_n te_cos[n-1] cos(n theta) (harmonics of the mesh frequency, added to er sin(theta))", ()),
    _k("te_sin", "m", TE_COEFFS, "sine coefficients of the static transmission error series "
       "sum_n te_sin[n-1] sin(n theta)", ()),
    _k("damping", "", R.choice("contact", "always"), "mesh damping only in contact, or always on", "contact"),
)

TORQUE = (
    _k("body", "", BODY_NAME, "the body the torque acts on"),
    _k("mean", "N m", SIGNED_TORQUE, "mean torque, positive in the body's direction of rotation (a load is negative)",
       0.0),
    _k("amplitude", "N m", SIGNED_TORQUE, "amplitude A of the fluctuation A sin(order w_of t + phase)", 0.0),
    _k("order", "", R.upto(1e4, lo_open=False), "frequency of the fluctuation as an order of the rotation of 'of' "
       "(0: constant)", 1.0),
    _k("of", "", BODY_NAME, "the body whose rotation the order counts (default: the body itself)", None),
    _k("phase", "rad", PHASE, "phase of the fluctuation", 0.0),
    _k("series", "", SeriesRule(), "a measured torque history: the file of its samples (time in s, torque in N m; "
       "docs/systems.md, 'Measured load histories'); the torque is then the series times scale (mean and amplitude 0)",
       None),
    _k("variable", "", TextRule(), "the torque's column of a CSV series (by its header) or its NetCDF/Zarr variable "
       "(default: the second column, the only data variable)", None),
    _k("interpolation", "", R.choice(*INTERPOLATIONS), "between the samples of a series: linear (each sample a time "
       "break of the integration) or cubic (a spline with continuous second derivative)", "linear"),
    _k("scale", "", R.within(1e6), "factor on the values of a series (e.g. -1 for a load history given positive)", 1.0),
    _k("law", "", R.choice("harmonic", "linear", "quadratic", "speed"), "how the torque follows its body's speed w "
       "(nominal w_b): 'harmonic' the time law alone; 'linear' minus slope (w - w_b) (a motor's or generator's "
       "characteristic); 'quadratic' plus mean ((w / w_b) |w / w_b| - 1) (a fan, pump or propeller: mean is the "
       "torque at w_b); 'speed' a prescribed speed w = w_b + ripple sin(order w_of t + phase) (a speed-controlled "
       "drive on a torsional body or a beam node: its torque is the reaction that holds it; mean and amplitude 0)",
       "harmonic"),
    _k("slope", "N m s/rad", R.upto(1e7), "slope c of law = 'linear': the torque falls by c per rad/s of speed above "
       "the body's nominal speed (required with it)", None),
    _k("ripple", "rad/s", R.within(1e4), "amplitude of the speed ripple of law = 'speed' (required with it; 0: the "
       "nominal speed exactly)", None),
)

#: An unbalance's `me`: up to 1e4 kg m (a multi-megawatt wind rotor of 1e5 kg at balance grade G 6.3 and
#: 15 r/min has about 400 kg m).
UNBALANCE_ME = R.interval(0.0, 1e4, True, False)

UNBALANCE = (
    _k("at", "", NodeOrBodyRule(), "where the unbalance sits: a beam shaft's node SHAFT.nodeK, or a lateral body "
       "(lateral = true, or a body at a node); it turns with that body"),
    _k("me", "kg m", UNBALANCE_ME, "the unbalance: its mass times its radius from the axis, m e (its force is "
       "me phi'^2 at the body's rotation rate phi')"),
    _k("phase_deg", "deg", R.within(1e4), "the unbalance's angle at t = 0, from x in the sense of the body's "
       "rotation (towards y; towards -y on a body turning clockwise with [speed] senses = 'physical')", 0.0),
    _k("name", "", BODY_NAME, "a name for the unbalance in tables and figures (default: unbalance[i])", None),
)

SPEED_KEYS = (
    _k("body", "", BODY_NAME, "the body whose speed is given (every other speed follows from the tooth counts)"),
    _k("rpm", "r/min", SPEED, "its mean speed"),
    _k("senses", "", R.choice("common", "physical"),
       "which way the bodies turn in the common x-y frame: 'common' (every body counter-clockwise seen from +z, "
       "each shaft the mirror image of the real one across its mesh's line of action) or 'physical' (the reference "
       "counter-clockwise, an external mesh reverses the sense, a shaft or coupling keeps it: the gyroscopic "
       "terms, unbalances, eccentric mass centres, rolling bearings' cages and the whirl labels turn each body's "
       "own way; refused with a [[planetary]] stage)", "common"),
)

GRAVITY = _k("gravity", "", R.Rule("bool"), "gravity 9.81 m/s^2 along -y on the lateral bodies", True)
POINCARE_PERIOD = _k("poincare_period", "s", R.interval(0.0, 1e9, True, False),
                     "period of the Poincare section (default: the common period of all excitations; needed when "
                     "they are not commensurate)", None)

#: The top-level keys (not in a table).
TOP = (GRAVITY, POINCARE_PERIOD)

#: Most meshes of one train (the contact state of a mode has one bit per switching function).
MAX_MESHES = 32

#: Standard gravity used with `gravity = true` (m/s^2).
G = 9.81

#: The element lists, in the order of a description.
LISTS: dict[str, tuple[Key, ...]] = {"body": BODY, "bearing": BEARING, "shaft": SHAFT, "mesh": MESH, "torque": TORQUE,
                                     "coupling": COUPLING, "unbalance": UNBALANCE}

#: Every section: the element lists, the planetary stages (`system/planetary.py`), the `speed`
#: table and the top-level keys.
SECTIONS = (*LISTS, "planetary", "speed", *(k.name for k in TOP))


def keys_of(section: str) -> tuple[Key, ...]:
    """The key records of a section (`body`, ..., `speed`)."""
    return SPEED_KEYS if section == "speed" else LISTS[section]


def key_named(section: str, name: str) -> Key | None:
    return next((k for k in keys_of(section) if k.name == name), None)
