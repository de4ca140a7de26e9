"""Beam shafts in a gear train ([[shaft]] kind = "beam", bodies at nodes): the train's linear parts
against geardyn.rotor's matrices, its gyroscopic modes against geardyn.rotor.whirl_modes, a geared
pair on very stiff beam shafts against the lumped model, the modal energy moving into the shafts as
they soften, and the keys' errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import geardyn
from geardyn import rotor
from geardyn.errors import ParameterError
from geardyn.model import compiled

STEEL = {"E": 2.1e11, "nu": 0.3, "rho": 7810.0}
ELEMENTS = [{"L": 0.08, "od": 0.04}, {"L": 0.1, "od": 0.05, "id": 0.02}, {"L": 0.1, "od": 0.05, "id": 0.02},
            {"L": 0.08, "od": 0.04}]


def _rotor_system(c: float = 0.0, rpm: float = 6000.0, **shaft) -> geardyn.System:
    """One beam shaft, a disc at node 2, journals at nodes 0 and 4 on bearings; no mesh."""
    return geardyn.System(
        shaft=[{"kind": "beam", "name": "s", **STEEL, "elements": ELEMENTS, **shaft}],
        body=[{"name": "disc", "kind": "rotor", "at": "s.node2", "J": 0.02, "mass": 6.0, "Id": 0.012},
              {"name": "j0", "kind": "rotor", "at": "s.node0", "J": 1e-5, "mass": 0.2},
              {"name": "j4", "kind": "rotor", "at": "s.node4", "J": 1e-5, "mass": 0.2}],
        bearing=[{"body": "j0", "kx": 5e7, "ky": 8e7, "cx": c, "cy": c},
                 {"body": "j4", "kx": 5e7, "ky": 8e7, "cx": c, "cy": c}],
        speed={"body": "disc", "rpm": rpm})


def _same_rotor(c: float = 0.0) -> rotor.BeamShaft:
    return rotor.BeamShaft(
        material=rotor.Material(**STEEL), elements=[rotor.Element(**e) for e in ELEMENTS],
        discs=[rotor.Disc(2, 6.0, 0.02, 0.012), rotor.Disc(0, 0.2, 1e-5, 0.5e-5), rotor.Disc(4, 0.2, 1e-5, 0.5e-5)],
        bearings=[rotor.Bearing(0, kxx=5e7, kyy=8e7, cxx=c), rotor.Bearing(4, kxx=5e7, kyy=8e7, cxx=c)])


KEEP = [6 * (r // 5) + (0, 1, 3, 4, 5)[r % 5] for r in range(25)]


def test_the_linear_parts_are_geardyn_rotors_matrices_without_the_axial_dofs():
    s = _rotor_system(c=700.0)
    lin = compiled(s).linearization()
    mats = _same_rotor(c=700.0).matrices()
    w = 2 * math.pi * 6000.0 / 60.0
    assert list(lin["labels"][:5]) == ["s.node0.x", "s.node0.y", "s.node0.rx", "s.node0.ry", "s.node0.th"]
    k = np.ix_(KEEP, KEEP)
    for ours, theirs in ((lin["M"], mats.M[k]), (lin["K"], mats.K[k]), (lin["C"], mats.C[k]),
                         (lin["gyroscopic"], w * mats.G[k])):
        ours = np.asarray(ours).reshape(25, 25)
        # the same element matrices through the train's assembly: measured 0 (exact)
        assert np.max(np.abs(ours - theirs)) <= 1e-14 * np.max(np.abs(theirs))


def test_the_trains_gyroscopic_modes_are_the_rotors_whirl_modes():
    third = []
    for rpm in (1.0, 6000.0, 30000.0):
        s = _rotor_system(rpm=rpm)
        m = geardyn.modes(s)
        ours = np.sort(m.frequencies_hz[~m.rigid])
        wm = _same_rotor().whirl_modes(rpm)
        theirs = np.sort(wm.frequency_hz[wm.kind != "axial"])
        assert len(ours) == len(theirs) == 24
        rel = np.max(np.abs(ours - theirs) / theirs)
        # measured 1.3e-14, 8.0e-14, 2.9e-14 (two eigensolvers of the same matrices)
        assert rel < 1e-12, (rpm, rel)
        third.append(ours[2:4])
    # the disc's conical pair splits with speed, backward down and forward up (992 / 1167 Hz at rest,
    # 906 / 1249 Hz at 30000 r/min)
    assert third[2][0] < third[0][0] - 50.0 and third[2][1] > third[0][1] + 50.0, third


#: The journals' polar inertia at the bearing nodes (kg m^2; the smallest a body may have).
J_JOURNAL = 1.0001e-6


def _pair(E_factor: float | None, lumped: bool = False, mesh: dict | None = None) -> geardyn.System:
    """A spur pair; each gear at mid-span of a uniform beam shaft on two end bearings, or (lumped)
    a lumped lateral gear with the shaft's mass and polar inertia added and both bearings' springs."""
    l, od = 0.1, 0.04
    a = math.pi * od ** 2 / 4
    m_shaft, j_shaft = 7810.0 * a * 2 * l, 7810.0 * (math.pi * od ** 4 / 32) * 2 * l
    gears = [("pinion", 0.0376, 20, 1.2, 1.1e-3), ("wheel", 0.0658, 35, 3.5, 9.6e-3)]
    if mesh and "geometry" in mesh:
        # the base circles of the geometry's module and 20 degree pressure angle (near the radii above)
        rb = {z: mesh["geometry"]["module"] * z * math.cos(math.radians(20.0)) / 2 for _, _, z, _, _ in gears}
        gears = [(n, rb[z], z, m, j) for n, _, z, m, j in gears]
    if lumped:
        body = [{"name": n, "kind": "gear", "J": j + j_shaft + 2 * J_JOURNAL, "mass": m + m_shaft, "lateral": True,
                 "base_radius": rb, "teeth": z} for n, rb, z, m, j in gears]
        bearing = [{"body": n, "kx": 4e8, "ky": 4e8, "cx": 1200.0, "cy": 1200.0} for n, *_ in gears]
        shaft = []
    else:
        E = 2.1e11 * E_factor
        body, bearing, shaft = [], [], []
        for k, (n, rb, z, m, j) in enumerate(gears):
            shaft.append({"kind": "beam", "name": f"s{k}", "E": E, "nu": 0.3, "rho": 7810.0,
                          "elements": [{"L": l, "od": od}, {"L": l, "od": od}]})
            body.append({"name": n, "kind": "gear", "J": j, "mass": m, "base_radius": rb, "teeth": z,
                         "at": f"s{k}.node1", "Id": 0.0})
            for end in (0, 2):
                body.append({"name": f"{n}_j{end}", "kind": "rotor", "J": J_JOURNAL, "mass": 0.0,
                             "at": f"s{k}.node{end}", "Id": 0.0})
                bearing.append({"body": f"{n}_j{end}", "kx": 2e8, "ky": 2e8, "cx": 600.0, "cy": 600.0})
    return geardyn.System(body=body, bearing=bearing, shaft=shaft,
                          mesh=[{"gear_a": "pinion", "gear_b": "wheel", "km": 3e8, "cm": 300.0, "b": 2e-5, **(mesh or {})}],
                          torque=[{"body": "pinion", "mean": 100.0}, {"body": "wheel", "mean": -175.0}],
                          speed={"body": "pinion", "rpm": 3000.0}, gravity=False)


def test_a_pair_on_very_stiff_beam_shafts_has_the_lumped_models_modes_and_energy_moves_into_softer_shafts():
    lumped = geardyn.modes(_pair(None, lumped=True))
    f_l = np.sort(lumped.frequencies_hz[~lumped.rigid])
    errs = []
    for factor in (1e2, 1e3):
        m = geardyn.modes(_pair(factor))
        f = m.frequencies_hz[~m.rigid]
        # each lumped mode has a beam mode beside it (the beam adds the shafts' tilting and elastic modes)
        errs.append(max(np.min(np.abs(f - fl)) / fl for fl in f_l))
    # the error falls as the shafts stiffen, as 1/E (measured 1.03e-2 at E x 100, 1.04e-3 at E x 1000)
    assert errs[1] < 0.12 * errs[0] and errs[1] < 1.5e-3, errs
    # the modal strain energy of the mesh mode (the lumped model's highest) moves into the shafts as they soften
    shares = []
    for factor in (1e3, 1.0, 0.05):
        m = geardyn.modes(_pair(factor))
        el = list(m.elements)
        mesh = el.index("mesh[0]")
        shafts = [el.index("shaft[0]"), el.index("shaft[1]")]
        i = int(np.argmax(m.energy_shares[:, mesh]))
        shares.append(float(m.energy_shares[i, shafts].sum()))
    assert shares[0] < shares[1] < shares[2], shares
    # measured 3.0e-5 (E x 1000), 0.036 (steel), 0.071 (E x 0.05): at stiff shafts about 1/E
    assert shares[0] < 1e-4 and shares[2] > 0.05 and shares[0] < 2e-3 * shares[1], shares


def test_a_short_response_on_very_stiff_beam_shafts_is_the_lumped_models():
    t1 = 0.01
    outs = []
    for s in (_pair(None, lumped=True), _pair(1e3)):
        run = geardyn.simulate(s, t_end=t1, t_eval=np.linspace(0.0, t1, 41), rtol=1e-9)
        outs.append(np.asarray(run["delta[0]"]))
    scale = np.max(np.abs(outs[0]))
    err = np.max(np.abs(outs[1] - outs[0])) / scale
    # measured 6.6e-7, the same at E x 100: over 10 ms from the static state the mesh deflection
    # follows the torsional dynamics, which the stiff shafts leave as the lumped model's
    assert err < 2e-6, err


#: The mesh stiffness of the pair's involute geometry (module 4 mm, 20 mm face: a table over the
#: mesh period with the jumps of the contact-ratio change) with an eccentric transmission error and a
#: series of its harmonics.
TABLE_MESH = {"stiffness": "table", "geometry": {"module": 0.004, "face_width": 0.02},
              "er": 4e-6, "te_cos": [1.5e-6, 5e-7], "te_sin": [8e-7]}


def test_a_table_stiffness_and_a_transmission_error_series_on_stiff_beam_shafts_approach_the_lumped_models():
    """The geometry's mesh options on beam nodes (the involute geometry's stiffness table with its
    jumps, the eccentric TE and a TE series): over 10 ms from the static state the mesh deflection of
    the pair on stiff beam shafts approaches the lumped pair's as 1/E, as the modes do with the
    harmonic mesh above."""
    t1 = 0.01
    t_eval = np.linspace(0.0, t1, 41)
    ref = np.asarray(geardyn.simulate(_pair(None, lumped=True, mesh=TABLE_MESH), t_end=t1, t_eval=t_eval, rtol=1e-9)["delta[0]"])
    scale = np.max(np.abs(ref))
    errs = [np.max(np.abs(np.asarray(geardyn.simulate(_pair(f, mesh=TABLE_MESH), t_end=t1, t_eval=t_eval,
                                                      rtol=1e-9)["delta[0]"]) - ref)) / scale for f in (1e2, 1e3)]
    # measured 5.1e-3 (E x 100) and 5.3e-4 (E x 1000): the table's jumps ring the shafts' stiff modes,
    # which stiffer shafts push up and out (the harmonic mesh: 6.6e-7 at both)
    assert errs[1] < 0.12 * errs[0] and errs[1] < 1e-3, errs
    # the table's jumps and the TE make the mesh deflection vary: measured 32 % of its largest value
    assert np.ptp(ref[10:]) > 0.2 * scale, np.ptp(ref[10:]) / scale


@pytest.mark.parametrize("change, message", [
    ({"shaft": [{"kind": "beam", "name": "s", **STEEL}]}, "missing key 'shaft[0].elements'"),
    ({"shaft": [{"kind": "beam", "name": "s", "E": 2e11, "rho": 7800.0, "elements": ELEMENTS}]},
     "shaft[0].G'/'shaft[0].nu"),
    ({"shaft": [{"kind": "beam", "name": "s", **STEEL, "elements": [{"L": 0.1, "od": 0.04, "id": 0.05}]}]},
     "shaft[0].elements[0].id"),
    ({"shaft": [{"kind": "beam", "name": "s", **STEEL, "elements": ELEMENTS, "kt": 1e4}]}, "shaft[0].kt"),
    ({"shaft": [{"kind": "torsional", "body_a": "disc", "kt": 1e4, "E": 2e11}]}, "shaft[0].E"),
    ({"shaft": [{"kind": "torsional", "kt": 1e4}]}, "missing key 'shaft[0].body_a'"),
    ({"shaft": [{"kind": "beam", "name": "disc", **STEEL, "elements": ELEMENTS}]}, "shaft[0].name"),
    ({"shaft": [{"kind": "bent", "name": "s"}]}, "shaft[0].kind"),
])
def test_bad_shaft_keys_are_refused_by_name(change, message):
    d = _rotor_system().to_dict()
    d.update(change)
    with pytest.raises(ParameterError, match=message.replace("[", r"\[").replace("]", r"\]").replace(".", r"\.")):
        geardyn.System.from_dict(d).core_model()


@pytest.mark.parametrize("at, message", [
    ("s.node9", "body[0].at' = 's.node9'"),
    ("t.node1", "body[0].at' = 't.node1'"),
    ("s.node0", "body[1].at' = 's.node0'"),  # j0 is there already: the second body there is refused
    ("s-node1", "body[0].at"),
])
def test_bad_body_nodes_are_refused_by_name(at, message):
    d = _rotor_system().to_dict()
    d["body"][0]["at"] = at
    with pytest.raises(ParameterError, match=message.replace("[", r"\[").replace("]", r"\]").replace(".", r"\.")):
        geardyn.System.from_dict(d).core_model()


def test_a_lumped_body_takes_no_Id():
    d = _rotor_system().to_dict()
    d["body"].append({"name": "motor", "kind": "rotor", "J": 0.1, "Id": 0.05})
    with pytest.raises(ParameterError, match=r"body\[3\]\.Id"):
        geardyn.System.from_dict(d)


def test_the_example_runs_modes():
    s = geardyn.load_system("examples/geared_beam_rotor.toml")
    m = geardyn.modes(s)
    assert s.n_states == 100 and m.stable


def test_a_beam_train_round_trips_through_toml():
    import tomllib
    s = geardyn.load_system("examples/geared_beam_rotor.toml")
    again = geardyn.System.from_dict(tomllib.loads(s.to_toml()))
    assert again == s and again.core_dict() == s.core_dict()
