"""Never lose a result: outputs never replace what is not theirs, stores prove what
they hold, one writer at a time, failures kept with their reasons.

Every sweep here is tiny (the 1-DOF Kahraman-Singh oscillator, a few revolutions)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.atomic import OutputExists
from geardyn.cli import main
from geardyn.reproduce import TEST
from geardyn.sweep import sweep
from geardyn.sweep_store import open_sweep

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
    one_line_error(capsys, rc, "other parameters or sweep settings")
    assert main(["sweep", *other, "--out", str(store), "--overwrite"]) == 0
    assert open_sweep(store).sizes["omega"] == 3


def test_partial_store_says_how_to_resume(tmp_path, capsys):
    store = tmp_path / "s.zarr"
    tiny(store=store, chunk_size=2)
    import zarr

    done = zarr.open_array(str(store / "done"), mode="r+")
    done[2:] = False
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
