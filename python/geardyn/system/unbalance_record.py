"""The `[[unbalance]]` elements of a description (docs/systems.md, "Unbalance"): the rules
between an unbalance's `at` and the train (a beam node, or a lateral body), and its record
for the core (`unbalances`: the body's record index, `me`, the phase in rad)."""

from __future__ import annotations

import math
from typing import Any, Mapping

from .. import _rules as R
from ..errors import ParameterError
from .node_rule import NodeRule


def _node(v: str) -> tuple[str, int]:

    shaft, k = NodeRule.pattern.match(v).groups()
    return shaft, int(k)


def unbalance_target(d: dict[str, Any], w: str, v: str) -> str:
    """The name an unbalance's `at` = `v` (key path `w`) resolves to in the record's name map:
    a beam node `SHAFT.nodeK` (K without leading zeros; a node of a beam shaft of `d`), the node
    a body at a node sits at, or a lumped lateral body's name. A ParameterError otherwise."""

    beams = {e["name"]: i for i, e in enumerate(d["shaft"]) if e["kind"] == "beam"}
    if not NodeRule.pattern.match(v):
        body = next((b for b in d["body"] if b["name"] == v), None)
        if body is None:
            hint = R.closest(v, [b["name"] for b in d["body"]])
            more = f" (did you mean '{hint}'?)" if hint else ""
            raise ParameterError(f"invalid key '{w}' = {v!r}: allowed a beam node SHAFT.nodeK or a lateral body's "
                                 f"name{more}")
        if body["at"] is None:
            if not body["lateral"]:
                raise ParameterError(f"invalid key '{w}' = {v!r}: allowed a lateral body or a beam node ('{v}' has "
                                     "lateral = false: an unbalance's force acts on x, y)")
            return v
        v = body["at"]
    shaft, k = _node(v)
    if shaft not in beams:
        where = f"the beam shafts are {', '.join(sorted(beams))}" if beams else "there is no [[shaft]] with kind = beam"
        raise ParameterError(f"invalid key '{w}' = {v!r}: allowed a node of a beam shaft ({where})")
    n = len(d["shaft"][beams[shaft]]["elements"])
    if k > n:
        raise ParameterError(f"invalid key '{w}' = {v!r}: allowed a node {shaft}.node0 to {shaft}.node{n} "
                             f"(shaft[{beams[shaft]}] has {n} elements)")
    return f"{shaft}.node{k}"


def check_unbalances(d: dict[str, Any]) -> None:
    """Every unbalance's `at` resolves (`unbalance_target`); the names given are unique."""
    names: dict[str, int] = {}
    for i, e in enumerate(d.get("unbalance") or ()):
        unbalance_target(d, f"unbalance[{i}].at", e["at"])
        if e["name"] is not None:
            if e["name"] in names:
                raise ParameterError(f"invalid key 'unbalance[{i}].name' = {e['name']!r}: allowed a name no other "
                                     f"unbalance has (unbalance[{names[e['name']]}] has it)")
            names[e["name"]] = i


def unbalance_records(d: dict[str, Any], ix: Mapping[str, int]) -> list[dict[str, Any]]:
    """The core's records of the unbalances: `{body, me, phase}` (record index, kg m, rad)."""
    return [{"body": ix[unbalance_target(d, f"unbalance[{i}].at", e["at"])], "me": e["me"],
             "phase": math.radians(e["phase_deg"])} for i, e in enumerate(d.get("unbalance") or ())]


def unbalance_names(d: dict[str, Any]) -> list[str]:
    """Each unbalance's name: its `name`, or `unbalance[i]`."""
    return [e["name"] or f"unbalance[{i}]" for i, e in enumerate(d.get("unbalance") or ())]
