"""Newton's method on the period map in reduced coordinates (single or
multiple shooting), and the flow maps it is built from.

Single shooting (`m = 1`) solves `G(y) - y = 0` for the reduced section state
`y`, with `G` the reduced period map over `n T` and its derivative
`(P Phi)[free, free]` from the variational equations (saltation at every
contact event, `_core.Model.flow_map`). Multiple shooting splits the period
into `m` equal segments with unknowns `y_0 .. y_{m-1}` and continuity
conditions `G_k(y_k) - y_{k+1} = 0` (`y_m = y_0`); each segment is short, so an
unstable orbit's growth over a segment stays small and Newton's linear systems
stay well conditioned. The monodromy matrix is the product of the segments'
reduced derivatives. Newton steps are damped (halved while the residual does
not decrease, at most `MAX_HALVINGS` times).

The segments' flow maps are integrated concurrently in the core
(`_core.flow_maps`, on `threads` threads; each segment's integration is that of
a run on its own, so the maps are bit for bit the same on any number of
threads), with the tangent vectors of the free (reduced) components only and
the model's closed-form tangent product (`exact_above=0`: 1.7x fewer
instructions than the directional differences on the two-stage gearbox, the
monodromy matrix the same to its accuracy, 6e-9 relative at rtol 1e-10).
`fast=False` keeps the single flow maps with every tangent vector (the
continuation's `newton="full"`, its results as before this path existed).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ... import _core
from ...errors import ConvergenceError, IntegrationError
from ...model import compiled
from .reduced import Reduced

#: Most halvings of one Newton step before it is taken as it is.
MAX_HALVINGS = 8


@dataclass
class Evaluation:
    """The shooting residual at one set of segment states, with its derivative blocks."""

    ys: np.ndarray          # m x k reduced segment states
    cs: np.ndarray          # m x n rigid-body parts of the segment starts
    residual: np.ndarray    # m x k: G_k(y_k) - y_{k+1}
    blocks: list            # the m reduced derivatives A_k (k x k)
    ends: list              # the full states at the segment ends
    maps: list = field(default_factory=list)  # the flow-map dicts of the segments

    def norm(self, red: Reduced) -> float:
        return red.norm(self.residual.ravel())

    def monodromy(self) -> np.ndarray:
        """The reduced monodromy matrix A_{m-1} ... A_0."""
        M = self.blocks[0]
        for A in self.blocks[1:]:
            M = A @ M
        return M

    def jacobian(self) -> np.ndarray:
        """The derivative of the stacked residual with respect to the stacked segment states."""
        m, k = self.ys.shape
        J = np.zeros((m * k, m * k))
        for i, A in enumerate(self.blocks):
            J[i * k:(i + 1) * k, i * k:(i + 1) * k] += A
            nxt = (i + 1) % m
            J[i * k:(i + 1) * k, nxt * k:(nxt + 1) * k] -= np.eye(k)
        return J


def evaluate(p, red: Reduced, ys: np.ndarray, cs: np.ndarray, duration: float, rtol: float,
             samples: int = 0, *, fast: bool = True, threads: int = 1, progress=None) -> Evaluation:
    """The flow maps of the `m` segments of `[0, duration]` from `E y_k + c_k`;
    `samples` > 0 also records that many states per segment (for the orbit).
    `fast`: all segments in one core call on `threads` threads (0: one per core),
    tangent vectors of the free components only, by the closed-form product;
    False: one `flow_map` per segment with every tangent vector. `progress`: a
    `_core.Progress` counting the time integrated."""
    model = compiled(p)
    m = ys.shape[0]
    h = duration / m
    res, blocks, ends, maps = np.empty_like(ys), [], [], []
    new_cs = cs.copy()
    t0s = h * np.arange(m)
    times = [t0s[i] + h * np.arange(samples) / samples if samples else None for i in range(m)]
    if fast:
        x0s = np.ascontiguousarray([red.state(ys[i], cs[i]) for i in range(m)], dtype=float)
        t_eval = np.ascontiguousarray(times, dtype=float) if samples else None
        all_maps = _core.flow_maps(model, x0s, t0s, h, t_eval=t_eval, rtol=rtol, columns=red.free.tolist(),
                                   exact_above=0.0, threads=threads, progress=progress)
    for i in range(m):
        if fast:
            d = all_maps[i]
        else:
            x0 = red.state(ys[i], cs[i])
            d = model.flow_map(np.ascontiguousarray(x0), t0s[i], h, t_eval=times[i], rtol=rtol, progress=progress)
        x1 = np.asarray(d["x"])
        A = red.jacobian_of_columns(np.asarray(d["phi"])) if fast else red.jacobian(np.asarray(d["phi"]))
        y1 = red.reduce(x1)
        nxt = (i + 1) % m
        res[i] = y1 - ys[nxt]
        if nxt:  # the next segment's rigid part follows the flow (the first one's is fixed)
            new_cs[nxt] = red.rigid_part(x1)
        blocks.append(A)
        ends.append(x1)
        maps.append(d)
    return Evaluation(ys=ys, cs=new_cs, residual=res, blocks=blocks, ends=ends, maps=maps)


def plain_flow(p, x0: np.ndarray, t0: float, duration: float, rtol: float, progress=None) -> np.ndarray:
    """The state at `t0 + duration` from `(t0, x0)` (DOP853, no tangent vectors)."""
    t1 = t0 + duration
    kw = {} if progress is None else {"progress": progress}
    _, x, _ = compiled(p).integrate_dop853(np.ascontiguousarray(x0, dtype=float), t0, t1, rtol=rtol,
                                           t_eval=np.array([t1]), max_outputs=4, **kw)
    return np.asarray(x[-1])


@dataclass(frozen=True)
class NewtonResult:
    evaluation: Evaluation
    iterations: int
    residual: float
    history: tuple


def newton(p, red: Reduced, ys: np.ndarray, cs: np.ndarray, duration: float, *, rtol: float, tol: float,
           max_iter: int, threads: int = 1, progress=None) -> NewtonResult:
    """Damped Newton on the shooting residual from the segment states `ys`
    (rigid parts `cs`); a `ConvergenceError` naming the residual and the
    iteration count when the residual is not below `tol` (state scales) after
    `max_iter` iterations. `threads`, `progress`: as `evaluate`'s."""
    ev = evaluate(p, red, ys, cs, duration, rtol, threads=threads, progress=progress)
    r = ev.norm(red)
    history = [r]
    it = 0
    while r >= tol:
        if it >= max_iter:
            raise ConvergenceError(
                f"periodic orbit: Newton did not converge, residual {r:.3g} state scales after {it} iterations "
                f"(tolerance {tol:g}); try another guess, more segments or a longer transient")
        it += 1
        J = ev.jacobian()
        try:
            step = np.linalg.solve(J, -ev.residual.ravel()).reshape(ev.ys.shape)
        except np.linalg.LinAlgError:
            raise ConvergenceError(
                f"periodic orbit: singular Newton matrix at iteration {it} (residual {r:.3g} state scales): "
                "a multiplier is at +1 (a fold) or the orbit is neutral") from None
        alpha, best = 1.0, None
        for _ in range(MAX_HALVINGS + 1):
            try:
                trial = evaluate(p, red, ev.ys + alpha * step, ev.cs, duration, rtol, threads=threads,
                                 progress=progress)
            except IntegrationError:
                trial = None
            if trial is not None and trial.norm(red) < r:
                best = trial
                break
            alpha /= 2
        if best is None:
            if trial is None:
                raise ConvergenceError(
                    f"periodic orbit: Newton steps fail to integrate at iteration {it} (residual {r:.3g} state scales)")
            best = trial  # no decrease even at the smallest step: take it and let the count decide
        ev = best
        r = ev.norm(red)
        history.append(r)
    return NewtonResult(evaluation=ev, iterations=it, residual=r, history=tuple(history))


__all__ = ["Evaluation", "evaluate", "plain_flow", "newton", "NewtonResult", "MAX_HALVINGS"]
