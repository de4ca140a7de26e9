"""Reproduce the seed paper end to end: run every study (Figs. 4-12), draw the
figures, check each of the paper's claims against the data, write a report.

    geardyn.reproduce("out", quick=True)   # or: geardyn reproduce --out out --quick
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from .claims import CLAIMS, evaluate_all
from .figures import fig_compare, fig_sensitivity, fig_sweep
from .report import write_html, write_markdown
from .run import run_all
from .studies import FULL, QUICK, STUDIES, TEST, Sizes


def reproduce(out: str | Path = "reproduction", *, quick: bool = True, workers: int | None = None, dask=None,
              quiet: bool = False, sizes: Sizes | None = None, overwrite: bool = False) -> dict:
    """Runs every study of the paper into `out` (resuming from its stores), writes
    fig4.png ... fig12.png, sensitivity.png, report.md, report.html and
    verdicts.json; returns the verdicts and the paths.

    Running it again on the same `out` resumes: data computed with the same settings
    is kept (each store verified first), figures and report are drawn again from it.
    Data computed with other settings is replaced only with `overwrite=True`; a file
    in the way that geardyn did not write is never touched (the call refuses)."""
    from .. import __version__
    from ..atomic import check_files_in, make_folder, written

    sizes = sizes or (QUICK if quick else FULL)
    files = {f"{st.fig}.png": "figure" for st in STUDIES}
    files.update({"sensitivity.png": "figure", "report.md": "report", "report.html": "report", "verdicts.json": "verdicts"})
    # reproduce's own figures and report are redrawn from the kept data: replacing them is its resume
    out = make_folder(check_files_in(out, files, overwrite=True))
    t0 = time.perf_counter()
    results = run_all(out, sizes, workers=workers, dask=dask, quiet=quiet, overwrite=overwrite)
    figures = {}
    for st in STUDIES:
        path = out / f"{st.fig}.png"
        if st.kind == "sweep":
            figures[st.fig] = fig_sweep(results[st.fig], f"{st.fig.replace('fig', 'Fig. ')}: {st.title}", path)
        elif st.kind == "compare":
            figures[st.fig] = fig_compare(results[st.fig], f"Fig. 4: {st.title}", path)
        else:
            import shutil

            with written(path) as tmp:
                shutil.copyfile(out / "data" / st.fig / "four_panel.png", tmp)
            figures[st.fig] = path
    figures["sensitivity"] = fig_sensitivity(results["sensitivity"], out / "sensitivity.png")
    verdicts = evaluate_all(results)
    mode = "quick" if sizes is QUICK else "full" if sizes is FULL else "custom"
    header = (f"geardyn {__version__}, {mode} run ({sizes.er_values} values per e_r sweep, {sizes.tr_values} per T_r sweep, "
              f"{sizes.transient:g} transient revolutions, {sizes.samples} section periods per value; motion classes from "
              f"Poincare periodicity{', Lyapunov exponents' if sizes.lyapunov else ''} and the 0-1 test), "
              f"computed in {time.perf_counter() - t0:.0f} s. Data behind every figure: data/.")
    md = write_markdown(out, verdicts, figures, results["sensitivity"], header)
    ht = write_html(out, verdicts, figures, results["sensitivity"], header)
    from ..atomic import write_text

    write_text(out / "verdicts.json", json.dumps([v.to_dict() for v in verdicts], indent=2, default=str))
    return {"verdicts": verdicts, "report_md": md, "report_html": ht, "figures": figures}


__all__ = ["reproduce", "Sizes", "QUICK", "FULL", "TEST", "CLAIMS"]
