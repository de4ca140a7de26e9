"""The modes of spatial bodies (docs/systems.md, "Modes"): the example's spatial pair with a spur
mesh, where the axial and tilting DOFs decouple from the rest, so the frequencies have closed
forms: an axial mode sqrt(kz / m) (not lateral, no whirl, shape in m/kg^0.5) and each body's
tilts a gyroscopic pair Id w^2 -+ J W w - k = 0 (lateral, circular: forward above, backward below)."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np

import geardyn

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "helical_pair_spatial.toml"


def _spur_pair() -> dict:
    d = tomllib.loads(EXAMPLE.read_text())
    mesh = d["mesh"][0]
    mesh.update(helix_angle_deg=0.0, stiffness="constant", er=0.0)
    for key in ("hand", "k_amp"):
        mesh.pop(key)
    return d


def test_axial_and_tilting_modes_of_spatial_bodies_are_the_closed_forms_with_their_whirl():
    d = _spur_pair()
    m = geardyn.modes(geardyn.System.from_dict(d))
    f = m.frequencies_hz
    units = m.to_dict()["shape_units"]
    bearings = {b["body"]: b for b in d["bearing"]}
    w_pinion = 2 * math.pi * d["speed"]["rpm"] / 60
    for body in d["body"]:
        name, b = body["name"], bearings[body["name"]]
        assert units[f"{name}.z"] == "m/kg^0.5" and units[f"{name}.rx"] == units[f"{name}.ry"] == "rad/(kg m^2)^0.5"
        # the axial mode: sqrt(kz / m), wholly in z (measured: 3.3e-16 relative, share 1 - 2.2e-16), not lateral
        k = int(np.argmin(abs(f - math.sqrt(b["kz"] / body["mass"]) / (2 * math.pi))))
        assert abs(f[k] * 2 * math.pi / math.sqrt(b["kz"] / body["mass"]) - 1) < 1e-14, f[k]
        assert m.kinetic_shares[k, m.dofs.index(f"{name}.z")] > 1 - 1e-14
        assert m.whirl[k] == "" and m.whirl_ratios[k] == 0.0
        # the shape is mass-normalised in m/kg^0.5: 1 / sqrt(m) on z (measured 2.2e-16)
        assert abs(abs(m.shapes[m.dofs.index(f"{name}.z"), k]) * math.sqrt(body["mass"]) - 1) < 1e-14
        # the tilts: Id w^2 -+ J W w - krx = 0 (krx = kry), forward the higher root (measured 1.0e-15 relative;
        # |ratio| - 1: 2.2e-16, read off the tilts: their x, y are still)
        spin = w_pinion * d["body"][0]["teeth"] / body["teeth"]  # rad/s, the pinion is the reference
        J, Id, kr = body["J"], body["Id"], b["krx"]
        for sign, whirl in ((1, "forward"), (-1, "backward")):
            want = (sign * J * spin + math.sqrt((J * spin) ** 2 + 4 * Id * kr)) / (2 * Id) / (2 * math.pi)
            k = int(np.argmin(abs(f - want)))
            assert abs(f[k] / want - 1) < 1e-13, (name, whirl, f[k], want)
            assert m.whirl[k] == whirl and abs(abs(m.whirl_ratios[k]) - 1) < 1e-13, (name, m.whirl[k], m.whirl_ratios[k])
