"""Spectra of a gear train name every mesh frequency and body speed.

The bases come from the core's kinematics (`spectrum.train_bases`); here they are
checked against the tooth counts and the speed in the description, then the labels
of a synthetic record of known lines."""

import tomllib
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.analysis.spectrum import Spectrum, amplitude_spectrum, train_bases, with_train_bases

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def two_stage():
    return geardyn.load_system(EXAMPLES / "gearbox_two_stage.toml")


def _teeth(path):
    d = tomllib.loads(Path(path).read_text())
    return {b["name"]: b.get("teeth") for b in d["body"]}, d


def _bases(system):
    return {(kind, name): f for kind, name, f in train_bases(system)}


def test_bases_of_the_two_stage_gearbox_from_its_tooth_counts(two_stage):
    teeth, d = _teeth(EXAMPLES / "gearbox_two_stage.toml")
    meshes = d["mesh"]
    f_motor = d["speed"]["rpm"] / 60.0
    # independent kinematics: mesh 0 at z(gear_a) f(gear_a); the wheel shaft turns at z_a / z_b of it
    a0, b0 = meshes[0]["gear_a"], meshes[0]["gear_b"]
    f_m0 = teeth[a0] * f_motor
    f_wheel1 = f_motor * teeth[a0] / teeth[b0]
    a1, b1 = meshes[1]["gear_a"], meshes[1]["gear_b"]
    f_m1 = teeth[a1] * f_wheel1
    f_wheel2 = f_wheel1 * teeth[a1] / teeth[b1]
    b = _bases(two_stage)
    assert b[("f_m", "mesh 0")] == pytest.approx(f_m0, rel=1e-14)
    assert b[("f_m", "mesh 1")] == pytest.approx(f_m1, rel=1e-14)
    assert b[("f_r", "motor")] == pytest.approx(f_motor, rel=1e-14)
    assert b[("f_r", "wheel1")] == pytest.approx(f_wheel1, rel=1e-14)  # the shaft of wheel1 and pinion2
    assert b[("f_r", "wheel2")] == pytest.approx(f_wheel2, rel=1e-14)
    assert len(b) == 5  # bodies on one shaft are one speed


def test_planetary_stage_mesh_frequency_is_the_ring_teeth_times_the_carrier_speed():
    system = geardyn.load_system(EXAMPLES / "planetary_stage.toml")
    d = tomllib.loads((EXAMPLES / "planetary_stage.toml").read_text())
    f_c = d["speed"]["rpm"] / 60.0
    z_r, z_s, z_p = (d["planetary"][0][k]["teeth"] for k in ("ring", "sun", "planet"))
    b = _bases(system)
    # ring held: f_m = z_r f_c (Willis); sun at (1 + z_r / z_s) f_c; planets at |1 - z_r / z_p| f_c
    assert b[("f_m", "stage")] == pytest.approx(z_r * f_c, rel=1e-14)
    assert b[("f_r", "stage_sun")] == pytest.approx((1 + z_r / z_s) * f_c, rel=1e-14)
    assert b[("f_r", "stage_carrier")] == pytest.approx(f_c, rel=1e-14)
    assert b[("f_r", "stage_planet0")] == pytest.approx(abs(1 - z_r / z_p) * f_c, rel=1e-14)
    assert ("f_r", "stage_ring") not in b  # held: no speed


def test_lines_of_a_two_mesh_train_are_named(two_stage):
    b = _bases(two_stage)
    f_m0, f_m1 = b[("f_m", "mesh 0")], b[("f_m", "mesh 1")]
    f_motor, f_w1 = b[("f_r", "motor")], b[("f_r", "wheel1")]
    T = geardyn.model.facts(two_stage).poincare_period  # every line below is periodic in it
    n_per, periods = 4096, 20
    dt = T / n_per
    t = np.arange(n_per * periods) * dt
    lines = [(8 * f_m0, 1.0, "8f_m(mesh 0)"), (f_m0 + f_m1, 0.8, "f_m(mesh 0) + f_m(mesh 1)"),
             (f_m1 - 2 * f_w1, 0.6, "f_m(mesh 1) - 2f_r(wheel1)"), (f_m0 - 2 * f_m1, 0.5, "f_m(mesh 0) - 2f_m(mesh 1)"),
             (3 * f_w1, 0.4, "3f_r(wheel1)")]
    x = sum(a * np.sin(2 * np.pi * f * t + 0.3 * k) for k, (f, a, _) in enumerate(lines))
    s = with_train_bases(amplitude_spectrum(x, dt, f_r=f_motor, f_m=f_m0), two_stage)
    peaks = s.peaks(n=5)
    assert [p.label for p in peaks] == [lab for _, _, lab in lines]
    assert [p.amplitude for p in peaks] == pytest.approx([a for _, a, _ in lines], abs=1e-9)
    # a line no combination explains has no label ("?" where it is shown)
    assert s.label(f_w1 * 0.5 + 0.37 * s.df) == ""
    # f_m(mesh 0) - 2f_m(mesh 1) above is also 7 f_r(wheel1), and 30 f_r(wheel1) is
    # f_m(mesh 0) - f_m(mesh 1) exactly (53 - 23 teeth): the simpler name wins
    assert s.label(30 * f_w1) == "f_m(mesh 0) - f_m(mesh 1)"
    # the mesh frequency itself, not 19 f_r(motor)
    assert s.label(f_m0) == "f_m(mesh 0)" and s.label(f_motor) == "f_r(motor)"


def test_few_random_frequencies_are_explained(two_stage):
    # labels must mean something: at the resolution of a default analysis (100 periods) a
    # random frequency below 3 f_m is explained by some combination 7 % of the time
    # (measured 0.07 over 300 draws); the planetary stage, whose record does not resolve its
    # body speeds, 0.7 %.
    for path, limit in (("gearbox_two_stage.toml", 0.12), ("planetary_stage.toml", 0.03)):
        system = geardyn.load_system(EXAMPLES / path)
        bases = train_bases(system)
        df = 1.0 / (100 * geardyn.model.facts(system).poincare_period)
        fr = np.arange(0, 10 * max(f for _, _, f in bases), df)
        s = Spectrum(fr, np.zeros_like(fr), f_r=1.0, f_m=1.0, bases=bases)
        draws = np.random.default_rng(1).uniform(0, 3 * max(f for k, _, f in bases if k == "f_m"), 300)
        share = np.mean([s.label(f) != "" for f in draws])
        assert share < limit, (path, share)


def test_analysis_of_the_two_stage_gearbox_names_its_lines(two_stage):
    an = geardyn.analyze(two_stage, transient_revolutions=20, samples=30, lyapunov_periods=0)
    assert an.spectrum.bases == train_bases(two_stage)
    labels = [pk.label for pk in an.peaks]
    f_m0 = _bases(two_stage)[("f_m", "mesh 0")]
    for pk in an.peaks:  # period-1: every line is a harmonic of mesh 0 here, each named so
        k = round(pk.frequency / f_m0)
        assert pk.frequency == pytest.approx(k * f_m0, abs=an.spectrum.df)
        assert pk.label == (f"{k}f_m(mesh 0)" if k > 1 else "f_m(mesh 0)")
    assert "8f_m(mesh 0)" in labels or "4f_m(mesh 0)" in labels
    da = an.spectrum.to_xarray()
    assert da.attrs["f_m(mesh 1)"] == pytest.approx(_bases(two_stage)[("f_m", "mesh 1")])


def test_parameter_sets_keep_their_labels():
    p = geardyn.presets.zhou2015()
    assert train_bases(p) is None
    s = amplitude_spectrum(np.sin(np.linspace(0, 20 * np.pi, 400, endpoint=False)), 1e-3, f_r=p.f_r, f_m=p.f_m)
    assert with_train_bases(s, p) is s


def test_a_bearing_defects_lines_are_named_with_their_modulation():
    # the pair on balls with an inner-race spall (examples/pair_ball_bearing_defect.toml): BPFI 250 Hz,
    # the pinion at 50 Hz, the mesh at 1000 Hz; a synthetic record of the lines a defect gives
    s = geardyn.load_system(EXAMPLES / "pair_ball_bearing_defect.toml")
    bases = train_bases(s)
    assert ("f_b", "BPFI(bearing 0)", pytest.approx(250.0, rel=1e-12)) in bases
    assert ("f_s", "BPFI(bearing 0)|f_r(pinion)", pytest.approx(50.0, rel=1e-12)) in bases
    fs, n = 8000.0, 8000
    t = np.arange(n) / fs
    # (BPFI + f_r = 300 Hz is also 2 BPFO, the simpler name; the lines below have none simpler)
    lines = {250.0: "BPFI(bearing 0)", 200.0: "BPFI(bearing 0) - f_r(pinion)", 350.0: "BPFI(bearing 0) + 2f_r(pinion)",
             1250.0: "f_m(mesh 0) + BPFI(bearing 0)",
             1200.0: "f_m(mesh 0) + BPFI(bearing 0) - f_r(pinion)", 750.0: "f_m(mesh 0) - BPFI(bearing 0)"}
    sig = sum(np.cos(2 * np.pi * f * t) for f in lines)
    sp = with_train_bases(amplitude_spectrum(sig, 1 / fs), s)
    for f, want in lines.items():
        assert sp.label(f) == want, (f, sp.label(f))
    # a healthy bearing's spectrum names no BPFI line
    healthy = train_bases(geardyn.load_system(EXAMPLES / "pair_ball_bearings.toml"))
    assert not any("BPFI" in name for _, name, _ in healthy)
