import math

import numpy as np
import pytest

from geardyn.analysis.chaos01 import mean_square_displacement, oscillatory_term, zero_one_test
from geardyn.errors import ParameterError

N = 3000


def _logistic(r, n=N, x0=0.3, transient=1000):
    x, out = x0, np.empty(n)
    for _ in range(transient):
        x = r * x * (1.0 - x)
    for i in range(n):
        x = r * x * (1.0 - x)
        out[i] = x
    return out


def test_chaotic_logistic_map():
    res = zero_one_test(_logistic(3.97))
    assert res.K > 0.9
    assert res.K_c.shape == res.c.shape == (100,)
    assert res.n_cut == N // 10
    assert np.all((res.c > math.pi / 5) & (res.c < 4 * math.pi / 5))


def test_periodic_logistic_map():
    assert abs(zero_one_test(_logistic(3.55)).K) < 0.1  # period-8 orbit


def test_quasi_periodic_is_regular():
    t = np.arange(N) * 1.3
    assert abs(zero_one_test(np.sin(t) + np.sin(math.sqrt(2.0) * t), n_c=50).K) < 0.2


def test_pure_sine():
    assert abs(zero_one_test(np.sin(0.9 * np.arange(N)) + 2.0).K) < 0.1


def test_deterministic_with_seed():
    phi = _logistic(3.9)
    a, b = zero_one_test(phi, seed=7), zero_one_test(phi, seed=7)
    assert a.K == b.K
    np.testing.assert_array_equal(a.c, b.c)
    assert not np.array_equal(zero_one_test(phi, seed=8).c, a.c)
    g = zero_one_test(phi, seed=np.random.default_rng(7))
    np.testing.assert_array_equal(g.c, a.c)


def test_mean_square_displacement_matches_definition():
    phi = _logistic(3.97, n=400)
    c = np.array([0.7, 1.9, 2.4])
    m = mean_square_displacement(phi, c, 40)
    j = np.arange(1, phi.size + 1)
    for row, cc in zip(m, c):
        p, q = np.cumsum(phi * np.cos(j * cc)), np.cumsum(phi * np.sin(j * cc))
        direct = [np.mean((p[n:] - p[:-n]) ** 2 + (q[n:] - q[:-n]) ** 2) for n in range(1, 41)]
        np.testing.assert_allclose(row, direct, rtol=1e-10)


def test_oscillatory_term_is_the_msd_of_the_mean():
    # a constant phi = mu has M_c(n) = V_osc(c, n) exactly, so D_c = 0
    c = np.array([0.8, 1.5, 2.2])
    lags = np.arange(1, 51)
    m = mean_square_displacement(np.full(500, 1.7), c, 50)
    np.testing.assert_allclose(m, oscillatory_term(1.7, c, lags), rtol=1e-8)


def test_options():
    phi = _logistic(3.97)
    res = zero_one_test(phi, n_c=20, c_range=(1.0, 2.0), n_cut=100)
    assert res.K > 0.9 and res.n_cut == 100 and res.c.shape == (20,)
    assert np.all((res.c > 1.0) & (res.c < 2.0))


@pytest.mark.parametrize(
    "phi,kwargs,name",
    [
        (np.arange(50.0), {}, "phi"),
        (np.ones((100, 2)), {}, "phi"),
        (np.r_[np.arange(200.0), np.nan], {}, "phi"),
        (np.ones(200), {}, "phi"),
        (None, {"n_c": 0}, "n_c"),
        (None, {"c_range": (0.0, 1.0)}, "c_range"),
        (None, {"c_range": (2.0, 1.0)}, "c_range"),
        (None, {"c_range": (1.0, 4.0)}, "c_range"),
        (None, {"n_cut": 1}, "n_cut"),
        (None, {"n_cut": N}, "n_cut"),
    ],
)
def test_invalid_input(phi, kwargs, name):
    phi = np.sin(np.arange(N) * 0.9) if phi is None else phi
    with pytest.raises(ParameterError, match=f"'{name}'"):
        zero_one_test(phi, **kwargs)
