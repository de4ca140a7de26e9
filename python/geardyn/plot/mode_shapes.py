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
not on a shaft and are not drawn (the mode table lists them).

A reduced beam shaft (`modes = N`) is drawn along its whole length: every node's displacement
from the kept nodes and the modal coordinates through the reduction's `T`
(`geardyn.rotor.shaft_displacements`), the kept nodes (the train's DOFs) marked; on a shaft
without a reduction every node is kept and marked. The kinetic share of a modal coordinate
counts as lateral or torsional by the fixed-interface mode it stands for (the DOFs its column
of `T` moves)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
import numpy as np  # noqa: E402

from ..atomic import check_output, save_figure  # noqa: E402
from ..errors import ParameterError  # noqa: E402
from ..analysis.modes import WHIRL_TOL, Modes  # noqa: E402
from ..rotor.expansion import ShaftExpansion, shaft_expansions  # noqa: E402
from . import style as S  # noqa: E402

#: The most modes one figure draws (one row each).
MAX_SHAPES = 12
#: The modes drawn when none are named: the lowest elastic ones, this many.
DEFAULT_SHAPES = 6

#: In the damped shapes a panel (lateral or torsion) whose DOFs hold at most this fraction of the
#: mode's kinetic energy is drawn as still: the eigensolver's round-off (1e-31 to 1e-28 of a lateral
#: mode's energy in the torsion of a shaft without a mesh, measured), not a motion to scale up to 1.
TORSION_FLOOR = 1e-12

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

    def title(i: int, share: float) -> str:
        whirl = f", {m.whirl[i]} whirl" if m.gyroscopic and m.whirl[i] else ""
        return (f"mode {i}: {m.frequencies_hz[i]:.6g} Hz{whirl} (kinetic energy {100 * share:.0f} % lateral, "
                f"{100 * (1 - share):.0f} % other)")

    at = f" at {m.reference_rpm:g} r/min of {m.reference}" if m.gyroscopic else ""
    return _shape_figure(m.shapes, m.dofs, m.kinetic_shares, which, where, title,
                         f"Mode shapes along the beam shafts{at} (solid x, dashed y; band: amplitude |x|, |y|)",
                         expansions=shaft_expansions(system))


def damped_mode_shape_axes(d: Any, system: Any, modes: Sequence[int] | None = None):
    """Draws the damped modes' shapes (`geardyn.analysis.damped.damped_modes(system)`; `modes`
    indices into it, default the lowest `DEFAULT_SHAPES`) along the beam shafts of `system` and
    returns the figure: in each lateral panel the real parts of x (solid) and y (dashed) at the
    instant the DOF of largest kinetic share peaks (its phase 0), the band the amplitude |x|, |y|
    (the orbit's reach in each plane), each node's marker filled where its orbit turns forward,
    open where backward (a cross where planar), and a dotted vertical where the sense changes
    between two nodes (`DampedModes.whirl_changes`). The title of each row gives the damped
    frequency, the growth rate and the whirl named at the node of largest amplitude."""
    where = beam_positions(system)
    if not where:
        raise ParameterError("a mode-shape plot along the shafts needs a beam shaft ([[shaft]] kind = \"beam\"); "
                             "this train has none (its damped mode table lists the whirl and the dominant DOF)")
    if d.shapes is None:
        raise ParameterError("the damped mode shapes need the modes' shapes: geardyn.analysis.damped.damped_modes(system)")
    which = _checked(d, modes)

    def title(i: int, share: float) -> str:
        whirl = f", {d.whirl[i]} whirl{' (mixed)' if d.mixed[i] else ''}" if d.whirl[i] else ""
        grows = " (grows)" if d.growth_rate[i] > 0 else ""
        return (f"mode {i}: {d.frequency_hz[i]:.6g} Hz, growth rate {d.growth_rate[i]:.3g} 1/s{grows}{whirl} "
                f"(kinetic energy {100 * share:.0f} % lateral)")

    def marks(ax, i: int, shaft: str, c: str, kept: np.ndarray, z: np.ndarray, v: np.ndarray, color: str) -> None:
        # the whirl at every node of the shaft (`DampedModes.shaft_whirl`), marked at the kept ones
        if d.expansions and shaft in d.expansions:
            r = d.shaft_whirl(i, shaft)[1][kept]
        else:
            ratio = dict(zip(d.points, d.point_whirl_ratios[i]))
            r = np.array([ratio.get(f"{shaft}.node{j}", 0.0) for j in kept])
        z, v = z[kept], v[kept]
        for on, face, mk in ((r > WHIRL_TOL, color, "o"), (r < -WHIRL_TOL, "white", "o"),
                             (np.abs(r) <= WHIRL_TOL, color, "x")):
            if np.any(on):
                ax.plot(z[on], v.real[on], ls="none", marker=mk, ms=4.5, mfc=face, mec=color, mew=1.0, zorder=3)
        if c == "x":
            for sh, zc in d.whirl_changes(i):
                if sh == shaft:
                    ax.axvline(zc, color=color, lw=0.9, ls=":", zorder=1)

    at = f" at {d.reference_rpm:g} r/min of {d.reference}" if d.reference else ""
    keys = [(Line2D([], [], ls="none", marker="o", ms=4.5, mfc="0.3", mec="0.3"), "node whirls forward"),
            (Line2D([], [], ls="none", marker="o", ms=4.5, mfc="white", mec="0.3"), "node whirls backward"),
            (Line2D([], [], ls="none", marker="x", ms=4.5, mec="0.3"), "planar orbit"),
            (Line2D([], [], ls=":", color="0.3", lw=0.9), "whirl sense changes")]
    return _shape_figure(d.shapes, d.dofs, d.kinetic_shares, which, where, title,
                         f"Damped mode shapes along the beam shafts{at}\n(solid x, dashed y: the real parts, the DOF "
                         "of largest kinetic share at phase 0; band: amplitude |x|, |y|)",
                         marks=marks, marker=None, keys=keys, floor=TORSION_FLOOR,
                         expansions=d.expansions or shaft_expansions(system))


def _shape_figure(shapes: np.ndarray, dofs: Sequence[str], kinetic_shares: np.ndarray, which: list[int],
                  where: dict[str, np.ndarray], title, suptitle: str, *, marks=None, marker: str | None = "o",
                  keys: Sequence = (), floor: float = 0.0, expansions: Mapping[str, ShaftExpansion] | None = None):
    """The figure of `mode_shape_axes` for the shapes (n_dof x n) of the modes `which`: `title(i,
    lateral kinetic share)` each row's, `marks(ax, i, shaft, plane, kept, z, values, colour)`
    drawn on each lateral curve (`kept` the indices of the kept nodes among the shaft's), `keys`
    (handle, label) added to the legend; a panel whose DOFs hold at most `floor` of the mode's
    kinetic energy is drawn as still (round-off). Each beam shaft of `expansions` (by name) is
    drawn at every node, its kept nodes marked."""
    ex = {name: e for name, e in (expansions or {}).items() if name in where}
    # every node of each shaft for the modes drawn: (len(which), nodes, node DOFs)
    along = {name: e.expand(np.asarray(shapes)[:, which].T, dofs, absent=set(e.block) - set(dofs))
             for name, e in ex.items()}
    kind = {lab: "lateral" if q in ("x", "y", "rx", "ry") else q for lab in dofs for q in [lab.rsplit(".", 1)[-1]]}
    for e in ex.values():
        kind.update(e.modal_kinds())
    lateral = [k for k, d in enumerate(dofs) if kind[d] == "lateral"]
    shaft_dofs = {d for e in ex.values() for d in e.block}
    lat_dofs = [k for k, d in enumerate(dofs) if d in shaft_dofs and kind[d] == "lateral" and
                d.rsplit(".", 1)[-1] not in ("rx", "ry")]
    tor_dofs = [k for k, d in enumerate(dofs) if d in shaft_dofs and kind[d] == "th"]
    reduced = any(e.reduced for e in ex.values())
    fig, axes = plt.subplots(len(which), 2, figsize=(10.0, 2.3 * len(which) + 0.8), squeeze=False,
                             gridspec_kw={"width_ratios": [3, 2]})
    for row, i in enumerate(which):
        col = {name: a[row] for name, a in along.items()}
        lat = max((float(np.max(np.abs(q[:, e.dofs.index(c)]))) for name, e in ex.items() for q in [col[name]]
                   for c in ("x", "y") if c in e.dofs), default=0.0)
        tor = max((float(np.max(np.abs(q[:, e.dofs.index("th")]))) for name, e in ex.items() for q in [col[name]]
                   if "th" in e.dofs), default=0.0)
        if floor > 0:
            lat_k = sum(kinetic_shares[i, k] for k in lat_dofs)
            tor_k = sum(kinetic_shares[i, k] for k in tor_dofs)
            lat, tor = (lat if lat_k > floor else 0.0), (tor if tor_k > floor else 0.0)
        ax_l, ax_t = axes[row]
        for n, (shaft, e) in enumerate(ex.items()):
            color = _COLORS[n % len(_COLORS)]
            z, q, kept = e.positions, col[shaft], np.asarray(e.kept)
            for c, ls in (("x", "-"), ("y", "--")):
                if c not in e.dofs or lat == 0:
                    continue
                v = q[:, e.dofs.index(c)] / lat
                ax_l.plot(z, v.real, color=color, ls=ls, marker=marker, markevery=list(kept), ms=3, lw=1.2,
                          label=f"{shaft} {c}")
                if np.iscomplexobj(v) and np.any(v.imag):
                    ax_l.fill_between(z, -np.abs(v), np.abs(v), color=color, alpha=0.07, lw=0)
                if marks is not None:
                    marks(ax_l, i, shaft, c, kept, z, v, color)
            if "th" in e.dofs and tor > 0:
                v = q[:, e.dofs.index("th")] / tor
                ax_t.plot(z, v.real, color=color, marker="o", markevery=list(kept), ms=3, lw=1.2, label=f"{shaft} th")
        share = float(np.sum(kinetic_shares[i, lateral])) if lateral else 0.0
        ax_l.set_title(title(i, share), fontsize=9, loc="left")
        for ax, what in ((ax_l, "lateral x, y / max |x, y| (-)"), (ax_t, "torsion th / max |th| (-)")):
            ax.axhline(0.0, color="0.7", lw=0.6, zorder=0)
            ax.set_ylim(-1.1, 1.1)
            ax.set_ylabel(what, fontsize=8)
            S.plain_ticks(ax)
        if lat == 0:
            ax_l.text(0.5, 0.5, "no lateral motion on the shafts", transform=ax_l.transAxes, ha="center", fontsize=8)
        if tor == 0:
            ax_t.text(0.5, 0.5, "no torsion on the shafts", transform=ax_t.transAxes, ha="center", fontsize=8)
        if floor > 0:  # an empty panel over the shafts' length as well
            for ax in (ax_l, ax_t):
                ax.set_xlim(*ax_l.get_xlim())
    for ax in axes[-1]:
        ax.set_xlabel("axial position along the shaft from its node 0 (m)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    h2, l2 = axes[0][1].get_legend_handles_labels()
    if reduced:
        keys = [(Line2D([], [], ls="none", marker="o", ms=4.5, mfc="0.3", mec="0.3"),
                 "kept node (condensed nodes: the line between)")] + list(keys) if marker else list(keys)
        suptitle += "\nreduced shafts at every node, expanded from the kept nodes (marked) and modal coordinates"
    h2, l2 = h2 + [h for h, _ in keys], l2 + [lab for _, lab in keys]
    fig.suptitle(suptitle, fontsize=10)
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


def plot_damped_mode_shapes(d: Any, system: Any, out: str | Path, modes: Sequence[int] | None = None, *,
                            overwrite: bool = False) -> Path:
    """Writes the damped mode-shape figure (`damped_mode_shape_axes`) to `out` (PNG, atomically;
    an existing geardyn figure is replaced only with `overwrite=True`)."""
    out = check_output(out, "figure", overwrite)
    fig = damped_mode_shape_axes(d, system, modes)
    save_figure(fig, out, dpi=110)
    plt.close(fig)
    return out


__all__ = ["MAX_SHAPES", "DEFAULT_SHAPES", "beam_positions", "default_shapes", "mode_shape_axes", "plot_mode_shapes",
           "damped_mode_shape_axes", "plot_damped_mode_shapes"]
