"""Never lose a result: outputs never replace what is not theirs, stores prove what
they hold, one writer at a time, failures kept with their reasons.

Every sweep here is tiny (the 1-DOF Kahraman-Singh oscillator, a few revolutions)."""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import geardyn
import sweep_faults
from geardyn.atomic import OutputExists
from geardyn.cli import main
from geardyn.reproduce import TEST
from geardyn.sweep.run import sweep
from geardyn.sweep.store import open_sweep

TINY = ["--preset", "kahraman_singh1991", "--param", "omega", "--range", "0.8:0.9:4", "--transient", "5",
        "--samples", "4", "--coords", "x", "--quiet"]
TINY_KW = dict(transient_revolutions=5, samples=4, coords=("x",), spectrum=False, workers=1)


def tiny(**kw):
    return sweep(geardyn.presets.kahraman_singh1991(), "omega", np.linspace(0.8, 0.9, 4), **{**TINY_KW, **kw})


def one_line_error(capsys, rc, fragment):
    err = capsys.readouterr().err
    assert rc == 2, err
    assert fragment in err, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


def mark_undone(store: Path, start: int) -> None:
    """Clears the completion record from point `start` on, as a kill before those chunks would."""
    import zarr

    with zarr.config.set({"array.write_empty_chunks": True}):
        zarr.open_array(str(store / "done"), mode="r+")[start:] = False


def tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


# -- item 1: --out never destroys what is not a geardyn result of the same kind ----------------
def test_sweep_out_onto_a_foreign_folder_is_refused_and_leaves_it_alone(tmp_path, capsys):
    d = tmp_path / "d"
    d.mkdir()
    (d / "thesis.txt").write_text("x")
    before = tree(d)
    for extra in ([], ["--overwrite"], ["--resume"]):
        rc = main(["sweep", *TINY, "--out", str(d), *extra])
        one_line_error(capsys, rc, "not a geardyn sweep store")
        assert tree(d) == before


def test_sweep_out_dot_never_empties_the_current_folder(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "thesis.txt").write_text("x")
    for out in (".", str(tmp_path), str(tmp_path.parent)):
        rc = main(["sweep", *TINY, "--out", out, "--overwrite"])
        one_line_error(capsys, rc, "current folder")
    assert (tmp_path / "thesis.txt").read_text() == "x"


def test_finished_store_is_replaced_only_with_overwrite(tmp_path, capsys):
    store = tmp_path / "s.zarr"
    assert main(["sweep", *TINY, "--out", str(store)]) == 0
    capsys.readouterr()
    rc = main(["sweep", *TINY, "--out", str(store)])
    err = one_line_error(capsys, rc, "finished geardyn sweep store (4 of 4 points done)")
    assert "--overwrite" in err
    with pytest.raises(OutputExists, match="overwrite=True"):
        tiny(store=store)
    # another range onto the same store: refused without --overwrite, replaced with it
    other = [a if a != "0.8:0.9:4" else "0.8:0.9:3" for a in TINY]
    rc = main(["sweep", *other, "--out", str(store), "--resume"])
    one_line_error(capsys, rc, "other settings: 'values' (--range) stored 4 values 0.8 ... 0.9, requested 3 values 0.8 ... 0.9")
    assert main(["sweep", *other, "--out", str(store), "--overwrite"]) == 0
    assert open_sweep(store).sizes["omega"] == 3


def test_partial_store_says_how_to_resume(tmp_path, capsys):
    store = tmp_path / "s.zarr"
    tiny(store=store, chunk_size=2)
    mark_undone(store, 2)
    rc = main(["sweep", *TINY, "--out", str(store)])
    one_line_error(capsys, rc, "partial geardyn sweep store (2 of 4 points done); continue it with --resume")


def test_resume_on_a_missing_store_says_so(tmp_path, capsys):
    rc = main(["sweep", *TINY, "--out", str(tmp_path / "none.zarr"), "--resume"])
    one_line_error(capsys, rc, "does not exist: nothing to resume")
    assert not (tmp_path / "none.zarr").exists()


def test_out_into_a_missing_folder_creates_only_the_last_level(tmp_path, capsys):
    rc = main(["sweep", *TINY, "--out", str(tmp_path / "typo" / "deeper" / "s.zarr")])
    one_line_error(capsys, rc, "does not exist")
    rc = main(["simulate", "--preset", "kahraman_singh1991", "--revolutions", "1", "--plot", str(tmp_path / "a" / "b")])
    one_line_error(capsys, rc, "does not exist")
    assert not (tmp_path / "typo").exists() and not (tmp_path / "a").exists()
    rc = main(["simulate", "--preset", "kahraman_singh1991", "--revolutions", "1", "--plot", str(tmp_path / "figs")])
    assert rc == 0 and (tmp_path / "figs" / "waveform.png").exists()


def test_simulate_out_and_plot_replace_only_their_own_results(tmp_path, capsys):
    sim = ["simulate", "--preset", "kahraman_singh1991", "--revolutions", "1"]
    foreign = tmp_path / "run.nc"
    foreign.write_text("my data")
    for extra in ([], ["--overwrite"]):
        rc = main([*sim, "--out", str(foreign), *extra])
        one_line_error(capsys, rc, "not a geardyn trajectory")
    assert foreign.read_text() == "my data"
    own = tmp_path / "own.nc"
    assert main([*sim, "--out", str(own)]) == 0
    capsys.readouterr()
    rc = main([*sim, "--out", str(own)])
    one_line_error(capsys, rc, "already holds a geardyn trajectory")
    assert main([*sim, "--out", str(own), "--overwrite"]) == 0
    figs = tmp_path / "figs"
    figs.mkdir()
    (figs / "waveform.png").write_bytes(b"\x89PNG not ours")
    (figs / "notes.txt").write_text("keep")
    rc = main([*sim, "--plot", str(figs), "--overwrite"])
    one_line_error(capsys, rc, "not a geardyn figure")
    assert (figs / "waveform.png").read_bytes() == b"\x89PNG not ours" and not (figs / "phase_portrait.png").exists()


def test_params_plot_and_analyze_out_are_guarded(tmp_path, capsys):
    toml = tmp_path / "p.toml"
    toml.write_text("# my notes\n")
    rc = main(["params", "--out", str(toml), "--overwrite"])
    one_line_error(capsys, rc, "not a geardyn parameter set")
    own = tmp_path / "own.toml"
    assert main(["params", "--out", str(own)]) == 0
    capsys.readouterr()
    one_line_error(capsys, main(["params", "--out", str(own)]), "--overwrite")
    assert main(["params", "--out", str(own), "--overwrite", "--set", "er=1e-5"]) == 0
    assert "er = 1e-05" in own.read_text()
    store = tmp_path / "s.zarr"
    tiny(store=store)
    png = tmp_path / "fig.png"
    png.write_text("holiday photo")
    rc = main(["plot", str(store), "--kind", "bifurcation", "--out", str(png), "--overwrite"])
    one_line_error(capsys, rc, "not a geardyn figure")
    assert png.read_text() == "holiday photo"
    # analyze refuses before it computes anything
    d = tmp_path / "an"
    d.mkdir()
    (d / "analysis.json").write_text("{}")
    rc = main(["analyze", "--preset", "kahraman_singh1991", "--out", str(d), "--overwrite"])
    one_line_error(capsys, rc, "not a geardyn analysis")
    assert (d / "analysis.json").read_text() == "{}"


def test_reproduce_out_refuses_files_it_did_not_write(tmp_path):
    d = tmp_path / "repro"
    d.mkdir()
    (d / "report.md").write_text("my report")
    with pytest.raises(OutputExists, match="not a geardyn reproduction report"):
        geardyn.reproduce(d, sizes=TEST, quiet=True)
    assert (d / "report.md").read_text() == "my report" and not (d / "data").exists()


def test_reproduce_out_dot_and_its_parents_are_refused(tmp_path, capsys, monkeypatch):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    (work / "thesis.txt").write_text("x")
    for out in (".", str(work), str(tmp_path)):
        rc = main(["reproduce", "--quick", "--quiet", "--out", out])
        one_line_error(capsys, rc, "current folder")
    assert sorted(os.listdir(work)) == ["thesis.txt"]


def test_reproduce_into_a_foreign_folder_is_refused(tmp_path, capsys):
    d = tmp_path / "rp"
    d.mkdir()
    (d / "thesis.txt").write_text("x")
    rc = main(["reproduce", "--quick", "--quiet", "--out", str(d)])
    one_line_error(capsys, rc, "not a geardyn reproduction: choose an empty or new folder")
    assert tree(d) == {"thesis.txt": b"x"}


# -- item 2: the store proves what it holds -----------------------------------------------------
VARS = ("poincare", "rms", "contact_losses", "motion", "final_state", "error", "done")


def same(a, b):
    for v in VARS:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=v != "error"), v


def chunk_file(store: Path, var: str, i: int) -> Path:
    files = sorted((store / var / "c" / str(i)).rglob("*")) if (store / var / "c" / str(i)).is_dir() else []
    files = [f for f in files if f.is_file()] or [store / var / "c" / str(i)]
    assert files[0].is_file(), files
    return files[0]


@pytest.fixture
def finished(tmp_path):
    store = tmp_path / "s.zarr"
    return store, tiny(store=store, chunk_size=2)


def test_every_chunk_of_a_fresh_store_is_stored_and_checksummed(finished):
    store, _ = finished
    rep = geardyn.verify(store)
    assert rep.ok and rep.done == rep.points == 4 and rep.chunks == 2, str(rep)
    meta = (store / "poincare" / "zarr.json").read_text()
    assert '"crc32c"' in meta and '"zstd"' in meta
    # every variable has both chunk files, even where the values equal the fill value
    for v in ("contact_losses", "back_impacts", "period", "error", "done"):
        chunk_file(store, v, 0), chunk_file(store, v, 1)


@pytest.mark.parametrize("var", ["poincare", "contact_losses", "motion", "final_state", "done"])
def test_a_deleted_chunk_is_named_never_read_and_recomputed_on_resume(finished, var, capsys, caplog):
    store, full = finished
    chunk_file(store, var, 1).unlink()
    rep = geardyn.verify(store)
    assert not rep.ok and rep.damaged_chunks == [1]
    assert any(p.variable == var and p.reason == "chunk missing" for p in rep.problems), str(rep)
    with pytest.raises(geardyn.StoreDamaged, match=f"'{var}' chunk 1 .points 2-3.: chunk missing"):
        open_sweep(store)
    rc = main(["plot", str(store), "--out", str(store.parent / "b.png")])
    one_line_error(capsys, rc, "--resume")
    assert main(["verify", str(store)]) == 1
    assert f"'{var}' chunk 1 (points 2-3): chunk missing" in capsys.readouterr().out
    with caplog.at_level("WARNING", logger="geardyn"):
        resumed = tiny(store=store, chunk_size=2, resume=True)
    assert f"chunk 1 (points 2-3) is damaged ('{var}' chunk missing): recomputing it" in caplog.text
    same(resumed, full)
    assert geardyn.verify(store).ok
    same(open_sweep(store), full)


def test_a_flipped_byte_is_a_checksum_mismatch(finished):
    store, full = finished
    f = chunk_file(store, "poincare", 0)
    data = bytearray(f.read_bytes())
    data[len(data) // 2] ^= 0x01
    f.write_bytes(bytes(data))
    rep = geardyn.verify(store)
    assert [str(p) for p in rep.problems] == ["'poincare' chunk 0 (points 0-1): checksum mismatch"]
    with pytest.raises(geardyn.StoreDamaged, match="checksum mismatch"):
        open_sweep(store)
    same(tiny(store=store, chunk_size=2, resume=True), full)


def test_a_deleted_variable_or_its_metadata_goes_to_the_verify_path(finished, capsys):
    import shutil

    store, full = finished
    shutil.rmtree(store / "motion")
    (store / "rms" / "zarr.json").write_text("{not json")
    rep = geardyn.verify(store)
    reasons = {(p.variable, p.reason.split(" (")[0]) for p in rep.problems}
    assert reasons == {("motion", "variable missing"), ("rms", "metadata unreadable")}, str(rep)
    assert rep.damaged_chunks == [0, 1]
    rc = main(["plot", str(store), "--out", str(store.parent / "b.png")])
    one_line_error(capsys, rc, "damaged or missing chunks")
    same(tiny(store=store, chunk_size=2, resume=True), full)
    assert geardyn.verify(store).ok


def test_follow_store_with_damaged_final_state_continues_from_the_verified_path(tmp_path, caplog):
    s = geardyn.presets.kahraman_singh1991()
    kw = dict(transient_revolutions=20, samples=8, coords=("x",), spectrum=False, follow=True, chunk_size=3)
    vals = np.linspace(0.6, 1.0, 6)
    full = sweep(s, "omega", vals, **kw)
    store = tmp_path / "f.zarr"
    sweep(s, "omega", vals, store=store, **kw)
    # a partial continuation (as after a kill after two chunks) whose chunk 1 end state is damaged
    mark_undone(store, 6)
    chunk_file(store, "final_state", 1).write_bytes(b"garbage")
    with caplog.at_level("WARNING", logger="geardyn"):
        resumed = sweep(s, "omega", vals, store=store, resume=True, **kw)
    assert "chunk 1 (points 3-5) is damaged ('final_state'" in caplog.text
    for v in ("rms", "final_state", "poincare"):
        assert np.array_equal(resumed[v].values, full[v].values, equal_nan=True), v


def test_verify_reports_an_intact_partial_store(finished, capsys):
    store, _ = finished
    mark_undone(store, 2)
    chunk_file(store, "poincare", 1).write_bytes(b"half a chunk from a kill")  # not claimed: not damage
    assert main(["verify", str(store)]) == 0
    out = capsys.readouterr().out
    assert "intact; 2 of 4 points done" in out


def test_verify_counts_in_the_singular_and_plural(tmp_path, capsys):
    one = tmp_path / "one.zarr"
    tiny(store=one, chunk_size=4)
    assert main(["verify", str(one)]) == 0
    out = capsys.readouterr().out
    assert "x 1 chunk of 4 points checked)" in out and "1 chunks" not in out, out
    two = tmp_path / "two.zarr"
    sweep(geardyn.presets.kahraman_singh1991(), "omega", [0.8], store=two, **TINY_KW)
    assert main(["verify", str(two)]) == 0
    out = capsys.readouterr().out
    from geardyn.sweep.verify import DATA_VARS

    assert f"1 of 1 point done ({len(DATA_VARS)} variables x 1 chunk of 1 point checked)" in out, out


def test_ctrl_c_says_resume_in_the_words_of_the_caller(tmp_path, monkeypatch, capsys):
    sw = importlib.import_module("geardyn.sweep.run")

    def interrupted(*a, **k):
        raise KeyboardInterrupt
        yield  # a generator, as run_points is

    monkeypatch.setattr(sw, "run_points", interrupted)
    with pytest.raises(geardyn.errors.Interrupted) as e:
        tiny(store=tmp_path / "p.zarr")
    assert "continue with resume=True" in str(e.value) and "--resume" not in str(e.value)
    assert main(["sweep", *TINY, "--out", str(tmp_path / "c.zarr")]) == 130
    err = capsys.readouterr().err
    assert "continue with --resume" in err and "resume=True" not in err and err.count("\n") == 1, err


def test_a_resume_with_other_settings_names_what_differs(tmp_path, capsys):
    store = tmp_path / "L.zarr"
    assert main(["sweep", *TINY, "--out", str(store)]) == 0
    other = [a if a != "4" else "5" for a in TINY]  # --samples 5
    rc = main(["sweep", *other, "--rtol", "1e-8", "--out", str(store), "--resume"])
    err = one_line_error(capsys, rc, "cannot resume")
    assert "'samples' (--samples) stored 4, requested 5" in err and "'rtol' (--rtol) stored 1e-09, requested 1e-08" in err
    rc = main(["sweep", *TINY, "--set", "zeta=0.07", "--out", str(store), "--resume"])
    err = one_line_error(capsys, rc, "parameter 'zeta' stored 0.05, requested 0.07")
    assert "--overwrite" in err


# -- item 3: one writer per store -------------------------------------------------------------
def test_a_second_writer_is_refused(tmp_path, capsys):
    from geardyn.store_lock import StoreLock

    store = tmp_path / "s.zarr"
    with StoreLock(store):
        rc = main(["sweep", *TINY, "--out", str(store)])
        err = one_line_error(capsys, rc, f"is being written by pid {os.getpid()}")
        assert "refusing a second writer" in err
        with pytest.raises(geardyn.StoreLocked):
            tiny(store=store, resume=False)
    assert not store.exists() and not (tmp_path / "s.zarr.lock").exists()
    tiny(store=store)  # the lock is released after each sweep
    assert not (tmp_path / "s.zarr.lock").exists()


def test_a_stale_lock_is_reported_and_taken_over(tmp_path, caplog, capsys):
    import json
    import socket

    dead = subprocess.Popen(["true"])
    dead.wait()
    store = tmp_path / "s.zarr"
    lock = tmp_path / "s.zarr.lock"
    lock.write_text(json.dumps({"pid": dead.pid, "host": socket.gethostname(), "started": "then"}))
    with caplog.at_level("WARNING", logger="geardyn"):
        tiny(store=store)
    assert f"removing a stale lock of pid {dead.pid}" in caplog.text and not lock.exists()
    # a lock of another host cannot be checked from here: refused, with what to do
    lock.write_text(json.dumps({"pid": 1, "host": "elsewhere", "started": "then"}))
    rc = main(["sweep", *TINY, "--out", str(store), "--resume"])
    one_line_error(capsys, rc, "another host: if no sweep runs there, delete")


# -- item 4: stores appear complete or not at all ----------------------------------------------
KILL_AT_RENAME = """
import os, signal, sys, numpy as np, geardyn
from geardyn.sweep.run import sweep
real = os.rename
def rename(a, b):
    if ".tmp-" in str(a):
        os.kill(os.getpid(), signal.SIGKILL)  # killed with the layout built, just before it is put in place
    return real(a, b)
os.rename = rename
sweep(geardyn.presets.kahraman_singh1991(), "omega", np.linspace(0.8, 0.9, 4), transient_revolutions=5, samples=4,
      coords=("x",), store=sys.argv[1])
"""


def test_a_store_killed_while_being_created_does_not_exist(tmp_path, capsys):
    store = tmp_path / "s.zarr"
    r = subprocess.run([sys.executable, "-c", KILL_AT_RENAME, str(store)], capture_output=True, text=True)
    assert r.returncode == -9, r.stderr
    assert not store.exists() and list(tmp_path.glob(".s.tmp-*.zarr"))  # only the half-built temporary
    rc = main(["sweep", *TINY, "--out", str(store), "--resume"])
    one_line_error(capsys, rc, "does not exist: nothing to resume")
    with pytest.raises(geardyn.ParameterError, match="does not exist"):
        open_sweep(store)
    # a new sweep takes over the stale lock and removes the dead process's temporary
    assert main(["sweep", *TINY, "--out", str(store)]) == 0
    assert "stale lock" in capsys.readouterr().err
    assert not list(tmp_path.glob(".s.tmp-*")) and geardyn.verify(store).ok


def test_kill_mid_sweep_then_resume_reports_the_stale_lock(tmp_path, capsys):
    store = tmp_path / "s.zarr"
    code = KILL_AT_RENAME.replace('if ".tmp-" in str(a)', 'if False').replace(
        "sweep(", "from geardyn.sweep import store as sweep_store\nreal_write = sweep_store.Target.write\n"
        "def write(self, a, res):\n    real_write(self, a, res)\n    if a >= 2: os.kill(os.getpid(), signal.SIGKILL)\n"
        "sweep_store.Target.write = write\nsweep(", 1).replace("store=sys.argv[1])", "store=sys.argv[1], chunk_size=2)")
    r = subprocess.run([sys.executable, "-c", code, str(store)], capture_output=True, text=True)
    assert r.returncode == -9, r.stderr
    assert (tmp_path / "s.zarr.lock").exists()
    assert main(["sweep", *TINY, "--out", str(store), "--resume"]) == 0
    err = capsys.readouterr().err
    assert "removing a stale lock" in err and "Traceback" not in err
    assert geardyn.verify(store).ok and geardyn.verify(store).done == 4


# -- item 5: no output is ever half written --------------------------------------------------
def test_a_write_that_fails_midway_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch, capsys):
    import xarray as xr

    sim = ["simulate", "--preset", "kahraman_singh1991", "--revolutions", "1"]
    out = tmp_path / "run.nc"
    assert main([*sim, "--out", str(out)]) == 0
    before = out.read_bytes()
    real = xr.Dataset.to_netcdf

    def disk_full(self, path, *a, **k):
        real(self, path, *a, **k)
        with open(path, "r+b") as f:
            f.truncate(100)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", disk_full)
    rc = main([*sim, "--set", "zeta=0.07", "--out", str(out), "--overwrite"])
    assert rc == 2 and "No space left" in capsys.readouterr().err
    assert out.read_bytes() == before  # the old result, whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]  # no truncated temporary left behind


def test_an_empty_parameter_file_is_an_error_naming_it(tmp_path, capsys):
    for text in ("", "\n# only a comment\n"):
        f = tmp_path / "empty.toml"
        f.write_text(text)
        with pytest.raises(geardyn.ParameterError, match="empty.toml' holds no parameters"):
            geardyn.load_params(f)
        one_line_error(capsys, main(["simulate", "--params", str(f), "--revolutions", "1"]), "empty.toml")


# -- item 6: failed points keep their reason and are retried ------------------------------------
def fail_points(monkeypatch, which):
    """Points at these omegas come back failed (as a step-size collapse would)."""
    sweep_faults.fail_points(
        monkeypatch, which, lambda d: f"step size collapsed to 1.000e-13 s at t = {d['omega'] * 7:.9e} s (injected)")


def test_failed_points_report_their_reasons_and_are_retried_on_resume(tmp_path, monkeypatch, capsys, caplog):
    store = tmp_path / "s.zarr"
    with monkeypatch.context() as m:
        fail_points(m, [0.8, 0.9])
        rc = main(["sweep", *TINY, "--out", str(store)])
    err = capsys.readouterr().err
    assert rc == 3
    assert "failed points by reason (geardyn sweep ... --resume retries them):" in err
    # two messages differing only in their numbers: one group
    assert "  2 x step size collapsed to 1.000e-13 s at t = 5.600000000e+00 s (injected) (at omega = 0.8; omega = 0.9)" \
        in err, err
    ds = open_sweep(store)
    assert list(ds["error"].values != "") == [True, False, False, True]
    assert list(ds["motion"].values == -1) == [True, False, False, True]
    with caplog.at_level("WARNING", logger="geardyn"):
        rc = main(["sweep", *TINY, "--out", str(store), "--resume"])
    assert rc == 0
    assert "retrying 2 failed point(s) (0, 3)" in caplog.text
    ds = open_sweep(store)
    assert not (ds["error"].values != "").any() and (ds["motion"].values >= 0).all()


# -- sweep arguments checked before any work -----------------------------------------------------
@pytest.mark.parametrize("kw,fragment", [
    (dict(chunk_size=-1), "'chunk_size' = -1"),
    (dict(chunk_size=0), "'chunk_size' = 0"),
    (dict(series_per_mesh=0), "'series_per_mesh' (--series-per-mesh) = 0"),
    (dict(max_order=-1), "'max_order' = -1"),
    (dict(workers=0), "'workers' (--workers) = 0"),
    (dict(workers=100000), "allowed an integer from 1 to"),
])
def test_bad_sweep_arguments_are_refused_up_front(tmp_path, kw, fragment):
    with pytest.raises(geardyn.ParameterError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        tiny(store=tmp_path / "s.zarr", **kw)
    assert not list(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize("rng,fragment", [
    ("0.9:0.8:4", "START must be below STOP"),
    ("0:1e-5:100000000000", "allowed at most 1000000"),
])
def test_bad_ranges_are_refused(tmp_path, capsys, rng, fragment):
    args = [a if a != "0.8:0.9:4" else rng for a in TINY]
    one_line_error(capsys, main(["sweep", *args, "--out", str(tmp_path / "s.zarr")]), fragment)


def test_the_results_memory_is_estimated_before_the_sweep(monkeypatch, tmp_path):
    sw = importlib.import_module("geardyn.sweep.run")
    from geardyn.sweep.spec import make_spec

    p = geardyn.presets.kahraman_singh1991()
    spec = make_spec(p, "omega", [0.8, 0.9], samples=100, coords=("x",), spectrum=False)
    # 100 samples x 1 channel + 3 extremes + 2 states + 12 scalars, in float64, plus the error text
    assert sw.result_bytes(p, spec, 10) == 10 * (8 * (100 + 3 + 2 + 12) + 960 + 1)
    monkeypatch.setattr(sw, "_memory_limit", lambda: 50_000)
    with pytest.raises(geardyn.ParameterError, match=r"need about .* GB \(100 points x .* kB\).*fewer --samples"):
        sweep(p, "omega", np.linspace(0.8, 0.9, 100), samples=100, coords=("x",), spectrum=False,
              store=tmp_path / "s.zarr")
    assert not list(tmp_path.iterdir())


# -- reproduce: verified stores, guarded recomputation, an honest interrupt message ------------------
def test_reproduce_interrupt_message_suggests_only_what_it_has(tmp_path, monkeypatch):
    sw = importlib.import_module("geardyn.sweep.run")
    from geardyn.reproduce.run import run_sweep
    from geardyn.reproduce.studies import by_fig

    def interrupted(*a, **k):
        raise KeyboardInterrupt
        yield  # a generator, as run_points is

    monkeypatch.setattr(sw, "run_points", interrupted)
    with pytest.raises(geardyn.errors.Interrupted) as e:
        run_sweep(by_fig("fig5"), TEST, tmp_path, None, None, True)
    assert "run the same reproduce command again" in str(e.value) and "--resume" not in str(e.value)
    monkeypatch.undo()
    # a store of other settings is recomputed only with overwrite
    import dataclasses

    (tmp_path / "b").mkdir()
    small = dataclasses.replace(TEST, er_values=3, transient=2, samples=4)
    run_sweep(by_fig("fig5"), small, tmp_path / "b", None, None, True)
    other = dataclasses.replace(small, er_values=2)
    with pytest.raises(geardyn.ParameterError, match="with --overwrite"):
        run_sweep(by_fig("fig5"), other, tmp_path / "b", None, None, True)
    assert geardyn.verify(tmp_path / "b" / "fig5.zarr").points == 3  # untouched
    assert run_sweep(by_fig("fig5"), other, tmp_path / "b", None, None, True, overwrite=True).sizes["er"] == 2


# -- item 10: a Dask cluster that goes away ends in one line, finished chunks kept ----------------
CLUSTER = """
import sys
from distributed import LocalCluster
cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp", host="127.0.0.1",
                       dashboard_address=None)
print(cluster.scheduler_address, flush=True)
for line in sys.stdin:
    if line.strip() == "scale0":
        cluster.scale(0)
"""
DASK_SWEEP = ["--preset", "zhou2015", "--param", "er", "--range", "0:5e-5:12", "--transient", "20", "--samples", "8",
              "--workers", "1", "--quiet"]


@pytest.mark.parametrize("event", ["scheduler killed", "workers gone"])
def test_dask_cluster_lost_mid_sweep(tmp_path, monkeypatch, capsys, event):
    pytest.importorskip("distributed")
    import signal

    cluster = subprocess.Popen([sys.executable, "-c", CLUSTER], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                               text=True, start_new_session=True)
    try:
        address = cluster.stdout.readline().strip()
        assert address.startswith("tcp://127.0.0.1:"), address
        store_mod = importlib.import_module("geardyn.sweep.store")
        real = store_mod.Target.write

        def write_then_lose_the_cluster(self, a, res):
            real(self, a, res)
            if a == 0 and event == "scheduler killed":
                os.killpg(cluster.pid, signal.SIGKILL)
            elif a == 0:
                cluster.stdin.write("scale0\n")
                cluster.stdin.flush()

        monkeypatch.setattr(store_mod.Target, "write", write_then_lose_the_cluster)
        store = tmp_path / "d.zarr"
        rc = main(["sweep", *DASK_SWEEP, "--dask", address, "--dask-timeout", "2", "--out", str(store)])
        err = capsys.readouterr().err
        assert rc == 2, err
        assert err.count("\n") == 1 and "Traceback" not in err, err
        expect = "lost the Dask scheduler" if event == "scheduler killed" else "has had no worker for 2 s (--dask-timeout)"
        assert expect in err and "finished points are kept in" in err and "--resume" in err, err
        rep = geardyn.verify(store)
        assert rep.ok and 2 <= rep.done < 12, str(rep)  # at least the first chunk (one point per thread: 2)
    finally:
        if cluster.poll() is None:
            os.killpg(cluster.pid, signal.SIGKILL)
        cluster.wait()


@pytest.mark.parametrize("address,fragment", [
    ("bogus", "invalid argument 'dask' (--dask) = 'bogus': allowed"),
    ("local:0", "invalid argument 'dask' (--dask) = 'local:0'"),
    ("tcp://127.0.0.1:1", "cannot reach the Dask scheduler at tcp://127.0.0.1:1 (--dask)"),
])
def test_a_bad_dask_address_is_refused_before_the_store_exists(tmp_path, capsys, address, fragment):
    pytest.importorskip("distributed")
    store = tmp_path / "x.zarr"
    rc = main(["sweep", *TINY, "--dask", address, "--dask-timeout", "1", "--out", str(store)])
    one_line_error(capsys, rc, fragment)
    assert os.listdir(tmp_path) == []
    # a partial store to resume is left exactly as it was
    tiny(store=store, chunk_size=2)
    mark_undone(store, 2)
    before = tree(store)
    rc = main(["sweep", *TINY, "--dask", address, "--dask-timeout", "1", "--out", str(store), "--resume"])
    one_line_error(capsys, rc, fragment)
    assert tree(store) == before


def test_reproduce_verifies_its_stores_and_recomputes_damage(tmp_path, caplog):
    import dataclasses

    from geardyn.reproduce.run import run_sweep
    from geardyn.reproduce.studies import by_fig

    small = dataclasses.replace(TEST, er_values=3, transient=2, samples=4)
    full = run_sweep(by_fig("fig5"), small, tmp_path, None, None, True)
    store = tmp_path / "fig5.zarr"
    chunk_file(store, "poincare", 0).write_bytes(b"bit rot")
    assert not geardyn.verify(store).ok
    with caplog.at_level("WARNING", logger="geardyn"):
        again = run_sweep(by_fig("fig5"), small, tmp_path, None, None, True)
    assert "chunk 0 (points 0-" in caplog.text and "'poincare' checksum mismatch): recomputing it" in caplog.text
    assert geardyn.verify(store).ok
    assert np.array_equal(again["poincare"].values, full["poincare"].values, equal_nan=True)


HOLD_LOCK = """
import sys, time, numpy as np, geardyn
from geardyn.sweep import store as st
real = st.Target.write
def write(self, a, res):
    real(self, a, res)
    print("wrote", a, flush=True)
    time.sleep(60)  # sweep A, still running with one chunk written
st.Target.write = write
from geardyn.sweep.run import sweep
sweep(geardyn.presets.kahraman_singh1991(), "omega", np.linspace(0.8, 0.9, 4), transient_revolutions=5, samples=4,
      coords=("x",), store=sys.argv[1], chunk_size=2)
"""


def test_sweep_b_on_the_store_of_a_running_sweep_a_is_refused(tmp_path, capsys):
    store = tmp_path / "m.zarr"
    a = subprocess.Popen([sys.executable, "-c", HOLD_LOCK, str(store)], stdout=subprocess.PIPE, text=True)
    try:
        # the first chunk written (0 or 2: the points run on threads and a chunk is written when complete)
        assert a.stdout.readline() in ("wrote 0\n", "wrote 2\n")
        other = [x if x != "0.8:0.9:4" else "0.5:0.6:3" for x in TINY]
        for extra in ([], ["--resume"], ["--overwrite"]):
            rc = main(["sweep", *other, "--out", str(store), *extra])
            one_line_error(capsys, rc, f"is being written by pid {a.pid}")
    finally:
        a.kill()
        a.wait()
    rep = geardyn.verify(store)
    assert rep.ok and rep.done == 2 and rep.points == 4  # A's store, A's points only
    assert main(["verify", str(tmp_path / "nothing.zarr")]) == 2


def test_dask_timeout_is_checked(capsys, tmp_path):
    one_line_error(capsys, main(["sweep", *TINY, "--out", str(tmp_path / "s.zarr"), "--dask-timeout", "5"]),
                   "--dask-timeout applies to --dask runs only")
    with pytest.raises(geardyn.ParameterError, match="'dask_timeout'"):
        tiny(dask="local:1", dask_timeout=0, store=tmp_path / "s.zarr")
    assert not list(tmp_path.iterdir())
