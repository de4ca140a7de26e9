"""`method="auto"` (simulate's default: DOP853, switching to RODAS while the fast modes bound
DOP853's step by stability, and back) on the systems it is for and on those it must leave alone:
the NREL gearbox at rated torque switches and stays on DOP853's motion; its load step and the seed
pair are DOP853's runs bit for bit; the command line says what the run did; the analyses refuse it
by name. The switching rule, the stability bound and the spectral radius are tested against
independent references in the core (integrate/auto_tests.rs)."""

import subprocess
import sys

import numpy as np
import pytest

import geardyn
from geardyn.errors import ParameterError
from state_scale import scaled

SEED = geardyn.presets.zhou2015()
NREL = geardyn.presets.nrel_5mw_gearbox()


def test_a_steady_stiff_train_switches_to_rodas_and_keeps_dop853s_motion():
    # the NREL gearbox at rated torque from its static equilibrium: DOP853's steps are bound by
    # the 2.3 kHz ring-support modes' stability; auto hands the run to RODAS after a few steps
    au = geardyn.simulate(NREL, t_end=2.0)
    dp = geardyn.simulate(NREL, t_end=2.0, method="dop853")
    st = au.stats
    assert st["method_switches"] == 1 and st["implicit_steps"] > 0, st
    # measured 31 steps (7 by RODAS) against DOP853's 4962
    assert dp.stats["steps"] > 50 * st["steps"], (st, dp.stats)
    assert len(au.t) == len(dp.t) and np.array_equal(au.t, dp.t)
    # every recorded sample against DOP853 at rtol 1e-12: measured 2.2e-7 state scales (in the first
    # DOP853 steps, a ring's velocity), DOP853 alone at the default rtol 3.2e-7; the end state 2.5e-11
    ref = geardyn.simulate(NREL, t_end=2.0, method="dop853", rtol=1e-12)
    assert scaled(au.x, ref.x, NREL) < 5e-7
    assert scaled(au.x[-1], ref.x[-1], NREL) < 1e-10


def test_where_nothing_is_stiff_auto_is_dop853_bit_for_bit():
    # the seed pair with contact losses, and the NREL gearbox's load step (impacts, every mode rings)
    p = SEED.replace(er=4.8e-5)
    au = geardyn.simulate(p, revolutions=5)
    dp = geardyn.simulate(p, revolutions=5, method="dop853")
    assert dp.stats["contact_losses"] > 0
    assert au.stats["method_switches"] == 0 and au.stats == dp.stats
    assert np.array_equal(au.x, dp.x)
    x0 = 0.6 * geardyn.static_equilibrium(NREL)
    au = geardyn.simulate(NREL, t_end=0.01, x0=x0)
    dp = geardyn.simulate(NREL, t_end=0.01, x0=x0, method="dop853")
    assert dp.stats["events"] > 0 and au.stats == dp.stats
    assert np.array_equal(au.x, dp.x)


def test_the_cli_says_what_auto_did():
    def cli(*args):
        return subprocess.run([sys.executable, "-m", "geardyn", "simulate", *args], capture_output=True, text=True)
    r = cli("--system", "examples/nrel_5mw_gearbox.toml", "--t-end", "1", "--quiet")
    assert r.returncode == 0, r.stderr
    assert "by RODAS" in r.stdout and "1 switch of method" in r.stdout, r.stdout
    r = cli("--revolutions", "1", "--quiet")
    assert r.returncode == 0, r.stderr
    assert "(auto: every step by DOP853)" in r.stdout, r.stdout
    r = cli("--method", "dop853", "--revolutions", "1", "--quiet")
    assert r.returncode == 0 and "auto" not in r.stdout, r.stdout


def test_the_analyses_refuse_auto_by_name():
    with pytest.raises(ParameterError, match="'method' = 'auto'.*allowed 'dop853' or 'rk4'"):
        geardyn.steady_state(SEED, method="auto")
    with pytest.raises(ParameterError, match="'method' = 'auto'"):
        geardyn.sweep(SEED, "speed_rpm", [500.0, 600.0], method="auto")
