"""What a sweep's outputs say: the NetCDF export opens again, the response curve's axis is in
the unit its label names, each bearing has its own name, and the store and the plot's
options are refused before any work."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import geardyn
from geardyn.analysis import response
from geardyn.cli import main
from geardyn.plot.response import response_axes
from geardyn.sweep.store import open_sweep

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SEED = ["sweep", "--preset", "zhou2015", "--param", "er", "--range", "1e-5,3e-5", "--transient", "4", "--samples", "8"]


def test_the_netcdf_of_a_system_without_stages_opens_and_holds_the_stored_measures(tmp_path, capsys):
    out, nc = tmp_path / "s.zarr", tmp_path / "s.nc"
    assert main([*SEED, "--out", str(out), "--netcdf", str(nc), "--quiet"]) == 0
    store = open_sweep(out)
    assert store.sizes["stage"] == 0  # the seed has no planetary stage: load_sharing has no entry
    with xr.open_dataset(nc) as back:  # (NetCDF-3 read a length-0 dimension as its unlimited one: unreadable)
        assert "load_sharing" not in back and "load_sharing" in back.attrs["netcdf_omitted"]
        assert np.array_equal(back["dynamic_factor"].values, store["dynamic_factor"].values)
        assert np.array_equal(back["poincare"].values, store["poincare"].values)


def test_the_response_curve_draws_the_swept_error_in_the_unit_of_its_label(tmp_path):
    ds = geardyn.sweep(geardyn.presets.zhou2015(), "er", [1e-5, 3e-5], transient_revolutions=4, samples=8,
                       progress=False)
    fig = response_axes([ds], "dynamic_factor")
    ax = fig.axes[0]
    assert ax.get_xlabel() == "e_r (um)"
    assert np.allclose(ax.lines[0].get_xdata(), [10.0, 30.0])  # um, as labelled (it drew metres before)


def test_each_bearing_of_a_body_on_several_has_its_own_name():
    lay = response.layout(geardyn.load_system(str(EXAMPLES / "nrel_5mw_gearbox.toml")))
    names = [b.name for b in lay.bearings]
    assert len(set(names)) == len(names)
    assert names[:6] == ["wheel3_0", "wheel3_1", "wheel3_2", "pinion3_0", "pinion3_1", "pinion3_2"]
    assert [b.key for b in lay.bearings[:3]] == ["bearing[0]", "bearing[1]", "bearing[2]"]
    # a body on one bearing keeps the body's name (the two-stage gearbox)
    two = response.layout(geardyn.load_system(str(EXAMPLES / "gearbox_two_stage.toml")))
    assert [b.name for b in two.bearings] == ["pinion1", "wheel1"]


def test_a_store_is_refused_before_the_plan_and_a_complete_one_is_not_recomputed(tmp_path, capsys):
    out = tmp_path / "s.zarr"
    assert main([*SEED, "--out", str(out)]) == 0
    capsys.readouterr()
    # an existing store without --resume: one line, before the plan's pilot runs (no plan printed)
    assert main([*SEED, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "section:" not in err and "estimated cost" not in err and "Traceback" not in err
    assert err.count("\n") == 1 and "already holds" in err and "it is complete" in err
    # a resume with other settings: the same, before any work
    assert main([*SEED, "--out", str(out), "--resume", "--no-measures"]) == 2
    err = capsys.readouterr().err
    assert "estimated cost" not in err and "made with the response measures" in err
    # a complete store resumed: said so, nothing estimated or computed
    assert main([*SEED, "--out", str(out), "--resume"]) == 0
    done = capsys.readouterr()
    assert "complete (2 points), nothing to compute" in done.err and "estimated cost" not in done.err
    assert f"{out} was complete (2 points): nothing computed" in done.out and "wrote" not in done.out
    # resumed with other settings and --overwrite: replaced, and said so with what differed
    assert main([*SEED, "--out", str(out), "--resume", "--overwrite", "--no-measures", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "replacing it (overwrite): it was made with other settings: the store was made with the response" in err
    assert "dynamic_factor" not in open_sweep(out)


def test_the_plot_refuses_options_its_kind_does_not_use(tmp_path, capsys):
    out = tmp_path / "s.zarr"
    assert main([*SEED, "--out", str(out), "--quiet"]) == 0
    capsys.readouterr()
    for args, what in ((["--kind", "bifurcation", "--select", "mesh_0"], "--select mesh_0 picks the elements"),
                       (["--kind", "waterfall", "--measure", "dte_rms"], "--measure dte_rms is a response measure")):
        assert main(["plot", str(out), *args, "--out", str(tmp_path / "x.png")]) == 2
        err = capsys.readouterr().err
        assert what in err and "Traceback" not in err
        assert not (tmp_path / "x.png").exists()
    # a response measure alone still draws its response curve
    assert main(["plot", str(out), "--measure", "dte_rms", "--out", str(tmp_path / "r.png")]) == 0
