"""Every node of a reduced beam shaft (geardyn.rotor.shaft_displacements, the reduction's T):
against the full (unreduced) model of the same train, static and modal, and in the figures."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn import rotor
from geardyn.analysis.modes import Modes
from geardyn.errors import ParameterError
from geardyn.model import compiled

FINE = Path(__file__).parent.parent / "examples" / "geared_beam_rotor_fine.toml"
SHAFTS = ("s1", "s2")


@pytest.fixture(scope="module")
def fine():
    """The example as written (both shafts reduced, N = 4)."""
    return geardyn.load_system(FINE)


def _reduced(s, modes):
    return s.replace({"shaft.0.modes": modes, "shaft.1.modes": modes})


def _errors(a, b):
    """max over the nodes of |a - b| per DOF, over the largest |b| of that DOF (units apart)."""
    return (abs(a - b).max("node") / abs(b).max("node")).values


def test_the_static_equilibrium_expanded_is_the_full_models_at_every_node(fine):
    """Without gravity every load is at a kept node (the mesh, the torques, the bearings): the
    constraint modes are exact for such loads (Craig-Bampton), so the reduced shaft's static
    equilibrium expanded to its 21 nodes is the full model's to round-off (measured 1.1e-13 over
    both shafts and all five DOFs). With gravity the weight is spread over the condensed nodes
    too, which the four fixed-interface modes only approximate: y off by 6.7e-6 (the check sees
    the difference)."""
    worst = {}
    for gravity in (False, True):
        red = fine.replace({"gravity": gravity})
        full = _reduced(red, None)
        # 26 DOFs: x, y, th of the 3 kept nodes per shaft (their tilts condensed) and 4 modes each
        assert compiled(full).dim == 420 and compiled(red).dim == 52
        xr_, xf = geardyn.static_equilibrium(red), geardyn.static_equilibrium(full)
        errs = [_errors(rotor.shaft_displacements(red, xr_, sh), rotor.shaft_displacements(full, xf, sh))
                for sh in SHAFTS]
        worst[gravity] = np.max(errs, axis=0)  # per DOF x, y, rx, ry, th
    assert np.max(worst[False]) < 1e-11, worst[False]  # measured 1.1e-13
    assert worst[True][1] > 1e-6, worst[True]  # measured 6.7e-6 (y: the weight)


def _flat(system, m, labels):
    """Each mode's shape at every node of both shafts, in the full model's DOF order `labels`."""
    where = {lab: k for k, lab in enumerate(labels)}
    out = np.zeros((len(m), len(labels)))
    for sh in SHAFTS:
        d = rotor.shaft_displacements(system, m, sh)
        for j in range(d.sizes["node"]):
            for c, q in enumerate(d.dof.values):
                out[:, where[f"{sh}.node{j}.{q}"]] = d.values[:, j, c]
    return out


def test_the_expanded_mode_shapes_converge_to_the_full_models_at_the_condensed_nodes(fine):
    """The undamped modes (M, K of the linearization, no gyroscopic term) of the reduced train
    with N = 2, 4, 8 fixed-interface modes per shaft, expanded to every node, against the full
    model's (210 DOFs): each of the six lowest elastic shapes fitted (M-orthogonal projection)
    onto the full model's shapes within 2 % of its frequency (the two planes' near pairs, 2163.7
    and 2165.0 Hz); the misfit's mass-weighted norm at the condensed nodes over the shape's, the
    largest over the six, falls with N (measured 6.6e-3, 6.4e-3, 2.4e-3, the kept nodes' tilts
    condensed; with every DOF of the kept nodes physical, boundary = "nodes": 2.7e-2, 3.6e-3, 2.0e-3,
    and 5.2e-4 with N = 16), and 1 - MAC with it (1.04e-4, 1.02e-4, 1.04e-5; "nodes": 1.1e-3,
    1.3e-5, 4.2e-6)."""
    full = _reduced(fine, None)
    lin = compiled(full).linearization()
    mf = Modes.from_matrices(lin["M"], lin["K"], lin["labels"])
    M, labels = np.asarray(lin["M"]), tuple(lin["labels"])
    F = _flat(full, mf, labels)
    kept = ("node0.", "node10.", "node20.")
    condensed = np.array([not any(k in lab for k in kept) for lab in labels])
    Mc = M[np.ix_(condensed, condensed)]
    elastic = [i for i in range(len(mf)) if not mf.rigid[i]][:6]
    misfit, mac = [], []
    for n in (2, 4, 8):
        red = _reduced(fine, n)
        lr = compiled(red).linearization()
        mr = Modes.from_matrices(lr["M"], lr["K"], lr["labels"])
        R = _flat(red, mr, labels)
        e, a = 0.0, 0.0
        for i in elastic:
            assert not mr.rigid[i]
            f = mf.frequencies_hz[i]
            group = [j for j in range(len(mf)) if abs(mf.frequencies_hz[j] - f) < 0.02 * f]
            phi, basis = R[i], F[group].T
            fit = basis @ (basis.T @ M @ phi)
            res = phi - fit
            rc = res[condensed]
            e = max(e, float(np.sqrt(rc @ Mc @ rc / (phi @ M @ phi))))
            a = max(a, 1.0 - (fit @ M @ phi) ** 2 / ((fit @ M @ fit) * (phi @ M @ phi)))
        misfit.append(e)
        mac.append(a)
    assert misfit[0] > misfit[1] > misfit[2] and mac[0] > mac[1] > mac[2], (misfit, mac)
    assert misfit[2] < 3e-3 and mac[2] < 3e-5, (misfit, mac)  # measured 2.4e-3, 1.04e-5
    assert misfit[0] > 5e-3, misfit  # measured 6.6e-3: the check sees a coarse reduction


def test_a_trajectory_and_the_kept_nodes(fine):
    """The kept nodes' rows of T are the identity's: a trajectory's expansion at the kept nodes'
    own DOFs (x, y, th: their tilts are condensed, nothing acting on them) is its own states
    exactly, the tilts there reconstructed; dims, coordinates and units; a shaft without a
    reduction is its own nodes' DOFs."""
    tr = geardyn.simulate(fine, 2e-4)
    d = rotor.shaft_displacements(fine, tr, "s2")
    assert d.dims == ("time", "node", "dof") and d.shape == (len(tr), 21, 5)
    assert list(np.flatnonzero(d.kept.values)) == [0, 10, 20]
    assert list(d.dof.values) == ["x", "y", "rx", "ry", "th"] and list(d.unit.values) == ["m", "m", "rad", "rad", "rad"]
    assert d.z.values[-1] == pytest.approx(20 * 0.014, rel=1e-15) and d.time.attrs["units"] == "s"
    for j in (0, 10, 20):
        for c, q in enumerate(d.dof.values):
            if q in ("rx", "ry"):
                assert f"s2.node{j}.{q}" not in tr.state_names and np.max(np.abs(d.values[:, j, c])) > 0
            else:
                assert np.array_equal(d.values[:, j, c], tr[f"s2.node{j}.{q}"])
    # the condensed nodes move (the expansion is not a copy of the kept ones)
    assert np.max(np.abs(d.sel(node=5, dof="y").values - d.sel(node=0, dof="y").values)) > 0
    full = _reduced(fine, None)
    x = geardyn.static_equilibrium(full)
    e = rotor.shaft_expansions(full)["s1"]
    assert not e.reduced and e.kept == tuple(range(21))
    names = compiled(full).info()["state_names"]
    got = rotor.shaft_displacements(full, x, "s1").values
    assert all(got[j, c] == x[names.index(f"s1.node{j}.{q}")] for j in range(21) for c, q in enumerate(e.dofs))


def test_bad_arguments_are_refused_by_name(fine):
    x = geardyn.static_equilibrium(fine)
    with pytest.raises(ParameterError, match="'shaft' = None: the train has 2 beam shafts"):
        rotor.shaft_displacements(fine, x)
    with pytest.raises(ParameterError, match="'shaft' = 's3'.*allowed a beam shaft of the train: 's1', 's2'"):
        rotor.shaft_displacements(fine, x, "s3")
    with pytest.raises(ParameterError, match=r"shape \(3,\); allowed one state \(52 values\) or the position DOFs \(26"):
        rotor.shaft_displacements(fine, np.zeros(3), "s1")
    with pytest.raises(ParameterError, match="not finite"):
        rotor.shaft_displacements(fine, np.full(26, np.nan), "s1")
    with pytest.raises(ParameterError, match="'result' = dict"):
        rotor.shaft_displacements(fine, {}, "s1")
    lumped = geardyn.load_system(FINE.parent / "zhou2015.toml")
    with pytest.raises(ParameterError, match="has no beam shaft"):
        rotor.shaft_displacements(lumped, x)
    # a result of another train lacks the shaft's DOFs
    with pytest.raises(ParameterError, match="lacks the DOF 's1.node0.x' of beam shaft 's1'"):
        rotor.shaft_displacements(fine, geardyn.modes(lumped), "s1")


def test_the_shape_figures_draw_every_node_of_a_reduced_shaft(fine, tmp_path, monkeypatch):
    """The undamped and damped shape figures of the reduced example: each shaft's curve through
    its 21 nodes, markers at the kept ones, the values those of shaft_displacements over the
    largest lateral amplitude; the command writes the figure."""
    import matplotlib.pyplot as plt

    from geardyn.analysis.damped import damped_modes
    from geardyn.cli import main
    from geardyn.plot.mode_shapes import damped_mode_shape_axes, mode_shape_axes

    m = geardyn.modes(fine)
    fig = mode_shape_axes(m, fine, [1])
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines() if ln.get_label() in ("s1 x", "s2 y")}
    d = {sh: rotor.shaft_displacements(fine, m, sh).sel(mode=1) for sh in SHAFTS}
    top = max(float(np.max(np.abs(d[sh].sel(dof=c).values))) for sh in SHAFTS for c in ("x", "y"))
    for label, ln in lines.items():
        sh, c = label.split()
        assert len(ln.get_xdata()) == 21 and list(ln.get_markevery()) == [0, 10, 20]
        assert np.allclose(ln.get_ydata(), d[sh].sel(dof=c).values.real / top, rtol=0, atol=1e-14)
    assert "axial position" in fig.axes[0].get_xlabel() and "(m)" in fig.axes[0].get_xlabel()
    assert "(-)" in fig.axes[0].get_ylabel() and "(-)" in fig.axes[1].get_ylabel()
    plt.close(fig)
    dm = damped_modes(fine)
    fig = damped_mode_shape_axes(dm, fine, [0])
    assert any(len(ln.get_xdata()) == 21 for ln in fig.axes[0].get_lines())
    plt.close(fig)
    # the damped whirl at the kept nodes is the damped modes' own (points), at every node from T
    z, ratio, _ = dm.shaft_whirl(0, "s1")
    own = dict(zip(dm.points, dm.point_whirl_ratios[0]))
    assert z.size == 21 and all(abs(ratio[j] - own[f"s1.node{j}"]) < 1e-12 for j in (0, 10, 20))
    monkeypatch.chdir(tmp_path)
    assert main(["modes", "--system", str(FINE), "--shapes", "u.png", "--shape-modes", "1,2"]) == 0
    assert (tmp_path / "u.png").read_bytes().startswith(b"\x89PNG")


def _stiff_span(modes):
    """A uniform shaft of 10 elements on stiff end bearings at 30000 r/min, `modes` = N or full."""
    shaft = {"kind": "beam", "name": "s", "E": 2.1e11, "nu": 0.3, "rho": 7810.0,
             "elements": [{"L": 0.05, "od": 0.03}] * 10, **({"modes": modes} if modes else {})}
    return geardyn.System(shaft=[shaft],
                          body=[{"name": "a", "kind": "rotor", "at": "s.node0", "J": 1e-4, "mass": 0.5},
                                {"name": "b", "kind": "rotor", "at": "s.node10", "J": 1e-4, "mass": 0.5}],
                          bearing=[{"body": "a", "kx": 1e10, "ky": 1e10}, {"body": "b", "kx": 1e10, "ky": 1e10}],
                          speed={"body": "a", "rpm": 30000.0})


def test_the_whirl_of_a_reduced_shaft_is_read_along_it_as_the_full_models():
    """A shaft on stiff bearings whose bending modes live at the condensed nodes (the kept end
    nodes' x, y, rx, ry hold 8 % to 10 % of the kinetic energy of the second bending pair with N =
    8): the modal coordinates of its bending fixed-interface modes count as lateral and the orbit
    is read at every node (as the full model reads it), so the seven lowest elastic modes' whirl
    is the full model's by name and ratio (measured within 7.3e-4, the reduced shapes' own error:
    read at the kept nodes alone the same here); without the modal coordinates the second
    bending pair would count as not lateral and have no whirl."""
    full = geardyn.modes(_stiff_span(None))
    red = geardyn.modes(_stiff_span(8))
    el = [i for i in range(len(full)) if not full.rigid[i]][:7]
    assert [str(w) for w in red.whirl[el]] == [str(w) for w in full.whirl[el]] == \
        ["backward", "forward", "backward", "forward", "", "backward", "forward"]
    gap = np.max(np.abs(red.whirl_ratios[el] - full.whirl_ratios[el]))
    assert gap < 2e-3, gap  # measured 7.3e-4
    import dataclasses

    from geardyn.analysis.modes import _lateral
    assert not np.any(_lateral(dataclasses.replace(red, lateral_dofs=()))[el[5:]])  # the pair without them
    kept_xy = [k for k, d in enumerate(red.dofs) if d.rsplit(".", 1)[-1] in ("x", "y", "rx", "ry")]
    assert np.max(red.kinetic_shares[el[5:]][:, kept_xy].sum(axis=1)) < 0.2  # measured 0.083, 0.099
    # the clamped-clamped shaft's fixed-interface modes in order: three bending pairs (Euler-Bernoulli
    # 554, 1527, 2994 Hz), the torsion sqrt(G / rho) / (2 L) = 3216 Hz, then bending (4948 Hz)
    assert red.lateral_dofs == tuple(f"s.mode{k}" for k in (1, 2, 3, 4, 5, 6, 8))
    kinds = rotor.shaft_expansions(_stiff_span(8))["s"].modal_kinds()
    assert [kinds[f"s.mode{k}"] for k in range(1, 9)] == ["lateral"] * 6 + ["th", "lateral"]


def _held_rod(modes):
    """A uniform shaft (0.6 m, 40 mm, 10 elements) on bearings at its ends, node 0's rotation held
    by a prescribed speed (its `th` not a DOF of the modes); `modes` = N or the full shaft."""
    return geardyn.System.from_dict({
        "speed": {"body": "hub", "rpm": 1000.0}, "gravity": False,
        "body": [{"name": "hub", "kind": "rotor", "at": "r.node0", "J": 1e-4, "mass": 0.0}],
        "shaft": [{"kind": "beam", "name": "r", "E": 2.1e11, "nu": 0.3, "rho": 7810.0,
                   "elements": [{"L": 0.06, "od": 0.04}] * 10, **({"modes": modes} if modes else {})}],
        "bearing": [{"at": "r.node0", "kx": 1e8, "ky": 1e8}, {"at": "r.node10", "kx": 1e8, "ky": 1e8}],
        "torque": [{"body": "hub", "law": "speed", "ripple": 0.0}]})


def test_a_held_rotation_expands_to_zero_and_the_torsion_to_the_rods_shape():
    """Node 0's rotation held: the modes leave its `th` out and its expansion is 0. The lowest
    torsional mode against the fixed-free rod's sin(pi z / 2 L): the full shaft's nodal values to
    6.6e-15 (the uniform rod's consistent-mass nodal values are exact); with N = 6 no torsional
    fixed-interface mode is kept (the six are bending), so the interior's torsion is the constraint
    mode, the straight line z / L: the difference is max |sin(pi z / 2 L) - z / L| over the nodes
    (0.209, at z = 0.6 L) to round-off; with N = 12 two clamped-clamped torsion modes join it
    (9.5e-3)."""
    z = np.linspace(0.0, 1.0, 11)  # z / L at the nodes
    rod = np.sin(np.pi * z / 2)
    gap = {}
    for n in (None, 6, 12):
        s = _held_rod(n)
        kinds = list(rotor.shaft_expansions(s)["r"].modal_kinds().values())
        assert kinds.count("th") == {None: 0, 6: 0, 12: 2}[n], kinds
        m = geardyn.modes(s)
        assert "r.node0.th" not in m.dofs
        th = rotor.shaft_displacements(s, m, "r").sel(dof="th").values
        assert np.all(th[:, 0] == 0.0)
        first = next(i for i in range(len(m)) if not m.rigid[i] and not m.whirl[i] and np.any(th[i]))
        gap[n] = float(np.max(np.abs(th[first] / th[first, -1] - rod)))
    assert gap[None] < 1e-12, gap  # measured 6.6e-15
    assert abs(gap[6] - np.max(np.abs(rod - z))) < 1e-12, gap  # measured 0.20902 (the line's gap)
    assert gap[12] < 1.5e-2, gap  # measured 9.5e-3


def test_a_trajectory_gives_any_node_of_a_reduced_shaft_by_name(fine):
    """`traj["s2.node5.y"]` (a condensed node) and `traj["s2.node10.rx"]` (a kept node's condensed
    tilt) are the expansion's; the rate `traj["s2.node5.dy"]` the time derivative of the position
    (central differences over 2000 samples of a mesh period: measured 1.4e-5 of its largest value);
    a kept node's own DOF is its state; a node the shaft lacks is refused by name."""
    tm = fine.mesh_period
    tr = geardyn.simulate(fine, t_end=3 * tm, t_eval=np.linspace(2 * tm, 3 * tm, 2001))
    d = rotor.shaft_displacements(fine, tr, "s2")
    for node, q in ((5, "y"), (10, "rx"), (17, "th")):
        want = d.sel(node=node, dof=q).values
        # measured 3.4e-21 m against 1.4e-5 m (the sums' order)
        assert np.max(np.abs(tr[f"s2.node{node}.{q}"] - want)) < 1e-12 * np.max(np.abs(want)), (node, q)
    v, fd = tr["s2.node5.dy"], np.gradient(tr["s2.node5.y"], tr.t)
    assert np.max(np.abs(v[5:-5] - fd[5:-5])) < 1e-4 * np.max(np.abs(v))
    assert np.array_equal(tr["s2.node10.y"], tr.x[:, tr.state_names.index("s2.node10.y")])
    with pytest.raises(ParameterError, match=r"unknown quantity 's2.node25.y'"):
        tr["s2.node25.y"]


def test_the_unbalance_response_of_a_train_with_a_held_node_expands_with_that_node_still(fine):
    """A prescribed speed at s1.node0 takes its rotation out of the unbalance response's DOFs: the
    expansion reads it as 0 (it does not move), as for the mode shapes, and the rest as the response."""
    s = fine.replace({"torque.0.law": "speed", "torque.0.mean": 0.0, "torque.0.ripple": 0.0})
    r = geardyn.unbalance_response(s, [2000.0, 3000.0])
    assert "s1.node0.th" not in r.dofs
    d = rotor.shaft_displacements(s, r, "s1")
    assert np.all(d.sel(node=0, dof="th").values == 0)
    assert np.max(np.abs(d.sel(node=10, dof="y").values)) > 0


def test_the_damped_whirl_is_read_at_every_node_in_the_mixed_flags_and_the_campbell_diagram(fine):
    """`DampedModes.mixed` of a reduced shaft reads every node, as `whirl_changes` does: N = 12 gives
    the full model's flags on the lowest 16 modes (before, 4 of them read at the kept nodes alone said
    not mixed); `damped_campbell`'s whirl ratios at a speed are `damped_modes`' there."""
    from geardyn.analysis.damped import damped_campbell, damped_modes

    full = damped_modes(_reduced(fine, None))
    red = damped_modes(_reduced(fine, 12))
    for i in range(16):
        j = int(np.argmin(np.abs(full.frequency_hz - red.frequency_hz[i])))
        assert bool(red.mixed[i]) == bool(full.mixed[j]), (red.frequency_hz[i], red.mixed[i], full.mixed[j])
    assert int(np.count_nonzero(red.mixed[:16])) >= 8  # the check sees mixed modes (measured 10)
    s = _reduced(fine, 8)
    dm = damped_modes(s)
    dc = damped_campbell(s, [3000.0, 3001.0], n_curves=len(dm.whirl_ratios))
    # measured 0 difference (the same eigenvectors read the same way)
    assert np.max(np.abs(np.asarray(dm.whirl_ratios) - np.asarray(dc.whirl_ratio[0]))) < 1e-8
