"""Planetary stages in a gear-train description: the keys of `[[planetary]]` and its
tables (`sun`, `ring`, `carrier`, `planet`, `sun_planet`, `ring_planet`), their
validation and their part of the assembled record (docs/systems.md, "Planetary stages").

A stage named NAME has the members `NAME_sun`, `NAME_ring`, `NAME_carrier` (which a
`[[shaft]]` and `[speed]` may name like bodies) and the planets `NAME_planet0` ...
The core assembles the model of Lin & Parker (1999): its linear part for modal analysis,
and with every sun-planet and ring-planet mesh a backlash mesh with time-varying stiffness
and transmission error (delayed by its mesh phase, Parker & Lin 2004) for time integration.

Besides the keys, a stage must be buildable (`check_layout`, unless `layout_check = false`):
the assembly condition of its planets and room for their tip circles. The held member is
`held` or the one member with kt > 0 (the carrier: a star stage); per-planet pin position and
tooth-spacing errors become constant transmission errors of the planet's meshes in the core.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .. import _rules as R
from ..errors import ParameterError
from ..geometry.internal import MIN_TOOTH_DIFFERENCE
from ..params import DAMPING, INERTIA, MASS
from .fields import BASE_RADIUS, BODY_NAME, MESH, REQUIRED, Key

#: Support and bearing stiffness: 0 (free) allowed.
SUPPORT = R.upto(1e12, lo_open=False)
TORSION = R.upto(1e12, lo_open=False)
#: Most planets of one stage.
MAX_PLANETS = 16
#: Largest pin position or tooth-spacing error (m): an error, not another layout.
PIN_LIMIT = 1e-3
#: Tolerance of the meshing condition of given planet angles, in teeth (a fraction of a tooth pitch).
ASSEMBLY_TOL = 1e-4
#: Least gap between adjacent planets' tip circles, in modules (the bottom clearance of the basic rack).
TIP_CLEARANCE = 0.25

#: The rotating members a shaft or [speed] may name, in the order of the core's extended index.
MEMBERS = ("sun", "ring", "carrier")


def _k(name: str, unit: str, rule: Any, doc: str, default: Any = REQUIRED) -> Key:
    return Key(name, unit, rule, doc, default)


def _central(what: str, radius: Key, gear: bool) -> tuple[Key, ...]:
    return (
        _k("mass", "kg", MASS, f"mass of the {what}"),
        _k("J", "kg m^2", INERTIA, f"polar moment of inertia of the {what}"),
        radius,
        *((_k("teeth", "", R.integer(1, 1000), f"number of teeth of the {what}"),) if gear else ()),
        _k("kx", "N/m", SUPPORT, f"bearing stiffness of the {what} in x (0: floating)", 0.0),
        _k("ky", "N/m", SUPPORT, f"bearing stiffness of the {what} in y (0: floating)", 0.0),
        _k("kt", "N m/rad", TORSION, f"torsional support of the {what} to ground (> 0: the held member; a fixed "
           "ring is a large kt)", 0.0),
        _k("cx", "N s/m", DAMPING, "bearing damping in x", 0.0),
        _k("cy", "N s/m", DAMPING, "bearing damping in y", 0.0),
        _k("ct", "N m s/rad", DAMPING, "torsional support damping", 0.0),
        *_axial(what, ("kz", "krx", "kry"), ("cz", "crx", "cry")),
    )


def _axial(what: str, stiff: tuple[str, ...], damp: tuple[str, ...]) -> tuple[Key, ...]:
    """A spatial stage's axial and tilting keys of a member (only with spatial = true)."""
    unit = {"kz": "N/m", "cz": "N s/m"}
    doc = {"kz": "axial", "krx": "tilting (about x)", "kry": "tilting (about y)", "ktilt": "tilting (about e_r and e_t, "
           "relative to the carrier's tilt)", "cz": "axial", "crx": "tilting", "cry": "tilting", "ctilt": "tilting"}
    where = "on its carrier pin" if what == "planet" else "to ground"
    return (
        *(_k(k, unit.get(k, "N m/rad"), SUPPORT, f"{doc[k]} support stiffness of the {what} {where} (spatial = true "
             "only; required > 0 there)", None) for k in stiff),
        *(_k(k, unit.get(k, "N m s/rad"), DAMPING, f"{doc[k]} support damping of the {what} (spatial = true only; "
             "default 0)", None) for k in damp),
        _k("Id", "kg m^2", INERTIA, f"diametral moment of inertia of the {what} on its tilts (spatial = true only; "
           "default J / 2)", None),
    )


SUN = (*_central("sun", _k("base_radius", "m", BASE_RADIUS, "base-circle radius of the sun"), True),
       _k("hand", "", R.choice("left", "right"), "hand of the sun's helix (required with a helical stage, "
          "sun_planet.helix_angle_deg > 0; the planets have the other hand, the ring the planets'): right pushes the "
          "sun along +z at a positive mesh force", None))
RING = _central("ring", _k("base_radius", "m", BASE_RADIUS, "base-circle radius of the ring (internal gear)"), True)
CARRIER = _central("carrier", _k("radius", "m", BASE_RADIUS, "radius of the circle of the planet centres (default: "
                                 "(sun + planet base radius) / cos(sun_planet pressure angle), the centre distance)",
                                 None), False)
#: Relative tolerance of the carrier radius against the centre distances of the two meshes.
CENTRE_RTOL = 1e-3
PLANET = (
    _k("mass", "kg", MASS, "mass of one planet"),
    _k("J", "kg m^2", INERTIA, "polar moment of inertia of one planet"),
    _k("base_radius", "m", BASE_RADIUS, "base-circle radius of the planets"),
    _k("teeth", "", R.integer(1, 1000), "number of teeth of the planets"),
    _k("k", "N/m", SUPPORT, "planet bearing stiffness to the carrier, radial = tangential (or kr and kt)", None),
    _k("kr", "N/m", SUPPORT, "radial planet bearing stiffness (default k)", None),
    _k("kt", "N/m", SUPPORT, "tangential planet bearing stiffness (default k)", None),
    _k("cr", "N s/m", DAMPING, "radial planet bearing damping", 0.0),
    _k("ct", "N s/m", DAMPING, "tangential planet bearing damping", 0.0),
    *_axial("planet", ("kz", "ktilt"), ("cz", "ctilt")),
)
def _stage_mesh_key(k: Key) -> Key:
    if k.name == "km":
        return Key("km", k.unit, k.rule, "mean mesh stiffness (required; with a geometry the default is the "
                   "geometry's mean)", None)
    if k.name == "geometry":
        return Key(k.name, k.unit, k.rule, "gear geometry of the pair (the keys of [mesh.geometry], teeth from the "
                   "stage; sun-planet an external, ring-planet an internal pair; torque: the sun's or the ring's, "
                   "shared by the planets; docs/geometry.md), used with stiffness = 'table' and by te = 'loaded'", None)
    if k.name == "helix_angle_deg":
        return Key(k.name, k.unit, k.rule, "helix angle beta at this mesh's pitch cylinder (0: spur; > 0 needs "
                   "sun.hand): the mesh along its normal line of action at the base helix angle beta_b, tan(beta_b) = "
                   "tan(beta) cos(alpha_t) with alpha_t its pressure_angle_deg, km, cm, b, em, er along that line; in "
                   "a planar stage its transverse projection. Both meshes share the planets' base helix: the "
                   "ring-planet default is the angle of the sun-planet's beta_b at the ring-planet pressure angle", None)
    return k


#: The keys of a [[mesh]] without the gears and the orientation (the stage's geometry gives them).
STAGE_MESH = tuple(_stage_mesh_key(k) for k in MESH if k.name not in ("gear_a", "gear_b", "orientation_deg", "hand"))

#: The tables of a stage and their keys.
TABLES: dict[str, tuple[Key, ...]] = {"sun": SUN, "ring": RING, "carrier": CARRIER, "planet": PLANET,
                                      "sun_planet": STAGE_MESH, "ring_planet": STAGE_MESH}


@dataclass(frozen=True)
class TableRule:
    """A sub-table of keys (`sun`, `planet`, ...)."""

    keys: tuple[Key, ...]
    kind: str = "table"

    @property
    def allowed(self) -> str:
        return "a table of keys (" + ", ".join(k.name for k in self.keys) + ")"


#: The keys of [[planetary]] itself, the tables last.
PLANETARY = (
    _k("name", "", BODY_NAME, "name of the stage: its members are NAME_sun, NAME_ring, NAME_carrier "
       "(names a [[shaft]] and [speed] may use) and NAME_planet0 ..."),
    _k("planets", "", R.integer(1, MAX_PLANETS), "number of planets N"),
    _k("planet_angles_deg", "deg", R.seq(720.0, MAX_PLANETS), "angles of the planet centres on the carrier "
       "(default: equally spaced, 360 n / N)", ()),
    _k("gamma_rs", "", R.within(1.0), "sun-ring mesh phase: the delay of the ring-planet meshes' stiffness and "
       "transmission error against the sun-planet meshes' at planet angle 0, in mesh periods", 0.0),
    _k("spatial", "", R.Rule("bool"), "a spatial stage: every member's axial displacement z and two tilts besides "
       "its planar DOFs (central members z, rx, ry on their supports kz, krx, kry; planets z, tilt_r, tilt_t on their "
       "pins, planet.kz, planet.ktilt), a helical mesh along its normal line of action in 3-D (no gyroscopic terms; "
       "not with carrier_rotation)", False),
    _k("carrier_rotation", "", R.Rule("bool"), "the carrier-rotation (gyroscopic and centripetal) terms: the stage's "
       "translations in the frame turning with the carrier at its nominal speed (needs isotropic supports of sun, "
       "ring and carrier)", False),
    _k("held", "", R.choice(*MEMBERS), "the member held at rest: 'ring', 'sun' or 'carrier' (a star stage; default: "
       "the one member with kt > 0; needed when several have kt > 0: the others turn at their nominal speeds, their kt "
       "a drive holding the speed, e.g. a carrier turning at a constant speed beside a held ring)", None),
    _k("pin_error_radial", "m", R.seq(PIN_LIMIT, MAX_PLANETS), "position error of each planet's pin along its "
       "radial direction e_r (one per planet, default none): a constant transmission error sin(alpha_s) e of its "
       "sun-planet and -sin(alpha_r) e of its ring-planet mesh", ()),
    _k("pin_error_tangential", "m", R.seq(PIN_LIMIT, MAX_PLANETS), "position error of each planet's pin along its "
       "tangential direction e_t (the carrier's sense; one per planet): cos(alpha_s) e and cos(alpha_r) e on its "
       "meshes", ()),
    _k("spacing_error_sun", "m", R.seq(PIN_LIMIT, MAX_PLANETS), "tooth-spacing (mesh phase) error of each planet's "
       "sun-planet mesh along its line of action (one per planet): a constant transmission error added to "
       "sun_planet.em", ()),
    _k("spacing_error_ring", "m", R.seq(PIN_LIMIT, MAX_PLANETS), "tooth-spacing error of each planet's ring-planet "
       "mesh (one per planet), added to ring_planet.em", ()),
    _k("layout_check", "", R.Rule("bool"), "check that the stage can be built: the assembly condition of the planets "
       "and no overlap of adjacent planets' tip circles (false: a lumped model whose teeth and radii are not a "
       "buildable stage, e.g. a published example)", True),
    *(_k(t, "", TableRule(keys), f"the {t.replace('_', '-')} {'mesh' if '_' in t else t} (keys below)")
      for t, keys in TABLES.items()),
)


#: The checker of one table against its keys (`validate.check_element`: the same key checks
#: as every element), `(where, data, keys, known=None) -> dict`.
Checker = Callable[..., dict[str, Any]]


def check_stage(i: int, data: Any, check_element: Checker) -> dict[str, Any]:
    """One `[[planetary]]` checked by `check_element`, every default filled."""
    w = f"planetary[{i}]"
    plain = tuple(k for k in PLANETARY if not isinstance(k.rule, TableRule))
    tables = {k.name for k in PLANETARY if isinstance(k.rule, TableRule)}
    if isinstance(data, Mapping):
        head = check_element(w, {k: v for k, v in data.items() if k not in tables},
                             plain, known=[k.name for k in PLANETARY])
        missing = [t for t in TABLES if t not in data]
        if missing:
            t = missing[0]
            raise ParameterError(f"missing table '{w}.{t}' ([{w}.{t}] in TOML): allowed {TableRule(TABLES[t]).allowed}")
    else:
        head = check_element(w, data, plain)
    out = dict(head)
    for t, keys in TABLES.items():
        out[t] = check_element(f"{w}.{t}", data[t], keys)
    n = out["planets"]
    angles = out["planet_angles_deg"]  # () stays: equally spaced, whatever `planets` becomes
    if angles and len(angles) != n:
        raise ParameterError(f"invalid key '{w}.planet_angles_deg' = {R.show(list(angles))} (deg): allowed {n} angles "
                             f"(one per planet, planets = {n})")
    wrapped = [a % 360.0 for a in planet_angles_deg(out)]
    for a in range(n):
        for b in range(a):
            gap = abs(wrapped[a] - wrapped[b])
            if min(gap, 360.0 - gap) < 1e-6:
                raise ParameterError(f"invalid key '{w}.planet_angles_deg' = {R.show(list(angles))} (deg): allowed "
                                     f"distinct planet positions (planets {b} and {a} coincide)")
    p = out["planet"]
    for side in ("kr", "kt"):
        if p[side] is None:
            if p["k"] is None:
                raise ParameterError(f"missing key '{w}.planet.k' (planet bearing stiffness, N/m): allowed a finite "
                                     f"number >= 0, or both kr and kt")
            p[side] = p["k"]
    sun, ring, planet = out["sun"], out["ring"], out["planet"]
    for gear, other in ((sun, "sun"), (ring, "ring")):
        want = planet["base_radius"] * gear["teeth"] / planet["teeth"]
        if abs(gear["base_radius"] - want) > 1e-9 * want:
            raise ParameterError(f"invalid key '{w}.{other}.base_radius' = {gear['base_radius']!r} (m): allowed "
                                 f"{want!r} = planet.base_radius * {gear['teeth']} / {planet['teeth']} (the base radii "
                                 f"of the {other}-planet mesh are proportional to the teeth)")
    if not ring["teeth"] > sun["teeth"] + planet["teeth"]:
        raise ParameterError(f"invalid key '{w}.ring.teeth' = {ring['teeth']}: allowed more than sun.teeth + "
                             f"planet.teeth = {sun['teeth'] + planet['teeth']} (an internal ring around the planets)")
    centre = {"sun_planet": (sun["base_radius"] + planet["base_radius"]) / math.cos(math.radians(out["sun_planet"]["pressure_angle_deg"])),
              "ring_planet": (ring["base_radius"] - planet["base_radius"]) / math.cos(math.radians(out["ring_planet"]["pressure_angle_deg"]))}
    if out["carrier"]["radius"] is None:
        out["carrier"]["radius"] = centre["sun_planet"]
    rc = out["carrier"]["radius"]
    for mesh, want in centre.items():
        if abs(rc - want) > CENTRE_RTOL * want:
            raise ParameterError(f"invalid key '{w}.carrier.radius' = {rc!r} (m): allowed the centre distance of the "
                                 f"{mesh.replace('_', '-')} mesh {want!r} (base radii / cos {mesh}.pressure_angle_deg, "
                                 f"to {CENTRE_RTOL:g} relative; the planets must roll on both base circles)")
    if out["carrier_rotation"]:
        for m in MEMBERS:
            for a, b in (("kx", "ky"), ("cx", "cy")):
                if out[m][a] != out[m][b]:
                    raise ParameterError(f"{w}.{m}: {a} = {out[m][a]!r} and {b} = {out[m][b]!r} differ: with "
                                         "carrier_rotation the supports of sun, ring and carrier must be isotropic "
                                         "(kx = ky, cx = cy)")
    held = [m for m in MEMBERS if out[m]["kt"] > 0]
    if not held:
        raise ParameterError(f"invalid keys '{w}.sun.kt'/'{w}.ring.kt'/'{w}.carrier.kt' (all 0): allowed one of them "
                             "> 0, the held member (e.g. a fixed ring: a large ring.kt; a held carrier: a star stage); "
                             "a free differential is not supported")
    if out["held"] is None and len(held) > 1:
        both = " and ".join(f"{m}.kt" for m in held)
        raise ParameterError(f"missing key '{w}.held' ({both} > 0): allowed held = " + " or ".join(repr(m) for m in held)
                             + ": the member at rest; the other turns at its nominal speed with its kt holding that "
                             "speed (e.g. held = 'ring' for a carrier driven at a constant speed)")
    if out["held"] is not None and out[out["held"]]["kt"] <= 0:
        h = out["held"]
        raise ParameterError(f"invalid key '{w}.held' = {h!r}: allowed a member with kt > 0 ({w}.{h}.kt = "
                             f"{out[h]['kt']!r}; give {h}.kt, the torsional support that holds it)")
    _check_helix(w, out)
    _check_spatial(w, out)
    for key in ERROR_KEYS:
        if out[key] and len(out[key]) != n:
            raise ParameterError(f"invalid key '{w}.{key}' = {R.show(list(out[key]))} (m): allowed {n} values (one per "
                                 f"planet, planets = {n}) or none")
    return out


#: Relative tolerance of the two meshes' base helix angles (the core's `BASE_HELIX_RTOL`).
BASE_HELIX_RTOL = 1e-9


def base_helix_angle(beta_deg: float, alpha_t_deg: float) -> float:
    """The base helix angle beta_b (rad) of the helix angle beta at the transverse pressure angle
    alpha_t (deg): tan(beta_b) = tan(beta) cos(alpha_t)."""
    return math.atan(math.tan(math.radians(beta_deg)) * math.cos(math.radians(alpha_t_deg)))


def _check_helix(w: str, out: dict[str, Any]) -> None:
    """A helical stage (sun_planet.helix_angle_deg > 0): sun.hand given (and only then), the
    ring-planet helix angle the sun-planet's base helix at its own pressure angle (filled in when
    left out, checked when given), no stage geometry with a helix; both angles filled (0: spur)."""
    sp, rp = out["sun_planet"], out["ring_planet"]
    beta = sp["helix_angle_deg"] or 0.0
    hand = out["sun"]["hand"]
    if beta == 0.0:
        if rp["helix_angle_deg"]:
            raise ParameterError(f"invalid key '{w}.ring_planet.helix_angle_deg' = {rp['helix_angle_deg']!r} (deg): "
                                 f"allowed 0 with a spur sun-planet mesh (give {w}.sun_planet.helix_angle_deg: a "
                                 "planet's two meshes share its helix)")
        if hand is not None:
            raise ParameterError(f"invalid key '{w}.sun.hand' = {hand!r}: allowed only with "
                                 f"{w}.sun_planet.helix_angle_deg > 0 (this stage is spur)")
        sp["helix_angle_deg"] = rp["helix_angle_deg"] = 0.0
        return
    if hand is None:
        raise ParameterError(f"missing key '{w}.sun.hand' (the hand of the sun's helix) with "
                             f"{w}.sun_planet.helix_angle_deg = {beta!r}: allowed 'left' or 'right'")
    for kind in ("sun_planet", "ring_planet"):
        if out[kind].get("geometry") is not None:
            raise ParameterError(f"invalid key '{w}.{kind}.geometry' with {w}.sun_planet.helix_angle_deg = {beta!r}: "
                                 "allowed only on a spur stage (a helical stage mesh takes km, cm, b, em, er along "
                                 "its normal line of action, not a geometry)")
    bb = base_helix_angle(beta, sp["pressure_angle_deg"])
    want = math.degrees(math.atan(math.tan(bb) / math.cos(math.radians(rp["pressure_angle_deg"]))))
    given = rp["helix_angle_deg"]
    if given is None:
        rp["helix_angle_deg"] = want
    elif abs(base_helix_angle(given, rp["pressure_angle_deg"]) - bb) > BASE_HELIX_RTOL * bb:
        raise ParameterError(f"invalid key '{w}.ring_planet.helix_angle_deg' = {given!r} (deg): allowed {want!r}, the "
                             f"helix angle at the ring-planet pitch cylinder of the sun-planet's base helix angle "
                             f"{math.degrees(bb)!r} deg (a planet has one base helix; or leave it out)")


#: A spatial stage's keys of the central members and of the planet.
AXIAL_KEYS = {"central": ("kz", "krx", "kry", "cz", "crx", "cry", "Id"), "planet": ("kz", "ktilt", "cz", "ctilt", "Id")}


def _check_spatial(w: str, out: dict[str, Any]) -> None:
    """The axial and tilting keys only with spatial = true, filled there (stiffness and damping 0:
    the core requires the stiffnesses > 0, naming them; `Id` J / 2); not with carrier_rotation."""
    members = [(m, AXIAL_KEYS["central"]) for m in MEMBERS] + [("planet", AXIAL_KEYS["planet"])]
    if not out["spatial"]:
        for m, keys in members:
            for k in keys:
                if out[m][k] is not None:
                    raise ParameterError(f"invalid key '{w}.{m}.{k}' = {out[m][k]!r}: allowed only with {w}.spatial = "
                                         "true (a planar stage has no axial and tilting DOFs)")
        return
    if out["carrier_rotation"]:
        raise ParameterError(f"invalid key '{w}.carrier_rotation' = true: allowed false with {w}.spatial = true (the "
                             "carrier-rotation terms of a spatial stage are not modelled)")
    for m, keys in members:
        for k in keys:
            if out[m][k] is None:
                out[m][k] = out[m]["J"] / 2.0 if k == "Id" else 0.0


def stage_helix(stage: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The core's helix keys of a canonical stage's meshes: `helix_angle_deg` and `hand` of each
    mesh's member a (the sun's for the sun-planet, the ring's, the sun's other, for the ring-planet)."""
    hand = stage["sun"]["hand"]
    if not stage["sun_planet"]["helix_angle_deg"]:
        return {"sun_planet": {"helix_angle_deg": 0.0}, "ring_planet": {"helix_angle_deg": 0.0}}
    other = {"left": "right", "right": "left"}[hand]
    return {"sun_planet": {"helix_angle_deg": stage["sun_planet"]["helix_angle_deg"], "hand": hand},
            "ring_planet": {"helix_angle_deg": stage["ring_planet"]["helix_angle_deg"], "hand": other}}


#: The per-planet error keys of a stage (m).
ERROR_KEYS = ("pin_error_radial", "pin_error_tangential", "spacing_error_sun", "spacing_error_ring")


def held_member(stage: Mapping[str, Any]) -> str:
    """The member a canonical stage holds at rest: `held`, or the one with kt > 0."""
    return stage["held"] or next(m for m in MEMBERS if stage[m]["kt"] > 0)


def estimated_planet_tip(stage: Mapping[str, Any]) -> tuple[float, float]:
    """The planet's tip radius and module estimated from its teeth and base radius (m): the
    working pitch radius of the sun-planet mesh `r_w = r_b / cos(alpha_s)` (the carrier radius
    split in the ratio of the teeth), the module `m = 2 r_w / z_p`, the addendum one module."""
    p = stage["planet"]
    rw = p["base_radius"] / math.cos(math.radians(stage["sun_planet"]["pressure_angle_deg"]))
    m = 2.0 * rw / p["teeth"]
    return rw + m, m


def _gaps_deg(angles: Sequence[float]) -> list[tuple[float, int, int]]:
    """The angular gaps between neighbouring planets (deg) with the planets on either side."""
    order = sorted(range(len(angles)), key=lambda k: angles[k] % 360.0)
    wrapped = [angles[k] % 360.0 for k in order]
    return [((wrapped[(j + 1) % len(order)] - wrapped[j]) % 360.0 or 360.0, order[j], order[(j + 1) % len(order)])
            for j in range(len(order))]


def check_layout(i: int, stage: Mapping[str, Any], tip: tuple[float, float, str]) -> None:
    """Whether a canonical stage can be built (unless `layout_check = false`): the assembly
    condition of its planets and no overlap of neighbouring planets' tip circles. `tip` is the
    planet's tip radius, its module (m) and where they come from."""
    if not stage["layout_check"]:
        return
    w = f"planetary[{i}]"
    zs, zr, n = stage["sun"]["teeth"], stage["ring"]["teeth"], stage["planets"]
    total = zs + zr
    rc = stage["carrier"]["radius"]
    r_tip, module, how = tip
    need = 2.0 * r_tip + TIP_CLEARANCE * module

    def spacing(gap_deg: float) -> float:
        return 2.0 * rc * math.sin(math.radians(min(gap_deg, 180.0)) / 2.0)

    fits = [k for k in range(2, MAX_PLANETS + 1) if spacing(360.0 / k) > need]
    most = max(fits, default=1)
    angles = stage["planet_angles_deg"]
    step = 360.0 / total
    if not angles:
        if total % n:
            counts = [k for k in range(2, most + 1) if total % k == 0] or [1]
            near = [round(total * k / n) * step for k in range(n)]
            raise ParameterError(
                f"invalid key '{w}.planets' = {n}: equally spaced planets can be assembled only if (sun.teeth + "
                f"ring.teeth) / planets is an integer, here ({zs} + {zr}) / {n} = {total / n:.6g}; allowed planets = "
                f"{', '.join(map(str, counts))} for these teeth (with room for their tips), or give "
                f"planet_angles_deg at multiples of 360 / {total} = {step:.6g} deg, e.g. "
                f"{[float(f'{a:.6g}') for a in near]}, or change the teeth (or layout_check = false for a lumped model "
                "that need not be buildable)")
    else:
        for k in range(1, n):
            t = total * (angles[k] - angles[0]) / 360.0
            if abs(t - round(t)) > ASSEMBLY_TOL:
                nearest = angles[0] + round(t) * step
                raise ParameterError(
                    f"invalid key '{w}.planet_angles_deg' = {R.show(list(angles))} (deg): planet {k} cannot be "
                    f"assembled: (sun.teeth + ring.teeth) (psi_{k} - psi_0) / 360 = {t:.6g} is not an integer; "
                    f"allowed angles {step:.6g} deg apart (360 / {total}) from planet 0, the nearest {nearest:.6g} deg "
                    "(a pin placed off that angle is a pin_error_tangential)")
    gaps = _gaps_deg(list(planet_angles_deg(stage)))
    gap, a, b = min(gaps)
    if n > 1 and spacing(gap) <= need:
        more = f"; at most {most} equally spaced planets fit" if most < n else ""
        raise ParameterError(
            f"invalid key '{w}.{'planet_angles_deg' if angles else 'planets'}' = "
            f"{R.show(list(angles)) if angles else n}: the tip circles of planets {a} and {b} overlap: their centres are "
            f"{spacing(gap):.6g} m apart (2 carrier.radius sin({gap:.6g} deg / 2), carrier.radius {rc:.6g} m), allowed "
            f"more than the tip diameter {2 * r_tip:.6g} m plus {TIP_CLEARANCE:g} module ({how}){more}; use fewer or "
            "smaller planets or a larger carrier radius (or layout_check = false for a lumped model that need not be "
            "buildable)")
    if stage["sun_planet"]["geometry"] is None and stage["ring_planet"]["geometry"] is None:
        zp = stage["planet"]["teeth"]
        if zr - zp < MIN_TOOTH_DIFFERENCE:
            raise ParameterError(f"invalid key '{w}.ring.teeth' = {zr}: the ring and the planet ({zp} teeth) differ by "
                                 f"{zr - zp} teeth; allowed at least {MIN_TOOTH_DIFFERENCE} (the internal pair's bound "
                                 "against tip and trochoidal interference, docs/geometry.md)")


def planet_angles_deg(stage: dict[str, Any]) -> tuple[float, ...]:
    """The planet angles of a canonical stage (deg): its own, or equally spaced `360 n / N`."""
    n = stage["planets"]
    return tuple(stage["planet_angles_deg"]) or tuple(360.0 * k / n for k in range(n))


def check_stages(data: Any, check_element: Checker) -> list[dict[str, Any]]:
    """The canonical `planetary` list (each stage as `check_stage`)."""
    if data is None:
        return []
    if isinstance(data, Mapping):
        data = [data]
    if not isinstance(data, Sequence) or isinstance(data, (str, bytes)):
        raise ParameterError(f"invalid 'planetary' = {R.show(data)}: allowed a list of tables ([[planetary]] in TOML)")
    return [check_stage(i, e, check_element) for i, e in enumerate(data)]


def member_names(stages: list[dict[str, Any]]) -> dict[str, tuple[int, int]]:
    """Name of every stage member a shaft may use -> (stage, member: 0 sun, 1 ring, 2 carrier)."""
    return {f"{s['name']}_{m}": (i, k) for i, s in enumerate(stages) for k, m in enumerate(MEMBERS)}


def all_names(stages: list[dict[str, Any]]) -> list[str]:
    """Every name a stage takes (members and planets)."""
    return [*member_names(stages), *(f"{s['name']}_planet{n}" for s in stages for n in range(s["planets"]))]


def stage_records(stages: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The core's record of each stage (SI, the planet angles in rad)."""
    out = []
    for s in stages:
        p = s["planet"]
        helix = stage_helix(s)
        rec = {
            "name": s["name"],
            "planet_angles": [math.radians(a) for a in planet_angles_deg(s)],
            "gamma_rs": s["gamma_rs"],
            "carrier_rotation": s["carrier_rotation"],
            "spatial": s["spatial"],
            "held": MEMBERS.index(held_member(s)),
            **{k: list(s[k]) for k in ERROR_KEYS},
            **{t: {k: (list(v) if isinstance(v, tuple) else v) for k, v in s[t].items()}
               for t in ("sun", "ring", "carrier", "sun_planet", "ring_planet")},
            "planet": {k: p[k] for k in ("mass", "J", "base_radius", "teeth", "kr", "kt", "cr", "ct", *AXIAL_KEYS["planet"])},
        }
        for kind, keys in helix.items():
            rec[kind].update(keys)
        out.append(rec)
    return out
