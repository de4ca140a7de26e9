"""One table of a description checked against its key records (`fields.Key`: name, unit,
rule, meaning, default): unknown keys with a did-you-mean, missing required keys, each
value by its rule, defaults filled. Every table of a description goes through it."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from .. import _rules as R
from ..errors import ParameterError


def _did_you_mean(name: Any, known: Sequence[str]) -> str:
    hint = R.closest(name, list(known))
    return f" (did you mean '{hint}'?)" if hint else f"; allowed: {', '.join(known) or 'none'}"


def _element(section: str, where: str, data: Any, keys: tuple[Any, ...], known: Sequence[str] | None = None
             ) -> dict[str, Any]:
    """One element checked key by key, defaults filled (`known`: the names a did-you-mean offers)."""
    if not isinstance(data, Mapping):
        raise ParameterError(f"invalid {where} = {R.show(data)}: allowed a table of keys ({', '.join(k.name for k in keys)})")
    names = list(known) if known is not None else [k.name for k in keys]
    for name in data:
        if name not in names:
            shown = name if isinstance(name, str) and len(name) <= R.SHOW_LIMIT else R.show(name)
            raise ParameterError(f"unknown key '{where}.{shown}'{_did_you_mean(name, names)}")
    out: dict[str, Any] = {}
    for k in keys:
        if k.name not in data:
            if k.required:
                unit = f", {k.unit}" if k.unit else ""
                raise ParameterError(f"missing key '{where}.{k.name}' ({k.doc}{unit}): allowed {k.rule.allowed}")
            out[k.name] = k.default
            continue
        v = data[k.name]
        if k.default is None and v is None:
            out[k.name] = None
            continue
        out[k.name] = k.rule.check(f"{where}.{k.name}", v, unit=k.unit if k.numeric else None, what="key")
    return out


def check_element(where: str, data: Any, keys: tuple[Any, ...], known: Sequence[str] | None = None) -> dict[str, Any]:
    """One table `where` checked against `keys` (as every element of a description)."""
    return _element("", where, data, keys, known)
