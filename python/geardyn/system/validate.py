"""Validation of a gear-train description (a mapping from TOML or Python) into its
canonical form: every key checked against its record in `fields`, defaults filled,
names and references checked. Each bad description raises one `ParameterError`
naming the key path (`mesh[1].km`), the value and what is allowed."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from .. import _rules as R
from ..errors import ParameterError
from ..geometry.keys import loaded_te_series, parse, stiffness_table
from ..geometry.stage import PAIRS, stage_pair
from .element import _did_you_mean, _element, check_element
from .fields import BEAM_KEYS, GROUND, LISTS, MAX_MESHES, SECTIONS, SPEED_KEYS, TOP, Key, NodeRule
from .planetary import (CENTRE_RTOL, all_names, check_layout, check_stages, estimated_planet_tip, held_member,
                        member_names)
from .record import kept_tilts, node_references
from .series import check_torque
from .unbalance_record import check_unbalances
from .axial import axial_of, check_axial
from .supports import check_spatial, check_supports

#: Most elements of one kind in a description.
MAX_ELEMENTS = 1000


def _elements(section: str, data: Any) -> list[dict[str, Any]]:
    if data is None:
        return []
    if isinstance(data, Mapping):  # `[body]` instead of `[[body]]`: one element
        data = [data]
    if not isinstance(data, Sequence) or isinstance(data, (str, bytes)):
        raise ParameterError(f"invalid '{section}' = {R.show(data)}: allowed a list of tables ([[{section}]] in TOML)")
    if len(data) > MAX_ELEMENTS:
        raise ParameterError(f"invalid '{section}': {len(data)} elements given, allowed at most {MAX_ELEMENTS}")
    return [_element(section, f"{section}[{i}]", e, LISTS[section]) for i, e in enumerate(data)]


def _check_bodies(bodies: list[dict], stages: bool = False) -> dict[str, int]:
    if not bodies and not stages:
        raise ParameterError("the description has no body: allowed at least one [[body]] (name, kind, J)")
    index: dict[str, int] = {}
    for i, b in enumerate(bodies):
        w = f"body[{i}]"
        if b["name"] == GROUND:
            raise ParameterError(f"invalid key '{w}.name' = '{GROUND}': allowed any other name ('{GROUND}' is the fixed frame)")
        if b["name"] in index:
            raise ParameterError(f"invalid key '{w}.name' = {b['name']!r}: allowed a name not used before "
                                 f"(body[{index[b['name']]}] has it)")
        index[b["name"]] = i
        if b["kind"] == "gear":
            if b["teeth"] < 1:
                raise ParameterError(f"invalid key '{w}.teeth' = {b['teeth']!r}: allowed an integer >= 1 for a gear")
            if not b["base_radius"] > 0:
                raise ParameterError(f"invalid key '{w}.base_radius' = {b['base_radius']!r} (m): allowed a finite number "
                                     f"> 0 for a gear")
        if b["spatial"]:
            if b["at"] is not None:
                raise ParameterError(f"invalid key '{w}.spatial' = true: allowed only for a lumped body (this one is "
                                     f"at the beam node {b['at']!r}, whose tilts are the beam's, and its z with the shaft's axial = true)")
            if not b["lateral"]:
                raise ParameterError(f"invalid key '{w}.spatial' = true: allowed only with lateral = true (a spatial "
                                     "body has x, y, z, rx, ry, th)")
            if b["Id"] is None:
                b["Id"] = 0.5 * b["J"]
            if not b["Id"] > 0:
                raise ParameterError(f"invalid key '{w}.Id' = {b['Id']!r} (kg m^2): allowed a finite number > 0 for a "
                                     "spatial body (the inertia of its tilts)")
        elif b["at"] is None and b["Id"] is not None:
            raise ParameterError(f"invalid key '{w}.Id' = {b['Id']!r} (kg m^2): allowed only with '{w}.at' (a body on "
                                 "a beam shaft's node) or spatial = true (a planar lumped body has no tilts)")
        if b["at"] is not None:
            continue  # on a beam node: the node gives it x, y (its mass may be 0, its rho an unbalance)
        if b["rho"] and not b["lateral"]:
            raise ParameterError(f"invalid key '{w}.rho' = {b['rho']!r} (m): allowed 0 without lateral = true "
                                 "(an eccentricity moves the centre in x and y)")
        if b["lateral"] and not b["mass"] > 0:
            raise ParameterError(f"invalid key '{w}.mass' = {b['mass']!r} (kg): allowed a finite number > 0 with "
                                 f"lateral = true")
    return index


def _ref(index: Mapping[str, int], where: str, name: str, ground: bool = False) -> None:
    if name in index or (ground and name == GROUND):
        return
    known = list(index) + ([GROUND] if ground else [])
    raise ParameterError(f"unknown body '{name}' in {where}{_did_you_mean(name, known)}")


def _geometry_keys(w: str, e: dict) -> dict | None:
    """The rules between a mesh's km, stiffness and geometry (a [[mesh]] or a stage mesh at `w`):
    the geometry to check further, or None without one. A table stiffness or te = 'loaded' needs
    the geometry; te = 'loaded' (the loaded TE as the mesh's e(t)) goes with the constant
    stiffness and no other TE fluctuation."""
    geo = e["geometry"]
    te = geo.get("te") if isinstance(geo, Mapping) else None
    if e["stiffness"] != "table" and te is None:
        if e["km"] is None:
            raise ParameterError(f"missing key '{w}.km' (mean mesh stiffness, N/m): allowed a finite number > 0 and "
                                 f"<= 1e+11 (or stiffness = 'table' with a [{_toml(w)}.geometry])")
        if geo is not None:
            raise ParameterError(f"invalid key '{w}.geometry': allowed only with stiffness = 'table' or te = 'loaded' "
                                 f"in it (stiffness is {e['stiffness']!r})")
        return None
    if geo is None:
        raise ParameterError(f"invalid key '{w}.stiffness' = 'table': allowed with a [{_toml(w)}.geometry] table of the "
                             "pair's geometry (module, face_width, ...; docs/geometry.md)")
    if te is not None:
        if e["stiffness"] != "constant":
            raise ParameterError(f"invalid key '{w}.stiffness' = {e['stiffness']!r} with {w}.geometry.te = 'loaded': "
                                 "allowed 'constant' (the loaded TE already holds the tooth deflection F / k(t); a "
                                 "time-varying stiffness would count it twice; docs/geometry.md)")
        for k in ("er", "te_cos", "te_sin"):
            if e[k]:
                raise ParameterError(f"invalid key '{w}.{k}' = {e[k]!r} with {w}.geometry.te = 'loaded': allowed "
                                     "0 / [] (the geometry gives the TE series)")
    return geo


def _toml(w: str) -> str:
    """The TOML table of a key path: mesh[1] -> mesh, planetary[0].sun_planet -> planetary.sun_planet."""
    return ".".join(part.split("[")[0] for part in w.split("."))


def _geometry_values(w: str, e: dict, geo: Mapping, teeth: tuple[int, int]) -> None:
    """The stiffness table and the loaded TE of a checked geometry computed (their errors under `w`)."""
    try:
        if e["stiffness"] == "table":
            stiffness_table(geo, teeth)
        if geo.get("te") is not None:
            loaded_te_series(geo, teeth)
    except ParameterError as err:
        raise ParameterError(f"{w}.geometry: {err}") from None


def _base_radius_formula(pair: Any) -> str:
    """How a gear geometry's base radius follows from its module, teeth and angles (spur or helical)."""
    if getattr(pair, "helix_angle_deg", 0.0):
        return (f"m z cos(alpha_t) / (2 cos(beta)), the transverse base radius of the helix angle beta = "
                f"{pair.helix_angle_deg!r} deg, alpha_t = atan(tan(alpha) / cos(beta))")
    return "m z cos(alpha) / 2"


def _check_geometry(w: str, e: dict, ga: dict, gb: dict, index: Mapping[str, int]) -> None:
    """A [[mesh]]'s km / stiffness / geometry (`_geometry_keys`); the geometry's base radii must be
    the gears' base radii."""
    geo = _geometry_keys(w, e)
    if geo is None:
        return
    g = parse(geo, where=f"{w}.geometry.", teeth=(ga["teeth"], gb["teeth"]))
    for gear, rb in ((ga, g.pair.base_radius[0]), (gb, g.pair.base_radius[1])):
        if abs(gear["base_radius"] - rb) > 1e-6 * rb:
            raise ParameterError(f"invalid key 'body[{index[gear['name']]}].base_radius' = {gear['base_radius']!r} (m): "
                                 f"allowed {rb!r} = the base radius of {w}.geometry ({_base_radius_formula(g.pair)})")
    _geometry_values(w, e, geo, (ga["teeth"], gb["teeth"]))


def _check_helix(w: str, e: dict) -> None:
    """A [[mesh]]'s helix: `hand` with a helix angle > 0 and only then; a [mesh.geometry] with a
    helix angle gives the same one."""
    beta = e["helix_angle_deg"]
    if beta > 0 and e["hand"] is None:
        raise ParameterError(f"missing key '{w}.hand' (the hand of {e['gear_a']}'s helix) with helix_angle_deg = "
                             f"{beta!r}: allowed 'left' or 'right'")
    if beta == 0 and e["hand"] is not None:
        raise ParameterError(f"invalid key '{w}.hand' = {e['hand']!r}: allowed only with helix_angle_deg > 0 (this "
                             "mesh is spur)")
    geo = e["geometry"]
    g_beta = geo.get("helix_angle_deg", 0.0) if isinstance(geo, Mapping) else 0.0
    if beta > 0 and g_beta and abs(g_beta - beta) > 1e-12 * beta:
        raise ParameterError(f"invalid key '{w}.helix_angle_deg' = {beta!r} (deg): allowed the helix angle of "
                             f"{w}.geometry, {g_beta!r} deg")
    g_hand = geo.get("hand") if isinstance(geo, Mapping) else None
    if beta > 0 and g_hand is not None and g_hand != e["hand"]:
        raise ParameterError(f"invalid key '{w}.hand' = {e['hand']!r}: allowed the hand of {w}.geometry, {g_hand!r} "
                             "(both are gear_a's)")


def _check_stage_meshes(stages: list[dict]) -> None:
    """Each stage mesh's km / stiffness / geometry as a [[mesh]]'s; with a geometry, its base radii
    must be the stage's (sun, planet, ring) and its working pressure angle the mesh's
    `pressure_angle_deg` (the centre distance to the carrier check's tolerance). Then the
    stage's layout (`planetary.check_layout`) with the planet's tip radius of its geometry, or
    estimated from its teeth and base radius without one."""
    for i, st in enumerate(stages):
        planet: dict[str, tuple[float, float]] = {}
        tips: list[tuple[float, float]] = []
        for kind, ((g1, g2), _) in PAIRS.items():
            w = f"planetary[{i}].{kind}"
            e = st[kind]
            if _geometry_keys(w, e) is None:
                continue
            geo, teeth = stage_pair(st, kind, where=f"{w}.geometry.")
            g = parse(geo, where=f"{w}.geometry.", teeth=teeth)
            for gear, rb in ((g1, g.pair.base_radius[0]), (g2, g.pair.base_radius[1])):
                have = st[gear]["base_radius"]
                if abs(have - rb) > 1e-6 * rb:
                    raise ParameterError(f"invalid key 'planetary[{i}].{gear}.base_radius' = {have!r} (m): allowed "
                                         f"{rb!r} = the base radius of {w}.geometry ({_base_radius_formula(g.pair)} "
                                         f"with its module {g.pair.module!r} m, teeth {st[gear]['teeth']} and pressure "
                                         f"angle {g.pair.pressure_angle_deg!r} deg)")
            aw = math.degrees(g.pair.working_pressure_angle)
            cos_ratio = math.cos(math.radians(e["pressure_angle_deg"])) / math.cos(math.radians(aw))
            if abs(cos_ratio - 1.0) > CENTRE_RTOL:
                raise ParameterError(f"invalid key '{w}.pressure_angle_deg' = {e['pressure_angle_deg']!r} (deg): "
                                     f"allowed the working pressure angle of {w}.geometry, {aw:.10g} deg (to "
                                     f"{CENTRE_RTOL:g} relative in the centre distance; the geometry's pressure_angle_deg "
                                     f"is that of the basic rack)")
            _geometry_values(w, e, geo, teeth)
            side = 1 if kind == "sun_planet" else 0
            planet[kind] = (g.pair.module, g.pair.profile_shift[side])
            tips.append((g.pair.tip_radius[side], g.pair.module))
        if len(planet) == 2 and planet["sun_planet"] != planet["ring_planet"]:
            (m1, x1), (m2, x2) = planet["sun_planet"], planet["ring_planet"]
            raise ParameterError(f"invalid keys 'planetary[{i}].ring_planet.geometry.module'/'profile_shift[0]' = "
                                 f"{m2!r} m / {x2!r}: allowed the planet's module and shift of planetary[{i}].sun_planet."
                                 f"geometry, {m1!r} m / {x1!r} (profile_shift[1] there: one planet meshes with both)")
        if tips:
            r_tip, module = max(tips)
            tip = (r_tip, module, f"the planet's tip radius {r_tip:.6g} m and module {module:.6g} m of its geometry")
        else:
            r_tip, module = estimated_planet_tip(st)
            tip = (r_tip, module, f"estimated from planet.base_radius and planet.teeth: working pitch radius "
                   f"base_radius / cos(sun_planet.pressure_angle_deg) plus one module {module:.6g} m; give a "
                   "[planetary.sun_planet.geometry] for the exact tip")
        check_layout(i, st, tip)


def _not_stage_member(d: dict, where: str, name: str) -> None:
    members = all_names(d["planetary"])
    if name in members:
        raise ParameterError(f"invalid key '{where}' = {name!r}: allowed a [[body]] ('{name}' is a member of a "
                             "[[planetary]] stage: its bearings and meshes are keys of the stage, and it joins other "
                             "bodies by a [[shaft]])")


def _check_stage_names(d: dict, index: Mapping[str, int]) -> dict[str, int]:
    """The names a shaft and [speed] may use: the bodies and the stages' sun, ring, carrier
    (the values are not used)."""
    taken = set(index) | {GROUND}
    for i, s in enumerate(d["planetary"]):
        for n in all_names([s]):
            if n in taken:
                raise ParameterError(f"invalid key 'planetary[{i}].name' = {s['name']!r}: allowed a name whose members "
                                     f"do not clash with another name ('{n}' is taken)")
            taken.add(n)
    return {**index, **{n: -1 for n in member_names(d["planetary"])}}


def _check_references(d: dict, index: Mapping[str, int]) -> None:
    bodies = d["body"]
    rotors = _check_stage_names(d, index)
    for i, e in enumerate(d["bearing"]):
        if e["body"] is None:
            continue  # at a beam node (supports.check_supports)
        _not_stage_member(d, f"bearing[{i}].body", e["body"])
    for i, e in enumerate(d["mesh"]):
        for side in ("gear_a", "gear_b"):
            _not_stage_member(d, f"mesh[{i}].{side}", e[side])
    for i, e in enumerate(d["torque"]):
        for side in ("body", "of"):
            if e[side] is not None:
                _not_stage_member(d, f"torque[{i}].{side}", e[side])
    for i, e in enumerate(d["bearing"]):
        if e["body"] is None:
            continue
        _ref(index, f"bearing[{i}].body", e["body"])
        b = bodies[index[e["body"]]]
        if not b["lateral"] and b["at"] is None:
            raise ParameterError(f"invalid key 'bearing[{i}].body' = {e['body']!r}: allowed a body with lateral = true "
                                 "(a bearing supports x and y)")
    for i, e in enumerate(d["shaft"]):
        if e["kind"] == "beam":
            continue
        _ref(rotors, f"shaft[{i}].body_a", e["body_a"])
        _ref(rotors, f"shaft[{i}].body_b", e["body_b"], ground=True)
        if e["body_a"] == e["body_b"]:
            raise ParameterError(f"invalid key 'shaft[{i}].body_b' = {e['body_b']!r}: allowed a body other than body_a")
    for i, e in enumerate(d["mesh"]):
        w = f"mesh[{i}]"
        for side in ("gear_a", "gear_b"):
            _ref(index, f"{w}.{side}", e[side])
        if e["gear_a"] == e["gear_b"]:
            raise ParameterError(f"invalid key '{w}.gear_b' = {e['gear_b']!r}: allowed a gear other than gear_a")
        for side in ("gear_a", "gear_b"):
            b = bodies[index[e[side]]]
            if b["kind"] != "gear":
                raise ParameterError(f"invalid key '{w}.{side}' = {e[side]!r}: allowed a body of kind 'gear' "
                                     f"('{e[side]}' is a {b['kind']}; a mesh couples two gears)")
        ga, gb = bodies[index[e["gear_a"]]], bodies[index[e["gear_b"]]]
        want = ga["base_radius"] * gb["teeth"] / ga["teeth"]
        if abs(gb["base_radius"] - want) > 1e-9 * want:
            raise ParameterError(f"invalid key 'body[{index[e['gear_b']]}].base_radius' = {gb['base_radius']!r} (m): "
                                 f"allowed {want!r} = base_radius of '{e['gear_a']}' * {gb['teeth']} / {ga['teeth']} "
                                 f"(the base radii of the gears of {w} are proportional to their teeth)")
        _check_geometry(w, e, ga, gb, index)
        _check_helix(w, e)
        if e["stiffness"] == "fourier":
            total = sum(abs(a) for a in e["k_cos"]) + sum(abs(a) for a in e["k_sin"])
            if total >= 1.0:
                raise ParameterError(f"invalid keys '{w}.k_cos'/'{w}.k_sin' (sum of |coefficients| = {total:g}): "
                                     "allowed a sum < 1 (the stiffness must stay positive)")
    for i, e in enumerate(d["torque"]):
        _ref(index, f"torque[{i}].body", e["body"])
        if e["of"] is None:
            e["of"] = e["body"]
        _ref(index, f"torque[{i}].of", e["of"])
    _ref(rotors, "speed.body", d["speed"]["body"])
    for i, st in enumerate(d["planetary"]):
        held = held_member(st)
        if d["speed"]["body"] == f"{st['name']}_{held}":
            raise ParameterError(f"invalid key 'speed.body' = {d['speed']['body']!r}: allowed a turning body "
                                 f"(planetary[{i}].{held}.kt > 0 holds the {held} at rest)")


def _check_shafts(d: dict, index: Mapping[str, int]) -> None:
    """The rules between a shaft's kind and its keys, and the bodies at beam nodes: a torsional
    shaft needs body_a and kt and takes no beam key; a beam shaft needs name, E, rho, elements and
    exactly one of G or nu, takes no body_a, body_b, kt, ct; its name is no body's; a body's `at`
    names a node of a beam shaft, at most one body per node."""
    beams: dict[str, int] = {}
    for i, e in enumerate(d["shaft"]):
        w = f"shaft[{i}]"
        keys = {k.name: k for k in LISTS["shaft"]}
        if e["kind"] == "torsional":
            for name in ("body_a", "kt"):
                if e[name] is None:
                    k = keys[name]
                    unit = f", {k.unit}" if k.unit else ""
                    raise ParameterError(f"missing key '{w}.{name}' ({k.doc}{unit}): allowed {k.rule.allowed}")
            for name in BEAM_KEYS:
                if e[name] is not None and e[name] != keys[name].default:
                    raise ParameterError(f"invalid key '{w}.{name}' = {R.show(e[name])}: allowed only with kind = "
                                         "'beam' (this shaft is torsional)")
            continue
        for name, default in (("body_a", None), ("body_b", GROUND), ("kt", None), ("ct", 0.0)):
            if e[name] != default:
                raise ParameterError(f"invalid key '{w}.{name}' = {R.show(e[name])}: allowed only with kind = "
                                     "'torsional' (a beam shaft's bodies sit at its nodes: [[body]] at = "
                                     "\"NAME.nodeK\"; its elements give its stiffness)")
        for name in ("name", "E", "rho", "elements"):
            if e[name] is None:
                k = keys[name]
                unit = f", {k.unit}" if k.unit else ""
                raise ParameterError(f"missing key '{w}.{name}' ({k.doc}{unit}): allowed {k.rule.allowed} with "
                                     "kind = 'beam'")
        if (e["G"] is None) == (e["nu"] is None):
            raise ParameterError(f"invalid keys '{w}.G'/'{w}.nu' = {R.show(e['G'])}/{R.show(e['nu'])}: allowed "
                                 "exactly one of them (the shear modulus, or Poisson's ratio for G = E / (2 (1 + nu)))")
        if e["name"] in index or e["name"] == GROUND or e["name"] in beams:
            raise ParameterError(f"invalid key '{w}.name' = {e['name']!r}: allowed a name no body, no other shaft and "
                                 "not 'ground' has")
        beams[e["name"]] = i
    taken: dict[str, int] = {}
    for i, b in enumerate(d["body"]):
        if b["at"] is None:
            continue
        w = f"body[{i}].at"
        shaft, node = NodeRule.pattern.match(b["at"]).groups()
        if shaft not in beams:
            raise ParameterError(f"invalid key '{w}' = {b['at']!r}: allowed a node of a beam shaft"
                                 f"{_did_you_mean(shaft, list(beams)) if beams else ' (there is no [[shaft]] with kind = beam)'}")
        n = len(d["shaft"][beams[shaft]]["elements"])
        if int(node) > n:
            raise ParameterError(f"invalid key '{w}' = {b['at']!r}: allowed a node {shaft}.node0 to {shaft}.node{n} "
                                 f"(shaft[{beams[shaft]}] has {n} elements)")
        key = f"{shaft}.node{int(node)}"
        if key in taken:
            raise ParameterError(f"invalid key '{w}' = {b['at']!r}: allowed a node with no other body (body[{taken[key]}] "
                                 "is at it)")
        taken[key] = i
        if b["Id"] is None:
            b["Id"] = 0.5 * b["J"]
    _check_reductions(d)


def _check_reductions(d: dict) -> None:
    """A reduced beam shaft (`modes`, docs/model.md "Reduction of beam shafts") keeps at least one
    node physical (something at it holds the condensed nodes' fixed-interface modes) and asks for at
    most the condensed nodes' DOFs (5 each, 6 with axial = true)."""

    refs = node_references(d)
    for i, e in enumerate(d["shaft"]):
        if e["kind"] == "beam" and e.get("modes") is None and e.get("boundary") is not None:
            raise ParameterError(f"invalid key 'shaft[{i}].boundary' = {e['boundary']!r}: allowed only with modes (a "
                                 f"reduced shaft's kept nodes; '{e['name']}' is a full shaft)")
        if e["kind"] != "beam" or e.get("modes") is None:
            continue
        nodes = len(e["elements"]) + 1
        kept = [k for k in range(nodes) if f"{e['name']}.node{k}" in refs]
        if not kept:
            raise ParameterError(f"invalid key 'shaft[{i}].modes' = {e['modes']!r}: allowed only on a beam shaft with "
                                 f"something at one of its nodes (a body, bearing, unbalance or coupling at "
                                 f"{e['name']}.nodeK: the kept nodes; none is at a node of '{e['name']}')")
        per = 6 if axial_of(d, e) else 5
        tilts = 2 * kept_tilts(d, e, kept).count(False)
        most = per * (nodes - len(kept)) + tilts
        if e["modes"] > most:
            also = f" and the {tilts} condensed tilts of its kept nodes" if tilts else ""
            raise ParameterError(f"invalid key 'shaft[{i}].modes' = {e['modes']!r}: allowed 0 to {most} ({per} DOFs of "
                                 f"each of the {nodes - len(kept)} condensed nodes of '{e['name']}'{also})")


def _check_mesh_loops(meshes: list[dict]) -> None:
    """Refuses a loop of an odd number of [[mesh]]es (all external pairs): each external mesh
    reverses the sense of rotation, so around an odd loop a gear would have to turn against
    itself and the train is locked (an internal mesh keeps the sense; the stages' ring-planet
    meshes are the only internal ones, and no [[mesh]] reaches a stage's members). The speed
    magnitudes around any loop agree by themselves (the base radii follow the teeth). Found
    by two-colouring the gears' mesh graph; the error names the loop's meshes and gears."""
    colour: dict[str, int] = {}
    via: dict[str, tuple[str, int] | None] = {}  # each gear: (the gear it was reached from, by mesh i)
    adj: dict[str, list[tuple[str, int]]] = {}
    for i, e in enumerate(meshes):
        adj.setdefault(e["gear_a"], []).append((e["gear_b"], i))
        adj.setdefault(e["gear_b"], []).append((e["gear_a"], i))

    def path(g: str) -> list[tuple[str, int | None]]:  # (gear, mesh that reached it) back to the root
        out = [(g, via[g][1] if via[g] else None)]
        while via[g] is not None:
            g = via[g][0]
            out.append((g, via[g][1] if via[g] else None))
        return out

    for root in adj:
        if root in colour:
            continue
        colour[root], via[root], queue = 0, None, [root]
        while queue:
            g = queue.pop(0)
            for h, i in adj[g]:
                if h not in colour:
                    colour[h], via[h] = 1 - colour[g], (g, i)
                    queue.append(h)
                elif colour[h] == colour[g]:  # an odd loop: g's and h's paths to their common gear, and mesh i
                    pg, ph = path(g), path(h)
                    common = next(x for x, _ in pg if x in {y for y, _ in ph})
                    up = pg[:[x for x, _ in pg].index(common) + 1]
                    down = ph[:[y for y, _ in ph].index(common)]
                    gears = [x for x, _ in reversed(up)] + [y for y, _ in down]
                    loop = sorted({m for _, m in up[:-1]} | {m for _, m in down} | {i})
                    names = ", ".join(f"'{n}'" for n in gears)
                    raise ParameterError(
                        f"invalid key 'mesh[{max(loop)}]': it closes a loop of {len(loop)} external meshes ("
                        + ", ".join(f"mesh[{m}]" for m in loop) + f") through {names}: an odd loop of external "
                        "meshes locks the train (each reverses the sense of rotation, so a gear would turn against "
                        "itself); allowed loops of an even number of meshes, or no loop")


def check_description(data: Any) -> dict[str, Any]:
    """The canonical description of `data` (a new dict: element lists with every key,
    `speed`, `gravity`), or a ParameterError naming the key path, the value and what is allowed."""
    if not isinstance(data, Mapping):
        raise ParameterError(f"invalid description {R.show(data)}: allowed a mapping of sections ({', '.join(SECTIONS)})")
    for name in data:
        if name not in SECTIONS:
            shown = name if isinstance(name, str) and len(name) <= R.SHOW_LIMIT else R.show(name)
            raise ParameterError(f"unknown section '{shown}'{_did_you_mean(name, SECTIONS)}")
    d: dict[str, Any] = {s: _elements(s, data.get(s)) for s in LISTS}
    d["planetary"] = check_stages(data.get("planetary"), check_element)
    _check_stage_meshes(d["planetary"])
    index = _check_bodies(d["body"], stages=bool(d["planetary"]))
    if data.get("speed") is None:
        raise ParameterError("the train has no reference speed: allowed a [speed] table with body = \"NAME\" and "
                             "rpm = ... (the speed of one body; every other speed follows from the tooth counts)")
    d["speed"] = _element("speed", "speed", data["speed"], SPEED_KEYS)
    for k in TOP:
        v = data.get(k.name, k.default)
        d[k.name] = None if v is None and k.default is None else k.rule.check(k.name, v, unit=k.unit or None, what="key")
    if len(d["mesh"]) > MAX_MESHES:
        raise ParameterError(f"invalid 'mesh': {len(d['mesh'])} meshes given, allowed at most {MAX_MESHES}")
    _check_shafts(d, index)
    check_supports(d)
    _check_references(d, index)
    check_spatial(d)
    check_axial(d)
    check_unbalances(d)
    _check_mesh_loops(d["mesh"])
    for i, e in enumerate(d["torque"]):  # a measured torque history: its keys, its file read and checked
        check_torque(f"torque[{i}]", e)
        _check_torque_law(f"torque[{i}]", e)
    return d


def _check_torque_law(where: str, e: Mapping[str, Any]) -> None:
    """A torque's speed law and its slope go together; the quadratic law needs the torque at
    the nominal speed (its mean, or its series' time average: checked by the core)."""
    # each law's own key: required with it, refused with any other law
    for key, law, unit, what in (("slope", "linear", "N m s/rad", "a slope > 0 N m s/rad (the torque falls by slope "
                                  "per rad/s above the body's nominal speed)"),
                                 ("ripple", "speed", "rad/s", "the amplitude (rad/s) of the speed ripple ripple "
                                  "sin(order w_of t + phase), 0 for the nominal speed exactly")):
        if e["law"] == law and e[key] is None:
            raise ParameterError(f"missing key '{where}.{key}' with {where}.law = '{law}': allowed {what}")
        if e["law"] != law and e[key] is not None:
            raise ParameterError(f"invalid key '{where}.{key}' = {R.show(e[key])} ({unit}): allowed only with "
                                 f"{where}.law = '{law}' (here {R.show(e['law'])})")
    if e["law"] == "speed":
        for key, unit in (("mean", "N m"), ("amplitude", "N m")):
            if e[key] != 0.0:
                raise ParameterError(f"invalid key '{where}.{key}' = {R.show(e[key])} ({unit}) with {where}.law = "
                                     "'speed': allowed 0 (a prescribed speed's torque is the reaction that holds it)")
        if e["series"] is not None:
            raise ParameterError(f"invalid key '{where}.series' with {where}.law = 'speed': allowed none (the speed is "
                                 "prescribed, not the torque)")
    if e["law"] == "quadratic" and e["series"] is None and e["mean"] == 0.0:
        raise ParameterError(f"invalid key '{where}.mean' = 0.0 (N m) with {where}.law = 'quadratic': allowed the "
                             "nonzero torque at the body's nominal speed (negative for a load; the law is mean (w / "
                             "w_b)^2)")

