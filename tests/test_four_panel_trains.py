"""Four-panel figures that fit a gear train: spans named in seconds and revolutions of
a body, a spectrum axis that holds every listed peak, labels clear of each other and
of every title, smooth phase portraits from a dense re-integration, and a Poincare
map that is never empty (an observable without a velocity against its time derivative)."""

import dataclasses
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

import geardyn  # noqa: E402
from geardyn.analysis import portrait as PT  # noqa: E402
from geardyn.model import compiled, facts  # noqa: E402
from geardyn.plot import style as S  # noqa: E402
from geardyn.plot.analysis import dominant_period, four_panel  # noqa: E402
from geardyn.analysis.spectrum import train_bases  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SPAN = re.compile(r"\(([-+.\deE]+) s, ([-+.\deE]+) revolutions of (\w[\w ]*)")


@pytest.fixture(scope="module")
def two_stage():
    an = geardyn.analyze(geardyn.load_system(EXAMPLES / "gearbox_two_stage.toml"), transient_revolutions=20,
                         samples=30, lyapunov_periods=0)
    fig = four_panel(an)
    fig.canvas.draw()
    yield an, fig
    plt.close(fig)


@pytest.fixture(scope="module")
def stage_force(tmp_path_factory):
    text = (EXAMPLES / "planetary_stage.toml").read_text()
    path = tmp_path_factory.mktemp("stage") / "stage.toml"
    path.write_text(text.replace("[planetary.sun_planet]\n", "[planetary.sun_planet]\ner = 1e-6\n"))
    coord = "mesh_force[planetary[0].sun_planet[0]]"
    an = geardyn.analyze(geardyn.load_system(path), transient_revolutions=5, samples=40, lyapunov_periods=0, coord=coord)
    fig = four_panel(an)
    fig.canvas.draw()
    yield an, fig
    plt.close(fig)


def _span(title):
    m = SPAN.search(title.replace("\n", " "))
    assert m, title
    return float(m.group(1)), float(m.group(2)), m.group(3)


def test_waveform_states_its_span_in_seconds_and_revolutions(two_stage):
    an, fig = two_stage
    p = an.steady.params
    seconds, revs, body = _span(fig.axes[0].get_title())
    assert body == "motor"
    assert revs == pytest.approx(seconds / facts(p).revolution_period, rel=2e-3)  # 3 digits shown
    # the dominant excitation is mesh 0 (its harmonics hold the largest lines): 5 of its periods
    f_m0 = dict(((k, n), f) for k, n, f in train_bases(p))[("f_m", "mesh 0")]
    assert dominant_period(an) == pytest.approx(1 / f_m0, rel=1e-12)
    assert seconds == pytest.approx(5 / f_m0, rel=2e-3)
    line = fig.axes[0].get_lines()[0]
    assert np.ptp(line.get_xdata()) == pytest.approx(5 / f_m0, rel=1e-9)


def test_seed_waveform_shows_revolutions_of_gear_1():
    an = geardyn.analyze(geardyn.presets.zhou2015(), transient_revolutions=20, samples=12, lyapunov_periods=0)
    fig = four_panel(an)
    seconds, revs, body = _span(fig.axes[0].get_title())
    # f_r carries the largest line at the preset (2.86e-5 m against 2.85e-6 m at f_m)
    assert body == "gear 1" and revs == pytest.approx(5.0) and seconds == pytest.approx(0.375)
    assert "12 points" in fig.axes[3].get_title()
    plt.close(fig)


def test_spectrum_axis_holds_every_listed_peak_and_names_them(two_stage):
    an, fig = two_stage
    ax = fig.axes[1]
    assert len(an.peaks) == 8
    assert max(pk.frequency for pk in an.peaks) <= ax.get_xlim()[1]
    texts = [t.get_text() for t in ax.texts]
    assert texts == [pk.label for pk in an.peaks[:5]]
    assert "f_m(mesh 0)" in texts and "?" not in texts


def _boxes(fig, artists):
    r = fig.canvas.get_renderer()
    return [(a, a.get_window_extent(r)) for a in artists if a.get_visible() and a.get_text()]


@pytest.mark.parametrize("case", ["two_stage", "stage_force"])
def test_no_label_collides_with_a_title_or_another_label(case, request):
    an, fig = request.getfixturevalue(case)
    fig.canvas.draw()
    panels = fig.axes[:4]
    named = [fig._suptitle] + [ax.title for ax in panels] + [ax.yaxis.label for ax in fig.axes] + \
        [ax.xaxis.label for ax in fig.axes]
    boxes = _boxes(fig, named)
    for i, (a, ba) in enumerate(boxes):
        for b, bb in boxes[i + 1:]:
            assert not ba.overlaps(bb), f"{a.get_text()!r} overlaps {b.get_text()!r}"
    width, height = fig.bbox.width, fig.bbox.height
    for a, ba in boxes:  # nothing off the figure
        assert ba.x0 >= 0 and ba.y0 >= 0 and ba.x1 <= width and ba.y1 <= height, a.get_text()
    spec = panels[1]
    peak_boxes = _boxes(fig, spec.texts)
    for i, (a, ba) in enumerate(peak_boxes):
        assert spec.bbox.x0 <= ba.x0 and ba.x1 <= spec.bbox.x1 and ba.y1 <= spec.bbox.y1, a.get_text()
        for b, bb in peak_boxes[i + 1:]:
            assert not ba.overlaps(bb), f"{a.get_text()!r} overlaps {b.get_text()!r}"


def _turning_99(ax, x, y):
    """The 99th percentile of the angle (deg) between consecutive segments on screen."""
    pts = ax.transData.transform(np.column_stack([x, y]))
    d = np.diff(pts, axis=0)
    d = d[np.hypot(*d.T) > 1e-9]
    a = np.arctan2(d[:, 1], d[:, 0])
    return float(np.degrees(np.percentile(np.abs((np.diff(a) + np.pi) % (2 * np.pi) - np.pi), 99)))


def _portrait_curve(ax) -> np.ndarray:
    """The phase portrait's samples (x, y), in order: its pieces, each sharing its last sample with the next."""
    pieces = [lc for lc in ax.collections if isinstance(lc, LineCollection)][0].get_segments()
    return np.concatenate([q[:-1] for q in pieces[:-1]] + [pieces[-1]])


def test_phase_portrait_is_smooth(two_stage):
    an, fig = two_stage
    ax = fig.axes[2]
    x, y = _portrait_curve(ax).T
    smooth = _turning_99(ax, x, y)
    # measured 8.5 deg from the dense stretch; the analysis' own series (32 samples per mesh
    # period) turns by 169 deg between segments at the same percentile: a jagged polygon
    st, c = an.steady, an.coord
    v = PT.partner(st.params, c)
    kc, _ = S.scale(st.params, c)
    kv, _ = S.scale(st.params, v)
    coarse = _turning_99(ax, kc * st[c][:2000], kv * st[v][:2000])
    assert smooth < 20.0 < coarse, (smooth, coarse)


def test_mesh_force_is_drawn_against_its_rate(stage_force):
    an, fig = stage_force
    c = an.coord
    assert PT.partner(an.steady.params, c) is None  # no mesh_force_dot channel
    portrait, section = fig.axes[2], fig.axes[3]
    assert portrait.get_ylabel().startswith("d/dt") and portrait.get_ylabel().endswith("(N/s)")
    assert len(_portrait_curve(portrait)) > 10_000
    assert "(40 points," in section.get_title()
    pts = section.get_lines()[0]
    assert len(pts.get_xdata()) == 40 and np.all(np.isfinite(pts.get_ydata()))
    # the default series resolves the stage's 13 kHz mesh mode (timescales.series_per_mesh): no aliasing
    assert "aliased" not in fig.axes[1].get_title()


def test_the_aliasing_of_a_coarse_series_is_named(stage_force):
    # the same run sampled at 32 per mesh period (Nyquist 12 kHz): the 13 kHz ringing folds, and the title says so
    an, _ = stage_force
    coarse = geardyn.analyze(an.steady.params, transient_revolutions=5, samples=40, lyapunov_periods=0, coord=an.coord,
                             series_per_mesh=32)
    fig = four_panel(coarse)
    try:
        assert "aliased" in fig.axes[1].get_title()
    finally:
        plt.close(fig)


def test_flow_rate_against_velocities_and_a_difference_quotient():
    p = geardyn.presets.zhou2015().replace(er=3e-5)
    st = geardyn.steady_state(p, transient_revolutions=20, samples=4)
    m = compiled(p)
    t_eval = st.final_time + np.linspace(0, 0.01, 401)
    t, x, _ = m.integrate_dop853(np.ascontiguousarray(st.final_state), st.final_time, float(t_eval[-1]),
                                 t_eval=t_eval, rtol=1e-12)
    # states and observables with a velocity channel: the rate is that channel
    dy1 = PT.values(p, t, x, "dy1")
    assert np.max(np.abs(PT.rate(p, t, x, "y1") - dy1)) <= 1e-8 * np.max(np.abs(dy1))  # measured 2.5e-10
    dd = PT.values(p, t, x, "delta_dot")
    assert np.max(np.abs(PT.rate(p, t, x, "delta") - dd)) <= 2e-6 * np.max(np.abs(dd))  # measured 2.4e-7
    # the mesh force (no velocity): against a central difference of the re-integrated force,
    # away from the stiffness switches where the force jumps
    h = 2e-7
    wanted = np.sort(np.r_[t_eval[1:-1] - h, t_eval[1:-1] + h])
    tp, xp, _ = m.integrate_dop853(np.ascontiguousarray(st.final_state), st.final_time, float(t_eval[-1]) + h,
                                   t_eval=wanted, rtol=1e-13)
    rows = np.searchsorted(tp, wanted)  # the outputs may hold the start as well
    assert np.allclose(tp[rows], wanted, rtol=0, atol=1e-15)
    f = PT.values(p, tp[rows], xp[rows], "mesh_force")
    quotient = (f[1::2] - f[0::2]) / (2 * h)
    rate = PT.rate(p, t[1:-1], x[1:-1], "mesh_force")
    breaks = compiled(p).time_breaks(float(t[0]), float(t[-1]), max_count=100_000)
    far = np.min(np.abs(t[1:-1, None] - np.asarray(breaks)[None, :]), axis=1) > 10 * h
    assert far.sum() > 300
    err = np.max(np.abs(rate[far] - quotient[far])) / np.max(np.abs(quotient[far]))
    assert err < 2e-6, err  # measured 2.5e-7 (the quotient's own O(h^2) error)


def test_an_empty_section_is_an_error(two_stage):
    an, _ = two_stage
    st = an.steady
    empty = dataclasses.replace(st, t_section=np.zeros(0), poincare=np.zeros((0, st.poincare.shape[1])))
    with pytest.raises(geardyn.ParameterError, match="no Poincare points of 'pinion1.y'"):
        four_panel(dataclasses.replace(an, steady=empty))


def test_sweep_figures_draw_not_settled_points_in_their_own_colour():
    from geardyn.plot.sweep import bifurcation, classification_map
    from geardyn.sweep.run import MOTION_CODES

    code = MOTION_CODES["not settled"]
    p = geardyn.presets.zhou2015()
    one = geardyn.sweep(p, "er", [0.0, 2e-5, 4e-5], transient_revolutions=2, samples=6, workers=1)
    one["motion"][1] = code
    ax = bifurcation(one, "y1")
    names = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "not settled" in names
    colours = {matplotlib.colors.to_hex(ln.get_color()) for ln in ax.get_lines()}
    assert matplotlib.colors.to_hex(S.MOTION_COLORS[code]) in colours
    assert len(set(S.MOTION_COLORS.values())) == len(S.MOTION_COLORS)  # one colour per class
    plt.close(ax.figure)
    grid = geardyn.sweep(p, ("er", "speed_rpm"), ([0.0, 4e-5], [600.0, 800.0]), spectrum=False,
                         transient_revolutions=2, samples=6, workers=1)
    grid["motion"][0, 0] = code
    ax = classification_map(grid)
    assert "not settled" in [t.get_text() for t in ax.get_legend().get_texts()]
    mesh = ax.collections[0]
    rgba = mesh.cmap(mesh.norm(code))
    assert matplotlib.colors.to_hex(rgba) == matplotlib.colors.to_hex(S.MOTION_COLORS[code])
    plt.close(ax.figure)
