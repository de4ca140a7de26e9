"""The static mesh force of a train (the denominator of the dynamic factor K_v) against the
torque balance of its gears: a pinion driven by T on a shaft carries T / r_b at its mesh,
whatever the gears' eccentricities (an eccentric gear's offset must not enter the static
deflection: it read 4711.7 N instead of 2659.6 N on the beam example before)."""

from __future__ import annotations

import math

import pytest

import geardyn
from geardyn.analysis.response import static_mesh_forces


def test_the_beam_examples_static_mesh_force_is_the_drive_torque_over_the_base_radius():
    s = geardyn.load_system("examples/geared_beam_rotor.toml")
    d = s.to_dict()
    rb = next(b["base_radius"] for b in d["body"] if b["name"] == "pinion")
    drive = next(t["mean"] for t in d["torque"] if t["body"] == "drive_end")
    assert any(b["rho"] for b in d["body"])  # an eccentric pinion
    # measured 2.2e-15 relative (the static solve's round-off)
    assert math.isclose(static_mesh_forces(s)[0], drive / rb, rel_tol=1e-12)


@pytest.mark.parametrize("rho", [(0.0, 0.0), (3e-5, 0.0), (1e-5, 4e-5)])
def test_a_lumped_pairs_static_mesh_force_does_not_depend_on_its_eccentricities(rho):
    s = geardyn.load_system("examples/zhou2015.toml")
    names = [b["name"] for b in s.to_dict()["body"] if b["kind"] == "gear"]
    e = s.replace({f"body.{n}.rho": r for n, r in zip(names, rho)})
    assert static_mesh_forces(e)[0] == static_mesh_forces(s.replace({f"body.{n}.rho": 0.0 for n in names}))[0]
