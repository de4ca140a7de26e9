"""Lyapunov exponents and saltation on gear trains: the seed as a train has the
tangent exponent of the hand-written gear8 at the same point, and the fundamental
matrix of a two-mesh train across contact events of both meshes (variational
equations with each mesh's saltation) equals central differences of its flow."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import geardyn
from geardyn.model import compiled, model_info

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_the_seed_as_a_train_has_the_tangent_exponent_of_gear8():
    p = geardyn.presets.zhou2015().replace(er=1e-5)
    s = geardyn.load_system(EXAMPLES / "zhou2015.toml").replace({"mesh.0.er": 1e-5})
    st = geardyn.steady_state(p, transient_revolutions=50, samples=2)
    a = geardyn.lyapunov(p, transient_revolutions=0, periods=10, x0=st.final_state, t0=st.final_time)
    b = geardyn.lyapunov(s, transient_revolutions=0, periods=10, x0=st.final_state, t0=st.final_time)
    # measured: 1.05e-9 relative (both -1.464 1/s; the trajectories agree to round-off). Round-off
    # itself moves the exponent that much: gear8 from x0 perturbed by 4e-16 (relative) gives
    # exponents 0.7e-9 to 3.7e-9 away from its own, so nothing tighter than a few 1e-9 can be asked
    assert abs(b.largest / a.largest - 1) < 1e-8
    assert a.largest < 0


def test_saltation_on_every_mesh_of_a_two_mesh_train_matches_the_flow():
    s = geardyn.load_system(EXAMPLES / "two_stage.toml").replace({"mesh.0.er": 4e-5, "mesh.1.er": 6e-5})
    st = geardyn.steady_state(s, transient_revolutions=20, samples=2)
    x0, t0, T = st.final_state, st.final_time, s.excitation_period
    m = compiled(s)
    r = m.flow_map(x0, t0, T)
    # contact is lost and regained on both meshes within the period (30 events)
    assert set(np.asarray(r["event_mesh"]).tolist()) == {0, 1}
    assert {"impact", "contact_loss", "back_impact"} <= set(r["event_kind"])
    sc = np.asarray(model_info(s)["state_scale"])
    rng = np.random.default_rng(3)
    for _ in range(3):
        v = sc * rng.standard_normal(len(x0))
        h = 1e-4
        fd = (m.flow_map(x0 + h * v, t0, T)["x"] - m.flow_map(x0 - h * v, t0, T)["x"]) / (2 * h)
        # in state scales: measured at most 7.2e-7 (the difference's O(h^2) and rtol), of sizes 2.5 to 62
        assert np.max(np.abs(r["phi"] @ v - fd) / sc) < 5e-6


def test_an_unequal_pair_as_a_train_has_gear8_exponent_and_steps():
    # z1 = 20, z2 = 40: the rigid oscillation carries the angles to ~225 state scales, where the
    # directional difference of the right-hand side loses digits; the train's closed-form product
    # (train/jacobian.rs) keeps the step sizes of gear8's (before it: 1,100,348 steps against 14,657)
    p = geardyn.presets.zhou2015().replace(z2=40, rb2=0.2, m2=200.0, J2=4.0, Tlm=800.0, Tlr=600.0, er=1e-5)
    s = geardyn.load_system(EXAMPLES / "zhou2015.toml").replace({
        "body.gear2.teeth": 40, "body.gear2.base_radius": 0.2, "body.gear2.mass": 200.0, "body.gear2.J": 4.0,
        "torque.1.mean": -800.0, "torque.1.amplitude": -600.0, "mesh.0.er": 1e-5})
    st = geardyn.steady_state(p, transient_revolutions=50, samples=2)
    runs = [compiled(m).lyapunov_exponents(st.final_state, st.final_time, p.excitation_period, 10, kind="tangent",
                                           n_exponents=1, saltation=True, d0=1e-7, rtol=1e-10) for m in (p, s)]
    a, b = (r["exponents"][0] for r in runs)
    # measured: 4.1e-9 relative (both -1.311 1/s), 14,657 and 14,653 steps
    assert abs(b / a - 1) < 3e-8
    assert abs(runs[1]["stats"]["steps"] / runs[0]["stats"]["steps"] - 1) < 0.01
