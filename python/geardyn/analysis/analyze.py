"""Steady-state analysis: Poincare maps, spectra, Lyapunov exponents, the 0-1
test and the motion classification of one operating point."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Sequence

import numpy as np

from . import drift
from .. import _rules as R
from . import timescales
from .._html import block, number, table
from .chaos01 import zero_one_test
from .classify import (NOISE_PER_RTOL, Classification, classify, lyapunov_interval, lyapunov_significance,
                       noise_floor, state_section)
from ..errors import ParameterError
from ..model import DIMENSIONLESS, check_params, compiled, facts, joint_unit, model_info
from ..params import GearParams, SdofParams
from ..progress import check_enabled, timed
from .simulate import (
    DEFAULT_MAX_OUTPUT_BYTES,
    OUTPUT_BYTES,
    RTOL,
    STEPS_PER_MESH,
    TIME,
    TRANSIENT,
    _min_steps_check,
    _start_state,
    check_method,
    check_output_size,
)
from .spectrum import Spectrum, amplitude_spectrum

SECTIONS = ("excitation", "mesh")

#: Step limit of the core's analysis runs (each transient or sampled stretch).
CORE_MAX_STEPS = 10_000_000
SAMPLES = R.integer(2, 10_000_000)
SERIES_PER_MESH = R.integer(1, 10_000)
PERIODS = R.integer(10, 10_000_000)
WINDOWS = ("rect", "hann")

#: The progress stage of each Lyapunov method, and the trajectories it integrates.
_LYAPUNOV_STAGE = {"tangent": "lyapunov (tangent)", "two_trajectory": "lyapunov (two-trajectory)"}
_LYAPUNOV_RUNS = {"tangent": 1, "two_trajectory": 2}


def _coords(coords: Any) -> tuple:
    """A channel list: one name or a sequence of names."""
    if isinstance(coords, str):
        return (coords,)
    try:
        out = tuple(coords)
    except TypeError:
        raise ParameterError(f"invalid argument 'coords' = {R.show(coords)}: allowed a list of channel names") from None
    if not out or not all(isinstance(c, str) for c in out):
        raise ParameterError(f"invalid argument 'coords' = {R.show(coords)}: allowed a non-empty list of channel names")
    return out


def _channels(p, coords: Sequence[str]) -> tuple[list[int], list[str]]:
    info = model_info(p)
    names = list(info["state_names"]) + list(info["observable_names"])
    idx = []
    for c in coords:
        if c not in names:
            hint = R.closest(c, names)
            shown = c if isinstance(c, str) and len(c) <= R.SHOW_LIMIT else R.show(c)
            raise ParameterError(
                f"invalid coordinate '{shown}'" + (f" (did you mean '{hint}'?)" if hint else "") + f": allowed {', '.join(names)}"
            )
        idx.append(names.index(c))
    return idx, names


def default_coord(p) -> str:
    """The response the paper plots (the model's default coordinate): y1 for the
    8-DOF model, delta for the 2-DOF, x for the SDOF; for a gear train the y
    displacement of its first lateral body, else the first mesh's delta[0]."""
    return facts(p).default_coordinate


def velocity_of(p, coord: str) -> str:
    """The velocity paired with a coordinate in phase portraits, by the naming of the
    channels: `delta` -> `delta_dot`, a gear train's per-mesh `delta[0]` -> `delta_dot[0]`
    and its body DOF `gear1.th` -> `gear1.dth`, any other state `y1` -> `dy1`."""
    m = _PER_MESH.match(coord)
    if m:
        return f"{m.group(1)}_dot[{m.group(2)}]"
    if "." in coord:
        body, dof = coord.rsplit(".", 1)
        return f"{body}.d{dof}"
    if coord in ("delta",):
        return "delta_dot"
    return "d" + coord


#: A time discontinuity this close to a section time (in mesh periods) counts as on it.
BREAK_WINDOW = 1e-9
#: An observable that changes by more than this fraction of its size across BREAK_WINDOW jumps there
#: (a smooth one changes by about 2 pi BREAK_WINDOW of its amplitude).
JUMP_FRACTION = 1e-6


def section_times_off_breaks(p, t_section: np.ndarray) -> np.ndarray:
    """The times at which observables are evaluated at the section states: the section times,
    except where one of the model's known time discontinuities (`Model.time_breaks`) lies
    within BREAK_WINDOW mesh periods of it, there just after that discontinuity (by the same
    window). The state is continuous there; only the time-dependent excitation (stiffness,
    transmission error) is read at the shifted time, a change of 2 pi BREAK_WINDOW of the
    transmission error's amplitude at most."""
    t = np.array(t_section, dtype=float)
    if not len(t):
        return t
    w = BREAK_WINDOW * float(model_info(p)["mesh_period"])
    breaks = compiled(p).time_breaks(float(t[0]) - 2 * w, float(t[-1]) + 2 * w, max_count=10_000_000)
    if not len(breaks):
        return t
    j = np.searchsorted(breaks, t)
    after, before = breaks[np.minimum(j, len(breaks) - 1)], breaks[np.maximum(j - 1, 0)]
    near = np.where(np.abs(after - t) < np.abs(before - t), after, before)
    on = np.abs(near - t) <= w
    t[on] = near[on] + w
    return t


def observe_at_section(p, t_section: np.ndarray, states: np.ndarray) -> np.ndarray:
    """The model's observables at section states, each on a consistent side of any time
    discontinuity at its section time: where one of the model's known discontinuities lies on
    a section time (`section_times_off_breaks`) and an observable jumps there (it changes by more
    than JUMP_FRACTION of its size between the section time and just after the discontinuity),
    its value just after; every other value at the section time itself, exactly."""
    t = np.ascontiguousarray(t_section, dtype=float)
    x = np.ascontiguousarray(states, dtype=float)
    raw = compiled(p).observe(t, x)
    t2 = section_times_off_breaks(p, t)
    moved = t2 != t
    if not moved.any():
        return raw
    after = compiled(p).observe(np.ascontiguousarray(t2[moved]), np.ascontiguousarray(x[moved]))
    size = np.maximum(np.max(np.abs(raw), axis=0), np.max(np.abs(after), axis=0))
    jumps = np.abs(after - raw[moved]) > JUMP_FRACTION * size
    out = raw.copy()
    sub = out[moved]
    sub[jumps] = after[jumps]
    out[moved] = sub
    return out


def state_points(p, st: "SteadyState") -> tuple[np.ndarray, np.ndarray]:
    """The whole state's section points of a steady state in the model's state scales, the
    neutral rigid-body motion removed, and the attractor size per state (`classify.state_section`)."""
    info = model_info(p)
    proj = compiled(p).neutral_projection()
    return state_section(st.poincare, info["state_scale"], proj, st.state_range)


#: A per-mesh channel of a gear train: NAME[j], or NAME[planetary[s].sun_planet[n]] of a stage's mesh.
_PER_MESH = re.compile(r"^(\w+)\[(\d+|planetary\[\d+\]\.\w+\[\d+\])\]$")


@dataclass(frozen=True)
class SteadyState:
    """A sampled steady state of one operating point.

    `poincare` holds the full states at the section times `t_section`;
    `series` the channels `coords` at `t_series` (uniform, an integer number of
    section periods, no end point); `stats` the step and contact-event counts
    of the sampled part.
    """

    params: Any
    coords: tuple[str, ...]
    period: float
    t_section: np.ndarray
    poincare: np.ndarray
    t_series: np.ndarray
    series: np.ndarray
    stats: dict
    final_state: np.ndarray
    final_time: float
    state_names: tuple[str, ...]
    state_range: np.ndarray | None = None  # range of each state over the sampled run, rigid-body motion removed

    def section(self, coord: str) -> np.ndarray:
        """Poincare points of one coordinate: a state, or an observable of the model
        (e.g. `delta`) evaluated at the section states. An observable that jumps at the
        model's known time discontinuities (a mesh force under a rectangular stiffness) is
        evaluated just after a jump that falls on a section time (`section_times_off_breaks`),
        so that every point is taken on the same side."""
        if coord in self.state_names:
            return self.poincare[:, self.state_names.index(coord)]
        observables = list(model_info(self.params)["observable_names"])
        if coord in observables:
            return observe_at_section(self.params, self.t_section, self.poincare)[:, observables.index(coord)]
        raise ParameterError(f"invalid coordinate '{coord}' for a Poincare map: allowed a state or an observable, one of "
                             f"{', '.join(list(self.state_names) + observables)}")

    def __getitem__(self, coord: str) -> np.ndarray:
        """The sampled series of a channel."""
        if coord not in self.coords:
            raise ParameterError(f"'{coord}' was not sampled: sampled channels are {', '.join(self.coords)}")
        return self.series[:, self.coords.index(coord)]

    def spectrum(self, coord: str, window: str | None = None) -> Spectrum:
        dt = self.t_series[1] - self.t_series[0]
        f = facts(self.params)
        return drift.tagged_spectrum(amplitude_spectrum(self[coord], dt, window=window, f_r=f.rotation_frequency,
                                                        f_m=f.mesh_frequency, units=f.frequency_unit,
                                                        f_r2=f.driven_frequency), self)


def steady_state(
    p: GearParams | SdofParams,
    *,
    transient_revolutions: float | None = None,
    samples: int = 100,
    coords: Sequence[str] | None = None,
    section: str = "excitation",
    series_per_mesh: int = 32,
    method: str = "dop853",
    rtol: float = 1e-9,
    steps_per_mesh: int = 200,
    x0=None,
    t0: float = 0.0,
    max_output_bytes: float = DEFAULT_MAX_OUTPUT_BYTES,
    progress: bool | None = None,
) -> SteadyState:
    """Integrates a transient of `transient_revolutions` revolutions of the reference body
    (default None: from the system's time scales, `geardyn.analysis.timescales.transient`; 200
    revolutions of gear 1 for the seed's models; a given one lengthened to whole section periods,
    `timescales.whole_periods`, counted from `t0`), then samples `samples` section periods
    (the excitation period, a train's default section `timescales.section`, or with
    section="mesh" the mesh period): the Poincare points (full states, landed on
    exactly) and a uniform series of `coords` with `series_per_mesh` samples per
    mesh period (for spectra). Every argument is checked first; outputs over
    `max_output_bytes` (default 2 GiB) are refused (`OutputTooLarge`). Torque-speed
    laws that balance off `speed_rpm` warn (`DriftWarning`; `analyze` and `sweep` refuse them).

    progress : a progress bar over the integrated time (transient, sampling) on stderr: None
        (default) in a terminal or a Jupyter notebook only, True or False to decide."""
    check_params(p)
    method = check_method(method, analysis=True)
    section = R.choice(*SECTIONS).check("section", section)
    samples = SAMPLES.check("samples", samples)
    if section == "excitation":
        p = timescales.with_section(p, timescales.section(p))
    if transient_revolutions is not None:
        transient_revolutions = TRANSIENT.check("transient_revolutions", transient_revolutions)
    series_per_mesh = SERIES_PER_MESH.check("series_per_mesh", series_per_mesh)
    steps_per_mesh = STEPS_PER_MESH.check("steps_per_mesh", steps_per_mesh)
    t0 = TIME.check("t0", t0)
    budget = OUTPUT_BYTES.check("max_output_bytes", max_output_bytes)
    progress = check_enabled(progress)
    if method == "dop853":
        rtol = RTOL.check("rtol", rtol)
    if coords is None or (isinstance(coords, (tuple, list)) and not coords):
        coords = (default_coord(p), velocity_of(p, default_coord(p)))
    else:
        coords = _coords(coords)
    idx, names = _channels(p, coords)
    info = model_info(p)
    period = info["mesh_period"] if section == "mesh" else info["excitation_period"]
    meshes_per_period = int(round(period / info["mesh_period"]))
    per_period = series_per_mesh * max(meshes_per_period, 1)
    if method == "rk4" and (steps_per_mesh % series_per_mesh):
        raise ParameterError(
            f"invalid argument 'series_per_mesh' = {series_per_mesh}: with RK4 it must divide steps_per_mesh = {steps_per_mesh}"
        )
    # Poincare states + section time, and per series sample the channels, its time and its output request.
    check_output_size(samples, info["dim"] + 2 + per_period * (len(idx) + 2), budget,
                      "fewer samples or a smaller series_per_mesh" + (
                          f", or a shorter section period (poincare_period, now {period:.4g} s: "
                          f"{meshes_per_period} mesh periods, {per_period} series samples each)"
                          if meshes_per_period > 64 else ""), what="the sampled steady state")
    if transient_revolutions is not None:  # whole section periods: the sampling starts at the section's phase
        transient_revolutions = timescales.whole_periods(p, transient_revolutions, period)
    t_tr = (timescales.transient(p, period).time if transient_revolutions is None
            else transient_revolutions * info["revolution_period"])
    _min_steps_check(p, t_tr + samples * period, info["mesh_period"], CORE_MAX_STEPS)
    x = _start_state(p, x0, info["dim"])
    with timed("steady state", [("transient", t_tr), ("sampling", samples * period)], progress) as bar, \
            bar.counting() as counter:
        d = compiled(p).steady_state(
            x, float(t0), t_tr, period, samples,
            per_period, idx, method=method, steps_per_mesh=steps_per_mesh, rtol=rtol, progress=counter,
        )
    t_s = d["t_start"]
    return drift.checked_steady(SteadyState(
        params=p,
        coords=coords,
        period=period,
        t_section=t_s + period * np.arange(samples),
        poincare=d["poincare"],
        t_series=t_s + (period / per_period) * np.arange(samples * per_period),
        series=d["series"],
        stats=d["stats"],
        final_state=d["final_state"],
        final_time=d["final_time"],
        state_names=tuple(info["state_names"]),
        state_range=d["state_range"],
    ))


def poincare(
    p: GearParams | SdofParams,
    transient_revolutions: float | None = None,
    samples: int = 100,
    coords: Sequence[str] | None = None,
    **kwargs: Any,
) -> np.ndarray:
    """Stroboscopic Poincare points (samples x len(coords)) at t_s + k T after the transient
    (T: the model's excitation period, a train's common period of its excitations or its
    `poincare_period`). `coords` default: the model's default coordinate (`default_coord`).

    Keyword arguments go to `steady_state` (section="mesh" samples at the mesh period)."""
    coords = (default_coord(p),) if coords is None else _coords(coords)
    st = steady_state(p, transient_revolutions=transient_revolutions, samples=samples, coords=None, **kwargs)
    return np.column_stack([st.section(c) for c in coords])


@dataclass(frozen=True)
class LyapunovEstimate:
    """A Lyapunov computation: exponents in 1/s (1/time unit for the SDOF model),
    sorted largest first; `stderr` and `running` are those of the largest."""

    kind: str
    exponents: np.ndarray
    stderr: float
    period: float
    running: np.ndarray
    saltation: bool

    @property
    def largest(self) -> float:
        return float(self.exponents[0])

    @property
    def per_period(self) -> float:
        """Largest exponent per section period (lambda * T)."""
        return self.largest * self.period


def lyapunov(
    p: GearParams | SdofParams,
    *,
    transient_revolutions: float | None = None,
    periods: int = 200,
    kind: str = "tangent",
    n_exponents: int = 1,
    saltation: bool = True,
    d0: float = 1e-7,
    rtol: float | None = None,
    x0=None,
    t0: float = 0.0,
    interval: float | None = None,
    progress: bool | None = None,
) -> LyapunovEstimate:
    """Largest Lyapunov exponent (or the leading `n_exponents`) after a transient.

    kind "tangent": variational equations with the saltation matrix at contact
    changes; "two_trajectory": Benettin's renormalised nearby trajectory (scaled
    separation `d0`). Renormalisation every section period (`timescales.section`: the
    excitation period, or a train's default section) or `interval`. The default transient
    (None) comes from the system's time scales (`timescales.transient`).
    The neutral rigid-body rotation is projected out (docs/analysis.md).
    Every argument is checked first; Ctrl-C stops it with `geardyn.Interrupted`.

    progress : a progress bar over the integrated time (transient, the Lyapunov run: both
        trajectories of "two_trajectory") on stderr: None (default) in a terminal or a
        Jupyter notebook only, True or False to decide."""
    check_params(p)
    kind = R.choice("tangent", "two_trajectory").check("kind", kind)
    periods = PERIODS.check("periods", periods)
    if transient_revolutions is not None:
        transient_revolutions = TRANSIENT.check("transient_revolutions", transient_revolutions)
    t0 = TIME.check("t0", t0)
    saltation = R.Rule("bool").check("saltation", saltation)
    d0 = R.upto(1e-2).check("d0", d0)
    info = model_info(p)
    n_exponents = R.integer(1, info["dim"]).check("n_exponents", n_exponents)
    if interval is not None:
        interval = R.upto(1e9).check("interval", interval)
    rtol = RTOL.check("rtol", rtol) if rtol is not None else (1e-10 if kind == "tangent" else 1e-12)
    progress = check_enabled(progress)
    period = interval if interval is not None else timescales.section(p).period
    t_tr = t0 + (timescales.transient(p, period).time if transient_revolutions is None
                 else transient_revolutions * info["revolution_period"])
    _min_steps_check(p, t_tr - t0 + periods * period, info["mesh_period"], CORE_MAX_STEPS)
    x = _start_state(p, x0, info["dim"])
    stages = [("transient", t_tr - t0), (_LYAPUNOV_STAGE[kind], _LYAPUNOV_RUNS[kind] * periods * period)]
    with timed("lyapunov", stages, progress) as bar:
        if t_tr > t0:
            with bar.counting() as counter:
                _, xt, _ = compiled(p).integrate_dop853(x, float(t0), t_tr, rtol=rtol, t_eval=np.array([t_tr]),
                                                        max_outputs=4, progress=counter)
            x = np.ascontiguousarray(xt[-1])
        with bar.counting() as counter:
            d = compiled(p).lyapunov_exponents(
                x, t_tr, period, periods, kind=kind, n_exponents=n_exponents, saltation=saltation,
                d0=d0, rtol=rtol, progress=counter,
            )
    return LyapunovEstimate(kind, d["exponents"], float(d["stderr"]), period, d["running"], saltation)


@dataclass(frozen=True)
class Analysis:
    """Everything the paper shows for one operating point, with the numbers."""

    steady: SteadyState
    coord: str
    spectrum: Spectrum
    classification: Classification
    lyapunov_tangent: LyapunovEstimate | None = None
    lyapunov_two_trajectory: LyapunovEstimate | None = None
    K: float | None = None
    peaks: list = field(default_factory=list)
    section: Any = None  # timescales.Section: the section period and why
    transient: Any = None  # timescales.Transient: the transient and why
    #: The smallest motion of `coord` the integration's tolerance vouches for (`series_resolution`:
    #: NOISE_PER_RTOL x rtol x its largest magnitude or state scale, in its unit). A series whose
    #: peak to peak is within it is `constant`, and `peaks` is then empty: its spectrum is the
    #: integration's round-off. None: not computed.
    resolution: float | None = None
    #: Peak to peak of `coord` over the sampled series (its unit).
    spread: float | None = None

    @property
    def constant(self) -> bool:
        """Whether `coord` does not move: its series' peak to peak is within `resolution` (a
        static equilibrium of that coordinate; the spectrum holds the integration's round-off only)."""
        return self.resolution is not None and self.spread is not None and self.spread <= self.resolution

    def resolution_text(self, factor: float = 1.0, unit: str | None = None) -> str:
        """Why `peaks` is empty, in words, for a `constant` coordinate (else empty); the
        amplitudes times `factor` in `unit` (default: the coordinate's own unit)."""
        if not self.constant:
            return ""
        unit = (facts(self.steady.params).unit(self.coord) or "") if unit is None else unit
        u = f" {unit}" if unit and unit != DIMENSIONLESS else ""
        return (f"{self.coord} is constant (peak to peak {factor * self.spread:.3g}{u}, within the "
                f"integration's resolution {factor * self.resolution:.3g}{u} = {NOISE_PER_RTOL:g} x rtol x its magnitude "
                f"or state scale); its spectrum is round-off (a smaller rtol resolves smaller motions)")

    def headline(self) -> str:
        """The class, lambda_max with its 95 % interval (both methods where computed; "not
        significant" where it is), K, and a contradiction flag: one line for titles and the CLI."""
        cl = self.classification
        parts = [cl.label]
        if cl.lyapunov_text:
            parts.append(cl.lyapunov_text)
        if self.K is not None:
            parts.append(f"K = {self.K:.2f}")
        return ", ".join(parts) + ("; CONTRADICTION (see notes)" if cl.contradiction else "")

    def bearing_contacts(self) -> dict[str, dict[str, float]]:
        """The rolling elements' contact events of each rolling-element bearing (`bearing[i]`, kind
        ball or roller) in the sampled steady state: `contact_losses` and `impacts` (contacts
        regained), each per sampled period. Empty without rolling bearings."""
        p, st = self.steady.params, self.steady.stats
        if "bearing_contact_losses" not in st or not hasattr(p, "bearing_frequencies"):
            return {}
        n = max(len(self.steady.t_section), 1)
        return {name: {"contact_losses": st[f"bearing_contact_losses_{k}"] / n, "impacts": st[f"bearing_impacts_{k}"] / n}
                for k, name in enumerate(p.bearing_frequencies())}

    def _repr_html_(self) -> str:
        """The analysis in a notebook: the class, the Lyapunov exponents with their 95 %
        intervals, the 0-1 test, the section and transient, the leading spectral peaks."""
        f = facts(self.steady.params)
        rate = "1/time unit" if f.dimensionless else "1/s"
        tu = "time units" if f.dimensionless else f.time_unit
        rows = [("motion", self.classification.label, "")]
        for name, est in (("lambda_max (tangent)", self.lyapunov_tangent),
                          ("lambda_max (two-trajectory)", self.lyapunov_two_trajectory)):
            if est is not None:
                ci = lyapunov_interval(est.stderr)
                rows.append((name, number(est.largest, 4) + ("" if ci is None else f" +- {number(ci, 2)} (95 %)"), rate))
        if self.K is not None:
            rows.append(("0-1 test K", number(self.K, 3), "1"))
        if self.section is not None:
            rows.append(("section period", number(self.section.period, 6), tu))
        if self.transient is not None:
            rows.append(("transient", f"{number(self.transient.time, 4)} ({number(self.transient.revolutions, 4)} revolutions)",
                         tu))
        for name, c in self.bearing_contacts().items():
            rows.append((f"{name}: element contact losses", number(c["contact_losses"], 4), "per period"))
        unit = f.unit(self.coord) or ""
        peaks = [(pk.label or "-", number(pk.frequency, 5), number(pk.amplitude, 3)) for pk in self.peaks[:8]]
        parts = [table(("", "value", "unit"), rows)]
        if peaks:
            amp = "" if unit == DIMENSIONLESS else f" ({unit})"
            parts.append(table(("peak", f"frequency ({f.frequency_unit})", f"amplitude of {self.coord}{amp}"), peaks))
        elif self.resolution_text():
            parts.append(table(("", "value", "unit"), [("spectral lines", self.resolution_text(), "")]))
        return block(f"Analysis of {self.coord}: {self.headline()}", *parts)

    def to_dict(self) -> dict[str, Any]:
        p = self.steady.params
        out: dict[str, Any] = {
            "model": p.model,
            "coord": self.coord,
            "params": p.to_dict(),
            "classification": self.classification.to_dict(),
            "K": self.K,
            "peaks": [{"frequency_hz": pk.frequency, "amplitude": pk.amplitude, "label": pk.label} for pk in self.peaks],
            "peak_resolution": self.resolution,
            "peak_to_peak": self.spread,
            "constant": self.constant,
            "events": dict(self.steady.stats),
            "bearing_contacts_per_period": self.bearing_contacts(),
            "mean_speed_rpm": getattr(self.steady, "mean_speed_rpm", None),
            "headline": self.headline(),
            "section": None if self.section is None else {
                "period_s": self.section.period, "reason": self.section.reason, "common": self.section.common,
                "common_period_s": self.section.common_period},
            "transient": None if self.transient is None else {
                "time_s": self.transient.time, "revolutions": self.transient.revolutions, "reason": self.transient.reason,
                "decay_rate_per_s": self.transient.decay_rate},
        }
        for name, est in (("lyapunov_tangent", self.lyapunov_tangent), ("lyapunov_two_trajectory", self.lyapunov_two_trajectory)):
            if est is not None:
                ci = lyapunov_interval(est.stderr)
                out[name] = {"exponent_per_s": est.largest, "per_period": est.per_period, "stderr_per_s": est.stderr,
                             "ci95_per_s": ci,
                             "significance": lyapunov_significance(est.largest, est.stderr, est.period)}
        return out

    def to_xarray(self):
        """An `xarray.Dataset`: the sampled channels over `time`, the Poincare states over
        `section_time` and `state`, the amplitude spectrum of `coord` over `frequency`;
        every variable and coordinate with `units` (SI, "1" dimensionless) and `long_name`."""
        import xarray as xr  # heavy: imported on first use

        st = self.steady
        f = facts(st.params)
        ds = xr.Dataset(
            {c: ("time", st[c], {"long_name": f"{c} in the sampled steady state", "units": f.unit(c) or "1"})
             for c in st.coords},
            coords={"time": ("time", st.t_series, {"long_name": "time", "units": f.time_unit}),
                    "section_time": ("section_time", st.t_section,
                                     {"long_name": "time of the Poincare section", "units": f.time_unit}),
                    "state": ("state", list(st.state_names), {"long_name": "state component", "units": "1"})},
        )
        ds["poincare"] = (("section_time", "state"), st.poincare,
                          {"long_name": "state at the Poincare section", "units": joint_unit(st.state_names, f.unit)})
        ds["amplitude"] = ("frequency", self.spectrum.amplitude,
                           {"long_name": f"single-sided amplitude spectrum of {self.coord}",
                            "units": f.unit(self.coord) or "1"})
        ds = ds.assign_coords(frequency=("frequency", self.spectrum.frequency,
                                         {"long_name": "frequency", "units": f.frequency_unit}))
        ds.attrs["analysis_json"] = json.dumps(self.to_dict(), default=_jsonable)
        ds.attrs["params_toml"] = st.params.to_toml()
        return ds


def _jsonable(o: Any) -> Any:
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o))


def series_resolution(p, name: str, x, rtol: float) -> float:
    """The smallest motion of channel `name` (its series `x`, integrated at `rtol`) the tolerance
    vouches for: `classify.noise_floor` (NOISE_PER_RTOL x rtol x the magnitude) of the larger of
    its largest |x| and, for a state, its state scale (the integrator's absolute error is relative
    to it: a coordinate at rest by symmetry, as a stage's sun at 8.8e-20 m, is not measured
    against its own round-off)."""
    info = model_info(p)
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    size = float(np.max(np.abs(x))) if x.size else 0.0
    if name in info["state_names"]:
        size = max(size, float(info["state_scale"][info["state_names"].index(name)]))
    return noise_floor(np.array([size]), rtol)


def _refuse_a_transient_over_the_step_limit(p, tr, period: float, rate: float) -> None:
    """Refuses, before anything is integrated, a transient whose estimated steps (`rate`: the
    cost pilot's steps per time unit) exceed the step limit of one integration (CORE_MAX_STEPS),
    which would fail only after it had run; says which transient fits."""
    need = rate * tr.time
    if not (np.isfinite(need) and need > CORE_MAX_STEPS):
        return
    f = facts(p)
    rev = float(model_info(p)["revolution_period"])
    periods = max(int(0.5 * CORE_MAX_STEPS / rate / period), 1)
    unit = "" if f.dimensionless else f" {f.time_unit}"
    per = "per time unit" if f.dimensionless else f"per {f.time_unit}"
    revs = periods * period / rev
    raise ParameterError(
        f"analyze: the transient, {tr.time:.4g}{unit} ({tr.reason}), needs about {need:.3g} steps (about {rate:.3g} "
        f"{per}), more than the {CORE_MAX_STEPS:.0e} one integration may take; give a shorter transient: "
        f"--transient {revs:.4g} (transient_revolutions: {periods} section periods) needs about half that limit, and "
        "the settling test says whether the motion settled")


def analyze(
    p: GearParams | SdofParams,
    *,
    transient_revolutions: float | None = None,
    samples: int = 100,
    coord: str | None = None,
    lyapunov_periods: int = 100,
    both_methods: bool = True,
    rtol: float = 1e-9,
    window: str | None = None,
    announce: Callable[[str], None] | None = None,
    series_per_mesh: int | None = None,
    progress: bool | None = None,
) -> Analysis:
    """The paper's four views of one operating point, decided by numbers: Poincare
    points, spectrum with labelled peaks (none for a coordinate that moves less than the
    integration's tolerance vouches for: `Analysis.constant`), largest Lyapunov exponent (tangent and,
    with `both_methods`, two-trajectory, each with its 95 % interval), the 0-1 test and
    the classification.

    The class is decided on the section points of the whole state (every state in the
    model's state scales, the rigid-body rotation removed), so every `coord` of the same
    run gets the same class; `coord` only chooses what the series, spectrum and figures
    show (default: the model's default coordinate). The transient (None: from the
    system's time scales) and the section (a train's default: `timescales.section`) are
    chosen as docs/analysis.md says; `announce` (e.g. `print`) receives the plan (section,
    transient and their reasons, the estimated cost) before anything is integrated.
    `series_per_mesh` (None: `timescales.series_per_mesh`, 32 for the seed's models, for a
    train enough that the series resolves its highest natural frequency) sets the sampled
    series behind the spectrum.

    progress : one progress bar on stderr over the model time the analysis integrates, in
        stages: `analyze: 45%, lyapunov (tangent)` (transient, sampling, the tangent and the
        two-trajectory Lyapunov runs). None (default): shown in a terminal or a Jupyter
        notebook only (quiet in scripts, pipes and tests); True or False decide.

    Every argument is checked before anything is integrated; Ctrl-C stops it
    with `geardyn.Interrupted`. Torque-speed laws that balance off `speed_rpm`
    are refused first (`drift.off_operating_point`: the angles would drift)."""
    check_params(p)
    drift.refuse_off_operating_point(p, "analyze")
    lyapunov_periods = R.integer(0, 10_000_000).check("lyapunov_periods", lyapunov_periods)
    if 0 < lyapunov_periods < 10:
        raise ParameterError(f"invalid argument 'lyapunov_periods' = {lyapunov_periods}: allowed 0 (skip) or an integer >= 10")
    both_methods = R.Rule("bool").check("both_methods", both_methods)
    if window is not None:
        window = R.choice(*WINDOWS).check("window", window)
    if coord is not None and not isinstance(coord, str):
        raise ParameterError(f"invalid argument 'coord' = {R.show(coord)}: allowed a channel name")
    if announce is not None and not callable(announce):
        raise ParameterError(f"invalid argument 'announce' = {R.show(announce)}: allowed a callable taking one line")
    rtol = RTOL.check("rtol", rtol)
    samples = SAMPLES.check("samples", samples)
    progress = check_enabled(progress)
    if transient_revolutions is not None:
        transient_revolutions = TRANSIENT.check("transient_revolutions", transient_revolutions)
    coord = coord or default_coord(p)
    _channels(p, (coord,))
    sec = timescales.section(p)
    p = timescales.with_section(p, sec)
    info = model_info(p)
    if transient_revolutions is None:
        tr = timescales.transient(p, sec.period)
    else:
        tr = timescales.given_transient(p, transient_revolutions, sec.period)
    spm = timescales.series_per_mesh(p) if series_per_mesh is None else SERIES_PER_MESH.check("series_per_mesh",
                                                                                                series_per_mesh)
    vel = velocity_of(p, coord)
    if vel not in info["state_names"] + info["observable_names"]:
        vel = coord
    # the 0-1 test reads the model's default coordinate, whatever is shown
    base = default_coord(p)
    coords = tuple(dict.fromkeys((coord, vel, base)))
    # the plan's cost, from a short pilot (a few section periods): printed with `announce`, and a
    # transient over the step limit refused before anything else is integrated
    unit = facts(p).time_unit
    per_period = spm * max(int(round(sec.period / info["mesh_period"])), 1)
    memory = samples * 8 * (info["dim"] + 2 + per_period * (len(coords) + 2))
    kinds = (("tangent", "two_trajectory") if both_methods else ("tangent",)) if lyapunov_periods else ()
    cost = timescales.estimate(p, tr.time + samples * sec.period, memory, rtol=rtol,
                               lyapunov_time=lyapunov_periods * sec.period, lyapunov_kinds=kinds)
    if announce is not None:
        announce(f"section: every {sec.period:.4g} {unit} ({sec.reason})")
        announce(f"transient: {tr.time:.4g} {unit} ({tr.reason})")
        announce(f"estimated cost: {cost.text(unit)} (transient, {samples} sampled periods"
                 + (f", Lyapunov exponents over {lyapunov_periods} periods" if lyapunov_periods else "") + ")")
    _refuse_a_transient_over_the_step_limit(p, tr, sec.period, cost.rate)
    stages = [("transient", tr.time), ("sampling", samples * sec.period)]
    stages += [(_LYAPUNOV_STAGE[k], _LYAPUNOV_RUNS[k] * lyapunov_periods * sec.period) for k in kinds]
    with timed("analyze", stages, progress):  # one bar over the calls below (each reports to it)
        st = steady_state(p, transient_revolutions=tr.revolutions, samples=samples, coords=coords, rtol=rtol,
                          series_per_mesh=spm)
        lam = {k: lyapunov(p, transient_revolutions=0.0, periods=lyapunov_periods, kind=k, x0=st.final_state,
                           t0=st.final_time) for k in kinds}
    spec = st.spectrum(coord, window=window)
    lam_t, lam_b = lam.get("tangent"), lam.get("two_trajectory")
    meshes = max(int(round(st.period / info["mesh_period"])), 1)
    per_mesh = len(st.t_series) // (samples * meshes)
    sig = st[base][::per_mesh]
    # (a base coordinate at rest, within its resolution, has no dynamics to test: its round-off gives K near 1)
    K = (zero_one_test(sig).K if len(sig) >= 100 and np.ptp(sig) > series_resolution(p, base, st[base], rtol)
         else None)
    pts, size = state_points(p, st)
    cls = classify(
        pts, period=st.period, scale=size,
        lyapunov=None if lam_t is None else lam_t.largest,
        lyapunov_stderr=None if lam_t is None else lam_t.stderr,
        lyapunov_check=None if lam_b is None else lam_b.largest,
        lyapunov_check_stderr=None if lam_b is None else lam_b.stderr,
        K=K, contact_losses=st.stats["contact_losses"], impacts=st.stats["impacts"],
        back_impacts=st.stats["back_impacts"], samples=samples, noise_floor=noise_floor(pts, rtol),
        aliasing=None if sec.common else (f"the section period {sec.period:.4g} s is not a common period of the "
                                          f"excitations ({sec.common_period:.4g} s)"),
        lyapunov_periods=lyapunov_periods or None,
    )
    # a series that moves less than the tolerance vouches for has no lines, only round-off (Analysis.constant)
    shown = np.asarray(st[coord], dtype=float)
    an = Analysis(st, coord, spec, cls, lam_t, lam_b, K, [], section=sec, transient=tr,
                  resolution=series_resolution(p, coord, shown, rtol), spread=float(np.ptp(shown)) if shown.size else None)
    return an if an.constant else replace(an, peaks=spec.peaks(8))
