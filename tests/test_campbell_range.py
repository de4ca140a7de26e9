"""The frequency range of the Campbell diagram (geardyn.campbell(..., fmax=), geardyn modes
--fmax / --log) on real trains: the default range holds every crossing of a mesh line with a
mode, computed here independently from the mesh frequencies in the train's facts and the
natural frequencies; a smaller fmax drops the modes and crossings above it; the log axis;
labels of the modes in range only, none overlapping another (their drawn boxes) on the NREL
5 MW gearbox and the two-stage reducer; the label placement against a general-purpose
optimiser; bad fmax values refused by name."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import geardyn  # noqa: E402
from geardyn.cli import main  # noqa: E402
from geardyn.model import facts  # noqa: E402
from geardyn.analysis.modes import FMAX_MARGIN, campbell  # noqa: E402
from geardyn.plot.campbell import _spread, campbell_axes, plot_campbell  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
# the NREL 5 MW gearbox's planar model (its spur-equivalent parallel stage): its modes do not change
# with speed, which the independent crossings below assume (the preset's spatial gears turn
# gyroscopically: tests/test_gyroscopic_modes.py)
REDUCER, NREL, STAGE = (EXAMPLES / n for n in ("gearbox_two_stage.toml", "nrel_5mw_spur_equivalent.toml",
                                               "planetary_stage.toml"))


def mesh_orders_from_facts(s) -> list[float]:
    """Each mesh's frequency in cycles per revolution of the reference body (its line is
    order * n / 60 Hz at n r/min), from the train's facts (the mesh frequencies at the nominal
    speed over the reference body's rotation frequency), not from geardyn.modes."""
    f = facts(s)
    return [1.0 / period / f.reference_frequency for period in f.excitation_periods]


def elastic(m) -> list[float]:
    """The distinct elastic natural frequencies (Hz)."""
    return sorted({float(np.mean(m.frequencies_hz[g])) for g in m.clusters if not m.rigid[g[0]]})


CASES = [(REDUCER, (0.0, 3000.0, 61)), (NREL, (6.9, 12.1, 27)), (NREL, (0.0, 15.0, 31)),
         (STAGE, (0.0, 3000.0, 31)), (STAGE, (0.0, 40000.0, 41))]


@pytest.mark.parametrize("path, speeds", CASES, ids=["reducer", "nrel-operating", "nrel-0-15", "stage-3000",
                                                     "stage-40000"])
def test_default_range_holds_every_mesh_crossing(path, speeds):
    s = geardyn.load_system(path)
    lo, hi, n = speeds
    c = campbell(s, np.linspace(lo, hi, n))
    freqs = elastic(c.modes)
    # independently: every crossing of a mesh line q n / 60 with a mode inside the speed range
    crossings = [(60.0 * f / q, f) for q in mesh_orders_from_facts(s) for f in freqs if q * lo / 60 <= f <= q * hi / 60]
    assert crossings
    highest = max(f for _, f in crossings)
    assert c.fmax_hz >= FMAX_MARGIN * highest  # the highest crossed mode, with the margin
    # the rule: 1.5 x the lower of the highest mesh line at the top speed and the highest mode
    line = max(mesh_orders_from_facts(s)) * hi / 60.0
    assert math.isclose(c.fmax_hz, 1.5 * min(line, max(freqs)), rel_tol=1e-12)
    found = sorted((r.speed_rpm, r.frequency_hz) for r in c.resonances if r.order in
                   {e.order for e in c.excitations if e.kind == "mesh"})
    assert len(found) == len(crossings)
    for (v, f), (w, g) in zip(sorted(crossings), found):
        assert math.isclose(v, w, rel_tol=1e-12) and math.isclose(f, g, rel_tol=1e-12)
    ax = campbell_axes(c)
    assert ax.get_ylim() == (0.0, c.fmax_hz)
    marks = sorted(float(ln.get_xdata()[0]) for ln in ax.get_lines() if ln.get_marker() == "o"
                   and len(ln.get_xdata()) == 1)
    assert marks == sorted(r.speed_rpm for r in c.resonances)  # every crossing marked, all of them in range
    plt.close(ax.figure)


def test_the_reducer_is_no_longer_scaled_to_its_highest_mode():
    """The two-stage reducer: modes up to 7384 Hz, the mesh lines reach 950 Hz at 3000 r/min:
    the range is 1.5 x 950 = 1425 Hz, the six modes above it neither drawn nor labelled."""
    c = campbell(geardyn.load_system(REDUCER), np.linspace(0.0, 3000.0, 61))
    assert math.isclose(c.fmax_hz, 1.5 * 19 * 3000 / 60, rel_tol=1e-14)  # 19 teeth on the motor's pinion
    assert c.modes_above == sum(f > 1425.0 for f in c.modes.frequencies_hz) == 6
    ax = campbell_axes(c)
    assert "6 modes above 1425 Hz not drawn" in ax.get_title()
    flat = sorted(ln.get_ydata()[0] for ln in ax.get_lines() if ln.get_linestyle() == ":" and len(ln.get_ydata()) == 2)
    assert flat == pytest.approx([142.272, 587.813, 1020.532], abs=1e-3)  # the printed modes table, 3 decimals
    assert [t.get_text().split(" Hz")[0] for t in ax.texts] == ["142.3", "587.8", "1020.5"]
    plt.close(ax.figure)
    d = c.to_dict()
    assert d["fmax_hz"] == c.fmax_hz and d["modes_above_fmax"] == 6


def test_fmax_limits_the_modes_and_the_crossings():
    s = geardyn.load_system(REDUCER)
    speeds = np.linspace(0.0, 3000.0, 61)
    full = campbell(s, speeds)
    for fmax in (600.0, 300.0, 100.0):
        c = campbell(s, speeds, fmax=fmax)
        assert c.fmax_hz == fmax
        assert c.resonances == tuple(r for r in full.resonances if r.frequency_hz <= fmax)
        assert c.modes_above == sum(f > fmax for f in c.modes.frequencies_hz)
        ax = campbell_axes(c)
        assert ax.get_ylim() == (0.0, fmax)
        shown = [float(t.get_text().split(" Hz")[0]) for t in ax.texts]
        assert shown == [round(f, 1) for f in elastic(c.modes) if f <= fmax]
        marks = [ln for ln in ax.get_lines() if ln.get_marker() == "o" and len(ln.get_xdata()) == 1]
        assert len(marks) == len(c.resonances)
        plt.close(ax.figure)
    assert len(campbell(s, speeds, fmax=600.0).resonances) == 3 and len(campbell(s, speeds, fmax=300.0).resonances) == 2
    assert campbell(s, speeds, fmax=100.0).resonances == ()  # below the lowest mode (142 Hz): none


def test_fmax_limits_the_crossings_of_gyroscopic_curves():
    s = geardyn.load_system(STAGE).replace({"planetary.0.carrier_rotation": True})
    speeds = np.linspace(0.0, 40000.0, 21)
    full = campbell(s, speeds)
    c = campbell(s, speeds, fmax=3000.0)
    assert c.fmax_hz == 3000.0 and 0 < len(c.resonances) < len(full.resonances)
    assert c.resonances == tuple(r for r in full.resonances if r.frequency_hz <= 3000.0)
    assert c.modes_above == int(np.sum(np.all(c.curves_hz > 3000.0, axis=0))) > 0
    ax = campbell_axes(c, log=True)
    assert ax.get_yscale() == "log" and ax.get_ylim()[1] == 3000.0
    curves = [ln for ln in ax.get_lines() if ln.get_color() == "0.45" and len(ln.get_xdata()) == speeds.size]
    # each curve drawn in pieces by whirl direction (geardyn.plot.campbell): the curves they cover
    drawn = set()
    for ln in curves:
        y = np.asarray(ln.get_ydata(), dtype=float)
        on = ~np.isnan(y)
        drawn |= {k for k in range(c.curves_hz.shape[1]) if np.array_equal(y[on], c.curves_hz[on, k])}
    assert drawn == {k for k in range(c.curves_hz.shape[1])
                     if np.any(c.curves_hz[:, k] > 0) and np.any(c.curves_hz[:, k] <= 3000.0)}
    plt.close(ax.figure)


def test_log_axis():
    c = campbell(geardyn.load_system(NREL), np.linspace(6.9, 12.1, 27))
    ax = campbell_axes(c, log=True)
    assert ax.get_yscale() == "log" and ax.get_ylabel() == "frequency (Hz)"
    # from the decade below the lowest mode (1.963 Hz, the printed modes table) to fmax
    assert ax.get_ylim() == (1.0, c.fmax_hz)
    ax.figure.canvas.draw()
    ticks = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    assert "1" in ticks and "10" in ticks and "100" in ticks and "500" in ticks  # plain numbers at 1, 2, 5 per decade
    marks = [ln for ln in ax.get_lines() if ln.get_marker() == "o" and len(ln.get_xdata()) == 1]
    assert len(marks) == len(c.resonances) > 0
    plt.close(ax.figure)
    with pytest.raises(geardyn.ParameterError, match="invalid log = 'yes'"):
        campbell_axes(c, log="yes")


def label_boxes(ax):
    ax.figure.canvas.draw()
    return [t.get_window_extent() for t in ax.texts]


@pytest.mark.parametrize("path, speeds, log", [
    (NREL, (6.9, 12.1, 27), False), (NREL, (6.9, 12.1, 27), True), (NREL, (0.0, 15.0, 31), False),
    (NREL, (0.0, 15.0, 31), True), (REDUCER, (0.0, 3000.0, 61), False), (REDUCER, (0.0, 3000.0, 61), True),
    (REDUCER, (0.0, 12000.0, 61), False)])
def test_labels_of_the_modes_in_range_never_overlap(path, speeds, log):
    c = campbell(geardyn.load_system(path), np.linspace(*speeds))
    ax = campbell_axes(c, log=log)
    boxes = label_boxes(ax)
    in_range = [f for f in elastic(c.modes) if f <= c.fmax_hz]
    assert len(boxes) == len(in_range) > 0
    assert [float(t.get_text().split(" Hz")[0]) for t in ax.texts] == [round(f, 1) for f in in_range]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not (a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1), (a, b)
    # measured: 2.0 px at least between neighbours (box 10.5 px of a 7.5 pt font at 100 dpi, spacing 12.5 px)
    ys = sorted(boxes, key=lambda b: b.y0)
    assert all(b.y0 - a.y1 >= 1.9 for a, b in zip(ys, ys[1:]))
    # each leader starts at its mode's frequency on the right edge of the axes
    leaders = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == 4]
    to_axes = ax.transData + ax.transAxes.inverted()
    for f, ln in zip(in_range, leaders):
        assert ln.get_ydata()[0] == pytest.approx(to_axes.transform((speeds[0], f))[1], abs=1e-12)
    plt.close(ax.figure)


def test_labels_stay_at_their_frequencies_where_there_is_room():
    """The reducer's three modes in range are far apart: no label is moved."""
    c = campbell(geardyn.load_system(REDUCER), np.linspace(0.0, 3000.0, 61))
    ax = campbell_axes(c)
    for ln in (ln for ln in ax.get_lines() if len(ln.get_xdata()) == 4):
        y = ln.get_ydata()
        assert y[-1] == pytest.approx(y[0], abs=1e-15)  # (t - i gap) + i gap: round-off only
    plt.close(ax.figure)


def test_label_placement_is_the_least_squares_one():
    """_spread against scipy's SLSQP on the same problem: min sum (y - t)^2, y[i+1] - y[i] >= gap,
    lo <= y <= hi."""
    from scipy.optimize import minimize

    rng = np.random.default_rng(7)
    for n, gap in ((8, 0.08), (12, 0.06), (5, 0.2)):
        t = np.sort(rng.uniform(0.0, 1.0, n) ** 2)  # crowded near 0, as natural frequencies on a linear axis
        hi = max(1.0, (n - 1) * gap)
        y = np.array(_spread(list(t), gap, 0.0, hi))
        assert np.all(np.diff(y) >= gap - 1e-12) and y[0] >= -1e-12 and y[-1] <= hi + 1e-12
        cons = [{"type": "ineq", "fun": lambda v, i=i: v[i + 1] - v[i] - gap} for i in range(n - 1)]
        ref = minimize(lambda v: np.sum((v - t) ** 2), np.linspace(0.0, hi, n), jac=lambda v: 2 * (v - t),
                       bounds=[(0.0, hi)] * n, constraints=cons, method="SLSQP", options={"ftol": 1e-14})
        assert ref.success
        # measured: 1.7e-15 at most (SLSQP ends on the same active set, solved exactly)
        assert np.max(np.abs(y - ref.x)) < 1e-12
        assert np.sum((y - t) ** 2) <= ref.fun + 1e-12


def test_bad_fmax_is_refused_by_name():
    s = geardyn.load_system(REDUCER)
    for bad in (0.0, -5.0, float("nan"), float("inf"), "500", True, [1.0]):
        with pytest.raises(geardyn.ParameterError, match=r"invalid fmax = .* \(Hz\): allowed a finite frequency > 0"):
            campbell(s, np.linspace(0.0, 3000.0, 5), fmax=bad)


def test_the_modes_command_takes_fmax_and_log(tmp_path, capsys):
    fig, out = tmp_path / "c.png", tmp_path / "m.json"
    assert main(["modes", "--system", str(NREL), "--speed", "6.9:12.1:27", "--fmax", "200", "--log",
                 "--campbell", str(fig), "--json", str(out)]) == 0
    text = capsys.readouterr().out
    head = next(line for line in text.splitlines() if line.startswith("resonances of rotor"))
    d = json.loads(out.read_text())
    assert d["campbell"]["fmax_hz"] == 200.0 and all(r["frequency_hz"] <= 200.0 for r in d["resonances"])
    n_above = sum(f > 200.0 for f in d["frequencies_hz"])
    assert d["campbell"]["modes_above_fmax"] == n_above
    assert head == f"resonances of rotor from 6.9 to 12.1 r/min: {len(d['resonances'])} " \
                   f"(frequencies up to 200 Hz; {n_above} modes above)"
    assert fig.read_bytes().startswith(b"\x89PNG")


@pytest.mark.parametrize("extra, message", [
    (["--fmax", "0"], "invalid --fmax '0': allowed a frequency > 0 in Hz"),
    (["--fmax=-5"], "invalid --fmax '-5': allowed a frequency > 0 in Hz"),
    (["--fmax", "abc"], "invalid --fmax 'abc'"),
    (["--fmax", "nan"], "invalid --fmax 'nan'"),
    (["--fmax", "inf"], "invalid --fmax 'inf'"),
    (["--fmax", "1e999"], "invalid --fmax '1e999'"),
    (["--fmax", ""], "invalid --fmax ''"),
    (["--fmax", "500", "--no-speed"], "--fmax needs --speed"),
    (["--log", "--no-campbell"], "--log needs --campbell"),
])
def test_bad_fmax_options_are_one_line_before_any_work(tmp_path, capsys, monkeypatch, extra, message):
    monkeypatch.chdir(tmp_path)
    argv = ["modes", "--system", str(REDUCER)]
    if "--no-speed" not in extra:
        argv += ["--speed", "0:3000:61"]
    if "--no-campbell" not in extra and "--no-speed" not in extra:
        argv += ["--campbell", "c.png"]
    rc = main(argv + [e for e in extra if not e.startswith("--no-")])
    cap = capsys.readouterr()
    assert rc == 2 and message in cap.err and len(cap.err.strip().splitlines()) == 1
    assert "Traceback" not in cap.err and cap.out == "" and not any(tmp_path.iterdir())


def test_figures_of_the_three_trains(tmp_path):
    """The figures the docs show: written, each with its range in the title when modes lie above."""
    for path, speeds, log in ((REDUCER, (0, 3000, 61), False), (NREL, (6.9, 12.1, 27), True),
                              (STAGE, (0, 3000, 31), False)):
        c = campbell(geardyn.load_system(path), np.linspace(*speeds))
        out = plot_campbell(c, tmp_path / f"{path.stem}.png", log=log)
        assert out.read_bytes().startswith(b"\x89PNG")
        assert c.modes_above > 0
        assert re.search(rf"{c.modes_above} modes above {c.fmax_hz:.4g} Hz", campbell_axes(c).get_title())
        plt.close("all")
