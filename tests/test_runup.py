"""Run-up and run-down with order maps (geardyn.runup, geardyn runup, geardyn plot --kind order-map)
on a linear pair (no backlash loss: b = 0, constant mesh stiffness, a harmonic transmission error
e = e_r sin(z1 theta)), whose steady response is known in closed form: with the pinion's speed
prescribed the wheel rides on the mesh spring, m2 = J2 / rb2^2, and the dynamic mesh force at the
mesh frequency w = z1 W has the amplitude

    |F| = m2 w^2 e_r |km + i w cm| / |km - m2 w^2 + i w cm|

(from m2 y'' + cm y' + km y = m2 w^2 e, F = km y + cm y' plus the static force). Checked: the
natural frequency with the pinion held against the closed form and against geardyn.modes of the
same pair with an immovable pinion; the peak of the mesh order during a slow run-up at the speed
where the order meets that frequency, within the run-up's resolution, and the run-down's peak
mirrored about it; the order amplitude converging to the steady-state response as the run grows
longer; the order map's scaling against the same response; every variable's units and
long_name; the command line and its figure; bad input refused with one clear error."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import geardyn
from geardyn.cli import main
from geardyn.errors import OutputTooLarge, ParameterError
from geardyn.analysis.runup import held_modes, runup

KM, CM, J1, J2, RB1, RB2, Z1, Z2, ER = 2e8, 3578.0, 0.01, 0.4, 0.05, 0.1, 20, 40, 2e-6
M2 = J2 / RB2**2


def pair() -> geardyn.System:
    """The linear pair: damping ratio 0.020 of its 355.9 Hz mode (pinion held)."""
    return geardyn.System.from_dict({
        "gravity": False, "speed": {"body": "pinion", "rpm": 1000.0},
        "body": [{"name": "pinion", "kind": "gear", "J": J1, "base_radius": RB1, "teeth": Z1},
                 {"name": "wheel", "kind": "gear", "J": J2, "base_radius": RB2, "teeth": Z2}],
        "mesh": [{"gear_a": "pinion", "gear_b": "wheel", "km": KM, "cm": CM, "b": 0.0, "er": ER,
                  "stiffness": "constant"}],
        "torque": [{"body": "pinion", "mean": 50.0}, {"body": "wheel", "mean": -100.0}]})


def steady_force(rpm):
    """The closed-form steady amplitude of the mesh force at the mesh frequency (N)."""
    w = Z1 * 2 * np.pi * np.asarray(rpm) / 60.0
    return M2 * w**2 * ER * np.abs(KM + 1j * w * CM) / np.abs(KM - M2 * w**2 + 1j * w * CM)


F_N = math.sqrt(KM / M2) / (2 * math.pi)  # 355.88 Hz
RESONANCE_RPM = 60.0 * F_N / Z1  # 1067.6 r/min: the mesh order meets the mode


@pytest.fixture(scope="module")
def runs():
    s = pair()
    return {(rpm, T): runup(s, rpm=rpm, duration=T) for rpm in ((400.0, 2000.0), (2000.0, 400.0)) for T in (1.0, 4.0)}


def peak_rpm(ds) -> float:
    """The speed of the largest mesh-order amplitude, refined by a parabola through the window
    before and after it."""
    a = ds["order_amplitude"].isel(order=0).values
    s = ds["speed_rpm"].values
    i = int(np.nanargmax(a))
    y0, y1, y2 = a[i - 1], a[i], a[i + 1]
    return float(s[i] + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2) * (s[i + 1] - s[i]))


def speed_resolution(ds) -> float:
    """The run-up's frequency resolution (1 / window) as a speed of the mesh order (r/min)."""
    return 60.0 * json.loads(ds.attrs["runup_json"])["frequency_resolution_hz"] / Z1


def test_natural_frequency_with_the_pinion_held_against_closed_form_and_modes():
    s = pair()
    f = held_modes(s).frequencies_hz
    assert f.shape == (1,)
    # measured: 0 (closed form sqrt(km rb2^2 / J2) / 2 pi)
    assert abs(f[0] - F_N) < 1e-12 * F_N
    # geardyn.modes of the same pair with a pinion too heavy to move: the free pair's mode
    # sqrt(km (rb1^2 / J1 + rb2^2 / J2)) tends to the held one as J1 grows (1e-10 relative here)
    free = geardyn.modes(s.replace({"body.pinion.J": 1e9})).frequencies_hz
    elastic = free[free > 0]
    assert elastic.size == 1
    # measured: 5e-11 (the pinion's remaining rb1^2 / J1)
    assert abs(elastic[0] - f[0]) < 2e-10 * f[0]
    # and the train as it is (pinion free) has the higher free-free mode: the held mode is no copy of it
    assert geardyn.modes(s).frequencies_hz.max() > 1.1 * f[0]


@pytest.mark.parametrize("T", [1.0, 4.0])
def test_the_mesh_order_peaks_at_the_resonance_speed_and_the_run_down_mirrors_it(runs, T):
    up, down = runs[((400.0, 2000.0), T)], runs[((2000.0, 400.0), T)]
    res = float(up["resonance_speed_rpm"].isel(order=0, mode=0))
    # the resonance speed the dataset names is where the order line meets the mode
    assert abs(res - RESONANCE_RPM) < 1e-9 * RESONANCE_RPM
    p_up, p_down = peak_rpm(up), peak_rpm(down)
    d = speed_resolution(up)
    # measured: +34.0 / -30.1 r/min at T = 1 s (resolution 69.3), +13.3 / -11.2 at T = 4 s (34.6)
    assert abs(p_up - res) < d and abs(p_down - res) < d, (p_up, p_down, res, d)
    # mirrored: the response lags the sweep, so the up peak lies above the resonance and the
    # down peak below it, by about the same amount
    assert p_up > res > p_down
    # measured: 0.061 (T = 1 s), 0.084 (T = 4 s) of the distance between the two peaks
    assert abs((p_up - res) + (p_down - res)) < 0.25 * (p_up - p_down), (p_up, p_down)
    # the order map itself peaks on the order line at the natural frequency (within its resolution)
    om = up["order_map"]
    fr = json.loads(up.attrs["runup_json"])["frequency_resolution_hz"]
    i = int(np.nanargmax(up["order_amplitude"].isel(order=0).values))
    row = om.isel(speed_rpm=i)
    f_peak = float(row["frequency"][int(np.argmax(row.values))])
    # measured: 3.5 Hz off at both durations (resolution 23.1 and 11.5 Hz)
    assert abs(f_peak - F_N) < fr, (f_peak, F_N, fr)


def test_order_amplitude_converges_to_the_steady_response_as_the_run_grows_longer(runs):
    errs = {}
    for T in (1.0, 4.0):
        ds = runs[((400.0, 2000.0), T)]
        a = ds["order_amplitude"].isel(order=0).values
        want = steady_force(ds["speed_rpm"].values)
        errs[T] = float(np.nanmax(np.abs(a - want)) / want.max())
    # measured: 0.410 at T = 1 s, 0.177 at T = 4 s (the largest error, at the resonance: the
    # window's average over the peak and the lag of the build-up, both shrinking with the sweep rate)
    assert errs[4.0] < 0.6 * errs[1.0], errs
    assert errs[4.0] < 0.25, errs
    # away from the resonance the slow run-up reads the steady response closely
    ds = runs[((400.0, 2000.0), 4.0)]
    s = ds["speed_rpm"].values
    far = (np.abs(s - RESONANCE_RPM) > 0.3 * RESONANCE_RPM) & (ds["window_time"].values > 0.2)
    a = ds["order_amplitude"].isel(order=0).values[far]
    rel = np.abs(a / steady_force(s[far]) - 1.0)
    # measured: 4.7e-4 (1.6e-3 at T = 1 s)
    assert rel.max() < 2e-3, rel.max()


def test_the_order_map_reads_a_sinusoids_amplitude(runs):
    """The map's scaling (2 |X| / sum w, zero-padded FFT) against the steady response: the
    largest bin near the order line, away from the resonance, is the component's amplitude."""
    ds = runs[((400.0, 2000.0), 4.0)]
    s = ds["speed_rpm"].values
    f_line = Z1 * s / 60.0
    fr = json.loads(ds.attrs["runup_json"])["frequency_resolution_hz"]
    freq = ds["frequency"].values
    om = ds["order_map"].values
    sel = np.flatnonzero((np.abs(s - RESONANCE_RPM) > 0.3 * RESONANCE_RPM) & (ds["window_time"].values > 0.2))
    peaks = np.array([om[i][np.abs(freq - f_line[i]) < 2 * fr].max() for i in sel])
    rel = np.abs(peaks / steady_force(s[sel]) - 1.0)
    # measured: 0.0151 (the Hann scalloping of the 4x zero-padded bins and the chirp within the window)
    assert rel.max() < 0.03, rel.max()


def test_every_variable_has_units_and_long_name(runs):
    ds = runs[((400.0, 2000.0), 1.0)]
    for name, v in ds.variables.items():
        assert v.attrs.get("units"), name
        assert v.attrs.get("long_name"), name
    assert ds["order_map"].dims == ("speed_rpm", "frequency")
    assert ds["order_amplitude"].dims == ("speed_rpm", "order")
    assert ds["order_map"].attrs["units"] == "N" and ds["frequency"].attrs["units"] == "Hz"
    names = list(ds["order_name"].values)
    assert names[0] == "mesh[0] (pinion-wheel)" and "2x mesh[0] (pinion-wheel)" in names and "1x wheel" in names
    # the prescribed speed follows the linear profile: 400 r/min at 0, 2000 at the end
    sp = ds["reference_speed_rpm"].values
    assert abs(sp[0] - 400.0) < 1e-9 and abs(sp[-1] - 2000.0) < 1e-9


def test_command_line_run_up_and_its_order_map(tmp_path, capsys):
    f = tmp_path / "pair.toml"
    pair().to_toml(f)
    out, fig, fig2 = tmp_path / "r.nc", tmp_path / "r.png", tmp_path / "map.png"
    assert main(["runup", "--system", str(f), "--rpm", "400:2000", "--duration", "1", "--out", str(out),
                 "--plot", str(fig)]) == 0
    text = capsys.readouterr().out
    assert "resonance: mesh[0] (pinion-wheel) meets f1 = 355.88 Hz at 1067.6 r/min" in text
    assert main(["plot", str(out), "--kind", "order-map", "--out", str(fig2)]) == 0
    # without --kind, a run-up's file is named for what it is, with the kind that plots it
    assert main(["plot", str(out), "--out", str(tmp_path / "x.png")]) == 2
    assert "is a run-up result (geardyn runup), not a sweep store: plot it with --kind order-map" in capsys.readouterr().err
    import xarray as xr

    with xr.open_dataset(out) as ds:
        assert ds["order_map"].shape[0] == ds.sizes["speed_rpm"] > 10
    for p in (fig, fig2):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 20_000


@pytest.mark.parametrize("kw, words", [
    (dict(rpm=(1000.0, 1000.0), duration=1.0), ["'rpm'", "start = end"]),
    (dict(rpm=(500.0, 1000.0), duration=-1.0), ["'duration'", "-1.0", "> 0"]),
    (dict(rpm=(500.0, 1000.0), duration=1.0, profile="cubic"), ["'profile'", "'cubic'", "'linear'"]),
    (dict(rpm=(-5.0, 1000.0), duration=1.0), ["'rpm[0] (start)'", ">= 0"]),
    (dict(rpm=(500.0,), duration=1.0), ["'rpm'", "a pair (start, end)"]),
    (dict(rpm=(500.0, 1000.0), duration=1.0, channel="mesh_force[7]"), ["'channel'", "mesh_force[0]"]),
    (dict(rpm=(500.0, 1000.0), duration=1.0, window=1e-6), ["'window'", "16 samples"]),
])
def test_bad_input_is_one_clear_error(kw, words):
    with pytest.raises(ParameterError) as e:
        runup(pair(), **kw)
    msg = str(e.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, msg


def test_a_run_over_the_memory_budget_is_refused_before_it_starts():
    with pytest.raises(OutputTooLarge) as e:
        runup(pair(), rpm=(400.0, 2000.0), duration=100.0, max_output_bytes=1e6)
    assert "max_output_bytes" in str(e.value) and "shorter duration" in str(e.value)
    with pytest.raises(ParameterError, match="not a gear train"):
        runup(geardyn.presets.zhou2015(), rpm=(400.0, 2000.0), duration=1.0)


def test_command_line_errors_are_one_line(tmp_path, capsys):
    f = tmp_path / "pair.toml"
    pair().to_toml(f)
    for args in (["--rpm", "1000:1000", "--duration", "1"], ["--rpm", "400-2000", "--duration", "1"],
                 ["--rpm", "400:2000", "--duration", "1", "--profile", "cosine"]):
        rc = main(["runup", "--system", str(f), *args, "--out", str(tmp_path / "r.nc")])
        err = capsys.readouterr().err.strip()
        assert rc == 2 and err.startswith("geardyn: error:") and "\n" not in err and "Traceback" not in err, err
    assert not (tmp_path / "r.nc").exists()


def test_the_run_up_summary_names_every_orders_largest_response_strongest_first(tmp_path, capsys):
    # examples/gearbox_two_stage.toml from 1000 to 6000 r/min: the strongest response is the second
    # mesh's order (401 N near 4300 r/min), which the summary of the first order alone left out
    out = tmp_path / "box.nc"
    box = Path(__file__).resolve().parents[1] / "examples" / "gearbox_two_stage.toml"
    assert main(["runup", "--system", str(box), "--rpm", "1000:6000", "--duration", "0.5", "--quiet",
                 "--out", str(out)]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("largest ")]
    with xr.open_dataset(out) as ds:
        amp = ds["order_amplitude"].transpose("order", "speed_rpm").values
        names = list(ds["order_name"].values)
    read = [k for k in range(len(names)) if not np.all(np.isnan(amp[k]))]
    tops = sorted(((float(np.nanmax(amp[k])), names[k]) for k in read), reverse=True)
    assert len(lines) == len(read) and tops[0][1] == "mesh[1] (pinion2-wheel2)"
    for line, (top, name) in zip(lines, tops):
        assert line.startswith(f"largest {name} amplitude {top:.4g} N at ")
