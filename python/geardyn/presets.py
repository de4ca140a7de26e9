"""Built-in parameter sets."""

from __future__ import annotations

from ._rules import closest
from .errors import ParameterError
from .params import GearParams, RattleParams, SdofParams, default_for


def zhou2015() -> GearParams:
    """Table 1 of Zhou et al. (2015) with the documented defaults, 800 r/min."""
    return GearParams()


def shen2dof() -> GearParams:
    """The 2-DOF torsional model of Eq. 8 ("Shen [36]") with the Table 1 values,
    damping always on, at 4000 r/min (Fig. 4)."""
    return default_for("torsional2")


def kahraman_singh1991() -> SdofParams:
    """The dimensionless single-DOF gear pair of Kahraman & Singh (1991)."""
    return SdofParams()


def idle_rattle() -> RattleParams:
    """Gear rattle of a loose gear at engine idle: 800 r/min with a second-order
    speed ripple of +-48 r/min (phi_a = 30 mrad), above the onset of rattle (15 mrad)."""
    return RattleParams()


PRESETS = {"zhou2015": zhou2015, "shen2dof": shen2dof, "kahraman_singh1991": kahraman_singh1991, "idle_rattle": idle_rattle}


def get(name: str):
    """A preset by name."""
    try:
        return PRESETS[name]()
    except KeyError:
        hint = closest(name, list(PRESETS))
        raise ParameterError(
            f"unknown preset '{name}'" + (f" (did you mean '{hint}'?)" if hint else "") + f"; allowed: {', '.join(PRESETS)}"
        ) from None

