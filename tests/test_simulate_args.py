"""The argument checks of `simulate()`: every bad argument is a ParameterError
naming it, raised before anything is integrated; and the outputs asked for do
not change the solution (bit for bit, with contact events)."""

import numpy as np
import pytest

import geardyn
from geardyn.errors import ParameterError

P = geardyn.presets.zhou2015()
TM = P.mesh_period


@pytest.mark.parametrize("rtol", [0.0, -1e-9, 1.0, 2.0, 0.5, 1e-16, 1e-15, float("nan"), float("inf")])
def test_rtol_outside_the_allowed_range(rtol):
    # allowed 1e-14 <= rtol <= 1e-2 (below: the step collapses to round-off; above: events unresolved)
    with pytest.raises(ParameterError, match="'rtol'"):
        geardyn.simulate(P, t_end=TM, rtol=rtol)


@pytest.mark.parametrize("atol", [[1e-9] * 3, [1e-9] * 17, [-1e-9] * 16, [0.0] * 16, [float("nan")] * 16,
                                  [1e-9] * 15 + [-1.0], [float("inf")] * 16, np.full((4, 4), 1e-9)])
def test_atol_needs_one_positive_value_per_state(atol):
    with pytest.raises(ParameterError, match="'atol'"):
        geardyn.simulate(P, t_end=TM, atol=atol)


def test_atol_is_used():
    loose = geardyn.simulate(P, t_end=TM, t_eval=[TM], samples_per_mesh=None, rtol=1e-6)
    tight = geardyn.simulate(P, t_end=TM, t_eval=[TM], samples_per_mesh=None, rtol=1e-6,
                             atol=1e-6 * np.array(geardyn.model_info(P)["state_scale"]))
    assert loose.stats["steps"] == tight.stats["steps"]  # the default is rtol times the state scale
    tighter = geardyn.simulate(P, t_end=TM, t_eval=[TM], samples_per_mesh=None, rtol=1e-6,
                               atol=1e-12 * np.array(geardyn.model_info(P)["state_scale"]))
    assert tighter.stats["steps"] > loose.stats["steps"]


@pytest.mark.parametrize("t_eval", [[0.5 * TM, 0.2 * TM], [float("nan")], [0.1 * TM, float("inf")],
                                    [0.5 * TM, 2 * TM], [-0.1 * TM, 0.5 * TM], np.full((2, 2), 0.5 * TM)])
def test_t_eval_must_be_finite_and_increasing(t_eval):
    with pytest.raises(ParameterError, match="'t_eval'"):
        geardyn.simulate(P, t_end=TM, t_eval=t_eval)


def test_t_eval_times_are_the_output_times():
    te = np.array([0.1, 0.25, 0.5]) * TM
    tr = geardyn.simulate(P, t_end=TM, t_eval=te)
    assert np.array_equal(tr.t[1:-1], te) and tr.t[0] == 0.0 and tr.t[-1] == TM


@pytest.mark.parametrize("x0,fragment", [
    (np.zeros(3), "'x0'"), (np.zeros(17), "'x0'"), (np.full(16, np.nan), "'x0'"),
    (np.r_[np.zeros(15), np.inf], "'x0'"), (np.zeros((4, 4)), "'x0'"),
])
def test_x0_needs_every_state_finite(x0, fragment):
    with pytest.raises(ParameterError, match=fragment):
        geardyn.simulate(P, t_end=TM, x0=x0)
    with pytest.raises(ParameterError, match=fragment):
        geardyn.simulate(P, t_end=TM, x0=x0, method="rk4")


@pytest.mark.parametrize("kw,fragment", [
    (dict(t_end=TM, revolutions=1), "exactly one of 't_end'"),
    (dict(), "exactly one of 't_end'"),
    (dict(t_end=0.5, transient_revolutions=10), "'t_end' = 0.5"),  # before the end of the transient (0.75 s)
    (dict(t_end=1.0, t0=1.0), "'t_end'"),
    (dict(t_end=float("nan")), "'t_end'"),
    (dict(revolutions=0), "'revolutions'"),
    (dict(revolutions=-1), "'revolutions'"),
    (dict(revolutions=float("nan")), "'revolutions'"),
    (dict(revolutions=1, transient_revolutions=-1), "'transient_revolutions'"),
    (dict(t_end=TM, samples_per_mesh=0), "'samples_per_mesh'"),
    (dict(t_end=TM, steps_per_mesh=0, method="rk4"), "'steps_per_mesh'"),
    (dict(t_end=TM, save_every=0, method="rk4"), "'save_every'"),
    (dict(t_end=TM, method="euler"), "'method'"),
    (dict(t_end=TM, t0=float("nan")), "'t0'"),
    (dict(t_end=TM, max_steps=0), "'max_steps'"),
])
def test_end_time_revolutions_and_counts(kw, fragment):
    with pytest.raises(ParameterError, match=fragment):
        geardyn.simulate(P, **kw)


def test_revolutions_count_after_the_transient():
    tr = geardyn.simulate(P, revolutions=2, transient_revolutions=3, t0=0.01)
    assert tr.t[0] == pytest.approx(0.01 + 3 * P.revolution_period, rel=1e-14)
    assert tr.t[-1] == pytest.approx(0.01 + 5 * P.revolution_period, rel=1e-14)


def test_outputs_do_not_change_the_solution_with_contact_events():
    # chaotic, with drive- and back-side impacts: any change of the steps would show at once
    p = P.replace(er=4.8e-5)
    t_end = 40 * TM
    end_only = geardyn.simulate(p, t_end=t_end, samples_per_mesh=None, t_eval=[t_end])
    dense = geardyn.simulate(p, t_end=t_end, samples_per_mesh=64)
    natural = geardyn.simulate(p, t_end=t_end, samples_per_mesh=None)
    assert end_only.stats["events"] > 20 and end_only.stats["back_impacts"] > 0
    same = lambda st: {k: v for k, v in st.items() if k != "rhs_evals"}  # noqa: E731
    for other in (dense, natural):
        assert np.array_equal(other.final_state, end_only.final_state)
        assert same(other.stats) == same(end_only.stats)
    # the dense output costs the three extra stages of each step with an output in it, nothing else
    assert dense.stats["rhs_evals"] > end_only.stats["rhs_evals"]
    assert len(dense) == 40 * 64 + 1
