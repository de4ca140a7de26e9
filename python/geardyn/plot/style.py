"""One visual language for every geardyn figure: motion-class colours, axis
labels with units, display scales (displacements in um).

Every figure module takes its colours and labels from here, so a class has the
same colour in every plot and every axis names its quantity and unit."""

from __future__ import annotations

import tomllib

import matplotlib

matplotlib.use("Agg")
from matplotlib.ticker import ScalarFormatter  # noqa: E402

from ..model import DIMENSIONLESS as NO_UNIT  # noqa: E402
from ..model import facts_for  # noqa: E402
from ..params import params_class  # noqa: E402

#: Motion codes of sweep stores (see docs/analysis.md) and their names.
MOTION_NAMES = {0: "periodic", 1: "quasi-periodic", 2: "chaotic", -1: "failed"}
#: One colour per motion class in every plot (Okabe-Ito, colour-blind safe).
MOTION_COLORS = {0: "#0072B2", 1: "#009E73", 2: "#D55E00", -1: "#000000"}
#: Branches of a continuation (follow) sweep differ by marker, never by colour.
BRANCH_MARKERS = {"up": "o", "down": "x"}

DIMENSIONLESS = "dimensionless"

# Display scale of a base unit: (factor applied to the data, unit shown).
_DISPLAY = {"m": (1e6, "um"), "m/s": (1.0, "m/s"), "N": (1.0, "N"), "N/m": (1.0, "N/m"), "rad": (1.0, "rad"),
            "rad/s": (1.0, "rad/s"), "s": (1.0, "s"), "N m": (1.0, "N m"), "r/min": (1.0, "r/min")}
# Readable names of the symbols (the parameter field or channel name stays in the label).
_SYMBOL = {"er": "e_r", "T_r": "T_r", "speed_rpm": "speed", "th_d": "theta_d", "th1": "theta_1", "th2": "theta_2",
           "th_l": "theta_l"}


def base_unit(model: str, name: str) -> str:
    """The SI unit of a channel or parameter `name` of `model` ("" if dimensionless)."""
    f = facts_for(model)
    if f.dimensionless:
        return ""
    if name == "T_r":
        return "N m"
    u = f.unit(name)
    if u is not None:
        return "" if u == NO_UNIT else u
    cls = params_class(model)
    if name in cls.field_names():
        return cls.field_info(name)["unit"]
    return ""


def scale(model: str, name: str) -> tuple[float, str]:
    """(factor, unit): multiply data of `name` by factor to show it in `unit`."""
    u = base_unit(model, name)
    if not u:
        return 1.0, DIMENSIONLESS
    return _DISPLAY.get(u, (1.0, u))


def label(model: str, name: str, what: str = "") -> str:
    """Axis label naming the quantity and its display unit, e.g. "y1 (um)",
    "e_r (um)", "x (dimensionless)"; `what` is prepended ("amplitude of y1 (um)")."""
    _, unit = scale(model, name)
    sym = _SYMBOL.get(name, name)
    return f"{what + ' ' if what else ''}{sym} ({unit})"


def time_label(model: str) -> str:
    """The time axis label: t in its unit, or the dimensionless time tau."""
    f = facts_for(model)
    return f"t ({f.time_unit})" if not f.dimensionless else f"tau ({DIMENSIONLESS})"


def frequency_label(model: str) -> str:
    """The frequency axis label: in Hz, or in cycles per unit of a dimensionless time tau."""
    f = facts_for(model)
    return f"frequency ({f.frequency_unit})" if not f.dimensionless else f"frequency (cycles per unit tau, {DIMENSIONLESS})"


def plain_ticks(ax, *axes: str) -> None:
    """Plain tick labels without an offset or a shared exponent (data already in display units)."""
    for a in axes or ("x", "y"):
        fmt = ScalarFormatter(useOffset=False)
        fmt.set_scientific(False)
        getattr(ax, f"{a}axis").set_major_formatter(fmt)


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


__all__ = ["MOTION_NAMES", "MOTION_COLORS", "BRANCH_MARKERS", "DIMENSIONLESS", "base_unit", "scale", "label",
           "time_label", "frequency_label", "plain_ticks", "params_model"]
