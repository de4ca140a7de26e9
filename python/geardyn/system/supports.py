"""The rules of a bearing at a beam node (`[[bearing]] at`), a linear bearing's cross-coupled,
tilting and speed-dependent coefficients, and the flexible couplings (`[[coupling]]`), and what
they give the assembled record (docs/systems.md, "[[bearing]]", "[[coupling]]"; docs/model.md,
"Bearings at nodes and couplings"). Each error names the key path, the value and what is allowed."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from .. import _rules as R
from ..errors import ParameterError
from .axial import _bearing_shaft, axial_shafts
from .node_rule import NodeRule

#: The coefficients a speed table may give, in the core's order (`TABLE_KEYS`).
TABLE_KEYS = ("kx", "ky", "kxy", "kyx", "cx", "cy", "cxy", "cyx")
#: The further keys of a linear bearing (none on a ball or roller bearing).
LINEAR_KEYS = ("kxy", "kyx", "cxy", "cyx", "krx", "kry", "crx", "cry", "kz", "cz", "offset", "speed_table")
_TILTS = ("krx", "kry", "crx", "cry")
_UNITS = {"kx": "N/m", "ky": "N/m", "kxy": "N/m", "kyx": "N/m", "cx": "N s/m", "cy": "N s/m", "cxy": "N s/m",
          "cyx": "N s/m"}
#: Most speeds of one table.
MAX_TABLE_SPEEDS = 1000


def check_speed_table(name: str, v: Any, allowed: str) -> dict[str, tuple[float, ...]]:
    """A bearing's `speed_table` (`name`: its key path): `rpm` at least 2 strictly ascending finite
    speeds >= 0 (r/min) and, for each coefficient of `TABLE_KEYS` it gives, one finite value per
    speed (kx, ky, cx, cy >= 0)."""
    if not isinstance(v, Mapping):
        raise ParameterError(f"invalid key '{name}' = {R.show(v)}: allowed {allowed}")
    for k in v:
        if k != "rpm" and k not in TABLE_KEYS:
            hint = R.closest(k, ["rpm", *TABLE_KEYS]) if isinstance(k, str) else None
            more = f" (did you mean '{hint}'?)" if hint else f"; allowed: rpm, {', '.join(TABLE_KEYS)}"
            raise ParameterError(f"unknown key '{name}.{k}'{more}")
    if "rpm" not in v:
        raise ParameterError(f"missing key '{name}.rpm' (the supported body's speeds, r/min): allowed at least 2 "
                             "strictly ascending speeds >= 0")

    def numbers(key: str, lo: float | None) -> tuple[float, ...]:
        a = v[key]
        if isinstance(a, (str, bytes, Mapping)) or not hasattr(a, "__len__") or len(a) > MAX_TABLE_SPEEDS:
            raise ParameterError(f"invalid key '{name}.{key}' = {R.show(a)}: allowed a list of at most "
                                 f"{MAX_TABLE_SPEEDS} numbers")
        out = []
        for j, x in enumerate(a):
            ok = R._is_number(x) and math.isfinite(float(x)) and (lo is None or float(x) >= lo)
            if not ok:
                what = "a finite number" + (" >= 0" if lo is not None else "")
                unit = f" ({_UNITS[key]})" if key in _UNITS else " (r/min)"
                raise ParameterError(f"invalid key '{name}.{key}[{j}]' = {R.show(x)}{unit}: allowed {what}")
            out.append(float(x))
        return tuple(out)

    rpm = numbers("rpm", 0.0)
    if len(rpm) < 2:
        raise ParameterError(f"invalid key '{name}.rpm' = {R.show(list(rpm))} (r/min): allowed at least 2 strictly "
                             "ascending speeds >= 0")
    for j in range(1, len(rpm)):
        if not rpm[j] > rpm[j - 1]:
            raise ParameterError(f"invalid key '{name}.rpm[{j}]' = {rpm[j]!r} (r/min): allowed a speed above "
                                 f"rpm[{j - 1}] = {rpm[j - 1]!r} (strictly ascending)")
    out = {"rpm": rpm}
    for k in TABLE_KEYS:
        if k in v:
            col = numbers(k, 0.0 if k in ("kx", "ky", "cx", "cy") else None)
            if len(col) != len(rpm):
                raise ParameterError(f"invalid key '{name}.{k}' = {R.show(list(col))} ({_UNITS[k]}): allowed one value "
                                     f"per speed ({len(rpm)} values, as rpm)")
            out[k] = col
    if len(out) == 1:
        raise ParameterError(f"invalid key '{name}' = {R.show(v)}: allowed a table giving at least one of "
                             f"{', '.join(TABLE_KEYS)} over rpm")
    return out


def _beams(d: dict[str, Any]) -> dict[str, int]:
    """Each beam shaft's name and its number of elements."""
    return {e["name"]: len(e["elements"]) for e in d["shaft"] if e["kind"] == "beam"}


def node_name(w: str, v: str, beams: Mapping[str, int]) -> str:
    """The node `v` (`SHAFT.nodeK`, named at key path `w`) as the record names it (K without leading
    zeros), or a ParameterError when no beam shaft has it."""

    m = NodeRule.pattern.match(v)
    if m is None:
        raise ParameterError(f"invalid key '{w}' = {v!r}: allowed {NodeRule.allowed}")
    shaft, k = m.group(1), int(m.group(2))
    if shaft not in beams:
        known = ", ".join(beams) or "none: there is no [[shaft]] with kind = 'beam'"
        raise ParameterError(f"invalid key '{w}' = {v!r}: allowed a node of a beam shaft (beam shafts: {known})")
    if k > beams[shaft]:
        raise ParameterError(f"invalid key '{w}' = {v!r}: allowed a node {shaft}.node0 to {shaft}.node{beams[shaft]} "
                             f"({shaft} has {beams[shaft]} elements)")
    return f"{shaft}.node{k}"


def _end(d: dict[str, Any], w: str, v: str, beams: Mapping[str, int]) -> tuple[str, bool]:
    """A coupling's end `v` (key path `w`): its node (a node, or the node a body sits at) or its
    lumped lateral body's name, and whether it is a node."""

    if NodeRule.pattern.match(v):
        return node_name(w, v, beams), True
    body = next((b for b in d["body"] if b["name"] == v), None)
    if body is None:
        names = [b["name"] for b in d["body"]]
        hint = R.closest(v, names)
        more = f" (did you mean '{hint}'?)" if hint else ""
        raise ParameterError(f"invalid key '{w}' = {v!r}: allowed a beam node SHAFT.nodeK or a lateral body's "
                             f"name{more}")
    if body["at"] is not None:
        return node_name(w, body["at"], beams), True
    if not body["lateral"]:
        raise ParameterError(f"invalid key '{w}' = {v!r}: allowed a beam node or a lateral body ('{v}' has lateral "
                             "= false)")
    return v, False


def check_supports(d: dict[str, Any]) -> None:
    """The rules of the bearings' `body`/`at` and further coefficients and of the couplings in the
    canonical description `d` (after the shafts are checked): a bearing has exactly one of body, at,
    `at` names an existing node; the further keys only on a linear bearing, the tilts only at a node,
    a speed-table key not also given as a scalar; a coupling's ends exist, differ, are not on one
    shaft, tilts only between two nodes, at least one stiffness > 0."""
    beams = _beams(d)
    bodies = {b["name"]: b for b in d["body"]}
    for i, e in enumerate(d["bearing"]):
        w = f"bearing[{i}]"
        if e["body"] is not None and e["at"] is not None:
            raise ParameterError(f"invalid keys '{w}.body'/'{w}.at' = {e['body']!r}/{e['at']!r}: allowed exactly one "
                                 "of them (the supported body, or the beam node the bearing sits at)")
        if e["body"] is None and e["at"] is None:
            raise ParameterError(f"missing key '{w}.body' (the supported body, lateral = true) or '{w}.at' (a beam "
                                 "shaft's node SHAFT.nodeK): allowed exactly one of them")
        if e["at"] is not None:
            node_name(f"{w}.at", e["at"], beams)
        if e["kind"] != "linear":
            for k in ("at", *LINEAR_KEYS):
                if e[k] is not None:
                    raise ParameterError(f"invalid key '{w}.{k}' = {R.show(e[k])}: allowed only with kind = 'linear' "
                                         f"(a {e['kind']} bearing's stiffness is its rolling elements' contacts; it "
                                         "supports a body: body = NAME)")
            continue
        at_node = e["at"] is not None or (e["body"] in bodies and bodies[e["body"]]["at"] is not None)
        spatial = e["at"] is None and e["body"] in bodies and bodies[e["body"]]["spatial"]
        if not at_node and not spatial:
            for k in _TILTS:
                if e[k] is not None and e[k] != 0:
                    raise ParameterError(f"invalid key '{w}.{k}' = {e[k]!r}: allowed only for a bearing at a beam "
                                         f"node (at = \"SHAFT.nodeK\") or of a spatial body ('{e['body']}' is a lumped body, "
                                         "without tilts: spatial = false)")
        if not spatial and e["offset"] is not None and e["offset"] != 0:
            where = "a beam node is the bearing's place" if at_node else repr(e["body"]) + " is planar"
            raise ParameterError(f"invalid key '{w}.offset' = {e['offset']!r} (m): allowed only for a bearing of a "
                                 f"spatial body (spatial = true: the axial position along its shaft; {where})")
        shaft = _bearing_shaft(d, e) if at_node else None
        if not spatial and shaft not in axial_shafts(d):
            for k in ("kz", "cz"):
                if e[k] is not None and e[k] != 0:
                    raise ParameterError(f"invalid key '{w}.{k}' = {e[k]!r} ({'N/m' if k == 'kz' else 'N s/m'}): "
                                         "allowed only for a bearing of a spatial body (spatial = true) or at a node "
                                         "of a beam shaft with axial = true (the axial z; "
                                         f"{'the shaft ' + repr(shaft) + ' has axial = false' if at_node else repr(e['body']) + ' is planar'})")
        table = e["speed_table"]
        if table is not None:
            for k in TABLE_KEYS:
                if k in table and e[k] is not None and not (k in ("cx", "cy") and e[k] == 0.0):
                    raise ParameterError(f"invalid key '{w}.{k}' = {e[k]!r} ({_UNITS[k]}): allowed only without "
                                         f"'{w}.speed_table.{k}' (the table gives it over speed; give it once)")
    for j, c in enumerate(d.get("coupling") or ()):
        w = f"coupling[{j}]"
        a, a_node = _end(d, f"{w}.a", c["a"], beams)
        b, b_node = _end(d, f"{w}.b", c["b"], beams)
        if a == b:
            raise ParameterError(f"invalid key '{w}.b' = {c['b']!r}: allowed another node or body than a = {c['a']!r}")
        if a_node and b_node and a.split(".")[0] == b.split(".")[0]:
            raise ParameterError(f"invalid key '{w}.b' = {c['b']!r}: allowed a node of another shaft than a = "
                                 f"{c['a']!r} (both on the beam shaft {a.split('.')[0]}, whose elements join them)")
        if not (a_node and b_node):
            for k in _TILTS:
                if c[k] != 0.0:
                    raise ParameterError(f"invalid key '{w}.{k}' = {c[k]!r}: allowed 0 unless both ends are beam nodes "
                                         "(a lumped body has no tilts)")
        if all(c[k] == 0.0 for k in ("kx", "ky", "krx", "kry", "kt")):
            raise ParameterError(f"invalid key '{w}.kx' = {c['kx']!r} (N/m): allowed a coupling with at least one "
                                 "stiffness > 0 (kx, ky, krx, kry, kt)")


def check_spatial(d: dict[str, Any]) -> None:
    """Every spatial body is held in tilt (its linear bearings' krx and kry > 0) and axially (a
    bearing's kz > 0 on it, or on a spatial gear its helical meshes reach): else its rx, ry or z
    would be free (the core checks it too)."""
    bodies = {b["name"]: b for b in d["body"]}
    group = {n: n for n, b in bodies.items() if b["spatial"]}

    def root(n: str) -> str:
        while group[n] != n:
            n = group[n]
        return n

    for e in d["mesh"]:
        if e["helix_angle_deg"] > 0 and e["gear_a"] in group and e["gear_b"] in group:
            a, b = root(e["gear_a"]), root(e["gear_b"])
            group[max(a, b)] = min(a, b)

    def total(name: str, k: str) -> float:
        return sum(e[k] or 0.0 for e in d["bearing"] if e["at"] is None and e["body"] == name and e["kind"] == "linear")

    held = {root(n) for n in group if total(n, "kz") > 0}

    def offsets_hold(name: str, k: str) -> bool:
        """The lateral springs `k` (kx with ry, ky with rx) at their offsets hold the tilt (as the core's check)."""
        rows = [(e[k] or 0.0, e["offset"] or 0.0) for e in d["bearing"]
                if e["at"] is None and e["body"] == name and e["kind"] == "linear"]
        k0, k1, k2 = (sum(kk * a ** p for kk, a in rows) for p in (0, 1, 2))
        return k0 > 0 and k2 - k1 * k1 / k0 > 1e-12 * k2

    for i, b in enumerate(d["body"]):
        if not b["spatial"]:
            continue
        for k, lateral in (("krx", "ky"), ("kry", "kx")):
            if not total(b["name"], k) > 0 and not offsets_hold(b["name"], lateral):
                raise ParameterError(f"invalid key 'body[{i}].spatial' = true: allowed for a body a linear bearing "
                                     f"holds in tilt (no [[bearing]] of '{b['name']}' has {k} > 0: its tilt would be "
                                     "free)")
        if root(b["name"]) not in held:
            raise ParameterError(f"invalid key 'body[{i}].spatial' = true: allowed for a body held axially (no "
                                 f"[[bearing]] with kz > 0 holds '{b['name']}' or a spatial gear its helical meshes "
                                 "reach: its z would be free)")


def bearing_record(e: dict[str, Any]) -> dict[str, Any]:
    """A linear bearing's further keys for the record (those given; the core takes 0 for the others)."""
    out = {k: e[k] for k in LINEAR_KEYS if k != "speed_table" and e[k] is not None}
    if e["speed_table"] is not None:
        out["speed_table"] = {k: list(v) for k, v in e["speed_table"].items()}
    return out


def coupling_record(c: dict[str, Any], ix: Mapping[str, int]) -> dict[str, Any]:
    """A coupling's record: its ends' record indices (a node by its normalised name, a body by
    its name) and its coefficients."""

    def index(v: str) -> int:
        m = NodeRule.pattern.match(v)
        return ix[f"{m.group(1)}.node{int(m.group(2))}" if m else v]

    return {"a": index(c["a"]), "b": index(c["b"]),
            **{k: c[k] for k in ("kx", "ky", "krx", "kry", "kt", "cx", "cy", "crx", "cry", "ct")}}


def lateral_coefficients(e: Mapping[str, Any], rpm: float) -> dict[str, float]:
    """A linear bearing's record `e` (`assembled_record`'s `bearings[i]`): its lateral coefficients
    kx, ky, kxy, kyx, cx, cy, cxy, cyx at the supported body's speed `rpm` (r/min), a speed table
    interpolated as the core does it (exact at the table's speeds)."""
    out = {k: float(e.get(k) or 0.0) for k in TABLE_KEYS}
    t = e.get("speed_table")
    if t is not None:
        s = t["rpm"]
        if not s[0] <= rpm <= s[-1]:
            raise ParameterError(f"invalid key 'speed_table.rpm': the speed {rpm!r} r/min is outside the table, "
                                 f"allowed {s[0]} to {s[-1]} r/min")
        i = 0
        while i + 2 < len(s) and s[i + 1] <= rpm:
            i += 1
        w = (rpm - s[i]) / (s[i + 1] - s[i])
        for k in TABLE_KEYS:
            if k in t:
                v = t[k]
                out[k] = float(v[i] if w == 0.0 else v[i + 1] if w == 1.0 else v[i] + w * (v[i + 1] - v[i]))
    return out
