"""Verifying a sweep store or a continuation store: what it holds is proved before it
is read as values.

Every chunk of every variable is stored with a CRC32C checksum (the Zarr v3
`crc32c` codec, after zstd), and the `done` array is the completion record: the
points of a chunk are marked done only after all their data is written. A chunk
counts as computed when its `done` flags are set and every variable's chunk of
those points is present and decodes (checksum verified). Anything else is a
problem: a missing variable, a missing chunk file, a checksum mismatch or
decompression error, or a `done` record that is itself damaged. Problems are
reported per variable and chunk, never read as values.

    report = geardyn.verify("sweep.zarr")      # CLI: geardyn verify sweep.zarr
    report.ok, report.problems, print(report)
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from ..atomic import is_continuation_store, is_sweep_store
from ..errors import ParameterError
from ..analysis.periodic.store import read_continuation
from ..analysis.response import MEASURES
from ..store_verify import Problem, StoreDamaged, VerifyReport, chunk_digest
from .spec import spec_from_json

#: The data variables of a sweep store, the completion record `done` last.
DATA_VARS = ("poincare", "amplitude", "minimum", "maximum", "rms", "contact_losses", "impacts", "back_impacts",
             "lyapunov", "lyapunov_stderr", "K", "motion", "period", "final_state", "final_time", "steps", "rhs_evals",
             "mean_speed_rpm", "settling_decay", "settling_periods", *MEASURES, "error", "done")
#: The variables a sweep finished by shooting (finish="shoot" or "fast") adds: how each point
#: was finished, its orbit's largest multiplier modulus, its variational evaluations.
SHOOT_VARS = ("finish_used", "multiplier", "tangent_evals")
#: The settling test's evidence (classify.settling), stored from store format 4 on:
#: the fitted decay per section period and the further transient periods it needs.
SETTLE_VARS = ("settling_decay", "settling_periods")
SETTLE_FORMAT = 4
#: The response measures per mesh, bearing and stage (geardyn.analysis.response), stored from store format 5 on.
RESPONSE_FORMAT = 5


def data_vars(spec, store_format: int = RESPONSE_FORMAT) -> tuple[str, ...]:
    """The data variables of a sweep store made with `spec` (in layout `store_format`;
    older stores lack the settling variables, before format 5 the response measures, and so does a
    sweep made with measures=False),
    the completion record `done` last."""
    measured = store_format >= RESPONSE_FORMAT and getattr(spec, "measures", True)
    names = tuple(v for v in DATA_VARS[:-1] if (store_format >= SETTLE_FORMAT or v not in SETTLE_VARS)
                  and (measured or v not in MEASURES))
    if getattr(spec, "finish", "brute_force") in ("shoot", "fast"):
        names += SHOOT_VARS
    return names + ("done",)


def _chunk_file(root: Path, name: str, arr, i: int) -> Path:
    key = arr.metadata.encode_chunk_key((i,) + (0,) * (arr.ndim - 1))
    return root / name / key


def read_store(store: str | Path) -> tuple[VerifyReport, dict, dict[str, np.ndarray], np.ndarray]:
    """Verifies a sweep store and reads what it proves: (report, root attributes,
    {variable: values} with only verified chunks filled in, per-chunk `good` flags).
    A chunk is good when its points are done and every variable's chunk decodes."""
    import zarr  # heavy: imported on first use

    root = Path(store)
    if not root.exists():
        raise ParameterError(f"sweep store '{store}' does not exist")
    if not is_sweep_store(root):
        raise ParameterError(f"'{store}' is not a geardyn sweep store (or its settings record zarr.json is damaged)")
    attrs = json.loads((root / "zarr.json").read_text())["attributes"]
    if "chunk_points" not in attrs:
        raise StoreDamaged(f"sweep store '{store}' was made by an older geardyn, without the checksums and completion "
                           "record that prove its contents: recompute it (geardyn sweep ... --overwrite)")
    try:
        spec = spec_from_json(attrs["spec_json"])
        n = len(spec.values[0]) * (len(spec.values[1]) if len(spec.values) > 1 else 1) * (2 if spec.follow else 1)
        chunk = int(attrs["chunk_points"])
    except (KeyError, ValueError, TypeError) as e:
        raise StoreDamaged(f"sweep store '{store}': its settings record is damaged ({e})") from None
    names = data_vars(spec, int(attrs.get("store_format", SETTLE_FORMAT - 1)))
    rep = VerifyReport(str(store), n, chunk, variables=len(names))
    nch = rep.chunks
    bounds = [(i * chunk, min((i + 1) * chunk, n)) for i in range(nch)]

    def bad_all(name: str, reason: str) -> None:
        rep.problems.extend(Problem(name, i, a, b, reason) for i, (a, b) in enumerate(bounds))

    values: dict[str, np.ndarray] = {}
    ok_var = {}  # variable -> per-chunk bool
    arrays = {}  # variable -> its opened array (for the chunk keys)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name in names:
            try:
                arr = zarr.open_array(store=str(root), path=name, mode="r")
                arrays[name] = arr
            except Exception as e:
                bad_all(name, "variable missing" if not (root / name / "zarr.json").exists()
                        else f"metadata unreadable ({type(e).__name__})")
                ok_var[name] = np.zeros(nch, bool)
                continue
            if arr.shape[:1] != (n,) or arr.chunks[0] != chunk:
                bad_all(name, f"shape {arr.shape} or chunks {arr.chunks} do not match the sweep")
                ok_var[name] = np.zeros(nch, bool)
                continue
            data = np.full(arr.shape, arr.fill_value, dtype=arr.dtype) if arr.dtype.kind != "U" else \
                np.full(arr.shape, "", dtype=arr.dtype)
            good = np.ones(nch, bool)
            present = [not arr.size or _chunk_file(root, name, arr, i).exists() for i in range(nch)]
            if all(present):
                try:  # the common case: one read of the whole variable, every checksum verified
                    data[...] = arr[...]
                    values[name], ok_var[name] = data, good
                    continue
                except Exception:
                    pass  # find the damaged chunks one by one
            for i, (a, b) in enumerate(bounds):
                if not present[i]:
                    rep.problems.append(Problem(name, i, a, b, "chunk missing"))
                    good[i] = False
                    continue
                try:
                    data[a:b] = arr[a:b]
                except Exception as e:
                    msg = str(e).split("\n")[0][:80]
                    rep.problems.append(Problem(name, i, a, b, "checksum mismatch" if "checksum" in msg.lower()
                                                else f"cannot decode ({type(e).__name__}: {msg})"))
                    good[i] = False
            values[name] = data
            ok_var[name] = good
    done = values.get("done", np.zeros(n, bool)).astype(bool)
    claimed = np.array([bool(done[a:b].all()) for a, b in bounds]) & ok_var["done"]
    # problems only matter in chunks that claim to be done (the rest is simply not computed yet),
    # and always in the completion record itself
    rep.problems = [p for p in rep.problems if p.variable == "done" or claimed[p.chunk]]
    if "store_id" in attrs:  # a store with digests (every store written since they came in)
        _check_digests(root, attrs, names[:-1], arrays, bounds, claimed, ok_var, rep)
    chunk_good = claimed.copy()
    for name in names:
        chunk_good &= ok_var[name]
    done_out = np.zeros(n, bool)
    for (a, b), g in zip(bounds, chunk_good):
        done_out[a:b] = g
    values["done"] = done_out
    rep.done = int(sum(b - a for (a, b), g in zip(bounds, chunk_good) if g))
    if "error" in values:
        rep.failed = int(sum(int((values["error"][a:b] != "").sum()) for (a, b), g in zip(bounds, chunk_good) if g))
    rep.problems.sort(key=lambda p: (p.chunk, names.index(p.variable) if p.variable in names else len(names)))
    return rep, attrs, values, chunk_good


def chunk_key(root: Path, name: str, arr, i: int) -> str:
    """The key (path inside the store) of chunk `i` (along `point`) of the variable `name`."""
    return _chunk_file(root, name, arr, i).relative_to(root).as_posix()


#: A sweep store with a `store_id` attribute (every store written since they came in) has a
#: keyed digest of every chunk in `chunk_digest` (one row per chunk of points, one column per
#: data variable but `done`, written after the chunk's data and before its `done` flags),
#: bound to its index and to the store: a chunk moved to another index or copied from another
#: store of the same shape fails verification. A store without it verifies by its CRC32C
#: checksums alone, and gets digests when it is resumed (rebuilt).
DIGEST_VAR = "chunk_digest"


def digest_row(root: str | Path, store_id: str, names, arrays: dict, i: int) -> np.ndarray:
    """The digests (uint64) of chunk `i` of each variable in `names` (0 where its file is missing)."""
    root = Path(root)
    row = np.zeros(len(names), dtype=np.uint64)
    for j, name in enumerate(names):
        f = _chunk_file(root, name, arrays[name], i)
        if f.is_file():
            row[j] = int(chunk_digest(store_id, chunk_key(root, name, arrays[name], i), f.read_bytes()), 16)
    return row


def _check_digests(root: Path, attrs: dict, names, arrays: dict, bounds, claimed, ok_var, rep) -> None:
    """Each claimed chunk's files against its digest row: a problem (and the chunk not good) where
    a chunk was moved from another index or copied from another store."""
    import zarr  # heavy: imported on first use

    store_id = str(attrs.get("store_id", ""))
    try:
        arr = zarr.open_array(store=str(root), path=DIGEST_VAR, mode="r")
        columns = list(arr.attrs.get("variables", names))  # the variable of each column
        rec = np.asarray(arr[...])
        if rec.shape != (len(bounds), len(columns)):
            raise ValueError(f"shape {rec.shape}")
    except Exception as e:
        for i, (a, b) in enumerate(bounds):
            if claimed[i]:
                rep.problems.append(Problem("chunk_digest", i, a, b, f"digest record unreadable ({type(e).__name__})"))
                for name in names:
                    ok_var[name][i] = False
        return
    for i, (a, b) in enumerate(bounds):
        if not claimed[i]:
            continue
        for j, name in enumerate(columns):
            if name not in names or name not in arrays or not ok_var[name][i]:
                continue  # not a variable of this layout, or already a problem (missing, unreadable)
            f = _chunk_file(root, name, arrays[name], i)
            if not f.is_file():
                continue
            if int(chunk_digest(store_id, chunk_key(root, name, arrays[name], i), f.read_bytes()), 16) != int(rec[i, j]):
                rep.problems.append(Problem(name, i, a, b, "chunk does not belong here (moved from another index or "
                                                           "copied from another store: its digest differs)"))
                ok_var[name][i] = False


def verify(store: str | Path) -> VerifyReport:
    """Checks every chunk of every variable of a sweep store or a continuation store
    (checksums, presence, completion record, each chunk bound to its index and store)
    and reports per variable and chunk; reads nothing as values."""
    if is_continuation_store(Path(store)):
        return read_continuation(store)[0]
    return read_store(store)[0]


__all__ = ["verify", "read_store", "DATA_VARS", "SHOOT_VARS", "SETTLE_VARS", "data_vars", "digest_row", "chunk_key"]
