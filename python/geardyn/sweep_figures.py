"""Figures of sweeps: bifurcation diagram, 3-D waterfall spectrum, classification map."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .errors import ParameterError  # noqa: E402

MOTION_COLORS = {0: "tab:blue", 1: "tab:green", 2: "tab:red", -1: "black"}
MOTION_NAMES = {0: "periodic", 1: "quasi-periodic", 2: "chaotic", -1: "failed"}


def _spec(ds) -> dict:
    return json.loads(ds.attrs["spec_json"])


def _coord(ds, coord):
    coords = list(ds["coord"].values)
    if coord is None:
        return coords[0]
    if coord not in coords:
        raise ParameterError(f"invalid coordinate '{coord}': the sweep sampled {', '.join(coords)}")
    return coord


def bifurcation(ds, coord: str | None = None, ax=None, *, colored: bool = True):
    """Poincare points of `coord` against the swept parameter (one-parameter sweeps)."""
    spec = _spec(ds)
    if len(spec["params"]) != 1:
        raise ParameterError("a bifurcation diagram needs a one-parameter sweep (use kind 'map' for grids)")
    name = spec["params"][0]
    coord = _coord(ds, coord)
    ax = ax or plt.figure(figsize=(7, 4.5)).gca()
    branches = ds["branch"].values if "branch" in ds.dims else [None]
    for br in branches:
        sub = ds.sel(branch=br) if br is not None else ds
        x = sub[name].values
        pts = sub["poincare"].sel(coord=coord).values  # (param, sample)
        mot = sub["motion"].values
        for code in np.unique(mot):
            sel = mot == code
            xs = np.repeat(x[sel], pts.shape[1])
            label = MOTION_NAMES.get(int(code), "?") + (f" ({br})" if br is not None else "")
            color = MOTION_COLORS.get(int(code), "gray") if colored and br is None else None
            ax.plot(xs, pts[sel].ravel(), linestyle="none", color=color, marker=".", ms=1.5 if br is None else 2.5,
                    label=label, alpha=0.8 if br is None else 0.5)
    ax.set_xlabel(name)
    ax.set_ylabel(f"{coord} at the Poincare section")
    ax.set_title("Bifurcation diagram")
    leg = ax.legend(markerscale=8, fontsize=8, loc="best")
    for h in leg.legend_handles:
        h.set_alpha(1)
    ax.grid(alpha=0.3)
    return ax


def waterfall(ds, coord: str | None = None, ax=None, *, max_lines: int = 60):
    """3-D amplitude spectrum over frequency and the swept parameter (paper Fig. 5a style)."""
    spec = _spec(ds)
    if len(spec["params"]) != 1 or "amplitude" not in ds or ds["amplitude"].size == 0:
        raise ParameterError("a waterfall needs a one-parameter sweep with spectra")
    name = spec["params"][0]
    coord = _coord(ds, coord)
    sub = ds.sel(branch="up") if "branch" in ds.dims else ds
    fdim = "frequency" if "frequency" in sub.dims else "order"
    f = sub[fdim].values
    amp = sub["amplitude"].sel(coord=coord).values  # (param, f)
    x = sub[name].values
    step = max(1, len(x) // max_lines)
    if ax is None:
        fig = plt.figure(figsize=(8, 5.5))
        ax = fig.add_subplot(projection="3d")
    peak = np.nanmax(amp) if np.isfinite(amp).any() else 1.0
    exp = int(np.floor(np.log10(peak))) if peak > 0 else 0
    for i in range(0, len(x), step):
        ax.plot(f, np.full_like(f, x[i]), amp[i] / 10.0**exp, lw=0.6, color=plt.cm.viridis(i / max(len(x) - 1, 1)))
    ax.set_xlabel("frequency (Hz)" if fdim == "frequency" else "order of f_r")
    ax.set_ylabel(name)
    ax.set_zlabel(f"amplitude of {coord} (x 1e{exp})", labelpad=6)
    ax.set_title("3-D frequency spectrum")
    ax.view_init(elev=28, azim=-60)
    return ax


def classification_map(ds, ax=None):
    """Motion type over a two-parameter grid."""
    spec = _spec(ds)
    if len(spec["params"]) != 2:
        raise ParameterError("a classification map needs a two-parameter sweep")
    a, b = spec["params"]
    m = ds["motion"].transpose(a, b).values
    ax = ax or plt.figure(figsize=(6, 5)).gca()
    from matplotlib.colors import ListedColormap

    cmap = ListedColormap([MOTION_COLORS[k] for k in (-1, 0, 1, 2)])
    ax.pcolormesh(ds[b].values, ds[a].values, m, cmap=cmap, vmin=-1.5, vmax=2.5, shading="nearest")
    per = ds["period"].transpose(a, b).values
    for i, va in enumerate(ds[a].values):
        for j, vb in enumerate(ds[b].values):
            if m[i, j] == 0 and per[i, j] > 0:
                ax.text(vb, va, str(per[i, j]), ha="center", va="center", fontsize=7, color="white")
    ax.set_xlabel(b)
    ax.set_ylabel(a)
    from matplotlib.patches import Patch

    ax.legend(handles=[Patch(color=MOTION_COLORS[k], label=MOTION_NAMES[k]) for k in (0, 1, 2)], fontsize=8, loc="best")
    ax.set_title("Motion type (numbers: period n)")
    return ax


def plot_sweep(ds, kind: str, out: str | Path, coord: str | None = None, *, overwrite: bool = False) -> Path:
    """Writes one figure of a sweep dataset to `out` (atomically; an existing geardyn
    figure is replaced only with `overwrite=True`)."""
    if kind == "bifurcation":
        ax = bifurcation(ds, coord)
    elif kind == "waterfall":
        ax = waterfall(ds, coord)
    elif kind == "map":
        ax = classification_map(ds)
    else:
        raise ParameterError(f"invalid figure kind {kind!r}: allowed 'bifurcation', 'waterfall', 'map'")
    fig = ax.figure
    fig.tight_layout()
    from .atomic import check_output, save_figure

    out = check_output(out, "figure", overwrite)
    save_figure(fig, out, dpi=120)
    plt.close(fig)
    return out
