"""Inputs checked first, resources bounded, Ctrl-C honoured (reliability audit,
items 7, 8, 9, 11, 12): every case fails with one clear line before any
integration starts and before any file is written."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import geardyn
from geardyn import _core
from geardyn.cli import main
from geardyn.errors import GeardynError, IntegrationError, Interrupted, OutputTooLarge, ParameterError


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "geardyn.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=120)


def one_line_error(r, rc=2):
    assert r.returncode == rc, r.stderr
    assert "Traceback" not in r.stderr
    assert r.stderr.count("\n") == 1, r.stderr
    return r.stderr


# ---- item 11/12: the CLI refuses before integrating or writing -------------------------------------------------

CLI_CASES = [
    (["analyze", "--rtol", "2", "--out", "d"], "'rtol' = 2.0"),
    (["analyze", "--rtol", "0", "--out", "d"], "'rtol' = 0.0"),
    (["simulate", "--speed", "5e-324"], "'speed_rpm' = 5e-324"),
    (["simulate", "--speed", "2.9e307"], "'speed_rpm' = 2.9e+307"),
    (["analyze", "--speed", "5e-324", "--out", "d"], "'speed_rpm'"),
    (["simulate", "--coord", "foo", "--plot", "pp"], "invalid coordinate 'foo'"),
    (["simulate", "--coord", "y1"], "--coord"),
    (["simulate", "--t-end", "0.1", "--revolutions", "3"], "--t-end and --revolutions"),
    (["simulate", "--set", "er=1e-5", "--set", "er=2e-5"], "--set er is given twice"),
    (["simulate", "--speed", "900", "--set", "speed_rpm=800"], "--speed and --set speed_rpm"),
    (["simulate", "--save-every", "3"], "--save-every applies to --method rk4"),
    (["simulate", "--method", "rk4", "--rtol", "1e-6"], "--rtol applies to --method auto or dop853 or rodas"),
    (["simulate", "--samples-per-mesh", "0"], "'samples_per_mesh' = 0"),
    (["simulate", "--max-output", "lots"], "--max-output"),
    (["simulate", "--set", "er=1e100"], "'er' = 1e+100"),
    (["simulate", "--revolutions", "1", "--out", "afile/run.nc"], "--out 'afile/run.nc'"),
    (["simulate", "--revolutions", "1", "--plot", "afile/figs"], "--plot 'afile/figs'"),
    (["analyze", "--out", "afile/an"], "--out 'afile/an'"),
    (["sweep", "--param", "foo", "--range", "0:1e-5:2", "--out", "s.zarr"], "sweepable parameters of the model 'gear8' are"),
    # sweep checks its integrator settings by the rules of simulate/analyze, naming the option, before any store
    (["sweep", "--param", "er", "--range", "0:1e-5:2", "--transient", "1", "--samples", "4", "--out", "s.zarr", "--rtol", "0"], "'rtol' (--rtol) = 0.0: allowed a finite number >= 1e-14"),
    (["sweep", "--param", "er", "--range", "0:1e-5:2", "--transient", "1", "--samples", "4", "--out", "s.zarr", "--rtol", "2"], "'rtol' (--rtol) = 2.0"),
    (["sweep", "--param", "er", "--range", "0:1e-5:2", "--transient", "1", "--samples", "4", "--out", "s.zarr", "--rtol", "1e-15"], "'rtol' (--rtol) = 1e-15"),
    (["sweep", "--param", "er", "--range", "0:1e-5:2", "--transient", "1", "--samples", "4", "--out", "s.zarr", "--transient=-1"], "'transient_revolutions' (--transient) = -1.0"),
    (["sweep", "--param", "er", "--range", "0:1e-5:2", "--transient", "1", "--samples", "4", "--out", "s.zarr", "--transient-rtol", "2"], "'transient_rtol' (--transient-rtol) = 2.0"),
    (["sweep", "--param", "er", "--range", "0:1e-5:2", "--transient", "1", "--samples", "4", "--out", "s.zarr", "--samples", "1"], "'samples' (--samples) = 1"),
    (["sweep", "--param", "er", "--range", "0:1e-5:2", "--transient", "1", "--samples", "4", "--out", "s.zarr", "--method", "rk4", "--steps-per-mesh", "0"], "'steps_per_mesh' (--steps-per-mesh) = 0"),
]


@pytest.mark.parametrize("args,fragment", CLI_CASES)
def test_cli_refuses_before_any_work(tmp_path, monkeypatch, capsys, args, fragment):
    (tmp_path / "afile").write_text("not a folder")
    monkeypatch.chdir(tmp_path)
    before = sorted(os.listdir(tmp_path))
    assert main(args) == 2
    out, err = capsys.readouterr()
    assert fragment in err and err.count("\n") == 1
    assert out == ""  # nothing was simulated
    assert sorted(os.listdir(tmp_path)) == before  # no folder or file created


@pytest.mark.parametrize("kwargs,fragment", [
    (dict(rtol=0), "'rtol' (--rtol) = 0"), (dict(rtol=1e-15), "'rtol' (--rtol) = 1e-15"),
    (dict(transient_revolutions=-1), "'transient_revolutions' (--transient) = -1"),
    (dict(samples=1), "'samples' (--samples) = 1"), (dict(transient_rtol=0.0), "'transient_rtol' (--transient-rtol)"),
    (dict(lyapunov=True, lyapunov_periods=3), "'lyapunov_periods' (--lyapunov-periods) = 3"),
])
def test_sweep_arguments_are_checked_before_any_store(tmp_path, preset, kwargs, fragment):
    store = tmp_path / "s.zarr"
    kwargs = {"transient_revolutions": 1, "samples": 4, **kwargs}
    with pytest.raises(ParameterError) as e:
        geardyn.sweep(preset, "er", [0.0, 1e-5], store=store, **kwargs)
    assert fragment in str(e.value)
    assert not store.exists() and os.listdir(tmp_path) == []


def test_cli_user_error_is_one_line_without_traceback(tmp_path):
    msg = one_line_error(cli("simulate", "--coord", "foo", "--plot", "pp", cwd=tmp_path))
    assert "invalid coordinate 'foo'" in msg and not (tmp_path / "pp").exists()


def test_sweep_param_suggests_the_nearest(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "--param", "erx", "--range", "0:1e-5:2", "--out", "s.zarr"]) == 2
    msg = capsys.readouterr().err
    assert "did you mean 'er'" in msg and "T_r" in msg and "speed_rpm" in msg
    assert not (tmp_path / "s.zarr").exists()


# ---- item 11: API arguments ---------------------------------------------------------------------------------------

@pytest.mark.parametrize(
    "kwargs,fragment",
    [
        (dict(revolutions=1, rtol=2.0), "'rtol' = 2.0: allowed a finite number >= 1e-14 and <= 0.01"),
        (dict(revolutions=1, rtol="1e-6"), "'rtol' = '1e-6'"),
        (dict(revolutions=1, max_steps=-1), "'max_steps' = -1"),
        (dict(revolutions=1, x0=np.zeros((4, 4))), "'x0'"),
        (dict(revolutions=1, x0=[0.0] * 3), "'x0'"),
        (dict(revolutions=1, t_eval=[0.01, 5.0]), "recorded window"),
        (dict(revolutions=1, t_eval=[[0.01]]), "'t_eval'"),
        (dict(revolutions=1, samples_per_mesh=0), "'samples_per_mesh' = 0"),
        (dict(revolutions=float("nan")), "'revolutions' = nan"),
        (dict(revolutions="2"), "'revolutions' = '2'"),
        (dict(t_end=float("inf")), "'t_end' = inf"),
        (dict(revolutions=1, t_end=1.0), "exactly one of 't_end'"),
        (dict(revolutions=1, method="euler"), "'method' = 'euler'"),
        (dict(revolutions=1, transient_revolutions=-1), "'transient_revolutions' = -1"),
    ],
)
def test_simulate_arguments_are_checked(preset, kwargs, fragment):
    with pytest.raises(ParameterError) as e:
        geardyn.simulate(preset, **kwargs)
    assert fragment in str(e.value)
    assert isinstance(e.value, ValueError)


@pytest.mark.parametrize("bad", [None, {"er": 1e-5}, "zhou2015", 3.0])
def test_parameters_must_be_a_parameter_set(bad):
    for fn in (lambda: geardyn.simulate(bad, revolutions=1), lambda: geardyn.analyze(bad),
               lambda: geardyn.steady_state(bad), lambda: geardyn.lyapunov(bad)):
        with pytest.raises(ParameterError, match="invalid argument 'p'"):
            fn()


def test_numpy_integers_and_floats_are_accepted(preset):
    q = preset.replace(z1=np.int64(20), z2=np.int32(20), er=np.float32(2e-5))
    assert type(q.z1) is int and q.z1 == 20 and type(q.er) is float
    assert q == preset.replace(er=float(np.float32(2e-5)))


@pytest.mark.parametrize(
    "kwargs,fragment",
    [
        (dict(rtol=2.0), "'rtol'"),
        (dict(samples=1), "'samples' = 1"),
        (dict(lyapunov_periods=5), "'lyapunov_periods' = 5"),
        (dict(coord="foo"), "invalid coordinate 'foo'"),
        (dict(window="boxcar"), "'window' = 'boxcar'"),
        (dict(transient_revolutions=float("inf")), "'transient_revolutions' = inf"),
    ],
)
def test_analyze_arguments_are_checked(preset, kwargs, fragment):
    with pytest.raises(ParameterError) as e:
        geardyn.analyze(preset, **kwargs)
    assert fragment in str(e.value)


def test_steady_state_and_lyapunov_arguments_are_checked(preset):
    with pytest.raises(ParameterError, match="'series_per_mesh' = 0"):
        geardyn.steady_state(preset, series_per_mesh=0)
    with pytest.raises(ParameterError, match="'section' = 'both'"):
        geardyn.steady_state(preset, section="both")
    with pytest.raises(ParameterError, match="'n_exponents' = 17"):
        geardyn.lyapunov(preset, n_exponents=17)
    with pytest.raises(ParameterError, match="'kind'"):
        geardyn.lyapunov(preset, kind="qr")


def test_core_integrators_reject_an_infinite_end_time(preset):
    x = geardyn.static_equilibrium(preset)
    m = _core.Model("gear8", preset.core_dict())
    for call in (lambda: m.integrate_dop853(x, 0.0, float("inf")),
                 lambda: m.integrate_rk4(x, 0.0, float("inf"), 1e-5)):
        with pytest.raises(ParameterError, match="finite t_end"):
            call()


def test_error_classes_keep_their_builtin_bases(preset):
    assert issubclass(IntegrationError, RuntimeError) and issubclass(IntegrationError, GeardynError)
    assert issubclass(ParameterError, ValueError) and issubclass(OutputTooLarge, MemoryError)
    assert issubclass(Interrupted, KeyboardInterrupt) and issubclass(Interrupted, GeardynError)
    with pytest.raises(RuntimeError, match="more than 60 steps"):  # the core's failure, as before
        geardyn.simulate(preset, revolutions=1, max_steps=60)


# ---- item 12: files -------------------------------------------------------------------------------------------

def test_toml_errors_name_the_file_and_line(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("er = 4e-5\n\nmodel = [1]\n")
    with pytest.raises(ParameterError, match=r"p.toml', line 3: invalid parameter 'model' = \[1\]"):
        geardyn.load_params(f)
    f.write_text("er = 4e-5\nkm = \"stiff\"\n")
    with pytest.raises(ParameterError, match=r"line 2: invalid parameter 'km' = 'stiff'"):
        geardyn.load_params(f)
    f.write_text("er = 4e-5\nerr = 1\n")
    with pytest.raises(ParameterError, match=r"line 2: unknown parameter 'err'.*did you mean 'er'"):
        geardyn.load_params(f)


def test_toml_size_empty_file_and_long_values(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("")
    with pytest.raises(ParameterError, match="holds no parameters"):
        geardyn.load_params(f)
    f.write_text("# only a comment\n")
    with pytest.raises(ParameterError, match="holds no parameters"):
        geardyn.load_params(f)
    f.write_text("stiffness = \"" + "x" * 2_000_000 + "\"\n")
    with pytest.raises(ParameterError, match=r"is 2000\d+ bytes: allowed at most 1048576 bytes"):
        geardyn.load_params(f)
    f.write_text("stiffness = \"" + "x" * 500_000 + "\"\n")
    with pytest.raises(ParameterError) as e:
        geardyn.load_params(f)
    assert len(str(e.value)) < 400 and "..." in str(e.value)


def test_long_values_are_not_echoed_in_full(preset):
    with pytest.raises(ParameterError) as e:
        preset.replace(stiffness="y" * 50_000_000)
    assert len(str(e.value)) < 300
    with pytest.raises(ParameterError) as e:
        preset.replace(**{"q" * 10_000: 1})
    assert len(str(e.value)) < 1000


# ---- item 8: size limits and plausibility bounds -----------------------------------------------------------------

def test_fourier_terms_are_limited(preset):
    ok = preset.replace(stiffness="fourier", k_cos=[1e-5] * 10_000)
    assert len(ok.k_cos) == 10_000
    with pytest.raises(ParameterError, match=r"at most 10000 of them \(10001 given\)"):
        preset.replace(stiffness="fourier", k_cos=[1e-5] * 10_001)


@pytest.mark.parametrize(
    "field,value",
    [("er", 1e100), ("speed_rpm", 1e-300), ("speed_rpm", 2e5), ("b", 1.0), ("km", 1e30), ("z1", 10**30),
     ("Tdm", 1e12), ("kd_ks", 1e6), ("phi_k", 1e300), ("m1", 1e-30), ("drive_slope", 1e300), ("speed_ripple", 1e300)],
)
def test_implausible_values_are_refused(preset, field, value):
    with pytest.raises(ParameterError, match=f"'{field}'.*allowed"):
        preset.replace(**{field: value})


def test_bounds_are_documented_in_describe():
    r = cli("params", "--describe")
    assert r.returncode == 0
    line = next(ln for ln in r.stdout.splitlines() if ln.startswith("er "))
    assert "allowed: a finite number >= 0 and <= 0.01" in line
    line = next(ln for ln in r.stdout.splitlines() if ln.startswith("speed_rpm "))
    assert ">= 0.1 and <= 100000" in line


def test_bounds_at_their_extremes_run_or_fail_fast(preset):
    """A short run at the edges of the bounds finishes or raises a GeardynError."""
    for changes in (dict(speed_rpm=0.1), dict(speed_rpm=1e5), dict(er=1e-2), dict(km=1e11), dict(b=0.0)):
        try:
            tr = geardyn.simulate(preset.replace(**changes), revolutions=0.01, samples_per_mesh=4, max_steps=200_000)
            assert np.all(np.isfinite(tr.x))
        except GeardynError:
            pass


# ---- item 7: output memory estimated before integrating ----------------------------------------------------------

def test_huge_outputs_are_refused_up_front(preset):
    with pytest.raises(OutputTooLarge, match=r"1e\+08 outputs of 25 values \(18.6 GiB\).*samples_per_mesh"):
        geardyn.simulate(preset, revolutions=1e5)
    with pytest.raises(OutputTooLarge, match="save_every"):
        geardyn.simulate(preset, revolutions=1e4, method="rk4", max_steps=10**9)
    with pytest.raises(GeardynError, match="max_steps"):
        geardyn.simulate(preset, revolutions=1e9)
    with pytest.raises(OutputTooLarge, match="fewer samples"):
        geardyn.steady_state(preset, samples=10**7)
    # the budget is a keyword: a small one refuses a normal run
    with pytest.raises(OutputTooLarge, match="max_output_bytes = 1000 bytes"):
        geardyn.simulate(preset, revolutions=1, max_output_bytes=1000)


def test_natural_output_is_bounded_in_the_core(preset):
    """Without a known output count (natural step ends) the core stops at the budget."""
    with pytest.raises(OutputTooLarge, match="output budget"):
        geardyn.simulate(preset, revolutions=1, samples_per_mesh=None, max_output_bytes=20_000)
    x = geardyn.static_equilibrium(preset)
    with pytest.raises(OutputTooLarge, match="limit of 10 outputs"):
        _core.Model("gear8", preset.core_dict()).integrate_dop853(x, 0.0, 0.01, max_outputs=10)
    with pytest.raises(OutputTooLarge):
        _core.Model("gear8", preset.core_dict()).integrate_rk4(x, 0.0, 0.01, 1e-5, max_outputs=10)


def test_cli_refuses_huge_outputs_in_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", "--revolutions", "1e5"]) == 2
    msg = capsys.readouterr().err
    assert "18.6 GiB" in msg and "--samples-per-mesh" in msg and msg.count("\n") == 1
    assert main(["simulate", "--revolutions", "1e9"]) == 2
    assert "max_steps" in capsys.readouterr().err


# ---- item 9: Ctrl-C ---------------------------------------------------------------------------------------------

# Each call takes 5-20 s without an interrupt (thousands of revolutions).
SCRIPT = """
import sys, geardyn
from geardyn import _core
from geardyn.cli import main
p = geardyn.presets.zhou2015()
x0, tm = geardyn.static_equilibrium(p), geardyn.model_info(p)["mesh_period"]
calls = [
    ("simulate", lambda: geardyn.simulate(p, revolutions=1, transient_revolutions=20000)),
    ("rk4", lambda: geardyn.simulate(p, revolutions=1, transient_revolutions=5000, method="rk4", max_steps=10**9)),
    ("lyapunov", lambda: geardyn.lyapunov(p, transient_revolutions=0, periods=100000)),
    ("steady_state", lambda: geardyn.steady_state(p, transient_revolutions=20000)),
    ("steady_state_rk4", lambda: geardyn.steady_state(p, transient_revolutions=5000, method="rk4",
                                                      series_per_mesh=20)),
    ("steady_state_rk4_sampling", lambda: geardyn.steady_state(p, transient_revolutions=0, samples=100000,
                                                               method="rk4", series_per_mesh=1, coords=["x1"])),
    ("lyapunov_rk4", lambda: _core.Model(p.model, p.core_dict()).lyapunov_exponents(x0, 0.0, tm, 10**7, method="rk4")),
    # (5000 revolutions: about 3.6e6 steps, long enough to interrupt; 20000 would be over the 1e7 steps one
    # integration may take, which analyze now refuses before it starts)
    ("analyze", lambda: main(["analyze", "--transient", "5000", "--out", "an"])),
]
for name, call in calls:
    print("ready", name, flush=True)
    try:
        r = call()
        print("returned", name, r, flush=True)
    except geardyn.Interrupted as e:
        assert isinstance(e, KeyboardInterrupt)
        print("Interrupted:", name, e, flush=True)
"""


def test_ctrl_c_raises_interrupted_promptly(tmp_path):
    """SIGINT during simulate (DOP853, RK4), lyapunov, steady_state (DOP853; RK4
    in the transient and in the sampled part), the RK4 Lyapunov binding and the
    analyze command: each returns within 2 s with geardyn.Interrupted (the CLI
    with exit status 130 and one line)."""
    pr = subprocess.Popen([sys.executable, "-c", SCRIPT], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          cwd=tmp_path)
    names = ["simulate", "rk4", "lyapunov", "steady_state", "steady_state_rk4", "steady_state_rk4_sampling", "lyapunov_rk4",
             "analyze"]
    try:
        for name in names:
            assert pr.stdout.readline().split() == ["ready", name]
            time.sleep(0.5)
            t = time.monotonic()
            pr.send_signal(signal.SIGINT)
            line = pr.stdout.readline()
            dt = time.monotonic() - t
            assert dt < 2.0, (name, dt)  # measured 0.004-0.10 s, RK4 analyses 0.004-0.098 s (signals checked every <= 0.1 s)
            if name == "analyze":
                assert line.split() == ["returned", "analyze", "130"]
            else:
                assert line.startswith(f"Interrupted: {name} interrupted at t = "), line
        out, err = pr.communicate(timeout=30)
    finally:
        pr.kill()
    # the plan (section, transient, estimated cost) comes first, then the analyze command's one line
    plan = [ln for ln in err.splitlines() if ln.split(":")[0] in ("section", "transient", "estimated cost")]
    rest = [ln for ln in err.splitlines() if ln not in plan]
    assert len(plan) == 3 and len(rest) == 1 and rest[0].startswith("geardyn: interrupted at t = "), err
    assert not (tmp_path / "an").exists()


def test_ctrl_c_exits_the_cli_with_130(tmp_path):
    pr = subprocess.Popen([sys.executable, "-m", "geardyn.cli", "simulate", "--transient", "20000", "--revolutions", "1"],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    time.sleep(6.0)  # imports (up to 3.7 s measured on the crowded 2-core machine), then integrating (about 20 s)
    assert pr.poll() is None
    t = time.monotonic()
    pr.send_signal(signal.SIGINT)
    out, err = pr.communicate(timeout=30)
    assert time.monotonic() - t < 2.0  # measured 0.4-0.5 s, interpreter exit included
    assert pr.returncode == 130 and out == ""
    assert err.startswith("geardyn: interrupted at t = ") and err.count("\n") == 1


@pytest.mark.parametrize(
    "args,fragment",
    [
        (["simulate", "--samples-per-mesh", "1e9"], "invalid int value: '1e9'"),
        (["simulate", "--method", "euler"], "invalid choice: 'euler'"),
        (["sweep", "--range", "0:1:2"], "required: --param, --out"),
        (["simulate", "--rtol", "x" * 100_000], "invalid float value"),
    ],
)
def test_usage_errors_are_one_short_line(capsys, args, fragment):
    with pytest.raises(SystemExit) as e:
        main(args)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1 and len(err) < 500 and "usage:" not in err
