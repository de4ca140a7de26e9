"""The gear-train model ("train", assembled in Rust from its record,
docs/systems.md) against the hand-written references: the seed system as a
record runs as the model gear8, two gears without lateral DOFs as torsional2;
its linearization against closed forms; bad records refused by name."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

import geardyn
from geardyn import _core


def mesh_record(d, a, b, damping):
    return {"gear_a": a, "gear_b": b, "km": d["km"], "cm": d["cm"], "b": d["b"],
            "pressure_angle_deg": d["alpha_deg"], "orientation_deg": 0.0,
            "stiffness": d["stiffness"], "eps": d.get("eps"), "kd_ks": d.get("kd_ks"),
            "k_amp": d.get("k_amp"), "k_cos": d.get("k_cos", []), "k_sin": d.get("k_sin", []),
            "phi_k": d.get("phi_k", 0.0), "em": d["em"], "er": d["er"], "phi_m": d["phi_m"],
            "damping": damping}


def seed_record(d):
    """The 8-DOF seed system (a gear8 parameter dict) as a train record."""
    def gear(name, i):
        return {"name": name, "kind": "gear", "J": d[f"J{i}"], "lateral": True, "mass": d[f"m{i}"],
                "base_radius": d[f"rb{i}"], "teeth": d[f"z{i}"], "rho": d[f"rho{i}"], "rho_phase": 0.0}

    def rotor(name, j):
        return {"name": name, "kind": "rotor", "J": j, "lateral": False, "mass": 0.0,
                "base_radius": 0.0, "teeth": 0, "rho": 0.0, "rho_phase": 0.0}

    return {
        "bodies": [rotor("driver", d["Jd"]), gear("gear1", 1), gear("gear2", 2), rotor("load", d["Jl"])],
        "bearings": [{"body": i, "kx": d[f"kx{i}"], "ky": d[f"ky{i}"], "cx": d[f"cx{i}"], "cy": d[f"cy{i}"]}
                     for i in (1, 2)],
        "shafts": [{"body_a": 0, "body_b": 1, "kt": d["kt1"], "ct": d["ct1"]},
                   {"body_a": 2, "body_b": 3, "kt": d["kt2"], "ct": d["ct2"]}],
        "meshes": [mesh_record(d, 1, 2, d.get("mesh_damping", "contact"))],
        "torques": [{"body": 0, "mean": d["Tdm"], "amplitude": d["Tdr"], "order": 1.0, "of": 0, "phase": d["phi_d"]},
                    {"body": 3, "mean": -d["Tlm"], "amplitude": -d["Tlr"], "order": 1.0, "of": 3, "phase": d["phi_l"]}],
        "reference": {"body": 1, "speed_rpm": d["speed_rpm"]},
        "g": d["g"],
    }


def torsional_record(d):
    """The 2-DOF torsional model (damping always on) as a train record."""
    r = seed_record(d)
    a, b = r["bodies"][1], r["bodies"][2]
    for body in (a, b):
        body.update(lateral=False, mass=0.0, rho=0.0)
    return {"bodies": [a, b], "bearings": [], "shafts": [],
            "meshes": [mesh_record(d, 0, 1, "always")],
            "torques": [{"body": 0, "mean": d["Tdm"], "amplitude": d["Tdr"], "order": 1.0, "of": 0, "phase": d["phi_d"]},
                        {"body": 1, "mean": -d["Tlm"], "amplitude": -d["Tlr"], "order": 1.0, "of": 1, "phase": d["phi_l"]}],
            "reference": {"body": 0, "speed_rpm": d["speed_rpm"]}, "g": 0.0}


def seed_dict(**changes):
    return geardyn.presets.zhou2015().replace(**changes).core_dict()


def worst_run_difference(a, b, periods=5):
    """DOP853 runs of two models from b's static equilibrium, sampled every
    mesh period: worst difference relative to b's state scale, and the stats."""
    x0 = b.static_equilibrium()
    tm = b.facts()["mesh_period"]
    t_eval = tm * np.arange(1, periods + 1)
    ta, xa, sa = a.integrate_dop853(x0, 0.0, periods * tm, rtol=1e-10, t_eval=t_eval)
    tb, xb, sb = b.integrate_dop853(x0, 0.0, periods * tm, rtol=1e-10, t_eval=t_eval)
    assert np.array_equal(ta, tb)
    scale = np.asarray(b.info()["state_scale"])
    return float(np.max(np.abs(xa - xb) / scale)), sa, sb


@pytest.mark.parametrize("changes", [{}, {"er": 1.2e-4}, {"stiffness": "harmonic", "k_amp": 0.1, "er": 0.0}])
def test_the_seed_as_a_record_runs_as_gear8(changes):
    d = seed_dict(**changes)
    g8, tr = _core.Model("gear8", d), _core.Model("train", seed_record(d))
    assert tr.info()["state_names"][:4] == ["driver.th", "gear1.x", "gear1.y", "gear1.th"]
    rng = np.random.default_rng(7)
    x0 = g8.static_equilibrium()
    scale = np.asarray(g8.info()["state_scale"])
    for _ in range(10):
        x = x0 + 3 * scale * rng.uniform(-1, 1, 16)
        t = rng.uniform(0, 0.1)
        a, b = tr.rhs(t, x), g8.rhs(t, x)
        for blk in (slice(0, 8), slice(8, 16)):
            # measured: 4.5e-16 of the block's largest component
            assert np.max(np.abs(a[blk] - b[blk])) <= 3e-15 * np.max(np.abs(b[blk]))
    worst, sa, sb = worst_run_difference(tr, g8)
    # measured: up to 5.7e-14 of the state scale
    assert worst < 3e-13, worst
    assert sa["contact_losses"] == sb["contact_losses"]
    assert (sa["contact_losses"] > 0) == (changes.get("er", 3e-5) > 0)


@pytest.mark.parametrize("er", [3e-5, 1.2e-4])
def test_two_gears_without_lateral_dofs_run_as_torsional2(er):
    d = seed_dict(er=er, mesh_damping="always")
    t2, tr = _core.Model("torsional2", d), _core.Model("train", torsional_record(d))
    worst, sa, sb = worst_run_difference(tr, t2)
    assert worst < 1e-15, worst  # measured: 0 (the same operations in the same order)
    assert sa["contact_losses"] == sb["contact_losses"] > 0


def test_the_facts_name_the_bodies_and_one_column_per_mesh():
    tr = _core.Model("train", seed_record(seed_dict()))
    f = tr.facts()
    assert f["states"][:4] == (("driver.th", "rad"), ("gear1.x", "m"), ("gear1.y", "m"), ("gear1.th", "rad"))
    assert f["states"][8] == ("driver.dth", "rad/s") and f["states"][9] == ("gear1.dx", "m/s")
    assert [n for n, _ in f["observables"]] == ["delta[0]", "delta_dot[0]", "mesh_force[0]", "stiffness[0]", "ste[0]"]
    g8 = _core.Model("gear8", seed_dict()).facts()
    for k in ("mesh_period", "poincare_period", "revolution_period", "rotation_frequency"):
        assert math.isclose(f[k], g8[k], rel_tol=1e-15), k
    assert f["drive_angle"] == "gear1.th" and f["default_coordinate"] == "gear1.y"
    assert pickle.loads(pickle.dumps(tr)).info()["state_names"] == tr.info()["state_names"]


def test_linearization_of_two_gears_has_the_closed_form_frequency():
    d = seed_dict()
    lin = _core.Model("train", torsional_record(d)).linearization()
    assert lin["labels"] == ["gear1.th", "gear2.th"]
    M, K = lin["M"], lin["K"]
    np.testing.assert_array_equal(K, lin["elements"]["mesh[0]"])
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    # a rigid rotation and k_m (rb1^2 / J1 + rb2^2 / J2)
    closed = d["km"] * (d["rb1"] ** 2 / d["J1"] + d["rb2"] ** 2 / d["J2"])
    assert abs(lam[0]) < 1e-9 * closed and math.isclose(lam[1], closed, rel_tol=1e-12)


def test_linearization_of_the_seed_sums_its_elements_and_keeps_the_rigid_mode():
    lin = _core.Model("train", seed_record(seed_dict())).linearization()
    K, M, C = lin["K"], lin["M"], lin["C"]
    assert sorted(lin["elements"]) == ["bearing[0]", "bearing[1]", "mesh[0]", "shaft[0]", "shaft[1]"]
    np.testing.assert_allclose(sum(lin["elements"].values()), K, rtol=0, atol=1e-6)
    for A in (K, M, C):
        np.testing.assert_array_equal(A, A.T)
    rigid = np.array([10.0, 0, 0, 10.0, 0, 0, 10.0, 10.0])  # th_i = s / rb_i, rb = 0.1 m
    assert np.max(np.abs(K @ rigid)) < 1e-12 * np.max(np.abs(K)) * 10
    assert np.linalg.matrix_rank(K) == 7


def test_bad_records_raise_parameter_errors_naming_the_field():
    d = seed_dict()
    r = seed_record(d)
    r["meshes"][0]["km"] = -1.0
    with pytest.raises(geardyn.ParameterError, match=r"^invalid parameter 'mesh\[0\].km' = -1: allowed > 0$"):
        _core.Model("train", r)
    r = seed_record(d)
    del r["bodies"][1]["J"]
    with pytest.raises(geardyn.ParameterError, match=r"record field 'bodies\[1\].J' is missing"):
        _core.Model("train", r)
    r = seed_record(d)
    r["meshes"][0]["gear_b"] = 3
    with pytest.raises(geardyn.ParameterError, match=r"allowed a body of kind 'gear' \('load' is a rotor\)"):
        _core.Model("train", r)
    r = seed_record(d)
    r["torques"][1]["mean"] = -300.0
    with pytest.raises(geardyn.ParameterError, match=r"100 N m unbalanced.*torque\[1\].mean = -400 N m balances them"):
        _core.Model("train", r).static_equilibrium()
    with pytest.raises(geardyn.ParameterError, match="is not a gear train"):
        _core.Model("gear8", d).linearization()


def test_the_seed_example_file_runs_as_gear8():
    """examples/zhou2015.toml through the description format and the assembly."""
    from pathlib import Path
    system = geardyn.load_system(Path(__file__).resolve().parents[1] / "examples" / "zhou2015.toml")
    tr, g8 = _core.Model("train", system.core_dict()), _core.Model("gear8", seed_dict())
    worst, sa, sb = worst_run_difference(tr, g8)
    assert worst < 3e-13, worst  # measured: as the record built here (up to 5.7e-14)
    assert sa["contact_losses"] == sb["contact_losses"] > 0


@pytest.mark.parametrize("name", ["pair", "two_stage"])
def test_the_example_trains_start_at_rest_in_their_static_equilibrium(name):
    from pathlib import Path
    system = geardyn.load_system(Path(__file__).resolve().parents[1] / "examples" / f"{name}.toml")
    record = system.core_dict()
    for mesh in record["meshes"]:  # the mean loads only: mean stiffness, no fluctuation of e(t)
        mesh.update(stiffness="constant", er=0.0)
    m = _core.Model("train", record)
    x, n = m.static_equilibrium(), m.dim // 2
    a = m.rhs(0.0, x)[n:]
    # against the accelerations of a displacement by the state scale (signs
    # alternating: not along the rigid rotation)
    pert = x.copy()
    pert[:n] += np.asarray(m.info()["state_scale"])[:n] * (-1.0) ** np.arange(n)
    ref = np.max(np.abs(m.rhs(0.0, pert)[n:]))
    assert np.max(np.abs(a)) < 1e-12 * ref, (np.max(np.abs(a)) / ref, a)  # measured: below 1e-14
