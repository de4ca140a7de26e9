"""Detection and location of the bifurcations and contact changes along a
branch of periodic orbits, between two consecutive points `a`, `b`:

- fold (saddle-node): the parameter component of the tangent changes sign (a
  real multiplier passes +1 where the branch turns back);
- branch point: det(M - I) changes sign without a fold (a real multiplier
  passes +1 on a branch that does not turn);
- period doubling: det(M + I) changes sign (a real multiplier passes -1);
- Neimark-Sacker (torus): the number of complex multipliers outside the unit
  circle changes (a complex pair passes |mu| = 1);
- grazing: the orbit's smallest or largest value of a switching function
  (`delta - b`, `delta + b` of a mesh) passes 0: the orbit touches a contact
  boundary (where it starts, or stops, losing contact).

Each is located by regula falsi (Illinois) on the arclength from `a`, with
corrector solves at the trial steps, to `LOCATE_TOL` of the parameter range or
`LOCATE_ITER` solves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .branch import switching_margins

#: Corrector solves at most per located bifurcation.
LOCATE_ITER = 12
#: Location tolerance, relative to the parameter range.
LOCATE_TOL = 1e-7
#: |Im mu| below this (relative to |mu|) counts as a real multiplier.
REAL_TOL = 1e-7


@dataclass(frozen=True)
class Bifurcation:
    """A located bifurcation or contact change: its kind, the parameter value,
    the index of the branch point before it, and the point found there."""

    kind: str
    param: float
    after: int
    point: object  # continuation.Point
    detail: str = ""


def multipliers(pt) -> np.ndarray:
    M = pt.ev.monodromy()
    return np.linalg.eigvals(M) if M.size else np.zeros(0, complex)


def fold_test(cont, pt) -> float:
    return float(pt.tau[-1])


def branch_point_test(cont, pt) -> float:
    M = pt.ev.monodromy()
    return float(np.linalg.det(M - np.eye(M.shape[0])))


def period_doubling_test(cont, pt) -> float:
    M = pt.ev.monodromy()
    return float(np.linalg.det(M + np.eye(M.shape[0])))


def _complex(mu: np.ndarray) -> np.ndarray:
    return mu[np.abs(mu.imag) > REAL_TOL * np.maximum(np.abs(mu), 1e-300)]


def torus_count(pt) -> int:
    return int(np.sum(np.abs(_complex(multipliers(pt))) > 1.0))


def torus_test(cont, pt) -> float:
    c = _complex(multipliers(pt))
    if not c.size:
        return float("nan")
    m = np.abs(c)
    return float(m[np.argmin(np.abs(m - 1.0))] - 1.0)


def locate(cont, a, b, test, kind: str, after: int, detail: str = "") -> Bifurcation:
    """Regula falsi on the arclength between `a` (s = 0) and `b`."""
    lo, hi = 0.0, b.s - a.s
    f_lo, f_hi = test(cont, a), test(cont, b)
    best, side = (b if abs(f_hi) < abs(f_lo) else a), 0
    for _ in range(LOCATE_ITER):
        if not (np.isfinite(f_lo) and np.isfinite(f_hi)) or f_lo == f_hi:
            break
        s = hi - f_hi * (hi - lo) / (f_hi - f_lo)
        if not lo < s < hi:
            s = 0.5 * (lo + hi)
        pt = cont.correct(a, s, bend_ok=True)
        if pt is None:
            break
        best = pt
        f = test(cont, pt)
        if not np.isfinite(f) or f == 0:
            break
        if np.sign(f) == np.sign(f_lo):
            lo, f_lo = s, f
            if side == -1:
                f_hi /= 2  # Illinois: the stale end's value halved
            side = -1
        else:
            hi, f_hi = s, f
            if side == 1:
                f_lo /= 2
            side = 1
        if hi - lo < LOCATE_TOL:  # the bracket in scaled arclength bounds the parameter's in units of the range
            break
    return Bifurcation(kind=kind, param=best.param, after=after, point=best, detail=detail)


def detect(cont, a, b, after: int) -> list[Bifurcation]:
    """The bifurcations and contact changes between consecutive points `a`, `b`."""
    found = []
    fold = fold_test(cont, a) * fold_test(cont, b) < 0
    if fold:
        found.append(locate(cont, a, b, fold_test, "fold", after))
    elif np.sign(branch_point_test(cont, a)) != np.sign(branch_point_test(cont, b)):
        found.append(locate(cont, a, b, branch_point_test, "branch_point", after))
    if np.sign(period_doubling_test(cont, a)) != np.sign(period_doubling_test(cont, b)):
        found.append(locate(cont, a, b, period_doubling_test, "period_doubling", after))
    if torus_count(a) != torus_count(b) and np.isfinite(torus_test(cont, a)) and np.isfinite(torus_test(cont, b)):
        found.append(locate(cont, a, b, torus_test, "neimark_sacker", after))
    ga, gb = switching_margins(cont, a), switching_margins(cont, b)
    for i in range(ga.shape[0]):
        for side, word in ((0, "min"), (1, "max")):
            if np.sign(ga[i, side]) != np.sign(gb[i, side]) and ga[i, side] != 0:
                test = (lambda c, pt, i=i, side=side: float(switching_margins(c, pt)[i, side]))
                found.append(locate(cont, a, b, test, "grazing", after, detail=f"switching function {i} ({word})"))
    found.sort(key=lambda f: abs(f.param - a.param))
    return found


__all__ = ["Bifurcation", "detect", "locate", "LOCATE_ITER", "LOCATE_TOL"]
