"""Spatial bodies and helical meshes through a TOML system (docs/model.md, "Spatial bodies",
"Helical meshes"; the physics is tested in crates/geardyn-core/src/train/spatial_tests.rs):
the example run by `geardyn simulate`, its static axial force against the closed form
F_a = T / (r_a cos(beta_b)) sin(beta_b), the axial force observable against the normal mesh
force, and the keys' checks."""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path

import pytest
import xarray as xr

import geardyn
from geardyn import ParameterError
from geardyn.cli import main
from geardyn.model import compiled

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "helical_pair_spatial.toml"


def _beta_b(beta_deg: float, alpha_t_deg: float) -> float:
    return math.atan(math.tan(math.radians(beta_deg)) * math.cos(math.radians(alpha_t_deg)))


def test_the_example_runs_from_the_command_line_with_its_axial_force(tmp_path):
    out = tmp_path / "helical.nc"
    assert main(["simulate", "--system", str(EXAMPLE), "--revolutions", "2", "--out", str(out), "--quiet"]) == 0
    ds = xr.open_dataset(out)
    assert ds["axial_force[0]"].attrs["units"] == "N"
    assert ds["pinion.z"].attrs["units"] == "m" and ds["pinion.rx"].attrs["units"] == "rad"
    d = tomllib.loads(EXAMPLE.read_text())
    mesh, bearings = d["mesh"][0], {b["body"]: b for b in d["bearing"]}
    bb = _beta_b(mesh["helix_angle_deg"], mesh["pressure_angle_deg"])
    # the run starts at the static equilibrium: the pinion's axial bearing carries the mesh's axial force
    want = d["torque"][0]["mean"] / (d["body"][0]["base_radius"] * math.cos(bb)) * math.sin(bb)
    got = bearings["pinion"]["kz"] * float(ds["pinion.z"][0])
    wheel = bearings["wheel"]["kz"] * float(ds["wheel.z"][0])
    # measured: 1.3e-15 and 1.1e-15 relative
    assert abs(got - want) < 1e-13 * want and abs(wheel + want) < 1e-13 * want, (got, wheel, want)
    # the axial force on the pinion (right hand: along +z) is the normal force times sin(beta_b) at every sample
    fa, fn = ds["axial_force[0]"].values, ds["mesh_force[0]"].values
    # measured: 0 (the same product)
    assert fn.min() > 0 and abs(fa - fn * math.sin(bb)).max() < 1e-14 * fn.max()


def _example() -> dict:
    return tomllib.loads(EXAMPLE.read_text())


def _bad(change, msg: str) -> None:
    d = copy.deepcopy(_example())
    change(d)
    with pytest.raises(ParameterError, match=msg):
        geardyn.System.from_dict(d)


def test_the_example_loads_with_the_spatial_dofs():
    s = geardyn.System.from_dict(_example())
    names = list(geardyn.simulate(s, revolutions=0.05).state_names)
    assert names[:12] == [f"{b}.{q}" for b in ("pinion", "wheel") for q in ("x", "y", "z", "rx", "ry", "th")], names


@pytest.mark.parametrize("change, msg", [
    (lambda d: d["mesh"][0].pop("hand"), r"^missing key 'mesh\[0\]\.hand' .*allowed 'left' or 'right'$"),
    (lambda d: d["mesh"][0].update(helix_angle_deg=0.0), r"^invalid key 'mesh\[0\]\.hand' = 'right': allowed only with "
                                                         r"helix_angle_deg > 0"),
    (lambda d: d["mesh"][0].update(hand="up"), r"^invalid key 'mesh\[0\]\.hand' = 'up': allowed one of 'left', 'right'$"),
    (lambda d: d["mesh"][0].update(helix_angle_deg=70.0), r"^invalid key 'mesh\[0\]\.helix_angle_deg' = 70\.0 \(deg\)"),
    (lambda d: [b.pop("kz") for b in d["bearing"]], r"^invalid key 'body\[0\]\.spatial' = true: allowed for a body "
                                                    r"held axially"),
    (lambda d: d["bearing"][1].pop("kry"), r"^invalid key 'body\[1\]\.spatial' = true: .*has kry > 0"),
    (lambda d: d["body"][0].update(lateral=False), r"^invalid key 'body\[0\]\.spatial' = true: allowed only with "
                                                   r"lateral = true"),
    (lambda d: d["body"][0].update(spatial=False), r"^invalid key 'body\[0\]\.Id' = 0\.0012 \(kg m\^2\): allowed only "
                                                   r"with 'body\[0\]\.at'"),
    (lambda d: [d["body"][0].update(spatial=False), d["body"][0].pop("Id")],
     r"^invalid key 'bearing\[0\]\.krx' = 1000000\.0: allowed only for a bearing at a beam node .* or of a spatial body \('pinion' is a lumped body"),
    (lambda d: [b.update(spatial=False) or b.pop("Id") for b in d["body"]] and [
        [bb.pop(k) for k in ("krx", "kry", "crx", "cry")] for bb in d["bearing"]],
     r"^invalid key 'bearing\[0\]\.kz' = 200000000\.0 \(N/m\): allowed only for a bearing of a spatial body"),
])
def test_bad_spatial_and_helical_keys_are_refused_by_name(change, msg):
    _bad(change, msg)


def test_a_planar_helical_pair_has_no_axial_dofs_and_reports_its_axial_force():
    d = _example()
    for b in d["body"]:
        b.pop("Id")
        b["spatial"] = False
    for b in d["bearing"]:
        for k in ("kz", "cz", "krx", "kry", "crx", "cry"):
            b.pop(k)
    tr = geardyn.simulate(geardyn.System.from_dict(d), revolutions=0.05)
    ds = tr.to_xarray()
    mesh = d["mesh"][0]
    bb = _beta_b(mesh["helix_angle_deg"], mesh["pressure_angle_deg"])
    # the axial force observable still reports F_n sin(beta_b) (carried by the held axial supports)
    fa, fn = ds["axial_force[0]"].values, ds["mesh_force[0]"].values
    assert abs(fa - fn * math.sin(bb)).max() < 1e-14 * fn.max()
    assert "pinion.z" not in ds


def test_a_helical_planetary_stage_needs_the_suns_hand():
    # helical stages are tests/test_planetary_helical.py's; the helix needs its hand
    d = tomllib.loads((EXAMPLE.parent / "planetary_stage.toml").read_text())
    d["planetary"][0].setdefault("sun_planet", {})["helix_angle_deg"] = 15.0
    with pytest.raises(ParameterError, match=r"^missing key 'planetary\[0\]\.sun\.hand' \(the hand of the sun's helix\) "
                                             r"with planetary\[0\]\.sun_planet\.helix_angle_deg = 15\.0"):
        geardyn.System.from_dict(d)


def _hand_built(d: dict) -> tuple:
    """The example's 12-DOF linearization written out with vectors: M, K, G over
    (x, y, z, rx, ry, th) of the pinion then the wheel; the mesh's row is N . (u_P,a - u_P,b) with
    u_P = u + theta x r_P, N = (cos(beta_b) n_t, -sin(beta_b)) for a right-hand pinion, the wheel's
    rotation counted clockwise; the gyroscopic J w couples each body's tilts."""
    import numpy as np

    mesh = d["mesh"][0]
    at, psi = math.radians(mesh["pressure_angle_deg"]), math.radians(mesh.get("orientation_deg", 0.0))
    bb = _beta_b(mesh["helix_angle_deg"], mesh["pressure_angle_deg"])
    nt = np.array([math.sin(at + psi), math.cos(at + psi)])
    nn = np.array([math.cos(bb) * nt[0], math.cos(bb) * nt[1], -math.sin(bb) if mesh["hand"] == "right" else math.sin(bb)])
    e = np.array([math.cos(psi), -math.sin(psi), 0.0])
    w0 = d["speed"]["rpm"] * math.pi / 30
    n = 12
    M, K, G, row = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n)), np.zeros(n)
    bearings = {b["body"]: b for b in d["bearing"]}
    for i, (b, sign) in enumerate(zip(d["body"], (1.0, -1.0))):
        o = 6 * i
        r = sign * b["base_radius"] / math.cos(at) * e
        mom = np.cross(r, nn)
        row[o:o + 3] = sign * nn
        row[o + 3:o + 5] = sign * mom[:2]
        row[o + 5] = mom[2]
        M[o:o + 6, o:o + 6] = np.diag([b["mass"]] * 3 + [b["Id"]] * 2 + [b["J"]])
        s = bearings[b["name"]]
        K[o:o + 5, o:o + 5] += np.diag([s["kx"], s["ky"], s["kz"], s["krx"], s["kry"]])
        spin = b["J"] * w0 * d["body"][0]["teeth"] / b["teeth"]
        G[o + 3, o + 4], G[o + 4, o + 3] = spin, -spin
    K += mesh["km"] * np.outer(row, row)
    return M, K, G


def test_the_gyroscopic_modes_of_the_example_are_the_hand_built_models():
    import numpy as np

    d = _example()
    M, K, G = _hand_built(d)
    n = len(M)

    def positive(G):
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, G)]])
        lam = np.linalg.eigvals(A)
        return np.sort(lam.imag[lam.imag > 1e-6 * np.abs(lam).max()]) / (2 * math.pi)

    want, still = positive(G), positive(0 * G)
    got = geardyn.modes(geardyn.System.from_dict(d)).frequencies_hz
    err = np.abs(got[1:] - want).max() / want.max()
    # measured: 3.0e-15 of the highest (the rigid rotation's 0 left out); without the gyroscopic
    # coupling a frequency moves by 1.5e-3 of itself (2355.0 Hz to 2358.5 Hz): the test sees it
    assert got[0] == 0.0 and len(want) == n - 1 and err < 1e-13, (got, want, err)
    assert (np.abs(still - want) / want).max() > 1e-3


def test_a_planar_helical_mesh_from_a_geometry_is_the_spur_mesh_of_its_transverse_stiffness():
    # the geometry gives its stiffness and loaded TE along the transverse line; a helical [[mesh]]
    # takes them along the normal line (km / cos^2(beta_b), TE cos(beta_b)): between planar gears,
    # with b and cm along the normal line (b cos(beta_b), cm / cos^2(beta_b)), it is the same mesh
    import numpy as np

    beta, alpha = 15.0, 20.0
    alpha_t = math.degrees(math.atan(math.tan(math.radians(alpha)) / math.cos(math.radians(beta))))
    cb = math.cos(_beta_b(beta, alpha_t))
    for stiffness, te in (("table", {}), ("constant", {"te": "loaded", "torque": 50.0})):
        d = tomllib.loads((EXAMPLE.parent / "pair_geometry.toml").read_text())
        m = d["mesh"][0]
        m["geometry"].update(helix_angle_deg=beta, hand="right", **te)
        m["stiffness"] = stiffness
        for b in d["body"]:
            b["base_radius"] = 0.003 * b["teeth"] * math.cos(math.radians(alpha_t)) / (2 * math.cos(math.radians(beta)))
        m["pressure_angle_deg"] = alpha_t
        spur = copy.deepcopy(d)
        m.update(helix_angle_deg=beta, hand="right", b=m["b"] * cb, cm=m["cm"] / cb ** 2)
        s_spur, s_hel = geardyn.System.from_dict(spur), geardyn.System.from_dict(d)
        f1, f2 = geardyn.modes(s_spur).frequencies_hz, geardyn.modes(s_hel).frequencies_hz
        r1 = geardyn.simulate(s_spur, revolutions=0.2, rtol=1e-12)
        x1 = np.asarray(r1.final_state)
        x2 = np.asarray(geardyn.simulate(s_hel, revolutions=0.2, rtol=1e-12).final_state)
        ef = np.abs(f1 - f2).max() / f1.max()
        ex = np.abs(x1 - x2).max() / np.abs(x1).max()
        # the right-hand sides at the spur run's samples, each component in its largest value
        a = np.array([compiled(s_spur).rhs(t, x) for t, x in zip(r1.t, r1.x)])
        b = np.array([compiled(s_hel).rhs(t, x) for t, x in zip(r1.t, r1.x)])
        top = np.abs(a).max(axis=0)
        er = (np.abs(a - b) / np.where(top > 0, top, 1.0)).max()
        # measured: frequencies 0 (both); right-hand sides 1.9e-15 (table) and 2.8e-15 (constant); end
        # states 1.4e-8 (table) and 8.0e-13 at rtol 1e-12. The table's end states differ by the two runs'
        # own integration error (their steps differ: 620 and 609): 1.8e-7 at rtol 1e-9, 2.6e-9 at 1e-13
        assert ef < 1e-13 and er < 2e-14 and ex < 5e-8, (stiffness, ef, er, ex)
    # a different hand from the geometry's is refused
    m["hand"] = "left"
    with pytest.raises(ParameterError, match=r"^invalid key 'mesh\[0\]\.hand' = 'left': allowed the hand of mesh\[0\]"):
        geardyn.System.from_dict(d)


def test_the_example_round_trips_through_toml(tmp_path):
    s = geardyn.load_system(EXAMPLE)
    p = tmp_path / "back.toml"
    s.to_toml(p)
    back = geardyn.load_system(p)
    assert back == s and back.core_dict() == s.core_dict()
    assert back.core_dict()["meshes"][0]["helix_angle_deg"] == 20.0 and back.core_dict()["bodies"][0]["spatial"]


def test_a_gear_with_one_helical_mesh_has_its_frequencies_whatever_the_sense_of_its_spin():
    # the model turns every body counter-clockwise (the wheel's gyroscopic sign mirrored); its tilts
    # meet the train through one direction only, along which their dynamic stiffness is even in J w
    import numpy as np

    for psi in (0.0, 30.0):
        d = _example()
        d["mesh"][0]["orientation_deg"] = psi
        d["bearing"][1]["kry"] = 2.5e6  # anisotropic tilts too
        M, K, G = _hand_built(d)
        n = len(M)

        def positive(G):
            A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, G)]])
            lam = np.linalg.eigvals(A)
            return np.sort(lam.imag[lam.imag > 1e-6 * np.abs(lam).max()])

        flipped = G.copy()
        flipped[6:, 6:] *= -1
        a, b = positive(G), positive(flipped)
        # measured: 3.8e-15 and below
        assert (np.abs(a - b) / a).max() < 1e-13
        assert (np.abs(a - positive(0 * G)) / a).max() > 1e-4  # while the gyroscopic term itself matters
