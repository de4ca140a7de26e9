"""Writing outputs safely: never over something that is not ours, never half a file.

Every file geardyn writes goes through `written(path)`: the content is written to a
temporary name in the same folder (`.NAME.tmp-PID-RANDOM.EXT`) and renamed onto
`NAME` only once complete, so a crash, Ctrl-C or a full disk leaves either the old
file or the new one, never a truncated file that looks complete.

Before anything is computed, `check_output(path, kind, overwrite)` decides whether a
path may be written: a missing path is fine (its folder must exist, or only the last
folder level is missing and is created); an existing path is replaced only when it is
a geardyn result of the same kind *and* `overwrite` was given. Anything else is
refused with one line saying what is there and what to do.
"""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import shutil
import tempfile
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

from ._core import __version__
from .errors import GeardynError

#: The tag written into every PNG geardyn draws (a PNG text chunk), by which a later
#: run knows the image is a geardyn figure it may replace.
PNG_TAG = "geardyn figure"
PARAMS_HEADER = "# geardyn parameter set"


class OutputExists(GeardynError, ValueError):
    """An output path already holds something the call may not replace."""


# -- what is at a path ---------------------------------------------------------
def _netcdf_attrs(path: Path) -> dict:
    try:
        import xarray as xr  # heavy: imported on first use

        with xr.open_dataset(path) as ds:
            return dict(ds.attrs)
    except Exception:  # unreadable: not ours (or damaged), never replaced
        return {}


def _is_png_figure(path: Path) -> bool:
    try:
        with open(path, "rb") as f:
            head = f.read(65536)
    except OSError:
        return False
    return head.startswith(b"\x89PNG") and PNG_TAG.encode() in head


def _is_params(path: Path) -> bool:
    try:
        with open(path, "rb") as f:
            head = f.read(len(PARAMS_HEADER))
    except OSError:
        return False
    return head == PARAMS_HEADER.encode()


def _is_json_result(path: Path, key: str) -> bool:
    try:
        return key in json.loads(path.read_text())
    except Exception:
        return False


def _starts_with(path: Path, heads: tuple[bytes, ...]) -> bool:
    try:
        with open(path, "rb") as f:
            head = f.read(200)
    except OSError:
        return False
    return any(head.startswith(h) for h in heads)


def _is_verdicts(path: Path) -> bool:
    try:
        v = json.loads(path.read_text())
    except Exception:
        return False
    return isinstance(v, list) and all(isinstance(x, dict) and "verdict" in x for x in v)


def is_sweep_store(path: Path) -> bool:
    """Whether `path` is a folder holding a geardyn sweep store (by its root metadata)."""
    try:
        meta = json.loads((Path(path) / "zarr.json").read_text())
    except Exception:
        return False
    return isinstance(meta, dict) and "spec_json" in (meta.get("attributes") or {})


def is_continuation_store(path: Path) -> bool:
    """Whether `path` is a folder holding a geardyn continuation store (a branch of periodic orbits)."""
    try:
        meta = json.loads((Path(path) / "zarr.json").read_text())
    except Exception:
        return False
    return isinstance(meta, dict) and (meta.get("attributes") or {}).get("kind") == "continuation"


#: kind -> (a test that a path holds a geardyn result of that kind, its name in messages)
KINDS: dict[str, tuple[Callable[[Path], bool], str]] = {
    "sweep store": (is_sweep_store, "a geardyn sweep store"),
    "continuation store": (is_continuation_store, "a geardyn continuation store"),
    "trajectory": (lambda p: p.is_file() and "params_toml" in _netcdf_attrs(p)
                   and "analysis_json" not in _netcdf_attrs(p) and "spec_json" not in _netcdf_attrs(p),
                   "a geardyn trajectory"),
    "analysis netcdf": (lambda p: p.is_file() and "analysis_json" in _netcdf_attrs(p), "a geardyn analysis"),
    "sweep netcdf": (lambda p: p.is_file() and "spec_json" in _netcdf_attrs(p), "a geardyn sweep export"),
    "analysis json": (lambda p: p.is_file() and _is_json_result(p, "classification"), "a geardyn analysis"),
    "figure": (lambda p: p.is_file() and _is_png_figure(p), "a geardyn figure"),
    "parameter set": (lambda p: p.is_file() and _is_params(p), "a geardyn parameter set"),
    "report": (lambda p: p.is_file() and _starts_with(p, (b"# geardyn reproduction", b"<!doctype html><html><head>"
                                                          b"<meta charset='utf-8'><title>geardyn reproduction")),
               "a geardyn reproduction report"),
    "verdicts": (lambda p: p.is_file() and _is_verdicts(p), "a geardyn verdicts file"),
    "study json": (lambda p: p.is_file() and _is_json_result(p, "key"), "a geardyn study result"),
    "sensitivity json": (lambda p: p.is_file() and _is_json_result(p, "rows"), "a geardyn study result"),
    "modes json": (lambda p: p.is_file() and (_is_json_result(p, "frequencies_hz") or _is_json_result(p, "damped")),
                   "a geardyn modal analysis"),
    "inputs stamp": (lambda p: p.is_file() and _is_json_result(p, "params"), "a geardyn inputs record"),
    "mesh json": (lambda p: p.is_file() and _is_json_result(p, "iso6336_c_gamma_alpha"), "a geardyn mesh stiffness result"),
}


def store_progress(path: str | os.PathLike) -> tuple[int, int]:
    """(points done, points) of a sweep store from its `done` record; (0, 0) if unreadable."""
    try:
        import zarr  # heavy: imported on first use

        done = np.asarray(zarr.open_array(str(Path(path) / "done"), mode="r")[...])
        return int(done.sum()), int(done.size)
    except Exception:
        return 0, 0


def describe(path: Path) -> str:
    """What is at `path`, in words (for messages)."""
    if is_sweep_store(path):
        done, n = store_progress(path)
        state = "finished" if n and done == n else "partial"
        return f"a {state} geardyn sweep store ({done} of {n} points done)"
    for test, name in KINDS.values():
        if test(path):
            return name
    if path.is_dir():
        n = sum(1 for _ in path.iterdir())
        return "an empty folder" if n == 0 else f"a folder with {n} entr{'y' if n == 1 else 'ies'}"
    return "a file"


def _is_cwd_or_above(path: Path) -> bool:
    try:
        here = Path.cwd().resolve()
        p = path.resolve()
    except OSError:
        return False
    return p == here or p in here.parents


# -- deciding whether a path may be written -------------------------------------
def refuse_cwd(path: str | os.PathLike, kind: str, option: str = "--out") -> None:
    """Refuses the current folder (or one above it) as the path of a result."""
    if _is_cwd_or_above(Path(path)):
        raise OutputExists(f"{option} '{path}' is the current folder (or above it): choose a new name for the {kind}")


def check_output(path: str | os.PathLike, kind: str, overwrite: bool = False, *, option: str = "--out",
                 hint: str = "") -> Path:
    """Checks that `path` may be written as a result of `kind` (a key of `KINDS`) and
    returns it as a Path. Refuses (OutputExists, one line) an existing path unless it is
    a geardyn result of that kind and `overwrite` is true; refuses a path whose folder
    is missing (only the last level of a folder is ever created, by `make_folder`) or
    cannot be written (`check_writable`). `hint` adds another way out to the message (e.g. "continue it with --resume")."""
    p = Path(path)
    test, name = KINDS[kind]
    refuse_cwd(p, kind, option)
    if p.exists() or p.is_symlink():
        if p.is_dir() and not p.is_symlink() and kind == "sweep store" and not any(p.iterdir()):
            return p  # an empty folder holds nothing to lose
        what = describe(p)
        if not test(p):
            raise OutputExists(f"{option} '{path}' exists and is {what}, not {name}: geardyn will not replace it; "
                               "choose another name")
        if not overwrite:
            extra = f"{hint}, or " if hint else ""
            raise OutputExists(f"{option} '{path}' already holds {what}; {extra}replace it with --overwrite "
                               "(Python: overwrite=True)")
        check_writable(p.parent, option)  # the replacement is written beside it, then renamed
        return p
    parent = p.parent
    if not parent.exists():
        raise OutputExists(f"{option} '{path}': the folder '{parent}' does not exist (geardyn creates only the last "
                           "level of a folder)")
    check_writable(p, option)
    return p


def check_writable(path: str | os.PathLike | None, option: str = "--out") -> None:
    """Refuses an output path that cannot be written, before any work is done: the
    nearest existing folder must take a file (probed with an unnamed temporary file,
    which leaves nothing behind; no folder is created here)."""
    if not path:
        return
    target = Path(path)
    probe = target if target.is_dir() else target.parent
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir():
        raise OutputExists(f"{option} '{path}' cannot be created: '{probe}' is not a folder")
    try:
        with tempfile.TemporaryFile(dir=probe):
            pass
    except OSError as e:
        raise OutputExists(f"{option} '{path}' cannot be written: {e.strerror or e} in the folder '{probe}'") from None


def check_distinct(paths: dict[str, str | os.PathLike | None]) -> None:
    """Refuses two outputs (option -> path; None: not given) at one path, or one inside
    the other (a file in a store's folder), before any work is done."""
    given = [(opt, p, Path(os.path.abspath(p))) for opt, p in paths.items() if p]
    for i, (opt_a, a, ra) in enumerate(given):
        for opt_b, b, rb in given[i + 1:]:
            if ra == rb or ra.resolve() == rb.resolve():
                raise OutputExists(f"{opt_a} and {opt_b} name the same file '{b}': give two paths")
            for (o1, p1, r1), (o2, p2, r2) in (((opt_a, a, ra), (opt_b, b, rb)), ((opt_b, b, rb), (opt_a, a, ra))):
                if r2 in r1.parents:
                    raise OutputExists(f"{o1} '{p1}' lies inside {o2} '{p2}': give a path outside it")


def check_folder(path: str | os.PathLike, *, option: str = "--out") -> Path:
    """Checks that `path` is an existing folder or can be created as its last level."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputExists(f"{option} '{path}' exists and is a file, not a folder")
    if not p.exists() and not p.parent.exists():
        raise OutputExists(f"{option} '{path}': the folder '{p.parent}' does not exist (geardyn creates only the last "
                           "level of a folder)")
    return p


def check_files_in(folder: str | os.PathLike, files: dict[str, str], overwrite: bool, *, option: str = "--out") -> Path:
    """`check_folder`, then `check_output` for each file name -> kind in `files`."""
    d = check_folder(folder, option=option)
    if d.exists():
        for name, kind in files.items():
            check_output(d / name, kind, overwrite, option=option)
    return d


def make_folder(path: str | os.PathLike, *, option: str = "--out") -> Path:
    """Creates the folder `path` if missing: its last level only, never its parents."""
    p = check_folder(path, option=option)
    p.mkdir(exist_ok=True)
    return p


# -- writing --------------------------------------------------------------------
def temporary_name(path: Path) -> Path:
    """A fresh name beside `path` for building it (hidden, same suffix, unique)."""
    return path.with_name(f".{path.stem}.tmp-{os.getpid()}-{secrets.token_hex(4)}{path.suffix}")


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def written(path: str | os.PathLike) -> Iterator[Path]:
    """Yields a temporary path beside `path` to write to; on success it is flushed to
    disk and renamed onto `path` (atomically); on any error it is removed."""
    final = Path(path)
    tmp = temporary_name(final)
    try:
        yield tmp
        if tmp.is_file():
            with open(tmp, "rb+") as f:
                os.fsync(f.fileno())
        os.replace(tmp, final)
        _fsync_dir(final.parent)
    except BaseException:
        remove(tmp)
        raise


def remove(path: Path) -> None:
    """Removes a file or folder if present (only for geardyn's own temporary names)."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        with contextlib.suppress(OSError):
            path.unlink()


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Writes `text` to `path` atomically."""
    with written(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def write_netcdf(ds, path: str | os.PathLike) -> Path:
    """Writes an xarray Dataset as NetCDF to `path` atomically. Variables along a dimension of
    length 0 (a sweep's `load_sharing` of a system without a planetary stage) are left out and
    named in the attribute `netcdf_omitted`: NetCDF-3 reads a length-0 dimension as its
    unlimited one, and the file would not open."""
    empty = [k for k, v in ds.variables.items() if 0 in v.shape]
    if empty:
        ds = ds.drop_vars(empty)
        ds.attrs["netcdf_omitted"] = (", ".join(empty) + ": variables along a dimension of length 0 "
                                      "(NetCDF-3 cannot hold one; the Zarr store keeps them)")
    with written(path) as tmp:
        ds.to_netcdf(tmp)
    return Path(path)


def save_figure(fig, path: str | os.PathLike, **kw) -> Path:
    """Saves a matplotlib figure as PNG to `path` atomically, tagged as a geardyn figure."""
    meta = {"Software": f"{PNG_TAG} (geardyn {__version__})"}
    with written(path) as tmp:
        fig.savefig(tmp, format="png", metadata=meta, **kw)
    return Path(path)


__all__ = ["OutputExists", "check_output", "check_folder", "check_files_in", "make_folder", "written", "write_text",
           "write_netcdf", "save_figure", "is_sweep_store", "is_continuation_store", "describe"]
