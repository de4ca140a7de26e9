"""`geardyn modes --damped`: the damped modes and the damped Campbell diagram of a train the
undamped modes refuse (a journal bearing's cross-coupled stiffness), and the stability limit
against the Jeffcott rotor's closed form.

Independent reference: a disc of mass m on an isotropic bearing (k, c) with the cross-coupled
stiffness q = kxy = -kyx has the eigenvalues of m s^2 + c s + k -+ i q = 0; its forward whirl
is neutral (s = i w) where k = m w^2 and q = c w, so at q* = c sqrt(k / m). With q linear in
the speed (a speed table, interpolated exactly) the limit speed is q* over the slope."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

import geardyn
from geardyn.cli import main
from geardyn.analysis.damped import damped_campbell, excitation_lines

EXAMPLE = Path(__file__).parents[1] / "examples" / "journal_bearing_pair.toml"


def _jeffcott(slope: float) -> geardyn.System:
    """m = 10 kg on k = 1e6 N/m, c = 40 N s/m, kxy = -kyx = slope x rpm (N/m)."""
    table = {"rpm": [1000.0, 5000.0], "kxy": [slope * 1000.0, slope * 5000.0], "kyx": [-slope * 1000.0, -slope * 5000.0]}
    return geardyn.System(body=[{"name": "disc", "kind": "rotor", "J": 0.05, "mass": 10.0, "lateral": True}],
                          bearing=[{"body": "disc", "kx": 1e6, "ky": 1e6, "cx": 40.0, "cy": 40.0, "speed_table": table}],
                          speed={"body": "disc", "rpm": 3000.0}, gravity=False)


def test_the_stability_limit_is_the_jeffcott_rotors_closed_form():
    slope = 4.0
    expected = 40.0 * math.sqrt(1e6 / 10.0) / slope  # 3162.28 r/min
    c = damped_campbell(_jeffcott(slope), [1000.0, 2000.0, 3000.0, 4000.0, 5000.0])
    (v, f, _, up), = c.stability_limits
    # measured 2.6e-12 relative (Brent's tolerance, 1e-10 of the speed), the frequency 2.0e-15
    assert up and abs(v / expected - 1) < 1e-10, (v, expected)
    assert abs(f / (math.sqrt(1e5) / (2 * math.pi)) - 1) < 1e-13
    assert "unstable above" in c.table()


def test_the_cli_lists_the_damped_modes_draws_the_diagram_and_names_the_limit(tmp_path, capsys):
    fig, js = tmp_path / "damped.png", tmp_path / "damped.json"
    assert main(["modes", "--system", str(EXAMPLE), "--damped", "--speed", "1000:12000:12", "--campbell", str(fig),
                 "--json", str(js)]) == 0
    out = capsys.readouterr().out
    assert "stable (no mode grows)" in out and "unstable above" in out
    rec = json.loads(js.read_text())
    (lim,) = rec["damped_campbell"]["stability_limits"]
    # the example's forward whirl of the pinion turns unstable near 9357 r/min (499 Hz)
    assert 9000 < lim["speed_rpm"] < 9800 and lim["onset"] and fig.stat().st_size > 10000
    # kxy = -kyx > 0 destabilises the forward whirl (the Jeffcott rotor's rule); every crossing names its whirl
    assert lim["whirl"] == "forward" and "(forward whirl)" in out
    assert all("whirl" in c and "driven" in c for c in rec["damped_campbell"]["crossings"])
    assert len(rec["damped"]["whirl"]) == len(rec["damped"]["frequency_hz"])
    # a second run replaces both with --overwrite only
    assert main(["modes", "--system", str(EXAMPLE), "--damped", "--json", str(js)]) != 0
    assert main(["modes", "--system", str(EXAMPLE), "--damped", "--json", str(js), "--overwrite"]) == 0


@pytest.mark.parametrize("args, msg", [
    (["--shapes", "x.png"], "--shapes draws mode shapes along beam shafts; this train has none"),
    (["--speed", "0:6000:7"], "allowed speeds > 0 r/min"),
])
def test_bad_damped_options_are_refused_before_any_work(args, msg, capsys):
    assert main(["modes", "--system", str(EXAMPLE), "--damped", *args]) != 0
    assert msg in capsys.readouterr().err


def test_the_undamped_modes_point_to_the_damped_ones(capsys):
    assert main(["modes", "--system", str(EXAMPLE)]) != 0
    err = capsys.readouterr().err
    assert "kxy" in err and "geardyn modes --damped" in err


def test_the_excitation_lines_are_the_mesh_and_the_body_speeds():
    # pinion 25 teeth (the reference), wheel 62: the mesh at 25x, the wheel's side at 25/62 x
    lines = excitation_lines(geardyn.load_system(EXAMPLE))
    assert lines == [("mesh[0]", 25.0), ("1x motor, pinion", 1.0), ("1x wheel, load", 25.0 / 62.0)]
    c = damped_campbell(geardyn.load_system(EXAMPLE), [1000.0, 2000.0], lines=lines)
    # the mesh line crosses the damped frequencies near 532 and 581 Hz between 1000 and 2000 r/min
    hits = [x for x in c.crossings if x.line == "mesh[0]"]
    assert len(hits) >= 2 and all(abs(x.frequency_hz - 25.0 * x.speed_rpm / 60.0) < 1e-9 * x.frequency_hz for x in hits)
