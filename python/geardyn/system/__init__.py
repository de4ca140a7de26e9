"""Gear trains described in TOML or Python (docs/systems.md).

`load_system(path)` reads a TOML file, `System(...)` / `System.from_dict(d)` builds
one in Python; the result goes wherever a parameter set goes (`simulate`,
`analyze`, `sweep`, `static_equilibrium`). The key records are in `fields`.
"""

from __future__ import annotations

from .describe import describe_keys
from .load import load_system
from .system import System

__all__ = ["System", "load_system", "describe_keys"]
