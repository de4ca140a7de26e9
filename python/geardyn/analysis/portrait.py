"""Dense stretches of a steady state for figures, and the phase-plane partner of a channel.

The series an analysis samples for its spectrum (`series_per_mesh` samples per
mesh period) is too coarse to draw: a phase portrait of it is a jagged polygon.
`dense_stretch` re-integrates a short stretch from the steady state's final
state (`SteadyState.final_state` at `final_time`, DOP853 dense output) with
`POINTS_PER_PERIOD` samples per period of the fastest line worth drawing (the
shortest excitation period, the highest listed spectral peak, or the frequency
below which 99 % of the power of the channel's derivative lies in a densely
sampled pilot period, `pilot`), at most `MAX_POINTS` samples. The pilot also
measures the share of the channel's power above the Nyquist frequency of the
analysis' sampled series: lines there fold into its spectrum (aliasing).

The partner of a channel in a phase portrait or Poincare map is its velocity
(`analysis.velocity_of`: delta -> delta_dot, y1 -> dy1, a train's delta[0] ->
delta_dot[0], gear1.th -> gear1.dth) when the model has that channel. A channel
without one (a train's mesh_force[j], stiffness[j] or ste[j], or a velocity
itself) is drawn against its time derivative along the flow,
d/dt q(t, x) = d/ds q(t + s, x + s f(t, x)) at s = 0, taken by the one-sided
difference (-5 g(h) + 8 g(2h) - 3 g(3h)) / (2h) of g(s) = q(t + s, x + s f(t, x))
(exact to O(h^2), h = 1e-6 of the shortest excitation period). It is one-sided
so that a section time on a stiffness switch (the Poincare sections lie on whole
mesh periods) takes the derivative just after the switch, as the motion does;
the rate of a mesh force is then its right-hand limit, the jumps of a
rectangular stiffness wave excluded.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .analyze import velocity_of
from ..errors import ParameterError
from ..model import compiled, facts, model_info

#: Samples per period of the fastest line drawn.
POINTS_PER_PERIOD = 64
#: Most samples of one dense stretch.
MAX_POINTS = 120_000
#: Relative tolerance of the re-integration (the analyses' default).
RTOL = 1e-9
#: The step of the flow derivative, as a fraction of the shortest excitation period.
RATE_STEP = 1e-6


def channels(p: Any) -> list[str]:
    """Every channel of the model of `p`: its states, then its observables."""
    info = model_info(p)
    return list(info["state_names"]) + list(info["observable_names"])


def partner(p: Any, coord: str) -> str | None:
    """The velocity channel paired with `coord` in phase portraits and Poincare maps,
    or None when the model has none (the partner is then the time derivative of `coord`)."""
    v = velocity_of(p, coord)
    return v if v != coord and v in channels(p) else None


def values(p: Any, t: np.ndarray, x: np.ndarray, name: str) -> np.ndarray:
    """The channel `name` (a state or an observable) at the rows of the states `x` at times `t`."""
    info = model_info(p)
    states = list(info["state_names"])
    if name in states:
        return np.asarray(x)[:, states.index(name)].copy()
    observables = list(info["observable_names"])
    if name not in observables:
        raise ParameterError(f"invalid coordinate '{name}': allowed a state or an observable, one of {', '.join(channels(p))}")
    obs = compiled(p).observe(np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(x, dtype=float))
    return obs[:, observables.index(name)]


def rate(p: Any, t: np.ndarray, x: np.ndarray, name: str) -> np.ndarray:
    """The time derivative of channel `name` along the flow at the rows of `x` (times `t`),
    by the one-sided difference of the module documentation."""
    t = np.ascontiguousarray(t, dtype=float)
    x = np.ascontiguousarray(x, dtype=float)
    if len(t) == 0:
        return np.zeros(0)
    m = compiled(p)
    f = np.array([m.rhs(float(ti), xi) for ti, xi in zip(t, x)])
    h = RATE_STEP * _shortest_period(p)
    g = [values(p, t + k * h, x + (k * h) * f, name) for k in (1, 2, 3)]
    return (-5.0 * g[0] + 8.0 * g[1] - 3.0 * g[2]) / (2.0 * h)


def _shortest_period(p: Any) -> float:
    """The shortest excitation period (s), or for a system without excitations (a train of
    rotors and shafts alone) its revolution period."""
    fa = facts(p)
    return min(fa.excitation_periods) if fa.excitation_periods else fa.revolution_period


def fastest_frequency(p: Any, peaks=(), content: float | None = None) -> float:
    """The fastest line worth resolving: the shortest excitation period's frequency, the
    highest of the listed spectral `peaks` (Peak objects), or `content` (the frequency
    that `pilot` finds), whichever is highest."""
    f = 1.0 / _shortest_period(p)
    return max([f] + [float(pk.frequency) for pk in peaks if pk.frequency > 0] + ([content] if content else []))


@dataclass(frozen=True)
class Pilot:
    """What one densely sampled section period says about a channel: `content`, the
    frequency below which `CONTENT_SHARE` of the power of its time derivative lies (what a
    smooth drawing must resolve), and `aliased`, the share of its own power above the
    Nyquist frequency `nyquist` of the analysis' sampled series (which folds into the spectrum)."""

    content: float
    aliased: float
    nyquist: float


#: Oversampling of the pilot against the analysis' sampled series.
PILOT_OVERSAMPLING = 8
#: The share of the power of the derivative below `Pilot.content`.
CONTENT_SHARE = 0.99


def pilot(st: Any, coord: str, rtol: float = RTOL) -> Pilot:
    """Re-integrates one section period from `st`'s final state at `PILOT_OVERSAMPLING` times
    the sampled series' rate (at least 256, at most 65536 samples) and measures `Pilot`."""
    p = st.params
    dt_series = float(st.t_series[1] - st.t_series[0])
    T = float(st.period)
    n = int(min(2 ** 16, max(256, round(T * PILOT_OVERSAMPLING / dt_series))))
    t_eval = float(st.final_time) + np.arange(n) * (T / n)
    t, x, _ = compiled(p).integrate_dop853(np.ascontiguousarray(st.final_state, dtype=float), float(st.final_time),
                                           float(t_eval[-1]), rtol=rtol, t_eval=t_eval, max_outputs=n + 8)
    y = values(p, np.asarray(t), np.asarray(x), coord)
    power = np.abs(np.fft.rfft((y - y.mean()) * np.hanning(len(y)))) ** 2
    f = np.fft.rfftfreq(len(y), T / n)
    nyquist = 0.5 / dt_series
    total = float(power.sum())
    if not total > 0:
        return Pilot(0.0, 0.0, nyquist)
    w = np.cumsum(power * f ** 2)
    content = float(f[min(int(np.searchsorted(w / w[-1], CONTENT_SHARE)), len(f) - 1)])
    return Pilot(content, float(power[f > nyquist].sum() / total), nyquist)


@dataclass(frozen=True)
class DenseStretch:
    """A densely sampled stretch of the steady state: the times, the channel `coord`
    and its partner (`partner_name`, or its time derivative when that is None)."""

    t: np.ndarray
    coord: str
    x: np.ndarray
    partner_name: str | None
    v: np.ndarray

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])


def dense_stretch(st: Any, coord: str, duration: float, *, peaks=(), content: float | None = None,
                  rtol: float = RTOL, max_points: int = MAX_POINTS) -> DenseStretch:
    """Re-integrates `duration` (time units) from the steady state `st`'s final state with
    `POINTS_PER_PERIOD` samples per period of `fastest_frequency(p, peaks, content)` (fewer,
    down to the whole `duration` in `max_points` samples, when that would need more), and
    returns `coord` with its partner there."""
    p = st.params
    if not (duration > 0 and np.isfinite(duration)):
        raise ParameterError(f"invalid argument 'duration' = {duration!r}: allowed a finite time > 0")
    dt = 1.0 / (POINTS_PER_PERIOD * fastest_frequency(p, peaks, content))
    n = int(min(max_points, max(np.ceil(duration / dt), 2))) + 1
    t0 = float(st.final_time)
    t_eval = t0 + np.linspace(0.0, duration, n)
    t, x, _ = compiled(p).integrate_dop853(np.ascontiguousarray(st.final_state, dtype=float), t0, float(t_eval[-1]),
                                           rtol=rtol, t_eval=t_eval, max_outputs=n + 8)
    t = np.asarray(t)
    x = np.asarray(x)
    v_name = partner(p, coord)
    v = values(p, t, x, v_name) if v_name is not None else rate(p, t, x, coord)
    return DenseStretch(t, coord, values(p, t, x, coord), v_name, v)


def section_pair(st: Any, coord: str) -> tuple[np.ndarray, np.ndarray]:
    """The Poincare points of `coord` and of its partner (velocity, or time derivative) at the
    steady state's section states; an error saying why if there are none."""
    p = st.params
    pc = np.asarray(st.section(coord), dtype=float)
    v_name = partner(p, coord)
    pv = np.asarray(st.section(v_name), dtype=float) if v_name is not None else rate(p, st.t_section, st.poincare, coord)
    keep = np.isfinite(pc) & np.isfinite(pv)
    if not keep.any():
        why = (f"the steady state holds {len(st.t_section)} section states" if len(st.t_section) == 0 or len(pc) == 0
               else f"all {len(pc)} section values of '{coord}' or its partner are not finite")
        raise ParameterError(f"no Poincare points of '{coord}': {why}; allowed a steady state sampled over "
                             "at least one section period (samples >= 2) with finite states")
    return pc[keep], pv[keep]


__all__ = ["POINTS_PER_PERIOD", "MAX_POINTS", "channels", "partner", "values", "rate", "fastest_frequency",
           "Pilot", "pilot", "DenseStretch", "dense_stretch", "section_pair"]
