"""The record handed to the Rust assembly (docs/systems.md, "The assembled record"):
the canonical description with body names resolved to indices, all SI."""

from __future__ import annotations

import math
from typing import Any

from ..geometry.keys import loaded_te_series, mean_stiffness, parse, stiffness_table
from ..geometry.stage import PAIRS, stage_pair
from .._rules import ParameterError
from ..geometry.involute import STEEL_E, STEEL_NU
from .bearing_contact import ball_contact_stiffness, roller_contact_stiffness
from .fields import BEARING, CONTACT_GEOMETRY_KEYS, DEFAULT_CONFORMITY, G, GROUND, ROLLING_KEYS, NodeRule
from .planetary import member_names, stage_records
from .series import record_series
from .unbalance_record import unbalance_records
from .supports import bearing_record, coupling_record
from .axial import axial_of


def body_index(d: dict[str, Any]) -> dict[str, int]:
    """Body name -> index in the description's body list."""
    return {b["name"]: i for i, b in enumerate(d["body"])}


def _table(e: dict[str, Any], za: int, zb: int) -> dict[str, Any]:
    """What a mesh's geometry gives the record: with stiffness = 'table' the stiffness table, with
    te = 'loaded' the TE series (te_cos, te_sin); km the geometry's mean unless given. The geometry
    gives them along the transverse line of action (a planar mesh's k_t = k_n cos^2(beta_b), the TE
    as a transverse displacement); a helical [[mesh]] (helix_angle_deg > 0) takes them along the
    normal line: km / cos^2(beta_b), the TE times cos(beta_b) (beta_b the geometry's)."""
    geo = e["geometry"]
    out: dict[str, Any] = {}
    if e["stiffness"] == "table":
        table, mean = stiffness_table(geo, (za, zb))
        out.update(table)
    cb = math.cos(parse(geo, teeth=(za, zb)).pair.base_helix_angle) if geo is not None and e.get("helix_angle_deg") else 1.0
    if geo is not None and geo.get("te") == "loaded":
        c, s = loaded_te_series(geo, (za, zb))
        out["te_cos"], out["te_sin"] = ([v * cb for v in c], [v * cb for v in s]) if cb != 1.0 else (c, s)
    if geo is not None:
        out["km"] = mean_stiffness(geo, (za, zb)) / cb ** 2 if e["km"] is None else e["km"]
    return out


def _stage_meshes(record: dict[str, Any], stage: dict[str, Any]) -> dict[str, Any]:
    """A stage's record with each mesh's geometry turned into what it gives (as `_table`)."""
    for kind in PAIRS:
        m = record[kind]
        if m.pop("geometry", None) is not None:
            geo, teeth = stage_pair(stage, kind)
            m.update(_table({**stage[kind], "geometry": geo}, *teeth))
    return record


def check_bearings(d: dict[str, Any]) -> None:
    """The rules between a bearing's kind and its keys (each bearing of the canonical description `d`):
    a linear bearing needs kx and ky and takes no rolling-element key; a ball or roller bearing needs
    elements, pitch_diameter, element_diameter (< pitch_diameter) and takes no kx, ky; its
    contact_stiffness is given, or comes from the geometry keys of its kind (a roller's needs
    roller_length), never both. A ParameterError names the key path, the value and what is allowed."""
    for i, e in enumerate(d["bearing"]):
        w = f"bearing[{i}]"
        keys = {k.name: k for k in BEARING}
        if e["kind"] == "linear":
            for name in ("kx", "ky"):
                if e[name] is None and name not in (e["speed_table"] or {}):
                    k = keys[name]
                    raise ParameterError(f"missing key '{w}.{name}' ({k.doc}, {k.unit}): allowed {k.rule.allowed}")
            for name in ROLLING_KEYS:
                if e[name] is not None:
                    raise ParameterError(f"invalid key '{w}.{name}' = {e[name]!r}: allowed only with kind = 'ball' or "
                                         f"'roller' (this bearing is linear: its kind is 'linear')")
            continue
        for name in ("kx", "ky"):
            if e[name] is not None:
                raise ParameterError(f"invalid key '{w}.{name}' = {e[name]!r} (N/m): allowed only with kind = "
                                     f"'linear' (a {e['kind']} bearing's stiffness is its rolling elements' contacts: "
                                     "contact_stiffness, clearance)")
        given = [name for name in CONTACT_GEOMETRY_KEYS if e[name] is not None]
        if e["contact_stiffness"] is not None and given:
            raise ParameterError(f"invalid key '{w}.{given[0]}' = {e[given[0]]!r}: allowed only without "
                                 f"contact_stiffness (it gives the contact stiffness from the geometry; "
                                 f"{w}.contact_stiffness = {e['contact_stiffness']!r} is given)")
        wrong = [n for n in given if n in (("roller_length",) if e["kind"] == "ball" else
                                           ("inner_conformity", "outer_conformity", "youngs_modulus", "poisson"))]
        if wrong:
            use = ("inner_conformity, outer_conformity, youngs_modulus, poisson" if e["kind"] == "ball"
                   else "roller_length (Palmgren's law for steel)")
            raise ParameterError(f"invalid key '{w}.{wrong[0]}' = {e[wrong[0]]!r}: allowed only with kind = "
                                 f"'{'roller' if e['kind'] == 'ball' else 'ball'}' (a {e['kind']} bearing's contact "
                                 f"stiffness from the geometry takes {use})")
        if e["kind"] == "roller" and e["contact_stiffness"] is None and e["roller_length"] is None:
            raise ParameterError(f"missing key '{w}.contact_stiffness' (Hertzian stiffness of one roller's contacts, "
                                 f"N/m^(10/9)): allowed a finite number > 0, or '{w}.roller_length' (m) for Palmgren's "
                                 "line contact law")
        for name in ("elements", "pitch_diameter", "element_diameter"):
            if e[name] is None:
                k = keys[name]
                unit = f", {k.unit}" if k.unit else ""
                raise ParameterError(f"missing key '{w}.{name}' ({k.doc}{unit}): allowed {k.rule.allowed} with "
                                     f"kind = '{e['kind']}'")
        if e["element_diameter"] >= e["pitch_diameter"]:
            raise ParameterError(f"invalid key '{w}.element_diameter' = {e['element_diameter']!r} (m): allowed less "
                                 f"than the pitch_diameter ({e['pitch_diameter']!r} m)")
        if e["defect"] is not None:
            check_defect(f"{w}.defect", e["defect"], e)


def check_defect(w: str, f: dict[str, Any], e: dict[str, Any]) -> None:
    """The rules between a bearing defect `f` (named `w`, `bearing[0].defect`) and its bearing `e`:
    the element exists, the width is at most a quarter of the race's (or element's) circumference,
    the depth at most half the element diameter."""
    d, pitch = e["element_diameter"], e["pitch_diameter"]
    rim = {"outer": 0.5 * (pitch + d), "inner": 0.5 * (pitch - d), "ball": 0.5 * d}[f["race"]]
    most = 0.5 * math.pi * rim
    if f["width"] > most:
        what = "element's" if f["race"] == "ball" else f"{f['race']} race's"
        raise ParameterError(f"invalid key '{w}.width' = {f['width']!r} (m): allowed at most a quarter of the {what} "
                             f"circumference, {most:.6g} m (a localised defect)")
    if f["depth"] > 0.5 * d:
        raise ParameterError(f"invalid key '{w}.depth' = {f['depth']!r} (m): allowed at most half the "
                             f"element_diameter, {0.5 * d:.6g} m")
    if f["element"] is not None and f["race"] != "ball":
        raise ParameterError(f"invalid key '{w}.element' = {f['element']!r}: allowed only with race = 'ball' (the "
                             f"defective element of a ball defect; this defect is on the {f['race']} race)")
    if (f["element"] or 0) >= e["elements"]:
        raise ParameterError(f"invalid key '{w}.element' = {f['element']!r}: allowed the index of a rolling element, "
                             f"0 to {e['elements'] - 1}")


def contact_stiffness(e: dict[str, Any]) -> float:
    """A rolling bearing's radial contact stiffness: its `contact_stiffness`, or from its geometry and
    material (`bearing_contact`: Hertz's point contacts for balls, Palmgren's line contacts for
    rollers), the stiffness along the contact normal taken to the radial direction: `K_n
    cos(alpha)^(n + 1)` (a radial displacement `delta` deflects the contact by `delta cos(alpha)`,
    and the normal force's radial part is `cos(alpha)` of it)."""
    if e["contact_stiffness"] is not None:
        return e["contact_stiffness"]
    ca = math.cos(math.radians(e["contact_angle_deg"] or 0.0))
    if e["kind"] == "roller":
        return roller_contact_stiffness(e["roller_length"]) * ca ** (19.0 / 9.0)
    return ball_contact_stiffness(
        e["element_diameter"], e["pitch_diameter"], e["contact_angle_deg"] or 0.0,
        e["inner_conformity"] or DEFAULT_CONFORMITY, e["outer_conformity"] or DEFAULT_CONFORMITY,
        e["youngs_modulus"] or STEEL_E, e["poisson"] or STEEL_NU).stiffness * ca ** 2.5


def _bearing(e: dict[str, Any], ix: dict[str, int]) -> dict[str, Any]:
    """A bearing's record: the linear one's springs and dampers (with its further coefficients,
    `supports.bearing_record`; at a node, the node's index), a rolling one's dampers and law."""
    body = ix[e["body"]] if e["at"] is None else ix[_node(e["at"])]
    out = {"body": body, "kx": e["kx"] or 0.0, "ky": e["ky"] or 0.0, "cx": e["cx"], "cy": e["cy"]}
    if e["kind"] == "linear":
        out.update(bearing_record(e))
    if e["kind"] != "linear":
        out.update(kind=e["kind"], elements=e["elements"], pitch_diameter=e["pitch_diameter"],
                   element_diameter=e["element_diameter"], contact_angle_deg=e["contact_angle_deg"] or 0.0,
                   clearance=e["clearance"] or 0.0, contact_stiffness=contact_stiffness(e))
        if e["rotating"] is not None:
            out["rotating"] = e["rotating"]
        if e["defect"] is not None:
            out["defect"] = {**e["defect"], "element": e["defect"]["element"] or 0}
    return out


#: The keys of a description's elements that may name a beam node (`SHAFT.nodeK`): `at` of [[body]],
#: [[bearing]], [[unbalance]]; `a`, `b` of [[coupling]]; and any body reference written as a node.
_NODE_KEYS = {"body": ("at",), "bearing": ("at", "body"), "unbalance": ("at",), "coupling": ("a", "b"),
              "torque": ("body", "of"), "mesh": ("gear_a", "gear_b")}


def node_references(d: dict[str, Any]) -> set[str]:
    """The beam nodes the canonical description `d` refers to, as `SHAFT.nodeK` (K without leading
    zeros): `at` of every [[body]], [[bearing]] and [[unbalance]], `a` and `b` of every [[coupling]],
    and a node named directly where a body is named (a bearing's or torque's `body`, a mesh's gears,
    `speed.body`). A reduced beam shaft keeps these nodes physical (docs/model.md, "Reduction of
    beam shafts")."""
    out: set[str] = set()

    def add(v: Any) -> None:
        if isinstance(v, str) and (m := NodeRule.pattern.match(v)):
            out.add(f"{m.group(1)}.node{int(m.group(2))}")

    for section, keys in _NODE_KEYS.items():
        for e in d.get(section) or ():
            for k in keys:
                add(e.get(k))
    add((d.get("speed") or {}).get("body"))
    return out


def tilt_references(d: dict[str, Any]) -> set[str]:
    """The beam nodes whose tilts something outside their shaft acts on, as `SHAFT.nodeK`: a
    [[bearing]] at the node with a tilting coefficient (`krx, kry, crx, cry`), a [[coupling]] end with
    a tilting term, a gear of a helical [[mesh]] (`helix_angle_deg > 0`) at the node. A reduced shaft
    with `boundary = "attached"` keeps these nodes' tilts physical and condenses the other kept
    nodes' (docs/model.md, "Reduction of beam shafts")."""
    out: set[str] = set()
    where = {b["name"]: b["at"] for b in d.get("body") or () if b.get("at") is not None}

    def add(v: Any) -> None:
        v = where.get(v, v)
        if isinstance(v, str) and (m := NodeRule.pattern.match(v)):
            out.add(f"{m.group(1)}.node{int(m.group(2))}")

    tilting = ("krx", "kry", "crx", "cry")
    for e in d.get("bearing") or ():
        if any(e.get(k) for k in tilting):
            add(e.get("at") or e.get("body"))
    for e in d.get("coupling") or ():
        if any(e.get(k) for k in tilting):
            add(e.get("a"))
            add(e.get("b"))
    for e in d.get("mesh") or ():
        if e.get("helix_angle_deg"):
            add(e.get("gear_a"))
            add(e.get("gear_b"))
    return out


def kept_tilts(d: dict[str, Any], e: dict[str, Any], kept: list[int]) -> list[bool]:
    """Whether each kept node of the reduced beam shaft `e` keeps its tilts physical: every one
    with `boundary = "nodes"` or when a single node is kept (its tilts hold the shaft's rigid tilts;
    two or more kept nodes hold them by their lateral DOFs), else those `tilt_references` names."""
    if e.get("boundary") == "nodes" or len(kept) == 1:
        return [True] * len(kept)
    refs = tilt_references(d)
    return [f"{e['name']}.node{k}" in refs for k in kept]


def _node(v: str) -> str:
    """A node's name as the record's name map has it (`SHAFT.nodeK`, K without leading zeros)."""
    m = NodeRule.pattern.match(v)
    return f"{m.group(1)}.node{int(m.group(2))}"


def _body_record(b: dict[str, Any]) -> dict[str, Any]:
    return {"name": b["name"], "kind": b["kind"], "J": b["J"], "lateral": b["lateral"], "mass": b["mass"],
            "base_radius": b["base_radius"], "teeth": b["teeth"], "rho": b["rho"], "rho_phase": b["rho_phase"],
            **({"spatial": True, "Id": b["Id"]} if b.get("spatial") else {})}


def _beam_bodies(d: dict[str, Any]) -> tuple[list[dict[str, Any]], dict[str, int], list[dict[str, Any]]]:
    """The record's bodies: the lumped bodies (no `at`) in order, then each beam shaft's nodes
    `NAME.node0 ... NAME.nodeN` (consecutive), a node carrying the body at it (its mass, J, rho;
    lateral) or nothing; the map of every name (lumped bodies, nodes, bodies at nodes) to its
    record index; and the shafts' records (a beam's `beam` part with the nodes' Id). A shaft with
    `modes` (a Craig-Bampton reduction) lists only its kept nodes, those `node_references` names,
    as bodies; its record carries `reduction = {kept, modes, tilts}` (the kept nodes' indices on the
    shaft, and whether each keeps its tilts: `kept_tilts`)."""
    refs = node_references(d)
    bodies = [_body_record(b) for b in d["body"] if b["at"] is None]
    ix = {b["name"]: i for i, b in enumerate(bodies)}
    at = {b["at"]: b for b in d["body"] if b["at"] is not None}
    at = {f"{m.group(1)}.node{int(m.group(2))}": b for k, b in at.items() if (m := NodeRule.pattern.match(k))}
    shafts = []
    for e in d["shaft"]:
        if e["kind"] != "beam":
            shafts.append(e)
            continue
        first, ids = len(bodies), []
        reduced = e.get("modes") is not None
        kept = [k for k in range(len(e["elements"]) + 1) if f"{e['name']}.node{k}" in refs]
        for k in range(len(e["elements"]) + 1):
            node = f"{e['name']}.node{k}"
            b = at.get(node)
            if reduced and k not in kept:
                ids.append(0.0)
                continue
            rec = {"name": node, "kind": "rotor", "J": 0.0, "lateral": True, "mass": 0.0, "base_radius": 0.0,
                   "teeth": 0, "rho": 0.0, "rho_phase": 0.0} if b is None else {**_body_record(b), "name": node,
                                                                                 "lateral": True}
            ix[node] = len(bodies)
            if b is not None:
                ix[b["name"]] = len(bodies)
            ids.append(0.0 if b is None else (0.5 * b["J"] if b["Id"] is None else b["Id"]))
            bodies.append(rec)
        material = {"E": e["E"], "rho": e["rho"], **({"G": e["G"]} if e["G"] is not None else {"nu": e["nu"]}),
                    **({"shear_coefficient": e["shear_coefficient"]} if e["shear_coefficient"] is not None else {})}
        shafts.append({"first": first, "beam": {
            "name": e["name"], "material": material, "elements": [dict(s) for s in e["elements"]],
            "options": {"shear": e["shear"], "rotary_inertia": e["rotary_inertia"], "gyroscopic": e["gyroscopic"]},
            "Id": ids, "beta": e["beta"], "axial": axial_of(d, e),
            **({"reduction": {"kept": kept, "modes": e["modes"], "tilts": kept_tilts(d, e, kept)}} if reduced else {})}})
    return bodies, ix, shafts


def _shaft(e: dict[str, Any], ix: dict[str, int]) -> dict[str, Any]:
    if "beam" in e:
        return {"body_a": e["first"], "body_b": -1, "kt": 0.0, "ct": 0.0, "beam": e["beam"]}
    return {"body_a": ix[e["body_a"]], "body_b": -1 if e["body_b"] == GROUND else ix[e["body_b"]], "kt": e["kt"],
            "ct": e["ct"]}


def assembled_record(d: dict[str, Any]) -> dict[str, Any]:
    """The record of a canonical description `d` (see `validate.check_description`).
    Shafts and the reference name a stage's sun, ring, carrier by the extended index
    `len(bodies) + 3 s + k` (k: 0 sun, 1 ring, 2 carrier). A beam shaft's nodes are bodies
    of the record after the lumped ones (`_beam_bodies`); a body at a node is named by the node."""
    bodies, ix, shafts = _beam_bodies(d)
    nb = len(bodies)
    ix.update({n: nb + 3 * s + k for n, (s, k) in member_names(d.get("planetary", [])).items()})
    return {
        "bodies": bodies,
        "bearings": [_bearing(e, ix) for e in d["bearing"]],
        "shafts": [_shaft(e, ix) for e in shafts],
        "couplings": [coupling_record(c, ix) for c in d.get("coupling") or ()],
        "meshes": [
            {"gear_a": ix[e["gear_a"]], "gear_b": ix[e["gear_b"]],
             **{k: (list(v) if isinstance(v, tuple) else v) for k, v in e.items() if k not in ("gear_a", "gear_b", "geometry")},
             **_table(e, bodies[ix[e["gear_a"]]]["teeth"], bodies[ix[e["gear_b"]]]["teeth"])}
            for e in d["mesh"]
        ],
        "torques": [{"body": ix[e["body"]], "mean": e["mean"], "amplitude": e["amplitude"], "order": e["order"],
                     "of": ix[e["of"]], "phase": e["phase"],
                     **({"series": record_series(f"torque[{i}]", e)} if e.get("series") is not None else {}),
                     **({"law": e["law"]} if e["law"] != "harmonic" else {}),
                     **({"slope": e["slope"]} if e["slope"] is not None else {}),
                     **({"ripple": e["ripple"]} if e.get("ripple") is not None else {})}
                    for i, e in enumerate(d["torque"])],
        "reference": {"body": ix[d["speed"]["body"]], "speed_rpm": d["speed"]["rpm"],
                      **({"senses": d["speed"]["senses"]} if d["speed"].get("senses", "common") != "common" else {})},
        "g": G if d["gravity"] else 0.0,
        **({"poincare_period": d["poincare_period"]} if d["poincare_period"] is not None else {}),
        **({"unbalances": unbalance_records(d, ix)} if d.get("unbalance") else {}),
        "planetaries": [_stage_meshes(r, s) for r, s in zip(stage_records(d.get("planetary", [])),
                                                             d.get("planetary", []))],
    }

