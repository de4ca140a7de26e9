"""The damped Campbell diagram of a gear train (`geardyn.analysis.damped.damped_campbell`): the damped
whirl frequencies against the reference speed, each curve blue where its mode decays and red
where it grows (an unstable operating point: a cross-coupled bearing stiffness above what its
damping holds), its line style the mode's whirl at each speed as in `geardyn.modes`' Campbell
diagram (solid forward, dashed backward, dash-dot a planar orbit, dotted not lateral); the
excitation lines through the origin (thin, solid, one colour each) and their crossings with the
curves marked (the damped critical speeds: filled; open where a circular backward whirl meets a
1x line, which no unbalance drives), the stability limits (where a growth rate changes sign) as
red dotted verticals. Below it, the growth rates `Re lambda` (1/s) of the same curves, in the
same styles, with the stability limit 0 drawn."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, MaxNLocator, NullFormatter  # noqa: E402

from ..atomic import check_output, save_figure  # noqa: E402
from ..analysis.damped import DampedCampbell  # noqa: E402
from ..errors import ParameterError  # noqa: E402

#: Curve colours (Okabe-Ito blue for decaying modes, vermillion where a mode grows) and the
#: excitation lines' (dashed).
_STABLE, _UNSTABLE = "#0072B2", "#D55E00"
_LINES = ["#000000", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#8C8C00"]
#: The curves' line styles by whirl direction (`geardyn.plot.campbell`'s).
_WHIRL_STYLE = {"forward": "-", "backward": "--", "planar": "-.", "": ":"}
_WHIRL_NAME = {"forward": "forward whirl", "backward": "backward whirl", "planar": "planar orbit", "": "not lateral"}


def _styled(ax, s: np.ndarray, y: np.ndarray, whirl: np.ndarray, on: np.ndarray, seen: set, **kw) -> None:
    """`y` against `s` where `on`, each piece in the line style of its whirl (a lone speed as a dot);
    the whirls drawn added to `seen`."""
    for kind, ls in _WHIRL_STYLE.items():
        part = on & (whirl == kind)
        if np.any(part):
            # each piece reaches to the next speed, so that a change of whirl leaves no gap
            reach = part | np.r_[False, part[:-1]] & on
            ax.plot(s, np.where(reach, y, np.nan), ls=ls, marker="." if reach.sum() == 1 else None, ms=3, **kw)
            seen.add(kind)


def _rpm(v: float) -> str:
    """A speed (r/min) to 4 significant digits, written plainly (19130, not 1.913e+04)."""
    return f"{float(f'{v:.4g}'):.0f}" if abs(v) >= 1000 else f"{v:.4g}"


def damped_campbell_axes(c: DampedCampbell, *, fmax: float | None = None, log: bool = False):
    """The two axes (frequency above, growth rate below) of the damped Campbell diagram of `c`;
    `fmax` (Hz) the top of the frequency axis (default: 1.1 x the highest curve or crossing)."""
    s, f, g = c.speeds_rpm, c.frequency_hz, c.growth_rate
    if f.size == 0:
        raise ParameterError("the damped Campbell diagram has no oscillating mode to draw")
    lines = c.lines or ((f"{c.order:g}x reference speed", c.order),)
    # default: every crossing inside, up to the highest curve or 1.5 x the highest line at the top speed
    top = fmax if fmax is not None else 1.1 * float(min(np.max(f), 1.5 * max(o for _, o in lines) * s[-1] / 60.0))
    top = max(top, 1.1 * max((x.frequency_hz for x in c.crossings), default=0.0)) if fmax is None else top
    fig, (ax, axg) = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
    whirl = c.whirl if c.whirl is not None else np.full(f.shape, "", dtype=object)
    grows_all = c.growing
    seen: set = set()
    everywhere = np.ones(s.size, dtype=bool)
    for k in range(f.shape[1]):
        if np.min(f[:, k]) > top * 1.02:
            continue
        grows = grows_all[:, k]
        # the whole curve thin and light beneath its whirl pieces (no gap where the whirl changes)
        ax.plot(s, f[:, k], color=_STABLE, lw=0.5, alpha=0.35, zorder=0.9)
        _styled(ax, s, f[:, k], whirl[:, k], everywhere, seen, color=_STABLE, lw=1.3)
        _styled(axg, s, g[:, k], whirl[:, k], everywhere, seen, color=_STABLE, lw=1.0)
        if np.any(grows):
            _styled(ax, s, f[:, k], whirl[:, k], grows, seen, color=_UNSTABLE, lw=2.4)
            _styled(axg, s, g[:, k], whirl[:, k], grows, seen, color=_UNSTABLE, lw=2.0)
    for (label, order), color in zip(lines, _LINES * (len(lines) // len(_LINES) + 1)):
        ax.plot(s, order * s / 60.0, color=color, lw=0.9, ls="-", label=f"{label}: {order:.4g} x")
    if log:
        ax.set_yscale("log")
        ax.set_ylim(max(float(np.min(f)) * 0.7, 1e-3), top)
    else:
        ax.set_ylim(0.0, top)
    ax.set_xlim(float(s[0]), float(s[-1]))
    # the labels' positions (points from the axes' origin, the scale and limits set), each stepped
    # down below the ones it would overlap (a label about 80 x 9 points)
    placed: list[tuple[float, float]] = []
    ax.set_ylabel("damped frequency (Hz)")
    ax.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    fig.tight_layout()  # the axes' final size (the legend beside them): the labels are placed in points
    box = ax.get_position()
    width, height = box.width * fig.get_figwidth() * 72.0, box.height * fig.get_figheight() * 72.0
    to_axes = ax.transData + ax.transAxes.inverted()
    for x in sorted(c.crossings, key=lambda x: (x.speed_rpm, -x.frequency_hz)):
        if x.frequency_hz <= top:
            fx, fy = to_axes.transform((x.speed_rpm, x.frequency_hz))
            px, py = width * fx + 4.0, height * fy - 11.0  # the label's centre
            near = 0
            while any(abs(px - qx) < 80.0 and abs(py - 9.0 * near - qy) < 9.0 for qx, qy in placed):
                near += 1
            placed.append((px, py - 9.0 * near))
            fill = (_UNSTABLE if x.growth_rate > 0 else _STABLE) if x.driven else "white"
            ax.plot(x.speed_rpm, x.frequency_hz, "o", ms=6, mfc=fill, mec="black", mew=0.6, zorder=5)
            turn = {"forward": ", fw", "backward": ", bw", "planar": ", planar"}.get(x.whirl, "")
            # a label stepped away from its crossing joined to it by a thin leader
            lead = dict(arrowstyle="-", lw=0.4, color="0.55", shrinkA=0, shrinkB=3) if near else None
            ax.annotate(f"{_rpm(x.speed_rpm)} r/min{turn}", (x.speed_rpm, x.frequency_hz), xytext=(4, -11 - 9 * near),
                        textcoords="offset points", fontsize=7.5, va="center", arrowprops=lead)
    for v, fv, _, up in c.stability_limits:
        for a in (ax, axg):
            a.axvline(v, color=_UNSTABLE, lw=0.9, ls=":")
        right = v > 0.5 * (s[0] + s[-1])  # the label on the side with room
        ax.annotate(f"{'unstable' if up else 'stable'} above {_rpm(v)} r/min ({fv:.4g} Hz)", (v, top),
                    xytext=(-3 if right else 3, -12), textcoords="offset points", fontsize=7.5, color=_UNSTABLE,
                    ha="right" if right else "left")
    ax.plot([], [], color=_STABLE, lw=1.3, label="damped frequency (decaying)")
    if np.any(grows_all):
        ax.plot([], [], color=_UNSTABLE, lw=2.4, label="growing (unstable)")
    for kind, ls in _WHIRL_STYLE.items():
        if kind in seen:
            ax.plot([], [], color="0.35", lw=1.1, ls=ls, label=_WHIRL_NAME[kind])
    ax.plot([], [], "o", color=_STABLE, mec="black", mew=0.6, label="damped critical speed (fw: forward, bw: "
            "backward whirl)")
    if any(not x.driven for x in c.crossings):
        ax.plot([], [], "o", mfc="white", mec="black", mew=0.6, label="circular backward whirl on 1x (no unbalance "
                "drives it)")
    ax.set_ylabel("damped frequency (Hz)")
    ax.set_title("Damped Campbell diagram (the damped modes: damping and any cross-coupled stiffness included)", fontsize=10)
    ax.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.grid(alpha=0.3)
    axg.axhline(0.0, color="black", lw=0.8)
    axg.set_ylabel("growth rate (1/s)")
    axg.set_xlabel("reference speed (r/min)")
    axg.grid(alpha=0.3)
    axg.xaxis.set_major_locator(MaxNLocator(nbins=6))
    if log:  # ticks at 1, 2, 5 of each decade, written plainly (as geardyn.plot.campbell's)
        ax.yaxis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(NullFormatter())
    return ax, axg


def plot_damped_campbell(c: DampedCampbell, out: str | Path, *, fmax: float | None = None, log: bool = False,
                         overwrite: bool = False) -> Path:
    """Writes the damped Campbell diagram of `c` to `out` (PNG, atomically; an existing geardyn
    figure is replaced only with `overwrite=True`)."""
    out = check_output(out, "figure", overwrite)
    ax, _ = damped_campbell_axes(c, fmax=fmax, log=log)
    fig = ax.figure
    fig.tight_layout()
    save_figure(fig, out, dpi=120, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)
    return out


__all__ = ["damped_campbell_axes", "plot_damped_campbell"]
