"""One visual language for every geardyn figure: motion-class colours, axis
labels with units, display scales (displacements in um).

Every figure module takes its colours and labels from here, so a class has the
same colour in every plot and every axis names its quantity and unit."""

from __future__ import annotations

import re
import tomllib

import numpy as np
from matplotlib.ticker import MaxNLocator, ScalarFormatter  # noqa: E402

from ..model import DIMENSIONLESS as NO_UNIT  # noqa: E402
from ..errors import ParameterError  # noqa: E402
from ..model import facts, facts_of, params_of  # noqa: E402
from ..sweep.codes import MOTION_CODES  # noqa: E402
from ..system.system import System  # noqa: E402

#: The name shown for each motion class of the classification (`Classification.kind`).
_KIND_NAMES = {"period-n": "periodic"}
#: One colour per motion class in every plot (Okabe-Ito, colour-blind safe), by class.
_KIND_COLORS = {"period-n": "#0072B2", "quasi-periodic": "#009E73", "chaotic": "#D55E00", "not settled": "#E69F00",
                "failed": "#000000"}
#: The colour of a class without one of its own (a code this module does not know yet).
OTHER_COLOR = "#999999"


def _motion_codes() -> dict[str, int]:
    """The store's motion codes (`geardyn.sweep.run.MOTION_CODES`, class -> code) and -1 for a failed point."""

    return {**MOTION_CODES, "failed": -1}


#: Motion codes of sweep stores (see docs/analysis.md) and their names.
MOTION_NAMES = {code: _KIND_NAMES.get(kind, kind) for kind, code in _motion_codes().items()}
#: One colour per motion class in every plot, by store code.
MOTION_COLORS = {code: _KIND_COLORS.get(kind, OTHER_COLOR) for kind, code in _motion_codes().items()}
#: Branches of a continuation (follow) sweep differ by marker, never by colour.
BRANCH_MARKERS = {"up": "o", "down": "x"}

DIMENSIONLESS = "dimensionless"

# Display scale of a base unit: (factor applied to the data, unit shown).
_DISPLAY = {"m": (1e6, "um"), "m/s": (1.0, "m/s"), "N": (1.0, "N"), "N/m": (1.0, "N/m"), "rad": (1.0, "rad"),
            "rad/s": (1.0, "rad/s"), "s": (1.0, "s"), "N m": (1.0, "N m"), "r/min": (1.0, "r/min")}
# Readable names of the symbols (the parameter field or channel name stays in the label).
_SYMBOL = {"er": "e_r", "T_r": "T_r", "speed_rpm": "speed", "speed.rpm": "reference speed", "th_d": "theta_d",
           "th1": "theta_1", "th2": "theta_2", "th_l": "theta_l",
           # a rolling bearing's channels (the label reads "bearing 0 contact force")
           "bearing_force": "contact force", "bearing_force_x": "contact force x", "bearing_force_y": "contact force y",
           "loaded_elements": "loaded elements", "element_force_max": "largest element force"}


def _field_unit(p, name: str) -> str | None:
    """The unit of the parameter field or key path `name` of the parameter set / train `p`, if it has one."""
    if isinstance(p, System):
        try:
            return p.field_info(name)["unit"]
        except ParameterError:
            return None
    cls = type(p)
    return cls.field_info(name)["unit"] if name in cls.field_names() else None


def base_unit(source, name: str) -> str:
    """The SI unit of a channel or parameter `name` ("" if dimensionless). `source` says
    whose: a parameter set or gear train, a model name, or a stored result (a Dataset
    or its attributes, which carry the parameters: `geardyn.model.params_of`)."""
    p = params_of(source)
    f = facts(p)
    if f.dimensionless:
        return ""
    if name == "T_r":
        return "N m"
    u = f.unit(name)
    if u is not None:
        return "" if u == NO_UNIT else u
    u = _field_unit(p, name)
    return "" if u in (None, NO_UNIT, DIMENSIONLESS) else u


def scale(source, name: str) -> tuple[float, str]:
    """(factor, unit): multiply data of `name` by factor to show it in `unit`."""
    u = base_unit(source, name)
    if not u:
        return 1.0, DIMENSIONLESS
    return _DISPLAY.get(u, (1.0, u))


#: A per-mesh channel of a gear train (`delta[0]`) and a key path of an element (`mesh.0.er`, `body.gear1.J`).
_MESH_CHANNEL = re.compile(r"^(\w+)\[(\d+|planetary\[\d+\]\.\w+\[\d+\])\]$")
_KEY_PATH = re.compile(r"^(\w+)[.\[](\w+)\]?\.(\w+)$")


def symbol(name: str) -> str:
    """The readable name of a channel or parameter: "e_r", "theta_1", "mesh 0 delta" (a train's
    `delta[0]`), "mesh 1 e_r" (the key path `mesh.1.er`), "gear1 J" (`body.gear1.J`); a train's
    states keep their names (`gear1.th`: body and DOF)."""
    m = _MESH_CHANNEL.match(name)
    if m:
        # a rolling bearing's channels (bearing_force[0], loaded_elements[0], ...) are per bearing
        whose = "bearing" if m.group(1).startswith(("bearing_", "loaded_", "element_")) else "mesh"
        return f"{whose} {m.group(2)} {_SYMBOL.get(m.group(1), m.group(1))}"
    m = _KEY_PATH.match(name)
    if m:
        section, which, key = m.groups()
        head = which if section == "body" else f"{section} {which}"
        return f"{head} {_SYMBOL.get(key, key)}"
    return _SYMBOL.get(name, name)


def label(source, name: str, what: str = "") -> str:
    """Axis label naming the quantity and its display unit, e.g. "y1 (um)",
    "e_r (um)", "x (dimensionless)", "mesh 0 delta (um)", "gear1.th (rad)"; `what` is
    prepended ("amplitude of y1 (um)"). `source` as in `base_unit`."""
    _, unit = scale(source, name)
    return f"{what + ' ' if what else ''}{symbol(name)} ({unit})"


def rate_scale(source, name: str) -> tuple[float, str]:
    """(factor, unit) of the time derivative of `name`: the factor of `name`, its unit per
    time unit ("N/s", "um/s"); "dimensionless" for a dimensionless model."""
    k, unit = scale(source, name)
    f = facts_of(source)
    if f.dimensionless or unit == DIMENSIONLESS:
        return k, DIMENSIONLESS if f.dimensionless else f"1/{f.time_unit}"
    return k, f"{unit}/{f.time_unit}"


def rate_label(source, name: str) -> str:
    """Axis label of the time derivative of `name`: "d/dt mesh 0 mesh_force (N/s)"
    ("d/dtau x (dimensionless)" for a dimensionless time)."""
    _, unit = rate_scale(source, name)
    return f"d/d{'tau' if facts_of(source).dimensionless else 't'} {symbol(name)} ({unit})"


def time_label(source) -> str:
    """The time axis label: t in its unit, or the dimensionless time tau."""
    f = facts_of(source)
    return f"t ({f.time_unit})" if not f.dimensionless else f"tau ({DIMENSIONLESS})"


def frequency_label(source) -> str:
    """The frequency axis label: in Hz, or in cycles per unit of a dimensionless time tau."""
    f = facts_of(source)
    return f"frequency ({f.frequency_unit})" if not f.dimensionless else f"frequency (cycles per unit tau, {DIMENSIONLESS})"


#: An axis spanning less than this share of its values takes an offset: its plain labels would need
#: more than about eight significant digits (1.000020 for a dynamic factor 2e-5 above 1 stays plain,
#: where an offset "1e-5+1" read as values 0 to 2; 138.0878575 um +- 1e-10 takes the offset).
OFFSET_SPAN = 1e-6


class _PlainFormatter(ScalarFormatter):
    """Plain tick labels (no offset, no shared exponent) while the axis's values are of a size
    plain numbers show, |v| in [1e-3, 1e7); beyond it (a motion at round-off, 1e-15 um) each
    tick carries its own value to 3 significant digits ("2.5e-15"), never a row of zeros.
    An axis whose span is below OFFSET_SPAN (1e-6) of its values (a steady state's round-off about a static
    deflection: 1e-10 um about 138 um) takes an offset shown at its end instead of labels of
    a dozen digits that run into each other."""

    def __init__(self) -> None:
        super().__init__(useOffset=False)
        self.set_scientific(False)

    def set_locs(self, locs):
        if self.axis is not None:
            lo, hi = self.axis.get_view_interval()
            size = max(abs(lo), abs(hi))
            offset = bool(size > 0 and abs(hi - lo) < OFFSET_SPAN * size)
            # the residuals about the offset in matplotlib's shared exponent (e.g. "1e-10")
            self.set_useOffset(offset)
            self.set_scientific(offset)
            if offset and self.axis.axis_name == "x":
                # the x offset sits under the tick labels, where the axis label is: the label
                # moves down below it
                self.axis.labelpad = max(self.axis.labelpad, 16.0)
        super().set_locs(locs)

    def __call__(self, x, pos=None):
        lo, hi = self.axis.get_view_interval() if self.axis is not None else (x, x)
        size = max(abs(lo), abs(hi))
        if size == 0.0 or 1e-3 <= size < 1e7:
            return super().__call__(x, pos)
        return f"{x:.3g}"


def plain_ticks(ax, *axes: str) -> None:
    """Plain tick labels without an offset or a shared exponent (data already in display units;
    values below 1e-3 or from 1e7 on get their own 3-digit scientific label each)."""
    for a in axes or ("x", "y"):
        getattr(ax, f"{a}axis").set_major_formatter(_PlainFormatter())


def fit_ticks(ax, min_ticks: int = 3) -> None:
    """Fewer ticks on an axis whose tick labels would touch (long plain labels such as
    -500000 on a narrow panel): the tick count is lowered until neighbouring labels keep a gap
    of half a character, or `min_ticks` is reached. Call after the layout is final."""
    fig = ax.figure
    fig = fig if hasattr(fig, "draw_without_rendering") else fig.figure  # a SubFigure's root figure
    for which in ("x", "y"):
        axis = getattr(ax, f"{which}axis")
        if getattr(ax, f"get_{which}scale")() != "linear":
            continue
        n = len(axis.get_major_ticks())
        while n > min_ticks:
            fig.draw_without_rendering()  # the labels laid out, nothing rasterized
            r = fig.canvas.get_renderer()
            boxes = [t.label1.get_window_extent(r) for t in axis.get_major_ticks()
                     if t.label1.get_visible() and t.label1.get_text()]
            if which == "x":
                boxes.sort(key=lambda b: b.x0)
                gap = min((b.x0 - a.x1 for a, b in zip(boxes, boxes[1:])), default=np.inf)
                need = 0.3 * axis.get_major_ticks()[0].label1.get_fontsize() if boxes else 0
            else:
                boxes.sort(key=lambda b: b.y0)
                gap = min((b.y0 - a.y1 for a, b in zip(boxes, boxes[1:])), default=np.inf)
                need = 0.0
            if gap >= need:
                break
            n -= 1
            axis.set_major_locator(MaxNLocator(nbins=max(n - 1, min_ticks - 1)))
            n = min(n, len(axis.get_major_ticks()))


def stability_runs(stable: np.ndarray) -> list[tuple[int, int, bool]]:
    """(start, stop, stable) of the runs of equal stability along a branch, each stop the next
    run's start (so the drawn lines join)."""
    out, i, n = [], 0, stable.size
    while i < n - 1:
        j = i + 1
        while j < n - 1 and stable[j] == stable[i]:
            j += 1
        out.append((i, j, bool(stable[i])))
        i = j
    return out or [(0, max(n - 1, 0), bool(stable[0]) if n else True)]


def params_model(ds) -> str:
    """The model name of a sweep dataset (from its parameter TOML)."""
    m = ds.attrs.get("model")
    if m:
        return m
    text = ds.attrs.get("params_toml", "")
    try:
        return tomllib.loads(text.split("\n", 1)[1] if text.startswith("#") else text).get("model", "gear8")
    except tomllib.TOMLDecodeError:
        return "gear8"


__all__ = ["MOTION_NAMES", "MOTION_COLORS", "OTHER_COLOR", "BRANCH_MARKERS", "DIMENSIONLESS", "base_unit", "scale", "label",
           "symbol", "rate_scale", "rate_label", "time_label", "frequency_label", "plain_ticks", "fit_ticks", "stability_runs", "params_model"]
