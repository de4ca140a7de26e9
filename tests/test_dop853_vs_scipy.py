"""geardyn's DOP853 with located events against an independent solver: SciPy's
solve_ivp(DOP853) with a numpy right-hand side written separately from
docs/model.md, restarted at every stiffness switch and at every contact event
(located by SciPy's own event finder), the force law frozen between restarts."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

import geardyn

scipy_integrate = pytest.importorskip("scipy.integrate")
spec = importlib.util.spec_from_file_location("scipy_script", Path(__file__).parents[1] / "benchmarks" / "scipy_script.py")
scipy_script = importlib.util.module_from_spec(spec)
spec.loader.exec_module(scipy_script)


def delta_of(p, t, X):
    a = math.radians(p.alpha_deg)
    w1 = 2 * math.pi * p.speed_rpm / 60
    w2 = w1 * p.z1 / p.z2
    phi1, phi2 = w1 * t + X[3], w2 * t + X[6]
    e = p.em + p.er * math.sin(p.z1 * w1 * t + p.phi_m)
    return (p.rb1 * X[3] - p.rb2 * X[6] + (X[1] + p.rho1 * math.cos(phi1) - X[4] - p.rho2 * math.cos(phi2)) * math.sin(a)
            + (X[2] + p.rho1 * math.sin(phi1) - X[5] - p.rho2 * math.sin(phi2)) * math.cos(a) - e)


def scipy_piecewise(p, x0, t_end):
    tm = p.mesh_period
    breaks = sorted({k * tm for k in range(int(t_end / tm) + 2)} | {(k + p.eps - 1) * tm for k in range(int(t_end / tm) + 1)})
    breaks = [b for b in breaks if 0 < b < t_end] + [t_end]
    t, x = 0.0, np.array(x0, float)
    d = delta_of(p, t, x)
    contact = 1 if d > p.b else -1 if d < -p.b else 0
    events = 0
    scale = np.array(geardyn.model_info(p)["state_scale"])
    for tb in breaks:
        piece = 0 if ((t + 1e-9 * tm) % tm) < (p.eps - 1) * tm else 1
        while t < tb:
            f = scipy_script.make_rhs(p, contact=contact, stiffness_piece=piece)
            g_up = lambda tt, X: delta_of(p, tt, X) - p.b  # noqa: E731
            g_lo = lambda tt, X: delta_of(p, tt, X) + p.b  # noqa: E731
            evs = []
            # leave the surface the run starts on: only watch crossings away from the current mode
            if contact == 1:
                g_up.terminal, g_up.direction = True, -1
                evs = [g_up]
            elif contact == -1:
                g_lo.terminal, g_lo.direction = True, 1
                evs = [g_lo]
            else:
                g_up.terminal, g_up.direction = True, 1
                g_lo.terminal, g_lo.direction = True, -1
                evs = [g_up, g_lo]
            sol = scipy_integrate.solve_ivp(f, (t, tb), x, method="DOP853", rtol=1e-12, atol=1e-13 * scale, events=evs)
            assert sol.success, sol.message
            t, x = sol.t[-1], sol.y[:, -1]
            if sol.status == 1:  # an event ended the piece: switch the force law
                events += 1
                if contact == 1 or contact == -1:
                    contact = 0
                else:
                    contact = 1 if sol.t_events[0].size else -1
    return x, events


@pytest.mark.parametrize("er", [3e-5, 4.8e-5])
def test_dop853_with_events_agrees_with_scipy_restarted_at_events(preset, er):
    p = preset.replace(er=er)
    x0 = geardyn.static_equilibrium(p)
    t_end = 5 * p.mesh_period
    ref, n_events = scipy_piecewise(p, x0, t_end)
    tr = geardyn.simulate(p, t_end=t_end, rtol=1e-12, samples_per_mesh=None, t_eval=[t_end])
    assert n_events >= 2 and tr.stats["events"] == n_events
    scale = np.array(geardyn.model_info(p)["state_scale"])
    err = np.max(np.abs(tr.final_state - ref) / scale)
    assert err < 5e-12, err  # measured 6.2e-13 (er = 3e-5) and 8.9e-13 (er = 4.8e-5), in the scaled norm
    # and RK4 at 200 steps per mesh period is far off: first order across the discontinuities
    rk = geardyn.simulate(p, t_end=t_end, method="rk4", steps_per_mesh=200).final_state
    assert np.max(np.abs(rk - ref) / scale) > 100 * err
