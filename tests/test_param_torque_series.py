"""Measured torque histories of a parameter set (docs/model.md, "Drives and loads"):
`drive_series` / `load_series` in place of the laws' harmonic parts.

- the core's torque is scipy's interpolant of the samples (both sides, both interpolations);
- a series sampling the harmonic driving torque Tdm + Tdr sin(w1 t + phi_d) reproduces the
  8-DOF model's response to the harmonic torque up to the interpolation error times the
  quasi-static share of the mesh, falling as h^2 (linear) and h^4 (cubic); the 2-DOF model too;
- the samples of a linear series are the integrator's time breaks, a cubic one has none;
- constant series: the static mesh force is the torque over the base radius (through the ratio),
  and the run-mean mesh force follows the mean torque (the drive side's momentum balance);
  a fluctuating series' static equilibrium is that of its mean;
- each bad input (non-monotonic time, a gap, NaN, a run longer than the series, a bad
  combination with the laws, a bad path) is a ParameterError naming the field, the value and
  what is allowed; at the CLI exit 2 without a traceback; relative paths of a parameter file
  count from its folder; a series runs in simulate, analyze and sweep.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn import GearParams
from geardyn.cli import main
from geardyn._rules import show
from geardyn.errors import ParameterError
from geardyn.model import compiled
from geardyn.series_reader import interpolant, series_mean

pytestmark = pytest.mark.filterwarnings("ignore::geardyn.errors.DriftWarning")  # a history is no periodic excitation


def write_csv(path: Path, t, v, header: str = "time,torque") -> Path:
    path.write_text(header + "\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, v)))
    return path


def linear_pair(**changes) -> GearParams:
    """The seed's pair made linear and well damped, at 20 r/min (1/3 Hz): no backlash, constant
    stiffness, no eccentricity or transmission-error fluctuation, bearing and mesh damping
    ratios about 0.1. Its elastic modes (the lowest, the bearings', near 160 Hz) lie far above
    the sampling rates used (<= 16 Hz), so the mesh force follows a torque quasi-statically."""
    return GearParams(speed_rpm=20.0, stiffness="constant", er=0.0, b=0.0, rho1=0.0, rho2=0.0,
                      cx1=2e4, cy1=2e4, cx2=2e4, cy2=2e4, cm=3e4, **changes)


def observed(p: GearParams, times, name: str, x=None) -> np.ndarray:
    """The observable `name` of the core model at `times` (at the state `x`, default the static equilibrium)."""
    m = compiled(p)
    x = np.asarray(geardyn.static_equilibrium(p) if x is None else x)
    obs = m.observe(np.asarray(times, dtype=float), np.tile(x, (len(times), 1)))
    return obs[:, list(m.info()["observable_names"]).index(name)]


@pytest.mark.parametrize("interpolation", ["linear", "cubic"])
def test_the_core_torques_are_scipys_interpolants(tmp_path, interpolation):
    """Uneven samples of irregular histories on both sides: the core's driving and load torque
    at 3001 times (between and on the samples) are scipy's interpolants of the same samples."""
    rng = np.random.default_rng(5)
    t = np.cumsum(rng.uniform(0.5, 1.5, 80)) * 1e-2
    t -= t[0]
    d = 400.0 + 40.0 * rng.standard_normal(t.size)
    ld = -0.5 * (400.0 + 40.0 * rng.standard_normal(t.size))  # given with the other sign: load_scale = -2
    p = GearParams(Tdm=0.0, Tdr=0.0, Tlm=0.0, Tlr=0.0, drive_series=str(write_csv(tmp_path / "d.csv", t, d)),
                   load_series=str(write_csv(tmp_path / "l.csv", t, ld)), load_scale=-2.0,
                   drive_interpolation=interpolation, load_interpolation=interpolation)
    times = np.concatenate([np.linspace(t[0], t[-1], 3001), t])
    x = np.zeros(16)  # at rest: the load law's torque is its series' value
    for name, v in (("T_drive", d), ("T_load", -2.0 * ld)):
        got = observed(p, times, name, x)
        want = interpolant(t, v, interpolation)(times)
        # measured: 1.1e-13 (linear), 1.7e-13 (cubic) N m on values of ~400 N m
        assert np.max(np.abs(got - want)) < 1e-12, name


def _harmonic_drive(p: GearParams, t):
    return p.Tdm + p.Tdr * np.sin(p.w1 * t + p.phi_d)


def _sampled(tmp_path: Path, p: GearParams, per_revolution: int, interpolation: str, span: float) -> GearParams:
    """`p` with its harmonic driving torque replaced by its samples, `per_revolution` a revolution over `span`."""
    n = round(span / p.revolution_period * per_revolution)
    t = np.linspace(0.0, span, n + 1)
    csv = write_csv(tmp_path / f"sine_{per_revolution}.csv", t, _harmonic_drive(p, t))
    return p.replace(Tdm=0.0, Tdr=0.0, drive_series=str(csv), drive_interpolation=interpolation)


@pytest.mark.parametrize("interpolation, order", [("linear", 2), ("cubic", 4)])
def test_a_sampled_harmonic_torque_reproduces_the_harmonic_response_to_the_interpolation_error(
        tmp_path, interpolation, order):
    """The same start state, the run [0, 2 T1] inside the series' span [0, 3 T1], the mesh force
    over the second revolution. Below the elastic modes the mesh force takes a driving torque
    with the share of the inertia behind the mesh, ((J2 + Jl) / rb2^2) / M / rb1 (M the rigid
    mode's mass on the line of action): the response error is the torque's interpolation error
    times it, and falls with the sampling as h^2 (linear) and h^4 (cubic)."""
    p = linear_pair()
    t1 = p.revolution_period
    x0 = geardyn.static_equilibrium(p)
    te = np.linspace(t1, 2 * t1, 1201)
    ref = np.asarray(geardyn.simulate(p, t_end=2 * t1, x0=x0, t_eval=te, rtol=1e-10).mesh_force).ravel()
    dense = np.linspace(t1, 2 * t1, 24001)
    mass = (p.Jd + p.J1) / p.rb1**2 + (p.J2 + p.Jl) / p.rb2**2
    share = (p.J2 + p.Jl) / p.rb2**2 / mass / p.rb1  # 5 /m for the seed's equal gears
    errs = []
    for n in (12, 24, 48):  # samples a revolution: h = T1 / n, 4 ... 16 Hz
        s = _sampled(tmp_path, p, n, interpolation, 3 * t1)
        torque_err = float(np.max(np.abs(observed(s, dense, "T_drive", x0) - _harmonic_drive(p, dense))))
        tr = geardyn.simulate(s, t_end=2 * t1, x0=x0, t_eval=te, rtol=1e-10)
        errs.append(float(np.max(np.abs(np.asarray(tr.mesh_force).ravel() - ref))))
        # measured e_F / (share e_T): linear 1.0003, 1.0031, 1.019; cubic 1.0003, 1.0014, 1.0026 (quasi-static;
        # the finest linear one starts to feel the bearing modes through the kinks' harmonics)
        assert 0.995 < errs[-1] / (share * torque_err) < 1.04, (n, errs[-1], torque_err)
    got = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    # measured: linear 49.4, 12.8, 3.27 N (orders 1.95, 1.97); cubic 0.304, 0.0185, 1.15e-3 N (4.03, 4.01)
    assert all(abs(r - order) < 0.1 for r in got), got


def test_the_torsional_model_takes_the_series_too(tmp_path):
    """The 2-DOF model of the same set: a cubic series of its driving torque reproduces its
    response (the share of gear b, J2 / rb2^2 / M / rb1) to the interpolation error."""
    p = linear_pair(model="torsional2", mesh_damping="always")
    t1 = p.revolution_period
    x0 = geardyn.static_equilibrium(p)
    te = np.linspace(t1, 2 * t1, 601)
    ref = np.asarray(geardyn.simulate(p, t_end=2 * t1, x0=x0, t_eval=te, rtol=1e-10).mesh_force).ravel()
    s = _sampled(tmp_path, p, 24, "cubic", 3 * t1)
    dense = np.linspace(t1, 2 * t1, 24001)
    torque_err = float(np.max(np.abs(observed(s, dense, "T_drive", x0) - _harmonic_drive(p, dense))))
    got = np.asarray(geardyn.simulate(s, t_end=2 * t1, x0=x0, t_eval=te, rtol=1e-10).mesh_force).ravel()
    share = p.J2 / p.rb2**2 / (p.J1 / p.rb1**2 + p.J2 / p.rb2**2) / p.rb1
    ratio = float(np.max(np.abs(got - ref))) / (share * torque_err)
    # measured: 0.9975 (3.7e-3 N m of torque error, 0.0185 N of mesh force)
    assert 0.99 < ratio < 1.01, ratio


def test_the_samples_of_a_linear_series_are_time_breaks(tmp_path):
    p = linear_pair()
    span = 3 * p.revolution_period
    lin = _sampled(tmp_path, p, 11, "linear", span)  # 11 a revolution: no sample on a stiffness switch below
    t = np.linspace(0.0, span, 34)
    # constant stiffness: the samples inside the span are all the breaks there are
    assert np.array_equal(compiled(lin).time_breaks(0.0, span), t[1:])
    assert compiled(_sampled(tmp_path, p, 11, "cubic", span)).time_breaks(0.0, span).size == 0
    # with the seed's rectangular stiffness: its switches and the samples together
    rect = lin.replace(stiffness="rectangular")
    both = compiled(rect).time_breaks(0.0, span)
    alone = compiled(rect.replace(drive_series="", Tdm=400.0, Tdr=300.0)).time_breaks(0.0, span)
    want = np.union1d(alone, t[1:])
    want = want[np.concatenate([[True], np.diff(want) > 1e-9])]  # a sample on a switch (each revolution) is one break
    assert both.size == want.size and np.allclose(both, want, rtol=0, atol=1e-12)


def test_constant_series_balance_through_the_ratio_and_the_mean_mesh_force_follows_the_mean_torque(tmp_path):
    """Unequal gears (z2 = 40, ratio 2), a constant driving series of 404 N m and a constant load
    series of 808 N m, the mesh excited (harmonic stiffness, transmission error) but never
    leaving contact (a smooth force for the quadrature of its mean). The static
    mesh force is 404 N m / rb1 = 808 N m / rb2; over a run the drive side's momentum balance
    (Jd + J1) ... : mean F = (mean T_d - (Jd dth_d + J1 dth1)|_0^T / T) / rb1 holds, and the run
    is the one of the harmonic laws with the same constants."""
    t = np.linspace(0.0, 1.0, 11)
    pair = GearParams(z2=40, rb2=0.2, m2=200.0, J2=4.0, rho1=0.0, rho2=0.0, stiffness="harmonic", er=5e-6, Tdr=0.0,
                      Tlr=0.0)
    harmonic = pair.replace(Tdm=404.0, Tlm=808.0)
    s = pair.replace(Tdm=0.0, Tlm=0.0, drive_series=str(write_csv(tmp_path / "d.csv", t, 404.0 + 0 * t)),
                     load_series=str(write_csv(tmp_path / "l.csv", t, 808.0 + 0 * t)), load_interpolation="cubic")
    # measured: 1.1e-16 relative (scipy's integral of the constant)
    assert s.series_mean("drive") == pytest.approx(404.0, rel=1e-15)
    assert s.series_mean("load") == pytest.approx(808.0, rel=1e-15)
    x = geardyn.static_equilibrium(s)
    # the static force (mean stiffness, mean transmission error) read from the state; measured: 3.3e-16 relative
    assert observed(s.replace(stiffness="constant", er=0.0), [0.0], "mesh_force", x)[0] == pytest.approx(4040.0, rel=2e-15)
    # the harmonic laws' equilibrium: measured 3.3e-19 apart (states of 1e-5 m and rad)
    assert np.max(np.abs(np.asarray(x) - geardyn.static_equilibrium(harmonic))) < 1e-17
    tr = geardyn.simulate(s, t_end=0.9, samples_per_mesh=256, rtol=1e-11)
    trh = geardyn.simulate(harmonic, t_end=0.9, samples_per_mesh=256, rtol=1e-11)
    f, fh = np.asarray(tr.mesh_force).ravel(), np.asarray(trh.mesh_force).ravel()
    assert np.ptp(f) > 100.0 and tr.stats["contact_losses"] == 0  # the mesh is excited, in contact throughout
    # measured: 2.6e-6 N on ~4000 N, 2800 N peak to peak (the series' values round differently from the constant
    # by ulps, and the adaptive steps follow)
    assert np.max(np.abs(f - fh)) < 1e-5
    names = list(tr.state_names)
    v = lambda k: tr.x[:, names.index(k)]  # noqa: E731
    span = tr.t[-1] - tr.t[0]
    run_mean = np.trapezoid(f, tr.t) / span
    momentum = pair.Jd * (v("dth_d")[-1] - v("dth_d")[0]) + pair.J1 * (v("dth1")[-1] - v("dth1")[0])
    # measured: 2.6e-8 relative, the trapezoidal mean of the sampled force (256 samples a mesh period; 4.1e-7 with
    # 64, 1.6e-9 with 1024: the quadrature's h^2)
    assert run_mean == pytest.approx((404.0 - momentum / span) / 0.1, rel=1e-7)
    # and so the mean torque over the radius, up to the run's rigid acceleration: measured 6.5e-5 off
    assert run_mean == pytest.approx(404.0 / 0.1, rel=1e-4)


def test_a_fluctuating_series_static_equilibrium_is_that_of_its_mean(tmp_path):
    """A noisy history: the static mesh force is its mean (the interpolant's integral over the
    span, from scipy) over rb1; the load must balance that mean through the ratio, and the
    error otherwise names the load torque that does."""
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 2.0, 401)
    v = 380.0 + 30.0 * np.sin(9.0 * t) + 8.0 * rng.standard_normal(t.size)
    csv = str(write_csv(tmp_path / "m.csv", t, v))
    for interpolation in ("linear", "cubic"):
        mean = series_mean(t, v, interpolation)
        base = GearParams(z2=40, rb2=0.2, m2=200.0, J2=4.0, stiffness="constant", er=0.0, rho1=0.0, rho2=0.0, Tdm=0.0, Tdr=0.0,
                          drive_series=csv, drive_interpolation=interpolation, Tlm=800.0)
        with pytest.raises(ParameterError, match=r"invalid parameter 'Tlm' = 800 N m: allowed Tlm = \(mean of "
                                                 r"drive_series\) rb2 / rb1 = 76\d\.\d+ N m"):
            geardyn.static_equilibrium(base)
        p = base.replace(Tlm=2.0 * mean)
        assert p.series_mean("drive") == mean
        # measured: 2.9e-15 (linear), 2.0e-15 (cubic) relative (the core's mean is scipy's integral to round-off)
        assert observed(p, [0.37], "mesh_force")[0] == pytest.approx(mean / 0.1, rel=1e-14)


# ---- bad inputs: a ParameterError naming the field, the value and what is allowed ----

GOOD = "time,torque\n" + "".join(f"{i * 0.01!r},{400.0 + i % 3}\n" for i in range(101))
#: Its mean (N m): the linear interpolant's integral over [0, 1] s, from scipy.
GOOD_MEAN = series_mean(np.arange(101) * 0.01, 400.0 + np.arange(101) % 3, "linear")


def _series_set(tmp_path: Path, text: str = GOOD, **changes) -> GearParams:
    csv = tmp_path / "tq.csv"
    csv.write_text(text)
    return GearParams(**{"Tdm": 0.0, "Tdr": 0.0, "drive_series": str(csv), "Tlm": GOOD_MEAN, **changes})


@pytest.mark.parametrize("edit, msg", [
    (lambda s: s.replace("0.05,", "0.01,", 1), "line 7: the time 0.01 s is not after 0.04 s (line 6): allowed strictly "
                                                  "increasing times"),
    (lambda s: s.replace("0.05,402.0", "0.05,nan", 1), "line 7: the torque is nan: allowed a finite number (N m"),
    (lambda s: s.replace("0.05,402.0", "0.05,", 1), "line 7: the torque is empty: allowed a finite number (N m) in every"),
    (lambda s: "\n".join(l for i, l in enumerate(s.splitlines()) if not 20 <= i < 60) + "\n",
     "line 21: a gap: the time jumps from 0.18 s to 0.59 s, 41 times the median spacing 0.01 s: allowed spacings up to "
     "10 times the median"),
    (lambda s: s.splitlines()[0] + "\n" + s.splitlines()[1] + "\n", "1 sample: allowed at least 2 (linear interpolation)"),
])
def test_bad_series_files_name_the_field_the_file_the_line_and_what_is_allowed(tmp_path, edit, msg):
    with pytest.raises(ParameterError) as e:
        _series_set(tmp_path, edit(GOOD))
    text = str(e.value)
    assert text.startswith(f"invalid parameter 'drive_series' = '{tmp_path / 'tq.csv'}'") and msg in text, text
    assert "\n" not in text


@pytest.mark.parametrize("changes, msg", [
    ({"drive": "speed"}, "invalid parameter 'drive_series' = '{csv}' with drive = 'speed': allowed '' (a prescribed "
                         "speed has no driving torque"),
    ({"Tdm": 400.0}, "invalid parameter 'Tdm' = 400.0 (N m) with drive_series: allowed 0 (the series gives the whole "
                     "driving torque in place of Tdm + Tdr sin(w1 t + phi_d); drive_scale multiplies it)"),
    ({"Tdr": 300.0}, "invalid parameter 'Tdr' = 300.0 (N m) with drive_series: allowed 0"),
    ({"load_series": "{csv}", "Tlm": 400.0}, "invalid parameter 'Tlm' = 400.0 (N m) with load_series: allowed 0"),
    ({"load_scale": -1.0}, "invalid parameter 'load_scale' = -1.0: allowed 1.0 without load_series"),
    ({"load_variable": "torque"}, "invalid parameter 'load_variable' = 'torque': allowed '' without load_series"),
    ({"drive_variable": "missing"}, "line 1: the header has no column 'missing' (drive_variable): allowed one of "
                                    "'torque'"),
    ({"drive_interpolation": "spline"}, "invalid parameter 'drive_interpolation' = 'spline': allowed one of 'linear', "
                                        "'cubic'"),
    ({"load": "quadratic", "Tlm": 0.0, "Tlr": 0.0, "load_series": "{csv}", "load_scale": -1.0},
     "invalid parameter 'load_series' = '{csv}' with load = 'quadratic': its mean is -400.995 N m: allowed a series of "
     "mean > 0 N m"),
    ({"drive_series": "tq.txt"}, "invalid parameter 'drive_series' = 'tq.txt': allowed '' (none) or a path to a CSV "
                                 "file (columns time in s, torque in N m), a NetCDF (.nc) file or a Zarr (.zarr) store"),
    ({"drive_series": "{missing}"}, "invalid parameter 'drive_series' = '{missing}': the file does not exist (a "
                                    "relative path counts from the parameter file's folder"),
])
def test_bad_combinations_and_paths_name_the_field_the_value_and_what_is_allowed(tmp_path, changes, msg):
    csv, missing = str(tmp_path / "tq.csv"), str(tmp_path / "missing.csv")
    changes = {k: v.format(csv=csv, missing=missing) if isinstance(v, str) else v for k, v in changes.items()}
    with pytest.raises(ParameterError) as e:
        _series_set(tmp_path, **changes)
    # a message shows a value as `_rules.show` does (a long temporary path cut to 80 characters)
    want = msg.replace("'{csv}'", "{csv_shown}").format(csv=csv, missing=missing, csv_shown=show(csv))
    assert want in str(e.value), str(e.value)


def test_a_run_longer_than_the_series_is_refused(tmp_path):
    p = _series_set(tmp_path)
    with pytest.raises(ParameterError, match=r"the run from 0\.0 s to 1\.5 s leaves drive_series '.*tq\.csv', which "
                                             r"spans 0\.0 to 1\.0 s: allowed t_end <= 1\.0 s"):
        geardyn.simulate(p, t_end=1.5)
    # the core refuses it too (a run that does not pass through simulate), also a start before it
    x = np.asarray(geardyn.static_equilibrium(p))
    with pytest.raises(ParameterError, match=r"'t_end' = 1\.5 s: allowed a run inside \[0, 1\] s"):
        compiled(p).integrate_dop853(x, 0.0, 1.5)
    with pytest.raises(ParameterError, match=r"leaves drive_series .*: allowed t0 >= 0\.0 s"):
        geardyn.simulate(p, t0=-0.1, t_end=0.5)
    assert len(geardyn.simulate(p, t_end=1.0).t) > 10  # the whole span is allowed


# ---- parameter files, the command line, analyze and sweep ----

def test_a_relative_path_in_a_parameter_file_counts_from_its_folder_and_the_cli_runs_it(tmp_path, monkeypatch, capsys):
    sub = tmp_path / "data"
    sub.mkdir()
    (sub / "tq.csv").write_text("# a measured driving torque\n" + GOOD)
    toml = sub / "p.toml"
    toml.write_text(f'drive_series = "tq.csv"\nTdm = 0.0\nTdr = 0.0\nTlm = {GOOD_MEAN!r}\n')
    monkeypatch.chdir(tmp_path)
    p = geardyn.load_params(toml)
    assert p.drive_series == str(sub / "tq.csv") and p.series_mean("drive") == GOOD_MEAN
    again = tmp_path / "again.toml"  # written back, it names the same file
    p.to_toml(again)
    assert geardyn.load_params(again) == p
    out = tmp_path / "o.nc"
    assert main(["simulate", "--params", str(toml), "--t-end", "0.5", "--out", str(out)]) == 0
    assert out.exists()
    capsys.readouterr()
    # --set takes a path from the working folder
    assert main(["simulate", "--set", "drive_series=data/tq.csv", "--set", "Tdm=0", "--set", "Tdr=0", "--set",
                 f"Tlm={GOOD_MEAN!r}", "--t-end", "0.2", "--out", str(tmp_path / "o2.nc")]) == 0
    capsys.readouterr()


@pytest.mark.parametrize("args, msg", [
    (["simulate", "--params", "bad.toml", "--t-end", "0.5"], "line 7: the torque is nan"),
    (["simulate", "--params", "p.toml", "--t-end", "1.5"], "allowed t_end <= 1.0 s"),
    (["simulate", "--set", "drive_series=nothere.csv", "--set", "Tdm=0", "--set", "Tdr=0", "--t-end", "0.5"],
     "the file does not exist"),
    (["simulate", "--params", "p.toml", "--set", "drive=speed", "--t-end", "0.5"], "with drive = 'speed': allowed ''"),
])
def test_bad_series_at_the_command_line_exit_2_without_a_traceback(tmp_path, monkeypatch, capsys, args, msg):
    (tmp_path / "tq.csv").write_text(GOOD)
    (tmp_path / "nan.csv").write_text(GOOD.replace("0.05,402.0", "0.05,nan", 1))
    (tmp_path / "p.toml").write_text(f'drive_series = "tq.csv"\nTdm = 0.0\nTdr = 0.0\nTlm = {GOOD_MEAN!r}\n')
    (tmp_path / "bad.toml").write_text(f'drive_series = "nan.csv"\nTdm = 0.0\nTdr = 0.0\nTlm = {GOOD_MEAN!r}\n')
    monkeypatch.chdir(tmp_path)
    assert main(args + ["--out", str(tmp_path / "o.nc")]) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1 and "Traceback" not in err, err


def test_a_series_runs_in_analyze_and_sweep(tmp_path):
    """The seed's pair at 800 r/min with a measured driving torque (its harmonic torque plus a
    slow wander, sampled at 2 kHz over 2 s): an analysis and a two-point sweep inside the span;
    one that leaves the span is refused by the core, naming the span."""
    t = np.linspace(0.0, 2.0, 4001)
    p0 = GearParams()
    v = _harmonic_drive(p0, t) + 20.0 * np.sin(2.0 * t)
    p = p0.replace(Tdm=0.0, Tdr=0.0, drive_series=str(write_csv(tmp_path / "d.csv", t, v)))
    p = p.replace(Tlm=p.series_mean("drive"))
    an = geardyn.analyze(p, transient_revolutions=4, samples=8, lyapunov_periods=10, both_methods=False)
    assert an.steady.poincare.shape == (8, 16) and np.all(np.isfinite(an.steady.poincare))
    ds = geardyn.sweep(p, "er", [2e-5, 3e-5], transient_revolutions=4, samples=4, workers=1, progress=False)
    assert list(ds["error"].values) == ["", ""] and np.all(np.isfinite(ds["poincare"].values))
    with pytest.raises(ParameterError, match=r"allowed a run inside \[0, 2\] s, the span of the model's time series"):
        geardyn.analyze(p, transient_revolutions=40, samples=8, lyapunov_periods=10, both_methods=False)


def test_without_a_series_the_core_record_is_the_old_one():
    """Series unset: the record the core builds from holds None for each series, every other
    field as before (tests/test_pinned.py checks the results to the bit)."""
    d = GearParams().core_dict()
    assert d["drive_series"] is None and d["load_series"] is None
    series = {"drive_series", "load_series"}
    assert {k: v for k, v in d.items() if k not in series} == {k: v for k, v in GearParams().to_dict().items()
                                                               if k not in series}


def test_off_balance_advice_with_a_series_names_what_may_change_and_balances_it(tmp_path):
    """A drive history with a linear load law off balance: the refusal advises the load torque
    or the history's scale, never Tdm (it must stay 0 beside a drive history); a load history:
    its scale or Tdm. Each advice, applied, balances the laws at speed_rpm."""
    t = np.linspace(0.0, 30.0, 31)
    drive = GearParams(Tdm=0.0, Tdr=0.0, Tlr=0.0, Tlm=300.0, load="linear", load_slope=50.0,
                       drive_series=str(write_csv(tmp_path / "d.csv", t, np.full(t.size, 400.0))))
    msg = geardyn.analysis.drift.off_operating_point(drive)
    assert msg is not None and "Tdm=" not in msg, msg
    want, scale = 400.0 * drive.rb2 / drive.rb1, 300.0 * drive.rb1 / drive.rb2 / 400.0
    assert f"Tlm={want:.10g}" in msg and f"drive_scale={scale:.10g}" in msg, msg
    assert geardyn.analysis.drift.off_operating_point(drive.replace(Tlm=want)) is None
    assert geardyn.analysis.drift.off_operating_point(drive.replace(drive_scale=scale)) is None
    load = GearParams(Tdm=400.0, Tdr=0.0, Tlm=0.0, Tlr=0.0, drive="linear", drive_slope=50.0,
                      load_series=str(write_csv(tmp_path / "l.csv", t, np.full(t.size, 300.0))))
    msg = geardyn.analysis.drift.off_operating_point(load)
    assert msg is not None and "Tlm=" not in msg, msg
    scale = 400.0 * load.rb2 / load.rb1 / 300.0
    assert f"load_scale={scale:.10g}" in msg and f"Tdm={300.0 * load.rb1 / load.rb2:.10g}" in msg, msg
    assert geardyn.analysis.drift.off_operating_point(load.replace(load_scale=scale)) is None
    assert geardyn.analysis.drift.off_operating_point(load.replace(Tdm=300.0 * load.rb1 / load.rb2)) is None
