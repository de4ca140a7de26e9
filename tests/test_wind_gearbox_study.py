"""The NREL 5 MW gearbox in time integration (examples/wind_gearbox_study.py, docs/gearboxes.md):
the static mesh forces at rated torque against the torque balance of each stage in closed form;
the force fluctuation linear in the transmission error while every mesh stays in contact; the
study script end to end at a tiny size (its figures and store written)."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

import geardyn

SCRIPT = Path(__file__).resolve().parents[1] / "examples" / "wind_gearbox_study.py"



def _cos_beta_b(mesh: dict) -> float:
    """cos of a mesh's base helix angle, tan(beta_b) = tan(beta) cos(alpha_t) (1 for a spur mesh)."""
    beta, alpha = math.radians(mesh.get("helix_angle_deg") or 0.0), math.radians(mesh["pressure_angle_deg"])
    return math.cos(math.atan(math.tan(beta) * math.cos(alpha)))

def _study():
    spec = importlib.util.spec_from_file_location("wind_gearbox_study", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_static_mesh_forces_follow_the_torque_balance():
    """Rated rotor torque T: the stage-1 sun takes T / (1 + 56/19), shared by 3 planets on the
    sun's base radius; the ring the rest, T (1 - 19/75), on the ring's; stage 2 alike with the
    stage-1 sun's torque; the high-speed mesh carries the stage-2 sun's torque on the wheel."""
    W = _study()
    s = geardyn.presets.nrel_5mw_gearbox()
    f = W.mesh_forces_at_rest(W.gearbox("hs"))
    d = s.to_dict()
    t = d["torque"][0]["mean"]
    st1, st2 = d["planetary"]
    t_sun1 = t / (1 + 56 / 19)
    t_sun2 = t_sun1 / (1 + 93 / 18)
    want = {
        "mesh_force[planetary[0].sun_planet[0]]": t_sun1 / (3 * st1["sun"]["base_radius"]),
        "mesh_force[planetary[0].ring_planet[0]]": (t - t_sun1) / (3 * st1["ring"]["base_radius"]),
        "mesh_force[planetary[1].sun_planet[0]]": t_sun2 / (3 * st2["sun"]["base_radius"]),
        "mesh_force[planetary[1].ring_planet[0]]": (t_sun1 - t_sun2) / (3 * st2["ring"]["base_radius"]),
        # wheel3: the helical mesh's force along its normal line, the transverse one over cos(beta_b)
        "mesh_force[0]": t_sun2 / (d["body"][2]["base_radius"] * _cos_beta_b(d["mesh"][0])),
    }
    assert d["body"][2]["name"] == "wheel3"
    for name, value in want.items():
        # measured: 1.3e-12 relative at most (a stage's meshes load at delta < 0: negative forces)
        assert abs(f[name]) == pytest.approx(value, rel=1e-11), name
    assert all(f[n] < 0 for n in f if n.startswith("mesh_force[planetary"))


def test_force_fluctuation_is_linear_in_the_transmission_error_while_in_contact():
    """e_r of 20 and 40 um on the high-speed mesh (static deflection 20 um, backlash 200 um):
    every mesh stays in contact, so the steady response is linear: twice the e_r, twice the
    peak-to-peak force of every mesh."""
    W = _study()
    s = W.gearbox("hs")
    coords = list(W.mesh_forces_at_rest(s))
    ds = geardyn.sweep(s, "mesh.0.er", [2e-5, 4e-5], transient_revolutions=0.3, samples=8, coords=coords,
                       spectrum=False, workers=1, progress=False)
    assert list(ds["error"].values) == ["", ""] and list(ds["contact_losses"].values) == [0, 0]
    span = ds["maximum"].values - ds["minimum"].values
    hs = coords.index("mesh_force[0]")
    ratio = span[1] / span[0]
    # measured: the high-speed mesh 1.3e-5 off 2, every mesh within 1.9e-5 (the remaining
    # transient of the slow drivetrain mode is part of the span)
    assert ratio[hs] == pytest.approx(2.0, rel=1e-4)
    assert np.allclose(ratio, 2.0, rtol=1e-4), ratio


def test_the_study_script_runs_at_a_tiny_size(tmp_path, capsys):
    W = _study()
    out = tmp_path / "study"
    assert W.main(["--out", str(out), "--points", "3", "--samples", "4", "--transient", "0.05",
                   "--run-revolutions", "0.01", "--workers", "1"]) == 0
    for name in ("mesh_forces.png", "bifurcation.png", "dynamic_factor.png"):
        assert (out / name).read_bytes().startswith(b"\x89PNG")
    assert geardyn.verify(out / "sweep.zarr").ok
    text = capsys.readouterr().out
    assert "sweep: 3 points of mesh.0.er" in text and math.isfinite(float(text.split("total ")[1].split(" s")[0]))
    assert "\nclasses: " in text  # the classes of the points, with the settling ones
    assert W.main(["--out", str(out)]) == 2  # an existing folder without --overwrite
