"""The parameter a sweep or a continuation varies: its aliases, the parameter set at
one of its values (`expand`) and its unit (`parameter_unit`).

Shared by the sweeps (`geardyn.sweep.spec`) and the continuation of periodic orbits
(`geardyn.analysis.periodic`), below both.
"""

from __future__ import annotations

from .errors import ParameterError
from .model import DIMENSIONLESS
from .system.system import System

#: Parameter aliases: "T_r" is the paper's load fluctuation, Tdr = Tlr = T_r.
ALIASES = {"T_r": ("Tdr", "Tlr")}


def expand(p, name: str, value: float):
    """`p` with the varied field (or alias) set to `value`."""
    fields = ALIASES.get(name, (name,))
    changes = {}
    for f in fields:
        info = p.field_info(f)
        changes[f] = int(round(value)) if info["rule"].kind == "int" else float(value)
    return p.replace(**changes)


def parameter_unit(p, key: str) -> str:
    """The unit of the swept parameter (or continuation parameter) `key` of `p`, from its
    field's or system key's record ("1" if dimensionless; `T_r` that of `Tdr`)."""
    name = key if key not in ALIASES or isinstance(p, System) else ALIASES[key][0]
    try:
        unit = p.field_info(name)["unit"]
    except (ParameterError, KeyError, TypeError):
        unit = None
    return unit or DIMENSIONLESS


__all__ = ["ALIASES", "expand", "parameter_unit"]
