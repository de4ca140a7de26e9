"""Whirl directions of a train's gyroscopic modes, the Campbell diagram's critical speeds and
the mode-shape figure along beam shafts: against geardyn.rotor's whirl analysis of the same
rotor, the gyroscopic stiffening of an overhung disc (forward rises, backward falls with
speed), the Jeffcott rotor's closed-form critical speed and the pinned-pinned beam's
sine shape."""

from __future__ import annotations

import math

import numpy as np
import pytest

import geardyn
from geardyn import rotor
from geardyn.errors import ParameterError
from geardyn.plot.mode_shapes import beam_positions, mode_shape_axes

STEEL = {"E": 2.1e11, "nu": 0.3, "rho": 7810.0}
ELEMENTS = [{"L": 0.08, "od": 0.04}, {"L": 0.1, "od": 0.05, "id": 0.02}, {"L": 0.1, "od": 0.05, "id": 0.02},
            {"L": 0.08, "od": 0.04}]


def _disc_rotor(rpm: float, disc_node: int = 2, kx: float = 5e7, ky: float = 5e7) -> geardyn.System:
    """One beam shaft, a disc at `disc_node`, journals at nodes 0 and 4 on bearings (no mesh)."""
    bodies = [{"name": "disc", "kind": "rotor", "at": f"s.node{disc_node}", "J": 0.02, "mass": 6.0, "Id": 0.012},
              {"name": "j0", "kind": "rotor", "at": "s.node0", "J": 1e-5, "mass": 0.2}]
    bearings = [{"body": "j0", "kx": kx, "ky": ky}]
    if disc_node != 4:
        bodies.append({"name": "j4", "kind": "rotor", "at": "s.node4", "J": 1e-5, "mass": 0.2})
        bearings.append({"body": "j4", "kx": kx, "ky": ky})
    else:  # an overhung disc: the second journal at node 3
        bodies.append({"name": "j3", "kind": "rotor", "at": "s.node3", "J": 1e-5, "mass": 0.2})
        bearings.append({"body": "j3", "kx": kx, "ky": ky})
    return geardyn.System(shaft=[{"kind": "beam", "name": "s", **STEEL, "elements": ELEMENTS}], body=bodies,
                          bearing=bearings, speed={"body": "disc", "rpm": rpm})


def test_the_trains_whirl_directions_are_geardyn_rotors():
    """The same rotor through the train and through geardyn.rotor: each lateral mode's whirl
    direction and ratio equal (anisotropic bearings: elliptic orbits, ratios strictly between
    -1 and 1)."""
    s = _disc_rotor(6000.0, kx=5e7, ky=8e7)
    m = geardyn.modes(s)
    shaft = rotor.BeamShaft(
        material=rotor.Material(**STEEL), elements=[rotor.Element(**e) for e in ELEMENTS],
        discs=[rotor.Disc(2, 6.0, 0.02, 0.012), rotor.Disc(0, 0.2, 1e-5, 0.5e-5), rotor.Disc(4, 0.2, 1e-5, 0.5e-5)],
        bearings=[rotor.Bearing(0, kxx=5e7, kyy=8e7), rotor.Bearing(4, kxx=5e7, kyy=8e7)])
    w = shaft.whirl_modes(6000.0)
    lateral = [i for i in range(len(w)) if w.kind[i] == "lateral" and w.frequency_hz[i] < 3e4]
    assert len(lateral) >= 6
    worst = 0.0
    for i in lateral:
        j = int(np.argmin(np.abs(m.frequencies_hz - w.frequency_hz[i])))
        assert abs(m.frequencies_hz[j] / w.frequency_hz[i] - 1) < 1e-10
        assert m.whirl[j] == w.whirl[i]
        # the same orbit at the same node
        worst = max(worst, abs(m.whirl_ratios[j] - w.whirl_ratio[i]))
    assert worst < 1e-11  # measured 8.5e-13
    assert {"forward", "backward"} <= set(m.whirl[[int(np.argmin(np.abs(m.frequencies_hz - w.frequency_hz[i])))
                                                   for i in lateral]])
    assert m.whirl[0] == "" and all(m.whirl[i] == "" for i in range(len(m)) if m.frequencies_hz[i] == 0)
    record = m.to_dict()
    assert record["whirl"] == [str(v) for v in m.whirl] and len(record["whirl_ratios"]) == len(m)


def test_an_overhung_discs_forward_whirl_rises_and_backward_falls_with_speed():
    """The gyroscopic stiffening of an overhung disc (independent of the labels' rule): the mode
    the train calls forward rises with speed, the backward one falls, and without spin both are
    one frequency (planar orbits)."""
    c = geardyn.campbell(geardyn.modes(_disc_rotor(3000.0, disc_node=4)), np.linspace(0.0, 30000.0, 7))
    w = c.whirl
    assert set(w[0][w[0] != ""]) == {"planar"}
    low = [k for k in range(c.curves_hz.shape[1]) if 0 < c.curves_hz[-1, k] < 2000.0]
    fwd = [k for k in low if w[-1, k] == "forward"]
    bwd = [k for k in low if w[-1, k] == "backward"]
    assert fwd and bwd
    for k in fwd:
        assert np.all(np.diff(c.curves_hz[1:, k]) > 0)
    for k in bwd:
        assert np.all(np.diff(c.curves_hz[1:, k]) < 0)


def test_the_critical_speed_of_a_jeffcott_rotor_is_its_closed_form():
    """A lumped disc on an isotropic bearing (no gyroscopic term, no mesh): its lateral
    frequency sqrt(k/m) / 2 pi meets the 1x line at 60 f r/min; the crossing is a critical speed
    (planar whirl: the symmetric problem), the 2x one is not."""
    k, mass = 4e6, 5.0
    s = geardyn.System(body=[{"name": "disc", "kind": "rotor", "J": 0.05, "mass": mass, "lateral": True}],
                       bearing=[{"body": "disc", "kx": k, "ky": k}], speed={"body": "disc", "rpm": 1000.0})
    c = geardyn.campbell(s, np.linspace(0.0, 12000.0, 5))
    f = math.sqrt(k / mass) / (2 * math.pi)
    crit = c.critical_speeds
    assert len(crit) == 1 and crit[0].excitation.startswith("1x ")
    assert math.isclose(crit[0].speed_rpm, 60.0 * f, rel_tol=1e-12)
    assert any(r.excitation.startswith("2x ") for r in c.resonances)
    assert c.to_dict()["critical_speeds"][0]["speed_rpm"] == crit[0].speed_rpm


def test_a_backward_crossing_of_the_1x_line_is_no_critical_speed():
    c = geardyn.campbell(geardyn.modes(_disc_rotor(3000.0, disc_node=4)), np.linspace(100.0, 60000.0, 13))
    ones = [r for r in c.resonances if r.excitation.startswith("1x ")]
    assert any(r.whirl == "backward" for r in ones) and any(r.whirl == "forward" for r in ones)
    assert all(r.whirl != "backward" for r in c.critical_speeds)
    assert {r.speed_rpm for r in c.critical_speeds} == {r.speed_rpm for r in ones if r.whirl != "backward"}


def test_the_first_bending_shape_of_a_pinned_shaft_is_a_sine():
    """A uniform shaft of 10 slender elements on very stiff end bearings (pinned ends), without
    shear and rotary inertia: its first lateral mode drawn along the shaft is sin(pi z / L) to
    the Euler-Bernoulli discretisation error (measured 7.6e-7 at the nodes)."""
    n, L = 10, 1.0
    shaft = {"kind": "beam", "name": "s", **STEEL, "shear": False, "rotary_inertia": False, "gyroscopic": False,
             "elements": [{"L": L / n, "od": 0.02}] * n}
    s = geardyn.System(shaft=[shaft],
                       body=[{"name": "a", "kind": "rotor", "at": "s.node0", "J": 1e-6, "mass": 1e-4},
                             {"name": "b", "kind": "rotor", "at": f"s.node{n}", "J": 1e-6, "mass": 1e-4}],
                       bearing=[{"body": "a", "kx": 1e11, "ky": 1e11}, {"body": "b", "kx": 1e11, "ky": 1e11}],
                       speed={"body": "a", "rpm": 0.1})
    m = geardyn.modes(s)
    first = next(i for i in range(len(m)) if not m.rigid[i] and m.whirl[i] != "")  # the lowest lateral mode
    fig = mode_shape_axes(m, s, [first])
    z = beam_positions(s)["s"]
    sine = np.sin(math.pi * z / L)
    drawn = [ln for ln in fig.axes[0].get_lines() if len(ln.get_xdata()) == n + 1]
    best = min(np.max(np.abs(np.abs(np.asarray(ln.get_ydata())) - sine)) for ln in drawn)
    assert best < 2e-6
    assert "axial position" in fig.axes[0].get_xlabel() and "(m)" in fig.axes[0].get_xlabel()
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_mode_shapes_are_refused_without_a_beam_shaft_and_for_a_rigid_mode():
    lumped = geardyn.load_system("examples/zhou2015.toml")
    with pytest.raises(ParameterError, match="needs a beam shaft"):
        mode_shape_axes(geardyn.modes(lumped), lumped)
    s = _disc_rotor(3000.0)
    with pytest.raises(ParameterError, match="rigid-body mode"):
        mode_shape_axes(geardyn.modes(s), s, [0])
    with pytest.raises(ParameterError, match="from 0 to"):
        mode_shape_axes(geardyn.modes(s), s, [10 ** 6])


def test_the_modes_command_draws_shapes_and_refuses_bad_options(tmp_path, monkeypatch, capsys):
    from geardyn.cli import main

    monkeypatch.chdir(tmp_path)
    example = str(__import__("pathlib").Path(__file__).parent.parent / "examples" / "geared_beam_rotor.toml")
    assert main(["modes", "--system", example, "--shapes", "s.png", "--shape-modes", "1,2"]) == 0
    assert (tmp_path / "s.png").read_bytes().startswith(b"\x89PNG")
    out = capsys.readouterr().out
    assert "whirl (ratio)" in out and "forward (" in out and "backward (" in out
    assert main(["modes", "--system", example, "--shapes", "s.png"]) == 2  # exists: not replaced
    assert main(["modes", "--system", example, "--shape-modes", "1"]) == 2
    assert main(["modes", "--system", example, "--shapes", "t.png", "--shape-modes", "1,a"]) == 2
    assert main(["modes", "--system", example, "--shapes", "t.png", "--json", "t.png"]) == 2
    assert "same file" in capsys.readouterr().err and not (tmp_path / "t.png").exists()


def test_a_counter_rotating_shaft_is_its_mirror_image_for_isotropic_supports():
    """docs/model.md, "Sense of rotation": the model turns every shaft the positive way; the
    output shaft of an external pair really turns the other way. With supports symmetric about
    the line of action the two are mirror images: flipping that shaft's gyroscopic sign changes
    no frequency (measured 4.6e-14 at 3000 r/min, 3.6e-14 at 30000 r/min)."""
    from geardyn.model import compiled
    from geardyn.analysis.modes import Modes

    s = geardyn.load_system("examples/geared_beam_rotor.toml")
    lin = compiled(s).linearization()
    labels = list(lin["labels"])
    n = len(labels)
    M, K, G = (np.asarray(lin[k]).reshape(n, n) for k in ("M", "K", "gyroscopic"))
    flip = np.array([-1.0 if d.startswith("s2.") else 1.0 for d in labels])
    assert np.any(G[flip < 0]) and not np.any(G[np.ix_(flip < 0, flip > 0)])  # its own block only
    for x in (1.0, 10.0):
        a = Modes.from_matrices(M, K, labels, gyroscopic=x * G, reference_rpm=3000.0 * x).frequencies_hz
        b = Modes.from_matrices(M, K, labels, gyroscopic=x * G * flip[:, None],
                                reference_rpm=3000.0 * x).frequencies_hz
        assert np.max(np.abs(a - b) / np.where(a > 0, a, 1.0)) < 3e-13


def test_the_critical_speeds_are_the_peaks_of_the_unbalance_response():
    """Two methods: the Campbell diagram's 1x crossings (undamped gyroscopic modes) and the peaks
    of the steady unbalance response (the damped linear train driven by the pinion's
    eccentricity) on the geared beam example. The mesh makes the orbits elliptic, so modes
    labelled backward (ratios -0.04, -0.17) are driven and count as critical speeds. Measured
    agreement 9.2e-5, 2.0e-4, 5.7e-5, 3.8e-5 (the damping moves the peaks up)."""
    from geardyn.analysis.unbalance import unbalance_response

    s = geardyn.load_system("examples/geared_beam_rotor.toml")
    c = geardyn.campbell(geardyn.modes(s), np.linspace(30000.0, 60000.0, 7), orders=(1,), fmax=1000.0)
    crit = [r for r in c.critical_speeds if r.excitation.startswith("1x s1")]
    assert len(crit) == 4 and any(r.whirl == "backward" for r in crit)
    peaks = np.asarray(unbalance_response(s, np.linspace(30000.0, 60000.0, 151)).peaks_rpm, dtype=float)
    for r in crit:
        assert np.min(np.abs(peaks / r.speed_rpm - 1.0)) < 4e-4
