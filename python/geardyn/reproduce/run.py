"""Runs the studies into `OUT/data`, resuming from what is already there."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from .. import presets
from ..analysis.analyze import analyze, steady_state
from ..atomic import make_folder, write_netcdf, write_text
from ..analysis.classify import classify
from ..errors import Interrupted, ParameterError
from ..export import save_analysis
from ..plot.analysis import four_panel
from ..analysis.simulate import simulate
from ..sweep.run import sweep
from ..varied import expand
from ..sweep.store import store_matches
from .branch import run_branch
from . import geometry_onset as G
from .studies import STUDIES, Sizes, Study, base_params, by_fig


def _log(msg: str, quiet: bool) -> None:
    if not quiet:
        print(f"[reproduce] {msg}", file=sys.stderr, flush=True)


def _other_settings(path: Path, overwrite: bool, quiet: bool) -> None:
    """`path` holds a result computed with other settings: recompute it only if told to."""
    if not overwrite:
        raise ParameterError(f"'{path}' was computed with other settings: run reproduce with --overwrite to recompute it "
                             "(or choose another --out)")
    _log(f"{path.name} was made with other settings: recomputing it (--overwrite)", quiet)


def _study_sweep(p, param, values, store: Path, overwrite: bool, quiet: bool, **kw):
    """A sweep into `store`: resumed (after verifying the store) when it exists with the
    same settings, replaced only with `overwrite`."""
    if store.exists() and not store_matches(store, p, param, values, **kw):
        _other_settings(store, overwrite, quiet)
    try:
        return sweep(p, param, values, store=store, resume=store.exists(), overwrite=overwrite, **kw)
    except Interrupted as e:
        raise Interrupted(f"reproduction interrupted in {store.name} ({e.done}/{e.total} points kept); "
                          "run the same reproduce command again to continue") from None


def run_sweep(study: Study, sizes: Sizes, data: Path, workers, dask, quiet: bool, overwrite: bool = False):
    p = base_params(study)
    store = data / f"{study.fig}.zarr"
    kw = dict(transient_revolutions=sizes.transient, samples=sizes.samples, coords=("y1", "dy1"), lyapunov=sizes.lyapunov,
              lyapunov_periods=max(sizes.lyapunov_periods, 10), workers=workers, dask=dask,
              series_per_mesh=sizes.series_per_mesh, progress=not quiet)
    return _study_sweep(p, study.param, study.values(sizes), store, overwrite, quiet, **kw)


def run_point(study: Study, sizes: Sizes, data: Path, quiet: bool, overwrite: bool = False):
    """The four-panel analysis; reused from data/figN/ when its inputs match."""
    p = base_params(study)
    out = data / study.fig
    key = json.dumps({"params": p.to_dict(), "sizes": sizes.__dict__}, sort_keys=True, default=list)
    stamp = out / "inputs.json"
    if stamp.exists() and stamp.read_text() == key and (out / "analysis.json").exists():
        return json.loads((out / "analysis.json").read_text())
    if stamp.exists():
        _other_settings(out, overwrite, quiet)
    an = analyze(p, transient_revolutions=sizes.transient, samples=sizes.point_samples,
                 lyapunov_periods=sizes.point_lyapunov_periods, progress=False if quiet else None)
    save_analysis(an, out, overwrite=True)  # this study's own analysis: same settings (or --overwrite)
    four_panel(an, out / "four_panel.png", figure=study.fig.replace("fig", "Fig. "))  # titled with its figure
    write_text(stamp, key)
    return json.loads((out / "analysis.json").read_text())


def run_compare(study: Study, sizes: Sizes, data: Path, quiet: bool, overwrite: bool = False):
    """Fig. 4: the dynamic transmission error of the 2-DOF and the 8-DOF model."""
    import xarray as xr  # heavy: imported on first use

    path = data / "fig4.nc"
    key = json.dumps(sizes.__dict__, sort_keys=True, default=list)
    if path.exists():
        with xr.open_dataset(path) as old:
            if old.attrs.get("sizes") == key:
                return old.load()
        _other_settings(path, overwrite, quiet)
    p8 = presets.zhou2015().replace(speed_rpm=study.speed_rpm)
    p2 = presets.shen2dof().replace(speed_rpm=study.speed_rpm)
    tr = max(sizes.transient / 4, 5)
    n_rev = 2.0
    a = simulate(p8, revolutions=n_rev, transient_revolutions=tr, samples_per_mesh=64, progress=False)
    b = simulate(p2, revolutions=n_rev, transient_revolutions=tr, samples_per_mesh=64, progress=False)
    ds = xr.Dataset({"delta_8dof": ("time", a.delta), "delta_2dof": ("time", b.delta[: len(a.t)]),
                     "mesh_force_8dof": ("time", a.mesh_force), "mesh_force_2dof": ("time", b.mesh_force[: len(a.t)])},
                    coords={"time": a.t})
    ds.attrs["sizes"] = key
    ds.attrs["speed_rpm"] = study.speed_rpm
    write_netcdf(ds, path)
    return ds


def run_mesh_probe(study: Study, value: float, sizes: Sizes, data: Path, quiet: bool = True,
                   overwrite: bool = False) -> dict:
    """The paper's "quasi-periodic" at small excitation, read with a mesh-period
    section: one operating point of `study` sampled once per mesh period."""
    p = expand(base_params(study), study.param, value)
    path = data / f"{study.fig}_mesh_section.json"
    key = json.dumps({"params": p.to_dict(), "sizes": sizes.__dict__}, sort_keys=True, default=list)
    if path.exists():
        old = json.loads(path.read_text())
        if old.get("key") == key:
            return old
        _other_settings(path, overwrite, quiet)
    samples = 3 * p.z1
    mesh = steady_state(p, transient_revolutions=sizes.transient, samples=samples, section="mesh",
                        series_per_mesh=sizes.series_per_mesh, progress=False if quiet else None)
    exc = steady_state(p, transient_revolutions=sizes.transient, samples=max(sizes.samples, 8),
                       series_per_mesh=sizes.series_per_mesh, progress=False if quiet else None)
    out = {"key": key, "param": study.param, "value": value}
    for name, st in (("mesh", mesh), ("excitation", exc)):
        pts = np.column_stack([st.section("y1"), st.section("dy1")])
        cl = classify(pts, period=st.period, scale=[np.ptp(st["y1"]), np.ptp(st["dy1"])])
        out[name] = {"label": cl.label, "distinct_points": cl.distinct_points, "samples": len(pts)}
    write_text(path, json.dumps(out, indent=2))
    return out


def run_sensitivity(sizes: Sizes, data: Path, workers, dask, quiet: bool, overwrite: bool = False) -> dict:
    """Onset of chaos in the Fig. 5 sweep for a grid of (eps, kd_ks)."""
    base = presets.zhou2015()
    ers = np.linspace(0.0, 5e-5, sizes.sens_er_values)
    rows = []
    for eps in sizes.sens_eps:
        for r in sizes.sens_kd_ks:
            p = base.replace(eps=float(eps), kd_ks=float(r))
            store = data / f"sens_eps{eps:g}_kd{r:g}.zarr"
            kw = dict(transient_revolutions=sizes.transient, samples=sizes.samples, coords=("y1",), spectrum=False,
                      workers=workers, dask=dask, series_per_mesh=sizes.series_per_mesh, progress=False)
            ds = _study_sweep(p, "er", ers, store, overwrite, quiet, **kw)
            chaotic = ds["er"].values[ds["motion"].values == 2]
            rows.append({"eps": float(eps), "kd_ks": float(r), "onset_er": float(chaotic.min()) if len(chaotic) else None,
                         "chaotic_fraction": float(np.mean(ds["motion"].values == 2))})
            _log(f"sensitivity eps={eps:g} kd_ks={r:g}: onset of chaos at er = {rows[-1]['onset_er']}", quiet)
    # the sweep the grid varies (the claims attach its spread only to that sweep's onset of chaos)
    return {"study": "fig5", "speed_rpm": float(base.speed_rpm), "er_values": ers.tolist(), "rows": rows}


def run_geometry_onset(sizes: Sizes, data: Path, workers, dask, quiet: bool, overwrite: bool = False) -> tuple[dict, dict]:
    """The Fig. 5 sweep on the seed system as a train, on the rectangular wave and on the
    geometry's mesh stiffness (reproduce/geometry_onset.py): (the numbers, the two sweeps)."""
    ers = np.linspace(0.0, 5e-5, sizes.sens_er_values)
    kw = dict(transient_revolutions=sizes.transient, samples=sizes.samples, coords=(G.COORD,), spectrum=False,
              workers=workers, dask=dask, series_per_mesh=sizes.series_per_mesh, progress=False)
    out = {"study": "fig5", "speed_rpm": 800.0, "er_values": ers.tolist(), "geometry": G.geometry_facts()}
    sweeps = {}
    for name, system in G.systems().items():
        sweeps[name] = _study_sweep(system, G.PARAM, ers, data / f"fig5_{name}_train.zarr", overwrite, quiet, **kw)
        out["table" if name == "geometry" else name] = row = G.onset(sweeps[name])
        _log(f"mesh stiffness {name}: onset of chaos at er = {row['onset_er']}", quiet)
    return out, sweeps


def _stored(study: Study, data: Path) -> bool:
    """Whether results of `study` are already on disk (they are reused where their inputs match)."""
    return {"sweep": data / f"{study.fig}.zarr", "point": data / study.fig / "inputs.json",
            "compare": data / "fig4.nc"}[study.kind].exists()


def run_all(out: Path, sizes: Sizes, workers=None, dask=None, quiet: bool = False, overwrite: bool = False) -> dict:
    data = make_folder(out / "data")
    results: dict = {"stored_before": [st.fig for st in STUDIES if _stored(st, data)]}
    for st in STUDIES:
        _log(f"{st.fig}: {st.title}", quiet)
        if st.kind == "sweep":
            results[st.fig] = run_sweep(st, sizes, data, workers, dask, quiet, overwrite)
        elif st.kind == "point":
            results[st.fig] = run_point(st, sizes, data, quiet, overwrite)
        else:
            results[st.fig] = run_compare(st, sizes, data, quiet, overwrite)
    _log("the small-excitation motions at a mesh-period section", quiet)

    results["fig5_mesh"] = run_mesh_probe(by_fig("fig5"), 0.35e-5, sizes, data, quiet, overwrite)
    results["fig9_mesh"] = run_mesh_probe(by_fig("fig9"), 60.0, sizes, data, quiet, overwrite)
    _log("sensitivity of the onset of chaos to eps and kd_ks", quiet)
    results["sensitivity"] = run_sensitivity(sizes, data, workers, dask, quiet, overwrite)
    write_text(data / "sensitivity.json", json.dumps(results["sensitivity"], indent=2))
    _log("onset of chaos on the geometry's mesh stiffness", quiet)
    results["geometry_onset"], results["fig5_trains"] = run_geometry_onset(sizes, data, workers, dask, quiet, overwrite)
    gpath, gtext = data / "geometry_onset.json", json.dumps(results["geometry_onset"], indent=2)
    if not gpath.exists() or gpath.read_text() != gtext:  # kept as is when a rerun finds the same
        write_text(gpath, gtext)
    results["branch"] = run_branch(sizes, data, lambda m: _log(m, quiet), lambda p: _other_settings(p, overwrite, quiet))
    return results
