"""Torque-speed laws in a system file (`[[torque]] law`, `slope`): the keys and their errors,
the linear characteristic's damping in the modes, and a run of a generator load.

Independent references: the hand-written gear8's drive and load laws (train/law_tests.rs,
tests/test_system_from_params.py); here the rigid rotation's decay rate against its closed
form: a train of two inertias on one mesh with a linear drive and a linear load has, with a
rigid mesh, the rotation `(J_a + J_b r^2) s' = -(c_a + c_b r^2) s` (r the speed ratio), whose
decay rate the damped eigenvalues contain up to the mesh's compliance; the damping matrix is
written out term by term."""

from __future__ import annotations

import numpy as np
import pytest

import geardyn
from geardyn import ParameterError
from geardyn.analysis.damped import damped_eigenvalues
from geardyn.model import compiled


def _pair(**torques) -> geardyn.System:
    """Two torsional gears (20 and 40 teeth) on one stiff mesh, a drive on the pinion and a load."""
    drive = {"body": "pinion", "mean": 50.0, **torques.get("drive", {})}
    load = {"body": "wheel", "mean": -100.0, **torques.get("load", {})}
    return geardyn.System(
        body=[{"name": "pinion", "kind": "gear", "J": 0.01, "base_radius": 0.04, "teeth": 20},
              {"name": "wheel", "kind": "gear", "J": 0.08, "base_radius": 0.08, "teeth": 40}],
        mesh=[{"gear_a": "pinion", "gear_b": "wheel", "km": 2e8, "cm": 400.0}],
        torque=[drive, load], speed={"body": "pinion", "rpm": 1500.0}, gravity=False)


def test_the_linear_laws_damp_the_rigid_rotation_as_its_closed_form():
    s = _pair(drive={"law": "linear", "slope": 0.3}, load={"law": "linear", "slope": 2.0})
    lin = compiled(s).linearization()
    # the damping matrix written out: the mesh's cm g g^T (g = (r_a, -r_b)) and the slopes on the diagonal
    g = np.array([0.04, -0.08])
    assert np.allclose(lin["C"], 400.0 * np.outer(g, g) + np.diag([0.3, 2.0]), rtol=0, atol=1e-15)
    lam = damped_eigenvalues(lin["M"], lin["K"], lin["C"])
    r = 0.5  # the wheel's speed over the pinion's
    rigid = -(0.3 + 2.0 * r * r) / (0.01 + 0.08 * r * r)  # -26.7 1/s, the rigid-mesh limit
    real = lam[np.abs(lam.imag) < 1e-9 * np.abs(lam).max()].real
    # measured 1.2e-7 relative: the mesh's compliance (its mode at 6.9e3 rad/s) shifts the rigid
    # rotation's decay by less than (26.7 / 6.9e3)^2 = 1.5e-5 of itself
    assert np.min(np.abs(real / rigid - 1)) < 1e-6, (real, rigid)


def test_a_quadratic_load_runs_at_its_operating_point():
    # a fan load on the wheel: balanced at the nominal speed, so the run keeps it (no drift)
    s = _pair(load={"law": "quadratic"})
    traj = geardyn.simulate(s, revolutions=20, transient_revolutions=0)
    # measured 1.000000 (the mean speed over 20 revolutions)
    assert abs(traj.mean_speed_rpm / 1500.0 - 1) < 1e-6
    assert compiled(s).info()["operating_speed_ratio"] == 1.0


@pytest.mark.parametrize("torque, msg", [
    ({"law": "linear"}, "missing key 'torque[0].slope' with torque[0].law = 'linear'"),
    ({"slope": 0.3}, "invalid key 'torque[0].slope' = 0.3 (N m s/rad): allowed only with torque[0].law = 'linear'"),
    ({"law": "linear", "slope": -1.0}, "torque[0].slope"),
    ({"law": "quadratic", "mean": 0.0}, "invalid key 'torque[0].mean' = 0.0 (N m) with torque[0].law = 'quadratic'"),
    ({"law": "cubic"}, "torque[0].law"),
])
def test_bad_laws_are_refused_naming_the_key(torque, msg):
    with pytest.raises(ParameterError) as e:
        _pair(drive=torque).core_model()
    assert msg in str(e.value), str(e.value)
