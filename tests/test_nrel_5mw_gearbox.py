"""The NREL 5 MW reference gearbox preset (examples/nrel_5mw_gearbox.toml, docs/gearboxes.md):
it loads as a preset and from its file; its ratios from the tooth counts against Nejad et al.
(2016) Table V; the geometry the file derives (base radii, working pressure angles, masses)
against the table's centre distances, pitch diameters and the file's stated formulas; rated
torques balanced; its modes computed (one rigid-body mode, finite positive frequencies, the
rigid mode turning the train as the ratios say)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import geardyn
from geardyn import ParameterError
from geardyn.analysis import timescales as ts
from geardyn.cli import main
from geardyn.cli.simulate import default_revolutions
from geardyn.model import model_info, params_of as ds_params
from geardyn.analysis.analyze import series_resolution
from geardyn.plot.response import response_axes
from geardyn.plot.sweep import bifurcation

FILE = Path(__file__).resolve().parents[1] / "examples" / "nrel_5mw_gearbox.toml"

#: Nejad et al. (2016), Table V: teeth (sun, planet, ring) / (pinion, wheel), the printed ratios.
TEETH_1, TEETH_2, TEETH_3 = (19, 17, 56), (18, 36, 93), (24, 95)
RATIOS_TABLE_V = (3.947, 6.167, 3.958)
RHO = 7830.0  # kg/m^3, assumption A4 of the file


@pytest.fixture(scope="module")
def gearbox() -> geardyn.System:
    return geardyn.presets.nrel_5mw_gearbox()


@pytest.fixture(scope="module")
def modes(gearbox):
    return geardyn.modes(gearbox)


def test_preset_is_the_example_file(gearbox):
    assert gearbox == geardyn.load_system(FILE)
    # the preset's file is package data; examples/ links to it (tests/test_presets_package_data.py)
    assert geardyn.presets.system_file("nrel_5mw_gearbox") == FILE.resolve()
    with pytest.raises(ParameterError, match="gear-train preset.*--system examples/nrel_5mw_gearbox.toml"):
        geardyn.presets.get("nrel_5mw_gearbox")
    with pytest.raises(ParameterError, match="did you mean 'nrel_5mw_gearbox'"):
        geardyn.presets.system("nrel_5mw_gearbx")


def test_ratio_is_the_product_of_the_stage_ratios(modes):
    r = modes.speed_ratios
    stage1 = 1 + TEETH_1[2] / TEETH_1[0]
    stage2 = 1 + TEETH_2[2] / TEETH_2[0]
    stage3 = TEETH_3[1] / TEETH_3[0]
    assert r["rotor"] == 1.0 and r["ps1_ring"] == 0.0 and r["ps2_ring"] == 0.0
    assert r["ps1_sun"] / r["ps1_carrier"] == pytest.approx(stage1, rel=1e-15)
    assert r["ps2_sun"] / r["ps2_carrier"] == pytest.approx(stage2, rel=1e-15)
    assert r["pinion3"] / r["wheel3"] == pytest.approx(stage3, rel=1e-15)
    assert r["generator"] == pytest.approx(stage1 * stage2 * stage3, rel=1e-14)
    # the printed ratios of Table V (three decimals) and "about 97" overall
    assert [round(x, 3) for x in (stage1, stage2, stage3)] == list(RATIOS_TABLE_V)
    assert 96.0 < r["generator"] < 97.5


def test_rated_torques_balance_and_give_5_mw(gearbox, modes):
    torques = {t["body"]: t["mean"] for t in gearbox.to_dict()["torque"]}
    w_rotor = 12.1 * 2 * math.pi / 60
    assert torques["rotor"] * w_rotor == pytest.approx(5e6, rel=1e-15)
    ratio = modes.speed_ratios["generator"]
    assert torques["rotor"] + ratio * torques["generator"] == pytest.approx(0.0, abs=1e-9 * torques["rotor"])


def test_geometry_against_table_v(gearbox):
    """The base radii and working pressure angles of the file give back Table V's centre
    distances (863, 584, 861 mm) and the helical stage's pitch diameters (341.183, 1350.517 mm)."""
    d = gearbox.to_dict()
    for st, a_w in zip(d["planetary"], (0.863, 0.584)):
        rs, rp, rr = st["sun"]["base_radius"], st["planet"]["base_radius"], st["ring"]["base_radius"]
        a_sp = math.radians(st["sun_planet"]["pressure_angle_deg"])
        a_rp = math.radians(st["ring_planet"]["pressure_angle_deg"])
        assert (rs + rp) / math.cos(a_sp) == pytest.approx(a_w, rel=1e-14)
        assert (rr - rp) / math.cos(a_rp) == pytest.approx(a_w, rel=1e-14)
        assert st["carrier"]["radius"] == a_w
    body = {b["name"]: b for b in d["body"]}
    alpha_t = math.atan(math.tan(math.radians(20.0)) / math.cos(math.radians(10.0)))
    for name, pitch_mm in (("pinion3", 341.183), ("wheel3", 1350.517)):
        assert 2e3 * body[name]["base_radius"] / math.cos(alpha_t) == pytest.approx(pitch_mm, abs=5e-4)
    a3 = math.radians(d["mesh"][0]["pressure_angle_deg"])
    assert (body["pinion3"]["base_radius"] + body["wheel3"]["base_radius"]) / math.cos(a3) == pytest.approx(0.861, rel=1e-14)


def _cylinder(r_out: float, r_in: float, width: float) -> tuple[float, float]:
    m = RHO * math.pi * (r_out**2 - r_in**2) * width
    return m, m / 2 * (r_out**2 + r_in**2)


def test_masses_follow_the_stated_estimate(gearbox):
    """Assumption A4 recomputed from Table V's tip, root and pitch diameters (mm) and face widths:
    the file's masses to the 6 digits it prints (J without the shaft halves of A8)."""
    d = gearbox.to_dict()
    mm = 1e-3
    cases = [  # (mass in the file, r_out, r_in, width)
        (d["planetary"][0]["sun"]["mass"], (978.839 + 798.061) / 4 * mm, 80 / 171 * 855.0 / 2 * mm, 0.491),
        (d["planetary"][0]["planet"]["mass"], (905.440 + 724.662) / 4 * mm, 80 / 153 * 765.0 / 2 * mm, 0.491),
        (d["planetary"][0]["ring"]["mass"], 1.2 * 2520.0 / 2 * mm, (2475.087 + 2677.507) / 4 * mm, 0.491),
        (d["planetary"][0]["carrier"]["mass"], 2.6 * 0.863 / 2, 1.4 * 0.863 / 2, 1.4 * 0.491),
        (d["planetary"][1]["sun"]["mass"], (432.845 + 341.845) / 4 * mm, 100 / 189 * 378.0 / 2 * mm, 0.550),
        (d["planetary"][1]["planet"]["mass"], (815.655 + 724.655) / 4 * mm, 95 / 189 * 756.0 / 2 * mm, 0.550),
        (d["planetary"][1]["ring"]["mass"], 1.2 * 1953.0 / 2 * mm, (1906.074 + 2000.574) / 4 * mm, 0.550),
        (d["planetary"][1]["carrier"]["mass"], 2.6 * 0.584 / 2, 1.4 * 0.584 / 2, 1.4 * 0.550),
    ]
    body = {b["name"]: b for b in d["body"]}
    cases += [(body["pinion3"]["mass"], (380.751 + 319.627) / 4 * mm, 1809 / 3086 * 341.183 / 2 * mm, 0.360),
              (body["wheel3"]["mass"], (1395.372 + 1334.248) / 4 * mm, 3385 / 9143 * 1350.517 / 2 * mm, 0.360)]
    for got, r_out, r_in, width in cases:
        # the file prints 6 significant digits: measured at most 2.6e-6 relative
        assert got == pytest.approx(_cylinder(r_out, r_in, width)[0], rel=1e-5)
    # a planet's J (no shaft on it): the cylinder's
    assert d["planetary"][0]["planet"]["J"] == pytest.approx(_cylinder(*cases[1][1:])[1], rel=1e-5)


def test_modes_are_computed(modes):
    f = np.asarray(modes.frequencies_hz)
    # DOFs: rotor, generator (th), wheel3, pinion3 (x, y, th), two stages of 3 (3 + 3) each
    # rotor, generator, wheel3 and pinion3 (x, y, th and, spatial, z, rx, ry), two stages of 3 + 3 members
    assert f.size == 1 + 1 + 6 + 6 + 2 * 3 * (3 + 3)
    assert np.all(np.isfinite(f))
    assert int(np.sum(modes.rigid)) == 1 and f[0] == 0.0 and np.all(f[1:] > 0.0)
    rigid = dict(zip(modes.dofs, modes.shapes[:, 0]))
    ratio = modes.speed_ratios["generator"]
    assert rigid["generator.th"] / rigid["rotor.th"] == pytest.approx(ratio, rel=1e-8)
    # the first elastic mode: the drivetrain's torsion, rotor against generator on the main shaft
    assert modes.dominant_element(1).startswith("shaft[0]")


def test_cli_modes_and_campbell_over_the_operating_range(tmp_path, capsys):
    import json

    from geardyn.cli import main

    out, fig = tmp_path / "modes.json", tmp_path / "campbell.png"
    assert main(["modes", "--system", str(FILE), "--speed", "6.9:12.1:27", "--json", str(out),
                 "--campbell", str(fig)]) == 0
    d = json.loads(out.read_text())
    assert len(d["frequencies_hz"]) == 50 and d["reference"] == "rotor"
    assert d["campbell"] and d["resonances"] and fig.read_bytes().startswith(b"\x89PNG")
    assert all(6.9 <= r["speed_rpm"] <= 12.1 for r in d["resonances"])


def test_campbell_labels_do_not_overlap(modes):
    """50 natural frequencies, most below 700 Hz: the labels of those in the diagram's range
    beside the axes are moved apart, none overlapping another (their drawn boxes). Nine speeds:
    the preset's gyroscopic modes are solved at each, and the labels sit at the reference speed's."""
    import matplotlib.pyplot as plt

    from geardyn.plot.campbell import campbell_axes

    c = geardyn.campbell(modes, np.linspace(6.9, 12.1, 9))
    ax = campbell_axes(c)
    fig = ax.figure
    fig.canvas.draw()
    boxes = sorted((t.get_window_extent() for t in ax.texts), key=lambda b: b.y0)
    assert len(boxes) == len([g for g in modes.clusters if not modes.rigid[g[0]]
                              and modes.frequencies_hz[g[0]] <= c.fmax_hz])
    assert all(a.y1 <= b.y0 + 1e-6 for a, b in zip(boxes, boxes[1:]))
    plt.close(fig)


def test_a_coordinate_that_does_not_move_has_no_spectral_lines(gearbox, tmp_path, capsys):
    # the preset has no time-varying excitation (constant mesh stiffness and torques, gravity off):
    # its steady state is the static equilibrium, so wheel3.y's spectrum is round-off. The analysis
    # lists no lines and says so; the series stays within its resolution of the static value
    an = geardyn.analyze(gearbox, lyapunov_periods=0)
    assert an.coord == "wheel3.y" and an.constant and an.peaks == []
    assert an.spectrum.peaks(8)  # the round-off's own maxima, which are not listed
    names = model_info(an.steady.params)["state_names"]
    x_static = geardyn.static_equilibrium(an.steady.params)[names.index("wheel3.y")]
    off = np.abs(np.asarray(an.steady["wheel3.y"]) - x_static).max()
    # measured: peak to peak 1.46e-15 m, 7.6e-16 m from the static value, resolution 6.0e-11 m (300 rtol
    # times the state scale of wheel3.y, the half backlash 2e-4 m, larger than |y| = 1.38e-4 m)
    scale = model_info(an.steady.params)["state_scale"][names.index("wheel3.y")]
    assert an.spread < 1e-13 and off < 1e-13
    assert an.resolution == pytest.approx(300 * 1e-9 * max(abs(x_static), scale), rel=1e-12)
    d = an.to_dict()
    assert d["peaks"] == [] and d["constant"] is True and d["peak_to_peak"] == an.spread
    assert "is constant" in an._repr_html_()
    assert main(["analyze", "--system", str(FILE), "--lyapunov-periods", "0", "--quiet", "--out", str(tmp_path / "a")]) == 0
    out = capsys.readouterr().out
    assert "leading peaks of wheel3.y: none, wheel3.y is constant (peak to peak " in out


def test_simulate_records_50_section_periods_of_a_slow_rotor_by_default(tmp_path, capsys):
    # 50 revolutions of the 12.1 r/min rotor are 248 s (7.2 GiB of outputs, refused): a train whose 50
    # revolutions record over a million outputs records 50 section periods (4.43 s here); the seed and
    # every other shipped example keep their 50 revolutions
    box = geardyn.presets.nrel_5mw_gearbox()
    rev = model_info(box)["revolution_period"]
    assert default_revolutions(box) * rev == pytest.approx(50 * ts.section(box).period, rel=1e-12)
    assert default_revolutions(geardyn.presets.zhou2015()) == 50.0
    assert default_revolutions(box, 5) == 50.0  # at 5 outputs per mesh period its 50 revolutions fit
    for name in ("pair", "planetary_stage", "gearbox_two_stage", "ross_geared_rotor"):
        assert default_revolutions(geardyn.load_system(FILE.parent / f"{name}.toml")) == 50.0
    out = tmp_path / "box.nc"
    assert main(["simulate", "--system", str(FILE), "--quiet", "--out", str(out)]) == 0
    t_end = float(capsys.readouterr().out.split(" to t = ")[1].split(" s")[0])
    assert t_end == pytest.approx(50 * ts.section(box).period, rel=1e-5) and out.exists()


def test_a_small_real_motion_above_the_resolution_keeps_its_line(gearbox):
    # a transmission error on the stage-3 mesh (er, m) moves wheel3.y in proportion: its line sits at
    # that mesh's frequency (the pinion's 24 teeth at the generator's speed) with an amplitude linear in
    # er (measured: 2.1036e-10 and 2.1035e-11 m; peak to peak 6.18e-10 and 6.18e-11 m against the
    # resolution 6.0e-11 m). Just above the resolution the line is kept; ten times below it, er = 1e-10,
    # the motion is within it and the coordinate is constant
    f_mesh = 24 * float(gearbox.value("speed.rpm")) * TEETH_3[1] / TEETH_3[0] * math.prod(
        (1 + t[2] / t[0]) for t in (TEETH_1, TEETH_2)) / 60.0
    amps = []
    for er in (1e-8, 1e-9):
        an = geardyn.analyze(gearbox.replace({"mesh.0.er": er}), lyapunov_periods=0)
        assert not an.constant and an.spread > an.resolution
        top = an.peaks[0]
        assert abs(top.frequency - f_mesh) < 0.01 * f_mesh, (top.frequency, f_mesh)
        amps.append(top.amplitude)
    assert amps[0] / amps[1] == pytest.approx(10.0, rel=1e-3)
    assert geardyn.analyze(gearbox.replace({"mesh.0.er": 1e-10}), lyapunov_periods=0).constant


def test_a_bifurcation_diagram_of_points_at_rest_spans_their_resolution(gearbox):
    # a speed sweep at rated torque: wheel3.y's section points differ by round-off only (1.1e-10 um over
    # 5 speeds from 8 to 12.1 r/min, measured). The diagram spans their resolution (6.0e-5 um either side) and says so,
    # instead of spreading the round-off over its whole height
    ds = geardyn.sweep(gearbox, "speed_rpm", [10.0, 12.1], samples=20, coords=("wheel3.y",), progress=False)
    ax = bifurcation(ds, "wheel3.y")
    pts = ds["poincare"].sel(coord="wheel3.y").values
    res = series_resolution(ds_params(ds), "wheel3.y", pts.ravel(), 1e-9)
    lo, hi = ax.get_ylim()
    assert np.ptp(pts) <= res and hi - lo == pytest.approx(2e6 * res, rel=1e-9)
    assert any("within the integration's resolution" in t.get_text() for t in ax.texts)
    plt.close(ax.figure)
    # its 13 meshes' K_v curves: each its own colour (a 20-colour palette past 8 elements)
    fig = response_axes([ds], "dynamic_factor")
    curves = [ln for ln in fig.axes[0].get_lines() if ln.get_marker() not in ("None", "", None)]  # not the markers of crossings
    assert len(curves) == 13 and len({(ln.get_color(), ln.get_marker(), ln.get_linestyle()) for ln in curves}) == 13
    plt.close(fig)
