"""Rigid-body drift detection.

A gear train without a torsional ground stiffness has a free rigid-body mode:
if its mean speed differs from the nominal speed (an explicit start state off
the periodic rigid-body motion, unbalanced torques, a torque-speed law that
balances elsewhere), the angles grow linearly while the excitations (mesh
stiffness, transmission error, torque fluctuations) keep the nominal speed.
`simulate`, `steady_state` / `analyze` and `sweep` measure the mean speed of
the model's reference rotation (its facts' `drive_angle`: the driving gear,
or the reference body of a gear train) in every run, attach it to their results (`mean_speed_rpm`)
and warn once (`DriftWarning`) when it deviates from the nominal speed by more
than `TOLERANCE` (relative), with the measured drift and the options that fix it.

Torque-speed laws are checked before anything is integrated: their torques
`Tdm`, `Tlm` are defined at `speed_rpm`, so where `operating_point(p)` is off
`speed_rpm` the run would drift. `analyze` and `sweep` refuse
such parameters (`ParameterError`), `simulate` and `steady_state` warn; all name the load torque
that balances the laws at `speed_rpm` in closed form (`Tlm = Tdm rb2 / rb1`).
"""

from __future__ import annotations

import math
import sys
import warnings
from typing import Any

import numpy as np

from .._rules import dim_name
from ..errors import DriftWarning, GeardynWarning, ParameterError
from ..model import facts, model_info
from .spectrum import with_train_bases
from ..system.system import System

#: Relative deviation of the mean speed from the nominal speed that warns.
TOLERANCE = 1e-3


def _angle(p: Any) -> str | None:
    """The angle of the reference rotation (the driving gear, a train's reference body) relative
    to its nominal rotation, from the model's facts; None for a model without one."""
    return facts(p).drive_angle


def _nominal_w(p: Any) -> float:
    """Nominal angular speed (rad/s) of the reference rotation: `speed_rpm` in rad/s."""
    return 2.0 * math.pi * p.speed_rpm / 60.0


def _rotating(p: Any) -> str:
    """What turns, in words: "the driving gear", or a train's reference body by name."""
    name = _angle(p) or ""
    return f"the reference body '{name.rsplit('.', 1)[0]}'" if "." in name else "the driving gear"


def _fit_frequencies(p: Any) -> list[float]:
    """Angular frequencies (rad/s) of the periodic rigid-body motion: the nominal rotation and
    every excitation of the model's facts (mesh, revolutions, torques), distinct, ascending."""
    ws = sorted([_nominal_w(p)] + [2.0 * math.pi / T for T in facts(p).excitation_periods if T > 0])
    out: list[float] = []
    for w in ws:
        if not out or w > out[-1] * (1 + 1e-9):
            out.append(w)
    return out


def operating_point(p: Any) -> float:
    """The mean speed (r/min of the driving gear) at which the drive and load
    laws of `p` balance: `speed_rpm` for balanced constant torques or a
    prescribed speed, the analytic balance point for torque-speed laws
    (docs/model.md, "Drives and loads"). NaN where no balance exists."""
    return float(p.speed_rpm * model_info(p)["operating_speed_ratio"])


def mean_speed_ratio(p: Any, t: np.ndarray, states: np.ndarray, names: tuple[str, ...] | list[str]) -> float:
    """Mean speed of the driving gear over the record divided by the nominal
    speed, measured over the longest window of a whole number of excitation
    periods (so that the periodic rigid-body motion averages out exactly).

    A record shorter than one excitation period (the common period of both
    gears, z2 / gcd(z1, z2) revolutions of gear 1) but at least one revolution
    of the slower gear is measured by a least-squares fit of
    `th = a + b t + (sin, cos) at w1, w2 and the mesh frequency` (`_fitted_speed`):
    the periodic rigid-body motion is a sum of those harmonics, so `b` is its
    drift alone. NaN for the SDOF model and for a record too short to check
    (under one revolution of the slower gear, or fewer than 16 samples)."""
    name = _angle(p)
    if name is None or name not in names or len(t) < 2:
        return math.nan
    T = p.excitation_period
    n = math.floor((t[-1] - t[0]) / T * (1 + 1e-12))
    if n < 1 and len(t) < 16:
        return math.nan  # too few samples for the fit (`_fitted_speed`'s own minimum)
    th = states[:, list(names).index(name)]
    if n < 1:
        return _fitted_speed(p, np.asarray(t, dtype=float), np.asarray(th, dtype=float))
    t_b = t[0] + n * T
    th_b = th[-1] if t_b >= t[-1] else float(np.interp(t_b, t, th))
    return 1.0 + (th_b - th[0]) / (_nominal_w(p) * n * T)


def _fitted_speed(p: Any, t: np.ndarray, th: np.ndarray) -> float:
    """`1 + b / w` (w the nominal speed) from the least-squares fit
    `th = a + b t + sum_k (c_k sin w_k t + d_k cos w_k t)` over the model's forcing
    frequencies (`_fit_frequencies`: for the gear pair w1, w2 = w1 z1 / z2 and the mesh
    frequency z1 w1; for a train its reference speed, every mesh frequency, eccentric body
    and fluctuating torque; docs/model.md, "Operating point"). NaN under one period of the
    slowest of them (for the pair: one revolution of the slower gear)."""
    ws = _fit_frequencies(p)
    span = t[-1] - t[0]
    if len(t) < 16 or span * ws[0] < 2 * np.pi * (1 - 1e-9):
        return math.nan
    coef = _least_squares(t - t[0], th, np.asarray(ws, dtype=float))
    return float(1.0 + coef[1] / _nominal_w(p))


def _grid_step(tc: np.ndarray) -> float:
    """The step of a uniform grid that all samples but the last lie on (to 1e-12 of the
    record's span; the last, a record's t_end, may fall anywhere after the one before); 0.0
    where the samples are not such a grid."""
    m = len(tc) - 1
    if m < 2:
        return 0.0
    dt = (tc[m - 1] - tc[0]) / (m - 1)
    tol = 1e-12 * max(tc[-1] - tc[0], 1e-300)
    on_grid = bool(np.max(np.abs(tc[:m] - (tc[0] + dt * np.arange(m)))) <= tol)
    return float(dt) if dt > 0 and on_grid else 0.0


#: Rows of one block of `_least_squares` (its memory: FIT_BLOCK x (2 + 2 len(ws)) floats).
FIT_BLOCK = 1 << 12


def _least_squares(tc: np.ndarray, th: np.ndarray, ws: np.ndarray) -> np.ndarray:
    """The least-squares coefficients of `th ~ a + b tc + sum_k (c_k sin ws_k tc + d_k cos
    ws_k tc)`, from the normal equations accumulated block by block (`FIT_BLOCK` rows: a long
    record's design matrix is never held whole) and solved with the columns scaled to unit
    norm (as a QR solve of the scaled matrix would take them; the columns are nearly
    orthogonal, so squaring their condition costs no digit that the drift check uses)."""
    k = 2 + 2 * len(ws)
    gram, rhs = np.zeros((k, k)), np.zeros(k)
    rows = min(FIT_BLOCK, len(tc))
    block = np.empty((rows, k))
    # uniform samples (samples_per_mesh; the last one, t_end, may fall between two of the grid's
    # times): each block's harmonics are its first sample's exp(i w t_lo) times one table
    # exp(i w dt j) (both evaluated directly: no recurrence, no error growth), instead of a sine
    # and a cosine per sample and frequency
    n = len(tc)
    dt = _grid_step(tc)
    uniform = dt > 0
    table = np.exp(1j * np.multiply.outer(dt * np.arange(rows), ws)) if uniform else None
    for lo in range(0, n, FIT_BLOCK):
        t = tc[lo:lo + FIT_BLOCK]
        a = block[:len(t)]
        a[:, 0] = 1.0
        a[:, 1] = t
        if uniform:
            z = table[:len(t)] * np.exp(1j * ws * (tc[0] + dt * lo))
            a[:, 2::2] = z.imag
            a[:, 3::2] = z.real
            if lo + len(t) == n:  # the last sample at its own time
                a[-1, 2::2] = np.sin(ws * tc[-1])
                a[-1, 3::2] = np.cos(ws * tc[-1])
        else:
            phase = np.multiply.outer(t, ws)
            np.sin(phase, out=a[:, 2::2])
            np.cos(phase, out=a[:, 3::2])
        gram += a.T @ a
        rhs += a.T @ th[lo:lo + FIT_BLOCK]
    scale = np.sqrt(np.diag(gram))
    scale[scale == 0.0] = 1.0
    y, *_ = np.linalg.lstsq(gram / np.multiply.outer(scale, scale), rhs / scale, rcond=None)
    return y / scale


def _mean_torque(p: Any, side: str) -> float:
    """The mean torque (N m) of a law at `speed_rpm`: `Tdm` / `Tlm`, or the time average
    of the side's measured history where it has one (`series_mean`)."""
    mean = p.series_mean(side) if hasattr(p, "series_mean") else None
    return float(mean) if mean is not None else float(p.Tdm if side == "drive" else p.Tlm)


def balancing_load_torque(p: Any) -> float:
    """The mean load torque (N m) that balances the drive and load laws of `p` at
    `speed_rpm`: every law's torque at the nominal speed is its mean torque (`Tdm` for
    the driver, `Tlm` for the load, or the mean of a measured history in their place), so
    the balance `T_d rb2 / rb1 = T_l` there is `Tlm = T_d,mean rb2 / rb1`."""
    return float(_mean_torque(p, "drive") * p.rb2 / p.rb1)


def _balancing_advice(p: Any) -> str:
    """How to balance the laws at `speed_rpm`: the mean torques that may be changed (a side
    with a measured history has Tdm / Tlm = 0 and is balanced by its scale instead)."""
    td, tl = _mean_torque(p, "drive"), _mean_torque(p, "load")
    need_tl, need_td = td * p.rb2 / p.rb1, tl * p.rb1 / p.rb2
    drive_series = bool(getattr(p, "drive_series", ""))
    load_series = bool(getattr(p, "load_series", ""))
    options = []
    if load_series:
        if tl != 0:
            options.append(f"load_scale={p.load_scale * need_tl / tl:.10g} (the load history's mean "
                           f"{tl:.6g} N m scaled to T_d,mean rb2 / rb1 = {need_tl:.6g} N m)")
    else:
        options.append(f"Tlm={need_tl:.10g} (= T_d,mean rb2 / rb1)")
    if drive_series:
        if td != 0:
            options.append(f"drive_scale={p.drive_scale * need_td / td:.10g} (the drive history's mean "
                           f"{td:.6g} N m scaled to T_l,mean rb1 / rb2 = {need_td:.6g} N m)")
    else:
        options.append(f"Tdm={need_td:.10g} (= T_l,mean rb1 / rb2)")
    return " or ".join(options)


def off_operating_point(p: Any) -> str | None:
    """Why the torque-speed laws of `p` would make a run drift (one sentence), or None:
    the laws balance (`operating_point(p)`) more than `TOLERANCE` off `speed_rpm`,
    while the excitations that follow the rotation keep `speed_rpm`. Checked
    before any integration; the advice (`balancing_load_torque`) converges in one
    step because the laws' torques are defined at `speed_rpm`."""
    if _angle(p) is None or getattr(p, "drive", "torque") == "speed":
        return None
    if getattr(p, "drive", "torque") == "torque" and getattr(p, "load", "torque") == "torque":
        return None  # no speed of its own: balanced torques are required by the model
    nominal = p.speed_rpm
    try:
        op = operating_point(p)
    except ValueError:
        return None  # invalid laws: the model's own error names them
    if not math.isfinite(op) or abs(op / nominal - 1) <= TOLERANCE:
        return None
    return (f"the drive and load laws (drive={p.drive!r}, load={p.load!r}) balance at {op:.6g} r/min, "
            f"{(op / nominal - 1) * 100:+.3g} % off speed_rpm = {nominal:g} (tolerance {TOLERANCE * 100:g} %), while the mesh and "
            "torque excitations turn at speed_rpm, so the angles would drift. The laws' mean torques are defined at "
            f"speed_rpm, so balance them there: set {_balancing_advice(p)}")


def refuse_off_operating_point(p: Any, where: str) -> None:
    """Raises `ParameterError` (before any integration) where `off_operating_point` objects."""
    msg = off_operating_point(p)
    if msg is not None:
        raise ParameterError(f"{where} refused (rigid-body drift): {msg}")


def _message(p: Any, ratio: float, where: str) -> str:
    nominal = p.speed_rpm
    msg = (f"rigid-body drift in {where}: {_rotating(p)} turns at {ratio * nominal:.6g} r/min on average, "
           f"{(ratio - 1) * 100:+.3g} % off the nominal {_speed_name(p)} = {nominal:g} (tolerance {TOLERANCE * 100:g} %); "
           "the mesh and torque excitations keep the nominal speed, so the angles drift. ")
    off = off_operating_point(p)
    if off is not None:
        return msg + "The cause: " + off
    if getattr(p, "drive", None) is None:  # no torque-speed laws: a train's constant mean torques
        return msg + ("Fixes: start from the default start state (on the periodic rigid-body motion) instead of an "
                      "explicit x0; mean torques that balance through the meshes (geardyn.static_equilibrium names "
                      "the torque that balances them).")
    return msg + ("Fixes: start from the default start state (on the periodic rigid-body motion) instead of an explicit "
                  "x0; a speed-regulated drive (drive='speed'); a torque-speed law (drive='linear' with drive_slope, "
                  "load='linear' with load_slope, or load='quadratic').")


def _speed_name(p: Any) -> str:
    """The name of the nominal speed: speed_rpm, or a train's speed.rpm."""
    return SPEED_KEYS[1] if isinstance(p, System) else SPEED_KEYS[0]


def warn_if_drifting(p: Any, ratio: float, where: str, stacklevel: int = 3) -> None:
    """Warns once (`DriftWarning`) if the mean speed ratio is off by more than `TOLERANCE`."""
    if math.isfinite(ratio) and abs(ratio - 1.0) > TOLERANCE:
        warnings.warn(DriftWarning(_message(p, ratio, where)), stacklevel=stacklevel)


def _tag(obj: Any, p: Any, ratio: float) -> None:
    object.__setattr__(obj, "mean_speed_rpm", float(p.speed_rpm * ratio) if math.isfinite(ratio) else math.nan)


def checked_trajectory(tr: Any) -> Any:
    """Hook of `simulate`: measures the mean speed (`tr.mean_speed_rpm`), warns if it
    drifts; with torque-speed laws off their operating point the warning is
    `off_operating_point`'s (the laws' balance and the load torque that fixes it)."""
    ratio = mean_speed_ratio(tr.params, tr.t, tr.x, tr.state_names)
    _tag(tr, tr.params, ratio)
    off = off_operating_point(tr.params)
    if off is not None:
        warnings.warn(DriftWarning(f"rigid-body drift in simulate: {off}"), stacklevel=3)
    else:
        warn_if_drifting(tr.params, ratio, "simulate", stacklevel=3)
    return tr


def checked_steady(st: Any) -> Any:
    """Hook of `steady_state` (and so `analyze`): mean speed over the sampled section
    periods (`st.mean_speed_rpm`), warns if it drifts."""
    ratio = mean_speed_ratio(st.params, st.t_section, st.poincare, st.state_names)
    _tag(st, st.params, ratio)
    off = off_operating_point(st.params)
    if off is not None:
        warnings.warn(DriftWarning(f"rigid-body drift in steady_state (Poincare sections and spectra): {off}"), stacklevel=3)
    else:
        warn_if_drifting(st.params, ratio, "the steady state (Poincare sections and spectra)", stacklevel=3)
    return st


def tagged_spectrum(spec: Any, st: Any) -> Any:
    """Hook of `SteadyState.spectrum`: the spectrum reports the mean speed of its record
    (and a gear train's is labelled by all its meshes and bodies, `spectrum.with_train_bases`)."""

    object.__setattr__(spec, "mean_speed_rpm", getattr(st, "mean_speed_rpm", math.nan))
    return with_train_bases(spec, st.params)


#: The names of the nominal speed: a parameter set's field, a train's key path.
SPEED_KEYS = ("speed_rpm", "speed.rpm")

#: Attributes of the sweep variable `mean_speed_rpm`.
SWEEP_SPEED_ATTRS = {"units": "r/min", "long_name": "mean speed of the driving gear over the run"}


def point_mean_speed_rpm(p: Any, final_state: np.ndarray, final_time: float, state_names: Any) -> float:
    """Mean speed (r/min) of the driving gear of one sweep point `p` from its
    start (th = 0 at t = 0, the default start) to its final state at
    `final_time`. NaN for the SDOF model and for a point without a final state."""
    name = _angle(p)
    if name is None or name not in list(state_names) or not (math.isfinite(final_time) and final_time > 0):
        return math.nan
    nominal = p.speed_rpm
    th = float(final_state[list(state_names).index(name)])
    return float((1.0 + th / (_nominal_w(p) * final_time)) * nominal)


def checked_sweep(p: Any, spec: Any, ds: Any) -> Any:
    """Hook of `sweep`: one warning for the whole sweep, with the worst point, when
    the mean speeds of its points (`ds.mean_speed_rpm`, from `point_mean_speed_rpm`)
    drift."""
    if _angle(p) is None or "mean_speed_rpm" not in ds:
        return ds
    nominal = p.speed_rpm

    for key in SPEED_KEYS:  # a swept speed: each point against its own nominal speed (`speed.rpm` as `speed_rpm`)
        if key in spec.params and dim_name(key) in ds.coords:
            nominal = ds[dim_name(key)]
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
