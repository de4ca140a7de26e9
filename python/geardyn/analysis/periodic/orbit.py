"""`periodic_orbit`: a periodic orbit of a model by shooting, with its Floquet
multipliers (the neutral rigid-body ones excluded), the states over one
period and the contact events along it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ... import _rules as R
from ...errors import ParameterError
from ...model import check_params, compiled, facts, model_info
from ...progress import check_enabled, timed
from ..simulate import RTOL, TRANSIENT, _start_state
from .reduced import Reduced, reduced_coordinates
from .shooting import Evaluation, evaluate, newton, plain_flow

PERIOD = R.integer(1, 64)
SEGMENTS = R.integer(1, 64)
MAX_ITER = R.integer(1, 1000)
TOL = R.interval(1e-14, 1e-1, False, False)
SAMPLES_PER_PERIOD = R.integer(2, 100_000)
THREADS = R.integer(0, 1024)
#: The shooting evaluations a progress bar plans for (Newton's first ones and the recording pass;
#: the bar stays at its end if Newton takes more).
PLANNED_EVALUATIONS = 4
#: |mu| below 1 - STABILITY_MARGIN counts as stable: a multiplier closer to the
#: unit circle than the accuracy of the monodromy matrix is not resolved.
STABILITY_MARGIN = 1e-6


@dataclass(frozen=True)
class PeriodicOrbit:
    """A periodic orbit of period `period` (`period_multiple` section periods;
    s, or dimensionless time for a dimensionless model) with its section state
    `x0` at t = 0 (mod the section period).

    `multipliers`: the Floquet multipliers (complex, largest modulus first;
    the neutral rigid-body ones excluded, docs/analysis.md); `stable`: all of
    them inside the unit circle. `t`, `states`: the orbit over one period
    (`t` from 0, the states `t.size x dim`); `events`: its contact events
    (dict of arrays `t`, `mesh`, `kind`: "impact", "contact_loss",
    "back_impact", "back_contact_loss"). `iterations` and `residual` (the
    largest mismatch x(T) - x(0) in reduced coordinates, in state scales) say
    how Newton converged; `monodromy` is the reduced monodromy matrix."""

    params: Any
    x0: np.ndarray
    period: float
    period_multiple: int
    multipliers: np.ndarray
    stable: bool
    t: np.ndarray
    states: np.ndarray
    events: dict
    iterations: int
    residual: float
    segments: int
    monodromy: np.ndarray
    state_names: tuple
    time_unit: str

    @property
    def max_multiplier(self) -> float:
        """The largest multiplier modulus."""
        return float(np.max(np.abs(self.multipliers))) if self.multipliers.size else 0.0

    def __getitem__(self, name: str) -> np.ndarray:
        """A state or observable (delta, mesh_force, ...) over one period."""
        if name in self.state_names:
            return self.states[:, self.state_names.index(name)]
        obs = self.observables()
        if name in obs:
            return obs[name]
        raise ParameterError(f"invalid channel '{name}': allowed {', '.join(self.state_names + tuple(obs))}")

    def observables(self) -> dict:
        """The model's observables over one period, by name."""
        values = np.asarray(compiled(self.params).observe(self.t, np.ascontiguousarray(self.states)))
        names = model_info(self.params)["observable_names"]
        return {n: values[:, i] for i, n in enumerate(names)}

    def switching(self) -> np.ndarray:
        """The switching functions (delta - b, delta + b per mesh) over one period (t.size x n_switch)."""
        return np.asarray(compiled(self.params).switching(self.t, np.ascontiguousarray(self.states)))


def check_guess(p, guess, dim: int) -> np.ndarray | None:
    if guess is None:
        return None
    if isinstance(guess, PeriodicOrbit):
        return np.array(guess.x0, dtype=float)
    return _start_state(p, guess, dim)


def section_period(p) -> float:
    """The period of the stroboscopic section (the common period of all excitations)."""
    return float(facts(p).poincare_period)


def initial_segments(p, red: Reduced, x0: np.ndarray, duration: float, segments: int, rtol: float, progress=None):
    """Segment states (reduced) and rigid parts along the trajectory from `x0`."""
    h = duration / segments
    xs = [np.asarray(x0, dtype=float)]
    for i in range(1, segments):
        xs.append(plain_flow(p, xs[-1], (i - 1) * h, h, rtol, progress=progress))
    ys = np.array([red.reduce(x) for x in xs])
    cs = np.array([red.rigid_part(x) for x in xs])
    return ys, cs


def orbit_from(p, red: Reduced, ev: Evaluation, period_multiple: int, duration: float, *, iterations: int,
               residual: float, samples_per_period: int, rtol: float, threads: int = 1,
               progress=None) -> PeriodicOrbit:
    """The orbit object of a converged shooting evaluation (one more pass records its states)."""
    m = ev.ys.shape[0]
    per_seg = max(2, int(np.ceil(samples_per_period * period_multiple / m)))
    rec = evaluate(p, red, ev.ys, ev.cs, duration, rtol, samples=per_seg, threads=threads, progress=progress)
    t = np.concatenate([np.asarray(d["t"]) for d in rec.maps] + [[duration]])
    states = np.vstack([np.asarray(d["states"]) for d in rec.maps] + [rec.ends[-1][None, :]])
    events = {
        "t": np.concatenate([np.asarray(d["event_t"], dtype=float) for d in rec.maps]),
        "mesh": np.concatenate([np.asarray(d["event_mesh"], dtype=np.int64) for d in rec.maps]),
        "kind": np.array([k for d in rec.maps for k in d["event_kind"]], dtype=object),
    }
    M = rec.monodromy()
    mu = np.linalg.eigvals(M) if M.size else np.zeros(0, complex)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    info = model_info(p)
    return PeriodicOrbit(
        params=p, x0=red.state(rec.ys[0], rec.cs[0]), period=duration, period_multiple=period_multiple,
        multipliers=mu.astype(complex), stable=bool(mu.size == 0 or np.max(np.abs(mu)) < 1.0 - STABILITY_MARGIN),
        t=t, states=states, events=events, iterations=iterations, residual=residual, segments=m, monodromy=M,
        state_names=tuple(info["state_names"]), time_unit=facts(p).time_unit,
    )


def periodic_orbit(
    p,
    guess=None,
    period: int = 1,
    *,
    segments: int = 1,
    transient_periods: float = 100.0,
    rtol: float = 1e-10,
    tol: float = 1e-9,
    max_iter: int = 30,
    samples_per_period: int = 200,
    threads: int = 0,
    progress: bool | None = None,
) -> PeriodicOrbit:
    """The periodic orbit of period `period` section periods (the common period
    of the excitations, `facts(p).poincare_period`) by Newton's method on the
    period map (shooting), in the reduced coordinates that leave out the
    neutral rigid-body directions (docs/analysis.md, "Periodic orbits").

    guess : a full state at t = 0 (or a `PeriodicOrbit`); None: the model's
        start state after `transient_periods` section periods.
    segments : multiple shooting with this many segments per orbit (for
        unstable or long orbits); 1: single shooting.
    rtol : DOP853 tolerance of the state and its variational equations.
    tol : the residual (largest mismatch of x(nT) - x(0) in state scales) below
        which Newton stops; `max_iter` iterations at most, else
        `geardyn.ConvergenceError` (an IntegrationError) with the residual.
    samples_per_period : states recorded per section period of the orbit.
    threads : the segments' flow maps integrated concurrently on this many
        threads (0: one per core); the orbit is bit for bit the same on any number.
    progress : a bar on stderr over the integrated time (the transient, then
        the shooting, `periodic orbit: 45%, shooting`): None (default) in a
        terminal or a notebook only, True or False to decide; the orbit is bit
        for bit the same with and without it.
    Every argument is checked first."""
    check_params(p)
    period = PERIOD.check("period", period)
    segments = SEGMENTS.check("segments", segments)
    transient_periods = TRANSIENT.check("transient_periods", transient_periods)
    rtol = RTOL.check("rtol", rtol)
    tol = TOL.check("tol", tol)
    max_iter = MAX_ITER.check("max_iter", max_iter)
    samples_per_period = SAMPLES_PER_PERIOD.check("samples_per_period", samples_per_period)
    threads = THREADS.check("threads", threads)
    progress = check_enabled(progress)
    dim = model_info(p)["dim"]
    x0 = check_guess(p, guess, dim)
    red = reduced_coordinates(p)
    T = section_period(p)
    duration = period * T
    n_tr = int(np.ceil(transient_periods)) if x0 is None else 0
    stages = ([("transient", n_tr * T)] if n_tr else []) + [("shooting", PLANNED_EVALUATIONS * duration)]
    with timed("periodic orbit", stages, progress) as bar:
        if x0 is None:
            x0 = _start_state(p, None, dim)
            if n_tr:
                with bar.counting() as counter:  # the excitation is T-periodic: the section restarts at 0
                    x0 = plain_flow(p, x0, 0.0, n_tr * T, rtol, progress=counter)
        with bar.counting() as counter:
            ys, cs = initial_segments(p, red, x0, duration, segments, rtol, progress=counter)
            res = newton(p, red, ys, cs, duration, rtol=rtol, tol=tol, max_iter=max_iter, threads=threads,
                         progress=counter)
            return orbit_from(p, red, res.evaluation, period, duration, iterations=res.iterations,
                              residual=res.residual, samples_per_period=samples_per_period, rtol=rtol,
                              threads=threads, progress=counter)


__all__ = ["PeriodicOrbit", "periodic_orbit", "section_period", "STABILITY_MARGIN"]
