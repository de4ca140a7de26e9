"""What a sweep computes: the checked specification (`SweepSpec`) and its grid of points.

A `SweepSpec` holds every setting that shapes the results; it is stored with
them (`spec_json`) and compared on resume. `grid_points` lays the swept values
out row-major (continuation sweeps run up, then down), `apply_point` sets a
point's values on a parameter set.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .._rules import closest, dim_name
from ..analysis.analyze import PERIODS, SAMPLES, SERIES_PER_MESH, _channels
from ..errors import ParameterError
from ..model import facts, model_info
from ..analysis.timescales import section_period, whole_periods
from ..varied import ALIASES, expand
from ..system.system import System
from ..analysis.simulate import RTOL, STEPS_PER_MESH, TRANSIENT, check_method, memory_limit

#: How a sweep's points reach their sampled part: the full transient, shooting where a point
#: settles on a stable periodic orbit (docs/analysis.md, "Sweeps finished by shooting"), or
#: shooting and, for the non-periodic points, a record at `fast_rtol` once stationary
#: (docs/numerics.md, "Fast sweeps").
FINISHES = ("brute_force", "shoot", "fast")

#: The default DOP853 tolerance of a non-periodic point's record with finish="fast": the loosest
#: whose Poincare clouds on the Fig. 5 sweep are as far from the brute-force clouds as a second
#: brute-force sweep's from a perturbed start (docs/numerics.md, "Fast sweeps").
FAST_RTOL = 1e-7


#: The settings `SweepSpec.to_json` leaves out at these values: stores made before they existed
#: keep their record (and a store's record reads them back at these values).
OMITTED_AT = {"finish": "brute_force", "fast_rtol": None, "measures": True}


@dataclass(frozen=True)
class SweepSpec:
    """What is computed at every point (stored with the results, checked on resume)."""

    params: tuple[str, ...]
    values: tuple[tuple[float, ...], ...]
    transient_revolutions: float
    samples: int
    coords: tuple[str, ...]
    spectrum: bool
    lyapunov: bool
    lyapunov_periods: int
    follow: bool
    method: str
    rtol: float
    steps_per_mesh: int
    series_per_mesh: int
    section: str
    max_order: float
    transient_rtol: float | None = None
    finish: str = "brute_force"
    fast_rtol: float | None = None
    measures: bool = True

    def to_json(self) -> str:
        d = {k: v for k, v in self.__dict__.items() if not (k in OMITTED_AT and v == OMITTED_AT[k])}
        return json.dumps(d, sort_keys=True)

    @property
    def record_rtol(self) -> float:
        """The tolerance of a non-periodic point's record: `fast_rtol` with finish="fast", else `rtol`."""
        return self.fast_rtol if self.finish == "fast" and self.fast_rtol is not None else self.rtol


def swept_dims(ds) -> list[str]:
    """The dimension names of the swept parameters of the sweep Dataset `ds`, in the order
    of its `spec_json` parameters (`dim_name`; a Dataset written before the names were
    identifiers keeps the key itself, and is read by it)."""
    keys = json.loads(ds.attrs["spec_json"])["params"]
    return [dim_name(k) if dim_name(k) in ds.variables or k not in ds.variables else k for k in keys]


def grid_points(spec: SweepSpec) -> list[tuple[float, ...]]:
    """The points of the sweep, row-major over the parameters; follow mode runs up then down."""
    if len(spec.params) == 1:
        pts = [(v,) for v in spec.values[0]]
    else:
        pts = [(a, b) for a in spec.values[0] for b in spec.values[1]]
    if spec.follow:
        pts = pts + pts[::-1]
    return pts


def _check(p, params: Sequence[str], values: Sequence[Sequence[float]]) -> None:
    for name, vals in zip(params, values):
        fields = ALIASES.get(name, (name,)) if not isinstance(p, System) else (name,)
        for f in fields:
            if isinstance(p, System):  # a key path (mesh.0.er); a bad one names the nearest key
                try:
                    rule = p.field_info(f)["rule"]
                except ParameterError as e:
                    raise ParameterError(f"invalid sweep parameter '{name}': {e}") from None
                if rule.kind not in ("real", "int"):
                    raise ParameterError(f"invalid sweep parameter '{name}': only numeric keys can be swept")
                continue
            if f not in type(p).field_names():
                hint = closest(name, list(type(p).field_names()) + list(ALIASES))
                raise ParameterError(f"invalid sweep parameter '{name}'" + (f" (did you mean '{hint}'?)" if hint else ""))
            rule = type(p).field_info(f)["rule"]
            if rule.kind not in ("real", "int"):
                raise ParameterError(f"invalid sweep parameter '{name}': only numeric fields can be swept")
        if len(vals) < 1:
            raise ParameterError(f"invalid sweep values for '{name}': at least one value is needed")
        for v in vals:
            expand(p, name, v)  # validates every value with the field's own rule


def apply_point(p, params: Sequence[str], pt: Sequence[float]):
    """`p` with the values `pt` of the swept `params` (aliases expanded)."""
    for name, v in zip(params, pt):
        p = expand(p, name, v)
    return p


def reference_frequency(p) -> float:
    """The frequency the spectrum orders count in (the model's reference frequency):
    f_r (Hz), or Omega/2pi for the SDOF model."""
    return facts(p).reference_frequency


def n_orders(spec: SweepSpec, p) -> int:
    """Spectrum bins kept: orders 0 .. max_order of f_ref at the bin spacing 1/(samples T)."""
    return _n_orders(p, spec.samples, spec.section, spec.max_order)


def _n_orders(p, samples: int, section: str, max_order: float) -> int:
    period = section_period(p, section)
    spacing = 1.0 / (samples * period) / reference_frequency(p)
    return int(math.floor(max_order / spacing + 1e-9)) + 1


def point_bytes(p, samples: int, n_coords: int, n_ord: int) -> int:
    """Bytes the results of one sweep point take in memory (they are kept there, and in the store)."""
    dim = model_info(p)["dim"]
    return 8 * (samples * n_coords + n_coords * n_ord + 3 * n_coords + dim + 12) + 4 * 240 + 1


def refuse_memory(need: int, n_points: int, limit: int) -> None:
    """Refuses results of `need` bytes over `limit` (half of this machine's memory)."""
    if need > limit:
        raise ParameterError(
            f"the sweep's results need about {need / 1e9:.3g} GB ({n_points} points x {need / n_points / 1e3:.3g} kB), "
            f"more than half of this machine's memory ({2 * limit / 1e9:.3g} GB): use fewer values (--range), fewer "
            "--samples or channels (--coords), or a smaller max_order / spectrum=False")


def _count(values) -> int:
    """How many values a sequence holds, without reading them (a generator is read)."""
    try:
        return len(values)
    except TypeError:
        raise ParameterError(f"invalid sweep values {values!r}: allowed a sequence of numbers") from None


def _option(rule, name: str, value, option: str | None = None):
    """`value` checked by the same rule as simulate/analyze; the error names the
    argument and its command-line option."""
    try:
        return rule.check(name, value)
    except ParameterError as e:
        opt = option or "--" + name.replace("_", "-")
        raise ParameterError(str(e).replace(f"'{name}'", f"'{name}' ({opt})", 1)) from None


def make_spec(p, param, values, *, transient_revolutions: float = 200.0, samples: int = 100,
              coords: Sequence[str] | None = None, spectrum: bool = True, lyapunov: bool = False, lyapunov_periods: int = 50,
              follow: bool = False, method: str = "dop853", rtol: float = 1e-9, steps_per_mesh: int = 200,
              series_per_mesh: int = 16, section: str = "excitation", max_order: float | None = None,
              transient_rtol: float | str | None = "auto", finish: str = "brute_force",
              fast_rtol: float | None = None, measures: bool = True) -> SweepSpec:
    """The checked `SweepSpec` of a sweep (arguments as `sweep`)."""
    check_method(method, analysis=True)
    if not isinstance(measures, (bool, np.bool_)):
        raise ParameterError(f"invalid argument 'measures' (--no-measures) = {measures!r}: allowed True or False")
    if finish not in FINISHES:
        raise ParameterError(f"invalid argument 'finish' (--finish) = {finish!r}: allowed {', '.join(map(repr, FINISHES))}")
    if finish in ("shoot", "fast") and method != "dop853":
        raise ParameterError(f"invalid argument 'finish' (--finish) = {finish!r} with method '{method}': shooting needs "
                             "method 'dop853' (its monodromy matrix needs the located contact events)")
    if finish == "fast" and follow:
        raise ParameterError("invalid argument 'finish' (--finish) = 'fast' with follow=True: a continuation sweep's "
                             "points start from the previous point's end, which a fast point leaves elsewhere; "
                             "allowed 'brute_force' or 'shoot' with follow")
    if fast_rtol is not None and finish != "fast":
        raise ParameterError(f"invalid argument 'fast_rtol' (--fast-rtol) = {fast_rtol!r} with finish = {finish!r}: "
                             "allowed only with finish='fast' (--finish fast)")
    if coords is None:
        coords = (facts(p).default_coordinate,)
    params = (param,) if isinstance(param, str) else tuple(param)
    if len(params) not in (1, 2):
        raise ParameterError(f"invalid argument 'param': one name or a pair of names, got {param!r}")
    if len(params) == 1:
        values = (values if hasattr(values, "__len__") else tuple(values),)
    elif not hasattr(values, "__len__") or len(values) != 2:
        raise ParameterError("invalid argument 'values': one sequence per swept parameter")
    else:
        values = tuple(vv if hasattr(vv, "__len__") else tuple(vv) for vv in values)
    if len(params) == 2 and dim_name(params[0]) == dim_name(params[1]):
        raise ParameterError(f"invalid argument 'param' = {param!r}: both name the dimension '{dim_name(params[0])}' "
                             "(a parameter swept twice?): allowed two different parameters")
    if follow and len(params) != 1:
        raise ParameterError("follow=True needs a one-parameter sweep")
    if section not in ("excitation", "mesh"):
        raise ParameterError(f"invalid argument 'section' = {section!r}: allowed 'excitation', 'mesh'")
    samples = _option(SAMPLES, "samples", samples)
    transient_revolutions = _option(TRANSIENT, "transient_revolutions", transient_revolutions, "--transient")
    # whole section periods of the base system, so the sampling starts at the section's phase
    # (`whole_periods`: a transient that is already whole, as every default, is kept as it is)
    transient_revolutions = whole_periods(p, float(transient_revolutions), section_period(p, section))
    steps_per_mesh = _option(STEPS_PER_MESH, "steps_per_mesh", steps_per_mesh)
    series_per_mesh = _option(SERIES_PER_MESH, "series_per_mesh", series_per_mesh)
    if lyapunov:
        lyapunov_periods = _option(PERIODS, "lyapunov_periods", lyapunov_periods)
    if method == "dop853":
        rtol = _option(RTOL, "rtol", rtol)
    if finish == "fast":
        fast_rtol = _option(RTOL, "fast_rtol", FAST_RTOL if fast_rtol is None else fast_rtol)
        if fast_rtol < rtol:
            raise ParameterError(f"invalid argument 'fast_rtol' = {fast_rtol!r}: allowed a tolerance >= rtol = {rtol!r} "
                                 "(the fast record is the looser one)")
    if transient_rtol == "auto":
        transient_rtol = max(rtol, 1e-6)
    elif transient_rtol is not None:
        transient_rtol = _option(RTOL, "transient_rtol", transient_rtol)
    if max_order is not None and not (isinstance(max_order, (int, float, np.number)) and not isinstance(max_order, bool)
                                      and math.isfinite(max_order) and max_order >= 0):
        raise ParameterError(f"invalid argument 'max_order' = {max_order!r}: allowed a finite number >= 0 (orders of f_r)")
    if method == "rk4" and steps_per_mesh % series_per_mesh:
        raise ParameterError(f"invalid argument 'series_per_mesh' = {series_per_mesh}: must divide steps_per_mesh with RK4")
    _channels(p, coords)
    if max_order is None:
        max_order = facts(p).max_spectrum_order  # 3 z1 orders of f_r for the gear models
    # the size first, from the counts alone: a sweep too large is refused before any value is read
    n_points = math.prod(_count(vv) for vv in values) * (2 if follow else 1)
    if n_points:
        n_ord = _n_orders(p, samples, section, float(max_order)) if spectrum else 0
        refuse_memory(n_points * point_bytes(p, samples, len(coords), n_ord), n_points, memory_limit())
    vals = tuple(tuple(float(v) for v in vv) for vv in values)
    _check(p, params, vals)
    return SweepSpec(params, vals, float(transient_revolutions), samples, tuple(coords), bool(spectrum), bool(lyapunov),
                     int(lyapunov_periods), bool(follow), method, float(rtol), int(steps_per_mesh), int(series_per_mesh),
                     section, float(max_order), None if transient_rtol is None else float(transient_rtol), finish,
                     None if fast_rtol is None else float(fast_rtol), bool(measures))


def spec_from_json(text: str):
    """The `SweepSpec` stored in a sweep store's attributes."""
    d = json.loads(text)
    d["params"] = tuple(d["params"])
    d["values"] = tuple(tuple(v) for v in d["values"])
    d["coords"] = tuple(d["coords"])
    return SweepSpec(**d)
