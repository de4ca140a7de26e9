"""Planetary stages (docs/systems.md, "Planetary stages"): the modal structure of Lin &
Parker (1999, J. Vib. Acoust. 121, 316-321) for equally spaced planets, read from the
mode shapes; its break-up for unequal spacing; the planet modes against the closed form
of the paper (one planet against fixed central members); the frequencies against a
second computation written here in numpy from the geometry (fixed-frame planet
coordinates, contact-point kinematics); a stage joined to a parallel pair by shafts.

Lin & Parker's published table of natural frequencies (their Table 2, for the Table 1
system) is compared in tests/test_planetary_published.py.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn import ParameterError

EXAMPLE = str(Path(__file__).resolve().parents[1] / "examples" / "planetary_stage.toml")
ALPHA = 24.6  # deg, both meshes
ZS, ZP, ZR = 20, 30, 80
RP = 0.036  # m, planet base radius
RS, RR = RP * ZS / ZP, RP * ZR / ZP
RC = (RS + RP) / math.cos(math.radians(ALPHA))  # planet centres: consistent with the line of action
KM, KB = 5e8, 1e8  # N/m


def stage(n: int, angles: list[float] | None = None, **extra) -> dict:
    """A stage of the size of Lin & Parker's example: fixed ring (large kt), floating nothing."""
    st = {
        "name": "st", "planets": n,
        "sun": {"mass": 0.4, "J": 0.39 * RS**2, "base_radius": RS, "teeth": ZS, "kx": KB, "ky": KB},
        "ring": {"mass": 2.35, "J": 3.0 * RR**2, "base_radius": RR, "teeth": ZR, "kx": KB, "ky": KB,
                 "kt": 1e9 * RR**2},
        "carrier": {"mass": 5.43, "J": 6.29 * RC**2, "radius": RC, "kx": KB, "ky": KB},
        "planet": {"mass": 0.66, "J": 0.61 * RP**2, "base_radius": RP, "teeth": ZP, "k": KB},
        "sun_planet": {"km": KM, "pressure_angle_deg": ALPHA},
        "ring_planet": {"km": KM, "pressure_angle_deg": ALPHA},
        # a lumped model of Lin & Parker's size: 3 equally spaced planets of 20 + 80 teeth and the
        # unequal spacings studied here cannot be assembled, and 5 such planets overlap
        "layout_check": False,
    }
    if angles is not None:
        st["planet_angles_deg"] = angles
    st.update(extra)
    return st


def system(n: int, angles: list[float] | None = None) -> geardyn.System:
    return geardyn.System.from_dict({"planetary": [stage(n, angles)], "speed": {"body": "st_carrier", "rpm": 100.0}})


CENTRAL = [f"st_{m}.{q}" for m in ("sun", "ring", "carrier") for q in ("x", "y", "th")]


def classify(m, n: int) -> list[str]:
    """Each mode as 'rotational' (no central translation, every planet moving alike),
    'translational' (no central rotation) or 'planet' (no central motion), from its shape."""
    ix = {k: j for j, k in enumerate(m.dofs)}
    out = []
    for i in range(len(m.frequencies_hz)):
        phi = m.shapes[:, i]
        scale = np.max(np.abs(phi))
        central_t = max(abs(phi[ix[k]]) for k in CENTRAL if not k.endswith(".th"))
        central_r = max(abs(phi[ix[k]]) for k in CENTRAL if k.endswith(".th"))
        planets = np.array([[phi[ix[f"st_planet{p}.{q}"]] for q in ("radial", "tangential", "th")] for p in range(n)])
        # measured: the parts that vanish are <= 2.7e-14 of the largest entry (N = 3, 4, 5)
        tol = 3e-13 * scale
        if central_t < tol and central_r < tol:
            out.append("planet")
        elif central_t < tol and np.max(np.abs(planets - planets[0])) < tol:
            out.append("rotational")
        elif central_r < tol:
            out.append("translational")
        else:
            out.append("other")
    return out


def groups(f: np.ndarray, rtol: float = 1e-8) -> list[list[int]]:
    out: list[list[int]] = []
    for i, v in enumerate(f):
        if out and abs(v - f[out[-1][0]]) <= rtol * max(abs(v), 1.0):
            out[-1].append(i)
        else:
            out.append([i])
    return out


@pytest.mark.parametrize("n", [3, 4, 5])
def test_equally_spaced_structure(n):
    m = geardyn.modes(system(n))
    kinds = classify(m, n)
    f = np.asarray(m.frequencies_hz)
    assert len(f) == 3 * (n + 3)
    assert kinds.count("other") == 0, kinds
    # Lin & Parker: 6 rotational modes (one rigid here: the ring is held, sun and carrier free),
    # 6 pairs of translational modes, 3 planet modes of multiplicity N - 3
    assert kinds.count("rotational") == 6
    assert kinds.count("translational") == 12
    assert kinds.count("planet") == 3 * (n - 3)
    for g in groups(f):
        k = {kinds[i] for i in g}
        assert len(k) == 1, (g, k)
        want = {"rotational": 1, "translational": 2, "planet": n - 3}[k.pop()]
        assert len(g) == want, (f[g], kinds[g[0]])
    assert f[0] == 0.0 and kinds[0] == "rotational"


def test_unequal_spacing_splits_the_pairs():
    f_equal = np.asarray(geardyn.modes(system(4)).frequencies_hz)
    m = geardyn.modes(system(4, [0.0, 80.0, 190.0, 270.0]))
    f = np.asarray(m.frequencies_hz)
    assert any(len(g) == 2 for g in groups(f_equal))
    # every frequency single, apart by far more than the 1e-8 of a repeated pair
    # (measured: the closest two differ by 7.3e-3 relative)
    assert all(len(g) == 1 for g in groups(f, rtol=1e-4)), f
    assert classify(m, 4).count("other") > 0


def test_planet_modes_match_one_planet_against_fixed_central_members():
    """Lin & Parker: a planet mode moves the planets only, so its frequency is one of the
    three of a single planet on its two meshes and its bearing with sun, ring and carrier fixed."""
    a = math.radians(ALPHA)
    g_s = np.array([-math.sin(a), -math.cos(a), RP])
    g_r = np.array([math.sin(a), -math.cos(a), -RP])
    k = KM * np.outer(g_s, g_s) + KM * np.outer(g_r, g_r) + np.diag([KB, KB, 0.0])
    mp = np.diag([0.66, 0.66, 0.61 * RP**2])
    want = np.sort(np.sqrt(np.linalg.eigvalsh(np.linalg.solve(np.sqrt(mp), np.linalg.solve(np.sqrt(mp), k).T))))
    want = want / (2 * math.pi)
    for n in (4, 5):
        m = geardyn.modes(system(n))
        kinds = classify(m, n)
        got = np.array([f for f, k in zip(m.frequencies_hz, kinds) if k == "planet"])
        got = np.array([got[g[0]] for g in groups(got)])
        assert got.size == 3 and len(kinds) == 3 * (n + 3)
        # measured: 1.7e-15 relative
        assert np.allclose(got, want, rtol=1e-14, atol=0), (got, want)


def independent_matrices(n: int, angles_deg: list[float]):
    """M and K of the stage written out from the geometry, in fixed-frame coordinates
    (every body x, y, theta), each mesh deflection the normal relative displacement of the
    two material points at the contact point, theta x (P - centre) from the rigid motion."""
    a = math.radians(ALPHA)
    bodies = ["sun", "ring", "carrier"] + [f"p{i}" for i in range(n)]
    idx = {b: 3 * i for i, b in enumerate(bodies)}
    dim = 3 * len(bodies)
    centre = {"sun": np.zeros(2), "ring": np.zeros(2), "carrier": np.zeros(2)}
    for i, psi in enumerate(np.radians(angles_deg)):
        centre[f"p{i}"] = RC * np.array([math.cos(psi), math.sin(psi)])

    def point_row(body: str, point: np.ndarray, normal: np.ndarray) -> np.ndarray:
        """The row of normal . (displacement of the material point of `body` at `point`)."""
        g = np.zeros(dim)
        o = idx[body]
        g[o:o + 2] = normal
        r = point - centre[body]
        g[o + 2] = r[0] * normal[1] - r[1] * normal[0]  # (theta z x r) . normal
        return g

    def tangency(d: np.ndarray, radius: float, c: np.ndarray, external: bool) -> np.ndarray:
        """The point where the line of action (direction d) touches the central gear's base
        circle, the line also touching the planet's (centres on opposite sides: external)."""
        perp = np.array([-d[1], d[0]])
        for t in (radius * perp, -radius * perp):
            s0, sc = -np.dot(t, perp), np.dot(c - t, perp)
            if abs(abs(sc) - RP) < 1e-12 and (s0 * sc < 0) == external and np.dot(t, c) > 0:
                return t
        raise AssertionError("no common tangent: the geometry is inconsistent")

    k = np.zeros((dim, dim))
    for i, psi in enumerate(np.radians(angles_deg)):
        p, c = f"p{i}", centre[f"p{i}"]
        er, et = np.array([math.cos(psi), math.sin(psi)]), np.array([-math.sin(psi), math.cos(psi)])
        # sun mesh: the force on the planet pushes it on (+et) and away from the sun (+er);
        # ring mesh: the ring pushes it on (+et) and towards the centre (-er)
        for other, radius, tilt, external in (("sun", RS, 1.0, True), ("ring", RR, -1.0, False)):
            d = math.cos(a) * et + tilt * math.sin(a) * er
            point = tangency(d, radius, c, external)
            g = point_row(other, point, d) - point_row(p, point, d)
            k += KM * np.outer(g, g)
        # planet bearing: the planet centre against the carrier's material point there, both directions
        for dirn in (np.array([1.0, 0.0]), np.array([0.0, 1.0])):
            g = point_row("carrier", c, dirn) - point_row(p, c, dirn)
            k += KB * np.outer(g, g)
    for b in ("sun", "ring", "carrier"):
        k[idx[b], idx[b]] += KB
        k[idx[b] + 1, idx[b] + 1] += KB
    k[idx["ring"] + 2, idx["ring"] + 2] += 1e9 * RR**2
    masses = {"sun": (0.4, 0.39 * RS**2), "ring": (2.35, 3.0 * RR**2), "carrier": (5.43, 6.29 * RC**2)}
    mdiag = []
    for b in bodies:
        mm, jj = masses.get(b, (0.66, 0.61 * RP**2))
        mdiag += [mm, mm, jj]
    return np.diag(mdiag), k


@pytest.mark.parametrize("angles", [[0.0, 120.0, 240.0], [0.0, 90.0, 180.0, 270.0], [0.0, 80.0, 190.0, 270.0],
                                    [10.0, 75.0, 150.0, 215.0, 290.0]])
def test_frequencies_match_an_independent_assembly(angles):
    n = len(angles)
    mm, kk = independent_matrices(n, angles)
    w2 = np.linalg.eigvalsh(np.linalg.solve(np.sqrt(mm), np.linalg.solve(np.sqrt(mm), kk).T))
    want = np.sqrt(np.clip(w2, 0, None)) / (2 * math.pi)
    want[want < 1e-5 * want.max()] = 0.0
    got = np.asarray(geardyn.modes(system(n, angles)).frequencies_hz)
    # measured: largest relative difference 4.9e-14 (the rigid mode 0 in both)
    assert np.allclose(got, np.sort(want), rtol=3e-13, atol=0), (got, np.sort(want))


def test_stage_joins_a_parallel_pair_by_shafts():
    """An input rotor on the carrier, the sun driving a parallel pair: one train, its speeds
    from Willis' relation (w_sun = w_carrier (z_s + z_r) / z_s) and the tooth counts."""
    d = {
        "planetary": [stage(3)],
        "body": [
            {"name": "rotor", "kind": "rotor", "J": 0.5},
            {"name": "pinion", "kind": "gear", "J": 1e-3, "base_radius": 0.03, "teeth": 25},
            {"name": "wheel", "kind": "gear", "J": 4e-3, "base_radius": 0.06, "teeth": 50},
        ],
        "shaft": [{"body_a": "rotor", "body_b": "st_carrier", "kt": 1e5},
                  {"body_a": "st_sun", "body_b": "pinion", "kt": 2e4}],
        "mesh": [{"gear_a": "pinion", "gear_b": "wheel", "km": 3e8}],
        "speed": {"body": "rotor", "rpm": 20.0},
    }
    s = geardyn.System.from_dict(d)
    m = geardyn.modes(s)
    r = m.speed_ratios
    assert r["st_carrier"] == 1.0 and r["st_ring"] == 0.0
    assert r["st_sun"] == pytest.approx((ZS + ZR) / ZS, rel=1e-15)
    assert r["pinion"] == r["st_sun"] and r["wheel"] == pytest.approx(r["st_sun"] / 2, rel=1e-15)
    # one rigid mode (the whole train turning), the shafts take part in the elastic ones
    f = np.asarray(m.frequencies_hz)
    assert np.sum(f == 0.0) == 1
    shares = m.energy_shares[:, m.elements.index("shaft[1]")]
    assert shares.max() > 0.1
    # the rigid mode turns the train as the kinematics says
    rigid = dict(zip(m.dofs, m.shapes[:, 0]))
    assert rigid["st_sun.th"] / rigid["st_carrier.th"] == pytest.approx((ZS + ZR) / ZS, rel=1e-8)
    assert rigid["pinion.th"] / rigid["st_sun.th"] == pytest.approx(1.0, rel=1e-8)


@pytest.mark.parametrize("change, match", [
    ({"planets": 0}, r"planetary\[0\]\.planets"),
    ({"planet_angles_deg": [0.0, 90.0]}, r"planetary\[0\]\.planet_angles_deg.*3 angles"),
    ({"planet_angles_deg": [0.0, 90.0, 360.0]}, "coincide"),
    ({"carrier": {"mass": 5.43, "J": 0.03, "radius": RC, "kt": 1.0}}, r"missing key 'planetary\[0\]\.held'"),
    ({"planet": {"mass": 0.66, "J": 1e-3, "base_radius": RP, "teeth": ZP}}, r"planetary\[0\]\.planet\.k"),
    ({"sun": {"mass": 0.4, "J": 1e-4, "base_radius": 0.03, "teeth": ZS}}, r"planetary\[0\]\.sun\.base_radius"),
    ({"sun_planet": {"km": -1.0, "pressure_angle_deg": ALPHA}}, r"planetary\[0\]\.sun_planet\.km"),
    ({"sun_planet": {"kmm": 1.0}}, r"did you mean 'km'"),
    ({"plantes": 3}, r"did you mean 'planets'"),
])
def test_bad_stage_keys_name_the_key(change, match):
    st = stage(3)
    st.update(change)
    with pytest.raises(ParameterError, match=match):
        geardyn.System.from_dict({"planetary": [st], "speed": {"body": "st_carrier", "rpm": 100.0}})


def test_stage_members_are_not_bodies_for_bearings_and_meshes():
    d = {"planetary": [stage(3)], "body": [{"name": "g", "kind": "gear", "J": 1e-3, "base_radius": 0.03, "teeth": 20,
                                            "lateral": True, "mass": 1.0}],
         "bearing": [{"body": "st_sun", "kx": 1e8, "ky": 1e8}], "speed": {"body": "st_carrier", "rpm": 10.0}}
    with pytest.raises(ParameterError, match=r"bearing\[0\]\.body.*member of a \[\[planetary\]\]"):
        geardyn.System.from_dict(d)
    with pytest.raises(ParameterError, match="holds the ring at rest"):
        geardyn.System.from_dict({"planetary": [stage(3)], "speed": {"body": "st_ring", "rpm": 10.0}})


def test_example_file_and_round_trip(tmp_path):
    s = geardyn.load_system(EXAMPLE)
    again = geardyn.System.from_dict(__import__("tomllib").loads(s.to_toml()))
    assert again == s
    m = geardyn.modes(s)
    assert len(m.frequencies_hz) == 21


def test_key_paths_reach_the_stage_tables():
    s = geardyn.load_system(EXAMPLE)
    q = s.replace({"planetary.0.ring_planet.km": 4e8, "planetary[0].planets": 2})  # 5 would overlap
    assert q.value("planetary.0.ring_planet.km") == 4e8
    assert len(geardyn.modes(q).frequencies_hz) == 15  # 3 (2 + 3), the angles equally spaced again
    with pytest.raises(ParameterError, match=r"planetary\[0\]\.sun\.kxx.*did you mean 'kx'"):
        s.replace({"planetary.0.sun.kxx": 1.0})


def test_cli_modes_on_the_example(tmp_path, capsys):
    import json

    from geardyn.cli import main

    out = tmp_path / "modes.json"
    assert main(["modes", "--system", EXAMPLE, "--json", str(out), "--speed", "0:3000:11"]) == 0
    d = json.loads(out.read_text())
    assert len(d["frequencies_hz"]) == 21 and d["frequencies_hz"][0] == 0.0
    assert any(x["excitation"].startswith("planetary[0] meshes") for x in d["resonances"])
    capsys.readouterr()
    assert main(["modes", "--system", EXAMPLE, "--set", "planetary.0.carrier.radius=0.07"]) == 2
    err = capsys.readouterr().err
    assert "carrier.radius" in err and "Traceback" not in err


def test_round_trip_with_separate_planet_bearing_stiffnesses():
    st = stage(3)
    st["planet"] = {"mass": 0.66, "J": 0.61 * RP**2, "base_radius": RP, "teeth": ZP, "kr": 2e8, "kt": 1e8}
    s = geardyn.System.from_dict({"planetary": [st], "speed": {"body": "st_carrier", "rpm": 100.0}})
    again = geardyn.System.from_dict(__import__("tomllib").loads(s.to_toml()))
    assert again == s and again.value("planetary.0.planet.kr") == 2e8
    with pytest.raises(ParameterError, match=r"planetary\[0\]\.sun_planet\.stiffness"):
        s.replace({"planetary.0.sun_planet.stiffness": "table"})
