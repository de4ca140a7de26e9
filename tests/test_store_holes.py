"""Holes in the stores that the planted-fault audit found (issue 25): each test here
failed before its fix.

- a chunk whose write fails part-way (the first time, on a retry of failed points,
  or while a damaged chunk is recomputed) is never read as computed: the completion
  record is cleared on disk before a chunk is rewritten and set only after its data;
- a sweep of a train made only of a planetary stage reads back (plot, resume,
  open_sweep, a simulate NetCDF);
- a second writer through a symlink is refused (the lock is on the resolved path);
- a chunk moved to another index, or copied from another store of the same shape,
  fails verification (each chunk's checksum is bound to its index and store);
- a lost Dask scheduler ends in one line, without distributed's tracebacks.

Every sweep is tiny (the 1-DOF Kahraman-Singh oscillator, a few revolutions)."""

from __future__ import annotations

import importlib
import tomllib
from pathlib import Path

import numpy as np
import pytest

import geardyn
import sweep_faults
from geardyn.cli import main
from geardyn.model import facts_of, params_of
from geardyn.sweep.run import sweep
from geardyn.sweep.store import open_sweep

TINY_KW = dict(transient_revolutions=5, samples=4, coords=("x",), spectrum=False, workers=1, chunk_size=2)
VALUES = np.linspace(0.8, 0.9, 4)
#: Variables compared between a store and a clean run (every kind of dtype).
VARS = ("poincare", "minimum", "rms", "contact_losses", "motion", "period", "final_state", "steps", "error", "done")


def tiny(**kw):
    return sweep(geardyn.presets.kahraman_singh1991(), "omega", VALUES, **{**TINY_KW, **kw})


def same(a, b):
    for v in VARS:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=v != "error"), v


@pytest.fixture(scope="module")
def clean():
    return tiny()


def fail_points(monkeypatch, omegas):
    """Points at these omegas come back failed (as a step-size collapse would)."""
    sweep_faults.fail_points(monkeypatch, omegas, lambda d: "step size collapsed (injected)")


class DiskFull(OSError):
    pass


def fail_writing(monkeypatch, variable):
    """The store's write of `variable` (any chunk) fails, as on a full disk."""
    store_mod = importlib.import_module("geardyn.sweep.store")
    real = store_mod.Target._zarr

    class Failing:
        def __init__(self, arr):
            self.arr = arr

        def __setitem__(self, key, value):
            raise DiskFull(28, f"No space left on device (injected, writing '{variable}')")

        def __getattr__(self, name):
            return getattr(self.arr, name)

    def zarr_of(self, name):
        arr = real(self, name)
        return Failing(arr) if name == variable else arr

    monkeypatch.setattr(store_mod.Target, "_zarr", zarr_of)


# the first variable written, one in the middle, the last before the completion record
WHERE = ["poincare", "motion", "error"]


@pytest.mark.parametrize("variable", WHERE)
def test_a_first_write_that_fails_part_way_is_recomputed_on_resume(tmp_path, monkeypatch, clean, variable):
    store = tmp_path / "s.zarr"
    with monkeypatch.context() as m:
        fail_writing(m, variable)
        with pytest.raises(DiskFull):
            tiny(store=store)
    rep = geardyn.verify(store)
    assert rep.ok and rep.done == 0, str(rep)
    same(tiny(store=store, resume=True), clean)
    same(open_sweep(store), clean)


@pytest.mark.parametrize("variable", WHERE)
def test_a_retry_of_failed_points_that_fails_part_way_is_recomputed_on_resume(tmp_path, monkeypatch, clean,
                                                                              variable, caplog):
    store = tmp_path / "s.zarr"
    with monkeypatch.context() as m:  # points 0 and 3 fail: both chunks hold a failed point
        fail_points(m, [VALUES[0], VALUES[3]])
        first = tiny(store=store)
    assert list(first["error"].values != "") == [True, False, False, True]
    # the retry of chunk 0 dies while it rewrites the chunk (and chunk 1 is never reached)
    with monkeypatch.context() as m:
        fail_points(m, [VALUES[3]])
        fail_writing(m, variable)
        with pytest.raises(DiskFull):
            tiny(store=store, resume=True)
    # nothing of the half-rewritten chunk counts as computed
    rep = geardyn.verify(store)
    assert rep.ok and rep.done == 2, str(rep)  # chunk 1 (failed point 3 kept with its reason) only
    with caplog.at_level("WARNING", logger="geardyn"):
        resumed = tiny(store=store, resume=True)
    assert "retrying 1 failed point(s) (3)" in caplog.text, caplog.text
    same(resumed, clean)
    same(open_sweep(store), clean)


@pytest.mark.parametrize("variable", WHERE)
def test_a_recompute_of_a_damaged_chunk_that_fails_part_way_is_recomputed_again(tmp_path, monkeypatch, clean,
                                                                                 variable):
    store = tmp_path / "s.zarr"
    tiny(store=store)
    (store / "rms" / "c" / "1" / "0").write_bytes(b"garbage")  # chunk 1 damaged: rebuilt from chunk 0, then recomputed
    with monkeypatch.context() as m:
        fail_writing(m, variable)
        with pytest.raises(DiskFull):
            tiny(store=store, resume=True)
    rep = geardyn.verify(store)
    assert rep.ok and rep.done == 2, str(rep)
    same(tiny(store=store, resume=True), clean)
    same(open_sweep(store), clean)


# -- a train made only of a planetary stage (no [[body]]) reads back ---------------------------------
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
STAGE_KEY = "planetary.0.sun_planet.er"
STAGE_SWEEP = ["sweep", "--system", str(EXAMPLES / "planetary_stage.toml"), "--param", STAGE_KEY, "--range",
               "0:1e-5:2", "--transient", "1", "--samples", "4", "--workers", "2", "--quiet"]


@pytest.fixture(scope="module")
def stage_store(tmp_path_factory):
    """A finished `geardyn sweep --system planetary_stage.toml` store (the stage has no [[body]])."""
    stage = geardyn.load_system(EXAMPLES / "planetary_stage.toml")
    assert "body" not in tomllib.loads(stage.to_toml())  # the case: a stored train without [[body]]
    store = tmp_path_factory.mktemp("stage") / "p.zarr"
    assert main([*STAGE_SWEEP, "--out", str(store)]) == 0
    return stage, store


def test_a_planetary_stage_sweep_opens_as_the_train(stage_store):
    stage, store = stage_store
    ds = open_sweep(store)
    assert params_of(ds).to_toml() == stage.to_toml()  # the train itself, not a parameter set
    assert ds["done"].values.all() and (ds["error"].values == "").all()
    np.testing.assert_array_equal(ds["planetary_0_sun_planet_er"].values, [0.0, 1e-5])
    assert ds["planetary_0_sun_planet_er"].attrs["units"] == "m"


def test_a_planetary_stage_sweep_plots(stage_store, tmp_path, capsys):
    fig = tmp_path / "p.png"
    assert main(["plot", str(stage_store[1]), "--out", str(fig)]) == 0, capsys.readouterr().err
    assert fig.read_bytes()[:4] == b"\x89PNG"


def test_a_planetary_stage_sweep_resumes(stage_store, tmp_path, capsys):
    import shutil

    import zarr

    store = tmp_path / "p.zarr"
    shutil.copytree(stage_store[1], store)
    with zarr.config.set({"array.write_empty_chunks": True}):  # as a kill before the last point's chunk would
        zarr.open_array(str(store / "done"), mode="r+")[1:] = False
    assert geardyn.verify(store).done < 2
    assert main([*STAGE_SWEEP, "--out", str(store), "--resume"]) == 0, capsys.readouterr().err
    full, resumed = open_sweep(stage_store[1]), open_sweep(store)
    for v in ("poincare", "rms", "final_state", "motion"):
        assert np.array_equal(resumed[v].values, full[v].values, equal_nan=True), v
    assert main(["verify", str(store)]) == 0
    assert "intact; 2 of 2 points done" in capsys.readouterr().out


def test_a_simulated_planetary_stage_alone_reads_back_from_netcdf(tmp_path, capsys):
    import xarray as xr

    stage = geardyn.load_system(EXAMPLES / "planetary_stage.toml")
    out = tmp_path / "t.nc"
    assert main(["simulate", "--system", str(EXAMPLES / "planetary_stage.toml"), "--revolutions", "0.05",
                 "--out", str(out)]) == 0, capsys.readouterr().err
    with xr.open_dataset(out) as ds:
        back = params_of(ds)
        f = facts_of(ds)
    assert back.to_toml() == stage.to_toml()
    assert f.states == facts_of(stage).states


# -- one writer per store, whatever name it is reached by ---------------------------------------------
def test_a_second_writer_through_a_symlink_is_refused(tmp_path):
    from geardyn.store_lock import StoreLock, StoreLocked

    real = tmp_path / "real.zarr"
    tiny(store=real)
    link = tmp_path / "link.zarr"
    link.symlink_to(real)
    with StoreLock(real):  # sweep A writes the store by its own name
        with pytest.raises(StoreLocked, match="is being written by pid"):
            tiny(store=link, resume=True)
    (tmp_path / "dir").mkdir()
    (tmp_path / "alias").symlink_to(tmp_path / "dir", target_is_directory=True)
    with StoreLock(tmp_path / "alias" / "new.zarr"):  # and through a linked folder
        with pytest.raises(StoreLocked, match="is being written by pid"):
            tiny(store=tmp_path / "dir" / "new.zarr")
    assert not (tmp_path / "dir" / "new.zarr").exists()
    assert geardyn.verify(link).ok


# -- a lost Dask scheduler: one line, not distributed's tracebacks ------------------------------------
CLUSTER = """
import sys
from distributed import LocalCluster
cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1",
                       dashboard_address=None)
print(cluster.scheduler_address, flush=True)
sys.stdin.read()
"""
#: The sweep, in a process of its own (distributed logs to the real stderr, which capsys does not see):
#: the scheduler's process group is killed once the first chunk is stored.
LOSING_SWEEP = """
import os, signal, sys
import importlib
from geardyn.cli import main
store_mod = importlib.import_module("geardyn.sweep.store")
real = store_mod.Target.write
def write_then_kill(self, a, res):
    real(self, a, res)
    if a == 0:
        os.killpg(int(sys.argv[1]), signal.SIGKILL)
store_mod.Target.write = write_then_kill
sys.exit(main(sys.argv[2:]))
"""


def test_a_lost_dask_scheduler_ends_in_one_line_on_the_real_stderr(tmp_path):
    pytest.importorskip("distributed")
    import os
    import signal
    import subprocess
    import sys

    cluster = subprocess.Popen([sys.executable, "-c", CLUSTER], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                               text=True, start_new_session=True)
    try:
        address = cluster.stdout.readline().strip()
        assert address.startswith("tcp://127.0.0.1:"), address
        store = tmp_path / "d.zarr"
        args = ["--preset", "zhou2015", "--param", "er", "--range", "0:5e-5:12", "--transient", "20", "--samples", "8",
                "--workers", "1", "--quiet", "--dask", address, "--dask-timeout", "2", "--out", str(store)]
        run = subprocess.run([sys.executable, "-c", LOSING_SWEEP, str(cluster.pid), "sweep", *args],
                             capture_output=True, text=True, timeout=120)
        assert run.returncode == 2, run.stderr
        lines = run.stderr.splitlines()
        assert len(lines) == 1, f"{len(lines)} lines:\n{run.stderr[:3000]}"
        assert "lost the Dask scheduler" in lines[0] and "--resume" in lines[0], lines[0]
        assert "distributed" not in run.stderr and "Traceback" not in run.stderr
        assert geardyn.verify(store).ok
    finally:
        if cluster.poll() is None:
            os.killpg(cluster.pid, signal.SIGKILL)
        cluster.wait()


# -- each chunk bound to its index and its store ------------------------------------------------------
def sweep_chunk(store, var, i):
    d = store / var / "c" / str(i)
    return d if d.is_file() else next(f for f in sorted(d.rglob("*")) if f.is_file())


def test_chunks_swapped_between_indices_fail_verification(tmp_path, clean):
    store = tmp_path / "s.zarr"
    tiny(store=store)
    a, b = sweep_chunk(store, "rms", 0), sweep_chunk(store, "rms", 1)
    da, db = a.read_bytes(), b.read_bytes()
    a.write_bytes(db)
    b.write_bytes(da)  # each still decodes and passes its CRC32C
    rep = geardyn.verify(store)
    assert {(p.variable, p.chunk) for p in rep.problems} == {("rms", 0), ("rms", 1)}, str(rep)
    assert all("does not belong here" in p.reason for p in rep.problems)
    with pytest.raises(geardyn.StoreDamaged, match="does not belong here"):
        open_sweep(store)
    same(tiny(store=store, resume=True), clean)  # recomputed
    assert geardyn.verify(store).ok


def test_a_chunk_copied_from_another_store_of_the_same_shape_fails_verification(tmp_path):
    mine, other = tmp_path / "a.zarr", tmp_path / "b.zarr"
    tiny(store=mine)
    sweep(geardyn.presets.kahraman_singh1991(), "omega", VALUES + 0.01, **TINY_KW, store=other)
    src = sweep_chunk(other, "poincare", 1)
    dst = sweep_chunk(mine, "poincare", 1)
    assert src.read_bytes() != dst.read_bytes()
    dst.write_bytes(src.read_bytes())
    rep = geardyn.verify(mine)
    assert [(p.variable, p.chunk, p.start, p.stop) for p in rep.problems] == [("poincare", 1, 2, 4)], str(rep)


def test_a_sweep_store_without_digests_still_verifies_and_gets_them_on_resume(tmp_path, clean):
    import json
    import shutil

    store = tmp_path / "s.zarr"
    tiny(store=store)
    meta = json.loads((store / "zarr.json").read_text())  # as geardyn wrote stores before the digests
    meta["attributes"].pop("store_id")
    (store / "zarr.json").write_text(json.dumps(meta))
    shutil.rmtree(store / "chunk_digest")
    assert geardyn.verify(store).ok
    same(open_sweep(store), clean)
    same(tiny(store=store, resume=True), clean)
    assert "store_id" in json.loads((store / "zarr.json").read_text())["attributes"]
    assert (store / "chunk_digest").is_dir() and geardyn.verify(store).ok
    a, b = sweep_chunk(store, "final_state", 0), sweep_chunk(store, "final_state", 1)
    da, db = a.read_bytes(), b.read_bytes()
    assert da != db
    a.write_bytes(db)
    b.write_bytes(da)
    assert {p.variable for p in geardyn.verify(store).problems} == {"final_state"}
