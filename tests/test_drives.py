"""Drives, loads and the operating point: the start on the periodic rigid-body
motion, prescribed speeds, torque-speed laws, energy balance, drift warnings.

The unequal pair is the seed's pair with z2 = 40 (rb2 = 0.2 m, m2 = 200 kg,
J2 = 4 kg m^2, Tlm = 800 N m so that the mean torques balance, Tlr = 600 N m):
its fluctuating torques do not cancel in the free rigid-body mode.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import geardyn
from geardyn import DriftWarning
from geardyn.cli import main

PAIR = dict(z2=40, rb2=0.2, m2=200.0, J2=4.0, Tlm=800.0, Tlr=600.0, speed_rpm=800.0)


def pair(**changes):
    return geardyn.presets.zhou2015().replace(**PAIR).replace(**changes)


def rigid_motion(p, t):
    """Analytic forced rigid-body rotation th1(t) of a free train on its
    periodic motion (zero mean speed; the harmonic torques on the rigid mode of
    mass M referred to the line of action, phases 0): rb1 th1 = -F1 / (M w1^2)
    sin(w1 t) + F2 / (M w2^2) sin(w2 t), F1 = Tdr / rb1, F2 = Tlr / rb2."""
    if p.model == "gear8":
        M = (p.Jd + p.J1 + p.m1 * p.rho1**2) / p.rb1**2 + (p.J2 + p.m2 * p.rho2**2 + p.Jl) / p.rb2**2
    else:
        M = p.J1 / p.rb1**2 + p.J2 / p.rb2**2
    w1, w2 = p.w1, p.w1 * p.z1 / p.z2
    a1, a2 = p.Tdr / p.rb1 / (M * w1**2), p.Tlr / p.rb2 / (M * w2**2)
    return (-a1 * np.sin(w1 * t) + a2 * np.sin(w2 * t)) / p.rb1, (a1 + a2) / p.rb1


# -- 1. start on the periodic rigid-body motion ---------------------------------

def test_seed_start_has_exactly_zero_velocities():
    # z1 = z2: the fluctuating torques cancel in the rigid mode, the correction is 0.0
    for p in (geardyn.presets.zhou2015(), geardyn.presets.shen2dof()):
        x0 = geardyn.static_equilibrium(p)
        n = len(x0) // 2
        assert np.all(x0[n:] == 0.0)


@pytest.mark.parametrize("model", ["gear8", "torsional2"])
def test_unequal_pair_stays_on_its_rigid_body_motion_for_1000_revolutions(model):
    # without eccentricity the rigid mode is free of any drag: the angle follows
    # the analytic periodic rotation (amplitude 0.090 rad for gear8, 0.107 rad for
    # torsional2), apart from the mesh's own vibration within the backlash
    p = pair(model=model, rho1=0.0, rho2=0.0)
    tr = geardyn.simulate(p, revolutions=1000, samples_per_mesh=2)
    th = tr["th1" if model == "gear8" else "th_a"]
    analytic, amp = rigid_motion(p, tr.t)
    err = np.max(np.abs(th - analytic))
    # measured: 7.4e-4 rad (gear8), 7.3e-4 rad (torsional2) over 1000 revolutions
    assert err < 3e-3, f"angle off the analytic rigid-body motion by {err:.3g} rad"
    assert np.max(np.abs(th)) < amp + 3e-3
    # mean speed: measured 1.0e-8 (gear8), 4.2e-8 (torsional2) relative off nominal
    assert abs(tr.mean_speed_rpm / p.speed_rpm - 1) < 5e-7


def test_unequal_pair_with_eccentricity_stays_bounded():
    # the case as given (eccentric gears): the unbalance whirl in the damped
    # bearings is a tiny mean drag (about 2e-5 N m), which slowly decelerates the
    # free train: measured max |th1| = 0.101 rad = 1.12 x the analytic amplitude
    # 0.090 rad after 1000 revolutions (the old start drifted to -45 rad in 400)
    p = pair()
    tr = geardyn.simulate(p, revolutions=1000, samples_per_mesh=2)
    _, amp = rigid_motion(p, tr.t)
    assert np.max(np.abs(tr["th1"])) < 1.5 * amp


def test_unequal_pair_analyze_succeeds_and_ignores_a_tiny_start_perturbation():
    # e_r = 1e-5: the pair stays in contact (no impacts), a stable periodic response
    p = pair(er=1e-5)
    with warnings.catch_warnings():
        warnings.simplefilter("error", DriftWarning)
        an = geardyn.analyze(p, transient_revolutions=40, samples=16, lyapunov_periods=0)
    assert an.steady.stats["impacts"] == 0
    x1 = geardyn.static_equilibrium(p) * (1 + 1e-9)
    st1 = geardyn.steady_state(p, transient_revolutions=40, samples=16, x0=x1)
    size = np.abs(an.steady.poincare).max(axis=0)
    rel = np.abs(an.steady.poincare - st1.poincare).max(axis=0) / size
    # measured: 7.8e-5 (th1, th_d: the slow 1.3 1/s bearing mode of gear 2 still
    # decaying), 1e-9 .. 1e-10 elsewhere
    assert rel.max() < 5e-4, rel
    assert abs(an.steady.mean_speed_rpm - st1.mean_speed_rpm) < 1e-6 * p.speed_rpm
    assert an.to_dict()["mean_speed_rpm"] == an.steady.mean_speed_rpm
    assert an.spectrum.mean_speed_rpm == an.steady.mean_speed_rpm


def test_unequal_pair_analyze_chaotic_case_with_lyapunov():
    # the command (e_r = 3e-5) used to fail after 1e7 steps; now it
    # completes, and both starts give the same class and exponent within errors
    p = pair()
    res = []
    for x0 in (None, geardyn.static_equilibrium(p) * (1 + 1e-9)):
        st = geardyn.steady_state(p, transient_revolutions=20, samples=12, x0=x0)
        lam = geardyn.lyapunov(p, transient_revolutions=0, periods=10, kind="two_trajectory",
                               x0=st.final_state, t0=st.final_time)
        res.append((st, lam))
    (st0, l0), (st1, l1) = res
    assert st0.stats["impacts"] > 0 and st1.stats["impacts"] > 0
    # measured: 21.9 +- 5.4 and 24.3 +- 6.6 1/s; mean speed within 9e-7 of nominal
    assert l0.largest > 0 and l1.largest > 0
    assert abs(l0.largest - l1.largest) < 4 * max(l0.stderr + l1.stderr, 1.0)
    assert abs(st0.mean_speed_rpm / p.speed_rpm - 1) < 1e-4


@pytest.mark.parametrize("er, transient, measured", [
    # (tangent, two-trajectory) in 1/s over 20 periods, +- their standard errors
    (1e-5, 40, ((-1.13, 0.19), (-1.30, 0.20))),  # periodic, in contact: the slow bearing mode
    (3e-5, 20, ((22.3, 3.2), (24.5, 3.2))),  # the case: chaotic, with impacts
])
def test_unequal_pair_tangent_and_two_trajectory_exponents_agree(er, transient, measured):
    # the tangent method on a train whose angles swing by 0.09 rad: its closed-form
    # Jacobian product keeps it as cheap as the two-trajectory method (before, the
    # directional difference of the right-hand side lost digits there and the step
    # collapsed: 1e6 steps for 10 periods); the two methods are independent
    p = pair(er=er)
    st = geardyn.steady_state(p, transient_revolutions=transient, samples=12)
    tan, two = (geardyn.lyapunov(p, transient_revolutions=0, periods=20, kind=kind, x0=st.final_state,
                                 t0=st.final_time) for kind in ("tangent", "two_trajectory"))
    combined = tan.stderr + two.stderr
    assert abs(tan.largest - two.largest) < 2 * combined, (tan.largest, two.largest, combined)
    for est, (value, se) in zip((tan, two), measured):
        assert abs(est.largest - value) < 3 * se, (est.kind, est.largest, est.stderr)
        assert np.sign(est.largest) == np.sign(value)


# -- 2. drives and loads -------------------------------------------------------

def test_prescribed_speed_driver_angle_is_exactly_nominal():
    p = pair(drive="speed")
    tr = geardyn.simulate(p, revolutions=20, samples_per_mesh=4)
    thd = tr["th_d"]
    # phi_d = w1 t + th_d exactly: th_d stays at its start value to the bit
    assert np.all(thd == thd[0]) and np.all(tr["dth_d"] == 0.0)
    assert thd[0] == p.Tlm * p.rb1 / p.rb2 / p.kt1


def test_prescribed_speed_reaction_torque_carries_the_mean_load():
    # over whole excitation periods of the steady state the motor supplies the
    # load's mean torque referred to its shaft, Tlm rb1 / rb2, plus the losses
    p = pair(drive="speed", rho1=0.0, rho2=0.0)
    T = p.excitation_period
    n = 10 * p.z2 * 64
    te = 40 * p.revolution_period + 10 * T * np.arange(n + 1) / n
    tr = geardyn.simulate(p, te[-1], t_eval=te[:-1])
    sel = tr.t >= te[0] - 1e-9 * T
    assert sel.sum() == n + 1
    mean = lambda y: _simpson(y, te[1] - te[0]) / (te[-1] - te[0])  # noqa: E731
    ideal = p.Tlm * p.rb1 / p.rb2
    t_drive = mean(tr["T_drive"][sel])
    # measured: mean T_drive / ideal - 1 = 5.8e-4: the losses (mesh, shaft and
    # bearing damping; the power balance itself is test_energy_balance)
    assert abs(t_drive / ideal - 1) < 2e-3
    assert mean(tr["T_load"][sel]) == pytest.approx(p.Tlm, rel=1e-12)
    # measured: 3.1e-8
    assert abs(tr.mean_speed_rpm / p.speed_rpm - 1) < 3e-7


def test_prescribed_speed_ripple():
    dw = 0.5  # rad/s speed ripple, phase phi_d = 0.3
    p = pair(drive="speed", speed_ripple=dw, phi_d=0.3)
    tr = geardyn.simulate(p, revolutions=20, samples_per_mesh=4)
    w1 = p.w1
    expect = tr["th_d"][0] + dw / w1 * (np.cos(0.3) - np.cos(w1 * tr.t + 0.3))
    err = np.max(np.abs(tr["th_d"] - expect))
    # measured: 1.6e-14 rad and 1.5e-13 rad/s (the driver angle is integrated
    # from its prescribed acceleration)
    assert err < 1e-13
    assert np.max(np.abs(tr["dth_d"] - dw * np.sin(w1 * tr.t + 0.3))) < 1e-12


def _balance(p):
    """The balance point in closed form (independent of the core): the
    relative speed deviation u with T_d(u) rb2 / rb1 = T_l(u)."""
    r = p.rb2 / p.rb1
    w1, w2 = p.w1, p.w1 * p.z1 / p.z2
    cd = p.drive_slope if p.drive == "linear" else 0.0
    if p.load == "quadratic":
        # Tlm (1 + u)^2 = r (Tdm - cd w1 u)
        roots = np.roots([p.Tlm, 2 * p.Tlm + r * cd * w1, p.Tlm - r * p.Tdm])
        return float(max(roots.real))
    cl = p.load_slope if p.load == "linear" else 0.0
    return (p.Tdm * r - p.Tlm) / (cd * w1 * r + cl * w2)


LAWS = [
    dict(load="quadratic"),
    dict(drive="linear", drive_slope=40.0),
    dict(drive="linear", drive_slope=40.0, load="linear", load_slope=30.0),
    dict(drive="linear", drive_slope=40.0, load="quadratic"),
    dict(load="linear", load_slope=30.0),
]


@pytest.mark.parametrize("laws", LAWS)
def test_torque_speed_law_runs_at_the_analytic_balance_point(laws):
    # 1 % more driver torque than the load takes at the nominal speed: the train
    # settles where the laws balance. Without excitations and losses (no torque
    # fluctuation, eccentricity or transmission error, constant stiffness) exactly there:
    quiet = dict(Tdr=0.0, Tlr=0.0, er=0.0, rho1=0.0, rho2=0.0, stiffness="constant")
    p = pair(Tdm=404.0, **laws, **quiet)
    u = _balance(p)
    assert geardyn.operating_point(p) == pytest.approx(p.speed_rpm * (1 + u), rel=1e-12)
    assert 5e-4 < u < 0.05
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        st = geardyn.steady_state(p, transient_revolutions=4, samples=10)
    # the train runs off the nominal speed: warned where that exceeds 0.1 %
    drift = [r for r in rec if issubclass(r.category, DriftWarning)]
    assert len(drift) == (1 if u > geardyn.analysis.drift.TOLERANCE else 0)
    assert all("balance at" in str(r.message) for r in drift)
    # measured: at most 2.2e-16 relative over 10 excitation periods
    assert abs(st.mean_speed_rpm / (p.speed_rpm * (1 + u)) - 1) < 1e-12


@pytest.mark.parametrize("laws", [LAWS[0], LAWS[2]])
def test_torque_speed_law_balance_with_all_excitations(laws):
    # with every excitation the losses (a mean drag of about 0.25 N m at the driver)
    # and the rectified speed oscillation shift the mean speed slightly:
    # measured 3.9e-4 (quadratic load, the flattest balance) and 3.8e-7 (linear laws)
    p = pair(Tdm=404.0, **laws)
    u = _balance(p)
    with pytest.warns(DriftWarning):
        st = geardyn.steady_state(p, transient_revolutions=10, samples=10)
    assert abs(st.mean_speed_rpm / (p.speed_rpm * (1 + u)) - 1) < 1.5e-3


def test_torque_speed_law_makes_the_rigid_mode_stable():
    # started off the periodic motion by a rigid speed v0, a linear drive pulls the
    # train back: a linear system (constant stiffness, no transmission error or
    # eccentricity, in contact) superposes, and the rigid mode of mass M relaxes at
    # the rate C / M, C = c_d / rb1^2, gaining the angle v0 (1 - exp(-C t / M)) / (C / M)
    p = pair(drive="linear", drive_slope=40.0, rho1=0.0, rho2=0.0, er=0.0, stiffness="constant")
    x0 = geardyn.static_equilibrium(p)
    v0 = 0.01 * p.w1
    x1 = x0.copy()
    for i, r in ((8, p.rb1), (11, p.rb1), (14, p.rb2), (15, p.rb2)):
        x1[i] += v0 * p.rb1 / r
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DriftWarning)
        ends = [geardyn.simulate(p, revolutions=10, x0=x, samples_per_mesh=1) for x in (x0, x1)]
    M = (p.Jd + p.J1) / p.rb1**2 + (p.J2 + p.Jl) / p.rb2**2
    rate = p.drive_slope / p.rb1**2 / M
    t_end = ends[0].t[-1]
    gained = ends[1]["th1"][-1] - ends[0]["th1"][-1]
    expect = v0 * (1 - np.exp(-rate * t_end)) / rate
    # measured: 1.3e-5 relative (the drive acts on the driver, not on the rigid mode alone)
    assert gained == pytest.approx(expect, rel=1e-4)


def test_bad_drive_fields_are_named():
    with pytest.raises(geardyn.ParameterError, match="drive_slope"):
        pair(drive="linear")
    with pytest.raises(geardyn.ParameterError, match="load_slope"):
        pair(load="linear")
    with pytest.raises(geardyn.ParameterError, match="'drive'"):
        pair(drive="diesel")
    with pytest.raises(geardyn.ParameterError, match="Tlm"):
        pair(load="quadratic", Tlm=0.0)
    with pytest.raises(geardyn.ParameterError, match="Tlm"):
        geardyn.static_equilibrium(pair(Tlm=700.0))


# -- energy balance --------------------------------------------------------------

def _energy_gear8(p, tr):
    """Energy (relative to the nominal rotation's), input, output and dissipated
    power of the 8-DOF model without eccentricity, constant stiffness and error."""
    X = {n: tr[n] for n in tr.state_names}
    w1, w2 = p.w1, p.w1 * p.z1 / p.z2
    sa, ca = math.sin(math.radians(p.alpha_deg)), math.cos(math.radians(p.alpha_deg))
    kin = sum(0.5 * J * (2 * w * X[v] + X[v] ** 2) for J, w, v in
              ((p.Jd, w1, "dth_d"), (p.J1, w1, "dth1"), (p.J2, w2, "dth2"), (p.Jl, w2, "dth_l")))
    kin += sum(0.5 * m * X[v] ** 2 for m, v in ((p.m1, "dx1"), (p.m1, "dy1"), (p.m2, "dx2"), (p.m2, "dy2")))
    d = p.rb1 * X["th1"] - p.rb2 * X["th2"] + (X["x1"] - X["x2"]) * sa + (X["y1"] - X["y2"]) * ca - p.em
    dd = p.rb1 * X["dth1"] - p.rb2 * X["dth2"] + (X["dx1"] - X["dx2"]) * sa + (X["dy1"] - X["dy2"]) * ca
    gap = np.where(d > p.b, d - p.b, np.where(d < -p.b, d + p.b, 0.0))
    pot = 0.5 * p.km * gap**2 + 0.5 * p.kt1 * (X["th_d"] - X["th1"]) ** 2 + 0.5 * p.kt2 * (X["th2"] - X["th_l"]) ** 2
    pot += sum(0.5 * k * X[c] ** 2 for k, c in ((p.kx1, "x1"), (p.ky1, "y1"), (p.kx2, "x2"), (p.ky2, "y2")))
    pot += p.g * (p.m1 * X["y1"] + p.m2 * X["y2"])
    contact = (np.abs(d) > p.b) | (p.mesh_damping == "always")
    diss = p.cm * dd**2 * contact + p.ct1 * (X["dth_d"] - X["dth1"]) ** 2 + p.ct2 * (X["dth2"] - X["dth_l"]) ** 2
    diss += sum(c * X[v] ** 2 for c, v in ((p.cx1, "dx1"), (p.cy1, "dy1"), (p.cx2, "dx2"), (p.cy2, "dy2")))
    p_in = tr["T_drive"] * (w1 + X["dth_d"])
    p_out = tr["T_load"] * (w2 + X["dth_l"])
    return kin + pot, p_in, p_out, diss


def _energy_torsional2(p, tr):
    w1, w2 = p.w1, p.w1 * p.z1 / p.z2
    va, vb = tr["dth_a"], tr["dth_b"]
    d, dd = tr["delta"], tr["delta_dot"]
    gap = np.where(d > p.b, d - p.b, np.where(d < -p.b, d + p.b, 0.0))
    energy = 0.5 * p.J1 * (2 * w1 * va + va**2) + 0.5 * p.J2 * (2 * w2 * vb + vb**2) + 0.5 * p.km * gap**2
    contact = (np.abs(d) > p.b) | (p.mesh_damping == "always")
    return energy, tr["T_drive"] * (w1 + va), tr["T_load"] * (w2 + vb), p.cm * dd**2 * contact


def _simpson(y, h):
    assert len(y) % 2 == 1
    return h / 3 * (y[0] + y[-1] + 4 * y[1:-1:2].sum() + 2 * y[2:-1:2].sum())


@pytest.mark.parametrize("model", ["gear8", "torsional2"])
@pytest.mark.parametrize("laws", [
    dict(),
    dict(drive="speed", speed_ripple=0.5, load="quadratic"),
    dict(drive="linear", drive_slope=40.0, load="linear", load_slope=30.0, Tdm=404.0),
])
def test_energy_balance(model, laws):
    # power in - power out - dissipation = dE/dt, integrated over 4 revolutions
    # (Simpson on 400 samples per mesh period) after a 20-revolution transient
    p = pair(model=model, rho1=0.0, rho2=0.0, er=0.0, stiffness="constant", mesh_damping="always", **laws)
    T1 = p.revolution_period
    n = 4 * p.z1 * 400
    te = 20 * T1 + 4 * T1 * np.arange(n + 1) / n
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DriftWarning)  # the linear laws balance 1 % above nominal
        tr = geardyn.simulate(p, te[-1], t_eval=te[:-1], rtol=1e-12)
    sel = tr.t >= te[0] - 1e-9 * T1
    t = tr.t[sel]
    assert len(t) == n + 1
    energy, p_in, p_out, diss = (a[sel] for a in (_energy_gear8 if model == "gear8" else _energy_torsional2)(p, tr))
    work_in = _simpson(p_in, t[1] - t[0])
    residual = energy[-1] - energy[0] - _simpson(p_in - p_out - diss, t[1] - t[0])
    # measured: |residual| / work_in at most 5.7e-15 over the six cases, while the
    # dissipated energy is 1e-7 (gear8) and 1.4e-9 (torsional2) of the input work
    assert abs(residual) < 3e-14 * abs(work_in), f"residual {residual:.3g} J of {work_in:.3g} J"
    assert _simpson(diss, t[1] - t[0]) > 1e-11 * abs(work_in)


# -- 3. drift detection ----------------------------------------------------------

def _old_start(p):
    x0 = geardyn.static_equilibrium(p)
    x0[len(x0) // 2:] = 0.0  # static equilibrium at rest: off the periodic rigid-body motion
    return x0


def test_drift_warning_fires_for_a_drifting_start():
    p = pair()
    with pytest.warns(DriftWarning, match=r"-1\.8 % off the nominal") as rec:
        tr = geardyn.simulate(p, revolutions=10, x0=_old_start(p), samples_per_mesh=2)
    assert len(rec) == 1
    # the measured mean speed: the forced rigid mode's T / (J w) offset, about 1.8 % slow
    assert tr.mean_speed_rpm == pytest.approx(785.6, abs=0.2)
    with pytest.warns(DriftWarning, match="steady state"):
        geardyn.steady_state(p, transient_revolutions=2, samples=4, x0=_old_start(p))


def test_no_drift_warning_for_the_seed_and_the_default_start():
    with warnings.catch_warnings():
        warnings.simplefilter("error", DriftWarning)
        for p in (geardyn.presets.zhou2015(), geardyn.presets.shen2dof(), pair()):
            tr = geardyn.simulate(p, revolutions=10, samples_per_mesh=2)
            assert abs(tr.mean_speed_rpm / p.speed_rpm - 1) < 1e-4
        ds = geardyn.sweep(pair(), "er", [1e-5, 2e-5], transient_revolutions=4, samples=4, workers=1)
    assert np.all(np.abs(ds["mean_speed_rpm"].values / 800.0 - 1) < 1e-4)


def test_sweep_warns_once_for_drifting_points():
    # torque-speed laws off their balance are refused before integration
    # (test_analyze_and_sweep_refuse_laws_that_balance_off_speed_rpm); a drift left
    # after that (e.g. by the losses) warns once for the whole sweep, worst point shown
    import xarray as xr

    from geardyn.sweep.spec import make_spec

    p = pair(load="quadratic")
    spec = make_spec(p, "er", [1e-5, 2e-5, 3e-5], transient_revolutions=4, samples=4)
    ds = xr.Dataset({"mean_speed_rpm": ("er", [800.0, 803.0, 801.0])}, coords={"er": [1e-5, 2e-5, 3e-5]})
    with pytest.warns(DriftWarning, match=r"sweep \(2 of 3 points.*\+0\.375 %") as rec:
        geardyn.analysis.drift.checked_sweep(p, spec, ds)
    assert len([r for r in rec if issubclass(r.category, DriftWarning)]) == 1
    # balanced at speed_rpm (Tlm = Tdm rb2 / rb1): no warning, the speed measured
    with warnings.catch_warnings():
        warnings.simplefilter("error", DriftWarning)
        ds = geardyn.sweep(p, "er", [1e-5, 2e-5], transient_revolutions=4, samples=4, workers=1)
    # measured: 3.9e-4 below nominal (the losses' drag on the flat quadratic balance)
    assert np.all(np.abs(ds["mean_speed_rpm"].values / 800.0 - 1) < 1e-3)


def test_cli_prints_the_drift_warning_as_one_line(capsys, tmp_path):
    rc = main(["simulate", "--preset", "zhou2015", "--set", "z2=40", "--set", "rb2=0.2", "--set", "m2=200",
               "--set", "J2=4", "--set", "Tlm=800", "--set", "Tlr=600", "--set", "load=quadratic",
               "--set", "Tdm=404", "--speed", "800", "--revolutions", "4", "--out", str(tmp_path / "run.nc")])
    assert rc == 0
    err = [line for line in capsys.readouterr().err.splitlines() if "drift" in line]
    assert len(err) == 1 and err[0].startswith("geardyn: warning: rigid-body drift")


# An unequal pair whose common excitation period (31 revolutions of gear 1) is
# longer than a short run: z1 = 25, z2 = 31.
UNEQUAL = ["--preset", "zhou2015", "--set", "z1=25", "--set", "z2=31", "--set", "rb2=0.124", "--set", "Tlr=372",
           "--speed", "1500"]
LINEAR_LAWS = ["--set", "load=linear", "--set", "load_slope=5", "--set", "drive=linear", "--set", "drive_slope=10"]


def unequal(**kw):
    return geardyn.presets.zhou2015().replace(z1=25, z2=31, rb2=0.124, Tlr=372.0, speed_rpm=1500.0, **kw)


def test_short_run_of_an_unequal_pair_measures_its_mean_speed():
    # 20 revolutions, shorter than the 31 of the common period: measured by the fit
    # of the rigid motion's harmonics, not NaN. Balanced (Tlm = Tdm rb2 / rb1 = 496):
    with warnings.catch_warnings():
        warnings.simplefilter("error", DriftWarning)
        tr = geardyn.simulate(unequal(Tlm=496.0), revolutions=20)
    # measured: 7.3e-7 relative
    assert abs(tr.mean_speed_rpm / 1500.0 - 1) < 3e-6
    # a start off the periodic rigid motion turns at a constant offset speed (no
    # torque-speed law damps the rigid mode): the 20-revolution fit equals the plain
    # measure over two whole common periods (62 revolutions)
    p = unequal(Tlm=496.0)
    runs = []
    for revs in (20, 62):
        with pytest.warns(DriftWarning):
            runs.append(geardyn.simulate(p, revolutions=revs, x0=_old_start(p)))
    short, whole = runs
    assert abs(whole.mean_speed_rpm / 1500.0 - 1) > 1e-3  # measured: -0.136 %
    # measured: 1.2e-6 relative (the plain mean over the 20 revolutions: 4.8e-5)
    assert short.mean_speed_rpm == pytest.approx(whole.mean_speed_rpm, rel=1e-5)
    # under one revolution of the slower gear there is nothing to fit: NaN (documented)
    assert math.isnan(geardyn.simulate(unequal(Tlm=496.0), revolutions=1).mean_speed_rpm)


def test_short_run_drift_of_torque_speed_laws_is_reported(capsys, tmp_path):
    # the report's run: the laws balance 4 % slow; 20 revolutions after a transient of 20
    rc = main(["simulate", *UNEQUAL, "--set", "Tlm=600", *LINEAR_LAWS, "--transient", "20", "--revolutions", "20",
               "--out", str(tmp_path / "u7.nc")])
    assert rc == 0
    err = [line for line in capsys.readouterr().err.splitlines() if "drift" in line]
    assert len(err) == 1 and "set Tlm=496" in err[0] and "simulate" in err[0]
    p = unequal(Tlm=600.0, load="linear", load_slope=5.0, drive="linear", drive_slope=10.0)
    with pytest.warns(DriftWarning, match="set Tlm=496"):
        tr = geardyn.simulate(p, revolutions=20, transient_revolutions=20)
    th = tr["th1"]
    plain = 1 + (th[-1] - th[0]) / (p.w1 * (tr.t[-1] - tr.t[0]))
    # the fit agrees with the plain mean over the window (biased by the rigid
    # oscillation); measured: 1.7e-5 apart, both -4.03 %
    assert tr.mean_speed_rpm / 1500.0 == pytest.approx(plain, abs=1e-4)
    # and with the analytic balance of the laws; measured: 6.8e-8 relative
    assert tr.mean_speed_rpm == pytest.approx(geardyn.operating_point(p), rel=5e-7)


def test_analyze_and_sweep_refuse_laws_that_balance_off_speed_rpm(capsys, tmp_path):
    # the report's run (shortened: the refusal comes before any integration)
    args = [*UNEQUAL, "--set", "Tlm=700", "--set", "drive=linear", "--set", "drive_slope=40", "--set", "load=quadratic"]
    rc = main(["analyze", *args, "--transient", "1e6", "--samples", "50", "--lyapunov-periods", "20",
               "--out", str(tmp_path / "ua")])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].count("analyze refused") == 1 and "set Tlm=496 " in err[0]
    assert not (tmp_path / "ua").exists()
    p = unequal(Tlm=700.0, drive="linear", drive_slope=40.0, load="quadratic")
    with pytest.raises(geardyn.ParameterError, match=r"analyze refused .* set Tlm=496 "):
        geardyn.analyze(p, transient_revolutions=1e6)
    with pytest.raises(geardyn.ParameterError, match=r"sweep \(point Tlm=700\) refused \(rigid-body drift\): .* set Tlm=496 "):
        geardyn.sweep(p, "Tlm", [496.0, 700.0], transient_revolutions=1e6, workers=1)
    # the advice converges in one step: the laws balance exactly at speed_rpm there
    q = p.replace(Tlm=geardyn.analysis.drift.balancing_load_torque(p))
    assert geardyn.operating_point(q) == pytest.approx(1500.0, rel=1e-12)
    assert geardyn.analysis.drift.off_operating_point(q) is None
    with warnings.catch_warnings():
        warnings.simplefilter("error", DriftWarning)
        an = geardyn.analyze(q, transient_revolutions=20, samples=8, lyapunov_periods=0)
    # measured: 1.3e-4 relative (the losses' drag on the quadratic load)
    assert abs(an.steady.mean_speed_rpm / 1500.0 - 1) < 5e-4
