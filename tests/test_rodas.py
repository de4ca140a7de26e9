"""RODAS (`method="rodas"`, the linearly implicit L-stable method for stiff trains) against
DOP853 on the systems it is for and on the seed: the same contact events and the same motion
within the tolerances' errors; its step on a steady stiff train is the motion's, not the fast
modes' stability bound; the analyses refuse it by name. The method's orders, L-stability and
event location against exact solutions are tested in the core (integrate/rodas_tests.rs)."""

import subprocess
import sys

import numpy as np
import pytest

import geardyn
from geardyn.errors import ParameterError
from state_scale import scaled

SEED = geardyn.presets.zhou2015()
NREL = geardyn.presets.nrel_5mw_gearbox()


def test_the_seed_pair_with_contact_losses_agrees_with_dop853():
    p = SEED.replace(er=4.8e-5)
    t_end = 20 * p.mesh_period
    kw = dict(t_eval=[t_end], samples_per_mesh=None)
    ref = geardyn.simulate(p, t_end=t_end, method="dop853", rtol=1e-13, **kw)
    ro = geardyn.simulate(p, t_end=t_end, method="rodas", rtol=1e-10, **kw)
    assert ref.stats["contact_losses"] > 0
    for key in ("events", "contact_losses", "impacts", "back_impacts"):
        assert ro.stats[key] == ref.stats[key], key
    # measured 2.4e-8 (DOP853 at the same rtol: 2.3e-8)
    assert scaled(ro.x[-1], ref.x[-1], p) < 5e-8


def test_a_steady_stiff_train_takes_steps_the_fast_modes_do_not_bound():
    # the NREL gearbox at rated torque from its static equilibrium: DOP853's step is bound by
    # stability on the 2.3 kHz ring-support modes (thousands of steps over 2 s); RODAS's by the
    # motion, which is steady
    ro = geardyn.simulate(NREL, t_end=2.0, method="rodas")
    dp = geardyn.simulate(NREL, t_end=2.0, method="dop853")
    assert ro.stats["steps"] + ro.stats["rejected"] <= 10  # measured 3
    assert dp.stats["steps"] > 1000 * ro.stats["steps"]  # measured 4962
    # the same state: measured 3.5e-10 state scales (DOP853's drift off the equilibrium)
    assert scaled(ro.x[-1], dp.x[-1], NREL) < 1e-9


def test_a_load_step_with_impacts_on_a_100_state_train_agrees_with_dop853():
    # from 60 % of the rated deflections: the meshes lose contact and impact (the closed-form
    # Jacobian of the train's elements, located events, the recorded dense output)
    x0 = 0.6 * geardyn.static_equilibrium(NREL)
    t_end = 0.004
    ref = geardyn.simulate(NREL, t_end=t_end, x0=x0, method="dop853", rtol=1e-12)
    ro = geardyn.simulate(NREL, t_end=t_end, x0=x0, method="rodas", rtol=1e-9)
    dp = geardyn.simulate(NREL, t_end=t_end, x0=x0, method="dop853", rtol=1e-9)
    assert ro.stats["events"] == ref.stats["events"] > 0
    f_ref = np.asarray(ref.mesh_force)
    err = lambda tr: float(np.max(np.abs(np.asarray(tr.mesh_force) - f_ref)) / np.max(np.abs(f_ref)))
    # measured: RODAS 1.9e-6, DOP853 at the same rtol 1.7e-6 (relative to the largest mesh force);
    # the end state 2.5e-7 state scales (DOP853 2.3e-7)
    assert err(ro) < 4e-6 and err(dp) < 4e-6
    assert scaled(ro.x[-1], ref.x[-1], NREL) < 6e-7


def test_the_cli_runs_rodas_and_checks_its_options(tmp_path):
    def cli(*args):
        return subprocess.run([sys.executable, "-m", "geardyn", "simulate", *args], capture_output=True, text=True)
    r = cli("--system", "examples/nrel_5mw_gearbox.toml", "--method", "rodas", "--t-end", "0.5", "--rtol", "1e-8",
            "--out", str(tmp_path / "nrel.nc"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "nrel.nc").exists()
    r = cli("--method", "rodas", "--steps-per-mesh", "100", "--revolutions", "1")
    assert r.returncode != 0 and "--steps-per-mesh applies to --method rk4" in r.stderr
    assert "Traceback" not in r.stderr


def test_the_analyses_refuse_rodas_by_name():
    with pytest.raises(ParameterError, match="'method' = 'rodas'.*allowed 'dop853' or 'rk4'"):
        geardyn.steady_state(SEED, method="rodas")
    with pytest.raises(ParameterError, match="'method' = 'rodas'"):
        geardyn.sweep(SEED, "speed_rpm", [500.0, 600.0], method="rodas")
    with pytest.raises(ParameterError, match="allowed one of 'auto', 'dop853', 'rodas', 'rk4'"):
        geardyn.simulate(SEED, t_end=SEED.mesh_period, method="radau")
