"""The continuation's Broyden corrector (newton="broyden", the default) against Newton's
(newton="full", the Jacobian by the variational equations at every iterate): the same
branch (every point an orbit to the tolerance, the same stability and bifurcations) on the
single-DOF pair, the seed and a two-stage gear train; the corrector's point against Newton's
from the same predictor; the segments' flow maps bit for bit the same on 1 and 2 threads;
the cost estimate and the evaluation counts."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.analysis.periodic import continuation, periodic_orbit
from geardyn.analysis.periodic.continuation import Continuation, cost_estimate
from geardyn.varied import expand

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def bits(a) -> np.ndarray:
    return np.ascontiguousarray(a).view(np.uint8)


def _pair():
    # the softening pair of tests/test_continuation.py: two folds and a grazing between 0.5 and 1.0
    return geardyn.presets.kahraman_singh1991().replace(k_cos=(), ft=(0.1,), b=1.0, fm=0.1, zeta=0.05)


def _train():
    return geardyn.load_system(EXAMPLES / "two_stage.toml")


def _on_orbits(p, ds, param):
    """The largest distance of the branch's section states to the orbits that Newton's method
    at a tight tolerance finds from them, over the conditioning |(M - I)^-1| of the shooting
    system there (a residual of size r moves the solution by up to r |(M - I)^-1|: near a fold
    ~300), in state scales; and the largest change of the largest multiplier. Asserts the
    stability of every point is the orbit's."""
    from geardyn.analysis.periodic.reduced import reduced_coordinates

    red = reduced_coordinates(p)
    dx, dmu = 0.0, 0.0
    for lam, x0, mmax, stable in zip(ds.param.values, ds.x0.values, ds.max_multiplier.values, ds.stable.values):
        o = periodic_orbit(expand(p, param, float(lam)), guess=x0, tol=1e-11, rtol=1e-11, transient_periods=0,
                           progress=False)
        M = o.monodromy
        cond = np.linalg.norm(np.linalg.inv(M - np.eye(M.shape[0])), 2)
        dx = max(dx, float(np.max(np.abs(red.reduce(o.x0 - x0)) / red.scale[red.free])) / cond)
        dmu = max(dmu, abs(o.max_multiplier - mmax))
        assert o.stable == stable
    return dx, dmu


@pytest.mark.parametrize("case", ["pair", "seed", "train"])
def test_the_broyden_branch_is_the_newton_branch(case):
    if case == "pair":
        p, param, a, b, kw = _pair(), "omega", 0.5, 1.0, {"ds_max": 0.1}
    elif case == "seed":
        p, param, a, b, kw = geardyn.presets.zhou2015().replace(er=1.5e-5), "er", 1.5e-5, 1.65e-5, {"ds_max": 0.2}
    else:
        p, param, a, b, kw = _train(), "speed.rpm", 1500.0, 1400.0, {"ds_max": 0.2, "max_points": 12}
    full = continuation(p, param, a, b, newton="full", progress=False, **kw)
    fast = continuation(p, param, a, b, progress=False, **kw)
    # the same bifurcations at the same parameter values (located to LOCATE_TOL of the range)
    assert list(fast.bifurcation_kind.values) == list(full.bifurcation_kind.values)
    assert list(fast.bifurcation_detail.values) == list(full.bifurcation_detail.values)
    span = abs(b - a)
    dlam = np.max(np.abs(fast.bifurcation_param.values - full.bifurcation_param.values), initial=0.0) / span
    assert dlam < 5e-8, dlam  # measured: pair 8.2e-9, seed 7.8e-9 of the range (the train has none)
    # the same response curve: the Broyden branch's values on the Newton branch's curve
    curve = "delta_pp" if "delta_pp" in full else "max_multiplier"  # a gear train's meshes have their own names
    order = np.argsort(full.param.values)
    on = np.interp(fast.param.values, full.param.values[order], full[curve].values[order])
    if np.all(np.diff(full.param.values) * np.sign(b - a) > 0):  # no folds (the pair's points: below)
        rel = np.max(np.abs(fast[curve].values - on) / np.abs(on))
        print(case, curve, "off Newton's curve (linear interpolation)", rel)
        assert rel < 3e-4, rel  # linear interpolation between Newton's points: measured seed 5.1e-10, train 6.4e-5
    # every Broyden point is an orbit to the corrector's tolerance (1e-9 state scales) with Newton's stability
    dx, dmu = _on_orbits(p, fast, param)
    print(case, "bifurcations", dlam, "points off their orbits", dx, "multipliers", dmu)
    # measured: pair 8.5e-10 (Newton's branch: 1.1e-9) and 8.4e-8, seed 2.7e-13 and 1.3e-9, train 5.3e-13 and 1.9e-12
    assert dx < 3e-9 and dmu < 5e-7, (dx, dmu)


def test_the_broyden_corrector_reaches_newtons_point_from_the_same_predictor():
    p = _train()
    kw = dict(period=1, segments=1, rtol=1e-10, tol=1e-9, max_iter=8, samples_per_period=128)
    orbit = periodic_orbit(p, samples_per_period=2, progress=False)
    pts = {}
    for newton in ("full", "broyden"):
        c = Continuation(p, "speed.rpm", 1500.0, 1400.0, newton=newton, **kw)
        a = c.first_point(orbit)
        pts[newton] = c.correct(a, 0.05)
        pts[newton + " counts"] = dict(c.counts)
    f, b = pts["full"], pts["broyden"]
    dz = np.max(np.abs(f.z - b.z))
    assert dz < 2e-9, dz  # measured 5.3e-10 (scaled unknowns; both to tol = 1e-9)
    assert abs(f.param - b.param) < 1e-7  # r/min: measured 1.9e-8 (5.3e-10 of the 100 r/min range, scaled)
    # Broyden: one flow map with tangent vectors at the converged point (none refreshed here), plain
    # residuals for the iterates; Newton: one flow map per iterate
    assert pts["broyden counts"]["flow_maps"] == 2 and pts["broyden counts"]["jacobian_refreshes"] == 0
    assert pts["full counts"]["flow_maps"] == 2 + f.iterations
    assert b.iterations >= f.iterations  # measured 4 and 2
    # the point keeps its Jacobian (the next corrector's first): Newton's there, to the flow maps' accuracy
    assert b.jac.shape == f.jac.shape == (b.z.size - 1, b.z.size)
    rel = np.max(np.abs(b.jac - f.jac)) / np.max(np.abs(f.jac))
    assert rel < 3e-7, rel  # measured 4.8e-8


def test_multiple_shooting_on_one_and_two_threads_is_bit_identical():
    p = _train()
    o1 = periodic_orbit(p, segments=2, threads=1, progress=False)
    o2 = periodic_orbit(p, segments=2, threads=2, progress=False)
    for name in ("x0", "multipliers", "states", "monodromy"):
        assert np.array_equal(bits(getattr(o1, name)), bits(getattr(o2, name))), name
    b1 = continuation(p, "speed.rpm", 1500.0, 1450.0, segments=2, threads=1, max_points=4, progress=False)
    b2 = continuation(p, "speed.rpm", 1500.0, 1450.0, segments=2, threads=2, max_points=4, progress=False)
    for name in ("param", "x0", "multiplier_real", "multiplier_imag", "dte_pp", "iterations"):
        assert np.array_equal(bits(b1[name].values), bits(b2[name].values)), name
    # and the orbit is single shooting's (two segments, the same orbit to the tolerance)
    one = periodic_orbit(p, progress=False)
    assert np.max(np.abs(one.x0 - o1.x0) / np.asarray(geardyn.model.model_info(p)["state_scale"])) < 1e-7


def test_the_cost_estimate_names_the_period_the_states_and_the_tangent_vectors():
    p = geardyn.load_system(EXAMPLES / "gearbox_two_stage.toml")
    c = cost_estimate(p)
    # 53 mesh periods of stage 1 (19 / 53 and 23 / 71 teeth), 20 states, 18 free (the rigid rotation left out)
    assert round(c["mesh_periods"], 9) == 53 and c["states"] == 20 and c["tangents"] == 18
    assert 0 < c["plain_s"] < c["point_s"] == pytest.approx(c["plain_s"] * (1.26 * (1 + 18) + 7))


def test_bad_corrector_options_are_named():
    p = _pair()
    with pytest.raises(geardyn.ParameterError, match="newton"):
        continuation(p, "omega", 0.5, 0.6, newton="chord")
    with pytest.raises(geardyn.ParameterError, match="threads"):
        continuation(p, "omega", 0.5, 0.6, threads=-1)
    with pytest.raises(geardyn.ParameterError, match="threads"):
        periodic_orbit(p, threads=2000)


def test_the_command_line_says_what_a_point_costs_before_it_starts(tmp_path, capsys):
    from geardyn.cli import main

    out = tmp_path / "frc.zarr"
    sdof = ["--preset", "kahraman_singh1991", "--set", "k_cos=[]", "--set", "ft=[0.1]"]
    assert main(["continue", *sdof, "--param", "omega", "--range", "0.5:0.6", "--max-points", "3", "--out",
                 str(out)]) == 0
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].startswith("cost estimate: an orbit of 1 mesh periods (12.6 dimensionless), 2 states: a point is one flow "
                               "map with 2 tangent vectors"), lines
    assert "3 points at most: up to" in lines[0]
    assert lines[1].startswith("continue: point 0, omega = 0.5"), lines
    # and nothing before a bad option's one-line error
    assert main(["continue", *sdof, "--param", "omega", "--range", "0.5:0.6", "--threads", "-1", "--out",
                 str(tmp_path / "x.zarr")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--threads -1" in err, err
