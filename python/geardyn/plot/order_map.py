"""The order map of a run-up or run-down (`geardyn.runup`): the short-time amplitude spectra
of the analysed channel against the reference speed and frequency as a colour map
(logarithmic colour scale over three decades), the order lines `k speed / 60` of the
mesh harmonics (solid) and shaft orders (dashed), the natural frequencies of the train
with the reference held (dotted horizontal lines, labelled) and the resonance speeds of
the first mesh order (dotted vertical lines); below it the amplitude along each order
against speed (`order_amplitude`)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

from ..atomic import check_output, save_figure  # noqa: E402
from ..errors import ParameterError  # noqa: E402
from ..analysis.runup import spec_of  # noqa: E402
from . import style as S  # noqa: E402
from .campbell import _spread  # noqa: E402

#: Order-line colours (Okabe-Ito): mesh harmonics first, then shaft orders.
_COLORS = ["#FFFFFF", "#56B4E9", "#E69F00", "#009E73", "#CC79A7", "#F0E442", "#D55E00", "#0072B2"]
#: Font size of the natural-frequency labels (pt).
_LABEL_PT = 7.5
#: Colour decades shown below the largest amplitude.
DECADES = 3.0
#: A shaft-order line is drawn on the map when it reaches this fraction of the frequency axis,
#: its curve below when its amplitude reaches this fraction of the largest order amplitude.
SHAFT_LINE_MIN, SHAFT_CURVE_MIN = 0.05, 0.02


def default_fmax(ds) -> float:
    """The top of the frequency axis (Hz): the highest mesh harmonic analysed at the top speed
    plus half a mesh frequency, at most the Nyquist frequency."""
    sp = spec_of(ds)
    top = max(sp["start_rpm"], sp["end_rpm"]) / 60.0
    mesh = ds["order_value"].values[ds["order_kind"].values == "mesh"]
    nyq = float(ds["frequency"].values[-1])
    if mesh.size == 0:
        return nyq
    first = float(mesh.min())
    return min(nyq, (float(mesh.max()) + 0.5 * first) * top)


def plot_order_map(ds, out: str | Path, *, fmax: float | None = None, overwrite: bool = False) -> Path:
    """Draws the order map of the run-up Dataset `ds` (see the module documentation) into the
    PNG `out`; `fmax` (Hz) the top of the frequency axis (default `default_fmax`)."""
    sp = spec_of(ds)
    out = check_output(out, "figure", overwrite)
    channel = sp["channel"]
    factor, unit = S.scale(ds, channel)
    speed = ds["speed_rpm"].values
    freq = ds["frequency"].values
    fmax = default_fmax(ds) if fmax is None else float(fmax)
    if not (fmax > 0):
        raise ParameterError(f"invalid fmax = {fmax!r} Hz: allowed a frequency > 0")
    keep = freq <= fmax
    amp = np.abs(ds["order_map"].values[:, keep]) * factor
    # the colour scale from the bins of at least two cycles a window: the lowest ones hold the
    # slow trends (start transient, rigid motion) the window cannot resolve
    above = freq[keep] >= 2.0 * sp["frequency_resolution_hz"]
    top = float(np.nanmax(amp[:, above])) if amp[:, above].size else 0.0
    if not (top > 0):
        raise ParameterError(f"the run-up's order map of {channel} is zero everywhere: nothing to draw")
    # the colour bar in its own column, so that both panels share the speed axis at one width
    fig = plt.figure(figsize=(8.5, 8.0))
    gs = fig.add_gridspec(2, 2, height_ratios=[2.2, 1.0], width_ratios=[1.0, 0.025], wspace=0.03, hspace=0.12)
    ax = fig.add_subplot(gs[0, 0])
    bx = fig.add_subplot(gs[1, 0], sharex=ax)
    cax = fig.add_subplot(gs[0, 1])
    order = np.argsort(speed)
    mesh = ax.pcolormesh(speed[order], freq[keep], amp[order].T, shading="nearest", cmap="magma",
                         norm=LogNorm(vmin=top * 10 ** -DECADES, vmax=top), rasterized=True)
    cb = fig.colorbar(mesh, cax=cax)
    cb.set_label(S.label(ds, channel, "amplitude of"))
    lo, hi = float(speed.min()), float(speed.max())
    s_line = np.array([min(lo, hi), max(lo, hi)])
    names = ds["order_name"].values
    values = ds["order_value"].values
    kinds = ds["order_kind"].values
    harmonic = ds["order_harmonic"].values
    colors = {}
    for i, (name, v, k) in enumerate(zip(names, values, kinds)):
        colors[i] = _COLORS[len(colors) % len(_COLORS)]
        f_line = v * s_line / 60.0
        if f_line.min() > fmax:
            continue
        if k == "mesh":
            ax.plot(s_line, f_line, "-", color=colors[i], lw=0.7, alpha=0.6)
            # the label where the line leaves the axes (its end, or the top)
            s_end = min(s_line[1], 60.0 * fmax / v) if v > 0 else s_line[1]
            ax.annotate(str(name), (s_end, v * s_end / 60.0), xytext=(-4, -10), textcoords="offset points",
                        ha="right", va="top", fontsize=7, color=colors[i])
        elif f_line.max() > SHAFT_LINE_MIN * fmax:  # shaft orders, named in a legend; one hugging 0 Hz is left out
            ax.plot(s_line, f_line, "--", color=colors[i], lw=0.8, alpha=0.8, label=str(name))
    fn = ds["natural_frequency"].values
    shown = [(j, f) for j, f in enumerate(fn) if 0 < f <= fmax]
    gap = fmax * _LABEL_PT * 1.25 / (ax.get_position().height * fig.get_figheight() * 72.0)
    labelled = shown
    if shown and (len(shown) - 1) * gap >= 0.95 * fmax:
        # too many to name: those a first mesh order crosses in the speed range
        firsts = values[(kinds == "mesh") & (harmonic == 1)]
        cross = lambda f: any(min(lo, hi) <= 60.0 * f / v <= max(lo, hi) for v in firsts)  # noqa: E731
        labelled = [(j, f) for j, f in shown if cross(f)]
        if (len(labelled) - 1) * gap >= 0.95 * fmax:
            labelled = []
    for _, f in shown:
        ax.axhline(f, color="#00D0FF", ls=":", lw=1.1 if len(shown) < 12 else 0.7)
    # the labels above their lines, moved apart where modes lie close (least squares, campbell.py)
    at = _spread([f + 0.6 * gap for _, f in labelled], gap, 0.5 * gap, 0.97 * fmax) if labelled else []
    for (j, f), y in zip(labelled, at):
        ax.annotate(f"f{j + 1} = {f:.4g} Hz", (lo + 0.01 * (hi - lo), y), fontsize=_LABEL_PT, color="#00D0FF",
                    va="center", bbox={"boxstyle": "round,pad=0.15", "fc": "#000000", "alpha": 0.55, "ec": "none"})
    # the resonances: where a mesh line meets a natural frequency (circles on the map), and for
    # each mesh's first order a dotted line at that speed in the curves below, in the order's colour
    for i, (v, k) in enumerate(zip(values, kinds)):
        if k != "mesh":
            continue
        r = 60.0 * fn / v
        inside = (fn > 0) & (fn <= fmax) & (r >= min(lo, hi)) & (r <= max(lo, hi))
        ax.plot(r[inside], fn[inside], "o", mfc="none", mec="#00D0FF", ms=7, mew=1.2)
        if harmonic[i] != 1:
            continue
        for x in r[inside]:
            bx.axvline(x, color="#000000" if colors[i] == "#FFFFFF" else colors[i], ls=":", lw=0.9)
    ax.set_ylim(0.0, fmax)
    if ax.get_legend_handles_labels()[0]:
        leg = ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(0.0, 0.93), title="shaft orders",
                        title_fontsize=6.5, framealpha=0.5, facecolor="#202020", labelcolor="#FFFFFF")
        leg.get_title().set_color("#FFFFFF")
    plt.setp(ax.get_xticklabels(), visible=False)
    ax.set_ylabel("frequency (Hz)")
    direction = "run-up" if sp["end_rpm"] > sp["start_rpm"] else "run-down"
    w_s = sp["window_s"]
    note = ("" if labelled == shown else "; named: those a first mesh order crosses" if labelled
            else f"; {len(shown)}, too close to name")
    ax.set_title(f"{direction} {sp['start_rpm']:g} -> {sp['end_rpm']:g} r/min in {sp['duration_s']:g} s: "
                 f"order map of {S.symbol(channel)}\nHann window "
                 + (f"{w_s:.3g} s" if w_s >= 1 else f"{w_s * 1e3:.3g} ms")
                 + f" ({sp['frequency_resolution_hz']:.3g} Hz), overlap {sp['overlap'] * 100:.0f} %\n"
                 f"natural frequencies with {sp['reference']} held dotted{note}", fontsize=9.5)
    oa = ds["order_amplitude"].values * factor
    for i, (name, k) in enumerate(zip(names, kinds)):
        y = oa[order, i]
        if not np.any(np.isfinite(y)):
            continue
        if k != "mesh" and not np.nanmax(y) > SHAFT_CURVE_MIN * np.nanmax(oa):
            continue  # a shaft order with nothing on it
        c = "#000000" if colors[i] == "#FFFFFF" else colors[i]  # white shows on the map only
        bx.plot(speed[order], y, "-" if k == "mesh" else "--", lw=1.2, color=c, label=str(name))
    bx.set_ylabel(f"order amplitude ({unit})")
    bx.set_xlabel(f"speed of {sp['reference']} (r/min)")
    bx.set_xlim(min(lo, hi), max(lo, hi))
    bx.set_ylim(bottom=0.0)
    bx.legend(fontsize=7, loc="best", ncol=2, frameon=False)
    bx.grid(alpha=0.3)
    save_figure(fig, out, dpi=120, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)
    return out


__all__ = ["plot_order_map", "default_fmax"]
