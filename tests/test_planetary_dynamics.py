"""The dynamic planetary stage (docs/systems.md, "Planetary stages") against independent
references: the static operating point against a numpy solve of the modal model's
`K x = F` and the load sharing among the planets; the frequencies of a free vibration
against `geardyn.modes`; the mesh phases of Parker & Lin (2004) read from the recorded
stiffness and transmission error; contact loss at light load; the observables named
after the stage's elements; analyze, sweep and periodic orbits on a stage.

The Jacobian against differences, the energy of an undamped stage and the events of
contact loss per mesh are tested in the core (crates/geardyn-core/src/train/planetary_tests.rs).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn import ParameterError
from geardyn.analysis.response import static_mesh_forces, unloaded_note
from geardyn.cli import main
from geardyn.model import compiled

ALPHA = 24.6  # deg, both meshes
ZS, ZP, ZR = 20, 31, 82  # z_s / 3 and z_r / 3 not integers: the planets' meshes out of phase
RP = 0.036  # m, planet base radius
RS, RR = RP * ZS / ZP, RP * ZR / ZP
RC = (RS + RP) / math.cos(math.radians(ALPHA))
KM, KB = 5e8, 1e8  # N/m
RATIO = (ZS + ZR) / ZS  # w_sun / w_carrier, ring held


def stage(angles=None, mesh=None, damped=True, n=3):
    c = 500.0 if damped else 0.0
    mesh = {"km": KM, "pressure_angle_deg": ALPHA, **(mesh or {})}
    st = {
        "name": "st", "planets": n,
        "sun": {"mass": 0.4, "J": 0.39 * RS**2, "base_radius": RS, "teeth": ZS, "kx": KB, "ky": KB, "cx": c, "cy": c},
        "ring": {"mass": 2.35, "J": 3.0 * RR**2, "base_radius": RR, "teeth": ZR, "kx": KB, "ky": KB,
                 "kt": 1e9 * RR**2, "cx": c, "cy": c, "ct": c / 5},
        "carrier": {"mass": 5.43, "J": 6.29 * RC**2, "radius": RC, "kx": KB, "ky": 1.3 * KB, "cx": c, "cy": c},
        "planet": {"mass": 0.66, "J": 0.61 * RP**2, "base_radius": RP, "teeth": ZP, "k": KB, "cr": c, "ct": c},
        "sun_planet": dict(mesh), "ring_planet": dict(mesh),
        # a lumped model: the unequal spacings studied here are not assembly angles of these teeth
        "layout_check": False,
    }
    if angles is not None:
        st["planet_angles_deg"] = angles
    return st


def system(tq=200.0, damped=True, **kw) -> geardyn.System:
    """input rotor -shaft- carrier; sun -shaft- output rotor; torque tq in, its balance out."""
    c = 20.0 if damped else 0.0
    return geardyn.System.from_dict({
        "planetary": [stage(damped=damped, **kw)],
        "body": [{"name": "input", "kind": "rotor", "J": 0.3}, {"name": "output", "kind": "rotor", "J": 0.02}],
        "shaft": [{"body_a": "input", "body_b": "st_carrier", "kt": 2e5, "ct": c},
                  {"body_a": "st_sun", "body_b": "output", "kt": 3e4, "ct": c / 4}],
        "torque": [{"body": "input", "mean": tq}, {"body": "output", "mean": -tq / RATIO}],
        "speed": {"body": "st_carrier", "rpm": 300.0},
    })


def mesh_names(kind, n=3):
    return [f"planetary[0].{kind}[{k}]" for k in range(n)]


def sun_planet_forces(s, x):
    """The sun-planet mesh forces at state x (N; positive: the driven sun lags, delta < 0)."""
    names = list(compiled(s).info()["observable_names"])
    obs = compiled(s).observe(np.array([0.0]), x[None, :])[0]
    return -np.array([obs[names.index(f"mesh_force[{m}]")] for m in mesh_names("sun_planet")])


def test_a_stage_simulates_with_its_mesh_observables_named_after_its_elements():
    s = system(mesh={"stiffness": "harmonic", "k_amp": 0.2, "b": 1e-5, "cm": 300.0, "er": 1e-6})
    assert s.n_meshes == 6
    r = geardyn.simulate(s, revolutions=0.5)
    for q in ("delta", "delta_dot", "mesh_force", "stiffness", "ste"):
        for name in mesh_names("sun_planet") + mesh_names("ring_planet"):
            assert f"{q}[{name}]" in r.observable_names
    assert r.mesh_force.shape == (len(r.t), 6)
    # a stage mesh's channel pairs with its rate (phase portraits) and reads as a mesh in labels
    from geardyn.analysis.analyze import velocity_of
    from geardyn.plot.style import symbol
    assert velocity_of(s, "delta[planetary[0].ring_planet[2]]") == "delta_dot[planetary[0].ring_planet[2]]"
    assert symbol("mesh_force[planetary[0].sun_planet[1]]").startswith("mesh planetary[0].sun_planet[1]")
    assert np.all(np.isfinite(r.x))
    # mesh frequency z_r w_c relative to the carrier (ring held)
    assert s.mesh_period == pytest.approx(60.0 / (300.0 * ZR), rel=1e-14)


def test_static_operating_point_is_the_modal_models_linear_solve_and_shares_the_load():
    """geardyn's static equilibrium against numpy: K x = F with the modal model's K,
    the carrier's rotation pinned (the rigid rotation), F the mean torques."""
    tq = 200.0
    for angles, equal in ((None, True), ([0.0, 100.0, 235.0], False)):
        s = system(tq, angles=angles)
        x = geardyn.static_equilibrium(s)
        lin = compiled(s).linearization()
        k, labels = np.asarray(lin["K"]), list(lin["labels"])
        n = len(labels)
        f = np.zeros(n)
        f[labels.index("input.th")] = tq
        f[labels.index("output.th")] = -tq / RATIO
        keep = [i for i in range(n) if labels[i] != "st_carrier.th"]
        want = np.zeros(n)
        want[keep] = np.linalg.solve(k[np.ix_(keep, keep)], f[keep])
        err = np.max(np.abs(x[:n] - want)) / np.max(np.abs(want))
        # measured 5.7e-16 and 2.3e-15
        assert err < 2e-14, err
        sun = sun_planet_forces(s, x)
        # the sun's load torque tq / ratio over its base radius, shared by the planets
        assert sun.sum() == pytest.approx(tq / RATIO / RS, rel=1e-12)
        spread = np.max(np.abs(sun / sun.mean() - 1.0))
        if equal:
            assert spread < 2e-14, spread  # measured 2.4e-15: each planet carries 1/N
        else:
            assert spread > 0.05, spread  # measured 0.12: unequal spacing shares unequally


def test_a_planet_position_error_breaks_the_equal_load_sharing():
    base = geardyn.static_equilibrium(system(200.0, angles=[0.0, 120.0, 240.0]))
    s = system(200.0, angles=[0.0, 120.5, 240.0])
    x = geardyn.static_equilibrium(s)
    sun = sun_planet_forces(s, x)
    assert np.all(sun > 0) and base.shape == x.shape
    spread = np.max(np.abs(sun / sun.mean() - 1.0))
    # measured 3.4e-3 for a 0.5 degree error
    assert spread > 1e-3, spread


def test_free_vibration_frequencies_equal_the_modal_frequencies():
    """Undamped, constant stiffness, no backlash, no transmission error: the motion from
    the operating point displaced along a few modes; each modal coordinate of the time
    response oscillates at a frequency read from its zero crossings, against the
    eigenvalues of `geardyn.modes`."""
    s = system(200.0, damped=False, angles=[0.0, 115.0, 235.0])
    m = geardyn.modes(s)
    x0 = geardyn.static_equilibrium(s)
    n = len(m.dofs)
    lin = compiled(s).linearization()
    mass = np.asarray(lin["M"])
    f = np.asarray(m.frequencies_hz)
    picks = [1, 4, 9, 14]  # the first elastic mode and three higher ones (all distinct)
    start = x0.copy()
    scale = 1e-7  # m-sized modal displacement: small against the static mesh deflections
    for i in picks:
        start[:n] += scale * m.shapes[:, i] / np.max(np.abs(m.shapes[:, i]))
    periods = 30.0
    t_end = periods / f[picks[0]]
    r = geardyn.simulate(s, x0=start, t_end=t_end, rtol=1e-11)
    q = r.x[:, :n] - x0[:n]
    got = []
    for i in picks:
        p = q @ (mass @ m.shapes[:, i])  # the modal coordinate (shapes are mass-normalised)
        sgn = np.signbit(p)
        k = np.nonzero(sgn[1:] != sgn[:-1])[0]
        tz = r.t[k] - p[k] * (r.t[k + 1] - r.t[k]) / (p[k + 1] - p[k])  # linear interpolation
        got.append((len(tz) - 1) / (2.0 * (tz[-1] - tz[0])))
    rel = np.abs(np.array(got) / f[picks] - 1.0)
    # measured 4.7e-10, 1.4e-7, 1.4e-7, 1.7e-5 (135 to 6948 Hz; the zero crossings of a sampled
    # sine interpolated linearly, 3 samples per period of the highest)
    assert np.all(rel < 1e-4), (got, f[picks], rel)


def _phase(t, y, w):
    """Phase theta of y = a + b cos(w t + theta) over whole periods (least squares)."""
    a = np.column_stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)])
    c = np.linalg.lstsq(a, y, rcond=None)[0]
    return math.atan2(-c[2], c[1])


@pytest.mark.parametrize("angles", [None, [0.0, 100.0, 235.0]])
def test_mesh_phases_follow_the_tooth_counts_and_planet_angles(angles):
    """Parker & Lin (2004): the sun-planet mesh of planet n has the stiffness of a mesh at
    planet angle 0 delayed by gamma_sn = z_s psi_n / (2 pi) mesh periods, the ring-planet
    mesh by gamma_rn = -z_r psi_n / (2 pi) + gamma_rs (ring held, psi_n in the carrier's
    sense); read here from the recorded stiffness and transmission error."""
    gamma_rs = 0.15
    mesh = {"stiffness": "harmonic", "k_amp": 0.1, "phi_k": 0.4, "er": 1e-7, "phi_m": -0.3}
    s = system(200.0, angles=angles, mesh=mesh)
    d = s.to_dict()
    d["planetary"][0]["gamma_rs"] = gamma_rs
    s = geardyn.System.from_dict(d)
    tm = s.mesh_period
    wm = 2 * math.pi / tm
    r = geardyn.simulate(s, t_end=5 * tm)
    psi = np.radians(angles if angles is not None else [0.0, 120.0, 240.0])
    for kind, z, extra in (("sun_planet", ZS, 0.0), ("ring_planet", -ZR, gamma_rs)):
        for n in range(3):
            gamma = z * psi[n] / (2 * math.pi) + extra
            name = f"planetary[0].{kind}[{n}]"
            # a delay by gamma T_m lowers the phase of cos(w t + theta) by 2 pi gamma
            for q, base in (("stiffness", 0.4), ("ste", -0.3 - math.pi / 2)):
                got = _phase(r.t, r[f"{q}[{name}]"], wm)
                err = (got - (base - 2 * math.pi * gamma) + math.pi) % (2 * math.pi) - math.pi
                # measured worst 9.6e-14 rad (a least-squares fit of an exact harmonic)
                assert abs(err) < 1e-12, (kind, n, q, err)


def test_a_lightly_loaded_stage_under_large_transmission_error_loses_contact():
    s = system(5.0, mesh={"b": 1e-5, "er": 3e-5, "cm": 300.0})
    r = geardyn.simulate(s, revolutions=0.2)
    assert r.stats["contact_losses"] > 6 and r.stats["impacts"] > 6, r.stats
    assert r.stats["events"] >= r.stats["contact_losses"] + r.stats["impacts"] - 6
    # contact is lost on every mesh: |delta| < b somewhere on each
    d = r.delta
    assert np.all(np.min(np.abs(d), axis=0) < 1e-5)


def test_periodic_orbit_lyapunov_and_sweep_run_on_a_stage():
    s = system(200.0, mesh={"stiffness": "harmonic", "k_amp": 0.2, "cm": 800.0, "er": 2e-6})
    po = geardyn.periodic_orbit(s)
    assert po.period == pytest.approx(s.mesh_period, rel=1e-14)
    # a lightly excited, damped, preloaded stage: a stable period-1 orbit
    mu = np.max(np.abs(po.multipliers))
    assert mu < 1.0
    # its largest Lyapunov exponent (tangent vectors from the stage's Jacobian) against the
    # orbit's largest Floquet multiplier, ln|mu| / T: two computations of the same rate
    lam = geardyn.lyapunov(s, x0=po.x0, transient_revolutions=0.0, periods=100).exponents[0]
    lam2 = geardyn.lyapunov(s, x0=po.x0, transient_revolutions=0.0, periods=200).exponents[0]
    want = math.log(mu) / po.period
    # measured 0.178 relative after 100 periods, 0.084 after 200 (a complex pair: the single tangent
    # vector's estimate converges as 1 / periods), and the 1 / periods extrapolation 2 lam(200) - lam(100)
    # within 0.010
    assert lam == pytest.approx(want, rel=0.25), (lam, want)
    assert lam2 == pytest.approx(want, rel=0.12), (lam2, want)
    assert 2 * lam2 - lam == pytest.approx(want, rel=0.03), (lam, lam2, want)
    sw = geardyn.sweep(s, "planetary.0.ring_planet.er", [1e-6, 2e-6], transient_revolutions=1.0, samples=4,
                       workers=1, progress=False)
    assert bool(np.all(sw["done"].values)) and list(sw["error"].values) == ["", ""]


def test_a_stage_mesh_table_shape_is_refused_clearly():
    # the core takes a table; a description has no gear geometry for a stage's meshes yet
    with pytest.raises(ParameterError, match=r"planetary\[0\]\.sun_planet\.stiffness' = 'table'"):
        system(mesh={"stiffness": "table"})


def test_the_fundamental_matrix_of_a_stage_losing_contact_matches_the_flow():
    # a stage crossing contact events under a time-varying transmission error (e_r = 3e-5 m, b = 1e-5 m,
    # light load): the fundamental matrix (variational equations with each mesh's saltation, whose
    # switching rate carries -e'(t)) against central differences of the flow over one mesh period
    from geardyn.model import model_info

    s = system(5.0, mesh={"b": 1e-5, "er": 3e-5, "cm": 300.0})
    m = compiled(s)
    x0 = np.asarray(geardyn.static_equilibrium(s))
    tm = s.mesh_period
    _, xt, _ = m.integrate_dop853(x0, 0.0, 20 * tm, rtol=1e-12, t_eval=np.array([20 * tm]), max_outputs=4)
    x0, t0 = np.ascontiguousarray(xt[-1]), 20 * tm
    r = m.flow_map(x0, t0, tm)
    events = np.asarray(r["event_mesh"])
    assert len(set(events.tolist())) == 6 and len(events) >= 20, events
    assert {"impact", "contact_loss"} <= set(r["event_kind"])
    sc = np.asarray(model_info(s)["state_scale"])
    rng = np.random.default_rng(7)
    vs = [sc * rng.standard_normal(len(x0)) for _ in range(2)]

    def worst(h):
        """The largest difference, in state scales, of central differences at step h from phi v."""
        out = 0.0
        for v in vs:
            fd = (m.flow_map(x0 + h * v, t0, tm)["x"] - m.flow_map(x0 - h * v, t0, tm)["x"]) / (2 * h)
            out = max(out, float(np.max(np.abs(r["phi"] @ v - fd) / sc)))
        return out

    # the differences converge to phi v as h^2 across the 84 events (measured 5.6e-3 at h = 1e-5,
    # 5.1e-4 at 3e-6, 5.8e-5 at 1e-6; round-off takes over below, 2.3e-4 at 1e-7)
    coarse, fine = worst(3e-6), worst(1e-6)
    assert fine < 2e-4 and coarse / fine > 5, (coarse, fine)


def test_a_stage_that_nothing_loads_is_said_to_be_unloaded(tmp_path, capsys):
    # examples/planetary_stage.toml has no torque (a file for geardyn modes): every mesh's static
    # force is 0 and the motion a free rotation; simulate says so. Its geometry variant is loaded
    # (a torque: static mesh forces of about 550 N) and gets no note
    examples = Path(__file__).resolve().parents[1] / "examples"
    free = geardyn.load_system(examples / "planetary_stage.toml")
    run = geardyn.simulate(free, revolutions=0.2)
    assert np.all(static_mesh_forces(free) == 0.0) and "nothing loads this system" in unloaded_note(free, run.mesh_force)
    # an excitation without a load (a sun-planet transmission error) moves the meshes: no note
    # (26 N of mesh force over 0.2 revolutions, measured)
    excited = free.replace({"planetary.0.sun_planet.er": 5e-6})
    moved = geardyn.simulate(excited, revolutions=0.2)
    assert np.abs(moved.mesh_force).max() > 1.0 and unloaded_note(excited, moved.mesh_force) == ""
    loaded = geardyn.load_system(examples / "planetary_stage_geometry.toml")
    assert np.all(np.abs(static_mesh_forces(loaded)) > 100.0) and unloaded_note(loaded, np.zeros(3)) == ""
    assert unloaded_note(geardyn.presets.zhou2015(), np.zeros(3)) == ""
    assert main(["simulate", "--system", str(examples / "planetary_stage.toml"), "--revolutions", "0.2", "--quiet"]) == 0
    assert "note: nothing loads this system" in capsys.readouterr().out
    assert main(["analyze", "--system", str(examples / "planetary_stage.toml"), "--samples", "20", "--lyapunov-periods",
                 "0", "--quiet", "--out", str(tmp_path / "an")]) == 0
    assert "note: nothing loads this system" in capsys.readouterr().out
