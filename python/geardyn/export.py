"""Result files: CSV exports a spreadsheet or pandas reads directly (a trajectory,
one row per output time; a sweep summary, one row per swept value) and the folder
of an analysis (`save_analysis`: numbers, data and the four-panel figure).

The first line is a comment naming the content ("# geardyn ..."); read with
``pandas.read_csv(path, comment="#")``. Column names carry their units, e.g.
``y1 (m)``, ``t (s)``, ``K (dimensionless)``."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np

from ._core import __version__
from .analysis.analyze import Analysis, _jsonable
from .atomic import check_files_in, make_folder, write_netcdf, write_text
from .errors import GeardynError
from .sweep.spec import swept_dims
from .model import facts, facts_of
from .plot.analysis import four_panel
from .plot.style import MOTION_NAMES, base_unit, params_model

MARK = "# geardyn "


def _unit(source, name: str) -> str:
    """The unit of `name` for a column header; `source`: the parameters or a stored result (labels)."""
    return base_unit(source, name) or "dimensionless"


def _per_time(source) -> str:
    """The unit of a rate (a Lyapunov exponent): 1/s, or per unit of a dimensionless time."""
    f = facts_of(source)
    return "1/time unit" if f.dimensionless else f"1/{f.time_unit}"


def check_csv(path, overwrite: bool, option: str = "--csv") -> Path:
    """An existing file is replaced only with `overwrite` and only if geardyn wrote it."""
    p = Path(path)
    if p.exists():
        mine = p.is_file() and p.read_text(errors="replace")[: len(MARK)] == MARK
        if not (overwrite and mine):
            what = "a geardyn CSV export" if mine else "a file geardyn did not write"
            raise GeardynError(f"{option} '{path}' exists ({what}): "
                               + ("add --overwrite to replace it" if mine else "choose another name"))
    if not p.parent.exists():
        raise GeardynError(f"{option} '{path}': the folder '{p.parent}' does not exist")
    return p


def _write(path: Path, title: str, header: list[str], rows) -> Path:
    buf = io.StringIO()
    buf.write(f"{MARK}{title}\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return write_text(path, buf.getvalue())


def trajectory_csv(traj, path, *, overwrite: bool = False) -> Path:
    """Every state and observable of a `Trajectory` over time, in SI units."""
    path = check_csv(path, overwrite)
    model = traj.params.model
    names = list(traj.names)
    f = facts(traj.params)
    t_unit = "dimensionless" if f.dimensionless else f.time_unit
    header = [f"t ({t_unit})"] + [f"{n} ({_unit(traj.params, n)})" for n in names]
    cols = np.column_stack([traj.t] + [np.asarray(traj[n]) for n in names])
    rows = ([repr(float(v)) for v in r] for r in cols)
    # the angles and their rates are deviations from the nominal rotation (docs/model.md): say so where they are
    note = "; angles th and rates dth are deviations from the nominal rotation w t" if any(
        n.endswith((".th", ".dth")) or n.startswith(("th", "dth")) for n in names) and not f.dimensionless else ""
    return _write(path, f"trajectory of model '{model}' (geardyn {__version__}){note}", header, rows)


def sweep_summary_csv(ds, path, *, overwrite: bool = False) -> Path:
    """One row per swept value (and branch): the swept values, the motion class and
    its numbers (period, K, lambda_max, contact events) and min / max / RMS of each channel."""
    path = check_csv(path, overwrite)
    spec = json.loads(ds.attrs["spec_json"])
    params = spec["params"]
    model = params_model(ds)
    src = ds  # units from the parameters stored with the sweep
    coords = [str(c) for c in ds["coord"].values]
    sub = ds.stack(point=[d for d in ds["motion"].dims]) if ds["motion"].ndim > 1 else ds
    dims = list(ds["motion"].dims)
    header = [f"{p} ({_unit(src, p)})" for p in params] + (["branch"] if "branch" in dims else [])
    header += ["done", "motion", "motion code", "period n", "K (dimensionless)",
               f"lambda_max ({_per_time(src)})", "contact losses", "back impacts"]
    for c in coords:
        u = _unit(src, c)
        header += [f"{c} min ({u})", f"{c} max ({u})", f"{c} rms ({u})"]
    rows = []
    n = sub["motion"].size
    for i in range(n):
        pt = sub.isel(point=i) if "point" in sub.dims else sub.isel({dims[0]: i})
        row = [repr(float(pt[d].values)) for d in swept_dims(ds)]
        if "branch" in dims:
            row.append(str(pt["branch"].values))
        code = int(pt["motion"].values)
        row += [bool(pt["done"].values), MOTION_NAMES.get(code, "?"), code, int(pt["period"].values),
                _num(pt["K"].values), _num(pt["lyapunov"].values), int(pt["contact_losses"].values),
                int(pt["back_impacts"].values)]
        for c in coords:
            row += [_num(pt[k].sel(coord=c).values) for k in ("minimum", "maximum", "rms")]
        rows.append(row)
    return _write(path, f"sweep summary over {', '.join(params)} of model '{model}' (geardyn {__version__})", header,
                  rows)


def _num(v) -> str:
    v = float(v)
    return repr(v) if np.isfinite(v) else ""


#: The files `save_analysis` writes and the kind of geardyn result each is.
ANALYSIS_FILES = {"analysis.json": "analysis json", "analysis.nc": "analysis netcdf", "four_panel.png": "figure"}


def save_analysis(an: Analysis, out_dir: str | Path, *, overwrite: bool = False) -> dict[str, Path]:
    """Writes analysis.json, analysis.nc (series, section points) and the four-panel PNG
    of `an` into `out_dir` (created if only its last level is missing), each atomically.
    An existing file is replaced only with `overwrite=True`, and only a geardyn one."""
    out = check_files_in(out_dir, ANALYSIS_FILES, overwrite)
    make_folder(out)
    paths = {"json": out / "analysis.json", "netcdf": out / "analysis.nc", "figure": out / "four_panel.png"}
    write_text(paths["json"], json.dumps(an.to_dict(), indent=2, default=_jsonable))
    write_netcdf(an.to_xarray(), paths["netcdf"])
    four_panel(an, paths["figure"])
    return paths


__all__ = ["trajectory_csv", "sweep_summary_csv", "check_csv", "save_analysis", "ANALYSIS_FILES"]
