"""The damped, non-conservative eigenvalues of a gear train's linearization: the whirl
frequencies and growth rates with the bearings' damping and cross-coupled (circulatory)
stiffness, which the undamped modes (`geardyn.modes`) leave out or refuse.

At the operating point (every mesh in contact at its mean stiffness, the nominal speeds;
`compiled(system).linearization()`), the free motion obeys

    M q'' + (C + G) q' + (K - Kc + N) q = 0

(`K` with each bearing's stiffness `[[kx, kxy], [kyx, ky]]`, not symmetric where
`kxy != kyx`; `C` with its damping; `G` the gyroscopic and `Kc`, `N` the carrier-rotation
terms). `damped_modes` solves the state-space eigenproblem of these equations as a
standard one (`scipy.linalg.eig`), `M = L L^T` factored:

    [[0, I], [-L^-1 K' L^-T, -L^-1 (C + G) L^-T]] z = lambda z,

and reports the oscillating eigenvalues (Im lambda > 0): the damped frequency
`Im lambda / (2 pi)` (Hz) and the growth rate `Re lambda` (1/s; > 0: the motion grows, the
operating point is unstable, e.g. a cross-coupled stiffness above its damping's
`kxy > c w` on a Jeffcott rotor). Eigenvalues with |lambda| below `RIGID_RTOL` of the
largest are the rigid rotation, left out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import GeardynError

#: |lambda| at or below this fraction of the largest is a rigid-body eigenvalue (left out).
RIGID_RTOL = 1e-7


@dataclass(frozen=True)
class DampedModes:
    """The oscillating eigenvalues of the damped linearization, lowest damped frequency first:
    `eigenvalues` (1/s, Im > 0), `frequency_hz` (Im / 2 pi), `growth_rate` (Re, 1/s),
    `damping_ratio` (-Re / |lambda|); `non_oscillating` the number of real ones left out."""

    eigenvalues: np.ndarray
    frequency_hz: np.ndarray
    growth_rate: np.ndarray
    damping_ratio: np.ndarray
    non_oscillating: int

    @property
    def stable(self) -> bool:
        """True when no oscillating mode grows (every growth rate <= 0)."""
        return not bool(np.any(self.growth_rate > 0.0))


def damped_eigenvalues(M: Any, K: Any, C: Any) -> np.ndarray:
    """Every eigenvalue of `M q'' + C q' + K q = 0` (`M` symmetric positive definite; `K`, `C`
    any real n x n), by the standard eigenproblem of the mass-normalised state matrix."""
    import scipy.linalg  # heavy: imported on first use

    M, K, C = (np.asarray(a, dtype=float) for a in (M, K, C))
    n = M.shape[0]
    L = scipy.linalg.cholesky(M, lower=True)
    Li = scipy.linalg.solve_triangular(L, np.eye(n), lower=True)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Li @ K @ Li.T, -Li @ C @ Li.T]])
    lam = scipy.linalg.eigvals(A)
    if not np.all(np.isfinite(lam)):
        raise GeardynError("damped modes: the eigensolver returned non-finite values")
    return lam


def damped_modes(system: Any) -> DampedModes:
    """The oscillating eigenvalues of `system`'s damped linearization (the module's notes)."""
    from .model import compiled

    lin = compiled(system).linearization()
    K = np.asarray(lin["K"]) - np.asarray(lin["centripetal"]) + np.asarray(lin["circulatory"])
    C = np.asarray(lin["C"]) + np.asarray(lin["gyroscopic"])
    lam = damped_eigenvalues(lin["M"], K, C)
    top = float(np.max(np.abs(lam))) if lam.size else 0.0
    elastic = np.abs(lam) > RIGID_RTOL * top
    osc = lam[elastic & (lam.imag > 0)]
    osc = osc[np.argsort(osc.imag, kind="stable")]
    real = int(np.count_nonzero(elastic & (lam.imag == 0)))
    return DampedModes(eigenvalues=osc, frequency_hz=osc.imag / (2.0 * math.pi), growth_rate=osc.real.copy(),
                       damping_ratio=-osc.real / np.abs(osc), non_oscillating=real)


__all__ = ["DampedModes", "damped_modes", "damped_eigenvalues", "RIGID_RTOL"]
