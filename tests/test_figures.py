"""Every figure kind renders, and every axis it draws names its quantity and unit.

An axis "draws" when it shows tick labels; its label must end in a
parenthesised unit from UNITS, or say "dimensionless". Tick labels carry no
offset or shared exponent (the data are scaled to display units instead)."""

import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import xarray as xr  # noqa: E402

import geardyn  # noqa: E402
from geardyn.plot import style as S  # noqa: E402
from geardyn.plot.analysis import four_panel  # noqa: E402
from geardyn.plot.trajectory import PHASE_PIECE, draw_phase, phase_portrait, waveform  # noqa: E402
from geardyn.reproduce.figures import fig_compare, fig_sensitivity, fig_sweep  # noqa: E402
from geardyn.plot.sweep import bifurcation, classification_map, waterfall  # noqa: E402

UNITS = {"um", "m", "m/s", "s", "ms", "Hz", "N", "N m", "N/m", "rad", "rad/s", "r/min"}
UNIT_RE = re.compile(r"\(([^()]*)\)\s*$")


def unit_of_label(text: str) -> str | None:
    m = UNIT_RE.search(text.strip())
    if not m:
        return None
    unit = m.group(1)
    if "dimensionless" in unit:
        return "dimensionless"
    first = unit.split(";")[0].strip()
    return first if first in UNITS else None


def _axes_with_ticks(fig):
    fig.canvas.draw()
    for ax in fig.axes:
        names = ("x", "y", "z") if hasattr(ax, "zaxis") else ("x", "y")
        for n in names:
            axis = getattr(ax, f"{n}axis")
            ticks = [t.get_text() for t in axis.get_ticklabels() if t.get_visible() and t.get_text()]
            if ticks:
                yield ax, n, axis


def assert_units(fig):
    checked = 0
    for ax, n, axis in _axes_with_ticks(fig):
        text = axis.get_label_text()
        assert unit_of_label(text), f"axis {n} of {ax.get_title()!r} has no unit in its label {text!r}"
        assert axis.get_offset_text().get_text() == "", f"axis {n} of {ax.get_title()!r} shows an offset/exponent"
        checked += 1
    assert checked >= 2
    return checked


def test_unit_parser():
    assert unit_of_label("y1 (um)") == "um"
    assert unit_of_label("amplitude of x (dimensionless)") == "dimensionless"
    assert unit_of_label("time (ms; one revolution = 15 ms)") == "ms"
    assert unit_of_label("y1") is None
    assert unit_of_label("y1 (furlongs)") is None


def test_checker_catches_missing_units_and_offsets():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    ax.set_xlabel("t (s)")
    ax.set_ylabel("y1")
    with pytest.raises(AssertionError, match="no unit"):
        assert_units(fig)
    ax.set_ylabel("y1 (m)")
    ax.plot([0, 1], [1e-5, 1.00001e-5])
    ax.set_ylim(1e-5, 1.00001e-5)
    with pytest.raises(AssertionError, match="offset"):
        assert_units(fig)
    plt.close(fig)


@pytest.fixture(scope="module")
def gear_traj():
    p = geardyn.presets.zhou2015().replace(er=3e-5)
    return geardyn.simulate(p, revolutions=2, transient_revolutions=2)


@pytest.fixture(scope="module")
def sweeps():
    p = geardyn.presets.zhou2015()
    kw = dict(transient_revolutions=2, samples=6, coords=("y1", "dy1"), workers=1)
    one = geardyn.sweep(p, "er", np.linspace(0, 5e-5, 3), **kw)
    follow = geardyn.sweep(p, "T_r", [0.0, 300.0, 600.0], follow=True, **kw)
    grid = geardyn.sweep(p, ("er", "speed_rpm"), ([0.0, 4e-5], [600.0, 800.0]), spectrum=False,
                         transient_revolutions=2, samples=6, workers=1)
    return one, follow, grid


@pytest.mark.parametrize("draw", [waveform, phase_portrait])
def test_trajectory_figures_have_units(gear_traj, draw):
    ax = draw(gear_traj, "y1")
    assert ax.get_ylabel() in ("y1 (um)", "dy1 (m/s)")
    assert_units(ax.figure)
    plt.close(ax.figure)


def test_sdof_figures_say_dimensionless():
    traj = geardyn.simulate(geardyn.presets.kahraman_singh1991(), revolutions=3)
    for draw in (waveform, phase_portrait):
        ax = draw(traj, "x")
        fig = ax.figure
        assert "dimensionless" in ax.get_xlabel() and "dimensionless" in ax.get_ylabel()
        assert_units(fig)
        plt.close(fig)
    an = geardyn.analyze(geardyn.presets.kahraman_singh1991(), transient_revolutions=5, samples=20, lyapunov_periods=0)
    fig = four_panel(an)
    assert_units(fig)
    assert "dimensionless" in fig.axes[1].get_xlabel()  # the frequency axis
    plt.close(fig)


def test_four_panel_names_figure_and_operating_point():
    p = geardyn.presets.zhou2015().replace(speed_rpm=500.0, Tdr=600.0, Tlr=600.0)
    an = geardyn.analyze(p, transient_revolutions=2, samples=12, lyapunov_periods=0)
    fig = four_panel(an, figure="Fig. 10")
    title = fig._suptitle.get_text()
    assert title.startswith("Fig. 10: 8-DOF model, 500 r/min")
    assert "T_r = 600 N m" in title and "gear8" not in title
    assert_units(fig)
    assert "12 points" in fig.axes[3].get_title()
    plt.close(fig)


def test_sweep_figures_have_units_and_one_colour_per_class(sweeps):
    one, follow, grid = sweeps
    for ax in (bifurcation(one, "y1"), bifurcation(follow, "y1"), classification_map(grid)):
        assert_units(ax.figure)
        plt.close(ax.figure)
    ax = bifurcation(one, "y1")
    assert ax.get_xlabel() == "e_r (um)" and ax.get_ylabel() == "Poincare points of y1 (um)"
    codes = set(np.unique(one["motion"].values).tolist())
    colours = {matplotlib.colors.to_hex(ln.get_color()) for ln in ax.get_lines()}
    assert colours == {matplotlib.colors.to_hex(S.MOTION_COLORS[c]) for c in codes}
    plt.close(ax.figure)
    # follow mode: branches differ by marker, colour still means the class
    ax = bifurcation(follow, "y1")
    for ln in ax.get_lines():
        assert matplotlib.colors.to_hex(ln.get_color()) in {matplotlib.colors.to_hex(c) for c in S.MOTION_COLORS.values()}
    assert {ln.get_marker() for ln in ax.get_lines()} == set(S.BRANCH_MARKERS.values())
    plt.close(ax.figure)


def test_waterfall_has_units_and_colourbar(sweeps):
    one = sweeps[0]
    ax = waterfall(one, "y1")
    fig = ax.figure
    assert ax.get_zlabel() == "amplitude of y1 (um)"
    assert len(fig.axes) == 2 and "e_r (um)" in fig.axes[1].get_ylabel()  # the colourbar of the swept value
    assert_units(fig)
    plt.close(fig)


def test_reproduction_figures_have_units(sweeps, tmp_path):
    one = sweeps[0]
    fig_sweep(one, "Fig. 5: test", tmp_path / "s.png")
    t = np.arange(0, 2 * 0.015 + 1e-12, 0.015 / 1280)
    ds = xr.Dataset({"delta_8dof": ("time", 5e-5 * np.sin(2 * np.pi * 1333.3 * t)),
                     "delta_2dof": ("time", 3e-5 * np.sin(2 * np.pi * 1333.3 * t))}, coords={"time": 0.3 + t})
    ds.attrs["speed_rpm"] = 4000.0
    sens = {"er_values": list(np.linspace(0, 5e-5, 17)),
            "rows": [{"eps": e, "kd_ks": k, "onset_er": None if e == 1.7 else 2.1875e-5 + 3.125e-6 * (k == 1.5),
                      "chaotic_fraction": 0.5} for e in (1.45, 1.7) for k in (1.3, 1.5)]}
    captured = {}
    real_savefig = matplotlib.figure.Figure.savefig

    def keep(self, *a, **k):
        captured.setdefault("figs", []).append(self)
        return real_savefig(self, *a, **k)

    matplotlib.figure.Figure.savefig = keep
    try:
        fig_sweep(one, "Fig. 5: test", tmp_path / "s.png")
        fig_compare(ds, "Fig. 4: test", tmp_path / "c.png")
        fig_sensitivity(sens, tmp_path / "sens.png")
    finally:
        matplotlib.figure.Figure.savefig = real_savefig
    sweep_fig, compare_fig, sens_fig = captured["figs"]
    for fig in captured["figs"]:
        assert_units(fig)
    # Fig. 4: one revolution (15 ms) shown, the spectrum starts above DC, one name per model in both panels
    a, b = compare_fig.axes[:2]
    assert a.get_lines()[0].get_xdata().max() == pytest.approx(15.0, rel=1e-3)
    assert min(ln.get_xdata().min() for ln in b.get_lines()[:2]) > 0
    names = [t.get_text() for t in compare_fig.legends[0].get_texts()]
    assert names == ["2-DOF model (Eq. 8)", "8-DOF model"]
    # sensitivity: cells in um, "no chaos" where none, colour scale spans the data
    texts = sorted(t.get_text() for t in sens_fig.axes[0].texts)
    assert texts == ["21.9 um", "25.0 um", "no chaos", "no chaos"]
    lo, hi = sens_fig.axes[0].images[0].get_clim()
    assert (lo, hi) == pytest.approx((21.875, 25.0))


def test_standalone_sweep_figures_name_the_operating_point(sweeps, tmp_path):
    # `geardyn plot` titles name the fixed speed of the sweep; a sweep over the speed
    # itself (the e_r x speed grid) names none.
    from geardyn.plot.sweep import operating_point_text

    one, _, grid = sweeps
    assert operating_point_text(one) == "800 r/min"
    assert operating_point_text(grid) == ""
    from geardyn.plot.sweep import plot_sweep, sweep_axes

    assert sweep_axes(one, "bifurcation", "y1").get_title() == "Bifurcation diagram, 800 r/min"
    assert sweep_axes(one, "waterfall", "y1").get_title() == "3-D frequency spectrum, 800 r/min"
    assert sweep_axes(grid, "map").get_title() == "Motion type (numbers: period n)"
    assert bifurcation(one, "y1").get_title() == "Bifurcation diagram"  # the plain axes function is unchanged
    plt.close("all")
    assert plot_sweep(one, "waterfall", tmp_path / "w.png").exists()


@pytest.mark.parametrize("n", [2, PHASE_PIECE + 1, 5 * PHASE_PIECE + 7, 1000])
def test_the_phase_portrait_pieces_are_the_whole_curve_coloured_by_their_first_time(n):
    # the pieces of PHASE_PIECE segments, each sharing its last sample with the next: together
    # exactly the samples in order; each coloured by its first sample's time, the colour bar over the span
    t = np.linspace(2.0, 3.0, n)
    x, v = np.cos(7 * t), np.sin(5 * t)
    fig, ax = plt.subplots()
    lc = draw_phase(ax, x, v, t, "t (s)")
    pieces = lc.get_segments()
    assert all(len(q) <= PHASE_PIECE + 1 for q in pieces)
    assert all(np.array_equal(a[-1], b[0]) for a, b in zip(pieces, pieces[1:]))
    curve = np.concatenate([q[:-1] for q in pieces[:-1]] + [pieces[-1]])
    assert np.array_equal(curve, np.column_stack([x, v]))
    assert np.array_equal(lc.get_array(), t[np.arange(0, n - 1, PHASE_PIECE)])
    assert lc.get_clim() == (2.0, 3.0)
    plt.close(fig)
