"""The step rules of a branch, shared by the shooting and the harmonic-balance continuation
(continuation.py, hb_continuation.py): the parameter difference, the bend limit, the step
length after a point, a converged point and its stability."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import bifurcations as B
from .orbit import STABILITY_MARGIN

#: Relative step (of the parameter range) of the forward difference in the parameter.
DLAMBDA = 1e-6
#: A step whose end tangent turns by more than arccos(MIN_COS) (26 degrees) is
#: retried with half the step: a step over a sharp bend could otherwise come
#: back with the tangent reversed and run the branch backwards.
MIN_COS = 0.9


@dataclass
class Point:
    """One converged point of a branch: scaled unknowns `z`, unit tangent `tau`,
    the parameter value, its evaluation (with the orbit's states) and the
    corrector's iteration count."""

    z: np.ndarray
    tau: np.ndarray
    param: float
    ev: object
    iterations: int
    s: float = 0.0  # arclength from the first point
    jac: object = None  # the scaled [dF/dY, dF/dlambda] at the point (shooting; computed on first use)


def next_step(ds: float, iterations: int, ds_min: float, ds_max: float) -> float:
    """The step after a point the corrector reached in `iterations` iterations: longer
    after a quick convergence, shorter after a slow one."""
    if iterations <= 2:
        return min(1.5 * ds, ds_max)
    if iterations >= 5:
        return max(0.7 * ds, ds_min)
    return ds


def stable(pt) -> bool:
    """Whether every Floquet multiplier of the point lies inside the unit circle by the margin."""
    mu = B.multipliers(pt)
    return bool(mu.size == 0 or np.max(np.abs(mu)) < 1.0 - STABILITY_MARGIN)


def march(cont, points: list, found: list, ds: float, *, param: str, lo: float, hi: float, max_points: int,
          ds_min: float, ds_max: float, detect: bool, progress=None, checkpoint=None,
          track: dict | None = None) -> tuple[str, float]:
    """Continues the branch `points` (appended in place, bifurcations into `found`) from its
    last point by predictor-corrector steps of `cont.correct` until the parameter leaves
    [lo, hi], `max_points` points, or a failed corrector with steps below `ds_min`.
    `progress(index, value, stable)` after each point, `checkpoint(points, ds)` with the
    step after it (a store's journal). `track` (a dict) always holds `step` = (number of
    points, the step after the last of them) and `pending` = the step after a point being
    appended, so that an interrupt at any instant knows the step to journal
    (`step_after`). Returns (the reason it ended, the next step)."""
    track = {} if track is None else track
    track["step"] = (len(points), ds)
    a = points[-1]
    if len(points) > 1 and not lo <= a.param <= hi:  # a restored branch that had left the range
        return f"{param} left the range [{lo:g}, {hi:g}]", ds
    while len(points) < max_points:
        b = cont.correct(a, ds, bend_ok=ds / 2 < ds_min)
        if b is None:
            ds /= 2
            if ds < ds_min:
                return f"the corrector failed at {param} = {a.param:.6g} with steps down to ds_min = {ds_min:g}", ds
            continue
        if detect:
            found += B.detect(cont, a, b, len(points) - 1)
        effort = cont.effort(b) if hasattr(cont, "effort") else b.iterations
        ds = track["pending"] = next_step(ds, effort, ds_min, ds_max)  # the step after b
        points.append(b)
        track["step"] = (len(points), ds)
        if checkpoint is not None:
            checkpoint(points, ds)
        if progress:
            progress(len(points) - 1, b.param, stable(b))
        a = b
        if not lo <= b.param <= hi:
            return f"{param} left the range [{lo:g}, {hi:g}]", ds
    return f"max_points = {max_points} reached", ds


def step_after(track: dict, points: list) -> float:
    """The step after the last of `points` as `march` kept it in `track` (also when it was
    interrupted between appending a point and recording its step)."""
    n, ds = track["step"]
    return ds if n == len(points) else track["pending"]
