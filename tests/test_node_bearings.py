"""Bearings at beam nodes ([[bearing]] at), cross-coupled and tilting coefficients, speed tables and
couplings ([[coupling]]): the damped whirl of a cross-coupled bearing at a node against geardyn.rotor,
the Jeffcott rotor's closed form with cross-coupled stiffness (the threshold kxy = c w), the undamped
modes refusing a circulatory stiffness, a speed table against the scalar bearing, two shafts joined by
a very stiff coupling against one shaft, and the keys' errors."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import geardyn
from geardyn import rotor
from geardyn.analysis.damped import damped_modes
from geardyn.errors import ParameterError
from geardyn.model import compiled

STEEL = {"E": 2.1e11, "nu": 0.3, "rho": 7810.0}
ELEMENTS = [{"L": 0.08, "od": 0.04}, {"L": 0.1, "od": 0.05, "id": 0.02}, {"L": 0.1, "od": 0.05, "id": 0.02},
            {"L": 0.08, "od": 0.04}]
#: A cross-coupled, tilting bearing (the rotor's names and the train's).
BRG = {"kx": 5e7, "ky": 8e7, "kxy": 1.5e7, "kyx": -2.0e7, "cx": 900.0, "cy": 1200.0, "cxy": 50.0, "cyx": -80.0}
TILT = 3e4, 4.0


def _train(rpm: float = 6000.0, **bearing) -> geardyn.System:
    """One beam shaft, a disc at node 2, bearings directly at nodes 0 and 4 (no bodies there)."""
    b = {**BRG, "krx": TILT[0], "kry": TILT[0], "crx": TILT[1], "cry": TILT[1], **bearing}
    return geardyn.System(
        shaft=[{"kind": "beam", "name": "s", **STEEL, "elements": ELEMENTS}],
        body=[{"name": "disc", "kind": "rotor", "at": "s.node2", "J": 0.02, "mass": 6.0, "Id": 0.012}],
        bearing=[{"at": "s.node0", **b}, {"at": "s.node4", **b}],
        speed={"body": "disc", "rpm": rpm})


def _rotor() -> rotor.BeamShaft:
    b = dict(kxx=BRG["kx"], kyy=BRG["ky"], kxy=BRG["kxy"], kyx=BRG["kyx"], cxx=BRG["cx"], cyy=BRG["cy"],
             cxy=BRG["cxy"], cyx=BRG["cyx"], k_tilt=TILT[0], c_tilt=TILT[1])
    return rotor.BeamShaft(material=rotor.Material(**STEEL), elements=[rotor.Element(**e) for e in ELEMENTS],
                           discs=[rotor.Disc(2, 6.0, 0.02, 0.012)], bearings=[rotor.Bearing(0, **b), rotor.Bearing(4, **b)])


def test_a_cross_coupled_bearing_at_a_node_whirls_as_geardyn_rotors():
    for rpm in (6000.0, 30000.0):
        ours = damped_modes(_train(rpm)).eigenvalues
        wm = _rotor().whirl_modes(rpm)
        theirs = wm.eigenvalues[wm.kind != "axial"]
        theirs = theirs[np.argsort(theirs.imag)]
        assert len(ours) == len(theirs) == 24
        rel = np.max(np.abs(ours - theirs) / np.abs(theirs))
        # measured 5.4e-14 and 5.2e-14 (two eigensolvers of the same matrices; the growth rates inside:
        # this bearing's cross-coupling destabilises a forward whirl near 2166 Hz, Re lambda = 22 1/s)
        assert rel < 1e-12, (rpm, rel)


def _jeffcott(kxy: float, c: float = 40.0) -> geardyn.System:
    """A lumped disc (m = 10 kg) on one isotropic bearing k = 1e6 N/m with damping c and the
    cross-coupled stiffness kxy = -kyx (the classic destabilising bearing)."""
    return geardyn.System(body=[{"name": "disc", "kind": "rotor", "J": 0.05, "mass": 10.0, "lateral": True}],
                          bearing=[{"body": "disc", "kx": 1e6, "ky": 1e6, "kxy": kxy, "kyx": -kxy, "cx": c, "cy": c}],
                          speed={"body": "disc", "rpm": 3000.0}, gravity=False)


def test_a_destabilising_cross_coupled_stiffness_grows_the_forward_whirl_above_c_w():
    m, k, c = 10.0, 1e6, 40.0
    w = math.sqrt(k / m)
    for kxy in (0.3 * c * w, 0.99 * c * w, 1.01 * c * w, 3.0 * c * w):
        lam = damped_modes(_jeffcott(kxy, c)).eigenvalues
        # z = x + i y: m lam^2 + c lam + k - i kxy = 0; the real system's eigenvalues are its roots and their conjugates
        roots = np.roots([m, c, k - 1j * kxy])
        closed = np.concatenate([roots, np.conj(roots)])
        closed = np.sort_complex(closed[closed.imag > 0])
        got = np.sort_complex(lam)
        assert len(got) == 2
        rel = np.max(np.abs(got - closed) / np.abs(closed))
        # measured 7.7e-16 to 1.5e-15 (a 4 x 4 eigenproblem)
        assert rel < 1e-13, rel
        # the growth rate of the forward whirl is (kxy - c w) / (2 m) to first order: its sign flips at kxy = c w
        assert (np.max(got.real) > 0) == (kxy > c * w), (kxy / (c * w), got)


def test_the_undamped_modes_refuse_a_circulatory_bearing_and_take_a_symmetric_one():
    with pytest.raises(ParameterError, match=r"bearing\[0\]\.kxy.*kyx.*circulatory.*geardyn\.analysis\.damped"):
        geardyn.modes(_jeffcott(1e4))
    # a symmetric cross-coupling is conservative: the undamped modes equal the damped ones without damping
    s = _train(6000.0, kxy=1.5e7, kyx=1.5e7, cx=0.0, cy=0.0, cxy=0.0, cyx=0.0, crx=0.0, cry=0.0)
    m = geardyn.modes(s)
    ours = np.sort(m.frequencies_hz[~m.rigid])
    theirs = np.sort(damped_modes(s).frequency_hz)
    rel = np.max(np.abs(ours - theirs) / theirs)
    # measured 3.3e-14
    assert len(ours) == len(theirs) and rel < 1e-12, rel


TABLE = {"rpm": [1000.0, 2000.0, 4000.0], "kx": [1e8, 2e8, 4e8], "kxy": [0.0, 1e7, 3e7], "cy": [100.0, 300.0, 300.0]}


def _tabled(rpm: float, **bearing) -> geardyn.System:
    b = {"ky": 2e8, "cx": 50.0, "speed_table": TABLE, **bearing}
    return geardyn.System(
        shaft=[{"kind": "beam", "name": "s", **STEEL, "elements": ELEMENTS}],
        body=[{"name": "disc", "kind": "rotor", "at": "s.node2", "J": 0.02, "mass": 6.0}],
        bearing=[{"at": "s.node0", **b}, {"at": "s.node4", "kx": 2e8, "ky": 2e8, "cx": 50.0, "cy": 50.0}],
        speed={"body": "disc", "rpm": rpm})


def _scalar(rpm: float, kx: float, kxy: float, cy: float) -> geardyn.System:
    return _tabled(rpm, speed_table=None, kx=kx, kxy=kxy, cy=cy)


def test_a_speed_table_at_a_table_speed_is_the_scalar_bearing_and_follows_the_speed():
    base = _tabled(2000.0)
    for rpm, kx, kxy, cy in ((1000.0, 1e8, 0.0, 100.0), (2000.0, 2e8, 1e7, 300.0), (4000.0, 4e8, 3e7, 300.0),
                             (1500.0, 1.5e8, 0.5e7, 200.0), (3000.0, 3e8, 2e7, 300.0)):
        # a new speed (as a sweep over speed sets it) re-evaluates the table
        a = compiled(base.replace({"speed.rpm": rpm})).linearization()
        b = compiled(_scalar(rpm, kx, kxy, cy)).linearization()
        # exact: the table's values at its speeds, and the midpoints exact in floating point
        for key in ("K", "C"):
            assert np.array_equal(a[key], b[key]), (rpm, key)
    with pytest.raises(ParameterError, match=r"bearing\[0\]\.speed_table\.rpm.*5000 r/min.*1000 to 4000 r/min"):
        compiled(_tabled(5000.0)).linearization()


def _two_shafts(k: float, kt: float) -> geardyn.System:
    """Shaft `a` (elements 0, 1) and shaft `b` (elements 2, 3) of ELEMENTS joined by a coupling
    between a.node2 and b.node0 of stiffness k (lateral), k (tilts, N m/rad), kt (torsion)."""
    return geardyn.System(
        shaft=[{"kind": "beam", "name": "a", **STEEL, "elements": ELEMENTS[:2]},
               {"kind": "beam", "name": "b", **STEEL, "elements": ELEMENTS[2:]}],
        body=[{"name": "disc", "kind": "rotor", "at": "b.node0", "J": 0.02, "mass": 6.0, "Id": 0.012}],
        bearing=[{"at": "a.node0", "kx": 5e7, "ky": 8e7}, {"at": "b.node2", "kx": 5e7, "ky": 8e7}],
        coupling=[{"a": "a.node2", "b": "disc", "kx": k, "ky": k, "krx": k, "kry": k, "kt": kt}],
        speed={"body": "disc", "rpm": 6000.0})


def _one_shaft() -> geardyn.System:
    return geardyn.System(
        shaft=[{"kind": "beam", "name": "s", **STEEL, "elements": ELEMENTS}],
        body=[{"name": "disc", "kind": "rotor", "at": "s.node2", "J": 0.02, "mass": 6.0, "Id": 0.012}],
        bearing=[{"at": "s.node0", "kx": 5e7, "ky": 8e7}, {"at": "s.node4", "kx": 5e7, "ky": 8e7}],
        speed={"body": "disc", "rpm": 6000.0})


def test_two_shafts_joined_by_a_very_stiff_coupling_are_one_shaft():
    one = geardyn.modes(_one_shaft())
    f1 = np.sort(one.frequencies_hz[~one.rigid])[:8]
    errs = []
    for k in (1e10, 1e12):
        m = geardyn.modes(_two_shafts(k, k))
        f2 = np.sort(m.frequencies_hz[~m.rigid])[:8]
        errs.append(float(np.max(np.abs(f2 - f1) / f1)))
    # the coupled pair has the node twice (the coupling's own modes far above): the lowest 8 frequencies
    # within 2.1e-2 at k = 1e9, 1.7e-3 at 1e10, 1.7e-4 at 1e11, 1.7e-5 at 1e12 (falling as 1/k); at 1e13
    # the coupling's modes are so far above that the modes' rigid-body tolerance takes the lowest for rigid
    assert errs[0] < 3e-3 and errs[1] < 3e-5 and errs[1] < 0.02 * errs[0], errs


def test_the_undamped_coupled_train_conserves_energy():
    # no damping anywhere, a symmetric coupling: the Hamiltonian 1/2 v M v + 1/2 q K q of the linear
    # train is constant along the linear flow x' = A x (the matrix exponential, exact)
    import scipy.linalg

    s = _two_shafts(1e8, 1e5).replace(gravity=False)
    lin = compiled(s).linearization()
    M, K, G = (np.asarray(lin[k]) for k in ("M", "K", "gyroscopic"))
    n = M.shape[0]
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ G]])
    rng = np.random.default_rng(3)
    x = rng.standard_normal(2 * n) * 1e-6
    energy = lambda z: 0.5 * z[n:] @ M @ z[n:] + 0.5 * z[:n] @ K @ z[:n]  # noqa: E731
    e0 = energy(x)
    worst = max(abs(energy(scipy.linalg.expm(A * t) @ x) - e0) / e0 for t in (1e-4, 1e-3, 1e-2))
    # measured 4.1e-13 (the exponential's round-off over a stiff spectrum)
    assert np.allclose(K, K.T, rtol=0, atol=1e-9 * np.max(np.abs(K))) and worst < 1e-11, worst


@pytest.mark.parametrize("bearing, message", [
    ({"kx": 1e7, "ky": 1e7}, r"missing key 'bearing\[0\]\.body'.*or 'bearing\[0\]\.at'.*exactly one"),
    ({"body": "disc", "at": "s.node0", "kx": 1e7, "ky": 1e7}, r"'bearing\[0\]\.body'/'bearing\[0\]\.at'.*exactly one"),
    ({"at": "s.node9", "kx": 1e7, "ky": 1e7}, r"'bearing\[0\]\.at' = 's\.node9'.*s\.node0 to s\.node4"),
    ({"at": "t.node0", "kx": 1e7, "ky": 1e7}, r"'bearing\[0\]\.at' = 't\.node0'.*beam shafts: s"),
    ({"at": "s.node0", "kx": 1e7, "ky": 1e7, "kxy": "x"}, r"'bearing\[0\]\.kxy' = 'x'"),
    ({"at": "s.node0", "kx": 1e7, "ky": 1e7, "krx": -1.0}, r"'bearing\[0\]\.krx' = -1"),
    ({"at": "s.node0", "kind": "ball", "elements": 8, "pitch_diameter": 0.05, "element_diameter": 0.01,
      "contact_stiffness": 1e10}, r"'bearing\[0\]\.at'.*only with kind = 'linear'"),
    ({"at": "s.node0", "ky": 1e7, "kx": 1e7, "speed_table": {"rpm": [1.0, 2.0], "kx": [1.0, 2.0]}},
     r"'bearing\[0\]\.kx' = 10000000\.0.*only without 'bearing\[0\]\.speed_table\.kx'"),
    ({"at": "s.node0", "ky": 1e7, "speed_table": {"rpm": [2.0, 1.0], "kx": [1.0, 2.0]}},
     r"'bearing\[0\]\.speed_table\.rpm\[1\]' = 1\.0.*strictly ascending"),
    ({"at": "s.node0", "ky": 1e7, "speed_table": {"rpm": [1.0, 2.0], "kx": [1.0]}},
     r"'bearing\[0\]\.speed_table\.kx'.*one value per speed"),
    ({"at": "s.node0", "ky": 1e7, "speed_table": {"rpm": [1.0, 2.0], "kz": [1.0, 2.0]}},
     r"unknown key 'bearing\[0\]\.speed_table\.kz'"),
    ({"at": "s.node0", "ky": 1e7, "speed_table": {"rpm": [1.0, 2.0], "kx": [1.0, -2.0]}},
     r"'bearing\[0\]\.speed_table\.kx\[1\]' = -2\.0 \(N/m\): allowed a finite number >= 0"),
])
def test_bad_bearing_keys_are_refused_by_name(bearing, message):
    with pytest.raises(ParameterError, match=message):
        geardyn.System(shaft=[{"kind": "beam", "name": "s", **STEEL, "elements": ELEMENTS}],
                       body=[{"name": "disc", "kind": "rotor", "at": "s.node2", "J": 0.02, "mass": 6.0}],
                       bearing=[bearing, {"at": "s.node4", "kx": 1e7, "ky": 1e7}], speed={"body": "disc", "rpm": 100.0})


def test_tilts_on_a_lumped_body_are_refused():
    with pytest.raises(ParameterError, match=r"'bearing\[0\]\.krx' = 10\.0.*'disc' is a lumped body"):
        geardyn.System(body=[{"name": "disc", "kind": "rotor", "J": 0.05, "mass": 10.0, "lateral": True}],
                       bearing=[{"body": "disc", "kx": 1e6, "ky": 1e6, "krx": 10.0}], speed={"body": "disc", "rpm": 1.0})


@pytest.mark.parametrize("coupling, message", [
    ({"a": "a.node2", "b": "a.node1", "kx": 1.0}, r"'coupling\[0\]\.b' = 'a\.node1'.*another shaft"),
    ({"a": "a.node2", "b": "disc"}, r"'coupling\[0\]\.kx' = 0\.0.*at least one stiffness"),
    ({"a": "a.node7", "b": "disc", "kx": 1.0}, r"'coupling\[0\]\.a' = 'a\.node7'.*a\.node0 to a\.node2"),
    ({"a": "a.node2", "b": "nobody", "kx": 1.0}, r"'coupling\[0\]\.b' = 'nobody'"),
    ({"a": "a.node2", "b": "hub", "kx": 1.0, "krx": 1.0}, r"'coupling\[0\]\.krx' = 1\.0.*both ends are beam nodes"),
    ({"a": "a.node2", "b": "disc", "kx": -1.0}, r"'coupling\[0\]\.kx' = -1"),
    ({"a": "a.node2", "b": "disc", "kx": 1.0, "kz": 1.0}, r"unknown key 'coupling\[0\]\.kz'"),
])
def test_bad_couplings_are_refused_by_name(coupling, message):
    with pytest.raises(ParameterError, match=message):
        geardyn.System.from_dict({
                "shaft": [{"kind": "beam", "name": "a", **STEEL, "elements": ELEMENTS[:2]},
                          {"kind": "beam", "name": "b", **STEEL, "elements": ELEMENTS[2:]},
                          {"body_a": "hub", "body_b": "disc", "kt": 1e4}],
                "body": [{"name": "disc", "kind": "rotor", "at": "b.node0", "J": 0.02, "mass": 6.0},
                         {"name": "hub", "kind": "rotor", "J": 0.02, "mass": 6.0, "lateral": True}],
                "bearing": [{"at": "a.node0", "kx": 5e7, "ky": 8e7}, {"at": "b.node2", "kx": 5e7, "ky": 8e7},
                            {"body": "hub", "kx": 5e7, "ky": 8e7}],
                "coupling": [coupling], "speed": {"body": "disc", "rpm": 100.0}})


def test_coupled_ends_at_different_speeds_are_refused_by_the_cli_without_traceback(tmp_path):
    toml = tmp_path / "bad.toml"
    toml.write_text("""
[[shaft]]
kind = "beam"
name = "a"
E = 2.1e11
nu = 0.3
rho = 7810.0
elements = [{L = 0.1, od = 0.04}]

[[shaft]]
kind = "beam"
name = "b"
E = 2.1e11
nu = 0.3
rho = 7810.0
elements = [{L = 0.1, od = 0.04}]

[[body]]
name = "pinion"
kind = "gear"
at = "a.node1"
J = 1e-3
mass = 1.0
base_radius = 0.03
teeth = 20

[[body]]
name = "wheel"
kind = "gear"
at = "b.node0"
J = 3e-3
mass = 2.0
base_radius = 0.06
teeth = 40

[[bearing]]
at = "a.node0"
kx = 1e8
ky = 1e8

[[bearing]]
at = "b.node1"
kx = 1e8
ky = 1e8

[[mesh]]
gear_a = "pinion"
gear_b = "wheel"
km = 1e8

[[coupling]]
a = "a.node0"
b = "b.node1"
kt = 1e4

[speed]
body = "pinion"
rpm = 1000.0
""")
    r = subprocess.run([sys.executable, "-c", "import sys; from geardyn.cli import main; sys.exit(main())", "modes", "--system", str(toml)], capture_output=True, text=True)
    assert r.returncode != 0 and "Traceback" not in r.stderr, r.stderr
    assert "coupling[0].b" in r.stderr and "different speeds" in r.stderr, r.stderr


def test_a_campbell_diagram_recomputes_the_modes_of_a_speed_table_at_each_speed():
    sym = {"rpm": [1000.0, 2000.0, 4000.0], "kx": [1e8, 2e8, 4e8], "kxy": [0.0, 1e7, 3e7], "kyx": [0.0, 1e7, 3e7]}
    s = _tabled(2000.0, speed_table=sym, cx=0.0, cy=0.0)
    assert geardyn.modes(s).speed_dependent
    c = geardyn.campbell(s, [1000.0, 2000.0, 3000.0, 4000.0], orders=(1,))
    for row, (rpm, kx, kxy) in zip(c.curves_hz, ((1000.0, 1e8, 0.0), (2000.0, 2e8, 1e7), (3000.0, 3e8, 2e7),
                                                  (4000.0, 4e8, 3e7))):
        m = geardyn.modes(_tabled(rpm, speed_table=None, kx=kx, kxy=kxy, kyx=kxy, cx=0.0, cy=0.0))
        # the scalar bearing with the table's values at that speed: the same eigenproblem (measured 0)
        assert np.array_equal(np.sort(row), np.sort(m.frequencies_hz)), rpm
    # the stiffer bearing at 4000 r/min raises the third mode by 1.8 % (380 -> 387 Hz)
    assert c.curves_hz[-1][2] > c.curves_hz[0][2] * 1.01


@pytest.mark.parametrize("make", [lambda: _tabled(2000.0), lambda: _two_shafts(1e9, 1e5), lambda: _train(3000.0)])
def test_node_bearings_tables_and_couplings_round_trip_through_toml(make, tmp_path):
    s = make()
    s.to_toml(tmp_path / "s.toml")
    back = geardyn.load_system(tmp_path / "s.toml")
    assert back.to_dict() == s.to_dict()
    assert compiled(back).linearization()["K"].tolist() == compiled(s).linearization()["K"].tolist()


def test_the_bearing_force_measures_take_the_cross_coupled_and_tabled_coefficients():
    from geardyn.analysis.response import layout

    for rpm in (1500.0, 2000.0, 3500.0):
        s = _tabled(rpm, kyx=-4e6, cxy=20.0)
        lay = layout(s)
        lin = compiled(s).linearization()
        labels = list(lin["labels"])
        rows = [labels.index("s.node0.x"), labels.index("s.node0.y")]
        K, C = np.asarray(lin["elements"]["bearing[0]"]), np.asarray(lin["C"])
        for d, r in zip(lay.bearings[0].directions, rows):
            # the force rows over q and q': the core's interpolated stiffness and damping rows (measured exact)
            assert d[0] == d[1] == 1.0
            assert np.array_equal(d[2], K[r]) and np.array_equal(d[3], C[r]), rpm


def test_cross_coupled_tilting_bearings_at_the_nodes_of_a_reduced_shaft():
    # a Craig-Bampton shaft keeps the bearings' nodes physical: with every interior mode it is the
    # full shaft, with fewer its whirl eigenvalues converge
    elements = [{"L": 0.05, "od": 0.04}] * 8
    b = {**BRG, "krx": TILT[0], "kry": TILT[0], "crx": TILT[1], "cry": TILT[1]}

    def system(modes=None):
        return geardyn.System(
            shaft=[{"kind": "beam", "name": "s", **STEEL, "elements": elements,
                    **({} if modes is None else {"modes": modes})}],
            body=[{"name": "disc", "kind": "rotor", "at": "s.node4", "J": 0.02, "mass": 6.0, "Id": 0.012}],
            bearing=[{"at": "s.node0", **b}, {"at": "s.node8", **b}], speed={"body": "disc", "rpm": 6000.0})

    full = damped_modes(system()).eigenvalues
    every = damped_modes(system(32)).eigenvalues
    # measured 1.3e-13 (all 32 interior modes: the 6 condensed nodes' 30 and the disc node's tilts, on
    # which nothing outside the shaft acts; the bearings' nodes keep theirs for the tilting coefficients)
    assert len(every) == len(full) == 44 and np.max(np.abs(every - full) / np.abs(full)) < 1e-11
    errs = [float(np.max(np.abs(damped_modes(system(m)).eigenvalues[:4] - full[:4]) / np.abs(full[:4])))
            for m in (2, 6, 15)]
    # measured 3.9e-3, 2.0e-4, 2.0e-5 on the lowest four (two whirl pairs; with boundary = "nodes", the
    # disc node's tilts physical too: 6.1e-3, 1.1e-4, 3.2e-6)
    assert errs[0] < 1e-2 and errs[1] < 4e-4 and errs[2] < 4e-5, errs


def test_the_static_equilibrium_on_a_cross_coupled_bearing():
    # the Jeffcott disc's weight on k, kxy = -kyx = q: k x + q y = 0, -q x + k y = -m g
    m, k, q, g = 10.0, 1e6, 5e4, 9.81
    model = compiled(_jeffcott(q).replace(gravity=True))
    x = np.asarray(model.static_equilibrium())
    labels = list(model.linearization()["labels"])
    got = x[labels.index("disc.x")], x[labels.index("disc.y")]
    want = m * g * q / (k * k + q * q), -m * g * k / (k * k + q * q)
    # measured 1.7e-16 and 0 relative
    assert abs(got[0] - want[0]) <= 1e-14 * abs(want[0]) and abs(got[1] - want[1]) <= 1e-14 * abs(want[1]), (got, want)
    # at a node of a beam train with tilts and a speed table: the accelerations vanish there (9.1e-10 and
    # 2.4e-10 m/s^2 against g, the round-off of stiffnesses of 1e8 over masses of 1e-2)
    for s in (_train(3000.0), _tabled(2500.0)):
        cm = compiled(s)
        x = np.asarray(cm.static_equilibrium())
        a = np.asarray(cm.rhs(0.0, x))[len(x) // 2:]
        assert np.max(np.abs(a)) < 1e-8, np.max(np.abs(a))


def test_a_run_up_beyond_a_speed_table_is_refused_by_name():
    s = geardyn.System(
        shaft=[{"kind": "beam", "name": "s", **STEEL, "elements": ELEMENTS},
               {"body_a": "motor", "body_b": "s_start", "kt": 1e4}],
        body=[{"name": "motor", "kind": "rotor", "J": 0.01},
              {"name": "s_start", "kind": "rotor", "at": "s.node0", "J": 1e-5, "mass": 0.1},
              {"name": "disc", "kind": "rotor", "at": "s.node2", "J": 0.02, "mass": 6.0}],
        bearing=[{"at": "s.node0", "ky": 2e8, "cx": 50.0, "speed_table": TABLE},
                 {"at": "s.node4", "kx": 2e8, "ky": 2e8, "cx": 50.0, "cy": 50.0}],
        speed={"body": "motor", "rpm": 2000.0})
    with pytest.raises(ParameterError, match=r"bearing\[0\]\.speed_table\.rpm.*5000 r/min.*1000 to 4000 r/min"):
        geardyn.runup(s, [1000.0, 5000.0], 0.05)
    # a circulatory table (kxy != kyx) has no undamped natural frequencies to mark: refused by name
    with pytest.raises(ParameterError, match=r"bearing\[0\]\.speed_table\.kxy.*run-up.*geardyn\.analysis\.damped"):
        geardyn.runup(s, [1000.0, 4000.0], 0.05)


def test_a_lumped_body_on_a_stiff_coupling_to_a_node_is_the_body_at_the_node():
    # a lateral lumped disc (x, y, th; no tilts) coupled to s.node2 by stiff kx, ky, kt against the same
    # disc at the node with Id = 0, at 1 r/min (the node's disc has a gyroscopic J w on the tilts)
    def system(coupled: float | None) -> geardyn.System:
        disc = {"name": "disc", "kind": "rotor", "J": 0.02, "mass": 6.0}
        return geardyn.System(
            shaft=[{"kind": "beam", "name": "s", **STEEL, "elements": ELEMENTS}],
            body=[{**disc, "at": "s.node2", "Id": 0.0} if coupled is None else {**disc, "lateral": True}],
            bearing=[{"at": "s.node0", "kx": 5e7, "ky": 8e7}, {"at": "s.node4", "kx": 5e7, "ky": 8e7}],
            coupling=[] if coupled is None else [{"a": "s.node2", "b": "disc", "kx": coupled, "ky": coupled,
                                                  "kt": coupled}],
            speed={"body": "disc", "rpm": 1.0})

    at = geardyn.modes(system(None))
    f0 = np.sort(at.frequencies_hz[~at.rigid])[:8]
    errs = []
    for k in (1e10, 1e12):
        m = geardyn.modes(system(k))
        errs.append(float(np.max(np.abs(np.sort(m.frequencies_hz[~m.rigid])[:8] - f0) / f0)))
    # measured 6.7e-3 at k = 1e10 and 6.6e-5 at 1e12 (as 1/k)
    assert errs[0] < 1e-2 and errs[1] < 1e-4 and errs[1] < 0.02 * errs[0], errs
