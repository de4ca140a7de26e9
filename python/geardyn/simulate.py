"""Time integration from Python: `simulate` and the start state."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from . import _core
from .errors import ParameterError
from .params import GearParams, SdofParams
from .trajectory import Trajectory

METHODS = ("dop853", "rk4")


def check_method(method: str) -> None:
    if method not in METHODS:
        raise ParameterError(f"invalid argument 'method' = {method!r}: allowed one of {', '.join(map(repr, METHODS))}")


def model_info(p: GearParams | SdofParams) -> dict:
    """Dimension, state/observable names and periods of the model of `p`."""
    return p._memo("model_info", lambda: _core.model_info(p.model, p.core_dict()))


def static_equilibrium(p: GearParams | SdofParams) -> np.ndarray:
    """Static equilibrium under the mean loads, mean stiffness and full contact,
    zero velocities (rigid-body mode pinned by th1 = 0). See docs/model.md."""
    try:
        return p._memo("x_eq", lambda: _core.static_equilibrium(p.model, p.core_dict())).copy()
    except ValueError as e:
        raise ParameterError(str(e)) from None


def simulate(
    p: GearParams | SdofParams,
    t_end: float | None = None,
    *,
    x0: Sequence[float] | np.ndarray | None = None,
    t0: float = 0.0,
    method: str = "dop853",
    steps_per_mesh: int = 200,
    save_every: int = 1,
    revolutions: float | None = None,
    transient_revolutions: float = 0.0,
    rtol: float = 1e-9,
    atol: Sequence[float] | np.ndarray | None = None,
    samples_per_mesh: int | None = 50,
    t_eval: Sequence[float] | np.ndarray | None = None,
    max_steps: int = 50_000_000,
) -> Trajectory:
    """Integrates the model of `p` and returns the recorded `Trajectory`.

    Parameters
    ----------
    p : parameter set (`geardyn.presets.zhou2015()`, ...); `p.model` picks the model.
    t_end : absolute end time (s). The run covers [t0, t_end]; excitations use absolute time.
    x0 : start state (16 values for the 8-DOF model); default: `static_equilibrium(p)`.
    t0 : start time (s).
    method : "dop853" (default: adaptive 8th order, contact events located, lands on
        every stiffness switch) or "rk4" (fixed step, paper-faithful).
    steps_per_mesh : RK4 steps per mesh period, dt = T_m / steps_per_mesh.
    save_every : RK4: record every N-th step (the first and last state always).
    rtol, atol : DOP853 relative tolerance and absolute tolerances (one per state;
        default rtol times the model's state scale, see docs/numerics.md).
    samples_per_mesh : DOP853: uniform outputs per mesh period from the dense
        output (None: the natural step ends, which are not uniform).
    t_eval : DOP853: explicit output times (absolute), instead of samples_per_mesh.
    max_steps : DOP853: step limit before an IntegrationError.
    revolutions : instead of `t_end`, record this many revolutions of gear 1 ...
    transient_revolutions : ... after discarding this many (integrated, not recorded).
    """
    check_method(method)
    _positive_int("steps_per_mesh", steps_per_mesh)
    _positive_int("save_every", save_every)
    if not (np.isfinite(transient_revolutions) and transient_revolutions >= 0):
        raise ParameterError(f"invalid argument 'transient_revolutions' = {transient_revolutions!r}: allowed a number >= 0")
    if (t_end is None) == (revolutions is None):
        raise ParameterError("give exactly one of 't_end' (absolute end time, s) and 'revolutions'")
    t_rev = p.revolution_period
    t_rec = float(t0) + transient_revolutions * t_rev
    if revolutions is not None:
        if not (np.isfinite(revolutions) and revolutions > 0):
            raise ParameterError(f"invalid argument 'revolutions' = {revolutions!r}: allowed a number > 0")
        t_end = t_rec + revolutions * t_rev
    assert t_end is not None
    if not (np.isfinite(t_end) and t_end > t_rec):
        raise ParameterError(
            f"invalid argument 't_end' = {t_end!r}: allowed an absolute time > t0 + transient = {t_rec!r} s"
        )
    d = p.core_dict()
    info = model_info(p)
    x = _start_state(p, x0, info["dim"])
    if method == "rk4":
        dt = info["mesh_period"] / steps_per_mesh
        if t_rec > t0:
            _, xt, _ = _core.integrate_rk4(p.model, d, x, float(t0), t_rec, dt, 1 << 62)
            x = np.ascontiguousarray(xt[-1])
        t, xs, stats = _core.integrate_rk4(p.model, d, x, t_rec, float(t_end), dt, int(save_every))
    else:
        if not (np.isfinite(rtol) and 1e-15 <= rtol < 1):
            raise ParameterError(f"invalid argument 'rtol' = {rtol!r}: allowed 1e-15 <= rtol < 1")
        at = None
        if atol is not None:
            at = np.ascontiguousarray(np.asarray(atol, dtype=float).ravel())
            if at.shape != (info["dim"],) or not np.all(at > 0):
                raise ParameterError(f"invalid argument 'atol': allowed {info['dim']} positive values")
        if t_rec > t0:
            _, xt, _ = _core.integrate_dop853(p.model, d, x, float(t0), t_rec, rtol=rtol, atol=at,
                                              t_eval=np.array([t_rec]), max_steps=max_steps)
            x = np.ascontiguousarray(xt[-1])
        if t_eval is not None:
            te = np.ascontiguousarray(np.asarray(t_eval, dtype=float).ravel())
            if np.any(np.diff(te) < 0) or not np.all(np.isfinite(te)):
                raise ParameterError("invalid argument 't_eval': allowed finite, increasing times")
        elif samples_per_mesh is not None:
            _positive_int("samples_per_mesh", samples_per_mesh)
            h = info["mesh_period"] / samples_per_mesh
            n = int(np.floor((t_end - t_rec) / h * (1 + 1e-12)))
            te = t_rec + h * np.arange(1, n + 1)
            te = te[te < t_end - 1e-9 * h]  # t_end itself is always output, once
        else:
            te = None
        t, xs, stats = _core.integrate_dop853(p.model, d, x, t_rec, float(t_end), rtol=rtol, atol=at, t_eval=te,
                                              max_steps=max_steps)
    return Trajectory(
        t=t,
        x=xs,
        params=p,
        method=method,
        stats=stats,
        state_names=tuple(info["state_names"]),
        observable_names=tuple(info["observable_names"]),
    )


def _start_state(p: Any, x0: Any, dim: int) -> np.ndarray:
    if x0 is None:
        return static_equilibrium(p)
    x = np.ascontiguousarray(np.asarray(x0, dtype=float).ravel())
    if x.shape != (dim,):
        raise ParameterError(f"invalid argument 'x0': {x.size} values given, the model '{p.model}' has {dim} states")
    if not np.all(np.isfinite(x)):
        raise ParameterError("invalid argument 'x0': all values must be finite")
    return x


def _positive_int(name: str, v: Any) -> None:
    if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < 1:
        raise ParameterError(f"invalid argument '{name}' = {v!r}: allowed an integer >= 1")
