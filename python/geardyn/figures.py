"""Figures of analyses: the paper's four-panel response figure."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

if TYPE_CHECKING:  # pragma: no cover
    from .analysis import Analysis


def four_panel(an: "Analysis", path: str | Path | None = None, *, revolutions_shown: float = 5.0, title: str | None = None):
    """(a) time waveform, (b) amplitude spectrum, (c) phase portrait, (d) Poincare map,
    as in the seed paper's Figs. 6 and 10, with the classification in the title."""
    st = an.steady
    c = an.coord
    from .analysis import velocity_of

    v = velocity_of(st.params, c)
    fig, axs = plt.subplots(2, 2, figsize=(10, 7.5))
    t = st.t_series
    t_rev = st.params.revolution_period
    show = t <= t[0] + revolutions_shown * t_rev
    axs[0, 0].plot(t[show], st[c][show], lw=0.7)
    axs[0, 0].set_xlabel("t (s)" if st.params.model != "sdof" else "tau")
    axs[0, 0].set_ylabel(c)
    axs[0, 0].set_title("(a) time waveform")
    sp = an.spectrum
    fmax = min(sp.frequency[-1], 3.2 * (sp.f_m or sp.frequency[-1]))
    sel = sp.frequency <= fmax
    axs[0, 1].plot(sp.frequency[sel], sp.amplitude[sel], lw=0.7)
    for pk in an.peaks[:5]:
        if pk.frequency <= fmax and pk.label:
            axs[0, 1].annotate(pk.label, (pk.frequency, pk.amplitude), fontsize=8, xytext=(3, 3), textcoords="offset points")
    axs[0, 1].set_xlabel(f"frequency ({sp.units})")
    axs[0, 1].set_ylabel(f"amplitude of {c}")
    axs[0, 1].set_title("(b) frequency spectrum")
    if v in st.coords:
        axs[1, 0].plot(st[c], st[v], lw=0.3)
        axs[1, 0].set_ylabel(v)
    axs[1, 0].set_xlabel(c)
    axs[1, 0].set_title("(c) phase portrait")
    if c in st.state_names and v in st.state_names:
        axs[1, 1].plot(st.section(c), st.section(v), ".", ms=3)
        axs[1, 1].set_xlabel(c)
        axs[1, 1].set_ylabel(v)
    axs[1, 1].set_title("(d) Poincare map")
    for ax in axs.flat:
        ax.grid(alpha=0.3)
        ax.ticklabel_format(axis="both", style="sci", scilimits=(-3, 4))
    cl = an.classification
    lam = f", lambda_max = {cl.lyapunov:.3g} 1/s" if cl.lyapunov is not None else ""
    K = f", K = {cl.K:.2f}" if cl.K is not None else ""
    fig.suptitle(title or f"{st.params.model}: {cl.label}{lam}{K}")
    fig.tight_layout()
    if path is not None:
        from .atomic import save_figure

        save_figure(fig, path, dpi=110)
        plt.close(fig)
    return fig


__all__ = ["four_panel"]
