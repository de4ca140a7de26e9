"""The independent finite-element code against the gear-train builder: ROSS 2.3.0's stepped rotor
(tests/data/ross_reference.json, made once by benchmarks/ross_reference.py: three discs, two
anisotropic damped bearings, one with cross-coupled stiffness) described as a train (a beam shaft,
bodies and bearings at its nodes) has ROSS's twelve lowest damped frequencies and damping ratios
at 3000, 6000 and 12000 r/min (the train drops the axial DOFs, which none of those twelve modes
moves; at rest the train needs a speed > 0)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import geardyn
from geardyn.analysis.damped import damped_modes

REFERENCE = json.loads((Path(__file__).resolve().parent / "data" / "ross_reference.json").read_text())


def ross_train(rpm: float) -> geardyn.System:
    r = REFERENCE["rotor"]
    mat = r["material"]
    return geardyn.System(
        shaft=[{"kind": "beam", "name": "s", "E": mat["E"], "G": mat["G"], "rho": mat["rho"],
                "elements": [{"L": L, "od": od, "id": i} for L, od, i in r["elements"]]}],
        body=[{"name": f"disc{n}", "kind": "rotor", "at": f"s.node{n}", "J": Ip, "mass": m, "Id": Id}
              for n, m, Id, Ip in r["discs"]],
        bearing=[{"at": f"s.node{b['node']}", "kx": b["kxx"], "ky": b["kyy"], "kxy": b["kxy"], "kyx": b["kyx"],
                  "cx": b["cxx"], "cy": b["cyy"]} for b in r["bearings"]],
        speed={"body": f"disc{r['discs'][0][0]}", "rpm": rpm}, gravity=False)


def test_the_ross_rotor_as_a_train_has_ross_damped_modes():
    assert REFERENCE["ross_version"] == "2.3.0"
    worst_f = worst_z = 0.0
    for run in REFERENCE["modes"]:
        if run["speed_rpm"] == 0.0:
            continue
        d = damped_modes(ross_train(run["speed_rpm"]))
        k = len(run["damped_hz"])
        worst_f = max(worst_f, float(np.max(np.abs(d.frequency_hz[:k] / run["damped_hz"] - 1))))
        worst_z = max(worst_z, float(np.max(np.abs(d.damping_ratio[:k] - np.array(run["damping_ratio"])))))
    # measured: frequencies within 2.9e-13 relative, damping ratios within 5.0e-14
    assert worst_f < 1e-12 and worst_z < 2e-13, (worst_f, worst_z)


def test_the_ross_rotors_critical_speeds_through_the_damped_campbell_diagram():
    """ROSS's six crossings of the damped frequencies with 1x (run_critical_speed) against
    geardyn.analysis.damped.damped_campbell of the same rotor as a train (the gyroscopic term scaled
    with the speed from one linearization, crossings by Brent's method)."""
    from geardyn.analysis.damped import damped_campbell

    c = damped_campbell(ross_train(3000.0), np.linspace(1000.0, 20000.0, 20))
    got = np.array([x.speed_rpm for x in c.crossings])
    want = np.array(REFERENCE["critical_speeds"]["damped_rpm"])
    assert got.size == want.size == 6
    # measured: 2.5e-11 relative at most (the 10292 r/min crossing), 1.4e-13 ... 1.7e-12 the others
    assert np.max(np.abs(got / want - 1)) < 1e-10
    assert all(x.growth_rate < 0 for x in c.crossings) and c.frequency_hz.shape == (20, 12)
