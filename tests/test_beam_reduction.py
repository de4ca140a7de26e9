"""The Craig-Bampton reduction of beam shafts ([[shaft]] modes = N, docs/model.md "Reduction of beam
shafts") on the geared rotor of examples/geared_beam_rotor.toml: all interior modes give the full
train's frequencies, fewer give upper bounds whose error falls with N; the static equilibrium at the
kept nodes is exact for every N (the constraint modes carry the boundary's statics, the Schur
complement); the rigid rotation and translations keep their inertia; the nonlinear response against
the full model's; the DOFs' names and order; the keys' errors."""

from __future__ import annotations

import inspect
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.errors import ParameterError
from geardyn.model import compiled
from geardyn.system.load import load_system
from geardyn.system.record import assembled_record, node_references

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
BASE = load_system(EXAMPLES / "geared_beam_rotor.toml")


def _system(d: dict) -> geardyn.System:
    takes = inspect.signature(geardyn.System.__init__).parameters
    return geardyn.System.from_dict({k: v for k, v in d.items() if k in takes or v})


def reduced(modes, s: geardyn.System = BASE, boundary: str | None = None) -> geardyn.System:
    d = s.to_dict()
    for e in d["shaft"]:
        e["modes"] = modes
        e["boundary"] = boundary
    return _system(d)


#: The interior of each shaft of BASE: its 2 condensed nodes (5 DOFs each) and, with the default
#: boundary ("attached": nothing acts on the tilts of the 3 kept nodes), the kept nodes' tilts.
INTERIOR = {"attached": 2 * 5 + 3 * 2, "nodes": 2 * 5}


def _freqs(s: geardyn.System) -> np.ndarray:
    m = geardyn.modes(s)
    return np.sort(m.frequencies_hz[~m.rigid])


@pytest.mark.parametrize("boundary", ["attached", "nodes"])
def test_all_interior_modes_give_the_full_trains_frequencies_and_fewer_give_upper_bounds(boundary):
    full = _freqs(BASE)
    everything = _freqs(reduced(INTERIOR[boundary], boundary=boundary))
    assert len(everything) == len(full)
    # measured 4.3e-14 (nodes), 5.5e-14 (attached)
    assert np.max(np.abs(everything - full) / full) < 1e-11
    errors = []
    for n in (0, 2, 4, 8):
        f = _freqs(reduced(n, boundary=boundary))[:8]
        assert np.all(f >= full[:8] * (1 - 1e-12)), n  # Rayleigh-Ritz: a subspace of the full model's
        errors.append(np.max((f - full[:8]) / full[:8]))
    # measured over the lowest 8 (679 to 2485 Hz): nodes 1.29e-2, 6.76e-3, 9.0e-5, 6.1e-5; attached
    # 9.93e-2, 2.68e-3, 7.25e-4, 3.26e-4 (a smaller boundary: fewer DOFs, 18 + N against 30 + N, and
    # the kept nodes' tilts among what the fixed-interface modes must carry)
    assert errors == sorted(errors, reverse=True) and errors[-1] < errors[0] / 100, errors
    assert errors[2] < {"nodes": 3e-4, "attached": 1.5e-3}[boundary], errors


def _by_label(s: geardyn.System, x: np.ndarray) -> dict[str, float]:
    labels = list(compiled(s).linearization()["labels"])
    return dict(zip(labels, x[: len(labels)]))


def test_the_static_equilibrium_at_the_kept_nodes_is_exact_for_any_number_of_modes():
    full = _by_label(BASE, geardyn.static_equilibrium(BASE))
    lateral = max(abs(v) for k, v in full.items() if not k.endswith(".th"))
    for n in (0, 4):
        s = reduced(n)
        ours = _by_label(s, geardyn.static_equilibrium(s))
        kept = [k for k in ours if ".mode" not in k]
        # x, y, th of the 3 kept nodes per shaft (their tilts condensed: nothing acts on them)
        assert len(kept) == 18 and all(k in full for k in kept)
        err = max(abs(ours[k] - full[k]) for k in kept)
        # measured 7.7e-18 m against 3.1e-4 m of lateral deflection (2.5e-14 of it)
        assert err < 1e-11 * lateral, (n, err)


@pytest.mark.parametrize("boundary", ["attached", "nodes"])
def test_the_modal_coordinates_follow_the_kept_nodes_and_the_record_lists_only_those(boundary):
    s = reduced(4, boundary=boundary)
    labels = list(compiled(s).linearization()["labels"])
    dofs = ("x", "y", "th") if boundary == "attached" else ("x", "y", "rx", "ry", "th")
    node = [f"{n}.{q}" for n in ("node0", "node2", "node4") for q in dofs]
    assert labels == ([f"s1.{n}" for n in node] + [f"s1.mode{j}" for j in range(1, 5)]
                      + [f"s2.{n}" for n in node] + [f"s2.mode{j}" for j in range(1, 5)])
    rec = assembled_record(s._d)
    assert [b["name"] for b in rec["bodies"]] == [f"s{k}.node{j}" for k in (1, 2) for j in (0, 2, 4)]
    tilts = [boundary == "nodes"] * 3
    assert [sh["beam"]["reduction"] for sh in rec["shafts"]] == [{"kept": [0, 2, 4], "modes": 4, "tilts": tilts}] * 2
    assert node_references(s._d) == {f"s{k}.node{j}" for k in (1, 2) for j in (0, 2, 4)}
    assert s.n_states == 2 * (len(labels))
    assert s.n_states == 2 * (26 if boundary == "attached" else 38)


def _rigid(s: geardyn.System, shaft: str, q: str) -> tuple[float, float]:
    """A shaft's rigid motion along `q` (x, y or th: 1 at every kept node, 0 on the modal coordinates):
    its inertia r^T M r and the largest force its own stiffness gives it, over |K|."""
    lin = compiled(s).linearization()
    r = np.array([1.0 if l.startswith(shaft + ".node") and l.endswith("." + q) else 0.0 for l in lin["labels"]])
    k = np.asarray(lin["elements"][f"shaft[{('s1', 's2').index(shaft)}]"])
    return float(r @ np.asarray(lin["M"]) @ r), float(np.max(np.abs(k @ r)) / np.max(np.abs(k)))


def test_the_rigid_rotation_and_translations_keep_their_inertia_and_strain_nothing():
    worst = 0.0
    for shaft in ("s1", "s2"):
        for q in ("x", "y", "th"):
            full, _ = _rigid(BASE, shaft, q)
            ours, force = _rigid(reduced(4), shaft, q)
            worst = max(worst, abs(ours - full) / full)
            # measured at most 5.3e-17 of |K| (round-off of K's sums)
            assert force < 1e-14, (shaft, q, force)
    # measured at most 2.1e-16
    assert worst < 1e-14, worst
    # the train's rigid rotation stays a zero-frequency mode
    assert geardyn.modes(reduced(4)).rigid.sum() == geardyn.modes(BASE).rigid.sum() == 1


def _mesh_force(s: geardyn.System) -> np.ndarray:
    tm = s.mesh_period
    tr = geardyn.simulate(s, t_end=20 * tm, t_eval=np.linspace(10 * tm, 20 * tm, 401))
    return np.asarray(tr.mesh_force).reshape(len(tr.t), -1)[:, 0]


def test_the_nonlinear_response_of_the_reduced_train_approaches_the_full_ones():
    full = _mesh_force(BASE)
    rms = np.sqrt(np.mean(full ** 2))
    every = INTERIOR["attached"]
    diff = {n: np.sqrt(np.mean((_mesh_force(reduced(n)) - full) ** 2)) / rms for n in (0, 4, every)}
    # measured 7.6e-3, 4.3e-3 and 2.4e-9 (all interior modes: the full model up to the integrator's
    # tolerance, in other coordinates) of the mesh force's RMS, 2673 N, over mesh periods 10 to 20 from
    # the static equilibrium (with boundary = "nodes": 1.26e-2, 3.7e-3, 2.2e-12)
    assert diff[every] < 1e-8 and diff[4] < 1e-2 and diff[0] < 4e-2 and diff[4] < diff[0], diff


def test_the_reduction_keys_errors_name_the_key_and_what_is_allowed():
    with pytest.raises(ParameterError, match=r"shaft\[0\]\.modes' = 17: allowed 0 to 16 \(5 DOFs of each of the 2 "
                                             r"condensed nodes of 's1' and the 6 condensed tilts of its kept nodes\)"):
        reduced(17)
    with pytest.raises(ParameterError, match=r"shaft\[0\]\.modes' = 11: allowed 0 to 10 \(5 DOFs of each of the 2 "
                                             r"condensed nodes of 's1'\)"):
        reduced(11, boundary="nodes")
    with pytest.raises(ParameterError, match=r"shaft\[0\]\.boundary' = 'all'"):
        reduced(4, boundary="all")
    with pytest.raises(ParameterError, match=r"shaft\[0\]\.boundary' = 'nodes': allowed only with modes"):
        reduced(None, boundary="nodes")
    with pytest.raises(ParameterError, match=r"shaft\[0\]\.modes"):
        reduced(-1)
    d = BASE.to_dict()
    d["shaft"].append({**d["shaft"][0], "name": "s3", "modes": 2})
    with pytest.raises(ParameterError, match=r"shaft\[2\]\.modes' = 2: allowed only on a beam shaft with something "
                                             r"at one of its nodes"):
        _system(d)


def test_the_fine_example_is_the_reduced_twenty_element_rotor():
    s = load_system(EXAMPLES / "geared_beam_rotor_fine.toml")
    assert [e["modes"] for e in s._d["shaft"]] == [4, 4] and [len(e["elements"]) for e in s._d["shaft"]] == [20, 20]
    # 3 kept nodes per shaft with x, y, th (their tilts condensed) and 4 modes
    assert s.n_states == 2 * 26
    assert reduced(None, s).n_states == 2 * 210


def test_on_twenty_element_shafts_the_frequency_error_falls_with_the_modes_kept():
    """The fine example (2 x 20 elements, 210 DOFs full): the undamped frequencies of its
    linearization by a second eigensolver (scipy's eigh on K, M), N = 2, 4, 8 against the full."""
    import scipy.linalg as sl

    fine = load_system(EXAMPLES / "geared_beam_rotor_fine.toml")

    def freqs(modes):
        lin = compiled(reduced(modes, fine)).linearization()
        w2 = sl.eigh(np.asarray(lin["K"]), np.asarray(lin["M"]), eigvals_only=True)
        return np.sqrt(np.abs(w2[1:9])) / (2 * np.pi)  # past the rigid rotation

    full = freqs(None)
    errors = [float(np.max((freqs(n) - full) / full)) for n in (2, 4, 8)]
    # measured 9.0e-3, 4.9e-4, 4.5e-4 over the lowest 8 (679 to 2480 Hz), all upper bounds
    assert errors == sorted(errors, reverse=True) and errors[0] < 2e-2 and errors[2] < 1e-3, errors
    assert all(np.all(freqs(n) >= full * (1 - 1e-12)) for n in (2, 8))


def test_a_single_kept_node_keeps_its_tilts_and_two_condense_theirs():
    """One kept node alone holds the shaft's rigid tilts (with them condensed the interior would be
    singular); with two, their lateral DOFs at two places hold them and the default condenses the tilts."""
    def system(bearings):
        return geardyn.System(
            shaft=[{"kind": "beam", "name": "s", "E": 2.1e11, "nu": 0.3, "rho": 7800.0,
                    "elements": [{"L": 0.05, "od": 0.04}] * 4, "modes": 2}],
            body=[{"name": "disc", "kind": "rotor", "at": "s.node0", "J": 0.02, "mass": 6.0}],
            bearing=bearings, speed={"body": "disc", "rpm": 3000.0})

    one = geardyn.modes(system([{"at": "s.node0", "kx": 1e8, "ky": 1e8, "krx": 1e5, "kry": 1e5}]))
    assert one.dofs[:5] == ("s.node0.x", "s.node0.y", "s.node0.rx", "s.node0.ry", "s.node0.th")
    two = geardyn.modes(system([{"at": "s.node0", "kx": 1e8, "ky": 1e8}, {"at": "s.node4", "kx": 1e8, "ky": 1e8}]))
    assert [d for d in two.dofs if ".node" in d] == [f"s.node{k}.{q}" for k in (0, 4) for q in ("x", "y", "th")]
