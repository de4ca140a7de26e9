"""The Campbell diagram of a gear train: natural frequencies against the
reference speed (horizontal without carrier rotation: the linearised train has
no speed-dependent term, see `geardyn.modes`; curves, recomputed at every
speed, with it), the excitation lines through the origin (mesh frequencies, 1x
and 2x of each body's rotation) and the resonance speeds where they cross,
marked; speeds where a gyroscopic mode is unstable shaded. The frequency axis
runs up to the diagram's `fmax_hz` (by default 1.5 x the lower of the highest
excitation line at the top speed and the highest mode: every crossing inside),
linear or logarithmic; only the modes in range are drawn and labelled, the
labels right of the axes moved apart so that none overlaps another."""

from __future__ import annotations

import math
import re
from pathlib import Path

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402

from ..atomic import check_output, save_figure  # noqa: E402
from ..errors import ParameterError  # noqa: E402
from ..analysis.modes import Campbell, compact_elements  # noqa: E402
from . import style as S  # noqa: E402

#: Line colours of the excitations (Okabe-Ito, colour-blind safe; its yellow darkened to show on white); meshes solid, shaft orders dashed.
_COLORS = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#8C8C00"]


#: Line styles of the natural-frequency curves by whirl direction (`geardyn.modes.Modes.whirl`).
_WHIRL_STYLE = {"forward": "-", "backward": "--", "planar": "-.", "": ":"}

#: Font size of the natural-frequency labels right of the axes (pt) and their least spacing (in font sizes).
_LABEL_PT, _LABEL_GAP = 7.5, 1.2


def _spread(targets: list[float], gap: float, lo: float, hi: float) -> list[float]:
    """Positions for labels wanted at the ascending `targets`, at least `gap` apart and within
    [lo, hi] (hi - lo >= (n - 1) gap), each as near its target as that allows: the least squares
    placement (pool-adjacent-violators on `target_i - i gap`, clipped to the bounds)."""
    n = len(targets)
    blocks: list[list[float]] = []  # [sum, count] of pooled runs, their means nondecreasing
    for i, t in enumerate(targets):
        blocks.append([t - i * gap, 1.0])
        while len(blocks) > 1 and blocks[-2][0] / blocks[-2][1] >= blocks[-1][0] / blocks[-1][1]:
            s, c = blocks.pop()
            blocks[-1][0] += s
            blocks[-1][1] += c
    z = [b[0] / b[1] for b in blocks for _ in range(int(b[1]))]
    top = hi - (n - 1) * gap
    return [min(max(v, lo), top) + i * gap for i, v in enumerate(z)]


def _label_right(ax, labels: list[tuple[float, str]]) -> None:
    """The labels right of the axes at their frequencies (axis scale and limits already set),
    moved apart where they would overlap (at least `_LABEL_GAP` font sizes, each as near its
    frequency as that allows, inside the height of the axes where they fit), each joined to
    its frequency by a thin leader line."""
    if not labels:
        return
    labels = sorted(labels)
    fig = ax.figure
    height_pt = ax.get_position().height * fig.get_figheight() * 72.0
    gap = _LABEL_GAP * _LABEL_PT / height_pt  # in axes fractions
    to_axes = ax.transData + ax.transAxes.inverted()
    x0 = ax.get_xlim()[0]
    at = [float(to_axes.transform((x0, f))[1]) for f, _ in labels]
    placed = _spread(at, gap, 0.0, max(1.0, (len(at) - 1) * gap))
    for (f, text), a, y in zip(labels, at, placed):
        # the leader: level out of the axes, then to the label, all of it left of the texts
        ax.plot([1.0, 1.015, 1.05, 1.058], [a, a, y, y], transform=ax.transAxes, clip_on=False,
                color="0.65", lw=0.6, zorder=1)
        ax.text(1.062, y, text, transform=ax.transAxes, va="center", fontsize=_LABEL_PT, color="0.3")


def campbell_axes(c: Campbell, ax=None, *, log: bool = False):
    """Draws the Campbell diagram of `c` (`geardyn.modes.campbell(system, speeds)`) and returns the axes.

    The frequency axis runs up to `c.fmax_hz` (the default range covers every crossing, see
    `geardyn.modes.default_fmax`); only the modes and crossings in range are drawn and labelled,
    and the title says how many modes lie above. `log=True` draws the frequency axis
    logarithmic (from the decade below the lowest natural frequency in range)."""
    if not isinstance(log, (bool, np.bool_)):
        raise ParameterError(f"invalid log = {log!r}: allowed True or False")
    s = c.speeds_rpm
    lo, hi = float(s[0]), float(s[-1])
    curved = c.curves_hz is not None
    m = c.modes.at_speed(hi) if curved else c.modes  # curves: labelled by the modes at the last speed
    fmax = float(c.fmax_hz)
    elastic = [g for g in m.clusters if not m.rigid[g[0]] and float(np.mean(m.frequencies_hz[g])) <= fmax]
    if ax is None:  # tall enough for one label per natural frequency beside the axes
        rows = len(elastic)
        ax = plt.figure(figsize=(8.0, max(5.2, 1.5 + rows * _LABEL_GAP * _LABEL_PT / 72.0 / 0.7))).gca()
    if log:
        f_low = min([float(np.mean(m.frequencies_hz[g])) for g in elastic] + [fmax])
        ymin = 10.0 ** math.floor(math.log10(0.8 * f_low))
        ax.set_yscale("log")
        ax.set_ylim(ymin, fmax)
    else:
        ax.set_ylim(0.0, fmax)
    ax.set_xlim(lo, hi)
    labels = []
    for g in elastic:
        f = float(np.mean(m.frequencies_hz[g]))
        if not curved:
            ax.axhline(f, color="0.55", lw=0.9, ls=":", zorder=1)
        times = f" x{len(g)}" if len(g) > 1 else ""
        where = compact_elements(dict.fromkeys(e for i in g for e in m.dominant_element(i).split("+")))
        bad = ", unstable" if curved and np.any(m.unstable[g]) else ""
        labels.append((f, f"{f:.1f} Hz{times} ({where}{bad})"))
    whirls = set()
    if curved:
        for k in range(c.curves_hz.shape[1]):
            f = c.curves_hz[:, k]
            if not (np.any(f > 0) and np.any(f <= fmax)):
                continue
            f = np.where(f > 0, f, np.nan) if log else f
            w = c.whirl[:, k] if c.whirl is not None else np.full(s.size, "")
            # the whole curve thin and light beneath its whirl pieces (no gap where the whirl changes)
            ax.plot(s, f, color="0.8", lw=0.6, ls="-", zorder=0.9)
            for kind, ls in _WHIRL_STYLE.items():
                on = w == kind
                if np.any(on):  # the curve where it whirls this way (a lone speed as a dot)
                    ax.plot(s, np.where(on, f, np.nan), color="0.45", lw=0.9, ls=ls, zorder=1,
                            marker="." if on.sum() == 1 else None, ms=2)
                    whirls.add(kind)
        if np.any(c.unstable):
            edges = np.flatnonzero(np.diff(np.r_[0, c.unstable.astype(int), 0]))
            for a, b in zip(edges[::2], edges[1::2]):
                ax.axvspan(float(s[a]), float(s[b - 1]), color="#D55E00", alpha=0.12, lw=0, zorder=0)
            ax.fill_between([], [], color="#D55E00", alpha=0.12, label="unstable (a growth rate > 0)")
    for k, e in enumerate(c.excitations):
        f = e.order * s / 60.0
        ax.plot(s, np.where(f > 0, f, np.nan) if log else f, color=_COLORS[k % len(_COLORS)],
                lw=1.4 if e.kind == "mesh" else 1.0, ls="-" if e.kind == "mesh" else "--",
                label=f"{e.name}: {e.order:.5g}", zorder=2)
    shown = [r for r in c.resonances if r.frequency_hz <= fmax]
    critical = {(r.speed_rpm, r.excitation) for r in c.critical_speeds}
    for r in shown:  # a critical speed (an unbalance's or the mesh's) filled, the others open
        fill = "black" if (r.speed_rpm, r.excitation) in critical else "none"
        ax.plot(r.speed_rpm, r.frequency_hz, "o", ms=5.5, mfc=fill, mec="black", mew=1.1, zorder=3)
    if any((r.speed_rpm, r.excitation) not in critical for r in shown):
        ax.plot([], [], "o", ms=5.5, mfc="none", mec="black", mew=1.1, label="resonance")
    if any((r.speed_rpm, r.excitation) in critical for r in shown):
        ax.plot([], [], "o", ms=5.5, mfc="black", mec="black", mew=1.1,
                label="critical speed (1x or mesh line)")
    if curved:
        named = {"forward": "forward whirl", "backward": "backward whirl", "planar": "planar orbit",
                 "": "not lateral"}
        for kind, ls in _WHIRL_STYLE.items():
            if kind in whirls:
                ax.plot([], [], color="0.45", lw=0.9, ls=ls, label=f"natural frequency, {named[kind]}")
    else:
        ax.plot([], [], color="0.55", lw=0.9, ls=":", label="natural frequency")
    ax.set_xlabel(f"reference speed: {m.reference} (r/min)")
    ax.set_ylabel("frequency (Hz)")
    what = "; natural frequencies recomputed at every speed" if curved else ""
    above = c.modes_above
    note = f"\n{above} mode{'s' if above != 1 else ''} above {fmax:.4g} Hz not drawn" if above else ""
    ax.set_title(f"Campbell diagram ({len(shown)} resonances from {lo:g} to {hi:g} r/min{what}){note}", fontsize=10)
    # below the axes: inside, it would hide the lines of the highest modes
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=7.5, frameon=False,
              title_fontsize=7.5, title=f"excitation: cycles per revolution of {m.reference}")
    if log:  # ticks at 1, 2, 5 of each decade, written plainly
        ax.yaxis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(NullFormatter())
    S.plain_ticks(ax, *(("x",) if log else ()))
    _label_right(ax, labels)
    return ax


def plot_campbell(c: Campbell, out: str | Path, *, log: bool = False, overwrite: bool = False) -> Path:
    """Writes the Campbell diagram of `c` to `out` (PNG, atomically; an existing geardyn
    figure is replaced only with `overwrite=True`); `log=True`: a logarithmic frequency axis
    (see `campbell_axes`)."""
    out = check_output(out, "figure", overwrite)
    ax = campbell_axes(c, log=log)
    fig = ax.figure
    save_figure(fig, out, dpi=120, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)
    return out


__all__ = ["campbell_axes", "plot_campbell"]
