"""The private binding `geardyn._core` is as careful as the public API.

Ctrl-C during a sweep's core run ends the command within a second with the
resume line (never a panic of the numpy crate, which loaded numpy's C API lazily
on the first array and met the pending KeyboardInterrupt there), and the
binding's functions check their arguments at the entry: a clear `ParameterError`
naming the argument, the value and what is allowed.
"""

from __future__ import annotations

import importlib
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn import _core
from geardyn.errors import ParameterError
from geardyn.model import compiled


# ---------------------------------------------------------------- Ctrl-C in every phase of a sweep

# (20000 revolutions: a point runs for about half a minute, so a sweep that ignored the signal would
# run on for minutes, far past the bound below)
SWEEP = ["sweep", "--param", "er", "--range", "1e-5:5e-5:8", "--workers", "2", "--transient", "20000"]


def _interrupt(tmp_path: Path, phase: str, after: float) -> tuple[int, float, str]:
    """Starts a sweep, sends SIGINT `after` seconds into `phase` ("plan": the first line
    of the plan, the pilot of the first point; "chunk": the store exists and the first
    chunk runs), and returns the exit status, the seconds from the signal to the exit
    and stderr."""
    store = tmp_path / "s.zarr"
    cmd = [sys.executable, "-m", "geardyn.cli", *SWEEP, "--out", str(store)]
    if phase == "chunk":
        cmd.append("--quiet")
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    head = ""
    try:
        t_start = time.monotonic()
        if phase == "plan":
            while "section:" not in head:  # printed before the pilot of the first point runs
                line = p.stderr.readline()
                assert line, f"the sweep ended before its plan: {head}"
                head += line
        else:
            while not (store / "zarr.json").exists() and not (store / ".zgroup").exists():
                assert p.poll() is None, p.stderr.read()
                assert time.monotonic() - t_start < 60
                time.sleep(0.02)
        time.sleep(after)
        assert p.poll() is None, "the sweep ended before the signal"
        t = time.monotonic()
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
        return p.returncode, time.monotonic() - t, head + err
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()


@pytest.mark.parametrize("phase, after", [("plan", 0.2), ("chunk", 0.3), ("chunk", 1.5)])
def test_ctrl_c_ends_a_sweep_at_once_with_its_resume_line(tmp_path, phase, after):
    # before the fix: 6 of 8 tries in the first chunk ended 5-18 s after the signal in
    # "pyo3_runtime.PanicException: Failed to access NumPy array API capsule: PyErr { type:
    # KeyboardInterrupt ...}" (exit 1) with a Rust backtrace; in the plan, "geardyn: interrupted"
    # without saying what to do. Measured after: 0.1-0.5 s from the signal to the exit on a quiet
    # machine, 3.0-3.7 s at a load average of 4.7 on 2 cores (the interpreter's shutdown shares the
    # cores): the bound is for a sweep that runs on after the signal, not for the machine's load.
    rc, took, err = _interrupt(tmp_path, phase, after)
    assert rc == 130, err
    assert "panicked" not in err and "Traceback" not in err and "PanicException" not in err, err
    assert took < 10.0, f"{took:.2f} s from SIGINT to the exit"
    if phase == "chunk":
        assert "sweep interrupted after 0/8 points" in err and "--resume" in err, err
    else:
        assert "sweep interrupted before its first point" in err, err
        assert "--resume" in err or "(nothing was stored in" in err, err


# ---------------------------------------------------------------- the binding's arguments checked at its entry


@pytest.fixture(scope="module")
def model():
    return compiled(geardyn.presets.zhou2015())


def test_states_of_any_layout_are_read_and_bad_ones_named(model):
    # before: TypeError "type mismatch: from=float32, to=float64", "'list' object is not an instance
    # of 'ndarray'", "The given array is not contiguous or is misaligned."
    x = model.static_equilibrium()
    ref = model.integrate_dop853(x, 0.0, 0.01)
    for other in (list(x), tuple(x), np.repeat(x, 2)[::2]):
        t, xs, _ = model.integrate_dop853(other, 0.0, 0.01)
        assert np.array_equal(t, ref[0]) and np.array_equal(xs, ref[1])  # the same values: the same run
    t32, _, _ = model.integrate_dop853(x.astype(np.float32), 0.0, 0.01)  # float32 values, widened
    assert t32[-1] == 0.01
    for bad, says in ((x[:3], "the state has 3 components, the model has 16"), (np.zeros((4, 4)), "an array of 2 dimensions"),
                      ("abc", "a string"), ({"a": 1}, "a dict"), (np.full(16, np.nan), "value 0 is NaN")):
        with pytest.raises(ParameterError, match=rf"invalid argument 'x0'.*{re.escape(says)}"):
            model.integrate_dop853(bad, 0.0, 0.01)
    with pytest.raises(ParameterError, match="invalid argument 'x'"):
        model.rhs(0.0, [1.0, 2.0])


@pytest.mark.parametrize("call, says", [
    # before: "non-finite state at t = 1e-14 s (component 0): the solution blew up"
    (lambda m, x: m.integrate_dop853(x, 0.0, 0.01, rtol=0.0), "'rtol' = 0: allowed 1e-14 <= rtol <= 1e-2"),
    (lambda m, x: m.flow_map(x, 0.0, 0.01, rtol=0.0), "'rtol' = 0"),
    # before: OverflowError "can't convert negative int to unsigned"
    (lambda m, x: m.integrate_dop853(x, 0.0, 0.01, max_steps=-1), "'max_steps' = -1: allowed an integer from 1"),
    (lambda m, x: m.steady_state(x, 0.0, 0.0, 0.075, -1, 4, [0]), "'samples' = -1: allowed an integer from 1"),
    (lambda m, x: m.steady_state(x, 0.0, 0.0, 0.075, 4, 4, [-1]), "'channels': -1, allowed indices from 0 to 22"),
    # before: accepted (save_every = 0 recorded every step; windows = 0 averaged nothing)
    (lambda m, x: m.integrate_rk4(x, 0.0, 0.01, 1e-5, save_every=0), "'save_every' = 0"),
    (lambda m, x: m.lyapunov_exponents(x, 0.0, 0.075, 4, windows=0), "'windows' = 0"),
    (lambda m, x: m.integrate_dop853(x, 0.0, 0.01, max_outputs=0), "'max_outputs' = 0: allowed an integer from 1"),
    (lambda m, x: m.lyapunov_exponents(x, 0.0, -0.075, 4), "'interval' = -0.075"),
    (lambda m, x: m.integrate_dop853(x, 0.0, float("inf")), "finite t_end"),  # the core's check
    # before: 100 000 threads were started (10 000 took 329 s)
    (lambda m, x: _core.sweep_points([m], 0.1, 2, 4, [0], threads=100_000), "'threads' = 100000: allowed 0 (all cores)"),
    (lambda m, x: _core.sweep_points([m], 0.1, 2, 4, [0], threads=-1), "'threads' = -1"),
    (lambda m, x: _core.sweep_points([m], 0.1, 0, 4, [0]), "'samples' = 0"),
    (lambda m, x: _core.sweep_points([m], 0.1, 2, 4, [0], range_every=0), "'range_every' = 0"),
    (lambda m, x: _core.sweep_points([m], 0.1, 2, 4, [0], rtol=0.0), "'rtol' = 0"),
    (lambda m, x: _core.sweep_points([], 0.1, 2, 4, [0]), "'models': allowed at least one model"),
    (lambda m, x: _core.sweep_points([m], 0.1, 2, 4, [0], x0=[0.0]), "'x0': the state has 1 components, the model has 16"),
])
def test_bad_arguments_are_one_parameter_error_naming_them(model, call, says):
    x = model.static_equilibrium()
    t = time.monotonic()
    with pytest.raises(ParameterError, match=re.escape(says)):
        call(model, x)
    assert time.monotonic() - t < 1.0


def test_the_default_output_limit_is_the_machines_not_u64_max(model):
    # before: with max_outputs left out the limit was u64::MAX, printed as "18446744073709551615 outputs"
    x = model.static_equilibrium()
    with pytest.raises(ParameterError) as e:
        model.integrate_dop853(x, 0.0, 0.01, max_outputs=10**19 // 10)
    limit = int(re.search(r"from 1 to (\d+)", str(e.value)).group(1))
    mem = importlib.import_module("geardyn.analysis.simulate").memory_limit()
    # half the memory in outputs of 17 values: MemTotal (read by the binding) is within a few % of the pages
    assert 0.9 < limit * 8 * 17 / mem < 1.1 and "18446744073709551615" not in str(e.value)


@pytest.mark.parametrize("key, value", [("m1", 0.0), ("m2", -1.0), ("J1", -1.0), ("Jl", 0.0), ("rb1", -0.01)])
def test_a_model_refuses_zero_or_negative_masses_inertias_and_radii(key, value):
    # before: _core.Model('gear8', {... 'm1': 0 ...}) was built (the public parameter sets refuse it)
    d = dict(compiled(geardyn.presets.zhou2015()).params)
    d[key] = value
    with pytest.raises(ParameterError, match=rf"invalid parameter '{key}' = {value:g}: allowed a finite number > 0"):
        _core.Model("gear8", d)
