"""The 0-1 test for chaos (Gottwald & Melbourne), correlation method.

For an observable phi(j), j = 1..N, of a deterministic system and a frequency
c in (0, pi), the translation variables

    p_c(n) = sum_{j=1}^{n} phi(j) cos(j c),    q_c(n) = sum_{j=1}^{n} phi(j) sin(j c)

are bounded for regular (periodic or quasi-periodic) dynamics and behave like
a Brownian motion for chaotic dynamics. Their mean square displacement

    M_c(n) = 1/(N - n) sum_{j=1}^{N-n} [p_c(j+n) - p_c(j)]^2 + [q_c(j+n) - q_c(j)]^2,

for n = 1..n_cut (n_cut = N/10), less its oscillatory term

    V_osc(c, n) = (E phi)^2 (1 - cos(n c)) / (1 - cos c),    E phi = mean of phi,

gives D_c(n) = M_c(n) - V_osc(c, n), and the growth rate

    K_c = corr(n, D_c(n))   (Pearson correlation over n = 1..n_cut).

K = median over n_c random c in (pi/5, 4 pi/5) of K_c is near 0 for regular and
near 1 for chaotic dynamics; the median discards the isolated resonant c.

Sample a continuous-time trajectory coarsely (e.g. once per excitation period,
or a Poincare section): oversampled data give K near 0 for chaotic dynamics.

References
----------
G. A. Gottwald, I. Melbourne, "On the implementation of the 0-1 test for chaos",
SIAM J. Appl. Dyn. Syst. 8(1), 129-145 (2009).
G. A. Gottwald, I. Melbourne, "A new test for chaos in deterministic systems",
Proc. R. Soc. Lond. A 460, 603-611 (2004).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError

MIN_SAMPLES = 100


@dataclass(frozen=True, eq=False)
class ZeroOneResult:
    """Result of `zero_one_test`.

    Attributes
    ----------
    K : median of K_c (near 0: regular, near 1: chaotic).
    K_c : (n_c,) asymptotic growth rate of D_c for each c.
    c : (n_c,) the frequencies c used (rad per sample).
    n_cut : the largest displacement n used.
    """

    K: float
    K_c: np.ndarray
    c: np.ndarray
    n_cut: int


def zero_one_test(
    phi: Any,
    *,
    n_c: int = 100,
    c_range: tuple[float, float] = (math.pi / 5, 4 * math.pi / 5),
    seed: int | np.random.Generator | None = 0,
    n_cut: int | None = None,
) -> ZeroOneResult:
    """The 0-1 test for chaos of the time series `phi` (see module docstring).

    Parameters
    ----------
    phi : (N,) finite, non-constant samples of one observable, N >= 100
        (the test is reliable for N of a few thousand).
    n_c : number of frequencies c, drawn uniformly in `c_range`.
    c_range : (lo, hi) with 0 < lo < hi < pi.
    seed : seed of the numpy Generator drawing c (same seed, same result), or a Generator.
    n_cut : largest displacement n, 2 <= n_cut <= N/2; default N // 10.
    """
    x = np.asarray(phi, dtype=float)
    if x.ndim != 1:
        raise ParameterError(f"invalid argument 'phi': shape {x.shape}, allowed a 1-D array")
    n = x.size
    if n < MIN_SAMPLES:
        raise ParameterError(f"invalid argument 'phi': {n} samples, allowed at least {MIN_SAMPLES}")
    if not np.all(np.isfinite(x)):
        raise ParameterError("invalid argument 'phi': all values must be finite")
    if np.ptp(x) == 0.0:
        raise ParameterError("invalid argument 'phi': the series is constant; allowed a non-constant series")
    if not isinstance(n_c, (int, np.integer)) or isinstance(n_c, bool) or n_c < 1:
        raise ParameterError(f"invalid argument 'n_c' = {n_c!r}: allowed an integer >= 1")
    try:
        lo, hi = (float(v) for v in c_range)
    except (TypeError, ValueError):
        raise ParameterError(f"invalid argument 'c_range' = {c_range!r}: allowed (lo, hi) with 0 < lo < hi < pi") from None
    if not (0.0 < lo < hi < math.pi):
        raise ParameterError(f"invalid argument 'c_range' = {c_range!r}: allowed (lo, hi) with 0 < lo < hi < pi")
    if n_cut is None:
        n_cut = n // 10
    elif not isinstance(n_cut, (int, np.integer)) or isinstance(n_cut, bool) or not (2 <= n_cut <= n // 2):
        raise ParameterError(f"invalid argument 'n_cut' = {n_cut!r}: allowed an integer >= 2 and <= N/2 = {n // 2}")
    n_cut = int(n_cut)

    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    c = np.sort(rng.uniform(lo, hi, size=int(n_c)))
    lags = np.arange(1, n_cut + 1)
    d = mean_square_displacement(x, c, n_cut) - oscillatory_term(x.mean(), c, lags)
    k_c = _correlation(lags, d)
    return ZeroOneResult(K=float(np.median(k_c)), K_c=k_c, c=c, n_cut=n_cut)


def mean_square_displacement(phi: np.ndarray, c: np.ndarray, n_cut: int) -> np.ndarray:
    """M_c(n) for each c (rows) and n = 1..n_cut (columns), by FFT autocorrelation.

    With z_j = p_c(j) + i q_c(j): sum_j |z_{j+n} - z_j|^2
    = sum_{j<=N-n} (|z_{j+n}|^2 + |z_j|^2) - 2 Re sum_j z_{j+n} conj(z_j).
    """
    n = phi.size
    j = np.arange(1, n + 1)
    z = np.cumsum(phi * np.exp(1j * np.outer(c, j)), axis=1)
    size = 1 << (2 * n - 1).bit_length()
    spec = np.fft.fft(z, size, axis=1)
    cross = np.fft.ifft(spec * np.conj(spec), axis=1)[:, 1 : n_cut + 1].real
    sq = np.abs(z) ** 2
    csum = np.concatenate([np.zeros((len(c), 1)), np.cumsum(sq, axis=1)], axis=1)
    lags = np.arange(1, n_cut + 1)
    head = csum[:, -1][:, None] - csum[:, lags]  # sum of |z_j|^2 for j > n
    tail = csum[:, n - lags]  # sum of |z_j|^2 for j <= N - n
    return (head + tail - 2.0 * cross) / (n - lags)


def oscillatory_term(mean: float, c: np.ndarray, lags: np.ndarray) -> np.ndarray:
    """V_osc(c, n) = (E phi)^2 (1 - cos(n c)) / (1 - cos c), rows c, columns n."""
    return mean**2 * (1.0 - np.cos(np.outer(c, lags))) / (1.0 - np.cos(c))[:, None]


def _correlation(lags: np.ndarray, d: np.ndarray) -> np.ndarray:
    xi = lags - lags.mean()
    dev = d - d.mean(axis=1, keepdims=True)
    den = np.sqrt(np.sum(xi**2) * np.sum(dev**2, axis=1))
    with np.errstate(invalid="ignore", divide="ignore"):
        r = (dev @ xi) / den
    return np.where(den > 0, r, 0.0)


__all__ = ["ZeroOneResult", "zero_one_test", "mean_square_displacement", "oscillatory_term"]
