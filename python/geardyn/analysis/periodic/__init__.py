"""Periodic orbits of the models: shooting on the period map in reduced
coordinates with Floquet multipliers (`periodic_orbit`), and pseudo-arclength
continuation of orbit branches with bifurcation detection (`continuation`;
`orbits_at` reads a branch at a parameter value, through its folds).
The method is described in docs/analysis.md, "Periodic orbits"."""

from .branch import orbits_at
from .orbit import PeriodicOrbit, periodic_orbit
from .continuation import continuation
from .store import open_continuation, save_continuation
from .switching import doubled_orbit

__all__ = ["PeriodicOrbit", "periodic_orbit", "continuation", "open_continuation", "save_continuation", "doubled_orbit",
           "orbits_at"]
