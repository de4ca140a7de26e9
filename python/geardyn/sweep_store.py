"""Where sweep results go: memory, and optionally a Zarr store written chunk by
chunk (data first, then the chunk's `done` flags; zarr writes each chunk file
atomically), so an interrupted sweep loses no finished point and can resume."""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from .atomic import check_output, is_sweep_store, store_progress
from .errors import ParameterError
from .simulate import model_info

VARS_POINT = ("contact_losses", "impacts", "back_impacts", "lyapunov", "lyapunov_stderr", "K", "motion", "period",
              "final_time", "error")


def _quiet():
    ctx = warnings.catch_warnings()
    ctx.__enter__()
    warnings.filterwarnings("ignore", message=".*does not have a Zarr V3 specification.*")
    warnings.filterwarnings("ignore", category=UserWarning, module="zarr")
    warnings.filterwarnings("ignore", category=FutureWarning, module="zarr")
    return ctx


class Target:
    """In-memory results of a sweep plus their optional Zarr store."""

    def __init__(self, p, spec, points, chunk: int, store, resume: bool, overwrite: bool = False):
        from . import __version__
        from .sweep import n_orders

        self.p, self.spec, self.points, self.chunk = p, spec, points, chunk
        self.store = None if store is None else str(Path(store))
        n, ns, nc = len(points), spec.samples, len(spec.coords)
        info = model_info(p)
        dim = info["dim"]
        n_ord = n_orders(spec, p) if spec.spectrum else 0
        self.arrays: dict[str, np.ndarray] = {
            "poincare": np.full((n, ns, nc), np.nan),
            "amplitude": np.full((n, nc, n_ord), np.nan),
            "minimum": np.full((n, nc), np.nan),
            "maximum": np.full((n, nc), np.nan),
            "rms": np.full((n, nc), np.nan),
            "contact_losses": np.full(n, -1, dtype=np.int64),
            "impacts": np.full(n, -1, dtype=np.int64),
            "back_impacts": np.full(n, -1, dtype=np.int64),
            "lyapunov": np.full(n, np.nan),
            "lyapunov_stderr": np.full(n, np.nan),
            "K": np.full(n, np.nan),
            "motion": np.full(n, -1, dtype=np.int8),
            "period": np.zeros(n, dtype=np.int16),
            "final_state": np.full((n, dim), np.nan),
            "final_time": np.full(n, np.nan),
            "steps": np.full(n, -1, dtype=np.int64),
            "rhs_evals": np.full(n, -1, dtype=np.int64),
            "error": np.full(n, "", dtype="<U240"),
            "done": np.zeros(n, dtype=bool),
        }
        self.state_names = list(info["state_names"])
        self.attrs = {
            "geardyn_version": __version__,
            "model": p.model,
            "params_toml": p.to_toml(),
            "spec_json": spec.to_json(),
            "motion_codes": json.dumps({"-1": "failed", "0": "period-n", "1": "quasi-periodic", "2": "chaotic"}),
            "note": "poincare: stroboscopic section points; amplitude: single-sided amplitude spectrum over 'order' "
                    "(multiples of f_r; of Omega/2pi for the SDOF model); contact counts over the sampled periods",
        }
        self.f_ref = np.array([_f_ref_of(p, spec, pt) for pt in points])
        self.order = np.arange(n_ord) / (spec.samples * _period(p, spec) * self.f_ref[0]) if n_ord else np.zeros(0)
        if self.store is not None:
            self._open(resume, overwrite)

    def _open(self, resume: bool, overwrite: bool) -> None:
        """Resumes, replaces or creates the store; refuses whatever would lose data."""
        path = Path(self.store)
        if resume and not path.exists():
            raise ParameterError(f"sweep store '{self.store}' does not exist: nothing to resume (start it without --resume)")
        if resume and is_sweep_store(path):
            if self._matches(path):
                self._load()
                return
            if not overwrite:
                raise ParameterError(
                    f"cannot resume '{self.store}': it was made with other parameters or sweep settings "
                    "(use a new store, or replace it with --overwrite)"
                )
        hint = ""
        if is_sweep_store(path) and not overwrite:
            done, n = store_progress(path)
            hint = "continue it with --resume" if done < n else "it is complete: read it with open_sweep or geardyn plot"
        check_output(path, "sweep store", overwrite, hint=hint)
        self._create()

    # -- bookkeeping ----------------------------------------------------------
    def chunks(self) -> list[tuple[int, int]]:
        n = len(self.points)
        return [(a, min(a + self.chunk, n)) for a in range(0, n, self.chunk)]

    def todo(self) -> list[tuple[int, int]]:
        return [(a, b) for a, b in self.chunks() if not self.arrays["done"][a:b].all()]

    def n_done(self) -> int:
        return int(self.arrays["done"].sum())

    def start_of(self, a: int):
        """Start state and time of point `a` in a continuation sweep."""
        if a == 0:
            return None, 0.0
        x = self.arrays["final_state"][a - 1]
        t = float(self.arrays["final_time"][a - 1])
        if not np.all(np.isfinite(x)):
            return None, 0.0
        return np.ascontiguousarray(x), t

    def write(self, a: int, results: list[dict]) -> None:
        b = a + len(results)
        for i, r in enumerate(results):
            for k, v in r.items():
                self.arrays[k][a + i] = v
        self.arrays["done"][a:b] = True
        if self.store is not None:
            ds = self._dataset(slice(a, b))
            ctx = _quiet()
            try:
                ds.drop_vars(["done"]).to_zarr(self.store, region={"point": slice(a, b)})
                ds[["done"]].to_zarr(self.store, region={"point": slice(a, b)})
            finally:
                ctx.__exit__(None, None, None)

    # -- datasets -------------------------------------------------------------
    def _dataset(self, sl: slice | None = None):
        import xarray as xr

        sl = sl or slice(None)
        A = self.arrays
        dims = {
            "poincare": ("point", "sample", "coord"), "amplitude": ("point", "coord", "order"),
            "minimum": ("point", "coord"), "maximum": ("point", "coord"), "rms": ("point", "coord"),
            "final_state": ("point", "state"),
        }
        data = {k: (dims.get(k, ("point",)), A[k][sl]) for k in A}
        ds = xr.Dataset(data)
        if sl == slice(None):
            ds = ds.assign_coords(self._coords())
            ds.attrs.update(self.attrs)
        return ds

    def _coords(self) -> dict[str, Any]:
        pts = np.array(self.points, dtype=float)
        c: dict[str, Any] = {name: ("point", pts[:, j]) for j, name in enumerate(self.spec.params)}
        c.update(sample=np.arange(self.spec.samples), coord=list(self.spec.coords), order=self.order,
                 state=self.state_names, f_ref=("point", self.f_ref))
        if self.spec.follow:
            n = len(self.points) // 2
            c["branch"] = ("point", np.array(["up"] * n + ["down"] * n))
        return c

    def _create(self) -> None:
        path = Path(self.store)
        if path.exists() and is_sweep_store(path):
            import shutil

            shutil.rmtree(path)  # a geardyn sweep store, replaced as asked (overwrite=True)
        ds = self._dataset()
        enc = {k: {"chunks": (self.chunk,) + ds[k].shape[1:]} for k in self.arrays}
        ctx = _quiet()
        try:
            ds.to_zarr(self.store, mode="w", encoding=enc, compute=True)
        finally:
            ctx.__exit__(None, None, None)

    def _matches(self, path: Path) -> bool:
        attrs = json.loads((path / "zarr.json").read_text()).get("attributes", {})
        return attrs.get("spec_json") == self.attrs["spec_json"] and attrs.get("params_toml") == self.attrs["params_toml"]

    def _load(self) -> None:
        import xarray as xr

        ctx = _quiet()
        try:
            old = xr.open_zarr(self.store).load()
        finally:
            ctx.__exit__(None, None, None)
        for k in self.arrays:
            self.arrays[k][...] = old[k].values

    def result(self):
        """The sweep as a Dataset with the swept parameters as dimensions."""
        return tidy(self._dataset())


def tidy(ds):
    """From the flat `point` layout to dimensions named by the swept parameters
    (`branch` too for continuation sweeps) and `frequency` in Hz at fixed speed."""
    spec = json.loads(ds.attrs["spec_json"])
    params = spec["params"]
    if spec["follow"]:
        n = ds.sizes["point"] // 2
        up = ds.isel(point=slice(0, n))
        down = ds.isel(point=slice(n, 2 * n)).isel(point=slice(None, None, -1))
        import xarray as xr

        ds = xr.concat([up.drop_vars("branch"), down.drop_vars("branch")], dim="branch").assign_coords(branch=["up", "down"])
        ds = ds.swap_dims(point=params[0])
    elif len(params) == 1:
        ds = ds.swap_dims(point=params[0])
    else:
        ds = ds.set_index(point=params).unstack("point")
    if "order" in ds.dims and np.allclose(ds["f_ref"].values, ds["f_ref"].values.flat[0]):
        f = float(ds["f_ref"].values.flat[0])
        ds = ds.assign_coords(frequency=("order", ds["order"].values * f)).swap_dims(order="frequency")
        ds["frequency"].attrs["units"] = "Hz" if ds.attrs.get("model") != "sdof" else "1/time unit"
    return ds


def open_sweep(store: str | Path):
    """Opens a sweep store (finished or partial; `done` marks the computed points)."""
    import xarray as xr

    if not Path(store).exists():
        raise ParameterError(f"sweep store '{store}' does not exist")
    ctx = _quiet()
    try:
        ds = xr.open_zarr(str(store)).load()
    finally:
        ctx.__exit__(None, None, None)
    if "spec_json" not in ds.attrs:
        raise ParameterError(f"'{store}' is not a geardyn sweep store")
    return tidy(ds)


def store_matches(store: str | Path, p, param, values, **settings) -> bool:
    """Whether the sweep store at `store` was made with these parameters and sweep
    settings (the arguments of `sweep`; those that do not shape the results are ignored)."""
    import inspect

    from .sweep import make_spec

    known = inspect.signature(make_spec).parameters
    spec = make_spec(p, param, values, **{k: v for k, v in settings.items() if k in known})
    try:
        attrs = json.loads((Path(store) / "zarr.json").read_text()).get("attributes", {})
    except Exception:
        return False
    return attrs.get("spec_json") == spec.to_json() and attrs.get("params_toml") == p.to_toml()


def _period(p, spec) -> float:
    info = model_info(p)
    return info["mesh_period"] if spec.section == "mesh" else info["excitation_period"]


def _f_ref_of(p, spec, pt) -> float:
    from .sweep import _apply, _f_ref

    return _f_ref(_apply(p, spec.params, pt))


__all__ = ["Target", "open_sweep", "tidy"]
