"""The bindings' one conversion route (`geardyn._core`): the integration method
parsed by one function for every entry point that names it, and the parameter
dict read by one reader for every model."""

from __future__ import annotations

import re

import numpy as np
import pytest

import geardyn
from geardyn import _core
from geardyn.errors import ParameterError


@pytest.fixture(scope="module")
def sdof():
    p = geardyn.presets.kahraman_singh1991()
    return _core.Model(p.model, p.core_dict())


def _x0(m):
    return m.static_equilibrium()


#: every entry point that takes a method by name, called with `method=name` and the other
#: arguments valid (short runs of the single-DOF model)
NAMED = {
    "record_after_transient": lambda m, **kw: m.record_after_transient(_x0(m), 0.0, 1.0, 2.0, **kw),
    "steady_state": lambda m, **kw: m.steady_state(_x0(m), 0.0, 1.0, 2 * np.pi / 0.5, 2, 4, [0], **kw),
    "lyapunov_exponents": lambda m, **kw: m.lyapunov_exponents(_x0(m), 0.0, 1.0, 2, **kw),
    "sweep_points": lambda m, **kw: _core.sweep_points([m], 0.0, 2, 4, [0], threads=1, **kw),
}


@pytest.mark.parametrize("entry", sorted(NAMED))
def test_every_entry_point_names_a_bad_method_alike(sdof, entry):
    with pytest.raises(ParameterError, match=re.escape("invalid argument 'method' = 'euler': allowed 'auto', 'dop853', 'rodas', 'rk4'")):
        NAMED[entry](sdof, method="euler")


@pytest.mark.parametrize("entry", ["steady_state", "lyapunov_exponents", "sweep_points"])
def test_steps_per_mesh_is_checked_and_rtol_only_for_dop853(sdof, entry):
    with pytest.raises(ParameterError, match=re.escape("invalid argument 'steps_per_mesh' = 0: allowed an integer from 1 to 1000000")):
        NAMED[entry](sdof, method="dop853", steps_per_mesh=0)
    with pytest.raises(ParameterError, match=re.escape("invalid argument 'rtol' = 0: allowed 1e-14 <= rtol")):
        NAMED[entry](sdof, method="dop853", rtol=0.0)
    NAMED[entry](sdof, method="rk4", steps_per_mesh=20, rtol=0.0)  # RK4 reads no tolerance


def test_rk4_needs_its_step_where_it_is_given_as_dt(sdof):
    with pytest.raises(ParameterError, match=re.escape("invalid argument 'dt': RK4 needs a step dt")):
        NAMED["record_after_transient"](sdof, method="rk4")
    for call in (lambda: NAMED["record_after_transient"](sdof, method="rk4", dt=-0.1),
                 lambda: sdof.integrate_rk4(_x0(sdof), 0.0, 1.0, -0.1)):
        with pytest.raises(ParameterError, match=re.escape("invalid argument 'dt' = -0.1: allowed a finite number > 0")):
            call()


def test_the_named_and_the_direct_entry_points_run_the_same_method(sdof):
    # one route: record_after_transient(method=...) and integrate_* give the same run, bit for bit
    x0 = _x0(sdof)
    a = sdof.record_after_transient(x0, 0.0, 0.0, 3.0, method="rk4", dt=0.01, save_every=5)
    b = sdof.integrate_rk4(x0, 0.0, 3.0, 0.01, save_every=5)
    assert len(a[0]) == 61 and np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    te = np.linspace(0.0, 3.0, 7)
    a = sdof.record_after_transient(x0, 0.0, 0.0, 3.0, method="dop853", rtol=1e-8, t_eval=te)
    b = sdof.integrate_dop853(x0, 0.0, 3.0, rtol=1e-8, t_eval=te)
    assert np.array_equal(a[0], te) and np.array_equal(a[1], b[1])
    # steps_per_mesh reaches RK4: n steps per mesh period (the section period here), counted
    period = 2 * np.pi / 0.5
    for n in (50, 200):
        rk = sdof.steady_state(x0, 0.0, 5 * period, period, 3, 0, [], method="rk4", steps_per_mesh=n)
        assert (rk["transient_stats"]["steps"], rk["stats"]["steps"]) == (5 * n, 3 * n)
    # and RK4 agrees with DOP853 to its error (measured 3.3e-5 of the state range at 200 steps:
    # RK4 steps across the impacts, first order there)
    dp = sdof.steady_state(x0, 0.0, 5 * period, period, 3, 0, [], method="dop853", rtol=1e-10)
    assert np.max(np.abs(rk["poincare"] - dp["poincare"])) < 2e-4 * np.max(dp["state_range"])


def test_the_parameter_reader_names_the_key_and_what_it_must_be():
    base = geardyn.presets.zhou2015().core_dict()
    for key, value, says in (("km", "stiff", "parameter 'km' must be a number"),
                             ("z1", -3, "parameter 'z1' must be a positive integer"),
                             ("stiffness", 3, "parameter 'stiffness' must be a string"),
                             ("k_cos", "abc", "parameter 'k_cos' must be a list of numbers"),
                             ("speed_ripple", "x", "parameter 'speed_ripple' must be a number")):
        d = dict(base, **{key: value})
        if key == "k_cos":
            d["stiffness"] = "fourier"
        if key == "speed_ripple":
            d["drive"] = "speed"
        with pytest.raises(ParameterError, match=re.escape(says)):
            _core.Model("gear8", d)
    d = dict(base)
    del d["km"]
    with pytest.raises(ParameterError, match=re.escape("parameter 'km' is missing")):
        _core.Model("gear8", d)
    # an optional value left out takes its default: the same model as with the default given
    d = dict(base, drive="speed")
    d.pop("speed_ripple")
    x = _core.Model("gear8", d).static_equilibrium()
    assert np.array_equal(x, _core.Model("gear8", dict(d, speed_ripple=0.0)).static_equilibrium())
    # the model that reads its own parameters (FromParams) through the same reader
    r = geardyn.presets.idle_rattle().core_dict()
    for key, value, says in (("n", -2, "parameter 'n' must be a whole number >= 0"), ("J", "heavy", "parameter 'J' must be a number")):
        with pytest.raises(ParameterError, match=re.escape(says)):
            _core.Model("rattle", dict(r, **{key: value}))
    with pytest.raises(ParameterError, match=re.escape("parameter 'km' is missing")):
        _core.Model("rattle", {k: v for k, v in r.items() if k != "km"})
