"""Checks of the 8-DOF model through the Python API against independent physics."""

import numpy as np
import pytest

import geardyn


def mean_load(p):
    return p.replace(rho1=0.0, rho2=0.0, er=0.0, Tdr=0.0, Tlr=0.0, stiffness="constant")


def test_static_equilibrium_has_zero_acceleration(preset):
    p = mean_load(preset)
    x = geardyn.static_equilibrium(p)
    dx = geardyn._core.Model(p.model, p.core_dict()).rhs(0.3, x)
    # accelerations relative to the gravity acceleration scale
    assert np.max(np.abs(dx[8:])) < 1e-9 * 9.81
    assert np.all(dx[:8] == 0.0)


def test_mean_mesh_force_in_equilibrium_is_tdm_over_rb1(preset):
    p = mean_load(preset)
    tr = geardyn.simulate(p, t_end=10 * p.mesh_period, steps_per_mesh=100, method="rk4")
    assert tr.mesh_force[0] == pytest.approx(p.Tdm / p.rb1, rel=1e-12)
    # and it stays there: the equilibrium is a fixed point
    assert np.allclose(tr.mesh_force, p.Tdm / p.rb1, rtol=1e-9)


def test_time_mean_of_mesh_force_transmits_the_torque(preset):
    # Over a long steady run the mean torque balance of the driver + gear 1 gives
    # <F_m> rb1 = Tdm (the fluctuating torque has zero mean): an independent check
    # of signs and of the force law with contact loss.
    p = preset.replace(er=1e-5)
    tr = geardyn.simulate(p, revolutions=40, transient_revolutions=60, steps_per_mesh=200, method="rk4")
    # measured relative difference 1.1e-3 (a finite run of 40 revolutions)
    assert np.mean(tr.mesh_force[:-1]) * p.rb1 == pytest.approx(p.Tdm, rel=5e-3)


def test_unbalanced_torque_has_no_equilibrium(preset):
    with pytest.raises(geardyn.ParameterError, match="Tlm"):
        geardyn.static_equilibrium(preset.replace(Tlm=300.0))


def test_delta_matches_eq4(preset):
    tr = geardyn.simulate(preset, t_end=3 * preset.mesh_period, steps_per_mesh=50, method="rk4")
    p = preset
    a = np.deg2rad(p.alpha_deg)
    w1 = 2 * np.pi * p.speed_rpm / 60
    w2 = w1 * p.z1 / p.z2
    t = tr.t
    phi1 = w1 * t + tr["th1"]
    phi2 = w2 * t + tr["th2"]
    xg1 = tr["x1"] + p.rho1 * np.cos(phi1)
    yg1 = tr["y1"] + p.rho1 * np.sin(phi1)
    xg2 = tr["x2"] + p.rho2 * np.cos(phi2)
    yg2 = tr["y2"] + p.rho2 * np.sin(phi2)
    e = p.em + p.er * np.sin(20 * w1 * t + p.phi_m)
    delta = p.rb1 * tr["th1"] - p.rb2 * tr["th2"] + (xg1 - xg2) * np.sin(a) + (yg1 - yg2) * np.cos(a) - e
    assert np.allclose(tr.delta, delta, atol=1e-15, rtol=1e-12)
    # the force law of Eq. 3 on the recorded states
    k = tr.stiffness
    f = np.where(delta > p.b, p.cm * tr["delta_dot"] + k * (delta - p.b),
                 np.where(delta < -p.b, p.cm * tr["delta_dot"] + k * (delta + p.b), 0.0))
    assert np.allclose(tr.mesh_force, f, rtol=1e-9, atol=1e-9)


def test_rectangular_stiffness_levels(preset):
    tr = geardyn.simulate(preset, t_end=2 * preset.mesh_period, steps_per_mesh=1000, method="rk4")
    k = tr.stiffness[:-1]
    ks = preset.km / ((preset.eps - 1) * preset.kd_ks + 2 - preset.eps)
    assert np.unique(k) == pytest.approx([ks, preset.kd_ks * ks], rel=1e-12)
    # fraction of time in double contact = eps - 1
    frac = np.mean(k > ks * 1.01)
    assert frac == pytest.approx(preset.eps - 1, abs=2e-3)


def test_models_are_reachable():
    s = geardyn.simulate(geardyn.presets.kahraman_singh1991(), t_end=50.0)
    assert s.x.shape[1] == 2 and np.all(np.isfinite(s.x))
    t2 = geardyn.simulate(geardyn.presets.shen2dof(), revolutions=2)
    assert t2.x.shape[1] == 4 and "delta" in t2.names


def test_numerical_failure_is_reported_with_time_and_cause(preset):
    with pytest.raises(geardyn.IntegrationError, match=r"more than 50 steps .* t = "):
        geardyn.simulate(preset, revolutions=1, max_steps=50)


def test_default_method_is_auto_with_events(preset):
    # "auto": DOP853 with located events (the seed is not stiff: no switch)
    tr = geardyn.simulate(preset.replace(er=4.8e-5), revolutions=2)
    assert tr.method == "auto" and tr.stats["events"] > 0 and tr.stats["impacts"] > 0
    assert tr.stats["method_switches"] == 0
    # uniform outputs from the dense output: 50 per mesh period
    assert np.allclose(np.diff(tr.t), preset.mesh_period / 50)


def test_uniform_outputs_have_no_duplicate_end_point(preset):
    tr = geardyn.simulate(preset, revolutions=3)
    assert len(tr) == 3 * 20 * 50 + 1
    assert np.all(np.diff(tr.t) > 0.5 * preset.mesh_period / 50)


def test_wrong_start_state_length_is_a_clear_error(preset):
    from geardyn import _core

    with pytest.raises(ValueError, match="state has 3 components, the model has 16"):
        _core.Model("gear8", preset.core_dict()).lyapunov_exponents(np.zeros(3), 0.0, 0.075, 10)
    with pytest.raises(ValueError, match="state has 3 components"):
        _core.Model("gear8", preset.core_dict()).steady_state(np.zeros(3), 0.0, 0.0, 0.075, 2, 0, [])


@pytest.mark.parametrize("name", ["zhou2015", "shen2dof"])
def test_every_dimensional_output_carries_a_unit(name):
    # Every state and observable of the dimensional models has a units attribute in the
    # exported dataset (the drive/load torques were once exported without one).
    p = geardyn.presets.get(name)
    ds = geardyn.simulate(p, revolutions=0.2).to_xarray()
    missing = [v for v in ds.data_vars if not ds[v].attrs.get("units")]
    assert missing == [], f"{name}: outputs without units: {missing}"
    assert ds["time"].attrs["units"] == "s"
