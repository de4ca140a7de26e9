"""Pseudo-arclength continuation of periodic orbits in one parameter.

The unknowns are the shooting states and the parameter, `z = (Y, lambda)`,
scaled (`Y` by the state scales, `lambda` by the range `|stop - start|`) so
that the arclength weighs both alike. From a point `z_a` with unit tangent
`tau_a` (the null vector of `[dF/dY, dF/dlambda]`, oriented along the previous
one), the predictor is `z_a + ds tau_a`; the corrector solves
`F(Y, lambda) = 0` with `tau_a . (z - z_pred) = 0` by Newton's method (Keller's
pseudo-arclength condition), so the branch passes folds where `lambda` turns
back. `dF/dY` comes from the variational equations (saltation at every contact
event, so the branch passes contact-regime changes without smoothing),
`dF/dlambda` from a forward difference of two plain integrations.

The corrector (`newton="broyden"`, the default) starts from the Jacobian of the
point `a`, which its tangent needed anyway, and evaluates each residual by plain
integrations (no tangent vectors: for a state of size `n` about `2 n + 1` times
cheaper than a flow map with its fundamental matrix); after each step the
Jacobian is updated by Broyden's rank-one formula. It is evaluated again by the
variational equations at the current iterate (at most `MAX_REFRESH` times per
corrector solve) when a step does not contract: when it is longer than
`CONTRACTION_MAX` times the step before. Once the plain residual is below `tol`
the flow map with its fundamental matrix is evaluated; the point is converged
when that flow map's residual is below `tol` (Newton's test), else Newton steps
with its exact Jacobian follow (the plain and the variational integrations take
other steps, so their orbits differ by their integration errors: 7e-8 state
scales on the linear pair of tests/test_response_measures.py at rtol 1e-10).
Where the Broyden solve fails (no convergence in its iterations, or a step that
runs off), Newton's solve is tried from the same predictor before the step is
halved: 5 of 74 solves on the softening pair of tests/test_continuation.py, where
the bifurcations' location otherwise stopped early (a grazing point 5e-5 off). `max_iter` allows `BROYDEN_ITER` times
as many Broyden iterations, and the step rule counts `BROYDEN_ITER` of them as
one Newton iteration. The converged point gets one flow map
with its fundamental matrix: its multipliers, its tangent and the next
corrector's first Jacobian. `newton="full"` evaluates the Jacobian by the
variational equations at every iterate (Newton's method). Both converge to the
same orbit to the tolerance `tol`. The step
`ds` grows after quick corrector convergence and is halved after a failure,
down to `ds_min`. Bifurcations between two points are detected and located by
`bifurcations.py`.
"""

from __future__ import annotations


import numpy as np

import logging
import time

from ... import _rules as R
from ...errors import Interrupted, IntegrationError, ParameterError
from ...model import check_params, facts, model_info
from ...progress import RangeProgress, check_enabled
from ..simulate import RTOL, TRANSIENT, _start_state
from ...varied import expand
from . import bifurcations as B
from .branch import to_dataset
from .orbit import MAX_ITER, PERIOD, SAMPLES_PER_PERIOD, SEGMENTS, THREADS, TOL, periodic_orbit, section_period
from .steps import DLAMBDA, MIN_COS, Point
from .steps import march, step_after
from .steps import stable as _stable
from .reduced import Reduced, reduced_coordinates
from .shooting import Evaluation, evaluate, plain_flow
from .store import BranchStore, settings_of
from .hb_continuation import continuation_hb

log = logging.getLogger("geardyn")

#: Fewest orbit samples per mesh period (for the orbit's extremes of the switching functions).
SAMPLES_PER_MESH = 32
#: The branch methods: shooting, or harmonic balance (hb_continuation.py).
METHOD = R.choice("shooting", "hb")
#: The shooting corrector's Jacobian: Broyden updates from the previous point's, or Newton's at every iterate.
NEWTON = R.choice("broyden", "full")
#: Broyden corrector: a step longer than this times the step before does not contract; the
#: Jacobian is then evaluated again by the variational equations at the current iterate
#: (0.5 refreshed at 3 of 9 points on the two-stage gearbox where 1.0 refreshed at 1, the
#: same iteration counts otherwise).
CONTRACTION_MAX = 1.0
#: Broyden corrector: the most evaluations of the Jacobian by the variational equations per corrector solve.
MAX_REFRESH = 2
#: What the Broyden corrector returns where the tangent turned by more than arccos(MIN_COS).
BENT = object()
#: Broyden corrector: iterations allowed per Newton iteration (`max_iter`), and the count of
#: Broyden iterations the step rule takes for one Newton iteration.
BROYDEN_ITER = 2


class Continuation:
    """The branch problem: the parameter set `p`, the continued parameter and
    how orbits are shot (period multiple, segments, tolerances)."""

    def __init__(self, p, param: str, start: float, stop: float, *, period: int, segments: int, rtol: float,
                 tol: float, max_iter: int, samples_per_period: int, newton: str = "broyden", threads: int = 0):
        self.p, self.param, self.start, self.stop = p, param, float(start), float(stop)
        self.newton, self.threads = newton, threads
        #: variational flow maps (with tangent vectors) and plain shooting residuals evaluated
        self.counts = {"flow_maps": 0, "plain_residuals": 0, "jacobian_refreshes": 0, "newton_finishes": 0,
                       "newton_fallbacks": 0}
        self.period, self.m, self.rtol, self.tol, self.max_iter = period, segments, rtol, tol, max_iter
        # at least SAMPLES_PER_MESH per mesh period: the extremes of the switching functions (grazing) vary on it
        f = facts(p)
        per_period = max(samples_per_period, SAMPLES_PER_MESH * int(round(f.poincare_period / f.mesh_period)))
        self.samples = max(2, int(np.ceil(per_period * period / segments)))
        self.red: Reduced = reduced_coordinates(p)
        self.span = abs(self.stop - self.start)
        self.sy = np.tile(self.red.scale[self.red.free], segments)  # scales of the stacked Y
        self.cs = None  # the rigid parts of the segment starts (from the first orbit)

    # --- the problem at one parameter value
    def params_at(self, lam: float):
        return expand(self.p, self.param, lam)

    def duration(self, q) -> float:
        return self.period * section_period(q)

    def split(self, z: np.ndarray) -> tuple[np.ndarray, float]:
        Y = (z[:-1] * self.sy).reshape(self.m, self.red.dim)
        return Y, float(z[-1] * self.span)

    def join(self, Y: np.ndarray, lam: float) -> np.ndarray:
        return np.concatenate([Y.ravel() / self.sy, [lam / self.span]])

    def evaluate(self, z: np.ndarray, samples: int | None = None) -> tuple[Evaluation, float]:
        """The flow maps with their fundamental matrices at `z` (recording the orbit's
        `self.samples` states per segment unless `samples` says otherwise)."""
        Y, lam = self.split(z)
        q = self.params_at(lam)
        ev = evaluate(q, self.red, Y, self.cs, self.duration(q), self.rtol,
                      samples=self.samples if samples is None else samples, fast=self.newton != "full",
                      threads=self.threads)
        self.counts["flow_maps"] += 1
        return ev, lam

    def plain_residual(self, Y: np.ndarray, lam: float) -> np.ndarray:
        """The shooting residual by plain integrations (no tangent vectors), scaled."""
        q = self.params_at(lam)
        h = self.duration(q) / self.m
        out = np.empty_like(Y)
        self.counts["plain_residuals"] += 1
        for i in range(self.m):
            x1 = plain_flow(q, self.red.state(Y[i], self.cs[i]), i * h, h, self.rtol)
            out[i] = self.red.reduce(x1) - Y[(i + 1) % self.m]
        return out.ravel() / self.sy

    def jacobian(self, z: np.ndarray, ev: Evaluation, F0: np.ndarray | None = None) -> np.ndarray:
        """[dF/dY, dF/dlambda] in the scaled variables (N x N+1); `F0`: the plain residual
        at `z` where it is known (`plain_residual` of the same arguments, bit for bit)."""
        Y, lam = self.split(z)
        JY = ev.jacobian() * self.sy[None, :] / self.sy[:, None]
        h = DLAMBDA * self.span
        if F0 is None:
            F0 = self.plain_residual(Y, lam)
        dF = (self.plain_residual(Y, lam + h) - F0) / (h / self.span)
        return np.column_stack([JY, dF])

    def point_jacobian(self, pt: Point) -> np.ndarray:
        """The scaled [dF/dY, dF/dlambda] at a converged point (kept with it)."""
        if pt.jac is None:
            pt.jac = self.jacobian(pt.z, pt.ev)
        return pt.jac

    def tangent(self, J: np.ndarray, prev: np.ndarray) -> np.ndarray:
        """The unit null vector of J, oriented along `prev`."""
        A = np.vstack([J, prev[None, :]])
        rhs = np.zeros(A.shape[0])
        rhs[-1] = 1.0
        tau = np.linalg.solve(A, rhs)
        tau /= np.linalg.norm(tau)
        return tau if tau @ prev > 0 else -tau

    def iteration_limit(self) -> int:
        """The most corrector iterations: `max_iter` Newton iterations, or `BROYDEN_ITER` times as
        many Broyden iterations (each one plain integration instead of a flow map with its
        fundamental matrix; they converge superlinearly, not quadratically)."""
        return self.max_iter if self.newton == "full" else BROYDEN_ITER * self.max_iter

    def effort(self, pt: Point) -> int:
        """The corrector's iterations at `pt` in Newton iterations, for the step rule
        (`steps.next_step`): Broyden iterations count 1 / `BROYDEN_ITER` each (rounded up)."""
        return pt.iterations if self.newton == "full" else -(-pt.iterations // BROYDEN_ITER)

    def residual_norm(self, ev: Evaluation) -> float:
        return self.red.norm(ev.residual.ravel())

    # --- one corrector solve
    def correct(self, a: Point, ds: float, bend_ok: bool = False) -> Point | None:
        """The point at arclength `ds` from `a` along its tangent (None if the corrector fails,
        or if the tangent turns by more than arccos(MIN_COS) and not `bend_ok`)."""
        if self.newton == "full":
            return self._correct_full(a, ds, bend_ok)
        pt = self._correct_broyden(a, ds, bend_ok)
        if pt is None:  # Broyden failed (no convergence, a run-off): Newton's solve decides
            self.counts["newton_fallbacks"] += 1
            pt = self._correct_full(a, ds, bend_ok)
        return None if pt is BENT else pt

    def _correct_broyden(self, a: Point, ds: float, bend_ok: bool):
        """`correct` by Broyden updates: the point, None where it failed, `BENT` where the tangent
        turned too far."""
        z_pred = a.z + ds * a.tau
        z = z_pred.copy()
        try:
            B = self.point_jacobian(a).copy()  # the Jacobian at a, updated by Broyden's formula
            F = self.plain_residual(*self.split(z))
            prev, refreshed, limit = None, 0, self.iteration_limit()
            finishing = False  # Newton steps on the flow map's own residual (see below)
            for it in range(limit + 1):
                if finishing or self.red.norm(F * self.sy) < self.tol:
                    ev, lam = self.evaluate(z)
                    J = self.jacobian(z, ev, F)
                    if self.residual_norm(ev) < self.tol:  # the convergence test is Newton's: the flow map's
                        tau = self.tangent(J, a.tau)
                        if tau @ a.tau < MIN_COS and not bend_ok:
                            return BENT
                        return Point(z=z, tau=tau, param=lam, ev=ev, iterations=it, s=a.s + ds, jac=J)
                    # the plain integrations' orbit is not the flow map's to tol (their step sequences
                    # differ, so do their errors): Newton steps with the flow map's exact Jacobian
                    finishing, B, Fi = True, J, ev.residual.ravel() / self.sy
                    self.counts["newton_finishes"] += 1
                else:
                    Fi = F
                if it == limit:
                    return None
                b = -np.concatenate([Fi, [a.tau @ (z - z_pred)]])
                dz = np.linalg.solve(np.vstack([B, a.tau[None, :]]), b)
                if not finishing and prev is not None and refreshed < MAX_REFRESH \
                        and np.linalg.norm(dz) > CONTRACTION_MAX * np.linalg.norm(prev):
                    ev, _ = self.evaluate(z, samples=0)  # no contraction: the Jacobian at this iterate
                    B = self.jacobian(z, ev, F)
                    refreshed += 1
                    self.counts["jacobian_refreshes"] += 1
                    dz = np.linalg.solve(np.vstack([B, a.tau[None, :]]), b)
                if not np.all(np.isfinite(dz)) or np.linalg.norm(dz) > 2.0 * abs(ds) + 1e-3:
                    return None  # the corrector runs off (towards another branch)
                z = z + dz
                F_new = self.plain_residual(*self.split(z))
                if not finishing:
                    B += np.outer(F_new - F - B @ dz, dz) / (dz @ dz)  # Broyden: B dz = the change of F
                F, prev = F_new, dz
        except (IntegrationError, np.linalg.LinAlgError):
            return None
        return None

    def _correct_full(self, a: Point, ds: float, bend_ok: bool) -> Point | None:
        """`correct` by Newton's method (the Jacobian by the variational equations at every iterate)."""
        z_pred = a.z + ds * a.tau
        z = z_pred.copy()
        try:
            for it in range(self.max_iter + 1):
                ev, lam = self.evaluate(z)
                if self.residual_norm(ev) < self.tol:
                    J = self.jacobian(z, ev)
                    tau = self.tangent(J, a.tau)
                    if tau @ a.tau < MIN_COS and not bend_ok:
                        return None
                    return Point(z=z, tau=tau, param=lam, ev=ev, iterations=it, s=a.s + ds, jac=J)
                if it == self.max_iter:
                    return None
                J = self.jacobian(z, ev)
                A = np.vstack([J, a.tau[None, :]])
                b = -np.concatenate([ev.residual.ravel() / self.sy, [a.tau @ (z - z_pred)]])
                dz = np.linalg.solve(A, b)
                if not np.all(np.isfinite(dz)) or np.linalg.norm(dz) > 2.0 * abs(ds) + 1e-3:
                    return None  # the corrector runs off (towards another branch)
                z = z + dz
        except (IntegrationError, np.linalg.LinAlgError):
            return None
        return None

    def first_point(self, orbit) -> Point:
        """The point of a converged orbit at `start`, its tangent pointing towards `stop`."""
        Y0 = np.array(self._segments_of(orbit))
        z = self.join(Y0, self.start)
        ev, _ = self.evaluate(z)
        J = self.jacobian(z, ev)
        prev = np.zeros(z.size)
        prev[-1] = np.sign(self.stop - self.start)
        return Point(z=z, tau=self.tangent(J, prev), param=self.start, ev=ev, iterations=orbit.iterations, jac=J)

    def _segments_of(self, orbit) -> list:
        """The reduced segment starts along the orbit (sets the rigid parts `cs` from it)."""
        ys, cs = [], []
        h = orbit.period / self.m
        x = np.asarray(orbit.x0, dtype=float)
        q = self.params_at(self.start)
        for i in range(self.m):
            ys.append(self.red.reduce(x))
            cs.append(self.red.rigid_part(x))
            if i + 1 < self.m:
                x = plain_flow(q, x, i * h, h, self.rtol)
        self.cs = np.array(cs)
        return ys


#: Plain integrations of the period per Broyden point besides its flow map (measured on the
#: two-stage gearbox: 66 for 9 points, about 5 corrector residuals, the parameter difference,
#: and the convergence check).
PLAIN_PER_POINT = 7
#: Flow maps with tangent vectors per Broyden point (measured on the two-stage gearbox: 63 for
#: 50 points, the first orbit's, refreshes and Newton finishes included).
FLOW_MAPS_PER_POINT = 1.26


def cost_estimate(p, period: int = 1, segments: int = 1, rtol: float = 1e-10) -> dict:
    """What one point of a shooting branch of `p` will cost, before any is computed: the
    orbit's length in mesh periods and in seconds of model time, the state size and the
    tangent vectors of its flow map, and the wall time from one timed plain integration of
    the period from the start state (`plain_s`): a point is about `FLOW_MAPS_PER_POINT` flow
    maps with `tangents` tangent vectors (each about `1 + tangents` plain integrations' work
    with the closed-form tangent product: 20.6 on the two-stage gearbox, 18 tangents) and
    about `PLAIN_PER_POINT` plain integrations (`point_s`; the branch's bookkeeping comes on
    top: 0.77 s CPU per point measured where this says 0.5 s)."""
    f = facts(p)
    red = reduced_coordinates(p)
    T = period * section_period(p)
    x0 = _start_state(p, None, model_info(p)["dim"])
    t0 = time.perf_counter()
    plain_flow(p, x0, 0.0, T, rtol)
    plain_s = time.perf_counter() - t0
    return {"mesh_periods": T / f.mesh_period, "period": T, "time_unit": f.time_unit, "states": int(red.P.shape[0]),
            "tangents": red.dim,
            "segments": segments, "plain_s": plain_s,
            "point_s": plain_s * (FLOW_MAPS_PER_POINT * (1 + red.dim) + PLAIN_PER_POINT)}


def check_param(p, param: str) -> None:
    """A ParameterError unless `param` is a real-valued field (or key path) of `p`."""
    try:
        fields = ("Tdr", "Tlr") if param == "T_r" else (param,)
        kinds = {p.field_info(f)["rule"].kind for f in fields}
    except ParameterError as e:
        raise ParameterError(f"invalid continuation parameter '{param}': {e}") from None
    if kinds != {"real"}:
        raise ParameterError(f"invalid continuation parameter '{param}': allowed a real-valued parameter "
                             f"(it is {', '.join(sorted(kinds))})")


def continuation(
    p,
    param: str,
    start: float,
    stop: float,
    *,
    guess=None,
    period: int = 1,
    segments: int = 1,
    ds: float = 0.02,
    ds_min: float = 1e-5,
    ds_max: float = 0.1,
    max_points: int = 300,
    transient_periods: float = 100.0,
    rtol: float = 1e-10,
    tol: float = 1e-9,
    max_iter: int = 8,
    samples_per_period: int = 128,
    detect: bool = True,
    progress=None,
    store=None,
    resume: bool = False,
    overwrite: bool = False,
    method: str = "shooting",
    harmonics: int = 40,
    oversampling: int = 16,
    newton: str = "broyden",
    threads: int = 0,
    on_start=None,
):
    """Continues the periodic orbit of period `period` section periods of `p`
    in the parameter `param` (a real field such as "speed_rpm", "er", "T_r",
    or a key path of a gear train, "mesh.0.er") from `start` towards `stop`,
    by pseudo-arclength continuation (docs/analysis.md, "Continuation"), and
    returns the branch as an `xarray.Dataset` (points in branch order, which
    may pass folds and go back in the parameter).

    The first orbit is shot at `start` (from `guess` or after
    `transient_periods` periods, as `periodic_orbit`). `ds`, `ds_min`,
    `ds_max`: the arclength step in the scaled unknowns (states in state
    scales, the parameter in units of |stop - start|), adapted to the
    corrector's convergence; the branch ends when the parameter leaves the
    range, after `max_points` points, or when the step falls below `ds_min`
    (the reason is the attribute `end_reason`). `detect`: locate folds,
    branch points, period doublings, Neimark-Sacker bifurcations and grazing
    contacts (variables `bifurcation_*`).

    `progress`: a progress bar on stderr over the range, `continue: 40% of the
    range, point 12, er = 0.28, stable` (the share of the range from `start` to
    `stop` the last point has reached; it goes back where the branch folds back):
    None (default) in a terminal or a Jupyter notebook only, True or False to
    decide; or a callable `progress(index, param_value, stable)` called at each
    point instead of the bar.

    `store`: a Zarr store path (`geardyn.analysis.periodic.store`): the branch is kept
    there as it grows (its journal, at most every few seconds and on Ctrl-C) and
    written complete at the end, checksummed; an existing store is refused unless
    `resume` (go on from its verified points, with the same settings: the branch
    equals an uninterrupted run's) or `overwrite` (replace a continuation store).
    `newton`: the shooting corrector's Jacobian, "broyden" (the default: the previous
    point's, updated by Broyden's formula, residuals by plain integrations, evaluated
    again where a step does not contract) or "full" (by the variational equations at
    every iterate; with it the flow maps of the segments one after the other, with every
    tangent vector, as before the Broyden corrector existed); both give the branch's
    points to the tolerance `tol`. `threads`: the segments' flow maps integrated
    concurrently on this many threads (0: one per core; the branch is bit for bit the
    same on any number). `on_start`: a callable run once every argument is checked,
    before the first orbit (the command line prints its cost estimate there).
    `method`: "shooting" (the default) or "hb", harmonic balance with
    `harmonics` harmonics of the period and `oversampling` AFT samples per
    harmonic (`geardyn.harmonic_balance`; the same branch dataset, attributes
    `method` and `harmonics`; no store, `segments` 1, `samples_per_period` unused).

    Every argument is checked first."""
    check_params(p)
    check_param(p, param)
    method = METHOD.check("method", method)
    newton = NEWTON.check("newton", newton)
    threads = THREADS.check("threads", threads)
    period = PERIOD.check("period", period)
    segments = SEGMENTS.check("segments", segments)
    start, stop = float(R.within(1e300).check("start", start)), float(R.within(1e300).check("stop", stop))
    if start == stop:
        raise ParameterError(f"invalid argument 'stop' = {stop:g}: allowed a value other than start = {start:g}")
    ds = R.interval(1e-9, 1.0, False, False).check("ds", ds)
    ds_min = R.interval(1e-12, 1.0, False, False).check("ds_min", ds_min)
    ds_max = R.interval(1e-9, 10.0, False, False).check("ds_max", ds_max)
    if not ds_min <= ds_max:
        raise ParameterError(f"invalid argument 'ds_min' = {ds_min:g}: allowed ds_min <= ds_max (--ds-max) = {ds_max:g} "
                             "(the smallest step is above the largest)")
    if not ds_min <= ds <= ds_max:  # a first step outside the step range would be taken anyway: an error, not a guess
        raise ParameterError(f"invalid argument 'ds' (--ds) = {ds:g}: allowed ds_min = {ds_min:g} <= ds <= "
                             f"ds_max (--ds-max) = {ds_max:g}")
    max_points = R.integer(2, 100_000).check("max_points", max_points)
    transient_periods = TRANSIENT.check("transient_periods", transient_periods)
    rtol, tol = RTOL.check("rtol", rtol), TOL.check("tol", tol)
    max_iter = MAX_ITER.check("max_iter", max_iter)
    samples_per_period = SAMPLES_PER_PERIOD.check("samples_per_period", samples_per_period)
    detect = R.Rule("bool").check("detect", detect)
    if not callable(progress):
        try:
            check_enabled(progress)
        except ParameterError:
            raise ParameterError(f"invalid argument 'progress' = {R.show(progress)}: allowed None (a bar in a terminal "
                                 "or a notebook), True, False or a callable progress(index, value, stable)") from None
    resume, overwrite = R.Rule("bool").check("resume", resume), R.Rule("bool").check("overwrite", overwrite)
    if store is None and (resume or overwrite):
        raise ParameterError(f"invalid argument '{'resume' if resume else 'overwrite'}' = True: it applies to a "
                             "continuation with a store (store=PATH)")
    q0 = expand(p, param, start)  # validates the values with the field's own rule
    expand(p, param, stop)
    if on_start is not None and not callable(on_start):
        raise ParameterError(f"invalid argument 'on_start' = {R.show(on_start)}: allowed None or a callable")
    if method == "hb":
        if store is not None or segments != 1:
            raise ParameterError(f"invalid argument '{'store' if store is not None else 'segments'}': method='hb' "
                                 "continues without a store and without shooting segments")
        hb_bar = None if callable(progress) else RangeProgress(param, start, stop, enabled=progress)
        try:
            return continuation_hb(p, param, start, stop, guess=guess, period=period, ds=ds, ds_min=ds_min,
                                   ds_max=ds_max, max_points=max_points, transient_periods=transient_periods, rtol=rtol,
                                   tol=tol, max_iter=max_iter, harmonics=harmonics, oversampling=oversampling,
                                   detect=detect, progress=progress if hb_bar is None else
                                   (hb_bar.point if hb_bar.enabled else None))
        finally:
            if hb_bar is not None:
                hb_bar.close()
    bs = None
    if store is not None:
        bs = BranchStore(store, p, settings_of(param=param, start=start, stop=stop, period=period, segments=segments,
                                               ds=ds, ds_min=ds_min, ds_max=ds_max, max_points=max_points,
                                               transient_periods=transient_periods, rtol=rtol, tol=tol,
                                               max_iter=max_iter, samples_per_period=samples_per_period,
                                               detect=detect, newton=newton), resume, overwrite)
    if on_start is not None:
        on_start()
    points: list = []
    track: dict = {}  # march's record of the step after its last point
    bar = None
    if not callable(progress):
        bar = RangeProgress(param, start, stop, enabled=progress)
        progress = bar.point if bar.enabled else None
    try:
        if bs is not None and bs.restored is not None and bs.restored.branch is not None:
            return bs.restored.branch  # a finished, intact store: nothing to compute
        cont = Continuation(p, param, start, stop, period=period, segments=segments, rtol=rtol, tol=tol,
                            max_iter=max_iter, samples_per_period=samples_per_period, newton=newton,
                            threads=threads)
        if bs is not None and bs.restored is not None and len(bs.restored):
            points, found, ds = _restore(cont, bs.restored, ds, detect, store)
            if bar is not None:  # the bar from where the stored branch ends (a callable sees the new points)
                bar.point(len(points) - 1, points[-1].param, _stable(points[-1]))
        else:
            orbit = periodic_orbit(q0, guess, period, segments=segments, transient_periods=transient_periods,
                                   rtol=rtol, tol=tol, samples_per_period=2, threads=threads, progress=False)
            points, found = [cont.first_point(orbit)], []
            if bs is not None:
                bs.checkpoint(cont, points, ds, force=True)
            if progress:
                progress(0, points[0].param, _stable(points[0]))
        reason, ds = march(cont, points, found, ds, param=param, lo=min(start, stop), hi=max(start, stop),
                           max_points=max_points, ds_min=ds_min, ds_max=ds_max, detect=detect, progress=progress,
                           checkpoint=None if bs is None else (lambda pts, step: bs.checkpoint(cont, pts, step)),
                           track=track)
        out = to_dataset(cont, points, found, reason)
        if bs is not None:
            bs.finish(out, cont, points, ds)
        return out
    except KeyboardInterrupt:
        if bs is None or not points:
            raise
        if track:  # interrupted while marching: the step after its last point
            ds = step_after(track, points)
        bs.checkpoint(cont, points, ds, force=True)
        head = f"continuation interrupted after {len(points)} points; they are kept in {store}: continue with "
        err = Interrupted(head + "resume=True")
        err.cli_message = head + "--resume"  # the command line's own wording
        raise err from None
    finally:
        if bar is not None:
            bar.close()
        if bs is not None:
            bs.close()


def _restore(cont: Continuation, r, ds: float, detect: bool, store) -> tuple[list, list, float]:
    """The points of a store's journal, each evaluated again (one shooting evaluation), and
    their bifurcations located again: as the interrupted run had them. Returns (points,
    bifurcations, the step to go on with)."""
    cont.cs = np.asarray(r.cs, dtype=float)
    points = []
    for z, tau, lam, s, it in zip(r.z, r.tau, r.param, r.s, r.iterations):
        z = np.asarray(z, dtype=float)
        ev, _ = cont.evaluate(z)
        points.append(Point(z=z, tau=np.asarray(tau, dtype=float), param=float(lam), ev=ev, iterations=int(it),
                            s=float(s)))
    found = []
    if detect:
        for i in range(1, len(points)):
            found += B.detect(cont, points[i - 1], points[i], i - 1)
    log.warning(f"continuation store '{store}': resuming after its {len(points)} stored points "
                f"({cont.param} = {points[-1].param:.6g})")
    return points, found, ds if r.next_ds is None else r.next_ds


__all__ = ["Continuation", "Point", "check_param", "continuation", "DLAMBDA", "MIN_COS", "CONTRACTION_MAX",
           "MAX_REFRESH", "NEWTON", "BROYDEN_ITER", "cost_estimate", "PLAIN_PER_POINT"]
