"""Periodic orbits by shooting (geardyn.periodic_orbit): the linear case against
its closed-form steady state, the multipliers against finite differences of the
period map and against the tangent Lyapunov exponents, the seed against its
brute-force steady state, multiple shooting, and the errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.analysis.periodic import periodic_orbit
from geardyn.analysis.periodic.reduced import reduced_coordinates
from geardyn.analysis.periodic.shooting import plain_flow


def _ks():
    return geardyn.presets.kahraman_singh1991()


def _fd_reduced_map(p, orbit, eps=1e-6, rtol=1e-12):
    """Central differences of the reduced period map at the orbit (plain integrations)."""
    red = reduced_coordinates(p)
    y0, c = red.reduce(orbit.x0), red.rigid_part(orbit.x0)
    cols = []
    for j in range(red.dim):
        h = eps * red.scale[red.free[j]]
        yp, ym = y0.copy(), y0.copy()
        yp[j] += h
        ym[j] -= h
        fp = red.reduce(plain_flow(p, red.state(yp, c), 0.0, orbit.period, rtol))
        fm = red.reduce(plain_flow(p, red.state(ym, c), 0.0, orbit.period, rtol))
        cols.append((fp - fm) / (yp[j] - ym[j]))
    return np.column_stack(cols)


def test_the_linear_case_is_the_closed_form_steady_state():
    # no backlash (b = 0: f(x) = x), constant stiffness, one forcing harmonic:
    # x'' + 2 zeta x' + x = F_m + F Omega^2 cos(Omega tau)
    zeta, fm, f1, w = 0.05, 0.1, 0.01, 0.8
    p = geardyn.SdofParams(b=0.0, k_cos=(), ft=(f1,), zeta=zeta, fm=fm, omega=w)
    o = periodic_orbit(p, rtol=1e-12, tol=1e-11)
    amp = f1 * w**2 / (1 - w**2 + 2j * zeta * w)
    x = fm + np.real(amp * np.exp(1j * w * o.t))
    err = np.max(np.abs(o["x"] - x)) / np.max(np.abs(x))
    assert err < 1e-10, err  # measured 7.0e-12 (the issue asks 1e-8)
    # the multipliers are exp(s T) of the two eigenvalues s = -zeta +- i sqrt(1 - zeta^2)
    s = -zeta + 1j * np.sqrt(1 - zeta**2)
    mu = np.exp(s * 2 * np.pi / w)
    assert np.allclose(sorted(o.multipliers, key=np.imag), [np.conj(mu), mu], atol=5e-12)  # measured 6.3e-13
    assert o.stable and o.period == pytest.approx(2 * np.pi / w, rel=1e-15) and o.time_unit == "1"


def test_multipliers_match_differences_of_the_period_map_with_impacts():
    p = _ks()
    o = periodic_orbit(p, tol=1e-11, rtol=1e-12)
    assert {"impact", "contact_loss"} <= set(o.events["kind"])  # the orbit loses and regains contact
    fd = _fd_reduced_map(p, o)
    err = np.max(np.abs(fd - o.monodromy)) / np.max(np.abs(fd))
    assert err < 5e-9, err  # measured 8.5e-10
    mu_fd = np.sort_complex(np.linalg.eigvals(fd))
    assert np.max(np.abs(mu_fd - np.sort_complex(o.multipliers))) < 5e-9  # measured 8.8e-10


def test_the_seed_orbit_excludes_the_rigid_multipliers_and_matches_differences():
    # the seed's 16 states less the free rotation and its rate (th1, dth1 pinned)
    p = geardyn.presets.zhou2015().replace(er=5e-6)
    o = periodic_orbit(p)
    red = reduced_coordinates(p)
    names = [o.state_names[i] for i in red.pinned]
    assert names == ["th1", "dth1"] and o.multipliers.size == 14
    fd = _fd_reduced_map(p, o, eps=1e-5, rtol=1e-11)
    mu_fd = np.linalg.eigvals(fd)
    err = max(np.min(np.abs(mu_fd - m)) for m in o.multipliers)
    assert err < 1e-8, err  # measured 2.0e-9
    assert o.stable and np.all(np.abs(o.multipliers) < 1)


@pytest.mark.parametrize("rho, bound", [(None, 3e-6), (0.0, 2e-9)])
def test_the_seed_orbit_is_the_brute_force_steady_state(rho, bound):
    # 800 r/min, small e_r: period-1 motion; the steady state after 400 revolutions
    # (the slowest multiplier 0.91 per period: 0.91^400 ~ 4e-17) sits on the orbit.
    # Measured: 7.5e-7 state scales with the seed's eccentricities (the same at
    # rtol 1e-11: the brute-force run's absolute angle drifts, th1 = 3.6e-5 rad
    # after 400 revolutions, 8.1e-5 after 600, and eccentric gears' forces
    # depend on it), 3.0e-10 without them (rho1 = rho2 = 0: a turn is an exact symmetry)
    p = geardyn.presets.zhou2015().replace(er=5e-6)
    if rho is not None:
        p = p.replace(rho1=rho, rho2=rho)
    o = periodic_orbit(p, transient_periods=20)
    st = geardyn.steady_state(p, transient_revolutions=400, samples=3)
    red = reduced_coordinates(p)
    for x in st.poincare:
        d = red.norm(red.reduce(x) - red.reduce(o.x0))
        assert d < bound, d
    assert o.iterations >= 1 and o.residual < 1e-9


def test_multipliers_are_the_tangent_lyapunov_exponents_on_a_stable_orbit():
    p = _ks()
    o = periodic_orbit(p)
    lam = geardyn.lyapunov(p, x0=o.x0, transient_revolutions=0, periods=200, n_exponents=2)
    expected = np.sort(np.log(np.abs(o.multipliers)) / o.period)[::-1]
    assert np.allclose(lam.exponents, expected, atol=1e-3), (lam.exponents, expected)  # measured 1.7e-4 (of 0.05)


def test_multiple_shooting_and_period_two_give_the_same_orbit():
    p = _ks()
    one = periodic_orbit(p)
    four = periodic_orbit(p, segments=4)
    assert np.max(np.abs(four.x0 - one.x0)) < 1e-10  # measured 0.0 (the same converged section state)
    assert np.allclose(np.sort_complex(four.multipliers), np.sort_complex(one.multipliers), atol=2e-10)  # measured 3.3e-11
    two = periodic_orbit(p, guess=one, period=2)
    assert np.max(np.abs(two.x0 - one.x0)) < 1e-8 and two.period == pytest.approx(2 * one.period)
    assert np.allclose(np.sort(np.abs(two.multipliers)), np.sort(np.abs(one.multipliers)) ** 2, atol=1e-10)  # measured 1.8e-11
    assert two.states.shape == (two.t.size, 2) and two.t[0] == 0.0 and two.t[-1] == two.period


def test_bad_arguments_and_a_failed_newton_are_named():
    p = _ks()
    with pytest.raises(geardyn.ParameterError, match="period"):
        periodic_orbit(p, period=0)
    with pytest.raises(geardyn.ParameterError, match="segments"):
        periodic_orbit(p, segments=-1)
    with pytest.raises(geardyn.ParameterError, match="guess|x0"):
        periodic_orbit(p, guess=[1.0, 2.0, 3.0])
    with pytest.raises(geardyn.ConvergenceError, match=r"residual .* after 1 iterations") as e:
        periodic_orbit(p, guess=[5.0, 3.0], max_iter=1, tol=1e-13, transient_periods=0)
    assert isinstance(e.value, geardyn.IntegrationError)


@pytest.mark.parametrize("segments", [1, 4])
def test_an_unstable_orbit_is_found_by_single_and_multiple_shooting(segments):
    # the middle (unstable) orbit of the softening pair at Omega = 0.6552, from a guess 0.02 off the
    # orbit that continuation (Newton's corrector, whose branch has a point at this Omega) found there
    p = geardyn.presets.kahraman_singh1991().replace(k_cos=(), ft=(0.1,), omega=0.6551851488693053)
    ds = geardyn.continuation(p.replace(omega=0.5), "omega", 0.5, 1.0, ds_max=0.1, newton="full")
    i = int(np.argmin(np.abs(ds.param.values - p.omega) + 10 * ds.stable.values))
    x_branch = ds.x0.values[i]
    o = periodic_orbit(p, guess=x_branch + np.array([0.02, -0.01]), segments=segments, transient_periods=0)
    assert not o.stable and o.max_multiplier > 2  # measured 2.365
    assert np.max(np.abs(o.x0 - x_branch)) < 1e-8  # measured 2.0e-9 (the branch's own tolerance 1e-9)


def test_the_seed_as_a_gear_train_has_the_seed_multipliers():
    s = geardyn.load_system(Path(__file__).parents[1] / "examples" / "zhou2015.toml").replace({"mesh.0.er": 5e-6})
    o = periodic_orbit(s)
    red = reduced_coordinates(s)
    assert [o.state_names[i] for i in red.pinned] == ["gear1.th", "gear1.dth"]
    q = periodic_orbit(geardyn.presets.zhou2015().replace(er=5e-6))
    assert np.max(np.abs(np.sort_complex(o.multipliers) - np.sort_complex(q.multipliers))) < 3e-8  # measured 4.4e-9
