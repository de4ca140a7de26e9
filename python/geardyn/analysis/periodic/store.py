"""A branch of periodic orbits (the Dataset of `continuation`) on disk as a Zarr
store that proves what it holds, as sweep stores do.

Every array is zstd-compressed with a CRC32C checksum per chunk (chunks of
`CHUNK` points along `point`), and every chunk file has a keyed digest in the
root attribute `chunk_digests`, bound to its key (variable and index) and to the
store (`store_id`): a chunk moved to another index or copied from another store
of the same shape is found by `geardyn.verify`. The store is always written whole
under a temporary name and renamed into place, so its completion record, the
root attribute `complete` (with `points_done`), is never ahead of its data.

While a continuation runs with `store=` (CLI `geardyn continue --out`), the store
is a *partial* one: the journal of the branch (`journal_z`, `journal_tau`: each
point's scaled unknowns and unit tangent; `journal_param`, `journal_s`,
`journal_iterations`; `journal_cs`: the rigid parts of the segment starts; the
next step `next_ds`), rewritten at most every `CHECKPOINT_S` seconds and on
Ctrl-C. `resume=True` (`--resume`) re-evaluates the journaled points (one
shooting evaluation each), locates their bifurcations again and goes on from the
last one: the branch equals an uninterrupted run's. When the branch ends the
store is rebuilt complete: the branch variables plus the journal. A lock file
`STORE.lock` keeps a second writer out; a damaged store is named and never read
as values (`open_continuation` refuses it; a resume restarts from the last
verified point)."""

from __future__ import annotations

import json
import logging
import os
import secrets
import time
import tomllib
import warnings
from pathlib import Path

import numpy as np

from ..._core import __version__
from ..._rules import show
from ...atomic import check_output, is_continuation_store, refuse_cwd, remove, temporary_name
from ...errors import ParameterError
from ...store_lock import StoreLock, _alive
from ...store_verify import Problem, StoreDamaged, VerifyReport, _chunk_files, chunk_digest, store_digests

log = logging.getLogger("geardyn")

#: Points per chunk along `point` (the unit of verification and of what a damaged chunk loses).
CHUNK = 64
#: Seconds of work between two checkpoints of a running continuation (the first point is kept at once).
CHECKPOINT_S = 2.0
#: The journal's variables (what a resume needs besides the settings).
JOURNAL = ("journal_z", "journal_tau", "journal_param", "journal_s", "journal_iterations", "journal_cs")
#: The settings a resume must match, with their command-line options.
SETTING_OPTIONS = {"param": "--param", "start": "--range", "stop": "--range", "period": "--period",
                   "segments": "--segments", "ds": "--ds", "ds_min": "--ds-min", "ds_max": "--ds-max",
                   "max_points": "--max-points", "transient_periods": "--transient", "rtol": "--rtol", "tol": "--tol",
                   "max_iter": "--max-iter", "samples_per_period": "--samples-per-period", "detect": "--detect",
                   "newton": "--newton"}


#: The root attributes of a continuation store that describe the store, not the branch.
CONTINUATION_BOOKKEEPING = ("store_format", "complete", "points_done", "settings_json", "store_id",
                            "chunk_points", "chunk_digests", "arrays", "next_ds", "geardyn_version")
#: Layout version of continuation stores (2: checksums, digests bound to each chunk's index
#: and store, the completion record `complete` and the journal that resumes the branch;
#: 1, written whole without them, still opens but cannot be verified).
CONTINUATION_FORMAT = 2


def read_continuation(store: str | Path) -> tuple[VerifyReport, dict, set[str]]:
    """Verifies a continuation store: (report, root attributes, names of the arrays with a
    damaged or missing chunk). Every array named in the store's `arrays` record must be
    there; every chunk in its `chunk_digests` record must be present, decode (CRC32C) and
    match its digest (bound to its key and the store)."""
    import zarr  # heavy: imported on first use

    root = Path(store)
    if not root.exists():
        raise ParameterError(f"continuation store '{store}' does not exist")
    if not is_continuation_store(root):
        raise ParameterError(f"'{store}' is not a geardyn continuation store (or its settings record zarr.json is "
                             "damaged)")
    attrs = json.loads((root / "zarr.json").read_text())["attributes"]
    complete = bool(attrs.get("complete", True))
    n = int(attrs.get("points_done", 0))
    rep = VerifyReport(str(store), n, int(attrs.get("chunk_points", 1) or 1), kind="continuation store",
                       complete=complete)
    if int(attrs.get("store_format", 1)) < CONTINUATION_FORMAT:
        rep.problems.append(Problem("(store)", 0, 0, 0, "written before checksums (continuation store format 1): its "
                                                         "contents cannot be verified; recompute it to protect it"))
        return rep, attrs, set()
    try:
        names = list(attrs["arrays"])
        digests = dict(attrs["chunk_digests"])
        store_id = str(attrs["store_id"])
        chunk = int(attrs["chunk_points"])
    except (KeyError, TypeError, ValueError) as e:
        raise StoreDamaged(f"continuation store '{store}': its settings record is damaged ({e})") from None
    rep.variables = len(names)
    bad: set[str] = set()
    files = _chunk_files(root)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name in names:
            keys = sorted((k for k in digests if k.split("/c/")[0] == name), key=_chunk_index)
            try:
                arr = zarr.open_array(store=str(root), path=name, mode="r")
            except Exception as e:
                rep.problems.append(Problem(name, 0, 0, 0, "variable missing" if not (root / name / "zarr.json").exists()
                                            else f"metadata unreadable ({type(e).__name__})"))
                bad.add(name)
                continue
            along = arr.chunks[0] if arr.ndim else 1
            dim = "points" if _first_dim(root, name) == "point" else "entries"
            for key in keys:
                i = _chunk_index(key)
                a, b = (i * along, min((i + 1) * along, arr.shape[0])) if arr.ndim else (0, 0)
                if key not in files:
                    rep.problems.append(Problem(name, i, a, b, "chunk missing", dim))
                    bad.add(name)
                    continue
                try:
                    arr[a:b] if arr.ndim else arr[...]
                except Exception as e:
                    msg = str(e).split("\n")[0][:80]
                    rep.problems.append(Problem(name, i, a, b, "checksum mismatch" if "checksum" in msg.lower()
                                                else f"cannot decode ({type(e).__name__}: {msg})", dim))
                    bad.add(name)
                    continue
                if chunk_digest(store_id, key, files[key].read_bytes()) != digests[key]:
                    rep.problems.append(Problem(name, i, a, b, "chunk does not belong here (moved from another index "
                                                "or copied from another store: its digest differs)", dim))
                    bad.add(name)
    return rep, attrs, bad


def _chunk_index(key: str) -> int:
    """The index along the first dimension of the chunk `key` ("NAME/c/I/J...")."""
    parts = key.split("/c/", 1)
    return int(parts[1].split("/")[0]) if len(parts) == 2 and parts[1] else 0


def _first_dim(root: Path, name: str) -> str | None:
    try:
        meta = json.loads((root / name / "zarr.json").read_text())
    except (OSError, ValueError):
        return None
    dims = meta.get("dimension_names") or meta.get("attributes", {}).get("_ARRAY_DIMENSIONS") or [None]
    return dims[0] if dims else None


def _codecs():
    from zarr.codecs import Crc32cCodec, ZstdCodec  # heavy: imported on first use

    return [ZstdCodec(level=3), Crc32cCodec()]


def _encoding(ds) -> dict:
    """Every array (data and coordinates) checksummed, chunked by CHUNK along `point`."""
    enc = {}
    for name, v in ds.variables.items():
        shape = v.shape
        if not shape:
            chunks = ()
        elif v.dims[0] == "point":
            chunks = (max(1, min(CHUNK, shape[0])),) + tuple(max(1, n) for n in shape[1:])
        else:
            chunks = tuple(max(1, n) for n in shape)
        enc[name] = {"chunks": chunks, "compressors": _codecs()}
    return enc


def _write(ds, path: Path, attrs: dict) -> Path:
    """Builds the store of `ds` with the bookkeeping `attrs` under a temporary name, records
    every chunk's digest, then renames it into place (replacing what is there)."""
    import zarr  # heavy: imported on first use

    tmp = temporary_name(path)
    store_id = secrets.token_hex(16)
    ds = ds.copy()
    ds.attrs.update(attrs, store_format=CONTINUATION_FORMAT, store_id=store_id, chunk_points=CHUNK,
                    geardyn_version=__version__)
    try:
        with warnings.catch_warnings(), zarr.config.set({"array.write_empty_chunks": True}):
            # fixed-width strings (bifurcation labels) have no Zarr V3 specification yet
            warnings.filterwarnings("ignore", message=".*does not have a Zarr V3 specification.*")
            warnings.filterwarnings("ignore", category=UserWarning, module="zarr")
            ds.to_zarr(tmp, mode="w-", consolidated=False, encoding=_encoding(ds), write_empty_chunks=True)
        meta_path = tmp / "zarr.json"
        meta = json.loads(meta_path.read_text())
        meta["attributes"]["arrays"] = sorted(str(n) for n in ds.variables)
        meta["attributes"]["chunk_digests"] = store_digests(tmp, store_id)
        meta_path.write_text(json.dumps(meta))
        if path.exists():
            old = temporary_name(path.with_name(path.name + ".old"))
            os.rename(path, old)
            os.rename(tmp, path)
            remove(old)
        else:
            os.rename(tmp, path)
    except BaseException:
        remove(tmp)
        raise
    return path


def save_continuation(ds, path: str | os.PathLike, overwrite: bool = False) -> Path:
    """Writes the branch `ds` to the Zarr store `path` (a temporary store renamed
    into place), checksummed and complete (without a journal: it cannot be
    resumed, but it verifies). An existing path is replaced only if it is a
    continuation store and `overwrite` is true (OutputExists otherwise)."""
    final = check_output(path, "continuation store", overwrite)
    return _write(ds, final, {"complete": True, "points_done": int(ds.sizes.get("point", 0))})


def _strip(ds):
    """The branch as `continuation` returned it: without the journal and the store's bookkeeping."""
    ds = ds.drop_vars([n for n in JOURNAL if n in ds.variables])
    ds = ds.drop_dims([d for d in ("unknown", "journal_segment", "journal_component") if d in ds.dims])
    for k in CONTINUATION_BOOKKEEPING:
        ds.attrs.pop(k, None)
    return ds.set_coords([n for n in ("param", "arclength") if n in ds.data_vars])


def open_continuation(path: str | os.PathLike):
    """The branch stored at `path` (loaded into memory), after verifying every chunk:
    a damaged, missing or misplaced chunk raises `StoreDamaged` naming it (rerun the
    continuation with --resume / resume=True to recompute it), and a partial store (a
    continuation that was interrupted) is an error saying how to continue it. A store
    of format 1 (written whole, before checksums) opens unverified. A store written
    while `param` and `arclength` were data variables opens with them as coordinates
    along `point`, as a branch has them now (`orbits_at` reads either)."""
    import xarray as xr  # heavy: imported on first use

    if not is_continuation_store(Path(path)):
        raise ParameterError(f"'{path}' is not a geardyn continuation store")
    rep, attrs, _ = read_continuation(path)
    if int(attrs.get("store_format", 1)) >= CONTINUATION_FORMAT:
        if not rep.ok:
            shown = "; ".join(map(str, rep.problems[:4])) + ("; ..." if len(rep.problems) > 4 else "")
            raise StoreDamaged(f"continuation store '{path}' has damaged or missing chunks ({shown}): run the same "
                               "continuation with --resume to recompute them (geardyn verify lists them all)")
        if not attrs.get("complete"):
            raise ParameterError(f"continuation store '{path}' is partial ({attrs.get('points_done', 0)} points of an "
                                 "interrupted continuation): continue it with the same geardyn continue command and "
                                 "--resume (Python: resume=True)")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = xr.open_zarr(path, consolidated=False).load()
    return _strip(ds)


def settings_of(**kw) -> str:
    """The settings record of a continuation (JSON, keys sorted)."""
    return json.dumps({k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in kw.items()},
                      sort_keys=True)


class Restored:
    """What a store's journal holds: the points (z, tau, param, s, iterations), the rigid
    parts `cs` and the next step; `complete` and the stored branch if it finished intact."""

    def __init__(self, z, tau, param, s, iterations, cs, next_ds, branch=None):
        self.z, self.tau, self.param, self.s, self.iterations = z, tau, param, s, iterations
        self.cs, self.next_ds, self.branch = cs, next_ds, branch

    def __len__(self) -> int:
        return len(self.param)


class BranchStore:
    """The store of a running continuation: refusals and the lock when it opens, the
    journal (`checkpoint`), the complete branch at the end (`finish`)."""

    def __init__(self, path, p, settings: str, resume: bool, overwrite: bool):
        self.path = Path(path)
        self.settings, self.params_toml = settings, p.to_toml()
        self.model = getattr(p, "model", "")
        self.param = json.loads(settings)["param"]
        self.restored: Restored | None = None
        self.last = None
        self.lock = None
        refuse_cwd(self.path, "continuation store")
        if resume and not self.path.exists():
            raise ParameterError(f"continuation store '{self.path}' does not exist: nothing to resume (start it "
                                 "without --resume)")
        if not self.path.parent.exists():
            check_output(self.path, "continuation store", overwrite)  # the one-line refusal of a missing folder
        self.lock = StoreLock(self.path, kind="continuation store").acquire()
        try:
            self._open(resume, overwrite)
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        if self.lock is not None:
            self.lock.release()
            self.lock = None

    def _attrs(self) -> dict:
        try:
            return json.loads((self.path / "zarr.json").read_text()).get("attributes", {})
        except (OSError, ValueError):
            return {}

    def _open(self, resume: bool, overwrite: bool) -> None:
        self._clean_temporaries()
        path = self.path
        if resume and is_continuation_store(path):
            attrs = self._attrs()
            if attrs.get("settings_json") == self.settings and attrs.get("params_toml") == self.params_toml:
                try:
                    self.restored = self._load()
                    return
                except StoreDamaged as e:
                    if not overwrite:
                        raise
                    log.warning(f"{e}: recomputing it (overwrite)")
            elif not overwrite:
                raise ParameterError(f"cannot resume '{path}': it was made with other settings: {self._differences(attrs)} "
                                     "(use a new store, or replace it with --overwrite)")
        hint = ""
        if is_continuation_store(path) and not overwrite:
            hint = ("continue it with --resume" if not self._attrs().get("complete", True)
                    else "it is complete: read it with open_continuation or geardyn plot")
        check_output(path, "continuation store", overwrite, hint=hint)

    def _differences(self, attrs: dict, most: int = 3) -> str:
        diffs = []
        try:
            old, new = json.loads(attrs.get("settings_json") or "{}"), json.loads(self.settings)
            old_p = tomllib.loads(attrs.get("params_toml") or "")
            new_p = tomllib.loads(self.params_toml)
        except (TypeError, ValueError):
            return "its settings record is unreadable (a store of an older geardyn cannot be resumed)"
        if not old:
            return "it records no settings (written whole, by save_continuation or an older geardyn): it cannot be resumed"
        for what, a, b in (("", old, new), ("parameter ", old_p, new_p)):
            for key in sorted(set(a) | set(b)):
                if a.get(key) != b.get(key):
                    opt = f" ({SETTING_OPTIONS[key]})" if not what and key in SETTING_OPTIONS else ""
                    diffs.append(f"{what}'{key}'{opt} stored {show(a.get(key), 60)}, requested {show(b.get(key), 60)}")
        more = f"; and {len(diffs) - most} more" if len(diffs) > most else ""
        return "; ".join(diffs[:most]) + more if diffs else "its recorded settings differ"

    def _load(self) -> Restored:
        """The verified journal: every point before the first damaged chunk (named in a warning)."""
        import xarray as xr  # heavy: imported on first use

        rep, attrs, bad = read_continuation(self.path)
        n = int(attrs.get("points_done", 0))
        if int(attrs.get("store_format", 1)) < CONTINUATION_FORMAT or not set(JOURNAL) <= set(attrs.get("arrays", [])):
            raise StoreDamaged(f"continuation store '{self.path}' holds no journal to resume from (written whole, by "
                               "save_continuation or an older geardyn): recompute it with --overwrite")
        keep = n  # the points before the first damaged chunk of the journal (the branch is sequential)
        for prob in rep.problems:
            if prob.variable in JOURNAL:
                keep = min(keep, prob.start) if prob.dim == "points" else 0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = xr.open_zarr(self.path, consolidated=False)
            j = {v: ds[v].isel(point=slice(0, keep)).values if "point" in ds[v].dims else ds[v].values
                 for v in JOURNAL} if keep else {}
            branch = _strip(ds.load()) if attrs.get("complete") and rep.ok else None
        if rep.problems:
            log.warning(f"continuation store '{self.path}' is damaged ({'; '.join(map(str, rep.problems[:4]))}"
                        f"{'; ...' if len(rep.problems) > 4 else ''}): "
                        + (f"resuming from its {keep} verified points" if keep else "recomputing it from the start"))
        if not keep:
            return Restored(*((np.zeros(0),) * 5), None, None)
        return Restored(j["journal_z"], j["journal_tau"], j["journal_param"], j["journal_s"],
                        j["journal_iterations"], j["journal_cs"],
                        float(attrs.get("next_ds", 0.0)) if keep == n else None, branch)

    def _clean_temporaries(self) -> None:
        """Removes stores left half-built by a geardyn process that no longer runs."""
        path = self.path
        for tmp in path.parent.glob(f".{path.stem}*.tmp-*{path.suffix}"):
            try:
                pid = int(tmp.name.split(".tmp-", 1)[1].split("-")[0])
            except (ValueError, IndexError):
                continue
            if pid != os.getpid() and not _alive(pid):
                remove(tmp)

    # -- writing ------------------------------------------------------------------------
    def _journal(self, cont, points) -> dict:
        return {
            "journal_z": (("point", "unknown"), np.array([pt.z for pt in points]),
                          {"long_name": "scaled unknowns of the point (segment states and parameter)", "units": "1"}),
            "journal_tau": (("point", "unknown"), np.array([pt.tau for pt in points]),
                            {"long_name": "unit tangent of the branch at the point, scaled", "units": "1"}),
            "journal_param": ("point", np.array([pt.param for pt in points], dtype=float),
                              {"long_name": f"continuation parameter {cont.param} (journal)"}),
            "journal_s": ("point", np.array([pt.s for pt in points], dtype=float),
                          {"long_name": "scaled arclength (journal)", "units": "1"}),
            "journal_iterations": ("point", np.array([pt.iterations for pt in points], dtype=np.int64),
                                   {"long_name": "corrector iterations (journal)", "units": "1"}),
            "journal_cs": (("journal_segment", "journal_component"), np.atleast_2d(np.asarray(cont.cs, dtype=float)),
                           {"long_name": "rigid-body parts of the segment starts", "units": "1"}),
        }

    def _book(self, complete: bool, n: int, next_ds: float) -> dict:
        return {"complete": complete, "points_done": n, "settings_json": self.settings,
                "params_toml": self.params_toml, "next_ds": float(next_ds)}

    def checkpoint(self, cont, points, next_ds: float, force: bool = False) -> None:
        """Keeps the journal of `points` (at most every CHECKPOINT_S seconds unless `force`)."""
        import xarray as xr  # heavy: imported on first use

        now = time.monotonic()
        if not force and self.last is not None and now - self.last < CHECKPOINT_S:
            return
        ds = xr.Dataset({k: xr.Variable(*v) for k, v in self._journal(cont, points).items()})
        ds.attrs.update(kind="continuation", model=self.model, param=self.param)
        _write(ds, self.path, self._book(False, len(points), next_ds))
        self.last = time.monotonic()

    def finish(self, branch, cont, points, next_ds: float) -> None:
        """Writes the complete store: the branch and its journal."""
        import xarray as xr  # heavy: imported on first use

        j = xr.Dataset({k: xr.Variable(*v) for k, v in self._journal(cont, points).items()})
        _write(branch.merge(j, combine_attrs="override"), self.path, self._book(True, len(points), next_ds))


__all__ = ["save_continuation", "open_continuation", "read_continuation", "BranchStore", "Restored", "settings_of", "CHUNK",
           "CHECKPOINT_S", "JOURNAL", "CONTINUATION_FORMAT", "CONTINUATION_BOOKKEEPING"]
