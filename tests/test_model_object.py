"""The compiled model object (geardyn._core.Model): built once, reused, its
facts checked against the parameter sets' own formulas and units."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import geardyn
from geardyn import _core

PRESETS = {
    "gear8": geardyn.presets.zhou2015,
    "torsional2": geardyn.presets.shen2dof,
    "sdof": geardyn.presets.kahraman_singh1991,
}

#: SI units of the gear models' channels as geardyn listed them before the facts existed
GEAR_UNITS = {"delta": "m", "delta_dot": "m/s", "mesh_force": "N", "stiffness": "N/m", "ste": "m",
              "T_drive": "N m", "T_load": "N m"}
GEAR_UNITS.update({n: "m" for n in ("x1", "y1", "x2", "y2")})
GEAR_UNITS.update({"d" + n: "m/s" for n in ("x1", "y1", "x2", "y2")})
GEAR_UNITS.update({n: "rad" for n in ("th_d", "th1", "th2", "th_l", "th_a", "th_b")})
GEAR_UNITS.update({"d" + n: "rad/s" for n in ("th_d", "th1", "th2", "th_l", "th_a", "th_b")})


def _model(p):
    return _core.Model(p.model, p.core_dict())


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_facts_name_every_state_and_observable_with_its_unit(name):
    p = PRESETS[name]()
    m = _model(p)
    f, info = m.facts(), m.info()
    assert [n for n, _ in f["states"]] == info["state_names"] and m.dim == info["dim"] == len(f["states"])
    assert [n for n, _ in f["observables"]] == info["observable_names"]
    for n, u in f["states"] + f["observables"]:
        assert u == ("1" if name == "sdof" else GEAR_UNITS[n]), n
    assert f["time_unit"] == ("1" if name == "sdof" else "s")
    names = info["state_names"] + info["observable_names"]
    assert f["default_coordinate"] in names
    assert f["drive_angle"] is None if name == "sdof" else f["drive_angle"] in info["state_names"]


@pytest.mark.parametrize("z2", [20, 30])
@pytest.mark.parametrize("name", ["gear8", "torsional2"])
def test_gear_frequencies_and_periods_agree_with_the_parameter_set(name, z2):
    p = PRESETS[name]().replace(z2=z2, rb2=0.1 * z2 / 20)
    f = _model(p).facts()
    assert f["rotation_frequency"] == p.f_r and f["mesh_frequency"] == p.f_m  # the same formulas, bit for bit
    assert f["driven_frequency"] == (None if z2 == 20 else p.f_r * p.z1 / p.z2)
    assert f["reference_frequency"] == p.f_r
    assert math.isclose(f["mesh_period"], p.mesh_period, rel_tol=1e-15)
    assert math.isclose(f["poincare_period"], p.excitation_period, rel_tol=1e-15)
    assert math.isclose(f["revolution_period"], p.revolution_period, rel_tol=1e-15)
    # mesh, drive (T1), load (T2 = T1 z2 / z1): T2 = T1 is listed once
    want = [p.mesh_period, p.revolution_period] + ([] if z2 == 20 else [p.revolution_period * z2 / p.z1])
    assert np.allclose(f["excitation_periods"], want, rtol=1e-15, atol=0)
    assert f["revolution_word"] == "revolutions" and f["max_spectrum_order"] == 3 * p.z1


def test_sdof_facts_are_dimensionless_without_rotation():
    p = PRESETS["sdof"]()
    f = _model(p).facts()
    assert f["rotation_frequency"] is None and f["driven_frequency"] is None
    assert f["mesh_frequency"] == p.omega / (2 * np.pi) == f["reference_frequency"]
    assert math.isclose(f["poincare_period"], p.excitation_period, rel_tol=1e-15)
    assert f["revolution_period"] == f["poincare_period"] and f["revolution_word"] == "periods"


def test_a_model_reused_for_many_runs_gives_the_results_of_a_fresh_one():
    p = PRESETS["gear8"]().replace(er=4.8e-5)
    m = _model(p)
    x0 = m.static_equilibrium()
    tm = m.info()["mesh_period"]
    first = m.integrate_dop853(x0, 0.0, 20 * tm, t_eval=np.linspace(tm, 19 * tm, 40))
    m.integrate_rk4(x0, 0.0, 5 * tm, tm / 200)  # another run in between
    again = m.integrate_dop853(x0, 0.0, 20 * tm, t_eval=np.linspace(tm, 19 * tm, 40))
    fresh = _model(p).integrate_dop853(x0, 0.0, 20 * tm, t_eval=np.linspace(tm, 19 * tm, 40))
    for a, b in ((first, again), (first, fresh)):
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) and a[2] == b[2]
    assert first[2]["events"] > 0  # the run crossed contact events


def test_a_pickled_model_is_rebuilt_with_the_same_parameters():
    p = PRESETS["torsional2"]()
    m = _model(p)
    m2 = pickle.loads(pickle.dumps(m))
    assert (m2.name, m2.dim, m2.info()) == (m.name, m.dim, m.info())
    x0 = m.static_equilibrium()
    assert np.array_equal(m.rhs(0.001, x0), m2.rhs(0.001, x0))


def test_bad_input_to_the_model_object_names_the_problem():
    with pytest.raises(geardyn.ParameterError, match="unknown model 'gear9'"):
        _core.Model("gear9", {})
    with pytest.raises(geardyn.ParameterError, match="parameter 'km' is missing"):
        _core.Model("gear8", {k: v for k, v in PRESETS["gear8"]().core_dict().items() if k != "km"})
    m = _model(PRESETS["sdof"]())
    with pytest.raises(geardyn.ParameterError, match="state has 3 components, the model has 2"):
        m.rhs(0.0, np.zeros(3))


def test_every_public_method_has_a_docstring():
    public = [n for n in dir(_core.Model) if not n.startswith("_")]
    assert {"facts", "info", "integrate_dop853", "integrate_rk4", "record_after_transient", "steady_state",
            "lyapunov_exponents", "observe", "rhs", "static_equilibrium"} <= set(public)
    for n in public:
        assert (getattr(_core.Model, n).__doc__ or "").strip(), n


def test_no_module_branches_on_a_model_name():
    """Per-model behaviour comes from the model's facts: outside the parameter
    records, their gear trains (system/from_params.py: a parameter set's train, by its
    model) and the presets no module compares with, or looks up by, a model name."""
    import ast
    from pathlib import Path

    names = set(PRESETS)
    root = Path(geardyn.__file__).parent
    found = []
    for path in root.rglob("*.py"):
        if path.relative_to(root).as_posix() in ("params.py", "presets.py", "system/from_params.py"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            consts = []
            if isinstance(node, ast.Compare):
                consts = [node.left, *node.comparators]
            elif isinstance(node, ast.Dict):
                consts = [k for k in node.keys if k is not None]
            hits = [c.value for c in consts if isinstance(c, ast.Constant) and c.value in names]
            found += [f"{path.relative_to(root)}:{node.lineno} {h}" for h in hits]
    assert not found, found


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_one_call_transient_and_recording_equals_the_two_calls(name):
    """record_after_transient (what simulate() calls) gives the bits of a transient
    run followed by a fresh recorded run from its final state."""
    p = PRESETS[name]()
    p = p.replace(er=4.8e-5) if name == "gear8" else p
    m = _model(p)
    x0 = m.static_equilibrium()
    tm = m.info()["mesh_period"]
    t_rec, t_end = 37.3 * tm, 60 * tm
    te = t_rec + (tm / 50) * np.arange(1, 1100)
    te = te[te < t_end - 1e-9 * tm / 50]
    _, xt, _ = m.integrate_dop853(x0, 0.0, t_rec, t_eval=np.array([t_rec]), max_outputs=4)
    two = m.integrate_dop853(np.ascontiguousarray(xt[-1]), t_rec, t_end, t_eval=te)
    one = m.record_after_transient(x0, 0.0, t_rec, t_end, t_eval=te)
    assert np.array_equal(two[0], one[0]) and np.array_equal(two[1], one[1]) and two[2] == one[2]
    assert one[2]["events"] > 0  # contact events inside the recording (measured: 46 to 92)
    dt = tm / 200
    _, xt, _ = m.integrate_rk4(x0, 0.0, t_rec, dt, 1 << 62, max_outputs=4)
    two = m.integrate_rk4(np.ascontiguousarray(xt[-1]), t_rec, t_end, dt, 7)
    one = m.record_after_transient(x0, 0.0, t_rec, t_end, method="rk4", dt=dt, save_every=7)
    assert np.array_equal(two[0], one[0]) and np.array_equal(two[1], one[1]) and two[2] == one[2]
    with pytest.raises(geardyn.ParameterError, match="'dt'"):
        m.record_after_transient(x0, 0.0, t_rec, t_end, method="rk4")
