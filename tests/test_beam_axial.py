"""Beam shafts with their axial DOFs through a TOML system (`[[shaft]] axial`, docs/model.md "Beam
shafts"; the physics is tested in crates/geardyn-core/src/train/axial_beam_tests.rs): the default
(true exactly where a helical mesh or an axial bearing is at a node), the DOF labels, the static
axial force of the helical example through the rods to the thrust bearings, the axial modes of a
rod fixed at one end against the discrete and the continuous closed forms, and the refusals."""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn import ParameterError
from geardyn.system.axial import axial_of

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _load(name: str) -> dict:
    return tomllib.loads((EXAMPLES / name).read_text())


def test_the_helical_example_keeps_z_and_its_thrust_bearings_carry_the_axial_force():
    d = _load("helical_beam_pair.toml")
    s = geardyn.System.from_dict(d)
    # left out in the description, the default taken where it is used: true with the helical mesh
    assert [e["axial"] for e in s.to_dict()["shaft"]] == [None, None]
    assert [axial_of(s.to_dict(), e) for e in s.to_dict()["shaft"]] == [True, True]
    ds = geardyn.simulate(s, revolutions=0.002).to_xarray()
    names = [n for n in ds.data_vars if n.startswith("s1.node0.")]
    assert names[:6] == [f"s1.node0.{q}" for q in ("x", "y", "z", "rx", "ry", "th")], names
    assert ds["s1.node1.z"].attrs["units"] == "m"
    mesh = d["mesh"][0]
    bb = math.atan(math.tan(math.radians(mesh["helix_angle_deg"])) * math.cos(math.radians(mesh["pressure_angle_deg"])))
    # the run starts at the static equilibrium: F_t tan(beta_b), F_t = T / r_b, on each thrust bearing
    want = d["torque"][0]["mean"] / d["body"][0]["base_radius"] * math.tan(bb)
    kz = {b["at"]: b.get("kz", 0.0) for b in d["bearing"]}
    pinion, wheel = kz["s1.node0"] * float(ds["s1.node0.z"][0]), kz["s2.node0"] * float(ds["s2.node0.z"][0])
    # measured: 4.5e-16, 1.1e-15 relative
    assert abs(pinion - want) < 1e-13 * want and abs(wheel + want) < 1e-13 * want, (pinion, wheel, want)
    # the rod between the thrust bearing and the pinion is compressed by F L / (E A)
    e = d["shaft"][0]
    ea = e["E"] * math.pi * e["elements"][0]["od"] ** 2 / 4
    squeeze = float(ds["s1.node1.z"][0] - ds["s1.node0.z"][0])
    # measured 2.1e-15 relative
    assert abs(squeeze - want * e["elements"][0]["L"] / ea) < 1e-12 * abs(squeeze), squeeze


def test_beam_trains_without_axial_loads_keep_their_five_dofs_per_node():
    s = geardyn.System.from_dict(_load("geared_beam_rotor.toml"))
    assert [axial_of(s.to_dict(), e) for e in s.to_dict()["shaft"]] == [False, False]
    names = list(geardyn.simulate(s, revolutions=0.01).state_names)
    assert not any(n.endswith(".z") for n in names) and names[:5] == [f"s1.node0.{q}" for q in ("x", "y", "rx", "ry", "th")]


def _rod(kz: float, elements: int = 8) -> dict:
    """A uniform rod (0.6 m, 40 mm, E = 2.1e9 Pa) held laterally at both ends and axially by `kz` at node 0."""
    return {
        "speed": {"body": "hub", "rpm": 100.0},
        "gravity": False,
        "body": [{"name": "hub", "kind": "rotor", "at": "r.node0", "J": 1e-6, "mass": 0.0}],
        "shaft": [{"kind": "beam", "name": "r", "E": 2.1e9, "nu": 0.3, "rho": 7810.0, "axial": True,
                   "elements": [{"L": 0.6 / elements, "od": 0.04}] * elements}],
        "bearing": [{"at": "r.node0", "kx": 1e8, "ky": 1e8, "kz": kz, "krx": 1e4, "kry": 1e4},
                    {"at": f"r.node{elements}", "kx": 1e8, "ky": 1e8}],
    }


def _axial_modes(kz: float) -> np.ndarray:
    m = geardyn.modes(geardyn.System.from_dict(_rod(kz)))
    z = [k for k, d in enumerate(m.dofs) if d.endswith(".z")]
    axial = np.sum(m.kinetic_shares[:, z], axis=1) > 1 - 1e-9
    assert all(m.whirl[k] == "" for k in np.flatnonzero(axial))
    return m.frequencies_hz[axial]


def test_a_fixed_free_rod_has_the_axial_modes_of_the_consistent_element():
    c, h = math.sqrt(2.1e9 / 7810.0), 0.6 / 8
    f = _axial_modes(1e11)[:3]
    # the discrete closed form of the chain of consistent rod elements, fixed-free: the modes are
    # sin(k x), k = (2n - 1) pi / (2 L), w^2 = 6 c^2 (1 - cos kh) / (h^2 (2 + cos kh))
    k = np.array([(2 * j - 1) * math.pi / 1.2 for j in (1, 2, 3)])
    discrete = c / h * np.sqrt(6 * (1 - np.cos(k * h)) / (2 + np.cos(k * h))) / (2 * math.pi)
    continuous = k * c / (2 * math.pi)
    # the axial support's compliance lowers every mode by E A / (kz L) to first order in 1 / kz (from
    # tan(k L) = kz / (E A k)): 4.398e-5 here
    rel = f / discrete - 1
    shift = -2.1e9 * math.pi * 0.02 ** 2 / (1e11 * 0.6)
    print("rod: f", f, "discrete", discrete, "rel", rel, "vs", shift, rel / shift - 1, "continuous", f / continuous - 1)
    # measured at kz = 1e11 N/m: -4.412e-5, -4.521e-5, -4.714e-5 (3.2e-3, 2.8e-2, 7.2e-2 off the first order,
    # the next orders of the 8-element chain growing with the mode)
    assert np.all(rel < 0) and abs(rel[0] / shift - 1) < 1e-2 and abs(rel[1] / shift - 1) < 0.06, rel / shift
    # against the continuous rod: the element's leading error (k h)^2 / 24 beside the support's shift
    # (measured: 3.4e-4 apart)
    lead = (k[0] * h) ** 2 / 24
    assert abs((f[0] / continuous[0] - 1 - shift) / lead - 1) < 1e-3


@pytest.mark.parametrize("change, msg", [
    (lambda d: d["bearing"][0].pop("kz"), r"^invalid key 'shaft\[0\]\.axial' = true: allowed for a shaft held axially"),
    (lambda d: d["shaft"][0].update(axial=False), r"^invalid key 'bearing\[0\]\.kz' = 100000000000\.0 \(N/m\): allowed "
                                                  r"only for a bearing of a spatial body \(spatial = true\) or at a node "
                                                  r"of a beam shaft with axial = true .*'r' has axial = false"),
])
def test_bad_axial_keys_are_refused_by_name(change, msg):
    d = _rod(1e11, elements=3)
    change(d)
    with pytest.raises(ParameterError, match=msg):
        geardyn.System.from_dict(d)


def test_each_axial_shaft_needs_its_own_thrust_bearing():
    # through the helical mesh alone the wheel's shaft could screw along the pinion's helix (turning as it
    # slides), a second free motion beside the train's rigid rotation: refused, by name, as the default
    d = _load("helical_beam_pair.toml")
    d["bearing"][2].pop("kz")
    d["bearing"][2].pop("cz")
    with pytest.raises(ParameterError, match=r"^invalid key 'shaft\[1\]\.axial' = true \(the default with a helical "
                                             r"mesh at a node\): allowed for a shaft held axially \(no \[\[bearing\]\] "
                                             r"with kz > 0 at a node of 's2'.*screw motion"):
        geardyn.System.from_dict(copy.deepcopy(d))
    # with axial = false the wheel's shaft holds its gear axially: the train has its static state
    d["shaft"][1]["axial"] = False
    names = list(geardyn.simulate(geardyn.System.from_dict(copy.deepcopy(d)), revolutions=0.002).state_names)
    assert "s1.node1.z" in names and "s2.node2.z" not in names
    d["bearing"][0].pop("kz")
    # axial = false holds the shafts axially (z left out): the helical mesh acts on the nodes' tilts
    for e in d["shaft"]:
        e["axial"] = False
    for b in d["bearing"]:
        b.pop("cz", None)
    names = list(geardyn.simulate(geardyn.System.from_dict(d), revolutions=0.01).state_names)
    assert not any(n.endswith(".z") for n in names)


@pytest.mark.parametrize("boundary", ["attached", "nodes"])
def test_a_reduced_axial_shaft_keeps_z_at_its_kept_nodes(boundary):
    d = _load("helical_beam_pair.toml")
    full = geardyn.modes(geardyn.System.from_dict(d)).frequencies_hz
    # the interior: the condensed node 2 (6 DOFs with z) and, with boundary = "attached", the tilts of
    # the bearing nodes 0 and 3 (nothing acts on them; the helical mesh acts on the pinion's at node 1)
    interior = 6 if boundary == "nodes" else 10
    d["shaft"][0].update(modes=interior, boundary=boundary)
    m = geardyn.modes(geardyn.System.from_dict(d))
    assert [n for n in m.dofs if n.startswith("s1.node2") or n.startswith("s1.mode")] == [f"s1.mode{k}" for k in range(1, interior + 1)]
    assert {"s1.node0.z", "s1.node1.z", "s1.node3.z", "s1.node1.rx", "s1.node1.ry"} <= set(m.dofs)
    assert ({"s1.node0.rx", "s1.node3.ry"} <= set(m.dofs)) == (boundary == "nodes")
    # every interior mode: an exact change of coordinates
    err = np.max(np.abs(m.frequencies_hz[1:] / full[1:] - 1))
    # measured 5.3e-14 (nodes), ATTACHED_ERR (attached) (the gyroscopic modes at the example's 3000 r/min)
    assert err < 1e-12, err
    d["shaft"][0]["modes"] = interior + 1
    tilts = "" if boundary == "nodes" else r" and the 4 condensed tilts of its kept nodes"
    with pytest.raises(ParameterError, match=rf"^invalid key 'shaft\[0\]\.modes' = {interior + 1}: allowed 0 to "
                                             rf"{interior} \(6 DOFs of each of the 1 condensed nodes of 's1'{tilts}\)"):
        geardyn.System.from_dict(d)


def test_a_spatial_gear_meshing_with_an_axial_shaft_needs_its_own_axial_bearing():
    d = _load("helical_beam_pair.toml")
    d["shaft"] = d["shaft"][:1]
    wheel = d["body"][1]
    wheel.pop("at")
    wheel.update(lateral=True, spatial=True, Id=1.8e-2)
    d["bearing"] = d["bearing"][:2] + [{"body": "wheel", "kx": 6e8, "ky": 6e8, "krx": 4e6, "kry": 4e6}]
    with pytest.raises(ParameterError, match=r"^invalid key 'body\[1\]\.spatial' = true: allowed for a body held "
                                             r"axially"):
        geardyn.System.from_dict(copy.deepcopy(d))
    d["bearing"][2]["kz"] = 3e8
    s = geardyn.System.from_dict(d)
    # (the lumped bodies first in the state, then the shafts' nodes)
    assert [n for n in geardyn.simulate(s, revolutions=0.002).state_names if n.endswith(".z")] == [
        "wheel.z", "s1.node0.z", "s1.node1.z", "s1.node2.z", "s1.node3.z"]


def test_the_axial_dofs_leave_the_other_modes_and_their_whirl_as_they_are():
    # z is exactly decoupled in a straight shaft: the rod's bending and torsional modes (frequencies, whirl
    # ratios read off each node's x, y) are those of the same rod with axial = false
    with_z = geardyn.modes(geardyn.System.from_dict(_rod(1e11)))
    d = _rod(1e11)
    d["shaft"][0]["axial"] = False
    d["bearing"][0].pop("kz")
    without = geardyn.modes(geardyn.System.from_dict(d))
    z = [k for k, n in enumerate(with_z.dofs) if n.endswith(".z")]
    other = np.sum(with_z.kinetic_shares[:, z], axis=1) < 1e-9
    assert np.sum(other) == len(without) and np.sum(~other) == len(z)
    f = with_z.frequencies_hz[other]
    df = np.max(np.abs(f[1:] / without.frequencies_hz[1:] - 1))
    dr = np.max(np.abs(with_z.whirl_ratios[other] - without.whirl_ratios))
    print("other modes: frequencies within", df, "whirl ratios within", dr)
    # measured: 4.7e-13 (two eigenproblems of different sizes), 3.3e-16
    assert df < 5e-12 and dr < 1e-13, (df, dr)
    assert list(np.asarray(with_z.whirl)[other]) == list(without.whirl)


def test_the_default_follows_the_description_as_it_is_changed():
    # a spur pair on beam shafts (no axial DOFs) made helical later: the default gives its shafts z
    d = _load("helical_beam_pair.toml")
    d["mesh"][0].update(helix_angle_deg=0.0)
    d["mesh"][0].pop("hand")
    for b in d["bearing"]:
        b.pop("kz", None)
        b.pop("cz", None)
    s = geardyn.System.from_dict(d)
    assert not any(n.endswith(".z") for n in geardyn.simulate(s, revolutions=0.002).state_names)
    helical = s.replace({"mesh.0.helix_angle_deg": 20.0, "mesh.0.hand": "right", "bearing.0.kz": 2e8, "bearing.2.kz": 3e8})
    assert "s2.node1.z" in list(geardyn.simulate(helical, revolutions=0.002).state_names)
    # with the helix but no thrust bearing: the default's axial shafts are unheld
    with pytest.raises(ParameterError, match=r"^invalid key 'shaft\[0\]\.axial' = true \(the default with a helical "
                                             r"mesh at a node\): allowed for a shaft held axially"):
        s.replace({"mesh.0.helix_angle_deg": 20.0, "mesh.0.hand": "right"})
