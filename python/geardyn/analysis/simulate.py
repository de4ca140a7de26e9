"""Time integration from Python: `simulate` and the start state.

Every argument is checked before any integration starts (one `ParameterError`
naming the argument, the value and what is allowed), and the memory of the
recorded outputs is estimated first: a run that would record more than
`max_output_bytes` (default 2 GiB), or than half of this machine's memory whatever
the budget, is refused with `OutputTooLarge`, giving the estimate and the argument
that reduces it.
"""

from __future__ import annotations

import contextlib
import math
import os
from typing import Any, Sequence

import numpy as np

from . import drift
from .. import _rules as R
from ..errors import OutputTooLarge, ParameterError
from ..model import check_params, compiled, model_info
from ..params import GearParams, SdofParams
from ..progress import check_enabled, timed
from ..system.series import check_run_span
from .trajectory import Trajectory

METHODS = ("auto", "dop853", "rodas", "rk4")

#: Default memory budget of the recorded outputs of one call (bytes).
DEFAULT_MAX_OUTPUT_BYTES = 2 << 30

#: Allowed DOP853 relative tolerances: below 1e-14 the step collapses to
#: round-off; above 1e-2 the events and the dynamics are not resolved.
RTOL = R.interval(1e-14, 1e-2, False, False)
#: Absolute times (s): |t| <= 1e9 s keeps a step of 1e-6 s above 16 ulp(t).
TIME = R.within(1e9)
REVOLUTIONS = R.upto(1e9)
TRANSIENT = R.upto(1e9, lo_open=False)
STEPS_PER_MESH = R.integer(1, 1_000_000)
SAMPLES_PER_MESH = R.integer(1, 100_000)
SAVE_EVERY = R.integer(1, 1 << 62)
MAX_STEPS = R.integer(1, 10**12)
OUTPUT_BYTES = R.Rule("real", lo=0.0)


#: An empty list of output times (replaced by [t_end] before the core call).
_NO_TIMES = np.empty(0)


METHOD = R.choice(*METHODS)
#: The methods of the analyses (Poincare sections, Lyapunov exponents, sweeps): RODAS
#: integrates a trajectory (`simulate`); their tangent runs are DOP853's or RK4's.
ANALYSIS_METHOD = R.choice("dop853", "rk4")


def check_method(method: Any, analysis: bool = False) -> str:
    """`method` checked: one of METHODS for `simulate`, of the analyses' for `analysis`."""
    if analysis and method in ("rodas", "auto"):
        raise ParameterError(f"invalid argument 'method' = '{method}': the analyses (sections, Lyapunov exponents, sweeps) "
                             "allowed 'dop853' or 'rk4'; RODAS (alone or switched to by 'auto') integrates trajectories "
                             "(geardyn.simulate, geardyn simulate)")
    return (ANALYSIS_METHOD if analysis else METHOD).check("method", method)


def static_equilibrium(p: GearParams | SdofParams) -> np.ndarray:
    """Static equilibrium under the mean loads of the operating point, mean stiffness
    and full contact; the rigid-body mode pinned by th1 = 0 and moving on its periodic
    motion (zero velocities for the seed's z1 = z2). See docs/model.md, section 4."""
    check_params(p)
    return _equilibrium(p)


def _equilibrium(p: GearParams | SdofParams) -> np.ndarray:
    """`static_equilibrium` of a checked parameter set (a copy of the one kept with it)."""
    try:
        return p._memo("x_eq", lambda: compiled(p).static_equilibrium()).copy()
    except ValueError as e:  # a train's errors name its elements as its description does (the core's words)
        raise ParameterError(str(e)) from None


def format_bytes(n: float) -> str:
    """`n` bytes as a short text (GiB, MiB, KiB)."""
    for unit, size in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{int(n)} bytes"


def memory_limit() -> int:
    """The most memory (bytes) one result may take: half of this machine's physical
    memory (the rest for the program, its copies of the result and the system)."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // 2
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not Linux
        return 8 << 30


def check_output_size(n_outputs: float, values: int, budget: float, reduce: str, what: str = "the trajectory") -> None:
    """OutputTooLarge if `n_outputs` rows of `values` float64 exceed `budget` bytes, or
    half of this machine's memory (`memory_limit`; a budget above it is no licence to
    allocate what the machine does not have)."""
    need = float(n_outputs) * values * 8
    head = f"{what} would hold {n_outputs:.4g} outputs of {values} values ({format_bytes(need)}), over "
    if need > budget:
        raise OutputTooLarge(f"{head}the output budget max_output_bytes = {format_bytes(budget)}: {reduce}")
    limit = memory_limit()
    if need > limit:
        raise OutputTooLarge(f"{head}half of this machine's memory ({format_bytes(2 * limit)}; max_output_bytes = "
                             f"{format_bytes(budget)} cannot raise that): {reduce}")


def simulate(
    p: GearParams | SdofParams,
    t_end: float | None = None,
    *,
    x0: Sequence[float] | np.ndarray | None = None,
    t0: float = 0.0,
    method: str = "auto",
    steps_per_mesh: int = 200,
    save_every: int = 1,
    revolutions: float | None = None,
    transient_revolutions: float = 0.0,
    rtol: float = 1e-9,
    atol: Sequence[float] | np.ndarray | None = None,
    samples_per_mesh: int | None = 50,
    t_eval: Sequence[float] | np.ndarray | None = None,
    max_steps: int = 50_000_000,
    max_output_bytes: float = DEFAULT_MAX_OUTPUT_BYTES,
    progress: bool | None = None,
) -> Trajectory:
    """Integrates the model of `p` and returns the recorded `Trajectory`.

    Parameters
    ----------
    p : parameter set (`geardyn.presets.zhou2015()`, ...); `p.model` picks the model.
    t_end : absolute end time (s). The run covers [t0, t_end]; excitations use absolute time.
    x0 : start state (16 values for the 8-DOF model); default: `static_equilibrium(p)`.
    t0 : start time (s), |t0| <= 1e9.
    method : "auto" (default: DOP853, switching to RODAS while the train's fast modes bound
        DOP853's step by stability and back once the motion is fast again; where nothing
        is stiff, DOP853's run bit for bit; `stats["implicit_steps"]` and
        `stats["method_switches"]` say what it did; docs/numerics.md section 3c),
        "dop853" (adaptive 8th order, contact events located, lands on every stiffness
        switch), "rodas" (adaptive, linearly implicit order 4, L-stable, the same events
        and landings: for stiff trains, whose fast modes, a rigid housing's 1e12 N/m
        supports or a stiff mesh, bound DOP853's step by stability however smooth the
        motion; see docs/numerics.md) or "rk4" (fixed step, paper-faithful).
    steps_per_mesh : RK4 steps per mesh period, dt = T_m / steps_per_mesh (1 ... 1e6).
    save_every : RK4: record every N-th step (the first and last state always).
    rtol, atol : the adaptive methods' (auto, DOP853, RODAS) relative tolerance (1e-14 <= rtol <= 1e-2) and absolute
        tolerances (one positive value per state; default rtol times the model's
        state scale, see docs/numerics.md).
    samples_per_mesh : auto, DOP853, RODAS: uniform outputs per mesh period from the dense
        output (None: the natural step ends, which are not uniform).
    t_eval : auto, DOP853, RODAS: explicit output times (absolute, increasing, inside the
        recorded window [t0 + transient, t_end]), instead of samples_per_mesh.
    max_steps : step limit (auto, DOP853, RODAS: attempts, else an IntegrationError; RK4: the
        run is refused up front if it needs more steps).
    revolutions : instead of `t_end`, record this many revolutions of gear 1 ...
    transient_revolutions : ... after discarding this many (integrated, not recorded).
    max_output_bytes : memory budget of the recorded outputs (default 2 GiB):
        a larger run is refused with `OutputTooLarge` before it starts; so is a run
        whose outputs would take more than half of this machine's memory, whatever
        the budget (`memory_limit`).
    progress : a progress bar over the integrated time (transient, recording) on stderr:
        None (default) in a terminal or a Jupyter notebook only, True or False to decide
        (the numbers are the same either way).

    Notes
    -----
    Ctrl-C stops a long run with `geardyn.Interrupted` (within ~0.1 s).
    """
    check_params(p)
    method = check_method(method)
    steps_per_mesh = STEPS_PER_MESH.check("steps_per_mesh", steps_per_mesh)
    save_every = SAVE_EVERY.check("save_every", save_every)
    transient_revolutions = TRANSIENT.check("transient_revolutions", transient_revolutions)
    t0 = TIME.check("t0", t0)
    max_steps = MAX_STEPS.check("max_steps", max_steps)
    budget = OUTPUT_BYTES.check("max_output_bytes", max_output_bytes)
    progress = check_enabled(progress)
    if (t_end is None) == (revolutions is None):
        raise ParameterError("give exactly one of 't_end' (absolute end time, s) and 'revolutions'")
    m, dim, state_names, observable_names, revolution_period, mesh_period = _run_facts(p)
    nobs = len(observable_names)
    t_rec = t0 + transient_revolutions * revolution_period
    if revolutions is not None:
        revolutions = REVOLUTIONS.check("revolutions", revolutions)
        t_end = t_rec + revolutions * revolution_period
    else:
        t_end = TIME.check("t_end", t_end)
    if not (math.isfinite(t_end) and t_end > t_rec):
        raise ParameterError(
            f"invalid argument 't_end' = {R.show(t_end)}: allowed an absolute time > t0 + transient = {t_rec!r} s"
        )
    check_run_span(p, t0, float(t_end))  # a measured torque history covers the run
    x = _start_state(p, x0, dim)
    per_output = 1 + dim + nobs + 1  # t, the state, the observables, the output time asked for
    if method == "rk4":
        dt = mesh_period / steps_per_mesh
        nsteps = (t_end - t0) / dt
        if nsteps > max_steps:
            raise ParameterError(
                f"RK4 would take {nsteps:.4g} steps (steps_per_mesh = {steps_per_mesh}), more than "
                f"max_steps = {max_steps}: fewer revolutions, fewer steps_per_mesh or a larger max_steps"
            )
        n_rec = np.floor((t_end - t_rec) / dt) / save_every + 2
        check_output_size(n_rec, per_output, budget, "raise save_every, fewer revolutions or a shorter window")
        max_out = int(n_rec) + 2
        # the transient (not recorded) and the recorded run in one core call
        with _bar(t0, t_rec, float(t_end), progress) as counter:
            t, xs, stats = m.record_after_transient(x, t0, t_rec, float(t_end), method="rk4", dt=dt,
                                                    save_every=save_every, max_outputs=max_out, progress=counter)
    else:
        rtol = RTOL.check("rtol", rtol)
        at = None
        if atol is not None:
            at = _array("atol", atol, (dim,), f"{dim} finite values > 0")
            if not np.all(at > 0):
                raise ParameterError(f"invalid argument 'atol' = {R.show(atol)}: allowed {dim} finite values > 0")
        _min_steps_check(p, t_end - t0, mesh_period, max_steps)
        te = None
        if t_eval is not None:
            te = _array("t_eval", t_eval, None, "a 1-D list of finite, increasing times")
            if np.any(np.diff(te) < 0):
                raise ParameterError(f"invalid argument 't_eval' = {R.show(t_eval)}: allowed increasing times")
            if te.size and (te[0] < t_rec or te[-1] > t_end):
                raise ParameterError(
                    f"invalid argument 't_eval': times from {float(te[0])!r} to {float(te[-1])!r} s given, allowed times in the "
                    f"recorded window [{t_rec!r}, {t_end!r}] s"
                )
            check_output_size(te.size + 2, per_output, budget, "fewer t_eval times")
            max_out = te.size + 2
        elif samples_per_mesh is not None:
            samples_per_mesh = SAMPLES_PER_MESH.check("samples_per_mesh", samples_per_mesh)
            h = mesh_period / samples_per_mesh
            n_h = (t_end - t_rec) / h * (1 + 1e-12)
            n = math.floor(n_h) if n_h < 1e18 else 10**18  # = int(min(np.floor(n_h), 1e18)), on floats
            check_output_size(n + 2, per_output, budget,
                              "lower samples_per_mesh (CLI --samples-per-mesh), fewer revolutions or a shorter window")
            if n > 0:
                te = t_rec + h * np.arange(1, n + 1)
                te = te[te < t_end - 1e-9 * h]  # t_end itself is always output, once
                max_out = te.size + 2
            else:  # no sample inside the window: t_end alone (below)
                te, max_out = _NO_TIMES, 2
        else:  # natural step ends: the count is known only as the run goes (at most what the machine holds)
            max_out = max(int(min(budget, memory_limit()) // (per_output * 8)), 2)
        if te is not None and te.size == 0:
            te = np.array([float(t_end)])  # an empty list would mean "every step end" to the core
        try:  # the transient (not recorded) and the recorded run in one core call
            with _bar(t0, t_rec, float(t_end), progress) as counter:
                t, xs, stats = m.record_after_transient(x, t0, t_rec, float(t_end), method=method, rtol=rtol, atol=at, t_eval=te,
                                                        max_steps=max_steps, max_outputs=max_out, progress=counter)
        except OutputTooLarge:
            raise OutputTooLarge(
                f"the trajectory reached {max_out} outputs of {per_output} values, the output budget "
                f"max_output_bytes = {format_bytes(budget)}: give samples_per_mesh or t_eval, fewer revolutions "
                "or a shorter window"
            ) from None
    return drift.checked_trajectory(Trajectory(
        t=t,
        x=xs,
        params=p,
        method=method,
        stats=stats,
        state_names=state_names,
        observable_names=observable_names,
    ))


@contextlib.contextmanager
def _bar(t0: float, t_rec: float, t_end: float, progress: bool | None):
    """The core's progress counter of one run from t0 to t_end (recorded from t_rec), shown
    as a bar over its transient and recording stages (`geardyn.progress.timed`)."""
    stages = [("transient", t_rec - t0), ("recording", t_end - t_rec)] if t_rec > t0 else [("recording", t_end - t0)]
    with timed("simulate", stages, progress) as bar, bar.counting() as counter:
        yield counter


def _run_facts(p: GearParams | SdofParams) -> tuple:
    """What `simulate` needs of the model of `p`, kept with the parameter set: the compiled
    model, the state dimension, the state and observable names, the revolution and mesh periods."""

    def make() -> tuple:
        info = model_info(p)
        return (compiled(p), info["dim"], tuple(info["state_names"]), tuple(info["observable_names"]),
                info["revolution_period"], info["mesh_period"])

    return p._memo("run_facts", make)


def _min_steps_check(p: Any, span: float, mesh_period: float, max_steps: int) -> None:
    """DOP853 lands on both stiffness switches of every mesh period of the
    rectangular stiffness: a run needing more than `max_steps` for that alone
    is refused at once instead of failing after max_steps steps."""
    if getattr(p, "stiffness", None) == "rectangular":
        need = 2.0 * span / mesh_period
        if need > max_steps:
            raise ParameterError(
                f"the run spans {span / mesh_period:.4g} mesh periods and needs at least {need:.4g} steps (two stiffness "
                f"switches per mesh period), more than max_steps = {max_steps}: fewer revolutions or a larger max_steps"
            )


def _array(name: str, v: Any, shape: tuple | None, allowed: str) -> np.ndarray:
    """`v` as a contiguous float array of `shape` (1-D if None), all finite."""
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"invalid argument '{name}' = {R.show(v)}: allowed {allowed}") from None
    if shape is None and a.ndim == 0:
        a = a.reshape(1)
    if (shape is not None and a.shape != shape) or (shape is None and a.ndim != 1) or not np.all(np.isfinite(a)):
        got = f" (shape {a.shape})" if a.size <= 8 and (a.ndim != 1 or shape is not None and a.shape != shape) else ""
        raise ParameterError(f"invalid argument '{name}' = {R.show(v)}{got}: allowed {allowed}")
    return np.ascontiguousarray(a)


def _start_state(p: Any, x0: Any, dim: int) -> np.ndarray:
    if x0 is None:
        return _equilibrium(p)  # p checked by the caller
    return _array("x0", x0, (dim,), f"{dim} finite values (the states of the model '{p.model}')")
