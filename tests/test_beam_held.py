"""A prescribed rotation at a beam node through a TOML system (docs/model.md "Beam shafts", "Run-up
and run-down"; the constrained solve is tested in crates/geardyn-core/src/train/held_beam_tests.rs):
the modes with the node's rotation held (a `[[torque]] law = "speed"` at the node, and
`geardyn.analysis.runup.held_modes` of a `[speed] body` there) against the fixed-free torsional
rod, a prescribed speed at a node following its law end to end, and `geardyn runup` from a node."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import xarray as xr

import geardyn
from geardyn.analysis.runup import held_modes
from geardyn.cli import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
E, NU, RHO, L = 2.1e11, 0.3, 7810.0, 0.6


def _shaft(elements: int, law: bool) -> geardyn.System:
    """A uniform free shaft (0.6 m, 40 mm, steel) on two bearings at its ends, node 0's rotation held:
    by a prescribed speed there (`law`), or as the run-up's reference (`[speed] body`, held_modes)."""
    d = {
        "speed": {"body": "hub", "rpm": 1000.0},
        "gravity": False,
        "body": [{"name": "hub", "kind": "rotor", "at": "r.node0", "J": 1e-4, "mass": 0.0}],
        "shaft": [{"kind": "beam", "name": "r", "E": E, "nu": NU, "rho": RHO,
                   "elements": [{"L": L / elements, "od": 0.04}] * elements}],
        "bearing": [{"at": "r.node0", "kx": 1e8, "ky": 1e8}, {"at": f"r.node{elements}", "kx": 1e8, "ky": 1e8}],
    }
    if law:
        d["torque"] = [{"body": "hub", "law": "speed", "ripple": 0.0}]
    return geardyn.System.from_dict(d)


def _torsion(m) -> np.ndarray:
    th = [k for k, d in enumerate(m.dofs) if d.endswith(".th")]
    torsional = np.sum(m.kinetic_shares[:, th], axis=1) > 1 - 1e-9
    return m.frequencies_hz[torsional]


def test_the_held_node_leaves_the_fixed_free_torsional_rod():
    c = math.sqrt(E / (2 * (1 + NU)) / RHO)
    exact = np.array([(2 * k - 1) * math.pi / (2 * L) * c / (2 * math.pi) for k in (1, 2)])
    errors = []
    for n in (3, 6, 12):
        m = geardyn.modes(_shaft(n, law=True))
        # the held DOF is left out of the modes; the reference's held_modes hold the same rotation
        assert "r.node0.th" not in m.dofs and len(m.dofs) == 5 * (n + 1) - 1
        f = _torsion(m)[:2]
        g = _torsion(held_modes(_shaft(n, law=False)))[:2]
        # measured 1.3e-15, 1.5e-14, 3.3e-14 (two eigensolvers' round-off)
        assert np.allclose(f, g, rtol=2e-13, atol=0), (f, g)
        errors.append(f / exact - 1)
    errors = np.array(errors)
    ratios = errors[:-1] / errors[1:]
    print("held torsion: errors", errors, "ratios", ratios)
    # the consistent element overestimates: measured 1.15e-2, 2.86e-3, 7.14e-4 (mode 1) and 0.103,
    # 2.59e-2, 6.44e-3 (mode 2); ratios 4.009, 4.003 and 3.970, 4.017 per halving: order 2 in the length
    assert np.all(errors > 0) and np.all(np.abs(ratios - 4) < 0.1), ratios
    # the leading term (k h)^2 / 24 of the discrete chain (measured within 2.1e-4 of it at 12 elements)
    k1 = math.pi / (2 * L)
    assert abs(errors[2, 0] / ((k1 * L / 12) ** 2 / 24) - 1) < 1e-3


def _example() -> dict:
    return tomllib.loads((EXAMPLES / "geared_beam_rotor.toml").read_text())


def test_a_prescribed_speed_at_a_node_holds_the_node_to_its_law():
    d = _example()
    # the drive end's journal at s1.node0 driven at its speed with a ripple of 4 rad/s at twice the
    # shaft speed; the wheel's load taken by the drive's reaction
    t0 = next(t for t in d["torque"] if t["body"] == "drive_end")
    phase = 0.3
    d["torque"] = [t for t in d["torque"] if t is not t0] + [
        {"body": "drive_end", "law": "speed", "ripple": 4.0, "order": 2.0, "phase": phase}]
    s = geardyn.System.from_dict(d)
    w = 2 * 2 * math.pi * d["speed"]["rpm"] / 60
    ds = geardyn.simulate(s, revolutions=0.5).to_xarray()
    t = ds["time"].values
    th = ds["s1.node0.th"].values
    want = th[0] + 4.0 / w * (math.cos(phase) - np.cos(w * t + phase))
    err = np.max(np.abs(th - want)) / (4.0 / w)
    print("prescribed node angle: largest difference", err, "of the ripple's angle")
    # measured 4.9e-15 (the held DOF is integrated from its exact acceleration)
    assert err < 1e-12, err
    # the train moves: the pinion's node on the same shaft twists against the held one
    assert np.ptp(ds["s1.node2.th"].values - th) > 1e-7


def test_a_run_up_from_a_node_through_the_cli(tmp_path):
    # examples/geared_beam_rotor.toml's reference, the pinion, sits at s1.node2
    assert _example()["speed"]["body"] == "pinion"
    out = tmp_path / "r.nc"
    rc = main(["runup", "--system", str(EXAMPLES / "geared_beam_rotor.toml"), "--rpm", "2000:3000",
               "--duration", "0.004", "--out", str(out), "--quiet"])
    assert rc == 0
    ds = xr.open_dataset(out)
    # the reference's rotation is held on its deviation; its neighbours on the shaft are not
    th = ds["s1.node2.th"].values
    assert np.all(th == th[0]) and np.ptp(ds["s1.node1.th"].values) > 0
    assert float(ds["reference_speed_rpm"][-1]) == 3000.0
