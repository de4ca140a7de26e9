"""Mode shapes along the beam shafts of a gear train: for each chosen mode, the deflected
shape of every beam shaft against the axial position of its nodes, both lateral planes
(x solid, y dashed) on one axes and the torsion on a second.

A gyroscopic mode's shape is complex (`x(t) = Re(X e^(i omega t))`): the curves are the
real parts of its shape, phase-fixed by `geardyn.modes` (the DOF of largest kinetic share
real), so both planes are drawn at the instant that DOF peaks; the thin band is the
amplitude `|X|` (the orbit's reach in that plane at each node). Each panel is normalised
by the largest amplitude it draws: the lateral panel by the largest `|x|, |y|` over the
shafts, the torsion panel by the largest `|th|`, so the title states the mode's kinetic
share in the lateral and torsional DOFs (which panel carries the mode). Lumped bodies are
not on a shaft and are not drawn (the mode table lists them)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Sequence

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..atomic import check_output, save_figure  # noqa: E402
from ..errors import ParameterError  # noqa: E402
from ..analysis.modes import Modes  # noqa: E402
from . import style as S  # noqa: E402

#: The most modes one figure draws (one row each).
MAX_SHAPES = 12
#: The modes drawn when none are named: the lowest elastic ones, this many.
DEFAULT_SHAPES = 6

_NODE = re.compile(r"(.+)\.node(\d+)\.(x|y|rx|ry|th)")
_COLORS = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#8C8C00"]


def beam_positions(system: Any) -> dict[str, np.ndarray]:
    """Each beam shaft's node positions along its axis (m, node 0 at 0), by shaft name."""
    d = system.to_dict()
    return {e["name"]: np.concatenate([[0.0], np.cumsum([el["L"] for el in e["elements"]])])
            for e in d["shaft"] if e.get("kind") == "beam"}


def default_shapes(m: Modes, count: int = DEFAULT_SHAPES) -> list[int]:
    """The lowest `count` elastic modes (indices)."""
    return [i for i in range(len(m)) if not m.rigid[i]][:count]


def _checked(m: Modes, which: Sequence[int] | None) -> list[int]:
    if which is None:
        which = default_shapes(m)
    which = list(which)
    if not which:
        raise ParameterError("invalid modes: allowed at least one mode index")
    if len(which) > MAX_SHAPES:
        raise ParameterError(f"invalid modes: {len(which)} modes; allowed at most {MAX_SHAPES} in one figure")
    for i in which:
        if not (isinstance(i, (int, np.integer)) and not isinstance(i, bool) and 0 <= i < len(m)):
            raise ParameterError(f"invalid mode index {i!r}: allowed a whole number from 0 to {len(m) - 1}")
        if m.rigid[i]:
            raise ParameterError(f"invalid mode index {i}: mode {i} is a rigid-body mode (no deflected shape); "
                                 f"allowed an elastic mode, e.g. {default_shapes(m, 1)}")
    return which


def mode_shape_axes(m: Modes, system: Any, modes: Sequence[int] | None = None):
    """Draws the shapes of `modes` (indices into `m`; default: the lowest `DEFAULT_SHAPES`
    elastic ones) along the beam shafts of `system` (the train `m` was computed from) and
    returns the figure. A ParameterError for a train without beam shafts or a bad index."""
    where = beam_positions(system)
    if not where:
        raise ParameterError("a mode-shape plot along the shafts needs a beam shaft ([[shaft]] kind = \"beam\"); "
                             "this train has none (its mode table lists the shapes by DOF)")
    which = _checked(m, modes)
    rows: dict[str, dict[str, dict[int, int]]] = {}
    for k, dof in enumerate(m.dofs):
        hit = _NODE.fullmatch(dof)
        if hit and hit.group(1) in where:
            rows.setdefault(hit.group(1), {}).setdefault(hit.group(3), {})[int(hit.group(2))] = k
    fig, axes = plt.subplots(len(which), 2, figsize=(10.0, 2.3 * len(which) + 0.8), squeeze=False,
                             gridspec_kw={"width_ratios": [3, 2]})
    lateral = [k for k, d in enumerate(m.dofs) if d.rsplit(".", 1)[-1] in ("x", "y", "rx", "ry")]
    for row, i in enumerate(which):
        phi = np.asarray(m.shapes[:, i])
        lat = max((abs(phi[k]) for s in rows.values() for c in ("x", "y") for k in s.get(c, {}).values()),
                  default=0.0)
        tor = max((abs(phi[k]) for s in rows.values() for k in s.get("th", {}).values()), default=0.0)
        ax_l, ax_t = axes[row]
        for n, (shaft, dofs) in enumerate(rows.items()):
            color = _COLORS[n % len(_COLORS)]
            for c, ls in (("x", "-"), ("y", "--")):
                nodes = sorted(dofs.get(c, {}))
                if not nodes or lat == 0:
                    continue
                z = where[shaft][nodes]
                v = phi[[dofs[c][j] for j in nodes]] / lat
                ax_l.plot(z, v.real, color=color, ls=ls, marker="o", ms=3, lw=1.2, label=f"{shaft} {c}")
                if np.iscomplexobj(v) and np.any(v.imag):
                    ax_l.fill_between(z, -np.abs(v), np.abs(v), color=color, alpha=0.07, lw=0)
            nodes = sorted(dofs.get("th", {}))
            if nodes and tor > 0:
                v = phi[[dofs["th"][j] for j in nodes]] / tor
                ax_t.plot(where[shaft][nodes], v.real, color=color, marker="o", ms=3, lw=1.2, label=f"{shaft} th")
        share = float(np.sum(m.kinetic_shares[i, lateral])) if lateral else 0.0
        whirl = f", {m.whirl[i]} whirl" if m.gyroscopic and m.whirl[i] else ""
        ax_l.set_title(f"mode {i}: {m.frequencies_hz[i]:.6g} Hz{whirl} (kinetic energy {100 * share:.0f} % lateral, "
                       f"{100 * (1 - share):.0f} % other)", fontsize=9, loc="left")
        for ax, what in ((ax_l, "lateral x, y / max |x, y| (-)"), (ax_t, "torsion th / max |th| (-)")):
            ax.axhline(0.0, color="0.7", lw=0.6, zorder=0)
            ax.set_ylim(-1.1, 1.1)
            ax.set_ylabel(what, fontsize=8)
            S.plain_ticks(ax)
        if lat == 0:
            ax_l.text(0.5, 0.5, "no lateral motion on the shafts", transform=ax_l.transAxes, ha="center", fontsize=8)
        if tor == 0:
            ax_t.text(0.5, 0.5, "no torsion on the shafts", transform=ax_t.transAxes, ha="center", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("axial position along the shaft from its node 0 (m)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    h2, l2 = axes[0][1].get_legend_handles_labels()
    at = f" at {m.reference_rpm:g} r/min of {m.reference}" if m.gyroscopic else ""
    fig.suptitle(f"Mode shapes along the beam shafts{at} (solid x, dashed y; band: amplitude |x|, |y|)",
                 fontsize=10)
    fig.legend(handles + h2, labels + l2, loc="lower center", ncol=min(6, len(labels) + len(l2)), fontsize=7.5,
               frameon=False, bbox_to_anchor=(0.5, 0.0))
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    return fig


def plot_mode_shapes(m: Modes, system: Any, out: str | Path, modes: Sequence[int] | None = None, *,
                     overwrite: bool = False) -> Path:
    """Writes the mode-shape figure (`mode_shape_axes`) to `out` (PNG, atomically; an existing
    geardyn figure is replaced only with `overwrite=True`)."""
    out = check_output(out, "figure", overwrite)
    fig = mode_shape_axes(m, system, modes)
    save_figure(fig, out, dpi=110)
    plt.close(fig)
    return out


__all__ = ["MAX_SHAPES", "DEFAULT_SHAPES", "beam_positions", "default_shapes", "mode_shape_axes", "plot_mode_shapes"]
