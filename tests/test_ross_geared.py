"""A geared two-shaft rotor against the independent finite-element code ROSS 2.3.0
(tests/data/ross_geared_reference.json, made once by benchmarks/ross_geared_reference.py; ROSS is
not imported here). ROSS's MultiRotor: two stepped Timoshenko shafts, a spur gear and an overhung
disc on each, two isotropic damped bearings per shaft, a constant mesh stiffness coupling
x, y and the torsion along the line of action (sin 20 deg, cos 20 deg) with the pitch radius times
cos 20 deg (the base radius) as the torsional lever; the driven shaft turns at -25/50 of the
driving speed. The same rotor is examples/ross_geared_rotor.toml.

Compared per mode: the twelve lowest damped frequencies and damping ratios at 0, 3000, 6000 and
12000 r/min of the driving shaft (geardyn.analysis.damped.damped_modes; at rest the linearization
without its gyroscopic term), the undamped frequencies of the same rotor without bearing damping
(geardyn.modes), each shaft's orbit (ROSS's Orbit.kappa = +-minor/major axis, geardyn's whirl
ratio r = 2 kappa / (1 + kappa^2) of the same ellipse, the driven shaft's with the opposite sign:
geardyn reads it against that shaft's own sense of rotation, ROSS in the global frame), ROSS's
damped Campbell diagram (run_campbell, eigenvalues by ARPACK; its whirl labels) and its six critical speeds
(run_critical_speed) through geardyn.analysis.damped.damped_campbell; and the same rotor on
anisotropic bearings, where the frequencies do not depend on the driven shaft's sense (one
scalar mesh deflection couples the shafts: a shaft's det Z(s) and driving-point compliance
c^T Z(s)^-1 c are the same for Z and Z^T, the spin reversed) but its orbits do: `[speed] senses = "physical"` has ROSS's
orbits, the common sense the mirror image's."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.analysis.damped import damped_campbell, damped_eigenvalues, damped_modes
from geardyn.model import compiled

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = json.loads((ROOT / "tests" / "data" / "ross_geared_reference.json").read_text())
EXAMPLE = ROOT / "examples" / "ross_geared_rotor.toml"
SIDES = (("driving", "s1", 1.0), ("driven", "s2", -1.0))


@pytest.fixture(scope="module")
def rotor() -> geardyn.System:
    return geardyn.load_system(EXAMPLE)


def anisotropic(system: geardyn.System) -> geardyn.System:
    """The rotor on ROSS's anisotropic bearings (the example's bearings in its order)."""
    table = REFERENCE["anisotropic_bearings"]["driving"] + REFERENCE["anisotropic_bearings"]["driven"]
    changes = {}
    for i, (_, kx, ky, _) in enumerate(table):
        changes[f"bearing.{i}.kx"] = kx
        changes[f"bearing.{i}.ky"] = ky
    return system.replace(changes)


def eigenvalues(system: geardyn.System, rpm: float) -> np.ndarray:
    """The damped eigenvalues (Im > 0, ascending in Im) at `rpm` of the driving shaft from the one
    linearization at the system's speed, its gyroscopic term scaled by rpm / its speed (as
    damped_campbell does; exact: the bearings do not depend on the speed). At 0 r/min (a train needs
    a speed > 0 to be linearized) the gyroscopic term is simply 0."""
    lin = compiled(system).linearization()
    C = np.asarray(lin["C"]) + rpm / float(system.speed_rpm) * np.asarray(lin["gyroscopic"])
    lam = damped_eigenvalues(lin["M"], np.asarray(lin["K"]), C)
    lam = lam[lam.imag > 1e-6 * np.abs(lam).max()]
    return lam[np.argsort(lam.imag)]


def test_the_example_is_rosss_rotor(rotor):
    """examples/ross_geared_rotor.toml holds ROSS's inputs, the base radii its pitch radius times cos 20 deg."""
    assert REFERENCE["ross_version"] == "2.3.0"
    r, d = REFERENCE["rotor"], rotor.to_dict()
    shafts = {s["name"]: s for s in d["shaft"]}
    bodies = {b["at"]: b for b in d["body"]}
    bearings = {b["at"]: b for b in d["bearing"]}
    alpha = math.radians(r["mesh"]["pressure_angle_deg"])
    for side, name, _ in SIDES:
        s, ref = shafts[name], r[side]
        assert (s["E"], s["G"], s["rho"]) == (r["material"]["E"], r["material"]["G"], r["material"]["rho"])
        assert [[e["L"], e["od"], e.get("id") or 0.0] for e in s["elements"]] == ref["elements"]
        n, m, Id, Ip, teeth, dp = ref["gear"]
        g = bodies[f"{name}.node{n}"]
        assert (g["kind"], g["mass"], g["Id"], g["J"], g["teeth"]) == ("gear", m, Id, Ip, teeth)
        assert g["base_radius"] == pytest.approx(dp / 2 * math.cos(alpha), rel=1e-15)
        assert g["base_radius"] == pytest.approx(REFERENCE["conventions"]["gears"][side]["base_radius"], rel=1e-15)
        for n, m, Id, Ip in ref["discs"]:
            b = bodies[f"{name}.node{n}"]
            assert (b["mass"], b["Id"], b["J"]) == (m, Id, Ip)
        for n, k, c in ref["bearings"]:
            b = bearings[f"{name}.node{n}"]
            assert (b["kx"], b["ky"], b["cx"], b["cy"]) == (k, k, c, c)
    (mesh,) = d["mesh"]
    assert (mesh["km"], mesh["cm"], mesh["b"], mesh["stiffness"]) == (r["mesh"]["k"], 0.0, 0.0, "constant")
    assert (mesh["pressure_angle_deg"], mesh["orientation_deg"]) == (20.0, 0.0) and d["gravity"] is False
    assert d["speed"]["body"] == "pinion" and len(d["body"]) == 4 and len(d["bearing"]) == 4


def test_damped_modes_per_mode(rotor):
    """ROSS's twelve lowest damped frequencies and damping ratios at each speed, mode by mode."""
    worst_f, worst_z = np.zeros(12), np.zeros(12)
    for run in REFERENCE["modes"]:
        want_f, want_z = np.array(run["damped_hz"]), np.array(run["damping_ratio"])
        k = want_f.size
        lam = eigenvalues(rotor, run["speed_rpm"])[:k]
        f, z = lam.imag / (2 * math.pi), -lam.real / np.abs(lam)
        if run["speed_rpm"] == 3000.0:  # the system's own speed: damped_modes as the user calls it
            d = damped_modes(rotor)
            assert np.allclose(d.frequency_hz[:k], f, rtol=1e-13, atol=0)
            assert np.allclose(d.damping_ratio[:k], z, rtol=1e-9, atol=0)
            # ROSS's torsional modes (over 90 % of its eigenvector's large entries on theta) are not lateral
            # in geardyn (under half the kinetic energy in x, y, rx, ry); geardyn also finds the 456 Hz mode
            # (mode 8, 37 % lateral) not lateral, which ROSS's count of entries calls lateral
            assert all(w == "" for w, t in zip(d.whirl[:k], run["mode_type"]) if t == "Torsional")
        worst_f = np.maximum(worst_f, np.abs(f / want_f - 1))
        worst_z = np.maximum(worst_z, np.abs(z / want_z - 1))
    # measured per mode (0 to 11), the largest over the four speeds: frequencies 8.4e-14 5.2e-14 2.4e-14
    # 2.1e-14 9.9e-14 4.7e-14 1.8e-14 2.1e-13 2.5e-14 1.5e-14 8.0e-15 3.8e-15; damping ratios (relative)
    # 4.5e-12 3.1e-12 3.4e-12 1.0e-12 1.4e-12 6.8e-12 3.0e-12 2.5e-12 3.3e-12 3.5e-12 6.2e-13 1.8e-13
    assert np.all(worst_f < 1e-12), worst_f
    assert np.all(worst_z < 5e-11), worst_z


def test_undamped_modes_per_mode(rotor):
    """The same rotor without bearing damping: ROSS's twelve lowest frequencies against geardyn.modes
    (the undamped gyroscopic modes; at rest the eigenvalues of the linearization)."""
    free = rotor.replace({f"bearing.{i}.{c}": 0.0 for i in range(4) for c in ("cx", "cy")})
    worst = np.zeros(12)
    for run in REFERENCE["modes"]:
        want = np.array(run["undamped_hz"])
        if run["speed_rpm"] == 0.0:
            got = eigenvalues(free, 0.0)[:want.size].imag / (2 * math.pi)
        else:
            m = geardyn.modes(free.replace({"speed.rpm": run["speed_rpm"]}))
            got = m.frequencies_hz[~m.rigid][:want.size]
        worst = np.maximum(worst, np.abs(got / want - 1))
    # measured per mode: 6.6e-14 4.7e-14 3.0e-14 2.5e-14 3.5e-14 6.1e-14 2.1e-14 6.4e-14 2.3e-14 1.3e-14
    # 3.8e-15 9.9e-15
    assert np.all(worst < 5e-13), worst


def orbit_errors(modes, run) -> tuple[float, int]:
    """The largest difference between geardyn's whirl ratio and ROSS's ellipse at each shaft's node of
    largest orbit (r = sense 2 kappa / (1 + kappa^2)), over the orbits of at least 5 % of the mode's
    largest, and how many were compared."""
    points = list(modes.points)
    worst, count = 0.0, 0
    for i, orbits in enumerate(run["shaft_orbits"]):
        for side, name, sense in SIDES:
            o = orbits.get(side)
            if o is None or o["amplitude"] < 0.05:
                continue
            kappa = o["kappa"]
            r = modes.point_whirl_ratios[i, points.index(f"{name}.node{o['node']}")]
            worst, count = max(worst, abs(sense * 2 * kappa / (1 + kappa * kappa) - r)), count + 1
    return worst, count


def global_signs(modes, frequency_hz: float) -> set[float]:
    """The senses (+1 counter-clockwise, -1 clockwise seen from +z) of the orbits at every node of the mode
    of `modes` nearest `frequency_hz`: geardyn's whirl ratios, read against each shaft's own sense, times
    that sense (ROSS's frame); ratios within 1e-6 of 0 (lines) left out."""
    i = int(np.argmin(np.abs(modes.frequency_hz - frequency_hz)))
    sense = np.array([1.0 if p.startswith("s1.") else -1.0 for p in modes.points])
    r = sense * modes.point_whirl_ratios[i]
    return set(np.sign(r[np.abs(r) > 1e-6]))


def test_orbits_and_rosss_whirl_labels(rotor):
    """Each shaft's orbit against ROSS's at its node of largest orbit, and ROSS's labels: 'Forward' or
    'Backward' (every node of both shafts counter-clockwise or clockwise seen from +z) is, in geardyn's
    ratios read against each shaft's own sense, one sign on the driving shaft and the other on the
    driven one; 'Mixed' is a mode with both signs in the global frame."""
    worst, count = 0.0, 0
    for run in REFERENCE["modes"][1:]:
        d = damped_modes(rotor.replace({"speed.rpm": run["speed_rpm"]}))
        e, n = orbit_errors(d, run)
        worst, count = max(worst, e), count + n
        for i, label in enumerate(run["whirl"]):
            if label == "None":
                assert d.whirl[i] == ""
                continue
            assert global_signs(d, d.frequency_hz[i]) == {"Forward": {1.0}, "Backward": {-1.0},
                                                          "Mixed": {-1.0, 1.0}}[label], (run["speed_rpm"], i)
    # measured: 8.1e-12 at most over 57 orbits (ROSS's kappa from the 2x2 eigenproblem of the orbit)
    assert count == 57 and worst < 5e-11, (count, worst)


def test_anisotropic_bearings_need_the_physical_sense_for_the_orbits(rotor):
    """On anisotropic bearings the frequencies are ROSS's with either sense convention (the one scalar
    coupling: the module's notes), the orbits only with `[speed] senses = "physical"` (ROSS turns the
    driven shaft the true, opposite way)."""
    systems = {senses: anisotropic(rotor).replace({"speed.senses": senses}) for senses in ("physical", "common")}
    worst = dict.fromkeys(systems, 0.0)
    for run in REFERENCE["anisotropic_modes"]:
        want = np.array(run["damped_hz"])
        for senses, system in systems.items():
            f = eigenvalues(system, run["speed_rpm"])[:want.size].imag / (2 * math.pi)
            worst[senses] = max(worst[senses], float(np.max(np.abs(f / want - 1))))
    run = REFERENCE["anisotropic_modes"][1]
    assert run["speed_rpm"] == float(systems["physical"].speed_rpm) == 3000.0
    orbit = {senses: orbit_errors(damped_modes(system), run) for senses, system in systems.items()}
    # measured: frequencies 1.5e-13 (physical) and 1.4e-13 (common) over 0 ... 12000 r/min; orbits at
    # 3000 r/min 4.6e-12 (physical), 6.9e-2 (common: the mirror image's ellipses), 19 each
    assert worst["physical"] < 1e-12 and worst["common"] < 1e-12, worst
    assert orbit["physical"][1] == orbit["common"][1] == 19, orbit
    assert orbit["physical"][0] < 5e-11 and orbit["common"][0] > 1e-2, orbit
    # the argument's premise: with a circulatory bearing (kxy = -kyx on one driven bearing) Z^T is no longer
    # the reversed spin's Z and the sense moves the frequencies (measured: up to 7.5e-4 at 3000 r/min)
    lam = [eigenvalues(system.replace({"bearing.2.kxy": 2e7, "bearing.2.kyx": -2e7}), 3000.0)[:12]
           for system in systems.values()]
    assert np.max(np.abs(lam[0].imag / lam[1].imag - 1)) > 1e-4


def test_rosss_campbell_diagram(rotor):
    """ROSS's run_campbell (eight curves followed by MAC, ARPACK's eigenvalues) against geardyn's
    damped frequencies at the same speeds: each ROSS value is one of geardyn's ten lowest, one to one;
    ROSS's curve 3 (354.45 Hz, the driven shaft's planar mode) is geardyn's fourth lowest up to
    3000 r/min and its fifth from 4000 r/min, where it has crossed the falling backward whirl."""
    c = REFERENCE["campbell"]
    worst, ranks = 0.0, []
    for rpm, want in zip(c["speed_rpm"], c["damped_hz"]):
        f = eigenvalues(rotor, rpm)[:10].imag / (2 * math.pi)
        err = np.abs(f[None, :] / np.array(want)[:, None] - 1)
        rank = np.argmin(err, axis=1)
        assert np.unique(rank).size == len(want), (rpm, rank)
        worst = max(worst, float(err.min(axis=1).max()))
        ranks.append(int(rank[3]))
    # measured: 1.8e-8 at most (0 r/min, the 362.8 Hz mode beside the 361.6 Hz one), 4.1e-9 at the other
    # speeds: ROSS's run_campbell takes its eigenvalues from ARPACK; its run_modal with sparse=False, in
    # the tests above, agrees to 2.1e-13
    assert worst < 1e-7, worst
    assert ranks == [3] * 4 + [4] * 9, ranks


def test_rosss_campbell_whirl_labels(rotor):
    """ROSS's whirl value of each Campbell curve at each speed above 0 (0 forward, 1 backward, 0.5 mixed
    in its global frame, NaN for a torsional mode) is the sign pattern of geardyn's orbits of the mode of
    that frequency (not lateral where ROSS's is NaN)."""
    c = REFERENCE["campbell"]
    count = 0
    for rpm, freqs, values in zip(c["speed_rpm"][1:], c["damped_hz"][1:], c["whirl_values"][1:]):
        d = damped_modes(rotor.replace({"speed.rpm": rpm}))
        for f, v in zip(freqs, values):
            if math.isnan(v):
                assert d.whirl[int(np.argmin(np.abs(d.frequency_hz - f)))] == "", (rpm, f)
                continue
            assert global_signs(d, f) == {0.0: {1.0}, 1.0: {-1.0}, 0.5: {-1.0, 1.0}}[v], (rpm, f, v)
            count += 1
    assert count == 84  # 12 speeds, 7 lateral curves each


def test_rosss_critical_speeds(rotor):
    """ROSS's six crossings of the damped frequencies with 1x of the driving shaft (run_critical_speed)
    against damped_campbell's crossings of the 1x line of the reference (the pinion, on the driving
    shaft)."""
    crit = REFERENCE["critical_speeds"]
    c = damped_campbell(rotor, np.linspace(13000.0, 23000.0, 6), n_curves=8)
    got = np.array([x.speed_rpm for x in c.crossings])
    want = np.array(crit["damped_rpm"])
    assert got.size == want.size == 6
    # measured: -3.0e-10 -9.7e-11 1.4e-10 2.7e-10 -3.3e-12 -2.8e-10 relative (ROSS's Newton iteration to
    # rtol 1e-10 on ARPACK's eigenvalues)
    assert np.max(np.abs(got / want - 1)) < 2e-9, got / want - 1
    # the torsional crossing has no whirl; ROSS's labels are the sign pattern of geardyn's orbits in the
    # global frame: its 'Backward' at 18736 r/min (every node clockwise seen from +z) is geardyn's forward
    # (+0.99), the driven shaft's orbit the largest, turning with that shaft's clockwise spin
    assert [x.whirl == "" for x in c.crossings] == [w == "None" for w in crit["whirl"]]
    for x, label in zip(c.crossings, crit["whirl"]):
        if label == "None":
            continue
        assert global_signs(damped_modes(rotor.replace({"speed.rpm": x.speed_rpm})), x.frequency_hz) == {
            "Forward": {1.0}, "Backward": {-1.0}, "Mixed": {-1.0, 1.0}}[label], (x.speed_rpm, label)
    assert [x.whirl for x in c.crossings][2] == "forward" and crit["whirl"][2] == "Backward"
