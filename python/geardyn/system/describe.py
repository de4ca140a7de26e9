"""Texts made from the key records: `geardyn system --describe` and the key tables
of docs/systems.md (between the markers below; `key_tables_markdown` regenerates them)."""

from __future__ import annotations

from typing import Any

from .. import _rules as R
from .fields import DEFECT, LISTS, SPEED_KEYS, TOP, Key
from .planetary import PLANETARY, TABLES

BEGIN = "<!-- BEGIN generated key tables: python -m geardyn.system.describe -->"
END = "<!-- END generated key tables -->"

_TITLES = {"body": "[[body]]", "bearing": "[[bearing]]", "bearing.defect": "[bearing.defect]", "shaft": "[[shaft]]",
           "mesh": "[[mesh]]", "coupling": "[[coupling]]", "unbalance": "[[unbalance]]",
           "torque": "[[torque]]", "speed": "[speed]", "top": "top level", "planetary": "[[planetary]]",
           **{f"planetary.{t}": f"[planetary.{t}]" for t in TABLES},
           "planetary.sun_planet": "[planetary.sun_planet] and [planetary.ring_planet]"}


def _sections() -> list[tuple[str, tuple[Key, ...]]]:
    stage = [("planetary", PLANETARY), *((f"planetary.{t}", keys) for t, keys in TABLES.items() if t != "ring_planet")]
    lists = [kv for name, keys in LISTS.items() for kv in ((name, keys), *((("bearing.defect", DEFECT),)
                                                                             if name == "bearing" else ()))]
    return [*lists, *stage, ("speed", SPEED_KEYS), ("top", TOP)]


def _unit(k: Key) -> str:
    return k.unit or ("dimensionless" if k.numeric else "-")


def _default(k: Key) -> str:
    if k.required:
        return "required"
    if k.default is None:
        return "see meaning" if k.rule.kind == "name" else "none"
    if isinstance(k.default, bool):
        return "true" if k.default else "false"
    if isinstance(k.default, str):
        return f'"{k.default}"'
    if isinstance(k.default, tuple):
        return "[]"
    return f"{k.default!r}"


def describe_keys() -> str:
    """Every key of the format with unit, default and meaning (allowed values)."""
    lines = []
    for section, keys in _sections():
        lines.append(_TITLES[section])
        for k in keys:
            lines.append(f"  {k.name:<19} {_unit(k):<14} {_default(k):<13} {k.doc} (allowed: {k.rule.allowed})")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def key_tables_markdown() -> str:
    """The markdown tables of every key, with the markers around them."""
    out = [BEGIN, ""]
    for section, keys in _sections():
        out += [f"#### `{_TITLES[section]}`" if section != "top" else "#### Top level", "",
                "| key | unit | default | meaning | allowed |", "|---|---|---|---|---|"]
        for k in keys:
            cells = (f"`{k.name}`", _unit(k), _default(k), k.doc, k.rule.allowed)
            out.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
        out.append("")
    out.append(END)
    return "\n".join(out)


def describe_system(s: Any) -> str:
    """Every element of `s` with its keys, values and units."""
    d = s.to_dict()
    lines = [f"gravity = {'true' if d['gravity'] else 'false'}",
             *([f"poincare_period = {d['poincare_period']!r} s"] if d["poincare_period"] else []),
             f"speed: body {d['speed']['body']}, {d['speed']['rpm']:g} r/min"]
    for section, keys in LISTS.items():
        for i, e in enumerate(d[section]):
            lines.append(f"{section}[{i}]")
            for k in keys:
                if e[k.name] is None and k.default is None and not k.required:
                    continue  # an optional key left unset (a linear bearing's rolling-element keys)
                unit = f" {k.unit}" if k.unit else ""
                lines.append(f"  {k.name:<19} {R.show(e[k.name], 40)}{unit}")
    for i, st in enumerate(d.get("planetary", [])):
        lines.append(f"planetary[{i}]")
        for k in PLANETARY:
            if k.name in TABLES:
                for sub in TABLES[k.name]:
                    unit = f" {sub.unit}" if sub.unit else ""
                    lines.append(f"  {k.name + '.' + sub.name:<19} {R.show(st[k.name][sub.name], 40)}{unit}")
            else:
                unit = f" {k.unit}" if k.unit else ""
                lines.append(f"  {k.name:<19} {R.show(st[k.name], 40)}{unit}")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # pragma: no cover
    print(key_tables_markdown())
