"""RK4: convergence order on a smooth configuration and energy conservation."""

import numpy as np

import geardyn


def smooth(p):
    # permanent contact (small error, no torque fluctuation) and harmonic stiffness:
    # the vector field is smooth along the whole run
    return p.replace(er=2e-6, Tdr=0.0, Tlr=0.0, stiffness="harmonic", k_amp=0.2)


def test_smooth_case_keeps_contact(preset):
    p = smooth(preset)
    tr = geardyn.simulate(p, t_end=20 * p.mesh_period, steps_per_mesh=100, method="rk4")
    assert np.all(tr.delta > p.b)


def test_rk4_fourth_order_convergence(preset):
    p = smooth(preset)
    t_end = 20 * p.mesh_period
    ref = geardyn.simulate(p, t_end=t_end, steps_per_mesh=1600, method="rk4").final_state
    scale = np.array(geardyn.model_info(p)["state_scale"])
    errs = []
    ns = (50, 100, 200)
    for n in ns:
        x = geardyn.simulate(p, t_end=t_end, steps_per_mesh=n, method="rk4").final_state
        errs.append(np.max(np.abs(x - ref) / scale))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 3.7), (errs, orders)
    assert np.all(orders < 4.5), (errs, orders)


def energy(p, tr):
    a = np.deg2rad(p.alpha_deg)
    kin = 0.5 * (p.Jd * tr["dth_d"] ** 2 + p.J1 * tr["dth1"] ** 2 + p.J2 * tr["dth2"] ** 2 + p.Jl * tr["dth_l"] ** 2
                 + p.m1 * (tr["dx1"] ** 2 + tr["dy1"] ** 2) + p.m2 * (tr["dx2"] ** 2 + tr["dy2"] ** 2))
    delta = (p.rb1 * tr["th1"] - p.rb2 * tr["th2"] + (tr["x1"] - tr["x2"]) * np.sin(a)
             + (tr["y1"] - tr["y2"]) * np.cos(a) - p.em)
    pot = 0.5 * (p.kt1 * (tr["th_d"] - tr["th1"]) ** 2 + p.kt2 * (tr["th2"] - tr["th_l"]) ** 2
                 + p.kx1 * tr["x1"] ** 2 + p.ky1 * tr["y1"] ** 2 + p.kx2 * tr["x2"] ** 2 + p.ky2 * tr["y2"] ** 2
                 + p.km * delta ** 2)
    return kin + pot


def conservative(p):
    zero = dict(cm=0.0, ct1=0.0, ct2=0.0, cx1=0.0, cy1=0.0, cx2=0.0, cy2=0.0, er=0.0, Tdm=0.0, Tlm=0.0,
                Tdr=0.0, Tlr=0.0, g=0.0, rho1=0.0, rho2=0.0, b=0.0, stiffness="constant")
    return p.replace(**zero)


def test_energy_is_conserved_at_rk4_rate(preset):
    p = conservative(preset)
    x0 = np.zeros(16)
    x0[[0, 1, 2, 3, 4, 5, 6, 7]] = [2e-4, 1e-5, -2e-5, -1e-4, 3e-5, 1e-5, 3e-4, -2e-4]
    x0[8:] = [1.0, 0.0, 0.01, -0.5, 0.0, 0.0, 0.2, 0.0]
    t_end = 100 * p.mesh_period
    drift = {}
    for n in (125, 250, 500, 1000):
        tr = geardyn.simulate(p, t_end=t_end, x0=x0, steps_per_mesh=n, save_every=n, method="rk4")
        e = energy(p, tr)
        drift[n] = abs(e[-1] - e[0]) / e[0]
    rates = [np.log2(drift[a] / drift[2 * a]) for a in (125, 250, 500)]
    assert drift[1000] < 1e-6, drift
    assert min(rates) > 3.5, (drift, rates)
