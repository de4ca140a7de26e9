"""Measured load histories (docs/systems.md): a `[[torque]]` given as a time series.

- the core's interpolant against scipy's (`make_interp_spline` k = 1, `CubicSpline`
  not-a-knot) at arbitrary times, read from the right-hand side;
- a series that samples a sine reproduces the harmonic torque's response (the same pair
  with `amplitude` / `order` instead) to the interpolation error, which falls as h^2
  (linear) and h^4 (cubic);
- the samples of a linear series are the integrator's time breaks, a cubic one has none;
- the static balance: the static mesh force is the series' mean over the base radius (the
  pair, and the NREL 5 MW gearbox's stage torques), and the run-averaged mesh force follows
  the run-averaged torque (momentum balance of the pinion);
- each bad input (non-monotonic time, a gap, NaN, an empty field, too few samples, a run
  longer than the series) gets one line naming the file, the line and what is allowed; at
  the CLI exit 2, no traceback;
- NetCDF and Zarr series, a datetime coordinate; the example scripts at a tiny size.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import geardyn
from geardyn.cli import main
from geardyn.errors import ParameterError
from geardyn.model import compiled
from geardyn.system.series import GAP_FACTOR, interpolant, mean_torque

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

#: The sine the series sample: 50 + A sin(w t + PHASE) N m on the pinion (order 0.25 of 1000 r/min).
A, ORDER, PHASE = 5.0, 0.25, 0.3
W = 2 * math.pi * 1000 / 60 * ORDER  # rad/s, period 0.24 s
SPAN = 0.72  # s, the series' span (three periods)


def write_csv(path: Path, t, v, header: str = "time,torque") -> Path:
    path.write_text(header + "\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, v)))
    return path


def pair() -> geardyn.System:
    """The example pair, linear: no backlash, constant stiffness, its mesh mode at 5.0 kHz
    (k = 2e9 N/m, equivalent mass 2 kg), far above the sampling rates used (<= 333 Hz)."""
    return geardyn.load_system(EXAMPLES / "pair.toml").replace({"mesh.0.b": 0.0, "mesh.0.km": 2e9, "mesh.0.cm": 3000.0})


def harmonic() -> geardyn.System:
    return pair().replace({"torque.0.amplitude": A, "torque.0.order": ORDER, "torque.0.phase": PHASE})


def sine_series(tmp_path: Path, n: int, interpolation: str) -> geardyn.System:
    """The pair with the pinion's torque the sine sampled at n + 1 instants over SPAN."""
    t = np.linspace(0.0, SPAN, n + 1)
    csv = write_csv(tmp_path / f"sine_{n}.csv", t, 50.0 + A * np.sin(W * t + PHASE))
    return pair().replace({"torque.0.series": str(csv), "torque.0.mean": 0.0, "torque.0.interpolation": interpolation})


def core_torque(s: geardyn.System, times) -> np.ndarray:
    """The pinion's torque in the core at `times`: J times the pinion's acceleration at the
    state 0 (no deflection, no mesh force)."""
    m = compiled(s)
    names = m.info()["state_names"]
    k = names.index("pinion.dth")
    j = s.value("body.pinion.J")
    x = np.zeros(len(names))
    return np.array([j * m.rhs(float(t), x)[k] for t in times])


@pytest.mark.parametrize("interpolation", ["linear", "cubic"])
def test_the_core_interpolates_as_scipy(tmp_path, interpolation):
    """Uneven samples of an irregular signal: the core's torque at 3001 times (between and on
    the samples) is scipy's interpolant of the same samples."""
    rng = np.random.default_rng(7)
    t = np.cumsum(rng.uniform(0.5, 1.5, 60)) * 1e-3
    t -= t[0]
    v = 40.0 + 10.0 * rng.standard_normal(60)
    s = pair().replace({"torque.0.series": str(write_csv(tmp_path / "x.csv", t, v)), "torque.0.mean": 0.0,
                        "torque.0.interpolation": interpolation})
    times = np.concatenate([np.linspace(t[0], t[-1], 3001), t])
    got = core_torque(s, times)
    want = interpolant(t, v, interpolation)(times)
    # measured: 1.4e-14 (linear), 2.8e-14 (cubic) N m on values of ~40 N m
    assert np.max(np.abs(got - want)) < 1e-12


def _response_error(s: geardyn.System, x0, te, ref) -> float:
    tr = geardyn.simulate(s, t_end=float(te[-1]), x0=x0, t_eval=te, rtol=1e-13)
    return float(np.max(np.abs(np.asarray(tr.mesh_force).ravel() - ref)))


@pytest.mark.parametrize("interpolation, order", [("linear", 2), ("cubic", 4)])
def test_a_sampled_sine_reproduces_the_harmonic_response_to_the_interpolation_error(tmp_path, interpolation, order):
    """The same start state, the run [0, 0.48] s (two periods) inside the series' span
    [0, 0.72] s, the mesh force over its second period [0.24, 0.48] s. Below the mesh mode the mesh force takes the
    pinion's torque quasi-statically with the share J2 (r1 / r2) / (J1 r2 / r1 + J2 r1 / r2)
    / r1 = 1 / (2 r1) = 10 /m: the response error is the torque's interpolation error times it,
    and falls with the sampling as h^2 (linear) and h^4 (cubic)."""
    ref_sys = harmonic()
    x0 = geardyn.static_equilibrium(ref_sys)
    te = np.linspace(0.24, 0.48, 1201)
    tr = geardyn.simulate(ref_sys, t_end=0.48, x0=x0, t_eval=te, rtol=1e-13)
    ref = np.asarray(tr.mesh_force).ravel()
    dense = np.linspace(0.24, 0.48, 24001)
    exact = 50.0 + A * np.sin(W * dense + PHASE)
    share = 1.0 / (2 * ref_sys.value("body.pinion.base_radius"))
    errs, torque_errs = [], []
    for n in (60, 120, 240):  # h = 12, 6, 3 ms
        s = sine_series(tmp_path, n, interpolation)
        torque_errs.append(float(np.max(np.abs(core_torque(s, dense) - exact))))
        errs.append(_response_error(s, x0, te, ref))
    for e, et in zip(errs, torque_errs):
        # measured: e_F / (e_T / (2 r1)) = 0.9998 ... 1.031 (the response is the torque's error, quasi-static;
        # 1.031 at the smallest, 5e-6 N of 1000 N, where the integration error starts to show)
        assert 0.95 < e / (share * et) < 1.05, (e, et)
    got = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    # measured: linear 0.61, 0.153, 0.038 N (orders 1.99, 2.01); cubic 1.29e-3, 8.0e-5, 5.1e-6 N (4.01, 3.96)
    assert all(abs(r - order) < 0.1 for r in got), got


def test_the_samples_of_a_linear_series_are_time_breaks(tmp_path):
    lin = sine_series(tmp_path, 60, "linear")
    t = np.linspace(0.0, SPAN, 61)
    breaks = compiled(lin).time_breaks(0.0, SPAN)
    # every sample instant inside the span is a break of the integration
    assert np.array_equal(breaks, t[1:])
    assert compiled(sine_series(tmp_path, 60, "cubic")).time_breaks(0.0, SPAN).size == 0


def test_the_static_mesh_force_is_the_series_mean_over_the_base_radius(tmp_path):
    """The static equilibrium of a series torque is that of its time average (the interpolant's
    integral over its span, here from scipy), the load balancing it through the ratio 2."""
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 1.0, 201)
    v = 60.0 + 15.0 * np.sin(9.0 * t) + 5.0 * rng.standard_normal(t.size)
    for interpolation in ("linear", "cubic"):
        csv = write_csv(tmp_path / "m.csv", t, v)
        mean = float(interpolant(t, v, interpolation).integrate(0.0, 1.0))
        s = pair().replace({"torque.0.series": str(csv), "torque.0.mean": 0.0, "torque.0.interpolation": interpolation,
                            "torque.1.mean": -2.0 * mean})
        assert mean_torque(s, 0) == mean and mean_torque(s, 1) == -2.0 * mean
        x = geardyn.static_equilibrium(s)
        m = compiled(s)
        f = m.observe(np.array([0.0]), np.asarray(x)[None, :])[0][list(m.info()["observable_names"]).index("mesh_force[0]")]
        # measured: 1.1e-16 relative (the core's mean is scipy's integral to round-off)
        assert f == pytest.approx(mean / 0.05, rel=1e-12)


def test_unbalanced_series_names_the_torque_that_balances_it(tmp_path):
    t = np.linspace(0.0, 1.0, 11)
    csv = write_csv(tmp_path / "u.csv", t, 60.0 + 0 * t)
    s = pair().replace({"torque.0.series": str(csv), "torque.0.mean": 0.0})
    with pytest.raises(ParameterError, match=r"e\.g\. torque\[1\]\.mean = -120(\.0+\d*)? N m balances them"):
        geardyn.static_equilibrium(s)


@pytest.mark.filterwarnings("ignore::geardyn.errors.DriftWarning")  # the speed follows the history (no speed control)
def test_the_run_mean_mesh_force_follows_the_run_mean_torque(tmp_path):
    """A turbulent-like history on the pinion (a random walk, 200 samples over 0.6 s), the load
    balancing its mean: over the run, the pinion's momentum balance J1 (w(T) - w(0)) =
    int (T1 - r1 F) dt, so the mean mesh force is (mean torque - J1 dw / T) / r1, with the mean
    torque the integral of scipy's interpolant (independent of the core). The pair is driven by
    torques alone, so its speed wanders with the history; the run covers three quarters of it."""
    rng = np.random.default_rng(11)
    t = np.linspace(0.0, 0.6, 201)
    v = 50.0 + np.cumsum(rng.standard_normal(t.size)) * 0.05
    csv = write_csv(tmp_path / "walk.csv", t, v)
    f = interpolant(t, v, "linear")
    mean = float(f.integrate(0.0, 0.6) / 0.6)
    s = pair().replace({"torque.0.series": str(csv), "torque.0.mean": 0.0, "torque.1.mean": -2.0 * mean})
    tr = geardyn.simulate(s, t_end=0.45, samples_per_mesh=200, rtol=1e-12)  # three quarters of the span
    tt, force = tr.t, np.asarray(tr.mesh_force).ravel()
    names = list(tr.state_names)
    w = tr.x[:, names.index("pinion.dth")]
    j1, r1 = s.value("body.pinion.J"), s.value("body.pinion.base_radius")
    run_mean_force = np.trapezoid(force, tt) / (tt[-1] - tt[0])
    want = (float(f.integrate(tt[0], tt[-1])) - j1 * (w[-1] - w[0])) / (tt[-1] - tt[0]) / r1
    # measured: 6.4e-11 relative (the trapezoidal mean of the sampled force, 15 us apart)
    assert run_mean_force == pytest.approx(want, rel=1e-9)
    # and so the mean torque over the radius, up to the run's own mean and the rigid acceleration:
    # measured 7.1e-4 relative off (the pinion 1.6 rad/s slower at the end)
    assert run_mean_force == pytest.approx(mean / r1, rel=2e-3)


def test_the_nrel_gearbox_static_forces_follow_the_series_mean(tmp_path):
    """The NREL 5 MW gearbox with its rotor torque a series: the stage torques of the series'
    mean, as tests/test_wind_gearbox_study.py checks them for the rated torque."""
    s0 = geardyn.presets.nrel_5mw_gearbox()
    rated = s0.value("torque.0.mean")
    t = np.linspace(0.0, 10.0, 101)
    v = rated * (1.0 + 0.1 * np.sin(2.0 * t))
    csv = write_csv(tmp_path / "rotor.csv", t, v)
    mean = float(interpolant(t, v, "linear").integrate(0.0, 10.0) / 10.0)
    ratio = rated / -s0.value("torque.1.mean")
    s = s0.replace({"torque.0.series": str(csv), "torque.0.mean": 0.0, "torque.1.mean": -mean / ratio})
    m = compiled(s)
    names = list(m.info()["observable_names"])
    obs = m.observe(np.array([0.0]), np.asarray(geardyn.static_equilibrium(s))[None, :])[0]
    t_sun1 = mean / (1 + 56 / 19)
    t_sun2 = t_sun1 / (1 + 93 / 18)
    d = s.to_dict()
    want = {"mesh_force[planetary[0].sun_planet[0]]": t_sun1 / (3 * d["planetary"][0]["sun"]["base_radius"]),
            # the helical stage's force along its normal line: the transverse one over cos(beta_b)
            "mesh_force[0]": t_sun2 / (d["body"][2]["base_radius"] * math.cos(math.atan(
                math.tan(math.radians(d["mesh"][0]["helix_angle_deg"])) * math.cos(math.radians(d["mesh"][0]["pressure_angle_deg"])))))}
    for name, value in want.items():
        # measured: 1.3e-12 relative, as for the rated torque
        assert abs(obs[names.index(name)]) == pytest.approx(value, rel=1e-11), name


# ---- bad inputs: one line naming the file, the line and what is allowed ----

def _system_file(tmp_path: Path, csv_name: str, extra: str = "") -> Path:
    text = (EXAMPLES / "pair.toml").read_text().replace(
        'mean = 50.0                   # N m, drive', f'series = "{csv_name}"{extra}', 1)
    p = tmp_path / "sys.toml"
    p.write_text(text)
    return p


GOOD = "time,torque\n" + "".join(f"{i * 0.01!r},{50.0 + i % 3}\n" for i in range(101))


@pytest.mark.parametrize("edit, msg", [
    (lambda s: s.replace("0.05,", "0.01,", 1), "line 7: the time 0.01 s is not after 0.04 s (line 6): allowed "
                                                  "strictly increasing times"),
    (lambda s: s.replace("0.05,52.0", "0.05,nan", 1), "line 7: the torque is nan: allowed a finite number (N m"),
    (lambda s: s.replace("0.05,52.0", "0.05,", 1), "line 7: the torque is empty: allowed a finite number (N m) in every row"),
    (lambda s: s.replace("0.05,52.0", "0.05,5x", 1), "line 7: the torque '5x' is not a number"),
    (lambda s: s.replace("0.05,52.0\n", "0.05\n", 1), "line 7: 1 field: allowed at least 2 (the time in s, then the torque"),
    (lambda s: "\n".join(l for i, l in enumerate(s.splitlines()) if not 20 <= i < 60) + "\n",
     f"line 21: a gap: the time jumps from 0.18 s to 0.59 s, 41 times the median spacing 0.01 s: allowed spacings up "
     f"to {GAP_FACTOR:g} times the median"),
    (lambda s: s.splitlines()[0] + "\n" + s.splitlines()[1] + "\n", "1 sample: allowed at least 2 (linear interpolation)"),
])
def test_bad_series_files_are_one_line_naming_the_file_and_line(tmp_path, capsys, edit, msg):
    (tmp_path / "tq.csv").write_text(edit(GOOD))
    toml = _system_file(tmp_path, "tq.csv")
    with pytest.raises(ParameterError) as e:
        geardyn.load_system(toml)
    text = str(e.value)
    assert msg in text and f"torque[0].series '{tmp_path / 'tq.csv'}'" in text and "\n" not in text, text
    assert text.startswith(f"system file '{toml}', line 30:")  # the line of `series =` in the system file
    assert main(["system", "--check", str(toml)]) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1 and "Traceback" not in err


def test_a_run_longer_than_the_series_is_refused(tmp_path, capsys):
    (tmp_path / "tq.csv").write_text(GOOD)
    toml = _system_file(tmp_path, "tq.csv")
    s = geardyn.load_system(toml)  # the load balances 50.995 N m x 2 below
    s = s.replace({"torque.1.mean": -2.0 * mean_torque(s, 0)})
    with pytest.raises(ParameterError, match=r"the run from 0\.0 s to 1\.5 s leaves torque\[0\]\.series '.*tq\.csv', "
                                             r"which spans 0\.0 to 1\.0 s: allowed t_end <= 1\.0 s"):
        geardyn.simulate(s, t_end=1.5)
    # the core refuses it too (a run that does not pass through simulate)
    x = geardyn.static_equilibrium(s)
    with pytest.raises(ParameterError, match=r"'t_end' = 1\.5 s: allowed a run inside \[0, 1\] s, the span of the "
                                             r"model's time series"):
        compiled(s).integrate_dop853(np.asarray(x), 0.0, 1.5)
    bad = tmp_path / "run.toml"
    bad.write_text(toml.read_text().replace("mean = -100.0", f"mean = {-2.0 * mean_torque(s, 0)!r}"))
    assert main(["simulate", "--system", str(bad), "--t-end", "1.5", "--out", str(tmp_path / "o.nc")]) == 2
    err = capsys.readouterr().err
    assert "allowed t_end <= 1.0 s" in err and err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize("changes, msg", [
    ({"torque.0.mean": 5.0}, "invalid key 'torque[0].mean' = 5.0 (N m) with torque[0].series: allowed 0"),
    ({"torque.0.amplitude": 5.0}, "invalid key 'torque[0].amplitude' = 5.0 (N m) with torque[0].series: allowed 0"),
    ({"torque.0.interpolation": "spline"}, "invalid key 'torque[0].interpolation' = 'spline': allowed one of"),
    ({"torque.1.scale": 2.0}, "invalid key 'torque[1].scale' = 2.0: allowed only with torque[1].series"),
    ({"torque.0.series": "tq.txt"}, "invalid key 'torque[0].series' = 'tq.txt': allowed a path to a CSV file"),
    ({"torque.0.variable": "missing"}, "the header has no column 'missing' (torque.variable): allowed one of 'torque'"),
])
def test_bad_series_keys(tmp_path, changes, msg):
    csv = tmp_path / "tq.csv"
    csv.write_text(GOOD)
    s = pair().replace({"torque.0.series": str(csv), "torque.0.mean": 0.0, "torque.1.mean": -102.0})
    with pytest.raises(ParameterError) as e:
        s.replace(changes)
    assert msg in str(e.value), str(e.value)


def test_a_relative_series_path_counts_from_the_system_files_folder(tmp_path, monkeypatch):
    sub = tmp_path / "data"
    sub.mkdir()
    (sub / "tq.csv").write_text("# a comment line\n" + GOOD)
    toml = _system_file(sub, "tq.csv")
    monkeypatch.chdir(tmp_path)
    s = geardyn.load_system(toml)
    assert s.value("torque.0.series") == str(sub / "tq.csv")
    # written back, it still names the file
    again = tmp_path / "again.toml"
    s.to_toml(again)
    assert geardyn.load_system(again) == s


@pytest.mark.parametrize("store", ["nc", "zarr"])
def test_netcdf_and_zarr_series(tmp_path, store):
    """The same samples as a CSV, a NetCDF file and a Zarr store (with `variable` and a
    datetime coordinate): the same torque in the core; scale multiplies it."""
    t = np.linspace(0.0, 1.0, 101)
    v = 50.0 + 3.0 * np.sin(7.0 * t)
    csv = write_csv(tmp_path / "tq.csv", t, v)
    ds = xr.Dataset({"torque": ("time", v, {"units": "N m"}), "other": ("time", 0 * v)},
                    coords={"time": ("time", t, {"units": "s"})})
    path = tmp_path / f"tq.{store}"
    ds.to_netcdf(path) if store == "nc" else ds.to_zarr(path, consolidated=False)
    base = pair().replace({"torque.0.mean": 0.0, "torque.1.mean": -100.0})
    a = base.replace({"torque.0.series": str(csv)})
    b = base.replace({"torque.0.series": str(path), "torque.0.variable": "torque", "torque.0.scale": 2.0})
    times = np.linspace(0.0, 1.0, 77)
    assert np.array_equal(core_torque(b, times), 2.0 * core_torque(a, times))
    with pytest.raises(ParameterError, match=r"2 data variables \((torque, other|other, torque)\): allowed one, or name it by torque\.variable"):
        base.replace({"torque.0.series": str(path)})
    stamps = np.datetime64("2024-01-01T00:00:00") + (t * 1e9).astype("timedelta64[ns]")
    dt_path = tmp_path / f"dt.{store}"
    one = xr.Dataset({"torque": ("time", v)}, coords={"time": stamps})
    one.to_netcdf(dt_path) if store == "nc" else one.to_zarr(dt_path, consolidated=False)
    c = base.replace({"torque.0.series": str(dt_path)})
    assert np.allclose(core_torque(c, times), core_torque(a, times), rtol=0, atol=1e-12)
    nan = xr.Dataset({"torque": ("time", np.where(np.arange(101) == 40, np.nan, v))}, coords={"time": t})
    nan_path = tmp_path / f"nan.{store}"
    nan.to_netcdf(nan_path) if store == "nc" else nan.to_zarr(nan_path, consolidated=False)
    with pytest.raises(ParameterError, match=r"nan\.\w+', sample 40: the torque is nan: allowed a finite number"):
        base.replace({"torque.0.series": str(nan_path)})


# ---- the example scripts at a tiny size ----

def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_rotor_torque_history_has_its_kaimal_spectrum(tmp_path):
    """examples/make_rotor_torque.py: the history's variance is the sum of its spectral lines
    (Parseval: S_u(f_k) / D per line, dT/dV^2 on the torque) and near the band's integral of
    the Kaimal spectrum in closed form; its mean is the rated torque; it repeats; and the
    shipped examples/rotor_torque.csv is what the script writes with its defaults."""
    M = _load("make_rotor_torque")
    t, tq = M.rotor_torque()
    n, duration = t.size - 1, t[-1]
    f = np.arange(1, n // 2) / duration
    lines = M.DT_DV**2 * np.sum(M.kaimal(f)) / duration
    var = np.mean((tq[:-1] - M.T_RATED) ** 2)
    # measured: 0.0 relative (the inverse FFT's scaling)
    assert var == pytest.approx(lines, rel=1e-10)
    band = M.DT_DV**2 * M.band_variance(1 / duration, 0.5 / (t[1] - t[0]))
    # measured: 8.3 % above the integral (the lines at f_k = k / D sample a falling spectrum from its left)
    assert var == pytest.approx(band, rel=0.1)
    assert np.mean(tq[:-1]) == pytest.approx(M.T_RATED, rel=1e-12) and tq[-1] == tq[0]
    assert M.T_RATED == pytest.approx(3945990.3245924464, rel=1e-15)  # the toml's rated torque
    from geardyn.system.series import _read_csv
    ts, vs, _ = _read_csv("torque[0]", str(EXAMPLES / "rotor_torque.csv"), None)
    assert np.array_equal(ts, np.round(t, 2)) and np.max(np.abs(vs - tq)) <= 0.05 + 1e-9  # written to 0.1 N m
    assert M.main(["--out", str(tmp_path / "rt.csv"), "--duration", "60", "--plot", str(tmp_path / "s.png")]) == 0
    assert (tmp_path / "s.png").read_bytes().startswith(b"\x89PNG")
    assert len((tmp_path / "rt.csv").read_text().splitlines()) == 5 + 601


def test_rainflow_counts_the_astm_e1049_example():
    """ASTM E1049-85 (reapproved 2017), 5.4.4 and its Table 4: the load history -2, 1, -3, 5, -1,
    3, -4, 4, -2 counts ranges 3 (half a cycle), 4 (1.5), 6 (0.5), 8 (1), 9 (0.5)."""
    S = _load("torque_history_study")
    ranges, cumulative = S.load_spectrum(np.array([-2, 1, -3, 5, -1, 3, -4, 4, -2], dtype=float))
    assert list(ranges) == [9, 8, 6, 4, 3]
    assert list(np.diff(np.concatenate([[0.0], cumulative]))) == [0.5, 1.0, 0.5, 1.5, 0.5]


def test_the_torque_history_study_runs_at_a_tiny_size(tmp_path, capsys):
    S = _load("torque_history_study")
    out = tmp_path / "study"
    assert S.main(["--out", str(out), "--duration", "1", "--transient", "0.2", "--rate", "40"]) == 0
    for name in ("mesh_forces.png", "load_spectra.png"):
        assert (out / name).read_bytes().startswith(b"\x89PNG")
    rows = (out / "load_spectra.csv").read_text().splitlines()
    assert rows[0] == "mesh,range_N,cycles" and len(rows) > 5
    text = capsys.readouterr().out
    assert "stage 3 (parallel)" in text and "rotor speed" in text
    # the generator's mean torque balances the series' mean through the ratio
    s = S.gearbox()
    assert -s.value("torque.1.mean") * S.RATIO == pytest.approx(mean_torque(s, 0), rel=1e-15)
    assert S.main(["--out", str(out), "--duration", "1"]) == 2  # an existing folder without --overwrite
