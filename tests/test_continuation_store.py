"""Continuation stores are protected as sweep stores are (issue 25): checksums and
digests bound to each chunk's index and store, a completion record, verification
(`geardyn verify`), resume after a kill or Ctrl-C, and refusal of damaged,
partial or foreign stores.

The branch is the softening single-DOF pair of tests/test_continue_cli.py
(omega 0.5 -> 0.8, two folds and a grazing, 52 points, about 2 s)."""

from __future__ import annotations

import importlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import geardyn
from geardyn.atomic import OutputExists
from geardyn.cli import main
from geardyn.analysis.periodic import open_continuation, save_continuation
from geardyn.store_verify import StoreDamaged

PAIR = ["--preset", "kahraman_singh1991", "--set", "k_cos=[]", "--set", "ft=[0.1]"]
CONTINUE = ["continue", *PAIR, "--param", "omega", "--range", "0.5:0.8", "--quiet"]
store_mod = importlib.import_module("geardyn.analysis.periodic.store")


def pair():
    return geardyn.presets.kahraman_singh1991().replace(k_cos=(), ft=(0.1,))


@pytest.fixture(scope="module")
def reference():
    """The branch computed in memory, without a store."""
    return geardyn.continuation(pair(), "omega", 0.5, 0.8)


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    out = tmp_path_factory.mktemp("frc") / "frc.zarr"
    assert main([*CONTINUE, "--out", str(out)]) == 0
    return out


@pytest.fixture
def store(finished, tmp_path):
    out = tmp_path / "frc.zarr"
    shutil.copytree(finished, out)
    return out


def chunk(store: Path, var: str, i: int = 0) -> Path:
    d = store / var / "c" / str(i)
    files = sorted(f for f in d.rglob("*") if f.is_file()) if d.is_dir() else [d]
    assert files[0].is_file(), files
    return files[0]


def one_line_error(capsys, rc, fragment, code=2):
    err = capsys.readouterr().err
    assert rc == code, err
    assert fragment in err, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


def same_branch(a, b):
    """Every variable and coordinate of two branches equal, bit for bit."""
    xr.testing.assert_identical(a.drop_encoding(), b.drop_encoding())


def test_the_stored_branch_is_the_computed_branch_and_verifies(finished, reference, capsys):
    same_branch(open_continuation(finished), reference)
    assert main(["verify", str(finished)]) == 0
    out = capsys.readouterr().out
    n = reference.sizes["point"]  # 52 with the Broyden corrector, 50 with Newton's
    assert f"continuation store '{finished}': intact; complete, {n} points" in out, out
    rep = geardyn.verify(finished)
    assert rep.ok and rep.complete and rep.points == n and 48 < n <= 64  # one chunk (CHUNK = 64)
    meta = (finished / "delta_pp" / "zarr.json").read_text()
    assert '"crc32c"' in meta and '"zstd"' in meta


@pytest.mark.parametrize("var", ["stable", "delta_pp", "bifurcation_param", "param"])
def test_a_deleted_chunk_is_named_and_never_read(store, var, capsys):
    chunk(store, var).unlink()
    rep = geardyn.verify(store)
    assert [(p.variable, p.reason) for p in rep.problems] == [(var, "chunk missing")], str(rep)
    assert main(["verify", str(store)]) == 1
    assert f"'{var}' chunk 0" in capsys.readouterr().out
    with pytest.raises(StoreDamaged, match=f"'{var}' chunk 0 .*chunk missing"):
        open_continuation(store)
    # `plot` draws nothing from it (before: a deleted `stable` chunk drew every orbit unstable)
    fig = store.parent / "frc.png"
    one_line_error(capsys, main(["plot", str(store), "--out", str(fig)]), "--resume")
    assert not fig.exists()


def test_a_flipped_byte_is_a_checksum_mismatch(store, capsys):
    f = chunk(store, "delta_pp")
    data = bytearray(f.read_bytes())
    data[len(data) // 2] ^= 0x01
    f.write_bytes(bytes(data))
    rep = geardyn.verify(store)
    assert [str(p) for p in rep.problems] == [f"'delta_pp' chunk 0 (points 0-{rep.points - 1}): checksum mismatch"], \
        str(rep)
    with pytest.raises(StoreDamaged, match="checksum mismatch"):
        open_continuation(store)


def test_chunks_moved_between_indices_or_copied_from_another_store_fail_verification(reference, tmp_path,
                                                                                   monkeypatch):
    monkeypatch.setattr(store_mod, "CHUNK", 16)  # 52 points: chunks 0-3
    a = save_continuation(reference, tmp_path / "a.zarr")
    b = save_continuation(reference, tmp_path / "b.zarr")  # the same branch, the same shape
    assert geardyn.verify(a).ok and geardyn.verify(b).ok
    # chunks 0 and 1 of delta_pp swapped: each decodes and passes its CRC32C
    c0, c1 = chunk(a, "delta_pp", 0), chunk(a, "delta_pp", 1)
    d0, d1 = c0.read_bytes(), c1.read_bytes()
    c0.write_bytes(d1)
    c1.write_bytes(d0)
    rep = geardyn.verify(a)
    assert {(p.variable, p.chunk) for p in rep.problems} == {("delta_pp", 0), ("delta_pp", 1)}, str(rep)
    assert all("does not belong here" in p.reason for p in rep.problems)
    # a chunk copied from another store of the same shape (its own index, other values): it decodes too
    c = save_continuation(reference.assign(stable=~reference["stable"]), tmp_path / "c.zarr")
    shutil.copyfile(chunk(c, "stable", 2), chunk(b, "stable", 2))
    rep = geardyn.verify(b)
    assert [(p.variable, p.chunk, p.start, p.stop) for p in rep.problems] == [("stable", 2, 32, 48)], str(rep)
    assert "does not belong here" in rep.problems[0].reason


def test_an_existing_store_is_refused_without_resume_or_overwrite(finished, capsys):
    one_line_error(capsys, main([*CONTINUE, "--out", str(finished)]), "it is complete")
    one_line_error(capsys, main([*CONTINUE, "--out", str(finished.parent / "none.zarr"), "--resume"]),
                   "nothing to resume")


def test_a_resume_of_a_finished_store_computes_nothing(finished, reference, monkeypatch):
    cont = importlib.import_module("geardyn.analysis.periodic.continuation")
    monkeypatch.setattr(cont, "periodic_orbit", None)  # would fail if called
    back = geardyn.continuation(pair(), "omega", 0.5, 0.8, store=finished, resume=True)
    same_branch(back, reference)


def interrupt_at(monkeypatch, index):
    """Ctrl-C when point `index` has been computed."""
    def progress(i, value, stable):
        if i == index:
            raise KeyboardInterrupt
    return progress


def test_ctrl_c_keeps_the_points_and_a_resume_gives_the_uninterrupted_branch(reference, tmp_path, monkeypatch,
                                                                             caplog):
    out = tmp_path / "frc.zarr"
    monkeypatch.setattr(store_mod, "CHECKPOINT_S", 1e9)  # only the first point and the interrupt write the journal
    with pytest.raises(geardyn.errors.Interrupted, match="after 21 points; they are kept in .*resume=True"):
        geardyn.continuation(pair(), "omega", 0.5, 0.8, store=out, progress=interrupt_at(monkeypatch, 20))
    rep = geardyn.verify(out)
    assert rep.ok and not rep.complete and rep.points == 21, str(rep)
    assert "partial, 21 points kept (continue it with --resume)" in rep.summary()
    with pytest.raises(geardyn.ParameterError, match="is partial .*--resume"):
        open_continuation(out)
    with pytest.raises(OutputExists, match="continue it with --resume"):
        geardyn.continuation(pair(), "omega", 0.5, 0.8, store=out)
    with caplog.at_level("WARNING", logger="geardyn"):
        back = geardyn.continuation(pair(), "omega", 0.5, 0.8, store=out, resume=True)
    assert "resuming after its 21 stored points" in caplog.text
    same_branch(back, reference)
    same_branch(open_continuation(out), reference)
    assert geardyn.verify(out).complete


def test_a_resume_with_other_settings_names_what_differs(tmp_path, monkeypatch, capsys):
    out = tmp_path / "frc.zarr"
    with pytest.raises(geardyn.errors.Interrupted):
        geardyn.continuation(pair(), "omega", 0.5, 0.8, store=out, progress=interrupt_at(monkeypatch, 3))
    rc = main([*CONTINUE[:-3], "--range", "0.5:0.9", "--quiet", "--out", str(out), "--resume"])
    one_line_error(capsys, rc, "other settings: 'stop' (--range) stored 0.8, requested 0.9")


KILLED = """
import os, signal, sys, importlib
store_mod = importlib.import_module("geardyn.analysis.periodic.store")
store_mod.CHECKPOINT_S = 0.0  # the journal after every point
cont = importlib.import_module("geardyn.analysis.periodic.continuation")
real = store_mod.BranchStore.checkpoint
def checkpoint(self, c, points, ds, force=False):
    real(self, c, points, ds, force)
    if len(points) == 30:
        os.kill(os.getpid(), signal.SIGKILL)  # kill -9 mid-run, after the journal of 30 points
store_mod.BranchStore.checkpoint = checkpoint
from geardyn.atomic import OutputExists
from geardyn.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_kill_9_mid_run_then_resume(reference, tmp_path, capsys, caplog):
    out = tmp_path / "frc.zarr"
    run = subprocess.run([sys.executable, "-c", KILLED, *CONTINUE, "--out", str(out)], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == -9, run.stderr
    assert (tmp_path / "frc.zarr.lock").exists()  # left by the killed process
    assert main(["verify", str(out)]) == 0
    assert "partial, 30 points kept" in capsys.readouterr().out
    # a rerun without --resume is refused with what to do (before: AttributeError ... 'done'), after
    # taking over the lock the killed run left
    with caplog.at_level("WARNING", logger="geardyn"):
        assert main([*CONTINUE, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "continue it with --resume" in err.splitlines()[-1] and "Traceback" not in err, err
    assert "removing a stale lock of pid" in caplog.text
    caplog.clear()
    with caplog.at_level("WARNING", logger="geardyn"):
        assert main([*CONTINUE, "--out", str(out), "--resume"]) == 0
    assert "resuming after its 30 stored points" in caplog.text
    same_branch(open_continuation(out), reference)
    assert not (tmp_path / "frc.zarr.lock").exists()
    assert not [p.name for p in tmp_path.iterdir() if ".tmp-" in p.name]


def test_a_damaged_journal_resumes_from_its_verified_points(reference, tmp_path, monkeypatch, caplog):
    monkeypatch.setattr(store_mod, "CHUNK", 16)
    out = tmp_path / "frc.zarr"
    with pytest.raises(geardyn.errors.Interrupted):
        geardyn.continuation(pair(), "omega", 0.5, 0.8, store=out, progress=interrupt_at(monkeypatch, 40))
    chunk(out, "journal_z", 1).write_bytes(b"garbage")  # points 16-31
    with caplog.at_level("WARNING", logger="geardyn"):
        back = geardyn.continuation(pair(), "omega", 0.5, 0.8, store=out, resume=True)
    assert "'journal_z' chunk 1 (points 16-31)" in caplog.text and "resuming from its 16 verified points" in caplog.text
    # the same branch from point 16 on, up to the step size it goes on with (the stored one is not trusted)
    assert back.sizes["point"] > 40
    np.testing.assert_array_equal(back["param"].values[:16], reference["param"].values[:16])
    kinds = sorted(back["bifurcation_kind"].values)
    assert kinds == sorted(reference["bifurcation_kind"].values) == ["fold", "fold", "grazing"]
    # the folds where the uninterrupted branch has them (located to 1e-6 of the range; measured 0 and 2e-9)
    np.testing.assert_allclose(np.sort(back["bifurcation_param"].values),
                               np.sort(reference["bifurcation_param"].values), atol=3e-7)
    assert geardyn.verify(out).ok


def test_a_store_of_format_1_still_opens(reference, tmp_path, capsys):
    old = tmp_path / "old.zarr"
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reference.to_zarr(old, consolidated=False)  # as geardyn wrote continuation stores before checksums
    same_branch(open_continuation(old), reference)
    assert main(["verify", str(old)]) == 1
    assert "cannot be verified" in capsys.readouterr().out


def test_a_second_writer_is_refused(tmp_path, monkeypatch):
    from geardyn.store_lock import StoreLock, StoreLocked

    out = tmp_path / "frc.zarr"
    with StoreLock(out):
        with pytest.raises(StoreLocked, match="continuation store .* is being written by pid"):
            geardyn.continuation(pair(), "omega", 0.5, 0.8, store=out)
    assert not out.exists()


def test_resume_and_overwrite_need_a_store():
    with pytest.raises(geardyn.ParameterError, match="'resume' = True: it applies to a continuation with a store"):
        geardyn.continuation(pair(), "omega", 0.5, 0.8, resume=True)
