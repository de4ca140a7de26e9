"""Every tool of geardyn on a gear train (docs/systems.md): simulate, analyze and
sweep with their drift check, the Poincare period of a train, labels and units of
its figures and exports taken from the result itself, `geardyn system --check`
building the core model, and the CLI from simulate to plot on a system file."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr

import geardyn
from geardyn.cli import main
from geardyn.analysis.drift import DriftWarning
from geardyn.model import facts_of, params_of
from geardyn.plot import style as S

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def two_stage():
    return geardyn.load_system(EXAMPLES / "two_stage.toml")


#: Nominal speed ratios of the bodies of two_stage.toml (motor, pinion1 | gear2, pinion3 | gear4, load):
#: 20/40 and 25/50, from the tooth counts by hand.
RATIOS = np.array([1.0, 1.0, 0.5, 0.5, 0.25, 0.25])


def test_simulate_analyze_sweep_run_on_a_train_and_measure_its_mean_speed():
    s = two_stage()
    with warnings.catch_warnings():
        warnings.simplefilter("error", DriftWarning)
        tr = geardyn.simulate(s, revolutions=2)
        # measured: -2.6e-7 relative (the start's transient over 5 common periods)
        assert abs(tr.mean_speed_rpm / 1500.0 - 1) < 2e-6
        st = geardyn.steady_state(s, transient_revolutions=5, samples=4)
        assert abs(st.mean_speed_rpm / 1500.0 - 1) < 2e-6
        ds = geardyn.sweep(s, "mesh.0.er", [0.0, 1e-5], transient_revolutions=5, samples=4, workers=1)
    # the default coordinate of a torsional train is its first mesh's delta (no y1 here)
    assert list(ds["coord"].values) == ["delta[0]"] and st.coords == ("delta[0]", "delta_dot[0]")
    assert np.all(np.abs(ds["mean_speed_rpm"].values / 1500.0 - 1) < 2e-6)
    assert ds["frequency"].attrs["units"] == "Hz"


def test_a_drifting_train_warns_with_its_fixes():
    s = two_stage()
    x0 = geardyn.static_equilibrium(s)
    n = len(x0) // 2
    eps = 0.01  # the free rigid rotation of the whole train, 1 % fast: no torque acts on it
    x0[n:] += eps * (2 * math.pi * 1500 / 60) * RATIOS
    with pytest.warns(DriftWarning, match=r"reference body 'motor' turns at 1515 r/min .* nominal speed.rpm = 1500 .*"
                                          r"balance through the meshes") as rec:
        tr = geardyn.simulate(s, revolutions=2, x0=x0)
    assert len([r for r in rec if issubclass(r.category, DriftWarning)]) == 1
    # momentum of the rigid mode is conserved: the offset stays eps; measured 2.6e-7 apart
    assert tr.mean_speed_rpm / 1500.0 - 1 == pytest.approx(eps, abs=2e-6)


def test_short_record_of_a_train_is_measured_by_the_fit_of_its_excitations():
    # stage 2 with 23 / 67 teeth and an eccentric output gear: the common period is 67 * 2 = 134
    # revolutions of the motor; 10 revolutions are measured by the fit of the rigid motion's harmonics
    s = two_stage().replace({"body.pinion3.teeth": 23, "body.gear4.teeth": 67,
                             "body.pinion3.base_radius": 0.0587 * 23 / 25, "body.gear4.base_radius": 0.0587 * 67 / 25,
                             "torque.1.mean": -100.0 * 2 * 67 / 23, "torque.1.amplitude": 50.0})
    assert s.excitation_period / s.revolution_period == pytest.approx(134.0, rel=1e-12)
    x0 = geardyn.static_equilibrium(s)
    n = len(x0) // 2
    ratios = np.array([1.0, 1.0, 0.5, 0.5, 0.5 * 23 / 67, 0.5 * 23 / 67])
    x0[n:] += 0.004 * (2 * math.pi * 1500 / 60) * ratios
    with pytest.warns(DriftWarning, match=r"\+0\.4 % off"):
        tr = geardyn.simulate(s, revolutions=10, x0=x0, samples_per_mesh=4)
    # measured: 5.8e-9 from the offset; the plain mean over the 10 revolutions is 2.4e-3 off
    assert tr.mean_speed_rpm / 1500.0 - 1 == pytest.approx(0.004, abs=5e-8)
    th = tr["motor.th"]
    assert abs((th[-1] - th[0]) / (2 * math.pi * 25 * (tr.t[-1] - tr.t[0])) - 0.004) > 1e-3


def test_the_poincare_section_of_a_train_is_its_common_excitation_period():
    s = two_stage()
    # mesh frequencies 20 x 25 Hz = 500 Hz and 25 x 12.5 Hz = 312.5 Hz: common period 1 / 62.5 Hz
    assert s.excitation_period == pytest.approx(0.016, rel=1e-14)
    st = geardyn.steady_state(s, transient_revolutions=1, samples=3)
    assert st.period == s.excitation_period and np.allclose(np.diff(st.t_section), 0.016, rtol=1e-12)
    q = s.replace({"poincare_period": 0.004})
    assert geardyn.steady_state(q, transient_revolutions=1, samples=3).period == 0.004
    assert geardyn.poincare(s, transient_revolutions=1, samples=3).shape == (3, 1)  # delta[0] by default
    with pytest.raises(geardyn.ParameterError, match=r"'poincare_period' = missing: allowed a period \(s\) given with "
                                                     r"the top-level key poincare_period .*no common period"):
        s.replace({"torque.1.amplitude": 50.0, "torque.1.order": math.sqrt(2)}).excitation_period


def test_a_given_poincare_period_turns_with_the_reference_speed():
    s = two_stage()
    q = s.replace({"poincare_period": 0.016})  # the common period at the file's speed, given
    assert q.replace({"speed.rpm": 2 * s.speed_rpm}).excitation_period == pytest.approx(0.008, rel=1e-14)
    # unless the same call sets it
    assert q.replace({"speed.rpm": 2 * s.speed_rpm, "poincare_period": 0.004}).excitation_period == 0.004
    # a speed sweep with the period given equals the one with the period computed (before: the
    # fixed period in seconds made the series of the chunks differ in length, and the sweep failed)
    rpm = [0.8 * s.speed_rpm, s.speed_rpm, 1.2 * s.speed_rpm]
    kw = dict(transient_revolutions=20, samples=10, workers=2, progress=False, chunk_size=1)
    a = geardyn.sweep(s, "speed_rpm", rpm, **kw)
    b = geardyn.sweep(q, "speed_rpm", rpm, **kw)
    assert np.array_equal(a["motion"].values, b["motion"].values)
    # (measured: 0, the scaled periods equal the computed ones here; the bound allows their last bits)
    scale = float(np.max(np.abs(a["poincare"].values)))
    assert np.max(np.abs(a["poincare"].values - b["poincare"].values)) <= 1e-12 * scale


def test_stored_train_results_are_labelled_by_body_mesh_and_unit(tmp_path):
    s = two_stage()
    tr = geardyn.simulate(s, revolutions=0.5, samples_per_mesh=2)
    ds = tr.to_xarray()
    ds.to_netcdf(tmp_path / "run.nc")
    back = xr.open_dataset(tmp_path / "run.nc")
    assert params_of(back) == s and facts_of(back).drive_angle == "motor.th"
    assert S.label(back, "delta[0]") == "mesh 0 delta (um)"
    assert S.label(back, "gear2.dth") == "gear2.dth (rad/s)"
    assert S.label(back, "mesh.1.er") == "mesh 1 e_r (um)"
    assert S.label(back, "body.gear2.J") == "gear2 J (kg m^2)"
    assert S.time_label(back) == "t (s)" and S.frequency_label(back) == "frequency (Hz)"
    header = pd.read_csv(geardyn.export.trajectory_csv(tr, tmp_path / "run.csv"), comment="#").columns
    assert {"motor.th (rad)", "delta[1] (m)", "mesh_force[0] (N)"} <= set(header)


def test_cli_simulate_analyze_sweep_plot_on_a_system_file(tmp_path, capsys):
    f = str(EXAMPLES / "two_stage.toml")
    assert main(["simulate", "--system", f, "--revolutions", "1", "--samples-per-mesh", "4",
                 "--out", str(tmp_path / "run.nc"), "--plot", str(tmp_path / "figs")]) == 0
    assert main(["analyze", "--system", f, "--transient", "5", "--samples", "10", "--lyapunov-periods", "10",
                 "--out", str(tmp_path / "an")]) == 0
    out = capsys.readouterr().out
    assert "motion: " in out and "lambda_max (tangent, saltation)" in out
    store = str(tmp_path / "sw.zarr")
    assert main(["sweep", "--system", f, "--param", "mesh.1.er", "--range", "0:1e-5:2", "--transient", "5",
                 "--samples", "4", "--workers", "1", "--quiet", "--out", store, "--csv", str(tmp_path / "sw.csv")]) == 0
    header = pd.read_csv(tmp_path / "sw.csv", comment="#").columns
    assert "mesh.1.er (m)" in header and "delta[0] max (m)" in header
    for kind in ("bifurcation", "waterfall"):
        assert main(["plot", store, "--kind", kind, "--out", str(tmp_path / f"{kind}.png")]) == 0
    ax = geardyn.plot.sweep.bifurcation(geardyn.open_sweep(store))
    assert ax.get_xlabel() == "mesh 1 e_r (um)" and ax.get_ylabel() == "Poincare points of mesh 0 delta (um)"
    assert geardyn.plot.sweep.sweep_axes(geardyn.open_sweep(store), "bifurcation").get_title().endswith("motor 1500 r/min")


LOOP = """
[speed]
body = "a"
rpm = 1000.0
[[body]]
name = "a"
kind = "gear"
J = 0.01
base_radius = 0.05
teeth = 20
[[body]]
name = "b"
kind = "gear"
J = 0.04
base_radius = 0.1
teeth = 40
[[body]]
name = "c"
kind = "gear"
J = 0.04
base_radius = 0.075
teeth = 30
[[mesh]]
gear_a = "a"
gear_b = "b"
km = 2e8
[[mesh]]
gear_a = "a"
gear_b = "c"
km = 2e8
"""


@pytest.mark.parametrize("extra, msg", [
    # b turns at 500 r/min, c at 666.7: a shaft between them closes an inconsistent loop
    ('[[shaft]]\nbody_a = "b"\nbody_b = "c"\nkt = 1e5\n',
     "invalid parameter 'shaft[0].body_b' = 'c': allowed a consistent loop: the shaft ties 'b' (500 r/min, by mesh[0]) "
     "to 'c' (666.6666666666666 r/min, by mesh[1])"),
    # 50 N m in, 60 N m out at half the speed: 20 N m unbalanced on a
    ('[[torque]]\nbody = "a"\nmean = 50.0\n[[torque]]\nbody = "b"\nmean = -60.0\n',
     "invalid parameter 'torque' = 20 N m unbalanced: allowed mean torques that balance through the meshes"),
])
def test_system_check_builds_the_core_model(tmp_path, capsys, extra, msg):
    f = tmp_path / "train.toml"
    f.write_text(LOOP + extra)
    assert main(["system", "--check", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"system file '{f}': " + msg in err, err


def test_system_check_reports_the_assembled_model(capsys):
    assert main(["system", "--check", str(EXAMPLES / "two_stage.toml")]) == 0
    assert "12 states; Poincare period 0.016 s; static equilibrium found" in capsys.readouterr().out


def test_the_gearbox_example_loads_and_runs_on_its_static_torque_balance():
    s = geardyn.load_system(EXAMPLES / "gearbox_two_stage.toml")
    f = geardyn.model.facts(s)
    # 19 teeth at 50 Hz; the meshes' common period 53 / 19 revolutions of the motor (gcd(19, 19 x 23) / 53)
    assert f.mesh_frequency == pytest.approx(950.0, rel=1e-14) and f.default_coordinate == "pinion1.y"
    assert s.excitation_period / s.revolution_period == pytest.approx(53 / 19, rel=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error", DriftWarning)
        tr = geardyn.simulate(s, revolutions=3 * 53 / 19, transient_revolutions=20)
    # mean mesh forces over 3 common periods against the torque balance 30 N m / rb1 and 30 N m (53 / 19) / rb3;
    # measured 6.7e-4 and 3.1e-5 (the sampled mean of the rectangular stiffness, 50 samples per mesh period)
    static = np.array([30 / 0.02678123969239839, 30 * 53 / 19 / 0.04322586055615179])
    assert np.allclose(tr.mesh_force[:-1].mean(axis=0) / static, 1, atol=3e-3)
    assert abs(tr.mean_speed_rpm / 3000 - 1) < 1e-6  # measured 4.1e-9
