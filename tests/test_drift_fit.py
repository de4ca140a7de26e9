"""The drift check's least-squares fit (`geardyn.analysis.drift._least_squares`: normal
equations accumulated block by block, the harmonics of uniform samples from one table) against
NumPy's QR least squares of the whole design matrix, and against known coefficients."""

import numpy as np
import pytest

from geardyn.analysis import drift


def _reference(tc, th, ws):
    cols = [np.ones_like(tc), tc]
    for w in ws:
        cols += [np.sin(w * tc), np.cos(w * tc)]
    a = np.column_stack(cols)
    scale = np.linalg.norm(a, axis=0)
    coef, *_ = np.linalg.lstsq(a / scale, th, rcond=None)
    return coef / scale


@pytest.mark.parametrize("uniform", [True, False])
def test_the_blockwise_fit_is_the_least_squares_solution(uniform, monkeypatch):
    monkeypatch.setattr(drift, "FIT_BLOCK", 1000)  # several blocks and a short last one
    rng = np.random.default_rng(7)
    ws = np.array([1.3, 97.0, 311.0, 712.5])
    n = 10_537
    # uniform: a grid whose last sample falls between two of its times (as a record ending at t_end)
    tc = np.append(np.arange(n - 1) * 1.9e-3, (n - 2.6) * 1.9e-3) if uniform else np.sort(rng.uniform(0.0, 20.0, n))
    truth = np.array([0.25, 1.7, 0.3, -0.2, 1e-3, 2e-3, -4e-4, 5e-4, 1e-5, -2e-5])
    th = truth[0] + truth[1] * tc
    for k, w in enumerate(ws):
        th = th + truth[2 + 2 * k] * np.sin(w * tc) + truth[3 + 2 * k] * np.cos(w * tc)
    noisy = th + 1e-6 * rng.standard_normal(n)  # what the fit does not model
    assert (drift._grid_step(tc) > 0) == uniform  # the table of harmonics for the uniform grid
    got, ref = drift._least_squares(tc, noisy, ws), _reference(tc, noisy, ws)
    # measured: the drift coefficient 2.8e-15 (uniform) and 2.0e-15 (random times) relative to
    # the QR solution; every coefficient within 1.2e-11 and 3.4e-10 of its size (the normal
    # equations square the condition number)
    assert abs(got[1] / ref[1] - 1) < 1e-14
    assert np.max(np.abs(got - ref) / np.maximum(np.abs(ref), 1e-6)) < 2e-9
    exact = drift._least_squares(tc, th, ws)
    # without the noise the coefficients themselves: measured 8.9e-16 on the drift (both grids)
    assert abs(exact[1] - truth[1]) < 1e-14
