"""Datasets that follow xarray conventions: every data variable and coordinate of a
sweep (in memory, reopened from its store, read raw with xarray), of a gear-train
sweep over a key path, of a continuation branch and of an analysis carries `units`
and `long_name`; swept key paths become identifier dimensions (the key kept in the
attribute `key`); a continuation branch is read at a parameter value through its
folds (`orbits_at`); `rms` says that the mean is removed; `ds.rms.plot()` labels itself."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import xarray as xr  # noqa: E402

import geardyn  # noqa: E402
from geardyn.analysis.drift import DriftWarning  # noqa: E402
from geardyn.errors import ParameterError  # noqa: E402
from geardyn.export import sweep_summary_csv  # noqa: E402
from geardyn.model import facts  # noqa: E402
from geardyn.analysis.periodic import open_continuation, orbits_at, save_continuation  # noqa: E402
from geardyn.plot.sweep import plot_sweep  # noqa: E402
from geardyn.sweep.codes import MOTION_CODES  # noqa: E402
from geardyn.sweep.spec import dim_name, make_spec, swept_dims  # noqa: E402

EXAMPLES = Path(__file__).parents[1] / "examples"


def _unlabelled(ds) -> list[str]:
    """The variables and coordinates of `ds` without a non-empty `units` or `long_name`."""
    return [n for n, v in ds.variables.items()
            if not (str(v.attrs.get("units", "")).strip() and str(v.attrs.get("long_name", "")).strip())]


def _motion_codes() -> dict[int, str]:
    return {-1: "failed", **{c: n for n, c in MOTION_CODES.items()}}


@pytest.fixture(scope="module")
def seed(tmp_path_factory):
    """A small sweep of the seed preset in e_r with its store, and the store reopened."""
    store = tmp_path_factory.mktemp("attrs") / "er.zarr"
    p = geardyn.presets.zhou2015()
    ds = geardyn.sweep(p, "er", [1e-5, 2e-5, 3e-5], transient_revolutions=5, samples=8, coords=("y1",), workers=2,
                       progress=False, store=store)
    return p, ds, geardyn.open_sweep(store), store


def test_every_variable_and_coordinate_of_a_sweep_is_labelled(seed):
    p, ds, back, store = seed
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # zarr's format notes
        raw = xr.open_zarr(store, consolidated=False)
    for d in (ds, back, raw):
        assert _unlabelled(d) == []
    f = facts(p)
    for d in (ds, back):
        assert d["rms"].attrs["units"] == f.unit("y1") == "m"
        assert d["rms"].attrs["long_name"] == "RMS of y1 about its mean"
        assert d["er"].attrs["units"] == p.field_info("er")["unit"] == "m" and d["er"].attrs["key"] == "er"
        assert d["lyapunov"].attrs["units"] == "1/s" and d["lyapunov"].attrs["long_name"] == "largest Lyapunov exponent"
        assert d["final_time"].attrs["units"] == f.time_unit == "s"
        assert d["frequency"].attrs["units"] == "Hz" and d["K"].attrs["units"] == "1"
        # per-state units of a variable over states of several units, each from the model facts
        listed = {n: u for u, names in _groups(d["final_state"].attrs["units"]) for n in names}
        assert listed == dict(f.states)


def _groups(text: str):
    """The ("unit", [names]) groups of a joint units attribute "m (y1, y2); rad (th1)"."""
    for part in text.split("; "):
        unit, names = part[:-1].split(" (", 1)
        yield unit, names.split(", ")


def test_the_motion_code_carries_its_cf_flags_from_the_motion_codes(seed):
    _, ds, back, _ = seed
    codes = _motion_codes()
    for d in (ds, back):
        a = d["motion"].attrs
        assert a["long_name"] == "motion class code"
        assert list(a["flag_values"]) == sorted(codes) and np.asarray(a["flag_values"]).dtype == d["motion"].dtype
        meanings = a["flag_meanings"].split()
        assert meanings == [codes[c].replace(" ", "_") for c in sorted(codes)]
    assert json.loads(ds.attrs["motion_codes"]) == {str(k): v for k, v in codes.items()}


def test_rms_plot_labels_its_axes_with_the_units(seed):
    p, ds, _, _ = seed
    plt.close("all")
    ds.rms.plot()
    ax = plt.gca()
    assert ax.get_xlabel() == "er [m]"
    assert ax.get_ylabel() == "RMS of y1 about its mean [m]"
    plt.close("all")
    ds.lyapunov_stderr.plot.line(x="er")  # any other variable: its own quantity and unit
    # xarray wraps a long label over lines
    assert plt.gca().get_ylabel().replace("\n", " ") == "standard error of the largest Lyapunov exponent [1/s]"
    plt.close("all")


def test_a_gear_train_key_path_is_an_identifier_dimension(tmp_path):
    s = geardyn.load_system(EXAMPLES / "planetary_stage.toml")
    key = "planetary.0.sun_planet.er"
    store = tmp_path / "stage.zarr"
    ds = geardyn.sweep(s, key, [1e-5, 2e-5], transient_revolutions=1, samples=4, workers=2, progress=False,
                       store=store)
    back = geardyn.open_sweep(store)  # a train without [[body]] reads back as a train
    dim = "planetary_0_sun_planet_er"
    for d in (ds, back):
        assert all(str(n).isidentifier() for n in d.dims), list(d.dims)
        assert dim in d.dims and key not in d.variables
        assert d[dim].attrs["key"] == key and d[dim].attrs["units"] == s.field_info(key)["unit"] == "m"
        assert _unlabelled(d) == []
        assert swept_dims(d) == [dim]
        np.testing.assert_array_equal(d[dim].values, [1e-5, 2e-5])
    # the readers of the dimension: figures and the CSV summary
    for kind in ("bifurcation", "waterfall"):
        out = plot_sweep(back, kind, tmp_path / f"{kind}.png")
        assert out.exists()
    csv = sweep_summary_csv(back, tmp_path / "summary.csv")
    rows = [r for r in csv.read_text().splitlines() if not r.startswith("#")]
    assert rows[0].startswith(f"{key} (m),") and len(rows) == 3
    assert [float(r.split(",")[0]) for r in rows[1:]] == [1e-5, 2e-5]


def test_a_swept_train_speed_is_checked_against_each_points_own_speed(tmp_path):
    # `speed.rpm` becomes the dimension `speed_rpm`: the drift check still finds it (a point at 700 r/min
    # against the file's 800 r/min would be a false 12 % drift warning)
    s = geardyn.load_system(EXAMPLES / "zhou2015.toml")
    assert s.value("speed.rpm") == 800.0
    with warnings.catch_warnings():
        warnings.simplefilter("error", DriftWarning)
        ds = geardyn.sweep(s, ("mesh.0.er", "speed.rpm"), ([1e-5, 2e-5], [700.0, 900.0]), transient_revolutions=2,
                           samples=4, workers=2, progress=False)
    assert swept_dims(ds) == ["mesh_0_er", "speed_rpm"] and ds["motion"].dims == ("mesh_0_er", "speed_rpm")
    assert ds["speed_rpm"].attrs == {"long_name": "speed.rpm", "units": "r/min", "key": "speed.rpm"}
    # mean speeds: measured within 4e-6 of each point's own speed
    np.testing.assert_allclose(ds["mean_speed_rpm"].values, [[700.0, 900.0]] * 2, rtol=1e-5)
    assert _unlabelled(ds) == []
    plot_sweep(ds, "map", tmp_path / "map.png")


def test_dimension_names():
    assert [dim_name(k) for k in ("er", "T_r", "speed.rpm", "mesh.0.er", "mesh[0].er", "body.gear1.J")] == \
        ["er", "T_r", "speed_rpm", "mesh_0_er", "mesh_0_er", "body_gear1_J"]
    assert all(dim_name(k).isidentifier() for k in ("planetary[0].sun_planet[1].er", "0.er", "a-b"))
    s = geardyn.load_system(EXAMPLES / "zhou2015.toml")
    with pytest.raises(ParameterError, match=r"both name the dimension 'mesh_0_er'"):
        make_spec(s, ("mesh.0.er", "mesh[0].er"), ([1e-5], [2e-5]))


def test_a_sweep_dataset_with_the_key_as_its_dimension_still_reads(seed, tmp_path):
    # a Dataset written before the names were identifiers (a NetCDF export) keeps the key path itself
    _, ds, _, _ = seed
    old = ds.copy()
    spec = json.loads(old.attrs["spec_json"])
    spec["params"] = ["mesh.0.er"]
    old.attrs["spec_json"] = json.dumps(spec)
    old = old.rename(er="mesh.0.er")
    assert swept_dims(old) == ["mesh.0.er"]
    assert swept_dims(ds) == ["er"]


@pytest.fixture(scope="module")
def branch():
    # the softening single-DOF pair of tests/test_continuation.py: two folds between omega 0.59 and 0.73
    p = geardyn.presets.kahraman_singh1991().replace(k_cos=(), ft=(0.1,), b=1.0, fm=0.1, zeta=0.05)
    return geardyn.continuation(p, "omega", 0.5, 1.0, ds_max=0.1)


def test_every_variable_and_coordinate_of_a_branch_is_labelled(branch, tmp_path):
    assert _unlabelled(branch) == []
    assert "param" in branch.coords and "arclength" in branch.coords
    assert branch["param"].attrs["key"] == "omega" and branch["param"].attrs["units"] == "1"
    assert branch["delta_rms"].attrs["long_name"] == "RMS of delta about its mean over the orbit"
    back = open_continuation(save_continuation(branch, tmp_path / "frc.zarr"))
    assert _unlabelled(back) == [] and "param" in back.coords
    xr.testing.assert_identical(back.drop_encoding(), branch)
    # a store written while param and arclength were data variables opens with them as coordinates
    old = save_continuation(branch.reset_coords(["param", "arclength"]), tmp_path / "old.zarr")
    xr.testing.assert_identical(open_continuation(old).drop_encoding(), branch)


def _crossings(lam: np.ndarray, v: float) -> int:
    """How often the branch, drawn point to point, passes the parameter value v."""
    s = np.sign(lam - v)
    return int(np.sum(s[:-1] * s[1:] < 0) + np.sum(s == 0))


def test_orbits_at_a_value_are_one_per_sheet_of_the_folded_branch(branch):
    lam = branch["param"].values
    assert np.any(np.diff(lam) < 0)  # the branch folds back
    step = np.max(np.abs(np.diff(lam)))
    for v in (0.55, 0.62, 0.65, 0.70, 0.80, 0.95):
        o = orbits_at(branch, v)
        assert o.sizes["point"] == _crossings(lam, v), v  # 3 inside the hysteresis region, 1 outside
        assert np.all(np.abs(o["param"].values - v) <= step), (v, o["param"].values)
        # in branch order
        idx = [int(np.flatnonzero(lam == x)[0]) for x in o["param"].values]
        assert idx == sorted(idx)
    inside = orbits_at(branch, 0.65)
    assert list(inside["stable"].values) == [True, False, True]  # the middle sheet between the folds is unstable
    # outside the range: the nearest point, as .sel(method="nearest")
    assert orbits_at(branch, 0.2)["param"].values.tolist() == [lam.min()] == [0.5]
    assert orbits_at(branch, 2.0)["param"].values.tolist() == [lam.max()]
    with pytest.raises(ParameterError, match="'value'"):
        orbits_at(branch, float("nan"))


def test_orbits_at_on_a_branch_without_folds_is_sel_nearest(branch):
    lam = branch["param"].values
    fold = int(np.flatnonzero(np.diff(lam) < 0)[0])
    first = branch.isel(point=slice(0, fold + 1))  # up to the first fold: the parameter only grows
    by_index = first.set_xindex("param")
    for v in (0.5, 0.6137, 0.7, 0.7312, 0.9):
        a = orbits_at(first, v)
        b = by_index.sel(param=v, method="nearest")
        assert a.sizes["point"] == 1 and a["param"].values.tolist() == [float(b["param"])]
        np.testing.assert_array_equal(a["delta_pp"].values[0], b["delta_pp"].values)


def test_every_variable_and_coordinate_of_an_analysis_is_labelled():
    p = geardyn.presets.zhou2015()
    an = geardyn.analyze(p, transient_revolutions=5, samples=8, lyapunov_periods=10, both_methods=False)
    ds = an.to_xarray()
    assert _unlabelled(ds) == []
    f = facts(p)
    assert ds["y1"].attrs["units"] == f.unit("y1") == "m" and ds["dy1"].attrs["units"] == f.unit("dy1") == "m/s"
    assert ds["time"].attrs["units"] == "s" and ds["frequency"].attrs["units"] == "Hz"
    assert ds["amplitude"].attrs == {"long_name": "single-sided amplitude spectrum of y1", "units": "m"}
    plt.close("all")
    ds.y1.plot()
    assert plt.gca().get_ylabel().replace("\n", " ") == "y1 in the sampled steady state [m]" and plt.gca().get_xlabel() == "time [s]"
    plt.close("all")
