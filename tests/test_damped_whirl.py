"""Whirl directions and shapes of the damped modes (`geardyn.analysis.damped.damped_modes`), for
trains the undamped modes refuse (a cross-coupled bearing, kxy != kyx).

Independent references:
- the Jeffcott rotor (a lumped disc m on an isotropic bearing k, c with kxy = -kyx = q): with
  z = x + i y its equations are m z'' + c z' + (k - i q) z = 0 and, for w = x - i y,
  m w'' + c w' + (k + i q) w = 0, so the modes are exact circles: the roots (Im > 0) of
  m s^2 + c s + k - i q with Y = -i X (forward, from +x towards +y) and those of
  m s^2 + c s + k + i q with Y = +i X (backward); the forward one grows for q > c sqrt(k / m);
- without damping and cross-coupling the damped route solves the undamped gyroscopic problem:
  its whirl labels and ratios are `geardyn.modes`';
- geardyn.rotor's finite-element rotor (its own assembly and eigensolver) for a beam shaft on
  cross-coupled bearings; ROSS 2.3.0's whirl labels (Forward, Backward, Mixed where the sense
  differs along the shaft; tests/data/ross_reference.json) of its stepped rotor.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn import rotor
from geardyn.analysis import damped
from geardyn.analysis.damped import DampedModes, damped_campbell, damped_modes
from geardyn.cli import main

from test_node_bearings import _rotor as _cross_coupled_rotor, _train as _cross_coupled_train
from test_ross_train import REFERENCE, ross_train

M_DISC, K_BRG = 10.0, 1e6


def _jeffcott(q: float, c: float = 40.0, speed_table: bool = False) -> geardyn.System:
    """A lumped disc (m = 10 kg, lateral) on one isotropic bearing k = 1e6 N/m, damping c, the
    cross-coupled stiffness kxy = -kyx = q (N/m; with `speed_table` q x rpm / 3000 over speed)."""
    brg = {"body": "disc", "kx": K_BRG, "ky": K_BRG, "cx": c, "cy": c}
    if speed_table:
        brg["speed_table"] = {"rpm": [1000.0, 5000.0], "kxy": [q / 3.0, 5 * q / 3.0], "kyx": [-q / 3.0, -5 * q / 3.0]}
    else:
        brg.update(kxy=q, kyx=-q)
    return geardyn.System(body=[{"name": "disc", "kind": "rotor", "J": 0.05, "mass": M_DISC, "lateral": True}],
                          bearing=[brg], speed={"body": "disc", "rpm": 3000.0}, gravity=False)


@pytest.mark.parametrize("ratio", [0.3, 1.01, 3.0])
def test_the_jeffcott_rotors_modes_are_its_closed_form_circles(ratio):
    c = 40.0
    q = ratio * c * math.sqrt(K_BRG / M_DISC)
    d = damped_modes(_jeffcott(q, c))
    fwd = next(r for r in np.roots([M_DISC, c, K_BRG - 1j * q]) if r.imag > 0)
    bwd = next(r for r in np.roots([M_DISC, c, K_BRG + 1j * q]) if r.imag > 0)
    assert len(d) == 2
    by = {str(w): i for i, w in enumerate(d.whirl)}
    assert set(by) == {"forward", "backward"}
    i, j = by["forward"], by["backward"]
    # measured 3.5e-16 .. 1.5e-15 relative (a 4 x 4 eigenproblem)
    assert abs(d.eigenvalues[i] / fwd - 1) < 1e-14 and abs(d.eigenvalues[j] / bwd - 1) < 1e-14
    x, y = d.dofs.index("disc.x"), d.dofs.index("disc.y")
    X, Y = d.shapes[[x, y]].T[[i, j]].T
    # circles: Y = -i X forward, +i X backward; measured 2.5e-14 .. 7.4e-14 of |X| (the eigenvectors
    # of two close eigenvalues), the whirl ratios +-1 within 1.1e-16 (second order in that error)
    assert abs(Y[0] + 1j * X[0]) < 3e-13 * abs(X[0]) and abs(Y[1] - 1j * X[1]) < 3e-13 * abs(X[1])
    assert abs(d.whirl_ratios[i] - 1) < 1e-15 and abs(d.whirl_ratios[j] + 1) < 1e-15
    # mass-normalised (|X|^2 + |Y|^2 = 1 / m for a circle of the disc alone), the phase fixed: the
    # first DOF of the largest kinetic share (x) real and positive
    for k in (i, j):
        phi = d.shapes[:, k]
        assert abs(M_DISC * (abs(phi[x]) ** 2 + abs(phi[y]) ** 2) - 1) < 1e-14  # measured 2.2e-16
        assert abs(phi[x].imag) < 1e-17 * abs(phi[x]) and phi[x].real > 0  # measured 7.8e-19
    assert abs(np.sum(d.kinetic_shares[i]) - 1) < 1e-14
    # the forward whirl is the one q destabilises: it grows above q = c w
    assert (d.growth_rate[i] > 0) == (ratio > 1) and d.growth_rate[j] < 0
    assert d.stable == (ratio < 1) and not any(d.mixed)
    assert list(d.to_dict()["whirl"]) == list(d.whirl)


def test_the_shapes_are_mass_normalised():
    s = _cross_coupled_train(6000.0)
    d = damped_modes(s)
    from geardyn.model import compiled

    M = np.asarray(compiled(s).linearization()["M"])
    gram = np.conj(d.shapes.T) @ M @ d.shapes
    # measured 8.9e-16 from 1 on the diagonal, the kinetic shares' sums 8.9e-16, the strain-energy shares' 2.2e-16
    assert np.max(np.abs(np.diag(gram) - 1)) < 1e-14
    assert np.max(np.abs(np.sum(d.kinetic_shares, axis=1) - 1)) < 1e-14
    assert np.max(np.abs(np.sum(d.energy_shares, axis=1) - 1)) < 1e-14


def test_without_damping_and_cross_coupling_the_whirl_is_the_undamped_modes():
    """A beam rotor with gyroscopics (a disc at mid-span, anisotropic bearings: elliptic orbits)
    and no damping: the damped route's whirl labels and ratios are geardyn.modes'."""
    from test_whirl_and_shapes import _disc_rotor

    s = _disc_rotor(6000.0, kx=5e7, ky=8e7)
    m, d = geardyn.modes(s), damped_modes(s)
    elastic = np.flatnonzero(~m.rigid)
    # neutral modes: growth rates of round-off, measured 8.7e-17 of the largest |lambda| (NEUTRAL_RTOL 1e-12)
    assert len(d) == elastic.size and d.stable
    # measured 1.0e-14 relative in the frequencies, 5.9e-13 in the whirl ratios
    assert np.max(np.abs(d.frequency_hz / m.frequencies_hz[elastic] - 1)) < 1e-13
    assert list(d.whirl) == list(m.whirl[elastic])
    assert np.max(np.abs(d.whirl_ratios - m.whirl_ratios[elastic])) < 5e-12
    assert {"forward", "backward", ""} <= set(d.whirl)
    assert [d.dominant_element(k) for k in range(len(d))] == [m.dominant_element(k) for k in elastic]


def test_a_cross_coupled_beam_rotor_whirls_as_geardyn_rotor_says():
    for rpm in (6000.0, 30000.0):
        d = damped_modes(_cross_coupled_train(rpm))
        wm = _cross_coupled_rotor().whirl_modes(rpm)
        keep = wm.kind != "axial"
        order = np.argsort(wm.eigenvalues[keep].imag)
        theirs, ratio = wm.whirl[keep][order], wm.whirl_ratio[keep][order]
        assert list(d.whirl) == list(theirs)
        lateral = d.whirl != ""
        # measured 4.7e-13 and 6.5e-13 (the same orbits from two assemblies and eigensolvers)
        assert np.max(np.abs(d.whirl_ratios[lateral] - ratio[lateral])) < 5e-12, rpm
        assert {"forward", "backward"} <= set(d.whirl) and not d.stable


def test_the_whirl_and_its_mixed_sense_are_ross():
    """ROSS's labels of its twelve lowest modes at 3000, 6000 and 12000 r/min: Forward and Backward
    are our whirl (named at the node of largest amplitude) with no node of amplitude >= 1 % whirling
    the other way; Mixed (the sense differs along the shaft) is our `mixed`; None is not lateral."""
    for run in REFERENCE["modes"]:
        if run["speed_rpm"] == 0.0:
            continue
        d = damped_modes(ross_train(run["speed_rpm"]))
        for i, w in enumerate(run["whirl"]):
            if w == "None":
                assert d.whirl[i] == "", (run["speed_rpm"], i)
            elif w == "Mixed":
                assert d.mixed[i] and d.whirl[i] in ("forward", "backward"), (run["speed_rpm"], i)
            else:
                assert d.whirl[i] == w.lower() and not d.mixed[i], (run["speed_rpm"], i, w, d.whirl[i])


def test_the_damped_critical_speeds_name_rosss_whirl():
    c = damped_campbell(ross_train(3000.0), np.linspace(1000.0, 20000.0, 10))
    want = REFERENCE["critical_speeds"]["whirl"]
    assert len(c.crossings) == len(want) == 6
    for x, w in zip(c.crossings, want):
        assert (x.mixed if w == "Mixed" else x.whirl == w.lower() and not x.mixed), (x, w)
    # each curve's whirl at a grid speed is damped_modes' there (the curves followed, not re-sorted)
    d = damped_modes(ross_train(c.speeds_rpm[6]))
    k = [int(np.argmin(np.abs(d.frequency_hz - f))) for f in c.frequency_hz[6]]
    assert list(c.whirl[6]) == list(d.whirl[k]) and len(set(k)) == len(k)
    assert "backward whirl" in c.table() and "forward whirl" in c.table()


def test_the_jeffcott_campbell_curves_keep_their_whirl_and_the_forward_one_turns_unstable():
    """q = kxy = -kyx linear in the speed: the forward curve (its whirl forward at every speed)
    turns unstable at the closed form q = c w; the backward one never; a circular backward whirl
    meeting 1x is no critical speed."""
    c = damped_campbell(_jeffcott(3000.0 * 4.0, speed_table=True), np.linspace(1000.0, 5000.0, 9))
    assert c.whirl.shape == (9, 2)
    fwd = [k for k in range(2) if set(c.whirl[:, k]) == {"forward"}]
    bwd = [k for k in range(2) if set(c.whirl[:, k]) == {"backward"}]
    assert len(fwd) == len(bwd) == 1
    (v, _, curve, up), = c.stability_limits
    assert curve == fwd[0] and up and c.stability_whirl == ("forward",)
    assert abs(v / (40.0 * math.sqrt(K_BRG / M_DISC) / 4.0) - 1) < 1e-10  # measured 9.8e-13 (Brent's 1e-10)
    assert np.all(np.abs(np.abs(c.whirl_ratio) - 1) < 1e-14)  # circles: measured 2.2e-16
    crossing = damped.DampedCrossing(3000.0, 50.0, bwd[0], -1.0, "1x disc", "backward", -1.0, order=1.0)
    assert not crossing.driven and damped.DampedCrossing(3000.0, 50.0, 0, -1.0, "mesh[0]", "backward", -1.0,
                                                         order=25.0).driven


def _synthetic(ratios: list[float], amps: list[float]) -> DampedModes:
    """One lateral mode on a 3-node beam shaft `s` (0, 0.1, 0.3 m) with the given whirl ratio and
    amplitude at each node (an ellipse of semi-axes a along x and a r' along y)."""
    dofs, phi = [], []
    for j, (r, a) in enumerate(zip(ratios, amps)):
        # X = a, Y = -i a r' with r = 2 r' / (1 + r'^2) (an ellipse of axes a, a r')
        rp = (1 - math.sqrt(1 - r * r)) / r if r else 0.0
        dofs += [f"s.node{j}.x", f"s.node{j}.y"]
        phi += [a, -1j * a * rp]
    phi = np.array(phi, dtype=complex)[:, None]
    kin = (np.abs(phi[:, 0]) ** 2 / np.sum(np.abs(phi) ** 2))[None, :]
    return DampedModes(eigenvalues=np.array([1j]), frequency_hz=np.array([1 / (2 * math.pi)]),
                       growth_rate=np.array([0.0]), damping_ratio=np.array([0.0]), non_oscillating=0, shapes=phi,
                       dofs=tuple(dofs), kinetic_shares=kin, beam_positions={"s": np.array([0.0, 0.1, 0.3])})


def test_the_sense_changes_where_the_ratio_crosses_zero_between_nodes():
    d = _synthetic([0.5, 0.2, -0.6], [1.0, 0.8, 0.5])
    assert np.allclose(d.point_whirl_ratios[0], [0.5, 0.2, -0.6], atol=1e-15)
    assert d.whirl[0] == "forward" and d.mixed[0]
    ((shaft, z),) = d.whirl_changes(0)
    assert shaft == "s" and abs(z - (0.1 + 0.2 * 0.2 / 0.8)) < 1e-15  # 0.15 m
    # a node below MIXED_AMPLITUDE of the largest does not count
    still = _synthetic([0.5, 0.2, -0.6], [1.0, 0.8, 0.5 * damped.MIXED_AMPLITUDE])
    assert not still.mixed[0] and still.whirl_changes(0) == []


# -------------------------------------------------------------------------- the command line
BEAM = Path(__file__).parents[1] / "examples" / "geared_beam_rotor.toml"
JOURNAL = Path(__file__).parents[1] / "examples" / "journal_bearing_pair.toml"
CROSS = ["--set", "bearing.0.kxy=4e7", "--set", "bearing.0.kyx=-4e7"]


def test_the_cli_draws_the_damped_shapes_and_writes_the_whirl(tmp_path, capsys):
    fig, js = tmp_path / "shapes.png", tmp_path / "d.json"
    assert main(["modes", "--system", str(BEAM), *CROSS, "--damped", "--shapes", str(fig), "--shape-modes", "0,6",
                 "--json", str(js)]) == 0
    out = capsys.readouterr().out
    assert "whirl (ratio)" in out and "forward (+" in out and "backward (-" in out
    rec = json.loads(js.read_text())["damped"]
    d = damped_modes(geardyn.load_system(BEAM).replace({"bearing.0.kxy": 4e7, "bearing.0.kyx": -4e7}))
    assert rec["whirl"] == [str(w) for w in d.whirl] and len(rec["shapes"]["s1.node2.x"]) == len(d)
    assert rec["whirl_mixed"] == [bool(v) for v in d.mixed] and "s1.node2" in rec["point_whirl_ratio"]
    assert fig.stat().st_size > 20000


@pytest.mark.parametrize("system, args, msg", [
    (JOURNAL, ["--shapes", "x.png"], "--shapes draws mode shapes along beam shafts; this train has none"),
    (BEAM, [*CROSS, "--shapes", "x.png", "--shape-modes", "999"], "invalid mode index 999"),
    (BEAM, [*CROSS, "--shape-modes", "1"], "--shape-modes needs --shapes"),
])
def test_bad_damped_shape_options_are_refused_before_the_work(system, args, msg, tmp_path, monkeypatch, capsys):
    import geardyn.cli.modes as cli

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli, "damped_campbell", lambda *a, **k: pytest.fail("the Campbell work started"))
    if system == JOURNAL:  # refused before the eigenproblem
        monkeypatch.setattr(cli, "damped_modes", lambda *a, **k: pytest.fail("the damped modes were computed"))
    assert main(["modes", "--system", str(system), "--damped", "--speed", "1000:3000:3", *args]) != 0
    err = capsys.readouterr().err
    assert msg in err and "Traceback" not in err and not (tmp_path / "x.png").exists()
