"""Where sweep results go: memory, and optionally a Zarr store that proves what it holds.

The store (Zarr v3, one folder) is built under a temporary name with every array
and its metadata, then renamed into place: a store that exists is complete in
its layout. Every chunk of every variable is compressed with zstd and carries a
CRC32C checksum (the `crc32c` codec), and each finished chunk of points is
written data first, then its `done` flags (the completion record); a chunk that
is rewritten (its failed points retried) has its flags cleared on disk before
any of its data is replaced, so a write that stops part-way is never read as
computed. Each chunk also has a keyed digest in `chunk_digest` (written after its
data, before its flags) that binds it to its index and to this store
(`store_id`), so a chunk moved or copied in is found. Before a
store is resumed, plotted or reproduced it is verified (`geardyn.verify`):
damaged or missing chunks are named and recomputed (or the read refuses),
never taken as values. A lock file `STORE.lock` keeps a second writer out.
Points that failed keep their reason in `error` and are retried on resume.
"""

from __future__ import annotations

import contextlib
import inspect
import json
import logging
import os
import secrets
import tomllib
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis import drift
from ..analysis import response
from .._core import __version__
from .._rules import show
from ..atomic import check_output, is_sweep_store, refuse_cwd, remove, store_progress, temporary_name
from ..errors import ParameterError
from ..model import DIMENSIONLESS, facts, joint_unit, model_info, params_of, stored_params
from ..analysis.timescales import section_period
from ..varied import parameter_unit
from ..store_lock import StoreLock, _alive
from ..store_verify import StoreDamaged
from .verify import DIGEST_VAR, data_vars, digest_row, read_store
from .codes import FINISH_CODES, MOTION_CODES
from .spec import OMITTED_AT, apply_point, dim_name, grid_points, make_spec, n_orders, reference_frequency, spec_from_json

log = logging.getLogger("geardyn")
#: Layout version of the store (2: checksums, completion record, chunk size in the
#: attributes; 3: the per-point mean speed `mean_speed_rpm`; 4: the settling test's
#: `settling_decay` and `settling_periods`, which stores of format 3 lack and read as NaN;
#: 5: the response measures per mesh, bearing and stage, `geardyn.analysis.response`, NaN in older stores).
STORE_FORMAT = 5


def _quiet():
    """Silences zarr's format warnings and makes it write every chunk, even one
    equal to the fill value (so a missing chunk file always means damage)."""
    import zarr  # heavy: imported on first use

    ctx = contextlib.ExitStack()
    ctx.enter_context(warnings.catch_warnings())
    ctx.enter_context(zarr.config.set({"array.write_empty_chunks": True}))
    warnings.filterwarnings("ignore", message=".*does not have a Zarr V3 specification.*")
    warnings.filterwarnings("ignore", message=".*consolidated metadata.*")
    warnings.filterwarnings("ignore", category=UserWarning, module="zarr")
    warnings.filterwarnings("ignore", category=FutureWarning, module="zarr")
    return ctx


def _codecs():
    from zarr.codecs import Crc32cCodec, ZstdCodec  # heavy: imported on first use

    return [ZstdCodec(level=3), Crc32cCodec()]


def _points_text(a: int, b: int) -> str:
    return f"points {a}-{b - 1}"


def _values(values) -> str:
    """Swept values in short: "4 values 0.8 ... 0.9" per swept parameter."""
    try:
        return " x ".join(f"{len(v)} values {v[0]:g} ... {v[-1]:g}" if len(v) > 1 else f"1 value {v[0]:g}" for v in values)
    except (TypeError, IndexError, ValueError):
        return repr(values)[:60]


#: Command-line options of the sweep settings a store records.
SETTING_OPTIONS = {"params": "--param", "values": "--range", "transient_revolutions": "--transient",
                   "samples": "--samples", "coords": "--coords", "lyapunov": "--lyapunov",
                   "lyapunov_periods": "--lyapunov-periods", "follow": "--follow", "method": "--method",
                   "rtol": "--rtol", "steps_per_mesh": "--steps-per-mesh", "series_per_mesh": "--series-per-mesh",
                   "transient_rtol": "--transient-rtol", "finish": "--finish", "measures": "--no-measures"}


class Target:
    """In-memory results of a sweep plus their optional Zarr store."""

    def __init__(self, p, spec, points, chunk: int, store, resume: bool, overwrite: bool = False):
        self.p, self.spec, self.points, self.chunk = p, spec, points, chunk
        self.store = None if store is None else str(Path(store))
        n, ns, nc = len(points), spec.samples, len(spec.coords)
        info = model_info(p)
        dim = info["dim"]
        n_ord = n_orders(spec, p) if spec.spectrum else 0
        self.layout = response.layout(p)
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
            "mean_speed_rpm": np.full(n, np.nan),
            "settling_decay": np.full(n, np.nan),
            "settling_periods": np.full(n, np.nan),
            **{k: np.full((n, response_size(self.layout, k)), np.nan) for k in response.MEASURES if spec.measures},
            "error": np.full(n, "", dtype="<U240"),
            "done": np.zeros(n, dtype=bool),
        }
        if spec.finish in ("shoot", "fast"):  # how each point was finished (run.FINISH_CODES), before `done`
            done = self.arrays.pop("done")
            self.arrays.update(finish_used=np.full(n, -1, dtype=np.int8), multiplier=np.full(n, np.nan),
                               tangent_evals=np.full(n, -1, dtype=np.int64), done=done)
        self.state_names = list(info["state_names"])
        self.attrs = {
            "geardyn_version": __version__,
            "model": p.model,
            "params_toml": p.to_toml(),
            "spec_json": spec.to_json(),
            "motion_codes": json.dumps({str(k): v for k, v in motion_codes().items()}),
            "note": "poincare: stroboscopic section points; amplitude: single-sided amplitude spectrum over 'order' "
                    "(multiples of f_r; of Omega/2pi for the SDOF model); contact counts over the sampled periods",
        }
        if spec.finish in ("shoot", "fast"):
            self.attrs["finish_codes"] = json.dumps({str(k): v for k, v in finish_codes().items()})
        self.f_ref = np.array([_f_ref_of(p, spec, pt) for pt in points])
        self.order = np.arange(n_ord) / (spec.samples * _period(p, spec) * self.f_ref[0]) if n_ord else np.zeros(0)
        self.attrs["chunk_points"] = int(chunk)
        self.attrs["store_format"] = STORE_FORMAT
        self.lock = None
        self.retried = 0
        self._claimed: set[int] = set()  # chunks (by first point) marked done on disk that will be recomputed
        self.store_id = secrets.token_hex(16)  # the key of the chunk digests (the store's own, kept on resume)
        if self.store is not None:
            path = Path(self.store)
            refuse_cwd(path, "sweep store")
            _missing(self.store, path, resume)
            if path.parent.exists():
                self.lock = StoreLock(path).acquire()
            try:
                self._open(resume, overwrite)
            except BaseException:
                self.close()
                raise

    def close(self) -> None:
        """Releases the store's write lock."""
        if self.lock is not None:
            self.lock.release()
            self.lock = None

    def _open(self, resume: bool, overwrite: bool) -> None:
        """Resumes, replaces or creates the store; refuses whatever would lose data."""
        path = Path(self.store)
        self._clean_temporaries(path)
        if _refusals(self.store, path, self.attrs, resume, overwrite):
            try:
                self._load()
                return
            except StoreDamaged as e:
                if not overwrite:
                    raise
                log.warning(f"{e}: recomputing it (overwrite)")
                check_output(path, "sweep store", True)
        elif resume and is_sweep_store(path):  # made with other settings: replaced (overwrite)
            log.warning(f"sweep store '{self.store}': replacing it (overwrite): it was made with other settings: "
                        f"{self._differences(path)}")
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
            why = self.arrays["error"][a - 1] or "no final state"
            log.warning(f"continuation: point {a - 1} failed ({why}); point {a} starts again from the static "
                        "equilibrium")
            return None, 0.0
        return np.ascontiguousarray(x), t

    def write(self, a: int, results: list[dict]) -> None:
        """Keeps the results of points a.. and writes their chunk to the store: every
        variable first, the `done` record last (the proof that the chunk is complete);
        a chunk still marked done on disk (a retry) is unmarked before its data is replaced."""
        b = a + len(results)
        for i, r in enumerate(results):
            for k, v in r.items():
                self.arrays[k][a + i] = v
        self.arrays["done"][a:b] = True
        if self.store is not None:
            ctx = _quiet()
            try:
                if a in self._claimed:  # a chunk done on disk being rewritten (failed points retried):
                    self._zarr("done")[a:b] = False  # unclaimed first, so a part-way rewrite never reads as done
                    self._claimed.discard(a)
                names = data_vars(self.spec)[:-1]
                for k in names:
                    self._zarr(k)[a:b] = self.arrays[k][a:b]
                i = a // self.chunk  # the chunk's files bound to its index and this store, before its record
                self._zarr(DIGEST_VAR)[i] = digest_row(self.store, self.store_id, names,
                                                       {k: self._zarr(k) for k in names}, i)
                self._zarr("done")[a:b] = self.arrays["done"][a:b]
            finally:
                ctx.__exit__(None, None, None)

    # -- datasets -------------------------------------------------------------
    def _dataset(self, sl: slice | None = None):
        import xarray as xr  # heavy: imported on first use

        sl = sl or slice(None)
        A = self.arrays
        dims = {
            "poincare": ("point", "sample", "coord"), "amplitude": ("point", "coord", "order"),
            "minimum": ("point", "coord"), "maximum": ("point", "coord"), "rms": ("point", "coord"),
            "final_state": ("point", "state"),
            **{k: ("point", response.DEFINITIONS[k][0]) for k in response.MEASURES},
        }
        attrs = {"mean_speed_rpm": drift.SWEEP_SPEED_ATTRS}
        data = {k: (dims.get(k, ("point",)), A[k][sl], dict(attrs.get(k, {}))) for k in A}
        ds = xr.Dataset(data)
        if sl == slice(None):
            ds = ds.assign_coords(self._coords())
            ds.attrs.update(self.attrs)
            label(ds, self.p, self.spec)
        return ds

    def _coords(self) -> dict[str, Any]:
        pts = np.array(self.points, dtype=float)
        c: dict[str, Any] = {dim_name(name): ("point", pts[:, j]) for j, name in enumerate(self.spec.params)}
        c.update(sample=np.arange(self.spec.samples), coord=list(self.spec.coords), order=self.order,
                 state=self.state_names, f_ref=("point", self.f_ref))
        lay = self.layout
        text = lambda v: np.array(list(v), dtype=str)  # noqa: E731 - an empty list stays text
        c.update(mesh=text(lay.meshes), mesh_key=("mesh", text(lay.mesh_keys)), mesh_bodies=("mesh", text(lay.mesh_bodies)),
                 bearing=text(lay.bearing_names), bearing_key=("bearing", text(b.key for b in lay.bearings)),
                 stage=text(lay.stages))
        if self.spec.follow:
            n = len(self.points) // 2
            c["branch"] = ("point", np.array(["up"] * n + ["down"] * n))
        return c

    def _create(self) -> None:
        self._build(replace=Path(self.store).exists())

    def _build(self, replace: bool) -> None:
        """Writes the whole store (every array, as it is in memory) under a temporary
        name, then renames it into place; `replace` swaps out what is there (an empty
        folder, or a geardyn store being replaced or repaired)."""
        path = Path(self.store)
        tmp = temporary_name(path)
        ds = self._dataset()
        enc = {k: {"chunks": (self.chunk,) + ds[k].shape[1:], "compressors": _codecs()} for k in self.arrays}
        ctx = _quiet()
        ds.attrs["store_id"] = self.store_id
        try:
            ds.to_zarr(str(tmp), mode="w-", encoding=enc, compute=True, write_empty_chunks=True, consolidated=True)
            self._digests(tmp)
            if replace and path.exists():
                old = temporary_name(path.with_name(path.name + ".old"))
                os.rename(path, old)
                os.rename(tmp, path)
                remove(old)
            else:
                os.rename(tmp, path)
        except BaseException:
            remove(tmp)
            raise
        finally:
            ctx.__exit__(None, None, None)
        self._arrays_on_disk = None

    def _digests(self, root: Path) -> None:
        """Writes the digest record `chunk_digest` of the store being built at `root`: a row per
        chunk of points (the digests of its variables' chunks where the chunk is done, else 0)."""
        import zarr  # heavy: imported on first use

        names = data_vars(self.spec)[:-1]
        arrays = {k: zarr.open_array(store=str(root), path=k, mode="r") for k in names}
        rows = np.zeros((len(self.chunks()), len(names)), dtype=np.uint64)
        for i, (a, b) in enumerate(self.chunks()):
            if self.arrays["done"][a:b].all():
                rows[i] = digest_row(root, self.store_id, names, arrays, i)
        rec = zarr.create_array(store=str(root), name=DIGEST_VAR, shape=rows.shape, chunks=(1, len(names)),
                                dtype="uint64", fill_value=0, compressors=_codecs(),
                                dimension_names=("chunk", "digest_variable"),
                                attributes={"variables": list(names), "units": DIMENSIONLESS,
                                            "long_name": "keyed digest of each variable's chunk (0: not written)"})
        rec[...] = rows

    def _zarr(self, name: str):
        import zarr  # heavy: imported on first use

        if getattr(self, "_arrays_on_disk", None) is None:
            self._arrays_on_disk = {}
        if name not in self._arrays_on_disk:
            self._arrays_on_disk[name] = zarr.open_array(store=self.store, path=name, mode="r+")
        return self._arrays_on_disk[name]

    def _matches(self, path: Path) -> bool:
        return _matches(path, self.attrs)

    def _differences(self, path: Path, most: int = 3) -> str:
        return _differences(path, self.attrs, most)

    def _load(self) -> None:
        """Reads the verified chunks of the store; damaged ones are named and recomputed,
        failed points retried. A store with damage is rebuilt (atomically) from its
        verified chunks before the sweep goes on."""
        rep, attrs, values, good = read_store(self.store)
        older = int(attrs.get("store_format", STORE_FORMAT)) < STORE_FORMAT  # lacks variables: rebuilt with them
        if "store_id" in attrs:
            self.store_id = str(attrs["store_id"])  # new chunks are bound to the store they go into
        else:
            older = True  # without digests: rebuilt with them
        if int(attrs.get("chunk_points", self.chunk)) != self.chunk:
            self.chunk = int(attrs["chunk_points"])  # the store's chunking decides
            self.attrs["chunk_points"] = self.chunk
        for i, (a, b) in enumerate(self.chunks()):
            if good[i]:
                for k in self.arrays:
                    if k in values:
                        self.arrays[k][a:b] = values[k][a:b]
        by_chunk: dict[int, list[str]] = {}
        for p in rep.problems:
            by_chunk.setdefault(p.chunk, []).append(f"'{p.variable}' {p.reason}")
        for i, why in sorted(by_chunk.items()):
            a, b = self.chunks()[i]
            log.warning(f"sweep store '{self.store}': chunk {i} ({_points_text(a, b)}) is damaged ({'; '.join(why)}): "
                        "recomputing it")
        failed = np.flatnonzero(self.arrays["done"] & (self.arrays["error"] != ""))
        if len(failed):
            for a, b in self.chunks():
                if np.any((self.arrays["error"][a:b] != "") & self.arrays["done"][a:b]):
                    self.arrays["done"][a:b] = False
                    self._claimed.add(a)  # still done on disk (with its reasons) until it is rewritten
            self.retried = len(failed)
            log.warning(f"sweep store '{self.store}': retrying {len(failed)} failed point(s) "
                        f"({', '.join(map(str, failed[:10]))}{', ...' if len(failed) > 10 else ''})")
        if rep.problems or older:
            self._build(replace=True)  # the record on disk is now the one in memory
            self._claimed.clear()

    def _clean_temporaries(self, path: Path) -> None:
        """Removes stores left half-built by a geardyn process that no longer runs."""
        for tmp in path.parent.glob(f".{path.stem}.tmp-*{path.suffix}"):
            try:
                pid = int(tmp.name[len(f".{path.stem}.tmp-"):].split("-")[0])
            except ValueError:
                continue
            if pid != os.getpid() and not _alive(pid):
                remove(tmp)

    def result(self):
        """The sweep as a Dataset with the swept parameters as dimensions."""
        return tidy(self._dataset())


def motion_codes() -> dict[int, str]:
    """The codes of the `motion` variable and their classes: -1 failed, then
    `geardyn.sweep.codes.MOTION_CODES` in code order."""
    return {-1: "failed", **{code: name for name, code in sorted(MOTION_CODES.items(), key=lambda kv: kv[1])}}


def finish_codes() -> dict[int, str]:
    """The codes of the `finish_used` variable (finish="shoot" and "fast" sweeps): -1 failed, then
    `geardyn.sweep.codes.FINISH_CODES` in code order."""
    return {-1: "failed", **{code: name for name, code in sorted(FINISH_CODES.items(), key=lambda kv: kv[1])}}


def _flags(codes: dict[int, str], dtype) -> dict[str, Any]:
    """CF flag attributes of a code variable: `flag_values` (of the variable's type) and
    `flag_meanings` (one word per code, blanks as underscores)."""
    return {"flag_values": np.array(sorted(codes), dtype=dtype),
            "flag_meanings": " ".join(codes[k].replace(" ", "_") for k in sorted(codes))}


def label(ds, p=None, spec=None):
    """Gives every data variable and coordinate of the sweep Dataset `ds` (flat or tidy)
    its `units` (SI, "1" dimensionless) and `long_name`, in place; returns `ds`. The
    channels' units come from the model facts, the swept parameters' from their records
    (each swept coordinate also keeps its key in `key`), the motion and finish codes
    carry CF `flag_values` / `flag_meanings`."""
    p = params_of(ds) if p is None else p
    spec = spec_from_json(ds.attrs["spec_json"]) if spec is None else spec
    f = facts(p)
    time_unit = f.time_unit
    per_time = DIMENSIONLESS if f.dimensionless else f"1/{time_unit}"
    coords = [str(c) for c in ds["coord"].values] if "coord" in ds.variables else list(spec.coords)
    channels = joint_unit(coords, f.unit)
    one = coords[0] if len(coords) == 1 else None
    what = one or "each sampled channel"
    states = joint_unit([str(n) for n in ds["state"].values] if "state" in ds.variables else [], f.unit)
    table: dict[str, tuple[str, str]] = {
        "poincare": (f"Poincare section points of {what}", channels),
        "amplitude": (f"single-sided amplitude spectrum of {what}", channels),
        "minimum": (f"minimum of {what} over the sampled periods", channels),
        "maximum": (f"maximum of {what} over the sampled periods", channels),
        "rms": (f"RMS of {one} about its mean" if one else "RMS of each sampled channel about its mean", channels),
        "contact_losses": ("contact losses over the sampled periods", DIMENSIONLESS),
        "impacts": ("impacts over the sampled periods", DIMENSIONLESS),
        "back_impacts": ("back-side impacts over the sampled periods", DIMENSIONLESS),
        "lyapunov": ("largest Lyapunov exponent", per_time),
        "lyapunov_stderr": ("standard error of the largest Lyapunov exponent", per_time),
        "K": ("0-1 test statistic K", DIMENSIONLESS),
        "motion": ("motion class code", DIMENSIONLESS),
        "period": ("period n of a periodic motion in section periods (0: none)", DIMENSIONLESS),
        "final_state": ("state at the end of the point's run", states),
        "final_time": ("time at the end of the point's run", time_unit),
        "steps": ("integration steps", DIMENSIONLESS),
        "rhs_evals": ("right-hand-side evaluations", DIMENSIONLESS),
        "mean_speed_rpm": (drift.SWEEP_SPEED_ATTRS["long_name"], drift.SWEEP_SPEED_ATTRS["units"]),
        "settling_decay": ("fitted decay of the section-point distances per section period", DIMENSIONLESS),
        "settling_periods": ("further transient section periods needed to settle", DIMENSIONLESS),
        "error": ("failure message of the point (empty: none)", DIMENSIONLESS),
        "done": ("point computed", DIMENSIONLESS),
        "finish_used": ("finish code: how the point reached its sampled part", DIMENSIONLESS),
        "multiplier": ("largest Floquet multiplier modulus of the shot orbit", DIMENSIONLESS),
        "tangent_evals": ("evaluations of the variational system", DIMENSIONLESS),
        "f_ref": ("reference frequency of the spectrum orders", f.frequency_unit),
        "sample": ("index of the sampled section period", DIMENSIONLESS),
        "coord": ("sampled channel", DIMENSIONLESS),
        "order": ("order of the reference frequency f_ref", DIMENSIONLESS),
        "frequency": ("frequency", f.frequency_unit),
        "state": ("state component", DIMENSIONLESS),
        "branch": ("path of the continuation sweep (up: values rising, down: values falling)", DIMENSIONLESS),
        **response.labels(p),
    }
    for key in spec.params:
        name = dim_name(key) if dim_name(key) in ds.variables else key
        if name in ds.variables:
            ds[name].attrs.update(long_name=key, units=parameter_unit(p, key), key=key)
    for name, (long_name, unit) in table.items():
        if name in ds.variables:
            ds[name].attrs.update(long_name=long_name, units=unit)
    if "motion" in ds.variables:
        ds["motion"].attrs.update(_flags(motion_codes(), ds["motion"].dtype))
    if "finish_used" in ds.variables:
        ds["finish_used"].attrs.update(_flags(finish_codes(), ds["finish_used"].dtype))
    return ds


def tidy(ds):
    """From the flat `point` layout to dimensions named by the swept parameters
    (`branch` too for continuation sweeps; a key path such as `mesh.0.er` as the
    identifier `mesh_0_er`, `spec.dim_name`) and `frequency` in Hz at fixed speed;
    every variable and coordinate labelled (`label`)."""
    spec = json.loads(ds.attrs["spec_json"])
    params = [dim_name(k) for k in spec["params"]]
    if spec["follow"]:
        n = ds.sizes["point"] // 2
        up = ds.isel(point=slice(0, n))
        down = ds.isel(point=slice(n, 2 * n)).isel(point=slice(None, None, -1))
        import xarray as xr  # heavy: imported on first use

        ds = xr.concat([up.drop_vars("branch"), down.drop_vars("branch")], dim="branch").assign_coords(branch=["up", "down"])
        ds = ds.swap_dims(point=params[0])
    elif len(params) == 1:
        ds = ds.swap_dims(point=params[0])
    else:
        ds = ds.set_index(point=params).unstack("point")
    if "order" in ds.dims and np.allclose(ds["f_ref"].values, ds["f_ref"].values.flat[0]):
        f = float(ds["f_ref"].values.flat[0])
        ds = ds.assign_coords(frequency=("order", ds["order"].values * f)).swap_dims(order="frequency")
    return label(ds)


def params_from_toml(text: str):
    """The parameter set stored in a sweep store's attributes (`geardyn.model.stored_params`)."""
    return stored_params(text)


def open_sweep(store: str | Path, *, verify: bool = True):
    """Opens a sweep store (finished or partial; `done` marks the computed points).

    The store is verified first (checksums, completion record): a damaged or
    missing chunk raises `StoreDamaged` naming it (resume the sweep to recompute
    it); it is never read as values. With `verify=False` the verification still
    runs, but damaged chunks come back as not done (`done` False, values NaN)
    instead of raising."""
    rep, attrs, values, good = read_store(store)
    if verify and not rep.ok:
        raise StoreDamaged(f"sweep store '{store}' has damaged or missing chunks ({'; '.join(map(str, rep.problems[:4]))}"
                           f"{'; ...' if len(rep.problems) > 4 else ''}): run the same sweep with --resume to recompute "
                           "them (geardyn verify lists them all)")
    p = params_from_toml(attrs["params_toml"])
    spec = spec_from_json(attrs["spec_json"])
    t = Target(p, spec, grid_points(spec), int(attrs["chunk_points"]), None, False)
    for i, (a, b) in enumerate(t.chunks()):
        if good[i]:
            for k in t.arrays:
                if k in values:  # a store of an older format lacks some (NaN here)
                    t.arrays[k][a:b] = values[k][a:b]
    t.attrs.update({k: v for k, v in attrs.items() if k in t.attrs})
    return t.result()


def store_matches(store: str | Path, p, param, values, **settings) -> bool:
    """Whether the sweep store at `store` was made with these parameters and sweep
    settings (the arguments of `sweep`; those that do not shape the results are ignored)."""
    known = inspect.signature(make_spec).parameters
    spec = make_spec(p, param, values, **{k: v for k, v in settings.items() if k in known})
    try:
        attrs = json.loads((Path(store) / "zarr.json").read_text()).get("attributes", {})
    except Exception:
        return False
    return attrs.get("spec_json") == spec.to_json() and attrs.get("params_toml") == p.to_toml()


def _matches(path: Path, ours: dict) -> bool:
    """Whether the store at `path` was made with the settings and parameters `ours` (a sweep's attributes)."""
    attrs = json.loads((path / "zarr.json").read_text()).get("attributes", {})
    return attrs.get("spec_json") == ours["spec_json"] and attrs.get("params_toml") == ours["params_toml"]


def _differences(path: Path, ours: dict, most: int = 3) -> str:
    """The settings in which the store at `path` differs from the sweep whose attributes are `ours`:
    "NAME stored V, requested W; ..." (at most `most`, then a count)."""
    attrs = json.loads((path / "zarr.json").read_text()).get("attributes", {})
    diffs = []
    for what, stored, asked in (("", attrs.get("spec_json"), ours["spec_json"]),
                                ("parameter ", attrs.get("params_toml"), ours["params_toml"])):
        try:
            old = json.loads(stored) if what == "" else tomllib.loads(stored)
        except (TypeError, ValueError):
            diffs.append(f"{what or 'sweep '}settings unreadable in the store")
            continue
        new = json.loads(asked) if what == "" else tomllib.loads(asked)
        if what == "":  # the settings `SweepSpec.to_json` leaves out at their defaults
            old, new = {**OMITTED_AT, **old}, {**OMITTED_AT, **new}
        for key in sorted(set(old) | set(new)):
            if what == "" and key == "measures" and old.get(key) != new.get(key):
                diffs.append("the store was made with --no-measures (measures=False): resume it with that option"
                             if old.get(key) is False else "the store was made with the response measures: resume it "
                             "without --no-measures (measures=True)")
                continue
            if old.get(key) != new.get(key):
                name = f"{what}'{key}'" + (f" ({SETTING_OPTIONS[key]})" if what == "" and key in SETTING_OPTIONS else "")
                shown = _values if what == "" and key == "values" else (lambda v: show(v, 60))
                diffs.append(f"{name} stored {shown(old.get(key))}, requested {shown(new.get(key))}" + (
                    " (a given transient is lengthened to whole section periods since this store was made)"
                    if key == "transient_revolutions" else ""))
    more = f"; and {len(diffs) - most} more" if len(diffs) > most else ""
    return "; ".join(diffs[:most]) + more if diffs else "its recorded settings differ"


def check_store(p, spec, store, resume: bool, overwrite: bool) -> bool:
    """The refusals of the sweep store at `store` (None: none) that need no work, made before
    any (the plan's pilot runs included): the working directory itself, nothing to resume, a
    store of other settings to resume, an existing result without resume or overwrite.
    `Target` makes them again when it opens the store. Returns whether the store is one to
    resume that is already complete (nothing to compute)."""
    if store is None:
        return False
    path = Path(store)
    refuse_cwd(path, "sweep store")
    _missing(store, path, resume)
    if path.parent.exists():  # a store another sweep is writing: refused as `Target` refuses it
        StoreLock(path).acquire().release()
    if _refusals(store, path, {"spec_json": spec.to_json(), "params_toml": p.to_toml()}, resume, overwrite):
        done, n = store_progress(path)
        return done == n > 0
    return False


def _missing(store, path: Path, resume: bool) -> None:
    """Refuses to resume a store that does not exist."""
    if resume and not path.exists():
        raise ParameterError(f"sweep store '{store}' does not exist: nothing to resume (start it without --resume)")


def _refusals(store, path: Path, ours: dict, resume: bool, overwrite: bool) -> bool:
    """Refuses what would lose data at the store `path` for a sweep whose attributes are `ours`:
    nothing to resume, a store of other settings to resume without `overwrite`, an existing
    result without `resume` or `overwrite`. Returns whether the store is one to resume (made
    with these settings)."""
    _missing(store, path, resume)
    if resume and is_sweep_store(path):
        if _matches(path, ours):
            return True
        if not overwrite:
            raise ParameterError(f"cannot resume '{store}': it was made with other settings: "
                                 f"{_differences(path, ours)} (use a new store, or replace it with --overwrite)")
    hint = ""
    if is_sweep_store(path) and not overwrite:
        done, n = store_progress(path)
        hint = "continue it with --resume" if done < n else "it is complete: read it with open_sweep or geardyn plot"
    check_output(path, "sweep store", overwrite, hint=hint)
    return False


def response_size(lay, name: str) -> int:
    """The number of meshes, bearings or stage mesh kinds the response measure `name` has one value per."""
    return {"mesh": len(lay.meshes), "bearing": len(lay.bearings), "stage": len(lay.stages)}[response.DEFINITIONS[name][0]]


def _period(p, spec) -> float:
    return section_period(p, spec.section)


def _f_ref_of(p, spec, pt) -> float:
    return reference_frequency(apply_point(p, spec.params, pt))


__all__ = ["Target", "open_sweep", "tidy", "label", "store_matches", "params_from_toml", "motion_codes", "finish_codes",
           "joint_unit"]
