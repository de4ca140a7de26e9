"""[[unbalance]] and the steady unbalance response (geardyn.analysis.unbalance): a lumped Jeffcott
rotor against its closed form (round-off), in a sweep over speed and in analyze, a disc on a light beam shaft against the massless
shaft's 48 EI / L^3 closed form, a time simulation's steady orbit against the response, the
body-rho unbalance of a beam node against [[unbalance]] at the node, the figure and the
command, bad input by name."""

from __future__ import annotations

import math
import numpy as np
import pytest

import geardyn
from geardyn.errors import ParameterError
from geardyn.model import compiled
from geardyn.analysis.unbalance import default_speeds, unbalance_response

M, KX, KY, C, ME = 12.0, 4e6, 6e6, 300.0, 1e-3


def jeffcott(kx=KX, ky=KY, c=C, me=ME, phase_deg=30.0, rpm=3000.0, **extra):
    d = {"gravity": False, "speed": {"body": "disc", "rpm": rpm},
         "body": [{"name": "disc", "kind": "rotor", "J": 0.3, "mass": M, "lateral": True}],
         "bearing": [{"body": "disc", "kx": kx, "ky": ky, "cx": c, "cy": c}],
         "unbalance": [{"at": "disc", "me": me, "phase_deg": phase_deg}]}
    d.update(extra)
    return geardyn.System.from_dict(d)


def closed_form(w, kx=KX, ky=KY, c=C, me=ME, phase=math.radians(30.0)):
    """The Jeffcott disc's complex amplitudes x, y: per axis m x'' + c x' + k x = me w^2 cos(wt + p)."""
    f = me * w ** 2 * np.exp(1j * phase)
    return f / (kx - M * w ** 2 + 1j * c * w), -1j * f / (ky - M * w ** 2 + 1j * c * w)


def test_the_lumped_jeffcott_rotor_is_its_closed_form_over_speed():
    s = jeffcott()
    speeds = np.linspace(0.0, 9000.0, 301)
    r = unbalance_response(s, speeds)
    w = 2 * np.pi * speeds / 60
    x, y = closed_form(w)
    err = max(np.max(np.abs(r.amplitudes[:, 0, 0] - x)), np.max(np.abs(r.amplitudes[:, 0, 1] - y))) / np.max(np.abs(x))
    print(f"lumped Jeffcott vs closed form: {err:.2g}")
    # measured 2.5e-16: the same 3 x 3 solve
    assert err < 1e-14, err
    # the orbit: forward and backward radii from the closed form
    fwd, bwd = 0.5 * np.abs(x + 1j * y), 0.5 * np.abs(x - 1j * y)
    o = r.orbit("disc")
    assert np.max(np.abs(o["major"][:, 0] - (fwd + bwd))) < 1e-14 * np.max(fwd + bwd)
    # isotropic bearings: a pure forward circle of radius me w^2 / |k - m w^2 + i c w|
    ri = unbalance_response(jeffcott(ky=KX), speeds)
    iso = ME * w ** 2 / np.sqrt((KX - M * w ** 2) ** 2 + (C * w) ** 2)
    oi = ri.orbit("disc")
    assert np.max(np.abs(oi["major"][:, 0] - iso)) < 1e-14 * iso.max()
    assert np.max(oi["backward"]) < 1e-15 * iso.max()
    # the peaks: isotropic, the damped peak w_n / sqrt(1 - 2 zeta^2); anisotropic, the maxima of the
    # closed form's major semi-axis (near each axis' own peak, not at it: the other axis adds)
    zeta = C / (2 * math.sqrt(KX * M))
    want = 60 / (2 * np.pi) * math.sqrt(KX / M) / math.sqrt(1 - 2 * zeta ** 2)
    assert ri.peaks_rpm.size == 1
    rel = abs(ri.peaks_rpm[0] - want) / want
    print(f"isotropic peak {ri.peaks_rpm[0]!r} r/min vs {want!r}: {rel:.2g}")
    # measured 5.2e-9: at the flat top the amplitude's round-off leaves the speed to ~sqrt(eps) zeta
    assert rel < 2e-8
    from scipy.optimize import minimize_scalar

    def major(rpm):
        x, y = closed_form(2 * np.pi * rpm / 60)
        return -(0.5 * abs(x + 1j * y) + 0.5 * abs(x - 1j * y))

    want = [minimize_scalar(major, bounds=(0.9 * c, 1.1 * c), method="bounded", options={"xatol": 1e-7}).x
            for c in (60 / (2 * np.pi) * math.sqrt(k / M) for k in (KX, KY))]
    assert r.peaks_rpm.size == 2
    rel = np.max(np.abs(r.peaks_rpm - want) / want)
    print(f"anisotropic peaks {r.peaks_rpm} r/min vs {want}: {rel:.2g}")
    # measured 1.1e-8 (both searches end on a flat top)
    assert rel < 5e-8, rel
    assert r.peak_points == ("disc", "disc")


def test_a_disc_on_a_light_beam_shaft_is_the_massless_shaft_jeffcott_rotor():
    # a disc at mid-span of a pinned-pinned Euler-Bernoulli shaft (two elements: exact for the
    # point load), the shaft 1e-4 of its density (nearly massless), a damper at the disc (its kx the least
    # allowed, 1 N/m)
    E, d, L, kb, m, c = 2.1e11, 0.02, 0.6, 1e11, 10.0, 200.0
    sys_ = geardyn.System.from_dict({
        "gravity": False, "speed": {"body": "disc", "rpm": 3000.0},
        "shaft": [{"kind": "beam", "name": "s", "E": E, "nu": 0.3, "rho": 0.781, "shear": False,
                   "rotary_inertia": False, "gyroscopic": False,
                   "elements": [{"L": L / 2, "od": d}, {"L": L / 2, "od": d}]}],
        "body": [{"name": "a", "kind": "rotor", "at": "s.node0", "J": 1e-6, "mass": 0.0},
                 {"name": "disc", "kind": "rotor", "at": "s.node1", "J": 0.05, "mass": m},
                 {"name": "b", "kind": "rotor", "at": "s.node2", "J": 1e-6, "mass": 0.0}],
        "bearing": [{"body": "a", "kx": kb, "ky": kb}, {"body": "b", "kx": kb, "ky": kb},
                    {"body": "disc", "kx": 1.0, "ky": 1.0, "cx": c, "cy": c}],
        "unbalance": [{"at": "s.node1", "me": 2e-4}]})
    speeds = np.linspace(0.0, 12000.0, 241)
    r = unbalance_response(sys_, speeds)
    EI = E * math.pi * d ** 4 / 64
    k = 1.0 / (L ** 3 / (48 * EI) + 1.0 / (2 * kb)) + 1.0  # the shaft on its bearings, the damper's 1 N/m
    w = 2 * np.pi * speeds / 60
    want = 2e-4 * w ** 2 / np.sqrt((k - m * w ** 2) ** 2 + (c * w) ** 2)
    got = r.major("s.node1")
    err = np.max(np.abs(got - want)) / want.max()
    print(f"beam Jeffcott vs massless shaft: {err:.2g} of the peak")
    # measured 1.9e-5 of the peak: the shaft's own mass (1.5e-4 kg beside the 10 kg disc) shifts the
    # resonance
    assert 1e-6 < err < 1e-4, err
    peak = 60 / (2 * np.pi) * math.sqrt(k / m) / math.sqrt(1 - 2 * (c / (2 * math.sqrt(k * m))) ** 2)
    assert r.peaks_rpm.size == 1 and abs(r.peaks_rpm[0] - peak) / peak < 1e-4
    assert r.peak_points == ("s.node1",)


def test_a_time_simulation_settles_on_the_steady_response():
    # the anisotropic disc at 3000 r/min (below its critical speeds 5516 and 6754 r/min), damping
    # ratios 0.022 and 0.018: after 120 revolutions (2.4 s) the transient is e^-30 of itself
    s = jeffcott(rpm=3000.0)
    w = 2 * np.pi * 3000.0 / 60
    period = 2 * np.pi / w
    t = np.linspace(120 * period, 124 * period, 401)
    traj = geardyn.simulate(s, t[-1], t_eval=t, rtol=1e-11, progress=False)
    keep = np.asarray(traj.t) >= t[0] - 1e-12  # the recorded samples of the last 4 revolutions
    t = np.asarray(traj.t)[keep]
    basis = np.column_stack([np.cos(w * t), -np.sin(w * t)])
    r = unbalance_response(s, [0.0, 3000.0])
    for k, name in enumerate(("disc.x", "disc.y")):
        (a, b), *_ = np.linalg.lstsq(basis, np.asarray(traj[name])[keep], rcond=None)  # x = Re((a + ib) e^{iwt})
        want = r.amplitudes[1, 0, k]
        rel = abs(complex(a, b) - want) / abs(want)
        print(f"simulated {name} vs response: {rel:.2g}")
        # measured 1.2e-13 (x) and 3.0e-13 (y): what is left of the transient (e^-30) and the
        # integration's error (rtol 1e-11)
        assert rel < 2e-12, (name, rel)


def test_the_body_rho_of_a_beam_node_is_an_unbalance_at_the_node():
    # a rotor's rho at a beam node (the example's drive_end journal at s1.node0) is the force of
    # [[unbalance]] me = m rho there (a gear's rho moves its mesh too: the example's pinion keeps it)
    d = geardyn.load_system("examples/geared_beam_rotor.toml").to_dict()
    end = next(b for b in d["body"] if b["name"] == "drive_end")
    end["rho"], end["rho_phase"] = 3e-5, 0.4
    ex = geardyn.System.from_dict(d)
    me = end["mass"] * end["rho"]
    d["unbalance"] = [{"at": "s1.node0", "me": me, "phase_deg": math.degrees(0.4)}]
    end["rho"] = 0.0
    alt = geardyn.System.from_dict(d)
    a, b = compiled(ex), compiled(alt)
    x = np.asarray(a.static_equilibrium(), dtype=float)
    x = x + 1e-7 * np.sin(np.arange(x.size) * 0.7)
    worst = 0.0
    for t in (0.0, 1.3e-3, 7.7e-3):
        fa, fb = np.asarray(a.rhs(t, x)), np.asarray(b.rhs(t, x))
        worst = max(worst, float(np.max(np.abs(fa - fb)) / np.max(np.abs(fa))))
    print(f"body rho at a node vs [[unbalance]]: {worst:.2g}")
    # measured 9.0e-17 (the phase turned in another order)
    assert worst < 1e-14, worst


def test_the_figure_and_the_command(tmp_path, capsys):
    from geardyn.plot.unbalance import plot_unbalance_response

    s = jeffcott()
    r = unbalance_response(s, np.linspace(0, 9000, 91))
    out = plot_unbalance_response(r, tmp_path / "u.png", nodes=["disc"], phase=True)
    assert out.stat().st_size > 10_000
    ds = r.to_dataset()
    assert all(str(v.attrs.get("units", "")) for v in ds.variables.values())
    assert ds["major"].attrs["units"] == "m" and ds["speed"].attrs["units"] == "r/min"
    toml = tmp_path / "j.toml"
    toml.write_text(s.to_toml())
    from geardyn.cli import main

    cmd = ["unbalance", str(toml), "--speeds", "0:9000:91", "--out", str(tmp_path / "c.png")]
    assert main(cmd) == 0
    out = capsys.readouterr()
    assert "critical speed" in out.out
    assert main(cmd) == 2  # never over an existing file without --force
    err = capsys.readouterr().err
    assert "already holds" in err and "Traceback" not in err
    assert main(cmd + ["--force"]) == 0
    capsys.readouterr()
    assert main(["unbalance", str(toml), "--speeds", "9:1:3"]) == 2
    err = capsys.readouterr().err
    assert "--speeds" in err and "Traceback" not in err
    bare = tmp_path / "bare.toml"
    bare.write_text(s.to_toml().split("unbalance = [")[0] + "\n[speed]" + s.to_toml().split("[speed]")[1])
    assert main(["unbalance", str(bare)]) == 2
    assert "no unbalance" in capsys.readouterr().err


def test_the_default_speeds_reach_past_the_first_critical_speed_also_of_a_slow_rotor():
    s = jeffcott()
    sp = default_speeds(s)
    assert sp[0] == 0.0 and sp[-1] == pytest.approx(1.5 * 60 / (2 * np.pi) * math.sqrt(KX / M), rel=1e-9)
    # a slow wind rotor: 15 r/min, a 2e5 kg hub on a soft support with its first mode at 0.4 Hz (24 r/min)
    k = 2e5 * (2 * np.pi * 0.4) ** 2
    slow = geardyn.System.from_dict({
        "gravity": False, "speed": {"body": "hub", "rpm": 15.0},
        "body": [{"name": "hub", "kind": "rotor", "J": 4e7, "mass": 2e5, "lateral": True}],
        "bearing": [{"body": "hub", "kx": k, "ky": k, "cx": 2e4, "cy": 2e4}],
        "unbalance": [{"at": "hub", "me": 400.0}]})
    sp = default_speeds(slow)
    assert sp[-1] == pytest.approx(36.0, rel=1e-9)
    r = unbalance_response(slow, sp)
    assert r.peaks_rpm.size == 1 and abs(r.peaks_rpm[0] - 24.0) < 0.1


def test_bad_unbalances_are_refused_by_name():
    with pytest.raises(ParameterError, match=r"unbalance\[0\]\.me"):
        jeffcott(me=0.0)
    with pytest.raises(ParameterError, match=r"unbalance\[0\]\.me"):
        jeffcott(me=-1e-3)
    with pytest.raises(ParameterError, match=r"unbalance\[0\]\.at' = 'disk'.*did you mean 'disc'"):
        jeffcott(unbalance=[{"at": "disk", "me": 1e-3}])
    with pytest.raises(ParameterError, match=r"unbalance\[0\]\.at' = 's\.node1'.*no \[\[shaft\]\] with kind = beam"):
        jeffcott(unbalance=[{"at": "s.node1", "me": 1e-3}])
    with pytest.raises(ParameterError, match=r"unbalance\[1\]\.name"):
        jeffcott(unbalance=[{"at": "disc", "me": 1e-3, "name": "u"}, {"at": "disc", "me": 1e-3, "name": "u"}])
    with pytest.raises(ParameterError, match=r"unbalance\[0\]\.phase_deg"):
        jeffcott(phase_deg="north")
    with pytest.raises(ParameterError, match=r"unknown key 'unbalance\[0\]\.mass'|unbalance\[0\]\.mass"):
        jeffcott(unbalance=[{"at": "disc", "me": 1e-3, "mass": 1.0}])
    rotor = {"name": "motor", "kind": "rotor", "J": 0.1}
    with pytest.raises(ParameterError, match=r"unbalance\[0\]\.at' = 'motor'.*lateral = false"):
        jeffcott(body=[{"name": "disc", "kind": "rotor", "J": 0.3, "mass": M, "lateral": True}, rotor],
                 shaft=[{"body_a": "disc", "body_b": "motor", "kt": 1e4}],
                 unbalance=[{"at": "motor", "me": 1e-3}])
    bare = geardyn.System.from_dict({"gravity": False, "speed": {"body": "disc", "rpm": 3000.0},
                                     "body": [{"name": "disc", "kind": "rotor", "J": 0.3, "mass": M, "lateral": True}],
                                     "bearing": [{"body": "disc", "kx": KX, "ky": KY}]})
    with pytest.raises(ParameterError, match="no unbalance"):
        unbalance_response(bare, [0.0, 100.0])
    with pytest.raises(ParameterError, match="speeds_rpm"):
        unbalance_response(jeffcott(), [100.0, 50.0])
    with pytest.raises(ParameterError, match="speeds_rpm"):
        unbalance_response(jeffcott(), [0.0, float("nan")])
    # the undamped disc on a grid speed at its natural frequency: a clear numerical error
    with pytest.raises(geardyn.errors.GeardynError, match="singular"):
        unbalance_response(jeffcott(ky=KX, c=0.0), [0.0, 60 / (2 * np.pi) * math.sqrt(KX / M)])


def test_the_gyroscopic_scaling_is_the_train_linearised_at_each_speed():
    # the example's geared beam rotor with an unbalance on the wheel (0.571x) and one at the pinion
    # (1x): G, Kc, N scaled with the speed against the train assembled at that speed
    d = geardyn.load_system("examples/geared_beam_rotor.toml").to_dict()
    d["unbalance"] = [{"at": "wheel", "me": 5e-5, "phase_deg": 40.0}, {"at": "s1.node1", "me": 2e-5}]
    s = geardyn.System.from_dict(d)
    r = unbalance_response(s, [0.0, 2000.0, 9000.0])
    # the pinion's rho (2e-5 m at s1.node2) excites as an unbalance m rho beside unbalance[1]
    assert r.orders.tolist() == [20 / 35, 1.0] and r.excitations == (("unbalance[0]",), ("unbalance[1]", "pinion.rho"))
    pinion = next(b for b in d["body"] if b["name"] == "pinion")
    d["unbalance"].append({"at": "pinion", "me": pinion["mass"] * pinion["rho"]})
    pinion["rho"] = 0.0
    same = unbalance_response(geardyn.System.from_dict(d), [0.0, 2000.0, 9000.0])
    assert np.max(np.abs(same.amplitudes - r.amplitudes)) < 1e-14 * np.max(np.abs(r.amplitudes))
    worst = 0.0
    for k, rpm in enumerate((2000.0, 9000.0), start=1):
        at = unbalance_response(s.replace({"speed.rpm": rpm}), [0.0, rpm])
        worst = max(worst, float(np.max(np.abs(at.amplitudes[1] - r.amplitudes[k])) / np.max(np.abs(r.amplitudes[k]))))
    print(f"scaled gyroscopic terms vs the train at the speed: {worst:.2g}")
    # measured 1.7e-15
    assert worst < 1e-13, worst


def test_a_speed_table_bearing_is_linearised_at_each_speed():
    table = {"rpm": [0.0, 10000.0], "kx": [2e6, 8e6], "ky": [2e6, 8e6]}
    s = jeffcott(bearing=[{"body": "disc", "cx": C, "cy": C, "speed_table": table}])
    speeds = np.linspace(0.0, 9000.0, 91)
    r = unbalance_response(s, speeds)
    k = np.interp(speeds, table["rpm"], table["kx"])
    w = 2 * np.pi * speeds / 60
    want = ME * w ** 2 / np.sqrt((k - M * w ** 2) ** 2 + (C * w) ** 2)
    err = np.max(np.abs(r.major("disc") - want)) / want.max()
    print(f"speed-table Jeffcott vs closed form: {err:.2g}")
    # measured 2.7e-16
    assert err < 1e-13, err


def _circle(rpm: float) -> float:
    """The isotropic Jeffcott disc's forward circle radius me w^2 / |k - m w^2 + i c w| (m)."""
    w = 2 * np.pi * rpm / 60
    return ME * w ** 2 / math.hypot(KX - M * w ** 2, C * w)


def test_a_sweep_over_speed_carries_the_unbalance_at_each_speed():
    """`geardyn.sweep` over `speed.rpm` with an [[unbalance]]: the isotropic disc's section points lie on
    its closed-form circle at each speed, and the bearing force peaks at sqrt(k^2 + (c w)^2) times it."""
    speeds = [2000.0, 4000.0]
    ds = geardyn.sweep(jeffcott(ky=KX), "speed.rpm", speeds, coords=["disc.x", "disc.y"], progress=False)
    p = ds.poincare.values
    for j, rpm in enumerate(speeds):
        r, want = np.hypot(p[j, :, 0], p[j, :, 1]), _circle(rpm)
        # measured 1.2e-8 and 2.3e-5: what the default transient leaves (damping ratio 0.022)
        assert np.max(np.abs(r / want - 1)) < 2e-4, (rpm, np.max(np.abs(r / want - 1)))
        w = 2 * np.pi * rpm / 60
        force = float(ds.bearing_force_max.values[j, 0])
        # measured 1.4e-8 and 2.4e-5 (the transient's rest)
        assert abs(force / (math.hypot(KX, C * w) * want) - 1) < 2e-4, (rpm, force)


def test_analyze_finds_the_unbalance_orbit_period_one_at_the_spin_frequency():
    """`geardyn.analyze` of the isotropic disc at 3000 r/min: period-1, its largest spectral peak the
    spin frequency (50 Hz) with the closed-form circle's radius as the amplitude of y."""
    a = geardyn.analyze(jeffcott(ky=KX, rpm=3000.0), lyapunov_periods=0, progress=False)
    assert a.classification.kind == "period-n" and a.classification.period == 1
    top = max(a.peaks, key=lambda pk: pk.amplitude)
    assert abs(top.frequency - 50.0) < 1e-6
    # measured 5.3e-10
    assert abs(top.amplitude / _circle(3000.0) - 1) < 1e-7, top.amplitude
