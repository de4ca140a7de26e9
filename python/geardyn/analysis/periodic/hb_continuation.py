"""Pseudo-arclength continuation of harmonic-balance orbits in one parameter
(`geardyn.continuation(..., method="hb")`).

The unknowns are the free Fourier coefficients and the parameter, `z = (u,
lambda)`, scaled as the shooting branch's (`u` so that its norm is the RMS
over the period of the state in state scales, `lambda` by `|stop - start|`),
so `ds` means about the same for both methods. Predictor, Keller's
corrector, step control and the bifurcation tests are those of
`continuation.py` and `bifurcations.py`: only the residual differs (the
Galerkin residual of `harmonic_balance.py` in place of the shooting
mismatch). `dF/du` is the AFT Newton matrix (dense, or GMRES on the
bordered system for large problems); `dF/dlambda` a forward difference. At
every converged point the orbit's state at t = 0 is handed to the shooting's
flow map for the monodromy (stability, period-doubling, Neimark-Sacker and
branch-point tests, contact events).

At a fold a Floquet multiplier crosses +1, which is also the branch-point
test's sign change; shooting sees both in the same step, but the HB fold (its
tangent turning in `lambda`) is offset from the exact flow's multiplier
crossing (by the truncation error of the H harmonics and the fold's location
on the HB branch), so the crossing can land
in the next step and read as a branch point beside the fold. A branch point
within `FOLD_SHADOW` of the range from a fold of the same branch is dropped as
that fold's own crossing (measured: 3.9e-5 apart, 1.3e-4 of the range, on the
Kahraman-Singh pair at H = 40).
"""

from __future__ import annotations

import numpy as np

from ... import _rules as R
from ...errors import IntegrationError, ParameterError
from ...model import facts
from ...varied import expand
from . import bifurcations as B
from .branch import to_dataset
from .harmonic_balance import (HARMONICS, OVERSAMPLING, Discretisation, floquet, harmonic_balance, linear_solve,
                               sample_count, series_at)
from .steps import DLAMBDA, MIN_COS, Point
from .steps import march
from .steps import stable as _stable
from .reduced import reduced_coordinates


class HBEvaluation:
    """One converged harmonic-balance point as the branch code reads a shooting
    evaluation: `maps` (one record with the orbit's samples `t`, `states` and the
    contact events of the flow from its `x0`), `ys`, `cs` (the reduced state and
    rigid part at t = 0), `monodromy()` and the residual."""

    def __init__(self, q, disc: Discretisation, X: np.ndarray, x: np.ndarray, residual: np.ndarray, rtol: float):
        self.X, self.residual = X, residual
        x0 = series_at(X, disc.H, disc.T, np.zeros(1))[0]
        red = disc.red
        self.ys, self.cs = red.reduce(x0)[None, :], red.rigid_part(x0)[None, :]
        M, _, ev = floquet(q, x0, disc.T, rtol)
        self._M = M
        d = ev.maps[0]
        self.maps = [{"t": disc.t, "states": np.asarray(x), "event_t": d["event_t"], "event_mesh": d["event_mesh"],
                      "event_kind": d["event_kind"]}]

    def monodromy(self) -> np.ndarray:
        return self._M


class HBContinuation:
    """The branch problem by harmonic balance (the attributes the branch and
    bifurcation code read: `p`, `param`, `start`, `stop`, `period`, `m`, `rtol`,
    `tol`, `red`, `span`, `params_at`, `correct`, `residual_norm`)."""

    def __init__(self, p, param: str, start: float, stop: float, *, period: int, harmonics: int, oversampling: int,
                 rtol: float, tol: float, max_iter: int):
        self.p, self.param, self.start, self.stop = p, param, float(start), float(stop)
        self.period, self.m, self.rtol, self.tol, self.max_iter = period, 1, rtol, tol, max_iter
        self.H, self.N = harmonics, sample_count(harmonics, oversampling)
        self.red = reduced_coordinates(p)
        self.span = abs(self.stop - self.start)
        first = Discretisation(p, self.H, self.N, period)
        self.scale, self.unit, self.mask, self.size = first.scale, first.unit, first.mask, first.size
        self.fixed = None  # coefficients holding the pinned components' means (from the first orbit)

    def params_at(self, lam: float):
        return expand(self.p, self.param, lam)

    def disc_at(self, lam: float) -> tuple:
        q = self.params_at(lam)
        d = Discretisation(q, self.H, self.N, self.period)
        d.scale, d.unit = self.scale, self.unit  # the unknowns' units of the whole branch
        return q, d

    def split(self, z: np.ndarray) -> tuple[np.ndarray, float]:
        X = np.array(self.fixed, dtype=float)
        X[self.mask] = z[:-1] * self.unit[self.mask]
        return X, float(z[-1] * self.span)

    def join(self, X: np.ndarray, lam: float) -> np.ndarray:
        return np.concatenate([(X / self.unit)[self.mask], [lam / self.span]])

    def residual_norm(self, ev: HBEvaluation) -> float:
        return float(np.max(np.abs(ev.residual))) if ev.residual.size else 0.0

    def d_lambda(self, X: np.ndarray, lam: float, r: np.ndarray) -> np.ndarray:
        h = DLAMBDA * self.span
        _, d = self.disc_at(lam + h)
        rp, _ = d.residual(X)
        return (rp - r) / (h / self.span)

    def linearised(self, d: Discretisation, X: np.ndarray, x: np.ndarray, lam: float, r: np.ndarray):
        A = d.jacobian_samples(x)
        matvec, cols = d.operator(A)
        return matvec, cols, d.preconditioner(A), self.d_lambda(X, lam, r)

    def tangent(self, lin, prev: np.ndarray) -> np.ndarray:
        """The unit null vector of [dF/du, dF/dlambda], oriented along `prev`."""
        matvec, cols, pre, Fl = lin
        b = np.zeros(self.size + 1)
        b[-1] = 1.0
        tau = linear_solve(matvec, cols, pre, self.size, b, border=(Fl, prev[:-1], prev[-1]))
        tau /= np.linalg.norm(tau)
        return tau if tau @ prev > 0 else -tau

    def correct(self, a: Point, ds: float, bend_ok: bool = False) -> Point | None:
        """The point at arclength `ds` from `a` along its tangent (None if the corrector
        fails, or if the tangent turns by more than arccos(MIN_COS) and not `bend_ok`)."""
        z_pred = a.z + ds * a.tau
        z = z_pred.copy()
        try:
            for it in range(self.max_iter + 1):
                X, lam = self.split(z)
                q, d = self.disc_at(lam)
                r, x = d.residual(X)
                lin = self.linearised(d, X, x, lam, r)
                if np.max(np.abs(r)) < self.tol:
                    tau = self.tangent(lin, a.tau)
                    if tau @ a.tau < MIN_COS and not bend_ok:
                        return None
                    ev = HBEvaluation(q, d, X, x, r, self.rtol)
                    return Point(z=z, tau=tau, param=lam, ev=ev, iterations=it, s=a.s + ds)
                if it == self.max_iter:
                    return None
                matvec, cols, pre, Fl = lin
                b = -np.concatenate([r, [a.tau @ (z - z_pred)]])
                dz = linear_solve(matvec, cols, pre, self.size, b, border=(Fl, a.tau[:-1], a.tau[-1]))
                if not np.all(np.isfinite(dz)) or np.linalg.norm(dz) > 2.0 * abs(ds) + 1e-3:
                    return None  # the corrector runs off (towards another branch)
                z = z + dz
        except (IntegrationError, ParameterError, np.linalg.LinAlgError):
            return None
        return None

    def first_point(self, orbit) -> Point:
        """The point of a converged orbit at `start`, its tangent pointing towards `stop`."""
        self.fixed = np.array(orbit.coefficients, dtype=float)
        z = self.join(self.fixed, self.start)
        X, lam = self.split(z)
        q, d = self.disc_at(lam)
        r, x = d.residual(X)
        prev = np.zeros(z.size)
        prev[-1] = np.sign(self.stop - self.start)
        tau = self.tangent(self.linearised(d, X, x, lam, r), prev)
        return Point(z=z, tau=tau, param=self.start, ev=HBEvaluation(q, d, X, x, r, self.rtol),
                     iterations=orbit.iterations)


def continuation_hb(p, param: str, start: float, stop: float, *, guess, period: int, ds: float, ds_min: float,
                    ds_max: float, max_points: int, transient_periods: float, rtol: float, tol: float, max_iter: int,
                    harmonics: int, oversampling: int, detect: bool, progress):
    """The branch by harmonic balance (the arguments checked by `continuation`); the
    dataset of `continuation` with the attributes `method` = "hb" and `harmonics`."""
    harmonics = HARMONICS.check("harmonics", harmonics)
    oversampling = OVERSAMPLING.check("oversampling", oversampling)
    if progress is not None and progress is not False and not callable(progress):
        raise ParameterError(f"invalid argument 'progress' = {R.show(progress)}: allowed None, False or a callable "
                             "progress(index, value, stable) with method='hb'")
    progress = progress if callable(progress) else None
    q0 = expand(p, param, start)
    cont = HBContinuation(p, param, start, stop, period=period, harmonics=harmonics, oversampling=oversampling,
                          rtol=rtol, tol=tol, max_iter=max_iter)
    orbit = harmonic_balance(q0, guess, period, harmonics=harmonics, oversampling=oversampling,
                             transient_periods=transient_periods, tol=tol, stability="none", rtol=rtol)
    points, found = [cont.first_point(orbit)], []
    if progress:
        progress(0, points[0].param, _stable(points[0]))
    reason, ds = march(cont, points, found, ds, param=param, lo=min(start, stop), hi=max(start, stop),
                       max_points=max_points, ds_min=ds_min, ds_max=ds_max, detect=detect, progress=progress)
    found = _without_fold_shadows(found, abs(stop - start))
    return to_dataset(cont, points, found, reason, method="hb", harmonics=harmonics,
                      samples_per_period=cont.N, mesh_harmonics=harmonics / max(1.0, _meshes_per_period(q0, period)))


#: A branch point closer than this (a share of the parameter range) to a fold is the fold's own
#: multiplier crossing +1, offset from the HB fold (module documentation).
FOLD_SHADOW = 2e-3


def _without_fold_shadows(found: list, span: float) -> list:
    """The bifurcations without the branch points that shadow a fold (`FOLD_SHADOW`)."""
    folds = [f.param for f in found if f.kind == "fold"]
    return [f for f in found if f.kind != "branch_point"
            or not any(abs(f.param - q) <= FOLD_SHADOW * span for q in folds)]


def _meshes_per_period(q, period: int) -> float:
    f = facts(q)
    return period * f.poincare_period / f.mesh_period


__all__ = ["FOLD_SHADOW", "HBContinuation", "HBEvaluation", "continuation_hb"]
