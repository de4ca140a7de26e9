"""Running a sweep: every point to steady state, reduced to what is stored.

Each operating point is run to steady state in the Rust core (in parallel on
threads, or in sequence with `follow=True`), then reduced here to Poincare
points, spectra, extremes, contact counts and the classification. Results are
an `xarray.Dataset`; with `store=` every finished chunk of points is written to
a Zarr store at once (`geardyn.sweep.store`), and `resume=True` computes only the
missing chunks; `dask=` sends the chunks to a cluster (`geardyn.sweep.dask`).
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from contextlib import closing
from dataclasses import dataclass
from typing import Any, Iterator, Sequence

import numpy as np
from threadpoolctl import ThreadpoolController, threadpool_limits

from .. import _core
from ..analysis import drift
from ..analysis import response
from ..analysis import timescales
from ..analysis.chaos01 import zero_one_test
from ..analysis.classify import classify, noise_floor, state_section
from ..errors import Interrupted, ParameterError
from ..analysis.analyze import observe_at_section, series_resolution
from ..atomic import is_sweep_store
from ..model import compiled, facts, model_info
from ..params import GearParams, SdofParams
from ..analysis.simulate import memory_limit
from ..progress import Progress
from ..analysis.spectrum import amplitude_spectrum
from . import dask as dask_runner
from .codes import FINISH_CODES, MOTION_CODES

#: Motion codes of the points the fast finish's non-periodic path keeps (quasi-periodic, chaotic).
NON_PERIODIC = (MOTION_CODES["quasi-periodic"], MOTION_CODES["chaotic"])
from .spec import SweepSpec, apply_point, grid_points, make_spec, n_orders, point_bytes, refuse_memory
from .store import Target, check_store



def run_chunk(p, spec: SweepSpec, points: Sequence[tuple[float, ...]], threads: int = 1,
              x0: np.ndarray | None = None, t0: float = 0.0, t0_period: float | None = None) -> list[dict]:
    """Runs and reduces a chunk of points (a pure function: also the Dask task).

    A continuation chunk starts from `x0` at time `t0`, reached at the excitation period
    `t0_period` (None: the first point's own); the core restarts at the same excitation phase.
    BLAS is held to one thread meanwhile: the reduction's small products gain nothing from
    more, and an idle BLAS thread pool spins on the cores the core's threads integrate on
    (the Fig. 5 sweep's fast finish on 2 cores: 90 s of CPU time with the default pool,
    70 s with one thread)."""
    with threadpool_limits(limits=1, user_api="blas"):
        return _run_chunk(p, spec, points, threads, x0, t0, t0_period)


@dataclass(frozen=True)
class _Plan:
    """What every point of one sweep shares: the channels the core samples (the stored
    coordinates, the 0-1 test's, the response measures'), the series' sampling and the
    core's settings."""
    chan: list[int]
    meas: list[int]
    dim: int
    per_period: int
    lay: response.Layout
    fine: int

    def core_args(self, spec: SweepSpec) -> tuple[tuple, dict]:
        """The positional and keyword arguments of `_core.sweep_points` / `sweep_stream`
        (without the models, the threads and a continuation's start)."""
        return ((spec.transient_revolutions, spec.samples, self.per_period * self.fine, self.chan + self.meas),
                dict(method=spec.method, steps_per_mesh=spec.steps_per_mesh, rtol=spec.rtol,
                     mesh_section=spec.section == "mesh", range_every=self.fine,
                     lyapunov_periods=spec.lyapunov_periods if spec.lyapunov else 0,
                     transient_rtol=spec.transient_rtol))


def sweep_plan(p, spec: SweepSpec) -> _Plan:
    """The plan of a sweep, from its first point's model: the same for every point and every
    chunking (a chunk run elsewhere, on a Dask worker, samples as the local run does)."""
    model = point_model(p, spec, grid_points(spec)[0])
    info = model_info(model)
    names = list(info["state_names"]) + list(info["observable_names"])
    chan = [names.index(c) for c in spec.coords]
    # the 0-1 test reads the model's default coordinate, whatever channels are stored
    base = facts(model).default_coordinate
    if base not in spec.coords:
        chan.append(names.index(base))
    period0 = info["mesh_period"] if spec.section == "mesh" else info["excitation_period"]
    meshes = max(int(round(period0 / info["mesh_period"])), 1)
    per_period = spec.series_per_mesh * meshes
    # the response measures' channels, sampled `fine` times finer (the series is every fine-th sample)
    lay = response.layout(model)
    if not spec.measures:
        return _Plan(chan, [], len(info["state_names"]), per_period, lay, 1)
    fine = response.refinement(lay, spec, per_period, spec.samples, period0, response.fastest_mesh_period(model))
    return _Plan(chan, [names.index(c) for c in lay.channels], len(info["state_names"]), per_period, lay, fine)


def _run_chunk(p, spec: SweepSpec, points: Sequence[tuple[float, ...]], threads: int,
               x0: np.ndarray | None, t0: float, t0_period: float | None) -> list[dict]:
    """`run_chunk`'s work."""
    models = [point_model(p, spec, pt) for pt in points]
    plan = sweep_plan(p, spec)
    args, kw = plan.core_args(spec)
    raw = _core.sweep_points([compiled(m) for m in models], *args, **kw, threads=threads, follow=spec.follow,
                             x0=x0, t0=t0, t0_period=t0_period, finish=spec.finish, fast_rtol=spec.record_rtol)
    out = [_reduce(m, spec, r, plan) for m, r in zip(models, raw)]
    _redo(models, spec, plan, raw, out, threads, x0, t0)
    return out


def _redo(models: list, spec: SweepSpec, plan: _Plan, raw: list[dict], out: list[dict], threads: int,
          x0: np.ndarray | None, t0: float) -> None:
    """The fast finish's non-periodic path serves only points that are non-periodic: one
    classified otherwise (a transient longer than the short one, onto an orbit) is run
    again by brute force, so that every periodic point is the brute-force (or shot)
    result. Replaces those points' entries of `out`."""
    redo = [i for i, (r, o) in enumerate(zip(raw, out))
            if r["finish_used"] == "stationary" and o["motion"] not in NON_PERIODIC]
    if not redo:
        return
    args, kw = plan.core_args(spec)
    again = _core.sweep_points([compiled(models[i]) for i in redo], *args, **kw, threads=threads, follow=False,
                               x0=x0, t0=t0, finish="brute_force")
    for i, r in zip(redo, again):
        first = raw[i]
        r["finish_used"] = "fallback: classified periodic"
        r["shoot_stats"] = {k: first["shoot_stats"][k] + first["stats"][k] + first["transient_stats"][k]
                            for k in ("steps", "rhs_evals")}
        r["tangent_stats"] = first["tangent_stats"]
        out[i] = _reduce(models[i], spec, r, plan)


#: Points per core call of `run_points`: models are built a batch at a time (a large grid of trains
#: is not compiled before its first point runs), at the cost of one wait for a batch's last point.
STREAM_BATCH = 256


def run_points(p, spec: SweepSpec, points: Sequence[tuple[float, ...]], workers: int) -> Iterator[tuple[int, dict]]:
    """Runs and reduces independent points on this machine, yielding `(k, result)` for the
    k-th of `points` as each is finished: the points stream from the core's `workers`
    threads (`_core.sweep_stream`, each thread taking the next point when it is free), and
    each is reduced here while the threads integrate the next ones. Each result is the one
    `run_chunk` gives for the point. The fast finish's points that are re-run by brute force
    (`_redo`) are run together, on all the threads, after each batch of STREAM_BATCH points.
    Closing the generator (or Ctrl-C while it waits) stops the points still running."""
    plan = None
    # the BLAS libraries found once (each `threadpool_limits` looks them up again: 4 ms a point)
    blas = ThreadpoolController()
    for a in range(0, len(points), STREAM_BATCH):
        batch = points[a:a + STREAM_BATCH]
        models = [point_model(p, spec, pt) for pt in batch]
        plan = plan or sweep_plan(p, spec)
        args, kw = plan.core_args(spec)
        raw, out = {}, {}
        stream = _core.sweep_stream([compiled(m) for m in models], *args, **kw, threads=workers,
                                    finish=spec.finish, fast_rtol=spec.record_rtol)
        with closing(stream):
            for k, r in stream:
                with blas.limit(limits=1, user_api="blas"):
                    o = _reduce(models[k], spec, r, plan)
                if r["finish_used"] == "stationary" and o["motion"] not in NON_PERIODIC:
                    raw[k], out[k] = r, o  # run again by brute force below
                else:
                    yield a + k, o
        if raw:
            ks = sorted(raw)
            redo_raw, redo_out = [raw[k] for k in ks], [out[k] for k in ks]
            with blas.limit(limits=1, user_api="blas"):
                _redo([models[k] for k in ks], spec, plan, redo_raw, redo_out, workers, None, 0.0)
            for k, o in zip(ks, redo_out):
                yield a + k, o


def _run_local(p, spec: SweepSpec, points: Sequence[tuple[float, ...]], target, workers: int, bar: Progress) -> None:
    """The chunks still to do of a sweep of independent points, by `run_points`; a chunk is
    written once all its points are in."""
    todo = target.todo()
    index = [i for a, b in todo for i in range(a, b)]
    waiting = {a: [None] * (b - a) for a, b in todo}
    chunk_of = {i: a for a, b in todo for i in range(a, b)}
    with closing(run_points(p, spec, [points[i] for i in index], workers)) as results:
        for k, out in results:
            _keep(k, out, index, chunk_of, waiting, target, bar)
    if waiting:
        raise RuntimeError(f"sweep: the core's threads ended with {sum(o is None for w in waiting.values() for o in w)} "
                           "points not run")


def _keep(k: int, out: dict, index: list[int], chunk_of: dict, waiting: dict, target, bar: Progress) -> None:
    """Keeps the k-th point's result in its chunk, and writes the chunk once it is complete."""
    i = index[k]
    a = chunk_of[i]
    slot = waiting[a]
    slot[i - a] = out
    if all(o is not None for o in slot):
        target.write(a, slot)
        bar.update(len(slot))
        del waiting[a]


def default_chunk(n_points: int, workers: int) -> int:
    """Points per chunk (the unit the store writes and a Dask worker runs): one per thread for a
    short sweep (progress from the first round of points; an interruption loses at most one
    round), up to four per thread for a long one (at least 16 chunks). On this machine the
    points stream past the chunks (`run_points`); a Dask task lasts as long as its chunk's
    slowest point, and points of one sweep differ in cost up to 17x under the fast finish
    (shot against stationary: the Fig. 5 fast finish on 2 cores by chunks took 44.2 s in
    chunks of 2, 40.1 s in chunks of 8)."""
    per_round = max(workers, 2)
    return min(4 * per_round, max(per_round, n_points // 16))


def point_model(p, spec: SweepSpec, pt: tuple[float, ...]):
    """The model of one sweep point: `p` with the point's values, at its default section
    (`timescales.sectioned`: a train whose common excitation period is too long is sampled at
    its longest excitation period, which moves with a swept speed)."""
    q = p if not pt else apply_point(p, spec.params, pt)
    return timescales.sectioned(q) if spec.section == "excitation" else q


def _reduce(p, spec: SweepSpec, r: dict, plan: _Plan) -> dict:
    chan, dim, per_period, fine = plan.chan, plan.dim, plan.per_period, plan.fine
    # the point's own elements (its backlash, mesh and bearing stiffnesses: a swept value moves them),
    # on the sweep's channels
    lay = response.layout(p) if spec.measures else plan.lay
    if spec.measures and lay.channels != plan.lay.channels:
        raise ParameterError(f"sweep: the point's measured channels {lay.channels} differ from the first point's "
                             f"{plan.lay.channels}; a swept value may not add or remove meshes or bearings")
    nc = len(spec.coords)
    k01 = nc if len(chan) > nc else 0  # the series column of the 0-1 test's channel
    out: dict[str, Any] = {"error": r["error"] or ""}
    n_ord = n_orders(spec, p) if spec.spectrum else 0
    if r["error"]:
        if spec.measures:
            out.update(response.empty(lay))
        out.update(
            poincare=np.full((spec.samples, nc), np.nan), amplitude=np.full((nc, n_ord), np.nan),
            minimum=np.full(nc, np.nan), maximum=np.full(nc, np.nan), rms=np.full(nc, np.nan),
            contact_losses=-1, impacts=-1, back_impacts=-1, lyapunov=np.nan, lyapunov_stderr=np.nan, K=np.nan,
            motion=-1, period=0, final_state=np.full(dim, np.nan), final_time=np.nan, steps=-1, rhs_evals=-1,
            mean_speed_rpm=np.nan, settling_decay=np.nan, settling_periods=np.nan,
        )
        if spec.finish in ("shoot", "fast"):
            out.update(finish_used=-1, multiplier=np.nan, tangent_evals=-1)
        return out
    states = r["poincare"]
    t_sec = r["t_start"] + r["period"] * np.arange(len(states))
    obs = None
    cols = []
    for c in chan[:nc]:
        if c < dim:
            cols.append(states[:, c])
        else:
            if obs is None:
                obs = observe_at_section(p, t_sec, states)
            cols.append(obs[:, c - dim])
    pts = np.column_stack(cols)
    t_end = r["t_start"] + spec.samples * r["period"]
    if spec.measures:
        out.update(response.measures(lay, r["series"][:, len(chan):], response.static_mesh_forces(p, lay),
                                     t0=r["t_start"], dt=r["period"] / (per_period * fine),
                                     breaks=compiled(p).time_breaks(r["t_start"], t_end, 4 * len(r["series"]) + 1000)))
    series_all = r["series"][::fine, :len(chan)]
    series = series_all[:, :nc]
    dt = r["period"] / per_period
    amp = np.zeros((nc, n_ord))
    if spec.spectrum:
        for j in range(nc):
            sp = amplitude_spectrum(series[:, j], dt)
            amp[j] = sp.amplitude[:n_ord]
    st = r["stats"]
    lam = float(r["lyapunov"])
    lam_se = float(r["lyapunov_stderr"])
    # one sample per mesh period for the 0-1 test
    stride = max(per_period // max(int(round(r["period"] * facts(p).mesh_frequency)), 1), 1)
    sig = series_all[::stride, k01]
    # (not on a channel at rest within its resolution: its round-off gives K near 1, `series_resolution`)
    names = list(model_info(p)["state_names"]) + list(model_info(p)["observable_names"])
    at_rest = np.ptp(sig) <= series_resolution(p, names[chan[k01]], sig, spec.record_rtol)  # (a constant series too)
    K = zero_one_test(sig, n_c=25).K if len(sig) >= 100 and not at_rest else np.nan
    # the class from the whole state (state scales, rigid-body rotation removed), not the stored channels
    info = model_info(p)
    spts, size = state_section(states, info["state_scale"], compiled(p).neutral_projection(), r["state_range"])
    cl = classify(spts, period=r["period"], scale=size,
                  lyapunov=lam if np.isfinite(lam) else None, lyapunov_stderr=lam_se if np.isfinite(lam_se) else None,
                  K=K if np.isfinite(K) else None, contact_losses=st["contact_losses"], impacts=st["impacts"],
                  back_impacts=st["back_impacts"], samples=spec.samples,
                  noise_floor=noise_floor(spts, spec.record_rtol if r["finish_used"] == "stationary" else spec.rtol))
    motion, period = MOTION_CODES[cl.kind], cl.period or 0
    settle = (np.nan, np.nan) if cl.settling_periods is None else (
        np.nan if cl.settling_decay is None else cl.settling_decay, cl.settling_periods)
    if r["finish_used"] == "shoot":
        # a stable periodic orbit (all multipliers inside the unit circle): period-n, n its period, or the
        # divisor of it within which the classification's own tolerance finds its points repeating
        n = int(r["orbit_period"])
        motion, period = MOTION_CODES["period-n"], period if cl.kind in ("period-n", "not settled") and period and n % period == 0 else n
    extra = r["shoot_stats"]
    out.update(
        poincare=pts, amplitude=amp, minimum=series.min(axis=0), maximum=series.max(axis=0),
        rms=np.sqrt(np.mean((series - series.mean(axis=0)) ** 2, axis=0)),
        contact_losses=st["contact_losses"], impacts=st["impacts"], back_impacts=st["back_impacts"],
        lyapunov=lam, lyapunov_stderr=lam_se, K=K, motion=motion, period=period,
        final_state=r["final_state"], final_time=r["final_time"],
        steps=st["steps"] + r["transient_stats"]["steps"] + extra["steps"],
        rhs_evals=st["rhs_evals"] + r["transient_stats"]["rhs_evals"] + extra["rhs_evals"],
        mean_speed_rpm=drift.point_mean_speed_rpm(p, r["final_state"], r["final_time"], model_info(p)["state_names"]),
        settling_decay=settle[0], settling_periods=settle[1],
    )
    if spec.finish in ("shoot", "fast"):
        used = "fallback" if r["finish_used"].startswith("fallback") else r["finish_used"]
        out.update(finish_used=FINISH_CODES[used], multiplier=float(r["max_multiplier"]),
                   tangent_evals=int(r["tangent_stats"]["rhs_evals"]))
    return out


#: The most threads a sweep may start, per core (more only costs start-up time).
MAX_WORKERS_PER_CORE = 8


def _is_int(v) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool)


def _memory_limit() -> int:
    return memory_limit()


def result_bytes(p, spec: SweepSpec, n_points: int) -> int:
    """Bytes the results of a sweep take in memory (they are kept there, and in the store)."""
    return int(n_points) * point_bytes(p, spec.samples, len(spec.coords), n_orders(spec, p) if spec.spectrum else 0)


def check_memory(p, spec: SweepSpec, n_points: int) -> None:
    """Refuses, before any work, a sweep whose results would not fit in memory (`make_spec`
    refuses it already from the counts of values, before reading them)."""
    refuse_memory(result_bytes(p, spec, n_points), n_points, _memory_limit())


def sweep(
    p: GearParams | SdofParams,
    param: str | Sequence[str],
    values: Sequence[float] | Sequence[Sequence[float]],
    *,
    transient_revolutions: float | None = None,
    samples: int = 100,
    coords: Sequence[str] | None = None,
    spectrum: bool = True,
    lyapunov: bool = False,
    lyapunov_periods: int = 50,
    workers: int | None = None,
    store: str | os.PathLike | None = None,
    resume: bool = False,
    overwrite: bool = False,
    follow: bool = False,
    dask: Any = None,
    method: str = "dop853",
    rtol: float = 1e-9,
    steps_per_mesh: int = 200,
    series_per_mesh: int = 16,
    section: str = "excitation",
    max_order: float | None = None,
    chunk_size: int | None = None,
    progress: bool | None = None,
    transient_rtol: float | str | None = "auto",
    dask_timeout: float = 300.0,
    finish: str = "brute_force",
    fast_rtol: float | None = None,
    measures: bool = True,
    announce: Any = None,
):
    """Sweeps one parameter (or a 2-D grid of two) and returns an `xarray.Dataset`.

    Parameters
    ----------
    p : base parameter set.
    param : a numeric field name (e.g. "er", "speed_rpm"; "T_r" sets Tdr = Tlr),
        or a pair of names for a 2-D grid.
    values : the values (a pair of sequences for a grid).
    transient_revolutions, samples : revolutions discarded, then section periods sampled
        (= Poincare points per value). Default transient (None): from the base system's time
        scales (`geardyn.analysis.timescales.transient`: 14 decay times of a train's slowest damped
        mode; 200 revolutions for the seed's models), the same for every point and stored; a given
        one is lengthened to whole section periods of the base system (`timescales.whole_periods`).
        Every point is classified from its whole state (`geardyn.analysis.classify.state_section`);
        a point still settling at the end of its run is "not settled" (motion code 3).
    coords : channels sampled: states ("y1", "dx2", ...) or observables ("delta", "mesh_force");
        default: the model's default coordinate (y1 for the 8-DOF model, `geardyn.model.facts`).
    spectrum : amplitude spectra of `coords` (orders of f_r up to `max_order`, default 3 f_m).
    lyapunov : largest Lyapunov exponent (tangent method, saltation) over `lyapunov_periods`.
    workers : threads (default: all cores). Results do not depend on it.
    store : Zarr store written chunk by chunk; `resume=True` completes an interrupted one.
        An existing store is never replaced unless `overwrite=True` (and only if it is a
        geardyn sweep store); nothing else at that path is ever replaced.
    overwrite : replace an existing sweep store at `store` (with `resume=True`: only if
        it was made with other settings).
    follow : continuation: each value starts from the previous final state, swept up
        then down (dimension `branch`), so hysteresis and jumps show.
    dask : a dask.distributed Client, a scheduler address "tcp://HOST:PORT", a scheduler
        file (JSON) or "local:N"; checked and connected before the store is created.
    dask_timeout : seconds without any Dask worker before the sweep gives up (its
        finished chunks stay in the store; resume later); also the wait for the
        scheduler to answer (at most 30 s).
    method, rtol, steps_per_mesh : integrator ("dop853" or "rk4") and its settings.
    series_per_mesh : series samples per mesh period for spectra (a divisor of steps_per_mesh for RK4).
    section : "excitation" (default, period T) or "mesh" (period T_m).
    transient_rtol : DOP853 tolerance of the transient only: "auto" (default) is
        max(rtol, 1e-6), None is `rtol`. The transient only has to reach the
        attractor (its own error is forgotten at the rate of the attractor's
        contraction; in chaos no tolerance follows one trajectory anyway); the
        sampled periods use `rtol`. This makes sweeps about 1.4x faster. Where
        attractors coexist, the basin reached can depend on it, as it can on any
        tolerance.
    progress : a progress line on stderr: None (default) when stderr is a terminal,
        True always, False never.
    finish : "brute_force" (default): every point integrates the full transient.
        "shoot": after a short transient (30 section periods) a point whose section
        points repeat with a period n = 1..8 is finished by Newton on the n-fold section
        map (monodromy matrix from the variational equations with saltation); where the
        orbit converges, all its multipliers lie inside the unit circle and the full
        transient would have reached it, the point is period-n and its section points and
        series are the orbit's, repeated. Every other point (chaotic, quasi-periodic,
        unstable or slowly attracting orbit, Newton failing) runs the full transient and
        gives exactly the brute-force result. Stores then also hold `finish_used`
        (0 full transient, 1 shot, 2 fallen back), `multiplier` (the shot orbit's largest
        multiplier modulus) and `tangent_evals` (evaluations of the variational system).
        DOP853 only (docs/analysis.md, "Sweeps finished by shooting").
        "fast": as "shoot" for the points that settle on a stable periodic orbit (their results
        as with "shoot"); a point whose section points do not repeat after the short transient
        (chaotic, quasi-periodic) is recorded from there on at `fast_rtol`, once its section
        statistics are stationary, instead of after the full transient at `rtol`: a different,
        equally valid sample of its attractor (same class, lambda_max within the combined error,
        the same distribution of Poincare points: docs/numerics.md, "Fast sweeps";
        `geardyn.sweep.agreement` checks it). Such a point is classified as usual; one that is
        then periodic or not settled runs again by brute force. `finish_used` 3 marks the
        stationary records. Not with follow=True. On the seed's Fig. 5 sweep 1.8x to 2.9x faster
        than "brute_force" in the runs of docs/benchmarks.md.
    fast_rtol : the DOP853 tolerance of a fast point's record and Lyapunov exponent (finish="fast"
        only; default 1e-7, at least `rtol`).
    measures : the response measures at every point (default True): per mesh the dynamic factor
        K_v, the dynamic transmission error's RMS and peak to peak, the largest mesh force and
        the contact-loss fraction; per bearing the force's RMS and largest values; per planetary
        stage the load sharing (`geardyn.analysis.response`). They sample the meshes' and
        bearings' channels up to 64 times a mesh period (`response.refinement`). False leaves
        them out of the Dataset and the store, and changes nothing else, bit for bit (the same
        integration; the attractor's extent, which the classification's tolerance scales with,
        is read at the series' own rate either way):
        a bifurcation diagram needs none (the seed's Fig. 5 sweep about 1.2x faster with the fast
        finish, docs/benchmarks.md).
    announce : a callable (e.g. `print`) that receives the plan before any point runs: the
        section, the transient and why, and the estimated cost (simulated time, steps, memory,
        wall time).
    """
    if announce is not None and not callable(announce):
        raise ParameterError(f"invalid argument 'announce' = {announce!r}: allowed a callable taking one line")
    tr = None
    if transient_revolutions is None:
        tr = timescales.transient(timescales.sectioned(p) if section == "excitation" else p,
                                  timescales.section_period(p, section) if section in ("excitation", "mesh") else None)
        transient_revolutions = tr.revolutions
    spec = make_spec(p, param, values, transient_revolutions=transient_revolutions, samples=samples, coords=coords,
                     spectrum=spectrum, lyapunov=lyapunov, lyapunov_periods=lyapunov_periods, follow=follow,
                     method=method, rtol=rtol, steps_per_mesh=steps_per_mesh, series_per_mesh=series_per_mesh,
                     section=section, max_order=max_order, transient_rtol=transient_rtol, finish=finish,
                     fast_rtol=fast_rtol, measures=measures)
    if tr is None:  # a given transient, as make_spec lengthened it (whole section periods of the base system)
        tr = timescales.given_transient(p, float(transient_revolutions), timescales.section_period(p, spec.section),
                                        " of the base system")
    points = grid_points(spec)
    cores = os.cpu_count() or 1
    if workers is None:
        workers = cores
    if not (_is_int(workers) and 1 <= workers <= MAX_WORKERS_PER_CORE * cores):
        raise ParameterError(f"invalid argument 'workers' (--workers) = {workers!r}: allowed an integer from 1 to "
                             f"{MAX_WORKERS_PER_CORE * cores} ({MAX_WORKERS_PER_CORE} x the {cores} cores)")
    workers = int(workers)
    if chunk_size is not None and not (_is_int(chunk_size) and chunk_size >= 1):
        raise ParameterError(f"invalid argument 'chunk_size' = {chunk_size!r}: allowed an integer >= 1 (points per chunk)")
    chunk = int(chunk_size) if chunk_size is not None else (8 if follow else default_chunk(len(points), workers))
    if store is None and resume:
        raise ParameterError("resume=True needs a store")
    if not (isinstance(dask_timeout, (int, float)) and not isinstance(dask_timeout, bool) and dask_timeout > 0):
        raise ParameterError(f"invalid argument 'dask_timeout' (--dask-timeout) = {dask_timeout!r}: allowed a number "
                             "of seconds > 0")
    if dask is not None:
        if follow:
            raise ParameterError("follow=True is sequential and cannot be distributed; run it locally")
        dask_runner.check_address(dask)
    check_memory(p, spec, len(points))
    refuse_off_operating_points(p, spec, points)
    conn = None
    if dask is not None:  # connected before the store exists: an unreachable scheduler leaves nothing behind
        conn = dask_runner.connect(dask, timeout=min(30.0, dask_timeout))
    try:
        # the store's refusals before the plan's pilot runs (a refusal costs nothing), then the plan
        complete = check_store(p, spec, store, resume, overwrite)
        if announce is not None and complete:
            announce(f"{store}: complete ({len(points)} points), nothing to compute")
        elif announce is not None:  # the plan's cost comes from pilot runs
            _announce(p, spec, points, workers, tr, announce)
        target = Target(p, spec, points, chunk, store, resume, overwrite)
    except BaseException as e:
        if conn is not None:
            dask_runner.close(*conn)
        if isinstance(e, KeyboardInterrupt) and not isinstance(e, Interrupted):
            raise _interrupted_before(store) from None
        raise
    bar = Progress(len(points), label="sweep", enabled=progress)
    bar.skip(target.n_done())
    try:
        if conn is not None:
            dask_runner.run_dask(conn[0], run_chunk, p, spec, target, bar, lost_workers_timeout=dask_timeout)
        elif follow:
            _run_follow(p, spec, target, bar)
        else:
            _run_local(p, spec, points, target, workers, bar)
    except KeyboardInterrupt:
        head = f"sweep interrupted after {bar.done}/{len(points)} points"
        where = f"; finished points are in {store}, continue with " if store else ""
        err = Interrupted(head + (where + "resume=True" if store else ""))
        err.cli_message = head + (where + "--resume" if store else "")  # the command line's own wording
        err.done, err.total = bar.done, len(points)
        raise err from None
    finally:
        target.close()
        if conn is not None:
            dask_runner.close(*conn)
    return drift.checked_sweep(p, spec, target.result())


def _interrupted_before(store) -> Interrupted:
    """Ctrl-C before the first chunk ran (the plan's pilot, the store's creation)."""
    if store is not None and is_sweep_store(Path(store)):
        return Interrupted(f"sweep interrupted before its first point; continue the sweep in {store} with --resume")
    return Interrupted("sweep interrupted before its first point (nothing was stored"
                       + (f" in {store}" if store else "") + "): run it again")


def _announce(p, spec: SweepSpec, points, workers: int, tr, announce) -> None:
    """The plan of a sweep in a few lines: section, transient, estimated cost."""
    q = point_model(p, spec, points[0])
    period = timescales.section_period(q, spec.section)
    unit = facts(q).time_unit
    first = p if not points[0] else apply_point(p, spec.params, points[0])
    sec = timescales.section(first) if spec.section == "excitation" else None
    announce(f"section: every {period:.4g} {unit} (" + (sec.reason if sec else "the mesh period") + ")")
    t_tr = spec.transient_revolutions * model_info(q)["revolution_period"]
    # (the reason is the base system's: a swept speed or stiffness moves the decay times it counts)
    whose = "" if "base system" in tr.reason else ", for the base system"
    announce(f"transient: {t_tr:.4g} {unit} at the first point, {spec.transient_revolutions:.4g} revolutions at every "
             f"point ({tr.reason}{whose})")
    # pilots at the first, middle and last points (an unexcited first point, e_r = 0, costs next to
    # nothing): the costliest of them stands for every point
    picks = sorted({0, len(points) // 2, len(points) - 1})
    costs = [timescales.estimate(point_model(p, spec, points[i]), t_tr + spec.samples * period,
                                 result_bytes(p, spec, len(points)), points=len(points), workers=workers, rtol=spec.rtol,
                                 lyapunov_time=spec.lyapunov_periods * period if spec.lyapunov else 0.0,
                                 lyapunov_kinds=("tangent",) if spec.lyapunov else ()) for i in picks]
    # the costliest by its steps (the same pick in every run; the pilots' wall times are the machine's)
    cost = max(costs, key=lambda c: (c.steps, c.wall))
    skip = {"shoot": "shot points skip", "fast": "shot and stationary points skip"}.get(spec.finish)
    bound = f"; an upper bound with finish='{spec.finish}', whose {skip} most of the transient" if skip else ""
    announce(f"estimated cost: {cost.text(unit)} ({len(points)} points on {workers} thread{'s' if workers != 1 else ''}, "
             f"from pilots of {len(picks)} point{'s' if len(picks) != 1 else ''}: the costliest{bound})")


_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def failure_reasons(ds) -> list[str]:
    """The failed points of a sweep Dataset grouped by reason (numbers in the message
    ignored), most frequent first: "COUNT x REASON (at NAME = V, ...)"."""
    err = ds["error"]
    groups: dict[str, list] = {}
    for idx, msg in np.ndenumerate(err.values):
        if not msg:
            continue
        where = ", ".join(f"{d} = {_fmt(ds[d].values[i])}" for d, i in zip(err.dims, idx))
        g = groups.setdefault(_NUMBER.sub("#", str(msg)), [str(msg), 0, []])
        g[1] += 1
        g[2].append(where)
    lines = []
    for example, count, wheres in sorted(groups.values(), key=lambda g: -g[1]):
        more = f"; {count - 3} more" if count > 3 else ""
        lines.append(f"{count} x {example} (at {'; '.join(wheres[:3])}{more})")
    return lines


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, (float, np.floating)) else str(v)


def refuse_off_operating_points(p: Any, spec: SweepSpec, points: Any) -> None:
    """`drift.refuse_off_operating_point` for every point of a sweep (the first offending one is named)."""
    for pt in points:
        q = p if not pt else apply_point(p, spec.params, pt)
        at = ", ".join(f"{k}={v:g}" for k, v in zip(spec.params, pt))
        drift.refuse_off_operating_point(q, f"sweep (point {at})" if pt else "sweep")


def _run_follow(p, spec: SweepSpec, target, bar: Progress) -> None:
    # The up and down branches form one continuous path: each chunk continues
    # from the final state of the point before it.
    points = grid_points(spec)
    for a, b in target.todo():
        x0, t0 = target.start_of(a)
        t0_period = None
        if x0 is not None:  # the period at which the point before this chunk ended
            prev = point_model(p, spec, points[a - 1])
            t0_period = timescales.section_period(prev, "excitation")
        target.write(a, run_chunk(p, spec, points[a:b], threads=1, x0=x0, t0=t0, t0_period=t0_period))
        bar.update(b - a)
