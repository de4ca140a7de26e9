"""Reduced coordinates of a model for shooting: its state without the neutral
rigid-body directions.

The gear models' absolute angles carry a free rotation of the whole train (and,
with torque laws at both ends, its rate): along those directions the motion
neither grows nor decays, the period map has multipliers of exactly 1 there, and
the angles may drift, so `x(T) = x(0)` has no isolated solution. The model says
which directions are neutral by its projection `remove_neutral`
(`_core.Model.neutral_projection()`, `P`): `P` removes the rigid components and
pins the components that carry them (`th1`, `dth1` of the 8-DOF model) to 0.
The reduced coordinates are the other components of `P x` (the relative
angles, lateral and rate coordinates); a state is rebuilt from them as
`x = E y + c`, with `c` a fixed rigid-body part (`P c = 0`). The reduced period
map `y -> (P phi_T(E y + c))[free]` does not depend on `c` (exactly so without
eccentricity: a turn of the train changes no force), its derivative is
`(P Phi)[free, free]`, and the eigenvalues of that matrix are the Floquet
multipliers with the neutral ones excluded (the rigid subspace, the kernel of
`P`, is invariant under `Phi`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ...model import compiled, model_info


@dataclass(frozen=True)
class Reduced:
    """The reduced coordinates of one model: `free` (state indices kept),
    `pinned` (the indices carrying the neutral directions), the projection `P`
    (n x n) and the state scales (for norms)."""

    P: np.ndarray
    free: np.ndarray
    pinned: np.ndarray
    scale: np.ndarray

    @property
    def dim(self) -> int:
        """Number of reduced coordinates."""
        return int(self.free.size)

    def reduce(self, x: np.ndarray) -> np.ndarray:
        """The reduced coordinates of a full state `x` (or of a difference)."""
        return (self.P @ x)[self.free]

    def rigid_part(self, x: np.ndarray) -> np.ndarray:
        """The rigid-body part `c = x - E y` of a full state (`P c = 0`)."""
        c = np.array(x, dtype=float)
        c[self.free] -= self.reduce(x)
        return c

    def state(self, y: np.ndarray, c: np.ndarray) -> np.ndarray:
        """The full state `E y + c`."""
        x = np.array(c, dtype=float)
        x[self.free] += y
        return x

    def jacobian(self, phi: np.ndarray) -> np.ndarray:
        """The reduced derivative `(P Phi)[free, free]` of a flow map with fundamental matrix `phi`."""
        return (self.P @ phi)[np.ix_(self.free, self.free)]

    def jacobian_of_columns(self, phi_free: np.ndarray) -> np.ndarray:
        """The reduced derivative from the free columns `Phi[:, free]` of a fundamental matrix
        (n x k): `(P Phi[:, free])[free]`."""
        return (self.P @ phi_free)[self.free]

    def norm(self, dy: np.ndarray) -> float:
        """The largest component of a reduced vector (or of stacked ones, segment after segment) in state scales."""
        if not dy.size:
            return 0.0
        return float(np.max(np.abs(dy.reshape(-1, self.dim)) / self.scale[self.free]))


def reduced_coordinates(p) -> Reduced:
    """The reduced coordinates of the model of `p` (kept with the parameter set)."""
    return p._memo("reduced_coordinates", lambda: _build(p))


def _build(p) -> Reduced:
    P = np.asarray(compiled(p).neutral_projection(), dtype=float)
    pinned = np.flatnonzero(np.all(P == 0.0, axis=1))
    free = np.flatnonzero(~np.all(P == 0.0, axis=1))
    # the shooting needs P to be a projection whose range is spanned by the free components
    if not (np.allclose(P @ P, P, atol=1e-12) and np.allclose(P[np.ix_(free, free)], np.eye(free.size), atol=1e-12)):
        raise ParameterError(f"model '{p.model}': its neutral projection is not coordinate-aligned; shooting needs one")
    return Reduced(P=P, free=free, pinned=pinned, scale=np.asarray(model_info(p)["state_scale"], dtype=float))


__all__ = ["Reduced", "reduced_coordinates"]
