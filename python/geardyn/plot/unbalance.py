"""The unbalance response figure: each chosen point's largest displacement (the major
semi-axis of its orbit, m) against the reference speed (r/min) on a logarithmic axis, the
critical speeds found from the response marked; optionally a second panel with the phase of
the points' x displacement (deg) at the first excitation frequency."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..atomic import check_output, save_figure  # noqa: E402
from ..errors import ParameterError  # noqa: E402
from ..analysis.unbalance import UnbalanceResponse  # noqa: E402

#: Line colours (Okabe-Ito, colour-blind safe).
_COLORS = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#8C8C00"]

#: Most points one figure draws.
MAX_POINTS = 8


def default_points(resp: UnbalanceResponse, count: int = 4) -> list[str]:
    """The points whose largest major semi-axis over the speeds is largest (at most `count`)."""
    top = sorted(resp.points, key=lambda p: -float(np.max(resp.major(p))))
    return top[:count]


def _checked(resp: UnbalanceResponse, nodes: Sequence[str] | None) -> list[str]:
    if nodes is None:
        return default_points(resp)
    nodes = list(nodes)
    if not 1 <= len(nodes) <= MAX_POINTS:
        raise ParameterError(f"invalid nodes: {len(nodes)} given, allowed 1 to {MAX_POINTS} bodies or beam nodes")
    for n in nodes:
        if n not in resp.points:
            raise ParameterError(f"invalid node {n!r}: allowed a body or beam node with x, y DOFs "
                                 f"({', '.join(resp.points)})")
    return nodes


def unbalance_axes(resp: UnbalanceResponse, nodes: Sequence[str] | None = None, *, phase: bool = False):
    """The figure's axes (the amplitude axes; with `phase=True` a second panel below)."""
    nodes = _checked(resp, nodes)
    if phase:
        fig, (ax, axp) = plt.subplots(2, 1, figsize=(7.5, 6.0), sharex=True, height_ratios=(2, 1))
    else:
        fig, ax = plt.subplots(figsize=(7.5, 4.5))
        axp = None
    s = resp.speeds_rpm
    for k, p in enumerate(nodes):
        a = resp.major(p)
        keep = a > 0
        ax.semilogy(s[keep], a[keep], color=_COLORS[k % len(_COLORS)], lw=1.4, label=p)
        if axp is not None:
            ix = resp.dofs.index(f"{p}.x")
            x = resp.amplitudes[:, 0, ix]
            ok = np.abs(x) > 0
            axp.plot(s[ok], np.degrees(np.angle(x[ok])), color=_COLORS[k % len(_COLORS)], lw=1.2)
    top = max(float(np.max(resp.major(p))) for p in nodes)
    if top > 0:  # six decades below the largest amplitude (the response at low speed falls as W^2)
        ax.set_ylim(bottom=max(ax.get_ylim()[0], 1e-6 * top))
    for rpm in resp.peaks_rpm:
        ax.axvline(rpm, color="0.55", lw=0.8, ls=":")
        ax.annotate(f"{rpm:.0f} r/min" if rpm >= 1000 else f"{rpm:.4g} r/min", (rpm, 0.02),
                    xycoords=("data", "axes fraction"), rotation=90, ha="right", va="bottom", fontsize=7.5,
                    color="0.35")
    ax.set_ylabel("orbit major semi-axis (m)")
    ex = "; ".join(f"{r:g}x: {', '.join(n)}" for r, n in zip(resp.orders, resp.excitations))
    ax.set_title(f"unbalance response ({ex})", fontsize=10)
    ax.legend(fontsize=8, loc="best")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    last = axp if axp is not None else ax
    if axp is not None:
        axp.set_ylabel("phase of x (deg)")
        axp.set_ylim(-180, 180)
        axp.set_yticks([-180, -90, 0, 90, 180])
        axp.grid(True, lw=0.3, alpha=0.5)
    last.set_xlabel(f"speed of {resp.reference} (r/min)")
    last.set_xlim(s[0], s[-1])
    fig.tight_layout()
    return ax


def plot_unbalance_response(resp: UnbalanceResponse, out: str | Path, nodes: Sequence[str] | None = None, *,
                            phase: bool = False, overwrite: bool = False) -> Path:
    """Writes the unbalance response figure of `resp` to `out` (PNG, atomically; an existing
    geardyn figure is replaced only with `overwrite=True`): the major semi-axis of each of
    `nodes` (bodies or beam nodes; default the four that move most) against the speed, log y;
    `phase=True` adds the phase of their x displacement."""
    out = check_output(out, "figure", overwrite)
    ax = unbalance_axes(resp, nodes, phase=phase)
    fig = ax.figure
    save_figure(fig, out, dpi=120, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)
    return out


__all__ = ["plot_unbalance_response", "unbalance_axes", "default_points"]
