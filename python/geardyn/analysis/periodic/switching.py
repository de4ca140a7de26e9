"""Branch switching at a period doubling: the period-2n orbit born where a
period-n orbit's multiplier passes -1."""

from __future__ import annotations

import numpy as np

from ...errors import ConvergenceError, ParameterError
from .orbit import PeriodicOrbit, periodic_orbit
from .reduced import reduced_coordinates

#: Starting offsets along the critical eigenvector, in state scales (tried in turn).
OFFSETS = (1e-3, 1e-2, 5e-2, 2e-1)


def doubled_orbit(orbit: PeriodicOrbit, **kwargs) -> PeriodicOrbit:
    """The orbit of twice the period of `orbit` (a period-n orbit just past a
    period doubling: a real multiplier below -1, or near it): Newton on the
    period-2n map from `orbit.x0` moved along the eigenvector of the multiplier
    nearest -1, by `OFFSETS` state scales in turn until it converges to an orbit
    other than `orbit` itself. Keyword arguments go to `periodic_orbit`. A
    ConvergenceError if none is found."""
    if not isinstance(orbit, PeriodicOrbit):
        raise ParameterError(f"invalid argument 'orbit': allowed a PeriodicOrbit, got {type(orbit).__name__}")
    p = orbit.params
    red = reduced_coordinates(p)
    mu, vecs = np.linalg.eig(orbit.monodromy)
    j = int(np.argmin(np.abs(mu + 1.0)))
    if abs(mu[j].imag) > 1e-9 or mu[j].real > 0:
        raise ParameterError(f"orbit: no real negative multiplier (nearest to -1: {mu[j]:.4g}); not a period doubling")
    v = np.real(vecs[:, j])
    v = v / np.max(np.abs(v) / red.scale[red.free])  # one state scale in its largest component
    y0, c = red.reduce(orbit.x0), red.rigid_part(orbit.x0)
    n = orbit.period_multiple
    for eps in OFFSETS:
        for sign in (1.0, -1.0):
            guess = red.state(y0 + sign * eps * v, c)
            try:
                o = periodic_orbit(p, guess, 2 * n, transient_periods=0, **kwargs)
            except ConvergenceError:
                continue
            if red.norm(red.reduce(o.x0) - red.reduce(orbit.x0)) > 1e3 * max(o.residual, orbit.residual, 1e-12):
                # not the period-n orbit again: the two points of the doubled orbit on the section differ
                mid = o.states[np.searchsorted(o.t, o.period / 2)]
                if red.norm(red.reduce(mid) - red.reduce(o.x0)) > 1e-6:
                    return o
    raise ConvergenceError("doubled orbit: Newton on the doubled period converged only to the original orbit (or not "
                           f"at all) from offsets {OFFSETS} state scales along the critical eigenvector")


__all__ = ["doubled_orbit", "OFFSETS"]
