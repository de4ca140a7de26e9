"""The NREL 5 MW gearbox preset with its parallel stage helical as built (examples/nrel_5mw_gearbox.toml,
docs/gearboxes.md "The helical stage as built") against the spur-equivalent planar model
(examples/nrel_5mw_spur_equivalent.toml): its static axial load against the closed form, and its modes
approaching the planar model's as 1/k when the axial and tilting supports of wheel3's and pinion3's
bearings are stiffened to k (the planar model is the limit of rigid ones: with the tilts held, the
bearings at their places add up as the planar model's one bearing)."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np

import geardyn
from geardyn.model import compiled

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _load(name: str) -> dict:
    return tomllib.loads((EXAMPLES / name).read_text())


def _beta_b(d: dict) -> float:
    mesh = d["mesh"][0]
    return math.atan(math.tan(math.radians(mesh["helix_angle_deg"])) * math.cos(math.radians(mesh["pressure_angle_deg"])))


def test_the_helical_stage_has_the_sources_base_helix_and_carries_its_axial_load():
    d = _load("nrel_5mw_gearbox.toml")
    # the base helix angle of Table V's 10 deg at the transverse reference angle atan(tan 20 / cos 10)
    alpha_t = math.atan(math.tan(math.radians(20.0)) / math.cos(math.radians(10.0)))
    want = math.atan(math.tan(math.radians(10.0)) * math.cos(alpha_t))
    assert abs(_beta_b(d) - want) < 1e-10 * want  # measured 3.6e-11 (the helix angle printed to 11 digits)
    s = geardyn.System.from_dict(d)
    x = geardyn.static_equilibrium(s)
    names = list(compiled(s).linearization()["labels"])  # the positions, first in the state
    bodies = {b["name"]: b for b in d["body"]}
    kz = {name: sum(b.get("kz", 0.0) for b in d["bearing"] if b["body"] == name) for name in ("wheel3", "pinion3")}
    # the wheel's torque: the rotor's through the two planetary stages' ratios
    torque = d["torque"][0]["mean"] / ((1 + 56 / 19) * (1 + 93 / 18))
    fa = torque / (bodies["wheel3"]["base_radius"] * math.cos(_beta_b(d))) * math.sin(_beta_b(d))
    wheel = kz["wheel3"] * x[names.index("wheel3.z")]
    pinion = kz["pinion3"] * x[names.index("pinion3.z")]
    # right-handed wheel: pushed along +z, the pinion along -z, each gear's three axial springs
    # (measured 3.6e-13 and 1.3e-12 relative: the base radii and the centre distances are printed to
    # 15 digits, the ratio here from the teeth)
    assert abs(wheel / fa - 1) < 4e-12 and abs(pinion / fa + 1) < 4e-12, (wheel, pinion, fa)


def test_the_helical_modes_approach_the_spur_equivalent_models_as_the_axial_and_tilting_supports_stiffen():
    spur = geardyn.modes(geardyn.System.from_dict(_load("nrel_5mw_spur_equivalent.toml"))).frequencies_hz
    gaps = []
    for k in (1e9, 1e10):
        d = _load("nrel_5mw_gearbox.toml")
        for b in d["bearing"]:
            if b["body"] in ("wheel3", "pinion3"):
                b.update(kz=k, krx=k, kry=k)
        f = geardyn.modes(geardyn.System.from_dict(d)).frequencies_hz
        assert len(f) == len(spur) + 6  # z, rx, ry of the two gears
        # the lowest eight elastic modes (to the wheel's bearing mode, 66 Hz) keep their order
        gaps.append(np.abs(f[1:9] / spur[1:9] - 1))
    # the planetary stages' modes do not see stage 3 (measured: 5.5e-14 at most); the others, the
    # drivetrain's torsion (3.7e-5 at 1e9 N/m per bearing), the stage-2 planets' in-phase radial
    # mode (42.4 Hz, 5.1e-5, it turns the train) and the wheel's bearing mode (66.4 Hz, 5.2e-3),
    # come ten times nearer at 1e10 N/m (ratios 9.9, 10.3, 10.6)
    moved = gaps[0] > 1e-9
    assert list(np.flatnonzero(moved)) == [0, 3, 7], gaps[0]
    assert gaps[0][~moved].max() < 1e-12 and gaps[1][~moved].max() < 1e-12, gaps
    assert gaps[0].max() < 1e-2 and gaps[1].max() < 1e-3, gaps
    assert np.all(gaps[1][moved] < gaps[0][moved] / 8), gaps[0] / gaps[1]


def test_the_wind_study_takes_the_preset_or_the_spur_equivalent_model():
    import importlib.util

    spec = importlib.util.spec_from_file_location("wind_gearbox_study", EXAMPLES / "wind_gearbox_study.py")
    study = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(study)
    helical, spur = study.gearbox("hs", 1e-6), study.gearbox("hs", 1e-6, EXAMPLES / "nrel_5mw_spur_equivalent.toml")
    assert helical.value("poincare_period") == spur.value("poincare_period")
    assert helical.value("mesh.0.er") == 1e-6 and helical.value("mesh.0.helix_angle_deg") > 10.0
    assert spur.value("mesh.0.helix_angle_deg") in (None, 0.0)
