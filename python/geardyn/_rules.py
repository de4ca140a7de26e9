"""Validation rules for parameter fields: each names what is allowed."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence


@dataclass(frozen=True)
class Rule:
    """A check on one value; `allowed` is the phrase shown in error messages."""

    kind: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = True
    hi_open: bool = True
    choices: tuple[str, ...] = ()

    @property
    def allowed(self) -> str:
        if self.kind == "choice":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "int":
            return f"an integer >= {int(self.lo)}"
        if self.kind == "seq":
            return "a list of finite numbers"
        if self.kind == "bool":
            return "true or false"
        parts = []
        if self.lo is not None:
            parts.append(("> " if self.lo_open else ">= ") + f"{self.lo:g}")
        if self.hi is not None:
            parts.append(("< " if self.hi_open else "<= ") + f"{self.hi:g}")
        return "a finite number" + (" " + " and ".join(parts) if parts else "")

    def ok(self, v: Any) -> bool:
        if self.kind == "choice":
            return isinstance(v, str) and v in self.choices
        if self.kind == "bool":
            return isinstance(v, bool)
        if self.kind == "int":
            return isinstance(v, int) and not isinstance(v, bool) and v >= self.lo
        if self.kind == "seq":
            return isinstance(v, (tuple, list)) and all(_is_number(a) and math.isfinite(a) for a in v)
        if not _is_number(v) or not math.isfinite(v):
            return False
        if self.lo is not None and (v <= self.lo if self.lo_open else v < self.lo):
            return False
        if self.hi is not None and (v >= self.hi if self.hi_open else v > self.hi):
            return False
        return True


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


FINITE = Rule("real")
POSITIVE = Rule("real", lo=0.0)
NONNEG = Rule("real", lo=0.0, lo_open=False)
TEETH = Rule("int", lo=1)
SEQ = Rule("seq")


def interval(lo: float, hi: float, lo_open: bool = True, hi_open: bool = True) -> Rule:
    return Rule("real", lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open)


def choice(*names: str) -> Rule:
    return Rule("choice", choices=tuple(names))


def closest(name: str, candidates: Sequence[str]) -> str | None:
    """The candidate most similar to `name` (for "did you mean" hints)."""
    import difflib

    hits = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.5)
    if not hits:
        low = {c.lower(): c for c in candidates}
        return low.get(name.lower())
    return hits[0]
