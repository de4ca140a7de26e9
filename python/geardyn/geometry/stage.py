"""The gear geometry of a planetary stage's meshes (`[planetary.sun_planet.geometry]`,
`[planetary.ring_planet.geometry]`, docs/systems.md): the geometry keys of one pair, the
tooth counts from the stage, and the torque of the whole stage turned into the torque on
gear 1 of one mesh.

The sun-planet mesh is the external pair sun (gear 1) - planet (gear 2); the ring-planet mesh
is the internal pair planet (gear 1, inside) - ring (gear 2, internal), `internal = true`.
A stage geometry's `torque` is the torque the stage's sun (ring) carries, shared equally by
the N planets: each mesh carries the line force F = torque / (N r_b,sun) (F = torque /
(N r_b,ring)), so the torque on gear 1 of one mesh is torque / N on the sun and
(torque / N) z_p / z_r on the planet of the ring-planet pair.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from .. import _rules as R
from ..errors import ParameterError

#: The stage meshes, their gears (gear 1, gear 2) and whether the pair is internal.
PAIRS = {"sun_planet": (("sun", "planet"), False), "ring_planet": (("planet", "ring"), True)}


def stage_pair(stage: Mapping[str, Any], kind: str, where: str = "") -> tuple[dict[str, Any], tuple[int, int]]:
    """The geometry mapping of one mesh of a canonical stage (`kind` 'sun_planet' or
    'ring_planet'): its keys with `internal` set and `torque` the torque on gear 1 of one
    mesh, and the tooth counts (z1, z2). `where` prefixes key names in errors."""
    geo = dict(stage[kind]["geometry"])
    (g1, g2), internal = PAIRS[kind]
    teeth = (stage[g1]["teeth"], stage[g2]["teeth"])
    given = geo.get("internal", internal)
    if given is not internal:
        shown = str(given).lower() if isinstance(given, bool) else R.show(given)
        raise ParameterError(f"invalid key '{where}internal' = {shown}: allowed {str(internal).lower()} (the "
                             f"{kind.replace('_', '-')} mesh is {'an internal' if internal else 'an external'} pair; "
                             "or leave it out)")
    geo["internal"] = internal
    helix = geo.get("helix_angle_deg", 0.0)
    if helix not in (0, 0.0):
        raise ParameterError(f"invalid key '{where}helix_angle_deg' = {R.show(helix)}: allowed 0 on a planetary stage "
                             "(its meshes are spur pairs; a helical pair is a [[mesh]] with [mesh.geometry])")
    torque = geo.get("torque")
    if torque is not None:
        if isinstance(torque, bool) or not isinstance(torque, (int, float)) or not (math.isfinite(torque) and torque > 0):
            raise ParameterError(f"invalid key '{where}torque' = {R.show(torque)} (N m): allowed a finite number > 0 "
                                 f"(the torque of the stage's {'ring' if internal else 'sun'}, shared by the planets)")
        share = torque / stage["planets"]
        geo["torque"] = share * teeth[0] / teeth[1] if internal else share
    return geo, teeth
