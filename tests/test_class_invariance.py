"""One motion class per run, from the whole state (docs/analysis.md, "Classification"):
every plotted channel of the same run gets the same class; observables that jump at the
model's time discontinuities are read on one side of the jump at the section; a run that
has not settled is "not settled"; the exponent's interval and contradictions."""

from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.analysis.analyze import analyze, section_times_off_breaks, steady_state
from geardyn.analysis.classify import classify, lyapunov_significance, state_section
from geardyn.model import compiled, model_info

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

# A 4-planet stage of a slow wind rotor (15 r/min) with rectangular mesh stiffness, backlash and a
# transmission error on both stage meshes: the rotor drives the carrier, the sun a generator.
STAGE = """
gravity = false
[speed]
body = "rotor"
rpm = 15.0
[[body]]
name = "rotor"
kind = "rotor"
J = 4.0e6
[[body]]
name = "generator"
kind = "rotor"
J = 60.0
[[shaft]]
body_a = "rotor"
body_b = "ws_carrier"
kt = 5.0e8
ct = 5.0e5
[[shaft]]
body_a = "ws_sun"
body_b = "generator"
kt = 5.0e7
ct = 5.0e3
[[torque]]
body = "rotor"
mean = 1.5e6
[[torque]]
body = "generator"
mean = -262500.0
[[planetary]]
name = "ws"
planets = 4
[planetary.sun]
teeth = 21
base_radius = 0.19007692307692306
mass = 300.0
J = 6.0
kx = 0.0
ky = 0.0
[planetary.ring]
teeth = 99
base_radius = 0.896076923076923
mass = 2000.0
J = 1500.0
kx = 1e11
ky = 1e11
kt = 1e11
[planetary.carrier]
radius = 0.5857273294849029
mass = 3000.0
J = 800.0
kx = 2e9
ky = 2e9
cx = 4e4
cy = 4e4
[planetary.planet]
teeth = 39
base_radius = 0.353
mass = 500.0
J = 35.0
kr = 8e9
kt = 4e9
cr = 4e4
ct = 4e4
[planetary.sun_planet]
km = 8e9
cm = 1.5e5
b = 1e-4
pressure_angle_deg = 22.0
stiffness = "rectangular"
eps = 1.6
kd_ks = 1.5
er = 2e-5
[planetary.ring_planet]
km = 9e9
cm = 1.5e5
b = 1e-4
pressure_angle_deg = 22.0
stiffness = "rectangular"
eps = 1.7
kd_ks = 1.5
er = 1e-5
"""


@pytest.fixture(scope="module")
def stage(tmp_path_factory):
    path = tmp_path_factory.mktemp("stage") / "wind_stage.toml"
    path.write_text(STAGE)
    return geardyn.load_system(path)


def _classes(p, coords, **kw):
    out = {}
    for c in coords:
        an = analyze(p, coord=c, lyapunov_periods=0, **kw)
        d = an.classification.to_dict()
        out[c] = (d["label"], d["kind"], d["period"], d["distinct_points"])
    return out


def test_every_coordinate_of_the_seed_gets_the_same_class(preset):
    # a period-1 point (e_r = 1e-5 m) and the chaotic one (4.8e-5 m), states and an observable
    for er, kind in ((1e-5, "period-n"), (4.8e-5, None)):
        p = preset.replace(er=er, speed_rpm=800.0)
        got = _classes(p, ("y1", "dy1", "x2", "delta"), transient_revolutions=40, samples=40)
        assert len(set(got.values())) == 1, got
        if kind:
            assert next(iter(got.values()))[1] == kind


def test_every_coordinate_of_a_two_stage_reducer_gets_the_same_class():
    s = geardyn.load_system(EXAMPLES / "gearbox_two_stage.toml")
    got = _classes(s, ("pinion1.y", "delta[0]", "mesh_force[0]", "mesh_force[1]", "wheel2.th"), samples=30)
    assert len(set(got.values())) == 1, got


def test_every_coordinate_of_a_planetary_stage_gets_the_same_class(stage):
    coords = ("mesh_force[planetary[0].sun_planet[0]]", "delta[planetary[0].sun_planet[0]]",
              "mesh_force[planetary[0].ring_planet[2]]", "ws_sun.y", "generator.th")
    got = _classes(stage, coords, samples=30)
    assert len(set(got.values())) == 1, got
    label = next(iter(got.values()))[0]
    assert label.startswith("period-1"), got


def test_a_mesh_force_at_the_section_is_read_on_one_side_of_its_stiffness_switch(stage):
    # the stage's rectangular stiffness switches at the section times (phase 0 of the mesh
    # period): read at the raw times, round-off puts some points before and some after the jump
    st = steady_state(stage, samples=30, coords=("mesh_force[planetary[0].sun_planet[0]]",))
    t = st.t_section
    shifted = section_times_off_breaks(stage, t)
    assert np.any(shifted != t)  # some section times lie on a switch
    w = 1e-9 * model_info(stage)["mesh_period"]
    assert np.all(np.abs(shifted - t) <= 2 * w)  # moved by the window at most
    f = st.section("mesh_force[planetary[0].sun_planet[0]]")
    size = np.ptp(st["mesh_force[planetary[0].sun_planet[0]]"])
    # period-1: one point to round-off (measured 2e-7 of the force's range) ...
    assert np.ptp(f) <= 1e-5 * size, np.ptp(f) / size
    # section times off by round-off either way (t ~ 5 s: an ulp is 9e-16 s) read the same side
    # of the jump, while the raw times one ulp-scale step either side straddle it
    names = list(model_info(stage)["observable_names"])
    j = names.index("mesh_force[planetary[0].sun_planet[0]]")
    on = np.flatnonzero(shifted != t)
    eps = 1e-13 * np.maximum(np.abs(t[on]), 1.0)
    x = np.ascontiguousarray(st.poincare[on])
    early, late = (compiled(stage).observe(np.ascontiguousarray(tt), x)[:, j] for tt in (t[on] - eps, t[on] + eps))
    assert np.max(np.abs(late - early)) > 1e-2 * size  # the stiffness jump (measured 0.19 of the range)
    from geardyn.analysis.analyze import observe_at_section
    a, b = (observe_at_section(stage, tt, x)[:, j] for tt in (t[on] - eps, t[on] + eps))
    # both on the late side: the smooth change over the window, measured 2.2e-9 of the force
    assert np.allclose(a, b, rtol=1e-8, atol=0) and np.allclose(a, late, rtol=1e-8, atol=0)
    assert np.max(np.abs(a - early)) > 1e-2 * size


def test_state_section_removes_the_rigid_rotation_and_scales_each_state():
    # two states: a drifting rigid angle (removed by the projection) and a period-2 coordinate
    k = np.arange(20)
    pts = np.column_stack([0.3 * k, np.where(k % 2, 1.0, -1.0) * 2e-3])
    proj = np.array([[0.0, 0.0], [0.0, 1.0]])
    sp, size = state_section(pts, [1.0, 1e-3], proj, state_range=[100.0, 4e-3])
    assert np.all(sp[:, 0] == 0) and size[0] == 0 and size[1] == pytest.approx(4.0)
    assert classify(sp, scale=size).period == 2
    # without the projection the drift makes the points non-repeating
    sp2, size2 = state_section(pts, [1.0, 1e-3], None, state_range=[6.0, 4e-3])
    assert classify(sp2, scale=size2, K=0.0).period is None


def test_an_exponent_whose_interval_contains_zero_is_not_significant():
    # t(9) = 2.262: 21.3 +- 2.262 x 19 contains 0 (the NREL headline of the issue)
    assert lyapunov_significance(21.3, 19.0, period=0.1) == "not significant"
    assert lyapunov_significance(52.0, 3.8, period=0.075) == "positive"
    assert lyapunov_significance(-1.56, 0.1, period=0.075) == "negative"
    # two methods that disagree beyond their combined interval
    assert lyapunov_significance(50.0, 1.0, 0.075, other=10.0, other_stderr=1.0) == "not significant"
    assert lyapunov_significance(50.0, 1.0, 0.075, other=49.0, other_stderr=1.0) == "positive"
    cl = classify(np.random.default_rng(1).normal(size=(40, 2)), lyapunov=21.3, lyapunov_stderr=19.0, period=0.1)
    assert cl.lyapunov_significance == "not significant" and "not significant" in cl.headline
    assert f"+- {2.262 * 19:.2g}" in cl.lyapunov_text


def test_non_repeating_points_with_a_negative_exponent_are_a_contradiction_named_by_its_cause():
    # a closed curve of section points (two frequencies) with a significantly negative exponent:
    # the section is not a period of the motion
    k = np.arange(80)
    pts = np.column_stack([np.cos(2 * np.pi * 0.3819 * k), np.sin(2 * np.pi * 0.3819 * k)])
    cl = classify(pts, period=0.1, lyapunov=-3.0, lyapunov_stderr=0.2, aliasing="the section period 0.1 s is "
                  "not a common period of the excitations (188 s)")
    assert cl.kind == "quasi-periodic" and cl.contradiction
    assert "significantly negative" in cl.contradiction and "188 s" in cl.contradiction


def test_the_nrel_gearbox_analyzes_with_defaults(capsys):
    s = geardyn.presets.nrel_5mw_gearbox()
    lines = []
    an = analyze(s, announce=lines.append)
    # the section at the longest excitation period, with its reason; the transient from the slowest mode
    assert an.section.common is False and an.section.period == pytest.approx(max(geardyn.model.facts(s).excitation_periods))
    assert "188.4 s" in an.section.reason and "poincare_period" in an.section.reason
    # the slowest damped mode: wheel3's axial mode on its bearings' axial dampers (0.3869 1/s), at the
    # frequency of the undamped mode whose kinetic energy is in wheel3.z (32.43 Hz)
    assert an.transient.decay_rate == pytest.approx(0.3869, rel=1e-3)
    m = geardyn.modes(s)
    axial = int(np.argmax(m.kinetic_shares[:, m.dofs.index("wheel3.z")]))
    assert an.transient.mode_frequency == pytest.approx(m.frequencies_hz[axial], rel=1e-3)
    assert [ln.split(":")[0] for ln in lines] == ["section", "transient", "estimated cost"]
    # the preset has no excitation: its points repeat at the integration's noise
    assert an.classification.label == "period-1"
    assert an.classification.lyapunov_text is not None and "+-" in an.classification.lyapunov_text


def test_a_trains_series_resolves_its_fastest_mode_and_its_lines_are_named(stage):
    from geardyn.analysis import timescales

    # the stage's highest natural frequency (2498 Hz) against the series' Nyquist frequency
    top = timescales.highest_frequency(stage)
    M, K = (compiled(stage).linearization()[k] for k in ("M", "K"))
    w = np.sqrt(np.max(np.linalg.eigvalsh(np.linalg.inv(np.linalg.cholesky(M)) @ K
                                          @ np.linalg.inv(np.linalg.cholesky(M)).T)))  # symmetric form
    assert top == pytest.approx(w / (2 * np.pi), rel=1e-9)
    spm = timescales.series_per_mesh(stage)
    assert spm / 2 / model_info(stage)["mesh_period"] >= 1.25 * top
    an = analyze(stage, coord="mesh_force[planetary[0].sun_planet[0]]", samples=30, lyapunov_periods=0)
    # the mesh harmonics near the stage's modes (42 f_m at 1039.5 Hz) are named, none is '?'
    fm = 1 / model_info(stage)["mesh_period"]
    for pk in an.peaks[:5]:
        k = round(pk.frequency / fm)
        assert abs(pk.frequency - k * fm) < 1e-6 * fm and pk.label == f"{k}f_m(ws)" if k > 1 else "f_m(ws)"


def test_the_four_panel_tick_labels_of_a_mesh_force_do_not_touch(stage, tmp_path):
    from geardyn.plot.analysis import four_panel

    an = analyze(stage, coord="mesh_force[planetary[0].sun_planet[0]]", samples=20, lyapunov_periods=0)
    fig = four_panel(an)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    for ax in fig.axes:
        boxes = sorted((t.label1.get_window_extent(r) for t in ax.xaxis.get_major_ticks()
                        if t.label1.get_visible() and t.label1.get_text()), key=lambda b: b.x0)
        gaps = [b.x0 - a.x1 for a, b in zip(boxes, boxes[1:])]
        assert not gaps or min(gaps) > 0, (ax.get_title(), gaps)
