"""The NREL 5 MW gearbox with its parallel stage helical as built (examples/nrel_5mw_helical_stage.toml,
docs/gearboxes.md "The helical stage as built") against the spur-equivalent preset: its static axial
load against the closed form, and its modes approaching the preset's as 1/k when the added axial and
tilting supports of wheel3 and pinion3 are stiffened to k (the preset is the limit of rigid ones)."""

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
    d = _load("nrel_5mw_helical_stage.toml")
    # the base helix angle of Table V's 10 deg at the transverse reference angle atan(tan 20 / cos 10)
    alpha_t = math.atan(math.tan(math.radians(20.0)) / math.cos(math.radians(10.0)))
    want = math.atan(math.tan(math.radians(10.0)) * math.cos(alpha_t))
    assert abs(_beta_b(d) - want) < 1e-10 * want  # measured 3.6e-11 (the helix angle printed to 11 digits)
    s = geardyn.System.from_dict(d)
    x = geardyn.static_equilibrium(s)
    names = list(compiled(s).linearization()["labels"])  # the positions, first in the state
    bodies = {b["name"]: b for b in d["body"]}
    bearing = {b["body"]: b for b in d["bearing"]}
    # the wheel's torque: the rotor's through the two planetary stages' ratios
    torque = d["torque"][0]["mean"] / ((1 + 56 / 19) * (1 + 93 / 18))
    fa = torque / (bodies["wheel3"]["base_radius"] * math.cos(_beta_b(d))) * math.sin(_beta_b(d))
    wheel = bearing["wheel3"]["kz"] * x[names.index("wheel3.z")]
    pinion = bearing["pinion3"]["kz"] * x[names.index("pinion3.z")]
    # right-handed wheel: pushed along +z, the pinion along -z (measured 9.3e-13 and 8.0e-13 relative:
    # the base radii and the centre distances are printed to 15 digits, the ratio here from the teeth)
    assert abs(wheel / fa - 1) < 3e-12 and abs(pinion / fa + 1) < 3e-12, (wheel, pinion, fa)


def test_the_helical_modes_approach_the_spur_equivalent_presets_as_the_axial_and_tilting_supports_stiffen():
    spur = geardyn.modes(geardyn.System.from_dict(_load("nrel_5mw_gearbox.toml"))).frequencies_hz
    gaps = []
    for k in (1e9, 1e10):
        d = _load("nrel_5mw_helical_stage.toml")
        for b in d["bearing"]:
            if b["body"] in ("wheel3", "pinion3"):
                b.update(kz=k, krx=k, kry=k)
        f = geardyn.modes(geardyn.System.from_dict(d)).frequencies_hz
        assert len(f) == len(spur) + 6  # z, rx, ry of the two gears
        # the lowest eight elastic modes (to the wheel's bearing mode, 66 Hz) keep their order
        gaps.append(np.abs(f[1:9] / spur[1:9] - 1))
    # the planetary stages' modes do not see stage 3 (measured: 1.5e-13 at most); the others, the
    # drivetrain's torsion (9.0e-5 at 1e9 N/m), the stage-2 planets' in-phase radial mode (42.4 Hz,
    # 1.4e-4, it turns the train) and the wheel's bearing
    # mode (66.4 Hz, 1.8e-2), come ten times nearer at 1e10 N/m (ratios 10.0, 11.6, 15.6)
    moved = gaps[0] > 1e-9
    assert list(np.flatnonzero(moved)) == [0, 3, 7], gaps[0]
    assert gaps[0][~moved].max() < 1e-12 and gaps[1][~moved].max() < 1e-12, gaps
    assert gaps[0].max() < 3e-2 and gaps[1].max() < 2e-3, gaps
    assert np.all(gaps[1][moved] < gaps[0][moved] / 8), gaps[0] / gaps[1]


def test_the_wind_study_takes_the_helical_stage_for_the_preset():
    import importlib.util

    spec = importlib.util.spec_from_file_location("wind_gearbox_study", EXAMPLES / "wind_gearbox_study.py")
    study = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(study)
    spur, helical = study.gearbox("hs", 1e-6), study.gearbox("hs", 1e-6, EXAMPLES / "nrel_5mw_helical_stage.toml")
    assert helical.value("poincare_period") == spur.value("poincare_period")
    assert helical.value("mesh.0.er") == 1e-6 and helical.value("mesh.0.helix_angle_deg") > 10.0
    assert spur.value("mesh.0.helix_angle_deg") in (None, 0.0)
