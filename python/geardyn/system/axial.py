"""The axial DOFs of beam shafts (`[[shaft]] axial`, docs/model.md "Beam shafts"): which shafts keep
their nodes' `z`, and the rule that whatever has an axial DOF is held axially.

A beam shaft's nodes have `x, y, rx, ry, th`, or with `axial = true` `x, y, z, rx, ry, th`. Left out,
`axial` is true exactly when something loads or holds the shaft axially: a helical [[mesh]] with a
gear at one of its nodes, or a linear [[bearing]] with kz > 0 at one of them; so every other beam
train keeps its five DOFs per node. The default is taken where it is used (`axial_of`), from the
description as it is then: the canonical description keeps `axial` left out (None), so that a
description changed later (a helix angle swept from 0, a bearing's kz set) gets the default of what
it has become. An axial shaft needs a thrust bearing (kz > 0) at one of its nodes (the core checks
it too)."""

from __future__ import annotations

from typing import Any

from ..errors import ParameterError
from .node_rule import NodeRule


def _shaft_of(d: dict[str, Any], name: Any) -> str | None:
    """The beam shaft a node reference (`SHAFT.nodeK`) or a body at a node sits on; None for a lumped body."""
    if isinstance(name, str) and (m := NodeRule.pattern.match(name)):
        return m.group(1)
    for b in d["body"]:
        if b["name"] == name and b["at"] is not None:
            return NodeRule.pattern.match(b["at"]).group(1)
    return None


def _bearing_shaft(d: dict[str, Any], e: dict[str, Any]) -> str | None:
    """The beam shaft a bearing sits on (at a node, or of a body at a node)."""
    return _shaft_of(d, e["at"] if e["at"] is not None else e["body"])


def _loaded(d: dict[str, Any]) -> set[str]:
    """The beam shafts a helical mesh has a gear on or a linear bearing with kz > 0 sits on."""
    loaded: set[str] = set()
    for e in d["mesh"]:
        if (e.get("helix_angle_deg") or 0.0) > 0:
            loaded.update(s for s in (_shaft_of(d, e["gear_a"]), _shaft_of(d, e["gear_b"])) if s is not None)
    for e in d["bearing"]:
        if e["kind"] == "linear" and (e["kz"] or 0.0) > 0:
            s = _bearing_shaft(d, e)
            if s is not None:
                loaded.add(s)
    return loaded


def axial_of(d: dict[str, Any], e: dict[str, Any]) -> bool:
    """Whether the beam shaft `e` of the canonical description `d` keeps its nodes' z: its `axial`,
    or left out (None) true where a helical mesh has a gear at one of its nodes or a linear bearing
    with kz > 0 sits at one."""
    if e.get("axial") is not None:
        return bool(e["axial"])
    return e["name"] in _loaded(d)


def axial_shafts(d: dict[str, Any]) -> set[str]:
    """The names of the beam shafts whose nodes keep z (`axial_of`)."""
    loaded = _loaded(d)
    return {e["name"] for e in d["shaft"] if e["kind"] == "beam"
            and (bool(e["axial"]) if e.get("axial") is not None else e["name"] in loaded)}


def check_axial(d: dict[str, Any]) -> None:
    """Every beam shaft whose nodes keep z (`axial_of`) has a thrust bearing of its own: a linear
    bearing with kz > 0 at one of its nodes. A helical mesh to a held gear does not hold it: the
    shaft can screw along the mate's helix, turning as it slides, a second free motion beside the
    train's rigid rotation (the core checks it too)."""
    axial = axial_shafts(d)
    thrust = {_bearing_shaft(d, e) for e in d["bearing"] if e["kind"] == "linear" and (e["kz"] or 0.0) > 0}
    for i, e in enumerate(d["shaft"]):
        if e["kind"] == "beam" and e["name"] in axial and e["name"] not in thrust:
            given = "" if e.get("axial") is not None else " (the default with a helical mesh at a node)"
            raise ParameterError(f"invalid key 'shaft[{i}].axial' = true{given}: allowed for a shaft held axially (no "
                                 f"[[bearing]] with kz > 0 at a node of '{e['name']}': its z would be free, a rigid "
                                 "axial motion, or with a helical mesh a screw motion along the mate's helix); false "
                                 "leaves the nodes' z out (the gear held axially)")
