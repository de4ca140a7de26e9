"""Modal analysis of gear trains (geardyn.modes) and the Campbell diagram, against
independent references: the issue's linearisation of the seed system, a hand
linearisation of the 8-DOF equations of docs/model.md, closed forms (the 2-DOF
torsional pair, the bearing-only modes sqrt(k/m)), the orthogonality relations,
and a brute-force search for the Campbell crossings."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.cli import main
from geardyn.analysis.modes import RIGID_RTOL, Modes, campbell, excitations
from geardyn.plot.campbell import campbell_axes, plot_campbell

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def seed():
    return geardyn.load_system(EXAMPLES / "zhou2015.toml")


def two_stage():
    return geardyn.load_system(EXAMPLES / "two_stage.toml")


def pair(J1=0.01, J2=0.04, r1=0.05, r2=0.1, km=2e8, extra_body=None, extra_shaft=None):
    """Two gears (20 and 40 teeth) on one mesh, torsional only; optionally a rotor on a shaft."""
    body = [{"name": "pinion", "kind": "gear", "J": J1, "base_radius": r1, "teeth": 20},
            {"name": "wheel", "kind": "gear", "J": J2, "base_radius": r2, "teeth": 40}]
    shaft = []
    if extra_body:
        body.append(extra_body)
        shaft.append(extra_shaft)
    return geardyn.System(body=body, shaft=shaft, mesh=[{"gear_a": "pinion", "gear_b": "wheel", "km": km}],
                          speed={"body": "pinion", "rpm": 1000.0})


def hand_seed_matrices():
    """M and K of the 8-DOF seed model written out from docs/model.md, section 3
    (q = th_d, x1, y1, th1, x2, y2, th2, th_l), at the mean mesh stiffness."""
    p = geardyn.presets.zhou2015()
    a = math.radians(p.alpha_deg)
    M = np.diag([p.Jd, p.m1, p.m1, p.J1 + p.m1 * p.rho1 ** 2, p.m2, p.m2, p.J2 + p.m2 * p.rho2 ** 2, p.Jl])
    K = np.zeros((8, 8))
    for i, j, k in ((0, 3, p.kt1), (6, 7, p.kt2)):  # shafts
        K[np.ix_([i, j], [i, j])] += k * np.array([[1, -1], [-1, 1]])
    for i, k in ((1, p.kx1), (2, p.ky1), (4, p.kx2), (5, p.ky2)):  # bearings
        K[i, i] += k
    g = np.array([0, math.sin(a), math.cos(a), p.rb1, -math.sin(a), -math.cos(a), -p.rb2, 0])  # d delta / dq (Eq. 4)
    K += p.km * np.outer(g, g)
    return M, K, p


# -- the seed system --------------------------------------------------------------
def test_the_seed_has_the_frequencies_of_the_issue():
    m = geardyn.modes(seed())
    f = m.frequencies_hz
    assert m.rigid.tolist() == [True] + [False] * 7 and f[0] == 0.0
    # issue 12: 0, about 103, three modes near 159, about 649, 994 and 1043 Hz (given to whole Hz).
    # measured: 103.167, 159.155 (x3), 648.817, 993.922, 1043.173, i.e. at most 0.18 Hz from them
    issue = [103, 159, 159, 159, 649, 994, 1043]
    assert np.max(np.abs(f[1:] - issue)) < 0.5
    assert np.all(np.diff(f) >= 0)


def test_the_seed_equals_a_hand_linearisation_of_its_equations():
    m = geardyn.modes(seed())
    M, K, p = hand_seed_matrices()
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)  # another solver: the non-symmetric one
    f_hand = np.sqrt(np.clip(lam, 0, None)) / (2 * math.pi)
    # measured: 2.8e-15 relative (elastic modes); the rigid one is at 2.6e-6 Hz by this solver's round-off
    np.testing.assert_allclose(m.frequencies_hz[1:], f_hand[1:], rtol=2e-14)
    assert f_hand[0] < 1e-5 * f_hand[-1]
    # three modes only the bearings carry (each gear across the line of action, both
    # along it together): exactly sqrt(k / m) of the identical bearings
    triple = m.frequencies_hz[2:5]
    closed = math.sqrt(p.kx1 / p.m1) / (2 * math.pi)
    np.testing.assert_allclose(triple, closed, rtol=1e-14)  # measured: 2.1e-15


def test_the_repeated_seed_modes_stay_repeated_and_localised():
    m = geardyn.modes(seed())
    assert [len(c) for c in m.clusters] == [1, 1, 3, 1, 1, 1]
    lam = m.eigenvalues[2:5]
    assert (lam.max() - lam.min()) / lam.max() < 5e-14  # measured: 7.2e-15
    b0, b1 = m.elements.index("bearing[0]"), m.elements.index("bearing[1]")
    shares = m.energy_shares[2:5][:, [b0, b1]]
    # one mode in each bearing and one in both equally (the gears moving together along
    # the line of action); measured within 2.1e-15 of these
    np.testing.assert_allclose(shares, [[1, 0], [0.5, 0.5], [0, 1]], atol=1e-14)
    assert m.dominant_element(2) == "bearing[0]" and m.dominant_element(4) == "bearing[1]"
    # the train is symmetric (gear 1 <-> gear 2, driver <-> load): mirror elements share a
    # mode's energy equally and are named together, whatever the last digits say
    assert m.dominant_element(1) == "bearing[0]+bearing[1]"
    assert m.labels[6] == "shaft[0]+shaft[1] driver.th+load.th" and m.labels[0] == "rigid gear1.th+gear2.th"


def test_unequal_bearings_split_the_repeated_frequency():
    s = seed().replace({"bearing.1.kx": 2e8, "bearing.1.ky": 2e8})
    m = geardyn.modes(s)
    f = m.frequencies_hz
    across1 = math.sqrt(1e8 / 100) / (2 * math.pi)
    across2 = math.sqrt(2e8 / 100) / (2 * math.pi)
    # measured: 2.5e-15 and 1.3e-16 relative
    assert np.min(np.abs(f - across1)) < 2e-14 * across1 and np.min(np.abs(f - across2)) < 2e-14 * across2
    assert all(len(c) == 1 for c in m.clusters)


def test_orthogonality_and_energy_shares_to_round_off():
    for s in (seed(), two_stage()):
        m = geardyn.modes(s)
        lin = geardyn.model.compiled(s).linearization()
        M, K, P = lin["M"], lin["K"], m.shapes
        # measured: 8.9e-16 (seed), 1.1e-15 (two_stage)
        np.testing.assert_allclose(P.T @ M @ P, np.eye(len(m)), atol=1e-14)
        D = P.T @ K @ P
        # measured: 2.9e-16 and 8.6e-16 of the largest omega^2
        assert np.max(np.abs(D - np.diag(m.eigenvalues))) < 5e-15 * m.eigenvalues.max()
        elastic = ~m.rigid
        # measured: 1.6e-15 and 2.2e-16; the smallest share -3.5e-17 (round-off of a zero)
        np.testing.assert_allclose(m.energy_shares[elastic].sum(axis=1), 1.0, rtol=1e-14)
        assert np.all(m.energy_shares[m.rigid] == 0) and np.all(m.energy_shares > -1e-15)
        np.testing.assert_allclose(m.kinetic_shares.sum(axis=1), 1.0, rtol=1e-14)  # measured: 1.1e-15
        assert set(m.dofs) == set(lin["labels"]) and len(m.labels) == len(m)


# -- closed forms -----------------------------------------------------------------
def test_two_gears_have_the_closed_form_frequency_and_shapes():
    J1, J2, r1, r2, km = 0.01, 0.04, 0.05, 0.1, 2e8
    m = geardyn.modes(pair(J1, J2, r1, r2, km))
    assert m.dofs == ("pinion.th", "wheel.th")
    w2 = km * (r1 ** 2 / J1 + r2 ** 2 / J2)
    assert m.frequencies_hz[0] == 0.0 and m.rigid.tolist() == [True, False]
    assert math.isclose(m.frequencies_hz[1], math.sqrt(w2) / (2 * math.pi), rel_tol=1e-14)  # measured: 0
    # the rigid rotation th_i = s / r_i, and the elastic shape M^-1 g / sqrt(g^T M^-1 g), g = (r1, -r2)
    rigid = np.array([1 / r1, 1 / r2]) / math.sqrt(J1 / r1 ** 2 + J2 / r2 ** 2)
    g = np.array([r1 / J1, -r2 / J2])
    elastic = g / math.sqrt(r1 ** 2 / J1 + r2 ** 2 / J2)
    np.testing.assert_allclose(m.shapes[:, 0], rigid, rtol=1e-15)  # measured: 1.1e-16
    np.testing.assert_allclose(m.shapes[:, 1], elastic, rtol=1e-15)  # measured: 0
    assert m.energy_shares.tolist() == [[0.0], [1.0]] and m.dominant_element(1) == "mesh[0]"
    # kinetic shares r_i^2 / J_i over their sum: 0.5 each here
    np.testing.assert_allclose(m.kinetic_shares[1], [0.5, 0.5], rtol=1e-15)  # measured: 1.1e-16


def test_a_mode_living_in_a_soft_shaft_assigns_it_most_of_its_energy():
    motor = {"name": "motor", "kind": "rotor", "J": 0.2}
    soft = {"body_a": "motor", "body_b": "pinion", "kt": 1e3}
    m = geardyn.modes(pair(extra_body=motor, extra_shaft=soft))
    i = m.elements.index("shaft[0]")
    assert m.dominant_element(1) == "shaft[0]"
    # measured: 0.9995 (the mesh, km rb1^2 = 5e5 N m/rad at the pinion, is 500 times stiffer)
    assert m.energy_shares[1, i] > 0.9
    # the soft mode is the motor against the pair as one rigid body: kt (1/J_m + 1/J_pair), J_pair
    # referred to the pinion; measured 2.5e-4 below it (the mesh's own compliance)
    J_pair = 0.01 + 0.04 * (0.05 / 0.1) ** 2
    assert math.isclose(m.frequencies_hz[1], math.sqrt(1e3 * (1 / 0.2 + 1 / J_pair)) / (2 * math.pi), rel_tol=1e-3)


# -- Campbell diagram -------------------------------------------------------------
def test_modes_do_not_depend_on_speed():
    a, b = geardyn.modes(two_stage()), geardyn.modes(two_stage().replace({"speed.rpm": 4321.0}))
    assert np.array_equal(a.frequencies_hz, b.frequencies_hz) and np.array_equal(a.shapes, b.shapes)
    assert b.reference_rpm == 4321.0


def test_excitation_lines_follow_the_tooth_counts():
    m = geardyn.modes(two_stage())
    ex = {e.name: e.order for e in excitations(m)}
    # motor = pinion1 (20 teeth) at the reference speed, gear2 (40) = pinion3 (25), gear4 (50) = load
    assert ex["mesh[0] (pinion1-gear2)"] == 20.0 and ex["mesh[1] (pinion3-gear4)"] == 25 * 20 / 40
    assert ex["1x motor, pinion1"] == 1.0 and ex["1x gear2, pinion3"] == 0.5 and ex["2x gear4, load"] == 0.5
    assert len(ex) == 2 + 2 * 3


def test_resonances_are_where_the_lines_cross_the_frequencies():
    s = two_stage()
    speeds = np.linspace(0.0, 12000.0, 61)
    c = campbell(s, speeds)
    m = c.modes
    # brute force: sign changes of order * speed / 60 - f_n on a fine grid
    fine = np.linspace(0.0, 12000.0, 1_200_001)
    found = []
    for e in c.excitations:
        for g in m.clusters:
            if m.rigid[g[0]]:
                continue
            h = e.order * fine / 60.0 - m.frequencies_hz[g[0]]
            k = np.flatnonzero(np.sign(h[:-1]) != np.sign(h[1:]))
            found += [(fine[j], e.name) for j in k]
    assert len(found) == len(c.resonances) > 5
    for (v, name), r in zip(sorted(found), sorted(c.resonances, key=lambda r: r.speed_rpm)):
        assert name == r.excitation and abs(v - r.speed_rpm) <= 0.01  # the fine grid's spacing
        assert math.isclose(r.order * r.speed_rpm / 60.0, r.frequency_hz, rel_tol=1e-14)
    assert [r.speed_rpm for r in c.resonances] == sorted(r.speed_rpm for r in c.resonances)


def test_campbell_figure_names_its_axes_and_marks_every_crossing(tmp_path):
    c = campbell(seed(), np.linspace(0, 3000, 61))
    assert len(c.resonances) == 4 and c.resonances[1].modes == (2, 3, 4)  # the triple 159 Hz mode, once
    ax = campbell_axes(c)
    assert ax.get_xlabel() == "reference speed: gear1 (r/min)" and ax.get_ylabel() == "frequency (Hz)"
    marks = [ln for ln in ax.get_lines() if ln.get_marker() == "o" and len(ln.get_xdata()) == 1]
    assert sorted(float(ln.get_xdata()[0]) for ln in marks) == [r.speed_rpm for r in c.resonances]
    labels = ax.get_legend_handles_labels()[1]
    assert "mesh[0] (gear1-gear2): 20" in labels and {"resonance", "critical speed (1x or mesh line)"} & set(labels)
    out = plot_campbell(c, tmp_path / "c.png")
    assert out.read_bytes().startswith(b"\x89PNG")
    with pytest.raises(geardyn.OutputExists):
        plot_campbell(c, tmp_path / "c.png")


# -- bad input --------------------------------------------------------------------
def test_presets_and_bad_matrices_are_refused_by_name():
    with pytest.raises(geardyn.ParameterError, match=r"preset model 'gear8' is not a gear train.*examples/zhou2015\.toml"):
        geardyn.modes(geardyn.presets.zhou2015())
    with pytest.raises(geardyn.ParameterError, match="allowed a gear train"):
        geardyn.modes({"body": []})
    K = np.array([[1.0, -1.0], [-1.0, 1.0]])
    with pytest.raises(geardyn.ParameterError, match=r"matrix M: not symmetric \(M\[0,1\] = 0.5, M\[1,0\] = 0\)"):
        Modes.from_matrices([[1.0, 0.5], [0.0, 1.0]], K, ["a", "b"])
    with pytest.raises(geardyn.ParameterError, match=r"M\[1,1\] = 0 for DOF 'b'"):
        Modes.from_matrices(np.diag([1.0, 0.0]), K, ["a", "b"])
    with pytest.raises(geardyn.ParameterError, match="M: not positive definite"):
        Modes.from_matrices([[1.0, 2.0], [2.0, 1.0]], K, ["a", "b"])
    with pytest.raises(geardyn.ParameterError, match="positive semi-definite K"):
        Modes.from_matrices(np.eye(2), -K, ["a", "b"])
    with pytest.raises(geardyn.ParameterError, match=r"shape \(2, 2\), allowed \(3, 3\)"):
        Modes.from_matrices(np.eye(2), K, ["a", "b", "c"])
    with pytest.raises(geardyn.ParameterError, match="sum to a matrix 1 away from K"):
        Modes.from_matrices(np.eye(2), K, ["a", "b"], {"spring": K, "extra": np.diag([1.0, 0.0])})
    m = Modes.from_matrices(np.eye(2), K, ["a", "b"])
    assert m.frequencies_hz[0] == 0.0 and math.isclose(m.frequencies_hz[1], math.sqrt(2) / (2 * math.pi))
    # the rigid threshold: an eigenvalue 1e-12 of the largest counts as rigid, 1e-8 does not
    for tiny, rigid in ((1e-12, True), (1e-8, False)):
        assert Modes.from_matrices(np.eye(2), np.diag([tiny, 1.0]), ["a", "b"]).rigid[0] == rigid
    assert RIGID_RTOL == 1e-10
    with pytest.raises(geardyn.ParameterError, match="ascending speeds"):
        campbell(seed(), [100.0, 50.0])


# -- command line -----------------------------------------------------------------
def test_the_modes_command_writes_json_and_the_campbell_figure(tmp_path, capsys):
    out, fig = tmp_path / "modes.json", tmp_path / "campbell.png"
    argv = ["modes", "--system", str(EXAMPLES / "two_stage.toml"), "--json", str(out), "--campbell", str(fig),
            "--speed", "0:3000:61"]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "frequency (Hz)" in text and "resonances of motor from 0 to 3000 r/min: 3" in text
    d = json.loads(out.read_text())
    m = geardyn.modes(two_stage())
    assert d["frequencies_hz"] == m.frequencies_hz.tolist() and d["frequencies_hz"] == sorted(d["frequencies_hz"])
    assert d["labels"] == m.labels and d["labels"][4] == "mesh[0] pinion1.th"
    assert list(d["shapes"]) == list(m.dofs) and d["shapes"]["load.th"] == m.shapes[-1].tolist()
    assert d["shape_units"]["motor.th"] == "rad/(kg m^2)^0.5"
    assert set(d["energy_shares"]) == {"shaft[0]", "shaft[1]", "shaft[2]", "mesh[0]", "mesh[1]"}
    assert all(math.isclose(sum(v[i] for v in d["energy_shares"].values()), 1.0, rel_tol=1e-12) for i in range(1, 6))
    res = d["resonances"]
    assert [round(r["speed_rpm"], 1) for r in res] == [588.8, 942.0, 2068.0]
    assert res[0]["excitation"] == "mesh[0] (pinion1-gear2)" and res[0]["modes"] == [1]
    assert fig.read_bytes().startswith(b"\x89PNG")
    # existing outputs are refused without --overwrite, replaced with it
    assert main(argv) == 2 and "already holds a geardyn modal analysis" in capsys.readouterr().err
    assert main(argv + ["--overwrite"]) == 0
    # --set changes the train
    assert main(["modes", "--system", str(EXAMPLES / "pair.toml"), "--set", "mesh.0.km=8e8"]) == 0
    assert "3183.099" in capsys.readouterr().out  # twice the 1591.549 Hz of km = 2e8


@pytest.mark.parametrize("extra, message", [
    (["--speed", "3000:0:61"], "invalid --speed '3000:0:61': allowed START:STOP:N"),
    (["--speed", "0:3000"], "invalid --speed '0:3000'"),
    (["--speed", "0:3000:1"], "2 <= N <= 100001"),
    (["--speed=-5:3000:3"], "0 <= START < STOP"),
    (["--campbell", "c.png"], "--campbell needs --speed"),
    (["--json", "x.png", "--campbell", "x.png", "--speed", "0:10:2"], "name the same file"),
    (["--json", "nowhere/m.json"], "the folder 'nowhere' does not exist"),
])
def test_bad_modes_options_are_one_line_before_any_work(tmp_path, capsys, monkeypatch, extra, message):
    monkeypatch.chdir(tmp_path)
    rc = main(["modes", "--system", str(EXAMPLES / "pair.toml"), "--json", "m.json", *extra]
              if "--json" not in extra else ["modes", "--system", str(EXAMPLES / "pair.toml"), *extra])
    cap = capsys.readouterr()
    assert rc == 2 and message in cap.err and len(cap.err.strip().splitlines()) == 1
    assert cap.out == "" and not any(tmp_path.iterdir())  # nothing computed, nothing written
    (tmp_path / "mine.json").write_text("{}")
    assert main(["modes", "--system", str(EXAMPLES / "pair.toml"), "--json", "mine.json"]) == 2
    assert "is a file, not a geardyn modal analysis" in capsys.readouterr().err
    assert (tmp_path / "mine.json").read_text() == "{}"


def test_campbell_labels_write_each_indexed_element_once():
    from geardyn.analysis.modes import compact_elements as _compact

    # a planet mode lives in every sun-planet and ring-planet mesh, interleaved in element order
    names = [f"planetary[0].{m}[{n}]" for n in range(4) for m in ("sun_planet", "ring_planet")] + ["shaft[1]"]
    assert _compact(names) == "planetary[0].sun_planet[0,1,2,3]+planetary[0].ring_planet[0,1,2,3]+shaft[1]"
    assert _compact(["bearing[2]", "bearing[0]", "bearing[2]"]) == "bearing[0,2]"
