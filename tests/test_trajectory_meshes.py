"""Observables per mesh: one column per mesh for a gear train, 1-D for a single-mesh model."""

import numpy as np
import pytest

import geardyn
from geardyn.errors import ParameterError
from geardyn.analysis.trajectory import Trajectory


def test_single_mesh_delta_is_one_dimensional():
    tr = geardyn.simulate(geardyn.presets.zhou2015(), revolutions=0.2, samples_per_mesh=5)
    assert tr.delta.shape == (len(tr),) and tr.mesh_force.shape == (len(tr),)
    assert np.array_equal(tr.delta, tr["delta"])


def test_train_columns_in_mesh_order():
    n = 7
    obs = np.arange(n * 4, dtype=float).reshape(n, 4)
    tr = Trajectory(t=np.arange(n, dtype=float), x=np.zeros((n, 1)), params=None, method="dop853",
                    state_names=("a.th",), observable_names=("delta[0]", "delta[1]", "mesh_force[0]", "mesh_force[1]"))
    tr.__dict__["_observables"] = obs  # the core's observables, without a core model
    assert tr.delta.shape == (n, 2) and np.array_equal(tr.delta, obs[:, :2])
    assert np.array_equal(tr.mesh_force, obs[:, 2:]) and np.array_equal(tr["delta[1]"], obs[:, 1])
    with pytest.raises(ParameterError, match="unknown quantity 'stiffness'"):
        tr.stiffness
