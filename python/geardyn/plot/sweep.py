"""Figures of sweeps: bifurcation diagram, 3-D waterfall spectrum, classification map.

Colours and labels come from `geardyn.plot.style`: one colour per motion class in
every plot, every axis with its quantity and unit (displacements in um), named
from the parameters stored with the sweep (a gear train's key paths and meshes)."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap, Normalize  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from ..atomic import check_output, save_figure  # noqa: E402
from ..analysis.analyze import series_resolution  # noqa: E402
from ..analysis.drift import SPEED_KEYS  # noqa: E402
from ..errors import ParameterError  # noqa: E402
from ..model import params_of  # noqa: E402
from ..sweep.spec import swept_dims  # noqa: E402
from ..system.system import System  # noqa: E402
from . import style as S  # noqa: E402
from .style import BRANCH_MARKERS, MOTION_COLORS, MOTION_NAMES  # noqa: E402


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
    """Poincare points of `coord` against the swept parameter (one-parameter sweeps),
    coloured by motion class; the branches of a follow sweep differ by marker."""
    spec = _spec(ds)
    if len(spec["params"]) != 1:
        raise ParameterError("a bifurcation diagram needs a one-parameter sweep (use kind 'map' for grids)")
    name, dim = spec["params"][0], swept_dims(ds)[0]  # the key names the label, its identifier the dimension
    coord = _coord(ds, coord)
    kx, _ = S.scale(ds, name)
    ky, _ = S.scale(ds, coord)
    ax = ax or plt.figure(figsize=(7.5, 4.8)).gca()
    branches = list(ds["branch"].values) if "branch" in ds.dims else [None]
    handles = {}
    n_samples = ds.sizes.get("sample", 1)
    ms = 2.5 if n_samples <= 60 else 1.6
    for br in branches:
        sub = ds.sel(branch=br) if br is not None else ds
        x = sub[dim].values
        pts = sub["poincare"].sel(coord=coord).values  # (param, sample)
        mot = sub["motion"].values
        marker = BRANCH_MARKERS.get(str(br), "o") if br is not None else "o"
        for code in np.unique(mot):
            sel = mot == code
            xs = np.repeat(x[sel], pts.shape[1])
            color = MOTION_COLORS.get(int(code), S.OTHER_COLOR) if colored else "0.3"
            h = ax.plot(kx * xs, ky * pts[sel].ravel(), linestyle="none", color=color, marker=marker,
                        ms=ms if marker == "o" else ms + 1.5, mew=0.6 if marker == "x" else 0, alpha=0.7)[0]
            handles.setdefault((int(code), br), h)
    _at_rest_axis(ds, spec, coord, ky, ax)
    ax.set_xlabel(S.label(ds, name))
    ax.set_ylabel(S.label(ds, coord, "Poincare points of"))
    ax.set_title("Bifurcation diagram")
    labels = [MOTION_NAMES.get(c, "?") + (f", branch {br}" if br is not None else "") for c, br in handles]
    leg = ax.legend(list(handles.values()), labels, markerscale=2.5, fontsize=8, loc="upper left",
                    bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, title="motion")
    for h in leg.legend_handles:
        h.set_alpha(1)
    S.plain_ticks(ax)
    ax.grid(alpha=0.3)
    return ax


def _at_rest_axis(ds, spec: dict, coord: str, ky: float, ax) -> None:
    """Where every Poincare point of `coord` lies within the integration's resolution
    (`series_resolution` at the sweep's loosest tolerance: a train that nothing excites, whose
    points are its round-off), the axis spans that resolution about them and says so, instead
    of spreading the round-off (1e-10 um) over the whole height as if it were motion."""
    pts = np.asarray(ds["poincare"].sel(coord=coord).values, dtype=float)
    pts = pts[np.isfinite(pts)]
    if not pts.size:
        return
    rtol = max(float(spec.get("rtol") or 1e-9), float(spec.get("fast_rtol") or 0.0))
    res = series_resolution(params_of(ds), coord, pts, rtol)
    if not (res > 0 and np.ptp(pts) <= res):
        return
    mid = 0.5 * (float(pts.min()) + float(pts.max()))
    ax.set_ylim(ky * (mid - res), ky * (mid + res))
    unit = S.scale(ds, coord)[1]
    ax.text(0.02, 0.04, f"every point within the integration's resolution (+-{ky * res:.3g} {unit}): {coord} does not "
                        f"move (spread {ky * np.ptp(pts):.2g} {unit})", transform=ax.transAxes, fontsize=8, va="bottom")


def waterfall(ds, coord: str | None = None, ax=None, *, max_lines: int = 60):
    """3-D amplitude spectrum over frequency and the swept parameter (paper Fig. 5a
    style); each line coloured by the swept value, with a colourbar."""
    spec = _spec(ds)
    if len(spec["params"]) != 1 or "amplitude" not in ds or ds["amplitude"].size == 0:
        raise ParameterError("a waterfall needs a one-parameter sweep with spectra")
    name, dim = spec["params"][0], swept_dims(ds)[0]
    coord = _coord(ds, coord)
    kx, _ = S.scale(ds, name)
    ka, _ = S.scale(ds, coord)
    sub = ds.sel(branch="up") if "branch" in ds.dims else ds
    fdim = "frequency" if "frequency" in sub.dims else "order"
    f = sub[fdim].values
    amp = ka * sub["amplitude"].sel(coord=coord).values  # (param, f)
    x = kx * sub[dim].values
    step = max(1, len(x) // max_lines)
    if ax is None:
        fig = plt.figure(figsize=(8.5, 5.8))
        ax = fig.add_subplot(projection="3d")
    norm = Normalize(vmin=float(x.min()), vmax=float(x.max()) if x.max() > x.min() else float(x.min()) + 1.0)
    cmap = plt.cm.viridis
    for i in range(0, len(x), step):
        ax.plot(f, np.full_like(f, x[i]), amp[i], lw=0.6, color=cmap(norm(x[i])))
    ax.set_xlabel(S.frequency_label(ds) if fdim == "frequency" else "order of f_r (dimensionless)", labelpad=6)
    ax.set_ylabel(S.label(ds, name), labelpad=6)
    ax.set_zlabel(S.label(ds, coord, "amplitude of"), labelpad=8)
    S.plain_ticks(ax, "x", "y", "z")
    ax.xaxis.set_major_locator(MaxNLocator(5))  # tick labels on a slanted axis need room
    ax.yaxis.set_major_locator(MaxNLocator(5))
    ax.set_title("3-D frequency spectrum")
    ax.view_init(elev=28, azim=-60)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    ax.figure.colorbar(sm, ax=ax, shrink=0.55, pad=0.2, label=S.label(ds, name, "swept"))
    return ax


def classification_map(ds, ax=None):
    """Motion type over a two-parameter grid (numbers in cells: the period n)."""
    spec = _spec(ds)
    if len(spec["params"]) != 2:
        raise ParameterError("a classification map needs a two-parameter sweep")
    a, b = spec["params"]
    da, db = swept_dims(ds)
    ka, _ = S.scale(ds, a)
    kb, _ = S.scale(ds, b)
    m = ds["motion"].transpose(da, db).values
    ax = ax or plt.figure(figsize=(7.2, 5)).gca()
    codes = sorted(MOTION_COLORS)  # every class of the store's motion codes, -1 (failed) first
    cmap = ListedColormap([MOTION_COLORS.get(k, S.OTHER_COLOR) for k in range(codes[0], codes[-1] + 1)])
    ax.pcolormesh(kb * ds[db].values, ka * ds[da].values, m, cmap=cmap, vmin=codes[0] - 0.5, vmax=codes[-1] + 0.5,
                  shading="nearest")
    per = ds["period"].transpose(da, db).values
    for i, va in enumerate(ds[da].values):
        for j, vb in enumerate(ds[db].values):
            if m[i, j] == 0 and per[i, j] > 0:
                ax.text(kb * vb, ka * va, str(per[i, j]), ha="center", va="center", fontsize=7, color="white")
    ax.set_xlabel(S.label(ds, b))
    ax.set_ylabel(S.label(ds, a))
    order = [k for k in codes if k >= 0] + [k for k in codes if k < 0]
    present = [k for k in order if (m == k).any()] or [k for k in order if k >= 0]
    ax.legend(handles=[Patch(color=MOTION_COLORS[k], label=MOTION_NAMES[k]) for k in present], fontsize=8,
              loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, title="motion")
    S.plain_ticks(ax)
    ax.set_title("Motion type (numbers: period n)")
    return ax


def operating_point_text(ds) -> str:
    """The fixed operating point of a sweep for a figure title ("800 r/min", a train's
    "motor 1500 r/min"), or "" when the speed is swept or the model has none (dimensionless SDOF)."""
    try:
        p = params_of(ds)
    except (ValueError, tomllib.TOMLDecodeError):
        return ""
    speed = getattr(p, "speed_rpm", None)
    if speed is None or any(k in _spec(ds).get("params", ()) for k in SPEED_KEYS):
        return ""
    body = p.value("speed.body") + " " if isinstance(p, System) else ""
    return f"{body}{float(speed):g} r/min"


def sweep_axes(ds, kind: str, coord: str | None = None):
    """The axes of one figure of a sweep dataset, titled with its operating point."""
    if kind == "bifurcation":
        ax = bifurcation(ds, coord)
    elif kind == "waterfall":
        ax = waterfall(ds, coord)
    elif kind == "map":
        ax = classification_map(ds)
    else:
        raise ParameterError(f"invalid figure kind {kind!r}: allowed 'bifurcation', 'waterfall', 'map'")
    point = operating_point_text(ds)
    if point:
        ax.set_title(f"{ax.get_title()}, {point}")
    return ax


def plot_sweep(ds, kind: str, out: str | Path, coord: str | None = None, *, overwrite: bool = False) -> Path:
    """Writes one figure of a sweep dataset to `out` (atomically; an existing geardyn
    figure is replaced only with `overwrite=True`)."""
    ax = sweep_axes(ds, kind, coord)
    fig = ax.figure
    out = check_output(out, "figure", overwrite)
    save_figure(fig, out, dpi=120, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)
    return out


__all__ = ["bifurcation", "waterfall", "classification_map", "plot_sweep", "MOTION_COLORS", "MOTION_NAMES"]
