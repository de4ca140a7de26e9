"""Figures of analyses: the paper's four-panel response figure.

(a) the time waveform over a few periods of the dominant excitation, its span in
seconds and in revolutions of the reference body; (b) the amplitude spectrum over
a range that holds every listed peak, the five leading ones labelled (the lines
`geardyn analyze` prints), "?" for a line no combination explains; (c) the phase
portrait and (a) the waveform drawn from a dense re-integration of the steady
state (`geardyn.analysis.portrait`), so that they are smooth; (d) the Poincare map. A
channel without a velocity of its own (a train's mesh force) is drawn against
its time derivative (`geardyn.analysis.portrait.partner`). Labels never run into titles:
an axis label longer than its axes is wrapped, and peak labels stay inside the
spectrum's axes, clear of each other."""

from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..analysis import portrait as PT  # noqa: E402
from ..analysis.analyze import Analysis  # noqa: E402
from ..atomic import save_figure  # noqa: E402
from ..model import facts  # noqa: E402
from ..analysis.spectrum import BROAD_BAND, with_train_bases  # noqa: E402
from ..system.system import System  # noqa: E402
from . import style as S  # noqa: E402
from .trajectory import draw_phase  # noqa: E402

#: Periods of the dominant excitation in the waveform panel.
WAVE_PERIODS = 5
#: Harmonics of an excitation searched for the response's largest line (`dominant_period`).
HARMONICS = 4
#: Section periods in the phase portrait (fewer where `portrait.MAX_POINTS` samples do not reach).
PHASE_PERIODS = 30
#: Peaks labelled in the spectrum: the leading ones `geardyn analyze` prints.
LABELLED_PEAKS = 5
#: The share of a channel's power above the sampled series' Nyquist frequency that the spectrum's title reports.
ALIASED_SHARE = 0.01
#: Font size of the panel titles (smaller where a title is wider than its panel).
TITLE_SIZE = 10.5


def operating_point_text(p) -> str:
    """The operating point in words: the model's name, then (from the parameter
    set) the speed and the excitation values."""
    return f"{facts(p).display_name}, {p.operating_point_text()}"


def revolution_body(p) -> str | None:
    """The body whose revolutions measure time spans: a train's reference body
    (`speed.body`), gear 1 of a pair; None for a model without rotation (SDOF)."""
    f = facts(p)
    if f.dimensionless or f.rotation_frequency is None:
        return None
    return str(p.value("speed.body")) if isinstance(p, System) else "gear 1"


def span_text(p, duration: float) -> str:
    """A time span in the model's time unit and in revolutions of `revolution_body`:
    "0.00526 s, 0.263 revolutions of motor"; "tau 62.8, 10 excitation periods" (SDOF)."""
    f = facts(p)
    body = revolution_body(p)
    n = duration / f.revolution_period
    if body is None:
        head = f"tau {duration:.3g}" if f.dimensionless else f"{duration:.3g} {f.time_unit}"
        return f"{head}, {n:.3g} excitation periods"
    return f"{duration:.3g} {f.time_unit}, {n:.3g} revolutions of {body}"


def _line_amplitude(sp, f: float) -> float:
    """The largest amplitude within one bin of frequency `f` (0 beyond the spectrum)."""
    if f > sp.frequency[-1]:
        return 0.0
    j = int(round(f / sp.df))
    return float(np.max(sp.amplitude[max(j - 1, 0): j + 2]))


def dominant_period(an: Analysis) -> float:
    """The period of the dominant excitation: of the model's excitation periods, the one
    whose first `HARMONICS` harmonics hold the largest line of the spectrum (the longer
    period on a tie); the section period where the model lists none."""
    sp = an.spectrum
    periods = sorted(facts(an.steady.params).excitation_periods, reverse=True) or [an.steady.period]
    score = [max(_line_amplitude(sp, k / T) for k in range(1, HARMONICS + 1)) for T in periods]
    return periods[int(np.argmax(score))]


def waveform_span(an: Analysis) -> float:
    """The default span of the waveform panel: `WAVE_PERIODS` periods of the dominant
    excitation, at most the sampled record."""
    st = an.steady
    record = float(st.t_series[-1] - st.t_series[0])
    return min(WAVE_PERIODS * dominant_period(an), record)


def spectrum_limit(an: Analysis) -> float:
    """The upper end of the spectrum's axis: 3.2 times the highest mesh frequency, widened
    to hold every listed peak (`an.peaks`), at most the Nyquist frequency."""
    sp = an.spectrum
    fm = [f for kind, _, f in (sp.bases or ()) if kind == "f_m"] or [sp.f_m or sp.frequency[-1]]
    top = max([3.2 * max(fm)] + [1.06 * pk.frequency for pk in an.peaks])
    return float(min(sp.frequency[-1], top))


def _peak_label(sp, pk) -> str:
    if pk.label:
        return pk.label
    return sp.label(pk.frequency) or "?"


def _place_peak_labels(ax, items: list[tuple[float, float, str]], fmax: float, top: float) -> list:
    """Labels `items` (frequency, amplitude, text; largest first) at their peaks, each lifted
    clear of the labels placed before it, and the y range grown until every label lies
    inside the axes (a label near the right end is set to the left of its peak)."""
    fig = ax.figure
    ytop = 1.12 * top
    texts: list = []
    for _ in range(8):
        for t in texts:
            t.remove()
        texts, boxes = [], []
        ax.set_ylim(0, ytop)
        renderer = fig.canvas.get_renderer()
        per_px = ytop / max(ax.bbox.height, 1.0)
        for x, y, text in items:
            right = x > 0.72 * fmax
            tx = x - 0.006 * fmax if right else x + 0.006 * fmax
            ty = y + 0.02 * ytop
            t = ax.text(tx, ty, text, fontsize=8, ha="right" if right else "left", va="bottom")
            for _ in range(len(boxes) + 1):
                bb = t.get_window_extent(renderer).expanded(1.04, 1.15)
                hit = [b for b in boxes if b.overlaps(bb)]
                if not hit:
                    break
                ty += (max(b.y1 for b in hit) - bb.y0 + 2.0) * per_px
                t.set_y(ty)
            boxes.append(t.get_window_extent(renderer))
            texts.append(t)
        over = max([b.y1 for b in boxes], default=0.0) - (ax.bbox.y1 - 3.0)
        if over <= 0:
            break
        ytop *= 1.0 + (over + 6.0) / ax.bbox.height
    for (x, y, _), t in zip(items, texts):  # a lifted label points at its peak
        ty = t.get_position()[1]
        if ty > y + 0.03 * ytop:
            ax.plot([x, t.get_position()[0]], [y, ty], color="0.5", lw=0.4)
    return texts


def _wrap(text: str) -> str:
    """`text` on two lines, broken at the space nearest its middle."""
    spaces = [i for i, c in enumerate(text) if c == " "]
    if not spaces or "\n" in text:
        return text
    i = min(spaces, key=lambda k: abs(k - len(text) / 2))
    return text[:i] + "\n" + text[i + 1:]


def fit_axis_labels(fig) -> None:
    """Wraps (and if need be shrinks) every axis label longer than its axes, and shrinks
    every axes title wider than its axes, so that none runs past its axes into a title, a
    neighbouring panel or off the figure."""
    fig.draw_without_rendering()  # the labels laid out, nothing rasterized
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        title = ax.title
        text = title.get_text()
        if text and "\n" not in text and " (" in text and title.get_window_extent(renderer).width > ax.bbox.width:
            title.set_text(text.replace(" (", "\n(", 1))  # "(a) time waveform" over its span
        while title.get_text() and title.get_window_extent(renderer).width > ax.bbox.width and title.get_fontsize() > 7:
            title.set_fontsize(title.get_fontsize() - 0.5)
        for axis, room in ((ax.yaxis, ax.bbox.height), (ax.xaxis, ax.bbox.width)):
            lab = axis.label
            if not lab.get_text():
                continue
            ext = lab.get_window_extent(renderer)
            size = ext.height if axis is ax.yaxis else ext.width
            if size > room:
                lab.set_text(_wrap(lab.get_text()))
            while True:
                ext = lab.get_window_extent(renderer)
                size = ext.height if axis is ax.yaxis else ext.width
                if size <= room or lab.get_fontsize() <= 6:
                    break
                lab.set_fontsize(lab.get_fontsize() - 0.5)


def _title(an: Analysis, figure: str | None) -> str:
    p = an.steady.params
    headline = getattr(an, "headline", None)
    if callable(headline):
        motion = headline()
    else:
        cl = an.classification
        lam = f", lambda_max = {cl.lyapunov:.3g} 1/s" if cl.lyapunov is not None else ""
        K = f", K = {an.K:.2f}" if an.K is not None else ""
        motion = f"{cl.label}{lam}{K}"
    head = f"{figure}: " if figure else ""
    return f"{head}{operating_point_text(p)}\nmotion: {motion}"


def four_panel(an: Analysis, path: str | Path | None = None, *, revolutions_shown: float | None = None,
               title: str | None = None, figure: str | None = None, phase_revolutions: float | None = None):
    """(a) time waveform, (b) amplitude spectrum, (c) phase portrait (coloured by time),
    (d) Poincare map, as in the seed paper's Figs. 6 and 10. The title names `figure`
    (e.g. "Fig. 10"), the operating point and the classification (`Analysis.headline`).

    (a) spans `revolutions_shown` revolutions of the reference body, by default
    `WAVE_PERIODS` periods of the dominant excitation (`dominant_period`); (c) spans
    `phase_revolutions` revolutions, by default `PHASE_PERIODS` section periods (fewer
    where `portrait.MAX_POINTS` samples at `portrait.POINTS_PER_PERIOD` per period of the
    fastest line do not reach). Both are re-integrated densely from the steady state's final
    state. An empty Poincare section is an error saying why (`portrait.section_pair`)."""
    st = an.steady
    c = an.coord
    p = st.params
    f = facts(p)
    sp = with_train_bases(an.spectrum, p)
    kc, _ = S.scale(p, c)
    v_name = PT.partner(p, c)
    if v_name is not None:
        kv, _ = S.scale(p, v_name)
        v_label = S.label(p, v_name)
    else:
        kv, _ = S.rate_scale(p, c)
        v_label = S.rate_label(p, c)
    px, pv = PT.section_pair(st, c)  # before drawing: an empty section is an error, not a blank panel

    wave = waveform_span(an) if revolutions_shown is None else float(revolutions_shown) * f.revolution_period
    pilot = PT.pilot(st, c)
    dt = 1.0 / (PT.POINTS_PER_PERIOD * PT.fastest_frequency(p, an.peaks, pilot.content))
    phase = (PHASE_PERIODS * st.period if phase_revolutions is None else float(phase_revolutions) * f.revolution_period)
    phase = min(phase, PT.MAX_POINTS * dt)
    dense = PT.dense_stretch(st, c, max(phase, wave), peaks=an.peaks, content=pilot.content)
    fig, axs = plt.subplots(2, 2, figsize=(11, 8))

    show = dense.t <= dense.t[0] + wave * (1 + 1e-12)
    axs[0, 0].plot(dense.t[show], kc * dense.x[show], lw=0.8)
    axs[0, 0].set_xlabel(S.time_label(p))
    axs[0, 0].set_ylabel(S.label(p, c))
    axs[0, 0].set_title(f"(a) time waveform ({span_text(p, float(dense.t[show][-1] - dense.t[0]))})")

    fmax = spectrum_limit(an)
    sel = (sp.frequency <= fmax) & (sp.frequency > 0)
    amp = kc * sp.amplitude
    axs[0, 1].plot(sp.frequency[sel], amp[sel], lw=0.7)
    top = float(amp[sel].max()) if sel.any() and amp[sel].max() > 0 else 1.0
    axs[0, 1].set_xlim(0, fmax)
    axs[0, 1].set_xlabel(S.frequency_label(p))
    axs[0, 1].set_ylabel(S.label(p, c, "amplitude of"))
    if pilot.aliased > ALIASED_SHARE:
        axs[0, 1].set_title(f"(b) frequency spectrum (aliased: {100 * pilot.aliased:.3g} % of the power\nlies above "
                            f"{pilot.nyquist:.4g} {f.frequency_unit}, the sampled series' Nyquist frequency)")
    else:
        axs[0, 1].set_title("(b) frequency spectrum")

    ph = dense.t <= dense.t[0] + phase * (1 + 1e-12)
    draw_phase(axs[1, 0], kc * dense.x[ph], kv * dense.v[ph], dense.t[ph], S.time_label(p))
    axs[1, 0].set_xlabel(S.label(p, c))
    axs[1, 0].set_ylabel(v_label)
    axs[1, 0].set_title(f"(c) phase portrait ({span_text(p, float(dense.t[ph][-1] - dense.t[0]))}, colour: time)")

    n_pts = len(px)
    axs[1, 1].plot(kc * px, kv * pv, "o", ms=2.2 if n_pts > 150 else 3.5, mew=0, color="0.15", alpha=0.8)
    for axis, pts, series in (("x", kc * px, kc * dense.x), ("y", kv * pv, kv * dense.v)):
        _readable_limits(axs[1, 1], axis, pts, series)
    axs[1, 1].set_xlabel(S.label(p, c))
    axs[1, 1].set_ylabel(v_label)
    sec = getattr(an, "section", None)
    every = ("once per excitation period" if sec is None or getattr(sec, "common", True)
             else f"every {sec.period:.3g} {f.time_unit}")
    axs[1, 1].set_title(f"(d) Poincare map ({n_pts} points, {every})")
    for ax in axs.flat:
        ax.grid(alpha=0.3)
        S.plain_ticks(ax)
        if ax.title.get_fontsize() > TITLE_SIZE:
            ax.title.set_fontsize(TITLE_SIZE)
    fig.suptitle(title or _title(an, figure))
    for _ in range(2):  # the layout sizes the axes, the labels fit the axes
        fig.tight_layout()
        fit_axis_labels(fig)
    fig.tight_layout()
    for ax in axs.flat:
        S.fit_ticks(ax)
    shown = [(pk.frequency, kc * pk.amplitude, _peak_label(sp, pk) if pk.label != BROAD_BAND else pk.label)
             for pk in an.peaks[:LABELLED_PEAKS] if 0 < pk.frequency <= fmax]
    _place_peak_labels(axs[0, 1], shown, fmax, top)
    why = an.resolution_text(kc, S.scale(p, c)[1]) if hasattr(an, "resolution_text") else ""
    if why:
        # nothing above the integration's noise: the panel says so rather than show round-off as lines
        axs[0, 1].text(0.5, 0.5, "\n".join(textwrap.fill(part, 46) for part in why.split("; ")), transform=axs[0, 1].transAxes, ha="center",
                       va="center", fontsize=8.5, bbox=dict(boxstyle="round", fc="white", ec="0.6", alpha=0.9))
    if path is not None:
        save_figure(fig, path, dpi=110)
        plt.close(fig)
    return fig


def _readable_limits(ax, axis: str, pts, series) -> None:
    """Points that coincide to a tiny fraction of the motion's range (a period-n orbit) are
    shown in a window of 5 % of that range around them, so the tick labels stay readable."""
    if series is None or len(pts) == 0:
        return
    size = float(np.ptp(series))
    if size > 0 and float(np.ptp(pts)) < 1e-3 * size:
        mid = 0.5 * (float(np.max(pts)) + float(np.min(pts)))
        getattr(ax, f"set_{axis}lim")(mid - 0.05 * size, mid + 0.05 * size)


__all__ = ["four_panel", "operating_point_text", "revolution_body", "span_text", "dominant_period", "waveform_span",
           "spectrum_limit", "fit_axis_labels"]
