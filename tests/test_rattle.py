"""The gear rattle model (docs/model.md, "Gear rattle"), added in one Rust file plus
one parameter record: the preset goes through simulate, analyze, sweep, the figures
and the CLI with nothing else in Python knowing the model (docs/architecture.md)."""

import matplotlib.pyplot as plt
import numpy as np
import pytest
import xarray as xr

import geardyn
from geardyn import presets
from geardyn.cli import main
from geardyn.model import facts
from geardyn.plot.analysis import four_panel
from geardyn.plot.sweep import bifurcation
from geardyn.plot.trajectory import save_trajectory_figures
from geardyn.sweep.store import open_sweep

#: The onset of rattle of the preset: phi_a = c_d Omega / (J (n Omega)^2) = 15 mrad.
ONSET = 1e-3 * (800 * np.pi / 30) / (2e-4 * (2 * 800 * np.pi / 30) ** 2)


def labelled_axes(fig):
    """(axis label) of every drawn axis; each must name a unit in parentheses."""
    labels = [lab for ax in fig.axes for lab in (ax.get_xlabel(), ax.get_ylabel()) if lab]
    assert labels and all(lab.endswith(")") and "(" in lab for lab in labels), labels
    return labels


def test_the_facts_come_from_the_model():
    p = presets.idle_rattle()
    f = facts(p)
    assert (f.name, f.time_unit, f.default_coordinate, f.drive_angle) == ("rattle", "s", "delta", None)
    assert f.rotation_frequency == pytest.approx(800 / 60, rel=1e-15)
    assert f.poincare_period == pytest.approx(2 * np.pi / (2 * 800 * np.pi / 30), rel=1e-15)
    assert dict(f.states) == {"th": "rad", "dth": "rad/s"}
    assert f.unit("delta") == "m" and f.unit("mesh_force") == "N"
    assert 0.0149 < ONSET < 0.0151


def test_bad_values_are_named():
    with pytest.raises(geardyn.ParameterError, match="'n'"):
        presets.idle_rattle().replace(n=0)
    with pytest.raises(geardyn.ParameterError, match="'J'"):
        presets.idle_rattle().replace(J=-1.0)
    with pytest.raises(geardyn.ParameterError, match="did you mean 'c_d'"):
        presets.idle_rattle().replace(cd=1.0)
    # the core checks the dict it is given, naming the field
    with pytest.raises(geardyn.ParameterError, match="parameter 'phi_a' is missing"):
        geardyn._core.Model("rattle", {k: v for k, v in presets.idle_rattle().core_dict().items() if k != "phi_a"})


def test_simulate_and_analyze_with_figures(tmp_path):
    p = presets.idle_rattle()
    tr = geardyn.simulate(p, revolutions=2, transient_revolutions=2)
    assert tr.stats["impacts"] > 0 and tr.stats["contact_losses"] > 0  # above the onset: it rattles
    d = tr["delta"]
    assert d.max() > p.b and d.min() < p.b  # leaves the drive-side contact
    # mesh force only in contact
    assert np.all(tr.mesh_force[np.abs(d) <= p.b] == 0.0)
    paths = save_trajectory_figures(tr, tmp_path / "traj", facts(p).default_coordinate)
    assert len(paths) == 2 and all(path.stat().st_size > 1000 for path in paths)
    an = geardyn.analyze(p, transient_revolutions=5, samples=20, lyapunov_periods=10, both_methods=False)
    assert an.coord == "delta" and an.steady.stats["impacts"] > 0
    fig = four_panel(an)
    labels = labelled_axes(fig)
    assert "delta (um)" in labels and "t (s)" in labels and "frequency (Hz)" in labels
    plt.close(fig)


def test_sweep_over_phi_a_shows_the_onset_of_impacts():
    p = presets.idle_rattle()
    # the quasi-static onset (driver deceleration = drag deceleration) within 10 %
    values = [0.5 * ONSET, 0.9 * ONSET, 1.1 * ONSET]
    ds = geardyn.sweep(p, "phi_a", values, transient_revolutions=5, samples=10, workers=1)
    impacts = ds["impacts"].values
    # in contact below the onset, rattling above it (measured 0, 0, 130 impacts in 10 periods)
    assert impacts[0] == 0 and impacts[1] == 0 and impacts[2] >= 10, impacts
    assert (ds["contact_losses"].values[:2] == 0).all()
    ax = bifurcation(ds)
    assert labelled_axes(ax.figure) == ["phi_a (rad)", "Poincare points of delta (um)"]
    plt.close(ax.figure)


def test_cli_runs_the_preset(tmp_path):
    common = ["--preset", "idle_rattle"]
    assert main(["simulate", *common, "--revolutions", "1", "--out", str(tmp_path / "r.nc"), "--plot", str(tmp_path / "fig")]) == 0
    ds = xr.open_dataset(tmp_path / "r.nc")
    assert "delta" in ds and "mesh_force" in ds
    assert (tmp_path / "fig" / "phase_portrait.png").stat().st_size > 1000
    assert main(["analyze", *common, "--transient", "2", "--samples", "10", "--lyapunov-periods", "10",
                 "--out", str(tmp_path / "an")]) == 0
    assert (tmp_path / "an" / "four_panel.png").stat().st_size > 1000
    store = tmp_path / "s.zarr"
    assert main(["sweep", *common, "--param", "phi_a", "--range", f"{0.2 * ONSET},{2 * ONSET}", "--transient", "2",
                 "--samples", "5", "--workers", "1", "--quiet", "--out", str(store)]) == 0
    ds = open_sweep(store)
    assert list(ds["coord"].values) == ["delta"]  # the model's default coordinate
    assert ds["impacts"].values[0] == 0 and ds["impacts"].values[1] > 0
    assert main(["plot", str(store), "--out", str(tmp_path / "bif.png")]) == 0
    assert (tmp_path / "bif.png").stat().st_size > 1000


def test_no_module_branches_on_the_rattle_name(monkeypatch):
    """Nothing in Python but its parameter record and its preset knows the model:
    the check of tests/test_model_object.py, with "rattle" among the model names."""
    import test_model_object

    monkeypatch.setitem(test_model_object.PRESETS, "rattle", presets.idle_rattle)
    test_model_object.test_no_module_branches_on_a_model_name()
