"""Key paths into a description: `mesh.0.er`, `mesh[0].er`, `body.gear1.J` (a body by
name or index), `speed.rpm`, `gravity`; used by `System.replace`, `--set` and sweeps."""

from __future__ import annotations

import re
from typing import Any

from .. import _rules as R
from ..errors import ParameterError
from .fields import LISTS, SECTIONS, TOP, Key, keys_of

_BRACKET = re.compile(r"\[(\d+)\]")


def _hint(name: str, known: list[str]) -> str:
    h = R.closest(name, known)
    return f" (did you mean '{h}'?)" if h else f"; allowed: {', '.join(known) or 'none'}"


def resolve(d: dict[str, Any], path: Any) -> tuple[str, int | None, Key]:
    """(section, element index or None, key record) of `path` in the canonical description `d`."""
    if not isinstance(path, str) or not path:
        raise ParameterError(f"invalid key path {R.show(path)}: allowed SECTION.INDEX.KEY such as mesh.0.er, "
                             "body.NAME.J, speed.rpm or gravity")
    parts = _BRACKET.sub(r".\1", path).split(".")
    section = parts[0]
    if section not in SECTIONS:
        raise ParameterError(f"unknown section '{R.clip(section)}' in key path '{R.clip(path)}'{_hint(section, list(SECTIONS))}")
    top = {k.name: k for k in TOP}
    if section in top:
        if len(parts) != 1:
            raise ParameterError(f"invalid key path '{R.clip(path)}': allowed '{section}' (a key of the whole train)")
        return section, None, top[section]
    if section == "speed":
        if len(parts) != 2:
            raise ParameterError(f"invalid key path '{R.clip(path)}': allowed speed.body or speed.rpm")
        index, name = None, parts[1]
        where = "speed"
    else:
        if len(parts) != 3:
            what = "INDEX or NAME" if section == "body" else "INDEX"
            raise ParameterError(f"invalid key path '{R.clip(path)}': allowed {section}.{what}.KEY, e.g. "
                                 + ("body.gear1.J" if section == "body" else f"{section}.0.{LISTS[section][-1].name}"))
        elements = d[section]
        sel, name = parts[1], parts[2]
        if sel.isdigit():
            index = int(sel)
            if index >= len(elements):
                n = len(elements)
                raise ParameterError(f"invalid key path '{R.clip(path)}': the description has {n} {section} element"
                                     f"{'' if n == 1 else 's'}" + (f" (indices 0 ... {n - 1})" if n else ""))
        elif section == "body":
            names = [b["name"] for b in elements]
            if sel not in names:
                raise ParameterError(f"unknown body '{R.clip(sel)}' in key path '{R.clip(path)}'{_hint(sel, names)}")
            index = names.index(sel)
        else:
            raise ParameterError(f"invalid key path '{R.clip(path)}': allowed {section}.INDEX.KEY with INDEX a number "
                                 f"(0 for the first [[{section}]])")
        where = f"{section}[{index}]"
    keys = keys_of(section)
    key = next((k for k in keys if k.name == name), None)
    if key is None:
        raise ParameterError(f"unknown key '{where}.{R.clip(name)}' in key path '{R.clip(path)}'"
                             f"{_hint(name, [k.name for k in keys])}")
    return section, index, key


def set_value(d: dict[str, Any], path: str, value: Any) -> None:
    """Sets `path` to `value` in `d` in place (validated later, by the whole description)."""
    section, index, key = resolve(d, path)
    if index is None and section != "speed":
        d[section] = value
    elif section == "speed":
        d["speed"][key.name] = value
    else:
        d[section][index][key.name] = value


def get_value(d: dict[str, Any], path: str) -> Any:
    section, index, key = resolve(d, path)
    if index is None and section != "speed":
        return d[section]
    if section == "speed":
        return d["speed"][key.name]
    return d[section][index][key.name]


def parse_value(key: Key, path: str, raw: str) -> Any:
    """The typed value of a `--set PATH=RAW` text by the key's rule."""
    kind = key.rule.kind
    try:
        if kind == "int":
            return int(raw)
        if kind == "real":
            return float(raw)
        if kind == "seq":
            return tuple(float(v) for v in raw.strip("[]()").split(",") if v.strip())
        if kind == "bool":
            low = raw.strip().lower()
            if low in ("1", "true", "yes", "on"):
                return True
            if low in ("0", "false", "no", "off"):
                return False
            raise ValueError
    except ValueError:
        raise ParameterError(f"invalid key '{path}' = {R.show(raw)}: allowed {key.rule.allowed}") from None
    return raw.strip()
