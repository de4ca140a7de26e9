"""Helical planetary stages (docs/systems.md, "Helical stages"; docs/model.md, "Helical
planetary stages"): the description's keys and refusals, the planar stage as the spur stage of
its projected stiffness, the static axial forces, and the example from the command line."""

from __future__ import annotations

import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.errors import ParameterError

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
EXAMPLE = EXAMPLES / "helical_planetary_stage.toml"


def _example(spatial: bool = False) -> dict:
    """The example, planar (its axial and tilting keys left out) unless `spatial`."""
    d = tomllib.loads(EXAMPLE.read_text())
    if not spatial:
        st = d["planetary"][0]
        st.pop("spatial")
        for m in ("sun", "ring", "carrier", "planet"):
            for k in ("kz", "krx", "kry", "cz", "crx", "cry", "ktilt", "ctilt", "Id"):
                st[m].pop(k, None)
    return d


def _beta_b(beta_deg: float, alpha_deg: float) -> float:
    return math.atan(math.tan(math.radians(beta_deg)) * math.cos(math.radians(alpha_deg)))


def test_the_ring_planet_helix_follows_the_planets_base_helix():
    d = _example()
    d["planetary"][0]["ring_planet"]["pressure_angle_deg"] = 24.55
    st = geardyn.System.from_dict(d).to_dict()["planetary"][0]
    bb = _beta_b(20.0, 24.6)
    # the ring-planet angle at its own pitch cylinder gives the same base helix (1e-16 here)
    assert abs(_beta_b(st["ring_planet"]["helix_angle_deg"], 24.55) - bb) < 1e-14
    assert st["ring_planet"]["helix_angle_deg"] != 20.0
    # given: the same value passes, another is refused with the one allowed
    d["planetary"][0]["ring_planet"]["helix_angle_deg"] = st["ring_planet"]["helix_angle_deg"]
    geardyn.System.from_dict(d)
    d["planetary"][0]["ring_planet"]["helix_angle_deg"] = 20.0
    with pytest.raises(ParameterError, match=r"^invalid key 'planetary\[0\]\.ring_planet\.helix_angle_deg' = 20\.0 \(deg\): "
                                             r"allowed 19\.9\d+, the helix angle at the ring-planet pitch cylinder"):
        geardyn.System.from_dict(d)


@pytest.mark.parametrize("edit, message", [
    (lambda st: st["sun"].pop("hand"), r"^missing key 'planetary\[0\]\.sun\.hand'"),
    (lambda st: st["sun_planet"].pop("helix_angle_deg"), r"^invalid key 'planetary\[0\]\.sun\.hand' = 'right': allowed only with"),
    (lambda st: (st["sun_planet"].pop("helix_angle_deg"), st["sun"].pop("hand"), st["ring_planet"].update(helix_angle_deg=5.0)),
     r"^invalid key 'planetary\[0\]\.ring_planet\.helix_angle_deg' = 5\.0 \(deg\): allowed 0 with a spur sun-planet mesh"),
    (lambda st: st["sun"].update(hand="up"), r"planetary\[0\]\.sun\.hand"),
    (lambda st: st["sun_planet"].update(geometry={"module": 2.6e-3, "face_width": 0.02}),
     r"^invalid key 'planetary\[0\]\.sun_planet\.geometry' with planetary\[0\]\.sun_planet\.helix_angle_deg = 20\.0"),
])
def test_a_helical_stages_keys_are_checked(edit, message):
    d = _example()
    edit(d["planetary"][0])
    with pytest.raises(ParameterError, match=message):
        geardyn.System.from_dict(d)


def test_the_planar_helical_stage_is_the_spur_stage_of_its_projected_stiffness():
    d = _example()
    cb = math.cos(_beta_b(20.0, 24.6))
    f_helical = geardyn.modes(geardyn.System.from_dict(d)).frequencies_hz
    st = d["planetary"][0]
    st["sun"].pop("hand")
    st["sun_planet"].pop("helix_angle_deg")
    for m in ("sun_planet", "ring_planet"):
        st[m]["km"] *= cb ** 2
        st[m]["cm"] *= cb ** 2
    f_spur = geardyn.modes(geardyn.System.from_dict(d)).frequencies_hz
    err = np.abs(f_helical[1:] - f_spur[1:]) / f_spur[1:]
    # measured 1.1e-13 (the rigid rotation left out; the eigensolver's round-off)
    assert err.max() < 5e-13, err.max()
    # the stiffness unprojected is another stage
    st["sun_planet"]["km"] /= cb ** 2
    assert np.abs(geardyn.modes(geardyn.System.from_dict(d)).frequencies_hz[1:] - f_spur[1:]).max() > 1.0


def test_the_static_axial_forces_are_tan_beta_b_of_the_transverse_ones():
    d = _example()
    for m in ("sun_planet", "ring_planet"):  # constant stiffness: the start's force is the static one
        d["planetary"][0][m].update(stiffness="constant")
        d["planetary"][0][m].pop("k_amp")
    tr = geardyn.simulate(geardyn.System.from_dict(d), revolutions=0.002)
    ds = tr.to_xarray()
    bb = _beta_b(20.0, 24.6)
    sun = [f"planetary[0].sun_planet[{n}]" for n in range(4)]
    ring = [f"planetary[0].ring_planet[{n}]" for n in range(4)]
    for name in sun + ring:
        fa, fn = ds[f"axial_force[{name}]"].values, ds[f"mesh_force[{name}]"].values
        # the observable is -F n_z: sin(beta_b) of the normal force, tan(beta_b) of the transverse one
        # measured 0 (the same product)
        assert np.abs(np.abs(fa) - np.abs(fn) * math.sin(bb)).max() < 1e-14 * np.abs(fn).max()
    # at the start (the static point) the sun's axial forces add up to (T_s / r_s) tan(beta_b)
    # (T_s = 40 N m), a right-hand driven sun pushed along -z; on each planet the two cancel
    total = sum(ds[f"axial_force[{s}]"].values[0] for s in sun)
    want = 40.0 / 0.024 * math.tan(bb)
    # measured 5.8e-15 and 2.7e-15 of the sum
    assert abs(total + want) < 5e-14 * want, (total, want)
    for s, r in zip(sun, ring):
        assert abs(ds[f"axial_force[{s}]"].values[0] + ds[f"axial_force[{r}]"].values[0]) < 3e-14 * want


def test_a_spatial_stages_keys_are_checked():
    d = _example()
    d["planetary"][0]["sun"]["kz"] = 1e8
    with pytest.raises(ParameterError, match=r"^invalid key 'planetary\[0\]\.sun\.kz' = 100000000\.0: allowed only with "
                                             r"planetary\[0\]\.spatial = true"):
        geardyn.System.from_dict(d)
    d = _example(spatial=True)
    d["planetary"][0]["carrier_rotation"] = True
    with pytest.raises(ParameterError, match=r"^invalid key 'planetary\[0\]\.carrier_rotation' = true: allowed false with"):
        geardyn.System.from_dict(d)
    # a central member's axial support left out: the core names it
    d = _example(spatial=True)
    d["planetary"][0]["carrier"].pop("krx")
    with pytest.raises(ParameterError, match=r"'planetary\[0\]\.carrier\.krx' = 0: allowed > 0 in a spatial stage"):
        geardyn.modes(geardyn.System.from_dict(d))
    d = _example(spatial=True)
    d["planetary"][0]["planet"].pop("ktilt")
    with pytest.raises(ParameterError, match=r"'planetary\[0\]\.planet\.ktilt' = 0: allowed > 0 in a spatial stage"):
        geardyn.modes(geardyn.System.from_dict(d))


def test_a_spatial_stages_supports_carry_the_static_axial_forces():
    d = _example(spatial=True)
    for m in ("sun_planet", "ring_planet"):
        d["planetary"][0][m].update(stiffness="constant")
        d["planetary"][0][m].pop("k_amp")
    ds = geardyn.simulate(geardyn.System.from_dict(d), revolutions=0.002).to_xarray()
    bb = _beta_b(20.0, 24.6)
    want = 40.0 / 0.024 * math.tan(bb)
    st = d["planetary"][0]
    # the static start: each support's kz z balances its meshes' axial forces (the sun's
    # (T_s / r_s) tan(beta_b) along -z), the carrier carries none; the tilts are named in rad
    sun = st["sun"]["kz"] * ds["stage_sun.z"].values[0]
    ring = st["ring"]["kz"] * ds["stage_ring.z"].values[0]
    carrier = st["carrier"]["kz"] * ds["stage_carrier.z"].values[0]
    forces = sum(ds[f"axial_force[planetary[0].sun_planet[{n}]]"].values[0] for n in range(4))
    # measured: 6.2e-15, 1.1e-14, 3.1e-15, 3.2e-15 of the sun's
    assert abs(sun + want) < 3e-14 * want and abs(sun - forces) < 5e-14 * want, (sun, forces, want)
    assert abs(ring - want) < 3e-14 * want and abs(carrier) < 3e-14 * want, (ring, carrier)
    assert ds["stage_planet0.tilt_t"].attrs["units"] == "rad"


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "geardyn.cli", *args], capture_output=True, text=True, timeout=120)


def test_the_example_runs_from_the_command_line(tmp_path):
    out = _cli("modes", "--system", str(EXAMPLE))
    assert out.returncode == 0, out.stderr
    assert "planetary[0].sun_planet[0" in out.stdout  # [0] or, for the planets together, [0,1,2,3]
    nc = tmp_path / "run.nc"
    out = _cli("simulate", "--system", str(EXAMPLE), "--revolutions", "0.02", "--out", str(nc), "--quiet")
    assert out.returncode == 0, out.stderr
    assert nc.exists()
