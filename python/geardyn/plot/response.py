"""Response curves: a response measure (`geardyn.analysis.response`: the dynamic factor, the
dynamic transmission error, bearing forces, load sharing) against the swept or continued
parameter, one line per mesh, bearing or stage mesh kind.

A sweep store draws its points (the up and down paths of a `follow` sweep with their own
markers), a continuation store its branch (stable orbits solid, unstable dashed); any
number of each overlay in one figure. For a sweep in speed of a gear train the speeds at
which a mesh order meets a natural frequency (`geardyn.modes`) are marked."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

import matplotlib.pyplot as plt
import numpy as np

from ..atomic import check_output, save_figure
from ..errors import ParameterError
from ..model import params_of
from ..analysis.modes import modes as train_modes
from ..analysis.response import DEFINITIONS, MEASURES, units
from ..sweep.spec import swept_dims
from ..system.system import System
from .style import label, plain_ticks, scale, stability_runs

#: Colours of the elements' lines (Okabe-Ito, then greys).
COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442")
#: Past 20 elements (the 20-colour palette that replaces COLORS past 8) the colours repeat with the
#: next marker and line style: every element's curve stays its own, up to 80 of them.
MARKERS = ("o", "s", "^", "D")
LINES = ("-", "--", "-.", ":")
#: Parameters that are the reference speed (natural frequencies are marked where mesh orders meet them).
SPEED_KEYS = ("speed_rpm", "speed.rpm")
_SHOWN = {"N": (1e-3, "kN"), "m": (1e6, "um"), "1": (1.0, "dimensionless")}
_SHORT = {"dynamic_factor": "dynamic factor K_v", "dte_rms": "RMS dynamic transmission error",
          "dte_pp": "peak-to-peak dynamic transmission error", "mesh_force_max": "largest mesh force",
          "static_mesh_force": "static mesh force", "contact_loss_fraction": "fraction of time out of contact",
          "bearing_force_rms": "RMS bearing force", "bearing_force_max": "largest bearing force",
          "bearing_force_x_max": "largest bearing force along x", "bearing_force_y_max": "largest bearing force along y",
          "load_sharing": "load-sharing factor K_gamma"}


_PLURAL = {"mesh": "meshes", "bearing": "bearings", "stage": "stage mesh kinds"}


def _is_branch(ds) -> bool:
    return ds.attrs.get("kind") == "continuation"


def _param(ds) -> tuple[str, str]:
    """(key, dimension or variable) of the swept or continued parameter."""
    if _is_branch(ds):
        return ds.attrs["param"], "param"
    dims = swept_dims(ds)
    if len(dims) != 1:
        raise ParameterError(f"a response curve needs a one-parameter sweep; the store sweeps {', '.join(dims)}")
    return ds[dims[0]].attrs.get("key", dims[0]), dims[0]


def _elements(ds, measure: str, select: Sequence[str] | None) -> list[str]:
    dim = DEFINITIONS[measure][0]
    have = [str(v) for v in ds[dim].values] if dim in ds.coords else []
    if not select:
        return have
    missing = [s for s in select if s not in have]
    if missing:
        raise ParameterError(f"invalid --select {', '.join(missing)}: the store's {_PLURAL[dim]} are "
                             f"{', '.join(have) or 'none'}")
    return list(select)


def response_axes(stores: Sequence, measure: str = "dynamic_factor", *, select: Sequence[str] | None = None,
                  natural: bool = True):
    """The figure of `measure` over the stores (sweep Datasets and continuation branches of one
    system and parameter)."""
    if measure not in MEASURES:
        raise ParameterError(f"invalid measure {measure!r}: allowed {', '.join(MEASURES)}")
    if not stores:
        raise ParameterError("a response curve needs at least one store")
    missing = [i for i, ds in enumerate(stores) if measure not in ds]
    if missing:
        which = ("the store holds" if len(stores) == 1 else
                 f"the store{'s' if len(missing) > 1 else ''} {', '.join(str(i + 1) for i in missing)} (in the order "
                 f"given) hold{'' if len(missing) > 1 else 's'}")
        bare = any(json.loads(stores[i].attrs.get("spec_json", "{}")).get("measures", True) is False for i in missing)
        why = ("made with --no-measures: run the sweep again without it" if bare else
               "made before the response measures: run the sweep again")
        raise ParameterError(f"{which} no '{measure}' ({why})")
    key, _ = _param(stores[0])
    for ds in stores[1:]:
        if _param(ds)[0] != key and {_param(ds)[0], key} != set(SPEED_KEYS):
            raise ParameterError(f"the stores vary different parameters ({key}, {_param(ds)[0]}): overlay stores of one")
    p = params_of(stores[0]) if "params_toml" in stores[0].attrs else None
    elements = _elements(stores[0], measure, select)
    if not elements:
        raise ParameterError(f"the store has no {DEFINITIONS[measure][0]} to draw '{measure}' for")
    unit = units(p, measure) if p is not None else "1"
    fy, shown = _SHOWN.get(unit, (1.0, unit))
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    # the swept values in the unit the axis label names (um for an error in m; r/min as stored)
    fx = scale(p, key)[0] if p is not None else 1.0
    seen: set[str] = set()

    def once(text: str) -> str | None:
        if text in seen:
            return None
        seen.add(text)
        return text

    for ds in stores:
        _, xname = _param(ds)
        # more elements than colours (the NREL gearbox's 13 meshes): a 20-colour palette, so the branch
        # curves (whose markers and line styles say up/down or stable/unstable) stay apart too
        palette = COLORS if len(elements) <= len(COLORS) else tuple(plt.get_cmap("tab20").colors)
        for k, el in enumerate(elements):
            color = palette[k % len(palette)]
            y = ds[measure].sel({DEFINITIONS[measure][0]: el})
            if _is_branch(ds):
                x, yy, st = ds["param"].values * fx, y.values * fy, ds["stable"].values.astype(bool)
                for i, j, stable in stability_runs(st):
                    ax.plot(x[i:j + 1], yy[i:j + 1], "-" if stable else "--", color=color, lw=1.6,
                            label=once(f"{el}, {'stable' if stable else 'unstable'} orbits"))
            elif "branch" in y.dims:
                for b, mk, ls in (("up", "^", "-"), ("down", "v", ":")):
                    yb = y.sel(branch=b)
                    ax.plot(ds[xname].values * fx, yb.values * fy, ls, marker=mk, ms=4, color=color, lw=0.9,
                            mfc="none" if b == "down" else color, label=once(f"{el}, sweep {b}"))
            else:
                style = (k // len(palette)) % len(MARKERS)
                ax.plot(ds[xname].values * fx, y.values * fy, ls=LINES[style], marker=MARKERS[style], ms=3,
                        color=color, lw=1.0, label=once(f"{el}" + (", sweep" if len(stores) > 1 else "")))
    xlab = label(p, key) if p is not None else key
    if p is not None and key in SPEED_KEYS and isinstance(p, System) and natural:
        _mark_crossings(ax, p)
    ax.set_xlabel(xlab)
    ax.set_ylabel(f"{_SHORT.get(measure, measure)} ({shown})")
    ax.grid(alpha=0.3)
    plain_ticks(ax)
    handles, names = ax.get_legend_handles_labels()
    ax.legend(handles, names, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=min(4, len(names)),
              frameon=False)
    model = stores[0].attrs.get("model", "")
    what = "gear train" if model == "train" else f"model {model}"
    ax.set_title(f"{_SHORT.get(measure, measure)} against {xlab.split(' (')[0]} ({what})", fontsize=10)
    fig.tight_layout()
    return fig


def crossings(system: System, lo: float, hi: float) -> list[tuple[float, float, float]]:
    """(speed in r/min, natural frequency in Hz, mesh order) where a mesh order of the reference
    speed meets a natural frequency of the train (`geardyn.modes`) between `lo` and `hi` r/min."""
    m = train_modes(system)
    orders = sorted({round(float(o), 9) for o in m.mesh_orders if o > 0})
    out = []
    grid = np.linspace(lo, hi, 201) if m.speed_dependent else None
    for order in orders:
        if grid is None:
            for f in np.asarray(m.frequencies_hz, dtype=float):
                rpm = 60.0 * f / order
                if f > 0 and lo <= rpm <= hi:
                    out.append((rpm, float(f), order))
            continue
        freqs = np.array([m.frequencies_at(r) for r in grid])
        g = freqs - order * grid[:, None] / 60.0
        for i in range(freqs.shape[1]):
            for a in np.flatnonzero(np.sign(g[:-1, i]) * np.sign(g[1:, i]) < 0):
                t = g[a, i] / (g[a, i] - g[a + 1, i])
                rpm = grid[a] + t * (grid[a + 1] - grid[a])
                out.append((float(rpm), float(order * rpm / 60.0), order))
    return sorted(out)


def _mark_crossings(ax, system: System) -> None:
    lo, hi = ax.get_xlim()
    marks = crossings(system, lo, hi)
    for k, (rpm, f, order) in enumerate(marks):
        ax.axvline(rpm, color="0.55", lw=0.8, ls="-.", zorder=0,
                   label="mesh order meets a natural frequency" if k == 0 else None)
        # below the curves (zorder 1): the label's white box never hides the data
        ax.annotate(f"{f:.0f} Hz = {order:.3g}x", (rpm, 0.98), xycoords=("data", "axes fraction"), xytext=(2, 0),
                    textcoords="offset points", fontsize=6, color="0.35", va="top", ha="left", rotation=90, zorder=1,
                    bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8})
    ax.set_xlim(lo, hi)


def plot_response(stores: Sequence, out: str | Path, *, measure: str = "dynamic_factor",
                  select: Sequence[str] | None = None, overwrite: bool = False) -> Path:
    """Writes the response-curve figure of `measure` over `stores` (sweep Datasets and
    continuation branches) to `out` (atomically; an existing geardyn figure is replaced only
    with `overwrite=True`)."""
    out = check_output(out, "figure", overwrite)
    fig = response_axes(list(stores), measure, select=select)
    save_figure(fig, out, dpi=120, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)
    return out


__all__ = ["plot_response", "response_axes", "crossings", "MEASURES"]
