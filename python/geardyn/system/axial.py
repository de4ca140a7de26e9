"""The axial DOFs of beam shafts (`[[shaft]] axial`, docs/model.md "Beam shafts"): which shafts keep
their nodes' `z`, and the rule that whatever has an axial DOF is held axially.

A beam shaft's nodes have `x, y, rx, ry, th`, or with `axial = true` `x, y, z, rx, ry, th`. Left out,
`axial` is true exactly when something loads or holds the shaft axially: a helical [[mesh]] with a
gear at one of its nodes, or a linear [[bearing]] with kz > 0 at one of them; so every other beam
train keeps its five DOFs per node. A spatial lumped body or an axial shaft needs a bearing with
kz > 0 on it, or on another such member its helical meshes reach (the core checks it too)."""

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


def resolve_axial(d: dict[str, Any]) -> None:
    """Sets each beam shaft's `axial` left out (None) in the canonical description `d`: true where a
    helical mesh has a gear at one of its nodes or a linear bearing with kz > 0 sits at one."""
    loaded: set[str] = set()
    for e in d["mesh"]:
        if (e.get("helix_angle_deg") or 0.0) > 0:
            loaded.update(s for s in (_shaft_of(d, e["gear_a"]), _shaft_of(d, e["gear_b"])) if s is not None)
    for e in d["bearing"]:
        if e["kind"] == "linear" and (e["kz"] or 0.0) > 0:
            s = _bearing_shaft(d, e)
            if s is not None:
                loaded.add(s)
    for e in d["shaft"]:
        if e["kind"] == "beam" and e.get("axial") is None:
            e["axial"] = e["name"] in loaded


def axial_shafts(d: dict[str, Any]) -> set[str]:
    """The names of the beam shafts with axial = true (after `resolve_axial`)."""
    return {e["name"] for e in d["shaft"] if e["kind"] == "beam" and e.get("axial")}


def axial_groups(d: dict[str, Any]) -> tuple[dict[str, str], set[str]]:
    """The members with an axial DOF, spatial lumped bodies (by name) and axial shafts
    (`shaft:NAME`), each mapped to its group's root (helical meshes between two members join
    them), and the roots of the groups a linear bearing with kz > 0 holds."""
    axial = axial_shafts(d)
    spatial = {b["name"] for b in d["body"] if b["spatial"]}
    group = {**{n: n for n in spatial}, **{f"shaft:{s}": f"shaft:{s}" for s in axial}}

    def member(name: Any) -> str | None:
        if name in spatial:
            return name
        s = _shaft_of(d, name)
        return f"shaft:{s}" if s in axial else None

    def root(n: str) -> str:
        while group[n] != n:
            n = group[n]
        return n

    for e in d["mesh"]:
        a, b = member(e["gear_a"]), member(e["gear_b"])
        if (e.get("helix_angle_deg") or 0.0) > 0 and a is not None and b is not None:
            ra, rb = root(a), root(b)
            group[max(ra, rb)] = min(ra, rb)
    held = set()
    for e in d["bearing"]:
        if e["kind"] != "linear" or not (e["kz"] or 0.0) > 0:
            continue
        m = member(e["at"]) if e["at"] is not None else member(e["body"])
        if m is not None:
            held.add(root(m))
    return {n: root(n) for n in group}, held


def check_axial(d: dict[str, Any]) -> None:
    """Every beam shaft with axial = true is held axially: a linear bearing with kz > 0 at one of its
    nodes, or at a spatial body or another axial shaft its helical meshes reach (else its z would be
    free, a rigid axial mode)."""
    roots, held = axial_groups(d)
    for i, e in enumerate(d["shaft"]):
        if e["kind"] == "beam" and e.get("axial") and roots[f"shaft:{e['name']}"] not in held:
            raise ParameterError(f"invalid key 'shaft[{i}].axial' = true: allowed for a shaft held axially (no "
                                 f"[[bearing]] with kz > 0 at a node of '{e['name']}' or at a spatial body or axial "
                                 "shaft its helical meshes reach: its z would be free, a rigid axial mode); false "
                                 "leaves the nodes' z out")
