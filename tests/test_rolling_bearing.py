"""Rolling-element bearings (`[[bearing]] kind = "ball" | "roller"`, docs/model.md,
"Rolling-element bearings") through TOML/dict systems: the static load-deflection against
the load distribution of Harris & Kotzalas (the discrete sum over the element angles solved
independently, and the load-distribution integral for many elements), the varying-compliance
frequency of a loaded bearing in a run's spectrum, the small-perturbation response against a
linear bearing of the linearized stiffness, the fault frequencies, every new key's errors,
and the example system under `geardyn analyze` and a speed sweep."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq, fsolve

import geardyn
from geardyn import ParameterError
from geardyn.system import System, load_system

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "pair_ball_bearings.toml"
G = 9.81


def rotor_on_bearing(mass: float, *, kind: str = "ball", z: int = 8, clearance: float = 2e-5, k: float = 5e9,
                     pitch: float = 0.04, element: float = 0.01, rpm: float = 600.0, damping: float = 200.0,
                     **extra) -> System:
    """One lateral rotor on one rolling bearing under its weight (a pure radial load along -y)."""
    bearing = {"body": "rotor", "kind": kind, "elements": z, "pitch_diameter": pitch, "element_diameter": element,
               "clearance": clearance, "contact_stiffness": k, "cx": damping, "cy": damping, **extra}
    return System.from_dict({
        "speed": {"body": "rotor", "rpm": rpm},
        "body": [{"name": "rotor", "kind": "rotor", "J": 0.05, "mass": mass, "lateral": True}],
        "bearing": [bearing],
    })


def element_sum(x: float, y: float, z: int, clearance: float, k: float, n: float) -> tuple[float, float, int]:
    """The contact forces sum_j K delta_j^n (cos, sin) at the centre (x, y), element j at 2 pi j / Z."""
    th = 2 * np.pi * np.arange(z) / z
    d = x * np.cos(th) + y * np.sin(th) - clearance / 2
    f = np.where(d > 0, k * np.clip(d, 0, None) ** n, 0.0)
    return float(np.sum(f * np.cos(th))), float(np.sum(f * np.sin(th))), int(np.sum(d > 0))


def static_centre(s: System) -> tuple[float, float]:
    x = np.asarray(s.core_model().static_equilibrium())
    names = list(s.core_model().info()["state_names"])
    return float(x[names.index("rotor.x")]), float(x[names.index("rotor.y")])


@pytest.mark.parametrize("kind,k,clearance,mass", [("ball", 5e9, 0.0, 50.0), ("ball", 5e9, 2e-5, 50.0),
                                                    ("ball", 5e9, 4e-5, 800.0), ("roller", 3e8, 3e-5, 300.0)])
def test_static_deflection_is_the_discrete_load_distribution(kind, k, clearance, mass):
    # Z = 8: an element straight below the centre and the angles symmetric about y, so the
    # centre sinks straight down by delta_r with m g = sum_j K (delta_r sin(-th_j) - c/2)^n sin(-th_j)
    # over the loaded elements (Harris & Kotzalas' load distribution with diametral clearance P_d = c)
    n = 1.5 if kind == "ball" else 10 / 9
    s = rotor_on_bearing(mass, kind=kind, k=k, clearance=clearance)
    x, y = static_centre(s)
    want = brentq(lambda d: -element_sum(0.0, -d, 8, clearance, k, n)[1] - mass * G, clearance / 2, 1e-2,
                  xtol=1e-18, rtol=1e-15)
    loaded = element_sum(0.0, -want, 8, clearance, k, n)[2]
    print(f"{kind} c = {clearance:g} m, m = {mass} kg: sinks {-y:.9e} m (brentq {want:.9e}, rel "
          f"{abs(-y - want) / want:.1e}), {loaded} loaded")
    # measured: <= 1.4e-14 relative
    assert abs(-y - want) < 1e-12 * want
    assert abs(x) < 1e-12 * want
    if clearance > 0:  # (without clearance the elements at 0 and 180 degrees touch at zero deflection)
        assert element_sum(x, y, 8, clearance, k, n)[2] == loaded == 3


def test_an_odd_number_of_elements_shifts_the_centre_sideways_as_the_discrete_balance_says():
    # Z = 9: the angles are not symmetric about y; the centre moves in x too (both
    # components of the balance solved by fsolve)
    k, c, m = 5e9, 2e-5, 80.0
    s = rotor_on_bearing(m, z=9, k=k, clearance=c)
    x, y = static_centre(s)

    def residual(q):
        fx, fy, _ = element_sum(q[0] * 1e-5, q[1] * 1e-5, 9, c, k, 1.5)
        return [fx / (m * G), (fy + m * G) / (m * G)]

    qx, qy = fsolve(residual, [0.0, -3.0], xtol=1e-15)
    print(f"Z = 9: centre ({x:.6e}, {y:.9e}) m, fsolve ({qx * 1e-5:.6e}, {qy * 1e-5:.9e})")
    assert x != 0.0
    # measured: 2e-12 and 1e-15 of |y| (fsolve's tolerance)
    assert abs(x - qx * 1e-5) < 1e-9 * abs(y)
    assert abs(y - qy * 1e-5) < 1e-9 * abs(y)


def test_many_elements_approach_the_load_distribution_integral():
    # Harris & Kotzalas: F_r = Z K delta_max^n J_r(eps), delta_max = delta_r - P_d/2,
    # J_r = 1/(2 pi) int_{-psi_l}^{psi_l} (1 - (1 - cos psi)/(2 eps))^n cos psi dpsi,
    # eps = (1 - P_d / (2 delta_r)) / 2; for Z = 60 the discrete sum is close to it
    k, c, z = 2e9, 1e-5, 60
    for m in (200.0, 2000.0):
        s = rotor_on_bearing(m, z=z, k=k, clearance=c, pitch=0.3, element=0.01)
        _, y = static_centre(s)
        dr = -y

        def load(dr: float) -> float:
            eps = 0.5 * (1 - c / (2 * dr))
            psi_l = math.acos(min(1.0, c / (2 * dr)))
            jr = 2 * quad(lambda p: max(0.0, 1 - (1 - math.cos(p)) / (2 * eps)) ** 1.5 * math.cos(p), 0.0, psi_l,
                          epsabs=0, epsrel=1e-9, limit=200)[0] / (2 * math.pi)
            return z * k * (dr - c / 2) ** 1.5 * jr

        want = brentq(lambda d: load(d) - m * G, 2 * c, 1e-3, xtol=1e-18, rtol=1e-15)
        print(f"Z = {z}, m = {m}: delta_r {dr:.6e} m, integral {want:.6e}, rel {abs(dr - want) / want:.1e}")
        # the discrete sum against the integral: measured 4.8e-7 and 1.0e-6 (the sum's quadrature
        # error of the integrand's kink at the loaded zone's edge)
        assert abs(dr - want) < 5e-6 * want


def test_a_loaded_bearing_vibrates_at_the_ball_pass_frequency():
    # 600 r/min: f_i = 10 Hz, d/D = 0.25: the cage at 3.75 Hz, 8 balls pass the load at 30 Hz
    s = rotor_on_bearing(30.0, rpm=600.0, damping=2000.0)
    bf = s.bearing_frequencies()["bearing[0]"]
    assert bf["BPFO"] == pytest.approx(30.0, rel=1e-12)
    assert s.excitation_period == pytest.approx(1 / 30.0, rel=1e-12)
    period = 1 / 30.0
    t_eval = np.arange(20 * 64, 60 * 64) * period / 64
    tr = geardyn.simulate(s, 60 * period, t_eval=t_eval)
    keep = np.isin(tr.t, t_eval)
    y = tr["rotor.y"][keep]
    assert len(y) == len(t_eval)
    f = np.fft.rfftfreq(len(y), d=period / 64)
    a = np.abs(np.fft.rfft(y - np.mean(y)))
    peak = f[1 + np.argmax(a[1:])]
    print(f"y spectrum peak {peak} Hz (BPFO {bf['BPFO']} Hz), y mean {np.mean(y):.4e} m, "
          f"ripple {np.ptp(y):.2e} m, force {np.mean(tr['bearing_force_y[0]']):.2f} N")
    assert peak == pytest.approx(30.0, abs=1e-9)
    # the mean bearing load carries the weight
    assert np.mean(tr["bearing_force_y[0]"][keep]) == pytest.approx(-30.0 * G, rel=1e-3)


def test_small_perturbations_are_those_of_the_linear_bearing_of_the_tangent_stiffness():
    # no clearance, a heavy load: about the static point the bearing is its tangent stiffness to
    # first order in the perturbation; the difference of the responses is second order (halving
    # the amplitude halves it relative to the response). The run starts where the cage has turned
    # half an element spacing (t0 = (pi/8) / w_c at 0.1 r/min, the cage still over the run): the
    # elements sit at 22.5 + 45 k degrees, none at zero deflection (at cage angle 0 the elements
    # at 0 and 180 degrees would touch at zero load, a non-analytic K |x|^1.5 term). The static
    # point and the tangent there are computed here from the element sum (brentq).
    m, k, n = 400.0, 5e9, 1.5
    s = rotor_on_bearing(m, clearance=0.0, rpm=0.1, damping=500.0, k=k)
    w_c = 0.375 * 2 * np.pi * 0.1 / 60
    t0 = (np.pi / 8) / w_c
    th = np.pi / 8 + 2 * np.pi * np.arange(8) / 8
    y0 = -brentq(lambda e: np.sum(k * np.clip(-e * np.sin(th), 0, None) ** n * -np.sin(th)) - m * G, 1e-9, 1e-2,
                 xtol=1e-18, rtol=1e-15)
    d = np.clip(y0 * np.sin(th), 0, None)
    kt = n * k * d ** (n - 1)
    kxx, kyy = float(np.sum(kt * np.cos(th) ** 2)), float(np.sum(kt * np.sin(th) ** 2))
    linear = System.from_dict({
        "speed": {"body": "rotor", "rpm": 0.1},
        "body": [{"name": "rotor", "kind": "rotor", "J": 0.05, "mass": m, "lateral": True}],
        "bearing": [{"body": "rotor", "kx": kxx, "ky": kyy, "cx": 500.0, "cy": 500.0}],
    })
    names = list(s.core_model().info()["state_names"])
    half = len(names) // 2
    ix, iy = names.index("rotor.x"), names.index("rotor.y")
    t = t0 + np.linspace(0.0, 0.02, 201)
    errs = []
    for amp in (1e-3, 5e-4, 2.5e-4):  # m/s: displacements of about amp / w, w = 500 rad/s (y0 = -5.7e-5 m)
        dev = []
        for sys_, base in ((s, (0.0, y0)), (linear, (0.0, -m * G / kyy))):
            x0 = np.zeros(len(names))
            x0[ix], x0[iy] = base
            x0[half + ix] += 0.3 * amp
            x0[half + iy] += amp
            tr = geardyn.simulate(sys_, t[-1], x0=x0, t0=t0, t_eval=t, rtol=1e-12)
            keep = np.isin(tr.t, t)
            dev.append(np.column_stack([tr["rotor.x"][keep] - base[0], tr["rotor.y"][keep] - base[1]]))
        errs.append(np.max(np.abs(dev[0] - dev[1])) / np.max(np.abs(dev[1])))
    orders = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    print(f"static y {y0:.6e} m, tangent ({kxx:.4e}, {kyy:.4e}) N/m; relative difference to the linear bearing "
          f"{errs}, orders {orders}")
    # measured: relative differences 1.28e-2, 6.33e-3, 3.15e-3, orders 1.011 and 1.006
    assert all(0.97 < o < 1.05 for o in orders), orders
    assert errs[-1] < 5e-3


def test_fault_frequencies_follow_the_kinematics_with_a_contact_angle():
    s = rotor_on_bearing(10.0, z=9, pitch=0.05, element=0.01, rpm=1500.0, contact_angle_deg=60.0)
    f = s.bearing_frequencies()["bearing[0]"]
    g = 0.2 * 0.5  # d/D cos(60 deg)
    fi = 25.0
    want = {"f_i": fi, "FTF": fi / 2 * (1 - g), "BPFO": 9 * fi / 2 * (1 - g), "BPFI": 9 * fi / 2 * (1 + g),
            "BSF": 0.05 / 0.02 * fi * (1 - g * g)}
    for key, v in want.items():
        assert f[key] == pytest.approx(v, rel=1e-12), key
    assert rotor_on_bearing(10.0).bearing_frequencies()["bearing[0]"]["BPFO"] == pytest.approx(8 * 10 * 0.375)
    text = s.describe()
    assert "bearing[0] frequencies (Hz): f_i 25, f_o 0, FTF 11.25, BPFO 101.25, BPFI 123.75, BSF 61.875" in text, text
    assert "frequencies" not in load_system(ROOT / "examples" / "two_stage.toml").describe()


def _message(**changes) -> str:
    base = {"body": "rotor", "kind": "ball", "elements": 8, "pitch_diameter": 0.04, "element_diameter": 0.01,
            "clearance": 2e-5, "contact_stiffness": 5e9}
    base.update(changes)
    base = {k: v for k, v in base.items() if v is not None}
    with pytest.raises(ParameterError) as e:
        s = System.from_dict({"speed": {"body": "rotor", "rpm": 600.0},
                              "body": [{"name": "rotor", "kind": "rotor", "J": 0.05, "mass": 5.0, "lateral": True}],
                              "bearing": [base]})
        s.core_model()
    return str(e.value)


@pytest.mark.parametrize("changes,words", [
    ({"kind": "needle"}, ["bearing[0].kind", "needle", "linear", "ball", "roller"]),
    ({"elements": 2}, ["bearing[0].elements", "2", ">= 3"]),
    ({"elements": 61}, ["bearing[0].elements", "61", "60"]),
    ({"elements": 8.5}, ["bearing[0].elements", "8.5", "integer"]),
    ({"elements": None}, ["bearing[0].elements", "missing", "ball"]),
    ({"pitch_diameter": -0.04}, ["bearing[0].pitch_diameter", "-0.04", "> 0"]),
    ({"pitch_diameter": None}, ["bearing[0].pitch_diameter", "missing"]),
    ({"element_diameter": 0.05}, ["bearing[0].element_diameter", "0.05", "pitch_diameter"]),
    ({"element_diameter": None}, ["bearing[0].element_diameter", "missing"]),
    ({"contact_angle_deg": 90.0}, ["bearing[0].contact_angle_deg", "90", "< 90"]),
    ({"contact_angle_deg": -1.0}, ["bearing[0].contact_angle_deg", "-1", ">= 0"]),
    ({"clearance": -1e-6}, ["bearing[0].clearance", "-1e-06", ">= 0"]),
    ({"clearance": 0.1}, ["bearing[0].clearance", "0.1", "0.01"]),
    ({"contact_stiffness": 0.0}, ["bearing[0].contact_stiffness", "0", "> 0"]),
    ({"kind": "roller", "contact_stiffness": None}, ["bearing[0].contact_stiffness", "missing", "roller_length"]),
    ({"kx": 1e8}, ["bearing[0].kx", "1", "kind = 'linear'"]),
    ({"kind": "linear", "kx": 1e8, "ky": 1e8}, ["bearing[0].elements", "8", "kind = 'ball' or 'roller'"]),
    ({"kind": "linear", "elements": None, "pitch_diameter": None, "element_diameter": None, "clearance": None,
      "contact_stiffness": None}, ["bearing[0].kx", "missing"]),
])
def test_bad_keys_name_the_field_the_value_and_what_is_allowed(changes, words):
    msg = _message(**changes)
    print(msg)
    for w in words:
        assert w in msg, (w, msg)


def test_a_ball_pass_without_a_common_period_needs_the_poincare_period():
    s = rotor_on_bearing(10.0, pitch=0.05, element=0.05 * 0.2113)
    with pytest.raises(ParameterError) as e:
        s.core_model()
    msg = str(e.value)
    print(msg)
    assert "poincare_period" in msg and "bearing[0]" in msg and "Hz" in msg
    assert s.replace(poincare_period=0.01).excitation_period == 0.01


def test_a_linear_bearing_record_is_unchanged():
    # the default kind: the record the core gets is the linear bearing's, as before
    s = load_system(ROOT / "examples" / "two_stage.toml")
    for b in s.core_dict()["bearings"]:
        assert set(b) == {"body", "kx", "ky", "cx", "cy"}
    assert all(b["kind"] == "linear" for b in s.to_dict()["bearing"])


def test_the_response_measures_count_a_rolling_bearings_contact_force():
    # a heavily damped rotor under its weight: the bearing force is the weight with the small
    # ball-pass ripple; the measures add the contact observables to the dampers' force (without
    # them the RMS would be the dampers' alone, near 0)
    from geardyn.analysis import response
    m = 30.0
    s = rotor_on_bearing(m, rpm=600.0, damping=2000.0)
    lay = response.layout(s)
    assert lay.bearings[0].contact == ("bearing_force_x[0]", "bearing_force_y[0]")
    ds = geardyn.sweep(s, "speed_rpm", [600.0], transient_revolutions=5, samples=20, workers=1, progress=False)
    rms, fmax = float(ds["bearing_force_rms"].values[0, 0]), float(ds["bearing_force_max"].values[0, 0])
    # independently: the same run's contact observables and the dampers' force from a trajectory,
    # over the same 20 periods after the 5-revolution transient, 256 samples a period
    period = s.excitation_period
    t0 = 5 * s.revolution_period
    t_eval = t0 + np.arange(20 * 256) * period / 256
    tr = geardyn.simulate(s, t_eval[-1] + period / 256, t_eval=t_eval)
    keep = np.isin(tr.t, t_eval)
    fx = tr["bearing_force_x[0]"][keep] + 2000.0 * tr["rotor.dx"][keep]
    fy = tr["bearing_force_y[0]"][keep] + 2000.0 * tr["rotor.dy"][keep]
    mag = np.hypot(fx, fy)
    want_rms = float(np.sqrt(np.mean(mag ** 2)))
    print(f"bearing force RMS {rms} N (trajectory {want_rms} N), max {fmax} N ({mag.max()} N), weight {m * G} N")
    # measured: 5.4e-7 and 4.1e-4 relative (the sweep's own, coarser series)
    assert rms == pytest.approx(want_rms, rel=5e-6)
    assert fmax == pytest.approx(mag.max(), rel=2e-3)
    # the mean load is the weight; the ball passes ripple around it
    assert np.mean(fy) == pytest.approx(-m * G, rel=1e-6) and rms > m * G


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "geardyn.cli", *args], capture_output=True, text=True, timeout=900)


def test_the_example_runs_under_analyze_and_a_speed_sweep(tmp_path):
    s = load_system(EXAMPLE)
    # two pinion revolutions: the common period of the meshes and both bearings' ball passes
    assert s.excitation_period == pytest.approx(2 * 60 / 3000.0, rel=1e-12)
    r = _cli("analyze", "--system", str(EXAMPLE), "--transient", "20", "--samples", "10", "--lyapunov-periods", "10",
             "--out", str(tmp_path / "an"), "--quiet")
    print(r.stdout, r.stderr)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "an" / "analysis.json").exists()
    r = _cli("sweep", "--system", str(EXAMPLE), "--param", "speed_rpm", "--range", "2900:3100:3", "--transient", "10",
             "--samples", "5", "--out", str(tmp_path / "sw.zarr"), "--quiet")
    print(r.stdout, r.stderr)
    assert r.returncode == 0, r.stderr


def test_the_modes_see_the_tangent_stiffness_at_the_static_point_and_an_unloaded_bearing_as_free():
    s = load_system(EXAMPLE)
    model = s.core_model()
    names = list(model.info()["state_names"])
    x = np.asarray(model.static_equilibrium())
    lin = model.linearization()
    labels = list(lin["labels"])
    for i, body in enumerate(("pinion", "wheel")):
        px, py = x[names.index(f"{body}.x")], x[names.index(f"{body}.y")]
        th = 2 * np.pi * np.arange(8) / 8
        d = px * np.cos(th) + py * np.sin(th) - 0.5e-5
        kt = np.where(d > 0, 1.5 * 1e10 * np.sqrt(np.clip(d, 0, None)), 0.0)
        want = np.array([[np.sum(kt * np.cos(th) ** 2), np.sum(kt * np.cos(th) * np.sin(th))],
                         [np.sum(kt * np.cos(th) * np.sin(th)), np.sum(kt * np.sin(th) ** 2)]])
        ix, iy = labels.index(f"{body}.x"), labels.index(f"{body}.y")
        got = np.asarray(lin["elements"][f"bearing[{i}]"])[np.ix_([ix, iy], [ix, iy])]
        print(body, "loaded", int(np.sum(d > 0)), "tangent", got.ravel(), "from the static point", want.ravel())
        # measured: 2e-15 relative
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
        assert int(np.sum(d > 0)) >= 2
    m = geardyn.modes(s)
    assert np.all(m.frequencies_hz[1:] > 100.0)  # the lateral modes at the tangent (the rigid rotation first)
    # unloaded (no torque, no gravity): the balls inside the clearance carry nothing, the tangent is
    # zero and the modes have the four lateral motions as rigid-body modes at 0 Hz
    u = s.replace({"torque.0.mean": 0.0, "torque.1.mean": 0.0, "gravity": False})
    mu = geardyn.modes(u)
    zero = int(np.sum(np.abs(mu.frequencies_hz) < 1e-6))
    print("unloaded:", mu.frequencies_hz)
    assert zero == 5  # the rigid rotation and the four lateral DOFs


def test_a_rolling_bearing_system_round_trips_through_toml_and_key_paths():
    import tomllib
    s = load_system(EXAMPLE)
    back = System.from_dict(tomllib.loads(s.to_toml()))
    assert back == s
    assert "kx" not in s.to_toml().split("[[bearing]]")[1].split("[[")[0]  # a ball bearing has no springs
    t = s.replace({"bearing.0.clearance": 2e-5, "bearing.1.kind": "roller", "bearing.1.contact_stiffness": 3e8})
    assert t.value("bearing.0.clearance") == 2e-5 and t.core_dict()["bearings"][1]["kind"] == "roller"
    # the static point moves with the clearance: the pinion sinks by more in the larger play
    y = lambda sys_: float(np.asarray(sys_.core_model().static_equilibrium())[1])
    assert y(t) != y(s)


def test_a_run_up_with_rolling_bearings_runs():
    # a smoke test through the command's function: that the cage follows the ramp's excitation
    # time (not the run's time) is the Rust test `a_run_up_turns_the_cage_with_the_nominal_rotation`
    s = load_system(EXAMPLE)
    r = geardyn.runup(s, (2500.0, 3500.0), 0.1, progress=False)
    assert len(r.data_vars) > 0


def test_the_spectrum_names_the_ball_pass_lines():
    # the pair on ball bearings: BPFO 150 Hz (pinion's bearing) and 75 Hz (wheel's), which are also
    # 3 f_r of each body; the ball passes are the simpler name (one term against three)
    from geardyn.analysis.spectrum import train_bases
    s = geardyn.load_system(EXAMPLE)
    bases = train_bases(s)
    assert ("f_b", "BPFO(bearing 0)", pytest.approx(150.0, rel=1e-12)) in bases
    assert ("f_b", "BPFO(bearing 1)", pytest.approx(75.0, rel=1e-12)) in bases
    sp = geardyn.steady_state(s, samples=40).spectrum("pinion.y")
    assert sp.label(150.0) == "BPFO(bearing 0)"
    assert sp.label(300.0) == "2BPFO(bearing 0)"
    assert sp.label(1000.0 + 150.0) == "f_m(mesh 0) + BPFO(bearing 0)"
    assert sp.label(1000.0) == "f_m(mesh 0)"
    labels = [pk.label for pk in sp.peaks(n=12)]
    print(labels)
    assert "BPFO(bearing 0)" in labels


DEFECT_EXAMPLE = ROOT / "examples" / "pair_ball_bearing_defect.toml"


def _with_defect(race: str | None, angle: float = 0.0) -> System:
    """The example pair with the pinion's bearing healthy (race None) or with a 1.5 mm, 20 um defect."""
    d = geardyn.load_system(EXAMPLE).to_dict()
    if race is not None:
        d["bearing"][0]["defect"] = {"race": race, "angle_deg": angle, "width": 1.5e-3, "depth": 2e-5}
    return System.from_dict(d)


def _line(sp, f: float) -> float:
    """The largest amplitude within two bins of `f`."""
    i = int(np.argmin(np.abs(sp.frequency - f)))
    return float(sp.amplitude[max(i - 2, 0): i + 3].max())


@pytest.mark.parametrize("race,line,label", [("inner", "BPFI", "BPFI(bearing 0)"), ("ball", "2BSF", "2BSF(bearing 0)")])
def test_a_defect_strikes_at_its_fault_frequency_and_the_spectrum_names_it(race, line, label):
    # the bearing's load (its contact force along y) of the healthy pair has no line at the
    # defect's frequency (BPFI 250 Hz; 2 BSF 187.5 Hz at 3000 r/min); with the defect it has one
    fr = _with_defect(None).bearing_frequencies()["bearing[0]"]
    f = fr["BPFI"] if line == "BPFI" else 2 * fr["BSF"]
    coord = "bearing_force_y[0]"
    sick = _with_defect(race)
    # a ball's defect repeats with the cage and the spin after 8 pinion revolutions (0.16 s, 160 mesh
    # periods): more than the default section takes (timescales.section), so the test gives it
    samples = 20 if race == "inner" else 6
    sick = sick if race == "inner" else sick.replace(poincare_period=0.16)
    healthy = geardyn.steady_state(_with_defect(None), samples=20, coords=[coord]).spectrum(coord)
    sp = geardyn.steady_state(sick, samples=samples, coords=[coord]).spectrum(coord)
    a_h, a_d = _line(healthy, f), _line(sp, f)
    print(f"{race}: line at {f} Hz: healthy {a_h:.3g} N, defect {a_d:.3g} N")
    # measured: inner 0.0024 -> 2.06 N (20 periods), ball 8.1e-12 -> 0.60 N (6 periods of 0.16 s)
    assert a_d > 100 * a_h and a_d > 0.5
    assert sp.label(f) == label
    # the leading peaks name the defect's line or its sidebands of the mesh harmonics (f_m + BPFI)
    labels = [pk.label for pk in sp.peaks(n=12)]
    print(labels)
    assert any(label.lstrip("2") in lab for lab in labels), labels


def test_an_outer_race_defect_in_the_load_zone_strengthens_the_ball_pass_line():
    # the load (gravity, the mesh force) presses the pinion's balls down and along the line of
    # action; a spall there (270 deg, the bottom) is struck at BPFO, the varying compliance's own line
    fr = _with_defect(None).bearing_frequencies()["bearing[0]"]
    coord = "bearing_force_y[0]"
    amp = {race: _line(geardyn.steady_state(_with_defect(race, 270.0), samples=20, coords=[coord]).spectrum(coord),
                       fr["BPFO"]) for race in (None, "outer")}
    print(amp)
    # measured: 1.9 N healthy, 29 N with the spall
    assert amp["outer"] > 5 * amp[None]


def test_the_example_with_a_defect_runs_under_analyze_and_counts_the_bearings_contacts(tmp_path):
    out = tmp_path / "an"
    r = subprocess.run([sys.executable, "-m", "geardyn.cli", "analyze", "--system", str(DEFECT_EXAMPLE), "--samples", "20",
                        "--lyapunov-periods", "0", "--quiet", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    print(r.stdout)
    assert "BPFI(bearing 0)" in r.stdout
    assert "bearing[0]:" in r.stdout and "rolling-element contact losses per period" in r.stdout
    import json

    an = json.loads((out / "analysis.json").read_text())
    per = an["bearing_contacts_per_period"]
    ev = an["events"]
    # the per-period counts are the run's counts over its 20 sampled periods, per bearing
    assert per["bearing[0]"]["contact_losses"] == pytest.approx(ev["bearing_contact_losses_0"] / 20)
    assert ev["bearing_contact_losses"] == ev["bearing_contact_losses_0"] + ev["bearing_contact_losses_1"]
    assert per["bearing[0]"]["contact_losses"] > 0


@pytest.mark.parametrize("defect,words", [
    ({"race": "middle"}, ["bearing[0].defect.race", "middle", "'outer', 'inner', 'ball'"]),
    ({"widht": 1e-3}, ["bearing[0].defect.widht", "did you mean 'width'"]),
    ({"width": 0.05}, ["bearing[0].defect.width", "0.05", "quarter of the inner race's circumference"]),
    ({"depth": 0.006}, ["bearing[0].defect.depth", "0.006", "half the element_diameter"]),
    ({"race": "ball", "element": 8}, ["bearing[0].defect.element", "8", "0 to 7"]),
    ({"width": None}, ["bearing[0].defect.width", "missing"]),
])
def test_bad_defect_keys_name_the_field_the_value_and_what_is_allowed(defect, words):
    d = geardyn.load_system(EXAMPLE).to_dict()
    f = {"race": "inner", "width": 1e-3, "depth": 1e-5}
    f.update(defect)
    d["bearing"][0]["defect"] = {k: v for k, v in f.items() if v is not None}
    with pytest.raises(ParameterError) as e:
        System.from_dict(d).core_model()
    msg = str(e.value)
    print(msg)
    for w in words:
        assert w in msg, (w, msg)


def test_a_defect_on_a_linear_bearing_is_refused():
    d = load_system(ROOT / "examples" / "gearbox_two_stage.toml").to_dict()
    d["bearing"][0]["defect"] = {"race": "outer", "width": 1e-3, "depth": 1e-5}
    with pytest.raises(ParameterError, match=r"bearing\[0\]\.defect.*kind = 'ball' or 'roller'"):
        System.from_dict(d)


def test_the_static_load_zone_is_where_the_elements_carry_the_load():
    # a rotor of 50 kg on 9 balls with 20 um clearance (the load along -y): the bearing carries
    # m g downwards; its load zone's half angle is arccos((c/2) / deflection) (Harris & Kotzalas),
    # and the loaded elements are those within it (element j at 2 pi j / 9, cage angle 0)
    s = rotor_on_bearing(50.0, z=9, clearance=2e-5)
    v = s.bearing_loads()["bearing[0]"]
    x, y = static_centre(s)
    deflection = math.hypot(x, y)
    zone = math.degrees(math.acos(1e-5 / deflection))
    print(v)
    assert v["force"] == pytest.approx(50.0 * G, rel=1e-9)
    assert v["direction_deg"] == pytest.approx(-90.0, abs=1e-6)
    assert v["deflection"] == pytest.approx(deflection, rel=1e-12)
    assert v["load_zone_deg"] == pytest.approx(zone, rel=1e-12)
    angles = np.degrees(2 * np.pi * np.arange(9) / 9)
    off = np.abs((angles - v["direction_deg"] + 180.0) % 360.0 - 180.0)
    assert v["loaded_elements"] == int(np.sum(off < zone)) == element_sum(x, y, 9, 2e-5, 5e9, 1.5)[2]
    # the largest element load: the element nearest the load direction, K delta^1.5
    th = np.radians(angles[np.argmin(off)])
    assert v["element_force_max"] == pytest.approx(5e9 * (x * np.cos(th) + y * np.sin(th) - 1e-5) ** 1.5, rel=1e-9)
    assert "static load" in s.describe() and "load zone" in s.describe()


def test_with_the_outer_ring_turning_the_balls_pass_the_load_at_the_cage_speed_times_z():
    # a wheel on a ball bearing on a fixed axle (rotating = "outer"), 600 r/min, d/D = 0.25: the cage
    # turns at f_o (1 + g) / 2 = 6.25 Hz (epicyclic kinematics), the 8 balls pass the fixed load zone
    # on the inner race at Z f_c = 50 Hz = BPFI (the ball pass over the fixed race)
    s = rotor_on_bearing(30.0, rpm=600.0, damping=2000.0, rotating="outer")
    bf = s.bearing_frequencies()["bearing[0]"]
    assert (bf["f_i"], bf["f_o"]) == (0.0, pytest.approx(10.0, rel=1e-12))
    assert bf["FTF"] == pytest.approx(6.25, rel=1e-12) and bf["BPFI"] == pytest.approx(50.0, rel=1e-12)
    assert bf["BPFO"] == pytest.approx(30.0, rel=1e-12) and bf["BSF"] == pytest.approx(18.75, rel=1e-12)
    assert s.excitation_period == pytest.approx(1 / 50.0, rel=1e-12)
    period = 1 / 50.0
    t_eval = np.arange(20 * 64, 60 * 64) * period / 64
    tr = geardyn.simulate(s, 60 * period, t_eval=t_eval)
    y = tr["rotor.y"][np.isin(tr.t, t_eval)]
    f = np.fft.rfftfreq(len(y), d=period / 64)
    a = np.abs(np.fft.rfft(y - np.mean(y)))
    assert f[1 + np.argmax(a[1:])] == pytest.approx(50.0, abs=1e-9)
    from geardyn.analysis.spectrum import train_bases
    assert ("f_b", "BPFI(bearing 0)", pytest.approx(50.0, rel=1e-12)) in train_bases(s)
    with pytest.raises(ParameterError, match=r"bearing\[0\]\.rotating.*'inner', 'outer'"):
        rotor_on_bearing(30.0, rotating="both")


def test_on_a_defective_bearing_the_lyapunov_exponent_is_the_floquet_multipliers_rate():
    # the pair with the inner-race spall runs a stable period-1 orbit: its largest Floquet multiplier
    # (shooting with the fundamental matrix across every element's contact changes and the defect's
    # breaks) and the largest Lyapunov exponent (the tangent method) are two routes to one number,
    # lambda = ln |mu| / T
    s = geardyn.load_system(DEFECT_EXAMPLE)
    po = geardyn.periodic_orbit(s)
    rate = math.log(abs(po.multipliers[0])) / po.period
    est = geardyn.lyapunov(s, periods=60, x0=po.x0, t0=0.0, transient_revolutions=0.0)
    ci = 1.96 * est.stderr
    print(f"ln|mu|/T = {rate:.4f} 1/s, lambda = {est.largest:.4f} +- {ci:.3f} 1/s, |mu| = {abs(po.multipliers[0]):.5f}")
    # measured: -10.93 against -11.16 +- 0.41 (95 %, 60 periods)
    assert rate < 0 and abs(est.largest - rate) < max(2 * ci, 0.02 * abs(rate))


def test_the_campbell_diagram_draws_each_bearings_ball_pass():
    # the example: 3 ball passes per pinion revolution under the pinion, 1.5 under the wheel (their
    # fixed outer rings); a hub on an axle (outer ring turning): its balls pass the fixed inner ring
    # Z f_c = 5 times a revolution, and the resonance speed is 60 f_n / 5
    c = geardyn.campbell(geardyn.load_system(EXAMPLE), [0.0, 4000.0])
    passes = {e.name: e.order for e in c.excitations if e.kind == "ball pass"}
    assert passes == {"ball pass bearing[0] (pinion)": pytest.approx(3.0, rel=1e-12),
                      "ball pass bearing[1] (wheel)": pytest.approx(1.5, rel=1e-12)}
    hub = rotor_on_bearing(30.0, rpm=600.0, damping=300.0, clearance=1e-5, rotating="outer")
    ch = geardyn.campbell(hub, [0.0, 6000.0])
    m = geardyn.modes(hub)
    want = sorted(60.0 * f / 5.0 for f, r in zip(m.frequencies_hz, m.rigid) if not r and 60.0 * f / 5.0 <= 6000.0)
    got = sorted(r.speed_rpm for r in ch.resonances if r.excitation.startswith("ball pass"))
    assert got == pytest.approx(want, rel=1e-9) and got


def test_each_elements_force_is_its_hertz_law_and_they_sum_to_the_bearing_force():
    # at the static point (t = 0: element j at 2 pi j / Z) each element's force is K delta_j^1.5,
    # the deflections written out; along a run the forces sum to the bearing's force observables
    s = rotor_on_bearing(50.0, z=9, clearance=2e-5)
    tr = geardyn.simulate(s, 0.02)
    angles, forces = tr.element_forces(0)
    assert angles.shape == forces.shape == (len(tr.t), 9)
    x, y = tr["rotor.x"][0], tr["rotor.y"][0]
    th = 2 * np.pi * np.arange(9) / 9
    d = x * np.cos(th) + y * np.sin(th) - 1e-5
    want = np.where(d > 0, 5e9 * np.clip(d, 0, None) ** 1.5, 0.0)
    np.testing.assert_allclose(np.mod(angles[0], 2 * np.pi), np.mod(th, 2 * np.pi), atol=1e-12)
    np.testing.assert_allclose(forces[0], want, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose((forces * np.cos(angles)).sum(axis=1), tr["bearing_force_x[0]"], atol=1e-9)
    np.testing.assert_allclose((forces * np.sin(angles)).sum(axis=1), tr["bearing_force_y[0]"], atol=1e-9)
    with pytest.raises(ParameterError, match="'bearing' = 1"):
        tr.element_forces(1)
