"""Rigid-body drift detection.

A gear train without a torsional ground stiffness has a free rigid-body mode:
if its mean speed differs from the nominal speed (an explicit start state off
the periodic rigid-body motion, unbalanced torques, a torque-speed law that
balances elsewhere), the angles grow linearly while the excitations (mesh
stiffness, transmission error, torque fluctuations) keep the nominal speed.
`simulate`, `steady_state` / `analyze` and `sweep` measure the mean speed of
the driving gear of every run, attach it to their results (`mean_speed_rpm`)
and warn once (`DriftWarning`) when it deviates from the nominal speed by more
than `TOLERANCE` (relative), with the measured drift and the options that fix it.
"""

from __future__ import annotations

import math
import sys
import warnings
from typing import Any

import numpy as np

#: Relative deviation of the mean speed from the nominal speed that warns.
TOLERANCE = 1e-3

#: The angle of the driving gear (relative to its nominal rotation) per model.
_ANGLE = {"gear8": "th1", "torsional2": "th_a"}


class GeardynWarning(UserWarning):
    """Base class of geardyn's warnings."""


class DriftWarning(GeardynWarning):
    """The mean speed of a run deviates from the nominal speed (rigid-body drift)."""


def operating_point(p: Any) -> float:
    """The mean speed (r/min of the driving gear) at which the drive and load
    laws of `p` balance: `speed_rpm` for balanced constant torques or a
    prescribed speed, the analytic balance point for torque-speed laws
    (docs/model.md, "Drives and loads"). NaN where no balance exists."""
    from .simulate import model_info

    return float(p.speed_rpm * model_info(p)["operating_speed_ratio"])


def mean_speed_ratio(p: Any, t: np.ndarray, states: np.ndarray, names: tuple[str, ...] | list[str]) -> float:
    """Mean speed of the driving gear over the record divided by the nominal
    speed, measured over the longest window of a whole number of excitation
    periods (so that the periodic rigid-body motion averages out exactly).
    NaN for the SDOF model or a record shorter than one excitation period."""
    name = _ANGLE.get(p.model)
    if name is None or name not in names or len(t) < 2:
        return math.nan
    th = states[:, list(names).index(name)]
    T = p.excitation_period
    n = math.floor((t[-1] - t[0]) / T * (1 + 1e-12))
    if n < 1:
        return math.nan
    t_b = t[0] + n * T
    th_b = th[-1] if t_b >= t[-1] else float(np.interp(t_b, t, th))
    return 1.0 + (th_b - th[0]) / (p.w1 * n * T)


def _message(p: Any, ratio: float, where: str) -> str:
    nominal = p.speed_rpm
    msg = (f"rigid-body drift in {where}: the driving gear turns at {ratio * nominal:.6g} r/min on average, "
           f"{(ratio - 1) * 100:+.3g} % off the nominal speed_rpm = {nominal:g} (tolerance {TOLERANCE * 100:g} %); "
           "the mesh and torque excitations keep the nominal speed, so the angles drift. ")
    op = operating_point(p)
    if math.isfinite(op) and abs(op / nominal - 1) > TOLERANCE:
        return msg + (f"The drive and load laws balance at {op:.6g} r/min: set speed_rpm={op:.8g}, "
                      "or balance the torques at the nominal speed (Tlm = Tdm rb2 / rb1).")
    return msg + ("Fixes: start from the default start state (on the periodic rigid-body motion) instead of an explicit "
                  "x0; a speed-regulated drive (drive='speed'); a torque-speed law (drive='linear' with drive_slope, "
                  "load='linear' with load_slope, or load='quadratic').")


def warn_if_drifting(p: Any, ratio: float, where: str, stacklevel: int = 3) -> None:
    """Warns once (`DriftWarning`) if the mean speed ratio is off by more than `TOLERANCE`."""
    if math.isfinite(ratio) and abs(ratio - 1.0) > TOLERANCE:
        warnings.warn(DriftWarning(_message(p, ratio, where)), stacklevel=stacklevel)


def _tag(obj: Any, p: Any, ratio: float) -> None:
    object.__setattr__(obj, "mean_speed_rpm", float(p.speed_rpm * ratio) if math.isfinite(ratio) else math.nan)


def checked_trajectory(tr: Any) -> Any:
    """Hook of `simulate`: measures the mean speed (`tr.mean_speed_rpm`), warns if it drifts."""
    ratio = mean_speed_ratio(tr.params, tr.t, tr.x, tr.state_names)
    _tag(tr, tr.params, ratio)
    warn_if_drifting(tr.params, ratio, "simulate", stacklevel=3)
    return tr


def checked_steady(st: Any) -> Any:
    """Hook of `steady_state` (and so `analyze`): mean speed over the sampled section
    periods (`st.mean_speed_rpm`), warns if it drifts."""
    ratio = mean_speed_ratio(st.params, st.t_section, st.poincare, st.state_names)
    _tag(st, st.params, ratio)
    warn_if_drifting(st.params, ratio, "the steady state (Poincare sections and spectra)", stacklevel=3)
    return st


def tagged_spectrum(spec: Any, st: Any) -> Any:
    """Hook of `SteadyState.spectrum`: the spectrum reports the mean speed of its record."""
    object.__setattr__(spec, "mean_speed_rpm", getattr(st, "mean_speed_rpm", math.nan))
    return spec


#: Attributes of the sweep variable `mean_speed_rpm`.
SWEEP_SPEED_ATTRS = {"units": "r/min", "long_name": "mean speed of the driving gear over the run"}


def point_mean_speed_rpm(p: Any, final_state: np.ndarray, final_time: float, state_names: Any) -> float:
    """Mean speed (r/min) of the driving gear of one sweep point `p` from its
    start (th = 0 at t = 0, the default start) to its final state at
    `final_time`. NaN for the SDOF model and for a point without a final state."""
    name = _ANGLE.get(p.model)
    if name is None or name not in list(state_names) or not (math.isfinite(final_time) and final_time > 0):
        return math.nan
    nominal = p.speed_rpm
    w1 = 2 * np.pi * nominal / 60.0
    th = float(final_state[list(state_names).index(name)])
    return float((1.0 + th / (w1 * final_time)) * nominal)


def checked_sweep(p: Any, spec: Any, ds: Any) -> Any:
    """Hook of `sweep`: one warning for the whole sweep, with the worst point, when
    the mean speeds of its points (`ds.mean_speed_rpm`, from `point_mean_speed_rpm`)
    drift."""
    if _ANGLE.get(p.model) is None or "mean_speed_rpm" not in ds:
        return ds
    nominal = p.speed_rpm
    if "speed_rpm" in spec.params and "speed_rpm" in ds.coords:
        nominal = ds["speed_rpm"]
    ratio = ds["mean_speed_rpm"] / nominal
    dev = np.abs(np.asarray(ratio, dtype=float) - 1.0)
    if np.any(np.isfinite(dev)) and np.nanmax(dev) > TOLERANCE:
        worst = float(np.asarray(ratio, dtype=float).ravel()[np.nanargmax(dev.ravel())])
        n_bad = int(np.sum(dev > TOLERANCE))
        warn_if_drifting(p, worst, f"the sweep ({n_bad} of {dev.size} points; the worst shown)", stacklevel=3)
    return ds


def one_line_warnings() -> None:
    """Prints geardyn's warnings as one line each (the CLI)."""
    previous = warnings.showwarning
    if getattr(previous, "_geardyn", False):
        return

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, GeardynWarning):
            print(f"geardyn: warning: {message}", file=file or sys.stderr)
        else:
            previous(message, category, filename, lineno, file, line)

    show._geardyn = True  # type: ignore[attr-defined]
    warnings.showwarning = show
