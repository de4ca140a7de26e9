"""A parameter set's gear train (`System.from_params`): the builder assembles the seed pair and
its torsional reduction from a `GearParams`, and integrates what the hand-written models do.

Independent reference: the hand-written models (gear8, torsional2), written out equation by
equation, integrated by the same method; the train is the element assembly of the same
physics, so the two agree to the integration's round-off where the motion stays smooth and
to the events' sensitivity where contact is lost."""

from __future__ import annotations

import numpy as np
import pytest

import geardyn
from geardyn import GearParams, ParameterError, System
from geardyn.presets import shen2dof, zhou2015, zhou2015_train


def _worst(p: GearParams, revolutions: float) -> float:
    """Largest difference of the two runs' states, each state relative to its largest value;
    the runs' contact events counted alike."""
    a = geardyn.simulate(p, revolutions=revolutions, transient_revolutions=0)
    b = geardyn.simulate(System.from_params(p), revolutions=revolutions, transient_revolutions=0)
    assert a.x.shape == b.x.shape and np.array_equal(a.t, b.t)
    for key in ("contact_losses", "impacts", "back_impacts"):
        assert a.stats[key] == b.stats[key], (key, a.stats, b.stats)
    return float((np.abs(a.x - b.x) / np.abs(a.x).max(axis=0)).max())


def test_the_seed_parameters_give_the_seed_train_preset():
    # the train of the seed's parameters is the preset's system file, key for key
    assert System.from_params(zhou2015()) == zhou2015_train()


def test_the_train_runs_as_gear8_in_contact_and_with_contact_loss():
    # in contact (harmonic stiffness, no TE fluctuation): measured 1.9e-12 over 5 revolutions
    smooth = zhou2015().replace(er=0.0, stiffness="harmonic")
    assert _worst(smooth, 5) < 1e-11
    # an unequal pair with phases, eccentricity, a Fourier stiffness, mesh damping always on
    # and rattle (er 1.2e-4: contact losses and back-side impacts, whose motion parts two
    # integrations' round-off about 100-fold per half revolution): measured 2.2e-13 over half a
    # revolution (13 contact losses, 12 impacts, 4 back-side impacts counted alike)
    unequal = zhou2015().replace(z2=40, rb2=0.2, m2=200.0, J2=4.0, Tlm=800.0, Tlr=600.0, phi_d=0.3, phi_l=-0.7,
                                 phi_m=1.1, phi_k=0.2, rho1=2e-3, rho2=3e-3, er=1.2e-4, stiffness="fourier",
                                 k_cos=(0.1, -0.03), k_sin=(0.05,), mesh_damping="always")
    assert _worst(unequal, 0.5) < 2e-12


def test_the_torsional_model_and_a_measured_load_history(tmp_path):
    # torsional2 with a load history (its scale turns sign on the train's load torque)
    t = np.linspace(0.0, 0.5, 401)
    csv = tmp_path / "load.csv"
    np.savetxt(csv, np.column_stack([t, 400.0 + 50.0 * np.sin(40.0 * t)]), delimiter=",", header="time,torque",
               comments="")
    p = zhou2015().replace(model="torsional2", Tlm=0.0, Tlr=0.0, load_series=str(csv), load_interpolation="cubic")
    p = p.replace(Tdm=p.series_mean("load") * p.rb1 / p.rb2)  # the drive balancing the history's mean
    s = System.from_params(p)
    assert s.value("torque.1.scale") == -1.0 and s.value("torque.1.mean") == 0.0
    # it rattles too (back-side impacts): measured 2.5e-13 over half a revolution
    assert _worst(p, 0.5) < 2e-12


@pytest.mark.parametrize("laws", [dict(drive="linear", drive_slope=12.0), dict(load="linear", load_slope=45.0),
                                  dict(load="quadratic"), dict(drive="linear", drive_slope=12.0, load="quadratic")])
def test_the_drive_and_load_laws_are_the_torques_speed_laws(laws):
    # the start on the periodic rigid motion damped by the laws, then the runs in contact:
    # measured 2.3e-12 over 3 revolutions (in contact, harmonic stiffness)
    p = zhou2015().replace(er=0.0, stiffness="harmonic", **laws)
    assert _worst(p, 3) < 2e-11


@pytest.mark.parametrize("p, field", [
    (shen2dof().replace(drive="speed"), "'drive' = 'speed'"),
    (zhou2015().replace(g=3.7), "'g' = 3.7"),
])
def test_what_a_train_cannot_describe_is_refused_by_field(p, field):
    # the prescribed speed on the torsional model (gear 1 would be held: no driver body of its
    # own; gear8's kinematic driver is served, tests/test_prescribed_speed.py)
    with pytest.raises(ParameterError, match="for a gear train") as e:
        System.from_params(p)
    assert field in str(e.value) and "allowed" in str(e.value)


def test_other_parameter_sets_are_refused():
    with pytest.raises(ParameterError, match="a GearParams"):
        System.from_params(geardyn.presets.kahraman_singh1991())



def test_every_parameter_set_with_a_train_generates_its_system():
    from geardyn.presets import idle_rattle, kahraman_singh1991

    for p in (zhou2015(), shen2dof(), idle_rattle(), zhou2015().replace(drive="speed", speed_ripple=1.0)):
        assert System.from_params(p) == System.from_dict(System.from_params(p).to_dict())
    assert [b["name"] for b in System.from_params(idle_rattle()).to_dict()["body"]] == ["driver", "loose"]
    with pytest.raises(ParameterError, match="has a gear train"):
        System.from_params(kahraman_singh1991())
