"""A prescribed speed in a system file (`[[torque]] law = "speed"`, `ripple`): the keys and their
errors, the held rotation in the modes, the reaction torque in the static start, and the
hand-written models with a kinematic driver served by the builder (`System.from_params`).

Independent references: a rotor on a shaft clamped at a speed-held motor has the closed-form
frequency `sqrt(kt / J)` (the free-free chain's is `sqrt(kt (1/J_m + 1/J))`); its static twist
is `T / kt`; the hand-written gear8 (kinematic driver) and rattle (prescribed driving gear)
models, each written out from its own equations (train/prescribed_tests.rs compares the
right-hand sides to 2.6e-16)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import geardyn
from geardyn import ParameterError, System
from geardyn.model import compiled
from geardyn.presets import idle_rattle, zhou2015


def _chain(ct: float = 1.0, **motor) -> System:
    """A motor at a prescribed speed, a shaft (kt 8e4 N m/rad, ct N m s/rad) and a rotor (J 2 kg m^2)
    under a load."""
    return System(
        body=[{"name": "motor", "kind": "rotor", "J": 0.5}, {"name": "rotor", "kind": "rotor", "J": 2.0}],
        shaft=[{"body_a": "motor", "body_b": "rotor", "kt": 8e4, "ct": ct}],
        torque=[{"body": "motor", "law": "speed", "ripple": 0.0, **motor}, {"body": "rotor", "mean": -100.0}],
        speed={"body": "motor", "rpm": 1500.0}, gravity=False)


def test_the_held_motor_clamps_the_shaft_and_carries_the_load():
    s = _chain()
    m = geardyn.modes(s)
    # one mode: the rotor on the clamped shaft, no rigid rotation; measured 1.1e-16 relative
    assert m.dofs == ("rotor.th",) and not m.rigid.any()
    assert abs(m.frequencies_hz[0] / (math.sqrt(8e4 / 2.0) / (2 * math.pi)) - 1) < 1e-14
    assert compiled(s).linearization()["held"] == ["motor.th"]
    # the static twist under the load: the drive's reaction holds it (no imbalance refused)
    x = np.asarray(compiled(s).static_equilibrium())
    assert abs((x[1] - x[0]) / (-100.0 / 8e4) - 1) < 1e-14


def test_a_speed_ripple_drives_the_rotor_at_its_forced_response():
    # the motor's speed ripple R sin(w t) (order 1 of 1500 r/min) forces the clamped rotor:
    # its twist u settles on the steady response of J u'' + ct u' + kt u = -J R w cos(w t),
    # the free oscillation decaying as exp(-ct t / 2J) (e^-20 after 2 s)
    s = _chain(ct=40.0, ripple=2.0)
    w = 2 * math.pi * 25.0
    traj = geardyn.simulate(s, t_end=2.1, t_eval=np.linspace(2.0, 2.1, 401))
    keep = traj.t >= 2.0  # the record also holds its start, t = 0
    t, x = traj.t[keep], traj.x[keep]
    u = x[:, 1] - x[:, 0]
    J, c, k = 2.0, 40.0, 8e4
    amp = J * 2.0 * w / math.hypot(k - J * w * w, c * w)
    # the amplitude of a least-squares fit of cos, sin (w t) and a constant over 2.5 periods;
    # measured 1.1e-9 off (the free oscillation's e^-20 remainder and the integration)
    a = np.linalg.lstsq(np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(u)]), u, rcond=None)[0]
    got = math.hypot(a[0], a[1])
    assert abs(got / amp - 1) < 1e-8, (got, amp)
    # the motor follows its prescription: th(t) - th(0) = R / w (1 - cos(w t)); measured 1.6e-11 rad
    # (the integrated angle at rtol 1e-9 of a 0.025 rad swing)
    th = x[:, 0] - compiled(s).static_equilibrium()[0]
    assert np.max(np.abs(th - 2.0 / w * (1 - np.cos(w * t)))) < 1e-10


def test_gear8_with_a_kinematic_driver_runs_as_its_train():
    p = zhou2015().replace(drive="speed", speed_ripple=3.0, phi_d=0.4)
    a = geardyn.simulate(p, revolutions=2, transient_revolutions=0)
    b = geardyn.simulate(System.from_params(p), revolutions=2, transient_revolutions=0)
    assert np.array_equal(a.t, b.t) and a.stats["contact_losses"] == b.stats["contact_losses"]
    # measured 6.8e-11 of each state's largest value over 2 revolutions (contact lost 46 times)
    assert float((np.abs(a.x - b.x) / np.abs(a.x).max(axis=0)).max()) < 5e-10


def test_the_rattle_model_runs_as_its_train_to_the_integration_tolerance():
    # in contact (phi_a 5 mrad): the train integrates the driving gear's angle, the hand-written
    # model has it in closed form, so they differ by the integration error: measured 2.0e-7 and
    # 1.7e-9 of the state scale at rtol 1e-9 and 1e-11 over one revolution (the loose gear's
    # angle and speed; 4.2e-12 at 1e-13)
    p = idle_rattle().replace(phi_a=0.005)
    worst = []
    for rtol in (1e-9, 1e-11):
        a = geardyn.simulate(p, revolutions=1, transient_revolutions=0, rtol=rtol)
        b = geardyn.simulate(System.from_params(p), t_end=float(a.t[-1]), t_eval=a.t, rtol=rtol)
        worst.append(float((np.abs(a.x - b.x[:, [1, 3]]) / np.abs(a.x).max(axis=0)).max()))
    assert worst[1] < 1e-8 and worst[1] < worst[0] / 30, worst


@pytest.mark.parametrize("motor, msg", [
    ({"ripple": None}, "missing key 'torque[0].ripple' with torque[0].law = 'speed'"),
    ({"mean": 5.0}, "invalid key 'torque[0].mean' = 5.0 (N m) with torque[0].law = 'speed': allowed 0"),
    ({"law": "harmonic", "ripple": 1.0}, "invalid key 'torque[0].ripple' = 1.0 (rad/s): allowed only with torque[0].law = 'speed'"),
])
def test_bad_prescribed_speeds_are_refused_naming_the_key(motor, msg):
    keys = {k: v for k, v in motor.items() if v is not None}
    with pytest.raises(ParameterError) as e:
        s = _chain(**keys)
        if motor.get("ripple", 0) is None:
            s = System(**{**s.to_dict(), "torque": [{"body": "motor", "law": "speed"}, {"body": "rotor", "mean": -100.0}]})
        compiled(s)
    assert msg in str(e.value)


def test_a_prescribed_speed_on_a_lateral_gear_is_refused():
    d = System.from_params(zhou2015()).to_dict()
    d["torque"][0] = {"body": "gear1", "law": "speed", "ripple": 0.0}
    with pytest.raises(ParameterError, match=r"torque\[0\].*torsional body"):
        compiled(System(**d))


def test_the_ripple_is_an_excitation_and_a_train_without_any_has_a_revolution_to_sample():
    from geardyn.analysis.portrait import fastest_frequency
    from geardyn.model import facts

    # the ripple at order 1 of 1500 r/min: the train's one excitation, 0.04 s (the section period)
    s = _chain(ct=40.0, ripple=2.0)
    assert facts(s).excitation_periods == (0.04,) and facts(s).poincare_period == 0.04
    # the rotor, not the held motor, is the default channel
    assert facts(s).default_coordinate == "rotor.th"
    # without it the train has no excitation at all: the section and the figures' sampling take a
    # revolution (the analysis figure asked for the shortest excitation period of none before)
    bare = _chain()
    assert facts(bare).excitation_periods == () and fastest_frequency(bare) == 25.0
